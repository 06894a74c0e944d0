//! Serial chains from URDF (through `urdf-rs`): revolute, continuous, prismatic and fixed joints.
//!
//! The chain runs from `base_link` to `tip_link`; fixed joints are folded into the next joint's origin (or the
//! tip pose). A joint's `origin` is `Tr(xyz) · Rz(yaw) Ry(pitch) Rx(roll)`, its `axis` is in the joint frame.

use crate::{Joint, JointKind, ScrewError, SerialChain};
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

impl SerialChain {
    /// Load the chain from `base_link` to `tip_link` of a URDF document.
    ///
    /// # Errors
    /// [`ScrewError::UrdfParse`] for malformed XML, [`ScrewError::LinkNotFound`], [`ScrewError::NoPath`] when
    /// the tip does not descend from the base, [`ScrewError::NotATree`] for a link with two parents or a loop,
    /// [`ScrewError::UnsupportedJoint`] for floating/planar/spherical joints on the path,
    /// [`ScrewError::ZeroDirection`] for a zero axis, [`ScrewError::NonFinite`], [`ScrewError::EmptyChain`].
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
    /// assert!((arm.base_from_tip(&[0.0]).unwrap().translation.vector.x - 1.0).abs() < 1e-15);
    /// ```
    pub fn from_urdf_str(xml: &str, base_link: &str, tip_link: &str) -> Result<Self, ScrewError> {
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
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    JointKind::Revolute
                }
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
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
            joints.push(Joint::new(j.name.clone(), kind, origin, axis));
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
    /// // The seed-000 PUMA fixture of this repository (six revolute joints, tool0 at DH frame 6).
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
