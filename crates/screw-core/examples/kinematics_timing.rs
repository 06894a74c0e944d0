//! Min-of-batches timing of FK and the Jacobian for the PUMA of Verotti et al. 2016, next to the straightforward quaternion
//! product (`Π origin_i · motion_i`, two passes for the Jacobian) that `SerialChain` used before it precomputed
//! its rotation-matrix form. The minimum over batches is robust to a loaded machine, where criterion's mean
//! is not.
//!
//! `cargo run --release -p screw-core --example kinematics_timing`
use nalgebra::{Isometry3, Matrix6, Point3, Translation3, UnitQuaternion, Vector3};
use screw_core::{JointKind, SerialChain};
use std::hint::black_box;
use std::time::Instant;

/// FK as the plain product of quaternion isometries.
fn quaternion_fk(arm: &SerialChain, q: &[f64]) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    for (j, &qi) in arm.joints().iter().zip(q) {
        t = t * j.origin * motion(j.kind, &j.axis, qi + j.offset);
    }
    t * arm.tip()
}

fn motion(kind: JointKind, axis: &nalgebra::Unit<Vector3<f64>>, s: f64) -> Isometry3<f64> {
    match kind {
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(axis.into_inner() * s),
            UnitQuaternion::identity(),
        ),
        _ => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(axis, s),
        ),
    }
}

/// The Jacobian as FK followed by a second quaternion pass for the columns.
fn quaternion_jacobian(arm: &SerialChain, q: &[f64], p_tip: &Point3<f64>, out: &mut Matrix6<f64>) {
    let p = quaternion_fk(arm, q) * p_tip;
    let mut t = Isometry3::identity();
    for (i, (j, &qi)) in arm.joints().iter().zip(q).enumerate() {
        t *= j.origin;
        let z = t.rotation * j.axis.into_inner();
        let lin = match j.kind {
            JointKind::Prismatic => z,
            _ => z.cross(&(p - Point3::from(t.translation.vector))),
        };
        out.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        out.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        t *= motion(j.kind, &j.axis, qi + j.offset);
    }
}

/// The smallest mean time per call over `batches` batches of `per_batch` calls, in nanoseconds.
fn min_ns(batches: usize, per_batch: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..batches {
        let start = Instant::now();
        for _ in 0..per_batch {
            f();
        }
        best = best.min(start.elapsed().as_nanos() as f64 / per_batch as f64);
    }
    best
}

fn main() {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let arm = SerialChain::from_dh(&d, &a, &alpha).expect("finite DH table");
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let p = Point3::origin();
    let mut j = Matrix6::zeros();
    let (batches, n) = (200, 20_000);

    let t_fk = min_ns(batches, n, || {
        black_box(black_box(&arm).base_from_tip(black_box(&q)).ok());
    });
    let t_fk_q = min_ns(batches, n, || {
        black_box(quaternion_fk(black_box(&arm), black_box(&q)));
    });
    let t_j = min_ns(batches, n, || {
        black_box(
            black_box(&arm)
                .jacobian_into(black_box(&q), &p, &mut j)
                .ok(),
        );
    });
    let t_j_q = min_ns(batches, n, || {
        quaternion_jacobian(black_box(&arm), black_box(&q), &p, &mut j);
        black_box(&j);
    });
    let t_sin = min_ns(batches, n, || {
        for &x in &q {
            black_box(black_box(x).sin_cos());
        }
    });
    println!("PUMA, min over {batches} batches of {n} calls (ns per call):");
    println!("  base_from_tip                 {t_fk:8.1}   (quaternion product: {t_fk_q:8.1})");
    println!("  jacobian_into(Matrix6) + FK   {t_j:8.1}   (quaternion, two passes: {t_j_q:8.1})");
    println!("  6 × f64::sin_cos              {t_sin:8.1}");
}
