//! The errors of [`crate::identify`].

use crate::equilibrium::EquilibriumError;
use screw_core::ScrewError;
use thiserror::Error;

/// Everything that can go wrong in [`fit_stiffness`](super::fit_stiffness),
/// [`identify_joint_stiffness`](super::identify_joint_stiffness), [`design_postures`](super::design_postures)
/// and [`least_squares`](super::least_squares).
///
/// ```
/// use nalgebra::{DMatrix, Point3};
/// use isocomp::identify::{fit_stiffness, IdentifyError};
/// let d = DMatrix::<f64>::zeros(3, 6);
/// let w = DMatrix::<f64>::zeros(4, 6);
/// let err = fit_stiffness(&d, &w, Point3::origin()).unwrap_err();
/// assert_eq!(err, IdentifyError::DimensionMismatch { what: "W rows", expected: 3, found: 4 });
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// An input had the wrong size.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// An input contained NaN or an infinity.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A parameter is out of its range.
    #[error("parameter {what} is invalid: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// What is required of it.
        reason: &'static str,
    },
    /// Fewer equations than unknowns, or no nonzero measurement at all.
    #[error("too few measurements: {needed} equations needed, {found} given")]
    TooFewMeasurements {
        /// Equations (scalar rows) the fit needs at least.
        needed: usize,
        /// Nonzero rows given.
        found: usize,
    },
    /// The data do not determine every joint compliance: the regression `δx = Σ c_j (J_j J_jᵀ w)` has a null
    /// direction (for example a joint that no measurement loads, or two joints whose columns stay parallel).
    #[error("joint compliances not identifiable: regression rank {rank} < {needed} (condition number {cond:e})")]
    NotIdentifiable {
        /// The numerical rank of the regression matrix.
        rank: usize,
        /// The number of joints.
        needed: usize,
        /// Its 2-norm condition number (after column scaling; may be infinite).
        cond: f64,
    },
    /// The least-squares joint compliance `c_j = 1/k_j` came out ≤ 0: the data contradict a passive spring at
    /// that joint (wrong sign of the loads or deflections, or deflections far below the noise).
    #[error("joint {joint}: fitted compliance {compliance:e} is not positive (data inconsistent with a spring)")]
    NonPositiveCompliance {
        /// The joint (0-based).
        joint: usize,
        /// The fitted compliance.
        compliance: f64,
    },
    /// The iteratively reweighted or Gauss–Newton fit did not settle within its iteration budget.
    #[error("no convergence after {iterations} iterations (last relative step {step:e})")]
    NoConvergence {
        /// Iterations performed.
        iterations: usize,
        /// The last relative change of the parameters.
        step: f64,
    },
    /// The equilibrium model of a loaded measurement failed (`loaded = true`).
    #[error("measurement {measurement}: {source}")]
    Equilibrium {
        /// The measurement (row) whose equilibrium failed.
        measurement: usize,
        /// Why.
        source: EquilibriumError,
    },
    /// Forward kinematics or the Jacobian failed.
    #[error(transparent)]
    Chain(#[from] ScrewError),
}

/// `Ok` when a size is as required, else [`IdentifyError::DimensionMismatch`].
pub(crate) fn check_dim(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), IdentifyError> {
    if expected == found {
        Ok(())
    } else {
        Err(IdentifyError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}
