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
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod chain;
mod error;
pub mod planar;
pub mod screw;
pub mod spatial;
#[cfg(feature = "proptest-support")]
pub mod strategies;
mod urdf;

pub use chain::{DhOptions, Joint, JointKind, SerialChain};
pub use error::ScrewError;
pub use screw::{reciprocal_product, Line, Screw};
pub use spatial::{
    adjoint, adjoint_dual, skew, twist_shift, wrench_shift, Compliance, Stiffness, Twist, Wrench,
    ANGULAR, LINEAR,
};

/// Re-export of the `nalgebra` version this crate's API uses.
pub use nalgebra;
