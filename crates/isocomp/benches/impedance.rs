//! Cost of one control tick of the spatial impedance controller (Fasse & Broenink 1997 eq. 41) on a 6-DoF
//! PUMA-like arm (target ≤ 300 ns per tick, a 1–4 kHz loop), and of the 7-DoF Panda tick of
//! `ArmImpedanceController` with null space and inertia-aware damping (`M` given, target ≤ 400 ns) and with
//! the kinematic null space and spatial damping (no `M`, target ≤ 250 ns). `torque_into` with a reused
//! workspace allocates nothing.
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
//! law named), `compliance` (`compliance_torque_into`), `body_wrench`, and on the Panda `arm7_base` (eq. 41
//! alone, spatial damping), `arm7_no_m` (kinematic null space, spatial damping), `arm7_m_double` /
//! `arm7_m_ratio` (dynamically consistent null space, damping by double diagonalisation / constant ratio). The same mode gives the CPU time per
//! call on a shared machine (descheduled time excluded), e.g. best of 5 of
//!
//! ```text
//! KINESTAT_COUNT=tick_spatial:2000000 /usr/bin/time -f %U target/release/deps/impedance-<hash>   # s / 2e6
//! ```
#![allow(missing_docs)]

use criterion::Criterion;
use isocomp::examples;
use isocomp::impedance::{
    ArmImpedanceController, ControlInput, DampingLaw, ImpedanceController, MovingFrame,
    NullSpaceTask, SpatialCompliance, SpatialDamping, TaskDamping, DEFAULT_REGULARISATION,
};
use nalgebra::{DMatrix, Isometry3, Matrix6xX, Point3, Rotation3, Vector3, Vector6};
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

/// The Panda at its nominal posture, a joint-space inertia `M(q)` (a fixed SPD matrix of the Panda's size: the
/// tick's cost does not depend on its values) and the controllers of the `arm7_*` kernels.
struct Arm7 {
    q: Vec<f64>,
    qdot: [f64; 7],
    m: DMatrix<f64>,
    virt: MovingFrame,
}

fn arm7() -> Arm7 {
    let panda = examples::panda();
    let q = panda.q.clone();
    let h_v = panda.arm.base_from_tip(&q).expect("valid q");
    let m = DMatrix::from_fn(
        7,
        7,
        |i, j| if i == j { 1.0 + 0.1 * i as f64 } else { 0.02 },
    );
    Arm7 {
        q,
        qdot: [0.1, -0.2, 0.3, 0.0, 0.5, -0.1, 0.2],
        m,
        virt: MovingFrame::new(
            h_v * Isometry3::translation(0.01, 0.0, 0.0),
            Twist::new(
                Vector3::new(0.01, 0.0, 0.0),
                Vector3::zeros(),
                Point3::origin(),
            ),
        ),
    }
}

fn arm7_controller(kernel: &str) -> Option<ArmImpedanceController> {
    let panda = examples::panda();
    let comp = SpatialCompliance::new(
        Rotation3::from_euler_angles(0.1, 0.2, 0.3),
        Vector3::new(800.0, 800.0, 300.0),
        Vector3::new(20.0, 15.0, 10.0),
    )
    .expect("valid compliance");
    let damp = SpatialDamping::new(
        Rotation3::identity(),
        Vector3::repeat(40.0),
        Vector3::repeat(1.0),
    )
    .expect("valid damping");
    let ns = NullSpaceTask::new(panda.q.clone(), vec![50.0; 7], vec![5.0; 7]).expect("valid task");
    let (law, ns, td) = match kernel {
        "arm7_base" => (DampingLaw::Spatial(damp), None, None),
        "arm7_no_m" => (DampingLaw::Spatial(damp), Some(ns), None),
        "arm7_m_double" => (
            DampingLaw::None,
            Some(ns),
            Some(TaskDamping::DoubleDiagonalization(Vector6::repeat(1.0))),
        ),
        "arm7_m_ratio" => (
            DampingLaw::None,
            Some(ns),
            Some(TaskDamping::ConstantRatio(1.0)),
        ),
        _ => return None,
    };
    let base = ImpedanceController::new(panda.arm, comp, law, 1.0).expect("valid controller");
    Some(
        ArmImpedanceController::new(base, ns, td, DEFAULT_REGULARISATION)
            .expect("valid controller"),
    )
}

fn arm7_input(a: &Arm7) -> ControlInput<'_> {
    ControlInput {
        q: &a.q,
        qdot: &a.qdot,
        virtual_frame: a.virt,
        sensed_wrench: Wrench::zero(Point3::origin()),
        gravity_compensation: None,
        friction_compensation: None,
    }
}

fn arm7_inertia<'a>(a: &'a Arm7, kernel: &str) -> Option<&'a DMatrix<f64>> {
    kernel.starts_with("arm7_m").then_some(&a.m)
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
    let a7 = arm7();
    let input7 = arm7_input(&a7);
    for (name, kernel) in [
        ("eq. 41 alone, spatial damping", "arm7_base"),
        ("kinematic null space, spatial damping, no M", "arm7_no_m"),
        (
            "M given: null space, double diagonalisation",
            "arm7_m_double",
        ),
        ("M given: null space, constant ratio", "arm7_m_ratio"),
    ] {
        let ctl = arm7_controller(kernel).expect("known kernel");
        let mut ws = ctl.workspace();
        let mut tau = [0.0; 7];
        let m = arm7_inertia(&a7, kernel);
        c.bench_function(&format!("impedance tick Panda 7R: {name}"), |b| {
            b.iter(|| ctl.torque_into(black_box(&input7), m, &mut ws, &mut tau))
        });
    }
}

/// `KINESTAT_COUNT=<kernel>:<N>`: run a kernel N times for instruction counting (see the module docs).
fn count(spec: &str) {
    let (kernel, n) = spec.split_once(':').unwrap_or((spec, "1000"));
    let n: usize = n.parse().unwrap_or(1000);
    let f = fixture();
    let input = input(&f);
    let mut tau = [0.0; 6];
    if let Some(ctl) = arm7_controller(kernel) {
        let a7 = arm7();
        let input7 = arm7_input(&a7);
        let m = arm7_inertia(&a7, kernel);
        let mut ws = ctl.workspace();
        let mut tau7 = [0.0; 7];
        (0..n).for_each(|_| {
            black_box(ctl.torque_into(black_box(&input7), m, &mut ws, &mut tau7)).ok();
        });
        black_box(tau7);
        return;
    }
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
