//! Module 5's press-and-slide scenario, one per contact kind.

use super::{ContactChart, ContactKind, Targets, World};
use crate::{Arm3R, Elbow, HybridError, PlanarPose, Wrist3RPR};
use nalgebra::{Vector2, Vector3};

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
