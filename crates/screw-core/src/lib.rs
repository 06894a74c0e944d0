//! # screw-core
//!
//! SE(3) and planar screws for robot kinetostatics: twists and wrenches that know their reference point,
//! their screw decomposition (axis, pitch, magnitude), changes of reference point and frame, serial chains
//! (standard/modified DH, URDF) with forward kinematics and geometric Jacobians.
//!
//! ## The one convention
//! Spatial vectors are **linear-first**: a twist is `[δp; δθ]`, a wrench `[f; m]` (see [`spatial`]); the
//! constants [`LINEAR`] and [`ANGULAR`] name the two halves. Stiffness maps twist → wrench, compliance the
//! reverse, each referred to a point ([`Stiffness`], [`Compliance`]). Other orderings are converted at the edges.
//!
//! ```
//! use nalgebra::{Point3, Vector3};
//! use screw_core::{SerialChain, Wrench};
//! let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
//! let j = arm.jacobian(&[0.2, 0.4], &Point3::origin()).unwrap();
//! // Joint torques balancing a tip force: τ = Jᵀ w.
//! let w = Wrench::new(Vector3::x(), Vector3::zeros(), Point3::origin());
//! let tau = j.transpose() * w.to_vector();
//! assert_eq!(tau.len(), 2);
//! ```
//!
//! ## Modules
//! - [`spatial`]: [`Twist`], [`Wrench`], [`Stiffness`], [`Compliance`] with their reference points; changes of
//!   point ([`Twist::at`], [`twist_shift`], [`wrench_shift`]) and of frame ([`Twist::expressed_in`],
//!   [`adjoint`], [`adjoint_dual`]).
//! - [`screw`]: screw decomposition ([`Wrench::screw`], [`Twist::screw`]) into axis [`Line`], pitch and
//!   magnitude, with pure couples / translations and zero as values; [`reciprocal_product`].
//! - [`chain`]: [`SerialChain`] from standard/modified DH or URDF ([`SerialChain::from_urdf_str`]); forward
//!   kinematics, Jacobians at any tool point (allocation-free [`SerialChain::jacobian_into`]), body Jacobian.
//! - [`hessian`]: the kinematic Hessian `∂J_i/∂q_j` ([`SerialChain::jacobian_hessian`], allocation-free
//!   [`SerialChain::jacobian_hessian_into`], [`hessian_column`]).
//! - [`lanes`]: SIMD lanes across postures ([`lanes::Lanes`], [`lanes::F64x4`]), a lane-wise `sin_cos`, and the
//!   run-time choice of the widest lanes ([`lanes::with_widest_lanes`]).
//! - [`names`]: the names of the public enums as users write them (`FromStr`, `Display`).
//! - [`lie`]: the exponential and logarithm of SO(3), SE(3) and SE(2), linear-first twists.
//! - [`planar`]: the planar twists, wrenches, lines and frame changes of the 3-RPR wrist (hybrid force/position
//!   control course module, §5).
//! - joint limits: [`JointLimits`], [`SerialChain::limits`], [`SerialChain::with_limits`] and
//!   [`SerialChain::sample_within_limits`] (postures drawn inside the limits).
//! - `strategies` (feature `proptest-support`): proptest strategies for downstream property tests.
//!
//! Every fallible function returns [`ScrewError`]; no public function panics on user input.
// Library code neither unwraps nor expects: a failure is a typed error, and an invariant that cannot fail says
// why in an `allow` with its reason. Tests may unwrap.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod chain;
mod error;
pub mod hessian;
pub mod lanes;
pub mod lie;
mod limits;
pub mod names;
pub mod newton;
pub mod planar;
pub mod screw;
pub mod spatial;
#[cfg(feature = "proptest-support")]
pub mod strategies;
mod urdf;

pub use chain::{DhOptions, Joint, JointKind, SerialChain};
pub use error::{NumberProblem, ScrewError};
pub use hessian::{hessian_column, hessian_from_jacobian_into};
pub use limits::JointLimits;
pub use screw::{reciprocal_product, Line, Screw};
pub use spatial::{
    adjoint, adjoint_dual, skew, twist_shift, wrench_shift, Compliance, Stiffness, Twist, Wrench,
    ANGULAR, LINEAR,
};

/// Re-export of the `nalgebra` version this crate's API uses.
pub use nalgebra;
