//! Tall dense linear least squares `min ‖A x − b‖₂` (10³–10⁶ rows, a few to a few tens of columns): the
//! regression of every identification in [`crate::identify`].
//!
//! One factorisation serves the solution, the residual and the covariance: the QR decomposition of the
//! augmented matrix `[A S⁻¹ | b] = Q [[R, c], [0, ρ]]` (`S` scales the columns of `A` to unit norm), so
//! `x = S⁻¹ R⁻¹ c`, `‖A x − b‖ = |ρ|` and `(AᵀA)⁻¹ = S⁻¹ R⁻¹ R⁻ᵀ S⁻¹`, without ever forming `Q`. The
//! singular values of the small triangle `R` give the numerical rank and the condition number; at full rank
//! `x` is the back substitution `R y = c` (backward stable: for exact data the error is about
//! `eps · cond`, not `eps · cond²`), and only dependent columns go through the singular vectors of `R` for
//! the minimum-norm solution.
//!
//! QR rather than the normal equations: `AᵀA` squares the condition number, and the regressions here mix
//! metres with radians and joints that the data load very unequally (condition numbers of 10³–10⁴ are
//! common), so the normal equations would lose 6–8 digits where QR loses 3–4; the project's own checks ask
//! for exact data to give the exact stiffness to 1e-9. QR costs about twice the flops of forming `AᵀA`,
//! which the bench `cargo bench -p isocomp --bench identify` measures ([`Backend::NormalEquations`] is kept
//! for that comparison). The QR is nalgebra's; with the cargo feature `faer` it is faer's blocked Householder
//! QR (off by default: on these few-column regressions nalgebra's measured 1.6–3× faster).

use super::IdentifyError;
use nalgebra::{DMatrix, DVector};

/// Which factorisation [`least_squares_with`] uses (they agree to rounding on well-conditioned problems).
///
/// ```
/// use isocomp::identify::Backend;
/// assert_eq!(Backend::default(), if cfg!(feature = "faer") { Backend::Faer } else { Backend::NalgebraQr });
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// faer's blocked Householder QR (cargo feature `faer`; the default backend when that feature is on).
    #[cfg(feature = "faer")]
    #[default]
    Faer,
    /// nalgebra's Householder QR.
    #[cfg_attr(not(feature = "faer"), default)]
    NalgebraQr,
    /// Normal equations `AᵀA` with a Cholesky factorisation (squares the condition number; falls back to
    /// [`Backend::NalgebraQr`] when `AᵀA` is not numerically positive definite).
    NormalEquations,
}

/// Relative singular-value threshold below which a direction of the (column-scaled) regression counts as
/// not determined by the data.
pub const RANK_TOLERANCE: f64 = 1e-10;

/// The solution of [`least_squares`]: `x`, the residual, and what is needed for standard errors.
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use isocomp::identify::least_squares;
/// let a = DMatrix::from_row_slice(3, 1, &[1.0, 1.0, 1.0]);
/// let ls = least_squares(&a, &DVector::from_vec(vec![1.0, 2.0, 3.0])).unwrap();
/// assert!((ls.x[0] - 2.0).abs() < 1e-14 && (ls.residual_norm - 2f64.sqrt()).abs() < 1e-14);
/// assert_eq!(ls.rank, 1);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LeastSquares {
    /// The minimiser (minimum-norm among the column-scaled minimisers when the rank is deficient).
    pub x: DVector<f64>,
    /// `‖A x − b‖₂`.
    pub residual_norm: f64,
    /// Numerical rank of the column-scaled `A` (singular values above [`RANK_TOLERANCE`]` · σ_max`).
    pub rank: usize,
    /// 2-norm condition number of the column-scaled `A` (infinite when a column is zero or rank-deficient).
    pub cond: f64,
    /// The pseudo-inverse of `AᵀA` (its inverse at full rank): multiplied by the residual variance it is the
    /// covariance of `x`. Entries along undetermined directions are infinite.
    pub normal_inverse: DMatrix<f64>,
}

/// [`least_squares_with`] on the default [`Backend`].
///
/// # Errors
/// As [`least_squares_with`].
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// // The line y = 1 + 2 t through three exact points.
/// let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0]);
/// let ls = isocomp::identify::least_squares(&a, &DVector::from_vec(vec![1.0, 3.0, 5.0])).unwrap();
/// assert!((ls.x[0] - 1.0).abs() < 1e-13 && (ls.x[1] - 2.0).abs() < 1e-13);
/// ```
pub fn least_squares(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<LeastSquares, IdentifyError> {
    least_squares_with(a, b, Backend::default())
}

/// `min ‖A x − b‖₂` by the factorisation `backend`: the QR of the column-scaled `[A S⁻¹ | b]`, then at full rank
/// the back substitution `R y = c`, `x = S⁻¹ y` (dependent columns: the minimum-norm solution from the SVD of `R`).
///
/// # Errors
/// [`IdentifyError::DimensionMismatch`] when `b` has not one entry per row of `A`,
/// [`IdentifyError::TooFewMeasurements`] when `A` has fewer rows than columns or no columns,
/// [`IdentifyError::NonFinite`] for NaN/inf in `A` or `b`.
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use isocomp::identify::{least_squares_with, Backend};
/// let a = DMatrix::from_fn(50, 3, |i, j| ((i * (j + 2)) as f64).sin());
/// let b = DVector::from_fn(50, |i, _| (i as f64).cos());
/// let qr = least_squares_with(&a, &b, Backend::NalgebraQr).unwrap();
/// let ne = least_squares_with(&a, &b, Backend::NormalEquations).unwrap();
/// assert!((qr.x - ne.x).norm() < 1e-9);
/// ```
pub fn least_squares_with(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    backend: Backend,
) -> Result<LeastSquares, IdentifyError> {
    let (rows, p) = a.shape();
    if b.len() != rows {
        return Err(IdentifyError::DimensionMismatch {
            what: "right-hand side rows",
            expected: rows,
            found: b.len(),
        });
    }
    if p == 0 || rows < p {
        return Err(IdentifyError::TooFewMeasurements {
            needed: p.max(1),
            found: rows,
        });
    }
    if !a.iter().chain(b.iter()).all(|x| x.is_finite()) {
        return Err(IdentifyError::NonFinite {
            what: "least-squares system",
        });
    }
    // Column scaling: the rank and condition number then do not depend on the units of the unknowns.
    // A column below RANK_TOLERANCE of the largest is numerically zero (e.g. a joint whose torque the loads
    // never reach, which rounding leaves at 1e-17 rather than 0): it is not scaled up to unit norm.
    let norms: Vec<f64> = a.column_iter().map(|c| c.norm()).collect();
    let largest = norms.iter().fold(0.0f64, |m, x| m.max(*x));
    let scale: Vec<f64> = norms
        .iter()
        .map(|n| {
            if *n > RANK_TOLERANCE * largest {
                1.0 / n
            } else {
                0.0
            }
        })
        .collect();
    let mut aug = Vec::with_capacity(rows * (p + 1));
    for (j, col) in a.column_iter().enumerate() {
        aug.extend(col.iter().map(|x| x * scale[j]));
    }
    aug.extend(b.iter().copied());
    let r_aug = triangle(aug, rows, p + 1, backend);
    Ok(finish(&r_aug, p, &scale))
}

/// The upper triangle `(p + 1) × (p + 1)` of the QR decomposition of the column-major `rows × cols` matrix.
fn triangle(aug: Vec<f64>, rows: usize, cols: usize, backend: Backend) -> DMatrix<f64> {
    match backend {
        #[cfg(feature = "faer")]
        Backend::Faer => {
            let m = faer::MatRef::from_column_major_slice(&aug, rows, cols);
            let qr = m.qr();
            let r = qr.thin_R();
            upper(cols, r.nrows(), |i, j| r[(i, j)])
        }
        Backend::NalgebraQr => {
            let m = DMatrix::from_vec(rows, cols, aug);
            let r = m.qr().r();
            upper(cols, r.nrows(), |i, j| r[(i, j)])
        }
        Backend::NormalEquations => {
            let m = DMatrix::from_vec(rows, cols, aug);
            let gram = m.tr_mul(&m);
            match gram.cholesky() {
                Some(ch) => ch.l().transpose(),
                None => {
                    let r = m.qr().r();
                    upper(cols, r.nrows(), |i, j| r[(i, j)])
                }
            }
        }
    }
}

/// The `cols × cols` upper triangle of a factor with `rows` rows (fewer than `cols` when there are exactly as
/// many equations as unknowns: the missing rows are zero).
fn upper(cols: usize, rows: usize, r: impl Fn(usize, usize) -> f64) -> DMatrix<f64> {
    DMatrix::from_fn(
        cols,
        cols,
        |i, j| if i <= j && i < rows { r(i, j) } else { 0.0 },
    )
}

/// Solution, residual, rank and `(AᵀA)⁺` from the augmented triangle `[[R, c], [0, ρ]]`.
///
/// The singular values of `R` (those of the column-scaled `A`) give the rank and the condition number. At
/// full rank the solution is the back substitution `R x = c` and `(RᵀR)⁻¹ = R⁻¹ R⁻ᵀ`: backward stable, so
/// for consistent data the forward error is about `eps · cond` (Higham 2002, ch. 20). Only a rank-deficient
/// `R` goes through its singular vectors (`x = V Σ⁺ Uᵀ c`, the minimum-norm minimiser): nalgebra's SVD
/// reconstructs some well-conditioned triangles only to 1e-10 relative (`‖U Σ Vᵀ − R‖`, measured on the
/// Cartesian regressions of [`crate::identify::fit_stiffness`], condition number 2), which a solve through
/// it would pass on to `x` as errors of 1e-9 to 1e-7 where the back substitution gives 1e-16.
fn finish(r_aug: &DMatrix<f64>, p: usize, scale: &[f64]) -> LeastSquares {
    let r = r_aug.view((0, 0), (p, p)).into_owned();
    let c = r_aug.view((0, p), (p, 1)).column(0).into_owned();
    let residual_norm = r_aug[(p, p)].abs();
    let s = r.singular_values();
    let s_max = s.iter().fold(0.0f64, |m, x| m.max(*x));
    let s_min = s.iter().fold(f64::INFINITY, |m, x| m.min(*x));
    let cutoff = RANK_TOLERANCE * s_max;
    let rank = s.iter().filter(|x| **x > cutoff && **x > 0.0).count();
    let full = rank == p && s_min > 0.0;
    let cond = if full { s_max / s_min } else { f64::INFINITY };
    let solved = if full {
        r.solve_upper_triangular(&c).and_then(|x| {
            r.solve_upper_triangular(&DMatrix::identity(p, p))
                .map(|r_inv| (x, &r_inv * r_inv.transpose()))
        })
    } else {
        None
    };
    let (mut x, mut normal_inverse) = match solved {
        Some(pair) => pair,
        None => minimum_norm(&r, &c),
    };
    for i in 0..p {
        x[i] *= scale[i];
        if scale[i] == 0.0 {
            normal_inverse[(i, i)] = f64::INFINITY;
        }
        for j in 0..p {
            let v = normal_inverse[(i, j)];
            if v.is_finite() {
                normal_inverse[(i, j)] = v * scale[i] * scale[j];
            }
        }
    }
    LeastSquares {
        x,
        residual_norm,
        rank,
        cond,
        normal_inverse,
    }
}

/// The minimum-norm minimiser of `‖R x − c‖` and `(RᵀR)⁺` through the SVD of a rank-deficient `R`:
/// `x = V Σ⁺ Uᵀ c`, `(RᵀR)⁺ = V Σ⁺² Vᵀ`, with infinite variance for every unknown that has a component along
/// an undetermined direction.
fn minimum_norm(r: &DMatrix<f64>, c: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let p = r.ncols();
    let svd = r.clone().svd(true, true);
    let (u, v_t) = (
        svd.u
            .as_ref()
            .map_or_else(|| DMatrix::zeros(p, p), |u| u.clone()),
        svd.v_t
            .as_ref()
            .map_or_else(|| DMatrix::zeros(p, p), |v| v.clone()),
    );
    let s = &svd.singular_values;
    let s_max = s.iter().fold(0.0f64, |m, x| m.max(*x));
    let cutoff = RANK_TOLERANCE * s_max;
    let keep: Vec<bool> = s.iter().map(|x| *x > cutoff && *x > 0.0).collect();
    let utc = u.tr_mul(c);
    let mut x = DVector::zeros(p);
    let mut normal_inverse = DMatrix::zeros(p, p);
    for (k, kept) in keep.iter().enumerate() {
        let vk = v_t.row(k).transpose();
        if *kept {
            x += &vk * (utc[k] / s[k]);
            normal_inverse += &vk * vk.transpose() / (s[k] * s[k]);
        }
    }
    for (k, kept) in keep.iter().enumerate() {
        if !kept {
            for (i, component) in v_t.row(k).iter().enumerate() {
                if component.abs() > 1e-8 {
                    normal_inverse[(i, i)] = f64::INFINITY;
                }
            }
        }
    }
    (x, normal_inverse)
}
