//! The self-motion stiffness of redundant arms (`SynthesisParams::nullspace_stiffness` of the front door
//! `synthesis::synthesize`; 7 joints run the fixed-size engine, 8 the n-joint route): on random 7R and 8R
//! arms, every kind and both arrangements, the tool compliance stays the target while `Nᵀ k N` is the
//! request; the default synthesis leaves `Nᵀ k_p N` (parallel); the elbow drift under a tool wrench scales as
//! `K_n⁻¹` (parallel); the example arms meet the figures exactly; bad requests get typed errors.

use isocomp::classify::ClassifyParams;
use isocomp::examples;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    null_basis, self_motion_drift, Arrangement, IsotropyKind, NullspaceStiffness, Report,
    ResolvedTarget, SynthesisParams, Target,
};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Point3, Vector3};
use proptest::prelude::*;
use screw_core::strategies::{chain_and_posture_away_from_singularity, unit_vector3};
use screw_core::{Compliance, SerialChain, Wrench};

/// What these tests read of a synthesis: the result, its realisation and its report (both on demand).
#[derive(Debug)]
struct Synthesis {
    j: Matrix6xX<f64>,
    kp_joint: DMatrix<f64>,
    kc_joint: DMatrix<f64>,
    target: ResolvedTarget,
    c: Compliance,
    total_joint: DMatrix<f64>,
    report: Report,
}

/// The front door `synthesize`, its realisation and report.
fn synthesize(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    t: &Target,
    arrangement: Arrangement,
    p: &SynthesisParams,
) -> Result<Synthesis, IsotropyError> {
    let s = isocomp::synthesis::synthesize(arm, q, kp, t, arrangement, p)?;
    let r = s.realise()?;
    Ok(Synthesis {
        report: s.report(&ClassifyParams::default())?,
        j: s.j,
        kp_joint: s.kp_joint,
        kc_joint: s.kc_joint,
        target: s.target,
        c: r.c,
        total_joint: r.total_joint,
    })
}

/// [`synthesize`] with the self-motion stiffness `kn` requested through the parameters.
fn synthesize_with_nullspace(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    t: &Target,
    arrangement: Arrangement,
    p: &SynthesisParams,
    kn: &NullspaceStiffness,
) -> Result<Synthesis, IsotropyError> {
    let p = SynthesisParams {
        nullspace_stiffness: Some(kn.clone()),
        ..p.clone()
    };
    synthesize(arm, q, kp, t, arrangement, &p)
}

fn rel(a: &Matrix6<f64>, b: &Matrix6<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// The 2-norm condition number of a (nearly symmetric) joint stiffness.
fn cond_of(k: &DMatrix<f64>) -> f64 {
    let sv = k.clone().svd(false, false).singular_values;
    sv.max() / sv.min()
}

fn rel_d(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// A random SPD `m × m` matrix with eigenvalues in `[lo, hi]` (`Q diag Qᵀ` from a random orthogonal `Q`).
fn spd(m: usize, seed: &[f64], eig: &[f64]) -> DMatrix<f64> {
    let a = DMatrix::from_fn(m, m, |r, c| {
        seed[(r * m + c) % seed.len()] + 0.1 * (r + 2 * c) as f64
    });
    let q = a.qr().q();
    let d = DMatrix::from_diagonal(&DVector::from_iterator(
        m,
        eig.iter().copied().cycle().take(m),
    ));
    let k = &q * d * q.transpose();
    (&k + k.transpose()) * 0.5
}

fn target(kind: IsotropyKind, cd: f64, cr: f64, point: Point3<f64>, u: Vector3<f64>) -> Target {
    let w = Wrench::new(
        u,
        u * 0.05 + Vector3::new(0.01, -0.02, 0.03).cross(&u),
        point,
    );
    match kind {
        IsotropyKind::Local => Target::local(cd, cr),
        IsotropyKind::Screw => Target::screw(cd, cr, w, Vector3::zeros()),
        IsotropyKind::ScrewA => Target::screw_a(cd, cr, w),
        IsotropyKind::ScrewB => Target::screw_b(cd, cr, Wrench::new(u, u * 0.05, point)),
    }
}

fn setup(
    n: usize,
) -> impl Strategy<Value = (SerialChain, Vec<f64>, Vec<f64>, f64, f64, Vector3<f64>)> {
    (
        chain_and_posture_away_from_singularity(n, 100.0),
        prop::collection::vec(50.0..2000.0f64, n),
        -3.7..-1.7f64,
        -3.7..-1.7f64,
        unit_vector3(),
    )
        .prop_map(|((arm, q), kp, ld, lr, u)| (arm, q, kp, 10f64.powf(ld), 10f64.powf(lr), u))
}

/// Synthesize with and without the request; a legitimately singular serial `C_c` is a rejected case.
fn both(
    arm: &SerialChain,
    q: &[f64],
    kp: &[f64],
    t: &Target,
    arrangement: Arrangement,
    kn: &NullspaceStiffness,
) -> Result<Option<(Synthesis, Synthesis)>, TestCaseError> {
    let kp = JointStiffness::diagonal(kp).unwrap();
    let p = SynthesisParams::default();
    let base = synthesize(arm, q, &kp, t, arrangement, &p);
    let with = synthesize_with_nullspace(arm, q, &kp, t, arrangement, &p, kn);
    match (base, with) {
        (Ok(a), Ok(b)) => Ok(Some((a, b))),
        (Err(IsotropyError::Singular { .. }), Err(IsotropyError::Singular { .. }))
            if arrangement == Arrangement::Serial =>
        {
            Ok(None)
        }
        (a, b) => Err(TestCaseError::fail(format!(
            "{:?} / {:?}",
            a.err(),
            b.err()
        ))),
    }
}

fn kinds() -> impl Strategy<Value = (IsotropyKind, Arrangement)> {
    (
        prop::sample::select(IsotropyKind::ALL.to_vec()),
        prop::sample::select(vec![Arrangement::Parallel, Arrangement::Serial]),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// `Nᵀ k N` is the request (1e-9 relative) and the tool compliance is what the default synthesis gives
    /// (and so the target, to the default's own rounding), for a scalar or a full SPD request.
    #[test]
    fn the_request_is_met_and_the_tool_compliance_kept(
        (arm, q, kp, cd, cr, u) in (7usize..=8).prop_flat_map(setup),
        seed in prop::collection::vec(-1.0..1.0f64, 4),
        log_kn in prop::collection::vec(0.0..5.0f64, 2),
        scalar in any::<bool>(),
        (kind, arrangement) in kinds(),
    ) {
        let n = arm.dof();
        let m = n - 6;
        let eig: Vec<f64> = log_kn.iter().map(|l| 10f64.powf(*l)).collect();
        let request = if scalar {
            NullspaceStiffness::Scalar(eig[0])
        } else {
            NullspaceStiffness::Matrix(spd(m, &seed, &eig))
        };
        let point = Point3::from(arm.base_from_tip(&q).unwrap().translation.vector);
        let t = target(kind, cd, cr, point, u);
        if let Some((base, s)) = both(&arm, &q, &kp, &t, arrangement, &request)? {
            let want = request.resolve(m).unwrap();
            let got = s.report.self_motion_stiffness.clone().unwrap();
            prop_assert!(rel_d(&got, &want) <= 1e-9, "N^T k N {got} vs {want}");
            let c_t = s.target.compliance.matrix;
            // The change acts in joint space only where J does not see it: the tool compliance is the
            // default's to rounding, and as close to the target as the default is.
            // Rounding: C is realised by inverting the total joint stiffness, whose condition grows as the
            // request moves away from the default (a soft self-motion needs a stiff row-space correction).
            let base_err = rel(&base.c.matrix, &c_t);
            let bound = 1e-9 + 10.0 * base_err + 1e3 * f64::EPSILON * cond_of(&s.total_joint);
            prop_assert!(rel(&s.c.matrix, &base.c.matrix) <= bound,
                "C moved: {} > {bound}", rel(&s.c.matrix, &base.c.matrix));
            prop_assert!(s.report.target_residual <= bound);
            // The total stays positive definite for the symmetric (local) target.
            if kind == IsotropyKind::Local {
                prop_assert!(s.report.stable, "{:?}", s.report.joint_sym_eigenvalues);
            }
        }
    }

    /// The default synthesis leaves `Nᵀ k_p N` in the parallel arrangement, and requesting exactly that
    /// reproduces the default's `k_c`.
    #[test]
    fn the_default_is_the_passive_self_motion_stiffness(
        (arm, q, kp, cd, cr, _u) in setup(7),
    ) {
        let t = Target::local(cd, cr);
        let kpj = JointStiffness::diagonal(&kp).unwrap();
        let base = synthesize(&arm, &q, &kpj, &t, Arrangement::Parallel, &SynthesisParams::default())
            .unwrap();
        let nb = null_basis(&base.j);
        let passive = nb.transpose() * &base.kp_joint * &nb;
        let got = base.report.self_motion_stiffness.clone().unwrap();
        prop_assert!(rel_d(&got, &passive) <= 1e-9, "{got} vs {passive}");
        let same = synthesize_with_nullspace(&arm, &q, &kpj, &t, Arrangement::Parallel,
            &SynthesisParams::default(), &NullspaceStiffness::Matrix(passive)).unwrap();
        prop_assert!(rel_d(&same.kc_joint, &base.kc_joint) <= 1e-9,
            "{}", rel_d(&same.kc_joint, &base.kc_joint));
    }

    /// Parallel: the elbow drift `Nᵀ δq` under a tool wrench is `−K_n⁻¹ Uᵀ J⁺ C w`, so `K_n · drift` does
    /// not depend on `K_n`; and it is the drift of the default when `K_n = Nᵀ k_p N`.
    #[test]
    fn the_parallel_drift_scales_as_the_inverse_stiffness(
        (arm, q, kp, cd, cr, u) in setup(7),
        (k1, k2) in (0.0..5.0f64, 0.0..5.0f64),
    ) {
        let (k1, k2) = (10f64.powf(k1), 10f64.powf(k2));
        let t = Target::local(cd, cr);
        let kpj = JointStiffness::diagonal(&kp).unwrap();
        let p = SynthesisParams::default();
        let w = DVector::from_vec(vec![u.x, u.y, u.z, 0.02 * u.y, -0.01 * u.z, 0.03 * u.x]);
        let drift = |k: f64| {
            let s = synthesize_with_nullspace(&arm, &q, &kpj, &t, Arrangement::Parallel, &p,
                &NullspaceStiffness::Scalar(k)).unwrap();
            let nb = null_basis(&s.j);
            (self_motion_drift(&s.j, &nb, &s.total_joint, &w).unwrap()[0], cond_of(&s.total_joint))
        };
        let ((d1, c1), (d2, c2)) = (drift(k1), drift(k2));
        let scale = (k1 * d1).abs().max((k2 * d2).abs()).max(1e-300);
        let bound = (1e-12 + 1e3 * f64::EPSILON * c1.max(c2)) * scale;
        prop_assert!((k1 * d1 - k2 * d2).abs() <= bound, "{} vs {} (> {bound})", k1 * d1, k2 * d2);
    }
}

/// The figures on the example arms: `C` vs target ≤ 1e-12 relative, `Nᵀ k N` vs the request ≤ 1e-9,
/// for requests from a tenth to ten times the default self-motion stiffness, both arrangements.
#[test]
fn example_arms_meet_the_figures() {
    for ex in [examples::panda(), examples::xarm7()] {
        let kp = JointStiffness::diagonal(&ex.kp).unwrap();
        let t = Target::local(ex.cd, ex.cr);
        for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
            let default = synthesize(
                &ex.arm,
                &ex.q,
                &kp,
                &t,
                arrangement,
                &SynthesisParams::default(),
            )
            .unwrap()
            .report
            .self_motion_stiffness
            .unwrap()[(0, 0)];
            for kn in [0.1, 0.3, 1.0, 3.0, 10.0].map(|f| f * default) {
                let s = synthesize_with_nullspace(
                    &ex.arm,
                    &ex.q,
                    &kp,
                    &t,
                    arrangement,
                    &SynthesisParams::default(),
                    &NullspaceStiffness::Scalar(kn),
                )
                .unwrap();
                let got = s.report.self_motion_stiffness.as_ref().unwrap()[(0, 0)];
                assert!(
                    (got - kn).abs() <= 1e-9 * kn,
                    "{} {arrangement:?} {kn}: {got}",
                    ex.name
                );
                let err = rel(&s.c.matrix, &s.target.compliance.matrix);
                assert!(err <= 1e-12, "{} {arrangement:?} {kn}: {err}", ex.name);
                assert!(s.report.stable && s.report.all_checks_hold, "{}", ex.name);
            }
        }
    }
}

#[test]
fn bad_requests_get_typed_errors() {
    let puma = examples::puma_verotti2016();
    let kp6 = JointStiffness::diagonal(&puma.kp).unwrap();
    let p = SynthesisParams::default();
    let t = Target::local(puma.cd, puma.cr);
    let e = synthesize_with_nullspace(
        &puma.arm,
        &puma.q,
        &kp6,
        &t,
        Arrangement::Parallel,
        &p,
        &NullspaceStiffness::Scalar(10.0),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            IsotropyError::DimensionMismatch {
                expected: 0,
                found: 1,
                ..
            }
        ),
        "{e}"
    );
    let panda = examples::panda();
    let kp = JointStiffness::diagonal(&panda.kp).unwrap();
    let run = |kn: NullspaceStiffness| {
        synthesize_with_nullspace(&panda.arm, &panda.q, &kp, &t, Arrangement::Serial, &p, &kn)
            .unwrap_err()
    };
    assert!(matches!(
        run(NullspaceStiffness::Scalar(0.0)),
        IsotropyError::NonPositive { .. }
    ));
    assert!(matches!(
        run(NullspaceStiffness::Scalar(-3.0)),
        IsotropyError::NonPositive { .. }
    ));
    assert!(matches!(
        run(NullspaceStiffness::Scalar(f64::NAN)),
        IsotropyError::NonFinite { .. }
    ));
    assert!(matches!(
        run(NullspaceStiffness::Scalar(f64::INFINITY)),
        IsotropyError::NonFinite { .. }
    ));
    assert!(matches!(
        run(NullspaceStiffness::Matrix(DMatrix::identity(2, 2))),
        IsotropyError::DimensionMismatch {
            expected: 1,
            found: 2,
            ..
        }
    ));
    assert!(matches!(
        run(NullspaceStiffness::Matrix(DMatrix::from_element(
            1, 1, -1.0
        ))),
        IsotropyError::NotPositiveDefinite { .. }
    ));
    // 8 joints: a non-symmetric 2×2 request.
    let arm8 = SerialChain::from_dh(
        &[0.3, 0.0, 0.2, 0.0, 0.25, 0.0, 0.1, 0.0],
        &[0.1; 8],
        &[1.2, -0.9, 0.7, 1.4, -1.1, 0.8, 1.3, 0.0],
    )
    .unwrap();
    let kp8 = JointStiffness::diagonal(&[500.0; 8]).unwrap();
    let e = synthesize_with_nullspace(
        &arm8,
        &[0.3, 0.5, -0.4, 0.9, 0.2, -0.6, 0.7, 0.1],
        &kp8,
        &Target::local(1e-2, 1e-2),
        Arrangement::Parallel,
        &SynthesisParams {
            max_cond: 1e6,
            ..p.clone()
        },
        &NullspaceStiffness::Matrix(DMatrix::from_row_slice(2, 2, &[10.0, 1.0, 0.0, 10.0])),
    )
    .unwrap_err();
    assert!(
        matches!(e, IsotropyError::NotPositiveDefinite { .. }),
        "{e}"
    );
}
