//! Synthesis cost per posture (seed 000 §10) on the §11 PUMA: the eventual target is ≤ 250 ns for the full
//! 6-DoF synthesis; this measures where the current implementation stands.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use isocomp::mapping::{cartesian_compliance, JointStiffness};
use isocomp::synthesis::{synthesize, synthesize_batch, Arrangement, SynthesisParams, Target};
use nalgebra::{Matrix6xX, Point3};
use screw_core::SerialChain;
use std::hint::black_box;

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).expect("finite DH table")
}

fn bench(c: &mut Criterion) {
    let arm = puma();
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let kp =
        JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).expect("positive");
    let target = Target::local(2.0e-3, 1.7e-3);
    let params = SynthesisParams::default();
    let mut j = Matrix6xX::zeros(6);
    c.bench_function("jacobian_into (6R)", |b| {
        b.iter(|| arm.jacobian_into(black_box(&q), &Point3::origin(), &mut j))
    });
    c.bench_function("cartesian_compliance (6R, diagonal k_p)", |b| {
        b.iter(|| cartesian_compliance(black_box(&j), &kp, Point3::origin()))
    });
    for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
        c.bench_function(
            &format!("synthesize local {arrangement:?} (6R, with report)"),
            |b| b.iter(|| synthesize(&arm, black_box(&q), &kp, &target, arrangement, &params)),
        );
    }
    let qs: Vec<f64> = (0..1000)
        .flat_map(|i| {
            let s = i as f64 * 1e-3;
            q.map(|x| x + s)
        })
        .collect();
    c.bench_function("synthesize_batch local Parallel, 1000 postures", |b| {
        b.iter(|| {
            synthesize_batch(
                &arm,
                black_box(&qs),
                &kp,
                &target,
                Arrangement::Parallel,
                &params,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
