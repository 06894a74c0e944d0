//! Linearisation of the spatial compliance family: its 6×6 stiffness at any configuration, the critical points
//! of Claim 2 (eq. 23) and the effective rotational stiffnesses (eq. 52–56).
//!
//! Perturbing `H_r ← H_r exp(ξ̂)` by a body twist `ξ = [δp_b; δθ_b]` (linear-first), the body wrench
//! `w_b = [f_b; m_b]` changes by `δw_b = K_b ξ` with, for `M = R_vᵀ R_r`,
//!
//! ```text
//! K_b = [ R_rᵀ K_t R_r    S(f_b)                 ]
//!       [ 0               tr(Λ_o M) I − (Λ_o M)ᵀ ]
//! ```
//!
//! `K_b` is not symmetric away from equilibrium (the wrench does work through the rotation of the body axes);
//! the Hessian of `U` along body exponential coordinates is its symmetric part. At the four critical points
//! (`f_b = 0`, `M = diag(±1, ±1, ±1)`) `K_b` is symmetric and block-diagonal: at `H_v`
//! `K_b = blockdiag(R_vᵀ K_t R_v, diag(λ2+λ3, λ3+λ1, λ1+λ2))` (eq. 52–53, linear-first), and in world axes
//! `blockdiag(K_t, R_v diag(λ2+λ3, λ3+λ1, λ1+λ2) R_vᵀ)` (eq. 54); at `H_1` the rotational block is
//! `diag(−λ2−λ3, λ1−λ3, λ1−λ2)` (eq. 56).

use super::compliance::pair_sums;
use super::frames::{check_pose, rotation_matrix};
use super::{ImpedanceError, SpatialCompliance};
use nalgebra::{Isometry3, Matrix3, Matrix6, Point3, Translation3, UnitQuaternion, Vector3};
use screw_core::{skew, Stiffness};

impl SpatialCompliance {
    /// The linearisation `K_b = ∂w_b/∂ξ` in body axes, linear-first, at `H_r` (see the module docs).
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite pose.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Rotation3, Vector3};
    /// use isocomp::impedance::SpatialCompliance;
    /// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::new(1.0, 2.0, 3.0), Vector3::new(3.0, 2.0, 1.0)).unwrap();
    /// let k = c.body_stiffness(&Isometry3::identity(), &Isometry3::identity()).unwrap();
    /// let diag: Vec<f64> = k.diagonal().iter().copied().collect();
    /// assert_eq!(diag, vec![1.0, 2.0, 3.0, 3.0, 4.0, 5.0]); // Γ_t, then λ2+λ3, λ3+λ1, λ1+λ2
    /// ```
    pub fn body_stiffness(
        &self,
        h_r: &Isometry3<f64>,
        h_v: &Isometry3<f64>,
    ) -> Result<Matrix6<f64>, ImpedanceError> {
        let w = self.body_wrench(h_r, h_v)?;
        let r_r = rotation_matrix(h_r);
        let a =
            Matrix3::from_diagonal(self.co_stiffnesses()) * rotation_matrix(h_v).transpose() * r_r;
        let mut k = Matrix6::zeros();
        k.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(r_r.transpose() * self.translational_stiffness() * r_r));
        k.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&w.linear));
        k.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * a.trace() - a.transpose()));
        Ok(k)
    }

    /// The Hessian of `U` in body exponential coordinates at `H_r`, `∂²U(H_r exp(ξ̂))/∂ξ²` at `ξ = 0`: the
    /// symmetric part of [`SpatialCompliance::body_stiffness`]. Its number of positive eigenvalues at a
    /// critical point is the Morse index of Claim 2.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite pose.
    pub fn hessian(
        &self,
        h_r: &Isometry3<f64>,
        h_v: &Isometry3<f64>,
    ) -> Result<Matrix6<f64>, ImpedanceError> {
        let k = self.body_stiffness(h_r, h_v)?;
        Ok((k + k.transpose()) * 0.5)
    }

    /// The linearisation in world axes about `p_r`: `Ad_R K_b Ad_Rᵀ` with `Ad_R = blockdiag(R_r, R_r)`, as a
    /// [`Stiffness`] referred to `p_r`. At `H_r = H_v` it is `blockdiag(K_t, R_v diag(λ2+λ3, λ3+λ1, λ1+λ2) R_vᵀ)`
    /// (eq. 54 in linear-first order).
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite pose.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Rotation3, Vector3};
    /// use isocomp::impedance::SpatialCompliance;
    /// let r_t = Rotation3::from_euler_angles(0.1, 0.2, 0.3);
    /// let c = SpatialCompliance::new(r_t, Vector3::new(1.0, 2.0, 3.0), Vector3::new(3.0, 2.0, 1.0)).unwrap();
    /// let h_v = Isometry3::new(Vector3::new(0.5, 0.0, 0.2), Vector3::new(0.3, -0.1, 0.2));
    /// let k = c.stiffness(&h_v, &h_v).unwrap();
    /// assert!((k.matrix.fixed_view::<3, 3>(0, 0) - c.translational_stiffness()).norm() < 1e-12);
    /// assert!(k.matrix.fixed_view::<3, 3>(0, 3).norm() < 1e-12);
    /// ```
    pub fn stiffness(
        &self,
        h_r: &Isometry3<f64>,
        h_v: &Isometry3<f64>,
    ) -> Result<Stiffness, ImpedanceError> {
        let kb = self.body_stiffness(h_r, h_v)?;
        let r = rotation_matrix(h_r);
        let mut ad = Matrix6::zeros();
        ad.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        ad.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        Ok(Stiffness::new(
            ad * kb * ad.transpose(),
            Point3::from(h_r.translation.vector),
        ))
    }

    /// The four critical points of `U` (eq. 22–23): `p = p_v` and `R_c ∈ {R_v, R_v E_1, R_v E_2, R_v E_3}`,
    /// `E_1 = diag(1, −1, −1)`, `E_2 = diag(−1, 1, −1)`, `E_3 = diag(−1, −1, 1)`. For distinct co-stiffnesses
    /// `λ1 > λ2 > λ3` their Morse indices (positive Hessian eigenvalues) are 6, 5, 4, 3.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite pose.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Rotation3, Vector3};
    /// use isocomp::impedance::SpatialCompliance;
    /// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(1.0), Vector3::new(3.0, 2.0, 1.0)).unwrap();
    /// let h_v = Isometry3::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.4, 0.5, 0.6));
    /// for h in c.critical_points(&h_v).unwrap() {
    ///     assert!(c.body_wrench(&h, &h_v).unwrap().to_vector().norm() < 1e-12);
    /// }
    /// ```
    pub fn critical_points(
        &self,
        h_v: &Isometry3<f64>,
    ) -> Result<[Isometry3<f64>; 4], ImpedanceError> {
        check_pose(h_v, "H_v")?;
        // The E_i are rotations by π about the body axes e_1, e_2, e_3.
        let flip = |axis: Vector3<f64>| {
            let e = UnitQuaternion::from_scaled_axis(axis * std::f64::consts::PI);
            h_v * Isometry3::from_parts(Translation3::identity(), e)
        };
        Ok([
            *h_v,
            flip(Vector3::x()),
            flip(Vector3::y()),
            flip(Vector3::z()),
        ])
    }

    /// The effective rotational stiffnesses about `e_1v, e_2v, e_3v` near `H_v`:
    /// `(λ2 + λ3, λ3 + λ1, λ1 + λ2)` [N·m/rad] (eq. 53).
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use isocomp::impedance::SpatialCompliance;
    /// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(1.0), Vector3::new(3.0, 2.0, 1.0)).unwrap();
    /// assert_eq!(c.effective_rotational_stiffnesses(), Vector3::new(3.0, 4.0, 5.0));
    /// ```
    pub fn effective_rotational_stiffnesses(&self) -> Vector3<f64> {
        pair_sums(self.co_stiffnesses())
    }

    /// The co-stiffnesses that give the effective rotational stiffnesses `k = (k1, k2, k3)` (the inverse of
    /// eq. 53): `λ_i = (k_j + k_k − k_i) / 2`.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`]; [`ImpedanceError::Negative`] if some `λ_i < 0`, i.e. `k` violates a
    /// triangle inequality `k_i ≤ k_j + k_k` (not every rotational stiffness is reachable by the family).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use isocomp::impedance::SpatialCompliance;
    /// let l = SpatialCompliance::co_stiffnesses_for(&Vector3::new(3.0, 4.0, 5.0)).unwrap();
    /// assert_eq!(l, Vector3::new(3.0, 2.0, 1.0));
    /// assert!(SpatialCompliance::co_stiffnesses_for(&Vector3::new(1.0, 1.0, 5.0)).is_err());
    /// ```
    pub fn co_stiffnesses_for(k: &Vector3<f64>) -> Result<Vector3<f64>, ImpedanceError> {
        super::frames::check_finite(k.iter(), "rotational stiffnesses")?;
        let l = Vector3::new(
            0.5 * (k.y + k.z - k.x),
            0.5 * (k.z + k.x - k.y),
            0.5 * (k.x + k.y - k.z),
        );
        for (index, &value) in l.iter().enumerate() {
            if value < 0.0 {
                return Err(ImpedanceError::Negative {
                    what: "lambda_o",
                    index,
                    value,
                });
            }
        }
        Ok(l)
    }
}
