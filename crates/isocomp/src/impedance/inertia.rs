//! Task-space inertia and damping designed from it.
//!
//! ```text
//! Λ(q) = (J M⁻¹ Jᵀ + P)⁻¹,  P = ρ_rel blockdiag(tr(A_v)/3 I, tr(A_ω)/3 I)    (Khatib 1987; damped inverse)
//! double diagonalisation:  K φ_i = ω_i² Λ φ_i,  Φᵀ Λ Φ = I,  Φᵀ K Φ = diag(ω_i²),
//!                          D = Φ⁻ᵀ diag(2 ζ_i ω_i) Φ⁻¹ = K^½ V diag(2 ζ_i √μ_i) Vᵀ K^½
//!                          with K^−½ Λ K^−½ = V diag(μ_i) Vᵀ, ω_i = 1/√μ_i
//! constant ratio:          D = ζ (Λ^½ K^½ + K^½ Λ^½)
//! ```
//! (Albu-Schäffer, Ott, Frese, Hirzinger 2003, "Cartesian impedance control of redundant robots".)
//!
//! `D = 2ζ√K` is the special case `Λ = I`: right for a unit mass only. The double diagonalisation gives each
//! principal direction `φ_i` of the pair `(K, Λ)` its own damping ratio `ζ_i`; the linearised task-space
//! dynamics `Λ ẍ + D ẋ + K x = 0` then decouple into `η̈_i + 2 ζ_i ω_i η̇_i + ω_i² η_i = 0` with `x = Φ η`.
//! The constant-ratio design gives the same `D` when `K` and `Λ` commute, and a close one otherwise.
//!
//! `A = J M⁻¹ Jᵀ` has a translational block `A_v` (1/kg) and a rotational one `A_ω` (1/(kg·m²)); `P` damps
//! each with its own mean eigenvalue, so it has the right units and is unchanged by a rotation of the base
//! (the controller stays frame-invariant). It makes the inverse singularity-robust: the eigenvalues of `Λ`
//! are bounded by `1/min(P)` however close the arm is to a singular posture, so the inertia-aware damping
//! stays bounded there. `ρ_rel = 0` gives the raw inverse (exact dynamic consistency;
//! [`ImpedanceError::Singular`] where `J M⁻¹ Jᵀ` is singular).

use super::spd::{apply, check_spd};
use super::ImpedanceError;
use nalgebra::{Cholesky, DMatrix, Dyn, Matrix3, Matrix6, Matrix6xX, SymmetricEigen, Vector6};

/// The default relative regularisation `ρ_rel` of the task-space inertia (eigenvalues of `Λ` at most
/// `10⁴` times the mean of each block of `Λ⁻¹ = J M⁻¹ Jᵀ`'s inverse eigenvalues).
pub const DEFAULT_REGULARISATION: f64 = 1e-4;

/// A damping matrix designed from a stiffness and a task-space inertia, with the modes it was designed on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingDesign {
    /// The damping `D` (6×6, symmetric positive definite, same reference point and axes as `K` and `Λ`).
    pub matrix: Matrix6<f64>,
    /// The undamped natural frequencies `ω_i` of `(K, Λ)`, ascending, rad/s.
    pub natural_frequencies: Vector6<f64>,
    /// The mass-normalised principal directions `φ_i` (columns, same order): `Φᵀ Λ Φ = I`, `Φᵀ K Φ = diag(ω²)`.
    pub modes: Matrix6<f64>,
}

/// How the damping of [`crate::impedance::ArmImpedanceController`] is derived from the task-space inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum TaskDamping {
    /// A damping ratio per principal direction of `(K, Λ)`, in ascending order of natural frequency.
    DoubleDiagonalization(Vector6<f64>),
    /// `D = ζ (Λ^½ K^½ + K^½ Λ^½)` with one damping ratio `ζ`.
    ConstantRatio(f64),
}

impl TaskDamping {
    pub(crate) fn check(&self) -> Result<(), ImpedanceError> {
        let zetas: &[f64] = match self {
            TaskDamping::DoubleDiagonalization(z) => z.as_slice(),
            TaskDamping::ConstantRatio(z) => core::slice::from_ref(z),
        };
        for (index, &value) in zetas.iter().enumerate() {
            if !value.is_finite() {
                return Err(ImpedanceError::NonFinite {
                    what: "damping ratio",
                });
            }
            if value <= 0.0 {
                return Err(ImpedanceError::NonPositive {
                    what: "damping ratio",
                    index,
                    value,
                });
            }
        }
        Ok(())
    }
}

/// `A = J X` for `J` (column-major `6 × n`) and `X` (`n × 6`), symmetrised.
#[inline(always)]
pub(crate) fn j_times(j: &[f64], x: &DMatrix<f64>) -> Matrix6<f64> {
    let n = x.nrows();
    let mut a = Matrix6::zeros();
    for c in 0..6 {
        let xc = &x.as_slice()[c * n..(c + 1) * n];
        let mut acc = [0.0f64; 6];
        for (col, &s) in j.chunks_exact(6).zip(xc) {
            for (r, ar) in acc.iter_mut().enumerate() {
                *ar += col[r] * s;
            }
        }
        for (r, ar) in acc.iter().enumerate() {
            a[(r, c)] = *ar;
        }
    }
    (a + a.transpose()) * 0.5
}

/// `X = Jᵀ` into an `n × 6` buffer.
#[inline(always)]
pub(crate) fn transpose_into(j: &[f64], x: &mut DMatrix<f64>) {
    let n = x.nrows();
    let xs = x.as_mut_slice();
    for (k, col) in j.chunks_exact(6).enumerate() {
        for r in 0..6 {
            xs[r * n + k] = col[r];
        }
    }
}

/// Checks `m` is a finite, symmetric `n × n` matrix (positive definiteness is checked by its factorisation).
pub(crate) fn check_inertia(m: &DMatrix<f64>, n: usize) -> Result<(), ImpedanceError> {
    for (what, found) in [("M rows", m.nrows()), ("M columns", m.ncols())] {
        if found != n {
            return Err(ImpedanceError::DimensionMismatch {
                what,
                expected: n,
                found,
            });
        }
    }
    if !m.iter().all(|x| x.is_finite()) {
        return Err(ImpedanceError::NonFinite { what: "M" });
    }
    let mut diff = 0.0f64;
    let mut norm = 0.0f64;
    for c in 0..n {
        for r in 0..n {
            diff = diff.max((m[(r, c)] - m[(c, r)]).abs());
            norm = norm.max(m[(r, c)].abs());
        }
    }
    let asymmetry = if norm > 0.0 { diff / norm } else { 0.0 };
    if asymmetry > 1e-9 {
        return Err(ImpedanceError::NotSymmetric {
            what: "M",
            asymmetry,
        });
    }
    Ok(())
}

/// Factorises `m` into the caller's buffer `factor` (reused, no allocation) and overwrites `x` with `M⁻¹ x`.
pub(crate) fn solve_with_inertia(
    m: &DMatrix<f64>,
    factor: &mut DMatrix<f64>,
    x: &mut DMatrix<f64>,
) -> Result<(), ImpedanceError> {
    let n = m.nrows();
    let mut buf = core::mem::replace(factor, DMatrix::zeros(0, 0));
    buf.copy_from(m);
    match Cholesky::<f64, Dyn>::new(buf) {
        Some(ch) => {
            ch.solve_mut(x);
            *factor = ch.unpack();
            Ok(())
        }
        None => {
            *factor = DMatrix::zeros(n, n);
            let min = SymmetricEigen::new(m.clone()).eigenvalues.min();
            Err(ImpedanceError::NotPositiveDefinite {
                what: "M",
                min_eigenvalue: min,
            })
        }
    }
}

/// The diagonal of `P = ρ_rel blockdiag(tr(A_v)/3 I, tr(A_ω)/3 I)`.
pub(crate) fn regularisation_diagonal(a: &Matrix6<f64>, regularisation: f64) -> Vector6<f64> {
    let rv = regularisation * (a[(0, 0)] + a[(1, 1)] + a[(2, 2)]) / 3.0;
    let rw = regularisation * (a[(3, 3)] + a[(4, 4)] + a[(5, 5)]) / 3.0;
    Vector6::new(rv, rv, rv, rw, rw, rw)
}

/// The Cholesky factor `L` (`A = L Lᵀ`) of a 6×6 symmetric positive definite matrix, unrolled with constant
/// bounds (the tick's hot path; nalgebra's generic factorisation costs several times more at this size).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cholesky6 {
    l: [[f64; 6]; 6],
}

// Triangular index loops read as the formulas; iterator forms would hide the bounds.
#[allow(clippy::needless_range_loop)]
impl Cholesky6 {
    /// `None` unless `a` is numerically positive definite (a non-positive or non-finite pivot).
    #[inline(always)]
    pub(crate) fn new(a: &Matrix6<f64>) -> Option<Self> {
        let mut l = [[0.0f64; 6]; 6];
        for j in 0..6 {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if d.is_nan() || d <= 0.0 || d.is_infinite() {
                return None;
            }
            let djj = d.sqrt();
            l[j][j] = djj;
            for i in j + 1..6 {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s / djj;
            }
        }
        Some(Self { l })
    }

    /// `A⁻¹ b`.
    #[inline(always)]
    pub(crate) fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let l = &self.l;
        let mut y = [0.0f64; 6];
        for i in 0..6 {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * y[k];
            }
            y[i] = s / l[i][i];
        }
        for i in (0..6).rev() {
            let mut s = y[i];
            for k in i + 1..6 {
                s -= l[k][i] * y[k];
            }
            y[i] = s / l[i][i];
        }
        Vector6::from(y)
    }

    /// `A⁻¹` (symmetrised).
    pub(crate) fn inverse(&self) -> Matrix6<f64> {
        let mut inv = Matrix6::zeros();
        for c in 0..6 {
            inv.set_column(c, &self.solve(&Vector6::ith(c, 1.0)));
        }
        (inv + inv.transpose()) * 0.5
    }
}

/// `J M⁻¹ Jᵀ + P` factorised (see the module docs).
pub(crate) fn regularised_factor(
    a: &Matrix6<f64>,
    regularisation: f64,
) -> Result<Cholesky6, ImpedanceError> {
    let reg = a + Matrix6::from_diagonal(&regularisation_diagonal(a, regularisation));
    Cholesky6::new(&reg).ok_or_else(|| ImpedanceError::Singular {
        what: "J M⁻¹ Jᵀ",
        cond: condition(&reg),
    })
}

fn condition(a: &Matrix6<f64>) -> f64 {
    let ev = SymmetricEigen::new(*a).eigenvalues;
    let (lo, hi) = (ev.min(), ev.max());
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

pub(crate) fn check_regularisation(regularisation: f64) -> Result<(), ImpedanceError> {
    if !regularisation.is_finite() {
        return Err(ImpedanceError::NonFinite {
            what: "regularisation",
        });
    }
    if regularisation < 0.0 {
        return Err(ImpedanceError::Negative {
            what: "regularisation",
            index: 0,
            value: regularisation,
        });
    }
    Ok(())
}

pub(crate) use check_regularisation as check_rho;

/// The task-space inertia `Λ = (J M⁻¹ Jᵀ + P)⁻¹` (6×6, linear-first, the axes and reference point of `J`),
/// with `P = ρ_rel blockdiag(tr(A_v)/3 I, tr(A_ω)/3 I)`, `ρ_rel = regularisation` (see the module docs;
/// [`DEFAULT_REGULARISATION`]).
///
/// # Errors
/// [`ImpedanceError::DimensionMismatch`] unless `M` is `n × n`; [`ImpedanceError::NonFinite`],
/// [`ImpedanceError::NotSymmetric`], [`ImpedanceError::NotPositiveDefinite`] for `M`;
/// [`ImpedanceError::Negative`] for `regularisation < 0`; [`ImpedanceError::Singular`] when `ρ_rel = 0` and
/// `J M⁻¹ Jᵀ` is singular.
///
/// ```
/// use nalgebra::{DMatrix, Matrix6xX};
/// use isocomp::impedance::task_space_inertia;
/// // A point mass of 2 kg on three prismatic axes and a body of inertia 0.5 on three rotations.
/// let j = Matrix6xX::identity(6);
/// let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, 2.0, 2.0, 0.5, 0.5, 0.5]));
/// let l = task_space_inertia(&j, &m, 0.0)?;
/// assert!((l[(0, 0)] - 2.0).abs() < 1e-12 && (l[(5, 5)] - 0.5).abs() < 1e-12);
/// # Ok::<(), isocomp::impedance::ImpedanceError>(())
/// ```
pub fn task_space_inertia(
    j: &Matrix6xX<f64>,
    m: &DMatrix<f64>,
    regularisation: f64,
) -> Result<Matrix6<f64>, ImpedanceError> {
    check_rho(regularisation)?;
    let n = j.ncols();
    check_inertia(m, n)?;
    if !j.iter().all(|x| x.is_finite()) {
        return Err(ImpedanceError::NonFinite { what: "J" });
    }
    let mut x = DMatrix::zeros(n, 6);
    transpose_into(j.as_slice(), &mut x);
    let mut factor = DMatrix::zeros(n, n);
    solve_with_inertia(m, &mut factor, &mut x)?;
    let a = j_times(j.as_slice(), &x);
    Ok(regularised_factor(&a, regularisation)?.inverse())
}

/// `K^½` and `K^−½` of the stiffness at equilibrium, from its eigen-decomposition.
pub(crate) struct StiffnessRoots {
    pub(crate) half: Matrix6<f64>,
    pub(crate) inv_half: Matrix6<f64>,
}

impl StiffnessRoots {
    /// Block-diagonal roots: `blockdiag(R_t Γ^±½ R_tᵀ, R_v k_r^±½ R_vᵀ)` (closed form, no eigen-solver).
    pub(crate) fn block(
        r_t: &Matrix3<f64>,
        gamma: &nalgebra::Vector3<f64>,
        r_v: &Matrix3<f64>,
        k_r: &nalgebra::Vector3<f64>,
    ) -> Self {
        let mut half = Matrix6::zeros();
        let mut inv_half = Matrix6::zeros();
        for (off, r, k) in [(0, r_t, gamma), (3, r_v, k_r)] {
            let s = k.map(f64::sqrt);
            half.fixed_view_mut::<3, 3>(off, off)
                .copy_from(&(r * Matrix3::from_diagonal(&s) * r.transpose()));
            inv_half
                .fixed_view_mut::<3, 3>(off, off)
                .copy_from(&(r * Matrix3::from_diagonal(&s.map(|x| 1.0 / x)) * r.transpose()));
        }
        Self { half, inv_half }
    }
}

/// The double diagonalisation from `K^±½` and `Λ` (inputs known SPD).
#[inline(always)]
pub(crate) fn double_diagonalization_kernel(
    roots: &StiffnessRoots,
    lambda: &Matrix6<f64>,
    zeta: &Vector6<f64>,
) -> DampingDesign {
    double_diagonalization_with(roots, lambda, zeta, true)
}

/// [`double_diagonalization_kernel`]; `with_modes = false` leaves `modes` zero (the tick needs only `D`).
#[inline(always)]
pub(crate) fn double_diagonalization_with(
    roots: &StiffnessRoots,
    lambda: &Matrix6<f64>,
    zeta: &Vector6<f64>,
    with_modes: bool,
) -> DampingDesign {
    let b = roots.inv_half * lambda * roots.inv_half;
    let eig = SymmetricEigen::new((b + b.transpose()) * 0.5);
    // Ascending frequency = descending μ.
    let mut order = [0usize, 1, 2, 3, 4, 5];
    order.sort_unstable_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut v = Matrix6::zeros();
    let mut scale = Vector6::zeros();
    let mut freq = Vector6::zeros();
    let mut modes = Matrix6::zeros();
    for (k, &i) in order.iter().enumerate() {
        let mu = eig.eigenvalues[i].max(f64::MIN_POSITIVE);
        let col = eig.eigenvectors.column(i);
        v.set_column(k, &col);
        scale[k] = 2.0 * zeta[k] * mu.sqrt();
        freq[k] = 1.0 / mu.sqrt();
        if with_modes {
            modes.set_column(k, &(roots.inv_half * col / mu.sqrt()));
        }
    }
    let d = roots.half * v * Matrix6::from_diagonal(&scale) * v.transpose() * roots.half;
    DampingDesign {
        matrix: (d + d.transpose()) * 0.5,
        natural_frequencies: freq,
        modes,
    }
}

/// The constant-ratio design from `K^½` and `Λ` (inputs known SPD).
#[inline(always)]
pub(crate) fn constant_ratio_kernel(
    roots: &StiffnessRoots,
    lambda: &Matrix6<f64>,
    zeta: f64,
) -> Matrix6<f64> {
    let l_half = apply(&SymmetricEigen::new(*lambda), |x| x.max(0.0).sqrt());
    let d = (l_half * roots.half + roots.half * l_half) * zeta;
    (d + d.transpose()) * 0.5
}

fn roots_of(k: &Matrix6<f64>) -> Result<StiffnessRoots, ImpedanceError> {
    let eig = check_spd(k, "K")?;
    Ok(StiffnessRoots {
        half: apply(&eig, f64::sqrt),
        inv_half: apply(&eig, |x| 1.0 / x.sqrt()),
    })
}

/// Damping by double diagonalisation of `(K, Λ)`: the ratio `zeta[i]` along the `i`-th principal direction in
/// ascending order of natural frequency (see the module docs).
///
/// # Errors
/// [`ImpedanceError::NonFinite`], [`ImpedanceError::NotSymmetric`], [`ImpedanceError::NotPositiveDefinite`]
/// for `K` or `Λ`; [`ImpedanceError::NonPositive`] / [`ImpedanceError::NonFinite`] for a damping ratio.
///
/// ```
/// use nalgebra::{Matrix6, Vector6};
/// use isocomp::impedance::damping_double_diagonalization;
/// let k = Matrix6::from_diagonal(&Vector6::new(800.0, 800.0, 800.0, 50.0, 50.0, 50.0));
/// let m = Matrix6::from_diagonal(&Vector6::new(2.0, 2.0, 2.0, 0.02, 0.02, 0.02));
/// let d = damping_double_diagonalization(&k, &m, &Vector6::repeat(1.0))?;
/// assert!((d.matrix[(0, 0)] - 2.0 * (800.0f64 * 2.0).sqrt()).abs() < 1e-9); // 2ζ√(k m), not 2ζ√k
/// assert!((d.natural_frequencies[0] - 20.0).abs() < 1e-9);                    // √(800 / 2)
/// # Ok::<(), isocomp::impedance::ImpedanceError>(())
/// ```
pub fn damping_double_diagonalization(
    k: &Matrix6<f64>,
    lambda: &Matrix6<f64>,
    zeta: &Vector6<f64>,
) -> Result<DampingDesign, ImpedanceError> {
    TaskDamping::DoubleDiagonalization(*zeta).check()?;
    let roots = roots_of(k)?;
    check_spd(lambda, "Lambda")?;
    Ok(double_diagonalization_kernel(&roots, lambda, zeta))
}

/// Damping with one ratio, `D = ζ (Λ^½ K^½ + K^½ Λ^½)` (see the module docs).
///
/// # Errors
/// As [`damping_double_diagonalization`].
///
/// ```
/// use nalgebra::{Matrix6, Vector6};
/// use isocomp::impedance::{damping_constant_ratio, damping_double_diagonalization};
/// let k = Matrix6::from_diagonal(&Vector6::new(800.0, 700.0, 600.0, 50.0, 40.0, 30.0));
/// let m = Matrix6::from_diagonal(&Vector6::new(2.0, 3.0, 4.0, 0.02, 0.03, 0.04));
/// // Commuting K and Λ: both designs agree.
/// let a = damping_constant_ratio(&k, &m, 0.7)?;
/// let b = damping_double_diagonalization(&k, &m, &Vector6::repeat(0.7))?.matrix;
/// assert!((a - b).norm() < 1e-9 * a.norm());
/// # Ok::<(), isocomp::impedance::ImpedanceError>(())
/// ```
pub fn damping_constant_ratio(
    k: &Matrix6<f64>,
    lambda: &Matrix6<f64>,
    zeta: f64,
) -> Result<Matrix6<f64>, ImpedanceError> {
    TaskDamping::ConstantRatio(zeta).check()?;
    let roots = roots_of(k)?;
    check_spd(lambda, "Lambda")?;
    Ok(constant_ratio_kernel(&roots, lambda, zeta))
}
