//! Joint limits of a [`SerialChain`] and postures sampled inside them.
//!
//! ```text
//! limits      lower_i ≤ q_i ≤ upper_i   (radians or metres; ±∞ where a joint is unbounded)
//! sample      q_i = lower_i (1 − u) + upper_i u,   u ~ U[0, 1) from a seeded SplitMix64 stream
//! ```
//! A URDF `revolute`/`prismatic` joint takes its `<limit lower upper>`; `continuous` joints, DH chains and
//! joints built with [`crate::Joint::new`] are unbounded until given limits ([`SerialChain::with_limits`]).

use crate::{ScrewError, SerialChain};
use nalgebra::DMatrix;

/// The position range `lower ≤ q ≤ upper` of one joint (radians for revolute, metres for prismatic joints);
/// `lower = −∞` and/or `upper = +∞` where the joint is unbounded.
///
/// ```
/// use screw_core::JointLimits;
/// let elbow = JointLimits::new(-2.0, 2.5).unwrap();
/// assert!(elbow.contains(1.0) && !elbow.contains(3.0) && elbow.is_bounded());
/// assert!(!JointLimits::UNBOUNDED.is_bounded());
/// assert!(JointLimits::new(1.0, -1.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// The lowest position (`−∞` if unbounded below).
    pub lower: f64,
    /// The highest position (`+∞` if unbounded above).
    pub upper: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        Self::UNBOUNDED
    }
}

impl JointLimits {
    /// No limit: `(−∞, +∞)`.
    ///
    /// ```
    /// assert_eq!(screw_core::JointLimits::UNBOUNDED.upper, f64::INFINITY);
    /// ```
    pub const UNBOUNDED: Self = Self {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
    };

    /// The range `[lower, upper]`.
    ///
    /// # Errors
    /// [`ScrewError::InvalidLimits`] (joint name `""`) if a bound is NaN, `lower > upper`, `lower = +∞` or
    /// `upper = −∞`.
    ///
    /// ```
    /// use screw_core::{JointLimits, ScrewError};
    /// assert_eq!(JointLimits::new(0.0, f64::INFINITY).unwrap().lower, 0.0);
    /// assert!(matches!(JointLimits::new(f64::NAN, 1.0), Err(ScrewError::InvalidLimits { .. })));
    /// ```
    pub fn new(lower: f64, upper: f64) -> Result<Self, ScrewError> {
        let l = Self { lower, upper };
        l.check("")?;
        Ok(l)
    }

    /// `Ok` if the range is a valid, non-empty interval; the error names `joint`.
    pub(crate) fn check(&self, joint: &str) -> Result<(), ScrewError> {
        let ok = self.lower <= self.upper
            && self.lower < f64::INFINITY
            && self.upper > f64::NEG_INFINITY;
        if ok {
            Ok(())
        } else {
            Err(ScrewError::InvalidLimits {
                joint: joint.to_owned(),
                lower: self.lower,
                upper: self.upper,
            })
        }
    }

    /// `true` if both bounds are finite.
    ///
    /// ```
    /// assert!(screw_core::JointLimits::new(-1.0, 1.0).unwrap().is_bounded());
    /// ```
    pub fn is_bounded(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }

    /// `true` if `lower ≤ q ≤ upper`.
    ///
    /// ```
    /// assert!(screw_core::JointLimits::UNBOUNDED.contains(1e300));
    /// ```
    pub fn contains(&self, q: f64) -> bool {
        self.lower <= q && q <= self.upper
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny seeded generator, so a seed gives the same postures on every
/// platform without a dependency.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    fn next_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

impl SerialChain {
    /// The joint limits, base to tip (`±∞` where a joint is unbounded).
    ///
    /// ```
    /// use screw_core::{JointLimits, SerialChain};
    /// let arm = SerialChain::from_dh(&[0.0; 2], &[1.0; 2], &[0.0; 2]).unwrap();
    /// assert_eq!(arm.limits(), vec![JointLimits::UNBOUNDED; 2]); // DH chains start unbounded
    /// ```
    pub fn limits(&self) -> Vec<JointLimits> {
        self.joints().iter().map(|j| j.limits).collect()
    }

    /// A copy with joint `i` limited to `limits[i]` (e.g. a DH table with the data sheet's ranges).
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] unless `limits.len() == dof()`, [`ScrewError::InvalidLimits`] for
    /// an empty or NaN range.
    ///
    /// ```
    /// use screw_core::{JointLimits, SerialChain};
    /// let arm = SerialChain::from_dh(&[0.0; 2], &[1.0; 2], &[0.0; 2]).unwrap();
    /// let r = JointLimits::new(-1.0, 1.0).unwrap();
    /// let limited = arm.with_limits(&[r, JointLimits::UNBOUNDED]).unwrap();
    /// assert_eq!(limited.limits()[0], r);
    /// assert!(arm.with_limits(&[r]).is_err());
    /// ```
    pub fn with_limits(&self, limits: &[JointLimits]) -> Result<Self, ScrewError> {
        if limits.len() != self.dof() {
            return Err(ScrewError::DimensionMismatch {
                what: "limits",
                expected: self.dof(),
                found: limits.len(),
            });
        }
        let mut joints = self.joints().to_vec();
        for (j, l) in joints.iter_mut().zip(limits) {
            l.check(&j.name)?;
            j.limits = *l;
        }
        SerialChain::new(joints, *self.tip())
    }

    /// `n` postures drawn uniformly inside the joint limits, one per row (`n × dof`), reproducible from `seed`.
    ///
    /// # Errors
    /// [`ScrewError::UnboundedJoint`] naming the first joint with an infinite bound (give it a range with
    /// [`SerialChain::with_limits`]).
    ///
    /// ```
    /// use screw_core::{JointLimits, ScrewError, SerialChain};
    /// let arm = SerialChain::from_dh(&[0.0; 2], &[1.0; 2], &[0.0; 2]).unwrap();
    /// assert!(matches!(arm.sample_within_limits(4, 7), Err(ScrewError::UnboundedJoint { .. })));
    /// let r = JointLimits::new(-0.5, 0.5).unwrap();
    /// let q = arm.with_limits(&[r, r]).unwrap().sample_within_limits(100, 7).unwrap();
    /// assert_eq!(q.shape(), (100, 2));
    /// assert!(q.iter().all(|&x| r.contains(x)));
    /// ```
    pub fn sample_within_limits(&self, n: usize, seed: u64) -> Result<DMatrix<f64>, ScrewError> {
        let limits = self.limits();
        if let Some(j) = self.joints().iter().find(|j| !j.limits.is_bounded()) {
            return Err(ScrewError::UnboundedJoint {
                joint: j.name.clone(),
            });
        }
        let mut rng = SplitMix64(seed);
        let mut q = DMatrix::zeros(n, self.dof());
        for row in 0..n {
            for (col, l) in limits.iter().enumerate() {
                let u = rng.next_unit();
                // Convex combination: never overflows and stays inside [lower, upper].
                q[(row, col)] = (l.lower * (1.0 - u) + l.upper * u).clamp(l.lower, l.upper);
            }
        }
        Ok(q)
    }
}
