//! `equilibrium::solve_into` with a caller workspace allocates nothing, Newton iterations and load steps
//! included: a counting global allocator (stats_alloc, this test binary only) around repeated solves.
//!
//! One `#[test]` only, so that no other test thread allocates while the count runs.
use isocomp::equilibrium::{solve, solve_into, EquilibriumParams, Workspace};
use nalgebra::{DMatrix, DVector, Point3, Vector3};
use screw_core::{SerialChain, Wrench};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn solve_into_allocates_nothing() {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let arm = SerialChain::from_dh(&d, &a, &alpha).unwrap();
    let q_e = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let k = DMatrix::from_diagonal(&DVector::from_row_slice(&[
        550.0, 470.0, 630.0, 770.0, 660.0, 530.0,
    ]));
    let p = Point3::from(arm.base_from_tip(&q_e).unwrap().translation.vector);
    let params = EquilibriumParams {
        load_steps: 3,
        ..Default::default()
    };
    let loads: Vec<Wrench> = (1..=20)
        .map(|s| {
            let s = s as f64;
            Wrench::new(
                Vector3::new(0.1, -0.2, 0.3) * s,
                Vector3::new(0.2, 0.1, -0.1) * s,
                p,
            )
        })
        .collect();
    let mut ws = Workspace::new(6);
    let mut q = [0.0; 6];
    let mut iterations = 0;

    // The allocator counts every thread. libtest's main thread does its own bookkeeping right after it
    // spawns this test's thread (seen: 4 allocations, 900 bytes, never freed, in some runs only), so the 20
    // solves are measured up to three times: an allocation inside `solve_into` would show in every pass.
    let mut passes = Vec::new();
    for _ in 0..3 {
        let region = Region::new(GLOBAL);
        for w in &loads {
            let r = solve_into(&arm, &q_e, &k, w, &params, &mut ws, &mut q).unwrap();
            iterations += black_box(r).iterations;
        }
        let stats = region.change();
        passes.push((stats.allocations, stats.reallocations));
        if passes.last() == Some(&(0, 0)) {
            break;
        }
    }
    assert!(iterations > 3 * loads.len(), "Newton ran: {iterations}");
    assert_eq!(
        passes.last(),
        Some(&(0, 0)),
        "solve_into allocated in every pass: {passes:?}"
    );

    // The count works: the allocating `solve` is seen, and it returns what the workspace variant did.
    let region = Region::new(GLOBAL);
    let eq = solve(&arm, &q_e, &k, &loads[19], &params).unwrap();
    assert!(region.change().allocations >= 1);
    assert_eq!(eq.q, q.to_vec());
}
