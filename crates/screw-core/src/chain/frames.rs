//! The chain in the form the hot paths evaluate: rotation-matrix frames, the canonical (all axes `z`) links,
//! and the walks that forward kinematics and the Jacobians share, one posture or four lanes at a time.

use super::Joint;
use super::JointKind;
use crate::lanes::{on_widest_target, F64x4, Lanes, TargetKernel};
use crate::ScrewError;
use nalgebra::{
    Dim, Isometry3, Matrix, Matrix3, Point3, Rotation3, StorageMut, Translation3, Unit,
    UnitQuaternion, Vector3, U6,
};

/// A rigid transform as a rotation matrix and a translation: composing two costs 36 multiplications and
/// rotating a vector 9, with no quaternion ↔ matrix conversion on the way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Frame {
    pub(super) rotation: Matrix3<f64>,
    pub(super) translation: Vector3<f64>,
}

impl Frame {
    pub(super) fn from_isometry(t: &Isometry3<f64>) -> Self {
        Self {
            rotation: t.rotation.to_rotation_matrix().into_inner(),
            translation: t.translation.vector,
        }
    }

    /// Whether the pose is finite. Only the translation can overflow: the rotation is a product of rotation
    /// matrices and `Rz(s)` of finite `s` (every input is checked finite), so its entries stay in `[-1, 1]` up
    /// to rounding.
    pub(super) fn is_finite(&self) -> bool {
        self.translation.iter().all(|x| x.is_finite())
    }

    /// The pose, or `NonFinite` if the composition overflowed.
    #[inline(always)]
    pub(super) fn to_isometry(self, what: &'static str) -> Result<Isometry3<f64>, ScrewError> {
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
pub(super) struct JacobianKernel<'a, C: Dim, S: StorageMut<f64, U6, C>, T> {
    pub(super) chain: &'a Canonical,
    pub(super) q: &'a [f64],
    pub(super) point: &'a Point3<f64>,
    pub(super) out: &'a mut Matrix<f64, U6, C, S>,
    pub(super) finish: fn(Pose) -> Result<T, ScrewError>,
}

/// A pose as its rotation matrix and translation (`x_base = R x_tip + t`).
pub(super) type Pose = (Matrix3<f64>, Vector3<f64>);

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
pub(super) struct Canonical {
    /// `(F_i, kind_i, offset_i)`.
    pub(super) links: Vec<(Link, JointKind, f64)>,
    pub(super) tip: Link,
}

/// A constant link transform `F_i` in the form that is cheapest to apply on the right of a moving frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Link {
    pub(super) frame: Frame,
    /// `Some((cos α, sin α))` when the rotation is exactly `Rx(α)` (every DH link, and URDF joints whose origins
    /// only roll): `R · Rx(α)` changes two columns, 12 products instead of 27.
    pub(super) about_x: Option<(f64, f64)>,
}

impl Link {
    pub(super) fn new(frame: Frame) -> Self {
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
    pub(super) fn splat(f: &Frame) -> Self {
        Self {
            rotation: core::array::from_fn(|i| {
                core::array::from_fn(|j| L::splat(f.rotation[(i, j)]))
            }),
            translation: core::array::from_fn(|i| L::splat(f.translation[i])),
        }
    }

    /// `self · link`: `(R R_F, t + R t_F)`.
    #[inline(always)]
    pub(super) fn then(&self, link: &Link) -> Self {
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
pub(super) struct ColumnFrame {
    pub(super) x: F64x4,
    pub(super) y: F64x4,
    pub(super) z: F64x4,
    pub(super) t: F64x4,
}

impl ColumnFrame {
    #[inline(always)]
    pub(super) fn from_frame(f: &Frame) -> Self {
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
    pub(super) fn then(&self, link: &Link) -> Self {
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
    pub(super) fn transform_point(&self, p: &Point3<f64>) -> [f64; 3] {
        let sp = |v: f64| F64x4::splat(v);
        let v = self.z.mul_add(
            sp(p.z),
            self.y.mul_add(sp(p.y), self.x.mul_add(sp(p.x), self.t)),
        );
        [v.0[0], v.0[1], v.0[2]]
    }

    pub(super) fn frame(&self) -> Frame {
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
pub(super) fn rotation_z_to(a: &Unit<Vector3<f64>>) -> Matrix3<f64> {
    let (x, y, z) = (a.x, a.y, a.z);
    let sign = 1.0f64.copysign(z);
    let k = -1.0 / (sign + z);
    let b = x * y * k;
    let b1 = Vector3::new(1.0 + sign * x * x * k, sign * b, -sign * x);
    let b2 = Vector3::new(b, sign + y * y * k, -y);
    Matrix3::from_columns(&[b1, b2, a.into_inner()])
}

impl Canonical {
    pub(super) fn new(joints: &[Joint], tip: &Isometry3<f64>) -> Self {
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
    pub(super) fn walk<L: Lanes>(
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
    pub(super) fn walk_columns(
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
    pub(super) fn jacobian_and_pose<C: Dim, S: StorageMut<f64, U6, C>>(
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
    pub(super) fn jacobian_and_pose_of<C: Dim, S: StorageMut<f64, U6, C>>(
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
    pub(super) fn base_from_tip(&self, q: &[f64]) -> Frame {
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
pub(super) fn finish_column<L: Lanes>(kind: JointKind, o: [L; 3], z: [L; 3], p: &[L; 3]) -> [L; 6] {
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
