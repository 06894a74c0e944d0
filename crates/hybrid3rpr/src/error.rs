//! The error type of `hybrid3rpr`.

use thiserror::Error;

/// Everything that can go wrong in `hybrid3rpr`.
///
/// Every fallible public function returns `Result<_, HybridError>`; none panics on user input and none returns
/// a silent NaN. Degenerate geometry (a singular leg-line matrix, a non-invertible rigidity, a requested increment
/// outside the contact's spaces) is one of these values.
///
/// ```
/// use hybrid3rpr::{HybridError, Wrist3RPR};
/// use nalgebra::Vector2;
/// let p = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)];
/// let err = Wrist3RPR::new(p, p, [1.0, -2.0, 1.0], [1.0; 3]).unwrap_err();
/// assert!(matches!(err, HybridError::InvalidParameter { what: "spring constant k", .. }));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum HybridError {
    /// An input contained NaN or an infinity.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A parameter is out of its admissible range (a non-positive spring constant or leg length, a negative rest
    /// length, a gain outside `(0, 1]`).
    #[error("{what} has inadmissible value {value}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// An input had the wrong length.
    #[error("{what}: expected length {expected}, found {found}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A leg has zero length (platform point on its base pivot): its line, and `ρ = l₀/l`, are undefined.
    #[error("leg {leg} has zero length")]
    DegenerateLeg {
        /// The leg index, 0-based.
        leg: usize,
    },
    /// A matrix that must be inverted is singular or too ill-conditioned: the 1-norm condition number `cond`
    /// exceeds [`crate::SINGULAR_COND`] (`f64::INFINITY` when exactly singular).
    #[error("{what} is singular (condition number {cond:e})")]
    Singular {
        /// Which matrix (`"leg-line matrix j"`, `"rigidity K"`, `"arm Jacobian J"`, …).
        what: &'static str,
        /// Its 1-norm condition number.
        cond: f64,
    },
    /// A requested increment does not lie in the space the contact allows (`δŵ_a ∉ W` or `δD_E ∉ T`).
    /// `residual` is the norm of the part outside, relative to the norm of the increment.
    #[error("{what} is outside the contact's controllable space (relative residual {residual:e})")]
    OutsideSubspace {
        /// Which increment.
        what: &'static str,
        /// Relative norm of the uncontrollable part.
        residual: f64,
    },
    /// A basis given for a contact model is rank deficient, or the bases are not reciprocal.
    #[error("invalid contact model: {reason}")]
    InvalidContact {
        /// What is wrong.
        reason: &'static str,
    },
    /// The direct kinematics has a continuum of solutions (architecturally singular wrist or leg lengths on a
    /// self-motion): no finite list of assembly modes exists.
    #[error("the direct kinematics has a continuum of solutions")]
    ContinuumOfSolutions,
    /// The given leg lengths cannot be assembled (no real assembly mode).
    #[error("no assembly mode reproduces the leg lengths")]
    NoAssembly,
    /// An iterative solve did not converge.
    #[error("{what} did not converge in {iterations} iterations")]
    NoConvergence {
        /// Which solve.
        what: &'static str,
        /// Iterations performed.
        iterations: usize,
    },
    /// The unilateral contact was lost: the ground would have to pull on the workpiece.
    #[error("contact lost: normal reaction {normal_force} N is not positive")]
    ContactLost {
        /// The normal reaction the equilibrium would need (≤ 0).
        normal_force: f64,
    },
    /// The 3R arm cannot reach a requested end pose.
    #[error("the arm cannot reach the requested pose")]
    Unreachable,
}
