//! The self-motion (null-space) stiffness of a redundant arm (`n > 6`) as a design parameter.
//!
//! For `n > 6` the target compliance fixes only part of the joint stiffness. Take an orthonormal basis `N`
//! (`n × (n−6)`) of the null space of `J` and the joint-space basis `T = [J⁺, N]` (`J T = [I, 0]`,
//! `T⁻¹ = [J; Nᵀ]`). In it a total joint stiffness `k` has the blocks
//!
//! ```text
//! k̃ = Tᵀ k T = [[k₁₁, k₁₂], [k₂₁, k₂₂]],     k₂₂ = Nᵀ k N   (the self-motion stiffness)
//! C = J k⁻¹ Jᵀ = (k₁₁ − k₁₂ k₂₂⁻¹ k₂₁)⁻¹      (the tool compliance: a Schur complement)
//! ```
//!
//! so `C = C_target` leaves `k₂₂` free, as long as `k₁₁ = K_target + k₁₂ k₂₂⁻¹ k₂₁`.
//!
//! * **Parallel** (`k = k_p + k_c`): the control keeps the passive coupling `k₁₂ = J⁺ᵀ k_p N` (it adds no
//!   coupling of its own between tool and self-motion) and sets `k₂₂ = K_n`. With `S = Nᵀ k_p N` (the
//!   self-motion stiffness of the default synthesis) and `U = k_p N − N S` (`= Jᵀ k₁₂`, in the row space of
//!   `J`) the joint control is
//!   `k_c(K_n) = k_c + U (K_n⁻¹ − S⁻¹) Uᵀ + N (K_n − S) Nᵀ`.
//!   `Nᵀ U = 0`, so `Nᵀ (k_p + k_c(K_n)) N = K_n`; the Schur complement stays `K_target`, so `C = C_target`;
//!   and the total `k̃` is positive definite whenever `K_n` and the (symmetric) target are.
//! * **Serial** (total joint compliance `c = k_p⁻¹ + c_c,joint`): the null-space term
//!   `c_c,joint(K_n) = c_c,joint + N (K_n⁻¹ − S_c⁻¹) Nᵀ`, with `S_c` the self-motion stiffness of the default
//!   serial synthesis, leaves `J c Jᵀ = C_target` (`J N = 0`) and the coupling `J c N` unchanged, and makes
//!   the Schur complement `(Nᵀ c N − Nᵀ c Jᵀ C⁻¹ J c N)⁻¹ = Nᵀ c⁻¹ N` equal to `K_n`. It is defined for
//!   every symmetric positive definite `K_n`; when `K_n` is stiffer than `S_c` the added null-space control
//!   compliance is negative (a series controller that stiffens the self-motion beyond the default), as
//!   `C_c = C_target − C_p` itself may be indefinite in the paper's serial arrangement.
//!
//! Under a tool wrench `w` the joints move by `δq = k⁻¹ Jᵀ w`, whose self-motion part is
//! `Nᵀ δq = −k₂₂⁻¹ k₂₁ C w` (the elbow drift): with the parallel choice above it is `−K_n⁻¹ Uᵀ J⁺ C w`,
//! inversely proportional to the self-motion stiffness ([`self_motion_drift`]).
//!
//! ```
//! use isocomp::examples;
//! use isocomp::mapping::JointStiffness;
//! use isocomp::classify::ClassifyParams;
//! use isocomp::synthesis::{synthesize, Arrangement, NullspaceStiffness, SynthesisParams, Target};
//! let panda = examples::panda();
//! let kp = JointStiffness::diagonal(&panda.kp).unwrap();
//! let params = SynthesisParams {
//!     nullspace_stiffness: Some(NullspaceStiffness::Scalar(2000.0)),
//!     ..Default::default()
//! };
//! let s = synthesize(&panda.arm, &panda.q, &kp, &Target::local(panda.cd, panda.cr),
//!     Arrangement::Parallel, &params).unwrap();
//! let report = s.report(&ClassifyParams::default()).unwrap();
//! let kn = report.self_motion_stiffness.as_ref().unwrap();
//! assert!((kn[(0, 0)] - 2000.0).abs() < 1e-9 * 2000.0);
//! assert!(report.target_residual < 1e-12);
//! ```

use crate::IsotropyError;
use nalgebra::{DMatrix, DVector, Dim, Matrix, Matrix6xX, Storage, QR};

/// The requested self-motion stiffness `K_n = Nᵀ k N` of a redundant arm, N·m/rad (for revolute joints).
///
/// ```
/// use isocomp::synthesis::NullspaceStiffness;
/// let kn = NullspaceStiffness::Scalar(20.0).resolve(1).unwrap();
/// assert_eq!(kn[(0, 0)], 20.0);
/// assert!(NullspaceStiffness::Scalar(-1.0).resolve(1).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum NullspaceStiffness {
    /// `K_n = k_n I` (`k_n > 0`).
    Scalar(f64),
    /// A symmetric positive definite `(n−6) × (n−6)` matrix, in the coordinates of [`null_basis`].
    Matrix(DMatrix<f64>),
}

impl NullspaceStiffness {
    /// The matrix `K_n` for a null space of dimension `dim = n − 6`, validated.
    ///
    /// # Errors
    /// [`IsotropyError::DimensionMismatch`] when `dim = 0` (a 6-joint arm has no self-motion) or the matrix is
    /// not `dim × dim`; [`IsotropyError::NonFinite`]; [`IsotropyError::NonPositive`] for a scalar `≤ 0`;
    /// [`IsotropyError::NotPositiveDefinite`] for a matrix that is not symmetric (relative `1e-12`) positive
    /// definite.
    pub fn resolve(&self, dim: usize) -> Result<DMatrix<f64>, IsotropyError> {
        if dim == 0 {
            return Err(IsotropyError::DimensionMismatch {
                what: "self-motion stiffness (the arm has no self-motion: n - 6 = 0)",
                expected: 0,
                found: match self {
                    Self::Scalar(_) => 1,
                    Self::Matrix(m) => m.nrows(),
                },
            });
        }
        match self {
            Self::Scalar(k) => {
                if !k.is_finite() {
                    return Err(IsotropyError::NonFinite {
                        what: "self-motion stiffness",
                    });
                }
                if *k <= 0.0 {
                    return Err(IsotropyError::NonPositive {
                        what: "self-motion stiffness",
                        value: *k,
                    });
                }
                Ok(DMatrix::from_diagonal_element(dim, dim, *k))
            }
            Self::Matrix(m) => {
                if m.nrows() != dim || m.ncols() != dim {
                    return Err(IsotropyError::DimensionMismatch {
                        what: "self-motion stiffness (n - 6) x (n - 6)",
                        expected: dim,
                        found: if m.nrows() != dim {
                            m.nrows()
                        } else {
                            m.ncols()
                        },
                    });
                }
                if !m.iter().all(|x| x.is_finite()) {
                    return Err(IsotropyError::NonFinite {
                        what: "self-motion stiffness",
                    });
                }
                let asym = (m - m.transpose()).norm();
                if asym > 1e-12 * m.norm() || m.clone().cholesky().is_none() {
                    return Err(IsotropyError::NotPositiveDefinite {
                        what: "self-motion stiffness",
                    });
                }
                Ok((m + m.transpose()) * 0.5)
            }
        }
    }
}

/// An orthonormal basis `N` (`n × (n−6)`) of the null space of a rank-6 `J` (6 × n), from the Householder QR
/// of `Jᵀ`: the last `n − 6` columns of the full `Q`. Backward stable (`‖J N‖ ≈ ε ‖J‖`). The sign of each
/// column is that of the factorisation; every quantity of this module is invariant under it.
///
/// ```
/// use isocomp::synthesis::null_basis;
/// use nalgebra::Matrix6xX;
/// let j = Matrix6xX::from_fn(7, |r, c| ((r * 7 + c) as f64 * 0.7).sin());
/// let n = null_basis(&j);
/// assert_eq!(n.shape(), (7, 1));
/// assert!((&j * &n).norm() < 1e-14 && (n.norm() - 1.0).abs() < 1e-14);
/// ```
pub fn null_basis(j: &Matrix6xX<f64>) -> DMatrix<f64> {
    let n = j.ncols();
    let qr = QR::new(DMatrix::from_iterator(n, 6, j.transpose().iter().copied()));
    // Qᵀ I = Qᵀ; its last n − 6 rows are the null-space basis (transposed).
    let mut qt = DMatrix::identity(n, n);
    qr.q_tr_mul(&mut qt);
    qt.rows(6, n.saturating_sub(6)).transpose()
}

/// `Nᵀ k N`, the self-motion stiffness of the total joint stiffness `k` (`n × n`), symmetrised when `k` is.
///
/// ```
/// use isocomp::synthesis::self_motion_stiffness;
/// use nalgebra::DMatrix;
/// let n = DMatrix::from_column_slice(2, 1, &[0.6, 0.8]);
/// let k = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![10.0, 20.0]));
/// assert!((self_motion_stiffness(&n, &k)[(0, 0)] - (0.36 * 10.0 + 0.64 * 20.0)).abs() < 1e-12);
/// ```
pub fn self_motion_stiffness(basis: &DMatrix<f64>, k: &DMatrix<f64>) -> DMatrix<f64> {
    basis.transpose() * k * basis
}

/// The self-motion coordinates `Nᵀ δq` of the joint displacement `δq = k⁻¹ Jᵀ w` under a tool wrench `w`
/// (linear-first, at the tool point), for a total joint stiffness `k`: the elbow drift of a redundant arm.
///
/// # Errors
/// [`IsotropyError::Singular`] when `k` is singular; [`IsotropyError::DimensionMismatch`] for sizes.
///
/// ```
/// use isocomp::synthesis::self_motion_drift;
/// use nalgebra::{DMatrix, Matrix6xX, DVector};
/// let j = Matrix6xX::from_fn(7, |r, c| if r == c { 1.0 } else { 0.0 }); // joint 7 moves nothing
/// let n = DMatrix::from_fn(7, 1, |r, _| if r == 6 { 1.0 } else { 0.0 });
/// let mut k = DMatrix::identity(7, 7) * 100.0;
/// k[(0, 6)] = 10.0; k[(6, 0)] = 10.0; // the self-motion couples with joint 1
/// let w = DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
/// let drift = self_motion_drift(&j, &n, &k, &w).unwrap();
/// assert!((drift[0] - (-10.0 / (100.0 * 100.0 - 100.0))).abs() < 1e-15);
/// ```
pub fn self_motion_drift(
    j: &Matrix6xX<f64>,
    basis: &DMatrix<f64>,
    k: &DMatrix<f64>,
    w: &DVector<f64>,
) -> Result<DVector<f64>, IsotropyError> {
    let n = j.ncols();
    for (what, found) in [
        ("wrench", w.len()),
        ("total joint stiffness", k.nrows()),
        ("null basis rows", basis.nrows()),
    ] {
        let expected = if what == "wrench" { 6 } else { n };
        if found != expected {
            return Err(IsotropyError::DimensionMismatch {
                what,
                expected,
                found,
            });
        }
    }
    let tau = j.transpose() * w;
    let dq = k.clone().lu().solve(&tau).ok_or(IsotropyError::Singular {
        what: "total joint stiffness",
        cond: f64::INFINITY,
    })?;
    Ok(basis.transpose() * dq)
}

/// The parallel arrangement's joint control with the self-motion stiffness `kn` (module docs):
/// `k_c + U (K_n⁻¹ − S⁻¹) Uᵀ + N (K_n − S) Nᵀ`, `S = Nᵀ k_p N`, `U = k_p N − N S`.
pub(crate) fn parallel_control(
    kc_joint: &DMatrix<f64>,
    kp_joint: &DMatrix<f64>,
    basis: &DMatrix<f64>,
    kn: &DMatrix<f64>,
) -> Result<DMatrix<f64>, IsotropyError> {
    let kp_n = kp_joint * basis;
    let s = sym(&(basis.transpose() * &kp_n));
    let u = &kp_n - basis * &s;
    let delta = spd_inverse(kn, "self-motion stiffness")? - spd_inverse(&s, "N^T k_p N")?;
    Ok(kc_joint + &u * delta * u.transpose() + basis * (kn - &s) * basis.transpose())
}

/// The serial arrangement's joint control compliance with the self-motion stiffness `kn` (module docs):
/// `c_c,joint + N (K_n⁻¹ − S_c⁻¹) Nᵀ`, `S_c = Nᵀ (k_p⁻¹ + c_c,joint)⁻¹ N` the default's.
pub(crate) fn serial_control_compliance(
    cc_joint: &DMatrix<f64>,
    default_total_stiffness: &DMatrix<f64>,
    basis: &DMatrix<f64>,
    kn: &DMatrix<f64>,
) -> Result<DMatrix<f64>, IsotropyError> {
    let s_c = sym(&self_motion_stiffness(basis, default_total_stiffness));
    let delta = spd_inverse(kn, "self-motion stiffness")?
        - spd_inverse(&s_c, "default self-motion stiffness")?;
    Ok(cc_joint + basis * delta * basis.transpose())
}

fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

fn spd_inverse<R: Dim, C: Dim, S: Storage<f64, R, C>>(
    m: &Matrix<f64, R, C, S>,
    what: &'static str,
) -> Result<DMatrix<f64>, IsotropyError> {
    let m = DMatrix::from_iterator(m.nrows(), m.ncols(), m.iter().copied());
    m.cholesky()
        .map(|c| c.inverse())
        .ok_or(IsotropyError::NotPositiveDefinite { what })
}
