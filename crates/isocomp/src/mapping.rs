//! Joint stiffness ↔ Cartesian stiffness and compliance at a tool point (Verotti et al. 2016 eq. 3, 5, 50–54).
//!
//! ```text
//! C = J k⁻¹ Jᵀ                       (eq. 5)   Cartesian compliance of a joint stiffness k, at the point of J
//! k = Jᵀ K J                         (eq. 3)   joint stiffness of a Cartesian stiffness K
//! C = [[A, D], [Dᵀ, B]]              (eq. 50)  linear-first blocks: A translational, B rotational
//! K = C⁻¹ = [[E, G], [Gᵀ, H]]        (eq. 51)
//! E = (A − D B⁻¹ Dᵀ)⁻¹,  G = −E D B⁻¹,  H = (B − Dᵀ A⁻¹ D)⁻¹      (eq. 52–54, Schur complements)
//! ```
//!
//! `J` is the geometric Jacobian of [`screw_core::SerialChain::jacobian`] at the tool point `P` (base axes,
//! linear-first), so every Cartesian matrix here is referred to `P`. Moving a stiffness or compliance to another
//! reference point is [`screw_core::Stiffness::at`] / [`screw_core::Compliance::at`] (a congruence with
//! [`screw_core::twist_shift`]); [`compliance_at`] is the same map on a bare matrix.
//!
//! For a redundant arm (`n > 6`) `C = J k⁻¹ Jᵀ` is still 6×6 and invertible when `J` has rank 6, but
//! `Jᵀ C⁻¹ J ≠ k`: the joint stiffness seen through the tool point loses the self-motion directions.
//!
//! ```
//! use isocomp::mapping::{cartesian_compliance, JointStiffness};
//! use nalgebra::Point3;
//! use screw_core::SerialChain;
//! let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
//! let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
//! let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
//! let puma = SerialChain::from_dh(&d, &a, &alpha).unwrap();
//! let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
//! let j = puma.jacobian(&q, &Point3::origin()).unwrap();
//! let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
//! let cp = cartesian_compliance(&j, &kp, Point3::origin()).unwrap();
//! let kp_cart = cp.try_inverse().unwrap();
//! assert!((kp_cart.matrix[(0, 0)] - 22809.98).abs() < 0.005); // Verotti et al. 2016 eq. 87
//! ```

use crate::IsotropyError;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Matrix6xX, Point3, SymmetricEigen};
use screw_core::{twist_shift, Compliance, Stiffness};

/// A joint-space stiffness `k` (n×n, torque per radian or force per metre), passive or total.
///
/// `Diagonal` is the usual passive joint stiffness `diag(k_1..k_n)` (Verotti et al. 2016 §1); `Full` any symmetric
/// positive-definite coupling. Both are validated by [`JointStiffness::validate`] (done by every function that
/// takes one): finite, and positive (diagonal) or symmetric positive definite (full).
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// let k = JointStiffness::diagonal(&[100.0, 200.0]).unwrap();
/// assert_eq!(k.dim(), 2);
/// assert_eq!(k.to_matrix()[(1, 1)], 200.0);
/// assert!(JointStiffness::diagonal(&[100.0, -1.0]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum JointStiffness {
    /// `diag(k_1..k_n)`, every `k_i > 0`.
    Diagonal(DVector<f64>),
    /// A full symmetric positive-definite n×n matrix.
    Full(DMatrix<f64>),
}

/// Relative tolerance on `|k − kᵀ|` for a full joint stiffness to count as symmetric.
const SYMMETRY_TOL: f64 = 1e-12;

impl JointStiffness {
    /// A validated diagonal stiffness from its entries.
    ///
    /// # Errors
    /// [`IsotropyError::NonFinite`], [`IsotropyError::NonPositive`].
    pub fn diagonal(values: &[f64]) -> Result<Self, IsotropyError> {
        let k = Self::Diagonal(DVector::from_column_slice(values));
        k.validate()?;
        Ok(k)
    }

    /// A validated full stiffness.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] (not square), [`IsotropyError::NonFinite`],
    /// [`IsotropyError::NotPositiveDefinite`].
    ///
    /// ```
    /// use isocomp::mapping::JointStiffness;
    /// use nalgebra::DMatrix;
    /// let k = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
    /// assert!(JointStiffness::full(k).is_ok());
    /// let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    /// assert!(JointStiffness::full(indefinite).is_err());
    /// ```
    pub fn full(matrix: DMatrix<f64>) -> Result<Self, IsotropyError> {
        let k = Self::Full(matrix);
        k.validate()?;
        Ok(k)
    }

    /// The number of joints `n`.
    pub fn dim(&self) -> usize {
        match self {
            Self::Diagonal(d) => d.len(),
            Self::Full(m) => m.nrows(),
        }
    }

    /// The n×n matrix.
    pub fn to_matrix(&self) -> DMatrix<f64> {
        match self {
            Self::Diagonal(d) => DMatrix::from_diagonal(d),
            Self::Full(m) => m.clone(),
        }
    }

    /// Check the stiffness: finite; diagonal entries `> 0`; a full matrix square, symmetric (relative tolerance
    /// 1e-12) and positive definite (Cholesky succeeds).
    ///
    /// # Errors
    /// [`IsotropyError::NonFinite`], [`IsotropyError::NonPositive`], [`IsotropyError::DimensionMismatch`],
    /// [`IsotropyError::NotPositiveDefinite`].
    pub fn validate(&self) -> Result<(), IsotropyError> {
        match self {
            Self::Diagonal(d) => {
                if !d.iter().all(|x| x.is_finite()) {
                    return Err(IsotropyError::NonFinite {
                        what: "joint stiffness",
                    });
                }
                match d.iter().find(|&&x| x <= 0.0) {
                    Some(&value) => Err(IsotropyError::NonPositive {
                        what: "joint stiffness",
                        value,
                    }),
                    None => Ok(()),
                }
            }
            Self::Full(m) => {
                if m.nrows() != m.ncols() {
                    return Err(IsotropyError::DimensionMismatch {
                        what: "joint stiffness columns",
                        expected: m.nrows(),
                        found: m.ncols(),
                    });
                }
                if !m.iter().all(|x| x.is_finite()) {
                    return Err(IsotropyError::NonFinite {
                        what: "joint stiffness",
                    });
                }
                let scale = m.amax();
                if (m - m.transpose()).amax() > SYMMETRY_TOL * scale
                    || m.clone().cholesky().is_none()
                {
                    return Err(IsotropyError::NotPositiveDefinite {
                        what: "joint stiffness",
                    });
                }
                Ok(())
            }
        }
    }
}

/// Check that `j` has `n` columns.
fn check_columns(j: &Matrix6xX<f64>, n: usize) -> Result<(), IsotropyError> {
    if j.ncols() == n {
        Ok(())
    } else {
        Err(IsotropyError::DimensionMismatch {
            what: "jacobian columns",
            expected: n,
            found: j.ncols(),
        })
    }
}

/// Check that every entry of `j` is finite.
fn check_finite_jacobian(j: &Matrix6xX<f64>) -> Result<(), IsotropyError> {
    if j.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(IsotropyError::NonFinite { what: "jacobian" })
    }
}

/// The Cartesian compliance `C = J k⁻¹ Jᵀ` (Verotti et al. 2016 eq. 5) of the joint stiffness `k`, referred to `point`
/// (the point at which `J` was computed, base coordinates).
///
/// A diagonal `k` is summed column by column, `C = Σ_i J_i J_iᵀ / k_i` (no heap allocation); a full `k`
/// is solved with its Cholesky factor.
///
/// # Errors
/// [`IsotropyError::DimensionMismatch`] if `J` has not `k.dim()` columns; the errors of
/// [`JointStiffness::validate`]; [`IsotropyError::NonFinite`] for a non-finite `J` or point.
///
/// ```
/// use isocomp::mapping::{cartesian_compliance, JointStiffness};
/// use nalgebra::{Matrix6xX, Point3};
/// let j = Matrix6xX::from_fn(6, |r, c| if r == c { 2.0 } else { 0.0 });
/// let k = JointStiffness::diagonal(&[4.0; 6]).unwrap();
/// let c = cartesian_compliance(&j, &k, Point3::origin()).unwrap();
/// assert!((c.matrix[(0, 0)] - 1.0).abs() < 1e-15); // 2 · ¼ · 2
/// ```
pub fn cartesian_compliance(
    j: &Matrix6xX<f64>,
    k: &JointStiffness,
    point: Point3<f64>,
) -> Result<Compliance, IsotropyError> {
    k.validate()?;
    check_columns(j, k.dim())?;
    check_finite_jacobian(j)?;
    check_point(&point)?;
    let c = match k {
        JointStiffness::Diagonal(d) => {
            let mut c = Matrix6::zeros();
            for (col, &ki) in j.column_iter().zip(d.iter()) {
                c.ger(1.0 / ki, &col, &col, 1.0);
            }
            c
        }
        JointStiffness::Full(m) => {
            // Validated SPD above, so the factorisation exists; solve k X = Jᵀ, C = J X.
            let chol = m
                .clone()
                .cholesky()
                .ok_or(IsotropyError::NotPositiveDefinite {
                    what: "joint stiffness",
                })?;
            let x = chol.solve(&j.transpose());
            let c: Matrix6<f64> = j * x;
            c
        }
    };
    check_finite_result(&c)?;
    Ok(Compliance::new(symmetrize(&c), point))
}

/// Finite inputs can still overflow (`J` near `f64::MAX`, `k` near zero): refuse an infinite result.
fn check_finite_result(c: &Matrix6<f64>) -> Result<(), IsotropyError> {
    if c.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(IsotropyError::NonFinite {
            what: "compliance J k^-1 J^T (overflow)",
        })
    }
}

/// The Cartesian compliance `C = J k⁻¹ Jᵀ` of any invertible joint stiffness `k` (not necessarily symmetric,
/// e.g. the total `k_p + k_c` of a synthesised controller), referred to `point`, solved by LU.
///
/// # Errors
/// [`IsotropyError::DimensionMismatch`], [`IsotropyError::NonFinite`], [`IsotropyError::Singular`] if `k` is
/// singular (its compliance is unbounded along some joint direction).
///
/// ```
/// use isocomp::mapping::cartesian_compliance_general;
/// use nalgebra::{DMatrix, Matrix6xX, Point3};
/// let j = Matrix6xX::from_fn(6, |r, c| if r == c { 1.0 } else { 0.0 });
/// let mut k = DMatrix::identity(6, 6);
/// k[(0, 1)] = 0.5; // non-symmetric coupling
/// let c = cartesian_compliance_general(&j, &k, Point3::origin()).unwrap();
/// assert!((c.matrix[(0, 1)] + 0.5).abs() < 1e-15);
/// ```
pub fn cartesian_compliance_general(
    j: &Matrix6xX<f64>,
    k: &DMatrix<f64>,
    point: Point3<f64>,
) -> Result<Compliance, IsotropyError> {
    if k.nrows() != k.ncols() {
        return Err(IsotropyError::DimensionMismatch {
            what: "joint stiffness columns",
            expected: k.nrows(),
            found: k.ncols(),
        });
    }
    check_columns(j, k.nrows())?;
    check_finite_jacobian(j)?;
    check_point(&point)?;
    if !k.iter().all(|x| x.is_finite()) {
        return Err(IsotropyError::NonFinite {
            what: "joint stiffness",
        });
    }
    let x = k
        .clone()
        .lu()
        .solve(&j.transpose())
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .ok_or(IsotropyError::Singular {
            what: "joint stiffness",
            cond: f64::INFINITY,
        })?;
    let c: Matrix6<f64> = j * x;
    check_finite_result(&c)?;
    Ok(Compliance::new(c, point))
}

/// The Cartesian stiffness `K = (J k⁻¹ Jᵀ)⁻¹` of any invertible joint stiffness `k` (passive, control or total),
/// referred to `point`. For `n = 6` this is `J⁻ᵀ k J⁻¹`, the inverse map of [`joint_stiffness`]; for `n > 6` it
/// is the stiffness seen at the tool, which does not pull back to `k`.
///
/// # Errors
/// As [`cartesian_compliance_general`]; [`IsotropyError::Singular`] if `J k⁻¹ Jᵀ` is singular.
///
/// ```
/// use isocomp::mapping::{cartesian_stiffness, joint_stiffness};
/// use nalgebra::{Matrix6, Matrix6xX, Point3};
/// let j = Matrix6xX::from_fn(6, |r, c| if r == c { 1.0 + r as f64 } else if c == r + 1 { 0.3 } else { 0.0 });
/// let mut k_cart = Matrix6::identity() * 100.0;
/// k_cart[(0, 4)] = -30.0; // an indefinite, non-symmetric control stiffness
/// let k_joint = joint_stiffness(&j, &k_cart);
/// let back = cartesian_stiffness(&j, &k_joint, Point3::origin()).unwrap();
/// assert!((back.matrix - k_cart).norm() < 1e-9 * k_cart.norm());
/// ```
pub fn cartesian_stiffness(
    j: &Matrix6xX<f64>,
    k: &DMatrix<f64>,
    point: Point3<f64>,
) -> Result<Stiffness, IsotropyError> {
    let c = cartesian_compliance_general(j, k, point)?;
    c.try_inverse()
        .filter(|s| s.matrix.iter().all(|x| x.is_finite()))
        .ok_or(IsotropyError::Singular {
            what: "J k^-1 J^T",
            cond: cond6(&c.matrix),
        })
}

fn check_point(p: &Point3<f64>) -> Result<(), IsotropyError> {
    if p.coords.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(IsotropyError::NonFinite { what: "point" })
    }
}

/// The joint stiffness `k = Jᵀ K J` (Verotti et al. 2016 eq. 3, and eq. 70 for the control part) of a Cartesian
/// stiffness `K` referred to the same point as `J`.
///
/// ```
/// use isocomp::mapping::joint_stiffness;
/// use nalgebra::{Matrix6, Matrix6xX};
/// let j = Matrix6xX::from_fn(6, |r, c| if r == c { 2.0 } else { 0.0 });
/// let k = joint_stiffness(&j, &Matrix6::identity());
/// assert_eq!(k[(3, 3)], 4.0);
/// ```
pub fn joint_stiffness(j: &Matrix6xX<f64>, k: &Matrix6<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(j.ncols(), j.ncols());
    joint_stiffness_into(j, k, &mut out);
    out
}

/// [`joint_stiffness`] into a caller buffer, resized to n×n only if its shape differs (so a reused buffer
/// allocates nothing).
///
/// ```
/// use isocomp::mapping::joint_stiffness_into;
/// use nalgebra::{DMatrix, Matrix6, Matrix6xX};
/// let j = Matrix6xX::from_fn(6, |r, c| if r == c { 1.0 } else { 0.0 });
/// let mut out = DMatrix::zeros(6, 6);
/// joint_stiffness_into(&j, &(Matrix6::identity() * 3.0), &mut out);
/// assert_eq!(out[(5, 5)], 3.0);
/// ```
pub fn joint_stiffness_into(j: &Matrix6xX<f64>, k: &Matrix6<f64>, out: &mut DMatrix<f64>) {
    let n = j.ncols();
    if out.shape() != (n, n) {
        *out = DMatrix::zeros(n, n);
    }
    for c in 0..n {
        let kj = k * j.column(c);
        for r in 0..n {
            out[(r, c)] = j.column(r).dot(&kj);
        }
    }
}

/// The blocks of a compliance `C = [[A, D], [Dᵀ, B]]` (Verotti et al. 2016 eq. 50), linear-first: `A` maps force to
/// displacement, `B` moment to rotation, `D` moment to displacement.
///
/// ```
/// use isocomp::mapping::ComplianceBlocks;
/// use nalgebra::Matrix6;
/// let c = Matrix6::from_fn(|r, c| (r * 6 + c) as f64);
/// let b = ComplianceBlocks::of(&c);
/// assert_eq!(b.d[(0, 0)], 3.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplianceBlocks {
    /// Translational block (upper left).
    pub a: Matrix3<f64>,
    /// Coupling block (upper right).
    pub d: Matrix3<f64>,
    /// Rotational block (lower right).
    pub b: Matrix3<f64>,
}

impl ComplianceBlocks {
    /// Read `A`, `D`, `B` from a 6×6 compliance (the lower-left block is taken to be `Dᵀ`).
    pub fn of(c: &Matrix6<f64>) -> Self {
        Self {
            a: c.fixed_view::<3, 3>(0, 0).into(),
            d: c.fixed_view::<3, 3>(0, 3).into(),
            b: c.fixed_view::<3, 3>(3, 3).into(),
        }
    }

    /// `[[A, D], [Dᵀ, B]]`.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        assemble(&self.a, &self.d, &self.d.transpose(), &self.b)
    }
}

/// The blocks of a stiffness `K = [[E, G], [Gᵀ, H]]` (Verotti et al. 2016 eq. 51).
///
/// ```
/// use isocomp::mapping::StiffnessBlocks;
/// use nalgebra::{Matrix3, Matrix6};
/// let k = StiffnessBlocks { e: Matrix3::identity(), g: Matrix3::zeros(), h: Matrix3::identity() * 2.0 };
/// assert_eq!(k.to_matrix()[(5, 5)], 2.0);
/// assert_eq!(StiffnessBlocks::of(&k.to_matrix()), k);
/// # let _: Matrix6<f64> = k.to_matrix();
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessBlocks {
    /// Translational block (upper left).
    pub e: Matrix3<f64>,
    /// Coupling block (upper right).
    pub g: Matrix3<f64>,
    /// Rotational block (lower right).
    pub h: Matrix3<f64>,
}

impl StiffnessBlocks {
    /// Read `E`, `G`, `H` from a 6×6 stiffness (the lower-left block is taken to be `Gᵀ`).
    pub fn of(k: &Matrix6<f64>) -> Self {
        Self {
            e: k.fixed_view::<3, 3>(0, 0).into(),
            g: k.fixed_view::<3, 3>(0, 3).into(),
            h: k.fixed_view::<3, 3>(3, 3).into(),
        }
    }

    /// `[[E, G], [Gᵀ, H]]`.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        assemble(&self.e, &self.g, &self.g.transpose(), &self.h)
    }
}

/// `[[tl, tr], [bl, br]]`.
pub(crate) fn assemble(
    tl: &Matrix3<f64>,
    tr: &Matrix3<f64>,
    bl: &Matrix3<f64>,
    br: &Matrix3<f64>,
) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(tl);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(tr);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(bl);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(br);
    m
}

/// The stiffness blocks of a symmetric compliance by the Schur complements of Verotti et al. 2016 eq. 52–54:
/// `E = (A − D B⁻¹ Dᵀ)⁻¹`, `G = −E D B⁻¹`, `H = (B − Dᵀ A⁻¹ D)⁻¹`, so that `[[E, G], [Gᵀ, H]] = C⁻¹`.
///
/// # Errors
/// [`IsotropyError::NonFinite`]; [`IsotropyError::Singular`] if `A`, `B` or a Schur complement is singular
/// (`C` is then not invertible).
///
/// ```
/// use isocomp::mapping::{stiffness_blocks, ComplianceBlocks};
/// use nalgebra::Matrix6;
/// let c = Matrix6::from_fn(|r, c| if r == c { 2.0 } else if r + 3 == c || c + 3 == r { 0.5 } else { 0.0 });
/// let k = stiffness_blocks(&ComplianceBlocks::of(&c)).unwrap();
/// assert!((k.to_matrix() * c - Matrix6::identity()).norm() < 1e-14);
/// ```
pub fn stiffness_blocks(c: &ComplianceBlocks) -> Result<StiffnessBlocks, IsotropyError> {
    if !c
        .a
        .iter()
        .chain(c.b.iter())
        .chain(c.d.iter())
        .all(|x| x.is_finite())
    {
        return Err(IsotropyError::NonFinite { what: "compliance" });
    }
    let inv = |m: Matrix3<f64>, what: &'static str| {
        m.try_inverse()
            .filter(|i| i.iter().all(|x| x.is_finite()))
            .ok_or(IsotropyError::Singular {
                what,
                cond: f64::INFINITY,
            })
    };
    let a_inv = inv(c.a, "compliance block A")?;
    let b_inv = inv(c.b, "compliance block B")?;
    let e = inv(
        c.a - c.d * b_inv * c.d.transpose(),
        "Schur complement A - D B^-1 D^T",
    )?;
    let h = inv(
        c.b - c.d.transpose() * a_inv * c.d,
        "Schur complement B - D^T A^-1 D",
    )?;
    let g = -e * c.d * b_inv;
    // Finite blocks can still overflow in the products (entries near f64::MAX): refuse an infinite result.
    if !e
        .iter()
        .chain(g.iter())
        .chain(h.iter())
        .all(|x| x.is_finite())
    {
        return Err(IsotropyError::NonFinite {
            what: "stiffness blocks (overflow)",
        });
    }
    Ok(StiffnessBlocks { e, g, h })
}

/// A bare 6×6 compliance moved from reference point `from` to `to` (same axes): `X C Xᵀ`,
/// `X = twist_shift(to − from)`; see [`screw_core::Compliance::at`].
///
/// ```
/// use isocomp::mapping::compliance_at;
/// use nalgebra::{Matrix6, Point3};
/// let c = Matrix6::identity();
/// let there = compliance_at(&c, &Point3::origin(), &Point3::new(1.0, 0.0, 0.0));
/// let back = compliance_at(&there, &Point3::new(1.0, 0.0, 0.0), &Point3::origin());
/// assert!((back - c).norm() < 1e-14);
/// ```
pub fn compliance_at(c: &Matrix6<f64>, from: &Point3<f64>, to: &Point3<f64>) -> Matrix6<f64> {
    let x = twist_shift(&(to - from));
    x * c * x.transpose()
}

/// A bare 6×6 stiffness moved from reference point `from` to `to` (same axes): `X⁻ᵀ K X⁻¹`,
/// `X⁻¹ = twist_shift(from − to)`; see [`screw_core::Stiffness::at`].
///
/// ```
/// use isocomp::mapping::{compliance_at, stiffness_at};
/// use nalgebra::{Matrix6, Point3};
/// let k = Matrix6::identity() * 4.0;
/// let (p, q) = (Point3::origin(), Point3::new(0.0, 2.0, 1.0));
/// let lhs = stiffness_at(&k, &p, &q);
/// let rhs = compliance_at(&(Matrix6::identity() * 0.25), &p, &q).try_inverse().unwrap();
/// assert!((lhs - rhs).norm() < 1e-12);
/// ```
pub fn stiffness_at(k: &Matrix6<f64>, from: &Point3<f64>, to: &Point3<f64>) -> Matrix6<f64> {
    let x_inv = twist_shift(&(from - to));
    x_inv.transpose() * k * x_inv
}

/// The 2-norm condition number `σ_max / σ_min` of a 6×n Jacobian (`n ≥ 6`), from the eigenvalues of the 6×6
/// Gram matrix `J Jᵀ` (`cond(J) = sqrt(λ_max / λ_min)`, no heap allocation). `∞` if `J` has rank below 6 or is
/// not finite.
///
/// The number depends on the length unit (linear rows in metres, angular rows dimensionless): it is a
/// distance-to-singularity indicator for a given unit system, not a unit-free quantity.
///
/// ```
/// use isocomp::mapping::jacobian_cond;
/// use nalgebra::Matrix6xX;
/// let j = Matrix6xX::from_fn(6, |r, c| if r == c { (r + 1) as f64 } else { 0.0 });
/// assert!((jacobian_cond(&j) - 6.0).abs() < 1e-12);
/// let mut singular = j.clone();
/// singular.column_mut(5).fill(0.0);
/// assert!(jacobian_cond(&singular).is_infinite());
/// ```
pub fn jacobian_cond(j: &Matrix6xX<f64>) -> f64 {
    if j.ncols() < 6 || !j.iter().all(|x| x.is_finite()) {
        return f64::INFINITY;
    }
    let mut gram = Matrix6::zeros();
    for col in j.column_iter() {
        gram.ger(1.0, &col, &col, 1.0);
    }
    spd_cond_sqrt(&gram)
}

/// `sqrt(λ_max / λ_min)` of a symmetric positive semi-definite 6×6 matrix; `∞` when `λ_min ≤ 0` (numerically).
pub(crate) fn spd_cond_sqrt(gram: &Matrix6<f64>) -> f64 {
    let ev = SymmetricEigen::new(*gram).eigenvalues;
    let (min, max) = (ev.min(), ev.max());
    // Eigenvalues below eps·λ_max are rounding noise of a rank-deficient Gram matrix.
    if min.is_nan() || min <= f64::EPSILON * max {
        f64::INFINITY
    } else {
        (max / min).sqrt()
    }
}

/// The 2-norm condition number of a general 6×6 matrix (`∞` if singular or non-finite).
///
/// ```
/// use isocomp::mapping::cond6;
/// use nalgebra::Matrix6;
/// assert!((cond6(&(Matrix6::identity() * 3.0)) - 1.0).abs() < 1e-12);
/// assert!(cond6(&Matrix6::zeros()).is_infinite());
/// ```
pub fn cond6(m: &Matrix6<f64>) -> f64 {
    if !m.iter().all(|x| x.is_finite()) {
        return f64::INFINITY;
    }
    let sv = m.svd_unordered(false, false).singular_values;
    let (min, max) = (sv.min(), sv.max());
    if min.is_nan() || min <= f64::EPSILON * max {
        f64::INFINITY
    } else {
        max / min
    }
}

/// `(M + Mᵀ) / 2`: removes the rounding asymmetry of products that are symmetric in exact arithmetic.
pub(crate) fn symmetrize(m: &Matrix6<f64>) -> Matrix6<f64> {
    // Halve before adding: `m + mᵀ` overflows for entries above f64::MAX / 2 (halving is exact).
    m * 0.5 + m.transpose() * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schur_blocks_invert_a_random_spd_compliance() {
        let l = Matrix6::from_fn(|r, c| {
            ((r * 7 + c * 3) % 5) as f64 * 0.1 + if r == c { 1.0 } else { 0.0 }
        });
        let c = l * l.transpose();
        let k = stiffness_blocks(&ComplianceBlocks::of(&c))
            .unwrap()
            .to_matrix();
        assert!((k * c - Matrix6::identity()).norm() < 1e-10);
    }

    #[test]
    fn singular_compliance_block_is_an_error() {
        let mut c = Matrix6::identity();
        c[(5, 5)] = 0.0;
        assert!(matches!(
            stiffness_blocks(&ComplianceBlocks::of(&c)),
            Err(IsotropyError::Singular { .. })
        ));
    }

    #[test]
    fn full_joint_stiffness_matches_diagonal_form() {
        let j = Matrix6xX::from_fn(7, |r, c| {
            ((r + 2 * c) % 7) as f64 * 0.3 - 0.8 + if r == c { 1.0 } else { 0.0 }
        });
        let d = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let diag = JointStiffness::diagonal(&d).unwrap();
        let full =
            JointStiffness::full(DMatrix::from_diagonal(&DVector::from_column_slice(&d))).unwrap();
        let a = cartesian_compliance(&j, &diag, Point3::origin()).unwrap();
        let b = cartesian_compliance(&j, &full, Point3::origin()).unwrap();
        let c = cartesian_compliance_general(&j, &diag.to_matrix(), Point3::origin()).unwrap();
        assert!((a.matrix - b.matrix).norm() < 1e-12);
        assert!((a.matrix - c.matrix).norm() < 1e-12);
    }

    #[test]
    fn refusals() {
        let j = Matrix6xX::<f64>::identity(6);
        let k5 = JointStiffness::diagonal(&[1.0; 5]).unwrap();
        assert!(matches!(
            cartesian_compliance(&j, &k5, Point3::origin()),
            Err(IsotropyError::DimensionMismatch {
                expected: 5,
                found: 6,
                ..
            })
        ));
        assert!(matches!(
            JointStiffness::diagonal(&[1.0, f64::NAN]),
            Err(IsotropyError::NonFinite { .. })
        ));
        assert!(matches!(
            JointStiffness::diagonal(&[1.0, 0.0]),
            Err(IsotropyError::NonPositive { value, .. }) if value == 0.0
        ));
        let asym = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 0.0, 2.0]);
        assert!(matches!(
            JointStiffness::full(asym),
            Err(IsotropyError::NotPositiveDefinite { .. })
        ));
        assert!(matches!(
            JointStiffness::full(DMatrix::zeros(2, 3)),
            Err(IsotropyError::DimensionMismatch { .. })
        ));
        let mut jn = j.clone();
        jn[(0, 0)] = f64::INFINITY;
        let k6 = JointStiffness::diagonal(&[1.0; 6]).unwrap();
        assert!(matches!(
            cartesian_compliance(&jn, &k6, Point3::origin()),
            Err(IsotropyError::NonFinite { what: "jacobian" })
        ));
        assert!(matches!(
            cartesian_compliance_general(&j, &DMatrix::zeros(6, 6), Point3::origin()),
            Err(IsotropyError::Singular { .. })
        ));
    }
}
