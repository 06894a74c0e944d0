//! The six-joint kernels allocate nothing per posture: a counting global allocator (stats_alloc, this test
//! binary only) around `Synthesizer::synthesize_into` (a reused result) for every kind and both arrangements,
//! its refusals, and the batch
//! with caller buffers on the current thread's loop (the batch's only allocation is one small vector of chunk
//! handles per call, counted separately).
//!
//! One `#[test]` only, so that no other test thread allocates while the count runs.

use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    Arrangement, BatchOutputs, BatchStatus, SynthesisParams, Synthesizer, Target,
};
use nalgebra::{DMatrix, Point3, Vector3};
use screw_core::{SerialChain, Wrench};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn fast_synthesis_allocates_nothing_per_posture() {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let arm = SerialChain::from_dh(&d, &a, &alpha).unwrap();
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
    let kp_full = JointStiffness::full(DMatrix::from_fn(
        6,
        6,
        |r, c| {
            if r == c {
                600.0
            } else {
                10.0
            }
        },
    ))
    .unwrap();
    let params = SynthesisParams::default();
    let p = arm.base_from_tip(&q).unwrap() * Point3::origin();
    let w = Wrench::new(Vector3::z(), Vector3::z() * 0.05, p);
    let targets = [
        Target::local(2e-3, 1.7e-3),
        Target::screw(2e-3, 1.7e-3, w, Vector3::new(0.01, 0.0, 0.0)),
        Target::screw_a(2e-3, 1.7e-3, w),
        Target::screw_b(2e-3, 1.7e-3, w),
    ];
    let mut synths = Vec::new();
    for t in &targets {
        for arr in [Arrangement::Parallel, Arrangement::Serial] {
            for k in [&kp, &kp_full] {
                synths.push(Synthesizer::new(&arm, k, t, arr, &params).unwrap());
            }
        }
    }
    let n = 64;
    let qs: Vec<f64> = (0..n)
        .flat_map(|i| q.map(|x| x + i as f64 * 1e-2))
        .collect();
    let mut kc = vec![0.0; 36 * n];
    let (mut ok, mut cond) = (vec![false; n], vec![0.0; n]);
    let mut outs: Vec<_> = synths.iter().map(|s| s.synthesize(&q).unwrap()).collect();

    let mut run = || {
        let region = Region::new(GLOBAL);
        for _ in 0..20 {
            for (s, out) in synths.iter().zip(outs.iter_mut()) {
                s.synthesize_into(black_box(&q), out).unwrap();
                black_box(&*out);
                // Refusals allocate nothing either (errors carry only numbers and &'static str).
                black_box(s.synthesize_into(black_box(&[0.0; 6]), out).unwrap_err());
                black_box(s.synthesize_into(black_box(&q[..5]), out).unwrap_err());
            }
        }
        region.change()
    };
    // The counter is process-wide and the test harness's main thread allocates at start-up concurrently
    // (seen as 4 stray allocations in some runs). A per-call allocation would show in every run (≥ 960
    // here: 20 × 16 synthesizers × 3 calls), so the smallest count of a few runs must be exactly zero.
    let stats = (0..5)
        .map(|_| run())
        .min_by_key(|s| s.allocations + s.reallocations)
        .unwrap();
    assert_eq!(
        (stats.allocations, stats.reallocations),
        (0, 0),
        "synthesize allocated: {stats:?}"
    );

    // The batch: a bounded number of allocations per call (rayon's job plumbing and the chunk handles), not
    // per posture: 64 and 640 postures allocate alike.
    let count = |qs: &[f64], kc: &mut [f64], ok: &mut [bool], cond: &mut [f64]| {
        let region = Region::new(GLOBAL);
        let refusals = synths[0]
            .synthesize_batch_into(
                qs,
                BatchOutputs {
                    kc_joint: kc,
                    ..BatchOutputs::default()
                },
                BatchStatus { ok, cond },
            )
            .unwrap();
        assert!(refusals.is_empty());
        region.change().allocations
    };
    let small = count(&qs, &mut kc, &mut ok, &mut cond);
    let qs10: Vec<f64> = qs.iter().cycle().take(10 * qs.len()).copied().collect();
    let mut kc10 = vec![0.0; 360 * n];
    let (mut ok10, mut cond10) = (vec![false; 10 * n], vec![0.0; 10 * n]);
    let large = count(&qs10, &mut kc10, &mut ok10, &mut cond10);
    assert!(
        small <= 64 && large <= 64,
        "batch allocations: {small} for {n}, {large} for {}",
        10 * n
    );

    // The count works: a fresh result allocates.
    let region = Region::new(GLOBAL);
    black_box(
        isocomp::synthesis::synthesize(&arm, &q, &kp, &targets[0], Arrangement::Parallel, &params)
            .unwrap(),
    );
    assert!(region.change().allocations >= 1);
}
