//! Small fixed-size helpers shared by the modules (allocation-free).

use crate::{HybridError, SINGULAR_COND};
use nalgebra::{Matrix3, Vector3};

/// The 1-norm (max column sum) of a 3×3 matrix.
pub(crate) fn norm1(m: &Matrix3<f64>) -> f64 {
    (0..3)
        .map(|c| m.column(c).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `M⁻¹` by nalgebra's LU with partial pivoting, then one Newton–Schulz step `X ← X (2I − M X)`. (nalgebra's
/// `try_inverse` uses the cofactor formula for 3×3, which is not backward stable: its residual `‖M X − I‖` can
/// grow like `cond²·ε` on badly scaled matrices, where LU stays near `cond·ε`.) Off the hot path: the
/// decomposition and contact construction.
pub(crate) fn inverse(m: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let x = m.lu().try_inverse()?;
    let two = Matrix3::identity() * 2.0;
    Some(x * (two - m * x))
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

/// A checked 3×3 solver for the hot paths: nalgebra's closed-form (cofactor) inverse `X` (cheap; LU beyond
/// cond 1e6) plus one step of iterative refinement per solve, `x = X b`, `x += X (b − M x)`, which restores
/// LU-level accuracy (see [`inverse`]) at the cost of two matrix-vector products.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Solver3 {
    m: Matrix3<f64>,
    x: Matrix3<f64>,
    cond: f64,
}

impl Solver3 {
    /// A solver if `M` is finite and `‖M‖₁ ‖X‖₁ ≤` [`SINGULAR_COND`], else [`HybridError::Singular`] naming
    /// `what` (or [`HybridError::NonFinite`]).
    pub(crate) fn new(m: &Matrix3<f64>, what: &'static str) -> Result<Self, HybridError> {
        // A sum is finite iff every term is (inf − inf and NaN propagate), and costs one pass.
        if !m.iter().sum::<f64>().is_finite() {
            return Err(HybridError::NonFinite { what });
        }
        let singular = HybridError::Singular {
            what,
            cond: f64::INFINITY,
        };
        let mut x = m.try_inverse().ok_or(singular.clone())?;
        let mut cond = norm1(m) * norm1(&x);
        // The cofactor inverse is accurate to about cond²·ε, so one refinement step contracts only while
        // cond²·ε ≪ 1: beyond cond = 1e6 switch to LU with partial pivoting (accurate to cond·ε).
        if cond > 1e6 && cond.is_finite() {
            x = m.lu().try_inverse().ok_or(singular.clone())?;
            cond = norm1(m) * norm1(&x);
        }
        if !cond.is_finite() {
            return Err(singular);
        }
        if cond > SINGULAR_COND {
            return Err(HybridError::Singular { what, cond });
        }
        Ok(Self { m: *m, x, cond })
    }

    /// `M⁻¹ b` with one refinement step.
    pub(crate) fn solve(&self, b: &Vector3<f64>) -> Vector3<f64> {
        let x = self.x * b;
        x + self.x * (b - self.m * x)
    }

    /// `M`.
    pub(crate) fn matrix(&self) -> &Matrix3<f64> {
        &self.m
    }

    /// `‖M‖₁ ‖M⁻¹‖₁`.
    pub(crate) fn cond(&self) -> f64 {
        self.cond
    }
}
