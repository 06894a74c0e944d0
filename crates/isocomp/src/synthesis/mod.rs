//! Synthesis of the control stiffness that gives a serial arm an isotropic compliance (seed 000 §9–10).
//!
//! The algorithm of §10, for every kind ([`IsotropyKind`]) and both arrangements ([`Arrangement`]):
//!
//! ```text
//! 1. C_target, K_target from c_d, c_r (and the task wrench)           (resolve_target, eq. 20, 39–49)
//! 2. J at the tool point P, cond(J) ≤ max_cond (§10.1), C_p = J k_p⁻¹ Jᵀ (eq. 5)
//! parallel:  K_p = C_p⁻¹ = [[E, G], [Gᵀ, H]] (eq. 51–54), K_c = K_target − K_p      (eq. 56–67)
//! serial:    C_p = [[A, D], [Dᵀ, B]],                C_c = C_target − C_p, K_c = C_c⁻¹ (eq. 71–84)
//! 6. k_c = Jᵀ K_c J                                                                   (eq. 70)
//! ```
//!
//! The paper writes `K_c` through the spectral decompositions `E = U_E Σ_E U_Eᵀ` (eq. 55–58; serial eq. 71–74);
//! with `Γ_E = U_Eᵀ T U_E` the block `ΔE = U_E (Γ_E − Σ_E) U_Eᵀ = T − E`, so the eigenvectors cancel and the
//! direct subtraction is used here (the test suite implements the spectral route and checks that they agree).
//!
//! # Realisation in joint space, and redundant arms (n > 6)
//! The compliance the arm actually shows with the joint control `k_c` is computed back from joint space and
//! reported ([`Synthesis::c`], [`Report::target_residual`]):
//!
//! * **Parallel**: the joints carry `k_p + k_c`, and `C = J (k_p + Jᵀ K_c J)⁻¹ Jᵀ`. By the Woodbury identity
//!   (push-through form `J (k_p + Jᵀ K_c J)⁻¹ Jᵀ = (C_p⁻¹ + K_c)⁻¹`) this is `(K_p + K_c)⁻¹ = C_target` for every
//!   `n ≥ 6`, so the parallel arrangement is exact for redundant arms too. What does *not* hold for `n > 6`
//!   is `Jᵀ (K_p + K_c) J = k_p + k_c`: `Jᵀ K_p J ≠ k_p`, because `K_p = C_p⁻¹` has lost the self-motion
//!   directions; `k_c` is of rank 6 and acts only in the row space of `J`.
//! * **Serial**: the joints carry `k_p` in series with the control, total joint compliance `k_p⁻¹ + c_c,joint`.
//!   For `n = 6`, `c_c,joint = k_c⁻¹` and `C = C_p + J k_c⁻¹ Jᵀ = C_p + C_c = C_target`. For `n > 6` the joint
//!   stiffness `k_c = Jᵀ K_c J` of eq. 70 is singular (rank 6): it is still returned, but the series
//!   arrangement is realised by the joint control *compliance* `c_c,joint = J_w⁺ C_c J_w⁺ᵀ` with the
//!   `k_p`-weighted pseudo-inverse `J_w⁺ = k_p⁻¹ Jᵀ K_p = k_p⁻¹ Jᵀ (J k_p⁻¹ Jᵀ)⁻¹`: it gives
//!   `J c_c,joint Jᵀ = C_c` exactly, and it is the solution of least `‖k_p^½ c_c,joint k_p^½‖_F`.
//!   The choice matters: the total joint compliance is then
//!   `k_p^-½ (I − Π) k_p^-½ + J_w⁺ C_target J_w⁺ᵀ` (`Π` the orthogonal projector on the range of
//!   `k_p^-½ Jᵀ`), positive definite, so the arm stays stable. The unweighted `J⁺ C_c J⁺ᵀ = k_c⁺`
//!   (`J⁺ = Jᵀ (J Jᵀ)⁻¹`) also gives `C_c` at the tool, but its total joint stiffness can be indefinite
//!   (found by the property tests on random 7R arms): the self-motion would be unstable.
//!
//! ```
//! use isocomp::mapping::JointStiffness;
//! use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
//! use screw_core::SerialChain;
//! let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
//! let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
//! let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
//! let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
//! let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
//! let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
//! let s = synthesize(&puma, &q, &kp, &Target::local(2.0e-3, 1.7e-3), Arrangement::Parallel,
//!                    &SynthesisParams::default()).unwrap();
//! assert!((s.k_c.matrix[(0, 0)] + 22309.98).abs() < 0.005); // seed 000 eq. 88
//! assert!((s.kc_joint[(3, 3)] + 163.36).abs() < 0.005);      // eq. 89
//! assert!(s.report.all_checks_hold && s.report.stable);
//! ```

mod nullspace;
mod report;
mod target;

pub use nullspace::{null_basis, self_motion_drift, self_motion_stiffness, NullspaceStiffness};
pub use report::{AxisCheck, Report, SymSkew, NON_CONSERVATIVE_TOL};
pub use target::{resolve_target, ResolvedTarget, Target};

use crate::classify::ClassifyParams;
use crate::mapping::{
    cartesian_compliance, cartesian_compliance_general, cond6, jacobian_cond, joint_stiffness,
    symmetrize, JointStiffness,
};
use crate::IsotropyError;
use nalgebra::{DMatrix, Matrix6, Matrix6xX, Point3};
use rayon::prelude::*;
use screw_core::{Compliance, SerialChain, Stiffness};

/// The kinds of isotropic compliance in SE(3) (seed 000 §6–7, Table 1).
///
/// ```
/// use isocomp::synthesis::IsotropyKind;
/// assert_eq!(IsotropyKind::ALL.len(), 4);
/// assert!(IsotropyKind::ScrewA.needs_wrench() && !IsotropyKind::Local.needs_wrench());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IsotropyKind {
    /// `δp ∥ f` and `δθ ∥ m` for every wrench: `C = diag(c_d I, c_r I)` (§6).
    Local,
    /// Twist axis parallel to the wrench axis, for wrenches of the task pitch `λ` through the task axis point
    /// (§7, eq. 39–40); the twist axis passes at the offset `r` from `P`.
    Screw,
    /// Screw, with the twist axis on the wrench axis, `r = p` (task screw, §7.3.1).
    ScrewA,
    /// Screw-A with the common axis through `P`, `r = p = 0` (tool screw, §7.3.2).
    ScrewB,
}

impl IsotropyKind {
    /// The four kinds.
    pub const ALL: [IsotropyKind; 4] = [Self::Local, Self::Screw, Self::ScrewA, Self::ScrewB];

    /// Whether the kind needs a task wrench.
    pub fn needs_wrench(self) -> bool {
        self != Self::Local
    }
}

/// How the control acts with respect to the passive joint stiffness (seed 000 §9).
///
/// ```
/// use isocomp::synthesis::Arrangement;
/// assert_ne!(Arrangement::Parallel, Arrangement::Serial);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Arrangement {
    /// Stiffnesses add: `K = K_p + K_c` (§9.1).
    Parallel,
    /// Compliances add: `C = C_p + C_c` (§9.2).
    Serial,
}

/// Thresholds of [`synthesize`]; every default is documented and every field can be changed.
///
/// ```
/// use isocomp::synthesis::SynthesisParams;
/// let strict = SynthesisParams { max_cond: 100.0, ..Default::default() };
/// assert_eq!(strict.pitch_tol, SynthesisParams::default().pitch_tol);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthesisParams {
    /// Refuse postures with `cond(J) > max_cond` ([`IsotropyError::SingularPosture`], §10.1). Default `1e4`:
    /// the control authority along the weakest Cartesian direction is then `1e-8` of the strongest
    /// (`k_c = Jᵀ K_c J` scales with `σ²`), and rounding in `C_p` grows like `cond(J)²·ε ≈ 1e-8`.
    pub max_cond: f64,
    /// Refuse a task wrench with `|λ| ≤ pitch_tol` metres ([`IsotropyError::ZeroPitch`]). Default `1e-9` m.
    pub pitch_tol: f64,
    /// Largest component `|r · f̂|` (metres) of the screw twist-axis offset along the task force that is
    /// accepted as perpendicular. Default `1e-9` m.
    pub offset_tol: f64,
    /// Instead of refusing a non-perpendicular `r`, replace it by its projection `r − (r·f̂) f̂` (the same twist
    /// axis line, described by its point nearest `P`'s projection). Default `false`.
    pub project_offset: bool,
    /// Screw-B: largest distance (metres) from `P` to the task wrench axis still accepted as "through `P`".
    /// Default `1e-9` m.
    pub point_tol: f64,
    /// Serial arrangement: refuse `C_c = C_target − C_p` with `cond(C_c) > max_cc_cond`
    /// ([`IsotropyError::Singular`]). Default `1e10`.
    pub max_cc_cond: f64,
    /// Tolerances of the report's parallelism checks.
    pub classify: ClassifyParams,
}

impl Default for SynthesisParams {
    fn default() -> Self {
        Self {
            max_cond: 1e4,
            pitch_tol: 1e-9,
            offset_tol: 1e-9,
            project_offset: false,
            point_tol: 1e-9,
            max_cc_cond: 1e10,
            classify: ClassifyParams::default(),
        }
    }
}

/// Everything a synthesis computes, at the tool point `P` (base coordinates); Cartesian matrices linear-first.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesis {
    /// The 6×n Jacobian at `P`.
    pub j: Matrix6xX<f64>,
    /// `P` in base coordinates.
    pub point: Point3<f64>,
    /// The resolved target (`K_target`, `C_target`, screw data).
    pub target: ResolvedTarget,
    /// Passive Cartesian compliance `C_p = J k_p⁻¹ Jᵀ`.
    pub c_p: Compliance,
    /// Passive Cartesian stiffness `K_p = C_p⁻¹` (eq. 51–54).
    pub k_p: Stiffness,
    /// Cartesian control stiffness `K_c`.
    pub k_c: Stiffness,
    /// Cartesian control compliance `C_c`: serial `C_target − C_p`; parallel `K_c⁻¹` when `K_c` is invertible
    /// (`cond ≤ max_cc_cond`), else `None`.
    pub c_c: Option<Compliance>,
    /// The resulting Cartesian stiffness `K = C⁻¹`.
    pub k: Stiffness,
    /// The resulting Cartesian compliance, realised from joint space (see the module docs).
    pub c: Compliance,
    /// The passive joint stiffness `k_p` (n×n).
    pub kp_joint: DMatrix<f64>,
    /// The joint control stiffness `k_c = Jᵀ K_c J` (eq. 70), n×n.
    pub kc_joint: DMatrix<f64>,
    /// Serial arrangement: the joint control compliance `J_w⁺ C_c J_w⁺ᵀ`, `J_w⁺ = k_p⁻¹ Jᵀ K_p` (`= k_c⁻¹` for
    /// n = 6; see the module docs for n > 6); `None` for parallel.
    pub cc_joint: Option<DMatrix<f64>>,
    /// The total joint stiffness: parallel `k_p + k_c`, serial `(k_p⁻¹ + c_c,joint)⁻¹`.
    pub total_joint: DMatrix<f64>,
    /// The checks a user should read.
    pub report: Report,
}

/// Synthesise the control stiffness of `arm` at posture `q` that gives the target compliance at the target's
/// tool point. See the module docs for the formulas and for redundant arms.
///
/// # Errors
/// [`IsotropyError::TooFewJoints`] for `n < 6`; [`IsotropyError::DimensionMismatch`] (`q`, `k_p`);
/// [`IsotropyError::NonFinite`]; the errors of [`JointStiffness::validate`] and [`resolve_target`];
/// [`IsotropyError::SingularPosture`] when `cond(J) > params.max_cond`; in the serial arrangement
/// [`IsotropyError::Singular`] when `C_c` is (near) singular.
pub fn synthesize(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Synthesis, IsotropyError> {
    let n = arm.dof();
    if n < 6 {
        return Err(IsotropyError::TooFewJoints { n });
    }
    if !target.tool_point.coords.iter().all(|x| x.is_finite()) {
        return Err(IsotropyError::NonFinite { what: "tool point" });
    }
    let mut j = Matrix6xX::zeros(n);
    let tip = arm.jacobian_into(q, &target.tool_point, &mut j)?;
    let point = tip * target.tool_point;
    synthesize_from_jacobian(j, point, kp, target, arrangement, params)
}

/// [`synthesize`] from a given 6×n Jacobian `j` computed at the point `point` (base coordinates); the target's
/// tool point is not used.
///
/// # Errors
/// As [`synthesize`].
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{synthesize_from_jacobian, Arrangement, SynthesisParams, Target};
/// use nalgebra::{Matrix6xX, Point3};
/// let j = Matrix6xX::from_fn(6, |r, c| if r == c { 1.0 } else { 0.0 });
/// let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
/// let s = synthesize_from_jacobian(j, Point3::origin(), &kp, &Target::local(0.02, 0.02),
///                                  Arrangement::Serial, &SynthesisParams::default()).unwrap();
/// // C_c = 0.02 − 0.01 on the diagonal, so K_c = 100 I and k_c = 100 I.
/// assert!((s.kc_joint[(2, 2)] - 100.0).abs() < 1e-9);
/// ```
pub fn synthesize_from_jacobian(
    j: Matrix6xX<f64>,
    point: Point3<f64>,
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Synthesis, IsotropyError> {
    synthesize_core(j, point, kp, target, arrangement, params, None)
}

/// [`synthesize`] for a redundant arm (`n > 6`) with the self-motion stiffness `Nᵀ k N` set to `nullspace`
/// while the tool compliance stays the target (the formulas are in [`NullspaceStiffness`]'s module, see
/// [`null_basis`]). [`Report::self_motion_stiffness`] gives the resulting `Nᵀ k N`. `k_c` is then no longer
/// `Jᵀ K_c J`: it has a null-space part and a row-space correction (parallel), or the serial joint control
/// compliance a null-space part.
///
/// # Errors
/// As [`synthesize`], and those of [`NullspaceStiffness::resolve`] (a 6-joint arm has no self-motion).
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{synthesize_with_nullspace, Arrangement, NullspaceStiffness, SynthesisParams, Target};
/// let ex = isocomp::examples::panda();
/// let kp = JointStiffness::diagonal(&ex.kp).unwrap();
/// let s = synthesize_with_nullspace(&ex.arm, &ex.q, &kp, &Target::local(ex.cd, ex.cr), Arrangement::Serial,
///     &SynthesisParams::default(), &NullspaceStiffness::Scalar(300.0)).unwrap();
/// assert!((s.report.self_motion_stiffness.unwrap()[(0, 0)] - 300.0).abs() < 1e-9 * 300.0);
/// ```
pub fn synthesize_with_nullspace(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
    nullspace: &NullspaceStiffness,
) -> Result<Synthesis, IsotropyError> {
    let n = arm.dof();
    if n < 6 {
        return Err(IsotropyError::TooFewJoints { n });
    }
    nullspace.resolve(n - 6)?;
    if !target.tool_point.coords.iter().all(|x| x.is_finite()) {
        return Err(IsotropyError::NonFinite { what: "tool point" });
    }
    let mut j = Matrix6xX::zeros(n);
    let tip = arm.jacobian_into(q, &target.tool_point, &mut j)?;
    let point = tip * target.tool_point;
    synthesize_core(j, point, kp, target, arrangement, params, Some(nullspace))
}

/// The synthesis, with an optional self-motion stiffness.
fn synthesize_core(
    j: Matrix6xX<f64>,
    point: Point3<f64>,
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
    nullspace: Option<&NullspaceStiffness>,
) -> Result<Synthesis, IsotropyError> {
    let n = j.ncols();
    if n < 6 {
        return Err(IsotropyError::TooFewJoints { n });
    }
    if kp.dim() != n {
        return Err(IsotropyError::DimensionMismatch {
            what: "passive joint stiffness",
            expected: n,
            found: kp.dim(),
        });
    }
    for (what, value) in [
        ("max_cond", params.max_cond),
        ("max_cc_cond", params.max_cc_cond),
    ] {
        if value.is_nan() || value <= 0.0 {
            return Err(IsotropyError::NonPositive { what, value });
        }
    }
    let kn = nullspace.map(|k| k.resolve(n - 6)).transpose()?;
    // Step 1: the target (validates c_d, c_r, the wrench and r before any heavy work).
    let resolved = resolve_target(target, point, params)?;
    // Step 2: J and the passive compliance.
    let c_p = cartesian_compliance(&j, kp, point)?;
    let cond = jacobian_cond(&j);
    if cond.is_nan() || cond > params.max_cond {
        return Err(IsotropyError::SingularPosture {
            cond,
            max_cond: params.max_cond,
        });
    }
    // Steps 3–5: K_p = C_p⁻¹ (eq. 51) and the control in Cartesian space. The blocks E, G, H of eq. 52–54 are
    // the blocks of this inverse (`mapping::stiffness_blocks` computes them by the Schur complements); the
    // inverse itself is taken through the Cholesky factor of C_p, which is backward stable
    // (‖K_p C_p − I‖ ≈ ε·cond(C_p)) where the block formulas also amplify by the conditioning of A and B.
    // C_p is symmetric positive definite: k_p was validated and rank(J) = 6 checked above.
    let chol = c_p
        .matrix
        .cholesky()
        .ok_or(IsotropyError::SingularPosture {
            cond,
            max_cond: params.max_cond,
        })?;
    let k_p = Stiffness::new(symmetrize(&chol.inverse()), point);
    let (k_c, c_c) = match arrangement {
        Arrangement::Parallel => {
            let k_c: Matrix6<f64> = resolved.stiffness.matrix - k_p.matrix;
            let c_c = if cond6(&k_c) <= params.max_cc_cond {
                k_c.try_inverse().map(|m| Compliance::new(m, point))
            } else {
                None
            };
            (k_c, c_c)
        }
        Arrangement::Serial => {
            let c_c: Matrix6<f64> = resolved.compliance.matrix - c_p.matrix;
            let cc_cond = cond6(&c_c);
            let k_c = (cc_cond <= params.max_cc_cond)
                .then(|| c_c.try_inverse())
                .flatten()
                .ok_or(IsotropyError::Singular {
                    what: "C_c = C_target - C_p",
                    cond: cc_cond,
                })?;
            (k_c, Some(Compliance::new(c_c, point)))
        }
    };
    // Step 6: joint space (eq. 70), and the realisation of the control in joint space.
    let kp_joint = kp.to_matrix();
    let kc_joint = if arrangement == Arrangement::Parallel && n == 6 {
        // For n = 6, Jᵀ K_p J = k_p exactly, so eq. 70 is k_c = Jᵀ K_target J − k_p: this never forms the
        // cancelling difference K_target − K_p (K_p grows like cond(J)² near a singularity), and the realised
        // total k_p + k_c = Jᵀ K_target J keeps the accuracy of the target.
        joint_stiffness(&j, &resolved.stiffness.matrix) - &kp_joint
    } else {
        joint_stiffness(&j, &k_c)
    };
    // The self-motion basis of a redundant arm (the report gives N^T k N either way).
    let basis = (n > 6).then(|| null_basis(&j));
    let kc_joint = match (&kn, &basis, arrangement) {
        (Some(kn), Some(b), Arrangement::Parallel) => {
            nullspace::parallel_control(&kc_joint, &kp_joint, b, kn)?
        }
        _ => kc_joint,
    };
    let (cc_joint, total_joint, c) = match arrangement {
        Arrangement::Parallel => {
            let total = &kp_joint + &kc_joint;
            let c = cartesian_compliance_general(&j, &total, point).map_err(|_| {
                IsotropyError::Singular {
                    what: "total joint stiffness k_p + k_c",
                    cond: f64::INFINITY,
                }
            })?;
            (None, total, c)
        }
        Arrangement::Serial => {
            let kp_inv = match kp {
                JointStiffness::Diagonal(d) => DMatrix::from_diagonal(&d.map(|x| 1.0 / x)),
                JointStiffness::Full(m) => {
                    m.clone()
                        .try_inverse()
                        .ok_or(IsotropyError::NotPositiveDefinite {
                            what: "joint stiffness",
                        })?
                }
            };
            // The k_p-weighted pseudo-inverse J_w⁺ = k_p⁻¹ Jᵀ C_p⁻¹; its transpose C_p⁻¹ J k_p⁻¹ is solved with the
            // Cholesky factor of C_p (rather than multiplied by K_p) so that J J_w⁺ = I holds to ε·cond(C_p), not
            // ε·cond(C_p)². C_p is symmetric positive definite: k_p was validated and rank(J) = 6 checked above.
            let jw_pinv_t: Matrix6xX<f64> = chol.solve(&(&j * &kp_inv));
            let cc = c_c.map(|m| m.matrix).unwrap_or_else(Matrix6::zeros);
            let mut cc_joint: DMatrix<f64> = jw_pinv_t.transpose() * cc * &jw_pinv_t;
            if let (Some(kn), Some(b)) = (&kn, &basis) {
                let default_total =
                    (&kp_inv + &cc_joint)
                        .try_inverse()
                        .ok_or(IsotropyError::Singular {
                            what: "total joint compliance k_p^-1 + c_c,joint",
                            cond: f64::INFINITY,
                        })?;
                cc_joint = nullspace::serial_control_compliance(&cc_joint, &default_total, b, kn)?;
            }
            let total_compliance = &kp_inv + &cc_joint;
            let jc: Matrix6<f64> = &j * &total_compliance * j.transpose();
            let c = Compliance::new(jc, point);
            let total = total_compliance
                .try_inverse()
                .ok_or(IsotropyError::Singular {
                    what: "total joint compliance k_p^-1 + c_c,joint",
                    cond: f64::INFINITY,
                })?;
            (Some(cc_joint), total, c)
        }
    };
    let k = c.try_inverse().ok_or(IsotropyError::Singular {
        what: "realised compliance",
        cond: f64::INFINITY,
    })?;
    // Finite inputs near the ends of the f64 range can still overflow in any of the products above (found by
    // fuzzing: K_p from a C_p near f64::MIN_POSITIVE): no infinite or NaN matrix is ever returned.
    let all_finite = [
        c_p.matrix.as_slice(),
        k_p.matrix.as_slice(),
        k_c.as_slice(),
        k.matrix.as_slice(),
        c.matrix.as_slice(),
        kc_joint.as_slice(),
        total_joint.as_slice(),
    ]
    .iter()
    .all(|m| m.iter().all(|x| x.is_finite()))
        && c_c
            .as_ref()
            .is_none_or(|m| m.matrix.iter().all(|x| x.is_finite()))
        && cc_joint
            .as_ref()
            .is_none_or(|m| m.iter().all(|x| x.is_finite()));
    if !all_finite {
        return Err(IsotropyError::NonFinite {
            what: "synthesis (overflow)",
        });
    }
    let mut report = report::build(
        target.kind,
        arrangement,
        cond,
        &resolved,
        &c,
        &total_joint,
        &k_c,
        &kc_joint,
        &params.classify,
    )?;
    report.self_motion_stiffness = basis.map(|b| self_motion_stiffness(&b, &total_joint));
    Ok(Synthesis {
        j,
        point,
        target: resolved,
        c_p,
        k_p,
        k_c: Stiffness::new(k_c, point),
        c_c,
        k,
        c,
        kp_joint,
        kc_joint,
        cc_joint,
        total_joint,
        report,
    })
}

/// [`synthesize`] for `N` postures at once, in parallel (rayon). `qs` holds the postures row-major, `N × n`;
/// the result has one `Result` per posture, so a singular posture does not fail the batch.
///
/// # Errors
/// The outer error is [`IsotropyError::DimensionMismatch`] when `qs.len()` is not a multiple of `n`, or
/// [`IsotropyError::TooFewJoints`].
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{synthesize_batch, Arrangement, SynthesisParams, Target};
/// use screw_core::SerialChain;
/// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
/// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
/// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
/// let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
/// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
/// let qe = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
/// let mut qs = qe.to_vec();
/// qs.extend_from_slice(&[0.0; 6]); // q = 0: wrist singular (joints 4 and 6 aligned)
/// let out = synthesize_batch(&puma, &qs, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel,
///                            &SynthesisParams::default()).unwrap();
/// assert!(out[0].is_ok() && out[1].is_err());
/// ```
pub fn synthesize_batch(
    arm: &SerialChain,
    qs: &[f64],
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Vec<Result<Synthesis, IsotropyError>>, IsotropyError> {
    let n = arm.dof();
    if n < 6 {
        return Err(IsotropyError::TooFewJoints { n });
    }
    if qs.len() % n != 0 {
        return Err(IsotropyError::DimensionMismatch {
            what: "postures (N x n, row-major)",
            expected: qs.len().div_ceil(n) * n,
            found: qs.len(),
        });
    }
    Ok(qs
        .par_chunks(n)
        .map(|q| synthesize(arm, q, kp, target, arrangement, params))
        .collect())
}
