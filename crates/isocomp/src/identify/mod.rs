//! Stiffness from measurements: the inverse of the forward models of [`crate::mapping`] and
//! [`crate::equilibrium`].
//!
//! * [`fit_stiffness`] — the symmetric positive-definite Cartesian stiffness `K` that best explains measured
//!   pairs `w_i ≈ K t_i` of wrenches and small twists (least squares with positive definiteness enforced in
//!   the fit), with standard errors, residual RMS and a [`FitWarning`] when the data do not excite all six
//!   directions.
//! * [`identify_joint_stiffness`] — the joint stiffnesses `k_j` of a serial arm from tool deflections under
//!   known loads at many postures: `δx = J diag(1/k) Jᵀ w` is linear in the compliances `1/k_j`, so all
//!   postures stack into one linear least squares (optionally with the load's geometric stiffness for heavy
//!   loads, and a Huber loss for outliers).
//! * [`design_postures`] — a greedy D-optimal subset of candidate postures, so that a calibration measures
//!   20 postures instead of 200.
//! * [`least_squares`] — the tall dense least squares under all of them (nalgebra's QR; faer's with the cargo
//!   feature `faer`).
//!
//! ```
//! use nalgebra::{DMatrix, Matrix6, Point3, Vector6};
//! use isocomp::identify::fit_stiffness;
//! // A diagonal stiffness measured along each axis at two amplitudes.
//! let k = Matrix6::from_diagonal(&Vector6::new(2e4, 2e4, 1e4, 80.0, 80.0, 40.0));
//! let d = DMatrix::from_fn(12, 6, |i, j| if i % 6 == j { 1e-4 * (1 + i / 6) as f64 } else { 0.0 });
//! let w = DMatrix::from_fn(d.nrows(), 6, |i, j| (0..6).map(|c| k[(j, c)] * d[(i, c)]).sum());
//! let fit = fit_stiffness(&d, &w, Point3::origin()).unwrap();
//! assert!((fit.stiffness.matrix - k).abs().max() < 1e-9 * 2e4);
//! ```

mod cartesian;
mod design;
mod error;
mod joints;
mod lstsq;

pub use cartesian::{fit_stiffness, FitWarning, StiffnessFit, EXCITATION_TOLERANCE, SPD_FLOOR};
pub use design::{design_postures, DesignOptions, PostureDesign};
pub use error::IdentifyError;
pub use joints::{identify_joint_stiffness, JointFitOptions, JointStiffnessFit};
pub use lstsq::{least_squares, least_squares_with, Backend, LeastSquares, RANK_TOLERANCE};
