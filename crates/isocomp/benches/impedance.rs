//! Cost of one control tick of the spatial impedance controller (eq. 41, seed 001) on a 6-DoF PUMA-like arm;
//! the target is ≤ 300 ns per tick (a 1–4 kHz loop). `torque_into` with a reused workspace allocates nothing.
//!
//! ```text
//! cargo bench -p isocomp --bench impedance -- --warm-up-time 1 --measurement-time 3
//! ```
//!
//! Instruction counts (stable on a loaded machine): with `KINESTAT_COUNT=<kernel>:<N>` the binary runs that
//! kernel `N` times and exits without criterion, so that
//!
//! ```text
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/deps/impedance-<hash> # N = 0 and N
//! ```
//!
//! gives instructions per call as `(I(N) − I(0)) / N`. Kernels: `jacobian` (screw-core `jacobian_into`,
//! `Matrix6xX`), `tick_joint`, `tick_spatial`, `tick_inertial`, `tick_none` (`torque_into` with the damping
//! law named), `compliance` (`compliance_torque_into`), `body_wrench`. The same mode gives the CPU time per
//! call on a shared machine (descheduled time excluded), e.g. best of 5 of
//!
//! ```text
//! KINESTAT_COUNT=tick_spatial:2000000 /usr/bin/time -f %U target/release/deps/impedance-<hash>   # s / 2e6
//! ```
#![allow(missing_docs)]

use criterion::Criterion;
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

struct Fixture {
    arm: SerialChain,
    comp: SpatialCompliance,
    damp: SpatialDamping,
    q: [f64; 6],
    qdot: [f64; 6],
    grav: [f64; 6],
    virt: MovingFrame,
    sensed: Wrench,
}

fn fixture() -> Fixture {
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
    Fixture {
        arm,
        comp,
        damp,
        q,
        qdot,
        grav,
        virt,
        sensed,
    }
}

fn input(f: &Fixture) -> ControlInput<'_> {
    ControlInput {
        q: &f.q,
        qdot: &f.qdot,
        virtual_frame: f.virt,
        sensed_wrench: f.sensed,
        gravity_compensation: Some(&f.grav),
        friction_compensation: None,
    }
}

fn controller(f: &Fixture, kernel: &str) -> Option<ImpedanceController> {
    let (law, gamma) = match kernel {
        "tick_joint" => (DampingLaw::Joint(DMatrix::identity(6, 6) * 2.0), 1.5),
        "tick_spatial" => (DampingLaw::Spatial(f.damp), 1.5),
        "tick_inertial" => (DampingLaw::Inertial(f.damp), 1.5),
        "tick_none" => (DampingLaw::None, 1.5),
        "compliance" => (DampingLaw::None, 1.0),
        _ => return None,
    };
    Some(ImpedanceController::new(f.arm.clone(), f.comp, law, gamma).expect("valid controller"))
}

fn bench(c: &mut Criterion) {
    let f = fixture();
    let (arm, q, virt) = (&f.arm, f.q, f.virt);
    let input = input(&f);
    let mut j = Matrix6xX::zeros(6);
    c.bench_function("impedance: jacobian_into (6R)", |b| {
        b.iter(|| arm.jacobian_into(black_box(&q), &Point3::origin(), &mut j))
    });
    for (name, kernel) in [
        ("eq. 41, B_j joint damping", "tick_joint"),
        ("eq. 31, spatial damping eq. 35", "tick_spatial"),
        ("eq. 31, inertial damping eq. 36", "tick_inertial"),
    ] {
        let ctl = controller(&f, kernel).expect("known kernel");
        let mut ws = ctl.workspace();
        let mut tau = [0.0; 6];
        c.bench_function(&format!("impedance tick 6R: {name}"), |b| {
            b.iter(|| ctl.torque_into(black_box(&input), &mut ws, &mut tau))
        });
    }
    let ctl = controller(&f, "compliance").expect("known kernel");
    let mut ws = ctl.workspace();
    let mut tau = [0.0; 6];
    c.bench_function("impedance: compliance_torque_into (eq. 32, 6R)", |b| {
        b.iter(|| ctl.compliance_torque_into(black_box(&q), &virt.pose, &mut ws, &mut tau))
    });
    let h_r = arm.base_from_tip(&q).expect("valid q");
    c.bench_function("impedance: body_wrench (eq. 17)", |b| {
        b.iter(|| f.comp.body_wrench(black_box(&h_r), &virt.pose))
    });
}

/// `KINESTAT_COUNT=<kernel>:<N>`: run a kernel N times for instruction counting (see the module docs).
fn count(spec: &str) {
    let (kernel, n) = spec.split_once(':').unwrap_or((spec, "1000"));
    let n: usize = n.parse().unwrap_or(1000);
    let f = fixture();
    let input = input(&f);
    let mut tau = [0.0; 6];
    match (kernel, controller(&f, kernel)) {
        ("jacobian", _) => {
            let mut j = Matrix6xX::zeros(6);
            (0..n).for_each(|_| {
                black_box(
                    f.arm
                        .jacobian_into(black_box(&f.q), &Point3::origin(), &mut j),
                )
                .ok();
            })
        }
        ("body_wrench", _) => {
            let h_r = f.arm.base_from_tip(&f.q).expect("valid q");
            (0..n).for_each(|_| {
                black_box(f.comp.body_wrench(black_box(&h_r), &f.virt.pose)).ok();
            })
        }
        ("compliance", Some(ctl)) => {
            let mut ws = ctl.workspace();
            (0..n).for_each(|_| {
                black_box(ctl.compliance_torque_into(
                    black_box(&f.q),
                    &f.virt.pose,
                    &mut ws,
                    &mut tau,
                ))
                .ok();
            })
        }
        (_, Some(ctl)) => {
            let mut ws = ctl.workspace();
            (0..n).for_each(|_| {
                black_box(ctl.torque_into(black_box(&input), &mut ws, &mut tau)).ok();
            })
        }
        (other, None) => eprintln!("unknown kernel {other}"),
    }
    black_box(tau);
}

fn main() {
    if let Ok(spec) = std::env::var("KINESTAT_COUNT") {
        count(&spec);
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
