//! Serial chains from URDF (through `urdf-rs`): revolute, continuous, prismatic and fixed joints.
//!
//! The chain runs from `base_link` to `tip_link`; fixed joints are folded into the next joint's origin (or the
//! tip pose). A joint's `origin` is `Tr(xyz) · Rz(yaw) Ry(pitch) Rx(roll)`, its `axis` is in the joint frame.
//!
//! Numbers are read strictly: before `urdf-rs` (which drops tokens it cannot parse, so `xyz="1 x 2 3"` would
//! read as `[1, 2, 3]`) a pre-pass checks every numeric attribute of every joint (`origin xyz/rpy`,
//! `axis xyz`, `limit lower/upper/effort/velocity/...`, `mimic multiplier/offset`) for the right count of
//! finite numbers. Limits: a `revolute`/`prismatic` joint takes `<limit lower upper>` (missing attributes as
//! the URDF version says: 0 before URDF 1.2, unbounded from 1.2); `continuous` joints and joints without a
//! `<limit>` element are unbounded. A `<mimic>` joint on the chain is refused ([`ScrewError::MimicJoint`]).

use crate::{Joint, JointKind, JointLimits, NumberProblem, ScrewError, SerialChain};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::collections::{HashMap, HashSet};

fn pose_of(p: &urdf_rs::Pose) -> Result<Isometry3<f64>, ScrewError> {
    if !p.xyz.iter().chain(p.rpy.iter()).all(|x| x.is_finite()) {
        return Err(ScrewError::NonFinite {
            what: "URDF origin",
        });
    }
    Ok(Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    ))
}

/// The numeric attributes of a joint's children: (child element, attribute, count, error label).
const NUMERIC_ATTRIBUTES: [(&str, &str, usize, &str); 12] = [
    ("origin", "xyz", 3, "origin xyz"),
    ("origin", "rpy", 3, "origin rpy"),
    ("axis", "xyz", 3, "axis xyz"),
    ("limit", "lower", 1, "limit lower"),
    ("limit", "upper", 1, "limit upper"),
    ("limit", "effort", 1, "limit effort"),
    ("limit", "velocity", 1, "limit velocity"),
    ("limit", "acceleration", 1, "limit acceleration"),
    ("limit", "deceleration", 1, "limit deceleration"),
    ("limit", "jerk", 1, "limit jerk"),
    ("mimic", "multiplier", 1, "mimic multiplier"),
    ("mimic", "offset", 1, "mimic offset"),
];

/// `Ok` if `value` is exactly `count` whitespace-separated finite numbers.
fn check_numbers(value: &str, count: usize) -> Result<(), NumberProblem> {
    let mut found = 0;
    for token in value.split_whitespace() {
        found += 1;
        match token.parse::<f64>() {
            Err(_) => {
                return Err(NumberProblem::NotANumber {
                    token: token.to_owned(),
                })
            }
            Ok(v) if !v.is_finite() => {
                return Err(NumberProblem::NonFinite {
                    token: token.to_owned(),
                })
            }
            Ok(_) => {}
        }
    }
    if found == count {
        Ok(())
    } else {
        Err(NumberProblem::Count {
            expected: count,
            found,
        })
    }
}

/// What the pre-pass learns about each joint beyond its numbers.
#[derive(Default)]
struct JointExtras {
    has_limit: bool,
    mimics: Option<String>,
}

/// The strict pre-pass of the module docs. `Ok(None)` if the text is not XML (urdf-rs reports that).
fn strict_prepass(xml: &str) -> Result<Option<HashMap<String, JointExtras>>, ScrewError> {
    let Ok(root) = xml.parse::<xml::Element>() else {
        return Ok(None);
    };
    let mut extras = HashMap::new();
    for joint in root.get_children("joint", None) {
        let name = joint.get_attribute("name", None).unwrap_or("");
        for (element, attr, count, label) in NUMERIC_ATTRIBUTES {
            for child in joint.get_children(element, None) {
                if let Some(value) = child.get_attribute(attr, None) {
                    check_numbers(value, count).map_err(|problem| ScrewError::UrdfNumber {
                        joint: name.to_owned(),
                        attribute: label,
                        value: value.to_owned(),
                        problem,
                    })?;
                }
            }
        }
        let e: &mut JointExtras = extras.entry(name.to_owned()).or_default();
        e.has_limit |= joint.get_child("limit", None).is_some();
        if let Some(m) = joint.get_child("mimic", None) {
            e.mimics = Some(m.get_attribute("joint", None).unwrap_or("").to_owned());
        }
    }
    Ok(Some(extras))
}

impl SerialChain {
    /// Load the chain from `base_link` to `tip_link` of a URDF document.
    ///
    /// # Errors
    /// [`ScrewError::UrdfParse`] for malformed XML, [`ScrewError::LinkNotFound`], [`ScrewError::NoPath`] when
    /// the tip does not descend from the base, [`ScrewError::NotATree`] for a link with two parents or a loop,
    /// [`ScrewError::UnsupportedJoint`] for floating/planar/spherical joints on the path,
    /// [`ScrewError::ZeroDirection`] for a zero axis, [`ScrewError::NonFinite`], [`ScrewError::EmptyChain`],
    /// [`ScrewError::UrdfNumber`] for a malformed number (naming the joint and attribute),
    /// [`ScrewError::MimicJoint`] for a mimic joint on the path, [`ScrewError::InvalidLimits`] for
    /// `upper < lower`.
    ///
    /// ```
    /// use screw_core::SerialChain;
    /// let xml = r#"<robot name="r">
    ///   <link name="base"/><link name="l1"/><link name="tool"/>
    ///   <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    ///     <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    ///   <joint name="fix" type="fixed"><parent link="l1"/><child link="tool"/><origin xyz="1 0 0"/></joint>
    /// </robot>"#;
    /// let arm = SerialChain::from_urdf_str(xml, "base", "tool").unwrap();
    /// assert_eq!(arm.dof(), 1);
    /// assert_eq!((arm.limits()[0].lower, arm.limits()[0].upper), (-3.0, 3.0));
    /// assert!((arm.base_from_tip(&[0.0]).unwrap().translation.vector.x - 1.0).abs() < 1e-15);
    /// ```
    pub fn from_urdf_str(xml: &str, base_link: &str, tip_link: &str) -> Result<Self, ScrewError> {
        let extras = strict_prepass(xml)?;
        let robot = urdf_rs::read_from_string(xml).map_err(|e| ScrewError::UrdfParse {
            message: e.to_string(),
        })?;
        let links: HashSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        for name in [base_link, tip_link] {
            if !links.contains(name) {
                return Err(ScrewError::LinkNotFound {
                    name: name.to_owned(),
                });
            }
        }
        let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        for j in &robot.joints {
            if parent_joint.insert(j.child.link.as_str(), j).is_some() {
                return Err(ScrewError::NotATree {
                    link: j.child.link.clone(),
                });
            }
        }
        // Walk up from the tip to the base.
        let mut path = Vec::new();
        let mut link = tip_link;
        let mut seen = HashSet::new();
        while link != base_link {
            if !seen.insert(link) {
                return Err(ScrewError::NotATree {
                    link: link.to_owned(),
                });
            }
            match parent_joint.get(link) {
                Some(j) => {
                    path.push(*j);
                    link = j.parent.link.as_str();
                }
                None => {
                    return Err(ScrewError::NoPath {
                        base: base_link.to_owned(),
                        tip: tip_link.to_owned(),
                    })
                }
            }
        }
        path.reverse();
        let mut joints = Vec::new();
        let mut carry = Isometry3::identity();
        for j in path {
            let origin = carry * pose_of(&j.origin)?;
            let extra = extras.as_ref().and_then(|e| e.get(j.name.as_str()));
            if let Some(mimics) = extra.and_then(|e| e.mimics.clone()) {
                return Err(ScrewError::MimicJoint {
                    joint: j.name.clone(),
                    mimics,
                });
            }
            let has_limit = extra.is_some_and(|e| e.has_limit);
            let limited = JointLimits {
                lower: j.limit.lower,
                upper: j.limit.upper,
            };
            let (kind, limits) = match j.joint_type {
                urdf_rs::JointType::Revolute if has_limit => (JointKind::Revolute, limited),
                urdf_rs::JointType::Prismatic if has_limit => (JointKind::Prismatic, limited),
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    (JointKind::Revolute, JointLimits::UNBOUNDED)
                }
                urdf_rs::JointType::Prismatic => (JointKind::Prismatic, JointLimits::UNBOUNDED),
                urdf_rs::JointType::Fixed => {
                    carry = origin;
                    continue;
                }
                ref other => {
                    return Err(ScrewError::UnsupportedJoint {
                        name: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    })
                }
            };
            let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
            if !axis.iter().all(|x| x.is_finite()) {
                return Err(ScrewError::NonFinite { what: "URDF axis" });
            }
            let (axis, _) = crate::screw::unit_and_norm(&axis)
                .ok_or(ScrewError::ZeroDirection { what: "URDF axis" })?;
            limits.check(&j.name)?;
            let mut joint = Joint::new(j.name.clone(), kind, origin, axis);
            joint.limits = limits;
            joints.push(joint);
            carry = Isometry3::identity();
        }
        SerialChain::new(joints, carry)
    }

    /// Load the chain from a URDF file.
    ///
    /// # Errors
    /// As [`SerialChain::from_urdf_str`], plus [`ScrewError::UrdfParse`] when the file cannot be read.
    ///
    /// ```
    /// use screw_core::SerialChain;
    /// // The PUMA fixture of this repository (Verotti et al. 2016 §11: six revolute joints, tool0 at DH frame 6).
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/puma.urdf");
    /// let puma = SerialChain::from_urdf_file(path, "base_link", "tool0").unwrap();
    /// assert_eq!(puma.dof(), 6);
    /// assert!(SerialChain::from_urdf_file("/no/such.urdf", "base_link", "tool0").is_err());
    /// ```
    pub fn from_urdf_file(
        path: impl AsRef<std::path::Path>,
        base_link: &str,
        tip_link: &str,
    ) -> Result<Self, ScrewError> {
        let xml = std::fs::read_to_string(path.as_ref()).map_err(|e| ScrewError::UrdfParse {
            message: format!("{}: {e}", path.as_ref().display()),
        })?;
        Self::from_urdf_str(&xml, base_link, tip_link)
    }
}
