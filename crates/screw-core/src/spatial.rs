//! Twists, wrenches and the maps between reference points and frames.
//!
//! # Convention (stated once for the workspace)
//! Spatial vectors are **linear-first**:
//!
//! ```text
//! twist   t = [δp; δθ]   δp: displacement (velocity) of the reference point P, δθ: rotation vector
//! wrench  w = [f;  m_P]  f: force, m_P: moment about the reference point P
//! pairing w·t = f·δp + m·δθ           (work / power, independent of P and of the frame)
//! ```
//!
//! Every [`Twist`] and [`Wrench`] carries its reference point `P` (in the coordinates of the frame its
//! components are written in). Changing the reference point from `P` to `Q`, `d = Q − P`, same axes:
//!
//! ```text
//! δp_Q = δp_P + δθ × d          m_Q = m_P − d × f
//! ```
//!
//! Orderings other than linear-first (e.g. the angular-first body vectors of Fasse & Broenink) are converted
//! at the edges only, with [`Twist::from_angular_first`] / [`Twist::to_angular_first`] and the wrench twins.

use crate::ScrewError;
use nalgebra::{Isometry3, Matrix3, Matrix6, Point3, Vector3, Vector6};

/// Index range of the linear part (`δp` or `f`) in a linear-first 6-vector.
///
/// ```
/// use nalgebra::Vector6;
/// let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
/// assert_eq!(&v.as_slice()[screw_core::LINEAR], &[1.0, 2.0, 3.0]);
/// ```
pub const LINEAR: core::ops::Range<usize> = 0..3;
/// Index range of the angular part (`δθ` or `m`) in a linear-first 6-vector.
///
/// ```
/// use nalgebra::Vector6;
/// let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
/// assert_eq!(&v.as_slice()[screw_core::ANGULAR], &[4.0, 5.0, 6.0]);
/// ```
pub const ANGULAR: core::ops::Range<usize> = 3..6;

/// The skew matrix `S(v)` with `S(v) x = v × x` (Verotti et al. 2016 writes `S_v`).
///
/// ```
/// use nalgebra::Vector3;
/// let v = Vector3::new(1.0, 2.0, 3.0);
/// let x = Vector3::new(-1.0, 0.5, 4.0);
/// assert!((screw_core::skew(&v) * x - v.cross(&x)).norm() < 1e-15);
/// ```
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Stack `[top; bottom]` into a 6-vector.
fn stack(top: &Vector3<f64>, bottom: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z)
}

/// Swap the two 3-blocks of a 6-vector (linear-first ↔ angular-first).
fn swap_halves(v: &Vector6<f64>) -> Vector6<f64> {
    Vector6::new(v[3], v[4], v[5], v[0], v[1], v[2])
}

/// A small displacement or velocity of a rigid body, `t = [δp; δθ]`, referred to the point `point`.
///
/// `δp` is the displacement of the body point that coincides with `point`; `δθ` the rotation vector.
///
/// ```
/// use nalgebra::{Point3, Vector3};
/// use screw_core::Twist;
/// // A rotation about z through the origin, seen at P = (1, 0, 0): P moves along +y.
/// let t = Twist::new(Vector3::zeros(), Vector3::z(), Point3::origin()).at(Point3::new(1.0, 0.0, 0.0));
/// assert!((t.linear - Vector3::y()).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Twist {
    /// `δp`: displacement (velocity) of the reference point.
    pub linear: Vector3<f64>,
    /// `δθ`: rotation vector (angular velocity).
    pub angular: Vector3<f64>,
    /// The reference point `P`.
    pub point: Point3<f64>,
}

/// A force system on a rigid body, `w = [f; m_P]`, referred to the point `point`.
///
/// ```
/// use nalgebra::{Point3, Vector3};
/// use screw_core::Wrench;
/// // A force +x through (0, 1, 0); about the origin it has moment (0,1,0) × (1,0,0) = −z.
/// let w = Wrench::new(Vector3::x(), Vector3::zeros(), Point3::new(0.0, 1.0, 0.0)).at(Point3::origin());
/// assert!((w.angular + Vector3::z()).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// `f`: the force.
    pub linear: Vector3<f64>,
    /// `m_P`: the moment about the reference point.
    pub angular: Vector3<f64>,
    /// The reference point `P`.
    pub point: Point3<f64>,
}

macro_rules! spatial_vector_common {
    ($T:ident, $what:literal) => {
        impl $T {
            /// Build from its linear and angular parts, referred to `point` (no check: see `try_new`).
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3};\nuse screw_core::", stringify!($T), ";\n",
                "let v = ", stringify!($T), "::new(Vector3::x(), Vector3::z(), Point3::new(1.0, 0.0, 0.0));\n",
                "assert_eq!((v.linear, v.angular), (Vector3::x(), Vector3::z()));\n```")]
            pub fn new(linear: Vector3<f64>, angular: Vector3<f64>, point: Point3<f64>) -> Self {
                Self {
                    linear,
                    angular,
                    point,
                }
            }

            /// [`Self::new`], checking that every component and the point are finite.
            ///
            /// # Errors
            #[doc = concat!("[`ScrewError::NonFinite`] `{ what: \"", $what, "\" }` for NaN or infinite input.")]
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3};\nuse screw_core::{", stringify!($T), ", ScrewError};\n",
                "assert!(", stringify!($T), "::try_new(Vector3::x(), Vector3::z(), Point3::origin()).is_ok());\n",
                "let bad = ", stringify!($T), "::try_new(Vector3::x() * f64::NAN, Vector3::z(), Point3::origin());\n",
                "assert_eq!(bad, Err(ScrewError::NonFinite { what: \"", $what, "\" }));\n```")]
            pub fn try_new(
                linear: Vector3<f64>,
                angular: Vector3<f64>,
                point: Point3<f64>,
            ) -> Result<Self, ScrewError> {
                let v = Self::new(linear, angular, point);
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(ScrewError::NonFinite { what: $what })
                }
            }

            /// Build from a linear-first 6-vector `[linear; angular]` referred to `point`.
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3, Vector6};\nuse screw_core::", stringify!($T), ";\n",
                "let v = ", stringify!($T), "::from_vector(&Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0), Point3::origin());\n",
                "assert_eq!(v.angular, Vector3::new(4.0, 5.0, 6.0));\n```")]
            pub fn from_vector(v: &Vector6<f64>, point: Point3<f64>) -> Self {
                Self::new(
                    v.fixed_rows::<3>(0).into(),
                    v.fixed_rows::<3>(3).into(),
                    point,
                )
            }

            /// Build from an angular-first 6-vector `[angular; linear]` (an edge conversion, e.g. from the
            /// body vectors of Fasse & Broenink 1997).
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3, Vector6};\nuse screw_core::", stringify!($T), ";\n",
                "let v = ", stringify!($T), "::from_angular_first(&Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0), Point3::origin());\n",
                "assert_eq!((v.linear, v.angular), (Vector3::new(4.0, 5.0, 6.0), Vector3::new(1.0, 2.0, 3.0)));\n```")]
            pub fn from_angular_first(v: &Vector6<f64>, point: Point3<f64>) -> Self {
                Self::from_vector(&swap_halves(v), point)
            }

            /// The zero vector at `point`.
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector6};\nuse screw_core::", stringify!($T), ";\n",
                "assert_eq!(", stringify!($T), "::zero(Point3::origin()).to_vector(), Vector6::zeros());\n```")]
            pub fn zero(point: Point3<f64>) -> Self {
                Self::new(Vector3::zeros(), Vector3::zeros(), point)
            }

            /// The linear part (`δp` of a twist, `f` of a wrench).
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3};\nuse screw_core::", stringify!($T), ";\n",
                "let v = ", stringify!($T), "::new(Vector3::x(), Vector3::z(), Point3::origin());\n",
                "assert_eq!(v.linear(), Vector3::x());\n```")]
            pub fn linear(&self) -> Vector3<f64> {
                self.linear
            }

            /// The angular part (`δθ` of a twist, `m_P` of a wrench).
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3};\nuse screw_core::", stringify!($T), ";\n",
                "let v = ", stringify!($T), "::new(Vector3::x(), Vector3::z(), Point3::origin());\n",
                "assert_eq!(v.angular(), Vector3::z());\n```")]
            pub fn angular(&self) -> Vector3<f64> {
                self.angular
            }

            /// The linear-first 6-vector `[linear; angular]` (reference point not included).
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3, Vector6};\nuse screw_core::", stringify!($T), ";\n",
                "let v = ", stringify!($T), "::new(Vector3::x(), Vector3::z(), Point3::origin());\n",
                "assert_eq!(v.to_vector(), Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0));\n```")]
            pub fn to_vector(&self) -> Vector6<f64> {
                stack(&self.linear, &self.angular)
            }

            /// The angular-first 6-vector `[angular; linear]` (an edge conversion).
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3, Vector6};\nuse screw_core::", stringify!($T), ";\n",
                "let v = ", stringify!($T), "::new(Vector3::x(), Vector3::z(), Point3::origin());\n",
                "assert_eq!(v.to_angular_first(), Vector6::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0));\n```")]
            pub fn to_angular_first(&self) -> Vector6<f64> {
                stack(&self.angular, &self.linear)
            }

            /// Whether every component and the reference point are finite.
            ///
            #[doc = concat!("```\nuse nalgebra::{Point3, Vector3};\nuse screw_core::", stringify!($T), ";\n",
                "assert!(", stringify!($T), "::zero(Point3::origin()).is_finite());\n",
                "assert!(!", stringify!($T), "::zero(Point3::new(f64::INFINITY, 0.0, 0.0)).is_finite());\n```")]
            pub fn is_finite(&self) -> bool {
                self.to_vector()
                    .iter()
                    .chain(self.point.coords.iter())
                    .all(|x| x.is_finite())
            }

            /// The same physical quantity with its components written in frame `a`, given `a_from_b` and
            /// components in frame `b`: both parts are rotated by `R`, the reference point is mapped,
            /// `(R v, R ω, a_from_b · P)`. Its 6×6 form, with the point moved to `a`'s origin, is [`adjoint`]
            /// (twists) or [`adjoint_dual`] (wrenches).
            ///
            #[doc = concat!("```\nuse nalgebra::{Isometry3, Point3, Vector3};\nuse screw_core::", stringify!($T), ";\n",
                "let a_from_b = Isometry3::new(Vector3::new(1.0, 0.0, 0.0), Vector3::z() * std::f64::consts::FRAC_PI_2);\n",
                "let v = ", stringify!($T), "::new(Vector3::x(), Vector3::zeros(), Point3::origin()).expressed_in(&a_from_b);\n",
                "assert!((v.linear - Vector3::y()).norm() < 1e-15);\n",
                "assert_eq!(v.point, Point3::new(1.0, 0.0, 0.0));\n```")]
            pub fn expressed_in(&self, a_from_b: &Isometry3<f64>) -> Self {
                let r = a_from_b.rotation;
                Self::new(r * self.linear, r * self.angular, a_from_b * self.point)
            }
        }
    };
}
spatial_vector_common!(Twist, "twist");
spatial_vector_common!(Wrench, "wrench");

impl Twist {
    /// The same motion referred to the point `q`: `δp_Q = δp_P + δθ × (Q − P)` (matrix form
    /// [`twist_shift`]).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::Twist;
    /// // A rotation about z through (1, 0, 0): the origin moves along −y.
    /// let t = Twist::new(Vector3::zeros(), Vector3::z(), Point3::new(1.0, 0.0, 0.0)).at(Point3::origin());
    /// assert!((t.linear + Vector3::y()).norm() < 1e-15);
    /// ```
    pub fn at(&self, q: Point3<f64>) -> Self {
        Self::new(
            self.linear + self.angular.cross(&(q - self.point)),
            self.angular,
            q,
        )
    }

    /// The pairing `w · t = f·δp + m·δθ` (work or power), evaluated with the wrench moved to this
    /// twist's reference point; invariant under any change of point and frame.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::{Twist, Wrench};
    /// let t = Twist::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 2.0), Point3::origin());
    /// let w = Wrench::new(Vector3::new(3.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 1.0), Point3::origin());
    /// assert_eq!(t.pairing(&w), 5.0);
    /// ```
    pub fn pairing(&self, w: &Wrench) -> f64 {
        let w = w.at(self.point);
        w.linear.dot(&self.linear) + w.angular.dot(&self.angular)
    }
}

impl Wrench {
    /// The same force system referred to the point `q`: `m_Q = m_P + (P − Q) × f` (matrix form
    /// [`wrench_shift`]).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::Wrench;
    /// // A force +z at (1, 0, 0) has moment (1,0,0) × (0,0,1) = −y about the origin.
    /// let w = Wrench::new(Vector3::z(), Vector3::zeros(), Point3::new(1.0, 0.0, 0.0)).at(Point3::origin());
    /// assert!((w.angular + Vector3::y()).norm() < 1e-15);
    /// ```
    pub fn at(&self, q: Point3<f64>) -> Self {
        Self::new(
            self.linear,
            self.angular + (self.point - q).cross(&self.linear),
            q,
        )
    }

    /// The pairing `w · t = f·δp + m·δθ`; see [`Twist::pairing`].
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use screw_core::{Twist, Wrench};
    /// // A unit force along y at (1, 0, 0) on a unit rotation about z through the origin: power 1.
    /// let w = Wrench::new(Vector3::y(), Vector3::zeros(), Point3::new(1.0, 0.0, 0.0));
    /// let t = Twist::new(Vector3::zeros(), Vector3::z(), Point3::origin());
    /// assert!((w.pairing(&t) - 1.0).abs() < 1e-15);
    /// ```
    pub fn pairing(&self, t: &Twist) -> f64 {
        t.pairing(self)
    }
}

/// The 6×6 map of twist coordinates from reference point `P` to `Q` (same axes), `d = Q − P`:
/// `[δp_Q; δθ] = [[I, −S(d)], [0, I]] [δp_P; δθ]`.
///
/// Its inverse is `twist_shift(−d)`; the wrench map is its inverse transpose ([`wrench_shift`]).
///
/// ```
/// use nalgebra::{Vector3, Vector6};
/// let x = screw_core::twist_shift(&Vector3::new(1.0, 0.0, 0.0));
/// let t = x * Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
/// assert!((t - Vector6::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0)).norm() < 1e-15);
/// ```
pub fn twist_shift(d: &Vector3<f64>) -> Matrix6<f64> {
    let mut x = Matrix6::identity();
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(d)));
    x
}

/// The 6×6 map of wrench coordinates from reference point `P` to `Q` (same axes), `d = Q − P`:
/// `[f; m_Q] = [[I, 0], [−S(d), I]] [f; m_P]` (the inverse transpose of [`twist_shift`]).
///
/// ```
/// use nalgebra::{Vector3, Vector6};
/// let d = Vector3::new(0.3, -1.0, 2.0);
/// let lhs = screw_core::wrench_shift(&d);
/// let rhs = screw_core::twist_shift(&d).try_inverse().unwrap().transpose();
/// assert!((lhs - rhs).norm() < 1e-14);
/// ```
pub fn wrench_shift(d: &Vector3<f64>) -> Matrix6<f64> {
    let mut x = Matrix6::identity();
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew(d)));
    x
}

/// The adjoint `Ad(a_from_b)`, mapping twist coordinates (frame `b` axes, referred to `b`'s origin) to frame
/// `a` axes referred to `a`'s origin. With `a_from_b = (R, p)`, linear-first:
///
/// ```text
/// Ad = [[R, S(p) R], [0, R]]          Ad(T1 T2) = Ad(T1) Ad(T2)
/// ```
///
/// ```
/// use nalgebra::{Isometry3, Vector3};
/// let t1 = Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, 0.2, 0.3));
/// let t2 = Isometry3::new(Vector3::new(-1.0, 0.5, 0.0), Vector3::new(0.4, -0.2, 0.1));
/// let lhs = screw_core::adjoint(&(t1 * t2));
/// let rhs = screw_core::adjoint(&t1) * screw_core::adjoint(&t2);
/// assert!((lhs - rhs).norm() < 1e-12);
/// ```
pub fn adjoint(a_from_b: &Isometry3<f64>) -> Matrix6<f64> {
    let r = a_from_b.rotation.to_rotation_matrix().into_inner();
    let p = a_from_b.translation.vector;
    let mut ad = Matrix6::zeros();
    ad.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    ad.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    ad.fixed_view_mut::<3, 3>(0, 3).copy_from(&(skew(&p) * r));
    ad
}

/// The dual adjoint `Ad(a_from_b)⁻ᵀ`, mapping wrench coordinates (frame `b`, about `b`'s origin) to frame `a`
/// about `a`'s origin: `[[R, 0], [S(p) R, R]]`. It preserves the pairing: `(Ad⁻ᵀ w)·(Ad t) = w·t`.
///
/// ```
/// use nalgebra::{Isometry3, Vector3};
/// let t = Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, 0.2, 0.3));
/// let lhs = screw_core::adjoint_dual(&t);
/// let rhs = screw_core::adjoint(&t).try_inverse().unwrap().transpose();
/// assert!((lhs - rhs).norm() < 1e-12);
/// ```
pub fn adjoint_dual(a_from_b: &Isometry3<f64>) -> Matrix6<f64> {
    let r = a_from_b.rotation.to_rotation_matrix().into_inner();
    let p = a_from_b.translation.vector;
    let mut ad = Matrix6::zeros();
    ad.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    ad.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    ad.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(&p) * r));
    ad
}

/// A 6×6 Cartesian stiffness `w = K t` (linear-first), referred to the point `point` (base axes).
///
/// Moving the reference point to `Q` (`d = Q − P`) is the congruence `K_Q = X⁻ᵀ K_P X⁻¹` with
/// `X = twist_shift(d)`; the work `½ tᵀ K t` of a given motion does not change.
///
/// ```
/// use nalgebra::{Matrix6, Point3};
/// use screw_core::Stiffness;
/// let k = Stiffness::new(Matrix6::identity(), Point3::origin());
/// let back = k.at(Point3::new(0.1, 0.2, 0.3)).at(Point3::origin());
/// assert!((back.matrix - k.matrix).norm() < 1e-13);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffness {
    /// The 6×6 matrix, linear-first.
    pub matrix: Matrix6<f64>,
    /// The reference point of the twists and wrenches it relates.
    pub point: Point3<f64>,
}

/// A 6×6 Cartesian compliance `t = C w` (linear-first), referred to the point `point` (base axes).
///
/// Moving the reference point to `Q` (`d = Q − P`) is the congruence `C_Q = X C_P Xᵀ`, `X = twist_shift(d)`.
///
/// ```
/// use nalgebra::{Matrix6, Point3, Vector3};
/// use screw_core::{Compliance, Wrench};
/// let c = Compliance::new(Matrix6::identity() * 1e-3, Point3::origin());
/// let w = Wrench::new(Vector3::x(), Vector3::zeros(), Point3::origin());
/// let t = c.twist(&w);
/// assert!((t.linear - Vector3::x() * 1e-3).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compliance {
    /// The 6×6 matrix, linear-first.
    pub matrix: Matrix6<f64>,
    /// The reference point of the twists and wrenches it relates.
    pub point: Point3<f64>,
}

impl Stiffness {
    /// Wrap a matrix referred to `point` (no check: see [`Stiffness::try_new`]).
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3};
    /// let k = screw_core::Stiffness::new(Matrix6::identity() * 1e3, Point3::origin());
    /// assert_eq!(k.matrix[(0, 0)], 1e3);
    /// ```
    pub fn new(matrix: Matrix6<f64>, point: Point3<f64>) -> Self {
        Self { matrix, point }
    }

    /// [`Stiffness::new`], checking that the matrix and the point are finite.
    ///
    /// # Errors
    /// [`ScrewError::NonFinite`] `{ what: "stiffness" }` for NaN or infinite input.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3};
    /// use screw_core::Stiffness;
    /// assert!(Stiffness::try_new(Matrix6::identity(), Point3::origin()).is_ok());
    /// assert!(Stiffness::try_new(Matrix6::identity() * f64::NAN, Point3::origin()).is_err());
    /// ```
    pub fn try_new(matrix: Matrix6<f64>, point: Point3<f64>) -> Result<Self, ScrewError> {
        if matrix
            .iter()
            .chain(point.coords.iter())
            .all(|x| x.is_finite())
        {
            Ok(Self::new(matrix, point))
        } else {
            Err(ScrewError::NonFinite { what: "stiffness" })
        }
    }

    /// The same stiffness referred to `q`: `K_Q = X⁻ᵀ K_P X⁻¹`, `X = twist_shift(Q − P)`, so that
    /// `w_Q = K_Q t_Q` whenever `w_P = K_P t_P`.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3, Vector3};
    /// use screw_core::{Stiffness, Twist};
    /// let k = Stiffness::new(Matrix6::identity(), Point3::origin());
    /// let q = Point3::new(0.0, 1.0, 0.0);
    /// let t = Twist::new(Vector3::x(), Vector3::z(), Point3::origin());
    /// let lhs = k.at(q).wrench(&t.at(q));
    /// let rhs = k.wrench(&t).at(q);
    /// assert!((lhs.to_vector() - rhs.to_vector()).norm() < 1e-14);
    /// ```
    pub fn at(&self, q: Point3<f64>) -> Self {
        let x_inv = twist_shift(&(self.point - q));
        Self::new(x_inv.transpose() * self.matrix * x_inv, q)
    }

    /// The wrench `K t` produced by the twist `t` (moved to this stiffness's point first), referred to that
    /// point.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3, Vector3};
    /// use screw_core::{Stiffness, Twist};
    /// let k = Stiffness::new(Matrix6::identity() * 2.0, Point3::origin());
    /// let w = k.wrench(&Twist::new(Vector3::x(), Vector3::zeros(), Point3::origin()));
    /// assert_eq!(w.linear, Vector3::x() * 2.0);
    /// ```
    pub fn wrench(&self, t: &Twist) -> Wrench {
        Wrench::from_vector(&(self.matrix * t.at(self.point).to_vector()), self.point)
    }

    /// The compliance `C = K⁻¹` at the same point, or `None` if `K` is singular.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3};
    /// use screw_core::Stiffness;
    /// let c = Stiffness::new(Matrix6::identity() * 4.0, Point3::origin()).try_inverse().unwrap();
    /// assert_eq!(c.matrix[(5, 5)], 0.25);
    /// assert!(Stiffness::new(Matrix6::zeros(), Point3::origin()).try_inverse().is_none());
    /// ```
    pub fn try_inverse(&self) -> Option<Compliance> {
        self.matrix
            .try_inverse()
            .map(|m| Compliance::new(m, self.point))
    }
}

impl Compliance {
    /// Wrap a matrix referred to `point` (no check: see [`Compliance::try_new`]).
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3};
    /// let c = screw_core::Compliance::new(Matrix6::identity() * 2e-3, Point3::origin());
    /// assert_eq!(c.matrix[(0, 0)], 2e-3);
    /// ```
    pub fn new(matrix: Matrix6<f64>, point: Point3<f64>) -> Self {
        Self { matrix, point }
    }

    /// [`Compliance::new`], checking that the matrix and the point are finite.
    ///
    /// # Errors
    /// [`ScrewError::NonFinite`] `{ what: "compliance" }` for NaN or infinite input.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3};
    /// use screw_core::Compliance;
    /// assert!(Compliance::try_new(Matrix6::identity(), Point3::new(f64::NAN, 0.0, 0.0)).is_err());
    /// ```
    pub fn try_new(matrix: Matrix6<f64>, point: Point3<f64>) -> Result<Self, ScrewError> {
        if matrix
            .iter()
            .chain(point.coords.iter())
            .all(|x| x.is_finite())
        {
            Ok(Self::new(matrix, point))
        } else {
            Err(ScrewError::NonFinite { what: "compliance" })
        }
    }

    /// The same compliance referred to `q`: `C_Q = X C_P Xᵀ`, `X = twist_shift(Q − P)`, so that
    /// `t_Q = C_Q w_Q` whenever `t_P = C_P w_P`.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3, Vector3};
    /// use screw_core::{Compliance, Wrench};
    /// let c = Compliance::new(Matrix6::identity(), Point3::origin());
    /// let q = Point3::new(0.5, 0.0, 1.0);
    /// let w = Wrench::new(Vector3::y(), Vector3::x(), Point3::origin());
    /// let lhs = c.at(q).twist(&w.at(q));
    /// let rhs = c.twist(&w).at(q);
    /// assert!((lhs.to_vector() - rhs.to_vector()).norm() < 1e-14);
    /// ```
    pub fn at(&self, q: Point3<f64>) -> Self {
        let x = twist_shift(&(q - self.point));
        Self::new(x * self.matrix * x.transpose(), q)
    }

    /// The twist `C w` produced by the wrench `w` (moved to this compliance's point first), referred to that
    /// point.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3, Vector3};
    /// use screw_core::{Compliance, Wrench};
    /// let c = Compliance::new(Matrix6::identity() * 1e-3, Point3::origin());
    /// // A pure moment about z at the reference point rotates about z only.
    /// let t = c.twist(&Wrench::new(Vector3::zeros(), Vector3::z(), Point3::origin()));
    /// assert_eq!(t.angular, Vector3::z() * 1e-3);
    /// ```
    pub fn twist(&self, w: &Wrench) -> Twist {
        Twist::from_vector(&(self.matrix * w.at(self.point).to_vector()), self.point)
    }

    /// The stiffness `K = C⁻¹` at the same point, or `None` if `C` is singular.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3};
    /// use screw_core::Compliance;
    /// let k = Compliance::new(Matrix6::identity() * 1e-3, Point3::origin()).try_inverse().unwrap();
    /// assert!((k.matrix[(0, 0)] - 1e3).abs() < 1e-9);
    /// ```
    pub fn try_inverse(&self) -> Option<Stiffness> {
        self.matrix
            .try_inverse()
            .map(|m| Stiffness::new(m, self.point))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifts_match_struct_methods() {
        let d = Vector3::new(0.2, -0.4, 1.1);
        let p = Point3::new(1.0, 2.0, 3.0);
        let t = Twist::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(-0.5, 0.1, 0.7), p);
        let w = Wrench::new(
            Vector3::new(0.3, 2.0, -1.0),
            Vector3::new(0.5, 0.1, -0.7),
            p,
        );
        let q = p + d;
        assert!((twist_shift(&d) * t.to_vector() - t.at(q).to_vector()).norm() < 1e-14);
        assert!((wrench_shift(&d) * w.to_vector() - w.at(q).to_vector()).norm() < 1e-14);
    }

    #[test]
    fn angular_first_round_trip() {
        let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let t = Twist::from_angular_first(&v, Point3::origin());
        assert_eq!(t.linear, Vector3::new(4.0, 5.0, 6.0));
        assert_eq!(t.to_angular_first(), v);
        let w = Wrench::from_vector(&v, Point3::origin());
        assert_eq!(
            Wrench::from_angular_first(&w.to_angular_first(), w.point),
            w
        );
    }
}
