//! Screw decomposition of twists and wrenches: axis, pitch, magnitude; Plücker lines.
//!
//! ```text
//! wrench w = [f; m] at P, f ≠ 0:   λ = f·m / |f|²,   p = f × m / |f|²  (axis point nearest P, relative to P)
//!                                   m = λ f + p × f,  magnitude φ = |f|
//! twist  t = [δp; δθ] at P, δθ ≠ 0: ν = δθ·δp / |δθ|², r = δθ × δp / |δθ|²
//!                                   δp = ν δθ + r × δθ, magnitude Θ = |δθ|
//! ```
//! `f = 0, m ≠ 0` is a pure couple and `δθ = 0, δp ≠ 0` a pure translation: both are
//! [`Screw::InfinitePitch`]; the zero vector is [`Screw::Zero`]. None of these is NaN.

use crate::{ScrewError, Twist, Wrench};
use nalgebra::{Point3, Unit, Vector3};

/// A directed line in space: a unit direction and the point of the line nearest some reference point.
///
/// Plücker coordinates `(ŝ, s₀)` with `s₀ = point × ŝ` are available through [`Line::moment`].
///
/// ```
/// use nalgebra::{Point3, Vector3};
/// use screw_core::Line;
/// let l = Line::try_new(Vector3::new(0.0, 0.0, 2.0), Point3::new(1.0, 0.0, 5.0)).unwrap();
/// assert_eq!(l.point, Point3::new(1.0, 0.0, 0.0)); // the point nearest the origin
/// assert!((l.distance_to(&Point3::origin()) - 1.0).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// The unit direction `ŝ`.
    pub direction: Unit<Vector3<f64>>,
    /// A point on the line (the one nearest the origin when built by [`Line::try_new`]).
    pub point: Point3<f64>,
}

impl Line {
    /// The line along `direction` through `through`, stored by its point nearest the origin.
    ///
    /// # Errors
    /// [`ScrewError::ZeroDirection`] if `direction` is zero, [`ScrewError::NonFinite`] for NaN/inf input.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::{Line, ScrewError};
    /// let l = Line::try_new(Vector3::new(1.0, 1.0, 0.0), Point3::new(0.0, 0.0, 2.0)).unwrap();
    /// assert!((l.direction.norm() - 1.0).abs() < 1e-15);
    /// assert_eq!(Line::try_new(Vector3::zeros(), Point3::origin()), Err(ScrewError::ZeroDirection { what: "line direction" }));
    /// ```
    pub fn try_new(direction: Vector3<f64>, through: Point3<f64>) -> Result<Self, ScrewError> {
        if !direction
            .iter()
            .chain(through.coords.iter())
            .all(|x| x.is_finite())
        {
            return Err(ScrewError::NonFinite { what: "line" });
        }
        let (direction, _) = unit_and_norm(&direction).ok_or(ScrewError::ZeroDirection {
            what: "line direction",
        })?;
        let l = Self {
            direction,
            point: through,
        };
        Ok(Self {
            direction,
            point: l.nearest_point(&Point3::origin()),
        })
    }

    /// The Plücker moment `s₀ = point × ŝ` about the origin (the same for every point of the line).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// let l = screw_core::Line::try_new(Vector3::z(), Point3::new(1.0, 0.0, 0.0)).unwrap();
    /// assert_eq!(l.moment(), -Vector3::y()); // (1,0,0) × (0,0,1)
    /// ```
    pub fn moment(&self) -> Vector3<f64> {
        self.point.coords.cross(&self.direction)
    }

    /// The point of the line nearest `q`: `point + ŝ (ŝ · (q − point))`.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// let l = screw_core::Line::try_new(Vector3::x(), Point3::origin()).unwrap();
    /// assert_eq!(l.nearest_point(&Point3::new(3.0, 1.0, 2.0)), Point3::new(3.0, 0.0, 0.0));
    /// ```
    pub fn nearest_point(&self, q: &Point3<f64>) -> Point3<f64> {
        let s = self.direction.into_inner();
        self.point + s * s.dot(&(q - self.point))
    }

    /// The distance from `q` to the line, `|q − nearest_point(q)|`.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// let l = screw_core::Line::try_new(Vector3::x(), Point3::origin()).unwrap();
    /// assert_eq!(l.distance_to(&Point3::new(3.0, 0.0, 2.0)), 2.0);
    /// ```
    pub fn distance_to(&self, q: &Point3<f64>) -> f64 {
        (q - self.nearest_point(q)).norm()
    }

    /// The angle between the directions of two lines, in `[0, π]`: `atan2(|ŝ₁ × ŝ₂|, ŝ₁ · ŝ₂)`, accurate also
    /// for nearly parallel lines (where `acos` of the dot product loses half the digits).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::Line;
    /// let a = Line::try_new(Vector3::x(), Point3::origin()).unwrap();
    /// let b = Line::try_new(Vector3::new(1.0, 1.0, 0.0), Point3::new(0.0, 0.0, 5.0)).unwrap();
    /// assert!((a.angle_to(&b) - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    /// ```
    pub fn angle_to(&self, other: &Line) -> f64 {
        let (a, b) = (self.direction.into_inner(), other.direction.into_inner());
        a.cross(&b).norm().atan2(a.dot(&b))
    }
}

/// The screw of a twist or a wrench.
///
/// ```
/// use nalgebra::{Point3, Vector3};
/// use screw_core::{Screw, Wrench};
/// // A force along z through (1, 0, 0) plus a moment 0.5 about z: pitch 0.5.
/// let w = Wrench::new(Vector3::z(), Vector3::new(0.0, 0.0, 0.5), Point3::new(1.0, 0.0, 0.0));
/// match w.screw().unwrap() {
///     Screw::Finite { axis, pitch, magnitude } => {
///         assert!((pitch - 0.5).abs() < 1e-15 && (magnitude - 1.0).abs() < 1e-15);
///         assert!((axis.point - Point3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
///     }
///     other => panic!("{other:?}"),
/// }
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Screw {
    /// No motion / no load.
    Zero,
    /// A pure couple (wrench) or a pure translation (twist): infinite pitch, a direction but no line.
    InfinitePitch {
        /// Unit direction of the couple or translation.
        direction: Unit<Vector3<f64>>,
        /// `|m|` or `|δp|`.
        magnitude: f64,
    },
    /// A screw with a finite pitch along a line.
    Finite {
        /// The screw axis; `axis.point` is the axis point nearest the reference point (absolute coordinates).
        axis: Line,
        /// The pitch (`λ` for a wrench, `ν` for a twist), length units.
        pitch: f64,
        /// `|f|` for a wrench, `|δθ|` for a twist.
        magnitude: f64,
    },
}

/// The unit vector along `v` and `|v|`, computed on `v / max|vᵢ|` so that neither `|v|²` overflows for huge
/// components nor underflows for tiny ones. `None` for the zero vector or when a component is not finite.
/// The returned norm is `+∞` only if `|v|` itself exceeds `f64::MAX`.
pub(crate) fn unit_and_norm(v: &Vector3<f64>) -> Option<(Unit<Vector3<f64>>, f64)> {
    if !v.iter().all(|x| x.is_finite()) {
        return None;
    }
    let scale = v.amax();
    if scale == 0.0 {
        return None;
    }
    let scaled = v / scale;
    // |scaled| ∈ [1, √3]: the division is well conditioned and the result has unit norm to rounding.
    let n = scaled.norm();
    Some((Unit::new_unchecked(scaled / n), n * scale))
}

/// Decompose `[primary; secondary]` where `secondary = pitch·primary + point × primary` (wrench: primary = f,
/// secondary = m; twist: primary = δθ, secondary = δp).
///
/// Both parts are first divided by their largest component: pitch and axis offset are ratios, unchanged by a
/// common scale, and this keeps `|primary|²` from overflowing or underflowing. A primary part smaller than
/// `f64::MIN_POSITIVE` relative to that scale (or one whose axis would lie beyond the range of `f64`) is a
/// pure couple / pure translation.
fn decompose(
    primary: &Vector3<f64>,
    secondary: &Vector3<f64>,
    reference: &Point3<f64>,
) -> Result<Screw, ScrewError> {
    if !primary
        .iter()
        .chain(secondary.iter())
        .chain(reference.coords.iter())
        .all(|x| x.is_finite())
    {
        return Err(ScrewError::NonFinite {
            what: "screw input",
        });
    }
    let scale = primary.amax().max(secondary.amax());
    if scale == 0.0 {
        return Ok(Screw::Zero);
    }
    let infinite_pitch = || -> Result<Screw, ScrewError> {
        // The primary part is negligible, so the secondary part carries the largest component: it is non-zero.
        match unit_and_norm(secondary) {
            Some((direction, magnitude)) if magnitude.is_finite() => Ok(Screw::InfinitePitch {
                direction,
                magnitude,
            }),
            Some(_) => Err(ScrewError::NonFinite {
                what: "screw magnitude",
            }),
            None => Ok(Screw::Zero),
        }
    };
    let Some((unit, magnitude)) = unit_and_norm(primary) else {
        return infinite_pitch();
    };
    // |primary| relative to the common scale, in (0, √3]: the divisor of pitch and offset.
    let relative = magnitude / scale;
    if relative < f64::MIN_POSITIVE {
        return infinite_pitch();
    }
    let ss = secondary / scale;
    // Divide by |primary| twice rather than by |primary|², which underflows for tiny magnitudes.
    let pitch = unit.dot(&ss) / relative;
    let offset = unit.cross(&ss) / relative;
    let point = reference + offset;
    if !pitch.is_finite() || !point.coords.iter().all(|x| x.is_finite()) {
        // |primary| is so small against |secondary| that the axis lies beyond f64 range: a couple in all but name.
        return infinite_pitch();
    }
    if !magnitude.is_finite() {
        return Err(ScrewError::NonFinite {
            what: "screw magnitude",
        });
    }
    Ok(Screw::Finite {
        axis: Line {
            direction: unit,
            point,
        },
        pitch,
        magnitude,
    })
}

/// Build `(primary, secondary)` at `reference` from a screw.
fn compose(screw: &Screw, reference: &Point3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    match screw {
        Screw::Zero => (Vector3::zeros(), Vector3::zeros()),
        Screw::InfinitePitch {
            direction,
            magnitude,
        } => (Vector3::zeros(), direction.into_inner() * *magnitude),
        Screw::Finite {
            axis,
            pitch,
            magnitude,
        } => {
            let primary = axis.direction.into_inner() * *magnitude;
            let p = axis.point - reference;
            (primary, primary * *pitch + p.cross(&primary))
        }
    }
}

impl Screw {
    /// The pitch: finite, `+∞` for [`Screw::InfinitePitch`], `None` for [`Screw::Zero`].
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::Wrench;
    /// // λ = f·m / |f|² = 2·3 / 4.
    /// let w = Wrench::new(Vector3::z() * 2.0, Vector3::z() * 3.0, Point3::origin());
    /// assert_eq!(w.screw().unwrap().pitch(), Some(1.5));
    /// ```
    pub fn pitch(&self) -> Option<f64> {
        match self {
            Screw::Zero => None,
            Screw::InfinitePitch { .. } => Some(f64::INFINITY),
            Screw::Finite { pitch, .. } => Some(*pitch),
        }
    }

    /// The axis line, if the pitch is finite.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::Twist;
    /// // A rotation about z through (0, 1, 0), seen at the origin: δp = δθ × (O − H) = (1, 0, 0).
    /// let t = Twist::new(Vector3::x(), Vector3::z(), Point3::origin());
    /// let axis = *t.screw().unwrap().axis().unwrap();
    /// assert!((axis.point - Point3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    /// assert!(Twist::zero(Point3::origin()).screw().unwrap().axis().is_none());
    /// ```
    pub fn axis(&self) -> Option<&Line> {
        match self {
            Screw::Finite { axis, .. } => Some(axis),
            _ => None,
        }
    }

    /// The wrench of this screw referred to `point` (inverse of [`Wrench::screw`]).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::Wrench;
    /// let w = Wrench::new(Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.3, 0.1, 4.0), Point3::new(1.0, 1.0, 1.0));
    /// let back = w.screw().unwrap().to_wrench(w.point);
    /// assert!((back.to_vector() - w.to_vector()).norm() < 1e-12);
    /// ```
    pub fn to_wrench(&self, point: Point3<f64>) -> Wrench {
        let (f, m) = compose(self, &point);
        Wrench::new(f, m, point)
    }

    /// The twist of this screw referred to `point` (inverse of [`Twist::screw`]).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::Twist;
    /// let t = Twist::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.0, 0.0, 1.0), Point3::origin());
    /// let back = t.screw().unwrap().to_twist(t.point);
    /// assert!((back.to_vector() - t.to_vector()).norm() < 1e-14);
    /// ```
    pub fn to_twist(&self, point: Point3<f64>) -> Twist {
        let (w, v) = compose(self, &point);
        Twist::new(v, w, point)
    }
}

impl Wrench {
    /// The screw of this wrench (axis, pitch `λ`, magnitude `|f|`), or a pure couple, or zero.
    ///
    /// A force below `f64::MIN_POSITIVE` relative to the largest component is a pure couple.
    ///
    /// # Errors
    /// [`ScrewError::NonFinite`] if any component or the reference point is NaN or infinite, or if the magnitude
    /// `|f|` (or `|m|` of a couple) exceeds `f64::MAX`.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::{Screw, Wrench};
    /// let couple = Wrench::new(Vector3::zeros(), Vector3::new(0.0, 2.0, 0.0), Point3::origin());
    /// assert!(matches!(couple.screw().unwrap(), Screw::InfinitePitch { magnitude, .. } if magnitude == 2.0));
    /// ```
    pub fn screw(&self) -> Result<Screw, ScrewError> {
        decompose(&self.linear, &self.angular, &self.point)
    }
}

impl Twist {
    /// The screw of this twist (axis, pitch `ν`, magnitude `|δθ|`), or a pure translation, or zero.
    ///
    /// A rotation below `f64::MIN_POSITIVE` relative to the largest component is a pure translation.
    ///
    /// # Errors
    /// [`ScrewError::NonFinite`] if any component or the reference point is NaN or infinite, or if the magnitude
    /// `|δθ|` (or `|δp|` of a translation) exceeds `f64::MAX`.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::{Screw, Twist};
    /// let slide = Twist::new(Vector3::x(), Vector3::zeros(), Point3::origin());
    /// assert!(matches!(slide.screw().unwrap(), Screw::InfinitePitch { .. }));
    /// assert_eq!(Twist::zero(Point3::origin()).screw().unwrap(), Screw::Zero);
    /// ```
    pub fn screw(&self) -> Result<Screw, ScrewError> {
        decompose(&self.angular, &self.linear, &self.point)
    }
}

/// The reciprocal product of a twist and a wrench, `w · t`: zero when the wrench does no work on the twist.
/// In axis coordinates `$1 = [s1; s01]`, `$2 = [s2; s02]` it is `s1·s02 + s2·s01`.
///
/// ```
/// use nalgebra::{Point3, Vector3};
/// use screw_core::{reciprocal_product, Twist, Wrench};
/// // A rotation about z is reciprocal to any force that meets or is parallel to the z axis.
/// let t = Twist::new(Vector3::zeros(), Vector3::z(), Point3::origin());
/// let w = Wrench::new(Vector3::x(), Vector3::zeros(), Point3::new(0.0, 0.0, 3.0));
/// assert_eq!(reciprocal_product(&t, &w), 0.0);
/// ```
pub fn reciprocal_product(t: &Twist, w: &Wrench) -> f64 {
    t.pairing(w)
}
