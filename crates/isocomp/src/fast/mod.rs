//! Fixed-size fast path of the control-stiffness synthesis for 6-DoF arms: every matrix is a stack `Matrix6`,
//! nothing is allocated per posture, and the batch writes structure-of-arrays buffers (one flat `f64` slice per
//! output, row-major `6×6` per posture, the layout of a numpy `(N, 6, 6)` array) on the rayon pool.
//!
//! Per posture (seed 000 §10, `n = 6`):
//!
//! ```text
//! J            = jacobian at the tool point P                          (screw_core, one FK pass)
//! C_p          = J k_p⁻¹ Jᵀ                                             (eq. 5; diagonal k_p: scaled columns)
//! X            = J⁻¹                                                    (one LU of J, partial pivoting)
//! K_p          = C_p⁻¹ = Xᵀ k_p X                                       (eq. 51, no inverse of C_p)
//! cond_F(J)    = ‖J‖_F ‖X‖_F,   cond₂(J) ≤ cond_F(J) ≤ 6 cond₂(J)        (refusal test, exact cond₂ only when
//!                                                                        the bound cannot decide)
//! parallel:  K_c = K_target − K_p,   k_c = Jᵀ K_c J = Jᵀ K_target J − k_p          (eq. 56–70, Jᵀ K_p J = k_p)
//! serial:    C_c = C_target − C_p,   K_c = C_c⁻¹ (LU),   k_c = Jᵀ K_c J            (eq. 71–84, 70)
//! ```
//!
//! # Why these formulas and not the ones of [`crate::synthesis`]
//! * `K_p = J⁻ᵀ k_p J⁻¹` costs one LU of the 6×6 `J` (condition `κ = cond(J)`) instead of a Cholesky of `C_p`
//!   (condition `κ²`): its rounding error is `O(ε κ)`, not `O(ε κ²)`.
//! * In the parallel arrangement `Jᵀ K_p J = k_p` holds exactly for `n = 6`, so `k_c = Jᵀ K_target J − k_p`
//!   never forms the huge, cancelling product `Jᵀ (K_target − K_p) J`: near a singularity `K_p` grows like `κ²`
//!   and the general route loses `ε κ⁴` relative to `k_c`, this one stays at `ε`-level of the target term.
//!   `docs/performance.md` has the measured errors against a 50-digit reference up to `cond(J) = 1e6`.
//!
//! The fast path computes what a control loop or a workspace sweep needs (`J`, `C_p`, `K_p`, `K_c`, `C_c` in the
//! serial arrangement, `k_c`); the realised compliance, the total joint stiffness and the [`crate::synthesis::Report`]
//! checks stay with [`crate::synthesis::synthesize`]. The refusals are those of `synthesize` with the same
//! [`SynthesisParams`]: `cond(J) > max_cond` ([`IsotropyError::SingularPosture`]) and, in the serial
//! arrangement, `cond(C_c) > max_cc_cond` ([`IsotropyError::Singular`]); near the threshold the exact
//! condition number is computed the same way as there.
//!
//! ```
//! use isocomp::fast::Synthesizer6;
//! use isocomp::mapping::JointStiffness;
//! use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
//! use screw_core::SerialChain;
//! let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
//! let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
//! let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
//! let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
//! let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
//! let fast = Synthesizer6::new(&puma, &kp, &Target::local(2.0e-3, 1.7e-3), Arrangement::Parallel,
//!                              &SynthesisParams::default()).unwrap();
//! let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
//! let s = fast.synthesize(&q).unwrap();
//! assert!((s.k_p.matrix[(0, 0)] - 22809.98).abs() < 0.005); // seed 000 eq. 87
//! assert!((s.k_c.matrix[(0, 0)] + 22309.98).abs() < 0.005); // eq. 88
//! assert!((s.kc_joint[(3, 3)] + 163.36).abs() < 0.005);     // eq. 89
//! ```

use crate::mapping::JointStiffness;
use crate::synthesis::{resolve_target, Arrangement, IsotropyKind, SynthesisParams, Target};
use crate::IsotropyError;
use nalgebra::{Matrix6, Point3, SymmetricEigen};
use rayon::prelude::*;
use screw_core::lanes::Lanes;
use screw_core::{Compliance, SerialChain, Stiffness};

mod batch;
mod kernels;
mod seven;

pub use seven::{BatchOutputs7, Matrix6x7, Matrix7, Synthesis7, Synthesizer7, Vector7};

use batch::LaneChoice;

use kernels::{
    all_finite, diagonal_minus, frobenius2, inv6, jt_m_j, minus_diagonal, sum_outer_one, transpose,
    Rows,
};

/// The passive joint stiffness in the form the fast path uses.
// Built once per synthesizer and read every posture: inline storage (no Box indirection) is the point.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kp6 {
    /// `diag(k)`, `sqrt(k_i)` and `sqrt(1 / k_i)` (the scalings of the symmetric rank-1 sums).
    Diagonal {
        k: [f64; 6],
        sqrt_k: [f64; 6],
        sqrt_inv: [f64; 6],
    },
    /// A full SPD `k` and its inverse (computed once, at construction).
    Full { k: Matrix6<f64>, inv: Matrix6<f64> },
}

/// Everything [`Synthesizer6::synthesize`] computes for one posture, at the tool point `P` (base coordinates);
/// Cartesian matrices linear-first. All fixed-size: the value lives on the stack.
///
/// ```
/// use isocomp::fast::Synthesizer6;
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
/// use screw_core::SerialChain;
/// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
/// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
/// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
/// let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
/// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
/// let fast = Synthesizer6::new(&puma, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Serial,
///                              &SynthesisParams::default()).unwrap();
/// let s = fast.synthesize(&[0.1, 0.4, -0.7, 0.5, 0.8, 1.1]).unwrap();
/// // Serial arrangement: C_p + C_c is the target compliance diag(c_d I, c_r I).
/// let c = s.c_p.matrix + s.c_c.unwrap().matrix;
/// assert!((c[(0, 0)] - 2e-3).abs() < 1e-15 && (c[(4, 4)] - 1.7e-3).abs() < 1e-15);
/// assert!(s.cond_frobenius >= s.jacobian_cond());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Synthesis6 {
    /// The 6×6 Jacobian at `P` (`[δp_P; δθ] = J δq`).
    pub j: Matrix6<f64>,
    /// `P` in base coordinates.
    pub point: Point3<f64>,
    /// Passive Cartesian compliance `C_p = J k_p⁻¹ Jᵀ`.
    pub c_p: Compliance,
    /// Passive Cartesian stiffness `K_p = C_p⁻¹ = J⁻ᵀ k_p J⁻¹`.
    pub k_p: Stiffness,
    /// Cartesian control stiffness `K_c` (parallel `K_target − K_p`, serial `C_c⁻¹`).
    pub k_c: Stiffness,
    /// Serial arrangement: the Cartesian control compliance `C_c = C_target − C_p`; `None` for parallel (not
    /// computed by the fast path).
    pub c_c: Option<Compliance>,
    /// The joint control stiffness `k_c = Jᵀ K_c J` (eq. 70).
    pub kc_joint: Matrix6<f64>,
    /// `‖J‖_F ‖J⁻¹‖_F`, a bound of the 2-norm condition number: `cond₂(J) ≤ cond_F ≤ 6 cond₂(J)`.
    pub cond_frobenius: f64,
}

impl Synthesis6 {
    /// The exact 2-norm condition number of `J`, `sqrt(λ_max / λ_min)` of `J Jᵀ`, as
    /// [`crate::mapping::jacobian_cond`] computes it (about a microsecond: call it when the value is needed).
    ///
    /// ```
    /// use isocomp::fast::Synthesis6;
    /// # use isocomp::fast::Synthesizer6;
    /// # use isocomp::mapping::JointStiffness;
    /// # use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// # use nalgebra::Point3;
    /// # let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.3, 0.2, 0.1, 0.0, 0.0, 0.1],
    /// #     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.0]).unwrap();
    /// # let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// # let f = Synthesizer6::new(&arm, &kp, &Target::local(1e-2, 1e-2), Arrangement::Parallel,
    /// #     &SynthesisParams { max_cond: 1e9, ..Default::default() }).unwrap();
    /// let s: Synthesis6 = f.synthesize(&[0.3, 0.5, 0.7, 0.2, 0.9, 0.4]).unwrap();
    /// let cond = s.jacobian_cond();
    /// assert!(cond <= s.cond_frobenius && s.cond_frobenius <= 6.0 * cond);
    /// ```
    pub fn jacobian_cond(&self) -> f64 {
        exact_jacobian_cond(&self.j)
    }
}

/// A 6-DoF arm, its passive joint stiffness, a target and the synthesis parameters, validated once; then
/// [`Synthesizer6::synthesize`] per posture (no heap allocation) or [`Synthesizer6::synthesize_batch_into`]
/// for many postures. See the module docs for the formulas.
///
/// ```
/// use isocomp::fast::Synthesizer6;
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
/// use isocomp::IsotropyError;
/// let arm7 = screw_core::SerialChain::from_dh(&[0.0; 7], &[0.1; 7], &[0.5; 7]).unwrap();
/// let kp = JointStiffness::diagonal(&[100.0; 7]).unwrap();
/// let err = Synthesizer6::new(&arm7, &kp, &Target::local(1e-3, 1e-3), Arrangement::Parallel,
///                             &SynthesisParams::default()).unwrap_err();
/// assert!(matches!(err, IsotropyError::DimensionMismatch { expected: 6, found: 7, .. }));
/// ```
#[derive(Debug, Clone)]
pub struct Synthesizer6 {
    arm: SerialChain,
    kp: Kp6,
    target: Target,
    /// `diag(1/c_d, 1/c_r)` per row, and its square roots, for the local kind, whose target does not depend on
    /// `P`.
    local_stiffness: Option<([f64; 6], [f64; 6])>,
    /// For diagonal `k_p` and the local kind: the bounds that prove unformed matrices finite.
    finite_bounds: Option<FiniteBounds>,
    arrangement: Arrangement,
    params: SynthesisParams,
}

impl Synthesizer6 {
    /// Validate the inputs once: a 6-joint arm, a valid `k_p` of size 6, finite positive thresholds, a finite tool
    /// point and, for the local kind, valid `c_d`, `c_r` (the screw kinds depend on `P` and are validated per
    /// posture, by [`resolve_target`]).
    ///
    /// # Errors
    /// [`IsotropyError::TooFewJoints`] for `n < 6`; [`IsotropyError::DimensionMismatch`] for `n > 6` (use
    /// [`crate::synthesis::synthesize`]) or a `k_p` of another size; the errors of
    /// [`JointStiffness::validate`]; [`IsotropyError::NonPositive`] for `max_cond`, `max_cc_cond`;
    /// [`IsotropyError::NonFinite`] for the tool point; for the local kind the errors of [`resolve_target`].
    pub fn new(
        arm: &SerialChain,
        kp: &JointStiffness,
        target: &Target,
        arrangement: Arrangement,
        params: &SynthesisParams,
    ) -> Result<Self, IsotropyError> {
        let n = arm.dof();
        if n < 6 {
            return Err(IsotropyError::TooFewJoints { n });
        }
        if n != 6 {
            return Err(IsotropyError::DimensionMismatch {
                what: "joints (the fast path is for 6-DoF arms; use synthesis::synthesize)",
                expected: 6,
                found: n,
            });
        }
        if kp.dim() != 6 {
            return Err(IsotropyError::DimensionMismatch {
                what: "passive joint stiffness",
                expected: 6,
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
        let kp = match kp {
            JointStiffness::Diagonal(d) => {
                let k: [f64; 6] = std::array::from_fn(|i| d[i]);
                let inv = k.map(|x| 1.0 / x);
                if !inv.iter().all(|x| x.is_finite()) {
                    // A subnormal stiffness passes `validate` but has no finite compliance.
                    return Err(IsotropyError::NonFinite {
                        what: "joint compliance 1/k_p",
                    });
                }
                Kp6::Diagonal {
                    k,
                    sqrt_k: k.map(f64::sqrt),
                    sqrt_inv: inv.map(f64::sqrt),
                }
            }
            JointStiffness::Full(m) => {
                let k = Matrix6::from_fn(|r, c| m[(r, c)]);
                let inv = k
                    .cholesky()
                    .map(|c| c.inverse())
                    .filter(|inv| inv.iter().all(|x| x.is_finite()))
                    .ok_or(IsotropyError::NotPositiveDefinite {
                        what: "joint stiffness",
                    })?;
                Kp6::Full { k, inv }
            }
        };
        let local_stiffness = if target.kind == IsotropyKind::Local {
            // Validates c_d and c_r exactly as the general path does (the local target is point-independent).
            let t = resolve_target(target, Point3::origin(), params)?;
            let k = t.stiffness.matrix;
            let d: [f64; 6] = std::array::from_fn(|i| k[(i, i)]);
            Some((d, d.map(f64::sqrt)))
        } else {
            None
        };
        let finite_bounds = match (&kp, &local_stiffness) {
            (Kp6::Diagonal { k, .. }, Some((d, _))) => {
                let max = |v: &[f64; 6]| v.iter().fold(0.0f64, |m, &x| m.max(x));
                Some(FiniteBounds {
                    max_inv_k: max(&k.map(|x| 1.0 / x)),
                    max_k: max(k),
                    max_d: max(d),
                })
            }
            _ => None,
        };
        Ok(Self {
            arm: arm.clone(),
            kp,
            target: *target,
            local_stiffness,
            finite_bounds,
            arrangement,
            params: *params,
        })
    }

    /// The arrangement this synthesizer was built for.
    ///
    /// ```
    /// # use isocomp::fast::Synthesizer6;
    /// # use isocomp::mapping::JointStiffness;
    /// # use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// # let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.1; 6], &[0.5; 6]).unwrap();
    /// # let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// let f = Synthesizer6::new(&arm, &kp, &Target::local(1e-3, 1e-3), Arrangement::Serial,
    ///                           &SynthesisParams::default()).unwrap();
    /// assert_eq!(f.arrangement(), Arrangement::Serial);
    /// ```
    pub fn arrangement(&self) -> Arrangement {
        self.arrangement
    }

    /// Synthesise at posture `q` (6 joint coordinates). No heap allocation.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] / [`IsotropyError::NonFinite`] for `q`;
    /// [`IsotropyError::SingularPosture`] when `cond(J) > max_cond`; the errors of [`resolve_target`] for the
    /// screw kinds; serial: [`IsotropyError::Singular`] when `cond(C_c) > max_cc_cond`;
    /// [`IsotropyError::NonFinite`] when a finite input overflows.
    pub fn synthesize(&self, q: &[f64]) -> Result<Synthesis6, IsotropyError> {
        self.run_on_widest_target(q, false)
    }

    /// [`Synthesizer6::run`] compiled for AVX2 where the CPU has it: the same bits on every CPU (see
    /// [`screw_core::lanes::on_widest_target`]), about 15% fewer instructions and 10% less time here.
    #[inline]
    fn run_on_widest_target(&self, q: &[f64], lean: bool) -> Result<Synthesis6, IsotropyError> {
        struct Run<'a>(&'a Synthesizer6, &'a [f64], bool);
        impl screw_core::lanes::TargetKernel for Run<'_> {
            type Output = Result<Synthesis6, IsotropyError>;
            #[inline(always)]
            fn run(self) -> Self::Output {
                self.0.run(self.1, self.2)
            }
        }
        screw_core::lanes::on_widest_target(Run(self, q, lean))
    }

    /// [`Synthesizer6::synthesize`]; with `lean` (parallel arrangement only) `C_p`, `K_p` and `K_c` are not
    /// formed (left zero): `k_c = Jᵀ K_target J − k_p` and the refusal test need only `J` and `J⁻¹`. `J`, `k_c`,
    /// `cond_frobenius` and the refusals are identical either way.
    #[inline(always)]
    fn run(&self, q: &[f64], lean: bool) -> Result<Synthesis6, IsotropyError> {
        let zero = [[0.0f64; 6]; 6];
        let mut j = Matrix6::zeros();
        let tip = self.arm.jacobian_into(q, &self.target.tool_point, &mut j)?;
        let point = tip * self.target.tool_point;
        let j_rows = rows_of(&j);
        // X = J⁻¹ by one LU; K_p = Xᵀ k_p X.
        let (x, pivots_ok) = inv6(&j_rows);
        let (fro2_j, fro2_x) = (frobenius2(&j_rows), frobenius2(&x));
        let cond_frobenius = if pivots_ok {
            (fro2_j * fro2_x).sqrt()
        } else {
            f64::INFINITY
        };
        // Lean only where the skipped C_p, K_p, K_c are provably finite: then the full path would refuse nothing
        // more, and the refusals are the same either way.
        let lean = lean
            && self.arrangement == Arrangement::Parallel
            && self
                .finite_bounds
                .is_some_and(|b| b.guarantee_cp(fro2_j) && b.guarantee_kp_kc(fro2_x));
        // C_p = J k_p⁻¹ Jᵀ = Σ_i (J_i / √k_i)(J_i / √k_i)ᵀ over the columns J_i: symmetric by construction.
        let c_p = match &self.kp {
            _ if lean => zero,
            Kp6::Diagonal { sqrt_inv, .. } => sum_outer_one(&transpose(&j_rows), sqrt_inv),
            Kp6::Full { inv, .. } => {
                let c = j * inv * j.transpose();
                rows_of(&((c + c.transpose()) * 0.5))
            }
        };
        let cond_ok = decide(cond_frobenius, self.params.max_cond, || {
            exact_jacobian_cond(&j)
        })
        .map_err(|cond| IsotropyError::SingularPosture {
            cond,
            max_cond: self.params.max_cond,
        })?;
        // `decide` accepted, so cond₂(J) ≤ max_cond < ∞ and the LU found every pivot non-zero.
        if !pivots_ok {
            return Err(IsotropyError::SingularPosture {
                cond: cond_ok,
                max_cond: self.params.max_cond,
            });
        }
        // K_p = Xᵀ k_p X = Σ_i (√k_i X_i)ᵀ(√k_i X_i) over the rows X_i: symmetric by construction.
        let k_p = match &self.kp {
            _ if lean => zero,
            Kp6::Diagonal { sqrt_k, .. } => sum_outer_one(&x, sqrt_k),
            Kp6::Full { k, .. } => {
                let x = from_rows(&x);
                let m = x.tr_mul(&(k * x));
                rows_of(&((m + m.transpose()) * 0.5))
            }
        };
        let (k_c, c_c, kc_joint) = match self.arrangement {
            Arrangement::Parallel => {
                // k_c = Jᵀ K_target J − k_p (Jᵀ K_p J = k_p for n = 6), see the module docs.
                let (k_target, jt_kt_j) = match self.local_stiffness {
                    Some((d, sqrt_d)) => (
                        Matrix6::from_diagonal(&d.into()),
                        // Jᵀ diag(d) J = Σ_r (√d_r J^r)ᵀ(√d_r J^r) over the rows J^r.
                        sum_outer_one(&j_rows, &sqrt_d),
                    ),
                    None => {
                        let kt = resolve_target(&self.target, point, &self.params)?
                            .stiffness
                            .matrix;
                        // The screw kinds' target need not be symmetric: the dense product.
                        (kt, rows_of(&j.tr_mul(&(kt * j))))
                    }
                };
                let kc_joint = match &self.kp {
                    Kp6::Diagonal { k, .. } => minus_diagonal(jt_kt_j, k),
                    Kp6::Full { k, .. } => rows_of(&(from_rows(&jt_kt_j) - k)),
                };
                let k_c = match self.local_stiffness {
                    _ if lean => zero,
                    Some((d, _)) => diagonal_minus(&d, &k_p),
                    None => rows_of(&(k_target - from_rows(&k_p))),
                };
                (k_c, None, kc_joint)
            }
            Arrangement::Serial => {
                let c_c = match self.local_stiffness {
                    Some((d, _)) => diagonal_minus(&d.map(|x| 1.0 / x), &c_p),
                    None => rows_of(
                        &(resolve_target(&self.target, point, &self.params)?
                            .compliance
                            .matrix
                            - from_rows(&c_p)),
                    ),
                };
                let (k_c, cc_pivots_ok) = inv6(&c_c);
                let cc_cond_f = if cc_pivots_ok {
                    (frobenius2(&c_c) * frobenius2(&k_c)).sqrt()
                } else {
                    f64::INFINITY
                };
                let singular = |cond| IsotropyError::Singular {
                    what: "C_c = C_target - C_p",
                    cond,
                };
                let cc_ok = decide(cc_cond_f, self.params.max_cc_cond, || {
                    crate::mapping::cond6(&from_rows(&c_c))
                })
                .map_err(singular)?;
                if !cc_pivots_ok {
                    return Err(singular(cc_ok));
                }
                let kc_joint = match self.local_stiffness {
                    // C_c = diag − C_p is symmetric, so is its inverse: the symmetric product.
                    Some(_) => jt_m_j(&j_rows, &k_c),
                    None => {
                        let k = from_rows(&k_c);
                        rows_of(&j.tr_mul(&(k * j)))
                    }
                };
                (k_c, Some(Compliance::new(from_rows(&c_c), point)), kc_joint)
            }
        };
        if !all_finite(&[&k_p, &k_c, &kc_joint, &c_p]) {
            return Err(IsotropyError::NonFinite {
                what: "fast synthesis (overflow)",
            });
        }
        Ok(Synthesis6 {
            j,
            point,
            c_p: Compliance::new(from_rows(&c_p), point),
            k_p: Stiffness::new(from_rows(&k_p), point),
            k_c: Stiffness::new(from_rows(&k_c), point),
            c_c,
            kc_joint: from_rows(&kc_joint),
            cond_frobenius,
        })
    }

    /// [`Synthesizer6::synthesize`] for `N` postures (`qs` row-major `N × 6`), on the rayon pool, writing
    /// structure-of-arrays outputs: each output slice is either empty (not wanted, not written) or holds `N`
    /// entries; 6×6 matrices are stored row-major per posture (`out[36 i + 6 r + c]`, the memory of a C-order
    /// numpy `(N, 6, 6)` array). A refused posture gets NaN in every matrix output and its error in
    /// `status[i]`; an accepted one `Ok(cond_frobenius)`. Nothing is allocated per posture (one small vector
    /// of chunk handles per call). In the parallel arrangement, when none of `c_p`, `k_p`, `k_c` is wanted,
    /// those matrices are not formed at all (`k_c = Jᵀ K_target J − k_p` needs only `J` and, for the refusal
    /// test, `J⁻¹`); the results are the same bits.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] when `qs.len()` is not a multiple of 6, when `status` does not have
    /// `N` entries, or a non-empty output does not have `36 N`.
    ///
    /// ```
    /// use isocomp::fast::{BatchOutputs, Synthesizer6};
    /// use isocomp::mapping::JointStiffness;
    /// use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// use isocomp::IsotropyError;
    /// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    /// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    /// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    /// let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
    /// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
    /// let fast = Synthesizer6::new(&puma, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel,
    ///                              &SynthesisParams::default()).unwrap();
    /// let mut qs = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians).to_vec();
    /// qs.extend_from_slice(&[0.0; 6]); // q = 0: wrist singular
    /// let mut kc = vec![0.0; 2 * 36];
    /// let mut status = vec![Ok(0.0); 2];
    /// fast.synthesize_batch_into(&qs, BatchOutputs { kc_joint: &mut kc, ..BatchOutputs::default() },
    ///                            &mut status).unwrap();
    /// assert!((kc[3 * 6 + 3] + 163.36).abs() < 0.005);        // eq. 89, posture 0
    /// assert!(kc[36].is_nan());
    /// assert!(matches!(status[1], Err(IsotropyError::SingularPosture { .. })));
    /// ```
    pub fn synthesize_batch_into(
        &self,
        qs: &[f64],
        out: BatchOutputs<'_>,
        status: &mut [Result<f64, IsotropyError>],
    ) -> Result<(), IsotropyError> {
        self.batch(qs, out, status, LaneChoice::Widest)
    }

    /// [`Synthesizer6::synthesize_batch_into`] on portable four-lane packs: every output and status is
    /// bit-for-bit that of [`Synthesizer6::synthesize`] for the posture, on every CPU (no fused multiply-adds;
    /// about a third slower where the CPU has FMA). For results that must not depend on the machine.
    ///
    /// # Errors
    /// As [`Synthesizer6::synthesize_batch_into`].
    ///
    /// ```
    /// use isocomp::fast::{BatchOutputs, Synthesizer6};
    /// use isocomp::mapping::JointStiffness;
    /// use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
    /// let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.3, 0.2, 0.1, 0.05, 0.0, 0.1],
    ///     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.0]).unwrap();
    /// let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// let f = Synthesizer6::new(&arm, &kp, &Target::local(1e-2, 1e-2), Arrangement::Serial,
    ///     &SynthesisParams { max_cond: 1e9, ..Default::default() }).unwrap();
    /// let qs: Vec<f64> = (0..30).map(|i| (i as f64 * 0.37).sin()).collect();
    /// let (mut kc, mut status) = (vec![0.0; 5 * 36], vec![Ok(0.0); 5]);
    /// f.synthesize_batch_into_reproducible(&qs, BatchOutputs { kc_joint: &mut kc, ..Default::default() },
    ///     &mut status).unwrap();
    /// for i in 0..5 {
    ///     let s = f.synthesize(&qs[6 * i..6 * i + 6]).unwrap();
    ///     assert_eq!(status[i], Ok(s.cond_frobenius));
    ///     assert_eq!(&kc[36 * i..36 * i + 36], s.kc_joint.transpose().as_slice());
    /// }
    /// ```
    pub fn synthesize_batch_into_reproducible(
        &self,
        qs: &[f64],
        out: BatchOutputs<'_>,
        status: &mut [Result<f64, IsotropyError>],
    ) -> Result<(), IsotropyError> {
        self.batch(qs, out, status, LaneChoice::Portable)
    }

    /// The batch on the chosen lanes (see [`Synthesizer6::synthesize_batch_into`]).
    fn batch(
        &self,
        qs: &[f64],
        out: BatchOutputs<'_>,
        status: &mut [Result<f64, IsotropyError>],
        lanes: LaneChoice,
    ) -> Result<(), IsotropyError> {
        if qs.len() % 6 != 0 {
            return Err(IsotropyError::DimensionMismatch {
                what: "postures (N x 6, row-major)",
                expected: qs.len().div_ceil(6) * 6,
                found: qs.len(),
            });
        }
        let count = qs.len() / 6;
        if status.len() != count {
            return Err(IsotropyError::DimensionMismatch {
                what: "batch status (N)",
                expected: count,
                found: status.len(),
            });
        }
        let BatchOutputs {
            jacobian,
            c_p,
            k_p,
            k_c,
            kc_joint,
        } = out;
        let outputs: [(&'static str, &mut [f64]); 5] = [
            ("batch output J (36 N)", jacobian),
            ("batch output C_p (36 N)", c_p),
            ("batch output K_p (36 N)", k_p),
            ("batch output K_c (36 N)", k_c),
            ("batch output k_c (36 N)", kc_joint),
        ];
        for (what, o) in &outputs {
            if !o.is_empty() && o.len() != 36 * count {
                return Err(IsotropyError::DimensionMismatch {
                    what,
                    expected: 36 * count,
                    found: o.len(),
                });
            }
        }
        if count == 0 {
            return Ok(());
        }
        // Chunks of postures per rayon task: large enough that scheduling costs nothing per posture, small
        // enough that both cores get work for a few thousand postures.
        let chunks = count.div_ceil(BATCH_CHUNK);
        // Only J and k_c wanted: the parallel arrangement skips C_p, K_p and K_c (same J, k_c and refusals).
        let lean = outputs[1..4].iter().all(|(_, o)| o.is_empty());
        let mut per_output: [Vec<Option<&mut [f64]>>; 5] = outputs.map(|(_, o)| {
            if o.is_empty() {
                (0..chunks).map(|_| None).collect()
            } else {
                o.chunks_mut(36 * BATCH_CHUNK).map(Some).collect()
            }
        });
        let [o_j, o_cp, o_kp, o_kc, o_kcj] = &mut per_output;
        qs.par_chunks(6 * BATCH_CHUNK)
            .zip(status.par_chunks_mut(BATCH_CHUNK))
            .zip(o_j.par_iter_mut())
            .zip(o_cp.par_iter_mut())
            .zip(o_kp.par_iter_mut())
            .zip(o_kc.par_iter_mut())
            .zip(o_kcj.par_iter_mut())
            .for_each(|((((((q, st), oj), ocp), okp), okc), okcj)| {
                batch::Chunk {
                    synth: self,
                    q,
                    status: st,
                    outputs: [oj, ocp, okp, okc, okcj],
                    lean,
                }
                .run(lanes);
            });
        Ok(())
    }
}

/// Bounds that prove matrices finite without forming them (diagonal `k_p`, local target `diag(d)`):
///
/// ```text
/// |C_p|_ab ≤ Σ_i |J_ai| |J_bi| / k_i ≤ ‖J‖_F² max 1/k
/// |K_p|_ab ≤ ‖X‖_F² max k,   |K_c|_ab = |d_a δ_ab − (K_p)_ab| ≤ ‖X‖_F² max k + max d
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
struct FiniteBounds {
    max_inv_k: f64,
    max_k: f64,
    max_d: f64,
}

/// Entries bounded by this are finite with room for the sums that form them.
const FINITE_BOUND: f64 = 1e300;

impl FiniteBounds {
    /// Whether `C_p` is finite, from `‖J‖_F²` (false for NaN).
    #[inline(always)]
    fn guarantee_cp<L: Lanes>(&self, fro2_j: L) -> L::Mask {
        (fro2_j * L::splat(self.max_inv_k)).le(L::splat(FINITE_BOUND))
    }

    /// Whether `K_p` and `K_c` are finite, from `‖X‖_F²` (false for NaN).
    #[inline(always)]
    fn guarantee_kp_kc<L: Lanes>(&self, fro2_x: L) -> L::Mask {
        fro2_x
            .mul_add(L::splat(self.max_k), L::splat(self.max_d))
            .le(L::splat(FINITE_BOUND))
    }
}

/// The rows of `m`.
#[inline(always)]
fn rows_of(m: &Matrix6<f64>) -> Rows<f64> {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// The matrix with rows `r`.
#[inline(always)]
fn from_rows(r: &Rows<f64>) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| r[i][j])
}

/// Postures per rayon task in [`Synthesizer6::synthesize_batch_into`].
const BATCH_CHUNK: usize = 256;

/// The output buffers of [`Synthesizer6::synthesize_batch_into`]: each is empty (skipped) or `36 N` long,
/// row-major 6×6 per posture.
///
/// ```
/// use isocomp::fast::BatchOutputs;
/// let mut kc = vec![0.0; 36];
/// let out = BatchOutputs { kc_joint: &mut kc, ..BatchOutputs::default() };
/// assert!(out.k_p.is_empty() && out.kc_joint.len() == 36);
/// ```
#[derive(Debug, Default)]
pub struct BatchOutputs<'a> {
    /// The Jacobians `J`.
    pub jacobian: &'a mut [f64],
    /// The passive compliances `C_p`.
    pub c_p: &'a mut [f64],
    /// The passive stiffnesses `K_p`.
    pub k_p: &'a mut [f64],
    /// The Cartesian control stiffnesses `K_c`.
    pub k_c: &'a mut [f64],
    /// The joint control stiffnesses `k_c`.
    pub kc_joint: &'a mut [f64],
}

/// Write `m()` row-major into posture `i`'s slot of a chunk (skipped, and `m` not evaluated, when the output
/// is not wanted).
#[inline(always)]
fn put(chunk: &mut Option<&mut [f64]>, i: usize, m: impl FnOnce() -> Matrix6<f64>) {
    if let Some(c) = chunk {
        // The chunk holds 36 entries per posture of its chunk of `qs` (checked lengths, same chunking).
        if let Some(slot) = c.get_mut(36 * i..36 * i + 36) {
            slot.copy_from_slice(m().transpose().as_slice());
        }
    }
}

/// Decide `cond ≤ max` from the Frobenius bound `cond_F` (`cond ≤ cond_F ≤ 6 cond`) and, only when the bound
/// cannot decide, the exact value. `Ok(bound or exact)` when accepted, `Err(exact)` when refused.
///
/// The margin `1e-6` keeps the cheap acceptance valid despite the rounding of `cond_F` itself (relative
/// `O(ε cond)`, below `1e-8` for every `cond` this test can accept up to `1e7`).
#[inline(always)]
fn decide(cond_f: f64, max: f64, exact: impl FnOnce() -> f64) -> Result<f64, f64> {
    if cond_f.is_finite() && cond_f * (1.0 + 1e-6) <= max {
        return Ok(cond_f);
    }
    let cond = exact();
    if cond.is_nan() || cond > max {
        Err(cond)
    } else {
        Ok(cond)
    }
}

/// [`crate::mapping::jacobian_cond`] for a fixed-size `J` (same Gram matrix, same eigen-solver, same
/// rank-deficiency threshold), without the `Matrix6xX` it takes.
fn exact_jacobian_cond(j: &Matrix6<f64>) -> f64 {
    if !j.iter().all(|x| x.is_finite()) {
        return f64::INFINITY;
    }
    let mut gram = Matrix6::zeros();
    for col in j.column_iter() {
        gram.ger(1.0, &col, &col, 1.0);
    }
    let ev = SymmetricEigen::new(gram).eigenvalues;
    let (min, max) = (ev.min(), ev.max());
    if min.is_nan() || min <= f64::EPSILON * max {
        f64::INFINITY
    } else {
        (max / min).sqrt()
    }
}
