//! Workspace-study metrics over many postures: the fast batch synthesis ([`crate::synthesis::Synthesizer::synthesize_batch_into`]) per chunk of postures
//! on the rayon pool, and per posture, in the same parallel pass, the numbers a designer maps over the workspace.
//!
//! Per posture `q` (Jacobian `J` at the tool point `P`, linear-first, base axes; seed notation of Verotti et al.
//! 2016 §10):
//!
//! ```text
//! cond              σ_max(J) / σ_min(J)                      (∞ when σ_min = 0)
//! sigma_min         σ_min(J)
//! manipulability    √det(J Jᵀ) = ∏ σ_i(J)                    (Yoshikawa's measure)
//! feasible          the synthesis accepted q and stability_margin > 0 (the controlled arm is stable)
//! stability_margin  λ_min(sym(k_total)),  sym(M) = (M + Mᵀ)/2          (NaN where the synthesis refused q)
//!                   parallel: k_total = k_p + k_c;  serial (n = 6): k_total = (k_p⁻¹ + k_c⁻¹)⁻¹
//!                   (the springs in series; for n ≠ 6 the general synthesis's total joint stiffness)
//! kc_max            max_ij |k_c[i, j]|, k_c = Jᵀ K_c J (eq. 70)     (NaN where refused)
//! passive_angle     max over unit f of ∠(A f, f) in degrees, A the translational 3×3 block of C_p = J k_p⁻¹ Jᵀ
//!                   = asin((a₁ − a₃)/(a₁ + a₃)),  a₁ ≥ a₃ the extreme eigenvalues of A      (NaN where refused)
//! ```
//!
//! The kinematic metrics (`cond`, `sigma_min`, `manipulability`) come from the singular values of `J` (a
//! backward-stable SVD: relative error `O(ε cond)`), and are defined at every finite posture, refused or not.
//!
//! # The passive angle
//! For symmetric positive-definite `A` with eigenvalues `a₁ ≥ a₂ ≥ a₃ > 0`, the cosine of the angle between the
//! displacement `A f` and the force `f` is `fᵀ A f / (‖A f‖ ‖f‖)`. Its minimum over `f` is the Kantorovich bound
//! `2√(a₁a₃)/(a₁ + a₃)`, attained at `f = √a₃ e₁ + √a₁ e₃` (normalised; `e_i` the eigenvectors):
//! there `fᵀ A f = 2 a₁a₃/(a₁+a₃)` and `‖A f‖² = a₁a₃` for `‖f‖ = 1`. Since
//! `(a₁ + a₃)² − 4 a₁a₃ = (a₁ − a₃)²`, the worst angle is `acos(2√(a₁a₃)/(a₁+a₃)) = asin((a₁ − a₃)/(a₁ + a₃))`;
//! the arcsine form keeps full relative precision near isotropy (`a₁ ≈ a₃`), where the arccosine of a number
//! close to 1 loses half the digits. It is 0 for an isotropic `A` (`A = c_d I`, the passive arm already
//! translationally isotropic) and tends to 90° as `A` becomes singular.
//!
//! # Bit-identity across chunkings
//! The batch computes packs of four postures; a posture's bits depend on its pack (its pack-mates decide whether
//! the pack path or the scalar path runs, and with fused multiply-adds the two differ in the last bits). Callers
//! that split a sweep into chunks whose starts are multiples of [`SWEEP_ALIGN`] get the bits of one big call;
//! [`Sweep::reproducible`] gives the single call's bits on every CPU, whatever the chunking.
//!
//! ```
//! use isocomp::mapping::JointStiffness;
//! use isocomp::sweep::{Sweep, SweepOutputs};
//! use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
//! let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
//! let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
//! let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
//! let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
//! let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
//! let sweep = Sweep::new(&puma, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel,
//!                        &SynthesisParams::default()).unwrap();
//! let mut qs = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians).to_vec();
//! qs.extend_from_slice(&[0.0; 6]); // q = 0: wrist singular, refused
//! let (mut kc_max, mut feasible, mut cond) = (vec![0.0; 2], vec![false; 2], vec![0.0; 2]);
//! sweep.run_into(&qs, SweepOutputs { kc_max: &mut kc_max, feasible: &mut feasible, cond: &mut cond,
//!                                    ..SweepOutputs::default() }).unwrap();
//! assert!(feasible[0] && !feasible[1]);
//! assert!(kc_max[0] >= 163.36);                    // at least |k_c[3, 3]| of eq. 89
//! assert!(kc_max[1].is_nan() && cond[1] > 1e12);   // refused: NaN; its cond is still defined
//! ```

use crate::mapping::JointStiffness;
use crate::synthesis::{Arrangement, SynthesisParams, Target};
use crate::synthesis::{BatchOutputs, BatchStatus, Synthesizer};
use crate::IsotropyError;
use nalgebra::{DMatrix, Matrix3, Matrix6, Matrix6xX, Point3};
use rayon::prelude::*;
use screw_core::SerialChain;

/// Postures per rayon task of [`Sweep::run_into`] (a multiple of the batch's four-posture packs).
pub const SWEEP_CHUNK: usize = 256;

/// Chunk starts that are multiples of this keep the bits of one big call (see the module docs).
pub const SWEEP_ALIGN: usize = 4;

/// One metric of a sweep, named as in the Python `ks.sweep` data variables.
///
/// ```
/// use isocomp::sweep::Metric;
/// assert_eq!(Metric::from_name("kc_max"), Some(Metric::KcMax));
/// assert_eq!(Metric::PassiveAngle.name(), "passive_angle");
/// assert_eq!(Metric::ALL.len(), 7);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Metric {
    /// `cond₂(J)` at the tool point.
    Cond,
    /// The smallest singular value of `J`.
    SigmaMin,
    /// `√det(J Jᵀ)`.
    Manipulability,
    /// Accepted by the synthesis and [`Metric::StabilityMargin`] `> 0`.
    Feasible,
    /// `λ_min(sym(k_total))`: parallel `k_total = k_p + k_c`, serial `(k_p⁻¹ + k_c⁻¹)⁻¹`.
    StabilityMargin,
    /// `max |k_c[i, j]|`.
    KcMax,
    /// The passive arm's worst force–displacement angle at the tool, degrees.
    PassiveAngle,
}

impl Metric {
    /// Every metric, in output order.
    pub const ALL: [Metric; 7] = [
        Metric::Cond,
        Metric::SigmaMin,
        Metric::Manipulability,
        Metric::Feasible,
        Metric::StabilityMargin,
        Metric::KcMax,
        Metric::PassiveAngle,
    ];

    /// The metric's name (`"cond"`, `"sigma_min"`, `"manipulability"`, `"feasible"`, `"stability_margin"`,
    /// `"kc_max"`, `"passive_angle"`).
    ///
    /// ```
    /// assert_eq!(isocomp::sweep::Metric::SigmaMin.name(), "sigma_min");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Metric::Cond => "cond",
            Metric::SigmaMin => "sigma_min",
            Metric::Manipulability => "manipulability",
            Metric::Feasible => "feasible",
            Metric::StabilityMargin => "stability_margin",
            Metric::KcMax => "kc_max",
            Metric::PassiveAngle => "passive_angle",
        }
    }

    /// The metric named `name` ([`Metric::name`]), `None` for an unknown name.
    ///
    /// ```
    /// assert_eq!(isocomp::sweep::Metric::from_name("speed"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The output buffers of [`Sweep::run_into`]: each is empty (not wanted, not computed) or has one entry per
/// posture. NaN marks a synthesis metric where the synthesis refused the posture (`feasible` is `false` there).
///
/// ```
/// use isocomp::sweep::SweepOutputs;
/// let mut cond = vec![0.0; 10];
/// let out = SweepOutputs { cond: &mut cond, ..SweepOutputs::default() };
/// assert!(out.kc_max.is_empty() && out.cond.len() == 10);
/// ```
#[derive(Debug, Default)]
pub struct SweepOutputs<'a> {
    /// `cond₂(J)`.
    pub cond: &'a mut [f64],
    /// `σ_min(J)`.
    pub sigma_min: &'a mut [f64],
    /// `√det(J Jᵀ)`.
    pub manipulability: &'a mut [f64],
    /// Accepted and stable.
    pub feasible: &'a mut [bool],
    /// `λ_min(sym(k_total))` (parallel `k_p + k_c`, serial `(k_p⁻¹ + k_c⁻¹)⁻¹`).
    pub stability_margin: &'a mut [f64],
    /// `max |k_c[i, j]|`.
    pub kc_max: &'a mut [f64],
    /// The passive worst angle, degrees.
    pub passive_angle: &'a mut [f64],
}

/// Which metric groups a run needs.
#[derive(Debug, Clone, Copy)]
struct Wants {
    kinematic: bool,
    stability: bool,
    kc_max: bool,
    passive: bool,
}

/// One posture's metrics.
#[derive(Debug, Clone, Copy)]
struct Row {
    cond: f64,
    sigma_min: f64,
    manipulability: f64,
    feasible: bool,
    stability_margin: f64,
    kc_max: f64,
    passive_angle: f64,
}

impl Row {
    const NAN: Row = Row {
        cond: f64::NAN,
        sigma_min: f64::NAN,
        manipulability: f64::NAN,
        feasible: false,
        stability_margin: f64::NAN,
        kc_max: f64::NAN,
        passive_angle: f64::NAN,
    };
}

/// How the synthesis runs.
#[derive(Debug, Clone)]
// Built once per sweep: inline storage is the point.
#[allow(clippy::large_enum_variant)]
enum Engine {
    /// 6 joints: the fixed-size SIMD batch of [`Synthesizer`].
    Fast(Synthesizer),
    /// Any other `n ≥ 6`: [`Synthesizer::synthesize`] per posture.
    General(Synthesizer),
}

/// An arm, its passive stiffness, a target and the synthesis parameters, validated once; then
/// [`Sweep::run_into`] over any number of postures. Six-joint arms run the fast batch
/// ([`Synthesizer::synthesize_batch_into`]); other `n ≥ 6` [`Synthesizer::synthesize`] per posture (slower,
/// same metrics).
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::sweep::{Sweep, SweepOutputs};
/// use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
/// let arm7 = screw_core::SerialChain::from_dh(&[0.3, 0.0, 0.4, 0.0, 0.4, 0.0, 0.1], &[0.0; 7],
///     &[-1.5708, 1.5708, 1.5708, -1.5708, -1.5708, 1.5708, 0.0]).unwrap();
/// let kp = JointStiffness::diagonal(&[500.0; 7]).unwrap();
/// let s = Sweep::new(&arm7, &kp, &Target::local(5e-3, 5e-3), Arrangement::Parallel,
///                    &SynthesisParams::default()).unwrap();
/// assert_eq!(s.dof(), 7);
/// let mut m = vec![0.0; 1];
/// s.run_into(&[0.1, 0.5, 0.2, -1.2, 0.3, 0.9, 0.1], SweepOutputs { manipulability: &mut m,
///            ..SweepOutputs::default() }).unwrap();
/// assert!(m[0] > 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct Sweep {
    arm: SerialChain,
    engine: Engine,
    /// `k_p` as a dense `n × n` matrix (for `sym(k_p + k_c)`).
    kp: DMatrix<f64>,
    /// 6 joints, serial arrangement: `k_p⁻¹`, for the series total `(k_p⁻¹ + k_c⁻¹)⁻¹`.
    kp_inv6: Option<Matrix6<f64>>,
    /// The tool point in the last link's frame (the Jacobian's reference point).
    tool_point: Point3<f64>,
    reproducible: bool,
}

impl Sweep {
    /// Validate the inputs once, as [`Synthesizer::new`] does.
    ///
    /// # Errors
    /// [`IsotropyError::TooFewJoints`] for `n < 6`; [`IsotropyError::DimensionMismatch`] for a `k_p` of another
    /// size; the errors of [`JointStiffness::validate`]; [`IsotropyError::NonPositive`] for `max_cond`,
    /// `max_cc_cond`; [`IsotropyError::NonFinite`] for the tool point; for the local kind the errors of
    /// [`crate::synthesis::resolve_target`].
    pub fn new(
        arm: &SerialChain,
        kp: &JointStiffness,
        target: &Target,
        arrangement: Arrangement,
        params: &SynthesisParams,
    ) -> Result<Self, IsotropyError> {
        let synth = Synthesizer::new(arm, kp, target, arrangement, params)?;
        let engine = if arm.dof() == 6 {
            Engine::Fast(synth)
        } else {
            Engine::General(synth)
        };
        let k = kp.to_matrix();
        let kp_inv6 = match (&engine, arrangement) {
            (Engine::Fast(_), Arrangement::Serial) => Some(
                Matrix6::from_fn(|r, c| k[(r, c)])
                    .cholesky()
                    .map(|c| c.inverse())
                    .filter(|m| m.iter().all(|x| x.is_finite()))
                    .ok_or(IsotropyError::NotPositiveDefinite {
                        what: "joint stiffness",
                    })?,
            ),
            _ => None,
        };
        Ok(Self {
            arm: arm.clone(),
            engine,
            kp: k,
            kp_inv6,
            tool_point: target.tool_point,
            reproducible: false,
        })
    }

    /// The same sweep with every 6-joint synthesis result bit-for-bit that of [`Synthesizer::synthesize`], on
    /// every CPU and for any chunking ([`Synthesizer::synthesize_batch_into_reproducible`]; about a third
    /// slower where the CPU has FMA). Arms of other sizes are reproducible either way.
    ///
    /// ```
    /// # use isocomp::mapping::JointStiffness;
    /// # use isocomp::sweep::Sweep;
    /// # use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// # let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.3, 0.2, 0.1, 0.05, 0.0, 0.1],
    /// #     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.0]).unwrap();
    /// # let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// let s = Sweep::new(&arm, &kp, &Target::local(1e-2, 1e-2), Arrangement::Parallel,
    ///                    &SynthesisParams::default()).unwrap().reproducible(true);
    /// assert!(s.is_reproducible());
    /// ```
    pub fn reproducible(mut self, on: bool) -> Self {
        self.reproducible = on;
        self
    }

    /// Whether [`Sweep::reproducible`] is on.
    ///
    /// ```
    /// # use isocomp::mapping::JointStiffness;
    /// # use isocomp::sweep::Sweep;
    /// # use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// # let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.3, 0.2, 0.1, 0.05, 0.0, 0.1],
    /// #     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.0]).unwrap();
    /// # let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// let s = Sweep::new(&arm, &kp, &Target::local(1e-2, 1e-2), Arrangement::Serial,
    ///                    &SynthesisParams::default()).unwrap();
    /// assert!(!s.is_reproducible());
    /// ```
    pub fn is_reproducible(&self) -> bool {
        self.reproducible
    }

    /// The number of joints `n` (postures are `n` coordinates each).
    ///
    /// ```
    /// # use isocomp::mapping::JointStiffness;
    /// # use isocomp::sweep::Sweep;
    /// # use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// # let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.3, 0.2, 0.1, 0.05, 0.0, 0.1],
    /// #     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.0]).unwrap();
    /// # let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// let s = Sweep::new(&arm, &kp, &Target::local(1e-2, 1e-2), Arrangement::Serial,
    ///                    &SynthesisParams::default()).unwrap();
    /// assert_eq!(s.dof(), 6);
    /// ```
    pub fn dof(&self) -> usize {
        self.arm.dof()
    }

    /// The metrics of `N` postures (`qs` row-major `N × n`) into the wanted outputs, on the rayon pool, in
    /// chunks of [`SWEEP_CHUNK`] postures; per chunk one call of the batch synthesis and then the metrics of its
    /// postures, from the batch's `J`, `C_p` and `k_c` (each only when a wanted metric needs it). Nothing is
    /// allocated per posture on the 6-joint path (scratch buffers per rayon task).
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] when `qs.len()` is not a multiple of `n` or a non-empty output does
    /// not have `N` entries; [`IsotropyError::NonFinite`] for a non-finite posture coordinate.
    pub fn run_into(&self, qs: &[f64], out: SweepOutputs<'_>) -> Result<(), IsotropyError> {
        let n = self.dof();
        if qs.len() % n != 0 {
            return Err(IsotropyError::DimensionMismatch {
                what: "postures (N x n, row-major)",
                expected: qs.len().div_ceil(n) * n,
                found: qs.len(),
            });
        }
        if !qs.iter().all(|x| x.is_finite()) {
            return Err(IsotropyError::NonFinite { what: "postures" });
        }
        let count = qs.len() / n;
        let SweepOutputs {
            cond,
            sigma_min,
            manipulability,
            feasible,
            stability_margin,
            kc_max,
            passive_angle,
        } = out;
        let floats: [(&'static str, &mut [f64]); 6] = [
            ("sweep output cond (N)", cond),
            ("sweep output sigma_min (N)", sigma_min),
            ("sweep output manipulability (N)", manipulability),
            ("sweep output stability_margin (N)", stability_margin),
            ("sweep output kc_max (N)", kc_max),
            ("sweep output passive_angle (N)", passive_angle),
        ];
        for (what, o) in &floats {
            if !o.is_empty() && o.len() != count {
                return Err(IsotropyError::DimensionMismatch {
                    what,
                    expected: count,
                    found: o.len(),
                });
            }
        }
        if !feasible.is_empty() && feasible.len() != count {
            return Err(IsotropyError::DimensionMismatch {
                what: "sweep output feasible (N)",
                expected: count,
                found: feasible.len(),
            });
        }
        let wants = Wants {
            kinematic: floats[..3].iter().any(|(_, o)| !o.is_empty()),
            stability: !feasible.is_empty() || !floats[3].1.is_empty(),
            kc_max: !floats[4].1.is_empty(),
            passive: !floats[5].1.is_empty(),
        };
        if count == 0 {
            return Ok(());
        }
        let chunks = count.div_ceil(SWEEP_CHUNK);
        let [o_cond, o_smin, o_manip, o_margin, o_kc, o_angle] =
            floats.map(|(_, o)| split_chunks(o, chunks));
        let o_feasible = split_chunks(feasible, chunks);
        qs.par_chunks(n * SWEEP_CHUNK)
            .zip(o_cond)
            .zip(o_smin)
            .zip(o_manip)
            .zip(o_feasible)
            .zip(o_margin)
            .zip(o_kc)
            .zip(o_angle)
            .for_each_init(
                || Scratch::new(n),
                |scratch, (((((((q, cond), smin), manip), feas), margin), kc), angle)| {
                    let mut outs = ChunkOut {
                        cond,
                        sigma_min: smin,
                        manipulability: manip,
                        feasible: feas,
                        stability_margin: margin,
                        kc_max: kc,
                        passive_angle: angle,
                    };
                    self.chunk(q, wants, scratch, &mut outs);
                },
            );
        Ok(())
    }

    /// One chunk of postures (at most [`SWEEP_CHUNK`]).
    fn chunk(&self, q: &[f64], wants: Wants, s: &mut Scratch, out: &mut ChunkOut<'_>) {
        let n = self.dof();
        let count = q.len() / n;
        match &self.engine {
            Engine::Fast(synth) => {
                let m = 36 * count;
                let need_kcj = wants.stability || wants.kc_max;
                let outputs = BatchOutputs {
                    jacobian: if wants.kinematic {
                        &mut s.j[..m]
                    } else {
                        &mut []
                    },
                    c_p: if wants.passive {
                        &mut s.c_p[..m]
                    } else {
                        &mut []
                    },
                    kc_joint: if need_kcj { &mut s.kcj[..m] } else { &mut [] },
                    ..BatchOutputs::default()
                };
                let status = BatchStatus {
                    ok: &mut s.ok[..count],
                    cond: &mut s.cond[..count],
                };
                let done = if self.reproducible {
                    synth.synthesize_batch_into_reproducible(q, outputs, status)
                } else {
                    synth.synthesize_batch_into(q, outputs, status)
                };
                // The buffers were sized for this chunk above: the batch cannot refuse them.
                debug_assert!(done.is_ok());
                for i in 0..count {
                    let ok = s.ok[i];
                    let mut row = Row::NAN;
                    if wants.kinematic {
                        let j = Matrix6::from_row_slice(&s.j[36 * i..36 * i + 36]);
                        let j = if ok {
                            Some(j)
                        } else {
                            // A refused posture's J is NaN in the batch output: recompute it (rare).
                            let mut j = Matrix6::zeros();
                            self.arm
                                .jacobian_into(&q[6 * i..6 * i + 6], &self.tool_point, &mut j)
                                .ok()
                                .map(|_| j)
                        };
                        if let Some(j) = j {
                            (row.cond, row.sigma_min, row.manipulability) =
                                kinematic(j.singular_values().as_slice());
                        }
                    }
                    if ok {
                        let kcj = &s.kcj[36 * i..36 * i + 36];
                        if wants.stability {
                            let kc = Matrix6::from_row_slice(kcj);
                            let total = match self.kp_inv6 {
                                None => Some(Matrix6::from_fn(|r, c| self.kp[(r, c)]) + kc),
                                Some(kp_inv) => {
                                    kc.try_inverse().and_then(|cc| (kp_inv + cc).try_inverse())
                                }
                            };
                            row.stability_margin =
                                total.map_or(f64::NAN, |t| sym_min_eigenvalue6(&t));
                            row.feasible = row.stability_margin > 0.0;
                        }
                        if wants.kc_max {
                            row.kc_max = abs_max(kcj);
                        }
                        if wants.passive {
                            let c = &s.c_p[36 * i..36 * i + 36];
                            row.passive_angle = passive_angle(&translational_block(c, 6));
                        }
                    }
                    out.put(i, &row);
                }
            }
            Engine::General(synth) => {
                for i in 0..count {
                    let qi = &q[n * i..n * i + n];
                    let r = synth.synthesize(qi);
                    let mut row = Row::NAN;
                    if wants.kinematic {
                        let j = match &r {
                            Ok(syn) => Some(syn.j.clone()),
                            Err(_) => {
                                let mut j = Matrix6xX::zeros(n);
                                self.arm
                                    .jacobian_into(qi, &self.tool_point, &mut j)
                                    .ok()
                                    .map(|_| j)
                            }
                        };
                        if let Some(j) = j {
                            (row.cond, row.sigma_min, row.manipulability) =
                                kinematic(j.singular_values().as_slice());
                        }
                    }
                    if let Ok(syn) = &r {
                        if wants.stability {
                            // The general synthesis's total joint stiffness (parallel k_p + k_c; serial
                            // the series total of its module docs).
                            row.stability_margin = syn
                                .realise()
                                .map_or(f64::NAN, |r| sym_min_eigenvalue(&r.total_joint));
                            row.feasible = row.stability_margin > 0.0;
                        }
                        if wants.kc_max {
                            row.kc_max = abs_max(syn.kc_joint.as_slice());
                        }
                        if wants.passive {
                            let c = syn.c_p.matrix.transpose();
                            row.passive_angle =
                                passive_angle(&translational_block(c.as_slice(), 6));
                        }
                    }
                    out.put(i, &row);
                }
            }
        }
    }
}

/// `o` in chunks of [`SWEEP_CHUNK`] (`chunks` of `None` when `o` is empty: not wanted).
fn split_chunks<T>(o: &mut [T], chunks: usize) -> Vec<Option<&mut [T]>> {
    if o.is_empty() {
        (0..chunks).map(|_| None).collect()
    } else {
        o.chunks_mut(SWEEP_CHUNK).map(Some).collect()
    }
}

/// Per-task scratch of [`Sweep::run_into`]: the batch outputs of one chunk.
struct Scratch {
    j: Vec<f64>,
    c_p: Vec<f64>,
    kcj: Vec<f64>,
    ok: Vec<bool>,
    cond: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        // The general path (n ≠ 6) needs none of the batch buffers.
        let m = if n == 6 { 36 * SWEEP_CHUNK } else { 0 };
        Self {
            j: vec![0.0; m],
            c_p: vec![0.0; m],
            kcj: vec![0.0; m],
            ok: vec![false; if n == 6 { SWEEP_CHUNK } else { 0 }],
            cond: vec![0.0; if n == 6 { SWEEP_CHUNK } else { 0 }],
        }
    }
}

/// One chunk's output slices (`None`: not wanted).
struct ChunkOut<'a> {
    cond: Option<&'a mut [f64]>,
    sigma_min: Option<&'a mut [f64]>,
    manipulability: Option<&'a mut [f64]>,
    feasible: Option<&'a mut [bool]>,
    stability_margin: Option<&'a mut [f64]>,
    kc_max: Option<&'a mut [f64]>,
    passive_angle: Option<&'a mut [f64]>,
}

impl ChunkOut<'_> {
    /// Posture `i`'s row into the wanted outputs.
    #[inline]
    fn put(&mut self, i: usize, r: &Row) {
        fn set<T: Copy>(o: &mut Option<&mut [T]>, i: usize, v: T) {
            if let Some(slot) = o.as_deref_mut().and_then(|o| o.get_mut(i)) {
                *slot = v;
            }
        }
        set(&mut self.cond, i, r.cond);
        set(&mut self.sigma_min, i, r.sigma_min);
        set(&mut self.manipulability, i, r.manipulability);
        set(&mut self.feasible, i, r.feasible);
        set(&mut self.stability_margin, i, r.stability_margin);
        set(&mut self.kc_max, i, r.kc_max);
        set(&mut self.passive_angle, i, r.passive_angle);
    }
}

/// `(cond, σ_min, ∏σ)` from the singular values of `J` (any order).
fn kinematic(sv: &[f64]) -> (f64, f64, f64) {
    let max = sv.iter().fold(0.0f64, |m, &x| m.max(x));
    let min = sv.iter().fold(f64::INFINITY, |m, &x| m.min(x));
    let cond = if min > 0.0 { max / min } else { f64::INFINITY };
    (cond, min, sv.iter().product())
}

/// `λ_min((M + Mᵀ)/2)` of a square matrix (NaN if `M` is not finite).
fn sym_min_eigenvalue(m: &DMatrix<f64>) -> f64 {
    if !m.iter().all(|x| x.is_finite()) {
        return f64::NAN;
    }
    let sym = m * 0.5 + m.transpose() * 0.5;
    sym.symmetric_eigenvalues().min()
}

/// `max |m_ij|`.
fn abs_max(m: &[f64]) -> f64 {
    m.iter().fold(0.0f64, |a, &x| a.max(x.abs()))
}

/// The top-left 3×3 block of a row-major `n × n` matrix.
fn translational_block(m: &[f64], n: usize) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r * n + c])
}

/// The worst angle in degrees between `A f` and `f` over unit `f`, `asin((a₁ − a₃)/(a₁ + a₃))` (see the module
/// docs); NaN unless `A` is positive definite.
///
/// The extreme eigenvalues of the symmetric part come in closed form (the trigonometric solution of the
/// characteristic cubic): with `q = tr A / 3`, `B = A − q I`, `p = ‖B‖_F / √6` and `cos 3φ = det(B / p) / 2`,
/// `a₁ − a₃ = 2√3 p sin(φ + π/3)` and `a₁ + a₃ = 2q + 2p cos(φ + π/3)`, so the spread is never formed by
/// cancellation. Near a double eigenvalue (`|cos 3φ| > 1 − 1e-6`, where the arccosine loses half the digits)
/// the iterative eigen-solver takes over.
///
/// ```
/// use isocomp::sweep::passive_angle;
/// use nalgebra::Matrix3;
/// assert_eq!(passive_angle(&(Matrix3::identity() * 2e-3)), 0.0);
/// let a = Matrix3::from_diagonal(&nalgebra::Vector3::new(3.0, 2.0, 1.0));
/// assert!((passive_angle(&a) - 30.0).abs() < 1e-12); // asin(2/4)
/// assert!(passive_angle(&-a).is_nan());
/// ```
pub fn passive_angle(a: &Matrix3<f64>) -> f64 {
    let sym = a * 0.5 + a.transpose() * 0.5;
    if !sym.iter().all(|x| x.is_finite()) {
        return f64::NAN;
    }
    let q = sym.trace() / 3.0;
    let b = sym - Matrix3::identity() * q;
    let p = (b.norm_squared() / 6.0).sqrt();
    if p == 0.0 {
        return if q > 0.0 { 0.0 } else { f64::NAN };
    }
    let r = ((b / p).determinant() * 0.5).clamp(-1.0, 1.0);
    if 1.0 - r.abs() < 1e-6 {
        // A double eigenvalue: acos near ±1 would cost half the digits of φ. The iterative solver (rare).
        let ev = sym.symmetric_eigenvalues();
        let (a1, a3) = (ev.max(), ev.min());
        return if a3 > 0.0 {
            ((a1 - a3) / (a1 + a3)).asin().to_degrees()
        } else {
            f64::NAN
        };
    }
    let phi = r.acos() / 3.0;
    let t = phi + std::f64::consts::FRAC_PI_3;
    let spread = 2.0 * 3f64.sqrt() * p * t.sin();
    let sum = 2.0 * q + 2.0 * p * t.cos();
    // a₃ = (sum − spread) / 2 must be positive.
    if sum - spread <= 0.0 || (sum - spread).is_nan() {
        return f64::NAN;
    }
    (spread / sum).min(1.0).asin().to_degrees()
}

/// `λ_min((M + Mᵀ)/2)` of a 6×6 matrix (NaN if `M` is not finite), about ten times faster than a full
/// eigen-decomposition: Householder reduction to a tridiagonal `T`, then Laguerre's iteration on
/// `det(T − λ I)` from Gershgorin's lower bound. For a polynomial with real roots, Laguerre's iterates from
/// the left of every root increase monotonically to the smallest one, cubically for a simple root (and in one
/// step when all roots coincide); the determinant and its derivatives come from the `LDLᵀ` pivots of
/// `T − λ I`, `d_k = α_k − λ − e_{k−1}² / d_{k−1}`, which stay positive below `λ_min` (Sturm).
fn sym_min_eigenvalue6(m: &Matrix6<f64>) -> f64 {
    let s = m.amax();
    if !s.is_finite() {
        return f64::NAN;
    }
    if s == 0.0 {
        return 0.0;
    }
    // Scaled to entries ≤ 1: no overflow in the squares and pivots below.
    let mut a = [[0.0f64; 6]; 6];
    for (r, row) in a.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = 0.5 * (m[(r, c)] / s) + 0.5 * (m[(c, r)] / s);
        }
    }
    let (alpha, e) = tridiagonal6(a);
    let e2 = e.map(|x| x * x);
    let mut lam = (0..6)
        .map(|k| {
            let left = if k > 0 { e[k - 1].abs() } else { 0.0 };
            let right = if k < 5 { e[k].abs() } else { 0.0 };
            alpha[k] - left - right
        })
        .fold(f64::INFINITY, f64::min)
        - 1e-3;
    let n = 6.0;
    for _ in 0..100 {
        let (mut d, mut d1, mut d2) = (alpha[0] - lam, -1.0f64, 0.0f64);
        if d <= 0.0 {
            break;
        }
        let (mut g, mut h) = (d1 / d, (d1 / d) * (d1 / d));
        let mut below = true;
        for k in 1..6 {
            let (dp, dp1, dp2) = (d, d1, d2);
            let inv = 1.0 / dp;
            d = alpha[k] - lam - e2[k - 1] * inv;
            d1 = -1.0 + e2[k - 1] * dp1 * inv * inv;
            d2 = e2[k - 1] * (dp2 * inv * inv - 2.0 * dp1 * dp1 * inv * inv * inv);
            if d <= 0.0 || d.is_nan() {
                below = false;
                break;
            }
            let gk = d1 / d;
            g += gk;
            h += gk * gk - d2 / d;
        }
        if !below {
            // Rounding put λ at (or a hair past) λ_min: it is λ_min to working precision.
            break;
        }
        let disc = ((n - 1.0) * (n * h - g * g)).max(0.0);
        let step = n / (g.abs() + disc.sqrt());
        if !step.is_finite() {
            break;
        }
        lam += step;
        if step <= 4.0 * f64::EPSILON * lam.abs().max(1.0) {
            break;
        }
    }
    lam * s
}

/// Householder reduction of a symmetric 6×6 matrix to tridiagonal form: the diagonal `α` and the
/// off-diagonal `e` (`T = Qᵀ A Q`, same eigenvalues).
fn tridiagonal6(mut a: [[f64; 6]; 6]) -> ([f64; 6], [f64; 5]) {
    let mut e = [0.0f64; 5];
    for k in 0..4 {
        // Reflect a[k+1.., k] onto its first axis.
        let norm = (k + 1..6).map(|i| a[i][k] * a[i][k]).sum::<f64>().sqrt();
        if norm == 0.0 {
            e[k] = 0.0;
            continue;
        }
        let alpha = if a[k + 1][k] > 0.0 { -norm } else { norm };
        let mut v = [0.0f64; 6];
        for i in k + 1..6 {
            v[i] = a[i][k];
        }
        v[k + 1] -= alpha;
        let vn = (k + 1..6).map(|i| v[i] * v[i]).sum::<f64>().sqrt();
        e[k] = alpha;
        if vn == 0.0 {
            continue;
        }
        for x in v.iter_mut() {
            *x /= vn;
        }
        // A ← H A H on the trailing block, H = I − 2 v vᵀ: A − 2 v wᵀ − 2 w vᵀ, w = A v − (vᵀ A v) v.
        let mut p = [0.0f64; 6];
        for i in k + 1..6 {
            p[i] = (k + 1..6).map(|j| a[i][j] * v[j]).sum();
        }
        let vp: f64 = (k + 1..6).map(|i| v[i] * p[i]).sum();
        let w: [f64; 6] = std::array::from_fn(|i| p[i] - vp * v[i]);
        for i in k + 1..6 {
            for j in k + 1..6 {
                a[i][j] -= 2.0 * (v[i] * w[j] + w[i] * v[j]);
            }
        }
    }
    e[4] = a[5][4];
    (std::array::from_fn(|i| a[i][i]), e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SymmetricEigen;

    /// A deterministic pseudo-random stream in [−1, 1).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        move || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    #[test]
    fn fast_min_eigenvalue_matches_the_eigen_decomposition() {
        let mut r = stream(7);
        for case in 0..4000 {
            // Spectra from clustered to spread over 12 decades, definite and indefinite, random rotations.
            let q = SymmetricEigen::new({
                let g = Matrix6::from_fn(|_, _| r());
                g + g.transpose()
            })
            .eigenvectors;
            let spread = (case % 13) as f64;
            let ev = nalgebra::Vector6::from_fn(|i, _| {
                let base = 10f64.powf(-spread * (i as f64) / 5.0);
                let sign = if case % 3 == 0 && i == 5 { -1.0 } else { 1.0 };
                match case % 5 {
                    0 => 1.0 + 1e-9 * r(),     // near-multiple
                    1 => (i / 2) as f64 + 1.0, // exact pairs
                    _ => sign * base * (1.0 + 0.5 * r()),
                }
            });
            let scale = 10f64.powf(6.0 * r());
            let m = q * Matrix6::from_diagonal(&ev) * q.transpose() * scale;
            let want = m.symmetric_eigenvalues().min();
            let got = sym_min_eigenvalue6(&m);
            let tol = 1e-12 * m.amax() * 6.0;
            assert!(
                (got - want).abs() <= tol,
                "case {case}: {got} vs {want} (tol {tol})"
            );
        }
        assert_eq!(sym_min_eigenvalue6(&Matrix6::zeros()), 0.0);
        assert_eq!(sym_min_eigenvalue6(&(Matrix6::identity() * 3.0)), 3.0);
        assert!(sym_min_eigenvalue6(&Matrix6::repeat(f64::NAN)).is_nan());
        // Diagonal (already tridiagonal, e = 0) and non-symmetric input (its symmetric part).
        let d = Matrix6::from_diagonal(&nalgebra::Vector6::new(5.0, -2.0, 7.0, 1.0, 3.0, 0.5));
        assert!((sym_min_eigenvalue6(&d) + 2.0).abs() < 1e-14);
        let mut skew = d;
        skew[(0, 1)] += 4.0;
        skew[(1, 0)] -= 4.0;
        assert!((sym_min_eigenvalue6(&skew) + 2.0).abs() < 1e-14);
    }

    #[test]
    fn closed_form_passive_angle_matches_the_eigenvalues() {
        let mut r = stream(3);
        for case in 0..4000 {
            let g = Matrix3::from_fn(|_, _| r());
            let q = SymmetricEigen::new(g + g.transpose()).eigenvectors;
            let spread = (case % 9) as f64;
            let ev = nalgebra::Vector3::from_fn(|i, _| match case % 4 {
                0 => 1.0 + 1e-10 * r(),
                1 => {
                    if i == 0 {
                        2.0
                    } else {
                        1.0
                    }
                }
                _ => 10f64.powf(-spread * i as f64 / 2.0) * (1.0 + 0.5 * r()),
            });
            let a = q * Matrix3::from_diagonal(&ev) * q.transpose() * 1e-3;
            let e = a.symmetric_eigenvalues();
            let (a1, a3) = (e.max(), e.min());
            let want = ((a1 - a3) / (a1 + a3)).asin().to_degrees();
            let got = passive_angle(&a);
            // Near 90° the angle is ≈ 90° − 2√(a₃/a₁) rad: rounding in a₃ (ε a₁) moves it by ≈ ε √(a₁/a₃).
            let tol = 1e-10 + 1e-11 * (a1 / a3).sqrt();
            assert!((got - want).abs() < tol, "case {case}: {got} vs {want}");
        }
    }
}
