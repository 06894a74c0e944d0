//! Forward kinematics, Jacobians and the kinematic Hessian of the PUMA of Verotti et al. 2016 (6 revolute joints) and of a 7-joint general chain.
//!
//! `cargo bench -p screw-core --bench kinematics`
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, Matrix6, Matrix6xX, Point3, Unit, Vector3};
use screw_core::{Joint, JointKind, SerialChain};
use std::hint::black_box;

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).expect("finite DH table")
}

/// Seven joints with tilted axes and one prismatic joint (URDF-like, not DH).
fn general7() -> SerialChain {
    let joints = (0..7)
        .map(|i| {
            let f = i as f64;
            let kind = if i == 3 {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            Joint::new(
                format!("j{i}"),
                kind,
                Isometry3::new(
                    Vector3::new(0.1 * f, 0.05, 0.2),
                    Vector3::new(0.3, -0.2 * f, 0.1),
                ),
                Unit::new_normalize(Vector3::new(0.2, 1.0 - 0.1 * f, 0.5)),
            )
        })
        .collect();
    SerialChain::new(joints, Isometry3::translation(0.0, 0.0, 0.1)).expect("seven finite joints")
}

fn bench(c: &mut Criterion) {
    let arm = puma();
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let p = Point3::new(0.0, 0.0, 0.05);
    c.bench_function("puma/base_from_tip", |b| {
        b.iter(|| black_box(&arm).base_from_tip(black_box(&q)))
    });
    let mut j = Matrix6xX::zeros(6);
    c.bench_function("puma/jacobian_into(Matrix6xX) incl. FK", |b| {
        b.iter(|| {
            black_box(&arm)
                .jacobian_into(black_box(&q), black_box(&p), &mut j)
                .map(|_| ())
        })
    });
    let mut j6 = Matrix6::zeros();
    c.bench_function("puma/jacobian_into(Matrix6) incl. FK", |b| {
        b.iter(|| {
            black_box(&arm)
                .jacobian_into(black_box(&q), black_box(&p), &mut j6)
                .map(|_| ())
        })
    });
    let mut h = vec![Matrix6xX::zeros(6); 6];
    c.bench_function("puma/jacobian_hessian_into incl. FK and J", |b| {
        b.iter(|| {
            black_box(&arm)
                .jacobian_hessian_into(black_box(&q), black_box(&p), &mut j, &mut h)
                .map(|_| ())
        })
    });
    c.bench_function("puma/jacobian (allocating)", |b| {
        b.iter(|| black_box(&arm).jacobian(black_box(&q), black_box(&p)))
    });
    c.bench_function("puma/body_jacobian (allocating)", |b| {
        b.iter(|| black_box(&arm).body_jacobian(black_box(&q)))
    });

    let arm7 = general7();
    let q7 = [0.1, -0.4, 0.7, 0.05, 1.2, -0.9, 0.3];
    let mut j7 = Matrix6xX::zeros(7);
    c.bench_function("general7/jacobian_into(Matrix6xX) incl. FK", |b| {
        b.iter(|| {
            black_box(&arm7)
                .jacobian_into(black_box(&q7), black_box(&p), &mut j7)
                .map(|_| ())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
