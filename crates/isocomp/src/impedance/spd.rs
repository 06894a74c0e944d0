//! Symmetric positive definite matrices: functions by eigen-decomposition and interpolation on the SPD
//! manifold, for stiffness schedules that stay positive definite and change smoothly.
//!
//! ```text
//! f(A) = V f(Λ) Vᵀ                          (A = V Λ Vᵀ, Λ > 0)
//! log-Euclidean     K(s) = exp((1 − s) log K₀ + s log K₁)                 (Arsigny et al. 2007)
//! affine-invariant  K(s) = K₀^½ (K₀^−½ K₁ K₀^−½)^s K₀^½                   (Pennec et al. 2006)
//! ```
//!
//! Both paths are SPD for every `s`, reach `K₀` at `s = 0` and `K₁` at `s = 1`, and interpolate the
//! determinant geometrically: `det K(s) = det(K₀)^(1−s) det(K₁)^s`. A linear blend `(1 − s) K₀ + s K₁` is SPD
//! too but swells the determinant (the "swelling effect"); the affine-invariant path is the geodesic of the
//! metric under which `K ↦ A K Aᵀ` (a change of frame) is an isometry.

use super::ImpedanceError;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, DimDiff, DimSub, SMatrix, SVector, SymmetricEigen, U1};

/// Relative asymmetry tolerated in an SPD input (`‖A − Aᵀ‖ / ‖A‖`).
pub const SPD_SYMMETRY_TOLERANCE: f64 = 1e-9;

/// How a stiffness schedule interpolates between two SPD matrices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SpdInterpolation {
    /// `exp((1 − s) log K₀ + s log K₁)` (Arsigny et al. 2007): cheap, commutes with inversion.
    LogEuclidean,
    /// `K₀^½ (K₀^−½ K₁ K₀^−½)^s K₀^½` (Pennec et al. 2006): the geodesic, invariant under congruence.
    AffineInvariant,
}

/// `V f(λ) Vᵀ` for a symmetric positive definite `a`, after checking it.
///
/// # Errors
/// [`ImpedanceError::NonFinite`], [`ImpedanceError::NotSymmetric`], [`ImpedanceError::NotPositiveDefinite`].
///
/// ```
/// use nalgebra::Matrix3;
/// use isocomp::impedance::spd_function;
/// let a = Matrix3::from_diagonal(&nalgebra::Vector3::new(4.0, 9.0, 16.0));
/// let r = spd_function(&a, "A", f64::sqrt)?;
/// assert!((r - Matrix3::from_diagonal(&nalgebra::Vector3::new(2.0, 3.0, 4.0))).norm() < 1e-12);
/// # Ok::<(), isocomp::impedance::ImpedanceError>(())
/// ```
pub fn spd_function<const D: usize>(
    a: &SMatrix<f64, D, D>,
    what: &'static str,
    f: impl Fn(f64) -> f64,
) -> Result<SMatrix<f64, D, D>, ImpedanceError>
where
    Const<D>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<D>, U1>>,
{
    let eig = check_spd(a, what)?;
    Ok(apply(&eig, f))
}

/// Checks `a` is finite, symmetric and positive definite; returns its eigen-decomposition.
pub(crate) fn check_spd<const D: usize>(
    a: &SMatrix<f64, D, D>,
    what: &'static str,
) -> Result<SymmetricEigen<f64, Const<D>>, ImpedanceError>
where
    Const<D>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<D>, U1>>,
{
    if !a.iter().all(|x| x.is_finite()) {
        return Err(ImpedanceError::NonFinite { what });
    }
    let norm = a.norm();
    let asymmetry = if norm > 0.0 {
        (a - a.transpose()).norm() / norm
    } else {
        0.0
    };
    if asymmetry > SPD_SYMMETRY_TOLERANCE {
        return Err(ImpedanceError::NotSymmetric { what, asymmetry });
    }
    let eig = SymmetricEigen::<f64, Const<D>>::new((a + a.transpose()) * 0.5);
    let min = eig.eigenvalues.min();
    if min.is_nan() || min <= 0.0 {
        return Err(ImpedanceError::NotPositiveDefinite {
            what,
            min_eigenvalue: min,
        });
    }
    Ok(eig)
}

/// `V f(λ) Vᵀ` (symmetrised against rounding).
pub(crate) fn apply<const D: usize>(
    eig: &SymmetricEigen<f64, Const<D>>,
    f: impl Fn(f64) -> f64,
) -> SMatrix<f64, D, D>
where
    Const<D>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<D>, U1>>,
{
    let d: SVector<f64, D> = eig.eigenvalues.map(f);
    let v = &eig.eigenvectors;
    let m = v * SMatrix::<f64, D, D>::from_diagonal(&d) * v.transpose();
    (m + m.transpose()) * 0.5
}

/// The SPD matrix a fraction `s ∈ [0, 1]` of the way from `k0` to `k1` along `method` (see the module docs).
///
/// # Errors
/// As [`spd_function`] for `k0`, `k1`; [`ImpedanceError::NonFinite`] for `s`; [`ImpedanceError::OutOfRange`]
/// unless `0 ≤ s ≤ 1`.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use isocomp::impedance::{spd_interpolate, SpdInterpolation};
/// let k0 = Matrix3::from_diagonal(&Vector3::new(100.0, 100.0, 100.0));
/// let k1 = Matrix3::from_diagonal(&Vector3::new(400.0, 100.0, 25.0));
/// for m in [SpdInterpolation::LogEuclidean, SpdInterpolation::AffineInvariant] {
///     let half = spd_interpolate(&k0, &k1, 0.5, m)?;
///     // The geometric mean, component-wise for commuting matrices: 200, 100, 50.
///     assert!((half - Matrix3::from_diagonal(&Vector3::new(200.0, 100.0, 50.0))).norm() < 1e-9);
/// }
/// # Ok::<(), isocomp::impedance::ImpedanceError>(())
/// ```
pub fn spd_interpolate<const D: usize>(
    k0: &SMatrix<f64, D, D>,
    k1: &SMatrix<f64, D, D>,
    s: f64,
    method: SpdInterpolation,
) -> Result<SMatrix<f64, D, D>, ImpedanceError>
where
    Const<D>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<D>, U1>>,
{
    if !s.is_finite() {
        return Err(ImpedanceError::NonFinite { what: "s" });
    }
    if !(0.0..=1.0).contains(&s) {
        return Err(ImpedanceError::OutOfRange {
            what: "s",
            value: s,
            min: 0.0,
            max: 1.0,
        });
    }
    let e0 = check_spd(k0, "K0")?;
    let e1 = check_spd(k1, "K1")?;
    let out = match method {
        SpdInterpolation::LogEuclidean => {
            let l = apply(&e0, f64::ln) * (1.0 - s) + apply(&e1, f64::ln) * s;
            apply(&SymmetricEigen::<f64, Const<D>>::new(l), f64::exp)
        }
        SpdInterpolation::AffineInvariant => {
            let half = apply(&e0, f64::sqrt);
            let inv_half = apply(&e0, |x| 1.0 / x.sqrt());
            let inner = inv_half * k1 * inv_half;
            let inner = (inner + inner.transpose()) * 0.5;
            let p = apply(&SymmetricEigen::<f64, Const<D>>::new(inner), |x| {
                x.max(0.0).powf(s)
            });
            let m = half * p * half;
            (m + m.transpose()) * 0.5
        }
    };
    if !out.iter().all(|x| x.is_finite()) {
        return Err(ImpedanceError::NonFinite {
            what: "interpolated stiffness (overflow)",
        });
    }
    Ok(out)
}
