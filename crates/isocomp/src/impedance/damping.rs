//! The spatial damping family `D_{ŝ,n̂}` of eq. 24–29 and its power (eq. 28).
//!
//! Spatial parameters `ŝ = (R̂_t, (H, Ḣ)_v)`, non-spatial `n̂ = (Γ̂_t, Λ̂_o)`, `B_t = R̂_t Γ̂_t R̂_tᵀ`. With body
//! velocities `(v, ω)` (eq. 24), `Δṗ = R_r v_r − R_v v_v`, `Δω = ω_r − ω_v`:
//!
//! ```text
//! body wrench, linear-first:  f_b = R_rᵀ B_t Δṗ,   m̃'_o = Δω̃ Λ̂_o + Λ̂_o Δω̃   ⇔   m'_o = (tr(Λ̂_o) I − Λ̂_o) Δω  (eq. 26, 27)
//! power:                      P = Δṗᵀ B_t ṗ_r − ½ tr(m̃'_o ω̃_r)                                           (eq. 28)
//! D' (eq. 29), independent of the virtual velocity:  f_b = R_rᵀ B_t R_r v_r,   m_b = (tr(Λ̂_o) I − Λ̂_o) ω_r
//! ```
//!
//! As for compliance, the wrench is the force the robot supplies (`P ≥ 0` is dissipated). Claim 3: moving
//! `H_r`, `H_v`, `R̂_t` by one rigid motion (body velocities unchanged, eq. 11) leaves the body wrench unchanged.
//! Claim 4: with `Ḣ_v = 0`, `P > 0` for every non-zero end-effector velocity.

use super::compliance::{check_co_coefficients, check_positive, pair_sums};
use super::frames::{check_finite, rotation_matrix, MovingFrame};
use super::ImpedanceError;
use nalgebra::{Matrix3, Point3, Rotation3, Vector3};
use screw_core::{skew, Wrench};

/// A member of the spatial damping family, minus the virtual frame and velocity (passed per call).
///
/// Invariants (checked by [`SpatialDamping::new`], the hypotheses of Claim 4): `γ̂_it > 0`, `λ̂_io ≥ 0` with at
/// least two positive.
///
/// ```
/// use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
/// use screw_core::Twist;
/// use isocomp::impedance::{MovingFrame, SpatialDamping};
/// let d = SpatialDamping::new(Rotation3::identity(), Vector3::repeat(50.0), Vector3::new(1.0, 1.0, 0.0))?;
/// let r = MovingFrame::new(Isometry3::identity(), Twist::new(Vector3::x(), Vector3::z(), Point3::origin()));
/// let v = MovingFrame::at_rest(Isometry3::identity());
/// let w = d.body_wrench(&r, &v)?;
/// assert_eq!(w.linear, Vector3::new(50.0, 0.0, 0.0));
/// assert_eq!(w.angular, Vector3::new(0.0, 0.0, 2.0)); // (λ1 + λ2) ω_3
/// assert!((d.power(&r, &v)? - 52.0).abs() < 1e-12);
/// # Ok::<(), isocomp::impedance::ImpedanceError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialDamping {
    r_t: Rotation3<f64>,
    gamma_t: Vector3<f64>,
    lambda_o: Vector3<f64>,
    b_t: Matrix3<f64>,
}

impl SpatialDamping {
    /// A spatial damping with principal translational directions `R̂_t`, translational damping coefficients
    /// `Γ̂_t = diag(gamma_t)` [N·s/m] and orientational co-damping coefficients `Λ̂_o = diag(lambda_o)` [N·m·s].
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`]; [`ImpedanceError::NonPositive`] for `γ̂_it ≤ 0`;
    /// [`ImpedanceError::Negative`] / [`ImpedanceError::TooFewPositive`] unless `λ̂_io ≥ 0` with at least
    /// two positive (Claim 4).
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use isocomp::impedance::{ImpedanceError, SpatialDamping};
    /// let err = SpatialDamping::new(Rotation3::identity(), Vector3::repeat(1.0), Vector3::new(1.0, -1.0, 1.0));
    /// assert_eq!(err.unwrap_err(), ImpedanceError::Negative { what: "lambda_hat_o", index: 1, value: -1.0 });
    /// ```
    pub fn new(
        r_t: Rotation3<f64>,
        gamma_t: Vector3<f64>,
        lambda_o: Vector3<f64>,
    ) -> Result<Self, ImpedanceError> {
        check_finite(r_t.matrix().iter(), "R_hat_t")?;
        check_positive(&gamma_t, "gamma_hat_t")?;
        check_co_coefficients(&lambda_o, "lambda_hat_o")?;
        let r = r_t.matrix();
        let b_t = r * Matrix3::from_diagonal(&gamma_t) * r.transpose();
        Ok(Self {
            r_t,
            gamma_t,
            lambda_o,
            b_t,
        })
    }

    /// `R̂_t`, the principal directions of translational damping.
    pub fn principal_directions(&self) -> &Rotation3<f64> {
        &self.r_t
    }

    /// `(γ̂_1t, γ̂_2t, γ̂_3t)`.
    pub fn translational_dampings(&self) -> &Vector3<f64> {
        &self.gamma_t
    }

    /// `(λ̂_1o, λ̂_2o, λ̂_3o)`.
    pub fn co_dampings(&self) -> &Vector3<f64> {
        &self.lambda_o
    }

    /// `B_t = R̂_t Γ̂_t R̂_tᵀ` (world axes).
    pub fn translational_damping(&self) -> &Matrix3<f64> {
        &self.b_t
    }

    /// The effective rotational damping coefficients about the body axes, `(λ̂2+λ̂3, λ̂3+λ̂1, λ̂1+λ̂2)` (eq. 60).
    pub fn rotational_dampings(&self) -> Vector3<f64> {
        pair_sums(&self.lambda_o)
    }

    /// The action of a rigid motion `σ` on `R̂_t` (`R̂_t ↦ R_σ R̂_t`); frames are moved by the caller.
    pub fn moved_by(&self, sigma: &nalgebra::Isometry3<f64>) -> Self {
        let r_t = sigma.rotation.to_rotation_matrix() * self.r_t;
        let r = r_t.matrix();
        Self {
            r_t,
            b_t: r * Matrix3::from_diagonal(&self.gamma_t) * r.transpose(),
            ..*self
        }
    }

    fn check(r: &MovingFrame, v: &MovingFrame) -> Result<(), ImpedanceError> {
        if !r.is_finite() {
            return Err(ImpedanceError::NonFinite {
                what: "end-effector frame",
            });
        }
        if !v.is_finite() {
            return Err(ImpedanceError::NonFinite {
                what: "virtual frame",
            });
        }
        Ok(())
    }

    /// The body wrench `[f_b; m'_o]` of eq. 27 (end-effector axes, about `p_r`): `f_b = R_rᵀ B_t Δṗ`,
    /// `m'_o = (tr(Λ̂_o) I − Λ̂_o)(ω_r − ω_v)`.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite frame or velocity.
    pub fn body_wrench(&self, r: &MovingFrame, v: &MovingFrame) -> Result<Wrench, ImpedanceError> {
        Self::check(r, v)?;
        let (v_r, w_r) = r.body_velocity();
        let (v_v, w_v) = v.body_velocity();
        let r_r = rotation_matrix(&r.pose);
        let dp = r_r * v_r - rotation_matrix(&v.pose) * v_v;
        let f_b = r_r.transpose() * (self.b_t * dp);
        let m_b = pair_sums(&self.lambda_o).component_mul(&(w_r - w_v));
        finite_wrench(Wrench::new(f_b, m_b, Point3::origin()))
    }

    /// The same wrench in world axes about `p_r`: `[B_t Δṗ; R_r m'_o]`.
    ///
    /// # Errors
    /// As [`SpatialDamping::body_wrench`].
    pub fn wrench(&self, r: &MovingFrame, v: &MovingFrame) -> Result<Wrench, ImpedanceError> {
        finite_wrench(self.body_wrench(r, v)?.expressed_in(&r.pose))
    }

    /// World-axes damping wrench about `p_r`, `[B_t Δṗ; R_r (tr Λ̂ − Λ̂) Δω_b]`, from the world velocity
    /// `(ṗ_r, ω_r)` of the end-effector and the already-extracted `R_r` and `R_v` (inputs known finite): the
    /// hot-path kernel of eq. 35 (`inertial = false`: `Δṗ = ṗ_r − R_v v_v`, `Δω_b = R_rᵀ ω_r − ω_v`) and
    /// eq. 36 (`inertial = true`, virtual velocity ignored).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn wrench_unchecked(
        &self,
        r_r: &Matrix3<f64>,
        p_r: &Vector3<f64>,
        p_dot_r: &Vector3<f64>,
        omega_r: &Vector3<f64>,
        r_v: &Matrix3<f64>,
        v: &MovingFrame,
        inertial: bool,
    ) -> Wrench {
        let w_rb = r_r.tr_mul(omega_r);
        let (dp, dw) = if inertial {
            (*p_dot_r, w_rb)
        } else {
            let (v_v, w_v) = v.body_velocity();
            (p_dot_r - r_v * v_v, w_rb - w_v)
        };
        let m_b = pair_sums(&self.lambda_o).component_mul(&dw);
        Wrench::new(self.b_t * dp, r_r * m_b, Point3::from(*p_r))
    }

    /// The body wrench of the variant `D'` of eq. 29, which resists motion with respect to the inertial frame
    /// and ignores the virtual velocity: `f_b = R_rᵀ B_t R_r v_r`, `m_b = (tr(Λ̂_o) I − Λ̂_o) ω_r`.
    /// It equals [`SpatialDamping::body_wrench`] when `Ḣ_v = 0`.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite frame or velocity.
    ///
    /// ```
    /// use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
    /// use screw_core::Twist;
    /// use isocomp::impedance::{MovingFrame, SpatialDamping};
    /// let d = SpatialDamping::new(Rotation3::identity(), Vector3::new(10.0, 20.0, 30.0), Vector3::new(1.0, 2.0, 3.0)).unwrap();
    /// let r = MovingFrame::new(Isometry3::rotation(Vector3::new(0.2, 0.1, -0.3)), Twist::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(1.0, 0.0, -1.0), Point3::origin()));
    /// let w1 = d.body_wrench_inertial(&r).unwrap();
    /// let w2 = d.body_wrench(&r, &MovingFrame::at_rest(Isometry3::translation(1.0, 2.0, 3.0))).unwrap();
    /// assert!((w1.to_vector() - w2.to_vector()).norm() < 1e-12);
    /// ```
    pub fn body_wrench_inertial(&self, r: &MovingFrame) -> Result<Wrench, ImpedanceError> {
        if !r.is_finite() {
            return Err(ImpedanceError::NonFinite {
                what: "end-effector frame",
            });
        }
        let (v_r, w_r) = r.body_velocity();
        let r_r = rotation_matrix(&r.pose);
        let f_b = r_r.transpose() * (self.b_t * (r_r * v_r));
        let m_b = pair_sums(&self.lambda_o).component_mul(&w_r);
        finite_wrench(Wrench::new(f_b, m_b, Point3::origin()))
    }

    /// The instantaneous damping power of eq. 28, `P = Δṗᵀ B_t ṗ_r − ½ tr(m̃'_o ω̃_r)`, evaluated with the
    /// matrix form of eq. 26 (`m̃'_o = Δω̃ Λ̂_o + Λ̂_o Δω̃`), independently of the closed form used by
    /// [`SpatialDamping::body_wrench`]. It equals the pairing of that wrench with the body velocity of `r`.
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`] for a non-finite frame or velocity.
    pub fn power(&self, r: &MovingFrame, v: &MovingFrame) -> Result<f64, ImpedanceError> {
        Self::check(r, v)?;
        let (v_r, w_r) = r.body_velocity();
        let (v_v, w_v) = v.body_velocity();
        let r_r = rotation_matrix(&r.pose);
        let p_dot_r = r_r * v_r;
        let dp = p_dot_r - rotation_matrix(&v.pose) * v_v;
        let lam = Matrix3::from_diagonal(&self.lambda_o);
        let dw = skew(&(w_r - w_v));
        let m = dw * lam + lam * dw;
        let power = dp.dot(&(self.b_t * p_dot_r)) - 0.5 * (m * skew(&w_r)).trace();
        // Finite velocities near f64::MAX overflow: refuse rather than return inf or NaN.
        if !power.is_finite() {
            return Err(ImpedanceError::NonFinite {
                what: "damping power (overflow)",
            });
        }
        Ok(power)
    }
}

/// `w`, or [`ImpedanceError::NonFinite`] when finite velocities overflowed (`B_t ṗ` near `f64::MAX`).
fn finite_wrench(w: Wrench) -> Result<Wrench, ImpedanceError> {
    if w.is_finite() {
        Ok(w)
    } else {
        Err(ImpedanceError::NonFinite {
            what: "damping wrench (overflow)",
        })
    }
}
