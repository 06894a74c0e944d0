//! Small fixed-size helpers shared by the modules (allocation-free).

use crate::{HybridError, SINGULAR_COND};
use nalgebra::Matrix3;

/// The 1-norm (max column sum) of a 3×3 matrix.
pub(crate) fn norm1(m: &Matrix3<f64>) -> f64 {
    (0..3)
        .map(|c| m.column(c).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `M⁻¹` by LU with partial pivoting. nalgebra's `try_inverse` uses the cofactor formula for 3×3 matrices,
/// whose residual `‖M M⁻¹ − I‖` grows like `cond²·ε` (observed 2e-9 at cond 4e5, against 6e-13 for LU).
pub(crate) fn inverse(m: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    m.lu().try_inverse()
}

/// The 1-norm condition number `‖M‖₁ ‖M⁻¹‖₁`; infinite if `M` is not invertible or not finite.
pub(crate) fn cond1(m: &Matrix3<f64>) -> f64 {
    match inverse(m) {
        Some(inv) if inv.iter().all(|v| v.is_finite()) => norm1(m) * norm1(&inv),
        _ => f64::INFINITY,
    }
}

/// `M⁻¹` if `M` is finite and its condition number is at most [`SINGULAR_COND`], else
/// [`HybridError::Singular`] naming `what`.
pub(crate) fn checked_inverse(
    m: &Matrix3<f64>,
    what: &'static str,
) -> Result<Matrix3<f64>, HybridError> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(HybridError::NonFinite { what });
    }
    match inverse(m) {
        Some(inv) if inv.iter().all(|v| v.is_finite()) => {
            let cond = norm1(m) * norm1(&inv);
            if cond > SINGULAR_COND {
                Err(HybridError::Singular { what, cond })
            } else {
                Ok(inv)
            }
        }
        _ => Err(HybridError::Singular {
            what,
            cond: f64::INFINITY,
        }),
    }
}
