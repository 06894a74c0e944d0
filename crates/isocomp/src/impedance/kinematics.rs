//! One forward-kinematics pass per control tick: the Jacobian `J` at `p_r` and the tip pose `(R_r, p_r)` as a
//! matrix and a vector, with no quaternion on the way.
//!
//! The chain is evaluated in screw-core's canonical form (rebuilt here from the public joints and tip pose,
//! with the same operations, so that the tip pose is bit-identical to `SerialChain::base_from_tip`):
//!
//! ```text
//! base_from_tip = F_1 M_z(s_1) F_2 M_z(s_2) … F_n M_z(s_n) · tip',   s_i = q_i + offset_i
//! F_i = Q_{i−1}ᵀ origin_i Q_i,  tip' = Q_nᵀ tip,  Q_i ẑ = axis_i  (Q_0 = I)
//! after F_i: z_i = R e_3, o_i = p;  J column i = [z_i × (p_r − o_i); z_i] (revolute), [z_i; 0] (prismatic)
//! ```
//!
//! DH links are sparse: `F_i = Tz(d) Tx(a) Rx(α)` has the rotation `[[c₀, 0, 0], [0, ·, ·], [0, ·, ·]]` (the
//! identity when `α = 0`) and the translation `(a, 0, d)`, with exact zeros. `H · F_i` skips the products
//! with those zeros: `x · 0 = ±0` and `y + ±0 = y` for `y ≠ 0`, so the result is the full product's bit for
//! bit (at most the sign of a zero differs, which `==` and every later product and sum ignore).

use super::frames::all_finite;
use nalgebra::{
    Isometry3, Matrix3, Matrix6xX, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};
use screw_core::{JointKind, ScrewError, SerialChain};

/// A rigid transform as a rotation matrix and a translation (`H = [R p; 0 1]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    /// `R`.
    pub(crate) rotation: Matrix3<f64>,
    /// `p`.
    pub(crate) translation: Vector3<f64>,
}

impl Frame {
    pub(crate) fn from_isometry(t: &Isometry3<f64>) -> Self {
        Self {
            rotation: t.rotation.to_rotation_matrix().into_inner(),
            translation: t.translation.vector,
        }
    }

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

/// A 3-vector in four lanes (the fourth is 0): lane-wise products and sums compile to packed SSE2 pairs
/// without shuffles, and round exactly as the 3-vector operations they replace.
type V4 = [f64; 4];

#[inline(always)]
fn mul(a: &V4, s: f64) -> V4 {
    [a[0] * s, a[1] * s, a[2] * s, a[3] * s]
}

#[inline(always)]
fn add(a: &V4, b: &V4) -> V4 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

#[inline(always)]
fn sub(a: &V4, b: &V4) -> V4 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

fn v4(v: &Vector3<f64>) -> V4 {
    [v.x, v.y, v.z, 0.0]
}

/// A frame during the pass: the rotation's columns and the translation, in four lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pose4 {
    c: [V4; 3],
    t: V4,
}

impl Pose4 {
    fn from_frame(f: &Frame) -> Self {
        let r = &f.rotation;
        Self {
            c: [
                v4(&r.column(0).into_owned()),
                v4(&r.column(1).into_owned()),
                v4(&r.column(2).into_owned()),
            ],
            t: v4(&f.translation),
        }
    }

    fn to_frame(self) -> Frame {
        let [c0, c1, c2] = self.c;
        Frame {
            rotation: Matrix3::new(
                c0[0], c1[0], c2[0], c0[1], c1[1], c2[1], c0[2], c1[2], c2[2],
            ),
            translation: Vector3::new(self.t[0], self.t[1], self.t[2]),
        }
    }
}

/// The rotation of a link transform `F`, by its exact zeros.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LinkRotation {
    /// `F = I`.
    Identity,
    /// `F = [[f₀₀, 0, 0], [0, f₁₁, f₁₂], [0, f₂₁, f₂₂]]` (a rotation about `x`, as in DH): `[f₀₀, f₁₁, f₂₁,
    /// f₁₂, f₂₂]`.
    AboutX([f64; 5]),
    /// Any other rotation, by rows: `f[k][j] = F_kj`.
    General([[f64; 3]; 3]),
}

/// The translation of a link transform `F`, by its exact zeros.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LinkTranslation {
    /// `(0, 0, 0)`.
    Zero,
    /// `(a, 0, d)` (DH: either may be zero too).
    Xz(f64, f64),
    /// Any other translation.
    General([f64; 3]),
}

/// A link transform `F` in the form its product `H · F` is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sparse {
    rotation: LinkRotation,
    translation: LinkTranslation,
    /// The dense `F`, used for the first link (`I · F_1 = F_1`).
    dense: Pose4,
}

impl Sparse {
    fn new(f: Frame) -> Self {
        let m = &f.rotation;
        let rotation = if m == &Matrix3::identity() {
            LinkRotation::Identity
        } else if [m[(0, 1)], m[(0, 2)], m[(1, 0)], m[(2, 0)]] == [0.0; 4] {
            LinkRotation::AboutX([m[(0, 0)], m[(1, 1)], m[(2, 1)], m[(1, 2)], m[(2, 2)]])
        } else {
            LinkRotation::General([0, 1, 2].map(|k| [0, 1, 2].map(|j| m[(k, j)])))
        };
        let t = &f.translation;
        let translation = if t == &Vector3::zeros() {
            LinkTranslation::Zero
        } else if t.y == 0.0 {
            LinkTranslation::Xz(t.x, t.z)
        } else {
            LinkTranslation::General([t.x, t.y, t.z])
        };
        Self {
            rotation,
            translation,
            dense: Pose4::from_frame(&f),
        }
    }

    /// `h · F`, rounded as the dense product `[R_h R_F, p_h + R_h p_F]` of screw-core, whose entries are
    /// `(R_i0 F_0j + R_i1 F_1j) + R_i2 F_2j` (module docs).
    #[inline(always)]
    fn after(&self, h: &Pose4) -> Pose4 {
        let [c0, c1, c2] = &h.c;
        let t = match self.translation {
            LinkTranslation::Zero => h.t,
            // (R_i0 a + R_i1 · 0) + R_i2 d = R_i0 a + R_i2 d.
            LinkTranslation::Xz(a, d) => add(&h.t, &add(&mul(c0, a), &mul(c2, d))),
            LinkTranslation::General([x, y, z]) => {
                add(&h.t, &add(&add(&mul(c0, x), &mul(c1, y)), &mul(c2, z)))
            }
        };
        let c = match self.rotation {
            LinkRotation::Identity => h.c,
            LinkRotation::AboutX([f00, f11, f21, f12, f22]) => [
                mul(c0, f00),
                add(&mul(c1, f11), &mul(c2, f21)),
                add(&mul(c1, f12), &mul(c2, f22)),
            ],
            LinkRotation::General([f0, f1, f2]) => {
                let col = |j: usize| add(&add(&mul(c0, f0[j]), &mul(c1, f1[j])), &mul(c2, f2[j]));
                [col(0), col(1), col(2)]
            }
        };
        Pose4 { c, t }
    }
}

/// The transform `F_i` before joint `i`'s motion about (along) its local `z`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Link {
    frame: Sparse,
    prismatic: bool,
    offset: f64,
}

/// A serial chain in canonical form (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Kinematics {
    links: Vec<Link>,
    tip: Sparse,
}

/// `Q` with `Q ẑ = a` (screw-core's basis construction, Duff et al. 2017: exact `Q = I` for `a = ẑ`).
fn rotation_z_to(a: &Unit<Vector3<f64>>) -> Matrix3<f64> {
    let (x, y, z) = (a.x, a.y, a.z);
    let sign = 1.0f64.copysign(z);
    let k = -1.0 / (sign + z);
    let b = x * y * k;
    let b1 = Vector3::new(1.0 + sign * x * x * k, sign * b, -sign * x);
    let b2 = Vector3::new(b, sign + y * y * k, -y);
    Matrix3::from_columns(&[b1, b2, a.into_inner()])
}

impl Kinematics {
    /// The canonical form of `chain`, or `None` if it has a joint kind this module does not evaluate (the
    /// controller then falls back to `SerialChain::jacobian_into`).
    pub(crate) fn new(chain: &SerialChain) -> Option<Self> {
        let mut prev_q_t = Matrix3::identity();
        let mut links = Vec::with_capacity(chain.dof());
        for j in chain.joints() {
            let prismatic = match j.kind {
                JointKind::Revolute => false,
                JointKind::Prismatic => true,
                _ => return None,
            };
            let q = rotation_z_to(&j.axis);
            let origin = Frame::from_isometry(&j.origin);
            let frame = Frame {
                rotation: prev_q_t * origin.rotation * q,
                translation: prev_q_t * origin.translation,
            };
            links.push(Link {
                frame: Sparse::new(frame),
                prismatic,
                offset: j.offset,
            });
            prev_q_t = q.transpose();
        }
        let tip = Frame::from_isometry(chain.tip());
        Some(Self {
            links,
            tip: Sparse::new(Frame {
                rotation: prev_q_t * tip.rotation,
                translation: prev_q_t * tip.translation,
            }),
        })
    }

    /// `J` at the tip origin (world axes, linear-first) into `out`; returns the tip pose `(R_r, p_r)`.
    ///
    /// # Errors
    /// The errors of `SerialChain::jacobian_into`, in its order: `q` length and finiteness, the columns of
    /// `out`, an overflowing tip pose, an overflowing column.
    pub(crate) fn jacobian_into(
        &self,
        q: &[f64],
        out: &mut Matrix6xX<f64>,
    ) -> Result<Frame, ScrewError> {
        let n = self.links.len();
        if q.len() != n {
            return Err(ScrewError::DimensionMismatch {
                what: "q",
                expected: n,
                found: q.len(),
            });
        }
        if !all_finite(q) {
            return Err(ScrewError::NonFinite { what: "q" });
        }
        if out.ncols() != n {
            return Err(ScrewError::DimensionMismatch {
                what: "jacobian columns",
                expected: n,
                found: out.ncols(),
            });
        }
        let cols = out.as_mut_slice();
        // Six joints (the common arm): with the lengths known at compile time the passes unroll.
        if let (Ok(links), Ok(q), Ok(cols)) = (
            <&[Link; 6]>::try_from(self.links.as_slice()),
            <&[f64; 6]>::try_from(q),
            <&mut [f64; 36]>::try_from(&mut *cols),
        ) {
            return self.passes(links, q, cols);
        }
        self.passes(&self.links, q, cols)
    }

    /// The passes of [`Kinematics::jacobian_into`] (lengths already checked: `6 · links = 6 · q = cols`).
    #[inline(always)]
    fn passes(&self, links: &[Link], q: &[f64], cols: &mut [f64]) -> Result<Frame, ScrewError> {
        // Pass 0: sin and cos of the revolute joint angles into their columns (scratch). A call clobbers every
        // vector register, so calling sincos inside pass 1 spilled and reloaded the running frame per joint.
        for (link, (&qi, col)) in links.iter().zip(q.iter().zip(cols.chunks_exact_mut(6))) {
            if !link.prismatic {
                let (sn, cs) = (qi + link.offset).sin_cos();
                col[0] = sn;
                col[1] = cs;
            }
        }
        // Pass 1: each joint's origin o_i and axis z_i into its own column (the output is the scratch memory).
        // A chain has at least one joint; the identity is never used.
        let mut t = links.first().map_or(
            Pose4 {
                c: [
                    [1.0, 0.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0, 0.0],
                    [0.0, 0.0, 1.0, 0.0],
                ],
                t: [0.0; 4],
            },
            |l| l.frame.dense,
        );
        for (i, (link, (&qi, col))) in links
            .iter()
            .zip(q.iter().zip(cols.chunks_exact_mut(6)))
            .enumerate()
        {
            // `I · F_1` is `F_1` exactly (up to the sign of zeros): no product for the first link.
            if i > 0 {
                t = link.frame.after(&t);
            }
            let (sn, cs) = (col[0], col[1]);
            col[..3].copy_from_slice(&t.t[..3]);
            col[3..].copy_from_slice(&t.c[2][..3]);
            if link.prismatic {
                t.t = add(&t.t, &mul(&t.c[2], qi + link.offset));
            } else {
                // R · Rz(s): only the first two columns change.
                let [c0, c1, _] = t.c;
                t.c[0] = add(&mul(&c0, cs), &mul(&c1, sn));
                t.c[1] = sub(&mul(&c1, cs), &mul(&c0, sn));
            }
        }
        let tip = self.tip.after(&t).to_frame();
        if !all_finite(tip.translation.as_slice()) {
            return Err(ScrewError::NonFinite {
                what: "forward kinematics (overflow)",
            });
        }
        // Pass 2: finish the columns at p_r. Only z × (p − o) can overflow (points near ±f64::MAX): a finite
        // sum of those entries proves them finite without a test per entry (see `all_finite`).
        let p = tip.translation;
        let mut probe = 0.0;
        for (link, col) in links.iter().zip(cols.chunks_exact_mut(6)) {
            let (o, z) = (
                Vector3::new(col[0], col[1], col[2]),
                Vector3::new(col[3], col[4], col[5]),
            );
            if link.prismatic {
                col[..3].copy_from_slice(z.as_slice());
                col[3..].fill(0.0);
            } else {
                let lin = z.cross(&(p - o));
                probe += lin.x + lin.y + lin.z;
                col[..3].copy_from_slice(lin.as_slice());
            }
        }
        if !probe.is_finite() && !all_finite(cols) {
            return Err(ScrewError::NonFinite {
                what: "jacobian (overflow)",
            });
        }
        Ok(tip)
    }
}
