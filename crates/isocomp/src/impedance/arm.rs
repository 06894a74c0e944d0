//! The spatial impedance controller for real arms: a null-space task for redundant arms and damping designed
//! from the task-space inertia, on top of [`ImpedanceController`] (eq. 41).
//!
//! ```text
//! τ = τ_41 − Jᵀ D(q) (V_r − V_v) + (I − Jᵀ J^{#ᵀ}) τ_0
//! τ_0 = −K_n (q − q_rest) − D_n q̇                                  (joint spring and damper, diagonal)
//! J^#  = Jᵀ (J Jᵀ + P)⁻¹                                           (kinematic, no M given)
//! J^#  = M⁻¹ Jᵀ Λ,  Λ = (J M⁻¹ Jᵀ + P)⁻¹                            (dynamically consistent, Khatib 1987)
//! ```
//!
//! `τ_41` is the controller of eq. 41 with its own [`DampingLaw`](super::DampingLaw); `D(q)` is the
//! inertia-aware damping of [`TaskDamping`] (it needs `M(q)`) acting on the end-effector twist relative to the
//! virtual frame's, `V_r − V_v = [ṗ_r − R_v v_v; ω_r − R_v ω_v]` (world axes, at `p_r`); `P` is the
//! regularisation of [`task_space_inertia`](super::task_space_inertia). With `ρ_rel = 0`,
//! `J^{#ᵀ} (I − Jᵀ J^{#ᵀ}) = 0`: the null-space torque exerts no wrench at the tool (for the dynamically
//! consistent inverse: it causes no tool acceleration), and for any joint velocity `q̇ = J^# V` of a pure task
//! motion it does no work.
//!
//! Passivity: with `H_v` at rest, no external wrench and gravity compensated, the arm's kinetic energy `T`
//! and the spring's stored energy `U` obey `d(T + U)/dt = −q̇ᵀ τ_damp − V_rᵀ D V_r + q̇ᵀ (I − Jᵀ J^{#ᵀ}) τ_0`;
//! with a null-space damper only (`K_n = 0`) every term is `≤ 0`. A projected null-space *spring* is not the
//! gradient of a potential, so with `K_n ≠ 0` the closed loop is passive in practice but not by construction.
//!
//! The tick allocates nothing: [`ArmWorkspace`] holds every buffer (`n × n` for the factor of `M`, `n × 6` for
//! `M⁻¹ Jᵀ`).

use super::control::{ControlInput, ControlWorkspace, ImpedanceController, TickReport};
use super::frames::{all_finite, rotation_matrix};
use super::inertia::{
    check_inertia, check_rho, constant_ratio_kernel, double_diagonalization_kernel,
    double_diagonalization_with, j_times, regularised_factor, solve_with_inertia, transpose_into,
    DampingDesign, StiffnessRoots, TaskDamping,
};
use super::ImpedanceError;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Matrix6, Matrix6xX, Point3, Vector6};
use screw_core::Wrench;

/// The joint-space task `τ_0 = −K_n (q − q_rest) − D_n q̇` projected into the null space of the tool task.
#[derive(Debug, Clone, PartialEq)]
pub struct NullSpaceTask {
    rest: Vec<f64>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
}

fn check_non_negative(v: &[f64], what: &'static str) -> Result<(), ImpedanceError> {
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(ImpedanceError::NonFinite { what });
        }
        if value < 0.0 {
            return Err(ImpedanceError::Negative { what, index, value });
        }
    }
    Ok(())
}

impl NullSpaceTask {
    /// A joint spring of stiffnesses `stiffness` [N·m/rad] toward `rest` and a joint damper `damping`
    /// [N·m·s/rad] (diagonal, all `≥ 0`, the same length).
    ///
    /// # Errors
    /// [`ImpedanceError::DimensionMismatch`], [`ImpedanceError::NonFinite`], [`ImpedanceError::Negative`].
    ///
    /// ```
    /// use isocomp::impedance::NullSpaceTask;
    /// let t = NullSpaceTask::new(vec![0.0; 7], vec![50.0; 7], vec![5.0; 7])?;
    /// assert_eq!(t.rest().len(), 7);
    /// # Ok::<(), isocomp::impedance::ImpedanceError>(())
    /// ```
    pub fn new(
        rest: Vec<f64>,
        stiffness: Vec<f64>,
        damping: Vec<f64>,
    ) -> Result<Self, ImpedanceError> {
        let n = rest.len();
        for (what, len) in [
            ("null-space stiffness", stiffness.len()),
            ("null-space damping", damping.len()),
        ] {
            if len != n {
                return Err(ImpedanceError::DimensionMismatch {
                    what,
                    expected: n,
                    found: len,
                });
            }
        }
        if !all_finite(&rest) {
            return Err(ImpedanceError::NonFinite {
                what: "rest posture",
            });
        }
        check_non_negative(&stiffness, "null-space stiffness")?;
        check_non_negative(&damping, "null-space damping")?;
        Ok(Self {
            rest,
            stiffness,
            damping,
        })
    }

    /// `q_rest`.
    pub fn rest(&self) -> &[f64] {
        &self.rest
    }

    /// `diag(K_n)`.
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }

    /// `diag(D_n)`.
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }

    /// `τ_0 = −K_n (q − q_rest) − D_n q̇` into `out` (lengths checked by the caller).
    #[inline(always)]
    fn torque_into(&self, q: &[f64], qdot: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = -self.stiffness[i] * (q[i] - self.rest[i]) - self.damping[i] * qdot[i];
        }
    }
}

/// Scratch memory of [`ArmImpedanceController::torque_into`]: allocate once, reuse every tick.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmWorkspace {
    control: ControlWorkspace,
    factor: DMatrix<f64>,
    x: DMatrix<f64>,
    null_torque: DVector<f64>,
    lambda: Matrix6<f64>,
    damping: Matrix6<f64>,
}

impl ArmWorkspace {
    /// Buffers for an `n`-joint arm.
    pub fn new(dof: usize) -> Self {
        Self {
            control: ControlWorkspace::new(dof),
            factor: DMatrix::zeros(dof, dof),
            x: DMatrix::zeros(dof, 6),
            null_torque: DVector::zeros(dof),
            lambda: Matrix6::zeros(),
            damping: Matrix6::zeros(),
        }
    }

    /// The Jacobian of the last tick (world axes at `p_r`, linear-first).
    pub fn jacobian(&self) -> &Matrix6xX<f64> {
        self.control.jacobian()
    }

    /// The projected null-space torque `(I − Jᵀ J^{#ᵀ}) τ_0` of the last tick (zero without a null-space task).
    pub fn null_space_torque(&self) -> &DVector<f64> {
        &self.null_torque
    }

    /// The (regularised) task-space inertia `Λ` of the last tick (computed when [`TaskDamping`] is set; zero
    /// otherwise).
    pub fn task_inertia(&self) -> &Matrix6<f64> {
        &self.lambda
    }

    /// The inertia-aware damping `D(q)` of the last tick (zero without [`TaskDamping`]).
    pub fn task_damping(&self) -> &Matrix6<f64> {
        &self.damping
    }
}

/// What one tick of [`ArmImpedanceController`] computed (world axes, at `p_r`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmTickReport {
    /// The report of the eq. 41 controller underneath.
    pub base: TickReport,
    /// The inertia-aware damping wrench `D (V_r − V_v)` (zero without [`TaskDamping`]).
    pub task_damping_wrench: Wrench,
}

/// A spatial impedance controller for a real arm: eq. 41, inertia-aware damping and a null-space task.
///
/// ```
/// use nalgebra::{DMatrix, Point3, Rotation3, Vector3, Vector6};
/// use screw_core::Wrench;
/// use isocomp::examples;
/// use isocomp::impedance::*;
/// let panda = examples::panda();
/// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(800.0), Vector3::new(20.0, 15.0, 10.0))?;
/// let base = ImpedanceController::new(panda.arm.clone(), c, DampingLaw::None, 1.0)?;
/// let ns = NullSpaceTask::new(panda.q.clone(), vec![50.0; 7], vec![5.0; 7])?;
/// let ctl = ArmImpedanceController::new(base, Some(ns), Some(TaskDamping::ConstantRatio(1.0)), DEFAULT_REGULARISATION)?;
/// let mut ws = ctl.workspace();
/// let h_v = ctl.controller().chain().base_from_tip(&panda.q)?;
/// let mut q = panda.q.clone();
/// q[2] += 0.1; // the elbow swung out, the tool (almost) where it should be
/// let input = ControlInput {
///     q: &q, qdot: &[0.0; 7], virtual_frame: MovingFrame::at_rest(h_v),
///     sensed_wrench: Wrench::zero(Point3::origin()), gravity_compensation: None, friction_compensation: None,
/// };
/// let m = DMatrix::<f64>::identity(7, 7) * 0.5; // M(q) from the user's dynamics library
/// let mut tau = [0.0; 7];
/// ctl.torque_into(&input, Some(&m), &mut ws, &mut tau)?;
/// // The null-space part pulls the elbow back without pushing the tool: J^{#ᵀ} τ_ns = 0 (up to ρ).
/// let j = ws.jacobian().clone();
/// let jsharp_t = ws.task_inertia() * &j * m.clone().try_inverse().unwrap();
/// assert!((jsharp_t * ws.null_space_torque()).norm() < 1e-3 * ws.null_space_torque().norm());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ArmImpedanceController {
    controller: ImpedanceController,
    null_space: Option<NullSpaceTask>,
    task_damping: Option<TaskDamping>,
    regularisation: f64,
}

impl ArmImpedanceController {
    /// The controller `controller` (eq. 41), with an optional null-space task, an optional inertia-aware
    /// damping (then every tick needs `M(q)`), and the relative regularisation `ρ_rel` of `J M⁻¹ Jᵀ`
    /// ([`DEFAULT_REGULARISATION`](crate::impedance::DEFAULT_REGULARISATION); `0` for the raw inverse).
    ///
    /// # Errors
    /// [`ImpedanceError::DimensionMismatch`] unless the null-space task has one entry per joint;
    /// [`ImpedanceError::NonPositive`] / [`ImpedanceError::NonFinite`] for a damping ratio;
    /// [`ImpedanceError::Negative`] / [`ImpedanceError::NonFinite`] for `ρ_rel`.
    pub fn new(
        controller: ImpedanceController,
        null_space: Option<NullSpaceTask>,
        task_damping: Option<TaskDamping>,
        regularisation: f64,
    ) -> Result<Self, ImpedanceError> {
        check_rho(regularisation)?;
        if let Some(ns) = &null_space {
            let n = controller.chain().dof();
            if ns.rest.len() != n {
                return Err(ImpedanceError::DimensionMismatch {
                    what: "null-space task",
                    expected: n,
                    found: ns.rest.len(),
                });
            }
        }
        if let Some(td) = &task_damping {
            td.check()?;
        }
        Ok(Self {
            controller,
            null_space,
            task_damping,
            regularisation,
        })
    }

    /// The eq. 41 controller underneath.
    pub fn controller(&self) -> &ImpedanceController {
        &self.controller
    }

    /// Mutable access to it (e.g. [`ImpedanceController::set_compliance`] for a stiffness schedule).
    pub fn controller_mut(&mut self) -> &mut ImpedanceController {
        &mut self.controller
    }

    /// The null-space task.
    pub fn null_space(&self) -> Option<&NullSpaceTask> {
        self.null_space.as_ref()
    }

    /// The inertia-aware damping design.
    pub fn task_damping(&self) -> Option<&TaskDamping> {
        self.task_damping.as_ref()
    }

    /// `ρ_rel`.
    pub fn regularisation(&self) -> f64 {
        self.regularisation
    }

    /// Scratch memory sized for this arm.
    pub fn workspace(&self) -> ArmWorkspace {
        ArmWorkspace::new(self.controller.chain().dof())
    }

    /// `K^±½` of the compliance's stiffness at equilibrium `blockdiag(K_t, R_v diag(λ2+λ3, λ3+λ1, λ1+λ2) R_vᵀ)`
    /// (eq. 54), in closed form.
    fn roots(&self, r_v: &Matrix3<f64>) -> StiffnessRoots {
        let c = self.controller.compliance();
        StiffnessRoots::block(
            c.principal_directions().matrix(),
            c.translational_stiffnesses(),
            r_v,
            &c.effective_rotational_stiffnesses(),
        )
    }

    /// The damping design at posture `q` for the virtual frame `h_v` and inertia `m`, with its modes (for
    /// analysis: the tick computes the same matrix). `ζ = 1` on every mode when no [`TaskDamping`] is set.
    ///
    /// # Errors
    /// As [`ArmImpedanceController::torque_into`].
    pub fn damping_design(
        &self,
        q: &[f64],
        h_v: &Isometry3<f64>,
        m: &DMatrix<f64>,
    ) -> Result<DampingDesign, ImpedanceError> {
        super::frames::check_pose(h_v, "H_v")?;
        let n = self.controller.chain().dof();
        check_inertia(m, n)?;
        let mut j = Matrix6xX::zeros(n);
        self.controller
            .chain()
            .jacobian_into(q, &Point3::origin(), &mut j)?;
        let lambda = super::inertia::task_space_inertia(&j, m, self.regularisation)?;
        let roots = self.roots(&rotation_matrix(h_v));
        let mut design = double_diagonalization_kernel(&roots, &lambda, &Vector6::repeat(1.0));
        match self.task_damping {
            Some(TaskDamping::DoubleDiagonalization(z)) => {
                design = double_diagonalization_kernel(&roots, &lambda, &z)
            }
            Some(TaskDamping::ConstantRatio(z)) => {
                design.matrix = constant_ratio_kernel(&roots, &lambda, z)
            }
            None => {}
        }
        Ok(design)
    }

    /// One control tick into `out`: eq. 41 (the controller's own damping law included), minus the
    /// inertia-aware damping `Jᵀ D(q)(V_r − V_v)`, plus the projected null-space torque. `inertia` is the
    /// joint-space inertia `M(q)` (symmetric positive definite `n × n`, e.g. Pinocchio's `crba` or MuJoCo's
    /// `mj_fullM`); without it the null space uses the kinematic pseudo-inverse. No heap allocation.
    ///
    /// # Errors
    /// As [`ImpedanceController::torque_into`]; [`ImpedanceError::InertiaRequired`] when [`TaskDamping`] is set
    /// and `inertia` is `None`; for `M`: [`ImpedanceError::DimensionMismatch`], [`ImpedanceError::NonFinite`],
    /// [`ImpedanceError::NotSymmetric`], [`ImpedanceError::NotPositiveDefinite`]; [`ImpedanceError::Singular`]
    /// when `ρ_rel = 0` at a singular posture.
    pub fn torque_into(
        &self,
        input: &ControlInput<'_>,
        inertia: Option<&DMatrix<f64>>,
        ws: &mut ArmWorkspace,
        out: &mut [f64],
    ) -> Result<ArmTickReport, ImpedanceError> {
        let n = self.controller.chain().dof();
        if let Some(m) = inertia {
            check_inertia(m, n)?;
        } else if self.task_damping.is_some() {
            return Err(ImpedanceError::InertiaRequired {
                what: "inertia-aware damping",
            });
        }
        if ws.x.nrows() != n || ws.factor.nrows() != n || ws.null_torque.len() != n {
            *ws = ArmWorkspace::new(n);
        }
        let base = self.controller.torque_into(input, &mut ws.control, out)?;
        let p_r = base.world_from_tool.translation.vector;
        let mut task_damping_wrench = Wrench::zero(Point3::from(p_r));
        ws.null_torque.fill(0.0);
        ws.damping.fill(0.0);
        ws.lambda.fill(0.0);
        let needs_lambda = self.null_space.is_some() || self.task_damping.is_some();
        if !needs_lambda {
            return Ok(ArmTickReport {
                base,
                task_damping_wrench,
            });
        }
        let j = ws.control.jacobian().as_slice();
        transpose_into(j, &mut ws.x);
        if let Some(m) = inertia {
            solve_with_inertia(m, &mut ws.factor, &mut ws.x)?;
        }
        let a = j_times(j, &ws.x);
        let chol = regularised_factor(&a, self.regularisation)?;
        if let Some(td) = &self.task_damping {
            // Λ itself is needed only by the damping design; the null space solves with the factor.
            ws.lambda = chol.inverse();
            let h_v = &input.virtual_frame.pose;
            let r_v = rotation_matrix(h_v);
            let roots = self.roots(&r_v);
            ws.damping = match td {
                TaskDamping::DoubleDiagonalization(z) => {
                    double_diagonalization_with(&roots, &ws.lambda, z, false).matrix
                }
                TaskDamping::ConstantRatio(z) => constant_ratio_kernel(&roots, &ws.lambda, *z),
            };
            let (v_v, w_v) = input.virtual_frame.body_velocity();
            let v = &base.tool_velocity;
            let mut rel = Vector6::zeros();
            rel.fixed_rows_mut::<3>(0)
                .copy_from(&(v.linear - r_v * v_v));
            rel.fixed_rows_mut::<3>(3)
                .copy_from(&(v.angular - r_v * w_v));
            let w = ws.damping * rel;
            task_damping_wrench = Wrench::from_vector(&w, Point3::from(p_r));
            for (o, col) in out.iter_mut().zip(j.chunks_exact(6)) {
                *o -= col.iter().zip(w.iter()).map(|(a, b)| a * b).sum::<f64>();
            }
        }
        if let Some(ns) = &self.null_space {
            let tau0 = ws.null_torque.as_mut_slice();
            ns.torque_into(input.q, input.qdot, tau0);
            // z = J M⁻¹ τ_0 = Xᵀ τ_0 (X = M⁻¹ Jᵀ, or Jᵀ), u = Λ z, τ_ns = τ_0 − Jᵀ u.
            let mut z = Vector6::zeros();
            for c in 0..6 {
                let xc = &ws.x.as_slice()[c * n..(c + 1) * n];
                z[c] = xc.iter().zip(tau0.iter()).map(|(a, b)| a * b).sum();
            }
            let u = chol.solve(&z);
            for ((t, col), o) in tau0.iter_mut().zip(j.chunks_exact(6)).zip(out.iter_mut()) {
                *t -= col.iter().zip(u.iter()).map(|(a, b)| a * b).sum::<f64>();
                *o += *t;
            }
        }
        if !all_finite(out) {
            return Err(ImpedanceError::NonFinite {
                what: "torque (overflow)",
            });
        }
        Ok(ArmTickReport {
            base,
            task_damping_wrench,
        })
    }

    /// [`ArmImpedanceController::torque_into`] returning a new vector (allocates; for scripts and tests).
    ///
    /// # Errors
    /// As [`ArmImpedanceController::torque_into`].
    pub fn torque(
        &self,
        input: &ControlInput<'_>,
        inertia: Option<&DMatrix<f64>>,
    ) -> Result<DVector<f64>, ImpedanceError> {
        let mut ws = self.workspace();
        let mut out = DVector::zeros(self.controller.chain().dof());
        self.torque_into(input, inertia, &mut ws, out.as_mut_slice())?;
        Ok(out)
    }
}

/// The null-space projector `N = I − Jᵀ J^{#ᵀ}` (`n × n`) with the kinematic (`m = None`) or dynamically
/// consistent pseudo-inverse, regularised as [`task_space_inertia`](super::task_space_inertia).
///
/// # Errors
/// As [`task_space_inertia`](super::task_space_inertia).
///
/// ```
/// use nalgebra::Point3;
/// use isocomp::impedance::null_space_projector;
/// let panda = isocomp::examples::panda();
/// let j = panda.arm.jacobian(&panda.q, &Point3::origin())?;
/// let n = null_space_projector(&j, None, 0.0)?;
/// assert!((&n * &n - &n).norm() < 1e-9); // a projector
/// assert!((&j * n.transpose()).norm() < 1e-9 * j.norm()); // J Nᵀ = 0: no tool wrench from N τ
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn null_space_projector(
    j: &Matrix6xX<f64>,
    m: Option<&DMatrix<f64>>,
    regularisation: f64,
) -> Result<DMatrix<f64>, ImpedanceError> {
    check_rho(regularisation)?;
    let n = j.ncols();
    if !j.iter().all(|x| x.is_finite()) {
        return Err(ImpedanceError::NonFinite { what: "J" });
    }
    let mut x = DMatrix::zeros(n, 6);
    transpose_into(j.as_slice(), &mut x);
    if let Some(m) = m {
        check_inertia(m, n)?;
        let mut factor = DMatrix::zeros(n, n);
        solve_with_inertia(m, &mut factor, &mut x)?;
    }
    let a = j_times(j.as_slice(), &x);
    let lambda = regularised_factor(&a, regularisation)?.inverse();
    // N = I − Jᵀ Λ Xᵀ  (Xᵀ = J M⁻¹).
    let jt = j.transpose();
    Ok(DMatrix::identity(n, n) - jt * lambda * x.transpose())
}
