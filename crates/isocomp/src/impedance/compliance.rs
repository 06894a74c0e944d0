//! The spatial compliance family `C_{s,n}` of eq. 15–18.
//!
//! Spatial parameters `s = (R_t, H_v)`, non-spatial `n = (Γ_t, Λ_o)`, `K_t = R_t Γ_t R_tᵀ`, `Δp = p_r − p_v`:
//!
//! ```text
//! U(H_r)  = ½ Δpᵀ K_t Δp − tr(Λ_o R_vᵀ R_r) = ½ Δpᵀ K_t Δp − Σ λ_io e_irᵀ e_iv          (eq. 18)
//! body wrench, linear-first [f_b; m_b]:  f_b = R_rᵀ K_t Δp,   m̃_b = Λ_o R_vᵀ R_r − R_rᵀ R_v Λ_o   (eq. 16, 17)
//! world axes, about p_r:                 f   = K_t Δp,         m   = −Σ λ_io e_ir × e_iv
//! ```
//!
//! The wrench is the differential `dU` (eq. 15): the generalised force the *robot* must supply to hold the
//! configuration; the virtual spring pushes the end-effector with its negative. Claim 1: moving `H_r`, `H_v`
//! and `R_t` by one rigid motion leaves the body wrench unchanged.

use super::frames::{check_finite, check_pose, rotation_matrix, vee_of_difference};
use super::ImpedanceError;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Vector3};
use screw_core::Wrench;

/// A member of the spatial compliance family, minus the virtual frame `H_v` (passed per call because it moves).
///
/// Invariants (checked by [`SpatialCompliance::new`]): `γ_it > 0`, `λ_io ≥ 0` with at least two positive,
/// so that `K_t` and the stiffness at `H_v` are positive definite. Distinct `λ`'s (the rest of Claim 2) are
/// checked separately by [`SpatialCompliance::check_morse`], because equal co-stiffnesses are a legitimate
/// (rotationally symmetric) choice whose only cost is a continuum of saddle points.
///
/// ```
/// use nalgebra::{Isometry3, Rotation3, Vector3};
/// use isocomp::impedance::SpatialCompliance;
/// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::new(1000.0, 1000.0, 500.0), Vector3::new(3.0, 2.0, 1.0))?;
/// let h_v = Isometry3::identity();
/// let h_r = Isometry3::translation(0.01, 0.0, 0.0);
/// let w = c.body_wrench(&h_r, &h_v)?;
/// assert!((w.linear.x - 10.0).abs() < 1e-12);          // f_b = R_rᵀ K_t Δp
/// assert!((c.potential(&h_r, &h_v)? - (0.05 - 6.0)).abs() < 1e-12); // ½·1000·0.01² − Σλ
/// # Ok::<(), isocomp::impedance::ImpedanceError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialCompliance {
    r_t: Rotation3<f64>,
    gamma_t: Vector3<f64>,
    lambda_o: Vector3<f64>,
    k_t: Matrix3<f64>,
}

/// Check `γ > 0` componentwise (finite).
pub(crate) fn check_positive(v: &Vector3<f64>, what: &'static str) -> Result<(), ImpedanceError> {
    check_finite(v.iter(), what)?;
    for (index, &value) in v.iter().enumerate() {
        if value <= 0.0 {
            return Err(ImpedanceError::NonPositive { what, index, value });
        }
    }
    Ok(())
}

/// Check `λ ≥ 0` componentwise with at least two strictly positive (finite).
pub(crate) fn check_co_coefficients(
    v: &Vector3<f64>,
    what: &'static str,
) -> Result<(), ImpedanceError> {
    check_finite(v.iter(), what)?;
    for (index, &value) in v.iter().enumerate() {
        if value < 0.0 {
            return Err(ImpedanceError::Negative { what, index, value });
        }
    }
    let positive = v.iter().filter(|&&x| x > 0.0).count();
    if positive < 2 {
        return Err(ImpedanceError::TooFewPositive { what, positive });
    }
    Ok(())
}

/// `(λ2 + λ3, λ3 + λ1, λ1 + λ2)`, i.e. the diagonal of `tr(Λ) I − Λ` (eq. 53).
pub(crate) fn pair_sums(l: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(l.y + l.z, l.z + l.x, l.x + l.y)
}

impl SpatialCompliance {
    /// A spatial compliance with principal translational directions `R_t` (columns `e_it`), translational
    /// stiffnesses `Γ_t = diag(gamma_t)` [N/m] and orientational co-stiffnesses `Λ_o = diag(lambda_o)` [N·m].
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`]; [`ImpedanceError::NonPositive`] for `γ_it ≤ 0`;
    /// [`ImpedanceError::Negative`] for `λ_io < 0`; [`ImpedanceError::TooFewPositive`] if fewer than two
    /// `λ_io` are positive (then an effective rotational stiffness `λ_j + λ_k` would vanish).
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use isocomp::impedance::{ImpedanceError, SpatialCompliance};
    /// let err = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(1.0), Vector3::new(1.0, 0.0, 0.0));
    /// assert_eq!(err.unwrap_err(), ImpedanceError::TooFewPositive { what: "lambda_o", positive: 1 });
    /// ```
    pub fn new(
        r_t: Rotation3<f64>,
        gamma_t: Vector3<f64>,
        lambda_o: Vector3<f64>,
    ) -> Result<Self, ImpedanceError> {
        check_finite(r_t.matrix().iter(), "R_t")?;
        check_positive(&gamma_t, "gamma_t")?;
        check_co_coefficients(&lambda_o, "lambda_o")?;
        let r = r_t.matrix();
        let k_t = r * Matrix3::from_diagonal(&gamma_t) * r.transpose();
        Ok(Self {
            r_t,
            gamma_t,
            lambda_o,
            k_t,
        })
    }

    /// The remaining condition of Claim 2: the co-stiffnesses are distinct, so `U` is a Morse function with
    /// exactly the four critical points of eq. 23.
    ///
    /// # Errors
    /// [`ImpedanceError::RepeatedCoStiffness`] naming the first equal pair (relative tolerance `1e-12`).
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use isocomp::impedance::{ImpedanceError, SpatialCompliance};
    /// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(1.0), Vector3::new(2.0, 2.0, 1.0)).unwrap();
    /// assert_eq!(c.check_morse(), Err(ImpedanceError::RepeatedCoStiffness { i: 0, j: 1, value: 2.0 }));
    /// ```
    pub fn check_morse(&self) -> Result<(), ImpedanceError> {
        let l = &self.lambda_o;
        let scale = l.amax();
        for (i, j) in [(0, 1), (1, 2), (0, 2)] {
            if (l[i] - l[j]).abs() <= 1e-12 * scale {
                return Err(ImpedanceError::RepeatedCoStiffness { i, j, value: l[i] });
            }
        }
        Ok(())
    }

    /// `R_t`, the principal directions of translational stiffness (a spatial parameter).
    pub fn principal_directions(&self) -> &Rotation3<f64> {
        &self.r_t
    }

    /// `(γ_1t, γ_2t, γ_3t)`, the translational stiffnesses along the columns of `R_t`.
    pub fn translational_stiffnesses(&self) -> &Vector3<f64> {
        &self.gamma_t
    }

    /// `(λ_1o, λ_2o, λ_3o)`, the orientational co-stiffnesses.
    pub fn co_stiffnesses(&self) -> &Vector3<f64> {
        &self.lambda_o
    }

    /// `K_t = R_t Γ_t R_tᵀ` (world axes).
    pub fn translational_stiffness(&self) -> &Matrix3<f64> {
        &self.k_t
    }

    /// The same non-spatial parameters with new principal directions `R_t` (e.g. `R_t = R_h`, the hole frame).
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use isocomp::impedance::SpatialCompliance;
    /// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::new(1.0, 2.0, 3.0), Vector3::new(3.0, 2.0, 1.0)).unwrap();
    /// let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3);
    /// assert_eq!(*c.with_principal_directions(r).principal_directions(), r);
    /// ```
    pub fn with_principal_directions(&self, r_t: Rotation3<f64>) -> Self {
        let r = r_t.matrix();
        Self {
            r_t,
            k_t: r * Matrix3::from_diagonal(&self.gamma_t) * r.transpose(),
            ..*self
        }
    }

    /// The action of a rigid motion `σ` on the spatial parameter `R_t` (`R_t ↦ R_σ R_t`); `H_v ↦ H_σ H_v` is
    /// applied by the caller. Claim 1: the body wrench is invariant under this joint action.
    pub fn moved_by(&self, sigma: &Isometry3<f64>) -> Self {
        self.with_principal_directions(sigma.rotation.to_rotation_matrix() * self.r_t)
    }

    /// The potential energy `U(H_r) = ½ Δpᵀ K_t Δp − tr(Λ_o R_vᵀ R_r)` (eq. 18), in joules.
    ///
    /// Its minimum `−(λ1 + λ2 + λ3)` is attained at `H_r = H_v` (Claim 2).
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite pose.
    pub fn potential(
        &self,
        h_r: &Isometry3<f64>,
        h_v: &Isometry3<f64>,
    ) -> Result<f64, ImpedanceError> {
        check_pose(h_r, "H_r")?;
        check_pose(h_v, "H_v")?;
        let dp = h_r.translation.vector - h_v.translation.vector;
        let rel = rotation_matrix(h_v).transpose() * rotation_matrix(h_r);
        let orient = self.lambda_o.x * rel[(0, 0)]
            + self.lambda_o.y * rel[(1, 1)]
            + self.lambda_o.z * rel[(2, 2)];
        let u = 0.5 * dp.dot(&(self.k_t * dp)) - orient;
        // Finite poses far apart overflow |Δp|² K_t: refuse rather than return inf or NaN.
        if !u.is_finite() {
            return Err(ImpedanceError::NonFinite {
                what: "potential (overflow)",
            });
        }
        Ok(u)
    }

    /// The body wrench `[f_b; m_b]` of eq. 17: components in the end-effector axes `R_r`, about the frame
    /// origin `p_r` (reference point `Point3::origin()` in body coordinates).
    ///
    /// `f_b = R_rᵀ K_t (p_r − p_v)`, `m̃_b = Λ_o R_vᵀ R_r − R_rᵀ R_v Λ_o`. It equals `dU` along body twists:
    /// `U(H_r exp(ε ξ)) = U(H_r) + ε w_b·ξ + O(ε²)`.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite pose.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Rotation3, Vector3};
    /// use isocomp::impedance::SpatialCompliance;
    /// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(100.0), Vector3::new(3.0, 2.0, 1.0)).unwrap();
    /// // Rotated by a small angle θ about e_3v: restoring moment ≈ (λ1 + λ2) θ about e_3.
    /// let h_r = Isometry3::new(Vector3::zeros(), Vector3::z() * 1e-4);
    /// let w = c.body_wrench(&h_r, &Isometry3::identity()).unwrap();
    /// assert!((w.angular.z - 5.0e-4).abs() < 1e-9);
    /// ```
    pub fn body_wrench(
        &self,
        h_r: &Isometry3<f64>,
        h_v: &Isometry3<f64>,
    ) -> Result<Wrench, ImpedanceError> {
        check_pose(h_r, "H_r")?;
        check_pose(h_v, "H_v")?;
        let r_r = rotation_matrix(h_r);
        let dp = h_r.translation.vector - h_v.translation.vector;
        let f_b = r_r.transpose() * (self.k_t * dp);
        let a = Matrix3::from_diagonal(&self.lambda_o) * rotation_matrix(h_v).transpose() * r_r;
        finite_wrench(Wrench::new(f_b, vee_of_difference(&a), Point3::origin()))
    }

    /// The same wrench in world axes about `p_r` (reference point `p_r`): `[K_t Δp; −Σ λ_io e_ir × e_iv]`,
    /// i.e. `blockdiag(R_r, R_r)` times the body wrench. `τ_comp = Jᵀ w` for the geometric Jacobian at `p_r`.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite pose.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Rotation3, Vector3};
    /// use isocomp::impedance::SpatialCompliance;
    /// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(100.0), Vector3::new(3.0, 2.0, 1.0)).unwrap();
    /// let h_r = Isometry3::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.3, -0.2, 0.5));
    /// let h_v = Isometry3::new(Vector3::new(0.0, 0.1, 0.0), Vector3::new(-0.1, 0.4, 0.0));
    /// let w = c.wrench(&h_r, &h_v).unwrap();
    /// let b = c.body_wrench(&h_r, &h_v).unwrap();
    /// assert!((w.angular - h_r.rotation * b.angular).norm() < 1e-12);
    /// assert_eq!(w.point, nalgebra::Point3::new(0.1, 0.2, 0.3));
    /// ```
    pub fn wrench(
        &self,
        h_r: &Isometry3<f64>,
        h_v: &Isometry3<f64>,
    ) -> Result<Wrench, ImpedanceError> {
        check_pose(h_r, "H_r")?;
        check_pose(h_v, "H_v")?;
        finite_wrench(self.wrench_unchecked(
            &rotation_matrix(h_r),
            &h_r.translation.vector,
            &rotation_matrix(h_v),
            &h_v.translation.vector,
        ))
    }

    /// World-axes wrench `[K_t (p_r − p_v); −Σ λ_io e_ir × e_iv]` from the already-extracted `R_r`, `p_r`,
    /// `R_v`, `p_v` (inputs known finite): the hot-path kernel.
    #[inline(always)]
    pub(crate) fn wrench_unchecked(
        &self,
        r_r: &Matrix3<f64>,
        p_r: &Vector3<f64>,
        r_v: &Matrix3<f64>,
        p_v: &Vector3<f64>,
    ) -> Wrench {
        let f = self.k_t * (p_r - p_v);
        let mut m = Vector3::zeros();
        for i in 0..3 {
            m -= self.lambda_o[i] * r_r.column(i).cross(&r_v.column(i));
        }
        Wrench::new(f, m, Point3::from(*p_r))
    }
}

/// `w`, or [`ImpedanceError::NonFinite`] when finite inputs overflowed (`K_t Δp` for poses near `f64::MAX`).
fn finite_wrench(w: Wrench) -> Result<Wrench, ImpedanceError> {
    if w.is_finite() {
        Ok(w)
    } else {
        Err(ImpedanceError::NonFinite {
            what: "wrench (overflow)",
        })
    }
}
