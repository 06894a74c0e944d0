//! Which kinds of isotropic compliance (Verotti et al. 2016 §4–8, Table 1) a compliance shows for a given wrench.
//!
//! For a wrench `w = [f; m]` at the compliance's reference point `P` and its twist `t = C w = [δp; δθ]`:
//!
//! ```text
//! E(3)     δp ∥ f                                        (translational isotropy of earlier work)
//! local    δp ∥ f  and  δθ ∥ m                            (§6, eq. 11–12)
//! screw    twist axis ∥ wrench axis  (δθ ∥ f)             (§7, eq. 28)
//! screw-A  screw, and the two axes coincide               (§7.3.1)
//! screw-B  screw-A, and the common axis passes through P  (§7.3.2)
//! ```
//!
//! "∥" is parallelism of lines: the reported angle is `atan2(|a × b|, |a · b|)` in degrees, in `[0°, 90°]`, and
//! a verdict holds when it is at most [`ClassifyParams::angle_tol_deg`]. A part of a 6-vector counts as zero when
//! its norm is at most [`ClassifyParams::zero_tol`] times a scale (the 6-norm of `w` for `f`, `m`; `‖C‖_F |w|`
//! for `δp`, `δθ`). Two zero vectors are parallel (a pure moment on a local compliance gives no displacement);
//! a zero and a non-zero vector are not. Distances are compared with a tolerance that grows with the pitch of
//! the axis (see [`ClassifyParams::distance_tol`]). Axis verdicts need finite pitches: a pure couple or a pure translation
//! has no axis, so the screw verdicts are then `false` and the axis quantities `None`.
//!
//! ```
//! use isocomp::classify::{classify, ClassifyParams};
//! use nalgebra::{Matrix6, Point3, Vector3, Vector6};
//! use screw_core::{Compliance, Wrench};
//! let c = Compliance::new(Matrix6::from_diagonal(&Vector6::new(2e-3, 2e-3, 2e-3, 1.7e-3, 1.7e-3, 1.7e-3)), Point3::origin());
//! let w = Wrench::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.5, 0.0), Point3::origin());
//! let v = classify(&c, &w, &ClassifyParams::default()).unwrap();
//! assert!(v.e3 && v.local && !v.screw); // the moment is not along the force: the axes are skew
//! ```

use crate::synthesis::IsotropyKind;
use crate::IsotropyError;
use nalgebra::{Matrix3, Matrix6, Vector3};
use screw_core::{Compliance, Line, Screw, Twist, Wrench};

/// Tolerances of [`classify`].
///
/// ```
/// use isocomp::classify::ClassifyParams;
/// let p = ClassifyParams { angle_tol_deg: 0.1, ..Default::default() };
/// assert_eq!(p.distance_tol, ClassifyParams::default().distance_tol);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassifyParams {
    /// Largest angle between two lines still called parallel, degrees. Default `1e-4°` (about 1.7e-6 rad): far
    /// above the rounding error of a synthesised compliance away from singularity, far below anything
    /// physically meaningful.
    pub angle_tol_deg: f64,
    /// Largest distance between two axes (or from `P` to an axis) still called coincident (or through `P`),
    /// metres, for a zero pitch. Default `1e-8` m. The tolerance actually applied to an axis of pitch `h` is
    /// `distance_tol + |h| sin(angle_tol)`: an angular error `α` of the rotation (or moment) moves the computed
    /// axis by about `|h| α`, so a large-pitch twist locates its axis less precisely.
    pub distance_tol: f64,
    /// Relative size below which a force, moment, displacement or rotation counts as zero. Default `1e-6`,
    /// about `sin(1e-4°)`: a part smaller than that, relative to the whole, would tilt the other part by less
    /// than the angle tolerance, so calling it zero is consistent with [`ClassifyParams::angle_tol_deg`].
    pub zero_tol: f64,
}

impl Default for ClassifyParams {
    fn default() -> Self {
        Self {
            angle_tol_deg: 1e-4,
            distance_tol: 1e-8,
            zero_tol: 1e-6,
        }
    }
}

/// The verdicts of [`classify`] and the angles and distances behind them.
///
/// ```
/// use isocomp::classify::{classify, ClassifyParams};
/// use isocomp::synthesis::IsotropyKind;
/// use nalgebra::{Matrix6, Point3, Vector3};
/// use screw_core::{Compliance, Wrench};
/// // A wrench along its own axis through P, on a scalar compliance: every kind holds.
/// let c = Compliance::new(Matrix6::identity(), Point3::origin());
/// let w = Wrench::new(Vector3::z(), Vector3::z() * 0.3, Point3::origin());
/// let v = classify(&c, &w, &ClassifyParams::default()).unwrap();
/// assert!(v.holds(IsotropyKind::ScrewB) && v.holds(IsotropyKind::Local));
/// assert_eq!(v.twist_pitch, Some(1.0 / 0.3));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classification {
    /// The wrench, referred to the compliance's point `P`.
    pub wrench: Wrench,
    /// The twist `C w` at `P`.
    pub twist: Twist,
    /// `δp ∥ f`.
    pub e3: bool,
    /// `δp ∥ f` and `δθ ∥ m`.
    pub local: bool,
    /// Twist axis parallel to the wrench axis.
    pub screw: bool,
    /// Twist and wrench axes coincident.
    pub screw_a: bool,
    /// Twist and wrench axes coincident and through `P`.
    pub screw_b: bool,
    /// Angle between `f` and `δp`, degrees in `[0, 90]`; `None` if either is zero.
    pub force_displacement_deg: Option<f64>,
    /// Angle between `m` and `δθ`, degrees in `[0, 90]`; `None` if either is zero.
    pub moment_rotation_deg: Option<f64>,
    /// Angle between the wrench axis and the twist axis, degrees in `[0, 90]`; `None` without both axes.
    pub axes_deg: Option<f64>,
    /// Shortest distance between the two axes, metres; `None` without both axes.
    pub axes_distance: Option<f64>,
    /// Distance from `P` to the wrench axis (`|p|`), metres; `None` without a wrench axis.
    pub wrench_axis_distance: Option<f64>,
    /// Distance from `P` to the twist axis (`|r|`), metres; `None` without a twist axis.
    pub twist_axis_distance: Option<f64>,
    /// The wrench pitch `λ = f·m / |f|²`, metres; `None` for a pure couple or zero wrench.
    pub wrench_pitch: Option<f64>,
    /// The twist pitch `ν = δθ·δp / |δθ|²`, metres; `None` for a pure translation or no motion.
    pub twist_pitch: Option<f64>,
}

impl Classification {
    /// Whether the verdict of `kind` holds.
    pub fn holds(&self, kind: IsotropyKind) -> bool {
        match kind {
            IsotropyKind::Local => self.local,
            IsotropyKind::Screw => self.screw,
            IsotropyKind::ScrewA => self.screw_a,
            IsotropyKind::ScrewB => self.screw_b,
        }
    }
}

/// The angle between the lines spanned by `a` and `b`, degrees in `[0, 90]` (`atan2` form: accurate near 0).
pub(crate) fn line_angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    // The angle is scale-free: divide by the largest components first, so that `a × b` and `a · b` of
    // vectors beyond ~1e154 do not overflow to inf (and atan2(inf, inf) to NaN).
    let unit_scale = |v: &Vector3<f64>| {
        let s = v.amax();
        if s > 0.0 {
            v / s
        } else {
            *v
        }
    };
    let (a, b) = (unit_scale(a), unit_scale(b));
    a.cross(&b).norm().atan2(a.dot(&b).abs()).to_degrees()
}

/// Parallelism of two vectors with zero detection: `(holds, angle)`.
fn parallel(
    a: &Vector3<f64>,
    a_scale: f64,
    b: &Vector3<f64>,
    b_scale: f64,
    p: &ClassifyParams,
) -> (bool, Option<f64>) {
    let a_zero = a.norm() <= p.zero_tol * a_scale;
    let b_zero = b.norm() <= p.zero_tol * b_scale;
    match (a_zero, b_zero) {
        (true, true) => (true, None),
        (true, false) | (false, true) => (false, None),
        (false, false) => {
            let angle = line_angle_deg(a, b);
            (angle <= p.angle_tol_deg, Some(angle))
        }
    }
}

/// Shortest distance between two lines (parallel lines: the distance from a point of one to the other).
pub(crate) fn line_distance(l1: &Line, l2: &Line) -> f64 {
    let n = l1.direction.cross(&l2.direction);
    let gap = l2.point - l1.point;
    // Below this sine the lines are parallel for the purpose of the formula (the common normal is ill-defined).
    if n.norm() < 1e-12 {
        l1.distance_to(&l2.point)
    } else {
        gap.dot(&n).abs() / n.norm()
    }
}

/// Treat a tiny primary part (relative to `zero_tol`) as exactly zero before the screw decomposition, so that
/// rounding noise does not invent an axis far away.
fn screw_of(primary: &Vector3<f64>, scale: f64, p: &ClassifyParams) -> bool {
    primary.norm() > p.zero_tol * scale
}

/// Classify the compliance `c` for the wrench `w` (moved to `c.point` first): compute `t = C w` and decide
/// E(3), local, screw, screw-A and screw-B, with the angles and distances behind each verdict.
///
/// # Errors
/// [`IsotropyError::NonFinite`] for a non-finite compliance, wrench or tolerance; [`IsotropyError::NonPositive`]
/// for a negative tolerance.
///
/// ```
/// use isocomp::classify::{classify, ClassifyParams};
/// use nalgebra::{Matrix6, Point3, Vector3};
/// use screw_core::{Compliance, Wrench};
/// let mut m = Matrix6::identity();
/// m[(0, 1)] = 0.2; // couples x and y displacement: not isotropic
/// m[(1, 0)] = 0.2;
/// let c = Compliance::new(m, Point3::origin());
/// let w = Wrench::new(Vector3::x(), Vector3::zeros(), Point3::origin());
/// let v = classify(&c, &w, &ClassifyParams::default()).unwrap();
/// assert!(!v.e3);
/// assert!((v.force_displacement_deg.unwrap() - 0.2f64.atan().to_degrees()).abs() < 1e-9);
/// ```
pub fn classify(
    c: &Compliance,
    w: &Wrench,
    params: &ClassifyParams,
) -> Result<Classification, IsotropyError> {
    if !c
        .matrix
        .iter()
        .chain(c.point.coords.iter())
        .all(|x| x.is_finite())
    {
        return Err(IsotropyError::NonFinite { what: "compliance" });
    }
    if !w.is_finite() {
        return Err(IsotropyError::NonFinite { what: "wrench" });
    }
    for (what, value) in [
        ("angle_tol_deg", params.angle_tol_deg),
        ("distance_tol", params.distance_tol),
        ("zero_tol", params.zero_tol),
    ] {
        if !value.is_finite() {
            return Err(IsotropyError::NonFinite { what });
        }
        if value < 0.0 {
            return Err(IsotropyError::NonPositive { what, value });
        }
    }
    let w = w.at(c.point);
    let t = c.twist(&w);
    // Finite inputs can overflow in the shift to c.point or in C w: refuse instead of classifying inf/NaN.
    if !w
        .to_vector()
        .iter()
        .chain(t.to_vector().iter())
        .all(|x| x.is_finite())
    {
        return Err(IsotropyError::NonFinite {
            what: "twist C w (overflow)",
        });
    }
    let w_scale = w.to_vector().norm();
    let t_scale = c.matrix.norm() * w_scale;
    let (e3, force_displacement_deg) = parallel(&w.linear, w_scale, &t.linear, t_scale, params);
    let (mr, moment_rotation_deg) = parallel(&w.angular, w_scale, &t.angular, t_scale, params);

    // Decompose only parts that are not rounding noise (see `screw_of`); both inputs are finite here.
    let wrench_screw = if screw_of(&w.linear, w_scale, params) {
        w.screw().ok()
    } else {
        None
    };
    let twist_screw = if screw_of(&t.angular, t_scale, params) {
        t.screw().ok()
    } else {
        None
    };
    let finite = |s: Option<Screw>| match s {
        Some(Screw::Finite { axis, pitch, .. }) => Some((axis, pitch)),
        _ => None,
    };
    let wa = finite(wrench_screw);
    let ta = finite(twist_screw);
    let wrench_axis_distance = wa.map(|(l, _)| l.distance_to(&c.point));
    let twist_axis_distance = ta.map(|(l, _)| l.distance_to(&c.point));
    let (axes_deg, axes_distance) = match (wa, ta) {
        (Some((lw, _)), Some((lt, _))) => (
            Some(line_angle_deg(&lw.direction, &lt.direction)),
            Some(line_distance(&lw, &lt)),
        ),
        _ => (None, None),
    };
    let screw = axes_deg.is_some_and(|a| a <= params.angle_tol_deg);
    // An angular error α of δθ (or m) moves the computed axis by about |pitch|·α: the distance tolerance of an
    // axis grows with its pitch, at the same α the parallelism verdicts accept.
    let sin_tol = params.angle_tol_deg.to_radians().sin();
    let wrench_tol = params.distance_tol + sin_tol * wa.map_or(0.0, |(_, p)| p.abs());
    let twist_tol = params.distance_tol + sin_tol * ta.map_or(0.0, |(_, p)| p.abs());
    let screw_a = screw && axes_distance.is_some_and(|d| d <= wrench_tol.max(twist_tol));
    let screw_b = screw_a
        && wrench_axis_distance.is_some_and(|d| d <= wrench_tol)
        && twist_axis_distance.is_some_and(|d| d <= twist_tol);
    // Norms of finite vectors beyond ~1e154 overflow: refuse rather than report a NaN angle or distance.
    if [
        force_displacement_deg,
        moment_rotation_deg,
        axes_deg,
        axes_distance,
        wrench_axis_distance,
        twist_axis_distance,
    ]
    .iter()
    .flatten()
    .any(|v| v.is_nan())
    {
        return Err(IsotropyError::NonFinite {
            what: "classification (overflow)",
        });
    }
    Ok(Classification {
        wrench: w,
        twist: t,
        e3,
        local: e3 && mr,
        screw,
        screw_a,
        screw_b,
        force_displacement_deg,
        moment_rotation_deg,
        axes_deg,
        axes_distance,
        wrench_axis_distance,
        twist_axis_distance,
        wrench_pitch: wa.map(|(_, p)| p),
        twist_pitch: ta.map(|(_, p)| p),
    })
}

/// Default relative tolerance of [`local_form`]: the same `1e-6` as [`ClassifyParams::zero_tol`] (a coupling
/// term that small tilts a twist by less than the default angle tolerance).
pub const LOCAL_FORM_TOL: f64 = 1e-6;

/// Whether a 6×6 compliance (or stiffness) has the local form `diag(c_d I, c_r I)` (Verotti et al. 2016 eq. 20), and with
/// which `(c_d, c_r)`, at the default relative tolerance [`LOCAL_FORM_TOL`]; see [`local_form_tol`].
///
/// ```
/// use isocomp::classify::local_form;
/// use nalgebra::{Matrix6, Vector6};
/// let c = Matrix6::from_diagonal(&Vector6::new(2.0, 2.0, 2.0, 1.7, 1.7, 1.7)) * 1e-3;
/// let (cd, cr) = local_form(&c).unwrap();
/// assert!((cd - 2e-3).abs() < 1e-18 && (cr - 1.7e-3).abs() < 1e-18);
/// assert!(local_form(&Matrix6::from_diagonal(&Vector6::new(1.0, 2.0, 1.0, 1.0, 1.0, 1.0))).is_none());
/// ```
pub fn local_form(m: &Matrix6<f64>) -> Option<(f64, f64)> {
    local_form_tol(m, LOCAL_FORM_TOL)
}

/// [`local_form`] with relative tolerance `tol`: `c_d = tr(A)/3`, `c_r = tr(B)/3`, and the matrix is local when
/// `max|A − c_d I| ≤ tol |c_d|`, `max|B − c_r I| ≤ tol |c_r|` and both off-diagonal blocks have entries at most
/// `tol sqrt(|c_d c_r|)` (the unit-consistent scale of a coupling block). `None` for non-finite input.
///
/// ```
/// use isocomp::classify::local_form_tol;
/// use nalgebra::Matrix6;
/// let mut c = Matrix6::identity();
/// c[(0, 4)] = 1e-6;
/// assert!(local_form_tol(&c, 1e-9).is_none());
/// assert!(local_form_tol(&c, 1e-5).is_some());
/// ```
pub fn local_form_tol(m: &Matrix6<f64>, tol: f64) -> Option<(f64, f64)> {
    if !m.iter().all(|x| x.is_finite()) || tol.is_nan() || tol < 0.0 {
        return None;
    }
    let a: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into();
    let b: Matrix3<f64> = m.fixed_view::<3, 3>(3, 3).into();
    let c_d = a.trace() / 3.0;
    let c_r = b.trace() / 3.0;
    let coupling = tol * (c_d * c_r).abs().sqrt();
    let ok = (a - Matrix3::identity() * c_d).amax() <= tol * c_d.abs()
        && (b - Matrix3::identity() * c_r).amax() <= tol * c_r.abs()
        && m.fixed_view::<3, 3>(0, 3).amax() <= coupling
        && m.fixed_view::<3, 3>(3, 0).amax() <= coupling;
    ok.then_some((c_d, c_r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector6};

    fn local_c() -> Compliance {
        Compliance::new(
            Matrix6::from_diagonal(&Vector6::new(2e-3, 2e-3, 2e-3, 1.7e-3, 1.7e-3, 1.7e-3)),
            Point3::new(0.3, -0.2, 0.5),
        )
    }

    #[test]
    fn pure_moment_on_local_compliance_is_local() {
        let w = Wrench::new(
            Vector3::zeros(),
            Vector3::new(0.0, 0.0, 0.5),
            local_c().point,
        );
        let v = classify(&local_c(), &w, &ClassifyParams::default()).unwrap();
        assert!(v.e3 && v.local);
        assert_eq!(v.force_displacement_deg, None);
        assert!(!v.screw && v.axes_deg.is_none() && v.wrench_pitch.is_none());
    }

    #[test]
    fn local_twist_axis_offset_matches_eq27() {
        // Wrench at P: f = φ ĵ, m = φ(λ ĵ + p k̂) with p = p î (eq. 21); eq. 27: r = −(c_d/c_r) p/(λ²+p²) î.
        let (phi, lambda, p) = (2.0, 0.1, 0.3);
        let c = local_c();
        let w = Wrench::new(
            Vector3::y() * phi,
            (Vector3::y() * lambda + Vector3::z() * p) * phi,
            c.point,
        );
        let v = classify(&c, &w, &ClassifyParams::default()).unwrap();
        let r = -(2e-3 / 1.7e-3) * p / (lambda * lambda + p * p);
        assert!((v.twist_axis_distance.unwrap() - r.abs()).abs() < 1e-12);
        let t = v.twist;
        let rv = t.angular.cross(&t.linear) / t.angular.norm_squared();
        assert!((rv - Vector3::x() * r).norm() < 1e-12);
        assert!(v.local && !v.screw);
    }

    #[test]
    fn negative_tolerance_is_refused() {
        let p = ClassifyParams {
            zero_tol: -1.0,
            ..Default::default()
        };
        let w = Wrench::zero(Point3::origin());
        assert!(matches!(
            classify(&local_c(), &w, &p),
            Err(IsotropyError::NonPositive {
                what: "zero_tol",
                ..
            })
        ));
        let mut c = local_c();
        c.matrix[(1, 2)] = f64::NAN;
        assert!(matches!(
            classify(&c, &w, &ClassifyParams::default()),
            Err(IsotropyError::NonFinite { what: "compliance" })
        ));
    }
}
