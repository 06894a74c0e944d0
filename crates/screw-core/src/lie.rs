//! The exponential and logarithm of the rigid motions: SO(3), SE(3) and the planar SE(2), linear-first.
//!
//! A twist `ξ = [v; ω]` (linear part first, as everywhere in this crate) integrated for unit time from the
//! identity gives the rigid motion
//!
//! ```text
//! exp(ξ) = [ R  V v ]      R = exp(S(ω)) = I + sin θ S(u) + (1 − cos θ) S(u)²          (Rodrigues)
//!          [ 0   1  ]      V = I + (1 − cos θ)/θ S(u) + (θ − sin θ)/θ S(u)²,   θ = |ω|, u = ω/θ
//! ```
//!
//! and `log` is its inverse, with `|ω| ≤ π` (at exactly `π` either axis sense is a logarithm; the one returned
//! is the one of the rotation's quaternion in the hemisphere `w ≥ 0`). `H · exp(ε ξ)` moves a frame `H` along the body twist `ξ`; the
//! finite-difference checks of the impedance potential perturb poses this way.
//!
//! The planar case: `ξ = [v_x, v_y, ω]` gives a rotation by `ω` and the translation `V v` with
//! `V = [[sin ω/ω, −(1 − cos ω)/ω], [(1 − cos ω)/ω, sin ω/ω]]`.
//!
//! Near `θ = 0` the coefficients are evaluated by their Taylor series, so the maps are smooth there and exact to
//! rounding at the identity.
//!
//! ```
//! use nalgebra::Vector6;
//! use screw_core::lie::{se3_exp, se3_log};
//! let xi = Vector6::new(0.1, -0.2, 0.3, 0.4, 0.5, -0.6);
//! let back = se3_log(&se3_exp(&xi).unwrap());
//! assert!((back - xi).norm() < 1e-14);
//! ```

use crate::ScrewError;
use nalgebra::{
    Isometry2, Isometry3, Matrix2, Matrix3, Rotation3, Translation3, UnitComplex, UnitQuaternion,
    Vector2, Vector3, Vector6,
};

/// Below this angle the coefficients of `V` and `V⁻¹` are taken from their Taylor series (the closed forms
/// cancel catastrophically); at `1e-4` the first neglected term is below `1e-17`.
const SMALL_ANGLE: f64 = 1e-4;

/// `S(v)`, the skew matrix with `S(v) x = v × x`.
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    v.cross_matrix()
}

/// The rotation `exp(S(ω))` of a rotation vector `ω` (axis × angle).
///
/// # Errors
/// [`ScrewError::NonFinite`] if `ω` is not finite or its norm overflows.
///
/// ```
/// use nalgebra::Vector3;
/// let r = screw_core::lie::so3_exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)).unwrap();
/// assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
/// ```
pub fn so3_exp(omega: &Vector3<f64>) -> Result<Rotation3<f64>, ScrewError> {
    if !omega.norm().is_finite() {
        return Err(ScrewError::NonFinite {
            what: "rotation vector",
        });
    }
    Ok(Rotation3::from_scaled_axis(*omega))
}

/// The rotation vector `ω` (axis × angle, `|ω| ≤ π`) of a rotation: the logarithm of SO(3), through the unit
/// quaternion (accurate for small and for large angles alike).
///
/// ```
/// use nalgebra::{Rotation3, Vector3};
/// let w = Vector3::new(0.3, -0.2, 0.1);
/// assert!((screw_core::lie::so3_log(&Rotation3::from_scaled_axis(w)) - w).norm() < 1e-15);
/// ```
pub fn so3_log(rotation: &Rotation3<f64>) -> Vector3<f64> {
    quaternion_log(&UnitQuaternion::from_rotation_matrix(rotation))
}

/// The rotation vector of a unit quaternion `(w, v)`: `2 atan2(|v|, |w|) v/|v|` in the hemisphere `w ≥ 0`.
/// `atan2` keeps full relative accuracy at small angles, where `2 acos(w)` loses half the digits.
fn quaternion_log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, v) = (q.scalar(), q.vector().into_owned());
    let (w, v) = if w < 0.0 { (-w, -v) } else { (w, v) };
    let s = v.norm();
    if s == 0.0 {
        return Vector3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}

/// The rigid motion `exp(ξ)` of a linear-first twist `ξ = [v; ω]` (see the module docs for the formula).
///
/// # Errors
/// [`ScrewError::NonFinite`] if `ξ` is not finite, or the rotation angle or the translation overflows.
///
/// ```
/// use nalgebra::Vector6;
/// use std::f64::consts::PI;
/// // A screw motion of pitch 0: half a turn about z, with v = ω × (axis point), axis through (1, 0, 0).
/// let xi = Vector6::new(0.0, -PI, 0.0, 0.0, 0.0, PI);
/// let h = screw_core::lie::se3_exp(&xi).unwrap();
/// assert!((h.translation.vector - nalgebra::Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-14);
/// ```
pub fn se3_exp(xi: &Vector6<f64>) -> Result<Isometry3<f64>, ScrewError> {
    let nonfinite = ScrewError::NonFinite { what: "twist" };
    if !xi.iter().all(|x| x.is_finite()) {
        return Err(nonfinite);
    }
    let v = Vector3::new(xi[0], xi[1], xi[2]);
    let w = Vector3::new(xi[3], xi[4], xi[5]);
    let theta = w.norm();
    if !theta.is_finite() {
        return Err(nonfinite);
    }
    let rotation = UnitQuaternion::from_scaled_axis(w);
    let p = if theta < SMALL_ANGLE {
        // V = I + a S(ω) + b S(ω)², a = (1 − cos θ)/θ², b = (θ − sin θ)/θ³, by their series.
        let t2 = theta * theta;
        let (a, b) = (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0);
        let s = skew(&w);
        v + a * (s * v) + b * (s * (s * v))
    } else {
        // With the unit axis every coefficient stays bounded for any angle; 1 − cos θ = 2 sin²(θ/2) does not
        // cancel at small θ.
        let u = skew(&(w / theta));
        let half_sin = (0.5 * theta).sin();
        v + (2.0 * half_sin * half_sin / theta) * (u * v)
            + ((theta - theta.sin()) / theta) * (u * (u * v))
    };
    if !p.iter().all(|x| x.is_finite()) {
        return Err(nonfinite);
    }
    Ok(Isometry3::from_parts(Translation3::from(p), rotation))
}

/// The linear-first twist `ξ = [v; ω]` with `exp(ξ) = motion`, `|ω| ≤ π`: the logarithm of SE(3).
///
/// `v = V⁻¹ p` with `V⁻¹ = I − ½ S(ω) + c S(ω)²`, `c = (1 − (θ/2) cot(θ/2)) / θ²`
/// (`= 1/12 + θ²/720 + θ⁴/30240 + …`, the series used below `θ = 10⁻²`, where the closed form cancels).
///
/// ```
/// use nalgebra::{Isometry3, Vector3};
/// let h = Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::zeros());
/// let xi = screw_core::lie::se3_log(&h);
/// assert_eq!(xi.as_slice(), &[1.0, 2.0, 3.0, 0.0, 0.0, 0.0]);
/// ```
pub fn se3_log(motion: &Isometry3<f64>) -> Vector6<f64> {
    let w = quaternion_log(&motion.rotation);
    let p = motion.translation.vector;
    let theta = w.norm();
    let s = skew(&w);
    let t2 = theta * theta;
    let c = if theta < 1e-2 {
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    } else {
        let half = 0.5 * theta;
        (1.0 - half / half.tan()) / t2
    };
    let v = p - 0.5 * (s * p) + c * (s * (s * p));
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

/// The planar rigid motion `exp(ξ)` of a planar twist `ξ = [v_x, v_y, ω]` (see the module docs).
///
/// # Errors
/// [`ScrewError::NonFinite`] if `ξ` is not finite or the translation overflows.
///
/// ```
/// use nalgebra::Vector3;
/// use std::f64::consts::PI;
/// // Half a turn about the point (1, 0): v = ω × (−c) = (0, −π).
/// let h = screw_core::lie::se2_exp(&Vector3::new(0.0, -PI, PI)).unwrap();
/// assert!((h.translation.vector - nalgebra::Vector2::new(2.0, 0.0)).norm() < 1e-14);
/// ```
pub fn se2_exp(xi: &Vector3<f64>) -> Result<Isometry2<f64>, ScrewError> {
    let nonfinite = ScrewError::NonFinite {
        what: "planar twist",
    };
    if !xi.iter().all(|x| x.is_finite()) {
        return Err(nonfinite);
    }
    let w = xi[2];
    let (sin_over, one_minus_cos_over) = if w.abs() < SMALL_ANGLE {
        (1.0 - w * w / 6.0, w / 2.0 - w * w * w / 24.0)
    } else {
        let half_sin = (0.5 * w).sin();
        (w.sin() / w, 2.0 * half_sin * half_sin / w)
    };
    let v = Matrix2::new(sin_over, -one_minus_cos_over, one_minus_cos_over, sin_over)
        * Vector2::new(xi[0], xi[1]);
    if !v.iter().all(|x| x.is_finite()) {
        return Err(nonfinite);
    }
    Ok(Isometry2::from_parts(v.into(), UnitComplex::new(w)))
}

/// The planar twist `ξ = [v_x, v_y, ω]` with `exp(ξ) = motion`, `|ω| ≤ π`: the logarithm of SE(2).
///
/// ```
/// use nalgebra::{Isometry2, Vector2, Vector3};
/// let xi = Vector3::new(0.2, -0.1, 0.7);
/// let back = screw_core::lie::se2_log(&screw_core::lie::se2_exp(&xi).unwrap());
/// assert!((back - xi).norm() < 1e-15);
/// ```
pub fn se2_log(motion: &Isometry2<f64>) -> Vector3<f64> {
    let w = motion.rotation.angle();
    let p = motion.translation.vector;
    // V⁻¹ = (1 / (a² + b²)) [[a, b], [−b, a]] with a = sin ω/ω, b = (1 − cos ω)/ω; in closed form
    // V⁻¹ = [[½ω cot(½ω), ½ω], [−½ω, ½ω cot(½ω)]].
    let half = 0.5 * w;
    let a = if half.abs() < SMALL_ANGLE {
        1.0 - half * half / 3.0
    } else {
        half / half.tan()
    };
    let v = Matrix2::new(a, half, -half, a) * p;
    Vector3::new(v.x, v.y, w)
}
