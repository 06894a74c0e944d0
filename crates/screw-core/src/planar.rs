//! Planar screws (Module 5, *Introduction to hybrid control of force and position*): twists `[δr_ox, δr_oy, δφ]`, wrenches and lines `[f_x, f_y, m_O]`, frame changes.
//!
//! ```text
//! pairing        w·t = f_x δr_x + f_y δr_y + m δφ
//! line           ŝ = [cos θ, sin θ, m_O],  m_O = b_x sin θ − b_y cos θ  for a line through b with direction θ
//! frame change   δD = E δD'',  δŵ = e δŵ'',  e⁻¹ = Eᵀ,  K'' = Eᵀ K E          (Module 5 §5.4)
//! E = [[1,0,b],[0,1,−a],[0,0,1]] R(φ),   e = [[1,0,0],[0,1,0],[−b,a,1]] R(φ),   R(φ) = [[c,−s,0],[s,c,0],[0,0,1]]
//! joint column   a revolute joint at (x, y) moves the origin by [y, −x, 1] δψ
//! ```
//! where `(a, b)` is the origin of the new frame `O''` in the old one and `φ` its rotation.
//!
//! Non-finite input, consistently with the spatial types (`Twist::new` / `Twist::try_new`): the plain helpers
//! are arithmetic and pass NaN/inf through (NaN in → NaN out, documented and tested); each has a `try_` form
//! that returns [`ScrewError::NonFinite`] for non-finite input or an overflowing result.
//!
//! ```
//! use nalgebra::Vector2;
//! use screw_core::{planar, ScrewError};
//! assert!(planar::line(&Vector2::new(f64::NAN, 0.0), 0.3).iter().any(|x| x.is_nan()));
//! assert_eq!(
//!     planar::try_line(&Vector2::new(f64::NAN, 0.0), 0.3),
//!     Err(ScrewError::NonFinite { what: "line point" })
//! );
//! ```

use crate::chain::check_finite;
use crate::ScrewError;
use nalgebra::{Matrix3, Vector2, Vector3};

/// A planar twist / infinitesimal displacement `[δr_ox, δr_oy, δφ]`, referred to the frame origin `O`.
///
/// ```
/// use screw_core::planar::PlanarTwist;
/// let rotate_about_o: PlanarTwist = PlanarTwist::new(0.0, 0.0, 1.0);
/// assert_eq!(rotate_about_o.z, 1.0);
/// ```
pub type PlanarTwist = Vector3<f64>;
/// A planar wrench `[f_x, f_y, m_O]`, moment about the frame origin `O`.
///
/// ```
/// use screw_core::planar::{line, PlanarWrench};
/// // A unit force along x through (0, 1): moment −1 about O.
/// let w: PlanarWrench = line(&nalgebra::Vector2::new(0.0, 1.0), 0.0);
/// assert!((w - PlanarWrench::new(1.0, 0.0, -1.0)).norm() < 1e-15);
/// ```
pub type PlanarWrench = Vector3<f64>;

/// The pairing of a planar wrench and twist, `f_x δr_x + f_y δr_y + m δφ`. NaN in → NaN out ([`try_pairing`]
/// checks).
///
/// ```
/// use nalgebra::Vector3;
/// assert_eq!(screw_core::planar::pairing(&Vector3::new(1.0, 2.0, 3.0), &Vector3::new(1.0, 1.0, 1.0)), 6.0);
/// ```
pub fn pairing(w: &PlanarWrench, t: &PlanarTwist) -> f64 {
    w.dot(t)
}

/// The unit line `ŝ = [cos θ, sin θ, b_x sin θ − b_y cos θ]` through `b` with direction angle `θ`: the wrench of
/// a unit force along the line, moment about `O`. NaN/inf in → NaN/inf out ([`try_line`] checks).
///
/// ```
/// use nalgebra::Vector2;
/// // Through B at polar (2, α) the moment is OB·sin(θ − α) (Module 5 appendix D).
/// let (ob, alpha, theta) = (2.0_f64, 0.3_f64, 1.1_f64);
/// let s = screw_core::planar::line(&Vector2::new(ob * alpha.cos(), ob * alpha.sin()), theta);
/// assert!((s.z - ob * (theta - alpha).sin()).abs() < 1e-15);
/// ```
pub fn line(b: &Vector2<f64>, theta: f64) -> PlanarWrench {
    let (s, c) = theta.sin_cos();
    Vector3::new(c, s, b.x * s - b.y * c)
}

/// The unit line through `from` towards `to`, with its length `|to − from|`.
///
/// # Errors
/// [`ScrewError::ZeroDirection`] if the points coincide, [`ScrewError::NonFinite`] for non-finite input or
/// when the length or the moment overflows.
///
/// ```
/// use nalgebra::Vector2;
/// let (s, l) = screw_core::planar::line_through(&Vector2::new(0.0, 1.0), &Vector2::new(2.0, 1.0)).unwrap();
/// assert_eq!(l, 2.0);
/// assert!((s - nalgebra::Vector3::new(1.0, 0.0, -1.0)).norm() < 1e-15);
/// ```
pub fn line_through(
    from: &Vector2<f64>,
    to: &Vector2<f64>,
) -> Result<(PlanarWrench, f64), ScrewError> {
    if !from.iter().chain(to.iter()).all(|x| x.is_finite()) {
        return Err(ScrewError::NonFinite {
            what: "line points",
        });
    }
    let d = to - from;
    // `hypot` does not overflow where |d|² would; `d` itself overflows for points ~f64::MAX apart.
    let l = d.x.hypot(d.y);
    if l == 0.0 {
        return Err(ScrewError::ZeroDirection { what: "line" });
    }
    let s = line(from, d.y.atan2(d.x));
    check_finite(s.as_slice(), "line (overflow)")?;
    check_finite(&[l], "line length (overflow)")?;
    Ok((s, l))
}

/// The rotation `R(φ) = [[c, −s, 0], [s, c, 0], [0, 0, 1]]`.
fn rotation(phi: f64) -> Matrix3<f64> {
    let (s, c) = phi.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// `E`, mapping displacements in the new frame `O''X''Y''` to the old frame: `δD = E δD''` (Module 5 eq. 5.10).
/// `(a, b)` is the new origin in the old frame, `phi` the new frame's rotation. NaN/inf in → NaN/inf out
/// ([`try_displacement_frame_change`] checks).
///
/// ```
/// let e_big = screw_core::planar::displacement_frame_change(0.3, -0.2, 0.7);
/// let e_small = screw_core::planar::wrench_frame_change(0.3, -0.2, 0.7);
/// assert!((e_small.try_inverse().unwrap() - e_big.transpose()).norm() < 1e-14); // e⁻¹ = Eᵀ
/// ```
pub fn displacement_frame_change(a: f64, b: f64, phi: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, b, 0.0, 1.0, -a, 0.0, 0.0, 1.0) * rotation(phi)
}

/// `e`, mapping wrenches in the new frame `O''X''Y''` to the old frame: `δŵ = e δŵ''` (Module 5 eq. 5.9).
/// NaN/inf in → NaN/inf out ([`try_wrench_frame_change`] checks).
///
/// ```
/// use nalgebra::Vector3;
/// // A unit force along x'' applied at O'' = (0, 1): about O its moment is −1.
/// let e = screw_core::planar::wrench_frame_change(0.0, 1.0, 0.0);
/// assert!((e * Vector3::new(1.0, 0.0, 0.0) - Vector3::new(1.0, 0.0, -1.0)).norm() < 1e-15);
/// ```
pub fn wrench_frame_change(a: f64, b: f64, phi: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -b, a, 1.0) * rotation(phi)
}

/// A 3×3 planar stiffness `δŵ = K δD` re-expressed in the new frame: `K'' = Eᵀ K E` (Module 5 §5.4).
/// NaN/inf in → NaN/inf out ([`try_stiffness_in_frame`] checks).
///
/// ```
/// use nalgebra::Matrix3;
/// let k = Matrix3::identity();
/// let k2 = screw_core::planar::stiffness_in_frame(&k, 0.0, 0.0, 0.5);
/// assert!((k2 - k).norm() < 1e-15); // a pure rotation leaves an isotropic stiffness unchanged
/// ```
pub fn stiffness_in_frame(k: &Matrix3<f64>, a: f64, b: f64, phi: f64) -> Matrix3<f64> {
    let e = displacement_frame_change(a, b, phi);
    e.transpose() * k * e
}

/// The planar Jacobian column `[y, −x, 1]` of a revolute joint at `(x, y)`: the displacement of the origin `O`
/// (and the rotation) per unit joint rotation. NaN in → NaN out ([`try_revolute_column`] checks).
///
/// ```
/// use nalgebra::Vector2;
/// assert_eq!(screw_core::planar::revolute_column(&Vector2::new(1.0, 2.0)), nalgebra::Vector3::new(2.0, -1.0, 1.0));
/// ```
pub fn revolute_column(joint: &Vector2<f64>) -> PlanarTwist {
    Vector3::new(joint.y, -joint.x, 1.0)
}

/// [`pairing`], checked.
///
/// # Errors
/// [`ScrewError::NonFinite`] for non-finite input, or when the sum overflows.
///
/// ```
/// use nalgebra::Vector3;
/// use screw_core::planar::try_pairing;
/// assert_eq!(try_pairing(&Vector3::new(1.0, 2.0, 3.0), &Vector3::new(1.0, 1.0, 1.0)), Ok(6.0));
/// assert!(try_pairing(&Vector3::new(f64::NAN, 0.0, 0.0), &Vector3::zeros()).is_err());
/// ```
pub fn try_pairing(w: &PlanarWrench, t: &PlanarTwist) -> Result<f64, ScrewError> {
    check_finite(w.as_slice(), "planar wrench")?;
    check_finite(t.as_slice(), "planar twist")?;
    let p = pairing(w, t);
    check_finite(&[p], "pairing (overflow)")?;
    Ok(p)
}

/// [`line()`], checked.
///
/// # Errors
/// [`ScrewError::NonFinite`] for a non-finite point or angle, or an overflowing moment.
///
/// ```
/// use nalgebra::Vector2;
/// use screw_core::planar::{line, try_line};
/// let b = Vector2::new(0.0, 1.0);
/// assert_eq!(try_line(&b, 0.0).unwrap(), line(&b, 0.0));
/// assert!(try_line(&b, f64::INFINITY).is_err());
/// assert!(try_line(&Vector2::new(f64::MAX, -f64::MAX), 1.0).is_err()); // the moment overflows
/// ```
pub fn try_line(b: &Vector2<f64>, theta: f64) -> Result<PlanarWrench, ScrewError> {
    check_finite(b.as_slice(), "line point")?;
    check_finite(&[theta], "line angle")?;
    let s = line(b, theta);
    check_finite(s.as_slice(), "line (overflow)")?;
    Ok(s)
}

/// [`displacement_frame_change`], checked.
///
/// # Errors
/// [`ScrewError::NonFinite`] for a non-finite origin or angle.
///
/// ```
/// use screw_core::planar::{displacement_frame_change, try_displacement_frame_change};
/// assert_eq!(try_displacement_frame_change(0.3, -0.2, 0.7).unwrap(), displacement_frame_change(0.3, -0.2, 0.7));
/// assert!(try_displacement_frame_change(f64::NAN, 0.0, 0.0).is_err());
/// ```
pub fn try_displacement_frame_change(a: f64, b: f64, phi: f64) -> Result<Matrix3<f64>, ScrewError> {
    check_finite(&[a, b, phi], "frame change (a, b, phi)")?;
    Ok(displacement_frame_change(a, b, phi))
}

/// [`wrench_frame_change`], checked.
///
/// # Errors
/// [`ScrewError::NonFinite`] for a non-finite origin or angle.
///
/// ```
/// use screw_core::planar::try_wrench_frame_change;
/// assert!(try_wrench_frame_change(0.0, 1.0, 0.0).is_ok());
/// assert!(try_wrench_frame_change(0.0, f64::INFINITY, 0.0).is_err());
/// ```
pub fn try_wrench_frame_change(a: f64, b: f64, phi: f64) -> Result<Matrix3<f64>, ScrewError> {
    check_finite(&[a, b, phi], "frame change (a, b, phi)")?;
    Ok(wrench_frame_change(a, b, phi))
}

/// [`stiffness_in_frame`], checked.
///
/// # Errors
/// [`ScrewError::NonFinite`] for a non-finite stiffness, origin or angle, or an overflowing result.
///
/// ```
/// use nalgebra::Matrix3;
/// use screw_core::planar::try_stiffness_in_frame;
/// let k = Matrix3::identity();
/// assert!(try_stiffness_in_frame(&k, 0.1, 0.2, 0.5).is_ok());
/// assert!(try_stiffness_in_frame(&(k * f64::NAN), 0.1, 0.2, 0.5).is_err());
/// assert!(try_stiffness_in_frame(&k, 1e200, 0.0, 0.0).is_err()); // K'' overflows
/// ```
pub fn try_stiffness_in_frame(
    k: &Matrix3<f64>,
    a: f64,
    b: f64,
    phi: f64,
) -> Result<Matrix3<f64>, ScrewError> {
    check_finite(k.as_slice(), "planar stiffness")?;
    check_finite(&[a, b, phi], "frame change (a, b, phi)")?;
    let k2 = stiffness_in_frame(k, a, b, phi);
    check_finite(k2.as_slice(), "stiffness in frame (overflow)")?;
    Ok(k2)
}

/// [`revolute_column`], checked.
///
/// # Errors
/// [`ScrewError::NonFinite`] for a non-finite joint position.
///
/// ```
/// use nalgebra::Vector2;
/// use screw_core::planar::try_revolute_column;
/// assert!(try_revolute_column(&Vector2::new(1.0, 2.0)).is_ok());
/// assert!(try_revolute_column(&Vector2::new(f64::NAN, 2.0)).is_err());
/// ```
pub fn try_revolute_column(joint: &Vector2<f64>) -> Result<PlanarTwist, ScrewError> {
    check_finite(joint.as_slice(), "joint position")?;
    Ok(revolute_column(joint))
}
