//! Control laws for a serial arm (eq. 31–41), allocation-free per tick.
//!
//! With `J = [J_v; J_ω]` the geometric Jacobian at the end-effector frame origin `p_r` (world axes,
//! linear-first; the chain's tip frame is the frame `r` — move it with `SerialChain::with_tool`):
//!
//! ```text
//! τ_comp  = J_vᵀ K_t (p_r − p_v) − J_ωᵀ Σ λ_io (e_ir × e_iv)                    = Jᵀ w_comp     (eq. 32)
//! τ_damp  = J_vᵀ B_t (J_v θ̇ − ṗ_v) + J_ωᵀ R_r (tr Λ̂ − Λ̂)(R_rᵀ J_ω θ̇ − ω_v)     = Jᵀ w_damp     (eq. 35)
//! τ'_damp = J_vᵀ B_t J_v θ̇ + J_ωᵀ R_r (tr Λ̂ − Λ̂) R_rᵀ J_ω θ̇                                    (eq. 36)
//!           or joint-velocity feedback B_j θ̇
//! τ_ff    = (γ − 1) Jᵀ w_int,   w_int = [R_r f_s; R_r m_s]  (sensed body wrench)                 (eq. 40)
//! τ_a     = τ_−gr + τ_−fr − τ_comp − τ_damp + τ_ff                                              (eq. 31, 41)
//! ```
//!
//! The closed form of eq. 32 follows from `∂e_ir/∂θ_j = z_j × e_ir` for a revolute joint; for a prismatic joint
//! `∂e_ir/∂θ_j = 0` and the `J_ω` column is zero, so `Jᵀ w_comp` is `∂(U∘FK)/∂θ` for both joint kinds.
//! Erratum: eq. 35 as extracted reads `R_v R_rᵀ ė_iv`; the power of eq. 33–34 (and Claim 3) require
//! `R_r R_vᵀ ė_iv`, which is what is implemented (it gives the body form `Δω = ω_r − ω_v` of eq. 26).

use super::frames::{
    all_finite, check_finite, rotation_matrix, wrench_is_finite, Frame, MovingFrame,
};
use super::{ImpedanceError, SpatialCompliance, SpatialDamping};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix6xX, Point3, SymmetricEigen, Vector3, Vector6,
};
use screw_core::{SerialChain, Twist, Wrench};

/// Finite measurements can still overflow (poses or velocities near `f64::MAX`, huge gains): a torque
/// command must never be inf or NaN, so refuse it.
fn check_torque(out: &[f64]) -> Result<(), ImpedanceError> {
    if all_finite(out) {
        Ok(())
    } else {
        Err(ImpedanceError::NonFinite {
            what: "torque (overflow)",
        })
    }
}

/// The damping term `τ_damp` of eq. 31.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum DampingLaw {
    /// No damping term.
    None,
    /// The spatial damping family relative to the virtual frame's motion (eq. 35).
    Spatial(SpatialDamping),
    /// The variant `D'` resisting motion relative to the inertial frame (eq. 36).
    Inertial(SpatialDamping),
    /// Joint-velocity feedback `τ_damp = B_j θ̇`, `B_j` symmetric positive definite `n × n` (eq. 41).
    Joint(DMatrix<f64>),
}

/// Caller-owned scratch memory for the control laws: allocate once with [`ImpedanceController::workspace`],
/// reuse every tick.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlWorkspace {
    jacobian: Matrix6xX<f64>,
}

impl ControlWorkspace {
    /// Scratch memory for an `n`-joint arm.
    pub fn new(dof: usize) -> Self {
        Self {
            jacobian: Matrix6xX::zeros(dof),
        }
    }

    /// The Jacobian at `p_r` computed by the last call (world axes, linear-first).
    pub fn jacobian(&self) -> &Matrix6xX<f64> {
        &self.jacobian
    }
}

/// The measurements and set-points of one control tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlInput<'a> {
    /// Joint positions `θ`.
    pub q: &'a [f64],
    /// Joint velocities `θ̇`.
    pub qdot: &'a [f64],
    /// The virtual equilibrium frame `H_v` and its body velocity (used by [`DampingLaw::Spatial`] only).
    pub virtual_frame: MovingFrame,
    /// The interaction wrench `[f_s; m_s]` measured by a sensor, exerted by the environment on the robot, in
    /// end-effector axes (any reference point in end-effector coordinates; moved to `p_r`).
    pub sensed_wrench: Wrench,
    /// The gravity compensation torques `τ_−gr(θ)`, if any.
    pub gravity_compensation: Option<&'a [f64]>,
    /// The friction compensation torques `τ_−fr(θ, θ̇)`, if any.
    pub friction_compensation: Option<&'a [f64]>,
}

/// What a control tick computed besides the torques (all world axes, about `p_r`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickReport {
    /// The end-effector pose `H_r = L(θ)`.
    pub world_from_tool: Isometry3<f64>,
    /// The end-effector twist `J θ̇`.
    pub tool_velocity: Twist,
    /// The compliance wrench `w_comp` (`τ_comp = Jᵀ w_comp`).
    pub compliance_wrench: Wrench,
    /// The spatial damping wrench (zero for [`DampingLaw::Joint`] and [`DampingLaw::None`]).
    pub damping_wrench: Wrench,
    /// The measured interaction wrench `w_int`.
    pub interaction_wrench: Wrench,
}

/// The spatial impedance controller of eq. 41 for a serial arm.
///
/// ```
/// use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// use isocomp::impedance::{ControlInput, DampingLaw, ImpedanceController, MovingFrame, SpatialCompliance};
/// let arm = SerialChain::from_dh(&[0.0, 0.0, 0.0], &[0.5, 0.4, 0.1], &[0.0, 0.0, 0.0])?;
/// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(500.0), Vector3::new(3.0, 2.0, 1.0))?;
/// let ctl = ImpedanceController::new(arm, c, DampingLaw::None, 1.0)?;
/// let mut ws = ctl.workspace();
/// let q = [0.3, -0.2, 0.1];
/// let h_r = ctl.chain().base_from_tip(&q)?;
/// let input = ControlInput {
///     q: &q, qdot: &[0.0; 3],
///     virtual_frame: MovingFrame::at_rest(h_r),            // at equilibrium ...
///     sensed_wrench: Wrench::zero(Point3::origin()),
///     gravity_compensation: None, friction_compensation: None,
/// };
/// let mut tau = [1.0; 3];
/// ctl.torque_into(&input, &mut ws, &mut tau)?;
/// assert!(tau.iter().all(|t| t.abs() < 1e-12));             // ... no torque
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, PartialEq)]
pub struct ImpedanceController {
    chain: SerialChain,
    compliance: SpatialCompliance,
    damping: DampingLaw,
    gamma: f64,
}

impl core::fmt::Debug for ImpedanceController {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        // The canonical kinematics are derived data: leave them out.
        f.debug_struct("ImpedanceController")
            .field("chain", &self.chain)
            .field("compliance", &self.compliance)
            .field("damping", &self.damping)
            .field("gamma", &self.gamma)
            .finish()
    }
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), ImpedanceError> {
    if expected == found {
        Ok(())
    } else {
        Err(ImpedanceError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

/// `out[i] += s · J_iᵀ w` for every column of `J` (column-major `6 × n`; no allocation).
#[inline(always)]
fn add_jt(j: &[f64], w: &Vector6<f64>, s: f64, out: &mut [f64]) {
    for (o, col) in out.iter_mut().zip(j.chunks_exact(6)) {
        let dot = col[0] * w[0]
            + col[1] * w[1]
            + col[2] * w[2]
            + col[3] * w[3]
            + col[4] * w[4]
            + col[5] * w[5];
        *o += s * dot;
    }
}

/// The sensed wrench in world axes about `p_r`: `[R_r f_s; R_r m_s]` with `m_s` moved to the end-effector
/// origin first (eq. 40).
#[inline(always)]
fn world_wrench(r_r: &Matrix3<f64>, p_r: &Vector3<f64>, w: &Wrench) -> Wrench {
    let m = w.angular + w.point.coords.cross(&w.linear);
    Wrench::new(r_r * w.linear, r_r * m, Point3::from(*p_r))
}

impl ImpedanceController {
    /// A controller for `chain` (its tip frame is the end-effector frame `r`) with the given compliance,
    /// damping and force-feedback scale `γ` (`τ_ff = (γ − 1) τ_int`; `γ = 1` disables force feedback).
    ///
    /// # Errors
    /// [`ImpedanceError::NonPositive`] unless `γ > 0` (passivity, §IV-D); for [`DampingLaw::Joint`],
    /// [`ImpedanceError::DimensionMismatch`] unless `B_j` is `n × n`, [`ImpedanceError::NonFinite`],
    /// [`ImpedanceError::NotSymmetric`], [`ImpedanceError::NotPositiveDefinite`].
    pub fn new(
        chain: SerialChain,
        compliance: SpatialCompliance,
        damping: DampingLaw,
        force_feedback_scale: f64,
    ) -> Result<Self, ImpedanceError> {
        check_finite([force_feedback_scale].iter(), "gamma")?;
        if force_feedback_scale <= 0.0 {
            return Err(ImpedanceError::NonPositive {
                what: "gamma",
                index: 0,
                value: force_feedback_scale,
            });
        }
        if let DampingLaw::Joint(b) = &damping {
            let n = chain.dof();
            check_len("B_j rows", n, b.nrows())?;
            check_len("B_j columns", n, b.ncols())?;
            check_finite(b.iter(), "B_j")?;
            let norm = b.norm();
            let asymmetry = if norm > 0.0 {
                (b - b.transpose()).norm() / norm
            } else {
                0.0
            };
            if asymmetry > 1e-12 {
                return Err(ImpedanceError::NotSymmetric {
                    what: "B_j",
                    asymmetry,
                });
            }
            let min = SymmetricEigen::new(b.clone()).eigenvalues.min();
            if min <= 0.0 {
                return Err(ImpedanceError::NotPositiveDefinite {
                    what: "B_j",
                    min_eigenvalue: min,
                });
            }
        }
        Ok(Self {
            chain,
            compliance,
            damping,
            gamma: force_feedback_scale,
        })
    }

    /// The arm.
    pub fn chain(&self) -> &SerialChain {
        &self.chain
    }

    /// The spatial compliance.
    pub fn compliance(&self) -> &SpatialCompliance {
        &self.compliance
    }

    /// Replace the compliance (e.g. at a phase change of a task); already validated by its constructor.
    pub fn set_compliance(&mut self, compliance: SpatialCompliance) {
        self.compliance = compliance;
    }

    /// The damping law.
    pub fn damping(&self) -> &DampingLaw {
        &self.damping
    }

    /// The force-feedback scale `γ`.
    pub fn force_feedback_scale(&self) -> f64 {
        self.gamma
    }

    /// Scratch memory sized for this arm.
    pub fn workspace(&self) -> ControlWorkspace {
        ControlWorkspace::new(self.chain.dof())
    }

    /// `J` at `p_r` into the workspace (one forward-kinematics pass); returns `(R_r, p_r)` as a rotation matrix
    /// and a translation (screw-core's pose, without the quaternion of an `Isometry3`).
    #[inline(always)]
    fn jacobian(&self, q: &[f64], ws: &mut ControlWorkspace) -> Result<Frame, ImpedanceError> {
        let (rotation, translation) =
            self.chain
                .jacobian_and_pose_into(q, &Point3::origin(), &mut ws.jacobian)?;
        Ok(Frame {
            rotation,
            translation,
        })
    }

    fn check_out(&self, out: &[f64]) -> Result<(), ImpedanceError> {
        check_len("torque output", self.chain.dof(), out.len())
    }

    /// `τ_comp = ∂(U∘L)/∂θ = Jᵀ w_comp` (eq. 32) written into `out`; returns `w_comp` (world axes, at `p_r`).
    ///
    /// # Errors
    /// [`ImpedanceError::Kinematics`] for a wrong-length or non-finite `q`; [`ImpedanceError::NonFinite`] for
    /// `H_v`; [`ImpedanceError::DimensionMismatch`] for `out`.
    pub fn compliance_torque_into(
        &self,
        q: &[f64],
        h_v: &Isometry3<f64>,
        ws: &mut ControlWorkspace,
        out: &mut [f64],
    ) -> Result<Wrench, ImpedanceError> {
        self.check_out(out)?;
        super::frames::check_pose(h_v, "H_v")?;
        let tip = self.jacobian(q, ws)?;
        let w = self.compliance.wrench_unchecked(
            &tip.rotation,
            &tip.translation,
            &rotation_matrix(h_v),
            &h_v.translation.vector,
        );
        out.fill(0.0);
        add_jt(ws.jacobian.as_slice(), &w.to_vector(), 1.0, out);
        check_torque(out)?;
        Ok(w)
    }

    /// The damping torque `τ_damp` of the configured [`DampingLaw`] (eq. 35, 36 or `B_j θ̇`) written into `out`.
    ///
    /// # Errors
    /// As [`ImpedanceController::compliance_torque_into`]; [`ImpedanceError::DimensionMismatch`] /
    /// [`ImpedanceError::NonFinite`] for `qdot` or the virtual frame.
    pub fn damping_torque_into(
        &self,
        q: &[f64],
        qdot: &[f64],
        virtual_frame: &MovingFrame,
        ws: &mut ControlWorkspace,
        out: &mut [f64],
    ) -> Result<(), ImpedanceError> {
        self.check_out(out)?;
        check_len("qdot", self.chain.dof(), qdot.len())?;
        if !all_finite(qdot) {
            return Err(ImpedanceError::NonFinite { what: "qdot" });
        }
        if !virtual_frame.is_finite() {
            return Err(ImpedanceError::NonFinite {
                what: "virtual frame",
            });
        }
        let tip = self.jacobian(q, ws)?;
        let (r_r, p_r) = (&tip.rotation, &tip.translation);
        let r_v = rotation_matrix(&virtual_frame.pose);
        let velocity = Self::world_velocity(p_r, qdot, ws.jacobian.as_slice());
        out.fill(0.0);
        let w = self.damping_wrench(r_r, p_r, &r_v, &velocity, qdot, virtual_frame, 1.0, out);
        add_jt(ws.jacobian.as_slice(), &w.to_vector(), 1.0, out);
        check_torque(out)
    }

    /// Joint-velocity damping adds `joint_sign · B_j θ̇` to `out` directly; spatial damping returns its wrench
    /// (otherwise the zero wrench). `velocity` is `J θ̇` (world axes, at `p_r`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn damping_wrench(
        &self,
        r_r: &Matrix3<f64>,
        p_r: &Vector3<f64>,
        r_v: &Matrix3<f64>,
        velocity: &Twist,
        qdot: &[f64],
        virtual_frame: &MovingFrame,
        joint_sign: f64,
        out: &mut [f64],
    ) -> Wrench {
        match &self.damping {
            DampingLaw::None => Wrench::zero(Point3::from(*p_r)),
            DampingLaw::Joint(b) => {
                for (i, o) in out.iter_mut().enumerate() {
                    let mut s = 0.0;
                    for (j, &qd) in qdot.iter().enumerate() {
                        s += b[(i, j)] * qd;
                    }
                    *o += joint_sign * s;
                }
                Wrench::zero(Point3::from(*p_r))
            }
            DampingLaw::Spatial(d) => d.wrench_unchecked(
                r_r,
                p_r,
                &velocity.linear,
                &velocity.angular,
                r_v,
                virtual_frame,
                false,
            ),
            DampingLaw::Inertial(d) => d.wrench_unchecked(
                r_r,
                p_r,
                &velocity.linear,
                &velocity.angular,
                r_v,
                virtual_frame,
                true,
            ),
        }
    }

    /// `J θ̇` as a world-axes twist at `p_r`.
    #[inline(always)]
    fn world_velocity(p_r: &Vector3<f64>, qdot: &[f64], j: &[f64]) -> Twist {
        let mut v = [0.0; 6];
        for (col, &qd) in j.chunks_exact(6).zip(qdot) {
            for (vk, ck) in v.iter_mut().zip(col) {
                *vk += ck * qd;
            }
        }
        Twist::new(
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
            Point3::from(*p_r),
        )
    }

    /// The scaling force feedback `τ_ff = (γ − 1) τ_int = (γ − 1) Jᵀ [R_r f_s; R_r m_s]` (eq. 39–40) into `out`.
    ///
    /// # Errors
    /// As [`ImpedanceController::compliance_torque_into`]; [`ImpedanceError::NonFinite`] for the wrench.
    pub fn force_feedback_torque_into(
        &self,
        q: &[f64],
        sensed_wrench: &Wrench,
        ws: &mut ControlWorkspace,
        out: &mut [f64],
    ) -> Result<(), ImpedanceError> {
        self.check_out(out)?;
        if !wrench_is_finite(sensed_wrench) {
            return Err(ImpedanceError::NonFinite {
                what: "sensed wrench",
            });
        }
        let tip = self.jacobian(q, ws)?;
        let w = world_wrench(&tip.rotation, &tip.translation, sensed_wrench);
        out.fill(0.0);
        add_jt(
            ws.jacobian.as_slice(),
            &w.to_vector(),
            self.gamma - 1.0,
            out,
        );
        check_torque(out)
    }

    /// The full law of eq. 41 (eq. 31 with the configured damping): `τ_a = τ_−gr + τ_−fr − τ_comp − τ_damp
    /// + τ_ff`, written into `out`. One Jacobian evaluation, no heap allocation.
    ///
    /// # Errors
    /// [`ImpedanceError::Kinematics`] for a wrong-length or non-finite `q`; [`ImpedanceError::DimensionMismatch`]
    /// and [`ImpedanceError::NonFinite`] for `qdot`, `out`, the compensation torques, the virtual frame or the
    /// sensed wrench.
    pub fn torque_into(
        &self,
        input: &ControlInput<'_>,
        ws: &mut ControlWorkspace,
        out: &mut [f64],
    ) -> Result<TickReport, ImpedanceError> {
        // Six joints (the common arm): with the lengths known at compile time the checks and the column loops
        // unroll. Any other length takes the same code on slices (and reports a wrong length there).
        if let (6, Ok(qdot6), Ok(out6)) = (
            self.chain.dof(),
            <&[f64; 6]>::try_from(input.qdot),
            <&mut [f64; 6]>::try_from(&mut *out),
        ) {
            return self.tick(input, qdot6, ws, out6);
        }
        self.tick(input, input.qdot, ws, out)
    }

    /// [`ImpedanceController::torque_into`] with `qdot = input.qdot` (as an array when it has six entries).
    #[inline(always)]
    fn tick(
        &self,
        input: &ControlInput<'_>,
        qdot: &[f64],
        ws: &mut ControlWorkspace,
        out: &mut [f64],
    ) -> Result<TickReport, ImpedanceError> {
        let n = self.chain.dof();
        self.check_out(out)?;
        check_len("qdot", n, qdot.len())?;
        if !all_finite(qdot) {
            return Err(ImpedanceError::NonFinite { what: "qdot" });
        }
        if !input.virtual_frame.is_finite() {
            return Err(ImpedanceError::NonFinite {
                what: "virtual frame",
            });
        }
        if !wrench_is_finite(&input.sensed_wrench) {
            return Err(ImpedanceError::NonFinite {
                what: "sensed wrench",
            });
        }
        for (c, what) in [
            (input.gravity_compensation, "gravity compensation"),
            (input.friction_compensation, "friction compensation"),
        ] {
            if let Some(c) = c {
                check_len(what, n, c.len())?;
                if !all_finite(c) {
                    return Err(ImpedanceError::NonFinite { what });
                }
            }
        }
        let tip = self.jacobian(input.q, ws)?;
        let j = ws.jacobian.as_slice();
        match <&[f64; 36]>::try_from(j) {
            Ok(j6) => self.assemble(&tip, input, j6, qdot, out),
            Err(_) => self.assemble(&tip, input, j, qdot, out),
        }
    }

    /// The rest of [`ImpedanceController::torque_into`] once `J` (column-major `6 × n`) and `(R_r, p_r)` are
    /// known and the inputs checked (`qdot`, `out` and the compensation torques have `n` entries).
    #[inline(always)]
    fn assemble(
        &self,
        tip: &Frame,
        input: &ControlInput<'_>,
        j: &[f64],
        qdot: &[f64],
        out: &mut [f64],
    ) -> Result<TickReport, ImpedanceError> {
        let (r_r, p_r) = (&tip.rotation, &tip.translation);
        let h_v = &input.virtual_frame.pose;
        let r_v = rotation_matrix(h_v);
        let w_comp = self
            .compliance
            .wrench_unchecked(r_r, p_r, &r_v, &h_v.translation.vector);
        let velocity = Self::world_velocity(p_r, qdot, j);
        out.fill(0.0);
        for c in [input.gravity_compensation, input.friction_compensation]
            .into_iter()
            .flatten()
        {
            for (o, &ci) in out.iter_mut().zip(c) {
                *o += ci;
            }
        }
        // τ_damp enters eq. 31 with a minus sign: joint damping is accumulated as −B_j θ̇.
        let w_damp = self.damping_wrench(
            r_r,
            p_r,
            &r_v,
            &velocity,
            qdot,
            &input.virtual_frame,
            -1.0,
            out,
        );
        let w_int = world_wrench(r_r, p_r, &input.sensed_wrench);
        let total =
            -(w_comp.to_vector() + w_damp.to_vector()) + w_int.to_vector() * (self.gamma - 1.0);
        add_jt(j, &total, 1.0, out);
        check_torque(out)?;
        Ok(TickReport {
            world_from_tool: tip.to_isometry(),
            tool_velocity: velocity,
            compliance_wrench: w_comp,
            damping_wrench: w_damp,
            interaction_wrench: w_int,
        })
    }

    /// [`ImpedanceController::torque_into`] returning a new vector (allocates; for scripts and tests).
    ///
    /// # Errors
    /// As [`ImpedanceController::torque_into`].
    pub fn torque(&self, input: &ControlInput<'_>) -> Result<DVector<f64>, ImpedanceError> {
        let mut ws = self.workspace();
        let mut out = DVector::zeros(self.chain.dof());
        self.torque_into(input, &mut ws, out.as_mut_slice())?;
        Ok(out)
    }
}
