//! The one result type of the synthesis, and what is computed from it on demand: the realisation in joint
//! space and the report.

use super::{nullspace, report, Arrangement, IsotropyKind, Report, ResolvedTarget};
use crate::classify::ClassifyParams;
use crate::fast::{Out6, Synthesis7};
use crate::mapping::{cartesian_compliance_general, jacobian_cond};
use crate::IsotropyError;
use nalgebra::{DMatrix, Matrix6, Matrix6xX, Point3};
use screw_core::{Compliance, Stiffness};

/// Everything a synthesis computes, at the tool point `P` (base coordinates); Cartesian matrices linear-first.
/// The same type for every joint count and every entry point; the realised compliance
/// ([`Synthesis::realise`]) and the checks ([`Synthesis::report`]) are computed on demand.
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
/// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
/// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
/// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
/// let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
/// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
/// let s = synthesize(&puma, &[0.1, 0.4, -0.7, 0.5, 0.8, 1.1], &kp, &Target::local(2e-3, 1.7e-3),
///                    Arrangement::Serial, &SynthesisParams::default()).unwrap();
/// // Serial arrangement: C_p + C_c is the target compliance diag(c_d I, c_r I).
/// let c = s.c_p.matrix + s.c_c.unwrap().matrix;
/// assert!((c[(0, 0)] - 2e-3).abs() < 1e-15 && (c[(4, 4)] - 1.7e-3).abs() < 1e-15);
/// assert!(s.cond >= s.jacobian_cond());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesis {
    /// The 6×n Jacobian at `P` (`[δp_P; δθ] = J δq`).
    pub j: Matrix6xX<f64>,
    /// `P` in base coordinates.
    pub point: Point3<f64>,
    /// The resolved target (`K_target`, `C_target`, screw data) at `P`.
    pub target: ResolvedTarget,
    /// Passive Cartesian compliance `C_p = J k_p⁻¹ Jᵀ`.
    pub c_p: Compliance,
    /// Passive Cartesian stiffness `K_p = C_p⁻¹` (eq. 51–54).
    pub k_p: Stiffness,
    /// Cartesian control stiffness `K_c` (parallel `K_target − K_p`, serial `C_c⁻¹`).
    pub k_c: Stiffness,
    /// Serial arrangement: the Cartesian control compliance `C_c = C_target − C_p`; `None` for parallel.
    pub c_c: Option<Compliance>,
    /// The passive joint stiffness `k_p` (n×n).
    pub kp_joint: DMatrix<f64>,
    /// The joint control stiffness `k_c = Jᵀ K_c J` (eq. 70), n×n.
    pub kc_joint: DMatrix<f64>,
    /// The condition figure of the refusal test, `≥ cond₂(J)`: for six joints the bound `‖J‖_F ‖J⁻¹‖_F`
    /// (`cond₂ ≤ cond ≤ 6 cond₂`), for seven joints the bound `sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p))`, each replaced
    /// by the exact `cond₂(J)` where it could not decide; for other joint counts the exact `cond₂(J)`.
    /// [`Synthesis::jacobian_cond`] is always exact.
    pub cond: f64,
    /// The kind that was synthesised.
    pub kind: IsotropyKind,
    /// The arrangement of control and passive stiffness.
    pub arrangement: Arrangement,
    /// Redundant arms: the requested self-motion stiffness `K_n = Nᵀ k N` (`(n−6) × (n−6)`, in the coordinates of
    /// [`crate::synthesis::null_basis`]) that the control realises; `None` when none was requested
    /// ([`crate::synthesis::SynthesisParams::nullspace_stiffness`]). In the parallel arrangement `kc_joint`
    /// already holds its terms; in the serial one [`Synthesis::realise`] adds the null-space term to the joint
    /// control compliance.
    pub nullspace_stiffness: Option<DMatrix<f64>>,
}

/// The control realised in joint space, and the compliance the arm then shows (see the module docs of
/// [`crate::synthesis`] for the formulas and for redundant arms).
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
/// let arm = screw_core::SerialChain::from_dh(&[0.0; 7], &[0.3, 0.2, 0.1, 0.05, 0.1, 0.0, 0.1],
///     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.8, 0.0]).unwrap();
/// let kp = JointStiffness::diagonal(&[100.0; 7]).unwrap();
/// let q = [0.3, 0.5, 0.7, 0.2, 0.9, 0.4, 0.6];
/// let s = synthesize(&arm, &q, &kp, &Target::local(1e-2, 1e-2), Arrangement::Serial,
///                    &SynthesisParams { max_cond: 1e9, ..Default::default() }).unwrap();
/// let r = s.realise().unwrap();
/// assert!((r.c.matrix - s.target.compliance.matrix).amax() < 1e-9 * 1e-2);
/// assert_eq!(r.total_joint.nrows(), 7);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Realisation {
    /// The compliance the arm shows at `P`: parallel `J (k_p + k_c)⁻¹ Jᵀ`, serial `J (k_p⁻¹ + c_c,joint) Jᵀ`.
    pub c: Compliance,
    /// `K = C⁻¹`.
    pub k: Stiffness,
    /// Serial arrangement: the joint control compliance `J_w⁺ C_c J_w⁺ᵀ`, `J_w⁺ = k_p⁻¹ Jᵀ K_p` (`= k_c⁻¹` for
    /// n = 6); `None` for parallel.
    pub cc_joint: Option<DMatrix<f64>>,
    /// The total joint stiffness: parallel `k_p + k_c`, serial `(k_p⁻¹ + c_c,joint)⁻¹`.
    pub total_joint: DMatrix<f64>,
}

impl Synthesis {
    /// The exact 2-norm condition number of `J`, as [`crate::mapping::jacobian_cond`] computes it (about a
    /// microsecond: call it when the value is needed).
    ///
    /// ```
    /// # use isocomp::mapping::JointStiffness;
    /// # use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
    /// # let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.3, 0.2, 0.1, 0.0, 0.0, 0.1],
    /// #     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.0]).unwrap();
    /// # let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// let s = synthesize(&arm, &[0.3, 0.5, 0.7, 0.2, 0.9, 0.4], &kp, &Target::local(1e-2, 1e-2),
    ///     Arrangement::Parallel, &SynthesisParams { max_cond: 1e9, ..Default::default() }).unwrap();
    /// let cond = s.jacobian_cond();
    /// assert!(cond <= s.cond && s.cond <= 6.0 * cond);
    /// ```
    pub fn jacobian_cond(&self) -> f64 {
        if self.j.ncols() == 6 {
            // The same Gram matrix, eigen-solver and threshold on stack storage.
            crate::fast::exact_jacobian_cond(&Matrix6::from_fn(|r, c| self.j[(r, c)]))
        } else {
            jacobian_cond(&self.j)
        }
    }

    /// The realisation of the control in joint space and the compliance the arm then shows.
    ///
    /// # Errors
    /// [`IsotropyError::Singular`] when the total joint stiffness, the total joint compliance, the passive `C_p`
    /// or the realised compliance cannot be inverted; [`IsotropyError::NonFinite`] when a finite result overflows.
    pub fn realise(&self) -> Result<Realisation, IsotropyError> {
        let (j, point) = (&self.j, self.point);
        let (cc_joint, total_joint, c) = match self.arrangement {
            Arrangement::Parallel => {
                let total = &self.kp_joint + &self.kc_joint;
                let c = cartesian_compliance_general(j, &total, point).map_err(|_| {
                    IsotropyError::Singular {
                        what: "total joint stiffness k_p + k_c",
                        cond: f64::INFINITY,
                    }
                })?;
                (None, total, c)
            }
            Arrangement::Serial => {
                let kp = &self.kp_joint;
                let diagonal =
                    (0..kp.nrows()).all(|r| (0..kp.ncols()).all(|c| r == c || kp[(r, c)] == 0.0));
                let kp_inv = if diagonal {
                    DMatrix::from_diagonal(&kp.diagonal().map(|x| 1.0 / x))
                } else {
                    kp.clone()
                        .try_inverse()
                        .ok_or(IsotropyError::NotPositiveDefinite {
                            what: "joint stiffness",
                        })?
                };
                let chol = self.c_p.matrix.cholesky().ok_or(IsotropyError::Singular {
                    what: "passive compliance C_p",
                    cond: f64::INFINITY,
                })?;
                // The k_p-weighted pseudo-inverse J_w⁺ = k_p⁻¹ Jᵀ C_p⁻¹; its transpose C_p⁻¹ J k_p⁻¹ is solved with
                // the Cholesky factor of C_p (rather than multiplied by K_p) so that J J_w⁺ = I holds to
                // ε·cond(C_p), not ε·cond(C_p)².
                let jw_pinv_t: Matrix6xX<f64> = chol.solve(&(j * &kp_inv));
                let cc = self.c_c.map(|m| m.matrix).unwrap_or_else(Matrix6::zeros);
                let mut cc_joint: DMatrix<f64> = jw_pinv_t.transpose() * cc * &jw_pinv_t;
                if let Some(kn) = &self.nullspace_stiffness {
                    let default_total =
                        (&kp_inv + &cc_joint)
                            .try_inverse()
                            .ok_or(IsotropyError::Singular {
                                what: "total joint compliance k_p^-1 + c_c,joint",
                                cond: f64::INFINITY,
                            })?;
                    cc_joint = nullspace::serial_control_compliance(
                        &cc_joint,
                        &default_total,
                        &nullspace::null_basis(j),
                        kn,
                    )?;
                }
                let total_compliance = &kp_inv + &cc_joint;
                let jc: Matrix6<f64> = j * &total_compliance * j.transpose();
                let total = total_compliance
                    .try_inverse()
                    .ok_or(IsotropyError::Singular {
                        what: "total joint compliance k_p^-1 + c_c,joint",
                        cond: f64::INFINITY,
                    })?;
                (Some(cc_joint), total, Compliance::new(jc, point))
            }
        };
        let k = c.try_inverse().ok_or(IsotropyError::Singular {
            what: "realised compliance",
            cond: f64::INFINITY,
        })?;
        let finite = |m: &[f64]| m.iter().all(|x| x.is_finite());
        if !(finite(c.matrix.as_slice())
            && finite(k.matrix.as_slice())
            && finite(total_joint.as_slice())
            && cc_joint.as_ref().is_none_or(|m| finite(m.as_slice())))
        {
            return Err(IsotropyError::NonFinite {
                what: "realisation (overflow)",
            });
        }
        Ok(Realisation {
            c,
            k,
            cc_joint,
            total_joint,
        })
    }

    /// The checks a user should read before trusting the control ([`Report`]), computed from this result:
    /// the realisation ([`Synthesis::realise`]), the exact `cond(J)`, the parallelism checks on the realised
    /// compliance with the tolerances `params`, the eigenvalues of the total joint stiffness and the
    /// symmetric/skew split of the control.
    ///
    /// # Errors
    /// The errors of [`Synthesis::realise`] and of [`crate::classify::classify`];
    /// [`IsotropyError::NonFinite`] when the eigenvalues overflow.
    ///
    /// ```
    /// use isocomp::classify::ClassifyParams;
    /// use isocomp::mapping::JointStiffness;
    /// use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
    /// # let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    /// # let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    /// # let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    /// # let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
    /// # let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    /// # let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
    /// let s = synthesize(&puma, &q, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel,
    ///                    &SynthesisParams::default()).unwrap();
    /// let r = s.report(&ClassifyParams::default()).unwrap();
    /// assert!(r.all_checks_hold && r.stable && r.target_residual < 1e-12);
    /// ```
    pub fn report(&self, params: &ClassifyParams) -> Result<Report, IsotropyError> {
        let r = self.realise()?;
        let mut report = report::build(
            self.kind,
            self.arrangement,
            self.jacobian_cond(),
            &self.target,
            &r.c,
            &r.total_joint,
            &self.k_c.matrix,
            &self.kc_joint,
            params,
        )?;
        // Redundant arms: the self-motion stiffness N^T k N of the realised total joint stiffness.
        report.self_motion_stiffness = (self.j.ncols() > 6).then(|| {
            nullspace::self_motion_stiffness(&nullspace::null_basis(&self.j), &r.total_joint)
        });
        Ok(report)
    }

    /// The result of the six-joint engine, with the passive joint stiffness `kp_joint`.
    pub(crate) fn from_six(
        o: &Out6,
        target: ResolvedTarget,
        kp_joint: DMatrix<f64>,
        kind: IsotropyKind,
        arrangement: Arrangement,
    ) -> Self {
        Self {
            j: Matrix6xX::from_column_slice(o.j.as_slice()),
            point: o.point,
            target,
            c_p: o.c_p,
            k_p: o.k_p,
            k_c: o.k_c,
            c_c: o.c_c,
            kp_joint,
            kc_joint: DMatrix::from_column_slice(6, 6, o.kc_joint.as_slice()),
            cond: o.cond_frobenius,
            kind,
            arrangement,
            nullspace_stiffness: None,
        }
    }

    /// Overwrite with the result of the six-joint engine: no allocation when `self` already has six joints.
    #[inline(always)]
    pub(crate) fn write_six(
        &mut self,
        o: &Out6,
        target: ResolvedTarget,
        kp_joint: &DMatrix<f64>,
        kind: IsotropyKind,
        arrangement: Arrangement,
    ) {
        if self.j.ncols() != 6 || self.kc_joint.shape() != (6, 6) || self.kp_joint.shape() != (6, 6)
        {
            *self = Self::from_six(o, target, kp_joint.clone(), kind, arrangement);
            return;
        }
        // Both column-major with 36 entries: slice copies (the generic `copy_from` walks entry by entry).
        self.j.as_mut_slice().copy_from_slice(o.j.as_slice());
        self.point = o.point;
        self.target = target;
        self.c_p = o.c_p;
        self.k_p = o.k_p;
        self.k_c = o.k_c;
        self.c_c = o.c_c;
        self.kp_joint
            .as_mut_slice()
            .copy_from_slice(kp_joint.as_slice());
        self.kc_joint
            .as_mut_slice()
            .copy_from_slice(o.kc_joint.as_slice());
        self.cond = o.cond_frobenius;
        self.kind = kind;
        self.arrangement = arrangement;
        self.nullspace_stiffness = None;
    }

    /// The result of the seven-joint engine, with the passive joint stiffness `kp_joint` and the requested
    /// self-motion stiffness `kn`.
    pub(crate) fn from_seven(
        o: &Synthesis7,
        kp_joint: DMatrix<f64>,
        kind: IsotropyKind,
        arrangement: Arrangement,
        kn: Option<&DMatrix<f64>>,
    ) -> Self {
        Self {
            j: Matrix6xX::from_fn(7, |r, c| o.j[(r, c)]),
            point: o.point,
            target: o.target,
            c_p: o.c_p,
            k_p: o.k_p,
            k_c: o.k_c,
            c_c: o.c_c,
            kp_joint,
            kc_joint: DMatrix::from_fn(7, 7, |r, c| o.kc_joint[(r, c)]),
            cond: o.cond_bound,
            kind,
            arrangement,
            nullspace_stiffness: kn.cloned(),
        }
    }

    /// Overwrite with the result of the seven-joint engine: no allocation when `self` already has seven joints
    /// (and, with a request, a self-motion stiffness of the same size).
    pub(crate) fn write_seven(
        &mut self,
        o: &Synthesis7,
        kp_joint: &DMatrix<f64>,
        kind: IsotropyKind,
        arrangement: Arrangement,
        kn: Option<&DMatrix<f64>>,
    ) {
        if self.j.ncols() != 7 || self.kc_joint.shape() != (7, 7) || self.kp_joint.shape() != (7, 7)
        {
            *self = Self::from_seven(o, kp_joint.clone(), kind, arrangement, kn);
            return;
        }
        self.j.copy_from(&o.j);
        self.point = o.point;
        self.target = o.target;
        self.c_p = o.c_p;
        self.k_p = o.k_p;
        self.k_c = o.k_c;
        self.c_c = o.c_c;
        self.kp_joint.copy_from(kp_joint);
        self.kc_joint.copy_from(&o.kc_joint);
        self.cond = o.cond_bound;
        self.kind = kind;
        self.arrangement = arrangement;
        match (&mut self.nullspace_stiffness, kn) {
            (Some(a), Some(b)) if a.shape() == b.shape() => a.copy_from(b),
            (slot, b) => *slot = b.cloned(),
        }
    }
}
