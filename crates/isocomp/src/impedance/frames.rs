//! Frames `H = [R p; 0 1]` (eq. 5), their body velocities (eq. 6, 24) and conversions from raw matrices.
//!
//! Poses are `nalgebra::Isometry3` (`world_from_frame`), rotations `Rotation3`. Body velocities are
//! linear-first [`Twist`]s with components in the frame's own axes, referred to the frame origin
//! (`Ḣ = H [ω̃_b v_b; 0 0]`, so `ṗ = R v_b`, `Ṙ = R ω̃_b`). A rigid motion `σ` acts by `H ↦ H_σ H` and leaves
//! body velocities unchanged (eq. 11).

use super::ImpedanceError;
use nalgebra::{
    Isometry3, Matrix3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use screw_core::{Twist, Wrench};

/// Tolerance of the rotation / pose checks of [`rotation_from_matrix`] and [`pose_from_matrix`].
pub const RIGID_TOLERANCE: f64 = 1e-6;

/// A rigid transform as a rotation matrix and a translation (`H = [R p; 0 1]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    /// `R`.
    pub(crate) rotation: Matrix3<f64>,
    /// `p`.
    pub(crate) translation: Vector3<f64>,
}

impl Frame {
    /// The pose as an `Isometry3` (the conversion screw-core applies to its tip frame).
    #[inline(always)]
    pub(crate) fn to_isometry(self) -> Isometry3<f64> {
        // A product of rotation matrices: orthonormal to rounding, so the closed-form conversion is accurate.
        let r = Rotation3::from_matrix_unchecked(self.rotation);
        Isometry3::from_parts(
            Translation3::from(self.translation),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }
}

/// A frame `H` and its body velocity: the virtual equilibrium frame `(H, Ḣ)_v` of the damping family, or the
/// end-effector frame `(H, Ḣ)_r`.
///
/// ```
/// use nalgebra::{Isometry3, Vector3};
/// use isocomp::impedance::MovingFrame;
/// let v = MovingFrame::at_rest(Isometry3::translation(0.1, 0.0, 0.3));
/// assert_eq!(v.velocity.to_vector().norm(), 0.0);
/// // The world velocity of the origin is R v_b.
/// assert_eq!(v.origin_velocity(), Vector3::zeros());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingFrame {
    /// `world_from_frame`, the homogeneous matrix `H` of eq. 5.
    pub pose: Isometry3<f64>,
    /// Body twist `[v_b; ω_b]` (frame axes; moved to the frame origin before use if referred elsewhere).
    pub velocity: Twist,
}

impl MovingFrame {
    /// A frame with body velocity `velocity`.
    pub fn new(pose: Isometry3<f64>, velocity: Twist) -> Self {
        Self { pose, velocity }
    }

    /// A frame at rest (`Ḣ = 0`).
    pub fn at_rest(pose: Isometry3<f64>) -> Self {
        Self::new(pose, Twist::zero(Point3::origin()))
    }

    /// The body velocity referred to the frame origin, `(v_b, ω_b)`.
    pub fn body_velocity(&self) -> (Vector3<f64>, Vector3<f64>) {
        let t = self.velocity.at(Point3::origin());
        (t.linear, t.angular)
    }

    /// The world velocity of the frame origin, `ṗ = R v_b`.
    pub fn origin_velocity(&self) -> Vector3<f64> {
        self.pose.rotation * self.body_velocity().0
    }

    /// The frame moved by the rigid motion `σ` (eq. 8, 11): `H ↦ H_σ H`, body velocity unchanged.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Point3, Vector3};
    /// use screw_core::Twist;
    /// use isocomp::impedance::MovingFrame;
    /// let f = MovingFrame::new(Isometry3::identity(), Twist::new(Vector3::x(), Vector3::zeros(), Point3::origin()));
    /// let sigma = Isometry3::new(Vector3::zeros(), Vector3::z() * std::f64::consts::FRAC_PI_2);
    /// assert!((f.moved_by(&sigma).origin_velocity() - Vector3::y()).norm() < 1e-15);
    /// ```
    pub fn moved_by(&self, sigma: &Isometry3<f64>) -> Self {
        Self::new(sigma * self.pose, self.velocity)
    }

    /// Whether pose and velocity are finite.
    pub fn is_finite(&self) -> bool {
        let (t, r, v) = (
            &self.pose.translation.vector,
            &self.pose.rotation.coords,
            &self.velocity,
        );
        all_finite(&[
            t.x,
            t.y,
            t.z,
            r.x,
            r.y,
            r.z,
            r.w,
            v.linear.x,
            v.linear.y,
            v.linear.z,
            v.angular.x,
            v.angular.y,
            v.angular.z,
            v.point.x,
            v.point.y,
            v.point.z,
        ])
    }
}

/// Whether every value is finite. ±∞ and NaN propagate through `+`, so a finite sum proves every value
/// finite with one addition per value and one test; a non-finite sum may also be an overflow of finite
/// values, and then each value is tested (the iterator `all(is_finite)` scans of a tick cost more than its
/// wrench arithmetic, measured with callgrind).
#[inline(always)]
pub(crate) fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(0.0, |acc, &x| acc + x).is_finite() || values.iter().all(|x| x.is_finite())
}

/// Whether every component and the reference point of a wrench are finite.
#[inline(always)]
pub(crate) fn wrench_is_finite(w: &Wrench) -> bool {
    let (f, m, p) = (&w.linear, &w.angular, &w.point);
    all_finite(&[f.x, f.y, f.z, m.x, m.y, m.z, p.x, p.y, p.z])
}

/// Whether every component of a pose is finite.
pub(crate) fn pose_is_finite(h: &Isometry3<f64>) -> bool {
    let (t, r) = (&h.translation.vector, &h.rotation.coords);
    all_finite(&[t.x, t.y, t.z, r.x, r.y, r.z, r.w])
}

/// `Err(NonFinite)` unless the pose is finite.
pub(crate) fn check_pose(h: &Isometry3<f64>, what: &'static str) -> Result<(), ImpedanceError> {
    if pose_is_finite(h) {
        Ok(())
    } else {
        Err(ImpedanceError::NonFinite { what })
    }
}

/// `Err(NonFinite)` unless every value is finite.
pub(crate) fn check_finite<'a>(
    values: impl IntoIterator<Item = &'a f64>,
    what: &'static str,
) -> Result<(), ImpedanceError> {
    if values.into_iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ImpedanceError::NonFinite { what })
    }
}

/// The array `x` of a skew matrix `x̃` (eq. 7), taken from the antisymmetric part: `vee(A − Aᵀ)` for any `A`.
pub(crate) fn vee_of_difference(a: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        a[(2, 1)] - a[(1, 2)],
        a[(0, 2)] - a[(2, 0)],
        a[(1, 0)] - a[(0, 1)],
    )
}

/// A rotation from a 3×3 matrix, checked: `‖RᵀR − I‖ ≤ 1e-6` and `det R > 0`.
///
/// # Errors
/// [`ImpedanceError::NonFinite`], or [`ImpedanceError::NotRigid`] with the deviation found.
///
/// ```
/// use nalgebra::Matrix3;
/// use isocomp::impedance::{rotation_from_matrix, ImpedanceError};
/// assert!(rotation_from_matrix(&Matrix3::identity(), "R_t").is_ok());
/// let mirror = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
/// assert!(matches!(rotation_from_matrix(&mirror, "R_t"), Err(ImpedanceError::NotRigid { .. })));
/// ```
pub fn rotation_from_matrix(
    m: &Matrix3<f64>,
    what: &'static str,
) -> Result<Rotation3<f64>, ImpedanceError> {
    check_finite(m.iter(), what)?;
    let orth = (m.transpose() * m - Matrix3::identity()).norm();
    let det = (m.determinant() - 1.0).abs();
    let deviation = orth.max(det);
    if deviation > RIGID_TOLERANCE {
        return Err(ImpedanceError::NotRigid { what, deviation });
    }
    // Re-orthonormalise the (already nearly orthonormal) matrix so the stored rotation is exact.
    Ok(Rotation3::from_matrix_eps(
        m,
        1e-12,
        100,
        Rotation3::identity(),
    ))
}

/// A pose from a 4×4 homogeneous matrix `[R p; 0ᵀ 1]` (eq. 5), checked as [`rotation_from_matrix`] and for
/// the bottom row `[0 0 0 1]`.
///
/// # Errors
/// [`ImpedanceError::NonFinite`], [`ImpedanceError::NotRigid`].
///
/// ```
/// use nalgebra::Matrix4;
/// use isocomp::impedance::pose_from_matrix;
/// let mut h = Matrix4::identity();
/// h[(0, 3)] = 0.5;
/// let pose = pose_from_matrix(&h, "H_r").unwrap();
/// assert_eq!(pose.translation.vector.x, 0.5);
/// ```
pub fn pose_from_matrix(
    m: &Matrix4<f64>,
    what: &'static str,
) -> Result<Isometry3<f64>, ImpedanceError> {
    check_finite(m.iter(), what)?;
    let bottom =
        (m[(3, 0)].abs() + m[(3, 1)].abs() + m[(3, 2)].abs() + (m[(3, 3)] - 1.0).abs()).abs();
    if bottom > RIGID_TOLERANCE {
        return Err(ImpedanceError::NotRigid {
            what,
            deviation: bottom,
        });
    }
    let r = rotation_from_matrix(&m.fixed_view::<3, 3>(0, 0).into_owned(), what)?;
    let p = Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]);
    Ok(Isometry3::from_parts(
        Translation3::from(p),
        UnitQuaternion::from_rotation_matrix(&r),
    ))
}

/// The 3×3 rotation matrix of a pose.
#[inline(always)]
pub(crate) fn rotation_matrix(h: &Isometry3<f64>) -> Matrix3<f64> {
    h.rotation.to_rotation_matrix().into_inner()
}
