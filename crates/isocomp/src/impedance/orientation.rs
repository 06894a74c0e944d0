//! Orientation errors compared: the restoring torque and the rotational stiffness of three laws, at any
//! rotation between the end-effector frame `R_r` and the virtual frame `R_v`.
//!
//! ```text
//! (a) geometric spring (Fasse & Broenink 1997 eq. 32):   τ = Σ λ_io e_ir × e_iv
//!     stiffness  K(R) = Σ λ_io ((e_iv·e_ir) I − e_ir e_ivᵀ)                       (= R_v diag(λ2+λ3, …) R_vᵀ at R_r = R_v)
//! (b) quaternion vector part (Franka's example, FZI, OSC):  q_e = q_r⁻¹ q_v, w_e ≥ 0,  τ = 2 K R_r vec(q_e)
//!     stiffness  K (w_e I + [R_r vec(q_e)]×)
//! (c) rotation vector (log map):  φ = log(R_rᵀ R_v),  τ = K R_r φ
//!     stiffness  K (I + ½ [φ_w]× + β [φ_w]×²),  φ_w = R_r φ,  β = 1/θ² − cot(θ/2)/(2θ)
//! ```
//!
//! `τ` is the torque the spring exerts on the end-effector (world axes), the stiffness `K(R) = −∂τ/∂δ` for a
//! small world rotation `δ` of the end-effector (`R_r ↦ exp(δ̃) R_r`). All three have stiffness `K` at
//! `R_r = R_v` (with `K = R_v diag(λ2+λ3, λ3+λ1, λ1+λ2) R_vᵀ`, [`OrientationLaw::matched`]); they differ at
//! larger angles: for a rotation `θ` about a principal axis the torque grows as `sin θ` (a), `2 sin(θ/2)`
//! (b) and `θ` (c). The factor 2 in (b) makes its small-angle stiffness `K`: controllers that use
//! `K vec(q_e)` (Franka's example controller) have half the rotational stiffness they were given.
//!
//! Frames: (a) is built from the frames' own axes, so moving the whole scene by a rigid motion `σ` rotates the
//! torque with it (Claim 1). (b) and (c) take `K` as a matrix in base axes, as the controllers above do: the
//! same `σ` leaves `K` behind and the torque is not the rotated one unless `K` is isotropic.
//!
//! Hemispheres: `q` and `−q` are one rotation. Without [`hemisphere_safe`] the vector part of `q_r⁻¹ q_v`
//! changes sign when a sensor flips the sign of `q_v`, and so does the torque of (b).

use super::compliance::check_co_coefficients;
use super::spd::check_spd;
use super::ImpedanceError;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use screw_core::skew;

/// A rotational spring law (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum OrientationLaw {
    /// (a) The geometric spring of co-stiffnesses `λ_o` [N·m] along the frames' own axes.
    Geometric(Vector3<f64>),
    /// (b) `τ = 2 K R_r vec(q_r⁻¹ q_v)` with `K` [N·m/rad] in base axes (hemisphere-safe).
    QuaternionVector(Matrix3<f64>),
    /// (c) `τ = K R_r log(R_rᵀ R_v)` with `K` [N·m/rad] in base axes.
    RotationVector(Matrix3<f64>),
}

/// Which of the three laws, for [`OrientationLaw::matched`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum OrientationErrorKind {
    /// (a) the geometric spring.
    Geometric,
    /// (b) the quaternion vector part.
    QuaternionVector,
    /// (c) the rotation vector.
    RotationVector,
}

/// `q_v` or `−q_v`, whichever is in the hemisphere of `q_r` (`q_r·q_v ≥ 0`).
///
/// ```
/// use nalgebra::{UnitQuaternion, Quaternion, Vector3};
/// use isocomp::impedance::hemisphere_safe;
/// let q_r = UnitQuaternion::from_scaled_axis(Vector3::z() * 0.1);
/// let q_v = UnitQuaternion::new_unchecked(-*UnitQuaternion::from_scaled_axis(Vector3::z() * 0.2).quaternion());
/// assert!(hemisphere_safe(&q_r, &q_v).w > 0.0);
/// ```
pub fn hemisphere_safe(
    q_r: &UnitQuaternion<f64>,
    q_v: &UnitQuaternion<f64>,
) -> UnitQuaternion<f64> {
    if q_r.coords.dot(&q_v.coords) < 0.0 {
        UnitQuaternion::new_unchecked(-q_v.into_inner())
    } else {
        *q_v
    }
}

/// The error quaternion `q_e = q_r⁻¹ q_v` (end-effector axes), in the hemisphere `w_e ≥ 0`.
///
/// ```
/// use nalgebra::{UnitQuaternion, Vector3};
/// use isocomp::impedance::quaternion_error;
/// let q_r = UnitQuaternion::identity();
/// let q_v = UnitQuaternion::from_scaled_axis(Vector3::x() * 3.0);
/// let e = quaternion_error(&q_r, &q_v);
/// assert!(e.w >= 0.0 && (e.vector().norm() - 1.5f64.sin()).abs() < 1e-12);
/// ```
pub fn quaternion_error(
    q_r: &UnitQuaternion<f64>,
    q_v: &UnitQuaternion<f64>,
) -> UnitQuaternion<f64> {
    let e = q_r.inverse() * q_v;
    if e.w < 0.0 {
        UnitQuaternion::new_unchecked(-e.into_inner())
    } else {
        e
    }
}

/// [`quaternion_error`] of two rotation matrices.
fn error_of(r_r: &Rotation3<f64>, r_v: &Rotation3<f64>) -> UnitQuaternion<f64> {
    quaternion_error(
        &UnitQuaternion::from_rotation_matrix(r_r),
        &UnitQuaternion::from_rotation_matrix(r_v),
    )
}

/// `β(θ) = 1/θ² − cot(θ/2)/(2θ)`, with its series below `1e-4` (finite on `[0, π]`).
fn beta(theta: f64) -> f64 {
    if theta < 1e-4 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        1.0 / (theta * theta) - (0.5 * theta).cos() / (0.5 * theta).sin() / (2.0 * theta)
    }
}

fn check_rotation(r: &Rotation3<f64>, what: &'static str) -> Result<(), ImpedanceError> {
    if r.matrix().iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ImpedanceError::NonFinite { what })
    }
}

impl OrientationLaw {
    /// (a) with co-stiffnesses `λ_o`.
    ///
    /// # Errors
    /// As [`SpatialCompliance::new`](super::SpatialCompliance::new) for `λ_o`.
    pub fn geometric(lambda_o: Vector3<f64>) -> Result<Self, ImpedanceError> {
        check_co_coefficients(&lambda_o, "lambda_o")?;
        Ok(Self::Geometric(lambda_o))
    }

    /// (b) with the stiffness `k` (symmetric positive definite, base axes).
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`], [`ImpedanceError::NotSymmetric`], [`ImpedanceError::NotPositiveDefinite`].
    pub fn quaternion_vector(k: Matrix3<f64>) -> Result<Self, ImpedanceError> {
        check_spd(&k, "K_o")?;
        Ok(Self::QuaternionVector(k))
    }

    /// (c) with the stiffness `k` (symmetric positive definite, base axes).
    ///
    /// # Errors
    /// As [`OrientationLaw::quaternion_vector`].
    pub fn rotation_vector(k: Matrix3<f64>) -> Result<Self, ImpedanceError> {
        check_spd(&k, "K_o")?;
        Ok(Self::RotationVector(k))
    }

    /// The law of `kind` with the small-angle stiffness of the geometric spring `λ_o` at `R_v`:
    /// `K = R_v diag(λ2+λ3, λ3+λ1, λ1+λ2) R_vᵀ` for (b) and (c), `λ_o` itself for (a).
    ///
    /// # Errors
    /// As [`OrientationLaw::geometric`].
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use isocomp::impedance::{OrientationErrorKind, OrientationLaw};
    /// let r_v = Rotation3::from_euler_angles(0.3, -0.2, 0.5);
    /// let r_r = r_v * Rotation3::from_scaled_axis(Vector3::new(1e-5, -2e-5, 1.5e-5));
    /// let l = Vector3::new(3.0, 2.0, 1.0);
    /// let a = OrientationLaw::matched(OrientationErrorKind::Geometric, l, &r_v)?.restoring_torque(&r_r, &r_v)?;
    /// for kind in [OrientationErrorKind::QuaternionVector, OrientationErrorKind::RotationVector] {
    ///     let t = OrientationLaw::matched(kind, l, &r_v)?.restoring_torque(&r_r, &r_v)?;
    ///     assert!((t - a).norm() < 1e-3 * a.norm()); // the same spring for small angles
    /// }
    /// # Ok::<(), isocomp::impedance::ImpedanceError>(())
    /// ```
    pub fn matched(
        kind: OrientationErrorKind,
        lambda_o: Vector3<f64>,
        r_v: &Rotation3<f64>,
    ) -> Result<Self, ImpedanceError> {
        check_co_coefficients(&lambda_o, "lambda_o")?;
        check_rotation(r_v, "R_v")?;
        let k = r_v.matrix()
            * Matrix3::from_diagonal(&super::compliance::pair_sums(&lambda_o))
            * r_v.matrix().transpose();
        let k = (k + k.transpose()) * 0.5;
        Ok(match kind {
            OrientationErrorKind::Geometric => Self::Geometric(lambda_o),
            OrientationErrorKind::QuaternionVector => Self::QuaternionVector(k),
            OrientationErrorKind::RotationVector => Self::RotationVector(k),
        })
    }

    /// The torque on the end-effector, world axes (see the module docs).
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite rotation.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Rotation3, Vector3};
    /// use isocomp::impedance::OrientationLaw;
    /// let k = Matrix3::identity() * 10.0;
    /// let r_r = Rotation3::from_scaled_axis(Vector3::z() * 2.0); // 2 rad about z from R_v = I
    /// let c = OrientationLaw::rotation_vector(k)?.restoring_torque(&r_r, &Rotation3::identity())?;
    /// assert!((c - Vector3::z() * -20.0).norm() < 1e-12);              // k θ
    /// let b = OrientationLaw::quaternion_vector(k)?.restoring_torque(&r_r, &Rotation3::identity())?;
    /// assert!((b.z + 20.0 * 1.0f64.sin()).abs() < 1e-12);               // 2 k sin(θ/2)
    /// # Ok::<(), isocomp::impedance::ImpedanceError>(())
    /// ```
    pub fn restoring_torque(
        &self,
        r_r: &Rotation3<f64>,
        r_v: &Rotation3<f64>,
    ) -> Result<Vector3<f64>, ImpedanceError> {
        check_rotation(r_r, "R_r")?;
        check_rotation(r_v, "R_v")?;
        Ok(match self {
            Self::Geometric(l) => {
                let (a, b) = (r_r.matrix(), r_v.matrix());
                (0..3).fold(Vector3::zeros(), |t, i| {
                    t + l[i] * a.column(i).cross(&b.column(i))
                })
            }
            Self::QuaternionVector(k) => {
                let e = error_of(r_r, r_v);
                k * (r_r * e.vector()) * 2.0
            }
            Self::RotationVector(k) => k * (r_r * (r_r.inverse() * r_v).scaled_axis()),
        })
    }

    /// The rotational stiffness `−∂τ/∂δ` (world axes) at `R_r` (see the module docs); not symmetric away from
    /// `R_r = R_v` in general.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite rotation.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Rotation3, Vector3};
    /// use isocomp::impedance::OrientationLaw;
    /// let k = Matrix3::identity() * 10.0;
    /// let r_r = Rotation3::from_scaled_axis(Vector3::z() * 2.0);
    /// let s = OrientationLaw::quaternion_vector(k)?.stiffness(&r_r, &Rotation3::identity())?;
    /// assert!((s[(2, 2)] - 10.0 * 1.0f64.cos()).abs() < 1e-12); // k cos(θ/2) about the error axis
    /// # Ok::<(), isocomp::impedance::ImpedanceError>(())
    /// ```
    pub fn stiffness(
        &self,
        r_r: &Rotation3<f64>,
        r_v: &Rotation3<f64>,
    ) -> Result<Matrix3<f64>, ImpedanceError> {
        check_rotation(r_r, "R_r")?;
        check_rotation(r_v, "R_v")?;
        Ok(match self {
            Self::Geometric(l) => {
                let (a, b) = (r_r.matrix(), r_v.matrix());
                (0..3).fold(Matrix3::zeros(), |s, i| {
                    let (er, ev) = (a.column(i), b.column(i));
                    s + (Matrix3::identity() * ev.dot(&er) - er * ev.transpose()) * l[i]
                })
            }
            Self::QuaternionVector(k) => {
                let e = error_of(r_r, r_v);
                k * (Matrix3::identity() * e.w + skew(&(r_r * e.vector())))
            }
            Self::RotationVector(k) => {
                let phi = r_r * (r_r.inverse() * r_v).scaled_axis();
                let w = skew(&phi);
                k * (Matrix3::identity() + w * 0.5 + w * w * beta(phi.norm()))
            }
        })
    }
}
