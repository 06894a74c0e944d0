//! Stiffness under load: the tangent compliance and stiffness of an arm that carries a wrench, and the
//! load-aware synthesis of an isotropic compliance at a preloaded working posture.
//!
//! An arm with total joint stiffness `k` holding a dead load `w = [f; m]` (constant in base axes, the force
//! applied at the tool point `P`, `m` a constant couple) is in equilibrium where `k (q − q_e) = J(q)ᵀ w`
//! ([`crate::equilibrium`]). A small extra wrench `δw` moves it by `δq` with `(k − G) δq = Jᵀ δw`, where
//! `G = ∂(J(q)ᵀ w)/∂q` is the geometric stiffness of the load, `G_ij = w · ∂J_i/∂q_j` (the kinematic
//! Hessian contracted with the wrench, [`crate::equilibrium::load_geometric_stiffness`]). So the tool shows
//! the tangent compliance and stiffness (the conservative congruence transformation of Chen & Kao 2000):
//!
//! ```text
//! C_w = J (k − G)⁻¹ Jᵀ              K_w = C_w⁻¹  (= J⁻ᵀ (k − G) J⁻¹ for n = 6)
//! ```
//!
//! The force part of `G` is symmetric (it is the Hessian of the potential `−f · P(q)`); a constant couple is
//! not conservative in 3-D and gives `G` (hence `K_w`) a skew part: [`LoadedStiffness`] reports both parts.
//! When `k − G` is singular the arm buckles under the load: [`LoadedError::Buckling`].
//!
//! The load-aware synthesis ([`synthesize_preloaded`]) makes `C_w` at a working posture `q` under a preload
//! `w_0` equal to an isotropic target of Verotti et al. 2016 (every kind, both arrangements), and returns the
//! joint set-point `q_e` that puts the loaded arm at `q`.
//!
//! ```
//! use isocomp::loaded::{loaded_stiffness, LoadedParams};
//! use nalgebra::{DMatrix, Point3, Vector3};
//! use screw_core::{SerialChain, Wrench};
//! let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
//! let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
//! let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
//! let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
//! let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
//! let k = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![550.0, 470.0, 630.0, 770.0, 660.0, 530.0]));
//! // Pushing down with 50 N at the tool: the stiffness at the tool changes, and stays symmetric (a pure force).
//! let p = Point3::from(puma.base_from_tip(&q).unwrap().translation.vector);
//! let w = Wrench::new(Vector3::new(0.0, 0.0, -50.0), Vector3::zeros(), p);
//! let ks = loaded_stiffness(&puma, &q, &k, &w, &LoadedParams::default()).unwrap();
//! assert!(ks.stiffness_parts().skew_norm < 1e-9 * ks.stiffness_parts().norm);
//! ```

use crate::equilibrium::load_geometric_stiffness;
use crate::mapping::{cartesian_compliance_general, JointStiffness};
use crate::synthesis::{synthesize, Arrangement, SymSkew, Synthesis, SynthesisParams, Target};
use crate::IsotropyError;
use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Point3, Vector6};
use rayon::prelude::*;
use screw_core::{Compliance, ScrewError, SerialChain, Stiffness, Wrench};
use thiserror::Error;

/// Everything that can go wrong in this module.
///
/// ```
/// use isocomp::loaded::LoadedError;
/// let e = LoadedError::Buckling { cond: f64::INFINITY, min_singular_value: 0.0 };
/// assert!(e.to_string().contains("buckling"));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LoadedError {
    /// An input had the wrong size.
    #[error("{what}: expected size {expected}, found {found}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// An input contained NaN or an infinity.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A parameter is out of its range.
    #[error("{what} must be positive, found {value}")]
    NonPositive {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// The loaded tangent `k − G` is singular (1-norm condition number above [`LoadedParams::max_cond`]): the arm
    /// buckles under the load, or `k` itself has a null direction.
    #[error("the loaded tangent k - G is singular (buckling under the load): cond = {cond:.3e}, smallest singular value {min_singular_value:.3e}")]
    Buckling {
        /// 2-norm condition number of `k − G` (`∞` when exactly singular).
        cond: f64,
        /// Its smallest singular value (N m/rad).
        min_singular_value: f64,
    },
    /// The tangent compliance `C_w` is singular, so there is no Cartesian stiffness: the arm has fewer than six
    /// joints, or the posture is singular.
    #[error("the loaded compliance J (k - G)^-1 J^T is singular (rank {rank} < 6): no Cartesian stiffness")]
    NoCartesianStiffness {
        /// The numerical rank of `C_w`.
        rank: usize,
    },
    /// The synthesis of the unloaded control failed (the refusals of [`crate::synthesis::synthesize`]), or a
    /// matrix of the load-aware control is singular.
    #[error(transparent)]
    Synthesis(#[from] IsotropyError),
    /// Forward kinematics or the Jacobian failed.
    #[error(transparent)]
    Chain(#[from] ScrewError),
}

/// Settings of [`loaded_stiffness`], [`loaded_compliance`] and [`synthesize_preloaded`].
///
/// ```
/// use isocomp::loaded::LoadedParams;
/// let p = LoadedParams::default();
/// assert_eq!(p.max_cond, 1e12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadedParams {
    /// The tool point in tip-frame coordinates (the tip origin by default), where the load is applied.
    pub tool_point: Point3<f64>,
    /// `k − G` with a condition number `‖k − G‖₁ ‖(k − G)⁻¹‖₁` above this counts as singular
    /// ([`LoadedError::Buckling`], which reports the 2-norm condition number). Default `1e12`.
    pub max_cond: f64,
}

impl Default for LoadedParams {
    fn default() -> Self {
        Self {
            tool_point: Point3::origin(),
            max_cond: 1e12,
        }
    }
}

/// The tangent stiffness of a loaded arm at one posture (see the [module docs](self)).
///
/// ```
/// use isocomp::loaded::{loaded_compliance, LoadedParams};
/// use nalgebra::{DMatrix, Point3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// // 1R arm of length 1 along x, pulled outwards along its length by 10 N: G = −10, so the joint
/// // stiffens from 100 to 110 N m/rad (tension stiffens, compression softens).
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// let k = DMatrix::from_element(1, 1, 100.0);
/// let w = Wrench::new(Vector3::x() * 10.0, Vector3::zeros(), Point3::new(1.0, 0.0, 0.0));
/// let l = loaded_compliance(&arm, &[0.0], &k, &w, &LoadedParams::default()).unwrap();
/// assert!((l.geometric[(0, 0)] + 10.0).abs() < 1e-12 && (l.tangent[(0, 0)] - 110.0).abs() < 1e-12);
/// assert!((l.compliance.matrix[(1, 1)] - 1.0 / 110.0).abs() < 1e-15);
/// assert!(l.stiffness.is_none()); // one joint: no 6×6 stiffness
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedStiffness {
    /// The tool point `P(q)`, base coordinates.
    pub point: Point3<f64>,
    /// The load referred to `P(q)`.
    pub wrench: Wrench,
    /// The 6×n Jacobian at `P(q)`.
    pub j: Matrix6xX<f64>,
    /// The geometric stiffness of the load `G = ∂(J(q)ᵀ w)/∂q`, n×n.
    pub geometric: DMatrix<f64>,
    /// The loaded joint tangent `k − G`, n×n.
    pub tangent: DMatrix<f64>,
    /// The tangent compliance `C_w = J (k − G)⁻¹ Jᵀ` at `P(q)`.
    pub compliance: Compliance,
    /// The tangent stiffness `K_w = C_w⁻¹` at `P(q)` (`J⁻ᵀ (k − G) J⁻¹` for n = 6); `None` when `C_w` is
    /// singular (fewer than six joints, or a singular posture).
    pub stiffness: Option<Stiffness>,
}

impl LoadedStiffness {
    /// The split of `K_w` into its symmetric and skew parts (of `C_w` when there is no `K_w`): the skew part is
    /// the non-conservative effect of a constant couple.
    pub fn stiffness_parts(&self) -> SymSkew {
        SymSkew::of6(
            &self
                .stiffness
                .as_ref()
                .map_or(self.compliance.matrix, |k| k.matrix),
        )
    }

    /// `(K_w + K_wᵀ)/2` (of `C_w` when there is no `K_w`).
    pub fn symmetric(&self) -> Matrix6<f64> {
        let m = self.matrix();
        (m + m.transpose()) * 0.5
    }

    /// `(K_w − K_wᵀ)/2` (of `C_w` when there is no `K_w`).
    pub fn skew(&self) -> Matrix6<f64> {
        let m = self.matrix();
        (m - m.transpose()) * 0.5
    }

    fn matrix(&self) -> Matrix6<f64> {
        self.stiffness
            .as_ref()
            .map_or(self.compliance.matrix, |k| k.matrix)
    }
}

/// The tangent compliance of the arm at posture `q` with total joint stiffness `k` (n×n, any) under the dead
/// load `wrench` (referred to the tool point `P(q)` first): `C_w = J (k − G)⁻¹ Jᵀ`, and `K_w = C_w⁻¹` when
/// it exists (`None` otherwise, no error).
///
/// # Errors
/// [`LoadedError::DimensionMismatch`] (`q`, `k`), [`LoadedError::NonFinite`] (`q`, `k`, the wrench, the tool
/// point), [`LoadedError::NonPositive`] (`max_cond`), [`LoadedError::Buckling`] when `k − G` is singular.
pub fn loaded_compliance(
    arm: &SerialChain,
    q: &[f64],
    k: &DMatrix<f64>,
    wrench: &Wrench,
    params: &LoadedParams,
) -> Result<LoadedStiffness, LoadedError> {
    let n = arm.dof();
    check_dim("k rows", n, k.nrows())?;
    check_dim("k columns", n, k.ncols())?;
    if !k.iter().all(|x| x.is_finite()) {
        return Err(LoadedError::NonFinite { what: "k" });
    }
    let (j, point, wrench, geometric) = geometric_at(arm, q, wrench, params)?;
    let tangent = k - &geometric;
    check_tangent(&tangent, params.max_cond)?;
    let compliance = cartesian_compliance_general(&j, &tangent, point)?;
    let stiffness = cartesian_inverse(&compliance);
    Ok(LoadedStiffness {
        point,
        wrench,
        j,
        geometric,
        tangent,
        compliance,
        stiffness,
    })
}

/// [`loaded_compliance`] for an arm with six or more joints, where the tangent stiffness `K_w` must exist.
///
/// # Errors
/// As [`loaded_compliance`]; [`LoadedError::NoCartesianStiffness`] when `C_w` is singular.
///
/// ```
/// use isocomp::loaded::{loaded_stiffness, LoadedError, LoadedParams};
/// use nalgebra::{DMatrix, Point3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// let k = DMatrix::from_element(1, 1, 100.0);
/// // Compressed along its length by 100 N: k − G = 100 − 100 = 0, the arm buckles.
/// let w = Wrench::new(Vector3::x() * -100.0, Vector3::zeros(), Point3::new(1.0, 0.0, 0.0));
/// let e = loaded_stiffness(&arm, &[0.0], &k, &w, &LoadedParams::default()).unwrap_err();
/// assert!(matches!(e, LoadedError::Buckling { .. }));
/// ```
pub fn loaded_stiffness(
    arm: &SerialChain,
    q: &[f64],
    k: &DMatrix<f64>,
    wrench: &Wrench,
    params: &LoadedParams,
) -> Result<LoadedStiffness, LoadedError> {
    let l = loaded_compliance(arm, q, k, wrench, params)?;
    if l.stiffness.is_none() {
        let rank = l
            .compliance
            .matrix
            .singular_values()
            .iter()
            .filter(|s| **s > 1e-12 * l.compliance.matrix.norm())
            .count();
        return Err(LoadedError::NoCartesianStiffness { rank });
    }
    Ok(l)
}

/// [`loaded_compliance`] for `N` postures at once, in parallel (rayon); `qs` row-major `N × n`. The load
/// `[f; m]` is given at the tool point of each posture (the push of a tool wherever it is), as for a workspace
/// study. One `Result` per posture, so a buckled posture does not fail the batch.
///
/// # Errors
/// The outer error is [`LoadedError::DimensionMismatch`] when `qs.len()` is not a multiple of `n`.
///
/// ```
/// use isocomp::loaded::{loaded_compliance_batch, LoadedParams};
/// use nalgebra::{DMatrix, Vector6};
/// use screw_core::SerialChain;
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
/// let k = DMatrix::from_diagonal_element(2, 2, 100.0);
/// let push = Vector6::new(0.0, -5.0, 0.0, 0.0, 0.0, 0.0);
/// let out = loaded_compliance_batch(&arm, &[0.1, 0.2, 0.3, 0.4], &k, &push, &LoadedParams::default()).unwrap();
/// assert_eq!(out.len(), 2);
/// ```
pub fn loaded_compliance_batch(
    arm: &SerialChain,
    qs: &[f64],
    k: &DMatrix<f64>,
    load_at_tool: &Vector6<f64>,
    params: &LoadedParams,
) -> Result<Vec<Result<LoadedStiffness, LoadedError>>, LoadedError> {
    let n = arm.dof();
    if qs.len() % n != 0 {
        return Err(LoadedError::DimensionMismatch {
            what: "postures (N x n, row-major)",
            expected: qs.len().div_ceil(n) * n,
            found: qs.len(),
        });
    }
    Ok(qs
        .par_chunks(n)
        .map(|q| {
            let p = arm.base_from_tip(q)? * params.tool_point;
            loaded_compliance(arm, q, k, &Wrench::from_vector(load_at_tool, p), params)
        })
        .collect())
}

/// A control synthesised for a working posture under a preload (see [`synthesize_preloaded`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PreloadedSynthesis {
    /// The synthesis of the same target at `q` for a vanishing load (Verotti et al. 2016 §10), from which the
    /// load-aware control is built; its control is what the arm would get without the preload correction.
    pub unloaded: Synthesis,
    /// The arrangement of control and passive stiffness.
    pub arrangement: Arrangement,
    /// The preload, referred to the tool point `P(q)`.
    pub preload: Wrench,
    /// The geometric stiffness of the preload at `q`, `G = ∂(J(q)ᵀ w_0)/∂q`.
    pub geometric: DMatrix<f64>,
    /// The load-aware joint control stiffness `k_c`: parallel `k_c,0 + G`; serial `Jᵀ K_c J` with
    /// `K_c = (J c_c,joint Jᵀ)⁻¹`.
    pub kc_joint: DMatrix<f64>,
    /// Serial arrangement: the joint control compliance `c_c,joint = (k_0 + G)⁻¹ − k_p⁻¹`, `k_0` the unloaded
    /// total; `None` for parallel.
    pub cc_joint: Option<DMatrix<f64>>,
    /// The total joint stiffness: parallel `k_p + k_c`, serial `(k_p⁻¹ + c_c,joint)⁻¹`; equal to
    /// `k_0 + G` in both.
    pub total_joint: DMatrix<f64>,
    /// The loaded tangent `total_joint − G` (equal to the unloaded total `k_0`).
    pub tangent: DMatrix<f64>,
    /// The Cartesian control stiffness `J⁻ᵀ k_c J⁻¹` at `P` (n = 6 only; `None` for redundant arms).
    pub k_c: Option<Stiffness>,
    /// The realised tangent compliance `J (total_joint − G)⁻¹ Jᵀ` under the preload at `P`.
    pub c: Compliance,
    /// The joint set-point that puts the loaded arm at `q`: `q_e = q − total_joint⁻¹ J(q)ᵀ w_0`, i.e.
    /// `(k_p + k_c)(q − q_e) = Jᵀ w_0` (parallel); serial: `(k_p⁻¹ + c_c,joint) Jᵀ w_0 = q − q_e`, the control
    /// set-point behind both springs in series (the motor then sits at `q − k_p⁻¹ Jᵀ w_0`).
    pub q_e: Vec<f64>,
    /// `‖c − C_target‖_F / ‖C_target‖_F`.
    pub target_residual: f64,
    /// Symmetric and skew parts of the joint control `k_c`.
    pub kc_parts: SymSkew,
    /// Whether the control is conservative: `‖skew(k_c)‖ ≤ NON_CONSERVATIVE_TOL · ‖k_c‖` (it derives from a
    /// potential). A constant preload couple, or a screw target, makes it non-conservative.
    pub conservative: bool,
    /// Eigenvalues (ascending) of the symmetric part of the loaded tangent `total_joint − G`.
    pub tangent_sym_eigenvalues: DVector<f64>,
    /// The smallest of them.
    pub min_tangent_eigenvalue: f64,
    /// `min_tangent_eigenvalue > 0`: every small displacement about the loaded equilibrium stores positive
    /// work, so it is stable under the preload.
    pub stable: bool,
}

/// The control stiffness that makes the tangent compliance of `arm` at the working posture `q` *under the
/// preload* `preload` (a dead load, referred to the tool point first) equal to `target`, for every kind and
/// both arrangements, and the joint set-point `q_e` that puts the loaded arm at `q`.
///
/// With `k_0` the total joint stiffness of the unloaded synthesis ([`crate::synthesis::synthesize`] at `q`,
/// `J k_0⁻¹ Jᵀ = C_target`) and `G` the geometric stiffness of the preload at `q`, the loaded tangent
/// `total − G` must equal `k_0`, so `total = k_0 + G`:
///
/// ```text
/// parallel:  k_c = k_c,0 + G                                   (k_p + k_c − G = k_0)
/// serial:    c_c,joint = (k_0 + G)⁻¹ − k_p⁻¹                   ((k_p⁻¹ + c_c,joint)⁻¹ − G = k_0)
/// q_e = q − total⁻¹ J(q)ᵀ w_0
/// ```
///
/// The target's own tool point is ignored: `params.tool_point` is used for the target and the load.
///
/// # Errors
/// The refusals of [`crate::synthesis::synthesize`] (as [`LoadedError::Synthesis`]); those of
/// [`loaded_compliance`]; [`LoadedError::Synthesis`] with [`IsotropyError::Singular`] when `k_0 + G` or, in the
/// serial arrangement, `C_c` is singular.
///
/// ```
/// use isocomp::loaded::{synthesize_preloaded, LoadedParams};
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
/// use nalgebra::{Point3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
/// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
/// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
/// let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
/// let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
/// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
/// // 50 N straight down at the tool point (a force through P: no couple).
/// let p = Point3::from(puma.base_from_tip(&q).unwrap().translation.vector);
/// let w0 = Wrench::new(Vector3::new(0.0, 0.0, -50.0), Vector3::zeros(), p);
/// let s = synthesize_preloaded(&puma, &q, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel,
///                              &w0, &SynthesisParams::default(), &LoadedParams::default()).unwrap();
/// assert!(s.target_residual < 1e-9 && s.stable && s.conservative);
/// // The set-point sits above q: the push bends the arm back down onto q.
/// assert!(s.q_e.iter().zip(&q).any(|(e, q)| (e - q).abs() > 1e-3));
/// ```
#[allow(clippy::too_many_arguments)]
pub fn synthesize_preloaded(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    preload: &Wrench,
    params: &SynthesisParams,
    loaded: &LoadedParams,
) -> Result<PreloadedSynthesis, LoadedError> {
    let target = target.with_tool_point(loaded.tool_point);
    let unloaded = synthesize(arm, q, kp, &target, arrangement, params)?;
    let (j, point, preload, geometric) = geometric_at(arm, q, preload, loaded)?;
    let n = arm.dof();
    let realised = unloaded.realise()?;
    let k0 = &realised.total_joint;
    let total = k0 + &geometric;
    check_tangent(&total, loaded.max_cond).map_err(|e| match e {
        LoadedError::Buckling { cond, .. } => LoadedError::Synthesis(IsotropyError::Singular {
            what: "loaded total joint stiffness k_0 + G",
            cond,
        }),
        other => other,
    })?;
    let (kc_joint, cc_joint) = match arrangement {
        Arrangement::Parallel => (&unloaded.kc_joint + &geometric, None),
        Arrangement::Serial => {
            let kp_inv =
                kp.to_matrix()
                    .try_inverse()
                    .ok_or(IsotropyError::NotPositiveDefinite {
                        what: "joint stiffness",
                    })?;
            let total_inv = total.clone().try_inverse().ok_or(IsotropyError::Singular {
                what: "loaded total joint stiffness k_0 + G",
                cond: f64::INFINITY,
            })?;
            let cc = total_inv - kp_inv;
            let c_c: Matrix6<f64> = &j * &cc * j.transpose();
            let k_c = cartesian_inverse(&Compliance::new(c_c, point)).ok_or_else(|| {
                IsotropyError::Singular {
                    what: "C_c = J c_c,joint J^T under the preload",
                    cond: crate::mapping::cond6(&c_c),
                }
            })?;
            (j.transpose() * k_c.matrix * &j, Some(cc))
        }
    };
    let tangent = &total - &geometric;
    let c = cartesian_compliance_general(&j, &tangent, point)?;
    let c_target = unloaded.target.compliance.matrix;
    let target_residual = (c.matrix - c_target).norm() / c_target.norm();
    // q_e from (total)(q − q_e) = Jᵀ w_0.
    let tau = j.transpose() * preload.to_vector();
    let dq = total
        .clone()
        .lu()
        .solve(&tau)
        .ok_or(IsotropyError::Singular {
            what: "loaded total joint stiffness k_0 + G",
            cond: f64::INFINITY,
        })?;
    let q_e: Vec<f64> = q.iter().zip(dq.iter()).map(|(q, d)| q - d).collect();
    let k_c = (n == 6)
        .then(|| Matrix6::from_iterator(j.iter().copied()))
        .and_then(|j6| j6.try_inverse())
        .map(|ji| Stiffness::new(ji.transpose() * &kc_joint * ji, point));
    let kc_parts = SymSkew::of(&kc_joint);
    let conservative = kc_parts.skew_norm <= crate::synthesis::NON_CONSERVATIVE_TOL * kc_parts.norm;
    let sym = (&tangent + tangent.transpose()) * 0.5;
    let mut eig = sym.symmetric_eigenvalues();
    eig.as_mut_slice().sort_by(f64::total_cmp);
    let min_eig = eig.iter().copied().fold(f64::INFINITY, f64::min);
    let all_finite = kc_joint.iter().chain(total.iter()).all(|x| x.is_finite())
        && q_e.iter().all(|x| x.is_finite())
        && c.matrix.iter().all(|x| x.is_finite());
    if !all_finite {
        return Err(LoadedError::NonFinite {
            what: "preloaded synthesis (overflow)",
        });
    }
    Ok(PreloadedSynthesis {
        unloaded,
        arrangement,
        preload,
        geometric,
        kc_joint,
        cc_joint,
        total_joint: total,
        tangent,
        k_c,
        c,
        q_e,
        target_residual,
        kc_parts,
        conservative,
        tangent_sym_eigenvalues: eig,
        min_tangent_eigenvalue: min_eig,
        stable: min_eig > 0.0,
    })
}

fn check_dim(what: &'static str, expected: usize, found: usize) -> Result<(), LoadedError> {
    if expected == found {
        Ok(())
    } else {
        Err(LoadedError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

/// `J`, `P(q)`, the wrench at `P(q)` and `G` at `q`.
type AtPosture = (Matrix6xX<f64>, Point3<f64>, Wrench, DMatrix<f64>);

/// [`AtPosture`] at `q`.
fn geometric_at(
    arm: &SerialChain,
    q: &[f64],
    wrench: &Wrench,
    params: &LoadedParams,
) -> Result<AtPosture, LoadedError> {
    if params.max_cond.is_nan() || params.max_cond <= 0.0 {
        return Err(LoadedError::NonPositive {
            what: "max_cond",
            value: params.max_cond,
        });
    }
    if !wrench.is_finite() {
        return Err(LoadedError::NonFinite { what: "wrench" });
    }
    if !params.tool_point.coords.iter().all(|x| x.is_finite()) {
        return Err(LoadedError::NonFinite { what: "tool_point" });
    }
    let mut j = Matrix6xX::zeros(arm.dof());
    let tip = arm.jacobian_into(q, &params.tool_point, &mut j)?;
    let point = tip * params.tool_point;
    let wrench = wrench.at(point);
    if !wrench.is_finite() {
        return Err(LoadedError::NonFinite {
            what: "wrench (overflow at the tool point)",
        });
    }
    let geometric =
        load_geometric_stiffness(arm, &j, &wrench.to_vector()).map_err(|e| match e {
            crate::equilibrium::EquilibriumError::DimensionMismatch {
                what,
                expected,
                found,
            } => LoadedError::DimensionMismatch {
                what,
                expected,
                found,
            },
            _ => LoadedError::NonFinite {
                what: "jacobian or load",
            },
        })?;
    Ok((j, point, wrench, geometric))
}

/// [`LoadedError::Buckling`] unless `‖t‖₁ ‖t⁻¹‖₁ ≤ max_cond` (an LU inverse: cheap for the joint counts of
/// arms); the 2-norm condition number and smallest singular value are computed for the error only.
fn check_tangent(t: &DMatrix<f64>, max_cond: f64) -> Result<(), LoadedError> {
    let cond1 = t
        .clone()
        .try_inverse()
        .filter(|i| i.iter().all(|x| x.is_finite()))
        .map_or(f64::INFINITY, |i| {
            norm1(t.as_slice(), t.nrows()) * norm1(i.as_slice(), t.nrows())
        });
    if cond1 <= max_cond {
        return Ok(());
    }
    let s = t.singular_values();
    let max = s.iter().copied().fold(0.0f64, f64::max);
    let min = s.iter().copied().fold(f64::INFINITY, f64::min);
    Err(LoadedError::Buckling {
        cond: if min > 0.0 { max / min } else { f64::INFINITY },
        min_singular_value: min,
    })
}

/// The 1-norm (largest column sum of magnitudes) of a column-major matrix with `rows` rows.
fn norm1(data: &[f64], rows: usize) -> f64 {
    data.chunks(rows.max(1))
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `C⁻¹` when `C` has full rank 6 (1-norm condition number at most `1e12`).
fn cartesian_inverse(c: &Compliance) -> Option<Stiffness> {
    c.try_inverse()
        .filter(|k| k.matrix.iter().all(|x| x.is_finite()))
        .filter(|k| norm1(c.matrix.as_slice(), 6) * norm1(k.matrix.as_slice(), 6) <= 1e12)
}
