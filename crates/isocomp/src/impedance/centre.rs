//! The centre of compliance of a symmetric 6×6 stiffness (§VI, Lončarić).
//!
//! Write a stiffness referred to `P`, linear-first, as `K_P = [[A, B], [Bᵀ, C]]` (`A` translational, `B` the
//! coupling block, `f = A δp + B δθ`). Moving the reference point to `Q = P + d` changes only the coupling,
//! `B_Q = B + A S(d)`, and since `A S(d) + S(d) A = S((tr(A) I − A) d)` for symmetric `A`,
//!
//! ```text
//! B_Q symmetric   ⇔   (tr(A) I − A) d = −vee(B − Bᵀ)
//! ```
//!
//! which has a unique solution iff `tr(A)` is not an eigenvalue of `A` (always true for positive definite `A`).
//! At the centre, the principal axes of translational compliance are the eigenvectors of the translational
//! block of `C = K⁻¹` (a force along one produces a translation along it), those of rotational compliance the
//! eigenvectors of its rotational block (a moment about one produces a rotation about it). When the coupling
//! block at the centre vanishes (e.g. the family of eq. 15 at `H_v`) these are also the eigenvectors of `A`, `C`.

use super::frames::check_finite;
use super::ImpedanceError;
use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use screw_core::{Compliance, Stiffness};

/// Relative tolerance on `‖K − Kᵀ‖ / ‖K‖` accepted by [`centre_of_compliance`].
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// Relative threshold below which `tr(A) I − A` (or `K`) counts as singular in [`centre_of_compliance`].
pub const SINGULARITY_TOLERANCE: f64 = 1e-12;

/// The centre of compliance of a stiffness and its principal axes there.
///
/// Axis matrices hold unit eigenvectors as columns, ordered by ascending compliance, right-handed.
#[derive(Debug, Clone, PartialEq)]
pub struct CentreOfCompliance {
    /// The point (same coordinates as the input stiffness's point) at which the coupling block is symmetric.
    pub point: Point3<f64>,
    /// The stiffness referred to the centre.
    pub stiffness: Stiffness,
    /// The (symmetric) coupling block `B` at the centre; zero iff elasticity decouples completely there.
    pub coupling: Matrix3<f64>,
    /// Principal axes of translational compliance (columns).
    pub translational_axes: Matrix3<f64>,
    /// The principal translational compliances [m/N] along them (eigenvalues of `C_tt`).
    pub translational_compliances: Vector3<f64>,
    /// Principal axes of rotational compliance (columns).
    pub rotational_axes: Matrix3<f64>,
    /// The principal rotational compliances [rad/(N·m)] about them (eigenvalues of `C_rr`).
    pub rotational_compliances: Vector3<f64>,
}

/// Sorted (ascending), right-handed eigen-decomposition of a symmetric 3×3 matrix.
fn sorted_eigen(m: &Matrix3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let eig = SymmetricEigen::new(*m);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let mut axes = Matrix3::zeros();
    let mut values = Vector3::zeros();
    for (k, &i) in idx.iter().enumerate() {
        axes.set_column(k, &eig.eigenvectors.column(i));
        values[k] = eig.eigenvalues[i];
    }
    if axes.determinant() < 0.0 {
        let c = -axes.column(2);
        axes.set_column(2, &c);
    }
    (axes, values)
}

/// The centre of compliance of the symmetric stiffness `k` and its principal axes of compliance (§VI).
///
/// # Errors
/// [`ImpedanceError::NonFinite`]; [`ImpedanceError::NotSymmetric`] if `‖K − Kᵀ‖ > 1e-9 ‖K‖`;
/// [`ImpedanceError::NoUniqueCentre`] if `tr(A)` is an eigenvalue of the translational block `A`;
/// [`ImpedanceError::Singular`] if `K` is singular (no compliance, so no principal compliances).
///
/// ```
/// use nalgebra::{Matrix3, Matrix6, Point3, Vector3};
/// use screw_core::Stiffness;
/// use isocomp::impedance::centre_of_compliance;
/// // Decoupled at c = (0.1, 0.2, 0.3); seen from the origin the coupling is not symmetric.
/// let k_c = Matrix6::from_diagonal(&nalgebra::Vector6::new(100.0, 200.0, 300.0, 1.0, 2.0, 3.0));
/// let c = Point3::new(0.1, 0.2, 0.3);
/// let k0 = Stiffness::new(k_c, c).at(Point3::origin());
/// let cc = centre_of_compliance(&k0).unwrap();
/// assert!((cc.point - c).norm() < 1e-12);
/// assert!((cc.translational_compliances - Vector3::new(1.0 / 300.0, 1.0 / 200.0, 0.01)).norm() < 1e-12);
/// ```
pub fn centre_of_compliance(k: &Stiffness) -> Result<CentreOfCompliance, ImpedanceError> {
    check_finite(k.matrix.iter().chain(k.point.coords.iter()), "stiffness")?;
    let norm = k.matrix.norm();
    let asymmetry = if norm > 0.0 {
        (k.matrix - k.matrix.transpose()).norm() / norm
    } else {
        0.0
    };
    if asymmetry > SYMMETRY_TOLERANCE {
        return Err(ImpedanceError::NotSymmetric {
            what: "stiffness",
            asymmetry,
        });
    }
    // Symmetrise so round-off asymmetry does not leak into the centre.
    let sym = (k.matrix + k.matrix.transpose()) * 0.5;
    let a: Matrix3<f64> = sym.fixed_view::<3, 3>(0, 0).into_owned();
    let b: Matrix3<f64> = sym.fixed_view::<3, 3>(0, 3).into_owned();
    let trace = a.trace();
    let eig = SymmetricEigen::new(a);
    let scale = eig.eigenvalues.amax().max(f64::MIN_POSITIVE);
    let (mut closest, mut gap) = (eig.eigenvalues[0], f64::INFINITY);
    for &e in eig.eigenvalues.iter() {
        if (trace - e).abs() < gap {
            gap = (trace - e).abs();
            closest = e;
        }
    }
    if gap <= SINGULARITY_TOLERANCE * scale || norm == 0.0 {
        return Err(ImpedanceError::NoUniqueCentre {
            trace,
            eigenvalue: closest,
        });
    }
    // tr(A) I − A shares A's eigenvectors, with eigenvalues tr − a_i (all away from zero, checked above).
    let skew_b = Vector3::new(
        b[(2, 1)] - b[(1, 2)],
        b[(0, 2)] - b[(2, 0)],
        b[(1, 0)] - b[(0, 1)],
    );
    let q = eig.eigenvectors;
    let rhs = q.transpose() * (-skew_b);
    let mut y = Vector3::zeros();
    for i in 0..3 {
        y[i] = rhs[i] / (trace - eig.eigenvalues[i]);
    }
    let d = q * y;
    let point = k.point + d;
    let mut at_centre = Stiffness::new(sym, k.point).at(point);
    // Exact symmetry at the centre up to round-off: enforce it so the reported blocks are symmetric.
    at_centre.matrix = (at_centre.matrix + at_centre.matrix.transpose()) * 0.5;
    let coupling: Matrix3<f64> = at_centre.matrix.fixed_view::<3, 3>(0, 3).into_owned();
    let coupling = (coupling + coupling.transpose()) * 0.5;

    let full = SymmetricEigen::new(at_centre.matrix);
    let (kmax, kmin) = (
        full.eigenvalues.amax(),
        full.eigenvalues
            .iter()
            .fold(f64::INFINITY, |m, x| m.min(x.abs())),
    );
    if kmin <= SINGULARITY_TOLERANCE * kmax {
        return Err(ImpedanceError::Singular {
            what: "stiffness",
            cond: if kmin > 0.0 {
                kmax / kmin
            } else {
                f64::INFINITY
            },
        });
    }
    let c = at_centre.try_inverse().ok_or(ImpedanceError::Singular {
        what: "stiffness",
        cond: f64::INFINITY,
    })?;
    let Compliance { matrix: cm, .. } = c;
    let (translational_axes, translational_compliances) =
        sorted_eigen(&cm.fixed_view::<3, 3>(0, 0).into_owned());
    let (rotational_axes, rotational_compliances) =
        sorted_eigen(&cm.fixed_view::<3, 3>(3, 3).into_owned());
    // Finite entries near f64::MAX overflow in the norms and products above: refuse rather than return NaN.
    if !point
        .coords
        .iter()
        .chain(at_centre.matrix.iter())
        .chain(cm.iter())
        .chain(translational_axes.iter())
        .chain(rotational_axes.iter())
        .chain(translational_compliances.iter())
        .chain(rotational_compliances.iter())
        .all(|x| x.is_finite())
    {
        return Err(ImpedanceError::NonFinite {
            what: "centre of compliance (overflow)",
        });
    }
    Ok(CentreOfCompliance {
        point,
        stiffness: at_centre,
        coupling,
        translational_axes,
        translational_compliances,
        rotational_axes,
        rotational_compliances,
    })
}
