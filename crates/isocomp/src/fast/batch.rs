//! The batch kernel: packs of [`Lanes::N`] postures through the fast synthesis in one instruction stream, for
//! the common configuration (diagonal `k_p`, local target). A lane that anything refuses or cannot decide
//! cheaply (a non-finite posture, a zero pivot, a Frobenius bound too close to `max_cond`, an overflow) is
//! recomputed by the scalar [`Synthesizer6::synthesize`], which gives it its exact value or typed error: the
//! pack only ever accepts what the scalar path accepts, with the same arithmetic (bit-for-bit on
//! [`F64x4`], up to fused rounding on [`screw_core::lanes::F64x4Fma`]).

use super::kernels::{
    all_finite, all_true, diagonal_minus, frobenius2, inv6, jt_m_j, minus_diagonal, sum_outer,
    transpose, Rows,
};
use super::{put, Kp6, Synthesis6, Synthesizer6};
use crate::synthesis::Arrangement;
use crate::IsotropyError;
use nalgebra::Matrix6;
use screw_core::lanes::{with_widest_lanes, F64x4, LaneKernel, Lanes};

/// Which lanes the batch runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum LaneChoice {
    /// The widest this CPU runs well ([`with_widest_lanes`]: fused multiply-adds where available).
    Widest,
    /// [`F64x4`] everywhere: every result bit-for-bit that of [`Synthesizer6::synthesize`], on every CPU.
    Portable,
}

/// The output chunks of one rayon task, in the order J, C_p, K_p, K_c, k_c (`None`: not wanted).
pub(super) type ChunkOutputs<'a, 'b> = [&'a mut Option<&'b mut [f64]>; 5];

/// One chunk of postures: `q` (6 per posture), its status and output slices.
pub(super) struct Chunk<'s, 'a, 'b> {
    pub(super) synth: &'s Synthesizer6,
    pub(super) q: &'a [f64],
    pub(super) status: &'a mut [Result<f64, IsotropyError>],
    pub(super) outputs: ChunkOutputs<'a, 'b>,
    pub(super) lean: bool,
}

impl Chunk<'_, '_, '_> {
    /// Run the chunk on the chosen lanes (packs when the configuration allows, posture by posture otherwise).
    pub(super) fn run(self, lanes: LaneChoice) {
        if self.synth.pack_config().is_none() {
            self.scalar();
            return;
        }
        match lanes {
            LaneChoice::Widest => with_widest_lanes(self),
            LaneChoice::Portable => LaneKernel::run::<F64x4>(self),
        }
    }

    /// Every posture of the chunk by the scalar path.
    fn scalar(self) {
        let Chunk {
            synth,
            q,
            status,
            outputs,
            lean,
        } = self;
        let [oj, ocp, okp, okc, okcj] = outputs;
        for i in 0..status.len() {
            let r = synth.run(&q[6 * i..6 * i + 6], lean);
            write_scalar(
                &r,
                [&mut *oj, &mut *ocp, &mut *okp, &mut *okc, &mut *okcj],
                i,
            );
            status[i] = r.map(|s| s.cond_frobenius);
        }
    }
}

/// Write one scalar result (NaN rows for a refusal) into slot `i` of the wanted outputs.
fn write_scalar(r: &Result<Synthesis6, IsotropyError>, outputs: ChunkOutputs<'_, '_>, i: usize) {
    let m = |pick: fn(&Synthesis6) -> Matrix6<f64>| match r {
        Ok(s) => pick(s),
        Err(_) => Matrix6::repeat(f64::NAN),
    };
    let [oj, ocp, okp, okc, okcj] = outputs;
    put(oj, i, || m(|s| s.j));
    put(ocp, i, || m(|s| s.c_p.matrix));
    put(okp, i, || m(|s| s.k_p.matrix));
    put(okc, i, || m(|s| s.k_c.matrix));
    put(okcj, i, || m(|s| s.kc_joint));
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
struct Pack<L: Lanes> {
    j: Rows<L>,
    c_p: Rows<L>,
    k_p: Rows<L>,
    k_c: Rows<L>,
    kc_joint: Rows<L>,
    cond_frobenius: L,
    accepted: L::Mask,
}

/// The constants of the pack kernel: diagonal `k_p` (`k`, `√k`, `√(1/k)`) and the local target's diagonal
/// stiffness `d` and `√d`.
pub(super) struct PackConfig<'a> {
    k: &'a [f64; 6],
    sqrt_k: &'a [f64; 6],
    sqrt_inv: &'a [f64; 6],
    d: &'a [f64; 6],
    sqrt_d: &'a [f64; 6],
}

impl Synthesizer6 {
    /// The pack kernel's constants, or `None` when the configuration needs the scalar path (full `k_p`, or a
    /// target that depends on the tool point).
    pub(super) fn pack_config(&self) -> Option<PackConfig<'_>> {
        match (&self.kp, &self.local_stiffness) {
            (
                Kp6::Diagonal {
                    k,
                    sqrt_k,
                    sqrt_inv,
                },
                Some((d, sqrt_d)),
            ) => Some(PackConfig {
                k,
                sqrt_k,
                sqrt_inv,
                d,
                sqrt_d,
            }),
            _ => None,
        }
    }

    /// The scalar `run` on a pack (diagonal `k_p`, local target): the same formulas in the same order, with
    /// every refusal test turned into a lane mask; a lane is accepted only where `run` accepts on the cheap
    /// test. `None` only if the chain refuses the pack's dimensions (not reachable: checked at construction).
    #[inline(always)]
    fn pack<L: Lanes>(&self, c: &PackConfig<'_>, q: &[L; 6], lean: bool) -> Option<Pack<L>> {
        let lean = lean && self.arrangement == Arrangement::Parallel;
        let zero = [[L::splat(0.0); 6]; 6];
        let mut columns = zero;
        self.arm
            .jacobian_lanes(q, &self.target.tool_point, &mut columns)
            .ok()?;
        let j = transpose(&columns);
        let q_finite = q.iter().fold(all_true::<L>(), |m, x| {
            L::and(m, x.abs().le(L::splat(f64::MAX)))
        });
        let c_p = if lean {
            zero
        } else {
            sum_outer(&columns, c.sqrt_inv)
        };
        let (x, pivots_ok) = inv6(&j);
        let cond_frobenius = (frobenius2(&j) * frobenius2(&x)).sqrt();
        let cond_ok = cheap_accept(cond_frobenius, self.params.max_cond);
        let k_p = if lean { zero } else { sum_outer(&x, c.sqrt_k) };
        let (k_c, kc_joint, cc_ok) = match self.arrangement {
            Arrangement::Parallel => {
                let kc_joint = minus_diagonal(sum_outer(&j, c.sqrt_d), c.k);
                let k_c = if lean {
                    zero
                } else {
                    diagonal_minus(c.d, &k_p)
                };
                (k_c, kc_joint, all_true::<L>())
            }
            Arrangement::Serial => {
                let c_c = diagonal_minus(&c.d.map(|x| 1.0 / x), &c_p);
                let (k_c, cc_pivots_ok) = inv6(&c_c);
                let cc_cond = (frobenius2(&c_c) * frobenius2(&k_c)).sqrt();
                let cc_ok = L::and(cc_pivots_ok, cheap_accept(cc_cond, self.params.max_cc_cond));
                (k_c, jt_m_j(&j, &k_c), cc_ok)
            }
        };
        let finite = all_finite(&[&k_p, &k_c, &kc_joint, &c_p]);
        let accepted = [q_finite, pivots_ok, cond_ok, cc_ok, finite]
            .into_iter()
            .fold(all_true::<L>(), L::and);
        Some(Pack {
            j,
            c_p,
            k_p,
            k_c,
            kc_joint,
            cond_frobenius,
            accepted,
        })
    }
}

/// The cheap acceptance of [`super::decide`] per lane: `cond_F` finite and `cond_F (1 + 1e-6) ≤ max`.
#[inline(always)]
fn cheap_accept<L: Lanes>(cond_f: L, max: f64) -> L::Mask {
    L::and(
        cond_f.le(L::splat(f64::MAX)),
        (cond_f * L::splat(1.0 + 1e-6)).le(L::splat(max)),
    )
}

impl LaneKernel for Chunk<'_, '_, '_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lanes>(self) {
        let Chunk {
            synth,
            q,
            status,
            outputs,
            lean,
        } = self;
        let Some(config) = synth.pack_config() else {
            return;
        };
        let [oj, ocp, okp, okc, okcj] = outputs;
        let count = status.len();
        let mut base = 0;
        while base < count {
            let lanes = L::N.min(count - base);
            // A partial last pack repeats its last posture in the spare lanes (computed, never written).
            let mut qp = [L::splat(0.0); 6];
            for (jj, x) in qp.iter_mut().enumerate() {
                *x = L::from_fn(|l| q[6 * (base + l.min(lanes - 1)) + jj]);
            }
            let pack = synth.pack::<L>(&config, &qp, lean);
            for l in 0..lanes {
                let i = base + l;
                match &pack {
                    Some(p) if L::mask_lane(p.accepted, l) => {
                        write_lane(oj, i, &p.j, l);
                        write_lane(ocp, i, &p.c_p, l);
                        write_lane(okp, i, &p.k_p, l);
                        write_lane(okc, i, &p.k_c, l);
                        write_lane(okcj, i, &p.kc_joint, l);
                        status[i] = Ok(p.cond_frobenius.lane(l));
                    }
                    _ => {
                        let r = synth.run(&q[6 * i..6 * i + 6], lean);
                        write_scalar(
                            &r,
                            [&mut *oj, &mut *ocp, &mut *okp, &mut *okc, &mut *okcj],
                            i,
                        );
                        status[i] = r.map(|s| s.cond_frobenius);
                    }
                }
            }
            base += L::N;
        }
    }
}
