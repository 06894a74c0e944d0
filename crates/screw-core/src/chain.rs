//! Serial kinematic chains: construction from DH tables, forward kinematics and geometric Jacobians.
//!
//! ```text
//! base_from_tip(q) = Π_i ( origin_i · motion_i(q_i + offset_i) ) · tip
//! motion_i = rotation about axis_i (revolute) or translation along axis_i (prismatic)
//! Jacobian at point P, base axes, linear-first:
//!   revolute  column i = [ z_i × (P − o_i) ; z_i ]      prismatic  column i = [ z_i ; 0 ]
//! ```
//! where `z_i` is joint `i`'s axis and `o_i` its origin in base coordinates, so that `[δp_P; δθ] = J δq`.

use crate::lanes::{on_widest_target, F64x4, Lanes, TargetKernel};
use crate::ScrewError;
use nalgebra::{
    Dim, Isometry3, Matrix, Matrix3, Matrix6xX, Point3, Rotation3, StorageMut, Translation3, Unit,
    UnitQuaternion, Vector3, U6,
};

/// How a joint moves.
///
/// ```
/// use screw_core::{JointKind, SerialChain};
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// assert_eq!(arm.joints()[0].kind, JointKind::Revolute);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation about the joint axis (URDF `revolute` and `continuous`); `q` in radians.
    Revolute,
    /// Translation along the joint axis; `q` in metres.
    Prismatic,
}

/// One moving joint of a [`SerialChain`].
///
/// ```
/// use nalgebra::{Isometry3, Vector3, Unit};
/// use screw_core::{Joint, JointKind};
/// let j = Joint::new("shoulder", JointKind::Revolute, Isometry3::identity(), Unit::new_normalize(Vector3::z()));
/// assert_eq!(j.offset, 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// A name (the URDF joint name, or `joint{i}` for DH chains).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The pose of the joint frame in the previous joint's moving frame (the base for the first), at `q = 0`.
    pub origin: Isometry3<f64>,
    /// The joint axis, in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Added to the joint coordinate before the motion is applied (`θ_i = q_i + offset_i`).
    pub offset: f64,
    /// The position range of `q` ([`crate::JointLimits::UNBOUNDED`] unless given).
    pub limits: crate::JointLimits,
}

impl Joint {
    /// A joint with zero offset, moving about / along `axis` (joint-frame coordinates) after `origin`.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Vector3};
    /// use screw_core::{Joint, JointKind};
    /// let slide = Joint::new("slide", JointKind::Prismatic, Isometry3::translation(0.0, 0.0, 0.5), Vector3::x_axis());
    /// assert_eq!((slide.name.as_str(), slide.kind), ("slide", JointKind::Prismatic));
    /// ```
    pub fn new(
        name: impl Into<String>,
        kind: JointKind,
        origin: Isometry3<f64>,
        axis: Unit<Vector3<f64>>,
    ) -> Self {
        Self {
            name: name.into(),
            kind,
            origin,
            axis,
            offset: 0.0,
            limits: crate::JointLimits::UNBOUNDED,
        }
    }

    /// The joint's own motion for coordinate `q` (offset included).
    fn motion(&self, q: f64) -> Isometry3<f64> {
        let s = q + self.offset;
        match self.kind {
            JointKind::Revolute => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, s),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * s),
                UnitQuaternion::identity(),
            ),
        }
    }
}

/// An immutable serial chain of revolute/prismatic joints from a base frame to a tip frame.
///
/// ```
/// use screw_core::SerialChain;
/// // A planar 2R arm of unit links in the base xy plane.
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
/// let tip = arm.base_from_tip(&[std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
/// assert!((tip.translation.vector - nalgebra::Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
/// ```
#[derive(Clone, PartialEq)]
pub struct SerialChain {
    joints: Vec<Joint>,
    /// Pose of the tip frame in the last joint's moving frame.
    tip: Isometry3<f64>,
    /// The same chain in the form the hot paths evaluate (derived from `joints` and `tip`).
    canonical: Canonical,
}

impl core::fmt::Debug for SerialChain {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        // The canonical form is derived data: leave it out.
        f.debug_struct("SerialChain")
            .field("joints", &self.joints)
            .field("tip", &self.tip)
            .finish()
    }
}

/// A rigid transform as a rotation matrix and a translation: composing two costs 36 multiplications and
/// rotating a vector 9, with no quaternion ↔ matrix conversion on the way.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Frame {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
}

impl Frame {
    fn from_isometry(t: &Isometry3<f64>) -> Self {
        Self {
            rotation: t.rotation.to_rotation_matrix().into_inner(),
            translation: t.translation.vector,
        }
    }

    /// Whether the pose is finite. Only the translation can overflow: the rotation is a product of rotation
    /// matrices and `Rz(s)` of finite `s` (every input is checked finite), so its entries stay in `[-1, 1]` up
    /// to rounding.
    fn is_finite(&self) -> bool {
        self.translation.iter().all(|x| x.is_finite())
    }

    /// The pose, or `NonFinite` if the composition overflowed.
    #[inline(always)]
    fn to_isometry(self, what: &'static str) -> Result<Isometry3<f64>, ScrewError> {
        if !self.is_finite() {
            return Err(ScrewError::NonFinite { what });
        }
        // A product of rotation matrices: orthonormal to rounding, so the closed-form conversion is accurate
        // to rounding as well.
        let r = Rotation3::from_matrix_unchecked(self.rotation);
        Ok(Isometry3::from_parts(
            Translation3::from(self.translation),
            UnitQuaternion::from_rotation_matrix(&r),
        ))
    }
}

/// The single-posture Jacobian and pose of checked inputs as one [`TargetKernel`], `finish` applied to the
/// pose `(R, t)` inside it.
struct JacobianKernel<'a, C: Dim, S: StorageMut<f64, U6, C>, T> {
    chain: &'a Canonical,
    q: &'a [f64],
    point: &'a Point3<f64>,
    out: &'a mut Matrix<f64, U6, C, S>,
    finish: fn(Pose) -> Result<T, ScrewError>,
}

/// A pose as its rotation matrix and translation (`x_base = R x_tip + t`).
type Pose = (Matrix3<f64>, Vector3<f64>);

impl<C: Dim, S: StorageMut<f64, U6, C>, T> TargetKernel for JacobianKernel<'_, C, S, T> {
    type Output = Result<T, ScrewError>;
    #[inline(always)]
    fn run(self) -> Self::Output {
        (self.finish)(self.chain.jacobian_and_pose(self.q, self.point, self.out)?)
    }
}

/// The chain rewritten so that every joint moves about / along its local `z`:
///
/// ```text
/// origin_i · M_{a_i}(s) = origin_i · Q_i M_z(s) Q_iᵀ   with Q_i ẑ = a_i, so
/// base_from_tip = F_1 M_z(s_1) F_2 M_z(s_2) … F_n M_z(s_n) · tip',
/// F_i = Q_{i−1}ᵀ origin_i Q_i,  tip' = Q_nᵀ tip  (Q_0 = I).
/// ```
/// After `F_i` the accumulated frame's `z` column is joint `i`'s axis in base axes and its origin a point of
/// that axis: exactly what a Jacobian column needs. `Q_i = I` for DH chains (all axes are `z`).
#[derive(Debug, Clone, PartialEq)]
struct Canonical {
    /// `(F_i, kind_i, offset_i)`.
    links: Vec<(Link, JointKind, f64)>,
    tip: Link,
}

/// A constant link transform `F_i` in the form that is cheapest to apply on the right of a moving frame.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Link {
    frame: Frame,
    /// `Some((cos α, sin α))` when the rotation is exactly `Rx(α)` (every DH link, and URDF joints whose origins
    /// only roll): `R · Rx(α)` changes two columns, 12 products instead of 27.
    about_x: Option<(f64, f64)>,
}

impl Link {
    fn new(frame: Frame) -> Self {
        let r = &frame.rotation;
        let (c, s) = (r[(1, 1)], r[(2, 1)]);
        let is_about_x = r[(0, 0)] == 1.0
            && [r[(0, 1)], r[(0, 2)], r[(1, 0)], r[(2, 0)]] == [0.0; 4]
            && r[(1, 2)] == -s
            && r[(2, 2)] == c;
        Self {
            frame,
            about_x: is_about_x.then_some((c, s)),
        }
    }
}

/// A rigid transform per lane (one posture per lane of `L`): `rotation[i][j]` is row `i`, column `j` of the
/// rotation matrix, `translation` the origin, in base coordinates: `x_base = R x + t`.
///
/// ```
/// use nalgebra::Point3;
/// use screw_core::lanes::{F64x4, Lanes};
/// use screw_core::SerialChain;
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// let q = [F64x4([0.0, 0.5, 1.0, 1.5])];
/// let mut cols = [[F64x4::splat(0.0); 6]];
/// let tip = arm.jacobian_lanes(&q, &Point3::origin(), &mut cols).unwrap();
/// let p = tip.transform_point(&Point3::new(0.0, 0.0, 0.0));
/// assert!((p[0].lane(1) - 0.5f64.cos()).abs() < 1e-15 && (p[1].lane(3) - 1.5f64.sin()).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneFrame<L> {
    /// `R` by rows.
    pub rotation: [[L; 3]; 3],
    /// `t`.
    pub translation: [L; 3],
}

impl<L: Lanes> LaneFrame<L> {
    /// The constant frame `f` in every lane.
    #[inline(always)]
    fn splat(f: &Frame) -> Self {
        Self {
            rotation: core::array::from_fn(|i| {
                core::array::from_fn(|j| L::splat(f.rotation[(i, j)]))
            }),
            translation: core::array::from_fn(|i| L::splat(f.translation[i])),
        }
    }

    /// `self · link`: `(R R_F, t + R t_F)`.
    #[inline(always)]
    fn then(&self, link: &Link) -> Self {
        let f = &link.frame;
        let r = &self.rotation;
        let translation = core::array::from_fn(|i| {
            let [a, b, c] = r[i];
            c.mul_add(
                L::splat(f.translation[2]),
                b.mul_add(
                    L::splat(f.translation[1]),
                    a.mul_add(L::splat(f.translation[0]), self.translation[i]),
                ),
            )
        });
        let rotation = match link.about_x {
            Some((cos, sin)) => {
                let (cos, sin) = (L::splat(cos), L::splat(sin));
                // R Rx(α): column 1 ← c₁ cos α + c₂ sin α, column 2 ← c₂ cos α − c₁ sin α.
                core::array::from_fn(|i| {
                    let [a, b, c] = r[i];
                    [a, c.mul_add(sin, b * cos), c.mul_add(cos, -(b * sin))]
                })
            }
            None => core::array::from_fn(|i| {
                let [a, b, c] = r[i];
                core::array::from_fn(|j| {
                    c.mul_add(
                        L::splat(f.rotation[(2, j)]),
                        b.mul_add(
                            L::splat(f.rotation[(1, j)]),
                            a * L::splat(f.rotation[(0, j)]),
                        ),
                    )
                })
            }),
        };
        Self {
            rotation,
            translation,
        }
    }

    /// `R p + t` for a constant point `p` (tip-frame coordinates to base coordinates).
    #[inline(always)]
    pub fn transform_point(&self, p: &Point3<f64>) -> [L; 3] {
        core::array::from_fn(|i| {
            let [a, b, c] = self.rotation[i];
            c.mul_add(
                L::splat(p.z),
                b.mul_add(L::splat(p.y), a.mul_add(L::splat(p.x), self.translation[i])),
            )
        })
    }
}

/// One posture's frame by columns, the layout of single-posture FK: `x`, `y`, `z` are the rotation's
/// columns and `t` the origin, lanes 0–2 (lane 3 unused), so that a link or a joint motion is a handful of
/// four-lane operations. Every entry is computed by exactly the operations [`LaneFrame::then`] applies to it
/// (same products, same order), so both layouts give the same bits.
#[derive(Debug, Clone, Copy)]
struct ColumnFrame {
    x: F64x4,
    y: F64x4,
    z: F64x4,
    t: F64x4,
}

impl ColumnFrame {
    #[inline(always)]
    fn from_frame(f: &Frame) -> Self {
        let col = |j: usize| F64x4::from_fn(|i| if i < 3 { f.rotation[(i, j)] } else { 0.0 });
        Self {
            x: col(0),
            y: col(1),
            z: col(2),
            t: F64x4::from_fn(|i| if i < 3 { f.translation[i] } else { 0.0 }),
        }
    }

    /// `self · link`, entry by entry [`LaneFrame::then`].
    #[inline(always)]
    fn then(&self, link: &Link) -> Self {
        let f = &link.frame;
        let (x, y, z) = (self.x, self.y, self.z);
        let sp = |v: f64| F64x4::splat(v);
        let t = z.mul_add(
            sp(f.translation[2]),
            y.mul_add(
                sp(f.translation[1]),
                x.mul_add(sp(f.translation[0]), self.t),
            ),
        );
        match link.about_x {
            Some((cos, sin)) => {
                let (cos, sin) = (sp(cos), sp(sin));
                Self {
                    x,
                    y: z.mul_add(sin, y * cos),
                    z: z.mul_add(cos, -(y * sin)),
                    t,
                }
            }
            None => {
                let col = |j: usize| {
                    z.mul_add(
                        sp(f.rotation[(2, j)]),
                        y.mul_add(sp(f.rotation[(1, j)]), x * sp(f.rotation[(0, j)])),
                    )
                };
                Self {
                    x: col(0),
                    y: col(1),
                    z: col(2),
                    t,
                }
            }
        }
    }

    /// `R p + t`, entry by entry [`LaneFrame::transform_point`].
    #[inline(always)]
    fn transform_point(&self, p: &Point3<f64>) -> [f64; 3] {
        let sp = |v: f64| F64x4::splat(v);
        let v = self.z.mul_add(
            sp(p.z),
            self.y.mul_add(sp(p.y), self.x.mul_add(sp(p.x), self.t)),
        );
        [v.0[0], v.0[1], v.0[2]]
    }

    fn frame(&self) -> Frame {
        let (x, y, z) = (self.x.0, self.y.0, self.z.0);
        Frame {
            rotation: Matrix3::new(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]),
            translation: Vector3::new(self.t.0[0], self.t.0[1], self.t.0[2]),
        }
    }
}

/// A rotation `Q` with `Q ẑ = a` for a unit `a`: the columns are an orthonormal right-handed basis
/// `(b₁, b₂, a)` (Duff et al., "Building an orthonormal basis, revisited", JCGT 2017). Branch-free in the
/// axis except for the sign of `a_z`, exact for `a = ẑ` (`Q = I`), and accurate for axes arbitrarily close to
/// `±ẑ` (a rotation-between-vectors built on `acos(ẑ·a)` rounds small tilts to zero).
fn rotation_z_to(a: &Unit<Vector3<f64>>) -> Matrix3<f64> {
    let (x, y, z) = (a.x, a.y, a.z);
    let sign = 1.0f64.copysign(z);
    let k = -1.0 / (sign + z);
    let b = x * y * k;
    let b1 = Vector3::new(1.0 + sign * x * x * k, sign * b, -sign * x);
    let b2 = Vector3::new(b, sign + y * y * k, -y);
    Matrix3::from_columns(&[b1, b2, a.into_inner()])
}

impl Canonical {
    fn new(joints: &[Joint], tip: &Isometry3<f64>) -> Self {
        let mut prev_q_t = Matrix3::identity();
        let mut links = Vec::with_capacity(joints.len());
        for j in joints {
            let q = rotation_z_to(&j.axis);
            let origin = Frame::from_isometry(&j.origin);
            let f = Frame {
                rotation: prev_q_t * origin.rotation * q,
                translation: prev_q_t * origin.translation,
            };
            links.push((Link::new(f), j.kind, j.offset));
            prev_q_t = q.transpose();
        }
        let tip = Frame::from_isometry(tip);
        Self {
            links,
            tip: Link::new(Frame {
                rotation: prev_q_t * tip.rotation,
                translation: prev_q_t * tip.translation,
            }),
        }
    }

    /// Forward kinematics on lanes (one posture per lane: [`SerialChain::jacobian_lanes`]):
    /// `F_1 M_z(s_1) … F_n M_z(s_n) tip'` with `s_i = q_i + offset_i`, calling `at_joint(i, frame)` with the
    /// frame after `F_i` (its `z` column is joint `i`'s axis, its origin a point of the axis) before the motion.
    /// `q` must have one entry per joint (checked by the callers).
    #[inline(always)]
    fn walk<L: Lanes>(
        &self,
        q: &[L],
        mut at_joint: impl FnMut(usize, &LaneFrame<L>),
    ) -> LaneFrame<L> {
        let mut t: Option<LaneFrame<L>> = None;
        // The sines and cosines first, while nothing else waits: they are independent of each other and of
        // the frame products, so their latency overlaps (the first `PRE` joints; later ones inline).
        const PRE: usize = 8;
        let mut pre = [(L::splat(0.0), L::splat(1.0)); PRE];
        for (p, ((_, kind, offset), &qi)) in pre.iter_mut().zip(self.links.iter().zip(q)) {
            if *kind == JointKind::Revolute {
                *p = (qi + L::splat(*offset)).sin_cos();
            }
        }
        for (i, ((link, kind, offset), &qi)) in self.links.iter().zip(q).enumerate() {
            let mut f = match &t {
                Some(t) => t.then(link),
                None => LaneFrame::splat(&link.frame),
            };
            at_joint(i, &f);
            let s = qi + L::splat(*offset);
            match kind {
                JointKind::Revolute => {
                    // R · Rz(s): only the first two columns change.
                    let (sn, cs) = match pre.get(i) {
                        Some(&p) => p,
                        None => s.sin_cos(),
                    };
                    for row in f.rotation.iter_mut() {
                        let [c0, c1, _] = *row;
                        row[0] = c1.mul_add(sn, c0 * cs);
                        row[1] = c1.mul_add(cs, -(c0 * sn));
                    }
                }
                JointKind::Prismatic => {
                    for (tr, row) in f.translation.iter_mut().zip(f.rotation.iter()) {
                        *tr = row[2].mul_add(s, *tr);
                    }
                }
            }
            t = Some(f);
        }
        match &t {
            Some(t) => t.then(&self.tip),
            None => LaneFrame::splat(&self.tip.frame),
        }
    }

    /// [`Canonical::walk`] for one posture, frames by columns ([`ColumnFrame`]): the same bits as any lane of
    /// `walk` (checked by the property test `packed_jacobian_is_the_scalar_one_per_lane`), in 1,460
    /// instructions instead of 1,876 for the PUMA's FK + J under [`on_widest_target`]. The sines and cosines
    /// of the first eight joints are computed four joints per [`F64x4`], each lane the polynomial of
    /// [`crate::lanes::sin_cos`].
    #[inline(always)]
    fn walk_columns(
        links: &[(Link, JointKind, f64)],
        tip: &Link,
        q: &[f64],
        mut at_joint: impl FnMut(usize, &ColumnFrame),
    ) -> ColumnFrame {
        const PRE: usize = 8;
        let mut sines = [F64x4::splat(0.0); PRE / 4];
        let mut cosines = [F64x4::splat(1.0); PRE / 4];
        for (pack, (sn, cs)) in sines.iter_mut().zip(cosines.iter_mut()).enumerate() {
            if 4 * pack >= links.len() {
                break;
            }
            let s = F64x4::from_fn(|l| match (links.get(4 * pack + l), q.get(4 * pack + l)) {
                (Some((_, JointKind::Revolute, offset)), Some(&qi)) => qi + offset,
                _ => 0.0,
            });
            (*sn, *cs) = s.sin_cos();
        }
        let mut t: Option<ColumnFrame> = None;
        for (i, ((link, kind, offset), &qi)) in links.iter().zip(q).enumerate() {
            let mut f = match &t {
                Some(t) => t.then(link),
                None => ColumnFrame::from_frame(&link.frame),
            };
            at_joint(i, &f);
            let s = qi + offset;
            match kind {
                JointKind::Revolute => {
                    let (sn, cs) = match (sines.get(i / 4), cosines.get(i / 4)) {
                        (Some(sn), Some(cs)) => (sn.0[i % 4], cs.0[i % 4]),
                        // The polynomial, as for the packs (`f64::sin_cos` differs in the last bit).
                        _ => Lanes::sin_cos(s),
                    };
                    let (sn, cs) = (F64x4::splat(sn), F64x4::splat(cs));
                    // R · Rz(s): only the first two columns change.
                    let (x, y) = (f.x, f.y);
                    f.x = y.mul_add(sn, x * cs);
                    f.y = y.mul_add(cs, -(x * sn));
                }
                JointKind::Prismatic => f.t = f.z.mul_add(F64x4::splat(s), f.t),
            }
            t = Some(f);
        }
        match &t {
            Some(t) => t.then(tip),
            None => ColumnFrame::from_frame(&tip.frame),
        }
    }

    /// The body of [`SerialChain::jacobian_and_pose_into`], for checked inputs.
    #[inline(always)]
    fn jacobian_and_pose<C: Dim, S: StorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        point: &Point3<f64>,
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<(Matrix3<f64>, Vector3<f64>), ScrewError> {
        // Six joints (the common arm) as arrays: the loops unroll and every index is a constant.
        if let (Ok(links), Ok(q)) = (
            <&[_; 6]>::try_from(&self.links[..]),
            <&[f64; 6]>::try_from(q),
        ) {
            return Self::jacobian_and_pose_of(links, &self.tip, q, point, out);
        }
        Self::jacobian_and_pose_of(&self.links, &self.tip, q, point, out)
    }

    /// [`Canonical::jacobian_and_pose`] on the given links.
    #[inline(always)]
    fn jacobian_and_pose_of<C: Dim, S: StorageMut<f64, U6, C>>(
        links: &[(Link, JointKind, f64)],
        tip: &Link,
        q: &[f64],
        point: &Point3<f64>,
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<(Matrix3<f64>, Vector3<f64>), ScrewError> {
        // One pass of FK stores each joint's axis z_i and origin o_i in its own output column (the output is
        // the scratch memory: nothing is allocated); once the tool point P is known the columns are finished
        // in place.
        let tip = Self::walk_columns(links, tip, q, |i, f| {
            let mut col = out.column_mut(i);
            for r in 0..3 {
                col[r] = f.t.0[r];
                col[r + 3] = f.z.0[r];
            }
        });
        let p = tip.transform_point(point);
        // `x · 0` is ±0 for finite x and NaN for ±∞ or NaN (IEEE: the compiler may not fold it): summed over
        // the column entries that can overflow, this checks them in two instructions each (a full `is_finite`
        // scan of the 6×n output cost a fifth of the function's instructions, measured with callgrind).
        let mut probe = 0.0;
        for (i, (_, kind, _)) in links.iter().enumerate() {
            let mut col = out.column_mut(i);
            let o = [col[0], col[1], col[2]];
            let z = [col[3], col[4], col[5]];
            let c = finish_column(*kind, o, z, &p);
            // Finite poses can still give an overflowing z × (P − o) for points near ±f64::MAX.
            probe += c[0] * 0.0 + c[1] * 0.0 + c[2] * 0.0;
            for (dst, v) in col.iter_mut().zip(c) {
                *dst = v;
            }
        }
        // Every o_i and z_i is finite when the tip pose is: an overflow in any joint frame propagates to it.
        let tip = tip.frame();
        if !tip.is_finite() {
            return Err(ScrewError::NonFinite {
                what: "forward kinematics (overflow)",
            });
        }
        if probe != 0.0 {
            return Err(ScrewError::NonFinite {
                what: "jacobian (overflow)",
            });
        }
        Ok((tip.rotation, tip.translation))
    }

    /// `base_from_tip` for a posture already checked against the chain.
    fn base_from_tip(&self, q: &[f64]) -> Frame {
        struct Fk<'a>(&'a Canonical, &'a [f64]);
        impl TargetKernel for Fk<'_> {
            type Output = Frame;
            #[inline(always)]
            fn run(self) -> Frame {
                Canonical::walk_columns(&self.0.links, &self.0.tip, self.1, |_, _| {}).frame()
            }
        }
        on_widest_target(Fk(self, q))
    }
}

/// Jacobian column `i` at `P` from joint `i`'s origin `o` and axis `z`: `[z × (P − o); z]` (revolute) or
/// `[z; 0]` (prismatic).
#[inline(always)]
fn finish_column<L: Lanes>(kind: JointKind, o: [L; 3], z: [L; 3], p: &[L; 3]) -> [L; 6] {
    match kind {
        JointKind::Revolute => {
            let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
            [
                z[1].mul_add(d[2], -(z[2] * d[1])),
                z[2].mul_add(d[0], -(z[0] * d[2])),
                z[0].mul_add(d[1], -(z[1] * d[0])),
                z[0],
                z[1],
                z[2],
            ]
        }
        JointKind::Prismatic => {
            let zero = L::splat(0.0);
            [z[0], z[1], z[2], zero, zero, zero]
        }
    }
}

/// `Rz(θ) Tz(d) Tx(a) Rx(α)` pieces used by the DH builders.
fn rot_z(t: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t),
    )
}
fn rot_x(t: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), t),
    )
}
fn trans(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}

/// `pose` with a finite translation and a unit rotation quaternion (re-normalised if it is not unit to
/// rounding, as after `new_unchecked`).
fn checked_pose(pose: &Isometry3<f64>, what: &'static str) -> Result<Isometry3<f64>, ScrewError> {
    if !pose
        .translation
        .vector
        .iter()
        .chain(pose.rotation.coords.iter())
        .all(|x| x.is_finite())
    {
        return Err(ScrewError::NonFinite { what });
    }
    let q = pose.rotation.into_inner();
    let n = q.norm();
    if (n - 1.0).abs() <= 4.0 * f64::EPSILON {
        return Ok(*pose);
    }
    if n == 0.0 || !n.is_finite() {
        return Err(ScrewError::ZeroDirection { what });
    }
    Ok(Isometry3::from_parts(
        pose.translation,
        UnitQuaternion::new_unchecked(q / n),
    ))
}

pub(crate) fn check_finite(values: &[f64], what: &'static str) -> Result<(), ScrewError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ScrewError::NonFinite { what })
    }
}

/// Finite inputs can still overflow (lengths near `f64::MAX`): refuse an infinite result instead of returning it.
fn check_finite_pose(t: Isometry3<f64>, what: &'static str) -> Result<Isometry3<f64>, ScrewError> {
    if t.translation
        .vector
        .iter()
        .chain(t.rotation.coords.iter())
        .all(|x| x.is_finite())
    {
        Ok(t)
    } else {
        Err(ScrewError::NonFinite { what })
    }
}

pub(crate) fn check_len(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), ScrewError> {
    if expected == found {
        Ok(())
    } else {
        Err(ScrewError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

/// Options of the DH builders beyond `(d, a, α)`.
///
/// ```
/// use screw_core::{DhOptions, JointKind, SerialChain};
/// let opts = DhOptions { joint_kinds: Some(vec![JointKind::Prismatic]), ..Default::default() };
/// let slider = SerialChain::from_dh_with(&[0.0], &[0.0], &[0.0], &opts).unwrap();
/// let tip = slider.base_from_tip(&[0.25]).unwrap();
/// assert!((tip.translation.vector.z - 0.25).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DhOptions {
    /// `θ` offsets (revolute: added to `q`; prismatic: the constant `θ`), radians. Default zeros.
    pub offset: Option<Vec<f64>>,
    /// Joint kinds. Default all revolute. For a prismatic joint `d` is added to `q`.
    pub joint_kinds: Option<Vec<JointKind>>,
    /// Modified (Craig) DH instead of standard DH.
    pub modified: bool,
}

impl SerialChain {
    /// Build a chain from joints and the tip pose in the last joint frame.
    ///
    /// Joint axes and pose rotations built with `new_unchecked` are re-normalised here, so that every later
    /// computation can rely on unit axes and unit quaternions.
    ///
    /// # Errors
    /// [`ScrewError::EmptyChain`] for no joints; [`ScrewError::NonFinite`] for non-finite poses, axes or offsets;
    /// [`ScrewError::ZeroDirection`] for a zero joint axis or a zero rotation quaternion;
    /// [`ScrewError::InvalidLimits`] for an empty or NaN joint range.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Vector3};
    /// use screw_core::{Joint, JointKind, ScrewError, SerialChain};
    /// let shoulder = Joint::new("shoulder", JointKind::Revolute, Isometry3::identity(), Vector3::z_axis());
    /// let arm = SerialChain::new(vec![shoulder], Isometry3::translation(1.0, 0.0, 0.0)).unwrap();
    /// assert_eq!(arm.dof(), 1);
    /// assert_eq!(SerialChain::new(vec![], Isometry3::identity()), Err(ScrewError::EmptyChain));
    /// ```
    pub fn new(mut joints: Vec<Joint>, tip: Isometry3<f64>) -> Result<Self, ScrewError> {
        if joints.is_empty() {
            return Err(ScrewError::EmptyChain);
        }
        for j in &mut joints {
            j.origin = checked_pose(&j.origin, "joint origin")?;
            if !j.offset.is_finite() {
                return Err(ScrewError::NonFinite {
                    what: "joint offset",
                });
            }
            if !j.axis.iter().all(|x| x.is_finite()) {
                return Err(ScrewError::NonFinite { what: "joint axis" });
            }
            j.limits.check(&j.name)?;
            if (j.axis.norm() - 1.0).abs() > 4.0 * f64::EPSILON {
                let (axis, _) = crate::screw::unit_and_norm(&j.axis.into_inner())
                    .ok_or(ScrewError::ZeroDirection { what: "joint axis" })?;
                j.axis = axis;
            }
        }
        let tip = checked_pose(&tip, "tip pose")?;
        Ok(Self::from_checked_parts(joints, tip))
    }

    /// Standard DH (Verotti et al. 2016 Table 2), all revolute: `A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`, `θ_i = q_i`.
    /// Lengths in metres, angles in radians. The tip frame is frame `n`.
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] if the three slices differ in length; see [`SerialChain::new`].
    ///
    /// ```
    /// use screw_core::SerialChain;
    /// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    /// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    /// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    /// let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
    /// assert_eq!(puma.dof(), 6);
    /// ```
    pub fn from_dh(d: &[f64], a: &[f64], alpha: &[f64]) -> Result<Self, ScrewError> {
        Self::from_dh_with(d, a, alpha, &DhOptions::default())
    }

    /// DH chain with offsets, joint kinds and the standard/modified choice of [`DhOptions`].
    ///
    /// Standard: `A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`. Modified (Craig), row `i` holding
    /// `(α_{i−1}, a_{i−1}, d_i, θ_i)`: `A_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)`.
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] for slices of different lengths, [`ScrewError::NonFinite`],
    /// [`ScrewError::EmptyChain`].
    ///
    /// ```
    /// use screw_core::{DhOptions, SerialChain};
    /// // The same planar 2R arm in standard and in modified DH (modified rows hold (α_{i−1}, a_{i−1}, d_i)).
    /// let standard = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    /// let opts = DhOptions { modified: true, ..Default::default() };
    /// let modified = SerialChain::from_dh_with(&[0.0, 0.0], &[0.0, 1.0], &[0.0, 0.0], &opts)
    ///     .unwrap()
    ///     .with_tool(nalgebra::Isometry3::translation(1.0, 0.0, 0.0));
    /// let q = [0.4, -1.1];
    /// let (a, b) = (standard.base_from_tip(&q).unwrap(), modified.base_from_tip(&q).unwrap());
    /// assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
    /// ```
    pub fn from_dh_with(
        d: &[f64],
        a: &[f64],
        alpha: &[f64],
        opts: &DhOptions,
    ) -> Result<Self, ScrewError> {
        let n = d.len();
        check_len("a", n, a.len())?;
        check_len("alpha", n, alpha.len())?;
        let zeros = vec![0.0; n];
        let offset = opts.offset.as_deref().unwrap_or(&zeros);
        check_len("offset", n, offset.len())?;
        let revolute = vec![JointKind::Revolute; n];
        let kinds = opts.joint_kinds.as_deref().unwrap_or(&revolute);
        check_len("joint_types", n, kinds.len())?;
        for (v, what) in [(d, "d"), (a, "a"), (alpha, "alpha"), (offset, "offset")] {
            check_finite(v, what)?;
        }
        let mut joints = Vec::with_capacity(n);
        // `carry` is the fixed transform between the previous joint's motion and this joint's motion.
        let mut carry = Isometry3::identity();
        for i in 0..n {
            let (origin, joint_offset, post) = if opts.modified {
                let pre = carry * rot_x(alpha[i]) * trans(a[i], 0.0, 0.0);
                match kinds[i] {
                    JointKind::Revolute => (pre, offset[i], trans(0.0, 0.0, d[i])),
                    JointKind::Prismatic => (pre * rot_z(offset[i]), d[i], Isometry3::identity()),
                }
            } else {
                let post_fixed = trans(a[i], 0.0, 0.0) * rot_x(alpha[i]);
                match kinds[i] {
                    // Rz(θ) and Tz(d) commute, so Tz(d) moves after the joint motion.
                    JointKind::Revolute => (carry, offset[i], trans(0.0, 0.0, d[i]) * post_fixed),
                    JointKind::Prismatic => (carry * rot_z(offset[i]), d[i], post_fixed),
                }
            };
            let mut joint = Joint::new(
                format!("joint{}", i + 1),
                kinds[i],
                origin,
                Vector3::z_axis(),
            );
            joint.offset = joint_offset;
            joints.push(joint);
            carry = post;
        }
        Self::new(joints, carry)
    }

    /// Assemble a chain from validated joints and tip, deriving the canonical form.
    fn from_checked_parts(joints: Vec<Joint>, tip: Isometry3<f64>) -> Self {
        let canonical = Canonical::new(&joints, &tip);
        Self {
            joints,
            tip,
            canonical,
        }
    }

    /// The number of moving joints `n`.
    ///
    /// ```
    /// let arm = screw_core::SerialChain::from_dh(&[0.0; 3], &[1.0; 3], &[0.0; 3]).unwrap();
    /// assert_eq!(arm.dof(), 3);
    /// ```
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints, base to tip.
    ///
    /// ```
    /// let arm = screw_core::SerialChain::from_dh(&[0.0; 2], &[1.0; 2], &[0.0; 2]).unwrap();
    /// assert_eq!(arm.joints()[1].name, "joint2");
    /// ```
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The tip pose in the last joint's moving frame.
    ///
    /// ```
    /// // Standard DH: the last row's Tz(d) Tx(a) Rx(α) is the tip pose.
    /// let arm = screw_core::SerialChain::from_dh(&[0.3], &[0.5], &[0.0]).unwrap();
    /// assert_eq!(arm.tip().translation.vector, nalgebra::Vector3::new(0.5, 0.0, 0.3));
    /// ```
    pub fn tip(&self) -> &Isometry3<f64> {
        &self.tip
    }

    /// A copy with the tip frame moved by `tip_from_tool` (e.g. a tool offset).
    ///
    /// ```
    /// use nalgebra::Isometry3;
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap().with_tool(Isometry3::translation(0.5, 0.0, 0.0));
    /// assert!((arm.base_from_tip(&[0.0]).unwrap().translation.vector.x - 1.5).abs() < 1e-15);
    /// ```
    pub fn with_tool(&self, tip_from_tool: Isometry3<f64>) -> Self {
        Self::from_checked_parts(self.joints.clone(), self.tip * tip_from_tool)
    }

    /// [`SerialChain::with_tool`], checking the tool pose first.
    ///
    /// # Errors
    /// [`ScrewError::NonFinite`] for a non-finite tool pose, [`ScrewError::ZeroDirection`] for a zero quaternion.
    ///
    /// ```
    /// use nalgebra::Isometry3;
    /// use screw_core::{ScrewError, SerialChain};
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    /// assert!(arm.try_with_tool(Isometry3::translation(0.1, 0.0, 0.0)).is_ok());
    /// assert_eq!(
    ///     arm.try_with_tool(Isometry3::translation(f64::NAN, 0.0, 0.0)),
    ///     Err(ScrewError::NonFinite { what: "tool pose" })
    /// );
    /// ```
    pub fn try_with_tool(&self, tip_from_tool: Isometry3<f64>) -> Result<Self, ScrewError> {
        let tool = checked_pose(&tip_from_tool, "tool pose")?;
        let moved = self.with_tool(tool);
        // The composed tip pose can overflow even when both factors are finite.
        check_finite_pose(moved.tip, "tool pose")?;
        Ok(moved)
    }

    fn check_q(&self, q: &[f64]) -> Result<(), ScrewError> {
        check_len("q", self.dof(), q.len())?;
        check_finite(q, "q")
    }

    /// Forward kinematics: the pose of the tip frame in the base frame.
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] if `q.len() != dof()`, [`ScrewError::NonFinite`] for NaN/inf in `q`
    /// or when the pose overflows `f64`.
    ///
    /// ```
    /// use std::f64::consts::FRAC_PI_2;
    /// use nalgebra::Vector3;
    /// let arm = screw_core::SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    /// let t = arm.base_from_tip(&[FRAC_PI_2, -FRAC_PI_2]).unwrap();
    /// assert!((t.translation.vector - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
    /// assert!(t.rotation.angle() < 1e-12);
    /// ```
    pub fn base_from_tip(&self, q: &[f64]) -> Result<Isometry3<f64>, ScrewError> {
        self.check_q(q)?;
        self.canonical
            .base_from_tip(q)
            .to_isometry("forward kinematics (overflow)")
    }

    /// The pose of every joint frame (after its motion) in the base frame, base to tip, followed by the tip.
    ///
    /// # Errors
    /// As [`SerialChain::base_from_tip`].
    ///
    /// ```
    /// let arm = screw_core::SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    /// let frames = arm.base_from_joints(&[0.0, 0.0]).unwrap();
    /// // After joint 1's motion (before its link a₁) the frame is at the base; the tip is at (2, 0, 0).
    /// assert_eq!(frames.len(), 3);
    /// assert!(frames[0].translation.vector.norm() < 1e-15);
    /// assert!((frames[2].translation.vector.x - 2.0).abs() < 1e-15);
    /// ```
    pub fn base_from_joints(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, ScrewError> {
        self.check_q(q)?;
        let mut t = Isometry3::identity();
        let mut out = Vec::with_capacity(self.dof() + 1);
        for (j, &qi) in self.joints.iter().zip(q) {
            t = t * j.origin * j.motion(qi);
            out.push(check_finite_pose(t, "forward kinematics (overflow)")?);
        }
        out.push(check_finite_pose(
            t * self.tip,
            "forward kinematics (overflow)",
        )?);
        Ok(out)
    }

    /// Geometric Jacobian at the tool point `point_in_tip` (tip-frame coordinates), base axes, linear-first,
    /// written into `out` (6 × n, preallocated: no heap allocation). Returns `base_from_tip`.
    ///
    /// # Errors
    /// As [`SerialChain::base_from_tip`]; [`ScrewError::DimensionMismatch`] if `out` has not `n` columns;
    /// [`ScrewError::NonFinite`] for a non-finite point.
    ///
    /// ```
    /// use nalgebra::{Matrix6xX, Point3};
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    /// let mut j = Matrix6xX::zeros(2);
    /// arm.jacobian_into(&[0.0, 0.0], &Point3::origin(), &mut j).unwrap();
    /// assert!((j[(1, 0)] - 2.0).abs() < 1e-12 && (j[(5, 1)] - 1.0).abs() < 1e-12);
    /// ```
    pub fn jacobian_into<C: Dim, S: StorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<Isometry3<f64>, ScrewError> {
        // The quaternion is formed inside the kernel: compiled for the same target, and the pose is not
        // returned through memory only to be read back (measured: 10 % of the call).
        #[inline(always)]
        fn to_isometry((rotation, translation): Pose) -> Result<Isometry3<f64>, ScrewError> {
            // Finite (checked): the conversion of a product of rotation matrices, accurate to rounding.
            Frame {
                rotation,
                translation,
            }
            .to_isometry("forward kinematics (overflow)")
        }
        self.check_jacobian_args(q, point_in_tip, out)?;
        on_widest_target(JacobianKernel {
            chain: &self.canonical,
            q,
            point: point_in_tip,
            out,
            finish: to_isometry,
        })
    }

    /// [`SerialChain::jacobian_into`], returning `base_from_tip` as its rotation matrix `R` and translation `t`
    /// (`x_base = R x_tip + t`): what a control loop multiplies with, without the quaternion of an `Isometry3`.
    ///
    /// # Errors
    /// As [`SerialChain::jacobian_into`].
    ///
    /// ```
    /// use nalgebra::{Matrix6xX, Point3};
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0, 0.1], &[0.4, 0.3], &[0.5, 0.0]).unwrap();
    /// let (q, mut j1, mut j2) = ([0.3, -0.8], Matrix6xX::zeros(2), Matrix6xX::zeros(2));
    /// let (r, t) = arm.jacobian_and_pose_into(&q, &Point3::origin(), &mut j1).unwrap();
    /// let tip = arm.jacobian_into(&q, &Point3::origin(), &mut j2).unwrap();
    /// assert_eq!(j1, j2);
    /// assert_eq!(t, tip.translation.vector);
    /// assert!((r - tip.rotation.to_rotation_matrix().into_inner()).amax() < 1e-15);
    /// ```
    pub fn jacobian_and_pose_into<C: Dim, S: StorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<(Matrix3<f64>, Vector3<f64>), ScrewError> {
        self.check_jacobian_args(q, point_in_tip, out)?;
        on_widest_target(JacobianKernel {
            chain: &self.canonical,
            q,
            point: point_in_tip,
            out,
            finish: Ok,
        })
    }

    /// The checks of [`SerialChain::jacobian_and_pose_into`].
    #[inline(always)]
    fn check_jacobian_args<C: Dim, S: StorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
        out: &Matrix<f64, U6, C, S>,
    ) -> Result<(), ScrewError> {
        self.check_q(q)?;
        check_len("jacobian columns", self.dof(), out.ncols())?;
        check_finite(point_in_tip.coords.as_slice(), "point")
    }

    /// [`SerialChain::jacobian_into`] for [`Lanes::N`] postures at once (lane `l` of every `q[i]` is posture
    /// `l`): the same arithmetic, one instruction stream for the pack. `columns[i]` receives column `i`,
    /// linear-first; returns `base_from_tip` per lane. With [`crate::lanes::F64x4`] each lane is bit-for-bit
    /// [`SerialChain::jacobian_into`] of that posture.
    ///
    /// The lanes are not checked: a lane with a non-finite `q`, or one whose pose overflows, gets non-finite
    /// entries (check the results, e.g. with `x · 0 == 0`, where it matters).
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] if `q` or `columns` has not `n` entries; [`ScrewError::NonFinite`] for
    /// a non-finite point.
    ///
    /// ```
    /// use nalgebra::{Matrix6xX, Point3};
    /// use screw_core::lanes::{F64x4, Lanes};
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.1, 0.0, 0.2], &[0.5, 0.4, 0.1], &[1.2, -0.4, 0.3]).unwrap();
    /// let postures = [[0.1, 0.2, 0.3], [-1.0, 0.5, 2.0], [0.0; 3], [3.0, -2.0, 1.0]];
    /// let q: Vec<F64x4> = (0..3).map(|j| F64x4::from_fn(|l| postures[l][j])).collect();
    /// let mut cols = vec![[F64x4::splat(0.0); 6]; 3];
    /// let tool = Point3::new(0.0, 0.0, 0.1);
    /// arm.jacobian_lanes(&q, &tool, &mut cols).unwrap();
    /// for (l, ql) in postures.iter().enumerate() {
    ///     let mut j = Matrix6xX::zeros(3);
    ///     arm.jacobian_into(ql, &tool, &mut j).unwrap();
    ///     for (c, col) in cols.iter().enumerate() {
    ///         for r in 0..6 {
    ///             assert_eq!(col[r].lane(l), j[(r, c)]);
    ///         }
    ///     }
    /// }
    /// ```
    #[inline(always)]
    pub fn jacobian_lanes<L: Lanes>(
        &self,
        q: &[L],
        point_in_tip: &Point3<f64>,
        columns: &mut [[L; 6]],
    ) -> Result<LaneFrame<L>, ScrewError> {
        check_len("q", self.dof(), q.len())?;
        check_len("jacobian columns", self.dof(), columns.len())?;
        check_finite(point_in_tip.coords.as_slice(), "point")?;
        let tip = self.canonical.walk(q, |i, f| {
            if let Some(col) = columns.get_mut(i) {
                for r in 0..3 {
                    col[r] = f.translation[r];
                    col[r + 3] = f.rotation[r][2];
                }
            }
        });
        let p = tip.transform_point(point_in_tip);
        for (col, (_, kind, _)) in columns.iter_mut().zip(self.canonical.links.iter()) {
            let o = [col[0], col[1], col[2]];
            let z = [col[3], col[4], col[5]];
            *col = finish_column(*kind, o, z, &p);
        }
        Ok(tip)
    }

    /// Geometric Jacobian at the tool point `point_in_tip` (tip-frame coordinates; the tip origin for
    /// `Point3::origin()`), base axes, linear-first: `[δp_P; δθ] = J δq`.
    ///
    /// # Errors
    /// As [`SerialChain::jacobian_into`].
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    /// let j = arm.jacobian(&[0.0], &Point3::origin()).unwrap();
    /// assert!((j[(1, 0)] - 1.0).abs() < 1e-15); // the tip at (1,0,0) moves along +y
    /// ```
    pub fn jacobian(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
    ) -> Result<Matrix6xX<f64>, ScrewError> {
        let mut j = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, point_in_tip, &mut j)?;
        Ok(j)
    }

    /// Body Jacobian: twist of the tip frame referred to the tip origin, in tip axes, linear-first:
    /// `J_b = blockdiag(Rᵀ, Rᵀ) J(tip origin)` with `R` the tip orientation (equivalently `Ad(tip_from_base) J_s`
    /// for the spatial Jacobian `J_s` referred to the base origin).
    ///
    /// # Errors
    /// As [`SerialChain::base_from_tip`].
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    /// let jb = arm.body_jacobian(&[0.3]).unwrap();
    /// assert!((jb[(1, 0)] - 1.0).abs() < 1e-12); // in tip axes the tip always moves along its own y
    /// ```
    pub fn body_jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>, ScrewError> {
        let mut j = Matrix6xX::zeros(self.dof());
        let tip = self.jacobian_into(q, &Point3::origin(), &mut j)?;
        let rt = tip.rotation.inverse().to_rotation_matrix().into_inner();
        for mut col in j.column_iter_mut() {
            let lin = rt * col.fixed_rows::<3>(0);
            let ang = rt * col.fixed_rows::<3>(3);
            col.fixed_rows_mut::<3>(0).copy_from(&lin);
            col.fixed_rows_mut::<3>(3).copy_from(&ang);
        }
        // A rotation preserves norms, not components: a column near f64::MAX can overflow when rotated.
        check_finite(j.as_slice(), "body jacobian (overflow)")?;
        Ok(j)
    }
}

#[cfg(test)]
mod tests {
    use super::rotation_z_to;
    use nalgebra::{Matrix3, Unit, Vector3};

    #[test]
    fn rotation_z_to_is_a_rotation_taking_z_to_the_axis() {
        let axes = [
            Vector3::z(),
            -Vector3::z(),
            Vector3::x(),
            Vector3::new(1e-12, 0.0, 1.0),
            Vector3::new(0.0, 1e-9, -1.0),
            Vector3::new(0.3, -0.4, 0.5),
            Vector3::new(-0.3, 0.4, -0.5),
            Vector3::new(1.0, 1.0, 1e-300),
        ];
        for a in axes {
            let a = Unit::new_normalize(a);
            let q = rotation_z_to(&a);
            assert!(
                (q.transpose() * q - Matrix3::identity()).norm() < 4e-16,
                "{a:?}"
            );
            assert!((q.determinant() - 1.0).abs() < 4e-16, "{a:?}");
            assert_eq!(q.column(2), a.into_inner().column(0));
        }
        assert_eq!(rotation_z_to(&Vector3::z_axis()), Matrix3::identity());
    }
}
