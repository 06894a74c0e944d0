//! The SPD-constrained least-squares fit of a Cartesian stiffness `K` to measured pairs `w_i ≈ K t_i`.

use super::error::check_dim;
use super::lstsq::{least_squares, RANK_TOLERANCE};
use super::IdentifyError;
use nalgebra::{DMatrix, DVector, Matrix6, Point3, SymmetricEigen, Vector6};
use screw_core::Stiffness;

/// Singular-value ratio of the (unit-normalised) displacement data below which a direction counts as weakly
/// excited and [`StiffnessFit::warning`] is set.
pub const EXCITATION_TOLERANCE: f64 = 1e-3;

/// The smallest eigenvalue the fit allows, relative to the largest, in the unit-normalised coordinates of
/// [`fit_stiffness`]: `K ⪰ ε λ_max I` there, so the result is positive definite, not merely semidefinite.
pub const SPD_FLOOR: f64 = 1e-12;

/// Why a [`StiffnessFit`] should be read with care.
///
/// ```
/// use nalgebra::Vector6;
/// use isocomp::identify::FitWarning;
/// let w = FitWarning::WeakExcitation { rank: 5, directions: vec![Vector6::z()] };
/// assert!(matches!(w, FitWarning::WeakExcitation { rank: 5, .. }));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum FitWarning {
    /// The displacements do not excite all six directions: along each of `directions` (unit twists in the
    /// normalised coordinates, mapped back to `[m; rad]`) the data are weaker than
    /// [`EXCITATION_TOLERANCE`] of the strongest direction, so the stiffness there rests on the SPD
    /// constraint rather than on data, and its standard errors are large or infinite.
    WeakExcitation {
        /// Directions excited above the tolerance (of 6).
        rank: usize,
        /// The weakly excited twist directions `[δp; δθ]`.
        directions: Vec<Vector6<f64>>,
    },
}

/// The result of [`fit_stiffness`].
///
/// ```
/// use nalgebra::{DMatrix, Matrix6, Point3};
/// use isocomp::identify::fit_stiffness;
/// let d = DMatrix::from_fn(12, 6, |i, j| if i % 6 == j { 1e-3 * (1.0 + (i / 6) as f64) } else { 0.0 });
/// let k = Matrix6::from_diagonal(&nalgebra::Vector6::new(1e4, 2e4, 3e4, 50.0, 60.0, 70.0));
/// let w = DMatrix::from_fn(d.nrows(), 6, |i, j| (0..6).map(|c| k[(j, c)] * d[(i, c)]).sum());
/// let fit = fit_stiffness(&d, &w, Point3::origin()).unwrap();
/// assert!((fit.stiffness.matrix - k).norm() < 1e-9 * k.norm());
/// assert!(fit.warning.is_none() && !fit.constrained);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessFit {
    /// The fitted symmetric positive-definite stiffness, referred to the point of the data.
    pub stiffness: Stiffness,
    /// Standard errors of the entries of `stiffness.matrix` (infinite where the data do not determine them).
    pub stderr: Matrix6<f64>,
    /// RMS of the residual `w_i − K t_i`: `[force (N), moment (N m)]`, over the three components and all
    /// measurements.
    pub residual_rms: [f64; 2],
    /// Singular values of the normalised displacement data, relative to the largest (descending).
    pub excitation: Vector6<f64>,
    /// Set when the data do not excite all six directions.
    pub warning: Option<FitWarning>,
    /// Whether the positive-definiteness constraint was active (the unconstrained least-squares solution was
    /// not positive definite, and the constrained minimiser was found by projected gradient).
    pub constrained: bool,
    /// Projected-gradient iterations (0 when the unconstrained solution was already positive definite).
    pub iterations: usize,
}

/// Fit the Cartesian stiffness `K` (6 × 6, symmetric positive definite) that best explains `m` measurements
/// `w_i ≈ K t_i`: rows of `displacements` are small twists `t_i = [δp; δθ]` (m, rad), rows of `wrenches` the
/// wrenches `w_i = [f; m]` (N, N m) that held them, both referred to `point` and in the same axes.
///
/// **Units.** Translations and rotations, forces and moments are first made commensurate:
/// `t̃ = T⁻¹ t`, `w̃ = T w / c`, `T = diag(τ_l I₃, τ_a I₃)` with `τ_l = rms|δp|`, `τ_a = rms|δθ|` and `c` the
/// RMS of `T w`, so that a residual `T (w − K t)` is measured in work done on a typical displacement and
/// `K̃ = T K T / c` is the same for data in metres or millimetres, newtons or kilonewtons: the fit respects
/// any change of units exactly (a congruence of `K`), and the normalised displacements are balanced.
///
/// **Least squares with SPD enforced.** `min_K Σ ‖w̃_i − K̃ t̃_i‖²` over `K̃ ⪰ ε I` (`ε =` [`SPD_FLOOR`]
/// `· λ_max`). The unconstrained problem is linear in the 21 entries of the symmetric `K̃` and is solved by QR
/// ([`least_squares`]); when its solution is positive definite it is the constrained minimiser too (the
/// constraint is inactive), exactly. Otherwise the same misfit is minimised over the cone
/// `{K̃ ⪰ ε I}` by accelerated projected gradient, from the projection of the unconstrained solution: a
/// convex quadratic over a convex set, so the iterates converge to its unique minimiser (when the data excite
/// all six directions) — the data decide where on the boundary of the cone the fit lands, which a
/// projection of the unconstrained solution afterwards would ignore (iterative: to about `1e-9` relative
/// when the constraint is active, measured). Directions the data do not excite are
/// completed with the least stiffness that keeps `K̃` positive definite (a Schur complement), and flagged.
///
/// **Standard errors** are those of the linear 21-parameter regression at the fitted residual, with one noise
/// variance for the force rows and one for the moment rows: `cov = N⁻¹ (s_f² A_fᵀA_f + s_m² A_mᵀA_m) N⁻¹`,
/// `N = AᵀA`.
///
/// # Errors
/// [`IdentifyError::DimensionMismatch`] unless both inputs are `m × 6` with the same `m`,
/// [`IdentifyError::NonFinite`] for NaN/inf, [`IdentifyError::TooFewMeasurements`] for fewer than 4
/// measurements (21 unknowns from 6 equations each) or all-zero data.
///
/// ```
/// use nalgebra::{DMatrix, Matrix6, Point3};
/// use isocomp::identify::{fit_stiffness, FitWarning};
/// // Only translations excited: the rotational block rests on the SPD constraint and is flagged.
/// let d = DMatrix::from_fn(9, 6, |i, j| if j < 3 && i % 3 == j { 1e-3 * (1 + i) as f64 } else { 0.0 });
/// let w = &d * 1e4; // K = 10⁴ I
/// let fit = fit_stiffness(&d, &w, Point3::origin()).unwrap();
/// assert!(matches!(fit.warning, Some(FitWarning::WeakExcitation { rank: 3, .. })));
/// assert!(fit.stiffness.matrix.symmetric_eigenvalues().min() > 0.0);
/// ```
pub fn fit_stiffness(
    displacements: &DMatrix<f64>,
    wrenches: &DMatrix<f64>,
    point: Point3<f64>,
) -> Result<StiffnessFit, IdentifyError> {
    let m = displacements.nrows();
    check_dim("D columns", 6, displacements.ncols())?;
    check_dim("W columns", 6, wrenches.ncols())?;
    check_dim("W rows", m, wrenches.nrows())?;
    if !displacements.iter().all(|x| x.is_finite()) {
        return Err(IdentifyError::NonFinite { what: "D" });
    }
    if !wrenches.iter().all(|x| x.is_finite()) {
        return Err(IdentifyError::NonFinite { what: "W" });
    }
    if !point.coords.iter().all(|x| x.is_finite()) {
        return Err(IdentifyError::NonFinite { what: "point" });
    }
    if m < 4 {
        return Err(IdentifyError::TooFewMeasurements {
            needed: 21,
            found: 6 * m,
        });
    }
    let rms = |mat: &DMatrix<f64>, c0: usize| {
        (mat.columns(c0, 3).iter().map(|x| x * x).sum::<f64>() / m as f64).sqrt()
    };
    let (rd_l, rd_a, rw_f, rw_m) = (
        rms(displacements, 0),
        rms(displacements, 3),
        rms(wrenches, 0),
        rms(wrenches, 3),
    );
    if (rd_l == 0.0 && rd_a == 0.0) || (rw_f == 0.0 && rw_m == 0.0) {
        return Err(IdentifyError::TooFewMeasurements {
            needed: 21,
            found: 0,
        });
    }
    let unit = |x: f64| if x > 0.0 { x } else { 1.0 };
    let (tl, ta) = (unit(rd_l), unit(rd_a));
    let t = Vector6::new(tl, tl, tl, ta, ta, ta);
    let dn = DMatrix::from_fn(m, 6, |i, j| displacements[(i, j)] / t[j]);
    let wt = DMatrix::from_fn(m, 6, |i, j| wrenches[(i, j)] * t[j]);
    // The wrenches in work units, divided by their RMS: the same numbers whatever the units of the data.
    let c_w = wt.norm() / (6.0 * m as f64).sqrt();
    let wn = wt / c_w;

    // Excitation: the singular values of the normalised displacements (padded with zero rows to 6 × 6, so
    // that fewer than six measurements still give six singular values).
    let padded = DMatrix::from_fn(m.max(6), 6, |i, j| if i < m { dn[(i, j)] } else { 0.0 });
    let sv = padded.svd(false, true);
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|a, b| sv.singular_values[*b].total_cmp(&sv.singular_values[*a]));
    let v_t = sv.v_t.unwrap_or_else(|| DMatrix::identity(6, 6));
    let s_max = sv.singular_values[order[0]];
    let excitation = Vector6::from_fn(|i, _| {
        if s_max > 0.0 {
            sv.singular_values[order[i]] / s_max
        } else {
            0.0
        }
    });
    let weak: Vec<usize> = order
        .iter()
        .copied()
        .filter(|k| sv.singular_values[*k] <= EXCITATION_TOLERANCE * s_max)
        .collect();
    let warning = (!weak.is_empty()).then(|| FitWarning::WeakExcitation {
        rank: 6 - weak.len(),
        directions: weak
            .iter()
            .map(|k| {
                let u = Vector6::from_fn(|j, _| v_t[(*k, j)] * t[j]);
                u / u.norm()
            })
            .collect(),
    });

    // The unconstrained symmetric least squares in the 21 entries of K̃.
    let pairs = upper_pairs();
    let a = DMatrix::from_fn(6 * m, 21, |row, col| {
        let (i, r) = (row / 6, row % 6);
        let (p, q) = pairs[col];
        let mut v = 0.0;
        if r == p {
            v += dn[(i, q)];
        }
        if r == q && p != q {
            v += dn[(i, p)];
        }
        v
    });
    let b = DVector::from_fn(6 * m, |row, _| wn[(row / 6, row % 6)]);
    let ls = least_squares(&a, &b)?;
    let mut k0 = Matrix6::zeros();
    for (col, (p, q)) in pairs.iter().enumerate() {
        k0[(*p, *q)] = ls.x[col];
        k0[(*q, *p)] = ls.x[col];
    }

    // Directions the data leave undetermined (rank-deficient D): the least stiffness that keeps K̃ positive
    // definite there, given what the data fix (the Schur complement of the excited block).
    let exact_null: Vec<usize> = order
        .iter()
        .copied()
        .filter(|k| sv.singular_values[*k] <= RANK_TOLERANCE * s_max)
        .collect();
    let lambda_scale = k0.symmetric_eigenvalues().amax().max(f64::MIN_POSITIVE);
    let eps = SPD_FLOOR * lambda_scale;
    if !exact_null.is_empty() {
        k0 = complete_null_block(&k0, &v_t, &order, exact_null.len(), eps);
    }

    // The floor is relative to the completed matrix: the completion can be far stiffer than the data's block
    // (a weakly excited block A makes Bᵀ A⁻¹ B large), and a floor taken before it would fall below rounding.
    let eps = (SPD_FLOOR * k0.symmetric_eigenvalues().amax()).max(eps);
    let min_eig = k0.symmetric_eigenvalues().min();
    let (kn, constrained, iterations) = if min_eig >= eps {
        (k0, false, 0)
    } else {
        let (k, it) = projected_gradient(&dn, &wn, &k0, eps);
        (k, true, it)
    };

    // Residuals and standard errors: the covariance of the linear regression with one noise variance per kind
    // of row (forces, moments), cov = N⁻¹ (s_f² A_fᵀA_f + s_m² A_mᵀA_m) N⁻¹, N = AᵀA.
    let resid = &wn - &dn * kn.transpose();
    let mut gram = [DMatrix::<f64>::zeros(21, 21), DMatrix::<f64>::zeros(21, 21)];
    let mut rss = [0.0; 2];
    for row in 0..6 * m {
        let g = usize::from(row % 6 >= 3);
        let a_row = a.row(row);
        gram[g] += a_row.transpose() * a_row;
        rss[g] += resid[(row / 6, row % 6)].powi(2);
    }
    // Each kind has 3m rows and carries about half of the 21 parameters.
    let dof = ((3 * m) as f64 - 10.5).max(1.0);
    let middle = &gram[0] * (rss[0] / dof) + &gram[1] * (rss[1] / dof);
    let finite = ls.normal_inverse.iter().all(|x| x.is_finite());
    let cov = if finite {
        &ls.normal_inverse * middle * &ls.normal_inverse
    } else {
        ls.normal_inverse.clone()
    };
    let mut stderr = Matrix6::zeros();
    for (col, (p, q)) in pairs.iter().enumerate() {
        let var = if ls.normal_inverse[(col, col)].is_finite() {
            cov[(col, col)]
        } else {
            f64::INFINITY
        };
        let se = if var.is_finite() {
            var.max(0.0).sqrt()
        } else {
            f64::INFINITY
        } * c_w
            / (t[*p] * t[*q]);
        stderr[(*p, *q)] = se;
        stderr[(*q, *p)] = se;
    }
    let k = Matrix6::from_fn(|i, j| kn[(i, j)] * c_w / (t[i] * t[j]));
    let raw = wrenches - displacements * k.transpose();
    let group_rms =
        |c0: usize| (raw.columns(c0, 3).iter().map(|x| x * x).sum::<f64>() / (3 * m) as f64).sqrt();
    Ok(StiffnessFit {
        stiffness: Stiffness::new(k, point),
        stderr,
        residual_rms: [group_rms(0), group_rms(3)],
        excitation,
        warning,
        constrained,
        iterations,
    })
}

/// The 21 index pairs `(p, q)`, `p ≤ q`, of a symmetric 6 × 6 matrix.
fn upper_pairs() -> Vec<(usize, usize)> {
    (0..6).flat_map(|p| (p..6).map(move |q| (p, q))).collect()
}

/// In the basis of the right singular vectors (excited first), replace the undetermined block by the
/// Schur-complement completion `Bᵀ A⁻¹ B + ε I` when the excited block `A` is positive definite.
fn complete_null_block(
    k0: &Matrix6<f64>,
    v_t: &DMatrix<f64>,
    order: &[usize],
    nulls: usize,
    eps: f64,
) -> Matrix6<f64> {
    // Columns of `v`: the right singular vectors, strongest first.
    let v = Matrix6::from_fn(|i, j| v_t[(order[j], i)]);
    let kv = v.transpose() * k0 * v;
    let r = 6 - nulls;
    let a = kv.view((0, 0), (r, r)).into_owned();
    let b = kv.view((0, r), (r, nulls)).into_owned();
    let Some(chol) = a.clone().cholesky() else {
        return *k0;
    };
    if SymmetricEigen::new(a).eigenvalues.min() < eps {
        return *k0;
    }
    let schur = b.transpose() * chol.solve(&b);
    let mut out = kv;
    for i in 0..nulls {
        for j in 0..nulls {
            out[(r + i, r + j)] = schur[(i, j)] + if i == j { eps } else { 0.0 };
        }
    }
    let full = v * out * v.transpose();
    (full + full.transpose()) * 0.5
}

/// Minimise `f(K) = Σ ‖w̃_i − K t̃_i‖² = ‖W̃ − D̃ K‖²_F` over symmetric `K ⪰ ε I` by accelerated projected
/// gradient (FISTA with the gradient restart of O'Donoghue & Candès 2015), from the projection of `k0`.
///
/// `f` is a convex quadratic whose data enter only through `S = D̃ᵀD̃` and `P = D̃ᵀW̃` (6 × 6, formed
/// once): its gradient on symmetric matrices is `S K + K S − P − Pᵀ`, Lipschitz with `L = 2 λ_max(S)`, and
/// the projection onto the cone is exact (clip the eigenvalues at `ε`), so every iterate is feasible and
/// the iterates converge to the constrained minimiser. The momentum is dropped whenever it points against
/// the projected-gradient step, `⟨y − x⁺, x⁺ − x⟩ > 0`: a test on iterates, not on values of `f`, which
/// near the minimiser differ by less than their rounding (a value-based restart then stalls at a distance
/// of about `√eps` from it). They stop when a step changes `K` by less than `1e-12 ‖K‖` (or after 5000
/// iterations): tens of iterations on well-excited data, accurate to about `1e-9` relative at an active
/// constraint (measured), to rounding for an inactive one. Returns it and the iterations.
fn projected_gradient(
    dn: &DMatrix<f64>,
    wn: &DMatrix<f64>,
    k0: &Matrix6<f64>,
    eps: f64,
) -> (Matrix6<f64>, usize) {
    const MAX_ITERATIONS: usize = 5_000;
    let s = Matrix6::from_fn(|i, j| dn.column(i).dot(&dn.column(j)));
    let p = Matrix6::from_fn(|i, j| dn.column(i).dot(&wn.column(j)));
    let p_sym = p + p.transpose();
    let lipschitz = 2.0 * s.symmetric_eigenvalues().max();
    let project = |k: &Matrix6<f64>| -> Matrix6<f64> {
        let e = SymmetricEigen::new((k + k.transpose()) * 0.5);
        // At least SPD_FLOOR of this iterate's largest eigenvalue, so that it stays numerically positive
        // definite (Cholesky succeeds) however far the iterates move from `k0`.
        let floor = eps.max(SPD_FLOOR * e.eigenvalues.amax());
        let clipped = e.eigenvalues.map(|l| l.max(floor));
        let out = e.eigenvectors * Matrix6::from_diagonal(&clipped) * e.eigenvectors.transpose();
        (out + out.transpose()) * 0.5
    };
    let mut x = project(k0);
    if lipschitz.is_nan() || lipschitz <= 0.0 {
        return (x, 0);
    }
    let mut y = x;
    let mut t = 1.0f64;
    for it in 1..=MAX_ITERATIONS {
        let grad = s * y + y * s - p_sym;
        let x_new = project(&(y - grad / lipschitz));
        let step = x_new - x;
        let change = step.norm();
        let scale = x_new.norm().max(f64::MIN_POSITIVE);
        if (y - x_new).dot(&step) > 0.0 {
            // Gradient restart: the momentum points against the step; drop it and go on from x_new.
            y = x_new;
            t = 1.0;
        } else {
            let t_new = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
            y = x_new + step * ((t - 1.0) / t_new);
            t = t_new;
        }
        x = x_new;
        // The eigenvalue projection leaves rounding of ~1e-15 ‖K‖ per step: stop above that floor.
        if change <= 1e-12 * scale {
            return (x, it);
        }
    }
    (x, MAX_ITERATIONS)
}
