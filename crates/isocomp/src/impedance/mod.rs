//! Spatial impedance control (Fasse & Broenink 1997), and what a real arm needs around it.
//!
//! Impedance is described by *spatially affine* families: non-spatial parameters (stiffnesses, co-stiffnesses,
//! damping coefficients) are chosen once per task phase, spatial ones (principal directions `R_t`, the virtual
//! frame `H_v`) follow the objects, and moving both by one rigid motion leaves the end-effector wrench unchanged.
//!
//! | concept | paper | here |
//! |---|---|---|
//! | compliance family, potential, body/world wrench | eq. 15–18, Claim 1 | [`SpatialCompliance`] |
//! | damping family, power, `D'` | eq. 24–29, Claims 3–4 | [`SpatialDamping`], [`MovingFrame`] |
//! | control laws `τ_comp`, `τ_damp`, `τ_ff`, eq. 41 | eq. 31–41 | [`ImpedanceController`], [`ControlWorkspace`] |
//! | stiffness at any configuration, critical points | eq. 22–23, 52–56, Claim 2 | [`SpatialCompliance::body_stiffness`], [`SpatialCompliance::critical_points`] |
//! | centre of compliance | §VI | [`centre_of_compliance`] |
//! | null space for `n > 6`, inertia-aware damping | Khatib 1987; Albu-Schäffer et al. 2003 | [`ArmImpedanceController`], [`task_space_inertia`], [`damping_double_diagonalization`] |
//! | orientation errors compared | eq. 32 vs quaternion / log-map errors | [`OrientationLaw`] |
//! | passive variable stiffness | SPD interpolation; Ferraguti et al. 2013 | [`spd_interpolate`], [`SpatialCompliance::interpolate`], [`EnergyTank`] |
//!
//! ## Conventions
//! The paper writes body quantities angular-first (`[δθ_b; δp_b]`, eq. 52); everything here is linear-first
//! like the rest of the workspace: body twists `[v_b; ω_b]`, wrenches `[f_b; m_b]`, in the frame's own axes,
//! referred to its origin. Poses are `Isometry3` `world_from_frame` (`H` of eq. 5). Wrenches returned by the
//! families are the differentials `dU` (compliance) and the damping force the robot supplies: the spring and
//! damper act on the end-effector with their negatives, and `τ_a` contains `−τ_comp − τ_damp` (eq. 31).
//!
//! ```
//! use nalgebra::{Isometry3, Rotation3, Vector3};
//! use isocomp::impedance::SpatialCompliance;
//! let c = SpatialCompliance::new(Rotation3::identity(), Vector3::new(800.0, 800.0, 200.0), Vector3::new(3.0, 2.0, 1.0))?;
//! let h_v = Isometry3::translation(0.4, 0.0, 0.3);
//! let h_r = Isometry3::new(Vector3::new(0.41, 0.0, 0.3), Vector3::new(0.0, 0.0, 0.05));
//! let w = c.body_wrench(&h_r, &h_v)?; // [f_b; m_b], linear-first, end-effector axes
//! // Claim 1: move the whole scene by σ; the body wrench does not change.
//! let sigma = Isometry3::new(Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.3, 0.2, -0.7));
//! let w2 = c.moved_by(&sigma).body_wrench(&(sigma * h_r), &(sigma * h_v))?;
//! assert!((w.to_vector() - w2.to_vector()).norm() < 1e-9);
//! # Ok::<(), isocomp::impedance::ImpedanceError>(())
//! ```

mod arm;
mod centre;
mod compliance;
mod control;
mod damping;
mod error;
mod frames;
mod inertia;
mod linearization;
mod orientation;
mod spd;
mod variable;

pub use arm::{
    null_space_projector, ArmImpedanceController, ArmTickReport, ArmWorkspace, NullSpaceTask,
};
pub use inertia::{
    damping_constant_ratio, damping_double_diagonalization, task_space_inertia, DampingDesign,
    TaskDamping, DEFAULT_REGULARISATION,
};
pub use orientation::{hemisphere_safe, quaternion_error, OrientationErrorKind, OrientationLaw};
pub use spd::{spd_function, spd_interpolate, SpdInterpolation, SPD_SYMMETRY_TOLERANCE};
pub use variable::EnergyTank;

pub use centre::{
    centre_of_compliance, CentreOfCompliance, SINGULARITY_TOLERANCE, SYMMETRY_TOLERANCE,
};
pub use compliance::SpatialCompliance;
pub use control::{ControlInput, ControlWorkspace, DampingLaw, ImpedanceController, TickReport};
pub use damping::SpatialDamping;
pub use error::ImpedanceError;
pub use frames::{pose_from_matrix, rotation_from_matrix, MovingFrame, RIGID_TOLERANCE};
