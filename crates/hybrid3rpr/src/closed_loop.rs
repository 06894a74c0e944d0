//! Closed-loop quasi-static simulation of hybrid force/position control (beyond Module 5, which derives one
//! step): a planar 3R arm carries the 3-RPR wrist; the platform grips a workpiece that touches the ground
//! through one contact model.
//!
//! ```text
//! world     ψ (arm joints) → wrist base G(ψ);  workpiece X(q) on the contact manifold, q its chart coordinates
//! equilibrium   T(q)ᵀ ŵ_G(q) = 0,   ŵ_G = Σ k_i (l_i − l_0i) ŝ_i  (ground coordinates, eq. 5.6)
//!               i.e. the spring wrench does no work along the twists of freedom; the ground supplies the rest,
//!               ŵ_G = W μ, and the contact holds while the normal reaction μ_n > 0
//! each cycle    sensor: leg lengths l → forward kinematics (tracked) → ŵ_b, K_b → ground: ŵ_G = e ŵ_b, K = e K_b eᵀ
//!               camera: X → q;  errors δμ = μ* − μ,  ε = q* − q
//!               step:   δD_G = −K⁻¹ W (g δμ) + T (g ε)   (eq. 5.13),   ψ ← ψ + J⁻¹ δD_G   (eq. 5.14)
//!               world:  re-solve the equilibrium for q (Newton, warm start)
//! ```
//! Module 5's step is first order. Two first-order effects it neglects make the loop converge linearly rather
//! than in one cycle: the finite arm motion, and the preload carried by the moving set (in ground coordinates
//! a rigid motion `δD_E` of the loaded wrist rotates its wrench, `δf = δφ k × f`, `δm_O = δr_O × f`), which
//! the ground must re-balance. Both are corrected by the next cycle.

use crate::{Arm3R, ContactModel, Elbow, HybridError, PlanarPose, Wrist3RPR};
use nalgebra::{Matrix3, Vector2, Vector3, U3};
use screw_core::newton::{self, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace};
use screw_core::planar::PlanarWrench;

/// The contact between workpiece and ground in the simulated world.
///
/// ```
/// assert_eq!(hybrid3rpr::closed_loop::ContactKind::FrictionlessPoint.dim_t(), 2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKind {
    /// A workpiece vertex slides without friction on the ground line (chart `q = (s, φ)`: arc length of the
    /// contact point along the ground, workpiece angle).
    FrictionlessPoint,
    /// The vertex is pinned where it touches (no slip; chart `q = (φ)`).
    PointWithFriction,
    /// A flat face slides on the ground line (chart `q = (s)`, the angle is fixed).
    FrictionlessPlanar,
    /// The workpiece is anchored (§5.5.1): no motion, every wrench controllable (chart `q = ()`).
    Anchored,
}

impl ContactKind {
    /// `dim T` of the kind.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::closed_loop::ContactKind::Anchored.dim_t(), 0);
    /// ```
    pub fn dim_t(&self) -> usize {
        match self {
            ContactKind::FrictionlessPoint => 2,
            ContactKind::PointWithFriction | ContactKind::FrictionlessPlanar => 1,
            ContactKind::Anchored => 0,
        }
    }

    /// All kinds, in Table 1 order then the anchored case.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::closed_loop::ContactKind::ALL.len(), 4);
    /// ```
    pub const ALL: [ContactKind; 4] = [
        ContactKind::FrictionlessPoint,
        ContactKind::PointWithFriction,
        ContactKind::FrictionlessPlanar,
        ContactKind::Anchored,
    ];

    /// The name users write: `"frictionless-point"`, `"point-with-friction"`, `"frictionless-planar"`,
    /// `"anchored"`.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::ContactKind;
    /// assert_eq!(ContactKind::PointWithFriction.name(), "point-with-friction");
    /// assert_eq!("Frictionless_Point".parse(), Ok(ContactKind::FrictionlessPoint));
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            ContactKind::FrictionlessPoint => "frictionless-point",
            ContactKind::PointWithFriction => "point-with-friction",
            ContactKind::FrictionlessPlanar => "frictionless-planar",
            ContactKind::Anchored => "anchored",
        }
    }
}

impl std::fmt::Display for ContactKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ContactKind {
    type Err = screw_core::names::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        const NAMES: [&str; 4] = [
            "frictionless-point",
            "point-with-friction",
            "frictionless-planar",
            "anchored",
        ];
        let table = ContactKind::ALL.map(|k| (k.name(), k));
        screw_core::names::parse_name("contact", s, &table, &NAMES)
    }
}

/// The contact geometry: a ground line through `surface_point` with direction `tangent_angle` (normal, into the
/// workpiece side, at `tangent_angle + 90°`), the contact point `tip` on the workpiece (platform frame), and the
/// quantities the chart keeps fixed (pin point, face angle, anchored pose) taken from the initial pose.
///
/// ```
/// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
/// use hybrid3rpr::PlanarPose;
/// use nalgebra::{Vector2, Vector3};
/// let chart = ContactChart::new(ContactKind::FrictionlessPoint, Vector2::zeros(), 0.0,
///     Vector2::new(0.0, -0.08), &PlanarPose::new(0.5, 0.08, 0.0)).unwrap();
/// let q = chart.coordinates(&PlanarPose::new(0.5, 0.08, 0.0));
/// assert!((q[0] - 0.5).abs() < 1e-15 && q[1] == 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactChart {
    kind: ContactKind,
    surface_point: Vector2<f64>,
    tangent_angle: f64,
    tip: Vector2<f64>,
    /// Pin arc length (point with friction), face angle (planar), or the whole pose (anchored).
    fixed: PlanarPose,
}

impl ContactChart {
    /// A chart; `initial` (the workpiece pose) is projected onto the contact manifold: its tip is moved onto the
    /// ground line along the normal.
    ///
    /// # Errors
    /// [`HybridError::NonFinite`].
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Vector2;
    /// let chart = ContactChart::new(ContactKind::FrictionlessPlanar, Vector2::zeros(), 0.0,
    ///     Vector2::new(0.0, -0.08), &PlanarPose::new(0.5, 0.1, 0.0)).unwrap();
    /// // The tip lands on y = 0.
    /// let x = chart.pose(&nalgebra::Vector3::new(0.5, 0.0, 0.0));
    /// assert!((x.transform_point(&Vector2::new(0.0, -0.08)).y).abs() < 1e-15);
    /// ```
    pub fn new(
        kind: ContactKind,
        surface_point: Vector2<f64>,
        tangent_angle: f64,
        tip: Vector2<f64>,
        initial: &PlanarPose,
    ) -> Result<Self, HybridError> {
        initial.check_finite("initial workpiece pose")?;
        if !surface_point
            .iter()
            .chain(tip.iter())
            .chain(std::iter::once(&tangent_angle))
            .all(|v| v.is_finite())
        {
            return Err(HybridError::NonFinite {
                what: "contact geometry",
            });
        }
        let mut chart = Self {
            kind,
            surface_point,
            tangent_angle,
            tip,
            fixed: *initial,
        };
        let s = (initial.transform_point(&tip) - surface_point).dot(&chart.tangent());
        chart.fixed = PlanarPose::new(s, 0.0, initial.phi);
        if kind == ContactKind::Anchored {
            chart.fixed = chart.pose_from(s, initial.phi);
        }
        Ok(chart)
    }

    /// The contact kind.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// let c = ContactChart::new(ContactKind::Anchored, Default::default(), 0.0, Default::default(),
    ///     &hybrid3rpr::PlanarPose::identity()).unwrap();
    /// assert_eq!(c.kind(), ContactKind::Anchored);
    /// ```
    pub fn kind(&self) -> ContactKind {
        self.kind
    }

    fn tangent(&self) -> Vector2<f64> {
        Vector2::new(self.tangent_angle.cos(), self.tangent_angle.sin())
    }

    fn normal(&self) -> Vector2<f64> {
        Vector2::new(-self.tangent_angle.sin(), self.tangent_angle.cos())
    }

    fn pose_from(&self, s: f64, phi: f64) -> PlanarPose {
        let p = self.surface_point + s * self.tangent();
        let o = p - PlanarPose::new(0.0, 0.0, phi).rotation() * self.tip;
        PlanarPose::new(o.x, o.y, phi)
    }

    /// The workpiece pose at chart coordinates `q` (first `dim T` entries used).
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::{Vector2, Vector3};
    /// let init = PlanarPose::new(0.5, 0.08, 0.1);
    /// let chart = ContactChart::new(ContactKind::PointWithFriction, Vector2::zeros(), 0.0, Vector2::new(0.0, -0.08), &init).unwrap();
    /// let q = chart.coordinates(&init);
    /// assert!(chart.pose(&q).distance(&chart.pose(&q), 1.0) == 0.0 && (q[0] - 0.1).abs() < 1e-15);
    /// ```
    pub fn pose(&self, q: &Vector3<f64>) -> PlanarPose {
        match self.kind {
            ContactKind::FrictionlessPoint => self.pose_from(q[0], q[1]),
            ContactKind::PointWithFriction => self.pose_from(self.fixed.x, q[0]),
            ContactKind::FrictionlessPlanar => self.pose_from(q[0], self.fixed.phi),
            ContactKind::Anchored => self.fixed,
        }
    }

    /// Chart coordinates of a workpiece pose (the camera reading): arc length of the contact point along the
    /// ground and/or the angle, as the kind uses them; unused entries zero.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::{Vector2, Vector3};
    /// let chart = ContactChart::new(ContactKind::FrictionlessPoint, Vector2::zeros(), 0.0,
    ///     Vector2::new(0.0, -0.08), &PlanarPose::new(0.5, 0.08, 0.0)).unwrap();
    /// let q = Vector3::new(0.3, 0.2, 0.0);
    /// assert!((chart.coordinates(&chart.pose(&q)) - q).norm() < 1e-15);
    /// ```
    pub fn coordinates(&self, pose: &PlanarPose) -> Vector3<f64> {
        let s = (pose.transform_point(&self.tip) - self.surface_point).dot(&self.tangent());
        match self.kind {
            ContactKind::FrictionlessPoint => Vector3::new(s, pose.phi, 0.0),
            ContactKind::PointWithFriction => Vector3::new(pose.phi, 0.0, 0.0),
            ContactKind::FrictionlessPlanar => Vector3::new(s, 0.0, 0.0),
            ContactKind::Anchored => Vector3::zeros(),
        }
    }

    /// The contact model (ground coordinates) at `q`, placed at the current contact point with the ground's
    /// tangent: Table 1 for the three contacts; for the anchored workpiece `W = ℝ³` in the same contact frame
    /// (forces along tangent and normal, moment about the contact point). Its `T` columns are exactly
    /// `∂X/∂q_j` as twists, so `T(q)ᵀ ŵ_G` is the gradient of the spring energy on the manifold.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::{Vector2, Vector3};
    /// let chart = ContactChart::new(ContactKind::FrictionlessPoint, Vector2::zeros(), 0.0,
    ///     Vector2::new(0.0, -0.08), &PlanarPose::new(0.5, 0.08, 0.0)).unwrap();
    /// let m = chart.model(&Vector3::new(0.5, 0.0, 0.0));
    /// assert!((m.twist(1) - Vector3::new(0.0, -0.5, 1.0)).norm() < 1e-15); // rotation about the tip (0.5, 0)
    /// ```
    pub fn model(&self, q: &Vector3<f64>) -> ContactModel {
        let p = self.pose(q).transform_point(&self.tip);
        match self.kind {
            ContactKind::FrictionlessPoint => {
                ContactModel::frictionless_point(&p, self.tangent_angle)
            }
            ContactKind::PointWithFriction => {
                ContactModel::point_with_friction(&p, self.tangent_angle)
            }
            ContactKind::FrictionlessPlanar => {
                ContactModel::frictionless_planar(&p, self.tangent_angle)
            }
            ContactKind::Anchored => {
                ContactModel::anchored().to_parent(&PlanarPose::new(p.x, p.y, self.tangent_angle))
            }
        }
    }

    /// The normal reaction `n̂ · f` of a ground-on-workpiece wrench (positive: the ground pushes).
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// let c = ContactChart::new(ContactKind::FrictionlessPoint, Default::default(), 0.0, Default::default(),
    ///     &hybrid3rpr::PlanarPose::identity()).unwrap();
    /// assert_eq!(c.normal_force(&nalgebra::Vector3::new(1.0, 5.0, 0.0)), 5.0);
    /// ```
    pub fn normal_force(&self, w: &PlanarWrench) -> f64 {
        self.normal().dot(&Vector2::new(w.x, w.y))
    }
}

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
    arm: Arm3R,
    wrist: Wrist3RPR,
    chart: ContactChart,
    psi: Vector3<f64>,
    q: Vector3<f64>,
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

/// Targets of the hybrid loop: force coordinates `μ*` in the contact's `W` basis (first `dim W` entries) and
/// chart coordinates `q*` (first `dim T` entries).
///
/// ```
/// let t = hybrid3rpr::closed_loop::Targets { force: nalgebra::Vector3::new(20.0, 0.0, 0.0), position: nalgebra::Vector3::zeros() };
/// assert_eq!(t.force[0], 20.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// `μ*` (newtons, or newton-metres for a couple).
    pub force: Vector3<f64>,
    /// `q*` (metres along the ground, radians).
    pub position: Vector3<f64>,
}

/// Loop settings.
///
/// ```
/// let o = hybrid3rpr::closed_loop::LoopOptions::default();
/// assert_eq!((o.cycles, o.gain), (25, 1.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopOptions {
    /// Number of control cycles (records are `cycles + 1`: the initial state and one after each cycle).
    pub cycles: usize,
    /// Gain `g ∈ (0, 1]` applied to both errors (1: the full seed step each cycle).
    pub gain: f64,
}

impl Default for LoopOptions {
    fn default() -> Self {
        Self {
            cycles: 25,
            gain: 1.0,
        }
    }
}

/// One control cycle as measured (before the cycle's correction).
///
/// ```
/// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::FrictionlessPoint).unwrap();
/// let mut world = s.world;
/// let run = hybrid3rpr::closed_loop::run_closed_loop(&mut world, &s.targets, &Default::default()).unwrap();
/// assert_eq!(run.records[0].cycle, 0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleRecord {
    /// Cycle index (0: initial state).
    pub cycle: usize,
    /// `|μ* − μ|` from the wrist sensor.
    pub force_error: f64,
    /// `|q* − q|` from the camera.
    pub position_error: f64,
    /// Measured `μ` (sensor).
    pub force: Vector3<f64>,
    /// Measured `q` (camera).
    pub position: Vector3<f64>,
    /// The true ground reaction (ground coordinates about `O`).
    pub reaction: PlanarWrench,
    /// Joint angles.
    pub joints: Vector3<f64>,
}

/// A closed-loop run: one record per cycle.
///
/// ```
/// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::FrictionlessPoint).unwrap();
/// let mut world = s.world;
/// let run = hybrid3rpr::closed_loop::run_closed_loop(&mut world, &s.targets, &Default::default()).unwrap();
/// assert!(run.records.last().unwrap().force_error < 1e-6 * run.records[0].force_error);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The records, cycle 0 first.
    pub records: Vec<CycleRecord>,
    /// `dim T` of the contact.
    pub dim_t: usize,
    /// `dim W` of the contact.
    pub dim_w: usize,
}

impl Run {
    /// The first cycle at which both errors are at most `ratio` times their initial values (an error that starts
    /// at zero counts as converged when it stays at most `ratio`), if any.
    ///
    /// ```
    /// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::FrictionlessPoint).unwrap();
    /// let mut world = s.world;
    /// let run = hybrid3rpr::closed_loop::run_closed_loop(&mut world, &s.targets, &Default::default()).unwrap();
    /// assert!(run.cycles_to_reduce(1e-6).unwrap() <= 10);
    /// ```
    pub fn cycles_to_reduce(&self, ratio: f64) -> Option<usize> {
        let first = self.records.first()?;
        let f0 = if first.force_error > 0.0 {
            first.force_error
        } else {
            1.0
        };
        let p0 = if first.position_error > 0.0 {
            first.position_error
        } else {
            1.0
        };
        self.records
            .iter()
            .find(|r| r.force_error <= ratio * f0 && r.position_error <= ratio * p0)
            .map(|r| r.cycle)
    }
}

/// Run the hybrid force/position loop on `world` towards `targets` (see the module docs for one cycle).
///
/// # Errors
/// Any error of the sensor (forward kinematics, singular pose), the controller (singular `K` or decomposition),
/// the arm (singular Jacobian) or the world (equilibrium, contact lost); the world keeps its last valid state.
///
/// ```
/// use hybrid3rpr::closed_loop::{press_and_slide, run_closed_loop, ContactKind, LoopOptions};
/// let s = press_and_slide(ContactKind::FrictionlessPlanar).unwrap();
/// let mut world = s.world;
/// let run = run_closed_loop(&mut world, &s.targets, &LoopOptions { cycles: 12, gain: 1.0 }).unwrap();
/// assert_eq!(run.records.len(), 13);
/// ```
pub fn run_closed_loop(
    world: &mut World,
    targets: &Targets,
    options: &LoopOptions,
) -> Result<Run, HybridError> {
    if !(options.gain > 0.0 && options.gain <= 1.0) {
        return Err(HybridError::InvalidParameter {
            what: "loop gain",
            value: options.gain,
        });
    }
    if !targets
        .force
        .iter()
        .chain(targets.position.iter())
        .all(|v| v.is_finite())
    {
        return Err(HybridError::NonFinite { what: "targets" });
    }
    let dim_t = world.chart.kind.dim_t();
    let dim_w = 3 - dim_t;
    let mut records = Vec::with_capacity(options.cycles + 1);
    // The sensor's tracker starts from the pose the camera and the arm's encoders imply.
    let mut rel_estimate = world
        .wrist_base_pose()
        .inverse()
        .compose(&world.workpiece_pose());
    for cycle in 0..=options.cycles {
        // Sensor: leg lengths → platform pose relative to the wrist base → wrench and rigidity, to ground.
        let l = world.leg_lengths()?;
        let (rel, w_base) = world.wrist.measured_wrench(&l, &rel_estimate)?;
        rel_estimate = rel;
        let base = world.wrist_base_pose();
        let w_ground = base.wrench_to_parent(&w_base);
        // Camera: workpiece pose → chart coordinates and the contact model there.
        let x = world.workpiece_pose();
        let q = world.chart.coordinates(&x);
        let contact = world.chart.model(&q);
        let (mu, _residual) = contact.split_wrench(&w_ground);
        let mut d_mu = [0.0; 3];
        let mut d_q = [0.0; 3];
        for i in 0..dim_w {
            d_mu[i] = targets.force[i] - mu[i];
        }
        for i in 0..dim_t {
            d_q[i] = targets.position[i] - q[i];
        }
        let norm = |v: &[f64]| v.iter().fold(0.0, |acc, a| acc + a * a).sqrt();
        records.push(CycleRecord {
            cycle,
            force_error: norm(&d_mu[..dim_w]),
            position_error: norm(&d_q[..dim_t]),
            force: mu,
            position: q,
            reaction: world.reaction(),
            joints: world.psi,
        });
        if cycle == options.cycles {
            break;
        }
        let k_ground = base.stiffness_to_parent(&world.wrist.rigidity(&rel)?);
        for v in d_mu.iter_mut().chain(d_q.iter_mut()) {
            *v *= options.gain;
        }
        let step = crate::control::hybrid_step(&k_ground, &contact, &d_mu[..dim_w], &d_q[..dim_t])?;
        let d_psi = world.arm.joint_increments(&world.psi, &step.delta_d_g)?;
        world.set_joints(world.psi + d_psi)?;
    }
    Ok(Run {
        records,
        dim_t,
        dim_w,
    })
}

/// A ready-made world and its targets.
///
/// ```
/// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::PointWithFriction).unwrap();
/// assert_eq!(s.world.chart().kind(), hybrid3rpr::closed_loop::ContactKind::PointWithFriction);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The world in its initial equilibrium.
    pub world: World,
    /// The targets.
    pub targets: Targets,
}

/// Module 5's scenario (Fig. 5.6/5.12): press the workpiece on the ground to a target force while moving it to a
/// target position, for each contact kind.
///
/// World: arm base `(0, 0.6)` m, links `[0.45, 0.40, 0.10]` m, elbow up; [`Wrist3RPR::example`] at the end of
/// link 3; the workpiece's contact point 0.08 m below the platform origin; ground line `y = 0`. Initially the
/// contact point is at `x = 0.5` m, the workpiece upright and the wrist 1 mm compressed (≈ 3.6 N). Targets:
///
/// | kind | force target `μ*` (W basis of Table 1) | position target `q*` |
/// |---|---|---|
/// | frictionless point | normal 20 N | slide +5 cm, rotate +0.1 rad |
/// | point with friction | normal 20 N, tangential 2 N | rotate +0.1 rad |
/// | frictionless planar | normal 20 N, couple 0.2 N·m about the contact point | slide +5 cm |
/// | anchored | tangential 2 N, normal 20 N, 0.2 N·m about the contact point | — |
///
/// With gain 1 both errors fall below 1e-6 of their initial values after 7 (frictionless point), 6 (point with
/// friction), 4 (frictionless planar) and 6 (anchored) cycles, and reach the 1e-13 roundoff floor by cycle 14;
/// `tests/closed_loop.rs` requires at most 10.
///
/// # Errors
/// Only if the built-in data were inconsistent (not expected): [`HybridError::Unreachable`], equilibrium errors.
///
/// ```
/// let s = hybrid3rpr::closed_loop::press_and_slide(hybrid3rpr::closed_loop::ContactKind::FrictionlessPoint).unwrap();
/// assert_eq!(s.targets.force[0], 20.0);
/// ```
pub fn press_and_slide(kind: ContactKind) -> Result<Scenario, HybridError> {
    let arm = Arm3R::new(
        Vector2::new(0.0, 0.6),
        [0.45, 0.40, 0.10],
        PlanarPose::identity(),
    )?;
    let wrist = Wrist3RPR::example();
    let tip = Vector2::new(0.0, -0.08);
    let work0 = PlanarPose::new(0.5, 0.08, 0.0);
    // Wrist 1 mm compressed: the platform 0.119 m below the base instead of the rest 0.12 m.
    let rel0 = PlanarPose::new(0.0, -0.119, 0.0);
    let base0 = work0.compose(&rel0.inverse());
    let psi0 = arm.inverse_kinematics(&base0, Elbow::Up)?;
    let chart = ContactChart::new(kind, Vector2::zeros(), 0.0, tip, &work0)?;
    let world = World::new(arm, wrist, chart, psi0)?;
    let q = world.chart.coordinates(&world.workpiece_pose());
    let (force, position) = match kind {
        ContactKind::FrictionlessPoint => (
            Vector3::new(20.0, 0.0, 0.0),
            Vector3::new(q[0] + 0.05, q[1] + 0.1, 0.0),
        ),
        ContactKind::PointWithFriction => (
            Vector3::new(20.0, 2.0, 0.0),
            Vector3::new(q[0] + 0.1, 0.0, 0.0),
        ),
        ContactKind::FrictionlessPlanar => (
            Vector3::new(20.0, 0.2, 0.0),
            Vector3::new(q[0] + 0.05, 0.0, 0.0),
        ),
        ContactKind::Anchored => (Vector3::new(2.0, 20.0, 0.2), Vector3::zeros()),
    };
    Ok(Scenario {
        world,
        targets: Targets { force, position },
    })
}
