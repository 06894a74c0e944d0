//! Many postures at once, on the rayon pool: structure-of-arrays outputs (one flat `f64` slice per matrix,
//! row-major per posture, the memory of a C-order numpy `(N, r, c)` array), an `ok`/`cond` status per posture
//! and the list of refusals.

use super::synthesizer::{Core, Engine};
use super::{Arrangement, Synthesis, SynthesisParams, Synthesizer, Target};
use crate::fast::batch::{Chunk, ChunkStatus, LaneChoice};
use crate::fast::batch7::Chunk7;
use crate::mapping::JointStiffness;
use crate::IsotropyError;
use nalgebra::{Dim, Matrix, RawStorage};
use rayon::prelude::*;
use screw_core::SerialChain;

/// The refused postures of a batch: `(index, error)`, in increasing index order.
pub type Refusals = Vec<(usize, IsotropyError)>;

/// Postures per rayon task: large enough that scheduling costs nothing per posture, small enough that both
/// cores get work for a few thousand postures.
const BATCH_CHUNK: usize = 256;

/// The output buffers of a batch of `N` postures of an `n`-joint arm: each is empty (not wanted, not computed
/// where that saves work, not written) or holds `N` matrices, row-major per posture: `jacobian` `6 n` entries
/// per posture (`out[6 n i + n r + c]`), `c_p`, `k_p`, `k_c` 36, `kc_joint` `n²`. A refused posture gets NaN
/// in every wanted output.
///
/// ```
/// use isocomp::synthesis::BatchOutputs;
/// let mut kc = vec![0.0; 36];
/// let out = BatchOutputs { kc_joint: &mut kc, ..BatchOutputs::default() };
/// assert!(out.k_p.is_empty() && out.kc_joint.len() == 36);
/// ```
#[derive(Debug, Default)]
pub struct BatchOutputs<'a> {
    /// The Jacobians `J` (6×n).
    pub jacobian: &'a mut [f64],
    /// The passive compliances `C_p`.
    pub c_p: &'a mut [f64],
    /// The passive stiffnesses `K_p`.
    pub k_p: &'a mut [f64],
    /// The Cartesian control stiffnesses `K_c`.
    pub k_c: &'a mut [f64],
    /// The joint control stiffnesses `k_c` (n×n).
    pub kc_joint: &'a mut [f64],
}

/// The status buffers of a batch of `N` postures, `N` entries each: `ok[i]` whether posture `i` was accepted
/// and `cond[i]` its condition figure ([`Synthesis::cond`]; for a refusal the refused condition number of a
/// [`IsotropyError::SingularPosture`], NaN otherwise).
///
/// ```
/// use isocomp::synthesis::BatchStatus;
/// let (mut ok, mut cond) = (vec![false; 4], vec![0.0; 4]);
/// let status = BatchStatus { ok: &mut ok, cond: &mut cond };
/// assert_eq!(status.ok.len(), status.cond.len());
/// ```
#[derive(Debug)]
pub struct BatchStatus<'a> {
    /// Whether each posture was accepted.
    pub ok: &'a mut [bool],
    /// The condition figure of each posture.
    pub cond: &'a mut [f64],
}

/// The owned result of [`synthesize_batch`]: every output of [`BatchOutputs`] for `count` postures of a
/// `dof`-joint arm, the status and the refusals.
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    /// The number of joints `n`.
    pub dof: usize,
    /// The number of postures `N`.
    pub count: usize,
    /// The Jacobians, `6 n` per posture, row-major.
    pub jacobian: Vec<f64>,
    /// `C_p`, 36 per posture.
    pub c_p: Vec<f64>,
    /// `K_p`, 36 per posture.
    pub k_p: Vec<f64>,
    /// `K_c`, 36 per posture.
    pub k_c: Vec<f64>,
    /// `k_c`, `n²` per posture.
    pub kc_joint: Vec<f64>,
    /// Whether each posture was accepted.
    pub ok: Vec<bool>,
    /// The condition figure of each posture (see [`BatchStatus`]).
    pub cond: Vec<f64>,
    /// The refused postures.
    pub refusals: Refusals,
}

/// [`crate::synthesis::synthesize`] for `N` postures at once, in parallel (rayon): `qs` holds the postures
/// row-major, `N × n`. A refused posture does not fail the batch: it is `false` in [`Batch::ok`], NaN in the
/// outputs and listed in [`Batch::refusals`]. [`Synthesizer::synthesize_batch_into`] writes into caller buffers
/// and computes only the outputs wanted.
///
/// # Errors
/// The parameter errors of [`crate::synthesis::synthesize`]; [`IsotropyError::DimensionMismatch`] when
/// `qs.len()` is not a multiple of `n`.
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{synthesize_batch, Arrangement, SynthesisParams, Target};
/// use isocomp::IsotropyError;
/// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
/// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
/// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
/// let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
/// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
/// let mut qs = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians).to_vec();
/// qs.extend_from_slice(&[0.0; 6]); // q = 0: wrist singular (joints 4 and 6 aligned)
/// let b = synthesize_batch(&puma, &qs, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel,
///                          &SynthesisParams::default()).unwrap();
/// assert_eq!(b.ok, [true, false]);
/// assert!((b.kc_joint[3 * 6 + 3] + 163.36).abs() < 0.005); // Verotti et al. 2016 eq. 89, posture 0
/// assert!(matches!(b.refusals[..], [(1, IsotropyError::SingularPosture { .. })]));
/// ```
pub fn synthesize_batch(
    arm: &SerialChain,
    qs: &[f64],
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Batch, IsotropyError> {
    let f = Synthesizer::new(arm, kp, target, arrangement, params)?;
    let n = arm.dof();
    let count = check_postures(qs, n)?;
    let mut b = Batch {
        dof: n,
        count,
        jacobian: vec![0.0; 6 * n * count],
        c_p: vec![0.0; 36 * count],
        k_p: vec![0.0; 36 * count],
        k_c: vec![0.0; 36 * count],
        kc_joint: vec![0.0; n * n * count],
        ok: vec![false; count],
        cond: vec![0.0; count],
        refusals: Vec::new(),
    };
    b.refusals = f.synthesize_batch_into(
        qs,
        BatchOutputs {
            jacobian: &mut b.jacobian,
            c_p: &mut b.c_p,
            k_p: &mut b.k_p,
            k_c: &mut b.k_c,
            kc_joint: &mut b.kc_joint,
        },
        BatchStatus {
            ok: &mut b.ok,
            cond: &mut b.cond,
        },
    )?;
    Ok(b)
}

/// The number of postures in `qs` (`N × n`).
fn check_postures(qs: &[f64], n: usize) -> Result<usize, IsotropyError> {
    if qs.len() % n != 0 {
        return Err(IsotropyError::DimensionMismatch {
            what: "postures (N x n, row-major)",
            expected: qs.len().div_ceil(n) * n,
            found: qs.len(),
        });
    }
    Ok(qs.len() / n)
}

/// One rayon task: a chunk of postures, its status and output chunks.
struct Task<'a> {
    offset: usize,
    q: &'a [f64],
    ok: &'a mut [bool],
    cond: &'a mut [f64],
    outputs: [Option<&'a mut [f64]>; 5],
}

impl Synthesizer {
    /// [`Synthesizer::synthesize`] for `N` postures (`qs` row-major `N × n`) on the rayon pool, writing the
    /// wanted [`BatchOutputs`] and the [`BatchStatus`]; the refusals are returned. Six joints run the SIMD pack
    /// kernel (diagonal `k_p`, local target; the scalar kernel otherwise), seven joints theirs (diagonal `k_p`,
    /// local target, parallel, no `nullspace_stiffness`; the single call otherwise), and allocate nothing per
    /// posture (a few small vectors of chunk handles per call, and the refusals); in the parallel arrangement,
    /// when none of `c_p`, `k_p`, `k_c` is wanted, those matrices are not formed at all (the same `J`, `k_c` and
    /// refusals).
    /// The six-joint lanes use fused multiply-adds where the CPU has them: results agree with
    /// [`Synthesizer::synthesize`] to rounding ([`Synthesizer::synthesize_batch_into_reproducible`] for the same
    /// bits); the seven-joint ones do not: the same bits as the single call.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] when `qs.len()` is not a multiple of `n`, when a status slice does
    /// not have `N` entries, or a non-empty output does not have its `N` matrices.
    ///
    /// ```
    /// use isocomp::mapping::JointStiffness;
    /// use isocomp::synthesis::{Arrangement, BatchOutputs, BatchStatus, SynthesisParams, Synthesizer, Target};
    /// use isocomp::IsotropyError;
    /// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    /// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    /// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    /// let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
    /// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
    /// let f = Synthesizer::new(&puma, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel,
    ///                          &SynthesisParams::default()).unwrap();
    /// let mut qs = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians).to_vec();
    /// qs.extend_from_slice(&[0.0; 6]); // q = 0: wrist singular
    /// let (mut kc, mut ok, mut cond) = (vec![0.0; 2 * 36], vec![false; 2], vec![0.0; 2]);
    /// let refusals = f.synthesize_batch_into(&qs, BatchOutputs { kc_joint: &mut kc, ..Default::default() },
    ///                                        BatchStatus { ok: &mut ok, cond: &mut cond }).unwrap();
    /// assert!((kc[3 * 6 + 3] + 163.36).abs() < 0.005);        // eq. 89, posture 0
    /// assert!(kc[36].is_nan() && ok == [true, false]);
    /// assert!(matches!(refusals[..], [(1, IsotropyError::SingularPosture { .. })]));
    /// ```
    pub fn synthesize_batch_into(
        &self,
        qs: &[f64],
        out: BatchOutputs<'_>,
        status: BatchStatus<'_>,
    ) -> Result<Refusals, IsotropyError> {
        self.batch(qs, out, status, LaneChoice::Widest)
    }

    /// [`Synthesizer::synthesize_batch_into`] on portable four-lane packs: every output and status is
    /// bit-for-bit that of [`Synthesizer::synthesize`] for the posture, on every CPU (no fused multiply-adds;
    /// about a third slower where the CPU has FMA). For results that must not depend on the machine.
    ///
    /// # Errors
    /// As [`Synthesizer::synthesize_batch_into`].
    ///
    /// ```
    /// use isocomp::mapping::JointStiffness;
    /// use isocomp::synthesis::{Arrangement, BatchOutputs, BatchStatus, SynthesisParams, Synthesizer, Target};
    /// let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.3, 0.2, 0.1, 0.05, 0.0, 0.1],
    ///     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.0]).unwrap();
    /// let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// let f = Synthesizer::new(&arm, &kp, &Target::local(1e-2, 1e-2), Arrangement::Serial,
    ///     &SynthesisParams { max_cond: 1e9, ..Default::default() }).unwrap();
    /// let qs: Vec<f64> = (0..30).map(|i| (i as f64 * 0.37).sin()).collect();
    /// let (mut kc, mut ok, mut cond) = (vec![0.0; 5 * 36], vec![false; 5], vec![0.0; 5]);
    /// f.synthesize_batch_into_reproducible(&qs, BatchOutputs { kc_joint: &mut kc, ..Default::default() },
    ///     BatchStatus { ok: &mut ok, cond: &mut cond }).unwrap();
    /// for i in 0..5 {
    ///     let s = f.synthesize(&qs[6 * i..6 * i + 6]).unwrap();
    ///     assert!(ok[i] && cond[i] == s.cond);
    ///     assert_eq!(&kc[36 * i..36 * i + 36], s.kc_joint.transpose().as_slice());
    /// }
    /// ```
    pub fn synthesize_batch_into_reproducible(
        &self,
        qs: &[f64],
        out: BatchOutputs<'_>,
        status: BatchStatus<'_>,
    ) -> Result<Refusals, IsotropyError> {
        self.batch(qs, out, status, LaneChoice::Portable)
    }

    /// The batch on the chosen lanes.
    fn batch(
        &self,
        qs: &[f64],
        out: BatchOutputs<'_>,
        status: BatchStatus<'_>,
        lanes: LaneChoice,
    ) -> Result<Refusals, IsotropyError> {
        let n = self.dof();
        let count = check_postures(qs, n)?;
        let BatchStatus { ok, cond } = status;
        for (what, len) in [
            ("batch status ok (N)", ok.len()),
            ("batch status cond (N)", cond.len()),
        ] {
            if len != count {
                return Err(IsotropyError::DimensionMismatch {
                    what,
                    expected: count,
                    found: len,
                });
            }
        }
        let BatchOutputs {
            jacobian,
            c_p,
            k_p,
            k_c,
            kc_joint,
        } = out;
        let sizes = [6 * n, 36, 36, 36, n * n];
        let outputs: [(&'static str, &mut [f64]); 5] = [
            ("batch output J (6 n N)", jacobian),
            ("batch output C_p (36 N)", c_p),
            ("batch output K_p (36 N)", k_p),
            ("batch output K_c (36 N)", k_c),
            ("batch output k_c (n² N)", kc_joint),
        ];
        for ((what, o), size) in outputs.iter().zip(sizes) {
            if !o.is_empty() && o.len() != size * count {
                return Err(IsotropyError::DimensionMismatch {
                    what,
                    expected: size * count,
                    found: o.len(),
                });
            }
        }
        if count == 0 {
            return Ok(Vec::new());
        }
        let chunks = count.div_ceil(BATCH_CHUNK);
        // Only J and k_c wanted: the parallel arrangement skips C_p, K_p and K_c (same J, k_c and refusals).
        let lean = outputs[1..4].iter().all(|(_, o)| o.is_empty());
        let mut per_output = {
            let mut i = 0;
            outputs.map(|(_, o)| {
                let size = sizes[i];
                i += 1;
                if o.is_empty() {
                    (0..chunks).map(|_| None).collect::<Vec<_>>()
                } else {
                    o.chunks_mut(size * BATCH_CHUNK).map(Some).collect()
                }
            })
        }
        .map(Vec::into_iter);
        let mut tasks = Vec::with_capacity(chunks);
        for (c, ((q, ok), cond)) in qs
            .chunks(n * BATCH_CHUNK)
            .zip(ok.chunks_mut(BATCH_CHUNK))
            .zip(cond.chunks_mut(BATCH_CHUNK))
            .enumerate()
        {
            tasks.push(Task {
                offset: c * BATCH_CHUNK,
                q,
                ok,
                cond,
                outputs: per_output.each_mut().map(|it| it.next().flatten()),
            });
        }
        let refusals: Vec<Refusals> = tasks
            .into_par_iter()
            .map(|t| self.run_task(t, lean, lanes))
            .collect();
        Ok(refusals.into_iter().flatten().collect())
    }

    /// One task on the engine of the joint count.
    fn run_task(&self, t: Task<'_>, lean: bool, lanes: LaneChoice) -> Refusals {
        let Task {
            offset,
            q,
            ok,
            cond,
            mut outputs,
        } = t;
        let status = ChunkStatus {
            ok,
            cond,
            refusals: Vec::new(),
            offset,
        };
        match &self.core.engine {
            Engine::Six(engine) => Chunk {
                engine,
                arm: &self.arm,
                q,
                status,
                outputs: outputs.each_mut(),
                lean,
            }
            .run(lanes),
            Engine::Seven(engine) => Chunk7 {
                engine,
                arm: &self.arm,
                q,
                status,
                outputs: outputs.each_mut(),
            }
            .run(lanes),
            Engine::General => general_chunk(&self.arm, &self.core, q, status, &mut outputs),
        }
    }
}

/// NaN in posture `i`'s slot of every wanted output (a refused posture).
fn fill_nan(outputs: [&mut Option<&mut [f64]>; 5], n: usize, i: usize) {
    for (o, size) in outputs.into_iter().zip([6 * n, 36, 36, 36, n * n]) {
        if let Some(slot) = o
            .as_deref_mut()
            .and_then(|c| c.get_mut(size * i..size * (i + 1)))
        {
            slot.fill(f64::NAN);
        }
    }
}

/// A chunk of postures by the n-joint route.
fn general_chunk(
    arm: &SerialChain,
    core: &Core,
    q: &[f64],
    mut status: ChunkStatus<'_>,
    outputs: &mut [Option<&mut [f64]>; 5],
) -> Refusals {
    let n = arm.dof();
    for i in 0..status.ok.len() {
        let r = core.synthesize(arm, &q[n * i..n * (i + 1)]);
        let [oj, ocp, okp, okc, okcj] = outputs;
        match &r {
            Ok(s) => {
                put_rows(oj, i, &s.j);
                put_rows(ocp, i, &s.c_p.matrix);
                put_rows(okp, i, &s.k_p.matrix);
                put_rows(okc, i, &s.k_c.matrix);
                put_rows(okcj, i, &s.kc_joint);
            }
            Err(_) => fill_nan([oj, ocp, okp, okc, okcj], n, i),
        }
        status.set(i, r.map(|s: Synthesis| s.cond));
    }
    status.refusals
}

/// Write `m` row-major into posture `i`'s slot of a chunk (skipped when the output is not wanted).
fn put_rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    chunk: &mut Option<&mut [f64]>,
    i: usize,
    m: &Matrix<f64, R, C, S>,
) {
    let size = m.nrows() * m.ncols();
    if let Some(slot) = chunk
        .as_deref_mut()
        .and_then(|c| c.get_mut(size * i..size * (i + 1)))
    {
        for (k, dst) in slot.iter_mut().enumerate() {
            *dst = m[(k / m.ncols(), k % m.ncols())];
        }
    }
}
