//! The closed loop converges for every contact model (Module 5 scenario), the true reaction reaches the target,
//! and loss of contact / bad options are errors.

use hybrid3rpr::closed_loop::{
    press_and_slide, run_closed_loop, ContactKind, LoopOptions, Targets,
};
use hybrid3rpr::HybridError;
use nalgebra::Vector3;

/// The documented bound: both errors below 1e-6 of their initial values within this many cycles (measured: 7,
/// 6, 4, 6 for frictionless point, point with friction, frictionless planar, anchored).
const MAX_CYCLES_TO_1E6: usize = 10;

fn converges(kind: ContactKind) {
    let scenario = press_and_slide(kind).unwrap();
    let mut world = scenario.world;
    let run = run_closed_loop(
        &mut world,
        &scenario.targets,
        &LoopOptions {
            cycles: 15,
            gain: 1.0,
        },
    )
    .unwrap();
    let first = run.records[0];
    assert!(
        first.force_error > 10.0,
        "{kind:?}: initial force error {}",
        first.force_error
    );
    if run.dim_t > 0 {
        assert!(
            first.position_error > 0.04,
            "{kind:?}: initial position error {}",
            first.position_error
        );
    }
    let n = run.cycles_to_reduce(1e-6);
    assert!(
        n.is_some_and(|n| n <= MAX_CYCLES_TO_1E6),
        "{kind:?}: reduced by 1e-6 after {n:?} cycles; records {:#?}",
        run.records
    );
    // Independent of the sensor: the true reaction in the contact's W coordinates equals the target, the
    // workpiece is in equilibrium and the contact holds.
    let q = world.chart().coordinates(&world.workpiece_pose());
    let contact = world.chart().model(&q);
    let (mu_true, outside) = contact.split_wrench(&world.reaction());
    for i in 0..run.dim_w {
        assert!(
            (mu_true[i] - scenario.targets.force[i]).abs() < 1e-8,
            "{kind:?}: μ {mu_true} vs target"
        );
    }
    for i in 0..run.dim_t {
        assert!(
            (q[i] - scenario.targets.position[i]).abs() < 1e-10,
            "{kind:?}: q {q} vs target"
        );
    }
    assert!(
        outside.norm() < 1e-8,
        "{kind:?}: reaction outside W: {outside}"
    );
    assert!(world.equilibrium_residual().norm() < 1e-9);
    if kind != ContactKind::Anchored {
        assert!(world.normal_force() > 0.0);
    }
    // The sensed force agrees with the true reaction at every cycle.
    for r in &run.records {
        let sensed = contact.wrench_from_coordinates(&r.force);
        let (mu_r, _) = world.chart().model(&r.position).split_wrench(&r.reaction);
        assert!(
            (r.force - mu_r).norm() < 1e-8,
            "{kind:?} cycle {}: sensed {} true {}",
            r.cycle,
            r.force,
            mu_r
        );
        assert!(sensed.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn frictionless_point_press_and_slide_converges() {
    converges(ContactKind::FrictionlessPoint);
}

#[test]
fn point_with_friction_press_and_rotate_converges() {
    converges(ContactKind::PointWithFriction);
}

#[test]
fn frictionless_planar_press_and_slide_converges() {
    converges(ContactKind::FrictionlessPlanar);
}

#[test]
fn anchored_force_control_converges() {
    converges(ContactKind::Anchored);
}

#[test]
fn a_smaller_gain_converges_geometrically() {
    // Gain 0.5: the error roughly halves each cycle once the loop is in its linear regime.
    let scenario = press_and_slide(ContactKind::FrictionlessPoint).unwrap();
    let mut world = scenario.world;
    let run = run_closed_loop(
        &mut world,
        &scenario.targets,
        &LoopOptions {
            cycles: 30,
            gain: 0.5,
        },
    )
    .unwrap();
    let n = run.cycles_to_reduce(1e-6).unwrap();
    assert!((15..=30).contains(&n), "gain 0.5 took {n} cycles");
    for w in run.records.windows(2).skip(5).take(10) {
        let ratio = w[1].force_error / w[0].force_error;
        assert!(
            (0.3..0.7).contains(&ratio),
            "cycle {}: ratio {ratio}",
            w[1].cycle
        );
    }
}

#[test]
fn pulling_the_ground_is_reported_as_contact_loss() {
    let scenario = press_and_slide(ContactKind::FrictionlessPoint).unwrap();
    let mut world = scenario.world;
    let pull = Targets {
        force: Vector3::new(-5.0, 0.0, 0.0),
        position: scenario.targets.position,
    };
    let before = world.clone();
    let err = run_closed_loop(
        &mut world,
        &pull,
        &LoopOptions {
            cycles: 3,
            gain: 1.0,
        },
    )
    .unwrap_err();
    assert!(matches!(err, HybridError::ContactLost { normal_force } if normal_force <= 0.0));
    // The world keeps its last valid state (the contact still holds).
    assert!(world.normal_force() > 0.0);
    assert_eq!(before.chart(), world.chart());
}

#[test]
fn bad_options_are_errors() {
    let scenario = press_and_slide(ContactKind::FrictionlessPoint).unwrap();
    let mut world = scenario.world;
    for gain in [0.0, 1.5, f64::NAN] {
        assert!(matches!(
            run_closed_loop(
                &mut world,
                &scenario.targets,
                &LoopOptions { cycles: 3, gain }
            ),
            Err(HybridError::InvalidParameter {
                what: "loop gain",
                ..
            })
        ));
    }
    let nan = Targets {
        force: Vector3::new(f64::NAN, 0.0, 0.0),
        position: scenario.targets.position,
    };
    assert!(matches!(
        run_closed_loop(&mut world, &nan, &LoopOptions::default()),
        Err(HybridError::NonFinite { .. })
    ));
}
