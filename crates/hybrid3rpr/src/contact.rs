//! Contact models (Module 5 Table 1): twists of freedom `T` and wrenches of constraint `W` of the workpiece
//! relative to the ground.
//!
//! ```text
//! contact frame  origin P (the contact point), x along the ground tangent, y along the normal into the workpiece
//! model                       T (contact frame)        W (contact frame)
//! frictionless point          ⟨x, φ⟩                  ⟨y⟩
//! point with friction         ⟨φ⟩                     ⟨y, x⟩
//! frictionless planar         ⟨x⟩                     ⟨y, φ⟩
//! anchored (§5.5.1)           ⟨⟩                      ⟨x, y, φ⟩
//! in ground coordinates       T = E T_c,  W = e W_c   (E, e of the contact frame, §5.4)
//! invariants                  Wᵀ T = 0 (reciprocity: no power),  dim T + dim W = 3
//! ```
//! Because `Wᵀ T = 0`, `span T ∩ span W = {0}` and `[T | W]` is an invertible basis of ℝ³: every increment splits
//! uniquely into a part in `T` and a part in `W`; the part of a wrench in `T` (or of a twist in `W`) is the
//! *uncontrollable* part of a request.

use crate::{HybridError, PlanarPose};
use nalgebra::{Matrix3, Vector2, Vector3};
use screw_core::planar::{PlanarTwist, PlanarWrench};

/// Relative tolerance for "lies in the space": the uncontrollable part of a requested increment may be at most
/// `SUBSPACE_TOL · |increment|`.
pub const SUBSPACE_TOL: f64 = 1e-9;

/// A contact model: bases of the twists of freedom `T` and wrenches of constraint `W`, in some frame's
/// coordinates (moments and displacements referred to that frame's origin).
///
/// ```
/// use hybrid3rpr::ContactModel;
/// use nalgebra::Vector2;
/// let c = ContactModel::frictionless_point(&Vector2::new(0.5, 0.0), 0.0);
/// assert_eq!((c.dim_t(), c.dim_w()), (2, 1));
/// assert!(c.reciprocity_residual() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// `[T | W]` in the model's coordinates: the first `dim_t` columns span `T`, the rest `W`.
    basis: Matrix3<f64>,
    /// `[T_c | W_c]` in the contact frame (Table 1's unit vectors for the built-in models).
    local: Matrix3<f64>,
    /// `[T_c | W_c]⁻¹`.
    local_inv: Matrix3<f64>,
    /// The contact frame relative to the model's coordinates: `T = E T_c`, `W = e W_c`.
    frame: PlanarPose,
    dim_t: usize,
}

impl ContactModel {
    /// A model from a contact-frame split basis `[T_c | W_c]` and the contact frame.
    fn from_local(
        local: Matrix3<f64>,
        dim_t: usize,
        frame: PlanarPose,
    ) -> Result<Self, HybridError> {
        let local_inv =
            crate::linalg::checked_inverse(&local, "contact basis [T | W]").map_err(|_| {
                HybridError::InvalidContact {
                    reason: "the bases of T and W are rank deficient",
                }
            })?;
        Ok(Self::assemble(local, local_inv, dim_t, frame))
    }

    fn assemble(
        local: Matrix3<f64>,
        local_inv: Matrix3<f64>,
        dim_t: usize,
        frame: PlanarPose,
    ) -> Self {
        let e_big = frame.displacement_frame_change();
        let e_small = frame.wrench_frame_change();
        let mut basis = Matrix3::zeros();
        for c in 0..3 {
            let col = if c < dim_t {
                e_big * local.column(c)
            } else {
                e_small * local.column(c)
            };
            basis.set_column(c, &col);
        }
        Self {
            basis,
            local,
            local_inv,
            frame,
            dim_t,
        }
    }

    fn table1(t_cols: &[Vector3<f64>], w_cols: &[Vector3<f64>], frame: &PlanarPose) -> Self {
        let mut local = Matrix3::zeros();
        for (i, v) in t_cols.iter().chain(w_cols.iter()).enumerate() {
            local.set_column(i, v);
        }
        // The Table 1 columns are a permutation of the unit vectors: the inverse is the transpose, exactly.
        Self::assemble(local, local.transpose(), t_cols.len(), *frame)
    }

    /// Frictionless point contact at `point` on a ground line of direction `tangent_angle` (normal at
    /// `tangent_angle + 90°`): `T = ⟨x, φ⟩`, `W = ⟨y⟩` in the contact frame (Table 1, §5.2).
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// use nalgebra::{Vector2, Vector3};
    /// let c = ContactModel::frictionless_point(&Vector2::new(2.0, 0.0), 0.0);
    /// // Ground coordinates: slide along x; rotate about P = (2, 0); vertical force through P.
    /// assert_eq!(c.twist(0), Vector3::new(1.0, 0.0, 0.0));
    /// assert!((c.twist(1) - Vector3::new(0.0, -2.0, 1.0)).norm() < 1e-15);
    /// assert!((c.wrench(0) - Vector3::new(0.0, 1.0, 2.0)).norm() < 1e-15);
    /// ```
    pub fn frictionless_point(point: &Vector2<f64>, tangent_angle: f64) -> Self {
        let frame = PlanarPose::new(point.x, point.y, tangent_angle);
        Self::table1(&[Vector3::x(), Vector3::z()], &[Vector3::y()], &frame)
    }

    /// Point contact with friction (no slip) at `point`: `T = ⟨φ⟩`, `W = ⟨y, x⟩` in the contact frame.
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// use nalgebra::Vector2;
    /// let c = ContactModel::point_with_friction(&Vector2::new(0.0, 1.0), 0.3);
    /// assert_eq!((c.dim_t(), c.dim_w()), (1, 2));
    /// assert!(c.reciprocity_residual() < 1e-15);
    /// ```
    pub fn point_with_friction(point: &Vector2<f64>, tangent_angle: f64) -> Self {
        let frame = PlanarPose::new(point.x, point.y, tangent_angle);
        Self::table1(&[Vector3::z()], &[Vector3::y(), Vector3::x()], &frame)
    }

    /// Frictionless planar (line) contact with reference point `point`: `T = ⟨x⟩`, `W = ⟨y, φ⟩` in the contact
    /// frame (a normal force through `P` and a couple).
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// use nalgebra::Vector2;
    /// let c = ContactModel::frictionless_planar(&Vector2::new(1.0, 0.0), 0.0);
    /// assert_eq!((c.dim_t(), c.dim_w()), (1, 2));
    /// ```
    pub fn frictionless_planar(point: &Vector2<f64>, tangent_angle: f64) -> Self {
        let frame = PlanarPose::new(point.x, point.y, tangent_angle);
        Self::table1(&[Vector3::x()], &[Vector3::y(), Vector3::z()], &frame)
    }

    /// The anchored workpiece (§5.5.1): `T = ⟨⟩`, `W = ℝ³` (complete restraint).
    ///
    /// ```
    /// let c = hybrid3rpr::ContactModel::anchored();
    /// assert_eq!((c.dim_t(), c.dim_w()), (0, 3));
    /// ```
    pub fn anchored() -> Self {
        Self::table1(
            &[],
            &[Vector3::x(), Vector3::y(), Vector3::z()],
            &PlanarPose::identity(),
        )
    }

    /// Complete freedom (Fig. 5.1b): `T = ℝ³`, `W = ⟨⟩`.
    ///
    /// ```
    /// let c = hybrid3rpr::ContactModel::free();
    /// assert_eq!((c.dim_t(), c.dim_w()), (3, 0));
    /// ```
    pub fn free() -> Self {
        Self::table1(
            &[Vector3::x(), Vector3::y(), Vector3::z()],
            &[],
            &PlanarPose::identity(),
        )
    }

    /// A custom model from a user's twists of freedom: `W` is the reciprocal complement (an orthonormal basis of
    /// `{w : wᵀ t = 0 ∀ t ∈ T}`).
    ///
    /// # Errors
    /// [`HybridError::NonFinite`], [`HybridError::DimensionMismatch`] for more than 3 twists,
    /// [`HybridError::InvalidContact`] if the twists are linearly dependent.
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// use nalgebra::Vector3;
    /// // A prismatic guide along the 45° direction.
    /// let c = ContactModel::from_twists(&[Vector3::new(1.0, 1.0, 0.0)]).unwrap();
    /// assert_eq!(c.dim_w(), 2);
    /// assert!(c.reciprocity_residual() < 1e-15);
    /// ```
    pub fn from_twists(twists: &[PlanarTwist]) -> Result<Self, HybridError> {
        if twists.len() > 3 {
            return Err(HybridError::DimensionMismatch {
                what: "twists of freedom",
                expected: 3,
                found: twists.len(),
            });
        }
        if !twists.iter().all(|t| t.iter().all(|v| v.is_finite())) {
            return Err(HybridError::NonFinite {
                what: "twists of freedom",
            });
        }
        let dependent = HybridError::InvalidContact {
            reason: "the twists of freedom are linearly dependent",
        };
        let mut basis = Matrix3::zeros();
        for (i, t) in twists.iter().enumerate() {
            basis.set_column(i, t);
        }
        match twists.len() {
            0 => basis = Matrix3::identity(),
            1 => {
                let t = twists[0];
                if t.norm() <= f64::MIN_POSITIVE {
                    return Err(dependent);
                }
                // The unit axis least aligned with t gives a well-conditioned first complement vector.
                let u = t.normalize();
                let axis = (0..3)
                    .min_by(|&a, &b| u[a].abs().total_cmp(&u[b].abs()))
                    .map(|a| {
                        let mut e = Vector3::zeros();
                        e[a] = 1.0;
                        e
                    })
                    .unwrap_or_else(Vector3::x);
                let w1 = u.cross(&axis).normalize();
                let w2 = u.cross(&w1).normalize();
                basis.set_column(1, &w1);
                basis.set_column(2, &w2);
            }
            2 => {
                let n = twists[0].cross(&twists[1]);
                if n.norm() <= 1e-12 * twists[0].norm() * twists[1].norm() || n.norm() == 0.0 {
                    return Err(dependent);
                }
                basis.set_column(2, &n.normalize());
            }
            _ => {}
        }
        Self::from_local(basis, twists.len(), PlanarPose::identity()).map_err(|_| dependent)
    }

    /// A custom model from both bases, checked: `dim T + dim W = 3`, both bases independent, and reciprocity
    /// `|w_iᵀ t_j| ≤ 1e-9 |w_i| |t_j|`.
    ///
    /// # Errors
    /// [`HybridError::NonFinite`], [`HybridError::DimensionMismatch`] if the dimensions do not add to 3,
    /// [`HybridError::InvalidContact`] for dependent or non-reciprocal bases.
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridError};
    /// use nalgebra::Vector3;
    /// let ok = ContactModel::from_bases(&[Vector3::x()], &[Vector3::y(), Vector3::z()]).unwrap();
    /// assert_eq!(ok.dim_t(), 1);
    /// let bad = ContactModel::from_bases(&[Vector3::x()], &[Vector3::new(1.0, 1.0, 0.0), Vector3::z()]);
    /// assert!(matches!(bad, Err(HybridError::InvalidContact { .. })));
    /// ```
    pub fn from_bases(
        twists: &[PlanarTwist],
        wrenches: &[PlanarWrench],
    ) -> Result<Self, HybridError> {
        if twists.len() + wrenches.len() != 3 {
            return Err(HybridError::DimensionMismatch {
                what: "dim T + dim W",
                expected: 3,
                found: twists.len() + wrenches.len(),
            });
        }
        if !twists
            .iter()
            .chain(wrenches.iter())
            .all(|t| t.iter().all(|v| v.is_finite()))
        {
            return Err(HybridError::NonFinite {
                what: "contact bases",
            });
        }
        for w in wrenches {
            for t in twists {
                if w.dot(t).abs() > 1e-9 * w.norm() * t.norm() {
                    return Err(HybridError::InvalidContact {
                        reason: "W and T are not reciprocal (Wᵀ T ≠ 0)",
                    });
                }
            }
        }
        let mut basis = Matrix3::zeros();
        for (i, v) in twists.iter().chain(wrenches.iter()).enumerate() {
            basis.set_column(i, v);
        }
        Self::from_local(basis, twists.len(), PlanarPose::identity())
    }

    /// The same model expressed in the parent of `frame`: `T → E T`, `W → e W` (Module 5 §5.4). Use it to place a
    /// model given in its contact frame at a contact point and normal.
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, PlanarPose};
    /// use nalgebra::Vector2;
    /// let local = ContactModel::frictionless_point(&Vector2::zeros(), 0.0);
    /// let placed = local.to_parent(&PlanarPose::new(2.0, 0.0, 0.0));
    /// let direct = ContactModel::frictionless_point(&Vector2::new(2.0, 0.0), 0.0);
    /// assert!((placed.twist(1) - direct.twist(1)).norm() < 1e-15);
    /// ```
    pub fn to_parent(&self, frame: &PlanarPose) -> Self {
        Self::assemble(
            self.local,
            self.local_inv,
            self.dim_t,
            frame.compose(&self.frame),
        )
    }

    /// The contact frame relative to the model's coordinates (identity for custom models): the frame in which
    /// [`ContactModel::split_wrench`] and [`ContactModel::split_twist`] measure orthogonality.
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, PlanarPose};
    /// let c = ContactModel::frictionless_point(&nalgebra::Vector2::new(1.0, 2.0), 0.5);
    /// assert_eq!(c.contact_frame(), PlanarPose::new(1.0, 2.0, 0.5));
    /// ```
    pub fn contact_frame(&self) -> PlanarPose {
        self.frame
    }

    /// `dim T`.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::ContactModel::anchored().dim_t(), 0);
    /// ```
    pub fn dim_t(&self) -> usize {
        self.dim_t
    }

    /// `dim W = 3 − dim T`.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::ContactModel::anchored().dim_w(), 3);
    /// ```
    pub fn dim_w(&self) -> usize {
        3 - self.dim_t
    }

    /// Twist-of-freedom basis vector `i < dim T` (zero for `i` out of range).
    ///
    /// ```
    /// let c = hybrid3rpr::ContactModel::free();
    /// assert_eq!(c.twist(2), nalgebra::Vector3::z());
    /// ```
    pub fn twist(&self, i: usize) -> PlanarTwist {
        if i < self.dim_t {
            self.basis.column(i).into_owned()
        } else {
            Vector3::zeros()
        }
    }

    /// Wrench-of-constraint basis vector `i < dim W` (zero for `i` out of range).
    ///
    /// ```
    /// let c = hybrid3rpr::ContactModel::anchored();
    /// assert_eq!(c.wrench(0), nalgebra::Vector3::x());
    /// ```
    pub fn wrench(&self, i: usize) -> PlanarWrench {
        if i < self.dim_w() {
            self.basis.column(self.dim_t + i).into_owned()
        } else {
            Vector3::zeros()
        }
    }

    /// The split basis `[T | W]` (first `dim T` columns: `T`).
    ///
    /// ```
    /// let c = hybrid3rpr::ContactModel::anchored();
    /// assert_eq!(*c.split_basis(), nalgebra::Matrix3::identity());
    /// ```
    pub fn split_basis(&self) -> &Matrix3<f64> {
        &self.basis
    }

    /// `max |w_iᵀ t_j| / (|w_i| |t_j|)`: zero for a reciprocal model.
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// let c = ContactModel::frictionless_planar(&nalgebra::Vector2::new(0.3, -0.2), 1.0);
    /// assert!(c.reciprocity_residual() < 1e-15);
    /// ```
    pub fn reciprocity_residual(&self) -> f64 {
        let mut worst = 0.0_f64;
        for i in 0..self.dim_w() {
            for j in 0..self.dim_t {
                let (w, t) = (self.wrench(i), self.twist(j));
                worst = worst.max(w.dot(&t).abs() / (w.norm() * t.norm()));
            }
        }
        worst
    }

    /// `W μ`: the wrench with coordinates `mu` (first `dim W` entries used).
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// use nalgebra::{Vector2, Vector3};
    /// let c = ContactModel::frictionless_point(&Vector2::new(2.0, 0.0), 0.0);
    /// assert!((c.wrench_from_coordinates(&Vector3::new(5.0, 0.0, 0.0)) - Vector3::new(0.0, 5.0, 10.0)).norm() < 1e-14);
    /// ```
    pub fn wrench_from_coordinates(&self, mu: &Vector3<f64>) -> PlanarWrench {
        let mut w = Vector3::zeros();
        for i in 0..self.dim_w() {
            w += self.wrench(i) * mu[i];
        }
        w
    }

    /// `T ε`: the twist with coordinates `eps` (first `dim T` entries used).
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// use nalgebra::{Vector2, Vector3};
    /// let c = ContactModel::frictionless_point(&Vector2::new(2.0, 0.0), 0.0);
    /// assert_eq!(c.twist_from_coordinates(&Vector3::new(1.0, 0.0, 0.0)), Vector3::x());
    /// ```
    pub fn twist_from_coordinates(&self, eps: &Vector3<f64>) -> PlanarTwist {
        let mut t = Vector3::zeros();
        for i in 0..self.dim_t {
            t += self.twist(i) * eps[i];
        }
        t
    }

    /// Split a wrench `w = W μ + u` with `u ∈ span T` the uncontrollable part. The split is orthogonal in the
    /// contact frame's coordinates (Table 1's frame: for a frictionless point, `u` is the tangential force and the
    /// moment about the contact point). Returns `(μ, u)`; `μ` has `dim W` meaningful entries, the rest zero.
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// use nalgebra::{Vector2, Vector3};
    /// let c = ContactModel::frictionless_point(&Vector2::new(1.0, 0.0), 0.0);
    /// // 5 N up through P = (1, 0), plus a tangential force of 2 N through P.
    /// let (mu, outside) = c.split_wrench(&Vector3::new(2.0, 5.0, 5.0));
    /// assert!((mu[0] - 5.0).abs() < 1e-15);
    /// assert!((outside - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-15); // not supportable without friction
    /// ```
    pub fn split_wrench(&self, w: &PlanarWrench) -> (Vector3<f64>, PlanarWrench) {
        // Contact-frame coordinates: w_c = e⁻¹ w = Eᵀ w.
        let w_c = self.frame.displacement_frame_change().transpose() * w;
        let c = self.local_inv * w_c;
        let mut mu = Vector3::zeros();
        let mut outside_c = Vector3::zeros();
        for i in 0..3 {
            if i < self.dim_t {
                outside_c += self.local.column(i) * c[i];
            } else {
                mu[i - self.dim_t] = c[i];
            }
        }
        (mu, self.frame.wrench_frame_change() * outside_c)
    }

    /// Split a twist `t = T ε + u` with `u ∈ span W` the part that would break the contact, orthogonal in the
    /// contact frame's coordinates (for a frictionless point, `u` is the motion of `P` along the normal). Returns
    /// `(ε, u)`.
    ///
    /// ```
    /// use hybrid3rpr::ContactModel;
    /// use nalgebra::{Vector2, Vector3};
    /// let c = ContactModel::frictionless_point(&Vector2::zeros(), 0.0);
    /// let (eps, outside) = c.split_twist(&Vector3::new(1.0, -0.5, 0.2));
    /// assert_eq!((eps[0], eps[1]), (1.0, 0.2));
    /// assert_eq!(outside, Vector3::new(0.0, -0.5, 0.0)); // pushing into the ground
    /// ```
    pub fn split_twist(&self, t: &PlanarTwist) -> (Vector3<f64>, PlanarTwist) {
        // Contact-frame coordinates: t_c = E⁻¹ t = eᵀ t.
        let t_c = self.frame.wrench_frame_change().transpose() * t;
        let c = self.local_inv * t_c;
        let mut eps = Vector3::zeros();
        let mut outside_c = Vector3::zeros();
        for i in 0..3 {
            if i < self.dim_t {
                eps[i] = c[i];
            } else {
                outside_c += self.local.column(i) * c[i];
            }
        }
        (eps, self.frame.displacement_frame_change() * outside_c)
    }
}
