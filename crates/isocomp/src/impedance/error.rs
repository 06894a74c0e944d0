//! The error type of [`crate::impedance`].

use screw_core::ScrewError;
use thiserror::Error;

/// Everything that can go wrong in the spatial impedance controller.
///
/// Every fallible function of [`crate::impedance`] returns `Result<_, ImpedanceError>`; none panics and none
/// returns NaN on user input. Degenerate parameters (a zero stiffness, two equal co-stiffnesses, a stiffness
/// without a centre of compliance) are reported here with the offending values.
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// use isocomp::impedance::{ImpedanceError, SpatialCompliance};
/// let err = SpatialCompliance::new(Rotation3::identity(), Vector3::new(100.0, -1.0, 100.0), Vector3::new(3.0, 2.0, 1.0))
///     .unwrap_err();
/// assert_eq!(err, ImpedanceError::NonPositive { what: "gamma_t", index: 1, value: -1.0 });
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ImpedanceError {
    /// An input contained NaN or an infinity.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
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
    /// A parameter that must be strictly positive (a translational stiffness or damping coefficient, the
    /// force-feedback scale γ) was not.
    #[error("{what}[{index}] = {value} must be strictly positive")]
    NonPositive {
        /// Which parameter.
        what: &'static str,
        /// The component (0 for a scalar).
        index: usize,
        /// The value given.
        value: f64,
    },
    /// An orientational co-stiffness / co-damping coefficient was negative.
    #[error("{what}[{index}] = {value} must be non-negative")]
    Negative {
        /// Which parameter.
        what: &'static str,
        /// The component.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// Fewer than two orientational co-stiffnesses (co-dampings) are positive, so some effective rotational
    /// stiffness `λ_j + λ_k` is zero (Claims 2 and 4 need at least two positive).
    #[error("{what}: {positive} of 3 components are positive, at least 2 are needed")]
    TooFewPositive {
        /// Which parameter.
        what: &'static str,
        /// How many components are strictly positive.
        positive: usize,
    },
    /// Two orientational co-stiffnesses are equal, so the potential is not a Morse function: its critical
    /// points are not isolated (Claim 2 and eq. 51). `H_v` is still the global minimum.
    #[error(
        "lambda_o[{i}] = lambda_o[{j}] = {value}: co-stiffnesses must be distinct for Claim 2"
    )]
    RepeatedCoStiffness {
        /// First index.
        i: usize,
        /// Second index.
        j: usize,
        /// The common value.
        value: f64,
    },
    /// A matrix that must be a rotation (or a homogeneous pose) is not one, within tolerance.
    #[error("{what} is not a proper rotation / rigid pose (deviation {deviation:e})")]
    NotRigid {
        /// Which input.
        what: &'static str,
        /// The largest deviation found (`‖RᵀR − I‖`, `|det R − 1|` or the bottom row).
        deviation: f64,
    },
    /// A matrix that must be symmetric is not, within tolerance.
    #[error("{what} is not symmetric (relative asymmetry {asymmetry:e})")]
    NotSymmetric {
        /// Which input.
        what: &'static str,
        /// `‖K − Kᵀ‖ / ‖K‖`.
        asymmetry: f64,
    },
    /// A matrix that must be positive definite is not.
    #[error("{what} is not positive definite (smallest eigenvalue {min_eigenvalue})")]
    NotPositiveDefinite {
        /// Which input.
        what: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// The centre of compliance is not unique: `tr(K_t)` is (numerically) an eigenvalue of the translational
    /// block `K_t`, so `tr(K_t) I − K_t` is singular (§VI).
    #[error(
        "no unique centre of compliance: tr(K_t) = {trace} is an eigenvalue ({eigenvalue}) of K_t"
    )]
    NoUniqueCentre {
        /// `tr(K_t)`.
        trace: f64,
        /// The eigenvalue of `K_t` closest to the trace.
        eigenvalue: f64,
    },
    /// A matrix that must be inverted is singular or too ill-conditioned.
    #[error("{what} is singular (condition number {cond:e})")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Its condition number (infinite if exactly singular).
        cond: f64,
    },
    /// A scalar parameter lies outside its admissible interval.
    #[error("{what} = {value} must lie in [{min}, {max}]")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The smallest admissible value.
        min: f64,
        /// The largest admissible value.
        max: f64,
    },
    /// Inertia-aware damping was configured but no joint-space inertia `M(q)` was passed to the tick.
    #[error("{what} needs the joint-space inertia M(q)")]
    InertiaRequired {
        /// What needed it.
        what: &'static str,
    },
    /// The serial-chain computation (forward kinematics, Jacobian) rejected its input.
    #[error("kinematics: {0}")]
    Kinematics(#[from] ScrewError),
}
