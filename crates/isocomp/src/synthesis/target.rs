//! The requested isotropic compliance and its 6×6 target matrices (Verotti et al. 2016 eq. 20, 39–49).

use super::{IsotropyKind, SynthesisParams};
use crate::mapping::assemble;
use crate::IsotropyError;
use nalgebra::{Matrix3, Matrix6, Point3, Vector3};
use screw_core::{skew, Compliance, Stiffness, Wrench};

/// What to synthesise: the kind of isotropy, the coefficients `c_d` (m/N) and `c_r` (rad/(N m)), the task wrench
/// of the screw kinds, the twist-axis offset `r` of the plain screw kind, and the tool point.
///
/// * The **task wrench** is a physical force system in base coordinates, referred to its own point
///   ([`Wrench::point`], base coordinates): synthesis moves it to the tool point `P` and reads its pitch
///   `λ = f·m_P / |f|²` and axis point `p = f × m_P / |f|²` (relative to `P`).
/// * The **twist-axis offset** `r` (base axes, relative to `P`, metres) places the twist axis of the plain
///   [`IsotropyKind::Screw`] kind; it must be perpendicular to the task force (see
///   [`SynthesisParams::project_offset`]). Screw-A uses `r = p`, screw-B `r = p = 0`.
/// * The **tool point** is in tip-frame coordinates (default the tip origin, frame `n`).
///
/// ```
/// use isocomp::synthesis::{IsotropyKind, Target};
/// use nalgebra::{Point3, Vector3};
/// use screw_core::Wrench;
/// let local = Target::local(2.0e-3, 1.7e-3);
/// assert_eq!(local.kind, IsotropyKind::Local);
/// let w = Wrench::new(Vector3::z(), Vector3::z() * 0.05, Point3::origin());
/// let a = Target::screw_a(2.0e-3, 1.7e-3, w).with_tool_point(Point3::new(0.0, 0.0, 0.1));
/// assert_eq!(a.tool_point.z, 0.1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The kind of isotropic compliance.
    pub kind: IsotropyKind,
    /// Translational compliance `c_d`, m/N (> 0).
    pub c_d: f64,
    /// Rotational compliance `c_r`, rad/(N m) (> 0).
    pub c_r: f64,
    /// The task wrench (required by the screw kinds, ignored by [`IsotropyKind::Local`]).
    pub wrench: Option<Wrench>,
    /// The twist-axis offset `r` of [`IsotropyKind::Screw`] (ignored by the other kinds), base axes, metres.
    pub twist_axis_offset: Vector3<f64>,
    /// The tool point in tip-frame coordinates.
    pub tool_point: Point3<f64>,
}

impl Target {
    /// Local isotropic compliance `C = diag(c_d I, c_r I)` (eq. 20).
    pub fn local(c_d: f64, c_r: f64) -> Self {
        Self {
            kind: IsotropyKind::Local,
            c_d,
            c_r,
            wrench: None,
            twist_axis_offset: Vector3::zeros(),
            tool_point: Point3::origin(),
        }
    }

    /// Screw isotropic compliance (eq. 39–40) for the task wrench `wrench`, twist axis offset `r` from `P`.
    pub fn screw(c_d: f64, c_r: f64, wrench: Wrench, r: Vector3<f64>) -> Self {
        Self {
            kind: IsotropyKind::Screw,
            wrench: Some(wrench),
            twist_axis_offset: r,
            ..Self::local(c_d, c_r)
        }
    }

    /// Screw-A (task screw) isotropic compliance (eq. 46–47): twist axis on the wrench axis, `r = p`.
    pub fn screw_a(c_d: f64, c_r: f64, wrench: Wrench) -> Self {
        Self {
            kind: IsotropyKind::ScrewA,
            wrench: Some(wrench),
            ..Self::local(c_d, c_r)
        }
    }

    /// Screw-B (tool screw) isotropic compliance (eq. 48–49): common axis through `P`, `r = p = 0`; the task
    /// wrench axis must pass through the tool point.
    pub fn screw_b(c_d: f64, c_r: f64, wrench: Wrench) -> Self {
        Self {
            kind: IsotropyKind::ScrewB,
            wrench: Some(wrench),
            ..Self::local(c_d, c_r)
        }
    }

    /// The same target at another tool point (tip-frame coordinates).
    pub fn with_tool_point(self, tool_point: Point3<f64>) -> Self {
        Self { tool_point, ..self }
    }
}

/// A [`Target`] resolved at a tool point `P` (base coordinates): the target stiffness and compliance and the
/// screw data they were built from.
///
/// ```
/// use isocomp::synthesis::{resolve_target, SynthesisParams, Target};
/// use nalgebra::{Matrix6, Point3};
/// let t = resolve_target(&Target::local(2e-3, 1.7e-3), Point3::origin(), &SynthesisParams::default()).unwrap();
/// assert!((t.stiffness.matrix * t.compliance.matrix - Matrix6::identity()).norm() < 1e-12);
/// assert_eq!(t.stiffness.matrix[(0, 0)], 500.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedTarget {
    /// The target stiffness `K_target` at `P`.
    pub stiffness: Stiffness,
    /// The target compliance `C_target = K_target⁻¹` at `P`.
    pub compliance: Compliance,
    /// The task wrench moved to `P` (screw kinds).
    pub wrench: Option<Wrench>,
    /// The task wrench pitch `λ`, metres (screw kinds).
    pub wrench_pitch: Option<f64>,
    /// The wrench axis point `p` relative to `P` (screw kinds).
    pub wrench_axis_offset: Option<Vector3<f64>>,
    /// The twist-axis offset `r` actually used (after projection, if requested), relative to `P`.
    pub twist_axis_offset: Option<Vector3<f64>>,
    /// The twist pitch `ν = c_d / (c_r λ)` (eq. 43), metres (screw kinds).
    pub twist_pitch: Option<f64>,
}

/// `[νI + S(r)]⁻¹ = (ν² I − ν S(r) + r rᵀ) / (ν (ν² + |r|²))`, exact for every `ν ≠ 0` (the eigenvalues of
/// `νI + S(r)` are `ν` and `ν ± i|r|`).
fn inv_nu_plus_skew(nu: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * (nu * nu) - skew(r) * nu + r * r.transpose())
        / (nu * (nu * nu + r.norm_squared()))
}

/// Check a coefficient: finite and positive.
fn check_coefficient(what: &'static str, value: f64) -> Result<(), IsotropyError> {
    if !value.is_finite() {
        Err(IsotropyError::NonFinite { what })
    } else if value <= 0.0 {
        Err(IsotropyError::NonPositive { what, value })
    } else {
        Ok(())
    }
}

/// Resolve `target` at the tool point `point` (base coordinates): validate it and build
///
/// ```text
/// local, screw-B:   K = diag(I / c_d, I / c_r)                                    (eq. 49)
/// screw, screw-A:   K = blockdiag( (ν / c_d) [S(r) + ν I]⁻¹ , 1/(c_r λ) [S(p) + λ I] )   (eq. 40, 47)
///                   C = blockdiag( (c_d / ν) [S(r) + ν I] ,  c_r λ [S(p) + λ I]⁻¹ )   (eq. 39 with S_p, 46)
///                   ν = c_d / (c_r λ)  (eq. 43);  screw-A: r = p
/// ```
///
/// with `λ`, `p` the pitch and axis point (relative to `P`) of the task wrench moved to `P`.
///
/// # Errors
/// [`IsotropyError::NonFinite`] / [`IsotropyError::NonPositive`] for `c_d`, `c_r`, the wrench or `r`;
/// for the screw kinds [`IsotropyError::MissingTaskWrench`], [`IsotropyError::ZeroWrench`],
/// [`IsotropyError::PureCouple`], [`IsotropyError::ZeroPitch`] (`|λ| ≤ pitch_tol`); for screw
/// [`IsotropyError::OffsetNotPerpendicular`] (`|r·f̂| > offset_tol`, unless `project_offset`); for screw-B
/// [`IsotropyError::AxisNotThroughPoint`] (`|p| > point_tol`).
pub fn resolve_target(
    target: &Target,
    point: Point3<f64>,
    params: &SynthesisParams,
) -> Result<ResolvedTarget, IsotropyError> {
    check_coefficient("c_d", target.c_d)?;
    check_coefficient("c_r", target.c_r)?;
    if !point.coords.iter().all(|x| x.is_finite()) {
        return Err(IsotropyError::NonFinite { what: "tool point" });
    }
    let (c_d, c_r) = (target.c_d, target.c_r);
    // Subnormal coefficients have no finite reciprocal: K_target = diag(I / c_d, I / c_r) would be infinite.
    for (what, value) in [("c_d", c_d), ("c_r", c_r)] {
        if !(1.0 / value).is_finite() {
            return Err(IsotropyError::NonFinite { what });
        }
    }
    let local = |wrench, lambda, p, r, nu| {
        let k = assemble(
            &(Matrix3::identity() / c_d),
            &Matrix3::zeros(),
            &Matrix3::zeros(),
            &(Matrix3::identity() / c_r),
        );
        let c = assemble(
            &(Matrix3::identity() * c_d),
            &Matrix3::zeros(),
            &Matrix3::zeros(),
            &(Matrix3::identity() * c_r),
        );
        ResolvedTarget {
            stiffness: Stiffness::new(k, point),
            compliance: Compliance::new(c, point),
            wrench,
            wrench_pitch: lambda,
            wrench_axis_offset: p,
            twist_axis_offset: r,
            twist_pitch: nu,
        }
    };
    if target.kind == IsotropyKind::Local {
        return Ok(local(None, None, None, None, None));
    }
    let w = target
        .wrench
        .ok_or(IsotropyError::MissingTaskWrench { kind: target.kind })?;
    if !w.is_finite() {
        return Err(IsotropyError::NonFinite {
            what: "task wrench",
        });
    }
    let w = w.at(point);
    let f_norm = w.linear.norm();
    if f_norm == 0.0 {
        return Err(if w.angular.norm() == 0.0 {
            IsotropyError::ZeroWrench
        } else {
            IsotropyError::PureCouple
        });
    }
    // Divide by |f| twice (not |f|²) so that tiny forces do not underflow; see screw_core::screw.
    let f_hat = w.linear / f_norm;
    let lambda = f_hat.dot(&w.angular) / f_norm;
    let p = f_hat.cross(&w.angular) / f_norm;
    if !lambda.is_finite() || !p.iter().all(|x| x.is_finite()) {
        // |f| is negligible against |m|: a couple in all but name.
        return Err(IsotropyError::PureCouple);
    }
    if lambda.abs() <= params.pitch_tol {
        return Err(IsotropyError::ZeroPitch {
            pitch: lambda,
            tol: params.pitch_tol,
        });
    }
    let nu = c_d / (c_r * lambda);
    let r = match target.kind {
        IsotropyKind::Screw => {
            let r = target.twist_axis_offset;
            if !r.iter().all(|x| x.is_finite()) {
                return Err(IsotropyError::NonFinite {
                    what: "twist axis offset",
                });
            }
            let along = r.dot(&f_hat);
            if along.abs() > params.offset_tol {
                if params.project_offset {
                    r - f_hat * along
                } else {
                    return Err(IsotropyError::OffsetNotPerpendicular { along });
                }
            } else {
                r
            }
        }
        IsotropyKind::ScrewA => p,
        IsotropyKind::ScrewB => {
            if p.norm() > params.point_tol {
                return Err(IsotropyError::AxisNotThroughPoint { distance: p.norm() });
            }
            // eq. 48–49: with r = p = 0 the screw target is the local one.
            return Ok(local(
                Some(w),
                Some(lambda),
                Some(Vector3::zeros()),
                Some(Vector3::zeros()),
                Some(nu),
            ));
        }
        IsotropyKind::Local => Vector3::zeros(),
    };
    let k_tt = inv_nu_plus_skew(nu, &r) * (nu / c_d);
    let k_rr = (skew(&p) + Matrix3::identity() * lambda) / (c_r * lambda);
    let c_tt = (skew(&r) + Matrix3::identity() * nu) * (c_d / nu);
    let c_rr = inv_nu_plus_skew(lambda, &p) * (c_r * lambda);
    let zero = Matrix3::zeros();
    let k: Matrix6<f64> = assemble(&k_tt, &zero, &zero, &k_rr);
    let c: Matrix6<f64> = assemble(&c_tt, &zero, &zero, &c_rr);
    // Extreme but finite c_d, c_r, λ or offsets overflow the screw blocks: refuse an infinite target.
    if !k.iter().chain(c.iter()).all(|x| x.is_finite()) {
        return Err(IsotropyError::NonFinite {
            what: "screw target (overflow)",
        });
    }
    // The closed forms are exact inverses, but a task axis very far from P against its pitch (found by the
    // Python robustness draws: |f| = 1e-131 N, λ = 1e131 m) makes the blocks so ill-conditioned that the target
    // cannot be realised in f64: K_target C_target is not I, or cond(K_target) is beyond what J (Jᵀ K_target J)⁻¹
    // Jᵀ can reproduce, and a synthesis from it would silently realise another compliance (report residual
    // 1.0). Refused, with the bound ‖K‖_F ‖C‖_F of the blocks' condition numbers.
    let id = Matrix3::identity();
    let mismatch = (k_tt * c_tt - id).amax().max((k_rr * c_rr - id).amax());
    let cond = (k_tt.norm() * c_tt.norm()).max(k_rr.norm() * c_rr.norm());
    if mismatch.is_nan() || mismatch > TARGET_INVERSE_TOL || cond.is_nan() || cond > TARGET_MAX_COND
    {
        return Err(IsotropyError::Singular {
            what: "screw target (ill-conditioned: extreme pitch or axis offset)",
            cond: if cond.is_nan() { f64::INFINITY } else { cond },
        });
    }
    Ok(ResolvedTarget {
        stiffness: Stiffness::new(k, point),
        compliance: Compliance::new(c, point),
        wrench: Some(w),
        wrench_pitch: Some(lambda),
        wrench_axis_offset: Some(p),
        twist_axis_offset: Some(r),
        twist_pitch: Some(nu),
    })
}

/// Largest entry of `K_target C_target − I` (per 3×3 block) accepted for a screw target.
const TARGET_INVERSE_TOL: f64 = 1e-8;

/// Largest condition bound `‖K‖_F ‖C‖_F` of a screw target's blocks accepted: `1e12`, so that the target's own
/// rounding (`ε cond ≈ 2e-4` at the bound) cannot swamp the realised compliance. The targets of sensible task
/// screws are far below (`(ν² + |r|²)/ν²` and `(λ² + |p|²)/λ²`: below 1e3 for |p|, |r| ≤ 0.3 m, |λ| ≥ 0.01 m).
const TARGET_MAX_COND: f64 = 1e12;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unrepresentable_screw_target_is_refused() {
        // |f| = 1e-131 N against |m| = 1 N m: pitch 1.2e131 m, axis 1e131 m away from P.
        let w = Wrench::new(
            Vector3::new(0.0, 8.359711814724833e-132, 1.6469422290271415e-264),
            Vector3::new(0.0, 1.0, 0.0),
            Point3::origin(),
        );
        let t = Target::screw_a(2e-3, 1.7e-3, w);
        let e = resolve_target(&t, Point3::origin(), &SynthesisParams::default()).unwrap_err();
        assert!(
            matches!(e, IsotropyError::Singular { what, cond } if what.starts_with("screw target") && cond > 1e100),
            "{e:?}"
        );
    }

    #[test]
    fn closed_form_inverse() {
        let r = Vector3::new(0.3, -0.2, 0.7);
        for nu in [-2.0, -0.1, 0.05, 3.0] {
            let m = skew(&r) + Matrix3::identity() * nu;
            assert!((m * inv_nu_plus_skew(nu, &r) - Matrix3::identity()).norm() < 1e-12);
        }
    }

    #[test]
    fn screw_target_is_inverse_pair_and_non_symmetric() {
        let w = Wrench::new(
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.2, 0.05, 0.0),
            Point3::origin(),
        );
        let t = Target::screw(2e-3, 1.7e-3, w, Vector3::new(0.0, 0.0, 0.1));
        let rt = resolve_target(&t, Point3::origin(), &SynthesisParams::default()).unwrap();
        let prod = rt.stiffness.matrix * rt.compliance.matrix;
        assert!((prod - Matrix6::identity()).norm() < 1e-12);
        let k = rt.stiffness.matrix;
        assert!((k - k.transpose()).norm() > 1e-3 * k.norm());
        assert!((rt.twist_pitch.unwrap() * rt.wrench_pitch.unwrap() - 2e-3 / 1.7e-3).abs() < 1e-12);
    }
}
