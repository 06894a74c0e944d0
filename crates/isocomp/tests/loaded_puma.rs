//! Stiffness under load on the PUMA of Verotti et al. 2016 §11: the tangent compliance `J (k − G)⁻¹ Jᵀ`
//! against the nonlinear equilibrium, and the load-aware synthesis verified as the paper verifies its own
//! (small loads along each axis), here about a 50 N preload.
//!
//! `cargo test -p isocomp --all-features --test loaded_puma -- --nocapture` prints the figures.
use isocomp::equilibrium::{solve, EquilibriumParams};
use isocomp::loaded::{
    loaded_compliance, loaded_stiffness, synthesize_preloaded, LoadedError, LoadedParams,
    PreloadedSynthesis,
};
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
use nalgebra::{DMatrix, DVector, Point3, Vector3, Vector6};
use screw_core::{SerialChain, Wrench};

const C_D: f64 = 2.0e-3;
const C_R: f64 = 1.7e-3;
const K_P: [f64; 6] = [550.0, 470.0, 630.0, 770.0, 660.0, 530.0];

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).unwrap()
}

fn q() -> [f64; 6] {
    [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians)
}

fn tool(arm: &SerialChain, q: &[f64]) -> Point3<f64> {
    Point3::from(arm.base_from_tip(q).unwrap().translation.vector)
}

/// The 50 N push of the acceptance numbers: straight down at the tool.
fn preload() -> Vector6<f64> {
    Vector6::new(0.0, 0.0, -50.0, 0.0, 0.0, 0.0)
}

fn tight() -> EquilibriumParams {
    EquilibriumParams {
        abs_tolerance: 1e-13,
        rel_tolerance: 1e-14,
        ..Default::default()
    }
}

/// Set the arm at `q_e` with total joint stiffness `k`, apply `w` (referred to the undeformed tool point,
/// force at the material point): the equilibrium posture.
fn settle(arm: &SerialChain, q_e: &[f64], k: &DMatrix<f64>, w: &Vector6<f64>) -> Vec<f64> {
    let w = Wrench::from_vector(w, tool(arm, q_e));
    solve(arm, q_e, k, &w, &tight()).unwrap().q
}

/// Apply `w0 + δf e_axis` at `q_e` and measure the tool's displacement from the loaded posture `q`: the
/// angle between `δp` and `δf` (degrees) and `|δp| / (|δf| c_d) − 1`.
fn isotropy_errors(
    arm: &SerialChain,
    q_e: &[f64],
    k: &DMatrix<f64>,
    q: &[f64],
    w0: &Vector6<f64>,
    df: f64,
) -> (f64, f64) {
    let p = tool(arm, q);
    let (mut angle, mut ratio) = (0.0f64, 0.0f64);
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut w = *w0;
            w[axis] += sign * df;
            let dp = tool(arm, &settle(arm, q_e, k, &w)) - p;
            let mut f = Vector3::zeros();
            f[axis] = sign * df;
            angle = angle.max(dp.angle(&f).to_degrees());
            ratio = ratio.max((dp.norm() / (df * C_D) - 1.0).abs());
        }
    }
    (angle, ratio)
}

fn preloaded(arrangement: Arrangement, target: &Target, w0: &Vector6<f64>) -> PreloadedSynthesis {
    let kp = JointStiffness::diagonal(&K_P).unwrap();
    let w0 = Wrench::from_vector(w0, tool(&puma(), &q()));
    synthesize_preloaded(
        &puma(),
        &q(),
        &kp,
        target,
        arrangement,
        &w0,
        &SynthesisParams::default(),
        &LoadedParams::default(),
    )
    .unwrap()
}

#[test]
fn loaded_compliance_is_the_tangent_of_the_nonlinear_equilibrium() {
    let arm = puma();
    let k = DMatrix::from_diagonal(&DVector::from_row_slice(&K_P)) * 3.0;
    // A force and a couple: the couple makes the tangent non-symmetric.
    let w0 = Vector6::new(20.0, -30.0, -40.0, 3.0, -2.0, 4.0);
    let q_e = q();
    let q0 = settle(&arm, &q_e, &k, &w0);
    let p0 = tool(&arm, &q0);
    let l = loaded_stiffness(
        &arm,
        &q0,
        &k,
        &Wrench::from_vector(&w0, p0),
        &LoadedParams::default(),
    )
    .unwrap();
    let parts = l.stiffness_parts();
    assert!(
        parts.skew_norm > 1e-6 * parts.norm,
        "a couple is not conservative: {parts:?}"
    );
    // The skew part of G is the couple's alone: G_ij − G_ji = m · (b_j × b_i) for j < i.
    let m = l.wrench.angular();
    for i in 0..6 {
        for jj in 0..i {
            let b_i: Vector3<f64> = l.j.fixed_view::<3, 1>(3, i).into_owned();
            let b_j: Vector3<f64> = l.j.fixed_view::<3, 1>(3, jj).into_owned();
            let skew = l.geometric[(i, jj)] - l.geometric[(jj, i)];
            assert!((skew - m.dot(&b_j.cross(&b_i))).abs() < 1e-12 * l.geometric.amax());
        }
    }
    // Perturb each wrench component: the finite displacement over the perturbation tends to C_w's column.
    let mut errs = Vec::new();
    for h in [1e-2, 5e-3] {
        let mut e = 0.0f64;
        for c in 0..6 {
            let mut w = w0;
            w[c] += h;
            let q1 = settle(&arm, &q_e, &k, &w);
            let t1 = arm.base_from_tip(&q1).unwrap();
            let t0 = arm.base_from_tip(&q0).unwrap();
            let dp = (t1.translation.vector - t0.translation.vector) / h;
            let dth = (t1.rotation * t0.rotation.inverse()).scaled_axis() / h;
            let col = l.compliance.matrix.column(c);
            let fd = Vector6::new(dp.x, dp.y, dp.z, dth.x, dth.y, dth.z);
            e = e.max((fd - col).amax() / l.compliance.matrix.amax());
        }
        errs.push(e);
    }
    println!("tangent compliance vs equilibrium differences: {errs:?}");
    assert!(errs[0] < 1e-3, "{errs:?}");
    // First order in h: the error halves with the step (the tangent is exact).
    assert!((errs[1] / errs[0] - 0.5).abs() < 0.05, "{errs:?}");
    // And it is not the unloaded compliance J k⁻¹ Jᵀ.
    let unloaded =
        loaded_compliance(&arm, &q0, &k, &Wrench::zero(p0), &LoadedParams::default()).unwrap();
    assert!(
        (unloaded.compliance.matrix - l.compliance.matrix).amax()
            > 100.0 * errs[0] * l.compliance.matrix.amax()
    );
    assert_eq!(unloaded.geometric.amax(), 0.0);
}

#[test]
fn a_pure_force_gives_a_symmetric_loaded_stiffness() {
    let arm = puma();
    let k = DMatrix::from_diagonal(&DVector::from_row_slice(&K_P));
    let w = Wrench::from_vector(&preload(), tool(&arm, &q()));
    let l = loaded_stiffness(&arm, &q(), &k, &w, &LoadedParams::default()).unwrap();
    assert!((&l.geometric - l.geometric.transpose()).amax() < 1e-12 * l.geometric.amax());
    assert!(l.skew().amax() < 1e-9 * l.symmetric().amax());
    // n = 6: K_w = J⁻ᵀ (k − G) J⁻¹ exactly.
    let kw = l.stiffness.unwrap().matrix;
    let back = l.j.transpose() * kw * &l.j;
    assert!((back - &l.tangent).amax() < 1e-8 * l.tangent.amax());
}

#[test]
fn buckling_and_bad_inputs_are_refused() {
    let arm = puma();
    let k = DMatrix::from_diagonal(&DVector::from_row_slice(&K_P));
    let p = tool(&arm, &q());
    let params = LoadedParams::default();
    // G is linear in the load, so k − λ G(w) is singular at λ = 1/μ for the eigenvalues μ of
    // k^-½ G k^-½ (symmetric for a pure force): the first buckling load is 1/μ_max times w.
    let w = preload();
    let g = loaded_compliance(&arm, &q(), &k, &Wrench::from_vector(&w, p), &params)
        .unwrap()
        .geometric;
    let s = DMatrix::from_diagonal(&DVector::from_iterator(6, K_P.iter().map(|x| x.powf(-0.5))));
    let mu = (&s * &g * &s).symmetric_eigenvalues().max();
    assert!(mu > 0.0, "this push softens the arm somewhere");
    let critical = w / mu;
    println!(
        "first buckling load along the push: {:.1} N",
        critical.norm()
    );
    let e =
        loaded_stiffness(&arm, &q(), &k, &Wrench::from_vector(&critical, p), &params).unwrap_err();
    assert!(
        matches!(e, LoadedError::Buckling { cond, .. } if cond > 1e12),
        "{e:?}"
    );
    // Half of it is fine, and softer than unloaded along the push.
    let half = loaded_stiffness(
        &arm,
        &q(),
        &k,
        &Wrench::from_vector(&(critical * 0.5), p),
        &params,
    );
    assert!(half.is_ok());

    let ok = Wrench::from_vector(&preload(), p);
    assert_eq!(
        loaded_compliance(&arm, &q(), &DMatrix::zeros(5, 6), &ok, &params).unwrap_err(),
        LoadedError::DimensionMismatch {
            what: "k rows",
            expected: 6,
            found: 5
        }
    );
    let mut bad = k.clone();
    bad[(2, 2)] = f64::NAN;
    assert_eq!(
        loaded_compliance(&arm, &q(), &bad, &ok, &params).unwrap_err(),
        LoadedError::NonFinite { what: "k" }
    );
    let nan = Wrench::new(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros(), p);
    assert_eq!(
        loaded_compliance(&arm, &q(), &k, &nan, &params).unwrap_err(),
        LoadedError::NonFinite { what: "wrench" }
    );
    assert!(matches!(
        loaded_compliance(&arm, &q()[..5], &k, &ok, &params).unwrap_err(),
        LoadedError::Chain(_) | LoadedError::DimensionMismatch { .. }
    ));
    assert!(matches!(
        loaded_compliance(
            &arm,
            &q(),
            &k,
            &ok,
            &LoadedParams {
                max_cond: -1.0,
                ..params
            }
        )
        .unwrap_err(),
        LoadedError::NonPositive {
            what: "max_cond",
            ..
        }
    ));
    // Fewer than six joints: a compliance but no Cartesian stiffness.
    let arm2 = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    let k2 = DMatrix::from_diagonal_element(2, 2, 100.0);
    let w2 = Wrench::new(
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::zeros(),
        Point3::origin(),
    );
    assert!(matches!(
        loaded_stiffness(&arm2, &[0.3, 0.6], &k2, &w2, &params).unwrap_err(),
        LoadedError::NoCartesianStiffness { rank } if rank <= 3
    ));
    assert!(loaded_compliance(&arm2, &[0.3, 0.6], &k2, &w2, &params).is_ok());
}

#[test]
fn preloaded_puma_settles_at_q_and_is_isotropic_under_50_newtons() {
    let arm = puma();
    let w0 = preload();
    let s = preloaded(Arrangement::Parallel, &Target::local(C_D, C_R), &w0);
    assert!(s.target_residual < 1e-9, "{}", s.target_residual);
    assert!(s.stable && s.conservative);
    // Set the arm at q_e, apply w0: it settles at q.
    let q_settled = settle(&arm, &s.q_e, &s.total_joint, &w0);
    let miss = q_settled
        .iter()
        .zip(q())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "settles at q to {miss:.2e} rad (q_e − q up to {:.3e} rad)",
        s.q_e
            .iter()
            .zip(q())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    );
    assert!(miss <= 1e-9, "{miss:e}");
    // δf = 0.2 N along each axis, and half of it.
    let (a1, r1) = isotropy_errors(&arm, &s.q_e, &s.total_joint, &q(), &w0, 0.2);
    let (a2, r2) = isotropy_errors(&arm, &s.q_e, &s.total_joint, &q(), &w0, 0.1);
    println!("load-aware, 50 N: angle {a1:.4}° |δp|/|δf| off c_d by {:.4} % (δf = 0.2 N); {a2:.4}°, {:.4} % (0.1 N)", 100.0 * r1, 100.0 * r2);
    assert!(a1 <= 0.15 && r1 <= 3e-3, "{a1} {r1}");
    assert!(
        (a2 / a1 - 0.5).abs() < 0.1 && (r2 / r1 - 0.5).abs() < 0.1,
        "{a1} {a2} {r1} {r2}"
    );
    // The unloaded synthesis at the same preload, set at its own q_e so that it too settles at q.
    let u = &s.unloaded;
    let u_total = u.realise().unwrap().total_joint;
    let tau = u.j.transpose() * s.preload.to_vector();
    let dq = u_total.clone().lu().solve(&tau).unwrap();
    let q_e_u: Vec<f64> = q().iter().zip(dq.iter()).map(|(q, d)| q - d).collect();
    let q_u = settle(&arm, &q_e_u, &u_total, &w0);
    let (au, ru) = isotropy_errors(&arm, &q_e_u, &u_total, &q_u, &w0, 0.2);
    println!(
        "unloaded synthesis, 50 N: angle {au:.3}°, |δp|/|δf| off c_d by {:.2} % (δf = 0.2 N)",
        100.0 * ru
    );
    assert!(
        au > 10.0 * a1 && ru > 10.0 * r1,
        "the preload must matter: {au} {ru}"
    );
}

#[test]
fn every_kind_and_both_arrangements_realise_the_target_under_the_preload() {
    let arm = puma();
    let w0 = preload();
    let p = tool(&arm, &q());
    let task = Wrench::new(
        Vector3::new(0.0, 0.0, -1.0),
        Vector3::new(0.0, 0.0, -0.02),
        p,
    );
    let targets = [
        Target::local(C_D, C_R),
        Target::screw_a(C_D, C_R, task),
        Target::screw_b(C_D, C_R, task),
    ];
    for target in &targets {
        for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
            let s = preloaded(arrangement, target, &w0);
            assert!(
                s.target_residual < 1e-8,
                "{:?} {arrangement:?}: {}",
                target.kind,
                s.target_residual
            );
            assert_eq!(s.cc_joint.is_some(), arrangement == Arrangement::Serial);
            // The realised tangent is the unloaded total: k − G = k_0.
            let unloaded_total = s.unloaded.realise().unwrap().total_joint;
            assert!((&s.tangent - &unloaded_total).amax() < 1e-9 * s.tangent.amax());
            let q_settled = settle(&arm, &s.q_e, &s.total_joint, &w0);
            let miss = q_settled
                .iter()
                .zip(q())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(miss <= 1e-9, "{:?} {arrangement:?}: {miss:e}", target.kind);
            // The loaded compliance of the result, computed independently, is the target.
            let l = loaded_compliance(
                &arm,
                &q(),
                &s.total_joint,
                &s.preload,
                &LoadedParams::default(),
            )
            .unwrap();
            let c_t = s.unloaded.target.compliance.matrix;
            assert!((l.compliance.matrix - c_t).norm() < 1e-8 * c_t.norm());
        }
    }
    // A constant preload couple makes the load-aware control non-conservative.
    let s = preloaded(
        Arrangement::Parallel,
        &Target::local(C_D, C_R),
        &Vector6::new(0.0, 0.0, -50.0, 2.0, 0.0, 0.0),
    );
    assert!(!s.conservative && s.kc_parts.skew_norm > 0.0);
}
