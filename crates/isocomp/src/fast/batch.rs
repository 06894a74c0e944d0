//! The batch kernel: packs of [`Lanes::N`] postures through the fast synthesis in one instruction stream, for
//! the common configuration (diagonal `k_p`, local target). A lane that anything refuses or cannot decide
//! cheaply (a non-finite posture, a zero pivot, a Frobenius bound too close to `max_cond`, an overflow) is
//! recomputed by the scalar [`Engine6::run_on_widest_target`], which gives it its exact value or typed error: the
//! pack only ever accepts what the scalar path accepts, with the same arithmetic (bit-for-bit on
//! [`F64x4`], up to fused rounding on [`screw_core::lanes::F64x4Fma`]).

use super::kernels::{
    all_finite, all_true, diagonal_minus, diagonal_minus_into, frobenius2, inv6, inv6_into, jt_m_j,
    subtract_diagonal, sum_outer_into, transpose_into, Rows,
};
use super::{put, Engine6, FiniteBounds, Kp6, Out6};
use crate::synthesis::Arrangement;
use crate::IsotropyError;
use nalgebra::Matrix6;
use screw_core::lanes::{with_widest_lanes, F64x4, LaneKernel, Lanes};
use screw_core::SerialChain;

/// Which lanes the batch runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LaneChoice {
    /// The widest this CPU runs well ([`with_widest_lanes`]: fused multiply-adds where available).
    Widest,
    /// [`F64x4`] everywhere: every result bit-for-bit that of the single-posture engine, on every CPU.
    Portable,
}

/// The output chunks of one rayon task, in the order J, C_p, K_p, K_c, k_c (`None`: not wanted).
pub(crate) type ChunkOutputs<'a, 'b> = [&'a mut Option<&'b mut [f64]>; 5];

/// The status of a chunk's postures: accepted or not, the condition figure, and the refusals (indices from the
/// start of the batch).
pub(crate) struct ChunkStatus<'a> {
    /// Whether posture `i` of the chunk was accepted.
    pub(crate) ok: &'a mut [bool],
    /// Its condition figure (the refusal's condition number, or NaN, when refused).
    pub(crate) cond: &'a mut [f64],
    /// The refusals, `(offset + i, error)`.
    pub(crate) refusals: Vec<(usize, IsotropyError)>,
    /// The batch index of the chunk's first posture.
    pub(crate) offset: usize,
}

impl ChunkStatus<'_> {
    /// Record posture `i`'s outcome.
    pub(crate) fn set(&mut self, i: usize, r: Result<f64, IsotropyError>) {
        record(
            (
                &mut *self.ok,
                &mut *self.cond,
                &mut self.refusals,
                self.offset,
            ),
            i,
            r,
        );
    }
}

/// Record posture `i`'s outcome: accepted with its condition figure, or refused (the condition number of a
/// [`IsotropyError::SingularPosture`], NaN otherwise) and listed.
#[inline(always)]
pub(super) fn record(status: Split<'_>, i: usize, r: Result<f64, IsotropyError>) {
    let (ok, cond, refusals, offset) = status;
    match r {
        Ok(c) => {
            ok[i] = true;
            cond[i] = c;
        }
        Err(e) => {
            ok[i] = false;
            cond[i] = match e {
                IsotropyError::SingularPosture { cond, .. } => cond,
                _ => f64::NAN,
            };
            refusals.push((offset + i, e));
        }
    }
}

/// A chunk's status as separate values (`ok`, `cond`, refusals, offset): the pack loop keeps the slices in
/// registers (a struct whose address is taken would be reloaded after every output store, which the optimiser
/// cannot prove does not alias it: 25 % more instructions per posture, measured).
pub(super) type Split<'a> = (
    &'a mut [bool],
    &'a mut [f64],
    &'a mut Vec<(usize, IsotropyError)>,
    usize,
);

/// One chunk of postures: `q` (6 per posture), its status and output slices.
pub(crate) struct Chunk<'s, 'a, 'b> {
    pub(crate) engine: &'s Engine6,
    pub(crate) arm: &'s SerialChain,
    pub(crate) q: &'a [f64],
    pub(crate) status: ChunkStatus<'a>,
    pub(crate) outputs: ChunkOutputs<'a, 'b>,
    pub(crate) lean: bool,
}

impl Chunk<'_, '_, '_> {
    /// Run the chunk on the chosen lanes (packs when the configuration allows, posture by posture otherwise);
    /// the chunk's refusals.
    pub(crate) fn run(self, lanes: LaneChoice) -> Vec<(usize, IsotropyError)> {
        if self.engine.pack_config().is_none() {
            return self.scalar();
        }
        match lanes {
            LaneChoice::Widest => with_widest_lanes(self),
            LaneChoice::Portable => LaneKernel::run::<F64x4>(self),
        }
    }

    /// Every posture of the chunk by the scalar path.
    fn scalar(self) -> Vec<(usize, IsotropyError)> {
        let Chunk {
            engine,
            arm,
            q,
            status,
            mut outputs,
            lean,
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
                lean,
                &mut outputs,
                (&mut *ok, &mut *cond, &mut refusals, offset),
                i,
            );
        }
        refusals
    }
}

/// Posture `i` of a chunk by the scalar path: its result (NaN rows for a refusal) into the wanted outputs and
/// its status. Out of line: in the pack loop it is the rare case, whose code would crowd the registers.
#[inline(never)]
fn scalar_posture(
    engine: &Engine6,
    arm: &SerialChain,
    q: &[f64],
    lean: bool,
    outputs: &mut ChunkOutputs<'_, '_>,
    status: Split<'_>,
    i: usize,
) {
    let r = engine.run_on_widest_target(arm, &q[6 * i..6 * i + 6], lean);
    let m = |pick: fn(&Out6) -> Matrix6<f64>| match &r {
        Ok(s) => pick(s),
        Err(_) => Matrix6::repeat(f64::NAN),
    };
    let [oj, ocp, okp, okc, okcj] = outputs;
    put(oj, i, || m(|s| s.j));
    put(ocp, i, || m(|s| s.c_p.matrix));
    put(okp, i, || m(|s| s.k_p.matrix));
    put(okc, i, || m(|s| s.k_c.matrix));
    put(okcj, i, || m(|s| s.kc_joint));
    record(status, i, r.map(|s| s.cond_frobenius));
}

/// Write lane `l` of `m` row-major into posture `i`'s slot (skipped when the output is not wanted).
#[inline(always)]
fn write_lane<L: Lanes>(chunk: &mut Option<&mut [f64]>, i: usize, m: &Rows<L>, l: usize) {
    if let Some(slot) = chunk
        .as_deref_mut()
        .and_then(|c| c.get_mut(36 * i..36 * i + 36))
    {
        for (dst, v) in slot.iter_mut().zip(m.iter().flatten()) {
            *dst = v.lane(l);
        }
    }
}

/// What a pack computes for its lanes, and which lanes it accepts.
#[derive(Clone, Copy)]
struct Pack<L: Lanes> {
    /// The Jacobian's columns as the FK walk writes them (`columns[i]` is column `i`).
    columns: Rows<L>,
    /// `J⁻¹`.
    x: Rows<L>,
    j: Rows<L>,
    c_p: Rows<L>,
    k_p: Rows<L>,
    k_c: Rows<L>,
    kc_joint: Rows<L>,
    cond_frobenius: L,
    accepted: L::Mask,
}

impl<L: Lanes> Pack<L> {
    /// All zero, nothing accepted.
    fn zeros() -> Self {
        let zero = [[L::splat(0.0); 6]; 6];
        Self {
            columns: zero,
            x: zero,
            j: zero,
            c_p: zero,
            k_p: zero,
            k_c: zero,
            kc_joint: zero,
            cond_frobenius: L::splat(0.0),
            accepted: L::splat(0.0).gt(L::splat(0.0)),
        }
    }
}

/// Write the full pack `m` (every lane accepted) row-major into the slots of postures `base..base + N`.
#[inline(always)]
fn write_full_pack<L: Lanes>(chunk: &mut Option<&mut [f64]>, base: usize, m: &Rows<L>) {
    write_full::<L, 36>(chunk, base, core::array::from_fn(|e| &m[e / 6][e % 6]));
}

/// Write the full pack's entries `flat` (every lane accepted; row-major) into the slots of postures
/// `base..base + N` (skipped when the output is not wanted), the lane index a constant of the unrolled loop.
#[inline(always)]
pub(super) fn write_full<L: Lanes, const E: usize>(
    chunk: &mut Option<&mut [f64]>,
    base: usize,
    flat: [&L; E],
) {
    if let Some(slots) = chunk
        .as_deref_mut()
        .and_then(|c| c.get_mut(E * base..E * (base + L::N)))
    {
        // Posture by posture, four consecutive entries at a time (a 4 × 4 transpose in registers and one vector
        // store per four entries, instead of a lane extract and a scalar store per entry), then the remainder
        // entry by entry.
        let whole = E / 4 * 4;
        for l in 0..L::N {
            let (head, tail) = slots[E * l..E * (l + 1)].split_at_mut(whole);
            for (dst, src) in head.chunks_exact_mut(4).zip(flat.chunks_exact(4)) {
                let v = [
                    src[0].lane(l),
                    src[1].lane(l),
                    src[2].lane(l),
                    src[3].lane(l),
                ];
                dst.copy_from_slice(&v);
            }
            for (dst, src) in tail.iter_mut().zip(&flat[whole..]) {
                *dst = src.lane(l);
            }
        }
    }
}

/// The constants of the pack kernel: diagonal `k_p` (`k`, `√k`, `√(1/k)`) and the local target's diagonal
/// stiffness `d` and `√d`.
pub(super) struct PackConfig<'a> {
    k: &'a [f64; 6],
    sqrt_k: &'a [f64; 6],
    sqrt_inv: &'a [f64; 6],
    d: &'a [f64; 6],
    sqrt_d: &'a [f64; 6],
    /// The finiteness bounds of the matrices a pack does not form.
    bounds: &'a FiniteBounds,
}

/// Which outputs a chunk wants: `lean` when none of `C_p`, `K_p`, `K_c` is (the scalar path's `lean`), `c_p`,
/// and `k` for `K_p` or `K_c`.
#[derive(Debug, Clone, Copy)]
struct Want {
    lean: bool,
    c_p: bool,
    k: bool,
}

impl Engine6 {
    /// The pack kernel's constants, or `None` when the configuration needs the scalar path (full `k_p`, or a
    /// target that depends on the tool point).
    pub(super) fn pack_config(&self) -> Option<PackConfig<'_>> {
        match (&self.kp, &self.local_stiffness, &self.finite_bounds) {
            (
                Kp6::Diagonal {
                    k,
                    sqrt_k,
                    sqrt_inv,
                },
                Some((d, sqrt_d)),
                Some(bounds),
            ) => Some(PackConfig {
                k,
                sqrt_k,
                sqrt_inv,
                d,
                sqrt_d,
                bounds,
            }),
            _ => None,
        }
    }

    /// The scalar `run` on a pack (diagonal `k_p`, local target): the same formulas in the same order, with
    /// every refusal test turned into a lane mask; a lane is accepted only where `run` accepts on the cheap
    /// test. Writes into `out` (reused from pack to pack: a pack is 5.8 kB of matrices, which must not be
    /// moved around); in the lean case `C_p`, `K_p`, `K_c` are left as they were (not wanted). `false` only
    /// if the chain refuses the pack's dimensions (not reachable: checked at construction).
    #[inline(always)]
    fn pack<L: Lanes>(
        &self,
        arm: &SerialChain,
        c: &PackConfig<'_>,
        q: &[L; 6],
        want: Want,
        out: &mut Pack<L>,
    ) -> bool {
        let serial = self.arrangement == Arrangement::Serial;
        // What the scalar path forms (all of C_p, K_p, K_c unless lean) and what the pack forms: only the
        // wanted ones (C_p always in the serial arrangement). A matrix formed by the scalar path but not by the
        // pack must still be known finite for the verdicts to agree: the bounds below guarantee it.
        let lean = want.lean && !serial;
        let form_cp = !lean && (want.c_p || serial);
        let form_kp = !lean && want.k;
        // The FK walk writes the columns into the reused pack (a local would be zero-filled per pack).
        if arm
            .jacobian_lanes(q, &self.target.tool_point, &mut out.columns)
            .is_err()
        {
            return false;
        }
        let columns = &out.columns;
        transpose_into(columns, &mut out.j);
        let j = &out.j;
        let q_finite = q.iter().fold(all_true::<L>(), |m, x| {
            L::and(m, x.abs().le(L::splat(f64::MAX)))
        });
        let pivots_ok = inv6_into(j, &mut out.x);
        let x = &out.x;
        let fro2_j = frobenius2(j);
        let fro2_x = frobenius2(x);
        out.cond_frobenius = (fro2_j * fro2_x).sqrt();
        let cond_ok = cheap_accept(out.cond_frobenius, self.params.max_cond);
        // The matrices the scalar path forms and the pack does not (also in the lean case: see `run`).
        let unformed_finite = L::and(
            if form_cp {
                all_true::<L>()
            } else {
                c.bounds.guarantee_cp(fro2_j)
            },
            if form_kp {
                all_true::<L>()
            } else {
                c.bounds.guarantee_kp_kc(fro2_x)
            },
        );
        if form_cp {
            sum_outer_into(columns, c.sqrt_inv, &mut out.c_p);
        }
        if form_kp {
            sum_outer_into(x, c.sqrt_k, &mut out.k_p);
        }
        let cc_ok = match self.arrangement {
            Arrangement::Parallel => {
                sum_outer_into(j, c.sqrt_d, &mut out.kc_joint);
                subtract_diagonal(&mut out.kc_joint, c.k);
                if form_kp {
                    diagonal_minus_into(c.d, &out.k_p, &mut out.k_c);
                }
                all_true::<L>()
            }
            Arrangement::Serial => {
                let c_c = diagonal_minus(&c.d.map(|x| 1.0 / x), &out.c_p);
                let (k_c, cc_pivots_ok) = inv6(&c_c);
                let cc_cond = (frobenius2(&c_c) * frobenius2(&k_c)).sqrt();
                out.kc_joint = jt_m_j(j, &k_c);
                out.k_c = k_c;
                L::and(cc_pivots_ok, cheap_accept(cc_cond, self.params.max_cc_cond))
            }
        };
        // The scalar path also checks the zero matrices of the lean case: finite, the same verdict.
        let finite = match (form_cp, form_kp) {
            (true, true) => all_finite(&[&out.k_p, &out.k_c, &out.kc_joint, &out.c_p]),
            (true, false) => all_finite(&[&out.kc_joint, &out.c_p]),
            (false, true) => all_finite(&[&out.k_p, &out.k_c, &out.kc_joint]),
            (false, false) => all_finite(&[&out.kc_joint]),
        };
        out.accepted = [q_finite, pivots_ok, cond_ok, cc_ok, finite, unformed_finite]
            .into_iter()
            .fold(all_true::<L>(), L::and);
        true
    }
}

/// The cheap acceptance of [`super::decide`] per lane: `cond_F` finite and `cond_F (1 + 1e-6) ≤ max`.
#[inline(always)]
pub(super) fn cheap_accept<L: Lanes>(cond_f: L, max: f64) -> L::Mask {
    L::and(
        cond_f.le(L::splat(f64::MAX)),
        (cond_f * L::splat(1.0 + 1e-6)).le(L::splat(max)),
    )
}

impl LaneKernel for Chunk<'_, '_, '_> {
    type Output = Vec<(usize, IsotropyError)>;

    #[inline(always)]
    fn run<L: Lanes>(self) -> Self::Output {
        // Locals, not `self.field`: stores into the outputs could otherwise alias the chunk's own fields for
        // the optimiser (measured: 25 % more instructions per posture).
        let Chunk {
            engine,
            arm,
            q,
            status,
            mut outputs,
            lean,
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
        let [_, ocp, okp, okc, _] = &outputs;
        let want = Want {
            lean,
            c_p: ocp.is_some(),
            k: okp.is_some() || okc.is_some(),
        };
        let mut pack = Pack::<L>::zeros();
        let mut base = 0;
        while base < count {
            let lanes = L::N.min(count - base);
            let mut qp = [L::splat(0.0); 6];
            if lanes == L::N {
                // A full pack: its postures' coordinates are one contiguous block, gathered lane by lane in
                // registers. (Built through a stack array, as the general case is, the pack is read back by
                // a vector load from scalar stores, which the CPU cannot forward: 8 % of the batch's time.)
                let block = &q[6 * base..6 * (base + L::N)];
                for (jj, x) in qp.iter_mut().enumerate() {
                    *x = L::from_fn(|l| block[6 * l + jj]);
                }
            } else {
                // A partial last pack repeats its last posture in the spare lanes (computed, never written).
                for (jj, x) in qp.iter_mut().enumerate() {
                    *x = L::from_fn(|l| q[6 * (base + l.min(lanes - 1)) + jj]);
                }
            }
            let computed = engine.pack::<L>(arm, &config, &qp, want, &mut pack);
            let [oj, ocp, okp, okc, okcj] = &mut outputs;
            if computed && lanes == L::N && L::all(pack.accepted) {
                write_full_pack(oj, base, &pack.j);
                write_full_pack(ocp, base, &pack.c_p);
                write_full_pack(okp, base, &pack.k_p);
                write_full_pack(okc, base, &pack.k_c);
                write_full_pack(okcj, base, &pack.kc_joint);
                ok[base..base + L::N].fill(true);
                for (l, c) in cond[base..base + L::N].iter_mut().enumerate() {
                    *c = pack.cond_frobenius.lane(l);
                }
            } else {
                for l in 0..lanes {
                    let i = base + l;
                    if computed && L::mask_lane(pack.accepted, l) {
                        write_lane(oj, i, &pack.j, l);
                        write_lane(ocp, i, &pack.c_p, l);
                        write_lane(okp, i, &pack.k_p, l);
                        write_lane(okc, i, &pack.k_c, l);
                        write_lane(okcj, i, &pack.kc_joint, l);
                        ok[i] = true;
                        cond[i] = pack.cond_frobenius.lane(l);
                    } else {
                        let mut one = [&mut **oj, &mut **ocp, &mut **okp, &mut **okc, &mut **okcj];
                        scalar_posture(
                            engine,
                            arm,
                            q,
                            lean,
                            &mut one,
                            (&mut *ok, &mut *cond, &mut refusals, offset),
                            i,
                        );
                    }
                }
            }
            base += L::N;
        }
        refusals
    }
}
