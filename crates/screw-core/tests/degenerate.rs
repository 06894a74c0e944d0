//! Degenerate geometry and invalid input: each case is a documented value or a typed error, never a panic or NaN.
use nalgebra::{
    Isometry3, Matrix6, Matrix6xX, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3,
};
use screw_core::{
    Compliance, DhOptions, Joint, JointKind, Line, Screw, ScrewError, SerialChain, Stiffness,
    Twist, Wrench,
};

const NAN: f64 = f64::NAN;
const INF: f64 = f64::INFINITY;

fn o() -> Point3<f64> {
    Point3::origin()
}

fn planar_2r() -> SerialChain {
    SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap()
}

fn assert_all_finite(s: &Screw) {
    match s {
        Screw::Zero => {}
        Screw::InfinitePitch {
            direction,
            magnitude,
        } => {
            assert!(direction.iter().all(|x| x.is_finite()) && magnitude.is_finite());
            assert!((direction.norm() - 1.0).abs() < 1e-15);
        }
        Screw::Finite {
            axis,
            pitch,
            magnitude,
        } => {
            assert!(pitch.is_finite() && magnitude.is_finite());
            assert!(axis.point.coords.iter().all(|x| x.is_finite()));
            assert!((axis.direction.norm() - 1.0).abs() < 1e-15);
        }
        other => panic!("unknown screw {other:?}"),
    }
}

// ---------- screw decomposition ----------

#[test]
fn zero_wrench_and_zero_twist_are_the_zero_screw() {
    assert_eq!(Wrench::zero(o()).screw(), Ok(Screw::Zero));
    assert_eq!(
        Twist::zero(Point3::new(1.0, 2.0, 3.0)).screw(),
        Ok(Screw::Zero)
    );
    assert_eq!(Screw::Zero.pitch(), None);
    assert!(Screw::Zero.axis().is_none());
    assert_eq!(Screw::Zero.to_wrench(o()), Wrench::zero(o()));
}

#[test]
fn pure_couple_has_infinite_pitch_and_no_axis() {
    let w = Wrench::new(
        Vector3::zeros(),
        Vector3::new(0.0, -3.0, 4.0),
        Point3::new(1.0, 1.0, 1.0),
    );
    let s = w.screw().unwrap();
    assert_eq!(s.pitch(), Some(f64::INFINITY));
    assert!(s.axis().is_none());
    match s {
        Screw::InfinitePitch {
            direction,
            magnitude,
        } => {
            assert_eq!(magnitude, 5.0);
            assert!((direction.into_inner() - Vector3::new(0.0, -0.6, 0.8)).norm() < 1e-15);
        }
        other => panic!("{other:?}"),
    }
    // A couple is the same about every point, and the screw composes back to it anywhere.
    let back = s.to_wrench(Point3::new(-7.0, 2.0, 0.5));
    assert!((back.angular - w.angular).norm() < 1e-15 && back.linear == Vector3::zeros());
}

#[test]
fn pure_translation_has_infinite_pitch() {
    let t = Twist::new(
        Vector3::new(0.0, 0.0, -2.0),
        Vector3::zeros(),
        Point3::new(5.0, 0.0, 0.0),
    );
    let s = t.screw().unwrap();
    assert!(
        matches!(s, Screw::InfinitePitch { direction, magnitude } if magnitude == 2.0 && direction.z == -1.0)
    );
    assert_eq!(s.to_twist(o()).linear, t.linear);
}

#[test]
fn pure_force_and_pure_rotation_have_zero_pitch() {
    let w = Wrench::new(Vector3::x(), Vector3::zeros(), Point3::new(0.0, 2.0, 0.0));
    let s = w.screw().unwrap();
    assert_eq!(s.pitch(), Some(0.0));
    assert_eq!(s.axis().unwrap().point, Point3::new(0.0, 2.0, 0.0));
    let t = Twist::new(Vector3::zeros(), Vector3::y(), o());
    assert_eq!(t.screw().unwrap().pitch(), Some(0.0));
}

#[test]
fn tiny_force_with_big_moment_stays_finite_and_round_trips() {
    let m = Vector3::new(0.3, -1.0, 2.0);
    for exp in [-3, -8, -12, -50, -150, -290] {
        let f = Vector3::new(1.0, 0.5, -0.25) * 10f64.powi(exp);
        let w = Wrench::new(f, m, Point3::new(0.1, 0.2, 0.3));
        let s = w.screw().unwrap();
        assert_all_finite(&s);
        let back = s.to_wrench(w.point);
        assert!(
            (back.angular - m).norm() <= 1e-9 * m.norm(),
            "1e{exp}: {back:?}"
        );
        assert!((back.linear - f).norm() <= 1e-12 * f.norm(), "1e{exp}");
    }
    // Below f64::MIN_POSITIVE relative to the moment the axis is beyond the range of f64: a pure couple.
    for f in [1e-310, 5e-324] {
        let w = Wrench::new(Vector3::new(f, 0.0, 0.0), m, o());
        let s = w.screw().unwrap();
        assert_all_finite(&s);
        assert!(matches!(s, Screw::InfinitePitch { .. }), "{f}: {s:?}");
    }
    let w = Wrench::new(Vector3::new(3e-300, 0.0, 0.0), m * 1e10, o());
    assert!(matches!(w.screw().unwrap(), Screw::InfinitePitch { .. }));
}

#[test]
fn tiny_rotation_with_big_translation_stays_finite() {
    let t = Twist::new(
        Vector3::new(1.0, 2.0, 3.0),
        Vector3::new(0.0, 0.0, 1e-200),
        o(),
    );
    let s = t.screw().unwrap();
    assert_all_finite(&s);
    assert!(matches!(s, Screw::Finite { .. }), "{s:?}");
    let back = s.to_twist(o());
    assert!((back.linear - t.linear).norm() < 1e-12 * t.linear.norm());
}

#[test]
fn huge_components_do_not_overflow_the_decomposition() {
    // |f|² overflows f64 here, but |f| does not: the decomposition scales first.
    let w = Wrench::new(
        Vector3::new(1e200, 1e200, 0.0),
        Vector3::new(0.0, 0.0, 1e200),
        o(),
    );
    let s = w.screw().unwrap();
    assert_all_finite(&s);
    match s {
        Screw::Finite {
            axis,
            pitch,
            magnitude,
        } => {
            assert!((magnitude - 2f64.sqrt() * 1e200).abs() < 1e186);
            assert_eq!(pitch, 0.0);
            // Axis point p = f × m / |f|² = (0.5, −0.5, 0).
            assert!((axis.point - Point3::new(0.5, -0.5, 0.0)).norm() < 1e-15);
        }
        other => panic!("{other:?}"),
    }
    let tiny = Wrench::new(
        Vector3::new(1e-200, 0.0, 0.0),
        Vector3::new(0.0, 1e-200, 0.0),
        o(),
    );
    match tiny.screw().unwrap() {
        Screw::Finite { axis, .. } => {
            assert!((axis.point - Point3::new(0.0, 0.0, 1.0)).norm() < 1e-15)
        }
        other => panic!("{other:?}"),
    }
    // A magnitude beyond f64::MAX is reported, not returned as infinity.
    let big = Wrench::new(
        Vector3::new(1.7e308, 1.7e308, 1.7e308),
        Vector3::zeros(),
        o(),
    );
    assert_eq!(
        big.screw(),
        Err(ScrewError::NonFinite {
            what: "screw magnitude"
        })
    );
    let big_couple = Wrench::new(Vector3::zeros(), Vector3::new(1.7e308, -1.7e308, 0.0), o());
    assert_eq!(
        big_couple.screw(),
        Err(ScrewError::NonFinite {
            what: "screw magnitude"
        })
    );
}

#[test]
fn non_finite_input_to_decomposition_is_an_error() {
    let bad = [
        Wrench::new(Vector3::new(NAN, 0.0, 0.0), Vector3::zeros(), o()),
        Wrench::new(Vector3::x(), Vector3::new(0.0, INF, 0.0), o()),
        Wrench::new(Vector3::x(), Vector3::zeros(), Point3::new(0.0, 0.0, -INF)),
    ];
    for w in bad {
        assert_eq!(
            w.screw(),
            Err(ScrewError::NonFinite {
                what: "screw input"
            })
        );
        let t = Twist::new(w.angular, w.linear, w.point);
        assert_eq!(
            t.screw(),
            Err(ScrewError::NonFinite {
                what: "screw input"
            })
        );
    }
}

// ---------- constructors ----------

#[test]
fn checked_constructors_reject_non_finite_input() {
    let v = Vector3::new(1.0, 2.0, 3.0);
    assert!(Twist::try_new(v, v, o()).is_ok());
    assert!(Wrench::try_new(v, v, o()).is_ok());
    for (lin, ang, p) in [
        (Vector3::new(NAN, 0.0, 0.0), v, o()),
        (v, Vector3::new(0.0, -INF, 0.0), o()),
        (v, v, Point3::new(0.0, 0.0, INF)),
    ] {
        assert_eq!(
            Twist::try_new(lin, ang, p),
            Err(ScrewError::NonFinite { what: "twist" })
        );
        assert_eq!(
            Wrench::try_new(lin, ang, p),
            Err(ScrewError::NonFinite { what: "wrench" })
        );
        assert!(!Twist::new(lin, ang, p).is_finite());
    }
    let mut m = Matrix6::identity();
    assert!(Stiffness::try_new(m, o()).is_ok());
    assert_eq!(
        Compliance::try_new(m, Point3::new(NAN, 0.0, 0.0)),
        Err(ScrewError::NonFinite { what: "compliance" })
    );
    m[(2, 4)] = INF;
    assert_eq!(
        Stiffness::try_new(m, o()),
        Err(ScrewError::NonFinite { what: "stiffness" })
    );
    assert!(Stiffness::new(Matrix6::zeros(), o())
        .try_inverse()
        .is_none());
    assert!(Compliance::new(Matrix6::zeros(), o())
        .try_inverse()
        .is_none());
}

#[test]
fn line_constructor_degenerate_cases() {
    assert_eq!(
        Line::try_new(Vector3::zeros(), o()),
        Err(ScrewError::ZeroDirection {
            what: "line direction"
        })
    );
    for (d, p) in [
        (Vector3::new(NAN, 0.0, 1.0), o()),
        (Vector3::new(0.0, INF, 0.0), o()),
        (Vector3::z(), Point3::new(NAN, 0.0, 0.0)),
    ] {
        assert_eq!(
            Line::try_new(d, p),
            Err(ScrewError::NonFinite { what: "line" })
        );
    }
    // Directions whose squared norm under- or overflows are still valid directions.
    let tiny = Line::try_new(Vector3::new(1e-200, 0.0, 0.0), Point3::new(3.0, 1.0, 0.0)).unwrap();
    assert_eq!(tiny.direction.into_inner(), Vector3::x());
    assert_eq!(tiny.point, Point3::new(0.0, 1.0, 0.0));
    let huge = Line::try_new(Vector3::new(0.0, 1e300, 1e300), o()).unwrap();
    assert!(
        (huge.direction.into_inner() - Vector3::new(0.0, 1.0, 1.0) / 2f64.sqrt()).norm() < 1e-15
    );
    // Parallel lines: angle 0 exactly, distance well defined.
    let a = Line::try_new(Vector3::x(), o()).unwrap();
    let b = Line::try_new(Vector3::x() * 2.0, Point3::new(0.0, 0.0, 1.0)).unwrap();
    assert_eq!(a.angle_to(&b), 0.0);
    assert!((b.distance_to(&o()) - 1.0).abs() < 1e-15);
    // Antiparallel: π; and the angle of nearly parallel lines keeps its digits.
    let c = Line::try_new(-Vector3::x(), o()).unwrap();
    assert!((a.angle_to(&c) - std::f64::consts::PI).abs() < 1e-15);
    let d = Line::try_new(Vector3::new(1.0, 1e-10, 0.0), o()).unwrap();
    assert!((a.angle_to(&d) - 1e-10).abs() < 1e-20);
    // The moment of a line through the origin is zero.
    assert_eq!(a.moment(), Vector3::zeros());
}

// ---------- chains: construction ----------

#[test]
fn empty_chain_is_an_error() {
    assert_eq!(
        SerialChain::new(vec![], Isometry3::identity()),
        Err(ScrewError::EmptyChain)
    );
    assert_eq!(
        SerialChain::from_dh(&[], &[], &[]),
        Err(ScrewError::EmptyChain)
    );
}

#[test]
fn dh_tables_of_different_lengths_are_dimension_mismatches() {
    assert_eq!(
        SerialChain::from_dh(&[0.0, 0.0], &[1.0], &[0.0, 0.0]),
        Err(ScrewError::DimensionMismatch {
            what: "a",
            expected: 2,
            found: 1
        })
    );
    assert_eq!(
        SerialChain::from_dh(&[0.0], &[1.0], &[0.0, 0.0]),
        Err(ScrewError::DimensionMismatch {
            what: "alpha",
            expected: 1,
            found: 2
        })
    );
    let opts = DhOptions {
        offset: Some(vec![0.0; 3]),
        ..Default::default()
    };
    assert_eq!(
        SerialChain::from_dh_with(&[0.0], &[1.0], &[0.0], &opts),
        Err(ScrewError::DimensionMismatch {
            what: "offset",
            expected: 1,
            found: 3
        })
    );
    let opts = DhOptions {
        joint_kinds: Some(vec![]),
        ..Default::default()
    };
    assert_eq!(
        SerialChain::from_dh_with(&[0.0], &[1.0], &[0.0], &opts),
        Err(ScrewError::DimensionMismatch {
            what: "joint_types",
            expected: 1,
            found: 0
        })
    );
}

#[test]
fn non_finite_dh_rows_are_errors() {
    assert_eq!(
        SerialChain::from_dh(&[NAN], &[1.0], &[0.0]),
        Err(ScrewError::NonFinite { what: "d" })
    );
    assert_eq!(
        SerialChain::from_dh(&[0.0], &[INF], &[0.0]),
        Err(ScrewError::NonFinite { what: "a" })
    );
    assert_eq!(
        SerialChain::from_dh(&[0.0], &[1.0], &[-INF]),
        Err(ScrewError::NonFinite { what: "alpha" })
    );
    let opts = DhOptions {
        offset: Some(vec![NAN]),
        modified: true,
        ..Default::default()
    };
    assert_eq!(
        SerialChain::from_dh_with(&[0.0], &[1.0], &[0.0], &opts),
        Err(ScrewError::NonFinite { what: "offset" })
    );
}

#[test]
fn non_finite_joints_and_poses_are_errors() {
    let good = Joint::new(
        "j",
        JointKind::Revolute,
        Isometry3::identity(),
        Vector3::z_axis(),
    );
    let mut bad_origin = good.clone();
    bad_origin.origin = Isometry3::translation(0.0, NAN, 0.0);
    assert_eq!(
        SerialChain::new(vec![bad_origin], Isometry3::identity()),
        Err(ScrewError::NonFinite {
            what: "joint origin"
        })
    );
    let mut bad_offset = good.clone();
    bad_offset.offset = INF;
    assert_eq!(
        SerialChain::new(vec![bad_offset], Isometry3::identity()),
        Err(ScrewError::NonFinite {
            what: "joint offset"
        })
    );
    let mut bad_axis = good.clone();
    bad_axis.axis = Unit::new_unchecked(Vector3::new(NAN, 0.0, 1.0));
    assert_eq!(
        SerialChain::new(vec![bad_axis], Isometry3::identity()),
        Err(ScrewError::NonFinite { what: "joint axis" })
    );
    assert_eq!(
        SerialChain::new(vec![good.clone()], Isometry3::translation(INF, 0.0, 0.0)),
        Err(ScrewError::NonFinite { what: "tip pose" })
    );
    let arm = SerialChain::new(vec![good], Isometry3::identity()).unwrap();
    assert_eq!(
        arm.try_with_tool(Isometry3::translation(0.0, 0.0, NAN)),
        Err(ScrewError::NonFinite { what: "tool pose" })
    );
}

#[test]
fn zero_and_unnormalised_joint_axes() {
    let mut j = Joint::new(
        "j",
        JointKind::Revolute,
        Isometry3::identity(),
        Vector3::z_axis(),
    );
    j.axis = Unit::new_unchecked(Vector3::zeros());
    assert_eq!(
        SerialChain::new(vec![j.clone()], Isometry3::identity()),
        Err(ScrewError::ZeroDirection { what: "joint axis" })
    );
    // An axis built with new_unchecked but not unit is re-normalised: the Jacobian column is a unit rotation.
    j.axis = Unit::new_unchecked(Vector3::new(0.0, 0.0, 3.0));
    let arm = SerialChain::new(vec![j], Isometry3::translation(1.0, 0.0, 0.0)).unwrap();
    assert_eq!(arm.joints()[0].axis.into_inner(), Vector3::z());
    let jac = arm.jacobian(&[0.0], &o()).unwrap();
    assert!((jac[(1, 0)] - 1.0).abs() < 1e-15 && (jac[(5, 0)] - 1.0).abs() < 1e-15);
    // Likewise a rotation quaternion that is not unit; a zero quaternion is an error.
    let q = UnitQuaternion::new_unchecked(Quaternion::new(2.0, 0.0, 0.0, 0.0));
    let pose = Isometry3::from_parts(Translation3::identity(), q);
    assert!(arm.try_with_tool(pose).is_ok());
    let zero = UnitQuaternion::new_unchecked(Quaternion::new(0.0, 0.0, 0.0, 0.0));
    assert_eq!(
        arm.try_with_tool(Isometry3::from_parts(Translation3::identity(), zero)),
        Err(ScrewError::ZeroDirection { what: "tool pose" })
    );
}

// ---------- chains: evaluation ----------

#[test]
fn wrong_posture_length_is_a_dimension_mismatch_everywhere() {
    let arm = planar_2r();
    let err = ScrewError::DimensionMismatch {
        what: "q",
        expected: 2,
        found: 3,
    };
    let q = [0.0; 3];
    assert_eq!(arm.base_from_tip(&q), Err(err.clone()));
    assert_eq!(arm.base_from_joints(&q), Err(err.clone()));
    assert_eq!(arm.jacobian(&q, &o()), Err(err.clone()));
    assert_eq!(arm.body_jacobian(&q), Err(err.clone()));
    let mut out = Matrix6xX::zeros(2);
    assert_eq!(arm.jacobian_into(&q, &o(), &mut out), Err(err));
    assert_eq!(
        arm.base_from_tip(&[]),
        Err(ScrewError::DimensionMismatch {
            what: "q",
            expected: 2,
            found: 0
        })
    );
}

#[test]
fn wrong_jacobian_buffer_is_a_dimension_mismatch() {
    let arm = planar_2r();
    let mut out = Matrix6xX::zeros(3);
    assert_eq!(
        arm.jacobian_into(&[0.0, 0.0], &o(), &mut out),
        Err(ScrewError::DimensionMismatch {
            what: "jacobian columns",
            expected: 2,
            found: 3
        })
    );
    let mut fixed = Matrix6::zeros();
    assert!(arm.jacobian_into(&[0.0, 0.0], &o(), &mut fixed).is_err());
}

#[test]
fn non_finite_posture_or_point_is_an_error_everywhere() {
    let arm = planar_2r();
    for q in [[NAN, 0.0], [0.0, INF], [-INF, NAN]] {
        let err = Err(ScrewError::NonFinite { what: "q" });
        assert_eq!(arm.base_from_tip(&q).map(|_| ()), err);
        assert_eq!(arm.base_from_joints(&q).map(|_| ()), err);
        assert_eq!(arm.jacobian(&q, &o()).map(|_| ()), err);
        assert_eq!(arm.body_jacobian(&q).map(|_| ()), err);
    }
    for p in [Point3::new(NAN, 0.0, 0.0), Point3::new(0.0, 0.0, INF)] {
        assert_eq!(
            arm.jacobian(&[0.0, 0.0], &p),
            Err(ScrewError::NonFinite { what: "point" })
        );
    }
}

#[test]
fn error_messages_name_the_input() {
    let e = ScrewError::DimensionMismatch {
        what: "q",
        expected: 6,
        found: 5,
    };
    assert_eq!(e.to_string(), "q: expected length 6, found 5");
    assert_eq!(
        ScrewError::NonFinite { what: "point" }.to_string(),
        "point is not finite"
    );
    assert_eq!(
        ScrewError::EmptyChain.to_string(),
        "a serial chain needs at least one moving joint"
    );
}

#[test]
fn jacobian_column_overflow_is_a_typed_error() {
    // Finite pose and finite tool point, but z × (P − o) exceeds f64::MAX: (√2 · f64::MAX in one component).
    let axis = Unit::new_normalize(Vector3::new(0.0, 1.0, 1.0));
    let arm = SerialChain::new(
        vec![Joint::new(
            "j",
            JointKind::Revolute,
            Isometry3::identity(),
            axis,
        )],
        Isometry3::identity(),
    )
    .unwrap();
    let far = Point3::new(0.0, f64::MAX, -f64::MAX);
    assert_eq!(
        arm.jacobian(&[0.0], &far),
        Err(ScrewError::NonFinite {
            what: "jacobian (overflow)"
        })
    );
    // The same point with a prismatic joint: the column does not depend on P, so there is nothing to overflow.
    let slider = SerialChain::new(
        vec![Joint::new(
            "s",
            JointKind::Prismatic,
            Isometry3::identity(),
            axis,
        )],
        Isometry3::identity(),
    )
    .unwrap();
    assert!(slider
        .jacobian(&[0.0], &far)
        .unwrap()
        .iter()
        .all(|x| x.is_finite()));
}
