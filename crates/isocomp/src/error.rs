//! The error type of the isotropic-compliance modules ([`crate::mapping`], [`crate::classify`],
//! [`crate::synthesis`]).

use crate::synthesis::IsotropyKind;
use screw_core::ScrewError;
use thiserror::Error;

/// Everything that can go wrong when mapping stiffness, classifying a compliance or synthesising a control
/// stiffness (Verotti et al. 2016 §4–10). None of these functions panics or returns NaN on user input: each refusal is
/// one of these values.
///
/// ```
/// use isocomp::IsotropyError;
/// let e = IsotropyError::SingularPosture { cond: 1e9, max_cond: 1e4 };
/// assert_eq!(e.to_string(), "posture too close to a singularity: cond(J) = 1.000e9 > 1.000e4");
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum IsotropyError {
    /// An input had the wrong size.
    #[error("{what}: expected size {expected}, found {found}")]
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
    /// A quantity that must be strictly positive (a joint stiffness, `c_d`, `c_r`, a tolerance) was not.
    #[error("{what} must be positive, found {value}")]
    NonPositive {
        /// Which input.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A full passive joint stiffness matrix was not symmetric positive definite.
    #[error("{what} is not symmetric positive definite")]
    NotPositiveDefinite {
        /// Which input.
        what: &'static str,
    },
    /// Isotropic compliance in SE(3) needs at least six joints (a 6×n Jacobian of rank 6).
    #[error("isotropic compliance in SE(3) needs n >= 6 joints, the arm has {n}")]
    TooFewJoints {
        /// The number of joints of the arm.
        n: usize,
    },
    /// The posture is singular or too close to a singularity (Verotti et al. 2016 §10.1): `cond(J) > max_cond`.
    #[error("posture too close to a singularity: cond(J) = {cond:.3e} > {max_cond:.3e}")]
    SingularPosture {
        /// The 2-norm condition number of the Jacobian (`∞` when rank-deficient).
        cond: f64,
        /// The configured threshold ([`crate::synthesis::SynthesisParams::max_cond`]).
        max_cond: f64,
    },
    /// A matrix that must be inverted is singular or numerically so (condition number above the threshold).
    #[error("{what} is singular: cond = {cond:.3e}")]
    Singular {
        /// Which matrix (e.g. `"C_c = C_target - C_p"` in the serial arrangement).
        what: &'static str,
        /// Its 2-norm condition number (`∞` when exactly singular).
        cond: f64,
    },
    /// A screw kind needs the task wrench, and none was given.
    #[error("isotropy kind {kind:?} needs a task wrench")]
    MissingTaskWrench {
        /// The requested kind.
        kind: IsotropyKind,
    },
    /// The task wrench of a screw kind is zero.
    #[error("the task wrench is zero")]
    ZeroWrench,
    /// The task wrench of a screw kind is a pure couple (`f = 0`): it has no axis to be parallel to.
    #[error("the task wrench is a pure couple (f = 0): no wrench axis")]
    PureCouple,
    /// The task wrench of a screw kind has (numerically) zero pitch: eq. 43 `λ ν = c_d / c_r` has no solution.
    #[error("the task wrench has zero pitch (|lambda| = {pitch:.3e} <= {tol:.3e} m)")]
    ZeroPitch {
        /// The pitch `λ` of the task wrench, metres.
        pitch: f64,
        /// The threshold ([`crate::synthesis::SynthesisParams::pitch_tol`]).
        tol: f64,
    },
    /// The twist-axis offset `r` of the screw kind is not perpendicular to the task force.
    #[error(
        "twist-axis offset r is not perpendicular to the force: component along f = {along:.3e} m"
    )]
    OffsetNotPerpendicular {
        /// `r · f̂`, metres.
        along: f64,
    },
    /// Screw-B needs the task wrench axis through the tool point P (`p = 0`).
    #[error("screw-B needs the wrench axis through the tool point: distance {distance:.3e} m")]
    AxisNotThroughPoint {
        /// Distance from P to the wrench axis, metres.
        distance: f64,
    },
    /// The kinematics of the arm failed (other than a size or finiteness problem, which map to the variants
    /// above).
    #[error("kinematics: {0}")]
    Kinematics(ScrewError),
}

impl From<ScrewError> for IsotropyError {
    fn from(e: ScrewError) -> Self {
        match e {
            ScrewError::DimensionMismatch {
                what,
                expected,
                found,
            } => Self::DimensionMismatch {
                what,
                expected,
                found,
            },
            ScrewError::NonFinite { what } => Self::NonFinite { what },
            other => Self::Kinematics(other),
        }
    }
}
