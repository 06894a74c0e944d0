//! The report that comes with every synthesis: what a user should check before trusting a control stiffness.

use super::{Arrangement, IsotropyKind, ResolvedTarget};
use crate::classify::{classify, Classification, ClassifyParams};
use crate::IsotropyError;
use nalgebra::{DMatrix, DVector, Matrix6, Vector3};
use screw_core::{Compliance, Wrench};
use std::fmt;

/// Relative size `‖skew(M)‖_F / ‖M‖_F` above which a control stiffness is called non-conservative.
/// Far above the rounding asymmetry (≈1e-15) of a synthesis from symmetric data.
pub const NON_CONSERVATIVE_TOL: f64 = 1e-9;

/// One check of the report: a wrench of the kind's class applied at `P` and the verdict on its twist.
///
/// ```
/// use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
/// use isocomp::mapping::JointStiffness;
/// # let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
/// # let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
/// # let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
/// # let puma = screw_core::SerialChain::from_dh(&d, &a, &alpha).unwrap();
/// # let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
/// # let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap();
/// let s = synthesize(&puma, &q, &kp, &Target::local(2e-3, 1.7e-3), Arrangement::Parallel, &SynthesisParams::default()).unwrap();
/// let report = s.report(&isocomp::classify::ClassifyParams::default()).unwrap();
/// let fx = &report.checks[0];
/// assert_eq!(fx.label, "f_x");
/// assert!(fx.holds && fx.angle_deg.unwrap() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisCheck {
    /// Which wrench: `f_x` … `m_z` (unit force / moment at `P`) for the local kind; `task` and `x`, `y`, `z`
    /// (unit force along that axis, on the task wrench's axis point with its pitch `λ`) for the screw kinds.
    pub label: &'static str,
    /// The full classification of the twist this wrench produces on the realised compliance.
    pub classification: Classification,
    /// Whether the kind's property holds.
    pub holds: bool,
    /// The largest angle behind the verdict, degrees: local `max(∠(f, δp), ∠(m, δθ))`, screw kinds the angle
    /// between the axes. `None` when the vectors involved are zero (two zero vectors count as parallel).
    pub angle_deg: Option<f64>,
    /// The distance behind the verdict, metres: screw-A the distance between the axes, screw-B the larger
    /// distance from `P` to either axis; `None` for local and screw.
    pub distance: Option<f64>,
}

/// The Frobenius norms of a square matrix and of its symmetric and skew-symmetric parts.
///
/// ```
/// use isocomp::synthesis::SymSkew;
/// use nalgebra::DMatrix;
/// let s = SymSkew::of(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, 1.0]));
/// assert!((s.skew_norm - 2f64.sqrt()).abs() < 1e-15);
/// assert!(s.relative_skew() > 0.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymSkew {
    /// `‖M‖_F`.
    pub norm: f64,
    /// `‖(M + Mᵀ)/2‖_F`.
    pub sym_norm: f64,
    /// `‖(M − Mᵀ)/2‖_F`.
    pub skew_norm: f64,
}

impl SymSkew {
    /// The split of `m` (square).
    pub fn of(m: &DMatrix<f64>) -> Self {
        let mt = m.transpose();
        Self {
            norm: m.norm(),
            sym_norm: ((m + &mt) * 0.5).norm(),
            skew_norm: ((m - &mt) * 0.5).norm(),
        }
    }

    /// The split of a 6×6 matrix.
    pub fn of6(m: &Matrix6<f64>) -> Self {
        Self {
            norm: m.norm(),
            sym_norm: ((m + m.transpose()) * 0.5).norm(),
            skew_norm: ((m - m.transpose()) * 0.5).norm(),
        }
    }

    /// `‖skew‖ / ‖M‖` (0 for the zero matrix).
    pub fn relative_skew(&self) -> f64 {
        if self.norm > 0.0 {
            self.skew_norm / self.norm
        } else {
            0.0
        }
    }
}

/// What a user should check before trusting a synthesised control, computed on demand by
/// [`super::Synthesis::report`].
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The kind that was synthesised.
    pub kind: IsotropyKind,
    /// The arrangement of control and passive stiffness.
    pub arrangement: Arrangement,
    /// The number of joints.
    pub dof: usize,
    /// `cond(J)` at the tool point (2-norm, SI units).
    pub jacobian_cond: f64,
    /// `‖C − C_target‖_F / ‖C_target‖_F`, with `C` the compliance the arm actually shows when its joints carry the
    /// synthesised joint-space control (parallel: `J (k_p + k_c)⁻¹ Jᵀ`; serial: `J (k_p⁻¹ + c_c,joint) Jᵀ`).
    pub target_residual: f64,
    /// The parallelism checks on the realised compliance: unit forces and moments along each base axis at `P`
    /// (local), or the task wrench and unit forces along each axis with the task pitch on the task axis point
    /// (screw kinds).
    pub checks: Vec<AxisCheck>,
    /// Whether every check holds.
    pub all_checks_hold: bool,
    /// Eigenvalues (ascending) of the symmetric part of the total joint stiffness (parallel `k_p + k_c`,
    /// serial `(k_p⁻¹ + c_c,joint)⁻¹`).
    pub joint_sym_eigenvalues: DVector<f64>,
    /// The smallest of them.
    pub min_joint_eigenvalue: f64,
    /// `min_joint_eigenvalue > 0`: every small joint displacement stores positive work, so the static
    /// equilibrium is stable.
    ///
    /// For every target of Verotti et al. 2016 this holds in exact arithmetic, although `k_c` itself is indefinite in
    /// general: `sym(K_target)` is positive definite (`blockdiag((ν² I + r rᵀ) / (c_d (ν² + |r|²)), I / c_r)`
    /// for the screw kinds, `diag(I/c_d, I/c_r)` otherwise), so for `n = 6` the total `Jᵀ K_target J` is; for
    /// `n > 6` the parallel total adds the positive semi-definite `k_p − Jᵀ K_p J`, and the serial one is built
    /// to stay positive definite (see the [`super`] module docs). The check guards against
    /// rounding near singular postures and against controls that were modified after synthesis.
    pub stable: bool,
    /// Symmetric/skew split of the Cartesian control stiffness `K_c`.
    pub kc_cartesian: SymSkew,
    /// Symmetric/skew split of the joint control stiffness `k_c`.
    pub kc_joint: SymSkew,
    /// The control is non-conservative: `K_c` has a skew part above [`NON_CONSERVATIVE_TOL`] (relative). The screw
    /// targets are not symmetric, so their control does net work around closed paths and needs power.
    pub non_conservative: bool,
    /// Redundant arms (`n > 6`): the self-motion stiffness `Nᵀ k N` of the total joint stiffness `k` (parallel
    /// `k_p + k_c`, serial `(k_p⁻¹ + c_c,joint)⁻¹`), `N` the orthonormal null basis of `J` of
    /// [`super::null_basis`]; `None` for `n = 6`. Set by
    /// [`super::SynthesisParams::nullspace_stiffness`], or what the default synthesis leaves (parallel `Nᵀ k_p N`).
    pub self_motion_stiffness: Option<DMatrix<f64>>,
}

/// The check wrenches of a kind, at the target's point.
fn check_wrenches(kind: IsotropyKind, target: &ResolvedTarget) -> Vec<(&'static str, Wrench)> {
    let p = target.compliance.point;
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    match (
        kind,
        target.wrench,
        target.wrench_pitch,
        target.wrench_axis_offset,
    ) {
        (IsotropyKind::Local, ..) => {
            let mut out = Vec::with_capacity(6);
            for (label, e) in ["f_x", "f_y", "f_z"].into_iter().zip(axes) {
                out.push((label, Wrench::new(e, Vector3::zeros(), p)));
            }
            for (label, e) in ["m_x", "m_y", "m_z"].into_iter().zip(axes) {
                out.push((label, Wrench::new(Vector3::zeros(), e, p)));
            }
            out
        }
        (_, Some(task), Some(lambda), Some(offset)) => {
            let mut out = vec![("task", task)];
            for (label, e) in ["x", "y", "z"].into_iter().zip(axes) {
                // m = λ f + p × f: the wrench of pitch λ on the line through P + p along e.
                out.push((label, Wrench::new(e, e * lambda + offset.cross(&e), p)));
            }
            out
        }
        // resolve_target fills all screw data for the screw kinds; nothing to check otherwise.
        _ => Vec::new(),
    }
}

/// Build the report (crate-internal: [`super::Synthesis::report`] calls it).
#[allow(clippy::too_many_arguments)]
pub(crate) fn build(
    kind: IsotropyKind,
    arrangement: Arrangement,
    jacobian_cond: f64,
    target: &ResolvedTarget,
    realised: &Compliance,
    total_joint: &DMatrix<f64>,
    k_c: &Matrix6<f64>,
    kc_joint: &DMatrix<f64>,
    params: &ClassifyParams,
) -> Result<Report, IsotropyError> {
    let tc = &target.compliance.matrix;
    // Divide by the largest entry first: the Frobenius norm of entries near f64::MAX overflows (inf / inf = NaN).
    let scale = tc.amax();
    let target_residual = ((realised.matrix - tc) / scale).norm() / (tc / scale).norm();
    let mut checks = Vec::new();
    for (label, w) in check_wrenches(kind, target) {
        let c = classify(realised, &w, params)?;
        let (angle_deg, distance) = match kind {
            IsotropyKind::Local => (
                match (c.force_displacement_deg, c.moment_rotation_deg) {
                    (Some(a), Some(b)) => Some(a.max(b)),
                    (a, b) => a.or(b),
                },
                None,
            ),
            IsotropyKind::Screw => (c.axes_deg, None),
            IsotropyKind::ScrewA => (c.axes_deg, c.axes_distance),
            IsotropyKind::ScrewB => (
                c.axes_deg,
                match (c.wrench_axis_distance, c.twist_axis_distance) {
                    (Some(a), Some(b)) => Some(a.max(b)),
                    _ => None,
                },
            ),
        };
        checks.push(AxisCheck {
            label,
            classification: c,
            holds: c.holds(kind),
            angle_deg,
            distance,
        });
    }
    let all_checks_hold = checks.iter().all(|c| c.holds);
    let sym = (total_joint + total_joint.transpose()) * 0.5;
    let mut ev = sym.symmetric_eigenvalues();
    // Entries near f64::MAX overflow inside the eigen-solver: refuse rather than report NaN eigenvalues.
    if !ev.iter().all(|x| x.is_finite()) {
        return Err(IsotropyError::NonFinite {
            what: "total joint stiffness eigenvalues (overflow)",
        });
    }
    ev.as_mut_slice().sort_by(f64::total_cmp);
    let min_joint_eigenvalue = ev.iter().copied().fold(f64::INFINITY, f64::min);
    let kc_cartesian = SymSkew::of6(k_c);
    Ok(Report {
        kind,
        arrangement,
        dof: total_joint.nrows(),
        jacobian_cond,
        target_residual,
        checks,
        all_checks_hold,
        joint_sym_eigenvalues: ev,
        min_joint_eigenvalue,
        stable: min_joint_eigenvalue > 0.0,
        kc_cartesian,
        kc_joint: SymSkew::of(kc_joint),
        non_conservative: kc_cartesian.relative_skew() > NON_CONSERVATIVE_TOL,
        self_motion_stiffness: None,
    })
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.prec$}"))
}

fn opt_e(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.2e}"))
}

impl fmt::Display for Report {
    /// A human-readable table of every figure of the report.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "isotropic compliance: {:?}, {:?} arrangement, n = {}",
            self.kind, self.arrangement, self.dof
        )?;
        writeln!(
            f,
            "  cond(J)                      {:.4}",
            self.jacobian_cond
        )?;
        writeln!(
            f,
            "  |C - C_target| / |C_target|  {:.3e}",
            self.target_residual
        )?;
        writeln!(
            f,
            "  parallelism checks (angles in degrees, distances in metres): {}",
            if self.all_checks_hold {
                "all hold"
            } else {
                "SOME FAIL"
            }
        )?;
        writeln!(
            f,
            "    {:<6} {:>10} {:>10} {:>10} {:>10} {:>10}  verdict",
            "wrench", "∠(f,δp)", "∠(m,δθ)", "∠axes", "d(axes)", "ν"
        )?;
        for c in &self.checks {
            let k = &c.classification;
            writeln!(
                f,
                "    {:<6} {:>10} {:>10} {:>10} {:>10} {:>10}  {}",
                c.label,
                opt_e(k.force_displacement_deg),
                opt_e(k.moment_rotation_deg),
                opt_e(k.axes_deg),
                opt_e(k.axes_distance),
                opt(k.twist_pitch, 4),
                if c.holds { "holds" } else { "FAILS" }
            )?;
        }
        let ev: Vec<String> = self
            .joint_sym_eigenvalues
            .iter()
            .map(|x| format!("{x:.2}"))
            .collect();
        writeln!(
            f,
            "  eigenvalues of sym(total joint stiffness): [{}]",
            ev.join(", ")
        )?;
        writeln!(
            f,
            "  smallest {:.2}: {}",
            self.min_joint_eigenvalue,
            if self.stable {
                "positive definite, the controlled arm is statically stable"
            } else {
                "NOT positive definite: the controlled arm is not stable"
            }
        )?;
        writeln!(
            f,
            "  K_c: |sym| = {:.4e}, |skew| = {:.4e};  k_c: |sym| = {:.4e}, |skew| = {:.4e}",
            self.kc_cartesian.sym_norm,
            self.kc_cartesian.skew_norm,
            self.kc_joint.sym_norm,
            self.kc_joint.skew_norm
        )?;
        if self.non_conservative {
            writeln!(
                f,
                "  the control stiffness is NOT symmetric: the control is non-conservative (relative skew {:.3e})",
                self.kc_cartesian.relative_skew()
            )
        } else {
            writeln!(
                f,
                "  the control stiffness is symmetric: the control is conservative"
            )
        }
    }
}
