//! Property tests of twists, wrenches, their 6×6 maps, stiffness/compliance congruences and screw decomposition.
mod common;
use nalgebra::{Matrix6, Point3, Vector6};
use proptest::prelude::*;
use screw_core::strategies::{compliance, point3, pose, stiffness, twist, wrench};
use screw_core::{
    adjoint, adjoint_dual, reciprocal_product, twist_shift, wrench_shift, Screw, Twist, Wrench,
};

/// `|a − b| ≤ tol · (1 + |b|)`: a tolerance relative to the size of the quantity.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn close6(a: &Vector6<f64>, b: &Vector6<f64>, tol: f64) -> bool {
    (a - b).norm() <= tol * (1.0 + b.norm())
}

proptest! {
    #![proptest_config(common::config(256))]

    // ---------- pairing ----------

    #[test]
    fn pairing_is_invariant_under_change_of_point(t in twist(), w in wrench(), q1 in point3(), q2 in point3()) {
        let p = t.pairing(&w);
        prop_assert!(close(t.at(q1).pairing(&w.at(q2)), p, 1e-12));
        prop_assert!(close(w.at(q2).pairing(&t.at(q1)), p, 1e-12));
        prop_assert!(close(reciprocal_product(&t.at(q2), &w.at(q2)), p, 1e-12));
        // At a common point the pairing is the plain dot product of the linear-first vectors.
        let (ta, wa) = (t.at(q1), w.at(q1));
        prop_assert!(close(ta.to_vector().dot(&wa.to_vector()), p, 1e-12));
    }

    #[test]
    fn pairing_is_invariant_under_change_of_frame(t in twist(), w in wrench(), a_from_b in pose()) {
        let p = t.pairing(&w);
        prop_assert!(close(t.expressed_in(&a_from_b).pairing(&w.expressed_in(&a_from_b)), p, 1e-12));
    }

    #[test]
    fn pairing_is_invariant_under_the_6x6_maps(t in twist(), w in wrench(), a_from_b in pose(), d in point3()) {
        let (tv, wv) = (t.to_vector(), w.at(t.point).to_vector());
        let p = tv.dot(&wv);
        let (ta, wa) = (adjoint(&a_from_b) * tv, adjoint_dual(&a_from_b) * wv);
        prop_assert!(close(ta.dot(&wa), p, 1e-12));
        let (ts, ws) = (twist_shift(&d.coords) * tv, wrench_shift(&d.coords) * wv);
        prop_assert!(close(ts.dot(&ws), p, 1e-12));
    }

    // ---------- 6×6 maps agree with the typed operations ----------

    #[test]
    fn adjoint_is_expressed_in_then_moved_to_the_new_origin(t in twist(), w in wrench(), a_from_b in pose()) {
        // Ad maps coordinates referred to b's origin (b axes) to coordinates referred to a's origin (a axes).
        let (tb, wb) = (t.at(Point3::origin()), w.at(Point3::origin()));
        let ta = tb.expressed_in(&a_from_b).at(Point3::origin());
        let wa = wb.expressed_in(&a_from_b).at(Point3::origin());
        prop_assert!(close6(&(adjoint(&a_from_b) * tb.to_vector()), &ta.to_vector(), 1e-12));
        prop_assert!(close6(&(adjoint_dual(&a_from_b) * wb.to_vector()), &wa.to_vector(), 1e-12));
    }

    #[test]
    fn shifts_are_the_typed_changes_of_point(t in twist(), w in wrench(), q in point3()) {
        let w = w.at(t.point);
        let d = q - t.point;
        prop_assert!(close6(&(twist_shift(&d) * t.to_vector()), &t.at(q).to_vector(), 1e-12));
        prop_assert!(close6(&(wrench_shift(&d) * w.to_vector()), &w.at(q).to_vector(), 1e-12));
        prop_assert!((twist_shift(&d) * twist_shift(&(-d)) - Matrix6::identity()).norm() < 1e-12);
        prop_assert!((wrench_shift(&d) - twist_shift(&d).try_inverse().unwrap().transpose()).norm() < 1e-12);
    }

    #[test]
    fn adjoint_is_a_homomorphism(t1 in pose(), t2 in pose()) {
        let lhs = adjoint(&(t1 * t2));
        let rhs = adjoint(&t1) * adjoint(&t2);
        prop_assert!((lhs - rhs).norm() < 1e-12 * (1.0 + rhs.norm()));
        let inv = adjoint(&t1.inverse());
        prop_assert!((inv * adjoint(&t1) - Matrix6::identity()).norm() < 1e-12);
        prop_assert!((adjoint(&t1).try_inverse().unwrap() - inv).norm() < 1e-11);
        let dual = adjoint_dual(&t1);
        prop_assert!((dual - inv.transpose()).norm() < 1e-12);
        prop_assert!((adjoint_dual(&(t1 * t2)) - dual * adjoint_dual(&t2)).norm() < 1e-11);
    }

    #[test]
    fn moving_point_and_frame_round_trips(t in twist(), w in wrench(), a_from_b in pose(), q in point3()) {
        let tb = t.expressed_in(&a_from_b).expressed_in(&a_from_b.inverse());
        prop_assert!(close6(&tb.to_vector(), &t.to_vector(), 1e-12));
        prop_assert!((tb.point - t.point).norm() < 1e-12);
        let wb = w.at(q).at(w.point);
        prop_assert!(close6(&wb.to_vector(), &w.to_vector(), 1e-12));
        prop_assert_eq!(Twist::from_angular_first(&t.to_angular_first(), t.point), t);
        prop_assert_eq!(Wrench::from_angular_first(&w.to_angular_first(), w.point), w);
    }

    // ---------- stiffness / compliance ----------

    #[test]
    fn stiffness_at_is_consistent_with_moving_twists_and_wrenches(k in stiffness(), t in twist(), q in point3()) {
        // w = K t holds at every point: K_Q t_Q = (K_P t_P) moved to Q.
        let kq = k.at(q);
        let via_q = kq.wrench(&t.at(q));
        let via_p = k.wrench(&t).at(q);
        prop_assert!(close6(&via_q.to_vector(), &via_p.to_vector(), 1e-11));
        prop_assert_eq!(via_q.point, q);
        // The stored energy ½ tᵀ K t does not depend on the point.
        let e_p = t.at(k.point).to_vector().dot(&(k.matrix * t.at(k.point).to_vector()));
        let e_q = t.at(q).to_vector().dot(&(kq.matrix * t.at(q).to_vector()));
        prop_assert!(close(e_q, e_p, 1e-11));
    }

    #[test]
    fn compliance_at_is_consistent_with_moving_twists_and_wrenches(c in compliance(), w in wrench(), q in point3()) {
        let cq = c.at(q);
        let via_q = cq.twist(&w.at(q));
        let via_p = c.twist(&w).at(q);
        prop_assert!(close6(&via_q.to_vector(), &via_p.to_vector(), 1e-11));
        // Inversion commutes with moving the reference point.
        let k = c.try_inverse().unwrap();
        let kq = cq.try_inverse().unwrap();
        prop_assert!((k.at(q).matrix - kq.matrix).norm() < 1e-9 * kq.matrix.norm());
    }

    // ---------- screw decomposition ----------

    #[test]
    fn wrench_screw_round_trips(w in wrench(), q in point3()) {
        let s = w.screw().unwrap();
        prop_assert!(close6(&s.to_wrench(w.point).to_vector(), &w.to_vector(), 1e-12));
        // The screw is a property of the force system: composing it at any point gives the moved wrench.
        prop_assert!(close6(&s.to_wrench(q).to_vector(), &w.at(q).to_vector(), 1e-12));
    }

    #[test]
    fn twist_screw_round_trips(t in twist(), q in point3()) {
        let s = t.screw().unwrap();
        prop_assert!(close6(&s.to_twist(t.point).to_vector(), &t.to_vector(), 1e-12));
        prop_assert!(close6(&s.to_twist(q).to_vector(), &t.at(q).to_vector(), 1e-12));
    }

    #[test]
    fn wrench_decomposition_invariants(w in wrench(), q in point3()) {
        match w.screw().unwrap() {
            Screw::Finite { axis, pitch, magnitude } => {
                let f = w.linear;
                let p = axis.point - w.point;
                // m = λ f + p × f, with p the axis point nearest P (so p ⊥ f).
                prop_assert!((w.angular - (f * pitch + p.cross(&f))).norm() < 1e-11 * (1.0 + w.angular.norm()));
                prop_assert!(p.dot(&axis.direction) .abs() < 1e-12 * (1.0 + p.norm()));
                prop_assert!((axis.nearest_point(&w.point) - axis.point).norm() < 1e-12 * (1.0 + p.norm()));
                prop_assert!(close(magnitude, f.norm(), 1e-15));
                prop_assert!((axis.direction.into_inner() * magnitude - f).norm() < 1e-12 * magnitude);
                // Pitch and axis line do not depend on the reference point; the stored point is the one nearest Q.
                match w.at(q).screw().unwrap() {
                    Screw::Finite { axis: axis_q, pitch: pitch_q, .. } => {
                        prop_assert!(close(pitch_q, pitch, 1e-9));
                        prop_assert!(axis_q.distance_to(&axis.point) < 1e-9 * (1.0 + p.norm()));
                        prop_assert!((axis_q.point - axis.nearest_point(&q)).norm() < 1e-9 * (1.0 + p.norm()));
                    }
                    other => prop_assert!(false, "moved wrench changed kind: {other:?}"),
                }
            }
            other => prop_assert!(w.linear.norm() == 0.0, "finite force decomposed as {other:?}"),
        }
    }

    #[test]
    fn twist_decomposition_invariants(t in twist()) {
        match t.screw().unwrap() {
            Screw::Finite { axis, pitch, magnitude } => {
                let w = t.angular;
                let r = axis.point - t.point;
                // δp = ν δθ + r × δθ, r ⊥ δθ.
                prop_assert!((t.linear - (w * pitch + r.cross(&w))).norm() < 1e-11 * (1.0 + t.linear.norm()));
                prop_assert!(r.dot(&axis.direction).abs() < 1e-12 * (1.0 + r.norm()));
                prop_assert!(close(magnitude, w.norm(), 1e-15));
                // The points on the axis move along it only: δp_H ∥ δθ.
                let at_axis = t.at(axis.point);
                prop_assert!(at_axis.linear.cross(&axis.direction).norm() < 1e-10 * (1.0 + t.linear.norm()));
            }
            other => prop_assert!(t.angular.norm() == 0.0, "finite rotation decomposed as {other:?}"),
        }
    }

    #[test]
    fn screw_to_wrench_to_screw_round_trips(w in wrench(), q in point3()) {
        // Screw → wrench at Q → screw gives the same axis line, pitch and magnitude.
        let s = w.screw().unwrap();
        let back = s.to_wrench(q).screw().unwrap();
        match (s, back) {
            (Screw::Finite { axis, pitch, magnitude }, Screw::Finite { axis: a2, pitch: p2, magnitude: m2 }) => {
                prop_assert!(close(p2, pitch, 1e-9));
                prop_assert!(close(m2, magnitude, 1e-12));
                prop_assert!(a2.angle_to(&axis) < 1e-9);
                prop_assert!(a2.distance_to(&axis.point) < 1e-9 * (1.0 + (axis.point - q).norm()));
            }
            (a, b) => prop_assert_eq!(a, b),
        }
    }

    #[test]
    fn reciprocal_screws_do_no_work(t in twist(), w in wrench()) {
        // A force whose line meets the rotation axis, and a couple perpendicular to it, do no work on a pure
        // rotation (pitch 0) about that axis.
        if let Screw::Finite { axis, magnitude, .. } = t.screw().unwrap() {
            let pure_rotation = Twist::new(nalgebra::Vector3::zeros(), axis.direction.into_inner() * magnitude, axis.point);
            let force_on_axis = Wrench::new(w.linear, nalgebra::Vector3::zeros(), axis.point);
            // A force through a point of the rotation axis has zero moment about it: no work.
            prop_assert!(reciprocal_product(&pure_rotation, &force_on_axis).abs() < 1e-12 * (1.0 + w.linear.norm()));
            let perpendicular = w.angular - axis.direction.into_inner() * axis.direction.dot(&w.angular);
            let couple = Wrench::new(nalgebra::Vector3::zeros(), perpendicular, w.point);
            prop_assert!(reciprocal_product(&pure_rotation, &couple).abs() < 1e-11 * (1.0 + w.angular.norm()));
        }
    }
}
