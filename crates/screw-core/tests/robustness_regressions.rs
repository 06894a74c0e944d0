//! Regression tests for the failures the fuzzers found in `screw-core` (see `docs/errors.md`), and one test per
//! invalid-input class of the public API.

use screw_core::nalgebra::{Isometry3, Point3, Vector3};
use screw_core::{Line, NumberProblem, Screw, ScrewError, SerialChain, Twist, Wrench};

/// Found by `dh_chain` (fuzz/bodies/screw_core.rs): finite but huge DH lengths made the forward kinematics
/// overflow, and `base_from_tip` returned `Ok` with an infinite translation.
#[test]
fn fk_overflow_is_a_typed_error_not_an_infinite_pose() {
    let arm = SerialChain::from_dh(&[1e308, 1e308], &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    assert!(matches!(
        arm.base_from_tip(&[0.0, 0.0]),
        Err(ScrewError::NonFinite { .. })
    ));
    assert!(matches!(
        arm.base_from_joints(&[0.0, 0.0]),
        Err(ScrewError::NonFinite { .. })
    ));
    assert!(matches!(
        arm.jacobian(&[0.0, 0.0], &Point3::origin()),
        Err(ScrewError::NonFinite { .. })
    ));
}

/// The Jacobian column `z × (P − o)` can overflow even when every pose is finite (P and o near ±f64::MAX).
#[test]
fn jacobian_overflow_is_a_typed_error() {
    let arm = SerialChain::from_dh(&[0.0], &[0.0], &[0.0]).unwrap();
    let far = Point3::new(f64::MAX, f64::MAX, 0.0);
    match arm.jacobian(&[0.0], &far) {
        Ok(j) => assert!(j.iter().all(|v| v.is_finite()), "{j}"),
        Err(e) => assert!(matches!(e, ScrewError::NonFinite { .. })),
    }
}

/// Huge prismatic coordinates: the motion itself overflows.
#[test]
fn prismatic_overflow_is_a_typed_error() {
    let opts = screw_core::DhOptions {
        joint_kinds: Some(vec![screw_core::JointKind::Prismatic; 2]),
        ..Default::default()
    };
    let arm = SerialChain::from_dh_with(&[0.0; 2], &[0.0; 2], &[0.0; 2], &opts).unwrap();
    assert!(matches!(
        arm.base_from_tip(&[f64::MAX, f64::MAX]),
        Err(ScrewError::NonFinite { .. })
    ));
}

/// One test per invalid-input class: wrong sizes, non-finite values, zero directions, empty chains.
#[test]
fn invalid_input_classes() {
    let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    assert!(matches!(
        arm.base_from_tip(&[0.0, 0.0]),
        Err(ScrewError::DimensionMismatch {
            what: "q",
            expected: 1,
            found: 2
        })
    ));
    assert!(matches!(
        arm.base_from_tip(&[f64::NAN]),
        Err(ScrewError::NonFinite { what: "q" })
    ));
    assert!(matches!(
        arm.jacobian(&[0.0], &Point3::new(f64::INFINITY, 0.0, 0.0)),
        Err(ScrewError::NonFinite { .. })
    ));
    assert!(matches!(
        SerialChain::from_dh(&[0.0], &[1.0, 2.0], &[0.0]),
        Err(ScrewError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        SerialChain::from_dh(&[f64::NAN], &[1.0], &[0.0]),
        Err(ScrewError::NonFinite { .. })
    ));
    assert_eq!(
        SerialChain::from_dh(&[], &[], &[]),
        Err(ScrewError::EmptyChain)
    );
    assert!(matches!(
        arm.try_with_tool(Isometry3::translation(f64::NAN, 0.0, 0.0)),
        Err(ScrewError::NonFinite { .. })
    ));
    assert!(matches!(
        Line::try_new(Vector3::zeros(), Point3::origin()),
        Err(ScrewError::ZeroDirection { .. })
    ));
    let nan = Wrench::new(
        Vector3::new(f64::NAN, 0.0, 0.0),
        Vector3::zeros(),
        Point3::origin(),
    );
    assert!(matches!(nan.screw(), Err(ScrewError::NonFinite { .. })));
    // Degenerate values, not errors: zero, pure couple, pure translation, and a force below MIN_POSITIVE
    // relative to the moment (a couple in all but name).
    assert_eq!(Twist::zero(Point3::origin()).screw(), Ok(Screw::Zero));
    let tiny_force = Wrench::new(
        Vector3::new(5e-324, 0.0, 0.0),
        Vector3::new(0.0, 1e300, 0.0),
        Point3::origin(),
    );
    assert!(matches!(
        tiny_force.screw(),
        Ok(Screw::InfinitePitch { .. })
    ));
    // |f| itself beyond f64::MAX: the magnitude does not exist as a float.
    let huge = Wrench::new(
        Vector3::new(f64::MAX, f64::MAX, 0.0),
        Vector3::zeros(),
        Point3::origin(),
    );
    assert!(matches!(huge.screw(), Err(ScrewError::NonFinite { .. })));
}

/// URDF classes: malformed XML, NaN / inf / garbage attributes (a typed `UrdfNumber`), missing links, loops, unsupported joints.
#[test]
fn urdf_invalid_input_classes() {
    let doc = |joints: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>{joints}</robot>"#
        )
    };
    let rev = |name: &str, p: &str, c: &str, extra: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{p}"/><child link="{c}"/>{extra}<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        )
    };
    let parse = |xml: &str, base: &str, tip: &str| SerialChain::from_urdf_str(xml, base, tip);
    assert!(matches!(
        parse("<robot", "a", "b"),
        Err(ScrewError::UrdfParse { .. })
    ));
    assert!(matches!(
        parse("", "a", "b"),
        Err(ScrewError::UrdfParse { .. })
    ));
    let nan_origin = doc(&rev("j", "a", "b", r#"<origin xyz="NaN 0 0"/>"#));
    assert!(matches!(
        parse(&nan_origin, "a", "b"),
        Err(ScrewError::UrdfNumber {
            attribute: "origin xyz",
            problem: NumberProblem::NonFinite { .. },
            ..
        })
    ));
    let inf_rpy = doc(&rev("j", "a", "b", r#"<origin rpy="0 inf 0"/>"#));
    assert!(matches!(
        parse(&inf_rpy, "a", "b"),
        Err(ScrewError::UrdfNumber {
            attribute: "origin rpy",
            problem: NumberProblem::NonFinite { .. },
            ..
        })
    ));
    let overflow = doc(&rev("j", "a", "b", r#"<origin xyz="1e400 0 0"/>"#));
    assert!(matches!(
        parse(&overflow, "a", "b"),
        Err(ScrewError::UrdfNumber {
            attribute: "origin xyz",
            problem: NumberProblem::NonFinite { .. },
            ..
        })
    ));
    let garbage = doc(&rev("j", "a", "b", r#"<origin xyz="x y z"/>"#));
    assert!(matches!(
        parse(&garbage, "a", "b"),
        Err(ScrewError::UrdfNumber {
            problem: NumberProblem::NotANumber { .. },
            ..
        })
    ));
    let nan_axis = doc(&rev("j", "a", "b", r#"<axis xyz="0 nan 1"/>"#));
    assert!(matches!(
        parse(&nan_axis, "a", "b"),
        Err(ScrewError::UrdfNumber {
            attribute: "axis xyz",
            problem: NumberProblem::NonFinite { .. },
            ..
        })
    ));
    let zero_axis = doc(&rev("j", "a", "b", r#"<axis xyz="0 0 0"/>"#));
    assert!(matches!(
        parse(&zero_axis, "a", "b"),
        Err(ScrewError::ZeroDirection { .. })
    ));
    let ok = doc(&rev("j", "a", "b", ""));
    assert!(matches!(
        parse(&ok, "a", "zz"),
        Err(ScrewError::LinkNotFound { .. })
    ));
    assert!(matches!(
        parse(&ok, "b", "a"),
        Err(ScrewError::NoPath { .. })
    ));
    let cycle = doc(&format!(
        "{}{}",
        rev("j1", "b", "c", ""),
        rev("j2", "c", "b", "")
    ));
    assert!(matches!(
        parse(&cycle, "a", "b"),
        Err(ScrewError::NotATree { .. })
    ));
    let self_loop = doc(&rev("j", "b", "b", ""));
    assert!(matches!(
        parse(&self_loop, "a", "b"),
        Err(ScrewError::NotATree { .. })
    ));
    let fixed_only =
        doc(r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>"#);
    assert_eq!(parse(&fixed_only, "a", "b"), Err(ScrewError::EmptyChain));
    assert_eq!(parse(&ok, "a", "a"), Err(ScrewError::EmptyChain));
}

/// Found by `dh_chain`: `try_with_tool` checked the tool pose but not the composed tip pose, which overflowed.
#[test]
fn try_with_tool_refuses_an_overflowing_tip() {
    let arm = SerialChain::from_dh(&[0.0], &[1.5e308], &[0.0]).unwrap();
    assert!(matches!(
        arm.try_with_tool(Isometry3::translation(1.5e308, 0.0, 0.0)),
        Err(ScrewError::NonFinite { what: "tool pose" })
    ));
}

/// Found by the planar non-finite tests: `planar::line_through` of two finite points `f64::MAX` apart returned
/// `Ok` with an infinite length (and `|d|²` overflowed well before that); now `hypot` and a typed overflow error.
#[test]
fn planar_line_through_far_points_is_finite_or_a_typed_error() {
    use screw_core::nalgebra::Vector2;
    use screw_core::planar::line_through;
    assert!(matches!(
        line_through(&Vector2::new(-f64::MAX, 0.0), &Vector2::new(f64::MAX, 0.0)),
        Err(ScrewError::NonFinite { .. })
    ));
    let (s, l) = line_through(&Vector2::new(0.0, 0.0), &Vector2::new(3e200, 4e200)).unwrap();
    assert!((l / 5e200 - 1.0).abs() < 1e-15 && s.iter().all(|x| x.is_finite()));
}
