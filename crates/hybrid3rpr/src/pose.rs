//! Planar rigid poses `(x, y, φ)` and the frame changes `E`, `e` they induce (Module 5 §5.4).
//!
//! ```text
//! pose X = (x, y, φ)        X·p = [x, y] + R(φ) p
//! composition               (X₁ X₂)·p = X₁·(X₂·p)
//! displacement δD           first order: δ[x, y] = δr_o + δφ k × [x, y],  δφ        (appendix A, eq. 5.15)
//! frame change              δD = E δD'',  δŵ = e δŵ'',  K = e K'' eᵀ  (inverse of K'' = Eᵀ K E)
//! ```

use crate::HybridError;
use nalgebra::{Isometry2, Matrix2, Matrix3, Point2, Rotation2, Vector2, Vector3};
use screw_core::planar::{self, PlanarTwist, PlanarWrench};

/// A planar rigid pose: the frame with origin `(x, y)` and axes rotated by `phi`, relative to a parent frame.
///
/// `X·p = [x, y] + R(φ) p` maps coordinates in the frame to coordinates in the parent. The rigid motion itself
/// is nalgebra's [`Isometry2`] ([`PlanarPose::isometry`], `From` both ways): points, composition and inverse
/// go through it. The pose keeps the coordinates `(x, y, φ)` rather than the isometry because Module 5's
/// formulas (the frame changes `E`, `e`, the pose rates of appendix A, the contact charts and the
/// forward-kinematics path following) work with `φ` as a real number: an `Isometry2` stores `(cos φ, sin φ)`,
/// which loses the winding (`φ` and `φ + 2π`) and rounds `φ` on the way back.
///
/// ```
/// use hybrid3rpr::PlanarPose;
/// use nalgebra::Vector2;
/// let x = PlanarPose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
/// let p = x.transform_point(&Vector2::new(1.0, 0.0));
/// assert!((p - Vector2::new(1.0, 3.0)).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarPose {
    /// Origin x in the parent frame.
    pub x: f64,
    /// Origin y in the parent frame.
    pub y: f64,
    /// Rotation angle of the frame relative to the parent (radians).
    pub phi: f64,
}

impl PlanarPose {
    /// The pose `(x, y, φ)`.
    ///
    /// ```
    /// let p = hybrid3rpr::PlanarPose::new(0.1, 0.2, 0.3);
    /// assert_eq!(p.phi, 0.3);
    /// ```
    pub fn new(x: f64, y: f64, phi: f64) -> Self {
        Self { x, y, phi }
    }

    /// The identity pose `(0, 0, 0)`.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::PlanarPose::identity(), hybrid3rpr::PlanarPose::new(0.0, 0.0, 0.0));
    /// ```
    pub fn identity() -> Self {
        Self::new(0.0, 0.0, 0.0)
    }

    /// `Ok(self)` if all three components are finite, else [`HybridError::NonFinite`] naming `what`.
    ///
    /// ```
    /// assert!(hybrid3rpr::PlanarPose::new(f64::NAN, 0.0, 0.0).check_finite("pose").is_err());
    /// ```
    pub fn check_finite(&self, what: &'static str) -> Result<Self, HybridError> {
        if self.x.is_finite() && self.y.is_finite() && self.phi.is_finite() {
            Ok(*self)
        } else {
            Err(HybridError::NonFinite { what })
        }
    }

    /// The origin `[x, y]`.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::PlanarPose::new(1.0, 2.0, 0.5).origin(), nalgebra::Vector2::new(1.0, 2.0));
    /// ```
    pub fn origin(&self) -> Vector2<f64> {
        Vector2::new(self.x, self.y)
    }

    /// The rotation `R(φ) = [[c, −s], [s, c]]`.
    ///
    /// ```
    /// let r = hybrid3rpr::PlanarPose::new(0.0, 0.0, 0.4).rotation();
    /// assert!((r.determinant() - 1.0).abs() < 1e-15);
    /// ```
    pub fn rotation(&self) -> Matrix2<f64> {
        Rotation2::new(self.phi).into_inner()
    }

    /// The rigid motion as nalgebra's isometry (translation `[x, y]`, rotation `φ`).
    ///
    /// ```
    /// use nalgebra::Point2;
    /// let x = hybrid3rpr::PlanarPose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
    /// let p = x.isometry() * Point2::new(1.0, 0.0);
    /// assert!((p - Point2::new(1.0, 3.0)).norm() < 1e-15);
    /// ```
    pub fn isometry(&self) -> Isometry2<f64> {
        Isometry2::new(self.origin(), self.phi)
    }

    /// `X·p = [x, y] + R(φ) p`: a point given in this frame, in parent coordinates.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// let x = hybrid3rpr::PlanarPose::new(1.0, 0.0, 0.0);
    /// assert_eq!(x.transform_point(&Vector2::new(0.0, 1.0)), Vector2::new(1.0, 1.0));
    /// ```
    pub fn transform_point(&self, p: &Vector2<f64>) -> Vector2<f64> {
        self.isometry().transform_point(&Point2::from(*p)).coords
    }

    /// `X⁻¹·p = R(φ)ᵀ (p − [x, y])`: a parent point in this frame's coordinates.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// let x = hybrid3rpr::PlanarPose::new(1.0, 2.0, 0.7);
    /// let p = Vector2::new(0.3, -0.4);
    /// assert!((x.inverse_transform_point(&x.transform_point(&p)) - p).norm() < 1e-15);
    /// ```
    pub fn inverse_transform_point(&self, p: &Vector2<f64>) -> Vector2<f64> {
        self.isometry()
            .inverse_transform_point(&Point2::from(*p))
            .coords
    }

    /// The composition `self ∘ other`: `(X₁ X₂)·p = X₁·(X₂·p)`.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Vector2;
    /// let (a, b) = (PlanarPose::new(1.0, 2.0, 0.3), PlanarPose::new(-0.5, 0.1, 1.2));
    /// let p = Vector2::new(0.2, 0.7);
    /// let lhs = a.compose(&b).transform_point(&p);
    /// assert!((lhs - a.transform_point(&b.transform_point(&p))).norm() < 1e-15);
    /// ```
    pub fn compose(&self, other: &PlanarPose) -> PlanarPose {
        // The angles add as real numbers (the isometry would wrap them).
        let o = (self.isometry() * other.isometry()).translation.vector;
        PlanarPose::new(o.x, o.y, self.phi + other.phi)
    }

    /// The inverse pose `X⁻¹ = (−R(φ)ᵀ [x, y], −φ)`.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// let a = PlanarPose::new(1.0, 2.0, 0.3);
    /// let id = a.compose(&a.inverse());
    /// assert!(id.x.abs() < 1e-15 && id.y.abs() < 1e-15 && id.phi.abs() < 1e-15);
    /// ```
    pub fn inverse(&self) -> PlanarPose {
        let o = self.isometry().inverse().translation.vector;
        PlanarPose::new(o.x, o.y, -self.phi)
    }

    /// The pose after the finite rigid motion generated by the planar displacement `δD = [δr_ox, δr_oy, δφ]`
    /// (parent coordinates, referred to the parent origin): a rotation `δφ` about `Q = [−δr_oy, δr_ox]/δφ`
    /// (appendix A), or the translation `δr_o` when `δφ = 0`. To first order the origin moves by
    /// `δr_o + δφ k × [x, y]`.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Vector3;
    /// // A quarter turn about Q = (1, 0) (δD = δφ [y_Q, −x_Q, 1]) takes the origin to (1, −1).
    /// let d = std::f64::consts::FRAC_PI_2;
    /// let p = PlanarPose::identity().displaced_by(&Vector3::new(0.0, -d, d));
    /// assert!((p.x - 1.0).abs() < 1e-15 && (p.y + 1.0).abs() < 1e-15);
    /// ```
    pub fn displaced_by(&self, d: &PlanarTwist) -> PlanarPose {
        let dphi = d.z;
        if dphi.abs() < 1e-300 {
            return PlanarPose::new(self.x + d.x, self.y + d.y, self.phi);
        }
        // The rotation δφ about Q: Q + R(δφ) (o − Q).
        let q = Vector2::new(-d.y / dphi, d.x / dphi);
        let o = q + Rotation2::new(dphi) * (self.origin() - q);
        PlanarPose::new(o.x, o.y, self.phi + dphi)
    }

    /// `E` of this frame (Module 5 eq. 5.10): `δD_parent = E δD_frame`, both referred to their own origins.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// let x = PlanarPose::new(0.3, -0.2, 0.7);
    /// let e_big = x.displacement_frame_change();
    /// let e_small = x.wrench_frame_change();
    /// assert!((e_big.transpose() * e_small - nalgebra::Matrix3::identity()).norm() < 1e-14); // e⁻¹ = Eᵀ
    /// ```
    pub fn displacement_frame_change(&self) -> Matrix3<f64> {
        planar::displacement_frame_change(self.x, self.y, self.phi)
    }

    /// `e` of this frame (Module 5 eq. 5.9): `δŵ_parent = e δŵ_frame`, moments about the respective origins.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Vector3;
    /// // A unit force along the frame's x axis at its origin (0, 1): about the parent origin its moment is −1.
    /// let w = PlanarPose::new(0.0, 1.0, 0.0).wrench_frame_change() * Vector3::new(1.0, 0.0, 0.0);
    /// assert!((w - Vector3::new(1.0, 0.0, -1.0)).norm() < 1e-15);
    /// ```
    pub fn wrench_frame_change(&self) -> Matrix3<f64> {
        planar::wrench_frame_change(self.x, self.y, self.phi)
    }

    /// A twist given in this frame (about its origin), in parent coordinates about the parent origin: `E δD`.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Vector3;
    /// // A unit rotation about the frame origin (2, 0) moves the parent origin by [0, −2].
    /// let t = PlanarPose::new(2.0, 0.0, 0.0).twist_to_parent(&Vector3::new(0.0, 0.0, 1.0));
    /// assert!((t - Vector3::new(0.0, -2.0, 1.0)).norm() < 1e-15);
    /// ```
    pub fn twist_to_parent(&self, t: &PlanarTwist) -> PlanarTwist {
        self.displacement_frame_change() * t
    }

    /// A wrench given in this frame (moment about its origin), in parent coordinates about the parent origin:
    /// `e δŵ`.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Vector3;
    /// let w = PlanarPose::new(0.0, 1.0, 0.0).wrench_to_parent(&Vector3::new(1.0, 0.0, 0.0));
    /// assert!((w - Vector3::new(1.0, 0.0, -1.0)).norm() < 1e-15);
    /// ```
    pub fn wrench_to_parent(&self, w: &PlanarWrench) -> PlanarWrench {
        self.wrench_frame_change() * w
    }

    /// A rigidity given in this frame, in parent coordinates: `K = e K'' eᵀ`, the inverse of Module 5's
    /// `K'' = Eᵀ K E` (§5.4, using `E⁻¹ = eᵀ`).
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Matrix3;
    /// let x = PlanarPose::new(0.4, -0.1, 0.9);
    /// let k2 = Matrix3::new(3.0, 0.2, 0.1, 0.4, 2.0, -0.3, 0.0, 0.5, 1.0);
    /// let k = x.stiffness_to_parent(&k2);
    /// let back = screw_core::planar::stiffness_in_frame(&k, x.x, x.y, x.phi);
    /// assert!((back - k2).norm() < 1e-12);
    /// ```
    pub fn stiffness_to_parent(&self, k: &Matrix3<f64>) -> Matrix3<f64> {
        let e = self.wrench_frame_change();
        e * k * e.transpose()
    }

    /// The first-order pose increment `[δx, δy, δφ]` produced by the displacement `δD` (appendix A):
    /// `δ[x, y] = δr_o + δφ k × [x, y]`. This is what finite differences of pose functions must use.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Vector3;
    /// let d = PlanarPose::new(1.0, 0.0, 0.0).pose_rate(&Vector3::new(0.0, 0.0, 1.0));
    /// assert_eq!(d, Vector3::new(0.0, 1.0, 1.0));
    /// ```
    pub fn pose_rate(&self, d: &PlanarTwist) -> Vector3<f64> {
        Vector3::new(d.x - d.z * self.y, d.y + d.z * self.x, d.z)
    }

    /// `self + h·rate` componentwise, for finite differences along [`PlanarPose::pose_rate`].
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// let p = PlanarPose::identity().offset(&nalgebra::Vector3::new(1.0, 2.0, 3.0), 0.5);
    /// assert_eq!(p, PlanarPose::new(0.5, 1.0, 1.5));
    /// ```
    pub fn offset(&self, rate: &Vector3<f64>, h: f64) -> PlanarPose {
        PlanarPose::new(
            self.x + h * rate.x,
            self.y + h * rate.y,
            self.phi + h * rate.z,
        )
    }

    /// The distance used to compare poses: `‖Δ[x, y]‖ + scale · |wrap(Δφ)|` with `Δφ` wrapped into `(−π, π]`.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// let d = PlanarPose::new(0.0, 0.0, 3.1).distance(&PlanarPose::new(0.0, 0.0, -3.1), 1.0);
    /// assert!((d - (2.0 * std::f64::consts::PI - 6.2)).abs() < 1e-12);
    /// ```
    pub fn distance(&self, other: &PlanarPose, scale: f64) -> f64 {
        (self.origin() - other.origin()).norm() + scale * wrap_angle(self.phi - other.phi).abs()
    }
}

impl From<Isometry2<f64>> for PlanarPose {
    /// The pose of an isometry, `φ` its angle in `(−π, π]`.
    ///
    /// ```
    /// use hybrid3rpr::PlanarPose;
    /// let p = PlanarPose::from(nalgebra::Isometry2::new(nalgebra::Vector2::new(1.0, 2.0), 0.5));
    /// assert!((p.phi - 0.5).abs() < 1e-15 && p.x == 1.0);
    /// ```
    fn from(t: Isometry2<f64>) -> Self {
        PlanarPose::new(t.translation.x, t.translation.y, t.rotation.angle())
    }
}

impl From<PlanarPose> for Isometry2<f64> {
    /// [`PlanarPose::isometry`].
    fn from(p: PlanarPose) -> Self {
        p.isometry()
    }
}

/// An angle wrapped into `(−π, π]`.
///
/// ```
/// let a = hybrid3rpr::pose::wrap_angle(3.0 * std::f64::consts::PI);
/// assert!((a - std::f64::consts::PI).abs() < 1e-12);
/// ```
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let r = a - two_pi * (a / two_pi).round();
    if r <= -std::f64::consts::PI {
        r + two_pi
    } else {
        r
    }
}
