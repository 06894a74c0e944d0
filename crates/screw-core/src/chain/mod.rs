//! Serial kinematic chains: construction from DH tables, forward kinematics and geometric Jacobians.
//!
//! ```text
//! base_from_tip(q) = Π_i ( origin_i · motion_i(q_i + offset_i) ) · tip
//! motion_i = rotation about axis_i (revolute) or translation along axis_i (prismatic)
//! Jacobian at point P, base axes, linear-first:
//!   revolute  column i = [ z_i × (P − o_i) ; z_i ]      prismatic  column i = [ z_i ; 0 ]
//! ```
//! where `z_i` is joint `i`'s axis and `o_i` its origin in base coordinates, so that `[δp_P; δθ] = J δq`.

mod dh;
mod frames;
mod kinematics;

pub use dh::DhOptions;
pub use frames::LaneFrame;

use crate::ScrewError;
use frames::Canonical;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

/// How a joint moves.
///
/// ```
/// use screw_core::{JointKind, SerialChain};
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// assert_eq!(arm.joints()[0].kind, JointKind::Revolute);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation about the joint axis (URDF `revolute` and `continuous`); `q` in radians.
    Revolute,
    /// Translation along the joint axis; `q` in metres.
    Prismatic,
}

/// One moving joint of a [`SerialChain`].
///
/// ```
/// use nalgebra::{Isometry3, Vector3, Unit};
/// use screw_core::{Joint, JointKind};
/// let j = Joint::new("shoulder", JointKind::Revolute, Isometry3::identity(), Unit::new_normalize(Vector3::z()));
/// assert_eq!(j.offset, 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// A name (the URDF joint name, or `joint{i}` for DH chains).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The pose of the joint frame in the previous joint's moving frame (the base for the first), at `q = 0`.
    pub origin: Isometry3<f64>,
    /// The joint axis, in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Added to the joint coordinate before the motion is applied (`θ_i = q_i + offset_i`).
    pub offset: f64,
    /// The position range of `q` ([`crate::JointLimits::UNBOUNDED`] unless given).
    pub limits: crate::JointLimits,
}

impl Joint {
    /// A joint with zero offset, moving about / along `axis` (joint-frame coordinates) after `origin`.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Vector3};
    /// use screw_core::{Joint, JointKind};
    /// let slide = Joint::new("slide", JointKind::Prismatic, Isometry3::translation(0.0, 0.0, 0.5), Vector3::x_axis());
    /// assert_eq!((slide.name.as_str(), slide.kind), ("slide", JointKind::Prismatic));
    /// ```
    pub fn new(
        name: impl Into<String>,
        kind: JointKind,
        origin: Isometry3<f64>,
        axis: Unit<Vector3<f64>>,
    ) -> Self {
        Self {
            name: name.into(),
            kind,
            origin,
            axis,
            offset: 0.0,
            limits: crate::JointLimits::UNBOUNDED,
        }
    }

    /// The joint's own motion for coordinate `q` (offset included).
    fn motion(&self, q: f64) -> Isometry3<f64> {
        let s = q + self.offset;
        match self.kind {
            JointKind::Revolute => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, s),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * s),
                UnitQuaternion::identity(),
            ),
        }
    }
}

/// An immutable serial chain of revolute/prismatic joints from a base frame to a tip frame.
///
/// ```
/// use screw_core::SerialChain;
/// // A planar 2R arm of unit links in the base xy plane.
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
/// let tip = arm.base_from_tip(&[std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
/// assert!((tip.translation.vector - nalgebra::Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
/// ```
#[derive(Clone, PartialEq)]
pub struct SerialChain {
    joints: Vec<Joint>,
    /// Pose of the tip frame in the last joint's moving frame.
    tip: Isometry3<f64>,
    /// The same chain in the form the hot paths evaluate (derived from `joints` and `tip`).
    canonical: Canonical,
}

impl core::fmt::Debug for SerialChain {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        // The canonical form is derived data: leave it out.
        f.debug_struct("SerialChain")
            .field("joints", &self.joints)
            .field("tip", &self.tip)
            .finish()
    }
}

/// `pose` with a finite translation and a unit rotation quaternion (re-normalised if it is not unit to
/// rounding, as after `new_unchecked`).
fn checked_pose(pose: &Isometry3<f64>, what: &'static str) -> Result<Isometry3<f64>, ScrewError> {
    if !pose
        .translation
        .vector
        .iter()
        .chain(pose.rotation.coords.iter())
        .all(|x| x.is_finite())
    {
        return Err(ScrewError::NonFinite { what });
    }
    let q = pose.rotation.into_inner();
    let n = q.norm();
    if (n - 1.0).abs() <= 4.0 * f64::EPSILON {
        return Ok(*pose);
    }
    if n == 0.0 || !n.is_finite() {
        return Err(ScrewError::ZeroDirection { what });
    }
    Ok(Isometry3::from_parts(
        pose.translation,
        UnitQuaternion::new_unchecked(q / n),
    ))
}

pub(crate) fn check_finite(values: &[f64], what: &'static str) -> Result<(), ScrewError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ScrewError::NonFinite { what })
    }
}

/// Finite inputs can still overflow (lengths near `f64::MAX`): refuse an infinite result instead of returning it.
fn check_finite_pose(t: Isometry3<f64>, what: &'static str) -> Result<Isometry3<f64>, ScrewError> {
    if t.translation
        .vector
        .iter()
        .chain(t.rotation.coords.iter())
        .all(|x| x.is_finite())
    {
        Ok(t)
    } else {
        Err(ScrewError::NonFinite { what })
    }
}

pub(crate) fn check_len(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), ScrewError> {
    if expected == found {
        Ok(())
    } else {
        Err(ScrewError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

impl SerialChain {
    /// Build a chain from joints and the tip pose in the last joint frame.
    ///
    /// Joint axes and pose rotations built with `new_unchecked` are re-normalised here, so that every later
    /// computation can rely on unit axes and unit quaternions.
    ///
    /// # Errors
    /// [`ScrewError::EmptyChain`] for no joints; [`ScrewError::NonFinite`] for non-finite poses, axes or offsets;
    /// [`ScrewError::ZeroDirection`] for a zero joint axis or a zero rotation quaternion;
    /// [`ScrewError::InvalidLimits`] for an empty or NaN joint range.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Vector3};
    /// use screw_core::{Joint, JointKind, ScrewError, SerialChain};
    /// let shoulder = Joint::new("shoulder", JointKind::Revolute, Isometry3::identity(), Vector3::z_axis());
    /// let arm = SerialChain::new(vec![shoulder], Isometry3::translation(1.0, 0.0, 0.0)).unwrap();
    /// assert_eq!(arm.dof(), 1);
    /// assert_eq!(SerialChain::new(vec![], Isometry3::identity()), Err(ScrewError::EmptyChain));
    /// ```
    pub fn new(mut joints: Vec<Joint>, tip: Isometry3<f64>) -> Result<Self, ScrewError> {
        if joints.is_empty() {
            return Err(ScrewError::EmptyChain);
        }
        for j in &mut joints {
            j.origin = checked_pose(&j.origin, "joint origin")?;
            if !j.offset.is_finite() {
                return Err(ScrewError::NonFinite {
                    what: "joint offset",
                });
            }
            if !j.axis.iter().all(|x| x.is_finite()) {
                return Err(ScrewError::NonFinite { what: "joint axis" });
            }
            j.limits.check(&j.name)?;
            if (j.axis.norm() - 1.0).abs() > 4.0 * f64::EPSILON {
                let (axis, _) = crate::screw::unit_and_norm(&j.axis.into_inner())
                    .ok_or(ScrewError::ZeroDirection { what: "joint axis" })?;
                j.axis = axis;
            }
        }
        let tip = checked_pose(&tip, "tip pose")?;
        Ok(Self::from_checked_parts(joints, tip))
    }

    /// Assemble a chain from validated joints and tip, deriving the canonical form.
    fn from_checked_parts(joints: Vec<Joint>, tip: Isometry3<f64>) -> Self {
        let canonical = Canonical::new(&joints, &tip);
        Self {
            joints,
            tip,
            canonical,
        }
    }

    /// The number of moving joints `n`.
    ///
    /// ```
    /// let arm = screw_core::SerialChain::from_dh(&[0.0; 3], &[1.0; 3], &[0.0; 3]).unwrap();
    /// assert_eq!(arm.dof(), 3);
    /// ```
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints, base to tip.
    ///
    /// ```
    /// let arm = screw_core::SerialChain::from_dh(&[0.0; 2], &[1.0; 2], &[0.0; 2]).unwrap();
    /// assert_eq!(arm.joints()[1].name, "joint2");
    /// ```
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The tip pose in the last joint's moving frame.
    ///
    /// ```
    /// // Standard DH: the last row's Tz(d) Tx(a) Rx(α) is the tip pose.
    /// let arm = screw_core::SerialChain::from_dh(&[0.3], &[0.5], &[0.0]).unwrap();
    /// assert_eq!(arm.tip().translation.vector, nalgebra::Vector3::new(0.5, 0.0, 0.3));
    /// ```
    pub fn tip(&self) -> &Isometry3<f64> {
        &self.tip
    }

    /// A copy with the tip frame moved by `tip_from_tool` (e.g. a tool offset).
    ///
    /// ```
    /// use nalgebra::Isometry3;
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap().with_tool(Isometry3::translation(0.5, 0.0, 0.0));
    /// assert!((arm.base_from_tip(&[0.0]).unwrap().translation.vector.x - 1.5).abs() < 1e-15);
    /// ```
    pub fn with_tool(&self, tip_from_tool: Isometry3<f64>) -> Self {
        Self::from_checked_parts(self.joints.clone(), self.tip * tip_from_tool)
    }

    /// [`SerialChain::with_tool`], checking the tool pose first.
    ///
    /// # Errors
    /// [`ScrewError::NonFinite`] for a non-finite tool pose, [`ScrewError::ZeroDirection`] for a zero quaternion.
    ///
    /// ```
    /// use nalgebra::Isometry3;
    /// use screw_core::{ScrewError, SerialChain};
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    /// assert!(arm.try_with_tool(Isometry3::translation(0.1, 0.0, 0.0)).is_ok());
    /// assert_eq!(
    ///     arm.try_with_tool(Isometry3::translation(f64::NAN, 0.0, 0.0)),
    ///     Err(ScrewError::NonFinite { what: "tool pose" })
    /// );
    /// ```
    pub fn try_with_tool(&self, tip_from_tool: Isometry3<f64>) -> Result<Self, ScrewError> {
        let tool = checked_pose(&tip_from_tool, "tool pose")?;
        let moved = self.with_tool(tool);
        // The composed tip pose can overflow even when both factors are finite.
        check_finite_pose(moved.tip, "tool pose")?;
        Ok(moved)
    }
}
