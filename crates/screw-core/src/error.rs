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
    /// A numeric attribute of a URDF joint is malformed: a wrong number of values, a token that is not a
    /// number, or NaN/inf. (`urdf-rs` alone would drop bad tokens silently: `xyz="1 x 2 3"` would read as
    /// `[1, 2, 3]`.)
    #[error("URDF joint `{joint}`: {attribute}=\"{value}\": {problem}")]
    UrdfNumber {
        /// The joint name.
        joint: String,
        /// The element and attribute, e.g. `origin xyz`, `axis xyz`, `limit lower`.
        attribute: &'static str,
        /// The attribute as written.
        value: String,
        /// What is wrong with it.
        problem: NumberProblem,
    },
    /// A joint on the chain mimics another (`<mimic>`): its coordinate is not free, and the serial-chain model
    /// has one free coordinate per joint, so the chain is refused rather than given an extra free joint.
    #[error("URDF joint `{joint}` mimics `{mimics}`: mimic joints on the chain are not supported")]
    MimicJoint {
        /// The dependent joint.
        joint: String,
        /// The joint it follows.
        mimics: String,
    },
    /// A joint range is NaN or empty (`lower > upper`, `lower = +∞` or `upper = −∞`).
    #[error("joint `{joint}`: invalid limits [{lower}, {upper}]")]
    InvalidLimits {
        /// The joint name (`""` for a range not yet attached to a joint).
        joint: String,
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
    /// Postures cannot be sampled uniformly for a joint with an infinite bound.
    #[error("joint `{joint}` is unbounded: give it a finite range (with_limits) before sampling")]
    UnboundedJoint {
        /// The joint name.
        joint: String,
    },
}

/// What is wrong with a numeric URDF attribute ([`ScrewError::UrdfNumber`]).
///
/// ```
/// use screw_core::{NumberProblem, ScrewError, SerialChain};
/// let xml = r#"<robot name="r"><link name="a"/><link name="b"/>
///   <joint name="j" type="continuous"><parent link="a"/><child link="b"/><origin xyz="1 x 2 3"/></joint></robot>"#;
/// let err = SerialChain::from_urdf_str(xml, "a", "b").unwrap_err();
/// assert!(matches!(err, ScrewError::UrdfNumber { problem: NumberProblem::NotANumber { .. }, .. }));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum NumberProblem {
    /// The attribute holds the wrong number of values.
    Count {
        /// How many values the attribute takes.
        expected: usize,
        /// How many were written.
        found: usize,
    },
    /// A token does not parse as a number.
    NotANumber {
        /// The offending token.
        token: String,
    },
    /// A value is NaN or infinite (or overflows `f64`, like `1e400`).
    NonFinite {
        /// The offending token.
        token: String,
    },
}

impl core::fmt::Display for NumberProblem {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            NumberProblem::Count { expected, found } => {
                write!(f, "expected {expected} number(s), found {found}")
            }
            NumberProblem::NotANumber { token } => write!(f, "`{token}` is not a number"),
            NumberProblem::NonFinite { token } => write!(f, "`{token}` is not finite"),
        }
    }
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
            SerialChain::from_urdf_str(
                &urdf("revolute").replace("</joint>", "<axis xyz=\"0 0\"/></joint>"),
                "a",
                "b",
            )
            .unwrap_err(),
            SerialChain::from_urdf_str(
                &urdf("revolute").replace("</joint>", "<mimic joint=\"k\"/></joint>"),
                "a",
                "b",
            )
            .unwrap_err(),
            arm.with_limits(&[crate::JointLimits {
                lower: 1.0,
                upper: 0.0,
            }])
            .unwrap_err(),
            arm.sample_within_limits(1, 0).unwrap_err(),
        ];
        let mut seen = [false; 13];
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
                ScrewError::UrdfNumber { .. } => 9,
                ScrewError::MimicJoint { .. } => 10,
                ScrewError::InvalidLimits { .. } => 11,
                ScrewError::UnboundedJoint { .. } => 12,
            };
            seen[i] = true;
            assert!(!e.to_string().is_empty());
        }
        assert!(seen.iter().all(|&s| s), "{errors:?}");
    }
}
