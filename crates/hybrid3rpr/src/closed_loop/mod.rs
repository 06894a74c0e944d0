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

mod chart;
mod scenario;
mod world;

pub use chart::{ContactChart, ContactKind};
pub use scenario::{press_and_slide, Scenario};
pub use world::World;

use crate::HybridError;
use nalgebra::Vector3;
use screw_core::planar::PlanarWrench;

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
