//! The hybrid force/position step (Module 5 §5.5, Table 2), allocation-free on fixed-size matrices.
//!
//! ```text
//! δD_G = δD_F + δD_E                (5.12)   wrist-base displacement relative to ground
//! δD_F = −K⁻¹ δŵ_a                  (5.11)   base relative to workpiece: changes the ground reaction by δŵ_a
//! δŵ_a = W μ,   δD_E = T ε                   force in W, motion in T (Table 1)
//! δD_G = −K⁻¹ δŵ_a + δD_E           (5.13)   and δψ = J⁻¹ δD_G (5.14, see Arm3R::joint_increments)
//! decomposition  δD_G = A [ε; μ],  A = [T | −K⁻¹ W]   unique iff A is invertible
//! ```
//! `A` is invertible iff `K` is and the restriction `Tᵀ K T` is: if `T ε = K⁻¹ W μ` then `Tᵀ K T ε = Tᵀ W μ = 0`.
//! `K` is the wrist rigidity in the same coordinates as `T` and `W` (e.g. ground coordinates:
//! [`crate::PlanarPose::stiffness_to_parent`] of the wrist-base rigidity).

use crate::linalg::Solver3;
use crate::{ContactModel, HybridError, SINGULAR_COND, SUBSPACE_TOL};
use nalgebra::{Matrix3, Vector3};
use screw_core::planar::{PlanarTwist, PlanarWrench};

/// What to do with a requested increment that is not in the contact's space (`δŵ_a ∉ W` or `δD_E ∉ T`).
///
/// ```
/// assert_ne!(hybrid3rpr::OutsidePolicy::Reject, hybrid3rpr::OutsidePolicy::Project);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutsidePolicy {
    /// Return [`HybridError::OutsideSubspace`] if the uncontrollable part exceeds [`SUBSPACE_TOL`].
    Reject,
    /// Drop the uncontrollable part (the split of [`ContactModel::split_wrench`] / [`ContactModel::split_twist`])
    /// and report it in the [`HybridStep`].
    Project,
}

/// The result of one hybrid step: the displacements of Table 2 and what was dropped.
///
/// ```
/// use hybrid3rpr::{ContactModel, HybridController};
/// use nalgebra::{Matrix3, Vector2, Vector3};
/// let c = ContactModel::frictionless_point(&Vector2::zeros(), 0.0);
/// let step = HybridController::new(&Matrix3::identity(), &c).unwrap()
///     .step_coordinates(&[2.0], &[0.1, 0.0]).unwrap();
/// assert_eq!(step.delta_d_g, step.delta_d_f + step.delta_d_e);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridStep {
    /// `δD_G`: the wrist-base displacement relative to ground to command.
    pub delta_d_g: PlanarTwist,
    /// `δD_F = −K⁻¹ δŵ_a`: the force-correcting part.
    pub delta_d_f: PlanarTwist,
    /// `δD_E = T ε`: the position-correcting part.
    pub delta_d_e: PlanarTwist,
    /// `δŵ_a = W μ`: the force variation (of the ground on the workpiece) this step produces, to first order.
    pub delta_w_a: PlanarWrench,
    /// The part of the requested force variation outside `W` that was dropped (zero unless projected).
    pub uncontrollable_force: PlanarWrench,
    /// The part of the requested motion outside `T` that was dropped (zero unless projected).
    pub uncontrollable_motion: PlanarTwist,
}

/// The unique split of a wrist-base displacement `δD_G` into force and position corrections.
///
/// ```
/// use hybrid3rpr::{ContactModel, HybridController};
/// use nalgebra::{Matrix3, Vector2, Vector3};
/// let ctl = HybridController::new(&Matrix3::identity(), &ContactModel::frictionless_point(&Vector2::zeros(), 0.0)).unwrap();
/// let d = ctl.decompose(&Vector3::new(0.1, 0.2, 0.3)).unwrap();
/// assert!((d.delta_d_f + d.delta_d_e - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decomposition {
    /// `ε` (first `dim T` entries; the rest zero).
    pub eps: Vector3<f64>,
    /// `μ` (first `dim W` entries; the rest zero).
    pub mu: Vector3<f64>,
    /// `δD_F = −K⁻¹ W μ`.
    pub delta_d_f: PlanarTwist,
    /// `δD_E = T ε`.
    pub delta_d_e: PlanarTwist,
    /// `δŵ_a = W μ`.
    pub delta_w_a: PlanarWrench,
}

/// The hybrid controller for one rigidity `K` and one contact model: precomputes `K⁻¹` and `A⁻¹`.
///
/// Construction and steps are allocation-free (3×3 fixed-size algebra); build one per control tick.
///
/// ```
/// use hybrid3rpr::{ContactModel, HybridController, OutsidePolicy};
/// use nalgebra::{Matrix3, Vector2, Vector3};
/// let k = Matrix3::new(3000.0, 100.0, 20.0, 80.0, 4000.0, -30.0, 10.0, -25.0, 60.0);
/// let contact = ContactModel::frictionless_point(&Vector2::new(0.5, 0.0), 0.0);
/// let ctl = HybridController::new(&k, &contact).unwrap();
/// // Press 2 N harder and slide 1 mm: δŵ_a = [0, 2, 1] (2 N up through P = (0.5, 0)), δD_E = [1e-3, 0, 0].
/// let step = ctl.step(&Vector3::new(0.0, 2.0, 1.0), &Vector3::new(1e-3, 0.0, 0.0), OutsidePolicy::Reject).unwrap();
/// assert!((-k * step.delta_d_f - Vector3::new(0.0, 2.0, 1.0)).norm() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridController {
    /// Solves `K x = b` (closed-form inverse with one refinement step).
    k_solver: Solver3,
    /// `A = [T | −K⁻¹ W]`.
    a: Matrix3<f64>,
    /// `1/|a_j|`: `A diag(a_scale)` has unit columns.
    a_scale: Vector3<f64>,
    contact: ContactModel,
}

impl HybridController {
    /// Precompute the step for rigidity `k` (same coordinates as the contact model).
    ///
    /// # Errors
    /// [`HybridError::NonFinite`]; [`HybridError::Singular`] with `what = "rigidity K"` if `K` is singular, or
    /// `what = "decomposition [T | −K⁻¹W]"` if the restricted rigidity `Tᵀ K T` is singular (the decomposition of
    /// §5.5.2 is then not unique).
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController, HybridError};
    /// let err = HybridController::new(&nalgebra::Matrix3::zeros(), &ContactModel::anchored()).unwrap_err();
    /// assert!(matches!(err, HybridError::Singular { what: "rigidity K", .. }));
    /// ```
    pub fn new(k: &Matrix3<f64>, contact: &ContactModel) -> Result<Self, HybridError> {
        let k_solver = Solver3::new(k, "rigidity K")?;
        let mut a = *contact.split_basis();
        for c in contact.dim_t()..3 {
            let col = -k_solver.solve(&contact.split_basis().column(c).into_owned());
            a.set_column(c, &col);
        }
        // Column scales differ (twists vs compliant displacements per newton): equilibrate before the
        // condition test so that it measures geometry, not units.
        let mut scale = Vector3::zeros();
        for c in 0..3 {
            scale[c] = 1.0 / a.column(c).norm().max(f64::MIN_POSITIVE);
        }
        // Uniqueness test without inverting A (the inverse is needed only by `decompose`): with unit columns
        // |det| ≤ 1, and the 2-norm condition number is within a factor 3√3 of 1/|det|.
        let det = (a.determinant() * scale.x * scale.y * scale.z).abs();
        // NaN (non-finite columns) must also fail, hence the explicit NaN test.
        if det.is_nan() || det * SINGULAR_COND <= 1.0 {
            return Err(HybridError::Singular {
                what: "decomposition [T | −K⁻¹W]",
                cond: 1.0 / det,
            });
        }
        Ok(Self {
            k_solver,
            a,
            a_scale: scale,
            contact: *contact,
        })
    }

    /// `(A diag(s), (A diag(s))⁻¹)` with `s` the column equilibration, or `None` if not invertible.
    fn scaled_a_inverse(&self) -> Option<(Matrix3<f64>, Matrix3<f64>)> {
        let scaled = self.a * Matrix3::from_diagonal(&self.a_scale);
        crate::linalg::inverse(&scaled).map(|inv| (scaled, inv))
    }

    /// The contact model.
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController};
    /// let ctl = HybridController::new(&nalgebra::Matrix3::identity(), &ContactModel::anchored()).unwrap();
    /// assert_eq!(ctl.contact().dim_w(), 3);
    /// ```
    pub fn contact(&self) -> &ContactModel {
        &self.contact
    }

    /// The rigidity `K`.
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController};
    /// let ctl = HybridController::new(&nalgebra::Matrix3::identity(), &ContactModel::anchored()).unwrap();
    /// assert_eq!(*ctl.rigidity(), nalgebra::Matrix3::identity());
    /// ```
    pub fn rigidity(&self) -> &Matrix3<f64> {
        self.k_solver.matrix()
    }

    /// `A = [T | −K⁻¹ W]`, mapping `[ε; μ]` to `δD_G`.
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController};
    /// let ctl = HybridController::new(&(nalgebra::Matrix3::identity() * 2.0), &ContactModel::anchored()).unwrap();
    /// assert_eq!(*ctl.composition_matrix(), -nalgebra::Matrix3::identity() * 0.5);
    /// ```
    pub fn composition_matrix(&self) -> &Matrix3<f64> {
        &self.a
    }

    /// The 1-norm condition number of the column-equilibrated `A = [T | −K⁻¹ W]`: how well the decomposition
    /// of §5.5.2 is determined (relative round-off in [`HybridController::decompose`] is about `cond · ε_mach`).
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController};
    /// let ctl = HybridController::new(&nalgebra::Matrix3::identity(), &ContactModel::anchored()).unwrap();
    /// assert_eq!(ctl.decomposition_cond(), 1.0);
    /// ```
    pub fn decomposition_cond(&self) -> f64 {
        match self.scaled_a_inverse() {
            Some((a, inv)) => crate::linalg::norm1(&a) * crate::linalg::norm1(&inv),
            None => f64::INFINITY,
        }
    }

    /// The 1-norm condition number of `K` (as given, units and reference point included): the relative
    /// round-off of `K⁻¹ δŵ_a` is about `cond · ε_mach`.
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController};
    /// let k = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 2.0, 4.0));
    /// let ctl = HybridController::new(&k, &ContactModel::anchored()).unwrap();
    /// assert_eq!(ctl.rigidity_cond(), 4.0);
    /// ```
    pub fn rigidity_cond(&self) -> f64 {
        self.k_solver.cond()
    }

    fn compose(&self, eps: &Vector3<f64>, mu: &Vector3<f64>) -> Result<HybridStep, HybridError> {
        compose(&self.k_solver, &self.contact, eps, mu)
    }

    /// The step for coordinates `μ` (length `dim W`) and `ε` (length `dim T`): always admissible.
    ///
    /// # Errors
    /// [`HybridError::DimensionMismatch`]; [`HybridError::NonFinite`] for non-finite input or a step that
    /// overflows (`what = "hybrid step (overflow)"`).
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController};
    /// let ctl = HybridController::new(&nalgebra::Matrix3::identity(), &ContactModel::anchored()).unwrap();
    /// assert!(ctl.step_coordinates(&[1.0, 0.0, 0.0], &[]).is_ok());
    /// assert!(ctl.step_coordinates(&[1.0], &[]).is_err());
    /// ```
    pub fn step_coordinates(&self, mu: &[f64], eps: &[f64]) -> Result<HybridStep, HybridError> {
        let (e, m) = coordinates(&self.contact, mu, eps)?;
        self.compose(&e, &m)
    }

    /// The step `δD_G = −K⁻¹ δŵ_a + δD_E` (eq. 5.13) for a force variation `δŵ_a` (of the ground on the
    /// workpiece) and a workpiece motion `δD_E`, after checking `δŵ_a ∈ W` and `δD_E ∈ T` (§5.5.3).
    ///
    /// # Errors
    /// [`HybridError::NonFinite`] (also for a step that overflows); with [`OutsidePolicy::Reject`],
    /// [`HybridError::OutsideSubspace`] if the part
    /// outside the space exceeds [`SUBSPACE_TOL`] relative to the request.
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController, HybridError, OutsidePolicy};
    /// use nalgebra::{Matrix3, Vector2, Vector3};
    /// let ctl = HybridController::new(&Matrix3::identity(), &ContactModel::frictionless_point(&Vector2::zeros(), 0.0)).unwrap();
    /// // A tangential force cannot be controlled under a frictionless contact.
    /// let err = ctl.step(&Vector3::new(1.0, 2.0, 0.0), &Vector3::zeros(), OutsidePolicy::Reject).unwrap_err();
    /// assert!(matches!(err, HybridError::OutsideSubspace { what: "force variation δŵ_a", .. }));
    /// let step = ctl.step(&Vector3::new(1.0, 2.0, 0.0), &Vector3::zeros(), OutsidePolicy::Project).unwrap();
    /// assert_eq!(step.uncontrollable_force, Vector3::new(1.0, 0.0, 0.0));
    /// assert_eq!(step.delta_w_a, Vector3::new(0.0, 2.0, 0.0));
    /// ```
    pub fn step(
        &self,
        delta_w_a: &PlanarWrench,
        delta_d_e: &PlanarTwist,
        policy: OutsidePolicy,
    ) -> Result<HybridStep, HybridError> {
        if !delta_w_a
            .iter()
            .chain(delta_d_e.iter())
            .all(|v| v.is_finite())
        {
            return Err(HybridError::NonFinite {
                what: "hybrid step request",
            });
        }
        let (mu, out_w) = self.contact.split_wrench(delta_w_a);
        let (eps, out_t) = self.contact.split_twist(delta_d_e);
        if policy == OutsidePolicy::Reject {
            let rw = out_w.norm() / delta_w_a.norm().max(f64::MIN_POSITIVE);
            if out_w.norm() > SUBSPACE_TOL * delta_w_a.norm() {
                return Err(HybridError::OutsideSubspace {
                    what: "force variation δŵ_a",
                    residual: rw,
                });
            }
            let rt = out_t.norm() / delta_d_e.norm().max(f64::MIN_POSITIVE);
            if out_t.norm() > SUBSPACE_TOL * delta_d_e.norm() {
                return Err(HybridError::OutsideSubspace {
                    what: "position change δD_E",
                    residual: rt,
                });
            }
        }
        // The projections of a finite request near f64::MAX can overflow (found by fuzzing): refuse them too.
        if !out_w.iter().chain(out_t.iter()).all(|v| v.is_finite()) {
            return Err(HybridError::NonFinite {
                what: "hybrid step (overflow)",
            });
        }
        let mut step = self.compose(&eps, &mu)?;
        step.uncontrollable_force = out_w;
        step.uncontrollable_motion = out_t;
        Ok(step)
    }

    /// The unique decomposition of a wrist-base displacement: `[ε; μ] = A⁻¹ δD_G` (§5.5.2).
    ///
    /// # Errors
    /// [`HybridError::NonFinite`]; [`HybridError::Singular`] only if `A` lost invertibility to round-off after
    /// passing the construction test (not expected).
    ///
    /// ```
    /// use hybrid3rpr::{ContactModel, HybridController};
    /// use nalgebra::{Matrix3, Vector2};
    /// let ctl = HybridController::new(&Matrix3::identity(), &ContactModel::frictionless_point(&Vector2::zeros(), 0.0)).unwrap();
    /// let step = ctl.step_coordinates(&[3.0], &[0.1, -0.2]).unwrap();
    /// let d = ctl.decompose(&step.delta_d_g).unwrap();
    /// assert!((d.mu[0] - 3.0).abs() < 1e-12 && (d.eps[0] - 0.1).abs() < 1e-12 && (d.eps[1] + 0.2).abs() < 1e-12);
    /// ```
    pub fn decompose(&self, delta_d_g: &PlanarTwist) -> Result<Decomposition, HybridError> {
        if !delta_d_g.iter().all(|v| v.is_finite()) {
            return Err(HybridError::NonFinite { what: "δD_G" });
        }
        let (_, inv) = self.scaled_a_inverse().ok_or(HybridError::Singular {
            what: "decomposition [T | −K⁻¹W]",
            cond: f64::INFINITY,
        })?;
        let c = Matrix3::from_diagonal(&self.a_scale) * (inv * delta_d_g);
        let nt = self.contact.dim_t();
        let mut eps = Vector3::zeros();
        let mut mu = Vector3::zeros();
        for i in 0..3 {
            if i < nt {
                eps[i] = c[i];
            } else {
                mu[i - nt] = c[i];
            }
        }
        let s = self.compose(&eps, &mu)?;
        Ok(Decomposition {
            eps,
            mu,
            delta_d_f: s.delta_d_f,
            delta_d_e: s.delta_d_e,
            delta_w_a: s.delta_w_a,
        })
    }
}

/// `μ`, `ε` slices checked against the contact's dimensions and padded into 3-vectors `(ε, μ)`.
fn coordinates(
    contact: &ContactModel,
    mu: &[f64],
    eps: &[f64],
) -> Result<(Vector3<f64>, Vector3<f64>), HybridError> {
    if mu.len() != contact.dim_w() {
        return Err(HybridError::DimensionMismatch {
            what: "mu",
            expected: contact.dim_w(),
            found: mu.len(),
        });
    }
    if eps.len() != contact.dim_t() {
        return Err(HybridError::DimensionMismatch {
            what: "eps",
            expected: contact.dim_t(),
            found: eps.len(),
        });
    }
    if !mu.iter().chain(eps.iter()).all(|v| v.is_finite()) {
        return Err(HybridError::NonFinite {
            what: "hybrid step coordinates",
        });
    }
    let mut m = Vector3::zeros();
    let mut e = Vector3::zeros();
    m.as_mut_slice()[..mu.len()].copy_from_slice(mu);
    e.as_mut_slice()[..eps.len()].copy_from_slice(eps);
    Ok((e, m))
}

/// Table 2 for given coordinates: `δŵ_a = W μ`, `δD_E = T ε`, `δD_F = −K⁻¹ δŵ_a`, `δD_G = δD_F + δD_E`.
fn compose(
    k: &Solver3,
    contact: &ContactModel,
    eps: &Vector3<f64>,
    mu: &Vector3<f64>,
) -> Result<HybridStep, HybridError> {
    let delta_w_a = contact.wrench_from_coordinates(mu);
    let delta_d_e = contact.twist_from_coordinates(eps);
    let delta_d_f = -k.solve(&delta_w_a);
    let delta_d_g = delta_d_f + delta_d_e;
    // Finite requests near f64::MAX can overflow W μ or K⁻¹ δŵ_a: a typed error, never an Ok with NaN.
    if !(delta_d_g.sum() + delta_w_a.sum()).is_finite() {
        return Err(HybridError::NonFinite {
            what: "hybrid step (overflow)",
        });
    }
    Ok(HybridStep {
        delta_d_g,
        delta_d_f,
        delta_d_e,
        delta_w_a,
        uncontrollable_force: Vector3::zeros(),
        uncontrollable_motion: Vector3::zeros(),
    })
}

/// One hybrid step without building a [`HybridController`] (the per-tick hot path): `δD_G = −K⁻¹ W μ + T ε`
/// (eq. 5.13) for coordinates `μ` (length `dim W`) and `ε` (length `dim T`). It skips the uniqueness test of the
/// decomposition, which the step itself does not need; use [`HybridController`] to decompose.
///
/// # Errors
/// [`HybridError::DimensionMismatch`], [`HybridError::NonFinite`] (input or overflow), [`HybridError::Singular`]
/// for a singular `K`.
///
/// ```
/// use hybrid3rpr::{control::hybrid_step, ContactModel, HybridController};
/// use nalgebra::{Matrix3, Vector2};
/// let k = Matrix3::new(3000.0, 100.0, 20.0, 80.0, 4000.0, -30.0, 10.0, -25.0, 60.0);
/// let c = ContactModel::frictionless_point(&Vector2::new(0.5, 0.0), 0.0);
/// let fast = hybrid_step(&k, &c, &[2.0], &[1e-3, 0.0]).unwrap();
/// let full = HybridController::new(&k, &c).unwrap().step_coordinates(&[2.0], &[1e-3, 0.0]).unwrap();
/// assert_eq!(fast, full);
/// ```
pub fn hybrid_step(
    k: &Matrix3<f64>,
    contact: &ContactModel,
    mu: &[f64],
    eps: &[f64],
) -> Result<HybridStep, HybridError> {
    let (e, m) = coordinates(contact, mu, eps)?;
    compose(&Solver3::new(k, "rigidity K")?, contact, &e, &m)
}
