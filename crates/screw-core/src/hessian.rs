//! The kinematic Hessian of a serial chain: the derivative of the geometric Jacobian with respect to the joint
//! coordinates, at a tool point, base axes, linear-first.
//!
//! With `J_i = [a_i; b_i]` the columns of the Jacobian at the tool point `P` (revolute `a_i = z_i × (P − o_i)`,
//! `b_i = z_i`; prismatic `a_i = z_i`, `b_i = 0`), `H[:, i, j] = ∂J_i/∂q_j` is
//!
//! ```text
//! j < i  (joint j upstream of joint i):  H[:, i, j] = [ b_j × a_i ; b_j × b_i ]
//! j ≥ i  (joint j moves P, not axis i):   H[:, i, j] = [ b_i × a_j ; 0 ]
//! ```
//!
//! The first line is the screw Lie bracket `[S_j, S_i]` of the joint twists (a motion of joint `j` turns the
//! whole downstream chain, axis `i` and `P` with it); the second is the motion `a_j δq_j` of the point `P` at
//! which column `i` is taken (`∂(z_i × (P − o_i))/∂q_j = z_i × a_j`). A prismatic joint has `b = 0`, so both
//! lines vanish for it without a case of their own. The angular rows vanish for `j ≥ i` (a joint does not
//! turn the axes upstream of it, nor its own), so `H` is not symmetric in `(i, j)`.
//!
//! ```
//! use nalgebra::Point3;
//! use screw_core::SerialChain;
//! // Planar 2R arm with unit links at q = 0: the tip is at (2, 0, 0).
//! let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
//! let h = arm.jacobian_hessian(&[0.0, 0.0], &Point3::origin()).unwrap();
//! // ∂J_0/∂q_0 = z × (z × (P − o_0)) = −(2, 0, 0): the column's velocity turns with the arm.
//! assert!((h[0][(0, 0)] + 2.0).abs() < 1e-12);
//! ```

use crate::chain::check_len;
use crate::{ScrewError, SerialChain};
use nalgebra::{Dim, Isometry3, Matrix, Matrix6xX, Point3, Storage, Vector3, Vector6, U6};

/// `H[:, i, j] = ∂J_i/∂q_j` from the Jacobian `jacobian` of the same chain at the same tool point (formula in
/// the [module docs](self)). Indices out of range give the zero vector.
///
/// This is the one formula of the kinematic Hessian in the workspace: the geometric stiffness of a load
/// (`G_ij = w · H[:, i, j]`) is computed from it.
///
/// ```
/// use nalgebra::Point3;
/// use screw_core::{hessian_column, SerialChain};
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
/// let j = arm.jacobian(&[0.0, 0.0], &Point3::origin()).unwrap();
/// // Joint 1 moves the tip along +y; column 0's velocity z × (P − o_0) changes by z × (0, 1, 0) = (−1, 0, 0).
/// assert_eq!(hessian_column(&j, 0, 1)[0], -1.0);
/// ```
#[inline]
pub fn hessian_column<C: Dim, S: Storage<f64, U6, C>>(
    jacobian: &Matrix<f64, U6, C, S>,
    i: usize,
    j: usize,
) -> Vector6<f64> {
    let n = jacobian.ncols();
    if i >= n || j >= n {
        return Vector6::zeros();
    }
    let lin = |c: usize| -> Vector3<f64> { jacobian.fixed_view::<3, 1>(0, c).into_owned() };
    let ang = |c: usize| -> Vector3<f64> { jacobian.fixed_view::<3, 1>(3, c).into_owned() };
    let (top, bottom) = if j < i {
        let b_j = ang(j);
        (b_j.cross(&lin(i)), b_j.cross(&ang(i)))
    } else {
        (ang(i).cross(&lin(j)), Vector3::zeros())
    };
    Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z)
}

/// The whole Hessian from a Jacobian: `hessian[j]` receives `∂J/∂q_j` (6 × n), i.e.
/// `hessian[j].column(i) = H[:, i, j]`. No heap allocation.
///
/// # Errors
/// [`ScrewError::DimensionMismatch`] if `hessian` has not `n` matrices of `n` columns each;
/// [`ScrewError::NonFinite`] (`"hessian (overflow)"`) when finite entries overflow.
///
/// ```
/// use nalgebra::{Matrix6xX, Point3};
/// use screw_core::{hessian_from_jacobian_into, SerialChain};
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
/// let j = arm.jacobian(&[0.3, 0.5], &Point3::origin()).unwrap();
/// let mut h = vec![Matrix6xX::zeros(2); 2];
/// hessian_from_jacobian_into(&j, &mut h).unwrap();
/// assert_eq!(h, arm.jacobian_hessian(&[0.3, 0.5], &Point3::origin()).unwrap());
/// ```
pub fn hessian_from_jacobian_into<C: Dim, S: Storage<f64, U6, C>>(
    jacobian: &Matrix<f64, U6, C, S>,
    hessian: &mut [Matrix6xX<f64>],
) -> Result<(), ScrewError> {
    let n = jacobian.ncols();
    check_len("hessian matrices", n, hessian.len())?;
    for h in hessian.iter() {
        check_len("hessian columns", n, h.ncols())?;
    }
    for (j, h) in hessian.iter_mut().enumerate() {
        for i in 0..n {
            h.set_column(i, &hessian_column(jacobian, i, j));
        }
    }
    // Finite Jacobian entries near f64::MAX can overflow in the cross products.
    if hessian.iter().all(|h| h.iter().all(|x| x.is_finite())) {
        Ok(())
    } else {
        Err(ScrewError::NonFinite {
            what: "hessian (overflow)",
        })
    }
}

impl SerialChain {
    /// The kinematic Hessian at the tool point `point_in_tip` (tip-frame coordinates), base axes,
    /// linear-first: element `j` of the result is `∂J/∂q_j` (6 × n), so `h[j][(k, i)] = ∂J[k, i]/∂q_j`
    /// (formula in [`crate::hessian`]).
    ///
    /// # Errors
    /// As [`SerialChain::jacobian_into`].
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0, 0.1], &[0.4, 0.3], &[0.5, 0.0]).unwrap();
    /// let (q, e) = ([0.3, -0.8], 1e-6);
    /// let h = arm.jacobian_hessian(&q, &Point3::origin()).unwrap();
    /// // Central difference of the Jacobian along q_1.
    /// let jp = arm.jacobian(&[q[0], q[1] + e], &Point3::origin()).unwrap();
    /// let jm = arm.jacobian(&[q[0], q[1] - e], &Point3::origin()).unwrap();
    /// assert!(((jp - jm) / (2.0 * e) - &h[1]).amax() < 1e-8);
    /// ```
    pub fn jacobian_hessian(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
    ) -> Result<Vec<Matrix6xX<f64>>, ScrewError> {
        let n = self.dof();
        let mut j = Matrix6xX::zeros(n);
        let mut h = vec![Matrix6xX::zeros(n); n];
        self.jacobian_hessian_into(q, point_in_tip, &mut j, &mut h)?;
        Ok(h)
    }

    /// [`SerialChain::jacobian_hessian`] into caller-owned buffers: the Jacobian (6 × n) into `jacobian` and
    /// `∂J/∂q_j` into `hessian[j]` (n matrices of 6 × n). No heap allocation. Returns `base_from_tip`.
    ///
    /// # Errors
    /// As [`SerialChain::jacobian_into`]; [`ScrewError::DimensionMismatch`] for mis-sized buffers.
    ///
    /// ```
    /// use nalgebra::{Matrix6xX, Point3};
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    /// let (mut j, mut h) = (Matrix6xX::zeros(1), vec![Matrix6xX::zeros(1)]);
    /// arm.jacobian_hessian_into(&[0.0], &Point3::origin(), &mut j, &mut h).unwrap();
    /// // J = [−sin q, cos q, 0; 0, 0, 1], so ∂J/∂q = [−cos q, −sin q, 0; 0, 0, 0] = (−1, 0, 0, …) at q = 0.
    /// assert!((h[0][(0, 0)] + 1.0).abs() < 1e-15 && h[0][(5, 0)] == 0.0);
    /// ```
    pub fn jacobian_hessian_into(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
        jacobian: &mut Matrix6xX<f64>,
        hessian: &mut [Matrix6xX<f64>],
    ) -> Result<Isometry3<f64>, ScrewError> {
        let n = self.dof();
        check_len("hessian matrices", n, hessian.len())?;
        let tip = self.jacobian_into(q, point_in_tip, jacobian)?;
        hessian_from_jacobian_into(jacobian, hessian)?;
        Ok(tip)
    }
}
