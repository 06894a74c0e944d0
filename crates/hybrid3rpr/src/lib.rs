//! # hybrid3rpr
//!
//! The planar 3-RPR compliant wrist and hybrid force/position control (Module 5), on top of
//! [`screw_core::planar`]. Planar twists `[δr_ox, δr_oy, δφ]`, wrenches `[f_x, f_y, m_O]`.
//!
//! - [`Wrist3RPR`]: spring geometry, inverse kinematics, leg lines, wrench `ŵ = Σ k_i (l_i − l_0i) ŝ_i`
//!   (eq. 5.6), rigidity `K = j k jᵀ + B k(1−ρ) Cᵀ` (eq. 5.7–5.8), forward kinematics (all assembly modes, and a
//!   Newton tracker), the wrench a sensorized wrist reports.
//! - [`PlanarPose`]: poses `(x, y, φ)`, frame changes `E`, `e`, `K'' = Eᵀ K E` (§5.4).
//! - [`ContactModel`]: Table 1's twists of freedom `T` and wrenches of constraint `W`, placed at any contact point
//!   and normal, the anchored case, custom models; the split of any increment into its controllable part.
//! - [`HybridController`]: the hybrid step `δD_G = −K⁻¹ δŵ_a + δD_E` (eq. 5.13, Table 2) and its unique
//!   decomposition; [`Arm3R`]: the planar 3R arm with `δψ = J⁻¹ δD_G` (eq. 5.14).
//! - [`closed_loop`]: the closed loop in a quasi-static world (arm, wrist, workpiece, ground contact): sensor → step →
//!   arm → equilibrium, per cycle; [`closed_loop::press_and_slide`] is Module 5's scenario for each contact model.
//!
//! ```
//! use hybrid3rpr::{PlanarPose, Wrist3RPR};
//! let wrist = Wrist3RPR::example();
//! let pose = PlanarPose::new(0.0, -0.11, 0.02); // pushed 1 cm towards the base
//! let w = wrist.wrench(&pose).unwrap();
//! let k = wrist.rigidity(&pose).unwrap();
//! // δŵ = K δD for a small platform displacement δD.
//! let d = nalgebra::Vector3::new(1e-6, 0.0, 0.0);
//! let w2 = wrist.wrench(&pose.displaced_by(&d)).unwrap();
//! assert!((w2 - w - k * d).norm() < 1e-6);
//! ```
// Library code neither unwraps nor expects: a failure is a typed error, and an invariant that cannot fail says
// why in an `allow` with its reason. Tests may unwrap.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod arm;
pub mod closed_loop;
pub mod contact;
pub mod control;
mod error;
pub mod forward;
mod linalg;
pub mod pose;
pub mod wrist;

pub use arm::{Arm3R, Elbow};
pub use contact::{ContactModel, SUBSPACE_TOL};
pub use control::{Decomposition, HybridController, HybridStep, OutsidePolicy};
pub use error::HybridError;
pub use forward::{AssemblyMode, AssemblyModes, FK_TOLERANCE, MAX_REGULAR_MODES};
pub use pose::PlanarPose;
pub use wrist::{LegLines, Legs, Wrist3RPR};

/// Condition-number threshold for singularity: a matrix (`j`, `K`, the arm Jacobian, the decomposition matrix)
/// whose 1-norm condition number exceeds this is reported as [`HybridError::Singular`].
pub const SINGULAR_COND: f64 = 1e10;
