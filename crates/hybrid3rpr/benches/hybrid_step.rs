//! Criterion benchmarks: the hybrid step (target ≤ 200 ns), the rigidity, the forward-kinematics tracker and the
//! full direct problem. `cargo bench -p hybrid3rpr --bench hybrid_step`

use criterion::{criterion_group, criterion_main, Criterion};
use hybrid3rpr::closed_loop::{press_and_slide, ContactKind};
use hybrid3rpr::{ContactModel, HybridController, PlanarPose, Wrist3RPR};
use nalgebra::Vector2;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let wrist = Wrist3RPR::example();
    let rel = PlanarPose::new(0.002, -0.118, 0.01);
    let scenario = press_and_slide(ContactKind::FrictionlessPoint).expect("built-in scenario");
    let world = &scenario.world;
    let base = world.wrist_base_pose();
    let psi = *world.joints();
    let arm = *world.arm();
    let k_ground = base.stiffness_to_parent(&wrist.rigidity(&rel).expect("regular pose"));
    let contact = ContactModel::frictionless_point(&Vector2::new(0.5, 0.0), 0.0);

    c.bench_function("control::hybrid_step (K⁻¹ + δD_G, eq. 5.13)", |b| {
        b.iter(|| {
            hybrid3rpr::control::hybrid_step(
                black_box(&k_ground),
                black_box(&contact),
                black_box(&[1.5]),
                black_box(&[1e-3, 2e-3]),
            )
        })
    });
    c.bench_function(
        "control::hybrid_step + δψ = J⁻¹δD_G (per tick)",
        |b| {
            b.iter(|| {
                let step = hybrid3rpr::control::hybrid_step(
                    black_box(&k_ground),
                    black_box(&contact),
                    black_box(&[1.5]),
                    black_box(&[1e-3, 2e-3]),
                )?;
                arm.joint_increments(black_box(&psi), &step.delta_d_g)
            })
        },
    );
    c.bench_function(
        "hybrid_step (controller + δD_G + δψ = J⁻¹δD_G)",
        |b| {
            b.iter(|| {
                let ctl = HybridController::new(black_box(&k_ground), black_box(&contact))?;
                let step = ctl.step_coordinates(black_box(&[1.5]), black_box(&[1e-3, 2e-3]))?;
                arm.joint_increments(black_box(&psi), &step.delta_d_g)
            })
        },
    );
    c.bench_function("HybridController::new (K⁻¹, A, uniqueness test)", |b| {
        b.iter(|| HybridController::new(black_box(&k_ground), black_box(&contact)))
    });
    let d_g = nalgebra::Vector3::new(1e-3, -2e-3, 1e-3);
    c.bench_function("Arm3R::joint_increments (J, J⁻¹ δD_G)", |b| {
        b.iter(|| arm.joint_increments(black_box(&psi), black_box(&d_g)))
    });
    let ctl = HybridController::new(&k_ground, &contact).expect("regular");
    c.bench_function("hybrid_step (step only, controller reused)", |b| {
        b.iter(|| ctl.step_coordinates(black_box(&[1.5]), black_box(&[1e-3, 2e-3])))
    });
    c.bench_function("rigidity K (eq. 5.8)", |b| {
        b.iter(|| wrist.rigidity(black_box(&rel)))
    });
    let l = wrist.inverse_kinematics(&rel).expect("regular").lengths;
    let previous = PlanarPose::new(0.0, -0.12, 0.0);
    c.bench_function("forward kinematics tracker (from previous pose)", |b| {
        b.iter(|| wrist.forward_kinematics_near(black_box(&l), black_box(&previous)))
    });
    c.bench_function("forward kinematics, all modes", |b| {
        b.iter(|| wrist.forward_kinematics(black_box(&l)))
    });
}

criterion_group!(hybrid, benches);
criterion_main!(hybrid);
