//! The front door: one set of parameter checks, then the six-joint kernels, the seven-joint engine or the
//! n-joint route.

use super::{general, Arrangement, Synthesis, SynthesisParams, Target};
use crate::fast::{Engine6, Engine7, Matrix6x7, Synthesis7};
use crate::mapping::JointStiffness;
use crate::IsotropyError;
use nalgebra::{DMatrix, Matrix6, Matrix6xX, Point3};
use screw_core::SerialChain;

/// Which engine runs a posture.
// Read every posture: inline storage (no Box indirection) is the point.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub(super) enum Engine {
    /// Six joints: the fixed-size kernels (stack matrices, SIMD batch).
    Six(Engine6),
    /// Seven joints: the fixed-size 7-joint engine (stack matrices, no allocation per posture).
    Seven(Engine7),
    /// Any other joint count: the n-joint route.
    General,
}

/// Validated inputs (everything but the arm) and the engine chosen for the joint count.
#[derive(Debug, Clone)]
pub(super) struct Core {
    pub(super) kp: JointStiffness,
    pub(super) kp_joint: DMatrix<f64>,
    pub(super) target: Target,
    pub(super) arrangement: Arrangement,
    pub(super) params: SynthesisParams,
    /// The requested self-motion stiffness, resolved to `(n−6) × (n−6)`.
    pub(super) nullspace: Option<DMatrix<f64>>,
    pub(super) engine: Engine,
}

impl Core {
    /// The parameter checks of every entry point, then the engine for `n` joints.
    pub(super) fn new(
        n: usize,
        kp: &JointStiffness,
        target: &Target,
        arrangement: Arrangement,
        params: &SynthesisParams,
    ) -> Result<Self, IsotropyError> {
        let mut core = Self::new_n_joint(n, kp, target, arrangement, params)?;
        if n == 6 {
            core.engine = Engine::Six(Engine6::new(kp, target, arrangement, params)?);
        } else if n == 7 {
            core.engine = Engine::Seven(Engine7::new(kp, target, arrangement, params)?);
        }
        Ok(core)
    }

    /// The checks, with the n-joint route whatever `n`.
    pub(super) fn new_n_joint(
        n: usize,
        kp: &JointStiffness,
        target: &Target,
        arrangement: Arrangement,
        params: &SynthesisParams,
    ) -> Result<Self, IsotropyError> {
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
        kp.validate()?;
        for (what, value) in [
            ("max_cond", params.max_cond),
            ("max_cc_cond", params.max_cc_cond),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(IsotropyError::NonPositive { what, value });
            }
        }
        let nullspace = params
            .nullspace_stiffness
            .as_ref()
            .map(|k| k.resolve(n - 6))
            .transpose()?;
        Ok(Self {
            kp: kp.clone(),
            kp_joint: kp.to_matrix(),
            target: *target,
            arrangement,
            params: params.clone(),
            nullspace,
            engine: Engine::General,
        })
    }

    /// One posture of `arm` (whose joint count the core was built for).
    pub(super) fn synthesize(
        &self,
        arm: &SerialChain,
        q: &[f64],
    ) -> Result<Synthesis, IsotropyError> {
        match &self.engine {
            Engine::Six(e) => {
                let o = e.run_on_widest_target(arm, q, false)?;
                Ok(Synthesis::from_six(
                    &o,
                    e.target_at(&o)?,
                    self.kp_joint.clone(),
                    self.target.kind,
                    self.arrangement,
                ))
            }
            Engine::Seven(e) => Ok(self.seven_result(&e.run(arm, q)?)),
            Engine::General => {
                let mut j = Matrix6xX::zeros(arm.dof());
                let tip = arm.jacobian_into(q, &self.target.tool_point, &mut j)?;
                general::from_jacobian(j, tip * self.target.tool_point, self)
            }
        }
    }

    /// The synthesis from a Jacobian at `point`.
    fn synthesize_jacobian(
        &self,
        j: Matrix6xX<f64>,
        point: Point3<f64>,
    ) -> Result<Synthesis, IsotropyError> {
        match &self.engine {
            Engine::Six(e) => {
                let o = e.run_jacobian(Matrix6::from_fn(|r, c| j[(r, c)]), point, false)?;
                Ok(Synthesis::from_six(
                    &o,
                    e.target_at(&o)?,
                    self.kp_joint.clone(),
                    self.target.kind,
                    self.arrangement,
                ))
            }
            Engine::Seven(e) => {
                let o = e.run_jacobian(Matrix6x7::from_fn(|r, c| j[(r, c)]), point)?;
                Ok(self.seven_result(&o))
            }
            Engine::General => general::from_jacobian(j, point, self),
        }
    }

    /// The one result type from the seven-joint engine's.
    fn seven_result(&self, o: &Synthesis7) -> Synthesis {
        Synthesis::from_seven(
            o,
            self.kp_joint.clone(),
            self.target.kind,
            self.arrangement,
            self.nullspace.as_ref(),
        )
    }
}

/// Check the tool point of an arm-based entry point.
fn check_tool_point(target: &Target) -> Result<(), IsotropyError> {
    if target.tool_point.coords.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(IsotropyError::NonFinite { what: "tool point" })
    }
}

/// Synthesise the control stiffness of `arm` at posture `q` that gives the target compliance at the target's
/// tool point: the six-joint kernels for six joints, the n-joint route otherwise (see the module docs for the
/// formulas and for redundant arms). The [`crate::synthesis::Report`] is [`Synthesis::report`].
///
/// # Errors
/// [`IsotropyError::TooFewJoints`] for `n < 6`; [`IsotropyError::DimensionMismatch`] (`q`, `k_p`);
/// [`IsotropyError::NonFinite`]; the errors of [`JointStiffness::validate`] and
/// [`crate::synthesis::resolve_target`]; [`IsotropyError::NonPositive`] for `max_cond`, `max_cc_cond`;
/// [`IsotropyError::SingularPosture`] when `cond(J) > params.max_cond`; in the serial arrangement
/// [`IsotropyError::Singular`] when `C_c` is (near) singular.
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
/// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
/// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
/// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
/// let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
/// let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
/// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
/// let s = synthesize(&puma, &q, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel,
///                    &SynthesisParams::default()).unwrap();
/// assert!((s.k_p.matrix[(0, 0)] - 22809.98).abs() < 0.005); // Verotti et al. 2016 eq. 87
/// ```
pub fn synthesize(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Synthesis, IsotropyError> {
    let core = Core::new(arm.dof(), kp, target, arrangement, params)?;
    check_tool_point(target)?;
    core.synthesize(arm, q)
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
    Core::new(j.ncols(), kp, target, arrangement, params)?.synthesize_jacobian(j, point)
}

/// An arm, its passive joint stiffness, a target and the synthesis parameters, validated once; then
/// [`Synthesizer::synthesize`] / [`Synthesizer::synthesize_into`] per posture or
/// [`Synthesizer::synthesize_batch_into`] for many. Six and seven joints run fixed-size engines
/// ([`Synthesizer::synthesize_into`] allocates nothing), other joint counts the n-joint route.
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{Arrangement, SynthesisParams, Synthesizer, Target};
/// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
/// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
/// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
/// let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
/// let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
/// let f = Synthesizer::new(&puma, &kp, &Target::local(2.0e-3, 1.7e-3), Arrangement::Parallel,
///                          &SynthesisParams::default()).unwrap();
/// let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
/// let mut s = f.synthesize(&q).unwrap();
/// assert!((s.k_c.matrix[(0, 0)] + 22309.98).abs() < 0.005); // Verotti et al. 2016 eq. 88
/// assert!((s.kc_joint[(3, 3)] + 163.36).abs() < 0.005);     // eq. 89
/// // A control loop reuses the result: no allocation per posture.
/// f.synthesize_into(&[0.1, 0.3, -0.6, 0.5, 0.8, 1.1], &mut s).unwrap();
/// ```
#[derive(Debug, Clone)]
pub struct Synthesizer {
    pub(super) arm: SerialChain,
    pub(super) core: Core,
}

impl Synthesizer {
    /// Validate the inputs once: a valid `k_p` of the arm's size, positive thresholds, a finite tool point and,
    /// for the local kind, valid `c_d`, `c_r` (the screw kinds depend on `P` and are validated per posture).
    ///
    /// # Errors
    /// [`IsotropyError::TooFewJoints`] for `n < 6`; [`IsotropyError::DimensionMismatch`] for a `k_p` of another
    /// size; the errors of [`JointStiffness::validate`]; [`IsotropyError::NonPositive`] for `max_cond`,
    /// `max_cc_cond`; [`IsotropyError::NonFinite`] for the tool point or a `k_p` without a finite inverse; for
    /// the local kind the errors of [`crate::synthesis::resolve_target`].
    ///
    /// ```
    /// use isocomp::mapping::JointStiffness;
    /// use isocomp::synthesis::{Arrangement, SynthesisParams, Synthesizer, Target};
    /// use isocomp::IsotropyError;
    /// let arm7 = screw_core::SerialChain::from_dh(&[0.0; 7], &[0.1; 7], &[0.5; 7]).unwrap();
    /// let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    /// let err = Synthesizer::new(&arm7, &kp, &Target::local(1e-3, 1e-3), Arrangement::Parallel,
    ///                            &SynthesisParams::default()).unwrap_err();
    /// assert!(matches!(err, IsotropyError::DimensionMismatch { expected: 7, found: 6, .. }));
    /// // A bad local target is refused here for any joint count, not at the first posture.
    /// let kp7 = JointStiffness::diagonal(&[100.0; 7]).unwrap();
    /// let err = Synthesizer::new(&arm7, &kp7, &Target::local(-1e-3, 1e-3), Arrangement::Parallel,
    ///                            &SynthesisParams::default()).unwrap_err();
    /// assert!(matches!(err, IsotropyError::NonPositive { .. }));
    /// ```
    pub fn new(
        arm: &SerialChain,
        kp: &JointStiffness,
        target: &Target,
        arrangement: Arrangement,
        params: &SynthesisParams,
    ) -> Result<Self, IsotropyError> {
        let core = Core::new(arm.dof(), kp, target, arrangement, params)?;
        check_tool_point(target)?;
        if matches!(core.engine, Engine::General) && target.kind == super::IsotropyKind::Local {
            // The local target does not depend on the tool point: refuse a bad one here, as the fixed-size
            // engines do when they resolve it once, not at every posture.
            super::resolve_target(target, target.tool_point, params)?;
        }
        Ok(Self {
            arm: arm.clone(),
            core,
        })
    }

    /// The number of joints.
    ///
    /// ```
    /// # use isocomp::mapping::JointStiffness;
    /// # use isocomp::synthesis::{Arrangement, SynthesisParams, Synthesizer, Target};
    /// # let arm = screw_core::SerialChain::from_dh(&[0.0; 7], &[0.1; 7], &[0.5; 7]).unwrap();
    /// # let kp = JointStiffness::diagonal(&[100.0; 7]).unwrap();
    /// let f = Synthesizer::new(&arm, &kp, &Target::local(1e-3, 1e-3), Arrangement::Serial,
    ///                          &SynthesisParams::default()).unwrap();
    /// assert_eq!((f.dof(), f.arrangement()), (7, Arrangement::Serial));
    /// ```
    pub fn dof(&self) -> usize {
        self.arm.dof()
    }

    /// The arrangement this synthesizer was built for.
    pub fn arrangement(&self) -> Arrangement {
        self.core.arrangement
    }

    /// The target this synthesizer was built for.
    pub fn target(&self) -> &Target {
        &self.core.target
    }

    /// Synthesise at posture `q`. Allocates the result's dynamic matrices; [`Synthesizer::synthesize_into`]
    /// reuses them.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] / [`IsotropyError::NonFinite`] for `q`;
    /// [`IsotropyError::SingularPosture`] when `cond(J) > max_cond`; the errors of
    /// [`crate::synthesis::resolve_target`] for the screw kinds; serial: [`IsotropyError::Singular`] when
    /// `cond(C_c) > max_cc_cond`; [`IsotropyError::NonFinite`] when a finite input overflows.
    pub fn synthesize(&self, q: &[f64]) -> Result<Synthesis, IsotropyError> {
        self.core.synthesize(&self.arm, q)
    }

    /// [`Synthesizer::synthesize`] into `out`, overwritten only on success. For six and seven joints nothing is
    /// allocated when `out` already holds a result of the same joint count (the control-loop form); other joint
    /// counts allocate.
    ///
    /// # Errors
    /// As [`Synthesizer::synthesize`]; `out` is left as it was.
    pub fn synthesize_into(&self, q: &[f64], out: &mut Synthesis) -> Result<(), IsotropyError> {
        match &self.core.engine {
            super::synthesizer::Engine::Six(e) => e.run_then_on_widest_target(&self.arm, q, |o| {
                out.write_six(
                    o,
                    e.target_at(o)?,
                    &self.core.kp_joint,
                    self.core.target.kind,
                    self.core.arrangement,
                );
                Ok(())
            }),
            super::synthesizer::Engine::Seven(e) => {
                let o = e.run(&self.arm, q)?;
                out.write_seven(
                    &o,
                    &self.core.kp_joint,
                    self.core.target.kind,
                    self.core.arrangement,
                    self.core.nullspace.as_ref(),
                );
                Ok(())
            }
            super::synthesizer::Engine::General => {
                *out = self.synthesize(q)?;
                Ok(())
            }
        }
    }
}
