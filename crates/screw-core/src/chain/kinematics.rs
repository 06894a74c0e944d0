//! Forward kinematics and geometric Jacobians of a [`SerialChain`], single posture or four lanes.

use super::frames::{finish_column, Frame, JacobianKernel, LaneFrame, Pose};
use super::{check_finite, check_finite_pose, check_len, SerialChain};
use crate::lanes::{on_widest_target, Lanes};
use crate::ScrewError;
use nalgebra::{Dim, Isometry3, Matrix, Matrix3, Matrix6xX, Point3, StorageMut, Vector3, U6};

impl SerialChain {
    fn check_q(&self, q: &[f64]) -> Result<(), ScrewError> {
        check_len("q", self.dof(), q.len())?;
        check_finite(q, "q")
    }

    /// Forward kinematics: the pose of the tip frame in the base frame.
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] if `q.len() != dof()`, [`ScrewError::NonFinite`] for NaN/inf in `q`
    /// or when the pose overflows `f64`.
    ///
    /// ```
    /// use std::f64::consts::FRAC_PI_2;
    /// use nalgebra::Vector3;
    /// let arm = screw_core::SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    /// let t = arm.base_from_tip(&[FRAC_PI_2, -FRAC_PI_2]).unwrap();
    /// assert!((t.translation.vector - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
    /// assert!(t.rotation.angle() < 1e-12);
    /// ```
    pub fn base_from_tip(&self, q: &[f64]) -> Result<Isometry3<f64>, ScrewError> {
        self.check_q(q)?;
        self.canonical
            .base_from_tip(q)
            .to_isometry("forward kinematics (overflow)")
    }

    /// The pose of every joint frame (after its motion) in the base frame, base to tip, followed by the tip.
    ///
    /// # Errors
    /// As [`SerialChain::base_from_tip`].
    ///
    /// ```
    /// let arm = screw_core::SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    /// let frames = arm.base_from_joints(&[0.0, 0.0]).unwrap();
    /// // After joint 1's motion (before its link a₁) the frame is at the base; the tip is at (2, 0, 0).
    /// assert_eq!(frames.len(), 3);
    /// assert!(frames[0].translation.vector.norm() < 1e-15);
    /// assert!((frames[2].translation.vector.x - 2.0).abs() < 1e-15);
    /// ```
    pub fn base_from_joints(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, ScrewError> {
        self.check_q(q)?;
        let mut t = Isometry3::identity();
        let mut out = Vec::with_capacity(self.dof() + 1);
        for (j, &qi) in self.joints.iter().zip(q) {
            t = t * j.origin * j.motion(qi);
            out.push(check_finite_pose(t, "forward kinematics (overflow)")?);
        }
        out.push(check_finite_pose(
            t * self.tip,
            "forward kinematics (overflow)",
        )?);
        Ok(out)
    }

    /// Geometric Jacobian at the tool point `point_in_tip` (tip-frame coordinates), base axes, linear-first,
    /// written into `out` (6 × n, preallocated: no heap allocation). Returns `base_from_tip`.
    ///
    /// # Errors
    /// As [`SerialChain::base_from_tip`]; [`ScrewError::DimensionMismatch`] if `out` has not `n` columns;
    /// [`ScrewError::NonFinite`] for a non-finite point.
    ///
    /// ```
    /// use nalgebra::{Matrix6xX, Point3};
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    /// let mut j = Matrix6xX::zeros(2);
    /// arm.jacobian_into(&[0.0, 0.0], &Point3::origin(), &mut j).unwrap();
    /// assert!((j[(1, 0)] - 2.0).abs() < 1e-12 && (j[(5, 1)] - 1.0).abs() < 1e-12);
    /// ```
    pub fn jacobian_into<C: Dim, S: StorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<Isometry3<f64>, ScrewError> {
        // The quaternion is formed inside the kernel: compiled for the same target, and the pose is not
        // returned through memory only to be read back (measured: 10 % of the call).
        #[inline(always)]
        fn to_isometry((rotation, translation): Pose) -> Result<Isometry3<f64>, ScrewError> {
            // Finite (checked): the conversion of a product of rotation matrices, accurate to rounding.
            Frame {
                rotation,
                translation,
            }
            .to_isometry("forward kinematics (overflow)")
        }
        self.check_jacobian_args(q, point_in_tip, out)?;
        on_widest_target(JacobianKernel {
            chain: &self.canonical,
            q,
            point: point_in_tip,
            out,
            finish: to_isometry,
        })
    }

    /// [`SerialChain::jacobian_into`], returning `base_from_tip` as its rotation matrix `R` and translation `t`
    /// (`x_base = R x_tip + t`): what a control loop multiplies with, without the quaternion of an `Isometry3`.
    ///
    /// # Errors
    /// As [`SerialChain::jacobian_into`].
    ///
    /// ```
    /// use nalgebra::{Matrix6xX, Point3};
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0, 0.1], &[0.4, 0.3], &[0.5, 0.0]).unwrap();
    /// let (q, mut j1, mut j2) = ([0.3, -0.8], Matrix6xX::zeros(2), Matrix6xX::zeros(2));
    /// let (r, t) = arm.jacobian_and_pose_into(&q, &Point3::origin(), &mut j1).unwrap();
    /// let tip = arm.jacobian_into(&q, &Point3::origin(), &mut j2).unwrap();
    /// assert_eq!(j1, j2);
    /// assert_eq!(t, tip.translation.vector);
    /// assert!((r - tip.rotation.to_rotation_matrix().into_inner()).amax() < 1e-15);
    /// ```
    pub fn jacobian_and_pose_into<C: Dim, S: StorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<(Matrix3<f64>, Vector3<f64>), ScrewError> {
        self.check_jacobian_args(q, point_in_tip, out)?;
        on_widest_target(JacobianKernel {
            chain: &self.canonical,
            q,
            point: point_in_tip,
            out,
            finish: Ok,
        })
    }

    /// The checks of [`SerialChain::jacobian_and_pose_into`].
    #[inline(always)]
    fn check_jacobian_args<C: Dim, S: StorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
        out: &Matrix<f64, U6, C, S>,
    ) -> Result<(), ScrewError> {
        self.check_q(q)?;
        check_len("jacobian columns", self.dof(), out.ncols())?;
        check_finite(point_in_tip.coords.as_slice(), "point")
    }

    /// [`SerialChain::jacobian_into`] for [`Lanes::N`] postures at once (lane `l` of every `q[i]` is posture
    /// `l`): the same arithmetic, one instruction stream for the pack. `columns[i]` receives column `i`,
    /// linear-first; returns `base_from_tip` per lane. With [`crate::lanes::F64x4`] each lane is bit-for-bit
    /// [`SerialChain::jacobian_into`] of that posture.
    ///
    /// The lanes are not checked: a lane with a non-finite `q`, or one whose pose overflows, gets non-finite
    /// entries (check the results, e.g. with `x · 0 == 0`, where it matters).
    ///
    /// # Errors
    /// [`ScrewError::DimensionMismatch`] if `q` or `columns` has not `n` entries; [`ScrewError::NonFinite`] for
    /// a non-finite point.
    ///
    /// ```
    /// use nalgebra::{Matrix6xX, Point3};
    /// use screw_core::lanes::{F64x4, Lanes};
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.1, 0.0, 0.2], &[0.5, 0.4, 0.1], &[1.2, -0.4, 0.3]).unwrap();
    /// let postures = [[0.1, 0.2, 0.3], [-1.0, 0.5, 2.0], [0.0; 3], [3.0, -2.0, 1.0]];
    /// let q: Vec<F64x4> = (0..3).map(|j| F64x4::from_fn(|l| postures[l][j])).collect();
    /// let mut cols = vec![[F64x4::splat(0.0); 6]; 3];
    /// let tool = Point3::new(0.0, 0.0, 0.1);
    /// arm.jacobian_lanes(&q, &tool, &mut cols).unwrap();
    /// for (l, ql) in postures.iter().enumerate() {
    ///     let mut j = Matrix6xX::zeros(3);
    ///     arm.jacobian_into(ql, &tool, &mut j).unwrap();
    ///     for (c, col) in cols.iter().enumerate() {
    ///         for r in 0..6 {
    ///             assert_eq!(col[r].lane(l), j[(r, c)]);
    ///         }
    ///     }
    /// }
    /// ```
    #[inline(always)]
    pub fn jacobian_lanes<L: Lanes>(
        &self,
        q: &[L],
        point_in_tip: &Point3<f64>,
        columns: &mut [[L; 6]],
    ) -> Result<LaneFrame<L>, ScrewError> {
        check_len("q", self.dof(), q.len())?;
        check_len("jacobian columns", self.dof(), columns.len())?;
        check_finite(point_in_tip.coords.as_slice(), "point")?;
        let tip = self.canonical.walk(q, |i, f| {
            if let Some(col) = columns.get_mut(i) {
                for r in 0..3 {
                    col[r] = f.translation[r];
                    col[r + 3] = f.rotation[r][2];
                }
            }
        });
        let p = tip.transform_point(point_in_tip);
        for (col, (_, kind, _)) in columns.iter_mut().zip(self.canonical.links.iter()) {
            let o = [col[0], col[1], col[2]];
            let z = [col[3], col[4], col[5]];
            *col = finish_column(*kind, o, z, &p);
        }
        Ok(tip)
    }

    /// Geometric Jacobian at the tool point `point_in_tip` (tip-frame coordinates; the tip origin for
    /// `Point3::origin()`), base axes, linear-first: `[δp_P; δθ] = J δq`.
    ///
    /// # Errors
    /// As [`SerialChain::jacobian_into`].
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    /// let j = arm.jacobian(&[0.0], &Point3::origin()).unwrap();
    /// assert!((j[(1, 0)] - 1.0).abs() < 1e-15); // the tip at (1,0,0) moves along +y
    /// ```
    pub fn jacobian(
        &self,
        q: &[f64],
        point_in_tip: &Point3<f64>,
    ) -> Result<Matrix6xX<f64>, ScrewError> {
        let mut j = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, point_in_tip, &mut j)?;
        Ok(j)
    }

    /// Body Jacobian: twist of the tip frame referred to the tip origin, in tip axes, linear-first:
    /// `J_b = blockdiag(Rᵀ, Rᵀ) J(tip origin)` with `R` the tip orientation (equivalently `Ad(tip_from_base) J_s`
    /// for the spatial Jacobian `J_s` referred to the base origin).
    ///
    /// # Errors
    /// As [`SerialChain::base_from_tip`].
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use screw_core::SerialChain;
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    /// let jb = arm.body_jacobian(&[0.3]).unwrap();
    /// assert!((jb[(1, 0)] - 1.0).abs() < 1e-12); // in tip axes the tip always moves along its own y
    /// ```
    pub fn body_jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>, ScrewError> {
        let mut j = Matrix6xX::zeros(self.dof());
        let tip = self.jacobian_into(q, &Point3::origin(), &mut j)?;
        let rt = tip.rotation.inverse().to_rotation_matrix().into_inner();
        for mut col in j.column_iter_mut() {
            let lin = rt * col.fixed_rows::<3>(0);
            let ang = rt * col.fixed_rows::<3>(3);
            col.fixed_rows_mut::<3>(0).copy_from(&lin);
            col.fixed_rows_mut::<3>(3).copy_from(&ang);
        }
        // A rotation preserves norms, not components: a column near f64::MAX can overflow when rotated.
        check_finite(j.as_slice(), "body jacobian (overflow)")?;
        Ok(j)
    }
}
