//! The batch kernel of the 7-joint engine: packs of [`Lanes::N`] postures through [`Engine7::run`]'s formulas
//! in one instruction stream, for the common configuration (diagonal `k_p`, local target, parallel
//! arrangement, no self-motion stiffness request). Per lane, in `run`'s order:
//!
//! ```text
//! C_p = (J k_p⁻¹) Jᵀ (upper triangle), C_p = L Lᵀ (Cholesky, no pivoting), K_p = L⁻ᵀ L⁻¹,
//! cond(J) ≤ sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p)),  K_c = K_target − K_p,  k_c = Jᵀ (K_target J − K_p J)
//! ```
//!
//! A lane that anything refuses or cannot decide cheaply (a non-finite posture, a non-positive pivot, a bound
//! too close to `max_cond`, an overflow) is recomputed by the scalar [`Engine7::run`], which gives it its exact
//! value or typed error: the pack only ever accepts what the scalar path accepts, with the same arithmetic in the
//! same order: on [`F64x4`] (unfused, compiled for AVX2 where the CPU has it) every output and status is
//! bit-for-bit the single call's.

use super::batch::{
    cheap_accept, record, write_full, ChunkOutputs, ChunkStatus, LaneChoice, Split,
};
use super::kernels::all_true;
use super::seven::{Engine7, Synthesis7};
use crate::IsotropyError;
use nalgebra::Point3;
use screw_core::lanes::{on_widest_target, F64x4, LaneKernel, Lanes, TargetKernel};
use screw_core::SerialChain;

/// The constants of the 7-joint pack kernel: the diagonal of `k_p⁻¹`, the diagonal `d` of the local
/// `K_target`, `cond₂(k_p)`, `max_cond` and the tool point.
#[derive(Debug, Clone, Copy)]
pub(super) struct PackConfig7 {
    pub(super) kp_inv: [f64; 7],
    pub(super) d: [f64; 6],
    pub(super) kp_cond: f64,
    pub(super) max_cond: f64,
    pub(super) tool_point: Point3<f64>,
}

/// One chunk of 7-joint postures: `q` (7 per posture), its status and output slices.
pub(crate) struct Chunk7<'s, 'a, 'b> {
    pub(crate) engine: &'s Engine7,
    pub(crate) arm: &'s SerialChain,
    pub(crate) q: &'a [f64],
    pub(crate) status: ChunkStatus<'a>,
    pub(crate) outputs: ChunkOutputs<'a, 'b>,
}

impl Chunk7<'_, '_, '_> {
    /// Run the chunk on the chosen lanes (packs when the configuration allows, posture by posture otherwise);
    /// the chunk's refusals.
    pub(crate) fn run(self, lanes: LaneChoice) -> Vec<(usize, IsotropyError)> {
        if self.engine.pack_config().is_some() {
            return match lanes {
                LaneChoice::Widest => on_widest_target(Unfused(self)),
                LaneChoice::Portable => LaneKernel::run::<F64x4>(self),
            };
        }
        let Chunk7 {
            engine,
            arm,
            q,
            status,
            mut outputs,
        } = self;
        let ChunkStatus {
            ok,
            cond,
            mut refusals,
            offset,
        } = status;
        for i in 0..ok.len() {
            scalar_posture(
                engine,
                arm,
                q,
                &mut outputs,
                (&mut *ok, &mut *cond, &mut refusals, offset),
                i,
            );
        }
        refusals
    }
}

/// The packs on [`F64x4`] compiled for the widest target features (AVX2 where the CPU has it): unfused
/// multiply-adds, so every output is bit-for-bit that of the single call on every CPU (the 7-joint batch's
/// contract). Fused lanes ([`screw_core::lanes::F64x4Fma`]) would take about 11 % fewer instructions
/// (callgrind) and agree only to rounding.
struct Unfused<K>(K);

impl<K: LaneKernel> TargetKernel for Unfused<K> {
    type Output = K::Output;

    #[inline(always)]
    fn run(self) -> K::Output {
        self.0.run::<F64x4>()
    }
}

/// Posture `i` of a chunk by the scalar engine: its result (NaN for a refusal) into the wanted outputs, row-major,
/// and its status. Out of line: in the pack loop it is the rare case.
#[inline(never)]
fn scalar_posture(
    engine: &Engine7,
    arm: &SerialChain,
    q: &[f64],
    outputs: &mut ChunkOutputs<'_, '_>,
    status: Split<'_>,
    i: usize,
) {
    let r = engine.run(arm, &q[7 * i..7 * i + 7]);
    let [oj, ocp, okp, okc, okcj] = outputs;
    let slots: [(&mut Option<&mut [f64]>, usize, usize); 5] = [
        (oj, 6, 7),
        (ocp, 6, 6),
        (okp, 6, 6),
        (okc, 6, 6),
        (okcj, 7, 7),
    ];
    for (k, (o, rows, cols)) in slots.into_iter().enumerate() {
        let size = rows * cols;
        if let Some(slot) = o
            .as_deref_mut()
            .and_then(|c| c.get_mut(size * i..size * (i + 1)))
        {
            for (e, dst) in slot.iter_mut().enumerate() {
                *dst = match &r {
                    Ok(s) => entry(s, k, e / cols, e % cols),
                    Err(_) => f64::NAN,
                };
            }
        }
    }
    record(status, i, r.map(|s| s.cond_bound));
}

/// Entry `(r, c)` of output `k` (J, C_p, K_p, K_c, k_c) of a scalar result.
#[inline(always)]
fn entry(s: &Synthesis7, k: usize, r: usize, c: usize) -> f64 {
    match k {
        0 => s.j[(r, c)],
        1 => s.c_p.matrix[(r, c)],
        2 => s.k_p.matrix[(r, c)],
        3 => s.k_c.matrix[(r, c)],
        _ => s.kc_joint[(r, c)],
    }
}

/// What a pack computes for its lanes, and which lanes it accepts. Matrices as rows (`m[r][c]`), the
/// Jacobian as its columns (`columns[c][r]`, as the FK walk writes them).
#[derive(Clone, Copy)]
struct Pack7<L: Lanes> {
    columns: [[L; 6]; 7],
    c_p: [[L; 6]; 6],
    k_p: [[L; 6]; 6],
    k_c: [[L; 6]; 6],
    kc_joint: [[L; 7]; 7],
    cond: L,
    accepted: L::Mask,
}

impl<L: Lanes> Pack7<L> {
    /// All zero, nothing accepted.
    fn zeros() -> Self {
        let z = L::splat(0.0);
        Self {
            columns: [[z; 6]; 7],
            c_p: [[z; 6]; 6],
            k_p: [[z; 6]; 6],
            k_c: [[z; 6]; 6],
            kc_joint: [[z; 7]; 7],
            cond: z,
            accepted: z.gt(z),
        }
    }
}

/// Which of the matrices only some outputs need a chunk wants formed: `C_p`, `K_c`.
#[derive(Debug, Clone, Copy)]
struct Want {
    c_p: bool,
    k_c: bool,
}

/// Lanes whose every entry is finite.
#[inline(always)]
fn finite_mask<L: Lanes>(m: L::Mask, xs: impl IntoIterator<Item = L>) -> L::Mask {
    xs.into_iter()
        .fold(m, |m, x| L::and(m, x.abs().le(L::splat(f64::MAX))))
}

/// `‖m‖_F` as nalgebra forms it (column by column, each column's squares summed in order).
#[inline(always)]
fn frobenius6<L: Lanes>(m: &[[L; 6]; 6]) -> L {
    let mut res = L::splat(0.0);
    for c in 0..6 {
        let mut s = L::splat(0.0);
        for row in m {
            s = row[c].mul_add(row[c], s);
        }
        res += s;
    }
    res.sqrt()
}

/// [`Engine7::run_jacobian`] on a pack (diagonal `k_p`, local target, parallel, no self-motion stiffness):
/// the same formulas in the same order, every refusal test a lane mask. `false` only if the chain refuses the
/// pack's dimensions (not reachable: checked at construction).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn pack7<L: Lanes>(
    c: &PackConfig7,
    arm: &SerialChain,
    q: &[L; 7],
    want: Want,
    out: &mut Pack7<L>,
) -> bool {
    if arm
        .jacobian_lanes(q, &c.tool_point, &mut out.columns)
        .is_err()
    {
        return false;
    }
    let jc = &out.columns;
    let q_finite = finite_mask::<L>(all_true::<L>(), q.iter().copied());
    // C_p = (J k_p⁻¹) Jᵀ: the upper triangle as sums of outer products of columns, mirrored.
    let mut cp = [[L::splat(0.0); 6]; 6];
    for k in 0..7 {
        let dk = L::splat(c.kp_inv[k]);
        let jk = jc[k].map(|x| x * dk);
        for col in 0..6 {
            let b = jc[k][col];
            for r in 0..=col {
                cp[r][col] = jk[r].mul_add(b, cp[r][col]);
            }
        }
    }
    for col in 0..6 {
        for r in 0..col {
            cp[col][r] = cp[r][col];
        }
    }
    // Cholesky C_p = L Lᵀ, nalgebra's column order (left-looking); a non-positive (or NaN) pivot masks the lane.
    let mut l = cp;
    let mut pivots_ok = all_true::<L>();
    for j in 0..6 {
        for k in 0..j {
            let factor = -l[j][k];
            for i in j..6 {
                l[i][j] = factor.mul_add(l[i][k], l[i][j]);
            }
        }
        let diag = l[j][j];
        pivots_ok = L::and(pivots_ok, diag.gt(L::splat(0.0)));
        let denom = diag.sqrt();
        l[j][j] = denom;
        for i in j + 1..6 {
            l[i][j] = l[i][j] / denom;
        }
    }
    // K_p = L⁻ᵀ L⁻¹: L⁻¹ by forward substitution, then the upper triangle of L⁻ᵀ L⁻¹, mirrored.
    let mut li = [[L::splat(0.0); 6]; 6];
    for col in 0..6 {
        li[col][col] = L::splat(1.0) / l[col][col];
        for r in col + 1..6 {
            let mut s = L::splat(0.0);
            for k in col..r {
                s = l[r][k].mul_add(li[k][col], s);
            }
            li[r][col] = -s / l[r][r];
        }
    }
    let kp = &mut out.k_p;
    for col in 0..6 {
        for r in 0..=col {
            let mut s = L::splat(0.0);
            for k in col..6 {
                s = li[k][r].mul_add(li[k][col], s);
            }
            kp[r][col] = s;
        }
    }
    for col in 0..6 {
        for r in 0..col {
            kp[col][r] = kp[r][col];
        }
    }
    let kp = &out.k_p;
    out.cond = (frobenius6(&cp) * frobenius6(kp) * L::splat(c.kp_cond)).sqrt();
    let cond_ok = cheap_accept(out.cond, c.max_cond);
    // K_c = K_target − K_p (formed only when wanted); K_c J = K_target J − K_p J; k_c = Jᵀ (K_c J) as an
    // upper triangle, mirrored.
    if want.k_c {
        for r in 0..6 {
            for col in 0..6 {
                let t = if r == col {
                    L::splat(c.d[r])
                } else {
                    L::splat(0.0)
                };
                out.k_c[r][col] = t - kp[r][col];
            }
        }
    }
    let mut kc_j = [[L::splat(0.0); 7]; 6];
    for col in 0..7 {
        for r in 0..6 {
            let mut s = kp[r][0] * jc[col][0];
            for k in 1..6 {
                s = kp[r][k].mul_add(jc[col][k], s);
            }
            kc_j[r][col] = L::splat(c.d[r]) * jc[col][r] - s;
        }
    }
    for col in 0..7 {
        for r in 0..=col {
            let mut s = L::splat(0.0);
            for k in 0..6 {
                s = jc[r][k].mul_add(kc_j[k][col], s);
            }
            out.kc_joint[r][col] = s;
        }
    }
    for col in 0..7 {
        for r in 0..col {
            out.kc_joint[col][r] = out.kc_joint[r][col];
        }
    }
    if want.c_p {
        out.c_p = cp;
    }
    // The finiteness tests of `run_jacobian`: a cheaply accepted bound is finite, so are ‖C_p‖_F and ‖K_p‖_F
    // and with them every entry of C_p and K_p; K_c = diag(d) − K_p then is finite too (d > 0 and K_p's
    // diagonal, a sum of squares, ≥ 0: no overflow). Only k_c (upper triangle, mirrored) is left to test.
    let mut finite = all_true::<L>();
    for col in 0..7 {
        for r in 0..=col {
            finite = L::and(finite, out.kc_joint[r][col].abs().le(L::splat(f64::MAX)));
        }
    }
    out.accepted = [q_finite, pivots_ok, cond_ok, finite]
        .into_iter()
        .fold(all_true::<L>(), L::and);
    true
}

/// Write lane `l` of the pack into posture `i`'s slots of the wanted outputs, row-major.
#[inline(always)]
fn write_lane<L: Lanes>(outputs: &mut ChunkOutputs<'_, '_>, p: &Pack7<L>, i: usize, l: usize) {
    let [oj, ocp, okp, okc, okcj] = outputs;
    if let Some(slot) = oj
        .as_deref_mut()
        .and_then(|c| c.get_mut(42 * i..42 * i + 42))
    {
        for (e, dst) in slot.iter_mut().enumerate() {
            *dst = p.columns[e % 7][e / 7].lane(l);
        }
    }
    for (o, m) in [(ocp, &p.c_p), (okp, &p.k_p), (okc, &p.k_c)] {
        if let Some(slot) = o
            .as_deref_mut()
            .and_then(|c| c.get_mut(36 * i..36 * i + 36))
        {
            for (dst, v) in slot.iter_mut().zip(m.iter().flatten()) {
                *dst = v.lane(l);
            }
        }
    }
    if let Some(slot) = okcj
        .as_deref_mut()
        .and_then(|c| c.get_mut(49 * i..49 * i + 49))
    {
        for (dst, v) in slot.iter_mut().zip(p.kc_joint.iter().flatten()) {
            *dst = v.lane(l);
        }
    }
}

impl LaneKernel for Chunk7<'_, '_, '_> {
    type Output = Vec<(usize, IsotropyError)>;

    #[inline(always)]
    fn run<L: Lanes>(self) -> Self::Output {
        let Chunk7 {
            engine,
            arm,
            q,
            status,
            mut outputs,
        } = self;
        let ChunkStatus {
            ok,
            cond,
            mut refusals,
            offset,
        } = status;
        let Some(config) = engine.pack_config() else {
            return refusals;
        };
        let count = ok.len();
        let want = {
            let [_, ocp, _, okc, _] = &outputs;
            Want {
                c_p: ocp.is_some(),
                k_c: okc.is_some(),
            }
        };
        let mut pack = Pack7::<L>::zeros();
        let mut base = 0;
        while base < count {
            let lanes = L::N.min(count - base);
            // A partial last pack repeats its last posture in the spare lanes (computed, never written).
            let mut qp = [L::splat(0.0); 7];
            for (jj, x) in qp.iter_mut().enumerate() {
                *x = L::from_fn(|l| q[7 * (base + l.min(lanes - 1)) + jj]);
            }
            let computed = pack7::<L>(&config, arm, &qp, want, &mut pack);
            if computed && lanes == L::N && L::all(pack.accepted) {
                let [oj, ocp, okp, okc, okcj] = &mut outputs;
                let p = &pack;
                write_full::<L, 42>(oj, base, core::array::from_fn(|e| &p.columns[e % 7][e / 7]));
                write_full::<L, 36>(ocp, base, core::array::from_fn(|e| &p.c_p[e / 6][e % 6]));
                write_full::<L, 36>(okp, base, core::array::from_fn(|e| &p.k_p[e / 6][e % 6]));
                write_full::<L, 36>(okc, base, core::array::from_fn(|e| &p.k_c[e / 6][e % 6]));
                write_full::<L, 49>(
                    okcj,
                    base,
                    core::array::from_fn(|e| &p.kc_joint[e / 7][e % 7]),
                );
                ok[base..base + L::N].fill(true);
                for (l, c) in cond[base..base + L::N].iter_mut().enumerate() {
                    *c = pack.cond.lane(l);
                }
                base += L::N;
                continue;
            }
            for l in 0..lanes {
                let i = base + l;
                if computed && L::mask_lane(pack.accepted, l) {
                    write_lane(&mut outputs, &pack, i, l);
                    ok[i] = true;
                    cond[i] = pack.cond.lane(l);
                } else {
                    scalar_posture(
                        engine,
                        arm,
                        q,
                        &mut outputs,
                        (&mut *ok, &mut *cond, &mut refusals, offset),
                        i,
                    );
                }
            }
            base += L::N;
        }
        refusals
    }
}
