//! URDF loading: the PUMA fixture (Verotti et al. 2016 §11) equals the DH chain; joint types, fixed joints and every malformed case.
mod common;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use screw_core::strategies::{point3, posture};
use screw_core::{DhOptions, Joint, JointKind, NumberProblem, ScrewError, SerialChain};

const PUMA_URDF: &str = include_str!("../../../tests/data/puma.urdf");
const PUMA_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/puma.urdf");

fn puma_dh() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).unwrap()
}

fn puma_urdf() -> SerialChain {
    SerialChain::from_urdf_file(PUMA_PATH, "base_link", "tool0").unwrap()
}

fn assert_same_pose(a: &Isometry3<f64>, b: &Isometry3<f64>, tol: f64) {
    let dt = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    assert!(dt < tol && dr < tol, "Δt = {dt:e}, Δr = {dr:e}");
}

fn assert_same_chain(a: &SerialChain, b: &SerialChain, q: &[f64], p: &Point3<f64>, tol: f64) {
    assert_same_pose(
        &a.base_from_tip(q).unwrap(),
        &b.base_from_tip(q).unwrap(),
        tol,
    );
    let ja = a.jacobian(q, p).unwrap();
    let jb = b.jacobian(q, p).unwrap();
    let err = (&ja - &jb).amax();
    assert!(err < tol, "max |ΔJ| = {err:e}\n{ja}\n{jb}");
}

/// A robot document with the given `<link>` names and `<joint>` elements.
fn robot(links: &[&str], joints: &str) -> String {
    let links: String = links
        .iter()
        .map(|l| format!("<link name=\"{l}\"/>"))
        .collect();
    format!("<robot name=\"r\">{links}{joints}</robot>")
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/>{extra}\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
    )
}

// ---------- the PUMA fixture ----------

#[test]
fn puma_fixture_loads_with_six_revolute_joints() {
    let arm = puma_urdf();
    assert_eq!(arm.dof(), 6);
    let names: Vec<&str> = arm.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]
    );
    assert!(arm.joints().iter().all(|j| j.kind == JointKind::Revolute));
    assert_eq!(
        SerialChain::from_urdf_str(PUMA_URDF, "base_link", "tool0").unwrap(),
        arm
    );
}

#[test]
fn puma_fixture_reproduces_eq86_at_q_e() {
    // The same golden test as the DH chain's: Verotti et al. 2016 eq. 86 at the origin of frame 6 (= tool0).
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let j = puma_urdf().jacobian(&q, &Point3::origin()).unwrap();
    assert!((j[(1, 0)] - 0.6050).abs() <= 0.5e-4);
    assert!((j[(0, 1)] + 0.5629).abs() <= 0.5e-4);
    assert!((j[(5, 5)] - 0.9062).abs() <= 0.5e-4);
    assert!((j[(4, 4)] + 0.8660).abs() <= 0.5e-4);
    assert_same_chain(&puma_urdf(), &puma_dh(), &q, &Point3::origin(), 1e-12);
}

#[test]
fn puma_tip_links_in_between_give_the_partial_chains() {
    // Stopping at link6 drops the fixed tool offset (a6 = 0.2 along x6): the DH chain with that tool removed.
    let to_link6 = SerialChain::from_urdf_str(PUMA_URDF, "base_link", "link6").unwrap();
    let dh_link6 = puma_dh().with_tool(Isometry3::translation(-0.2, 0.0, 0.0));
    let q = [0.3, -0.2, 0.9, 1.1, -0.4, 2.0];
    assert_same_pose(
        &to_link6.base_from_tip(&q).unwrap(),
        &dh_link6.base_from_tip(&q).unwrap(),
        1e-12,
    );
    let wrist = SerialChain::from_urdf_str(PUMA_URDF, "link3", "tool0").unwrap();
    assert_eq!(wrist.dof(), 3);
}

proptest! {
    #![proptest_config(common::config(128))]

    #[test]
    fn puma_fixture_equals_the_dh_chain(q in posture(6), p in point3()) {
        let (u, d) = (puma_urdf(), puma_dh());
        let (tu, td) = (u.base_from_tip(&q).unwrap(), d.base_from_tip(&q).unwrap());
        prop_assert!((tu.translation.vector - td.translation.vector).norm() < 1e-12);
        prop_assert!(tu.rotation.angle_to(&td.rotation) < 1e-12);
        let ju = u.jacobian(&q, &p).unwrap();
        let jd = d.jacobian(&q, &p).unwrap();
        prop_assert!((&ju - &jd).amax() < 1e-12);
        prop_assert!((u.body_jacobian(&q).unwrap() - d.body_jacobian(&q).unwrap()).amax() < 1e-12);
    }
}

// ---------- joint types, origins and fixed joints ----------

#[test]
fn fixed_joints_in_the_middle_fold_into_the_next_origin() {
    // Split each PUMA origin "Tz(d) Tx(a) Rx(α)" into a fixed joint carrying Tz(d) and the revolute joint
    // carrying Tx(a) Rx(α), with an extra fixed identity link in between: the chain must not change.
    let rows = [
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 90.0),
        (0.0, 0.4318, 0.0),
        (0.15, 0.0203, -90.0),
        (0.4318, 0.0, 90.0),
        (0.0, 0.0, -90.0),
    ];
    let mut links = vec!["base_link".to_string()];
    let mut joints = String::new();
    let mut parent = "base_link".to_string();
    for (i, &(d, a, alpha)) in rows.iter().enumerate() {
        let (mid, spacer, child) = (
            format!("mid{i}"),
            format!("spacer{i}"),
            format!("link{}", i + 1),
        );
        joints += &joint(
            &format!("fix{i}"),
            "fixed",
            &parent,
            &mid,
            &format!("<origin xyz=\"0 0 {d}\"/>"),
        );
        joints += &joint(&format!("id{i}"), "fixed", &mid, &spacer, "");
        let origin = format!(
            "<origin xyz=\"{a} 0 0\" rpy=\"{} 0 0\"/><axis xyz=\"0 0 1\"/>",
            f64::to_radians(alpha)
        );
        joints += &joint(
            &format!("joint{}", i + 1),
            "revolute",
            &spacer,
            &child,
            &origin,
        );
        links.extend([mid, spacer, child.clone()]);
        parent = child;
    }
    joints += &joint(
        "tool",
        "fixed",
        &parent,
        "tool0",
        "<origin xyz=\"0.2 0 0\"/>",
    );
    links.push("tool0".into());
    let names: Vec<&str> = links.iter().map(String::as_str).collect();
    let arm = SerialChain::from_urdf_str(&robot(&names, &joints), "base_link", "tool0").unwrap();
    assert_eq!(arm.dof(), 6);
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    assert_same_chain(&arm, &puma_dh(), &q, &Point3::new(0.1, -0.2, 0.3), 1e-12);
    assert_same_chain(
        &arm,
        &puma_dh(),
        &[1.0, -2.0, 0.5, 3.0, -1.5, 0.2],
        &Point3::origin(),
        1e-12,
    );
}

#[test]
fn continuous_and_prismatic_joints_and_rpy_origins() {
    // continuous (about a tilted axis) → prismatic (along y) → fixed tool, with a full roll-pitch-yaw origin.
    let (r, p, y) = (0.3, -0.7, 1.2);
    let joints = joint(
        "spin",
        "continuous",
        "base",
        "l1",
        "<origin xyz=\"0.1 0.2 0.3\" rpy=\"0.3 -0.7 1.2\"/><axis xyz=\"0 2 2\"/>",
    ) + &joint(
        "slide",
        "prismatic",
        "l1",
        "l2",
        "<origin xyz=\"0 0 0.5\"/><axis xyz=\"0 1 0\"/>",
    ) + &joint(
        "tool",
        "fixed",
        "l2",
        "tip",
        "<origin xyz=\"0.25 0 0\" rpy=\"0 0 1.5707963267948966\"/>",
    );
    let arm =
        SerialChain::from_urdf_str(&robot(&["base", "l1", "l2", "tip"], &joints), "base", "tip")
            .unwrap();
    let kinds: Vec<JointKind> = arm.joints().iter().map(|j| j.kind).collect();
    assert_eq!(kinds, [JointKind::Revolute, JointKind::Prismatic]);
    // The same chain built by hand: origin = Tr(xyz) · Rz(yaw) Ry(pitch) Rx(roll).
    let rpy = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), y)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), p)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r);
    let by_hand = SerialChain::new(
        vec![
            Joint::new(
                "spin",
                JointKind::Revolute,
                Isometry3::from_parts(Translation3::new(0.1, 0.2, 0.3), rpy),
                nalgebra::Unit::new_normalize(Vector3::new(0.0, 1.0, 1.0)),
            ),
            Joint::new(
                "slide",
                JointKind::Prismatic,
                Isometry3::translation(0.0, 0.0, 0.5),
                Vector3::y_axis(),
            ),
        ],
        Isometry3::new(
            Vector3::new(0.25, 0.0, 0.0),
            Vector3::z() * std::f64::consts::FRAC_PI_2,
        ),
    )
    .unwrap();
    for q in [[0.0, 0.0], [0.7, -0.3], [-2.5, 1.25]] {
        assert_same_chain(&arm, &by_hand, &q, &Point3::new(0.0, 0.1, 0.0), 1e-12);
    }
    // The prismatic coordinate is metres along its axis: the tip moves by exactly δq along that axis.
    let t0 = arm.base_from_tip(&[0.4, 0.0]).unwrap();
    let t1 = arm.base_from_tip(&[0.4, 0.3]).unwrap();
    assert!(((t1.translation.vector - t0.translation.vector).norm() - 0.3).abs() < 1e-15);
}

#[test]
fn base_equal_to_tip_or_only_fixed_joints_is_an_empty_chain() {
    assert_eq!(
        SerialChain::from_urdf_str(PUMA_URDF, "link3", "link3"),
        Err(ScrewError::EmptyChain)
    );
    assert_eq!(
        SerialChain::from_urdf_str(PUMA_URDF, "link6", "tool0"),
        Err(ScrewError::EmptyChain)
    );
}

// ---------- malformed documents ----------

#[test]
fn broken_xml_is_a_parse_error() {
    for xml in [
        "<robot name=\"r\"><link name=\"a\"></robot>",
        "",
        "not xml at all",
        &PUMA_URDF[..PUMA_URDF.len() / 2],
    ] {
        assert!(
            matches!(
                SerialChain::from_urdf_str(xml, "a", "b"),
                Err(ScrewError::UrdfParse { .. })
            ),
            "{xml}"
        );
    }
}

#[test]
fn unknown_joint_type_is_a_parse_error() {
    let xml = robot(&["a", "b"], &joint("j", "ball", "a", "b", ""));
    match SerialChain::from_urdf_str(&xml, "a", "b") {
        Err(ScrewError::UrdfParse { message }) => assert!(message.contains("ball"), "{message}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn missing_base_or_tip_link() {
    assert_eq!(
        SerialChain::from_urdf_str(PUMA_URDF, "base_link", "tool1"),
        Err(ScrewError::LinkNotFound {
            name: "tool1".into()
        })
    );
    assert_eq!(
        SerialChain::from_urdf_str(PUMA_URDF, "world", "tool0"),
        Err(ScrewError::LinkNotFound {
            name: "world".into()
        })
    );
}

#[test]
fn tip_not_below_base_is_no_path() {
    assert_eq!(
        SerialChain::from_urdf_str(PUMA_URDF, "tool0", "base_link"),
        Err(ScrewError::NoPath {
            base: "tool0".into(),
            tip: "base_link".into()
        })
    );
    // Two branches of a tree: the tip is not below the base.
    let joints =
        joint("j1", "revolute", "root", "left", "") + &joint("j2", "revolute", "root", "right", "");
    assert_eq!(
        SerialChain::from_urdf_str(&robot(&["root", "left", "right"], &joints), "left", "right"),
        Err(ScrewError::NoPath {
            base: "left".into(),
            tip: "right".into()
        })
    );
}

#[test]
fn floating_planar_and_spherical_joints_on_the_path_are_unsupported() {
    for kind in ["floating", "planar", "spherical"] {
        let joints = joint("j1", "revolute", "a", "b", "") + &joint("free", kind, "b", "c", "");
        let xml = robot(&["a", "b", "c"], &joints);
        match SerialChain::from_urdf_str(&xml, "a", "c") {
            Err(ScrewError::UnsupportedJoint { name, kind: k }) => {
                assert_eq!((name.as_str(), k.as_str()), ("free", kind));
            }
            other => panic!("{kind}: {other:?}"),
        }
        // Off the path it does not matter.
        assert_eq!(SerialChain::from_urdf_str(&xml, "a", "b").unwrap().dof(), 1);
    }
}

#[test]
fn a_link_with_two_parents_or_a_loop_is_not_a_tree() {
    let joints = joint("j1", "revolute", "a", "c", "") + &joint("j2", "revolute", "b", "c", "");
    assert_eq!(
        SerialChain::from_urdf_str(&robot(&["a", "b", "c"], &joints), "a", "c"),
        Err(ScrewError::NotATree { link: "c".into() })
    );
    // A loop not through the base: walking up from the tip never reaches it.
    let joints = joint("j1", "revolute", "x", "y", "") + &joint("j2", "revolute", "y", "x", "");
    assert!(matches!(
        SerialChain::from_urdf_str(&robot(&["base", "x", "y"], &joints), "base", "x"),
        Err(ScrewError::NotATree { .. })
    ));
}

#[test]
fn non_finite_origin_or_axis_is_a_typed_urdf_number_error() {
    // Rust's `f64::from_str` accepts "nan" and "inf": the strict pre-pass refuses them, naming joint and attribute.
    for xyz in ["nan 0 0", "0 inf 0", "0 0 -inf", "NaN 1 2", "1e400 0 0"] {
        let xml = robot(
            &["a", "b"],
            &joint(
                "j",
                "revolute",
                "a",
                "b",
                &format!("<origin xyz=\"{xyz}\"/>"),
            ),
        );
        match SerialChain::from_urdf_str(&xml, "a", "b") {
            Err(ScrewError::UrdfNumber {
                joint,
                attribute,
                value,
                problem: NumberProblem::NonFinite { .. },
            }) => assert_eq!(
                (joint.as_str(), attribute, value.as_str()),
                ("j", "origin xyz", xyz)
            ),
            other => panic!("{xyz}: {other:?}"),
        }
    }
    let xml = robot(
        &["a", "b"],
        &joint("j", "revolute", "a", "b", "<origin rpy=\"0 nan 0\"/>"),
    );
    assert!(matches!(
        SerialChain::from_urdf_str(&xml, "a", "b"),
        Err(ScrewError::UrdfNumber {
            attribute: "origin rpy",
            problem: NumberProblem::NonFinite { .. },
            ..
        })
    ));
    let xml = robot(
        &["a", "b"],
        &joint("j", "revolute", "a", "b", "<axis xyz=\"0 nan 1\"/>"),
    );
    assert!(matches!(
        SerialChain::from_urdf_str(&xml, "a", "b"),
        Err(ScrewError::UrdfNumber {
            attribute: "axis xyz",
            problem: NumberProblem::NonFinite { .. },
            ..
        })
    ));
    // A NaN in a fixed joint's origin is caught as well (it would be folded into the next origin).
    let joints = joint("f", "fixed", "a", "b", "<origin xyz=\"nan 0 0\"/>")
        + &joint("j", "revolute", "b", "c", "");
    assert!(matches!(
        SerialChain::from_urdf_str(&robot(&["a", "b", "c"], &joints), "a", "c"),
        Err(ScrewError::UrdfNumber { joint, .. }) if joint == "f"
    ));
}

#[test]
fn zero_axis_is_an_error_and_scaled_axes_are_normalised() {
    let xml = robot(
        &["a", "b"],
        &joint("j", "prismatic", "a", "b", "<axis xyz=\"0 0 0\"/>"),
    );
    assert_eq!(
        SerialChain::from_urdf_str(&xml, "a", "b"),
        Err(ScrewError::ZeroDirection { what: "URDF axis" })
    );
    let xml = robot(
        &["a", "b"],
        &joint("j", "prismatic", "a", "b", "<axis xyz=\"0 0 1e-200\"/>"),
    );
    assert_eq!(
        SerialChain::from_urdf_str(&xml, "a", "b").unwrap().joints()[0]
            .axis
            .into_inner(),
        Vector3::z()
    );
}

#[test]
fn default_axis_is_x_and_missing_origin_is_identity() {
    // URDF: a joint without <axis> turns about x; without <origin> its frame is the parent's.
    let xml = robot(&["a", "b"], &joint("j", "revolute", "a", "b", ""));
    let arm = SerialChain::from_urdf_str(&xml, "a", "b").unwrap();
    assert_eq!(arm.joints()[0].axis.into_inner(), Vector3::x());
    assert_eq!(arm.joints()[0].origin, Isometry3::identity());
}

#[test]
fn unreadable_file_is_a_parse_error_naming_the_path() {
    match SerialChain::from_urdf_file("/nonexistent/robot.urdf", "a", "b") {
        Err(ScrewError::UrdfParse { message }) => {
            assert!(message.contains("/nonexistent/robot.urdf"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn prismatic_dh_and_prismatic_urdf_agree() {
    // A Stanford-like RRP arm in DH with the same chain in URDF.
    let opts = DhOptions {
        joint_kinds: Some(vec![
            JointKind::Revolute,
            JointKind::Revolute,
            JointKind::Prismatic,
        ]),
        ..Default::default()
    };
    let alpha = [-90.0f64, 90.0, 0.0].map(f64::to_radians);
    let dh = SerialChain::from_dh_with(&[0.4, 0.15, 0.0], &[0.0, 0.0, 0.0], &alpha, &opts).unwrap();
    let joints = joint("j1", "revolute", "base", "l1", "<axis xyz=\"0 0 1\"/>")
        + &joint(
            "j2",
            "revolute",
            "l1",
            "l2",
            "<origin xyz=\"0 0 0.4\" rpy=\"-1.5707963267948966 0 0\"/><axis xyz=\"0 0 1\"/>",
        )
        + &joint(
            "j3",
            "prismatic",
            "l2",
            "l3",
            "<origin xyz=\"0 0 0.15\" rpy=\"1.5707963267948966 0 0\"/><axis xyz=\"0 0 1\"/>",
        );
    let urdf =
        SerialChain::from_urdf_str(&robot(&["base", "l1", "l2", "l3"], &joints), "base", "l3")
            .unwrap();
    for q in [[0.0, 0.0, 0.0], [0.5, -1.0, 0.3], [2.0, 0.7, -0.2]] {
        assert_same_chain(&urdf, &dh, &q, &Point3::new(0.0, 0.0, 0.1), 1e-12);
    }
}

/// `<origin>` of a pose: URDF's `Tr(xyz) · Rz(yaw) Ry(pitch) Rx(roll)` is nalgebra's `from_euler_angles`.
fn origin_xml(t: &Isometry3<f64>) -> String {
    let (r, p, y) = t.rotation.euler_angles();
    let v = t.translation.vector;
    // `{}` prints the shortest decimal that parses back to the same f64.
    format!(
        "<origin xyz=\"{} {} {}\" rpy=\"{r} {p} {y}\"/>",
        v.x, v.y, v.z
    )
}

/// A URDF document for `arm`, with a fixed joint (carrying `split`) inserted before every joint whose bit is
/// set in `fixed_mask`, and the tip as a fixed joint to link `tip`.
fn to_urdf(arm: &SerialChain, split: &Isometry3<f64>, fixed_mask: u32) -> String {
    let mut links = vec!["base".to_string()];
    let mut joints = String::new();
    let mut parent = "base".to_string();
    for (i, j) in arm.joints().iter().enumerate() {
        let mut origin = j.origin;
        if fixed_mask & (1 << i) != 0 {
            let mid = format!("fixed{i}");
            joints += &joint(&format!("f{i}"), "fixed", &parent, &mid, &origin_xml(split));
            links.push(mid.clone());
            parent = mid;
            origin = split.inverse() * origin;
        }
        let kind = match j.kind {
            JointKind::Prismatic => "prismatic",
            _ => "continuous",
        };
        let a = j.axis;
        let child = format!("l{i}");
        let body = format!(
            "{}<axis xyz=\"{} {} {}\"/>",
            origin_xml(&origin),
            a.x,
            a.y,
            a.z
        );
        joints += &joint(&j.name, kind, &parent, &child, &body);
        links.push(child.clone());
        parent = child;
    }
    joints += &joint("tip_joint", "fixed", &parent, "tip", &origin_xml(arm.tip()));
    links.push("tip".into());
    let names: Vec<&str> = links.iter().map(String::as_str).collect();
    robot(&names, &joints)
}

proptest! {
    #![proptest_config(common::config(64))]

    #[test]
    fn random_chains_round_trip_through_urdf(
        (arm, q, p) in screw_core::strategies::chain_posture_point(6),
        split in screw_core::strategies::pose(),
        fixed_mask in any::<u32>(),
    ) {
        // Arbitrary axes, prismatic joints, offsets folded away (URDF has none: compare at q + offset) and
        // fixed joints anywhere in the chain.
        let xml = to_urdf(&arm, &split, fixed_mask);
        let loaded = SerialChain::from_urdf_str(&xml, "base", "tip").unwrap();
        prop_assert_eq!(loaded.dof(), arm.dof());
        let q_urdf: Vec<f64> = arm.joints().iter().zip(&q).map(|(j, qi)| qi + j.offset).collect();
        let (ta, tl) = (arm.base_from_tip(&q).unwrap(), loaded.base_from_tip(&q_urdf).unwrap());
        prop_assert!((ta.translation.vector - tl.translation.vector).norm() < 1e-11);
        prop_assert!(ta.rotation.angle_to(&tl.rotation) < 1e-11);
        let (ja, jl) = (arm.jacobian(&q, &p).unwrap(), loaded.jacobian(&q_urdf, &p).unwrap());
        prop_assert!((&ja - &jl).amax() < 1e-11, "{ja}\n{jl}");
    }
}
