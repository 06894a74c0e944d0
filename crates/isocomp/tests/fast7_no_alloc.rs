//! The 7-joint engine of the front door allocates nothing per posture: a counting global allocator
//! (stats_alloc, this test binary only) around `Synthesizer::synthesize_into` for every kind, both arrangements, diagonal and full `k_p`,
//! with and without a self-motion stiffness, and its refusals; the batch allocates a bounded number of times
//! per call, not per posture.
//!
//! One `#[test]` only, so that no other test thread allocates while the count runs.

use isocomp::examples;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    Arrangement, BatchOutputs, BatchStatus, NullspaceStiffness, SynthesisParams, Synthesizer,
    Target,
};
use nalgebra::{DMatrix, Point3, Vector3};
use screw_core::Wrench;
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn fast7_allocates_nothing_per_posture() {
    let ex = examples::panda();
    let q = ex.q.clone();
    let kp = JointStiffness::diagonal(&ex.kp).unwrap();
    let kp_full = JointStiffness::full(DMatrix::from_fn(
        7,
        7,
        |r, c| if r == c { 1e4 } else { 50.0 },
    ))
    .unwrap();
    let p = ex.arm.base_from_tip(&q).unwrap() * Point3::origin();
    let w = Wrench::new(Vector3::z(), Vector3::z() * 0.05, p);
    let targets = [
        Target::local(ex.cd, ex.cr),
        Target::screw(ex.cd, ex.cr, w, Vector3::new(0.01, 0.0, 0.0)),
        Target::screw_a(ex.cd, ex.cr, w),
        Target::screw_b(ex.cd, ex.cr, w),
    ];
    let kn = NullspaceStiffness::Scalar(300.0);
    let mut synths = Vec::new();
    for t in &targets {
        for arr in [Arrangement::Parallel, Arrangement::Serial] {
            for k in [&kp, &kp_full] {
                for n in [None, Some(&kn)] {
                    let params = SynthesisParams {
                        nullspace_stiffness: n.cloned(),
                        ..Default::default()
                    };
                    let f = Synthesizer::new(&ex.arm, k, t, arr, &params).unwrap();
                    let out = f.synthesize(&q).unwrap();
                    synths.push((f, out));
                }
            }
        }
    }
    let mut run = || {
        let region = Region::new(GLOBAL);
        for _ in 0..10 {
            for (s, out) in &mut synths {
                s.synthesize_into(black_box(&q), out).unwrap();
                black_box(&*out);
                black_box(s.synthesize_into(black_box(&[0.0; 7]), out).unwrap_err());
                black_box(s.synthesize_into(black_box(&q[..5]), out).unwrap_err());
            }
        }
        region.change()
    };
    // As in the 6-DoF test: the counter is process-wide, so the smallest count of a few runs must be zero.
    let stats = (0..5)
        .map(|_| run())
        .min_by_key(|s| s.allocations + s.reallocations)
        .unwrap();
    assert_eq!(
        (stats.allocations, stats.reallocations),
        (0, 0),
        "synthesize_into allocated: {stats:?}"
    );

    let count = |n: usize| {
        let qs: Vec<f64> = (0..n)
            .flat_map(|i| q.iter().map(move |x| x + 1e-4 * i as f64))
            .collect();
        let mut kc = vec![0.0; 49 * n];
        let (mut ok, mut cond) = (vec![false; n], vec![0.0; n]);
        let region = Region::new(GLOBAL);
        let refusals = synths[0]
            .0
            .synthesize_batch_into(
                &qs,
                BatchOutputs {
                    kc_joint: &mut kc,
                    ..Default::default()
                },
                BatchStatus {
                    ok: &mut ok,
                    cond: &mut cond,
                },
            )
            .unwrap();
        assert!(refusals.is_empty());
        region.change().allocations
    };
    let (small, large) = (count(300), count(3000));
    assert!(
        small <= 64 && large <= 64,
        "batch allocations: {small} for 300, {large} for 3000"
    );
}
