//! Property tests of the planar module (Module 5 §5.4) and its agreement with the spatial types.
mod common;
use nalgebra::{Isometry3, Matrix3, Point3, Vector2, Vector3, Vector6};
use proptest::prelude::*;
use screw_core::planar::{
    displacement_frame_change, line, line_through, pairing, revolute_column, stiffness_in_frame,
    wrench_frame_change,
};
use screw_core::{SerialChain, Twist, Wrench};

fn frame() -> impl Strategy<Value = (f64, f64, f64)> {
    (-2.0..2.0f64, -2.0..2.0f64, -3.2..3.2f64)
}

fn vec3(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-scale..=scale).prop_map(Vector3::from)
}

/// The pose of the new frame O''X''Y'' in OXY: origin (a, b), rotation φ about z.
fn pose_of(a: f64, b: f64, phi: f64) -> Isometry3<f64> {
    Isometry3::new(Vector3::new(a, b, 0.0), Vector3::z() * phi)
}

/// A planar twist `[δr_x, δr_y, δφ]` at the frame origin as a spatial twist.
fn spatial_twist(d: &Vector3<f64>) -> Twist {
    Twist::new(
        Vector3::new(d.x, d.y, 0.0),
        Vector3::new(0.0, 0.0, d.z),
        Point3::origin(),
    )
}

fn spatial_wrench(w: &Vector3<f64>) -> Wrench {
    Wrench::new(
        Vector3::new(w.x, w.y, 0.0),
        Vector3::new(0.0, 0.0, w.z),
        Point3::origin(),
    )
}

proptest! {
    #![proptest_config(common::config(256))]

    #[test]
    fn e_inverse_is_big_e_transpose((a, b, phi) in frame()) {
        let e_big = displacement_frame_change(a, b, phi);
        let e_small = wrench_frame_change(a, b, phi);
        prop_assert!((e_small * e_big.transpose() - Matrix3::identity()).norm() < 1e-13);
        prop_assert!((e_small.try_inverse().unwrap() - e_big.transpose()).norm() < 1e-12);
    }

    #[test]
    fn frame_changes_preserve_the_pairing((a, b, phi) in frame(), d2 in vec3(1.0), w2 in vec3(10.0)) {
        let d = displacement_frame_change(a, b, phi) * d2;
        let w = wrench_frame_change(a, b, phi) * w2;
        prop_assert!((pairing(&w, &d) - pairing(&w2, &d2)).abs() < 1e-12 * (1.0 + pairing(&w2, &d2).abs()));
    }

    #[test]
    fn frame_changes_agree_with_the_spatial_twist_and_wrench((a, b, phi) in frame(), d2 in vec3(1.0), w2 in vec3(10.0)) {
        // E and e are `expressed_in` the old frame, then moved to the old origin O.
        let pose = pose_of(a, b, phi);
        let t = spatial_twist(&d2).expressed_in(&pose).at(Point3::origin());
        let d = displacement_frame_change(a, b, phi) * d2;
        prop_assert!((t.to_vector() - Vector6::new(d.x, d.y, 0.0, 0.0, 0.0, d.z)).norm() < 1e-12);
        let w = spatial_wrench(&w2).expressed_in(&pose).at(Point3::origin());
        let we = wrench_frame_change(a, b, phi) * w2;
        prop_assert!((w.to_vector() - Vector6::new(we.x, we.y, 0.0, 0.0, 0.0, we.z)).norm() < 1e-11);
    }

    #[test]
    fn stiffness_in_new_frame_is_consistent_with_moving_twists_and_wrenches(
        (a, b, phi) in frame(),
        k in prop::array::uniform9(-100.0..100.0f64),
        d2 in vec3(1.0),
    ) {
        // K'' δD'' must be the wrench K δD (δD = E δD'') written in the new frame: e⁻¹ K E δD''.
        let k = Matrix3::from_row_slice(&k);
        let k2 = stiffness_in_frame(&k, a, b, phi);
        let w_old = k * (displacement_frame_change(a, b, phi) * d2);
        let w_new = wrench_frame_change(a, b, phi).try_inverse().unwrap() * w_old;
        prop_assert!((k2 * d2 - w_new).norm() < 1e-10 * (1.0 + w_new.norm()));
    }

    #[test]
    fn line_is_a_unit_force_through_the_point(bx in -2.0..2.0f64, by in -2.0..2.0f64, theta in -3.2..3.2f64) {
        let s = line(&Vector2::new(bx, by), theta);
        let f = Wrench::new(Vector3::new(theta.cos(), theta.sin(), 0.0), Vector3::zeros(), Point3::new(bx, by, 0.0))
            .at(Point3::origin());
        prop_assert!((s.x - f.linear.x).abs() < 1e-15 && (s.y - f.linear.y).abs() < 1e-15);
        prop_assert!((s.z - f.angular.z).abs() < 1e-14);
        // Any point along the line gives the same line coordinates.
        let shifted = line(&Vector2::new(bx + 0.7 * theta.cos(), by + 0.7 * theta.sin()), theta);
        prop_assert!((shifted - s).norm() < 1e-14);
    }

    #[test]
    fn line_through_two_points_points_from_first_to_second(
        p in prop::array::uniform2(-2.0..2.0f64), q in prop::array::uniform2(-2.0..2.0f64)
    ) {
        let (p, q) = (Vector2::from(p), Vector2::from(q));
        prop_assume!((q - p).norm() > 1e-6);
        let (s, l) = line_through(&p, &q).unwrap();
        prop_assert!((l - (q - p).norm()).abs() < 1e-15);
        prop_assert!((Vector2::new(s.x, s.y) * l - (q - p)).norm() < 1e-12);
        // Both points lie on the line: the moment of the unit force about each of them is zero.
        for b in [p, q] {
            prop_assert!((s.z - (b.x * s.y - b.y * s.x)).abs() < 1e-12);
        }
    }

    #[test]
    fn revolute_column_is_the_spatial_jacobian_column(x in -2.0..2.0f64, y in -2.0..2.0f64, q in -3.0..3.0f64) {
        // A z-axis revolute joint at (x, y); the twist of the body, referred to the base origin O.
        let arm = SerialChain::new(
            vec![screw_core::Joint::new("j", screw_core::JointKind::Revolute, Isometry3::translation(x, y, 0.0), Vector3::z_axis())],
            Isometry3::identity(),
        ).unwrap();
        let tip = arm.base_from_tip(&[q]).unwrap();
        let j = arm.jacobian(&[q], &(tip.inverse() * Point3::origin())).unwrap();
        let c = revolute_column(&Vector2::new(x, y));
        prop_assert!((j[(0, 0)] - c.x).abs() < 1e-12 && (j[(1, 0)] - c.y).abs() < 1e-12);
        prop_assert!((j[(5, 0)] - c.z).abs() < 1e-15);
    }
}

#[test]
fn coincident_points_give_the_typed_error() {
    let p = Vector2::new(0.5, -0.5);
    assert_eq!(
        line_through(&p, &p),
        Err(screw_core::ScrewError::ZeroDirection { what: "line" })
    );
    assert!(matches!(
        line_through(&Vector2::new(f64::NAN, 0.0), &p),
        Err(screw_core::ScrewError::NonFinite { .. })
    ));
}
