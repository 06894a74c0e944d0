//! Inputs as users write them: strict URDF numbers (every malformed form is a typed error naming the joint and
//! the attribute), joint limits from URDF and for DH chains, mimic joints refused, postures sampled inside the
//! limits.

use nalgebra::Isometry3;
use proptest::prelude::*;
use screw_core::{JointLimits, NumberProblem, ScrewError, SerialChain};

const PANDA: &str = include_str!("../../../tests/data/panda_limits.urdf");

/// One revolute joint `j` from `a` to `b` with `extra` children.
fn one_joint(kind: &str, extra: &str) -> String {
    format!(
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="j" type="{kind}"><parent link="a"/><child link="b"/>{extra}</joint></robot>"#
    )
}

fn number_error(xml: &str) -> (String, &'static str, String, NumberProblem) {
    match SerialChain::from_urdf_str(xml, "a", "b") {
        Err(ScrewError::UrdfNumber {
            joint,
            attribute,
            value,
            problem,
        }) => (joint, attribute, value, problem),
        other => panic!("expected UrdfNumber for {xml}, got {other:?}"),
    }
}

/// Every malformed form of every numeric joint attribute: wrong count, non-numbers, NaN, ±inf, overflow.
#[test]
fn every_malformed_number_is_a_typed_error_naming_joint_and_attribute() {
    let vec3 = [
        ("origin", "xyz", "origin xyz"),
        ("origin", "rpy", "origin rpy"),
        ("axis", "xyz", "axis xyz"),
    ];
    for (element, attr, label) in vec3 {
        for (value, expect) in [
            ("1 x 2 3", NumberProblem::NotANumber { token: "x".into() }),
            (
                "1 2",
                NumberProblem::Count {
                    expected: 3,
                    found: 2,
                },
            ),
            (
                "1 2 3 4",
                NumberProblem::Count {
                    expected: 3,
                    found: 4,
                },
            ),
            (
                "",
                NumberProblem::Count {
                    expected: 3,
                    found: 0,
                },
            ),
            (
                "1,2,3",
                NumberProblem::NotANumber {
                    token: "1,2,3".into(),
                },
            ),
            (
                "0 nan 1",
                NumberProblem::NonFinite {
                    token: "nan".into(),
                },
            ),
            (
                "0 0 inf",
                NumberProblem::NonFinite {
                    token: "inf".into(),
                },
            ),
            (
                "-inf 0 1",
                NumberProblem::NonFinite {
                    token: "-inf".into(),
                },
            ),
            (
                "1e400 0 1",
                NumberProblem::NonFinite {
                    token: "1e400".into(),
                },
            ),
        ] {
            let xml = one_joint("revolute", &format!(r#"<{element} {attr}="{value}"/>"#));
            let (joint, attribute, written, problem) = number_error(&xml);
            assert_eq!(
                (joint.as_str(), attribute, written.as_str()),
                ("j", label, value)
            );
            assert_eq!(problem, expect, "{label}={value:?}");
            let msg = SerialChain::from_urdf_str(&xml, "a", "b")
                .unwrap_err()
                .to_string();
            assert!(msg.contains("`j`") && msg.contains(label), "{msg}");
        }
    }
    for (attr, label) in [
        ("lower", "limit lower"),
        ("upper", "limit upper"),
        ("effort", "limit effort"),
        ("velocity", "limit velocity"),
    ] {
        for (value, expect) in [
            (
                "1 2",
                NumberProblem::Count {
                    expected: 1,
                    found: 2,
                },
            ),
            (
                "one",
                NumberProblem::NotANumber {
                    token: "one".into(),
                },
            ),
            (
                "nan",
                NumberProblem::NonFinite {
                    token: "nan".into(),
                },
            ),
            (
                "inf",
                NumberProblem::NonFinite {
                    token: "inf".into(),
                },
            ),
        ] {
            let mut attrs = vec![
                ("lower", "-1"),
                ("upper", "1"),
                ("effort", "1"),
                ("velocity", "1"),
            ];
            for a in &mut attrs {
                if a.0 == attr {
                    a.1 = value;
                }
            }
            let limit: String = attrs
                .iter()
                .map(|(k, v)| format!(r#" {k}="{v}""#))
                .collect();
            let xml = one_joint("revolute", &format!("<limit{limit}/>"));
            let (joint, attribute, _, problem) = number_error(&xml);
            assert_eq!((joint.as_str(), attribute), ("j", label));
            assert_eq!(problem, expect, "{label}={value:?}");
        }
    }
    let xml = one_joint("revolute", r#"<mimic joint="k" multiplier="two"/>"#);
    assert_eq!(number_error(&xml).1, "mimic multiplier");
    // Well-formed numbers in every accepted spelling still load.
    let xml = one_joint(
        "revolute",
        r#"<origin xyz=" 1e-3  -2.5E+0 .5 " rpy="0 0 0"/><axis xyz="+0 0 1."/>"#,
    );
    let arm = SerialChain::from_urdf_str(&xml, "a", "b").unwrap();
    let t = arm.joints()[0].origin.translation.vector;
    assert_eq!([t.x, t.y, t.z], [1e-3, -2.5, 0.5]);
}

/// Limits: revolute and prismatic joints take `<limit lower upper>`, continuous joints and joints without a
/// `<limit>` are unbounded; missing attributes follow the URDF version (0 before 1.2, unbounded from 1.2).
#[test]
fn limits_are_read_from_the_urdf() {
    let lim = r#"<limit lower="-1.5" upper="2" effort="1" velocity="1"/>"#;
    let get = |xml: &str| SerialChain::from_urdf_str(xml, "a", "b").unwrap().limits()[0];
    assert_eq!(
        get(&one_joint("revolute", lim)),
        JointLimits {
            lower: -1.5,
            upper: 2.0
        }
    );
    assert_eq!(
        get(&one_joint("prismatic", lim)),
        JointLimits {
            lower: -1.5,
            upper: 2.0
        }
    );
    assert_eq!(get(&one_joint("continuous", lim)), JointLimits::UNBOUNDED);
    assert_eq!(get(&one_joint("revolute", "")), JointLimits::UNBOUNDED);
    let no_bounds = r#"<limit effort="1" velocity="1"/>"#;
    assert_eq!(
        get(&one_joint("revolute", no_bounds)),
        JointLimits {
            lower: 0.0,
            upper: 0.0
        }
    );
    let v12 = one_joint("revolute", r#"<limit lower="-1" effort="1" velocity="1"/>"#)
        .replace(r#"<robot name="r">"#, r#"<robot name="r" version="1.2">"#);
    assert_eq!(
        get(&v12),
        JointLimits {
            lower: -1.0,
            upper: f64::INFINITY
        }
    );
    // An empty range is an error naming the joint (URDF before 1.2 does not check it itself).
    let empty = one_joint(
        "revolute",
        r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#,
    );
    assert!(matches!(
        SerialChain::from_urdf_str(&empty, "a", "b"),
        Err(ScrewError::InvalidLimits { joint, lower, upper }) if joint == "j" && lower == 1.0 && upper == -1.0
    ));
}

/// The Panda with its data-sheet limits: seven revolute joints, limits as written (joint 4 entirely negative);
/// the mimicking finger is refused when it is on the chain and ignored when it is not.
#[test]
fn panda_urdf_with_limits_and_a_mimic_finger() {
    let arm = SerialChain::from_urdf_str(PANDA, "panda_link0", "panda_hand_tcp").unwrap();
    assert_eq!(arm.dof(), 7);
    let limits = arm.limits();
    let expect = [
        (-2.8973, 2.8973),
        (-1.7628, 1.7628),
        (-2.8973, 2.8973),
        (-3.0718, -0.0698),
        (-2.8973, 2.8973),
        (-0.0175, 3.7525),
        (-2.8973, 2.8973),
    ];
    for (l, (lo, hi)) in limits.iter().zip(expect) {
        assert_eq!((l.lower, l.upper), (lo, hi));
    }
    let q = arm.sample_within_limits(500, 3).unwrap();
    for row in q.row_iter() {
        for (x, l) in row.iter().zip(&limits) {
            assert!(l.contains(*x), "{x} outside {l:?}");
        }
        assert!(arm.base_from_tip(row.transpose().as_slice()).is_ok());
    }
    // Joint 4 never reaches 0 (its range is [−3.07, −0.07]): every sample is negative.
    assert!(q.column(3).iter().all(|&x| x < 0.0));
    let left = SerialChain::from_urdf_str(PANDA, "panda_link0", "panda_leftfinger").unwrap();
    assert_eq!(left.dof(), 8);
    assert_eq!(
        left.limits()[7],
        JointLimits {
            lower: 0.0,
            upper: 0.04
        }
    );
    assert_eq!(
        SerialChain::from_urdf_str(PANDA, "panda_link0", "panda_rightfinger"),
        Err(ScrewError::MimicJoint {
            joint: "panda_finger_joint2".into(),
            mimics: "panda_finger_joint1".into()
        })
    );
}

/// DH chains start unbounded and take limits with `with_limits`; limits survive a tool change and are checked.
#[test]
fn dh_chains_take_limits() {
    let arm = SerialChain::from_dh(&[0.0; 2], &[1.0; 2], &[0.0; 2]).unwrap();
    assert!(arm.limits().iter().all(|l| *l == JointLimits::UNBOUNDED));
    assert!(matches!(
        arm.sample_within_limits(3, 1),
        Err(ScrewError::UnboundedJoint { joint }) if joint == "joint1"
    ));
    let r = [
        JointLimits::new(-1.0, 1.0).unwrap(),
        JointLimits::new(0.0, 0.5).unwrap(),
    ];
    let limited = arm.with_limits(&r).unwrap();
    assert_eq!(limited.limits(), r.to_vec());
    assert_eq!(
        limited
            .with_tool(Isometry3::translation(0.1, 0.0, 0.0))
            .limits(),
        r.to_vec()
    );
    assert_ne!(limited, arm);
    assert!(matches!(
        arm.with_limits(&r[..1]),
        Err(ScrewError::DimensionMismatch {
            what: "limits",
            expected: 2,
            found: 1
        })
    ));
    for (lo, hi) in [
        (1.0, 0.0),
        (f64::NAN, 1.0),
        (0.0, f64::NAN),
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    ] {
        let bad = JointLimits {
            lower: lo,
            upper: hi,
        };
        assert!(
            matches!(
                arm.with_limits(&[bad, bad]),
                Err(ScrewError::InvalidLimits { joint, .. }) if joint == "joint1"
            ),
            "{lo} {hi}"
        );
        assert!(JointLimits::new(lo, hi).is_err());
    }
    // Half-bounded is a valid range but cannot be sampled uniformly.
    let half = arm
        .with_limits(&[JointLimits::new(0.0, f64::INFINITY).unwrap(), r[1]])
        .unwrap();
    assert!(matches!(
        half.sample_within_limits(1, 0),
        Err(ScrewError::UnboundedJoint { .. })
    ));
    // A single-point range samples that point; zero postures is an empty matrix.
    let point = arm
        .with_limits(&[JointLimits::new(0.3, 0.3).unwrap(), r[1]])
        .unwrap();
    assert!(point
        .sample_within_limits(10, 0)
        .unwrap()
        .column(0)
        .iter()
        .all(|&x| x == 0.3));
    assert_eq!(point.sample_within_limits(0, 0).unwrap().shape(), (0, 2));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Samples lie inside the limits, however wide (up to ±f64::MAX) or narrow; the same seed gives the same
    /// postures; the samples spread over the range (each of four quarters of a joint's range is visited).
    #[test]
    fn samples_lie_inside_the_limits_and_are_reproducible(
        lo in -1e300..1e300f64,
        width_exp in -12.0..300.0f64,
        seed in any::<u64>(),
        wide in any::<bool>(),
    ) {
        let hi = if wide { f64::MAX } else { lo + 10f64.powf(width_exp).min(1e300) };
        let lo = if wide { -f64::MAX } else { lo };
        prop_assume!(hi > lo);
        let r = JointLimits::new(lo, hi).unwrap();
        let arm = SerialChain::from_dh(&[0.0; 3], &[1.0; 3], &[0.0; 3]).unwrap().with_limits(&[r; 3]).unwrap();
        let q = arm.sample_within_limits(200, seed).unwrap();
        prop_assert!(q.iter().all(|&x| x.is_finite() && r.contains(x)));
        prop_assert_eq!(&q, &arm.sample_within_limits(200, seed).unwrap());
        prop_assert_ne!(&q, &arm.sample_within_limits(200, seed.wrapping_add(1)).unwrap());
        // Halves first: hi − lo overflows for the widest range.
        let quarter = |x: f64| (((x / 2.0 - lo / 2.0) / (hi / 2.0 - lo / 2.0) * 4.0).floor() as usize).min(3);
        let mut seen = [false; 4];
        for &x in q.iter() {
            seen[quarter(x)] = true;
        }
        prop_assert!(seen.iter().all(|&s| s), "{seen:?}");
    }
}
