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
