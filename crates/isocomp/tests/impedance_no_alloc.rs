//! The control tick of eq. 41 allocates nothing once the workspace exists: a counting global allocator
//! (stats_alloc, this test binary only) around `torque_into` and the per-term `*_into` laws for every damping
//! law, plus a positive control that sees the allocating `torque`.
//!
//! One `#[test]` only, so that no other test thread allocates while the count runs.

use isocomp::impedance::{
    ControlInput, DampingLaw, ImpedanceController, MovingFrame, SpatialCompliance, SpatialDamping,
};
use nalgebra::{DMatrix, Isometry3, Point3, Rotation3, Vector3};
use screw_core::{SerialChain, Twist, Wrench};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn control_tick_does_not_allocate() {
    // The counter is process-wide: let the test harness's main thread finish its start-up allocations
    // (it races with the first counted region otherwise; seen as 4 stray allocations) before counting.
    std::thread::sleep(std::time::Duration::from_millis(200));
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let arm = SerialChain::from_dh(&d, &a, &alpha).unwrap();
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::new(800.0, 800.0, 300.0),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .unwrap();
    let sd = SpatialDamping::new(
        Rotation3::identity(),
        Vector3::repeat(20.0),
        Vector3::repeat(0.5),
    )
    .unwrap();
    let q = [0.1, 0.3, -0.7, 0.5, 0.8, 1.1];
    let qdot = [0.1, -0.2, 0.3, 0.0, 0.5, -0.1];
    let grav = [0.0, 1.0, 0.5, 0.0, 0.1, 0.0];
    let virt = MovingFrame::new(
        Isometry3::new(Vector3::new(0.4, 0.1, 0.3), Vector3::new(0.1, 0.2, 0.3)),
        Twist::new(
            Vector3::new(0.01, 0.0, 0.0),
            Vector3::zeros(),
            Point3::origin(),
        ),
    );
    let sensed = Wrench::new(
        Vector3::new(0.0, 0.0, 5.0),
        Vector3::new(0.1, 0.0, 0.0),
        Point3::origin(),
    );
    for law in [
        DampingLaw::None,
        DampingLaw::Spatial(sd),
        DampingLaw::Inertial(sd),
        DampingLaw::Joint(DMatrix::identity(6, 6)),
    ] {
        let ctl = ImpedanceController::new(arm.clone(), c, law, 1.5).unwrap();
        let mut ws = ctl.workspace();
        let mut tau = [0.0; 6];
        let input = ControlInput {
            q: &q,
            qdot: &qdot,
            virtual_frame: virt,
            sensed_wrench: sensed,
            gravity_compensation: Some(&grav),
            friction_compensation: None,
        };
        // One warm-up tick outside the counted region: once-per-process initialisation is not a per-tick cost.
        ctl.torque_into(&input, &mut ws, &mut tau).unwrap();
        let region = Region::new(GLOBAL);
        for _ in 0..100 {
            black_box(
                ctl.torque_into(black_box(&input), &mut ws, &mut tau)
                    .unwrap(),
            );
            ctl.compliance_torque_into(&q, &virt.pose, &mut ws, &mut tau)
                .unwrap();
            ctl.damping_torque_into(&q, &qdot, &virt, &mut ws, &mut tau)
                .unwrap();
            ctl.force_feedback_torque_into(&q, &sensed, &mut ws, &mut tau)
                .unwrap();
            // Error paths allocate nothing either (the error enum holds only `&'static str` and numbers).
            assert!(ctl.torque_into(&input, &mut ws, &mut [0.0; 5]).is_err());
            black_box(c.body_wrench(&virt.pose, &Isometry3::identity()).unwrap());
        }
        let stats = region.change();
        assert_eq!(
            (stats.allocations, stats.reallocations),
            (0, 0),
            "{:?}",
            ctl.damping()
        );
        assert!(tau.iter().all(|t| t.is_finite()));
        // Positive control: the convenience `torque` allocates its workspace and output.
        let region = Region::new(GLOBAL);
        black_box(ctl.torque(&input).unwrap());
        assert!(region.change().allocations > 0);
    }
}
