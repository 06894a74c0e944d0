//! Per-call on-CPU time of the hot paths, read from `/proc/thread-self/schedstat` (Linux), so that other
//! processes sharing the cores do not inflate it as they do criterion's wall-clock figures.
//! `cargo run --release -p hybrid3rpr --example cpu_time_bench`

use hybrid3rpr::closed_loop::{press_and_slide, ContactKind};
use hybrid3rpr::{ContactModel, HybridController, PlanarPose, Wrist3RPR};
use nalgebra::Vector2;
use std::hint::black_box;

fn on_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn measure<R>(name: &str, iters: u64, mut f: impl FnMut() -> R) {
    // KINESTAT_BENCH_SCALE=<divisor> shortens the loops (e.g. under valgrind, to count instructions per call from
    // two runs); KINESTAT_BENCH_ONLY=<substring> selects one measurement.
    if let Ok(only) = std::env::var("KINESTAT_BENCH_ONLY") {
        if !name.contains(&only) {
            return;
        }
    }
    let scale: u64 = std::env::var("KINESTAT_BENCH_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let iters = (iters / scale.max(1)).max(1);
    for _ in 0..iters / 10 {
        black_box(f());
    }
    let (Some(t0), w0) = (on_cpu_ns(), std::time::Instant::now()) else {
        println!("{name}: /proc/thread-self/schedstat unavailable");
        return;
    };
    for _ in 0..iters {
        black_box(f());
    }
    let wall = w0.elapsed().as_nanos() as f64 / iters as f64;
    let cpu = on_cpu_ns().map_or(f64::NAN, |t1| (t1 - t0) as f64 / iters as f64);
    println!("{name:<55} {cpu:>9.1} ns on-CPU   ({wall:.1} ns wall)");
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let wrist = Wrist3RPR::example();
    let rel = PlanarPose::new(0.002, -0.118, 0.01);
    let scenario = press_and_slide(ContactKind::FrictionlessPoint)?;
    let world = &scenario.world;
    let base = world.wrist_base_pose();
    let psi = *world.joints();
    let arm = *world.arm();
    let k_ground = base.stiffness_to_parent(&wrist.rigidity(&rel)?);
    let contact = ContactModel::frictionless_point(&Vector2::new(0.5, 0.0), 0.0);
    let n = 2_000_000;
    measure(
        "hybrid step (controller + δD_G + δψ = J⁻¹ δD_G)",
        n,
        || {
            let ctl = HybridController::new(black_box(&k_ground), black_box(&contact))?;
            let step = ctl.step_coordinates(black_box(&[1.5]), black_box(&[1e-3, 2e-3]))?;
            arm.joint_increments(black_box(&psi), &step.delta_d_g)
        },
    );
    measure(
        "control::hybrid_step + δψ = J⁻¹ δD_G (per-tick path)",
        n,
        || {
            let step = hybrid3rpr::control::hybrid_step(
                black_box(&k_ground),
                black_box(&contact),
                black_box(&[1.5]),
                black_box(&[1e-3, 2e-3]),
            )?;
            arm.joint_increments(black_box(&psi), &step.delta_d_g)
        },
    );
    measure("control::hybrid_step (K⁻¹ + δD_G)", n, || {
        hybrid3rpr::control::hybrid_step(
            black_box(&k_ground),
            black_box(&contact),
            black_box(&[1.5]),
            black_box(&[1e-3, 2e-3]),
        )
    });
    measure("HybridController::new", n, || {
        HybridController::new(black_box(&k_ground), black_box(&contact))
    });
    let ctl = HybridController::new(&k_ground, &contact)?;
    measure("step_coordinates (controller reused)", n, || {
        ctl.step_coordinates(black_box(&[1.5]), black_box(&[1e-3, 2e-3]))
    });
    let d_g = nalgebra::Vector3::new(1e-3, -2e-3, 1e-3);
    measure("Arm3R::joint_increments", n, || {
        arm.joint_increments(black_box(&psi), black_box(&d_g))
    });
    measure("Wrist3RPR::rigidity", n, || wrist.rigidity(black_box(&rel)));
    let l = wrist.inverse_kinematics(&rel)?.lengths;
    let previous = PlanarPose::new(0.0, -0.12, 0.0);
    measure("forward_kinematics_near (tracker)", n / 10, || {
        wrist.forward_kinematics_near(black_box(&l), black_box(&previous))
    });
    measure("forward_kinematics (all modes)", n / 100, || {
        wrist.forward_kinematics(black_box(&l))
    });
    Ok(())
}
