//! Stiffness under load on the PUMA of Verotti et al. 2016 §11, per call, beside the Jacobian it starts from:
//! the geometric stiffness `G` of a 50 N push, the loaded stiffness `J⁻ᵀ (k − G) J⁻¹` and the load-aware
//! synthesis.
//!
//! `cargo bench -p isocomp --bench loaded`
use criterion::{criterion_group, criterion_main, Criterion};
use isocomp::equilibrium::load_geometric_stiffness;
use isocomp::loaded::{loaded_stiffness, synthesize_preloaded, LoadedParams};
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
use nalgebra::{DMatrix, DVector, Matrix6xX, Point3, Vector3};
use screw_core::{SerialChain, Wrench};
use std::hint::black_box;

const K_P: [f64; 6] = [550.0, 470.0, 630.0, 770.0, 660.0, 530.0];

fn bench(c: &mut Criterion) {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let arm = SerialChain::from_dh(&d, &a, &alpha).expect("finite DH table");
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let p = Point3::origin();
    let k = DMatrix::from_diagonal(&DVector::from_row_slice(&K_P));
    let kp = JointStiffness::diagonal(&K_P).expect("positive");
    let tool = Point3::from(arm.base_from_tip(&q).expect("finite").translation.vector);
    let w = Wrench::new(Vector3::new(0.0, 0.0, -50.0), Vector3::zeros(), tool);
    let params = LoadedParams::default();

    let mut j = Matrix6xX::zeros(6);
    c.bench_function("puma/jacobian_into (reference)", |b| {
        b.iter(|| {
            black_box(&arm)
                .jacobian_into(black_box(&q), &p, &mut j)
                .map(|_| ())
        })
    });
    let mut h = vec![Matrix6xX::zeros(6); 6];
    c.bench_function("puma/jacobian_hessian_into", |b| {
        b.iter(|| {
            black_box(&arm)
                .jacobian_hessian_into(black_box(&q), &p, &mut j, &mut h)
                .map(|_| ())
        })
    });
    arm.jacobian_into(&q, &p, &mut j).expect("valid posture");
    let load = w.to_vector();
    c.bench_function("puma/load_geometric_stiffness (from J)", |b| {
        b.iter(|| load_geometric_stiffness(black_box(&arm), black_box(&j), black_box(&load)))
    });
    c.bench_function("puma/loaded_stiffness", |b| {
        b.iter(|| loaded_stiffness(black_box(&arm), black_box(&q), &k, &w, &params))
    });
    let target = Target::local(2e-3, 1.7e-3);
    let sp = SynthesisParams::default();
    c.bench_function("puma/synthesize_preloaded (parallel, local)", |b| {
        b.iter(|| {
            synthesize_preloaded(
                black_box(&arm),
                black_box(&q),
                &kp,
                &target,
                Arrangement::Parallel,
                &w,
                &sp,
                &params,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
