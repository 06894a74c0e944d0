//! Property tests of the synthesis (Verotti et al. 2016 §6–10) on random arms (6 and 7 joints) away from singularity,
//! random positive passive stiffnesses and random targets: after synthesis of each kind in each arrangement,
//! every wrench of the kind's class produces a twist with the promised parallelism / coincidence, checked on the
//! compliance realised from joint space. Also: the paper's spectral route (eq. 55–58, 71–74) agrees with the
//! direct subtraction, and the redundant-arm (n = 7) statements of the module docs hold.

use isocomp::classify::{classify, local_form, ClassifyParams};
use isocomp::mapping::{cond6, joint_stiffness, ComplianceBlocks, JointStiffness, StiffnessBlocks};
use isocomp::synthesis::{
    synthesize, Arrangement, IsotropyKind, Synthesis, SynthesisParams, Target,
};
use isocomp::IsotropyError;
use nalgebra::{Matrix3, Matrix6, Point3, SymmetricEigen, Vector3};
use proptest::prelude::*;
use screw_core::strategies::{chain_and_posture_away_from_singularity, unit_vector3, vector3};
use screw_core::{skew, SerialChain, Wrench};

/// A random arm, posture (cond(J) < 100), passive stiffness in [50, 2000] and target coefficients in
/// [2e-4, 2e-2] (m/N, rad/(N m)): the target is from 10× stiffer to 10× softer than the passive arm.
fn setup(n: usize) -> impl Strategy<Value = (SerialChain, Vec<f64>, Vec<f64>, f64, f64)> {
    (
        chain_and_posture_away_from_singularity(n, 100.0),
        prop::collection::vec(50.0..2000.0f64, n),
        -3.7..-1.7f64,
        -3.7..-1.7f64,
    )
        .prop_map(|((arm, q), kp, ld, lr)| (arm, q, kp, 10f64.powf(ld), 10f64.powf(lr)))
}

/// Task screw data: force direction, magnitude, pitch λ (|λ| in [0.01, 0.5] m, either sign), an axis offset
/// p ⊥ f (|p| ≤ 0.3 m), a twist-axis offset r ⊥ f, and a point elsewhere to refer the wrench to.
#[derive(Debug, Clone)]
struct Task {
    f: Vector3<f64>,
    lambda: f64,
    p: Vector3<f64>,
    r: Vector3<f64>,
    elsewhere: Vector3<f64>,
}

fn task() -> impl Strategy<Value = Task> {
    (
        unit_vector3(),
        0.5..2.0f64,
        0.01..0.5f64,
        any::<bool>(),
        vector3(0.3),
        vector3(0.3),
        vector3(1.0),
    )
        .prop_map(|(u, mag, l, neg, p, r, elsewhere)| {
            let perp = |v: Vector3<f64>| v - u * u.dot(&v);
            Task {
                f: u * mag,
                lambda: if neg { -l } else { l },
                p: perp(p),
                r: perp(r),
                elsewhere,
            }
        })
}

/// The wrench of pitch `lambda` along `f` whose axis passes through `P + p`, referred to `P + elsewhere`.
fn class_wrench(point: Point3<f64>, f: Vector3<f64>, lambda: f64, p: Vector3<f64>) -> Wrench {
    Wrench::new(f, f * lambda + p.cross(&f), point)
}

fn target_for(kind: IsotropyKind, cd: f64, cr: f64, t: &Task, point: Point3<f64>) -> Target {
    let p = if kind == IsotropyKind::ScrewB {
        Vector3::zeros()
    } else {
        t.p
    };
    let w = class_wrench(point, t.f, t.lambda, p).at(point + t.elsewhere);
    match kind {
        IsotropyKind::Local => Target::local(cd, cr),
        IsotropyKind::Screw => Target::screw(cd, cr, w, t.r),
        IsotropyKind::ScrewA => Target::screw_a(cd, cr, w),
        IsotropyKind::ScrewB => Target::screw_b(cd, cr, w),
    }
}

fn tip_point(arm: &SerialChain, q: &[f64]) -> Point3<f64> {
    Point3::from(arm.base_from_tip(q).unwrap().translation.vector)
}

/// Synthesize, treating a (legitimately) singular serial C_c as a rejected case.
fn run(
    arm: &SerialChain,
    q: &[f64],
    kp: &[f64],
    target: &Target,
    arrangement: Arrangement,
) -> Result<Option<Synthesis>, TestCaseError> {
    let kp = JointStiffness::diagonal(kp).unwrap();
    match synthesize(
        arm,
        q,
        &kp,
        target,
        arrangement,
        &SynthesisParams::default(),
    ) {
        Ok(s) => Ok(Some(s)),
        Err(IsotropyError::Singular { .. }) if arrangement == Arrangement::Serial => Ok(None),
        Err(e) => Err(TestCaseError::fail(format!("{e}"))),
    }
}

fn check_class(
    s: &Synthesis,
    kind: IsotropyKind,
    cd: f64,
    cr: f64,
    t: &Task,
    dirs: &[Vector3<f64>],
) -> Result<(), TestCaseError> {
    let params = ClassifyParams::default();
    let point = s.point;
    let exact = &s.target.compliance;
    // The joint control must cancel the passive stiffness, so the realised compliance carries rounding of
    // order ε·cond(J)²·‖K_p‖/‖K_target‖ (up to ~1e-8 here); 1e-6 is the relative size the parallelism
    // tolerance (sin 1e-4° ≈ 1.7e-6) can absorb.
    let residual = s
        .report(&ClassifyParams::default())
        .unwrap()
        .target_residual;
    prop_assert!(residual < 1e-6, "residual {}", residual);
    prop_assert!(
        s.report(&ClassifyParams::default())
            .unwrap()
            .all_checks_hold,
        "{}",
        s.report(&ClassifyParams::default()).unwrap()
    );
    // sym(K_target) is positive definite for every kind, so the controlled arm is always stable (Report::stable).
    prop_assert!(
        s.report(&ClassifyParams::default()).unwrap().stable,
        "{}",
        s.report(&ClassifyParams::default()).unwrap()
    );
    for d in dirs {
        let p = match kind {
            IsotropyKind::ScrewB => Vector3::zeros(),
            _ => t.p,
        };
        let w = class_wrench(point, *d, t.lambda, p).at(point + t.elsewhere);
        // The realised twist differs from the target's by at most ‖C − C_t‖_F |w| (rigorous bound).
        let realised = s.realise().unwrap().c.twist(&w);
        let wanted = exact.twist(&w);
        let bound = residual * exact.matrix.norm() * w.at(point).to_vector().norm();
        let gap = (realised.to_vector() - wanted.to_vector()).norm();
        prop_assert!(gap <= bound * (1.0 + 1e-9) + 1e-300, "gap {gap} > {bound}");
        // Verdicts on the realised compliance, with the library's default tolerances.
        let v = classify(&s.realise().unwrap().c, &w, &params).unwrap();
        // The exact geometry on the target compliance (closed form, well conditioned): tight tolerances.
        let e = classify(exact, &w, &params).unwrap();
        match kind {
            IsotropyKind::Local => prop_assert!(v.local && e.local, "{v:?}"),
            _ => {
                prop_assert!(v.screw && e.screw, "{kind:?}: {v:?}");
                let nu = cd / (cr * t.lambda);
                let got = e.twist_pitch.unwrap();
                prop_assert!((got - nu).abs() <= 1e-9 * nu.abs(), "pitch {got} vs {nu}");
                // The twist axis passes through P + r (r = p for screw-A, 0 for screw-B): the offset of the
                // computed axis point from P + r is along d.
                let r = match kind {
                    IsotropyKind::Screw => t.r,
                    IsotropyKind::ScrewA => t.p,
                    _ => Vector3::zeros(),
                };
                let tw = e.twist;
                let axis_point = tw.angular.cross(&tw.linear) / tw.angular.norm_squared();
                let miss = (axis_point - r).cross(&d.normalize()).norm();
                prop_assert!(
                    miss < 1e-9 * (1.0 + nu.abs()),
                    "axis misses P + r by {miss}"
                );
                if kind != IsotropyKind::Screw {
                    prop_assert!(v.screw_a && e.screw_a, "{kind:?}: {v:?}");
                }
                if kind == IsotropyKind::ScrewB {
                    prop_assert!(v.screw_b && e.screw_b, "{v:?}");
                }
            }
        }
    }
    Ok(())
}

fn kinds_and_arrangements() -> impl Strategy<Value = (IsotropyKind, Arrangement)> {
    (
        prop::sample::select(IsotropyKind::ALL.to_vec()),
        prop::sample::select(vec![Arrangement::Parallel, Arrangement::Serial]),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn every_class_wrench_gets_the_promised_twist_6r(
        (arm, q, kp, cd, cr) in setup(6),
        t in task(),
        (kind, arrangement) in kinds_and_arrangements(),
        dirs in prop::collection::vec(unit_vector3(), 3),
    ) {
        let target = target_for(kind, cd, cr, &t, tip_point(&arm, &q));
        if let Some(s) = run(&arm, &q, &kp, &target, arrangement)? {
            check_class(&s, kind, cd, cr, &t, &dirs)?;
        }
    }

    #[test]
    fn every_class_wrench_gets_the_promised_twist_7r(
        (arm, q, kp, cd, cr) in setup(7),
        t in task(),
        (kind, arrangement) in kinds_and_arrangements(),
        dirs in prop::collection::vec(unit_vector3(), 3),
    ) {
        let target = target_for(kind, cd, cr, &t, tip_point(&arm, &q));
        if let Some(s) = run(&arm, &q, &kp, &target, arrangement)? {
            check_class(&s, kind, cd, cr, &t, &dirs)?;
        }
    }
}

/// The paper's spectral route for the parallel arrangement (eq. 55–58 with Γ of eq. 59–66):
/// `ΔE = U_E (Γ_E − Σ_E) U_Eᵀ`, `ΔH = U_H (Γ_H − Σ_H) U_Hᵀ`, `K_c = [[ΔE, −G], [−Gᵀ, ΔH]]` (eq. 67).
/// The target blocks are rebuilt here from ν, r, λ, p with a general 3×3 inverse, independently of the library.
fn spectral_parallel(s: &Synthesis, kind: IsotropyKind, cd: f64, cr: f64) -> Matrix6<f64> {
    let kb = StiffnessBlocks::of(&s.k_p.matrix);
    let (t_e, t_h) = target_stiffness_blocks(s, kind, cd, cr);
    let de = spectral_delta(&kb.e, &t_e);
    let dh = spectral_delta(&kb.h, &t_h);
    StiffnessBlocks {
        e: de,
        g: -kb.g,
        h: dh,
    }
    .to_matrix()
}

/// The serial counterpart (eq. 71–84, with the erratum U_A, U_B for U_E, U_H in eq. 77–80).
fn spectral_serial(s: &Synthesis, kind: IsotropyKind, cd: f64, cr: f64) -> Matrix6<f64> {
    let cb = ComplianceBlocks::of(&s.c_p.matrix);
    let (l_a, l_b) = target_compliance_blocks(s, kind, cd, cr);
    let da = spectral_delta(&cb.a, &l_a);
    let db = spectral_delta(&cb.b, &l_b);
    ComplianceBlocks {
        a: da,
        d: -cb.d,
        b: db,
    }
    .to_matrix()
}

/// `U (Uᵀ T U − Σ) Uᵀ` for the eigen-decomposition `M = U Σ Uᵀ` of the symmetric block `M`.
fn spectral_delta(m: &Matrix3<f64>, t: &Matrix3<f64>) -> Matrix3<f64> {
    let eig = SymmetricEigen::new(*m);
    let u = eig.eigenvectors;
    let gamma = u.transpose() * t * u;
    u * (gamma - Matrix3::from_diagonal(&eig.eigenvalues)) * u.transpose()
}

fn screw_data(s: &Synthesis, kind: IsotropyKind) -> (f64, f64, Vector3<f64>, Vector3<f64>) {
    let lambda = s.target.wrench_pitch.unwrap();
    let nu = s.target.twist_pitch.unwrap();
    let p = s.target.wrench_axis_offset.unwrap();
    let r = match kind {
        IsotropyKind::ScrewA => p,
        _ => s.target.twist_axis_offset.unwrap(),
    };
    (lambda, nu, p, r)
}

fn target_stiffness_blocks(
    s: &Synthesis,
    kind: IsotropyKind,
    cd: f64,
    cr: f64,
) -> (Matrix3<f64>, Matrix3<f64>) {
    match kind {
        // eq. 59–60, 65–66
        IsotropyKind::Local | IsotropyKind::ScrewB => {
            (Matrix3::identity() / cd, Matrix3::identity() / cr)
        }
        // eq. 61–64
        _ => {
            let (lambda, nu, p, r) = screw_data(s, kind);
            let e = (skew(&r) + Matrix3::identity() * nu).try_inverse().unwrap() * (nu / cd);
            let h = (skew(&p) + Matrix3::identity() * lambda) / (cr * lambda);
            (e, h)
        }
    }
}

fn target_compliance_blocks(
    s: &Synthesis,
    kind: IsotropyKind,
    cd: f64,
    cr: f64,
) -> (Matrix3<f64>, Matrix3<f64>) {
    match kind {
        // eq. 75–76, 81–82
        IsotropyKind::Local | IsotropyKind::ScrewB => {
            (Matrix3::identity() * cd, Matrix3::identity() * cr)
        }
        // eq. 77–80
        _ => {
            let (lambda, nu, p, r) = screw_data(s, kind);
            let a = (skew(&r) + Matrix3::identity() * nu) * (cd / nu);
            let b = (skew(&p) + Matrix3::identity() * lambda)
                .try_inverse()
                .unwrap()
                * (cr * lambda);
            (a, b)
        }
    }
}

fn rel(a: &Matrix6<f64>, b: &Matrix6<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn spectral_route_agrees_with_direct_subtraction(
        (arm, q, kp, cd, cr) in setup(6),
        t in task(),
        (kind, arrangement) in kinds_and_arrangements(),
    ) {
        let target = target_for(kind, cd, cr, &t, tip_point(&arm, &q));
        if let Some(s) = run(&arm, &q, &kp, &target, arrangement)? {
            match arrangement {
                Arrangement::Parallel => {
                    let spectral = spectral_parallel(&s, kind, cd, cr);
                    // Rounding relative to the largest term, ‖K_p‖, of the subtraction.
                    let err = (spectral - s.k_c.matrix).norm() / s.k_p.matrix.norm();
                    prop_assert!(err < 1e-12, "{err}");
                }
                Arrangement::Serial => {
                    let spectral = spectral_serial(&s, kind, cd, cr);
                    let c_c = s.c_c.unwrap().matrix;
                    let err = (spectral - c_c).norm() / s.c_p.matrix.norm().max(s.target.compliance.matrix.norm());
                    prop_assert!(err < 1e-12, "{err}");
                }
            }
        }
    }

    /// Redundant arms (module docs of `synthesis`): the parallel arrangement is exact through the Woodbury
    /// identity, although `Jᵀ (K_p + K_c) J ≠ k_p + k_c`; the serial `k_c` has rank 6 and the joint control
    /// compliance `J_w⁺ C_c J_w⁺ᵀ` realises `C_c` exactly and keeps the arm stable.
    #[test]
    fn redundant_arm_statements(
        (arm, q, kp, cd, cr) in setup(7),
        arrangement in prop::sample::select(vec![Arrangement::Parallel, Arrangement::Serial]),
    ) {
        let target = Target::local(cd, cr);
        if let Some(s) = run(&arm, &q, &kp, &target, arrangement)? {
            let j = &s.j;
            let c_t = s.target.compliance.matrix;
            match arrangement {
                Arrangement::Parallel => {
                    // Woodbury: J (k_p + Jᵀ K_c J)⁻¹ Jᵀ = (C_p⁻¹ + K_c)⁻¹ = C_target.
                    prop_assert!(rel(&s.realise().unwrap().c.matrix, &c_t) < 1e-6);
                    let k_total_cart = s.k_p.matrix + s.k_c.matrix;
                    let pulled_back = joint_stiffness(j, &k_total_cart);
                    let total = &s.kp_joint + &s.kc_joint;
                    let gap = (&pulled_back - &total).norm() / total.norm();
                    prop_assert!(gap > 1e-3, "J^T K J should differ from k_p + k_c for n = 7: {gap}");
                }
                Arrangement::Serial => {
                    let cc = s.realise().unwrap().cc_joint.unwrap();
                    let c_c = s.c_c.unwrap().matrix;
                    let realised: Matrix6<f64> = j * &cc * j.transpose();
                    // Rounding: J J_w⁺ = C_p K_p = I up to ε·cond(C_p) on the terms of C_t − C_p, plus the rounding
                    // of the products themselves, of size ε‖J‖²‖c_c,joint‖.
                    let scale = s.c_p.matrix.norm().max(c_t.norm());
                    let bound = 100.0
                        * f64::EPSILON
                        * (cond6(&s.c_p.matrix) * scale + j.norm_squared() * cc.norm());
                    let err = (realised - c_c).norm();
                    prop_assert!(err <= bound, "{err} > {bound}");
                    let sv = s.kc_joint.clone().svd(false, false).singular_values;
                    let (min, max) = (sv.min(), sv.max());
                    prop_assert!(min < 1e-10 * max, "k_c should have rank 6: {sv:?}");
                    // c_c,joint = J_w⁺ C_c J_w⁺ᵀ with J_w⁺ = k_p⁻¹ Jᵀ (J k_p⁻¹ Jᵀ)⁻¹, rebuilt here by a solve.
                    let kp_inv = s.kp_joint.clone().try_inverse().unwrap();
                    let a = &kp_inv * j.transpose();
                    let c_p_inv = s.c_p.matrix.try_inverse().unwrap();
                    let jw = &a * c_p_inv;
                    let want = &jw * c_c * jw.transpose();
                    prop_assert!((&want - &cc).norm() <= 1e-8 * cc.norm());
                    // Stable: the total joint compliance k_p⁻¹ + c_c,joint has a positive definite symmetric part.
                    let t = &kp_inv + &cc;
                    let ev = ((&t + t.transpose()) * 0.5).symmetric_eigenvalues();
                    prop_assert!(ev.min() > 0.0, "{ev:?}");
                    // Same bound as the parallel case (see check_class).
                    prop_assert!(rel(&s.realise().unwrap().c.matrix, &c_t) < 1e-6, "{}", rel(&s.realise().unwrap().c.matrix, &c_t));
                }
            }
        }
    }

    /// For n = 6 the pull-back is exact: `Jᵀ K_p J = k_p` and `Jᵀ (K_p + K_c) J = k_p + k_c`.
    #[test]
    fn nonredundant_pull_back_is_exact((arm, q, kp, cd, cr) in setup(6)) {
        if let Some(s) = run(&arm, &q, &kp, &Target::local(cd, cr), Arrangement::Parallel)? {
            let back = joint_stiffness(&s.j, &s.k_p.matrix);
            let gap = (&back - &s.kp_joint).norm() / s.kp_joint.norm();
            // K_p = C_p⁻¹ carries a relative rounding error of order ε·cond(C_p), which the pull-back scales by
            // ‖J‖²‖K_p‖ (relative to ‖k_p‖).
            let bound = 100.0 * f64::EPSILON * cond6(&s.c_p.matrix) * s.j.norm_squared()
                * s.k_p.matrix.norm()
                / s.kp_joint.norm();
            prop_assert!(gap < bound, "{gap} > {bound}");
            // The total: Jᵀ (K_p + K_c) J = Jᵀ K_target J = k_p + k_c.
            let total = joint_stiffness(&s.j, &(s.k_p.matrix + s.k_c.matrix));
            let joint_total = &s.kp_joint + &s.kc_joint;
            let gap = (&total - &joint_total).norm() / s.kp_joint.norm();
            prop_assert!(gap < bound, "{gap} > {bound}");
        }
    }

    /// Classification agrees with the construction: a synthesised local compliance is of local form and
    /// classified local for any wrench; the passive compliance of a random arm is neither.
    #[test]
    fn classification_agrees_with_construction(
        (arm, q, kp, cd, cr) in setup(6),
        w in screw_core::strategies::wrench(),
        arrangement in prop::sample::select(vec![Arrangement::Parallel, Arrangement::Serial]),
    ) {
        if let Some(s) = run(&arm, &q, &kp, &Target::local(cd, cr), arrangement)? {
            let (c_d, c_r) = local_form(&s.realise().unwrap().c.matrix).expect("synthesised local compliance has local form");
            prop_assert!((c_d - cd).abs() < 1e-6 * cd && (c_r - cr).abs() < 1e-6 * cr);
            let params = ClassifyParams::default();
            prop_assert!(classify(&s.realise().unwrap().c, &w, &params).unwrap().local);
            prop_assert!(local_form(&s.c_p.matrix).is_none());
            let mut unit_wrenches = (0..6).map(|i| {
                let mut v = nalgebra::Vector6::zeros();
                v[i] = 1.0;
                Wrench::from_vector(&v, s.point)
            });
            let passive_local = unit_wrenches
                .all(|w| classify(&s.c_p, &w, &params).unwrap().local);
            prop_assert!(!passive_local, "a random passive compliance should not be local");
        }
    }

    /// Screw kinds: the synthesised compliance is classified screw-A for the task wrench, the passive one is not
    /// even screw.
    #[test]
    fn screw_classification_agrees_with_construction(
        (arm, q, kp, cd, cr) in setup(6),
        t in task(),
    ) {
        let target = target_for(IsotropyKind::ScrewA, cd, cr, &t, tip_point(&arm, &q));
        if let Some(s) = run(&arm, &q, &kp, &target, Arrangement::Parallel)? {
            let w = target.wrench.unwrap();
            let params = ClassifyParams::default();
            prop_assert!(classify(&s.realise().unwrap().c, &w, &params).unwrap().screw_a);
            prop_assert!(!classify(&s.c_p, &w, &params).unwrap().screw);
            prop_assert!(local_form(&s.realise().unwrap().c.matrix).is_none() || t.p.norm() < 1e-6);
            prop_assert!(s.report(&ClassifyParams::default()).unwrap().non_conservative || t.p.norm() < 1e-6);
        }
    }
}
