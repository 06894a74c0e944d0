//! The 7-DoF tick of `ArmImpedanceController` (null space, inertia-aware damping, with and without `M`)
//! allocates nothing once the workspace exists: a counting global allocator (stats_alloc, this test binary
//! only), plus a positive control that sees the allocating `torque`.
//!
//! One `#[test]` only, so that no other test thread allocates while the count runs.

use isocomp::examples;
use isocomp::impedance::{
    ArmImpedanceController, ControlInput, DampingLaw, ImpedanceController, MovingFrame,
    NullSpaceTask, SpatialCompliance, SpatialDamping, TaskDamping, DEFAULT_REGULARISATION,
};
use nalgebra::{DMatrix, Point3, Rotation3, Vector3, Vector6};
use screw_core::{Twist, Wrench};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn arm_tick_does_not_allocate() {
    std::thread::sleep(std::time::Duration::from_millis(200));
    let panda = examples::panda();
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::new(800.0, 800.0, 300.0),
        Vector3::new(20.0, 15.0, 10.0),
    )
    .unwrap();
    let sd = SpatialDamping::new(
        Rotation3::identity(),
        Vector3::repeat(20.0),
        Vector3::repeat(0.5),
    )
    .unwrap();
    let q = panda.q.clone();
    let qdot = [0.1, -0.2, 0.3, 0.0, 0.5, -0.1, 0.2];
    let h_v = panda.arm.base_from_tip(&q).unwrap();
    let virt = MovingFrame::new(
        h_v,
        Twist::new(
            Vector3::new(0.01, 0.0, 0.0),
            Vector3::zeros(),
            Point3::origin(),
        ),
    );
    let m = DMatrix::from_fn(
        7,
        7,
        |i, j| if i == j { 1.0 + 0.1 * i as f64 } else { 0.02 },
    );
    let input = ControlInput {
        q: &q,
        qdot: &qdot,
        virtual_frame: virt,
        sensed_wrench: Wrench::zero(Point3::origin()),
        gravity_compensation: None,
        friction_compensation: None,
    };
    for (law, td) in [
        (
            DampingLaw::None,
            Some(TaskDamping::DoubleDiagonalization(Vector6::repeat(1.0))),
        ),
        (DampingLaw::None, Some(TaskDamping::ConstantRatio(1.0))),
        (DampingLaw::Spatial(sd), None),
    ] {
        let base = ImpedanceController::new(panda.arm.clone(), c, law, 1.0).unwrap();
        let ns = NullSpaceTask::new(q.clone(), vec![50.0; 7], vec![5.0; 7]).unwrap();
        let ctl = ArmImpedanceController::new(base, Some(ns), td, DEFAULT_REGULARISATION).unwrap();
        let mut ws = ctl.workspace();
        let mut tau = [0.0; 7];
        ctl.torque_into(&input, Some(&m), &mut ws, &mut tau)
            .unwrap();
        let region = Region::new(GLOBAL);
        for _ in 0..100 {
            black_box(
                ctl.torque_into(black_box(&input), Some(&m), &mut ws, &mut tau)
                    .unwrap(),
            );
            if td.is_none() {
                black_box(
                    ctl.torque_into(black_box(&input), None, &mut ws, &mut tau)
                        .unwrap(),
                );
            }
            assert!(ctl
                .torque_into(&input, Some(&m), &mut ws, &mut [0.0; 5])
                .is_err());
        }
        let stats = region.change();
        assert_eq!((stats.allocations, stats.reallocations), (0, 0), "{td:?}");
        assert!(tau.iter().all(|t| t.is_finite()));
        let region = Region::new(GLOBAL);
        black_box(ctl.torque(&input, Some(&m)).unwrap());
        assert!(region.change().allocations > 0);
    }
}
