//! The hot paths allocate nothing: a counting global allocator (this test binary only) around FK and
//! `jacobian_into` with caller-provided buffers, for the PUMA and a general chain with a prismatic joint, and
//! around the Newton solver.
//!
//! `harness = false` (see Cargo.toml): a plain `main` on a single thread. Under libtest the harness's main
//! thread allocates (its bookkeeping of running tests) while the test thread counts, which made the count
//! flaky on a loaded machine; the allocator's counters are process-wide.
use nalgebra::{Isometry3, Matrix6, Matrix6xX, Point3, Unit, Vector3};
use screw_core::newton::{solve, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace};
use screw_core::{Joint, JointKind, SerialChain, Twist, Wrench};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).unwrap()
}

fn general() -> SerialChain {
    let joints = (0..4)
        .map(|i| {
            let kind = if i == 2 {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            let origin = Isometry3::new(
                Vector3::new(0.1, 0.0, 0.2),
                Vector3::new(0.3, -0.2, 0.1 * i as f64),
            );
            Joint::new(
                format!("j{i}"),
                kind,
                origin,
                Unit::new_normalize(Vector3::new(0.2, 1.0, 0.5)),
            )
        })
        .collect();
    SerialChain::new(joints, Isometry3::translation(0.0, 0.0, 0.1)).unwrap()
}

fn main() {
    fk_and_jacobian_into_allocate_nothing();
    newton_allocates_nothing();
    // The plain summary line test runners recognise.
    println!("no_alloc: 2 passed, 0 failed");
}

/// `xᵢ³ = cᵢ`, any size.
struct Cubes<'a>(&'a [f64]);

impl<D: nalgebra::Dim> NewtonProblem<D> for Cubes<'_>
where
    nalgebra::DefaultAllocator:
        nalgebra::allocator::Allocator<D> + nalgebra::allocator::Allocator<D, D>,
{
    type Error = NewtonError;
    fn residual(
        &mut self,
        x: &nalgebra::OVector<f64, D>,
        r: &mut nalgebra::OVector<f64, D>,
    ) -> Result<(), NewtonError> {
        for i in 0..x.len() {
            r[i] = x[i].powi(3) - self.0[i];
        }
        Ok(())
    }
    fn tangent(
        &mut self,
        x: &nalgebra::OVector<f64, D>,
        t: &mut nalgebra::OMatrix<f64, D, D>,
    ) -> Result<(), NewtonError> {
        t.fill(0.0);
        for i in 0..x.len() {
            t[(i, i)] = 3.0 * x[i] * x[i];
        }
        Ok(())
    }
}

/// The Newton solver with a fixed-size problem, and with a dynamic one in a preallocated workspace, allocates
/// nothing, converging or failing (no convergence, singular tangent: the condition number is the error path
/// that allocates, so only the first two).
fn newton_allocates_nothing() {
    let c = [1.0, 8.0, 27.0];
    let mut ws_fixed = NewtonWorkspace::<nalgebra::U3>::new_fixed();
    let mut ws_dyn = NewtonWorkspace::new(3);
    let mut x_dyn = nalgebra::DVector::from_element(3, 1.0);
    let region = Region::new(GLOBAL);
    for _ in 0..100 {
        let mut x = Vector3::repeat(1.0);
        black_box(
            solve(
                &mut Cubes(&c),
                &mut x,
                &mut ws_fixed,
                &NewtonParams::default(),
            )
            .unwrap(),
        );
        x_dyn.fill(1.0);
        black_box(
            solve(
                &mut Cubes(&c),
                &mut x_dyn,
                &mut ws_dyn,
                &NewtonParams::default(),
            )
            .unwrap(),
        );
        let short = NewtonParams {
            max_iterations: 1,
            ..Default::default()
        };
        x_dyn.fill(10.0);
        black_box(solve(&mut Cubes(&c), &mut x_dyn, &mut ws_dyn, &short).unwrap_err());
    }
    let stats = region.change();
    assert_eq!(
        (stats.allocations, stats.reallocations),
        (0, 0),
        "Newton allocated: {stats:?}"
    );
    assert!(
        (x_dyn[2] - 3.0).abs() > 1.0,
        "the short solve stopped early"
    );
}

fn fk_and_jacobian_into_allocate_nothing() {
    let arm = puma();
    let arm4 = general();
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let q4 = [0.3, -0.2, 0.15, 1.0];
    let p = Point3::new(0.0, 0.0, 0.05);
    let mut j_dyn = Matrix6xX::zeros(6);
    let mut j_fixed = Matrix6::zeros();
    let mut j4 = Matrix6xX::zeros(4);
    let t = Twist::new(Vector3::x(), Vector3::z(), Point3::origin());
    let w = Wrench::new(Vector3::y(), Vector3::x(), Point3::new(1.0, 0.0, 0.0));
    let mut h_dyn = vec![Matrix6xX::zeros(6); 6];
    let mut h4 = vec![Matrix6xX::zeros(4); 4];

    let region = Region::new(GLOBAL);
    for _ in 0..100 {
        black_box(arm.base_from_tip(black_box(&q)).unwrap());
        black_box(arm.jacobian_into(black_box(&q), &p, &mut j_dyn).unwrap());
        black_box(arm.jacobian_into(black_box(&q), &p, &mut j_fixed).unwrap());
        black_box(arm4.jacobian_into(black_box(&q4), &p, &mut j4).unwrap());
        // The kinematic Hessian, revolute and prismatic joints.
        black_box(
            arm.jacobian_hessian_into(black_box(&q), &p, &mut j_dyn, &mut h_dyn)
                .unwrap(),
        );
        black_box(
            arm4.jacobian_hessian_into(black_box(&q4), &p, &mut j4, &mut h4)
                .unwrap(),
        );
        // Error paths allocate nothing either (the error variants for posture input carry only &'static str).
        black_box(arm.base_from_tip(black_box(&q[..5])).unwrap_err());
        black_box(
            arm.jacobian_into(black_box(&[f64::NAN; 6]), &p, &mut j_dyn)
                .unwrap_err(),
        );
        // Spatial algebra and screw decomposition are allocation-free too.
        black_box(t.pairing(&w));
        black_box(w.screw().unwrap());
        black_box(screw_core::adjoint(&Isometry3::translation(1.0, 2.0, 3.0)) * t.to_vector());
    }
    let stats = region.change();
    assert_eq!(
        (stats.allocations, stats.reallocations),
        (0, 0),
        "hot paths allocated: {stats:?}"
    );

    // The count works: the allocating variant is seen.
    let region = Region::new(GLOBAL);
    black_box(arm.jacobian(&q, &p).unwrap());
    assert!(region.change().allocations >= 1);
    // And the buffers hold the same Jacobian as the allocating call.
    let j = arm.jacobian(&q, &p).unwrap();
    assert_eq!(j, j_dyn);
    assert_eq!(j.as_slice(), j_fixed.as_slice());
}
