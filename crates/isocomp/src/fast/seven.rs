//! Fixed-size fast path of the synthesis for 7-DoF arms (Franka Panda, KUKA iiwa, Kinova Gen3, xArm7): the
//! general path's formulas ([`crate::synthesis`], redundant arms) on stack matrices (`SMatrix<f64, 6, 7>`,
//! `Matrix6`, `SMatrix<f64, 7, 7>`), nothing allocated per posture, and a batch on the rayon pool.
//!
//! Per posture (Verotti et al. 2016 §10, `n = 7`; `n̂` the unit null vector of `J`):
//!
//! ```text
//! J, C_p = J k_p⁻¹ Jᵀ (eq. 5), K_p = C_p⁻¹ (Cholesky)                           (eq. 51)
//! cond(J) ≤ sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p))         (refusal test; exact cond(J) only when it cannot decide)
//! parallel:  K_c = K_target − K_p,  k_c = Jᵀ K_c J                                  (eq. 56–70)
//! serial:    C_c = C_target − C_p,  K_c = C_c⁻¹,  k_c = Jᵀ K_c J,  c_c,joint = J_w⁺ C_c J_w⁺ᵀ   (eq. 71–84)
//! n̂          = the normalised column of largest diagonal entry of the projector I − k_p⁻¹ Jᵀ K_p J, refined once
//! self-motion stiffness k_n = n̂ᵀ k n̂ of the total joint stiffness; with a request k_n* (see
//! synthesis::NullspaceStiffness): parallel k_c += (1/k_n* − 1/s) u uᵀ + (k_n* − s) n̂ n̂ᵀ, s = n̂ᵀ k_p n̂,
//! u = k_p n̂ − s n̂; serial c_c,joint += (1/k_n* − 1/s_c) n̂ n̂ᵀ, s_c the default's n̂ᵀ k n̂
//! ```
//!
//! The results are the general path's to rounding (the agreement tests check every output), and so are the
//! refusals (same thresholds; near them the exact condition numbers are computed the same way).
//!
//! ```
//! use isocomp::examples;
//! use isocomp::fast::Synthesizer7;
//! use isocomp::mapping::JointStiffness;
//! use isocomp::synthesis::{Arrangement, NullspaceStiffness, SynthesisParams, Target};
//! let panda = examples::panda();
//! let kp = JointStiffness::diagonal(&panda.kp).unwrap();
//! let fast = Synthesizer7::new(&panda.arm, &kp, &Target::local(panda.cd, panda.cr), Arrangement::Parallel,
//!     &SynthesisParams::default(), Some(&NullspaceStiffness::Scalar(500.0))).unwrap();
//! let s = fast.synthesize(&panda.q).unwrap();
//! assert!((s.self_motion_stiffness - 500.0).abs() < 1e-9 * 500.0);
//! // The tool compliance realised by k_p + k_c is the target diag(c_d I, c_r I).
//! let total = nalgebra::SMatrix::<f64, 7, 7>::from_diagonal(
//!     &nalgebra::SVector::<f64, 7>::from_column_slice(&panda.kp)) + s.kc_joint;
//! let c = s.j * total.try_inverse().unwrap() * s.j.transpose();
//! assert!((c[(0, 0)] - panda.cd).abs() < 1e-12 * panda.cd && (c[(4, 4)] - panda.cr).abs() < 1e-12 * panda.cr);
//! ```

use super::decide;
use crate::mapping::{cond6, spd_cond_sqrt, JointStiffness};
use crate::synthesis::{
    resolve_target, Arrangement, IsotropyKind, NullspaceStiffness, SynthesisParams, Target,
};
use crate::IsotropyError;
use nalgebra::{Matrix6, Point3, SMatrix, SVector};
use rayon::prelude::*;
use screw_core::{Compliance, SerialChain, Stiffness};

/// The 6×7 Jacobian.
pub type Matrix6x7 = SMatrix<f64, 6, 7>;
/// A 7×7 joint-space matrix.
pub type Matrix7 = SMatrix<f64, 7, 7>;
/// A joint-space vector of a 7-DoF arm.
pub type Vector7 = SVector<f64, 7>;

/// Everything [`Synthesizer7::synthesize`] computes for one posture, at the tool point `P` (base coordinates);
/// Cartesian matrices linear-first. All fixed-size: the value lives on the stack.
///
/// ```
/// # use isocomp::fast::Synthesizer7;
/// # use isocomp::mapping::JointStiffness;
/// # use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
/// let ex = isocomp::examples::xarm7();
/// let kp = JointStiffness::diagonal(&ex.kp).unwrap();
/// let f = Synthesizer7::new(&ex.arm, &kp, &Target::local(ex.cd, ex.cr), Arrangement::Serial,
///     &SynthesisParams::default(), None).unwrap();
/// let s = f.synthesize(&ex.q).unwrap();
/// assert!((s.j * s.null).norm() < 1e-14);
/// let c = s.c_p.matrix + s.c_c.unwrap().matrix; // serial: C_p + C_c = C_target
/// assert!((c[(0, 0)] - ex.cd).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Synthesis7 {
    /// The 6×7 Jacobian at `P`.
    pub j: Matrix6x7,
    /// `P` in base coordinates.
    pub point: Point3<f64>,
    /// Passive Cartesian compliance `C_p = J k_p⁻¹ Jᵀ`.
    pub c_p: Compliance,
    /// Passive Cartesian stiffness `K_p = C_p⁻¹`.
    pub k_p: Stiffness,
    /// Cartesian control stiffness `K_c` (parallel `K_target − K_p`, serial `C_c⁻¹`).
    pub k_c: Stiffness,
    /// Serial: the Cartesian control compliance `C_c = C_target − C_p`; `None` for parallel.
    pub c_c: Option<Compliance>,
    /// The joint control stiffness: `Jᵀ K_c J` (eq. 70), plus the self-motion terms in the parallel
    /// arrangement when a self-motion stiffness was requested.
    pub kc_joint: Matrix7,
    /// Serial: the joint control compliance `J_w⁺ C_c J_w⁺ᵀ` (plus the self-motion term when requested);
    /// `None` for parallel.
    pub cc_joint: Option<Matrix7>,
    /// The unit null vector `n̂` of `J` (sign of the factorisation).
    pub null: Vector7,
    /// The self-motion stiffness `n̂ᵀ k n̂` of the total joint stiffness `k` (N·m/rad): the request when one was
    /// made, else what the default leaves (parallel `n̂ᵀ k_p n̂`).
    pub self_motion_stiffness: f64,
    /// An upper bound of `cond(J)`, `sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p))`, or the exact value when the bound could
    /// not decide the refusal.
    pub cond_bound: f64,
}

/// A 7-DoF arm, its passive joint stiffness, a target, the synthesis parameters and an optional self-motion
/// stiffness, validated once; then [`Synthesizer7::synthesize`] per posture (no heap allocation) or
/// [`Synthesizer7::synthesize_batch_into`] for many. See the module docs for the formulas.
///
/// ```
/// use isocomp::fast::Synthesizer7;
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
/// use isocomp::IsotropyError;
/// let puma = isocomp::examples::puma_verotti2016();
/// let kp = JointStiffness::diagonal(&puma.kp).unwrap();
/// let err = Synthesizer7::new(&puma.arm, &kp, &Target::local(1e-3, 1e-3), Arrangement::Parallel,
///     &SynthesisParams::default(), None).unwrap_err();
/// assert!(matches!(err, IsotropyError::DimensionMismatch { expected: 7, found: 6, .. }));
/// ```
#[derive(Debug, Clone)]
pub struct Synthesizer7 {
    arm: SerialChain,
    kp: Matrix7,
    kp_inv: Matrix7,
    /// `cond₂(k_p)`, for the refusal bound.
    kp_cond: f64,
    target: Target,
    /// `(K_target, C_target)` of the local kind (independent of `P`).
    local: Option<(Matrix6<f64>, Matrix6<f64>)>,
    arrangement: Arrangement,
    params: SynthesisParams,
    nullspace: Option<f64>,
}

impl Synthesizer7 {
    /// Validate the inputs once: a 7-joint arm, a valid `k_p` of size 7, finite positive thresholds, a finite
    /// tool point, for the local kind valid `c_d`, `c_r`, and the self-motion stiffness request.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] for an arm of other than 7 joints or a `k_p` of another size; the
    /// errors of [`JointStiffness::validate`] and [`NullspaceStiffness::resolve`];
    /// [`IsotropyError::NonPositive`] for `max_cond`, `max_cc_cond`; [`IsotropyError::NonFinite`] for the tool
    /// point; for the local kind the errors of [`resolve_target`].
    pub fn new(
        arm: &SerialChain,
        kp: &JointStiffness,
        target: &Target,
        arrangement: Arrangement,
        params: &SynthesisParams,
        nullspace: Option<&NullspaceStiffness>,
    ) -> Result<Self, IsotropyError> {
        let n = arm.dof();
        if n != 7 {
            return Err(IsotropyError::DimensionMismatch {
                what: "joints (this fast path is for 7-DoF arms)",
                expected: 7,
                found: n,
            });
        }
        if kp.dim() != 7 {
            return Err(IsotropyError::DimensionMismatch {
                what: "passive joint stiffness",
                expected: 7,
                found: kp.dim(),
            });
        }
        kp.validate()?;
        for (what, value) in [
            ("max_cond", params.max_cond),
            ("max_cc_cond", params.max_cc_cond),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(IsotropyError::NonPositive { what, value });
            }
        }
        if !target.tool_point.coords.iter().all(|x| x.is_finite()) {
            return Err(IsotropyError::NonFinite { what: "tool point" });
        }
        let nullspace = nullspace.map(|k| k.resolve(1)).transpose()?;
        let m = kp.to_matrix();
        let k = Matrix7::from_fn(|r, c| m[(r, c)]);
        let kp_inv = match kp {
            JointStiffness::Diagonal(d) => {
                Matrix7::from_fn(|r, c| if r == c { 1.0 / d[r] } else { 0.0 })
            }
            JointStiffness::Full(_) => {
                k.cholesky()
                    .map(|c| c.inverse())
                    .ok_or(IsotropyError::NotPositiveDefinite {
                        what: "joint stiffness",
                    })?
            }
        };
        if !kp_inv.iter().all(|x| x.is_finite()) {
            return Err(IsotropyError::NonFinite {
                what: "joint compliance 1/k_p",
            });
        }
        let ev = k.symmetric_eigenvalues();
        let kp_cond = ev.max() / ev.min();
        let local = if target.kind == IsotropyKind::Local {
            let t = resolve_target(target, Point3::origin(), params)?;
            Some((t.stiffness.matrix, t.compliance.matrix))
        } else {
            None
        };
        Ok(Self {
            arm: arm.clone(),
            kp: k,
            kp_inv,
            kp_cond,
            target: *target,
            local,
            arrangement,
            params: *params,
            nullspace: nullspace.map(|m| m[(0, 0)]),
        })
    }

    /// The arrangement this synthesizer was built for.
    ///
    /// ```
    /// # use isocomp::fast::Synthesizer7;
    /// # use isocomp::mapping::JointStiffness;
    /// # use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// # let ex = isocomp::examples::panda();
    /// # let kp = JointStiffness::diagonal(&ex.kp).unwrap();
    /// let f = Synthesizer7::new(&ex.arm, &kp, &Target::local(1e-3, 1e-2), Arrangement::Serial,
    ///     &SynthesisParams::default(), None).unwrap();
    /// assert_eq!(f.arrangement(), Arrangement::Serial);
    /// ```
    pub fn arrangement(&self) -> Arrangement {
        self.arrangement
    }

    /// Synthesise at posture `q` (7 joint coordinates). No heap allocation.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] / [`IsotropyError::NonFinite`] for `q`;
    /// [`IsotropyError::SingularPosture`] when `cond(J) > max_cond`; the errors of [`resolve_target`] for the
    /// screw kinds; serial: [`IsotropyError::Singular`] when `cond(C_c) > max_cc_cond`;
    /// [`IsotropyError::NonFinite`] when a finite input overflows.
    pub fn synthesize(&self, q: &[f64]) -> Result<Synthesis7, IsotropyError> {
        let mut j = Matrix6x7::zeros();
        let tip = self.arm.jacobian_into(q, &self.target.tool_point, &mut j)?;
        let point = tip * self.target.tool_point;
        // C_p = J k_p⁻¹ Jᵀ, symmetric by construction (symmetrised as the general path does).
        let jk = j * self.kp_inv;
        let c_p = jk * j.transpose();
        let c_p = c_p * 0.5 + c_p.transpose() * 0.5;
        if !c_p.iter().all(|x| x.is_finite()) {
            return Err(IsotropyError::NonFinite {
                what: "compliance J k^-1 J^T (overflow)",
            });
        }
        let exact_cond = || {
            if !j.iter().all(|x| x.is_finite()) {
                return f64::INFINITY;
            }
            spd_cond_sqrt(&(j * j.transpose()))
        };
        let chol = c_p.cholesky();
        let k_p = chol.map(|c| c.inverse());
        let bound = k_p.map_or(f64::INFINITY, |k| {
            (c_p.norm() * k.norm() * self.kp_cond).sqrt()
        });
        let max_cond = self.params.max_cond;
        let cond = decide(bound, max_cond, exact_cond)
            .map_err(|cond| IsotropyError::SingularPosture { cond, max_cond })?;
        let (Some(chol), Some(k_p)) = (chol, k_p) else {
            return Err(IsotropyError::SingularPosture { cond, max_cond });
        };
        let k_p = k_p * 0.5 + k_p.transpose() * 0.5;
        let (k_target, c_target) = match self.local {
            Some(t) => t,
            None => {
                let t = resolve_target(&self.target, point, &self.params)?;
                (t.stiffness.matrix, t.compliance.matrix)
            }
        };
        let null = null_vector(&j, &jk, &k_p);
        let (k_c, c_c, mut kc_joint, cc_joint) = match self.arrangement {
            Arrangement::Parallel => {
                let k_c = k_target - k_p;
                (k_c, None, j.tr_mul(&(k_c * j)), None)
            }
            Arrangement::Serial => {
                let c_c = c_target - c_p;
                let k_c = c_c.try_inverse();
                let bound = k_c.map_or(f64::INFINITY, |k| c_c.norm() * k.norm());
                let singular = |cond| IsotropyError::Singular {
                    what: "C_c = C_target - C_p",
                    cond,
                };
                let cc_cond =
                    decide(bound, self.params.max_cc_cond, || cond6(&c_c)).map_err(singular)?;
                let k_c = k_c.ok_or(singular(cc_cond))?;
                // J_w⁺ᵀ = C_p⁻¹ J k_p⁻¹, by the Cholesky factor of C_p (as the general path).
                let jw_pinv_t = chol.solve(&jk);
                let cc_joint = jw_pinv_t.tr_mul(&(c_c * jw_pinv_t));
                (k_c, Some(c_c), j.tr_mul(&(k_c * j)), Some(cc_joint))
            }
        };
        let (cc_joint, self_motion) = match (self.arrangement, cc_joint) {
            (Arrangement::Parallel, _) => {
                let s = null.dot(&(self.kp * null));
                if let Some(kn) = self.nullspace {
                    let u = self.kp * null - null * s;
                    kc_joint += u * u.transpose() * (1.0 / kn - 1.0 / s)
                        + null * null.transpose() * (kn - s);
                }
                (None, null.dot(&((self.kp + kc_joint) * null)))
            }
            (Arrangement::Serial, Some(mut cc)) => {
                let total_of = |cc: &Matrix7| {
                    (self.kp_inv + cc)
                        .try_inverse()
                        .ok_or(IsotropyError::Singular {
                            what: "total joint compliance k_p^-1 + c_c,joint",
                            cond: f64::INFINITY,
                        })
                };
                let s_c = null.dot(&(total_of(&cc)? * null));
                if let Some(kn) = self.nullspace {
                    cc += null * null.transpose() * (1.0 / kn - 1.0 / s_c);
                }
                let s = null.dot(&(total_of(&cc)? * null));
                (Some(cc), s)
            }
            (Arrangement::Serial, None) => unreachable!("the serial branch forms c_c,joint"),
        };
        let finite = [k_p.as_slice(), k_c.as_slice(), kc_joint.as_slice()]
            .iter()
            .all(|m| m.iter().all(|x| x.is_finite()))
            && cc_joint.is_none_or(|m| m.iter().all(|x| x.is_finite()))
            && self_motion.is_finite();
        if !finite {
            return Err(IsotropyError::NonFinite {
                what: "fast synthesis (overflow)",
            });
        }
        Ok(Synthesis7 {
            j,
            point,
            c_p: Compliance::new(c_p, point),
            k_p: Stiffness::new(k_p, point),
            k_c: Stiffness::new(k_c, point),
            c_c: c_c.map(|m| Compliance::new(m, point)),
            kc_joint,
            cc_joint,
            null,
            self_motion_stiffness: self_motion,
            cond_bound: cond,
        })
    }

    /// [`Synthesizer7::synthesize`] for `N` postures (`qs` row-major `N × 7`) on the rayon pool, writing
    /// structure-of-arrays outputs: each output slice is empty (not wanted, not written) or holds `N` entries,
    /// matrices row-major per posture (the memory of C-order numpy `(N, 6, 7)`, `(N, 6, 6)`, `(N, 7, 7)`
    /// arrays). A refused posture gets NaN in every output and its error in `status[i]`; an accepted one
    /// `Ok(cond_bound)`. Nothing is allocated per posture.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] when `qs.len()` is not a multiple of 7, `status` has not `N`
    /// entries, or a non-empty output has not its `N`-fold size.
    ///
    /// ```
    /// use isocomp::fast::{BatchOutputs7, Synthesizer7};
    /// use isocomp::mapping::JointStiffness;
    /// use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// let ex = isocomp::examples::panda();
    /// let kp = JointStiffness::diagonal(&ex.kp).unwrap();
    /// let f = Synthesizer7::new(&ex.arm, &kp, &Target::local(ex.cd, ex.cr), Arrangement::Parallel,
    ///     &SynthesisParams::default(), None).unwrap();
    /// let mut qs = ex.q.clone();
    /// qs.extend_from_slice(&[0.0; 7]); // q = 0: the Panda stretched upright, singular
    /// let (mut kc, mut status) = (vec![0.0; 2 * 49], vec![Ok(0.0); 2]);
    /// f.synthesize_batch_into(&qs, BatchOutputs7 { kc_joint: &mut kc, ..Default::default() }, &mut status)
    ///     .unwrap();
    /// assert_eq!(&kc[..49], f.synthesize(&ex.q).unwrap().kc_joint.transpose().as_slice());
    /// assert!(status[1].is_err() && kc[49].is_nan());
    /// ```
    pub fn synthesize_batch_into(
        &self,
        qs: &[f64],
        out: BatchOutputs7<'_>,
        status: &mut [Result<f64, IsotropyError>],
    ) -> Result<(), IsotropyError> {
        if qs.len() % 7 != 0 {
            return Err(IsotropyError::DimensionMismatch {
                what: "postures (N x 7, row-major)",
                expected: qs.len().div_ceil(7) * 7,
                found: qs.len(),
            });
        }
        let count = qs.len() / 7;
        if status.len() != count {
            return Err(IsotropyError::DimensionMismatch {
                what: "batch status (N)",
                expected: count,
                found: status.len(),
            });
        }
        let BatchOutputs7 {
            jacobian,
            c_p,
            k_p,
            k_c,
            kc_joint,
            self_motion_stiffness,
        } = out;
        let mut outputs: [(&'static str, usize, &mut [f64]); 6] = [
            ("batch output J (42 N)", 42, jacobian),
            ("batch output C_p (36 N)", 36, c_p),
            ("batch output K_p (36 N)", 36, k_p),
            ("batch output K_c (36 N)", 36, k_c),
            ("batch output k_c (49 N)", 49, kc_joint),
            (
                "batch output self-motion stiffness (N)",
                1,
                self_motion_stiffness,
            ),
        ];
        for (what, size, o) in &outputs {
            if !o.is_empty() && o.len() != size * count {
                return Err(IsotropyError::DimensionMismatch {
                    what,
                    expected: size * count,
                    found: o.len(),
                });
            }
        }
        // Each output as its per-chunk pieces (or none), zipped with the postures and the status.
        let chunks = count.div_ceil(BATCH_CHUNK);
        let mut pieces: Vec<[Option<&mut [f64]>; 6]> =
            (0..chunks).map(|_| Default::default()).collect();
        for (k, (_, size, o)) in outputs.iter_mut().enumerate() {
            if !o.is_empty() {
                for (c, piece) in o.chunks_mut(*size * BATCH_CHUNK).enumerate() {
                    pieces[c][k] = Some(piece);
                }
            }
        }
        qs.par_chunks(7 * BATCH_CHUNK)
            .zip(status.par_chunks_mut(BATCH_CHUNK))
            .zip(pieces.par_iter_mut())
            .for_each(|((q, st), piece)| {
                for (i, (q, st)) in q.chunks_exact(7).zip(st.iter_mut()).enumerate() {
                    let r = self.synthesize(q);
                    let s = r.as_ref().ok();
                    put(
                        &mut piece[0],
                        42,
                        i,
                        s.map(|s| s.j.transpose()).as_ref().map(|m| m.as_slice()),
                    );
                    put(
                        &mut piece[1],
                        36,
                        i,
                        s.map(|s| s.c_p.matrix.transpose())
                            .as_ref()
                            .map(|m| m.as_slice()),
                    );
                    put(
                        &mut piece[2],
                        36,
                        i,
                        s.map(|s| s.k_p.matrix.transpose())
                            .as_ref()
                            .map(|m| m.as_slice()),
                    );
                    put(
                        &mut piece[3],
                        36,
                        i,
                        s.map(|s| s.k_c.matrix.transpose())
                            .as_ref()
                            .map(|m| m.as_slice()),
                    );
                    put(
                        &mut piece[4],
                        49,
                        i,
                        s.map(|s| s.kc_joint.transpose())
                            .as_ref()
                            .map(|m| m.as_slice()),
                    );
                    put(
                        &mut piece[5],
                        1,
                        i,
                        s.map(|s| [s.self_motion_stiffness])
                            .as_ref()
                            .map(|m| &m[..]),
                    );
                    *st = r.map(|s| s.cond_bound);
                }
            });
        Ok(())
    }
}

/// Postures per rayon task of the 7-DoF batch.
const BATCH_CHUNK: usize = 256;

/// Write `m` (row-major, `size` entries) into posture `i`'s slot, or NaN when the posture was refused.
#[inline(always)]
fn put(piece: &mut Option<&mut [f64]>, size: usize, i: usize, m: Option<&[f64]>) {
    if let Some(p) = piece {
        if let Some(slot) = p.get_mut(size * i..size * i + size) {
            match m {
                Some(m) => slot.copy_from_slice(m),
                None => slot.fill(f64::NAN),
            }
        }
    }
}

/// The output buffers of [`Synthesizer7::synthesize_batch_into`]: each is empty (skipped) or `N` entries
/// long, matrices row-major per posture.
///
/// ```
/// use isocomp::fast::BatchOutputs7;
/// let mut kn = vec![0.0; 3];
/// let out = BatchOutputs7 { self_motion_stiffness: &mut kn, ..Default::default() };
/// assert!(out.kc_joint.is_empty());
/// ```
#[derive(Debug, Default)]
pub struct BatchOutputs7<'a> {
    /// The Jacobians `J` (42 per posture).
    pub jacobian: &'a mut [f64],
    /// The passive compliances `C_p` (36).
    pub c_p: &'a mut [f64],
    /// The passive stiffnesses `K_p` (36).
    pub k_p: &'a mut [f64],
    /// The Cartesian control stiffnesses `K_c` (36).
    pub k_c: &'a mut [f64],
    /// The joint control stiffnesses `k_c` (49).
    pub kc_joint: &'a mut [f64],
    /// The self-motion stiffnesses `n̂ᵀ k n̂` (1).
    pub self_motion_stiffness: &'a mut [f64],
}

/// The unit null vector of a rank-6 `J` (6×7), from the oblique projector on the null space whose factors
/// the synthesis already has: `P = I − k_p⁻¹ Jᵀ K_p J = n̂ (k_p n̂)ᵀ / (n̂ᵀ k_p n̂)` (joint `k_p`, Cartesian
/// `K_p = C_p⁻¹`, `jk = J k_p⁻¹`). `P` has rank one and trace one, so its column of largest diagonal entry
/// (`≥ 1/7`) is a well-scaled multiple of `n̂`; one more application of `P` removes the rounding left in the
/// range of `k_p⁻¹ Jᵀ`. Cheaper than a Householder QR of `Jᵀ` with its full `Q`; the sign is that of `P`'s
/// column (every quantity here is invariant under it).
#[inline]
fn null_vector(j: &Matrix6x7, jk: &Matrix6x7, k_p: &Matrix6<f64>) -> Vector7 {
    let m = k_p * j; // K_p J (6×7): P = I − jkᵀ M
    let mut best = (0, f64::NEG_INFINITY);
    for i in 0..7 {
        let p_ii = 1.0 - jk.column(i).dot(&m.column(i));
        if p_ii > best.1 {
            best = (i, p_ii);
        }
    }
    let mut v = -(jk.tr_mul(&m.column(best.0)));
    v[best.0] += 1.0;
    // One refinement: v ← P v = v − jkᵀ K_p (J v).
    let r = j * v;
    v -= jk.tr_mul(&(k_p * r));
    v / v.norm()
}
