//! The simulated world and its quasi-static workpiece equilibrium `T(q)ᵀ ŵ_G(q) = 0` (Newton).

use super::{ContactChart, ContactKind};
use crate::{Arm3R, HybridError, PlanarPose, Wrist3RPR};
use nalgebra::{Matrix3, Vector3, U3};
use screw_core::newton::{self, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace};
use screw_core::planar::PlanarWrench;

/// The simulated world: arm, wrist, gripped workpiece and ground contact, in quasi-static equilibrium.
///
/// ```
/// use hybrid3rpr::closed_loop::{press_and_slide, ContactKind};
/// let s = press_and_slide(ContactKind::FrictionlessPoint).unwrap();
/// // The initial equilibrium: no work along T, the ground pushes.
/// assert!(s.world.equilibrium_residual().norm() < 1e-9);
/// assert!(s.world.normal_force() > 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub(super) arm: Arm3R,
    pub(super) wrist: Wrist3RPR,
    pub(super) chart: ContactChart,
    pub(super) psi: Vector3<f64>,
    pub(super) q: Vector3<f64>,
}

/// Newton iterations allowed for one equilibrium solve.
const EQUILIBRIUM_MAX_ITER: usize = 100;
/// The equilibrium residual `‖T(q)ᵀ ŵ_G‖` (N, N·m) below which a Newton step is accepted without decrease and
/// the solve ends: the round-off of spring forces of a few newtons.
const EQUILIBRIUM_RESIDUAL_FLOOR: f64 = 1e-14;
/// The Newton step (largest component, metres or radians) at which the solve ends: the round-off of `q`.
const EQUILIBRIUM_STEP_FLOOR: f64 = 1e-13;

/// The workpiece equilibrium `T(q)ᵀ ŵ_G(q) = 0` of a world at joint angles `psi`, as a Newton problem on the
/// chart coordinates (the unused ones padded: zero residual, identity tangent, so the 3×3 system stays
/// regular).
struct WorkpieceEquilibrium<'a> {
    world: &'a World,
    psi: &'a Vector3<f64>,
    /// The world's error at a point it cannot evaluate (a degenerate leg): a rejected step length at a trial
    /// point, the solve's error at the start point.
    first_error: Option<HybridError>,
}

/// Why the workpiece equilibrium failed: the world could not be evaluated, or Newton did not converge.
enum EquilibriumFailure {
    World(HybridError),
    Newton(NewtonError),
}

impl From<NewtonError> for EquilibriumFailure {
    fn from(e: NewtonError) -> Self {
        EquilibriumFailure::Newton(e)
    }
}

impl NewtonProblem<U3> for WorkpieceEquilibrium<'_> {
    type Error = EquilibriumFailure;

    fn residual(
        &mut self,
        q: &Vector3<f64>,
        r: &mut Vector3<f64>,
    ) -> Result<(), EquilibriumFailure> {
        match self.world.residual(self.psi, q) {
            Ok(v) => *r = v,
            Err(e) => {
                // Not evaluable: NaN rejects a trial step; at the start the error is reported as itself.
                self.first_error.get_or_insert(e);
                *r = Vector3::repeat(f64::NAN);
            }
        }
        Ok(())
    }

    fn tangent(
        &mut self,
        q: &Vector3<f64>,
        t: &mut Matrix3<f64>,
    ) -> Result<(), EquilibriumFailure> {
        // Central differences, step 1e-7 (≈ ε^⅓ of the unit-sized coordinates).
        let h = 1e-7;
        let n = self.world.chart.kind.dim_t();
        *t = Matrix3::identity();
        for j in 0..n {
            let mut dq = Vector3::zeros();
            dq[j] = h;
            let plus = self
                .world
                .residual(self.psi, &(q + dq))
                .map_err(EquilibriumFailure::World)?;
            let minus = self
                .world
                .residual(self.psi, &(q - dq))
                .map_err(EquilibriumFailure::World)?;
            let col = (plus - minus) / (2.0 * h);
            for i in 0..n {
                t[(i, j)] = col[i];
            }
        }
        Ok(())
    }
}

impl World {
    /// A world at joint angles `psi`, the workpiece at the equilibrium nearest the chart's initial pose.
    ///
    /// # Errors
    /// [`HybridError::NoConvergence`] if the equilibrium solve fails, [`HybridError::ContactLost`] if the ground
    /// would have to pull, and the wrist's errors (degenerate legs).
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{press_and_slide, ContactKind, World};
    /// let s = press_and_slide(ContactKind::FrictionlessPlanar).unwrap();
    /// let w = World::new(s.world.arm().clone(), s.world.wrist().clone(), *s.world.chart(), *s.world.joints());
    /// assert!(w.is_ok());
    /// ```
    pub fn new(
        arm: Arm3R,
        wrist: Wrist3RPR,
        chart: ContactChart,
        psi: Vector3<f64>,
    ) -> Result<Self, HybridError> {
        // Start from the chart's initial pose: its arc length and angle are kept in `fixed`.
        let guess = match chart.kind {
            ContactKind::FrictionlessPoint => Vector3::new(chart.fixed.x, chart.fixed.phi, 0.0),
            ContactKind::PointWithFriction => Vector3::new(chart.fixed.phi, 0.0, 0.0),
            ContactKind::FrictionlessPlanar => Vector3::new(chart.fixed.x, 0.0, 0.0),
            ContactKind::Anchored => Vector3::zeros(),
        };
        let mut world = Self {
            arm,
            wrist,
            chart,
            psi,
            q: guess,
        };
        world.q = world.solve_equilibrium(&psi, &guess)?;
        world.check_contact()?;
        Ok(world)
    }

    /// The arm.
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::Anchored).unwrap();
    /// assert!(s.world.arm().jacobian(s.world.joints()).determinant().abs() > 0.0);
    /// ```
    pub fn arm(&self) -> &Arm3R {
        &self.arm
    }

    /// The wrist.
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::Anchored).unwrap();
    /// assert_eq!(s.world.wrist(), &hybrid3rpr::Wrist3RPR::example());
    /// ```
    pub fn wrist(&self) -> &Wrist3RPR {
        &self.wrist
    }

    /// The contact chart.
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::Anchored).unwrap();
    /// assert_eq!(s.world.chart().kind(), hybrid3rpr::closed_loop::ContactKind::Anchored);
    /// ```
    pub fn chart(&self) -> &ContactChart {
        &self.chart
    }

    /// Current joint angles `ψ`.
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::Anchored).unwrap();
    /// assert!(s.world.joints().iter().all(|v| v.is_finite()));
    /// ```
    pub fn joints(&self) -> &Vector3<f64> {
        &self.psi
    }

    /// The workpiece pose in the ground frame (what the camera sees).
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::Anchored).unwrap();
    /// assert!(s.world.workpiece_pose().y > 0.0);
    /// ```
    pub fn workpiece_pose(&self) -> PlanarPose {
        self.chart.pose(&self.q)
    }

    /// The wrist-base pose in the ground frame.
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::Anchored).unwrap();
    /// assert!(s.world.wrist_base_pose().y > s.world.workpiece_pose().y);
    /// ```
    pub fn wrist_base_pose(&self) -> PlanarPose {
        self.arm.wrist_base_pose(&self.psi)
    }

    /// The leg lengths the wrist sensors read.
    ///
    /// # Errors
    /// [`HybridError::DegenerateLeg`].
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::Anchored).unwrap();
    /// assert!(s.world.leg_lengths().unwrap().min() > 0.0);
    /// ```
    pub fn leg_lengths(&self) -> Result<Vector3<f64>, HybridError> {
        Ok(self
            .wrist
            .legs_in(&self.wrist_base_pose(), &self.workpiece_pose())?
            .lengths)
    }

    /// The true reaction of the ground on the workpiece (= the spring wrench, ground coordinates about `O`).
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::FrictionlessPoint).unwrap();
    /// assert!(s.world.reaction()[1] > 0.0);
    /// ```
    pub fn reaction(&self) -> PlanarWrench {
        self.spring_wrench(&self.psi, &self.q)
            .unwrap_or_else(|_| Vector3::repeat(f64::NAN))
    }

    /// The normal reaction `n̂ · f` of the ground (positive while the contact holds; for the anchored workpiece
    /// simply the normal component of the reaction, which may have either sign).
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::FrictionlessPoint).unwrap();
    /// assert!(s.world.normal_force() > 0.0);
    /// ```
    pub fn normal_force(&self) -> f64 {
        self.chart.normal_force(&self.reaction())
    }

    /// `T(q)ᵀ ŵ_G`: zero at equilibrium (length `dim T`, rest zero).
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::PointWithFriction).unwrap();
    /// assert!(s.world.equilibrium_residual().norm() < 1e-9);
    /// ```
    pub fn equilibrium_residual(&self) -> Vector3<f64> {
        self.residual(&self.psi, &self.q)
            .unwrap_or_else(|_| Vector3::repeat(f64::NAN))
    }

    fn spring_wrench(
        &self,
        psi: &Vector3<f64>,
        q: &Vector3<f64>,
    ) -> Result<PlanarWrench, HybridError> {
        self.wrist
            .wrench_in(&self.arm.wrist_base_pose(psi), &self.chart.pose(q))
    }

    fn residual(&self, psi: &Vector3<f64>, q: &Vector3<f64>) -> Result<Vector3<f64>, HybridError> {
        let w = self.spring_wrench(psi, q)?;
        let m = self.chart.model(q);
        let mut r = Vector3::zeros();
        for j in 0..m.dim_t() {
            r[j] = m.twist(j).dot(&w);
        }
        Ok(r)
    }

    /// Newton ([`screw_core::newton`]) on `T(q)ᵀ ŵ_G(q) = 0` from `q0`, with a central-difference tangent
    /// and backtracking on `‖r‖`, until the step reaches round-off.
    fn solve_equilibrium(
        &self,
        psi: &Vector3<f64>,
        q0: &Vector3<f64>,
    ) -> Result<Vector3<f64>, HybridError> {
        let mut q = *q0;
        if self.chart.kind.dim_t() == 0 {
            return Ok(q);
        }
        let mut problem = WorkpieceEquilibrium {
            world: self,
            psi,
            first_error: None,
        };
        let params = NewtonParams {
            tolerance: EQUILIBRIUM_RESIDUAL_FLOOR,
            max_iterations: EQUILIBRIUM_MAX_ITER,
            step_tolerance: EQUILIBRIUM_STEP_FLOOR,
            ..NewtonParams::default()
        };
        let result = newton::solve(
            &mut problem,
            &mut q,
            &mut NewtonWorkspace::new_fixed(),
            &params,
        );
        match result {
            Ok(_) => Ok(q),
            Err(EquilibriumFailure::World(e)) => Err(e),
            Err(EquilibriumFailure::Newton(e)) => Err(match e {
                NewtonError::SingularTangent { cond, .. } => HybridError::Singular {
                    what: "equilibrium Hessian",
                    cond,
                },
                NewtonError::NonFinite { iteration: 0 } if problem.first_error.is_some() => problem
                    .first_error
                    .take()
                    .unwrap_or(HybridError::NonFinite {
                        what: "workpiece equilibrium",
                    }),
                NewtonError::NonFinite { .. } => HybridError::NonFinite {
                    what: "workpiece equilibrium",
                },
                _ => HybridError::NoConvergence {
                    what: "workpiece equilibrium",
                    iterations: EQUILIBRIUM_MAX_ITER,
                },
            }),
        }
    }

    fn check_contact(&self) -> Result<(), HybridError> {
        if self.chart.kind == ContactKind::Anchored {
            return Ok(());
        }
        let n = self.normal_force();
        if n > 0.0 {
            Ok(())
        } else {
            Err(HybridError::ContactLost { normal_force: n })
        }
    }

    /// Command new joint angles and re-solve the workpiece equilibrium (warm-started).
    ///
    /// # Errors
    /// As [`World::new`]; the world is unchanged on error.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{press_and_slide, ContactKind};
    /// let mut s = press_and_slide(ContactKind::FrictionlessPoint).unwrap();
    /// let before = s.world.normal_force();
    /// // Lower the arm slightly: the wrist compresses, the workpiece presses harder.
    /// let psi = *s.world.joints();
    /// let arm = s.world.arm().clone();
    /// let down = arm.joint_increments(&psi, &nalgebra::Vector3::new(0.0, -1e-3, 0.0)).unwrap();
    /// s.world.set_joints(psi + down).unwrap();
    /// assert!(s.world.normal_force() > before);
    /// ```
    pub fn set_joints(&mut self, psi: Vector3<f64>) -> Result<(), HybridError> {
        if !psi.iter().all(|v| v.is_finite()) {
            return Err(HybridError::NonFinite {
                what: "joint angles",
            });
        }
        let q = self.solve_equilibrium(&psi, &self.q)?;
        let previous = (self.psi, self.q);
        self.psi = psi;
        self.q = q;
        if let Err(e) = self.check_contact() {
            (self.psi, self.q) = previous;
            return Err(e);
        }
        Ok(())
    }
}
