//! Cost of one control tick of the spatial impedance controller (eq. 41, seed 001) on a 6-DoF PUMA-like arm;
//! the target is ≤ 300 ns per tick (a 1–4 kHz loop). `torque_into` with a reused workspace allocates nothing.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use isocomp::impedance::{
    ControlInput, DampingLaw, ImpedanceController, MovingFrame, SpatialCompliance, SpatialDamping,
};
use nalgebra::{DMatrix, Isometry3, Matrix6xX, Point3, Rotation3, Vector3};
use screw_core::{SerialChain, Twist, Wrench};
use std::hint::black_box;

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).expect("finite DH table")
}

fn bench(c: &mut Criterion) {
    let arm = puma();
    let comp = SpatialCompliance::new(
        Rotation3::from_euler_angles(0.1, 0.2, 0.3),
        Vector3::new(800.0, 800.0, 300.0),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .expect("valid compliance");
    let damp = SpatialDamping::new(
        Rotation3::identity(),
        Vector3::repeat(20.0),
        Vector3::repeat(0.5),
    )
    .expect("valid damping");
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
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
    let input = ControlInput {
        q: &q,
        qdot: &qdot,
        virtual_frame: virt,
        sensed_wrench: sensed,
        gravity_compensation: Some(&grav),
        friction_compensation: None,
    };
    let mut j = Matrix6xX::zeros(6);
    c.bench_function("impedance: jacobian_into (6R)", |b| {
        b.iter(|| arm.jacobian_into(black_box(&q), &Point3::origin(), &mut j))
    });
    for (name, law) in [
        (
            "eq. 41, B_j joint damping",
            DampingLaw::Joint(DMatrix::identity(6, 6) * 2.0),
        ),
        ("eq. 31, spatial damping eq. 35", DampingLaw::Spatial(damp)),
        (
            "eq. 31, inertial damping eq. 36",
            DampingLaw::Inertial(damp),
        ),
    ] {
        let ctl = ImpedanceController::new(arm.clone(), comp, law, 1.5).expect("valid controller");
        let mut ws = ctl.workspace();
        let mut tau = [0.0; 6];
        c.bench_function(&format!("impedance tick 6R: {name}"), |b| {
            b.iter(|| ctl.torque_into(black_box(&input), &mut ws, &mut tau))
        });
    }
    let ctl = ImpedanceController::new(arm.clone(), comp, DampingLaw::None, 1.0).expect("valid");
    let mut ws = ctl.workspace();
    let mut tau = [0.0; 6];
    c.bench_function("impedance: compliance_torque_into (eq. 32, 6R)", |b| {
        b.iter(|| ctl.compliance_torque_into(black_box(&q), &virt.pose, &mut ws, &mut tau))
    });
    let h_r = arm.base_from_tip(&q).expect("valid q");
    c.bench_function("impedance: body_wrench (eq. 17)", |b| {
        b.iter(|| comp.body_wrench(black_box(&h_r), &virt.pose))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
