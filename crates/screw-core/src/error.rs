//! The error type of `screw-core`.

use thiserror::Error;

/// Everything that can go wrong in `screw-core`.
///
/// Every fallible public function returns `Result<_, ScrewError>`; none panics on user input.
///
/// ```
/// use screw_core::{SerialChain, ScrewError};
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// let err = arm.base_from_tip(&[0.0, 1.0]).unwrap_err();
/// assert_eq!(err, ScrewError::DimensionMismatch { what: "q", expected: 1, found: 2 });
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ScrewError {
    /// An input had the wrong length.
    #[error("{what}: expected length {expected}, found {found}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// An input contained NaN or an infinity.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A direction that must be non-zero (a joint axis, a line direction) was zero.
    #[error("{what} has zero length")]
    ZeroDirection {
        /// Which input.
        what: &'static str,
    },
    /// A chain must have at least one joint.
    #[error("a serial chain needs at least one moving joint")]
    EmptyChain,
    /// The URDF text could not be parsed.
    #[error("URDF parse error: {message}")]
    UrdfParse {
        /// The parser's message.
        message: String,
    },
    /// A link named as base or tip is not in the URDF.
    #[error("URDF link `{name}` not found")]
    LinkNotFound {
        /// The missing link.
        name: String,
    },
    /// The tip link is not a descendant of the base link.
    #[error("no kinematic path from `{base}` to `{tip}`")]
    NoPath {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A link has two parent joints, or the joint graph has a loop.
    #[error("URDF joint graph is not a tree at link `{link}`")]
    NotATree {
        /// The link where the problem was found.
        link: String,
    },
    /// A joint type the serial-chain model does not support (floating, planar, spherical).
    #[error("URDF joint `{name}` has unsupported type `{kind}`")]
    UnsupportedJoint {
        /// The joint name.
        name: String,
        /// Its type as written.
        kind: String,
    },
}

#[cfg(test)]
mod tests {
    use super::ScrewError;
    use crate::{Line, SerialChain, Wrench};
    use nalgebra::{Point3, Vector3};

    fn urdf(joint_type: &str) -> String {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
               <joint name="j" type="{joint_type}"><parent link="a"/><child link="b"/></joint></robot>"#
        )
    }

    /// Every variant is produced by some public call. The match below has no wildcard arm, so adding a variant
    /// without a way to trigger it here does not compile.
    #[test]
    fn every_variant_is_reachable_from_the_public_api() {
        let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
        let two_parents = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="revolute"><parent link="a"/><child link="c"/></joint>
            <joint name="j2" type="revolute"><parent link="b"/><child link="c"/></joint></robot>"#;
        let errors = [
            arm.base_from_tip(&[]).unwrap_err(),
            Wrench::new(Vector3::x() * f64::NAN, Vector3::zeros(), Point3::origin())
                .screw()
                .unwrap_err(),
            Line::try_new(Vector3::zeros(), Point3::origin()).unwrap_err(),
            SerialChain::from_dh(&[], &[], &[]).unwrap_err(),
            SerialChain::from_urdf_str("<robot", "a", "b").unwrap_err(),
            SerialChain::from_urdf_str(&urdf("revolute"), "a", "zz").unwrap_err(),
            SerialChain::from_urdf_str(&urdf("revolute"), "b", "a").unwrap_err(),
            SerialChain::from_urdf_str(two_parents, "a", "c").unwrap_err(),
            SerialChain::from_urdf_str(&urdf("floating"), "a", "b").unwrap_err(),
        ];
        let mut seen = [false; 9];
        for e in &errors {
            let i = match e {
                ScrewError::DimensionMismatch { .. } => 0,
                ScrewError::NonFinite { .. } => 1,
                ScrewError::ZeroDirection { .. } => 2,
                ScrewError::EmptyChain => 3,
                ScrewError::UrdfParse { .. } => 4,
                ScrewError::LinkNotFound { .. } => 5,
                ScrewError::NoPath { .. } => 6,
                ScrewError::NotATree { .. } => 7,
                ScrewError::UnsupportedJoint { .. } => 8,
            };
            seen[i] = true;
            assert!(!e.to_string().is_empty());
        }
        assert!(seen.iter().all(|&s| s), "{errors:?}");
    }
}
