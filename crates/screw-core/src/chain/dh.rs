//! Chains from Denavit–Hartenberg tables, standard and modified (Craig).

use super::{check_finite, check_len, Joint, JointKind, SerialChain};
use crate::ScrewError;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Options of the DH builders beyond `(d, a, α)`.
///
/// ```
/// use screw_core::{DhOptions, JointKind, SerialChain};
/// let opts = DhOptions { joint_kinds: Some(vec![JointKind::Prismatic]), ..Default::default() };
/// let slider = SerialChain::from_dh_with(&[0.0], &[0.0], &[0.0], &opts).unwrap();
/// let tip = slider.base_from_tip(&[0.25]).unwrap();
/// assert!((tip.translation.vector.z - 0.25).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DhOptions {
    /// `θ` offsets (revolute: added to `q`; prismatic: the constant `θ`), radians. Default zeros.
    pub offset: Option<Vec<f64>>,
    /// Joint kinds. Default all revolute. For a prismatic joint `d` is added to `q`.
    pub joint_kinds: Option<Vec<JointKind>>,
    /// Modified (Craig) DH instead of standard DH.
    pub modified: bool,
}

impl SerialChain {
    /// Standard DH (Verotti et al. 2016 Table 2), all revolute: `A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`, `θ_i = q_i`.
    /// Lengths in metres, angles in radians. The tip frame is frame `n`.
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] if the three slices differ in length; see [`SerialChain::new`].
    ///
    /// ```
    /// use screw_core::SerialChain;
    /// let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    /// let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    /// let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    /// let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
    /// assert_eq!(puma.dof(), 6);
    /// ```
    pub fn from_dh(d: &[f64], a: &[f64], alpha: &[f64]) -> Result<Self, ScrewError> {
        Self::from_dh_with(d, a, alpha, &DhOptions::default())
    }

    /// DH chain with offsets, joint kinds and the standard/modified choice of [`DhOptions`].
    ///
    /// Standard: `A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`. Modified (Craig), row `i` holding
    /// `(α_{i−1}, a_{i−1}, d_i, θ_i)`: `A_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)`.
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] for slices of different lengths, [`ScrewError::NonFinite`],
    /// [`ScrewError::EmptyChain`].
    ///
    /// ```
    /// use screw_core::{DhOptions, SerialChain};
    /// // The same planar 2R arm in standard and in modified DH (modified rows hold (α_{i−1}, a_{i−1}, d_i)).
    /// let standard = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    /// let opts = DhOptions { modified: true, ..Default::default() };
    /// let modified = SerialChain::from_dh_with(&[0.0, 0.0], &[0.0, 1.0], &[0.0, 0.0], &opts)
    ///     .unwrap()
    ///     .with_tool(nalgebra::Isometry3::translation(1.0, 0.0, 0.0));
    /// let q = [0.4, -1.1];
    /// let (a, b) = (standard.base_from_tip(&q).unwrap(), modified.base_from_tip(&q).unwrap());
    /// assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
    /// ```
    pub fn from_dh_with(
        d: &[f64],
        a: &[f64],
        alpha: &[f64],
        opts: &DhOptions,
    ) -> Result<Self, ScrewError> {
        let n = d.len();
        check_len("a", n, a.len())?;
        check_len("alpha", n, alpha.len())?;
        let zeros = vec![0.0; n];
        let offset = opts.offset.as_deref().unwrap_or(&zeros);
        check_len("offset", n, offset.len())?;
        let revolute = vec![JointKind::Revolute; n];
        let kinds = opts.joint_kinds.as_deref().unwrap_or(&revolute);
        check_len("joint_types", n, kinds.len())?;
        for (v, what) in [(d, "d"), (a, "a"), (alpha, "alpha"), (offset, "offset")] {
            check_finite(v, what)?;
        }
        let mut joints = Vec::with_capacity(n);
        // `carry` is the fixed transform between the previous joint's motion and this joint's motion.
        let mut carry = Isometry3::identity();
        for i in 0..n {
            let (origin, joint_offset, post) = if opts.modified {
                let pre = carry * rot_x(alpha[i]) * trans(a[i], 0.0, 0.0);
                match kinds[i] {
                    JointKind::Revolute => (pre, offset[i], trans(0.0, 0.0, d[i])),
                    JointKind::Prismatic => (pre * rot_z(offset[i]), d[i], Isometry3::identity()),
                }
            } else {
                let post_fixed = trans(a[i], 0.0, 0.0) * rot_x(alpha[i]);
                match kinds[i] {
                    // Rz(θ) and Tz(d) commute, so Tz(d) moves after the joint motion.
                    JointKind::Revolute => (carry, offset[i], trans(0.0, 0.0, d[i]) * post_fixed),
                    JointKind::Prismatic => (carry * rot_z(offset[i]), d[i], post_fixed),
                }
            };
            let mut joint = Joint::new(
                format!("joint{}", i + 1),
                kinds[i],
                origin,
                Vector3::z_axis(),
            );
            joint.offset = joint_offset;
            joints.push(joint);
            carry = post;
        }
        Self::new(joints, carry)
    }
}

/// `Rz(θ) Tz(d) Tx(a) Rx(α)` pieces used by the DH builders.
fn rot_z(t: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t),
    )
}
fn rot_x(t: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), t),
    )
}
fn trans(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}
