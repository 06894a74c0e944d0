//! Fixed-size fast path of the synthesis for 7-DoF arms (Franka Panda, KUKA iiwa, Kinova Gen3, xArm7): the
//! general path's formulas ([`crate::synthesis`], redundant arms) on stack matrices (`SMatrix<f64, 6, 7>`,
//! `Matrix6`, `SMatrix<f64, 7, 7>`), nothing allocated per posture, and a batch on the rayon pool: four-lane
//! SIMD packs of postures ([`super::batch7`]) for diagonal `k_p`, the local target, the parallel arrangement
//! and no self-motion stiffness, the single call per posture otherwise.
//!
//! Per posture (Verotti et al. 2016 §10, `n = 7`; `n̂` the unit null vector of `J`):
//!
//! ```text
//! J, C_p = J k_p⁻¹ Jᵀ (eq. 5), K_p = C_p⁻¹ = L⁻ᵀ L⁻¹ (Cholesky C_p = L Lᵀ)       (eq. 51)
//! cond(J) ≤ sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p))         (refusal test; exact cond(J) only when it cannot decide)
//! parallel:  K_c = K_target − K_p,  k_c = Jᵀ K_c J                                  (eq. 56–70)
//! serial:    C_c = C_target − C_p,  K_c = C_c⁻¹,  k_c = Jᵀ K_c J                     (eq. 71–84)
//! parallel, with a requested self-motion stiffness k_n* (see synthesis::NullspaceStiffness):
//!   n̂ = the normalised column of largest diagonal entry of the projector I − k_p⁻¹ Jᵀ K_p J, refined once
//!   k_c += (1/k_n* − 1/s) u uᵀ + (k_n* − s) n̂ n̂ᵀ,  s = n̂ᵀ k_p n̂,  u = k_p n̂ − s n̂
//! ```
//!
//! Only what the result holds is computed per posture: the serial arrangement's joint control compliance
//! (with its self-motion term) and the self-motion stiffness that results are [`crate::synthesis::Synthesis::realise`]
//! and [`crate::synthesis::Synthesis::report`], on demand. With a diagonal `k_p` the products by `k_p⁻¹` are
//! column scalings; with the local kind's diagonal `K_target` the parallel `K_c J = K_target J − K_p J` reuses
//! `K_p J`, and the symmetric products (`C_p`, and `k_c` of the local kind) are formed as upper triangles.
//!
//! The results are the general path's to rounding (the agreement tests check every output), and so are the
//! refusals (same thresholds; near them the exact condition numbers are computed the same way). The front door
//! [`crate::synthesis::Synthesizer`] runs this engine for 7 joints.

use super::batch7::PackConfig7;
use super::decide;
use crate::mapping::{cond6, spd_cond_sqrt, JointStiffness};
use crate::synthesis::{
    resolve_target, Arrangement, IsotropyKind, NullspaceStiffness, ResolvedTarget, SynthesisParams,
    Target,
};
use crate::IsotropyError;
use nalgebra::{Matrix6, Point3, SMatrix, SVector, Vector6};
use screw_core::{Compliance, SerialChain, Stiffness};

/// The 6×7 Jacobian.
pub(crate) type Matrix6x7 = SMatrix<f64, 6, 7>;
/// A 7×7 joint-space matrix.
pub(crate) type Matrix7 = SMatrix<f64, 7, 7>;
/// A joint-space vector of a 7-DoF arm.
pub(crate) type Vector7 = SVector<f64, 7>;

/// Everything the 7-joint engine computes for one posture, at the tool point `P` (base coordinates);
/// Cartesian matrices linear-first. All fixed-size: the value lives on the stack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Synthesis7 {
    /// The 6×7 Jacobian at `P`.
    pub j: Matrix6x7,
    /// `P` in base coordinates.
    pub point: Point3<f64>,
    /// The target resolved at `P`.
    pub target: ResolvedTarget,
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
    /// An upper bound of `cond(J)`, `sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p))`, or the exact value when the bound could
    /// not decide the refusal.
    pub cond_bound: f64,
}

/// The passive joint stiffness of a 7-DoF arm, a target, the synthesis parameters and the self-motion
/// stiffness request, validated once; then [`Engine7::run`] per posture (no heap allocation).
#[derive(Debug, Clone)]
pub(crate) struct Engine7 {
    kp: Matrix7,
    kp_inv: Matrix7,
    /// The diagonal of `k_p⁻¹` when `k_p` is diagonal (products by it are column scalings).
    kp_inv_diag: Option<Vector7>,
    /// The diagonal of the local kind's `K_target` (diagonal, independent of `P`).
    kt_diag: Option<Vector6<f64>>,
    /// `cond₂(k_p)`, for the refusal bound.
    kp_cond: f64,
    target: Target,
    /// `(K_target, C_target)` of the local kind (independent of `P`).
    local: Option<ResolvedTarget>,
    arrangement: Arrangement,
    params: SynthesisParams,
    nullspace: Option<f64>,
}

impl Engine7 {
    /// Validate the inputs once: a 7-joint arm, a valid `k_p` of size 7, finite positive thresholds, a finite
    /// tool point, for the local kind valid `c_d`, `c_r`, and the self-motion stiffness request.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] for an arm of other than 7 joints or a `k_p` of another size; the
    /// errors of [`JointStiffness::validate`] and [`NullspaceStiffness::resolve`];
    /// [`IsotropyError::NonPositive`] for `max_cond`, `max_cc_cond`; [`IsotropyError::NonFinite`] for the tool
    /// point; for the local kind the errors of [`resolve_target`].
    pub(crate) fn new(
        kp: &JointStiffness,
        target: &Target,
        arrangement: Arrangement,
        params: &SynthesisParams,
    ) -> Result<Self, IsotropyError> {
        let nullspace: Option<&NullspaceStiffness> = params.nullspace_stiffness.as_ref();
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
            Some(resolve_target(target, Point3::origin(), params)?)
        } else {
            None
        };
        let kp_inv_diag = match kp {
            JointStiffness::Diagonal(_) => Some(kp_inv.diagonal()),
            JointStiffness::Full(_) => None,
        };
        let kt_diag = local.and_then(|t| {
            let m = t.stiffness.matrix;
            let diagonal = (0..6).all(|r| (0..6).all(|c| r == c || m[(r, c)] == 0.0));
            diagonal.then(|| m.diagonal())
        });
        Ok(Self {
            kp: k,
            kp_inv,
            kp_inv_diag,
            kt_diag,
            kp_cond,
            target: *target,
            local,
            arrangement,
            params: params.clone(),
            nullspace: nullspace.map(|m| m[(0, 0)]),
        })
    }

    /// The pack kernel's constants ([`super::batch7`]), or `None` when the configuration needs the scalar path
    /// (full `k_p`, a target that depends on the tool point, the serial arrangement, a self-motion stiffness
    /// request).
    pub(super) fn pack_config(&self) -> Option<PackConfig7> {
        match (
            &self.kp_inv_diag,
            &self.kt_diag,
            self.arrangement,
            self.nullspace,
        ) {
            (Some(kp_inv), Some(d), Arrangement::Parallel, None) => Some(PackConfig7 {
                kp_inv: core::array::from_fn(|i| kp_inv[i]),
                d: core::array::from_fn(|i| d[i]),
                kp_cond: self.kp_cond,
                max_cond: self.params.max_cond,
                tool_point: self.target.tool_point,
            }),
            _ => None,
        }
    }

    /// Synthesise at posture `q` (7 joint coordinates). No heap allocation.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] / [`IsotropyError::NonFinite`] for `q`;
    /// [`IsotropyError::SingularPosture`] when `cond(J) > max_cond`; the errors of [`resolve_target`] for the
    /// screw kinds; serial: [`IsotropyError::Singular`] when `cond(C_c) > max_cc_cond`;
    /// [`IsotropyError::NonFinite`] when a finite input overflows.
    #[inline]
    pub(crate) fn run(&self, arm: &SerialChain, q: &[f64]) -> Result<Synthesis7, IsotropyError> {
        let mut j = Matrix6x7::zeros();
        let tip = arm.jacobian_into(q, &self.target.tool_point, &mut j)?;
        self.run_jacobian(j, tip * self.target.tool_point)
    }

    /// The synthesis from the Jacobian `j` at `point`. No heap allocation.
    ///
    /// # Errors
    /// As [`Engine7::run`], but for `q`.
    #[inline]
    pub(crate) fn run_jacobian(
        &self,
        j: Matrix6x7,
        point: Point3<f64>,
    ) -> Result<Synthesis7, IsotropyError> {
        // C_p = J k_p⁻¹ Jᵀ, symmetric by construction (symmetrised as the general path does).
        let jk = match &self.kp_inv_diag {
            Some(d) => Matrix6x7::from_fn(|r, c| j[(r, c)] * d[c]),
            None => j * self.kp_inv,
        };
        let c_p = symmetric_mul_tr(&jk, &j);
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
        let k_p = chol.map(|c| spd_inverse6(c.l_dirty()));
        let bound = k_p.map_or(f64::INFINITY, |k| {
            (c_p.norm() * k.norm() * self.kp_cond).sqrt()
        });
        let max_cond = self.params.max_cond;
        let cond = decide(bound, max_cond, exact_cond)
            .map_err(|cond| IsotropyError::SingularPosture { cond, max_cond })?;
        let Some(k_p) = k_p else {
            return Err(IsotropyError::SingularPosture { cond, max_cond });
        };
        let target = match &self.local {
            Some(t) => ResolvedTarget {
                stiffness: Stiffness::new(t.stiffness.matrix, point),
                compliance: Compliance::new(t.compliance.matrix, point),
                ..*t
            },
            None => resolve_target(&self.target, point, &self.params)?,
        };
        let (k_target, c_target) = (target.stiffness.matrix, target.compliance.matrix);
        let (k_c, c_c, kc_joint) = match self.arrangement {
            Arrangement::Parallel => {
                let k_c = k_target - k_p;
                // K_c J = K_target J − K_p J; K_p J is the null vector's too.
                let kp_j = k_p * j;
                let kc_j = match &self.kt_diag {
                    Some(t) => Matrix6x7::from_fn(|r, c| t[r] * j[(r, c)] - kp_j[(r, c)]),
                    None => k_target * j - kp_j,
                };
                // Symmetric for the local kind; a screw kind's K_target may have a skew part.
                let mut kc_joint = match &self.kt_diag {
                    Some(_) => symmetric_tr_mul(&j, &kc_j),
                    None => j.tr_mul(&kc_j),
                };
                if let Some(kn) = self.nullspace {
                    let null = null_vector(&j, &jk, &k_p, &kp_j);
                    let kp_null = match &self.kp_inv_diag {
                        Some(_) => null.component_mul(&self.kp.diagonal()),
                        None => self.kp * null,
                    };
                    let s = null.dot(&kp_null);
                    let u = kp_null - null * s;
                    let (a, b) = (1.0 / kn - 1.0 / s, kn - s);
                    kc_joint += Matrix7::from_fn(|r, c| a * u[r] * u[c] + b * null[r] * null[c]);
                }
                (k_c, None, kc_joint)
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
                let kc_j = k_c * j;
                let kc_joint = match &self.kt_diag {
                    Some(_) => symmetric_tr_mul(&j, &kc_j),
                    None => j.tr_mul(&kc_j),
                };
                (k_c, Some(c_c), kc_joint)
            }
        };
        let finite = [k_p.as_slice(), k_c.as_slice(), kc_joint.as_slice()]
            .iter()
            .all(|m| m.iter().all(|x| x.is_finite()));
        if !finite {
            return Err(IsotropyError::NonFinite {
                what: "fast synthesis (overflow)",
            });
        }
        Ok(Synthesis7 {
            j,
            point,
            target,
            c_p: Compliance::new(c_p, point),
            k_p: Stiffness::new(k_p, point),
            k_c: Stiffness::new(k_c, point),
            c_c: c_c.map(|m| Compliance::new(m, point)),
            kc_joint,
            cond_bound: cond,
        })
    }
}

/// The unit null vector of a rank-6 `J` (6×7), from the oblique projector on the null space whose factors
/// the synthesis already has: `P = I − k_p⁻¹ Jᵀ K_p J = n̂ (k_p n̂)ᵀ / (n̂ᵀ k_p n̂)` (joint `k_p`, Cartesian
/// `K_p = C_p⁻¹`, `jk = J k_p⁻¹`). `P` has rank one and trace one, so its column of largest diagonal entry
/// (`≥ 1/7`) is a well-scaled multiple of `n̂`; one more application of `P` removes the rounding left in the
/// range of `k_p⁻¹ Jᵀ`. Cheaper than a Householder QR of `Jᵀ` with its full `Q`; the sign is that of `P`'s
/// column (every quantity here is invariant under it).
#[inline]
fn null_vector(j: &Matrix6x7, jk: &Matrix6x7, k_p: &Matrix6<f64>, m: &Matrix6x7) -> Vector7 {
    // m = K_p J (6×7): P = I − jkᵀ M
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

/// `a bᵀ` (`N × N`) for a product known to be symmetric (`C_p = (J k_p⁻¹) Jᵀ`): the upper triangle as sums of
/// outer products of columns, mirrored, so the result is exactly symmetric (half the multiplications).
#[inline]
fn symmetric_mul_tr<const N: usize, const K: usize>(
    a: &SMatrix<f64, N, K>,
    b: &SMatrix<f64, N, K>,
) -> SMatrix<f64, N, N> {
    let mut out = SMatrix::<f64, N, N>::zeros();
    for k in 0..K {
        for c in 0..N {
            let bck = b[(c, k)];
            for r in 0..=c {
                out[(r, c)] += a[(r, k)] * bck;
            }
        }
    }
    mirror_upper(&mut out);
    out
}

/// `aᵀ b` (`N × N`) for a product known to be symmetric (`k_c = Jᵀ (K_c J)` with the symmetric `K_c` of the
/// local kind; a screw kind's `K_c` may have a skew-symmetric part, and takes the full product): the upper
/// triangle as dot products of columns, mirrored, so the result is exactly symmetric.
#[inline]
fn symmetric_tr_mul<const K: usize, const N: usize>(
    a: &SMatrix<f64, K, N>,
    b: &SMatrix<f64, K, N>,
) -> SMatrix<f64, N, N> {
    let mut out = SMatrix::<f64, N, N>::zeros();
    for c in 0..N {
        let bc = b.column(c);
        for r in 0..=c {
            out[(r, c)] = a.column(r).dot(&bc);
        }
    }
    mirror_upper(&mut out);
    out
}

/// Copy the strict upper triangle onto the lower one.
#[inline]
fn mirror_upper<const N: usize>(m: &mut SMatrix<f64, N, N>) {
    for c in 0..N {
        for r in 0..c {
            m[(c, r)] = m[(r, c)];
        }
    }
}

/// `C⁻¹` of a symmetric positive definite 6×6 `C = L Lᵀ` from its Cholesky factor (only the lower triangle of
/// `l` is read): `L⁻¹` by forward substitution, then `C⁻¹ = L⁻ᵀ L⁻¹`, whose entry `(r, c)`, `r ≤ c`, is
/// `Σ_{k ≥ c} (L⁻¹)_{kr} (L⁻¹)_{kc}`, as an upper triangle mirrored (exactly symmetric).
#[inline]
fn spd_inverse6(l: &Matrix6<f64>) -> Matrix6<f64> {
    let mut li = Matrix6::<f64>::zeros();
    for c in 0..6 {
        li[(c, c)] = 1.0 / l[(c, c)];
        for r in c + 1..6 {
            let mut s = 0.0;
            for k in c..r {
                s += l[(r, k)] * li[(k, c)];
            }
            li[(r, c)] = -s / l[(r, r)];
        }
    }
    let mut out = Matrix6::<f64>::zeros();
    for c in 0..6 {
        for r in 0..=c {
            let mut s = 0.0;
            for k in c..6 {
                s += li[(k, r)] * li[(k, c)];
            }
            out[(r, c)] = s;
        }
    }
    mirror_upper(&mut out);
    out
}
