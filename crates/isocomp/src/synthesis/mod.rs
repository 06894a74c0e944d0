//! Synthesis of the control stiffness that gives a serial arm an isotropic compliance (Verotti et al. 2016
//! §9–10), one front door for every arm: [`synthesize`], [`synthesize_from_jacobian`], [`synthesize_batch`] and
//! the validated-once [`Synthesizer`] run the fixed-size kernels when the arm has six joints (stack matrices, no
//! allocation per posture in [`Synthesizer::synthesize_into`], SIMD packs in the batch) and the n-joint route
//! otherwise. One set of parameter checks, one result type ([`Synthesis`]); the [`Report`] is computed on demand
//! ([`Synthesis::report`]).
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
//! # Six joints and n joints
//! For `n = 6` the kernels take `K_p = J⁻ᵀ k_p J⁻¹` from one LU of `J` (rounding `O(ε cond(J))`, where the
//! Cholesky of `C_p` costs `O(ε cond(J)²)`) and, in the parallel arrangement, `k_c = Jᵀ K_target J − k_p`
//! (exact for a square `J`, no cancelling difference); the refusal test uses the bound
//! `cond₂(J) ≤ ‖J‖_F ‖J⁻¹‖_F ≤ 6 cond₂(J)` and computes the exact `cond₂` only when the bound cannot decide.
//! For `n > 6` `K_p = C_p⁻¹` through the Cholesky factor of `C_p` (backward stable,
//! `‖K_p C_p − I‖ ≈ ε cond(C_p)`).
//!
//! # Realisation in joint space, and redundant arms (n > 6)
//! The compliance the arm actually shows with the joint control `k_c` is computed back from joint space and
//! reported ([`Synthesis::realise`], [`Report::target_residual`]):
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
//! use isocomp::classify::ClassifyParams;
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
//! assert!((s.k_c.matrix[(0, 0)] + 22309.98).abs() < 0.005); // Verotti et al. 2016 eq. 88
//! assert!((s.kc_joint[(3, 3)] + 163.36).abs() < 0.005);      // eq. 89
//! let report = s.report(&ClassifyParams::default()).unwrap(); // on demand
//! assert!(report.all_checks_hold && report.stable);
//! ```

mod batch;
mod general;
mod nullspace;
mod report;
mod result;
mod synthesizer;
mod target;

pub use batch::{synthesize_batch, Batch, BatchOutputs, BatchStatus, Refusals};
pub use nullspace::{null_basis, self_motion_drift, self_motion_stiffness, NullspaceStiffness};
pub use report::{AxisCheck, Report, SymSkew, NON_CONSERVATIVE_TOL};
pub use result::{Realisation, Synthesis};
pub use synthesizer::{synthesize, synthesize_from_jacobian, Synthesizer};
pub use target::{resolve_target, ResolvedTarget, Target};

#[doc(hidden)]
pub use general::synthesize_n_joint_route;

/// The kinds of isotropic compliance in SE(3) (Verotti et al. 2016 §6–7, Table 1).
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

/// How the control acts with respect to the passive joint stiffness (Verotti et al. 2016 §9).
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
#[derive(Debug, Clone, PartialEq)]
pub struct SynthesisParams {
    /// Refuse postures with `cond(J) > max_cond` ([`crate::IsotropyError::SingularPosture`], §10.1). Default `1e4`:
    /// the control authority along the weakest Cartesian direction is then `1e-8` of the strongest
    /// (`k_c = Jᵀ K_c J` scales with `σ²`), and rounding in `C_p` grows like `cond(J)²·ε ≈ 1e-8`.
    pub max_cond: f64,
    /// Refuse a task wrench with `|λ| ≤ pitch_tol` metres ([`crate::IsotropyError::ZeroPitch`]). Default `1e-9` m.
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
    /// ([`crate::IsotropyError::Singular`]). Default `1e10`.
    pub max_cc_cond: f64,
    /// Redundant arms (`n > 6`): the self-motion stiffness `Nᵀ k N` to realise while the tool compliance stays
    /// the target (both arrangements; [`NullspaceStiffness`] has the formulas). Default `None`: the synthesis
    /// leaves the self-motion stiffness the formulas give (parallel `Nᵀ k_p N`); [`Report::self_motion_stiffness`]
    /// gives the result either way. A request for a 6-joint arm is refused (it has no self-motion).
    pub nullspace_stiffness: Option<NullspaceStiffness>,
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
            nullspace_stiffness: None,
        }
    }
}
