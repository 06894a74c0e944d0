//! The planar 3R arm that carries the wrist (Module 5 Fig. 5.6, 5.12): forward kinematics of the wrist-base
//! frame, its Jacobian `δD_G = J δψ` and `δψ = J⁻¹ δD_G` (eq. 5.14), and closed-form inverse kinematics.
//!
//! ```text
//! joints       p_1 = base,  p_2 = p_1 + a_1 u(ψ_1),  p_3 = p_2 + a_2 u(ψ_1+ψ_2),  u(α) = [cos α, sin α]
//! end frame    origin p_3 + a_3 u(ψ_1+ψ_2+ψ_3), angle ψ_1+ψ_2+ψ_3;  wrist-base frame = end ∘ tool
//! Jacobian     J = [ [y_i, −x_i, 1]ᵀ ]  (screw_core::planar::revolute_column of each joint, ground coordinates)
//! ```

use crate::linalg::Solver3;
use crate::{HybridError, PlanarPose};
use nalgebra::{Matrix3, Vector2, Vector3};
use screw_core::planar::{revolute_column, PlanarTwist};

/// A planar 3R arm: joint 1 at `base` (ground frame), link lengths `a_1, a_2, a_3`, and the wrist-base frame
/// fixed to link 3 at `tool` (relative to the link-3 end frame).
///
/// ```
/// use hybrid3rpr::{Arm3R, PlanarPose};
/// use nalgebra::{Vector2, Vector3};
/// let arm = Arm3R::new(Vector2::zeros(), [1.0, 1.0, 0.5], PlanarPose::identity()).unwrap();
/// let end = arm.wrist_base_pose(&Vector3::zeros());
/// assert!((end.x - 2.5).abs() < 1e-15 && end.y.abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arm3R {
    base: Vector2<f64>,
    lengths: [f64; 3],
    tool: PlanarPose,
}

/// Which of the two 2R solutions of the inverse kinematics.
///
/// ```
/// assert_ne!(hybrid3rpr::Elbow::Up, hybrid3rpr::Elbow::Down);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elbow {
    /// `ψ_2 ≤ 0` (elbow above the line base → wrist for an arm reaching right and down).
    Up,
    /// `ψ_2 ≥ 0`.
    Down,
}

impl Arm3R {
    /// An arm from its base point, link lengths (`> 0`) and tool frame.
    ///
    /// # Errors
    /// [`HybridError::NonFinite`], [`HybridError::InvalidParameter`] for a non-positive link length.
    ///
    /// ```
    /// use hybrid3rpr::{Arm3R, PlanarPose};
    /// assert!(Arm3R::new(nalgebra::Vector2::zeros(), [1.0, 0.0, 1.0], PlanarPose::identity()).is_err());
    /// ```
    pub fn new(
        base: Vector2<f64>,
        lengths: [f64; 3],
        tool: PlanarPose,
    ) -> Result<Self, HybridError> {
        if !base.iter().chain(lengths.iter()).all(|v| v.is_finite()) {
            return Err(HybridError::NonFinite {
                what: "arm geometry",
            });
        }
        tool.check_finite("tool frame")?;
        if let Some(&bad) = lengths.iter().find(|&&a| a <= 0.0) {
            return Err(HybridError::InvalidParameter {
                what: "link length",
                value: bad,
            });
        }
        Ok(Self {
            base,
            lengths,
            tool,
        })
    }

    /// Joint positions `p_1, p_2, p_3` (ground frame).
    ///
    /// ```
    /// use hybrid3rpr::{Arm3R, PlanarPose};
    /// use nalgebra::{Vector2, Vector3};
    /// let arm = Arm3R::new(Vector2::zeros(), [1.0, 1.0, 0.5], PlanarPose::identity()).unwrap();
    /// let p = arm.joint_positions(&Vector3::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0));
    /// assert!((p[2] - Vector2::new(0.0, 2.0)).norm() < 1e-15);
    /// ```
    pub fn joint_positions(&self, psi: &Vector3<f64>) -> [Vector2<f64>; 3] {
        let u = |a: f64| Vector2::new(a.cos(), a.sin());
        let p1 = self.base;
        let p2 = p1 + self.lengths[0] * u(psi[0]);
        let p3 = p2 + self.lengths[1] * u(psi[0] + psi[1]);
        [p1, p2, p3]
    }

    /// The pose of the wrist-base frame in the ground frame: `end(ψ) ∘ tool`.
    ///
    /// ```
    /// use hybrid3rpr::{Arm3R, PlanarPose};
    /// use nalgebra::{Vector2, Vector3};
    /// let arm = Arm3R::new(Vector2::zeros(), [1.0, 1.0, 0.5], PlanarPose::new(0.0, 0.1, 0.0)).unwrap();
    /// let g = arm.wrist_base_pose(&Vector3::new(0.0, 0.0, 0.0));
    /// assert!((g.y - 0.1).abs() < 1e-15);
    /// ```
    pub fn wrist_base_pose(&self, psi: &Vector3<f64>) -> PlanarPose {
        let p = self.joint_positions(psi);
        let phi = psi.sum();
        let o = p[2] + self.lengths[2] * Vector2::new(phi.cos(), phi.sin());
        PlanarPose::new(o.x, o.y, phi).compose(&self.tool)
    }

    /// The Jacobian `J = [revolute_column(p_i)]`: `δD_G = J δψ`, ground coordinates about the ground origin
    /// (the displacement of the end link as a lamina, appendix A/B).
    ///
    /// ```
    /// use hybrid3rpr::{Arm3R, PlanarPose};
    /// use nalgebra::{Vector2, Vector3};
    /// let arm = Arm3R::new(Vector2::new(0.0, 1.0), [1.0, 1.0, 0.5], PlanarPose::identity()).unwrap();
    /// let j = arm.jacobian(&Vector3::zeros());
    /// assert_eq!(j.column(0).into_owned(), Vector3::new(1.0, 0.0, 1.0));
    /// ```
    pub fn jacobian(&self, psi: &Vector3<f64>) -> Matrix3<f64> {
        let p = self.joint_positions(psi);
        Matrix3::from_columns(&[
            revolute_column(&p[0]),
            revolute_column(&p[1]),
            revolute_column(&p[2]),
        ])
    }

    /// `δψ = J⁻¹ δD_G` (eq. 5.14).
    ///
    /// # Errors
    /// [`HybridError::NonFinite`]; [`HybridError::Singular`] (`what = "arm Jacobian J"`) when the three joints are
    /// (nearly) collinear, condition number above [`crate::SINGULAR_COND`].
    ///
    /// ```
    /// use hybrid3rpr::{Arm3R, PlanarPose};
    /// use nalgebra::{Vector2, Vector3};
    /// let arm = Arm3R::new(Vector2::zeros(), [1.0, 1.0, 0.5], PlanarPose::identity()).unwrap();
    /// let psi = Vector3::new(0.3, -0.6, 0.2);
    /// let d = Vector3::new(1e-3, 2e-3, -1e-3);
    /// let dpsi = arm.joint_increments(&psi, &d).unwrap();
    /// assert!((arm.jacobian(&psi) * dpsi - d).norm() < 1e-15);
    /// // Stretched straight: singular.
    /// assert!(arm.joint_increments(&Vector3::zeros(), &d).is_err());
    /// ```
    pub fn joint_increments(
        &self,
        psi: &Vector3<f64>,
        delta_d_g: &PlanarTwist,
    ) -> Result<Vector3<f64>, HybridError> {
        if !psi.iter().chain(delta_d_g.iter()).all(|v| v.is_finite()) {
            return Err(HybridError::NonFinite {
                what: "joint angles or displacement",
            });
        }
        // Scale the moment-like rows by the arm size so the condition number is unit-free.
        let l = self.lengths.iter().sum::<f64>() + self.base.norm();
        let s = Matrix3::from_diagonal(&Vector3::new(1.0 / l, 1.0 / l, 1.0));
        let j = s * self.jacobian(psi);
        let dpsi = Solver3::new(&j, "arm Jacobian J")?.solve(&(s * delta_d_g));
        // A finite request near f64::MAX overflows the solve (found by fuzzing): refuse rather than return NaN.
        if !dpsi.iter().all(|v| v.is_finite()) {
            return Err(HybridError::NonFinite {
                what: "joint increments (overflow)",
            });
        }
        Ok(dpsi)
    }

    /// Closed-form inverse kinematics: joint angles placing the wrist-base frame at `target` (ground frame).
    ///
    /// # Errors
    /// [`HybridError::NonFinite`], [`HybridError::Unreachable`] if the wrist centre is out of the 2R workspace.
    ///
    /// ```
    /// use hybrid3rpr::{Arm3R, Elbow, PlanarPose};
    /// use nalgebra::Vector2;
    /// let arm = Arm3R::new(Vector2::new(0.0, 0.6), [0.45, 0.40, 0.10], PlanarPose::identity()).unwrap();
    /// let target = PlanarPose::new(0.5, 0.2, 0.0);
    /// let psi = arm.inverse_kinematics(&target, Elbow::Up).unwrap();
    /// assert!(arm.wrist_base_pose(&psi).distance(&target, 1.0) < 1e-12);
    /// ```
    pub fn inverse_kinematics(
        &self,
        target: &PlanarPose,
        elbow: Elbow,
    ) -> Result<Vector3<f64>, HybridError> {
        target.check_finite("target pose")?;
        let end = target.compose(&self.tool.inverse());
        let (a1, a2, a3) = (self.lengths[0], self.lengths[1], self.lengths[2]);
        let wrist = end.origin() - a3 * Vector2::new(end.phi.cos(), end.phi.sin()) - self.base;
        let c2 = (wrist.norm_squared() - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
        if !(-1.0..=1.0).contains(&c2) {
            return Err(HybridError::Unreachable);
        }
        let s2 = match elbow {
            Elbow::Up => -(1.0 - c2 * c2).sqrt(),
            Elbow::Down => (1.0 - c2 * c2).sqrt(),
        };
        let psi2 = s2.atan2(c2);
        let psi1 = wrist.y.atan2(wrist.x) - (a2 * s2).atan2(a1 + a2 * c2);
        Ok(Vector3::new(psi1, psi2, end.phi - psi1 - psi2))
    }
}
