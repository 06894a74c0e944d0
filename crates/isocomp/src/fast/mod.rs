//! The fixed-size engine of [`crate::synthesis`] for 6-joint arms: every matrix is a stack `Matrix6`, nothing
//! is allocated per posture, and the batch kernel ([`batch`]) runs packs of postures in SIMD lanes.
//!
//! Per posture (Verotti et al. 2016 §10, `n = 6`):
//!
//! ```text
//! J            = jacobian at the tool point P                          (screw_core, one FK pass)
//! C_p          = J k_p⁻¹ Jᵀ                                             (eq. 5; diagonal k_p: scaled columns)
//! X            = J⁻¹                                                    (one LU of J, partial pivoting)
//! K_p          = C_p⁻¹ = Xᵀ k_p X                                       (eq. 51, no inverse of C_p)
//! cond_F(J)    = ‖J‖_F ‖X‖_F,   cond₂(J) ≤ cond_F(J) ≤ 6 cond₂(J)        (refusal test, exact cond₂ only when
//!                                                                        the bound cannot decide)
//! parallel:  K_c = K_target − K_p,   k_c = Jᵀ K_target J − k_p                     (eq. 56–70, Jᵀ K_p J = k_p)
//! serial:    C_c = C_target − C_p,   K_c = C_c⁻¹ (LU),   k_c = Jᵀ K_c J            (eq. 71–84, 70)
//! ```
//!
//! # Why these formulas and not those of the n-joint route
//! * `K_p = J⁻ᵀ k_p J⁻¹` costs one LU of the 6×6 `J` (condition `κ = cond(J)`) instead of a Cholesky of `C_p`
//!   (condition `κ²`): its rounding error is `O(ε κ)`, not `O(ε κ²)`.
//! * In the parallel arrangement `Jᵀ K_p J = k_p` holds exactly for `n = 6`, so `k_c = Jᵀ K_target J − k_p`
//!   never forms the huge, cancelling product `Jᵀ (K_target − K_p) J`: near a singularity `K_p` grows like `κ²`
//!   and that route loses `ε κ⁴` relative to `k_c`, this one stays at `ε`-level of the target term.
//!   `docs/performance.md` has the measured errors against a 50-digit reference up to `cond(J) = 1e6`.
//!
//! The refusals are those of the n-joint route with the same [`SynthesisParams`]: `cond(J) > max_cond`
//! ([`IsotropyError::SingularPosture`]) and, in the serial arrangement, `cond(C_c) > max_cc_cond`
//! ([`IsotropyError::Singular`]); near the threshold the exact condition number is computed the same way.

use crate::mapping::JointStiffness;
use crate::synthesis::{
    resolve_target, Arrangement, IsotropyKind, ResolvedTarget, SynthesisParams, Target,
};
use crate::IsotropyError;
use nalgebra::{Matrix6, Point3, SymmetricEigen};
use screw_core::lanes::Lanes;
use screw_core::{Compliance, SerialChain, Stiffness};

pub(crate) mod batch;
pub(crate) mod batch7;
mod kernels;
mod seven;

pub(crate) use seven::{Engine7, Matrix6x7, Synthesis7};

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

/// What the engine computes for one posture, at the tool point `P` (base coordinates); Cartesian matrices
/// linear-first. All fixed-size: the value lives on the stack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Out6 {
    /// The 6×6 Jacobian at `P` (`[δp_P; δθ] = J δq`).
    pub j: Matrix6<f64>,
    /// `P` in base coordinates.
    pub point: Point3<f64>,
    /// The screw kinds' target resolved at `P` (`None` for the local kind: [`Engine6::target_at`]).
    pub screw_target: Option<ResolvedTarget>,
    /// Passive Cartesian compliance `C_p = J k_p⁻¹ Jᵀ`.
    pub c_p: Compliance,
    /// Passive Cartesian stiffness `K_p = C_p⁻¹ = J⁻ᵀ k_p J⁻¹`.
    pub k_p: Stiffness,
    /// Cartesian control stiffness `K_c` (parallel `K_target − K_p`, serial `C_c⁻¹`).
    pub k_c: Stiffness,
    /// Serial arrangement: the Cartesian control compliance `C_c = C_target − C_p`; `None` for parallel.
    pub c_c: Option<Compliance>,
    /// The joint control stiffness `k_c = Jᵀ K_c J` (eq. 70).
    pub kc_joint: Matrix6<f64>,
    /// `‖J‖_F ‖J⁻¹‖_F`, a bound of the 2-norm condition number: `cond₂(J) ≤ cond_F ≤ 6 cond₂(J)`.
    pub cond_frobenius: f64,
}

/// A passive joint stiffness of size 6, a target and the synthesis parameters, validated once; then
/// [`Engine6::run`] per posture (no heap allocation) and the batch kernel.
#[derive(Debug, Clone)]
pub(crate) struct Engine6 {
    kp: Kp6,
    target: Target,
    /// The local kind's target, resolved once (it does not depend on `P`).
    local_target: Option<ResolvedTarget>,
    /// `diag(1/c_d, 1/c_r)` per row, and its square roots, for the local kind.
    local_stiffness: Option<([f64; 6], [f64; 6])>,
    /// For diagonal `k_p` and the local kind: the bounds that prove unformed matrices finite.
    finite_bounds: Option<FiniteBounds>,
    arrangement: Arrangement,
    params: SynthesisParams,
}

impl Engine6 {
    /// Build the engine from inputs the caller has validated ([`crate::synthesis::Synthesizer::new`]: `k_p`
    /// valid and of size 6, thresholds positive, tool point finite): the scalings of `k_p` and, for the local
    /// kind, the target (whose errors are those of [`resolve_target`]).
    ///
    /// # Errors
    /// [`IsotropyError::NonFinite`] for a `k_p` without a finite inverse; [`IsotropyError::NotPositiveDefinite`]
    /// for a full `k_p` whose Cholesky factorisation fails; for the local kind the errors of [`resolve_target`].
    pub(crate) fn new(
        kp: &JointStiffness,
        target: &Target,
        arrangement: Arrangement,
        params: &SynthesisParams,
    ) -> Result<Self, IsotropyError> {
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
        let local_target = if target.kind == IsotropyKind::Local {
            // Validates c_d and c_r exactly as the n-joint route does (the local target is point-independent).
            Some(resolve_target(target, Point3::origin(), params)?)
        } else {
            None
        };
        let local_stiffness = local_target.map(|t| {
            let k = t.stiffness.matrix;
            let d: [f64; 6] = std::array::from_fn(|i| k[(i, i)]);
            (d, d.map(f64::sqrt))
        });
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
            kp,
            target: *target,
            local_target,
            local_stiffness,
            finite_bounds,
            arrangement,
            params: params.clone(),
        })
    }

    /// [`Engine6::run`] compiled for AVX2 where the CPU has it: the same bits on every CPU (see
    /// [`screw_core::lanes::on_widest_target`]), about 15% fewer instructions and 10% less time here.
    #[inline]
    pub(crate) fn run_on_widest_target(
        &self,
        arm: &SerialChain,
        q: &[f64],
        lean: bool,
    ) -> Result<Out6, IsotropyError> {
        struct Run<'a>(&'a Engine6, &'a SerialChain, &'a [f64], bool);
        impl screw_core::lanes::TargetKernel for Run<'_> {
            type Output = Result<Out6, IsotropyError>;
            #[inline(always)]
            fn run(self) -> Self::Output {
                self.0.run(self.1, self.2, self.3)
            }
        }
        screw_core::lanes::on_widest_target(Run(self, arm, q, lean))
    }

    /// [`Engine6::run_on_widest_target`] with its result handed to `then` inside the same compiled function,
    /// so that `then` can store the fields where they belong without first moving the 2 kB result around.
    #[inline]
    pub(crate) fn run_then_on_widest_target<R>(
        &self,
        arm: &SerialChain,
        q: &[f64],
        then: impl FnOnce(&Out6) -> Result<R, IsotropyError>,
    ) -> Result<R, IsotropyError> {
        struct Run<'a, F>(&'a Engine6, &'a SerialChain, &'a [f64], F);
        impl<R, F: FnOnce(&Out6) -> Result<R, IsotropyError>> screw_core::lanes::TargetKernel
            for Run<'_, F>
        {
            type Output = Result<R, IsotropyError>;
            #[inline(always)]
            fn run(self) -> Self::Output {
                let o = self.0.run(self.1, self.2, false)?;
                (self.3)(&o)
            }
        }
        screw_core::lanes::on_widest_target(Run(self, arm, q, then))
    }

    /// The target of a result at its point: the screw kinds' as resolved, the local one (resolved once) moved
    /// to `P`.
    pub(crate) fn target_at(&self, o: &Out6) -> Result<ResolvedTarget, IsotropyError> {
        match (o.screw_target, &self.local_target) {
            (Some(t), _) => Ok(t),
            (None, Some(t)) => Ok(ResolvedTarget {
                stiffness: Stiffness::new(t.stiffness.matrix, o.point),
                compliance: Compliance::new(t.compliance.matrix, o.point),
                ..*t
            }),
            // Not reachable (`new` sets one of them); the general resolution gives the same value.
            (None, None) => resolve_target(&self.target, o.point, &self.params),
        }
    }

    /// One posture of `arm` (6 joints, checked by the caller): FK and `J` at the tool point, then
    /// [`Engine6::run_jacobian`].
    #[inline(always)]
    fn run(&self, arm: &SerialChain, q: &[f64], lean: bool) -> Result<Out6, IsotropyError> {
        let mut j = Matrix6::zeros();
        let tip = arm.jacobian_into(q, &self.target.tool_point, &mut j)?;
        self.run_jacobian(j, tip * self.target.tool_point, lean)
    }

    /// The synthesis from the Jacobian `j` at the point `point` (base coordinates). With `lean` (parallel
    /// arrangement only) `C_p`, `K_p` and `K_c` are not formed (left zero): `k_c = Jᵀ K_target J − k_p` and the
    /// refusal test need only `J` and `J⁻¹`. `J`, `k_c`, `cond_frobenius` and the refusals are identical either
    /// way.
    #[inline(always)]
    pub(crate) fn run_jacobian(
        &self,
        j: Matrix6<f64>,
        point: Point3<f64>,
        lean: bool,
    ) -> Result<Out6, IsotropyError> {
        let zero = [[0.0f64; 6]; 6];
        if !point.coords.iter().all(|x| x.is_finite()) {
            return Err(IsotropyError::NonFinite { what: "tool point" });
        }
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
        // The screw kinds' target depends on P; the local one was resolved once ([`Engine6::target_at`]).
        // `screw` is `Some` exactly when `local_stiffness` is `None` (both set by `new`).
        let screw = match self.local_target {
            Some(_) => None,
            None => Some(resolve_target(&self.target, point, &self.params)?),
        };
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
                        let kt = screw.map_or_else(Matrix6::zeros, |t| t.stiffness.matrix);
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
                        &(screw.map_or_else(Matrix6::zeros, |t| t.compliance.matrix)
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
                what: "synthesis (overflow)",
            });
        }
        Ok(Out6 {
            j,
            point,
            screw_target: screw,
            c_p: Compliance::new(from_rows(&c_p), point),
            k_p: Stiffness::new(from_rows(&k_p), point),
            k_c: Stiffness::new(from_rows(&k_c), point),
            c_c,
            kc_joint: from_rows(&kc_joint),
            cond_frobenius,
        })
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

/// Write `m()` row-major into posture `i`'s slot of a chunk (skipped, and `m` not evaluated, when the output
/// is not wanted).
#[inline(always)]
pub(crate) fn put(chunk: &mut Option<&mut [f64]>, i: usize, m: impl FnOnce() -> Matrix6<f64>) {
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
pub(crate) fn exact_jacobian_cond(j: &Matrix6<f64>) -> f64 {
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
