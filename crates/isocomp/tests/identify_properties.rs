//! Checks of `isocomp::identify`: exact data give the exact stiffness, units are respected, the fitted `K` is
//! positive definite on any input, and joint stiffnesses come back from the project's own equilibrium solver
//! (PUMA of Verotti et al. 2016 and Franka Panda; 50 postures, 3 load directions, 1 % noise).

use isocomp::equilibrium::{solve_into, EquilibriumParams, Workspace};
use isocomp::examples;
use isocomp::identify::{
    design_postures, fit_stiffness, identify_joint_stiffness, least_squares_with, Backend,
    DesignOptions, FitWarning, IdentifyError, JointFitOptions,
};
use nalgebra::{DMatrix, DVector, Matrix6, Point3, Vector3, Vector6};
use proptest::prelude::*;
use screw_core::{SerialChain, Wrench};

/// A small deterministic generator (SplitMix64) with Gaussian samples (Box–Muller), so the synthetic data are
/// reproducible without a random-number crate.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    fn gauss(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

fn rel_err(a: &DVector<f64>, b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| (x - y).abs() / y).collect()
}

/// Synthetic calibration: `postures` random postures, `loads` applied at each, deflections from the nonlinear
/// equilibrium solver, plus Gaussian noise of `noise` × the RMS deflection (per kind).
struct Synthetic {
    q: DMatrix<f64>,
    w: DMatrix<f64>,
    d: DMatrix<f64>,
}

fn synthesize_data(
    arm: &SerialChain,
    kp: &[f64],
    postures: usize,
    force: f64,
    noise: f64,
    seed: u64,
) -> Synthetic {
    synthesize_data_at(arm, kp, postures, force, noise, seed, tool_of(arm))
}

/// The tool point of the tests: a calibration lever off the flange (PUMA 0.3 m, Panda 0.25 m), which loads the
/// wrist joints; at the PUMA's flange itself the wrist joints' standard errors are about 1 % at this noise, and
/// the Panda's flange lies on joint 7's axis, where forces never load that joint.
fn tool_of(arm: &SerialChain) -> Point3<f64> {
    if arm.dof() == 7 {
        Point3::new(0.25, 0.0, 0.05)
    } else {
        Point3::new(0.3, 0.0, 0.1)
    }
}

fn options(arm: &SerialChain) -> JointFitOptions {
    JointFitOptions {
        tool_point: tool_of(arm),
        ..Default::default()
    }
}

fn synthesize_data_at(
    arm: &SerialChain,
    kp: &[f64],
    postures: usize,
    force: f64,
    noise: f64,
    seed: u64,
    tool: Point3<f64>,
) -> Synthetic {
    let n = arm.dof();
    let mut rng = Rng(seed);
    let k = DMatrix::from_diagonal(&DVector::from_column_slice(kp));
    let params = EquilibriumParams {
        tool_point: tool,
        ..Default::default()
    };
    let mut ws = Workspace::new(n);
    let mut q_out = vec![0.0; n];
    let m = postures * 3;
    let (mut qm, mut wm, mut dm) = (
        DMatrix::zeros(m, n),
        DMatrix::zeros(m, 6),
        DMatrix::zeros(m, 6),
    );
    let mut row = 0;
    for _ in 0..postures {
        let q: Vec<f64> = (0..n).map(|_| rng.range(-2.5, 2.5)).collect();
        let p_e = arm.base_from_tip(&q).unwrap() * tool;
        // Three load directions: a random orthonormal triad of forces at the tool point.
        let a = Vector3::new(rng.gauss(), rng.gauss(), rng.gauss()).normalize();
        let b = a
            .cross(&Vector3::new(rng.gauss(), rng.gauss(), rng.gauss()))
            .normalize();
        for f in [a, b, a.cross(&b)] {
            let w = Wrench::new(f * force, Vector3::zeros(), p_e);
            let r = solve_into(arm, &q, &k, &w, &params, &mut ws, &mut q_out).unwrap();
            for j in 0..n {
                qm[(row, j)] = q[j];
            }
            for c in 0..3 {
                wm[(row, c)] = f[c] * force;
                dm[(row, c)] = r.displacement[c];
                dm[(row, c + 3)] = r.rotation[c];
            }
            row += 1;
        }
    }
    let rms = |c0: usize| (dm.columns(c0, 3).iter().map(|x| x * x).sum::<f64>() / m as f64).sqrt();
    let (sl, sa) = (noise * rms(0), noise * rms(3));
    for i in 0..m {
        for c in 0..6 {
            dm[(i, c)] += if c < 3 { sl } else { sa } * rng.gauss();
        }
    }
    Synthetic {
        q: qm,
        w: wm,
        d: dm,
    }
}

fn check_recovery(
    name: &str,
    fit: &isocomp::identify::JointStiffnessFit,
    kp: &[f64],
    tol: f64,
    sigmas: f64,
) {
    let err = rel_err(&fit.k, kp);
    for (j, e) in err.iter().enumerate() {
        let z = (fit.k[j] - kp[j]).abs() / fit.stderr[j];
        eprintln!(
            "{name}: joint {j}: k = {:.2} (true {:.0}) ± {:.2}, error {:.3} %, {:.2} σ",
            fit.k[j],
            kp[j],
            fit.stderr[j],
            100.0 * e,
            z
        );
        assert!(*e < tol, "{name}: joint {j}: relative error {e}");
        if sigmas > 0.0 {
            assert!(z < sigmas, "{name}: joint {j}: {z} standard errors off");
        }
    }
}

#[test]
fn puma_from_equilibrium_one_percent_noise() {
    let ex = examples::puma_verotti2016();
    let data = synthesize_data(&ex.arm, &ex.kp, 50, 0.1, 0.01, 17);
    let fit =
        identify_joint_stiffness(&ex.arm, &data.q, &data.w, &data.d, &options(&ex.arm)).unwrap();
    eprintln!(
        "puma: cond {:.1}, residual rms {:?}",
        fit.cond, fit.residual_rms
    );
    check_recovery("puma", &fit, &ex.kp, 0.01, 3.0);
}

#[test]
fn panda_from_equilibrium_one_percent_noise() {
    let ex = examples::panda();
    let data = synthesize_data(&ex.arm, &ex.kp, 50, 1.0, 0.01, 29);
    let fit =
        identify_joint_stiffness(&ex.arm, &data.q, &data.w, &data.d, &options(&ex.arm)).unwrap();
    eprintln!(
        "panda: cond {:.1}, residual rms {:?}",
        fit.cond, fit.residual_rms
    );
    check_recovery("panda", &fit, &ex.kp, 0.01, 3.0);
}

#[test]
fn heavy_loads_need_the_geometric_stiffness() {
    let ex = examples::puma_verotti2016();
    // 40 N at the tool: joint deflections of several degrees, far outside the linear model.
    let data = synthesize_data(&ex.arm, &ex.kp, 50, 40.0, 0.01, 5);
    let linear =
        identify_joint_stiffness(&ex.arm, &data.q, &data.w, &data.d, &options(&ex.arm)).unwrap();
    let worst_linear = rel_err(&linear.k, &ex.kp).into_iter().fold(0.0, f64::max);
    let loaded = identify_joint_stiffness(
        &ex.arm,
        &data.q,
        &data.w,
        &data.d,
        &JointFitOptions {
            loaded: true,
            ..options(&ex.arm)
        },
    )
    .unwrap();
    eprintln!(
        "heavy loads: linear model worst error {:.2} %",
        100.0 * worst_linear
    );
    check_recovery("puma loaded", &loaded, &ex.kp, 0.01, 3.0);
    assert!(
        worst_linear > 0.02,
        "the heavy loads should bias the linear model"
    );
}

#[test]
fn robust_fit_survives_five_percent_outliers() {
    for (ex, force, seed) in [
        (examples::puma_verotti2016(), 0.1, 3),
        (examples::panda(), 1.0, 4),
    ] {
        let mut data = synthesize_data(&ex.arm, &ex.kp, 50, force, 0.01, seed);
        let m = data.d.nrows();
        // Every 20th measurement (5 %) is 10 times too large.
        for i in (0..m).step_by(20) {
            for c in 0..6 {
                data.d[(i, c)] *= 10.0;
            }
        }
        let plain = identify_joint_stiffness(&ex.arm, &data.q, &data.w, &data.d, &options(&ex.arm));
        let robust = identify_joint_stiffness(
            &ex.arm,
            &data.q,
            &data.w,
            &data.d,
            &JointFitOptions {
                robust: true,
                ..options(&ex.arm)
            },
        )
        .unwrap();
        check_recovery(ex.name, &robust, &ex.kp, 0.02, 0.0);
        let flagged = robust.weights.iter().filter(|w| **w < 0.1).count();
        assert!(
            flagged >= m / 20,
            "{}: {flagged} outliers down-weighted",
            ex.name
        );
        if let Ok(plain) = plain {
            let worst = rel_err(&plain.k, &ex.kp).into_iter().fold(0.0, f64::max);
            eprintln!(
                "{}: plain least squares with outliers: worst error {:.1} %",
                ex.name,
                100.0 * worst
            );
            assert!(worst > 0.02);
        }
    }
}

#[test]
fn design_beats_random_postures() {
    let ex = examples::puma_verotti2016();
    let mut rng = Rng(11);
    let cands = DMatrix::from_fn(200, 6, |_, _| rng.range(-2.5, 2.5));
    let design = design_postures(&ex.arm, &cands, 20, &DesignOptions::default()).unwrap();
    assert_eq!(design.indices.len(), 20);
    let mut unique = design.indices.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), 20);
    let best = *design.log_det.last().unwrap();
    // Twenty random subsets of 20 postures: the greedy D-optimal choice beats every one of them.
    for trial in 0..20 {
        let mut pick: Vec<usize> = (0..200).collect();
        for i in 0..20 {
            let j = i + (rng.next_u64() as usize) % (200 - i);
            pick.swap(i, j);
        }
        let sub = DMatrix::from_fn(20, 6, |i, j| cands[(pick[i], j)]);
        let all = design_postures(&ex.arm, &sub, 20, &DesignOptions::default()).unwrap();
        let random = *all.log_det.last().unwrap();
        assert!(
            best > random,
            "trial {trial}: design {best} vs random {random}"
        );
    }
}

#[test]
fn design_refuses_bad_input() {
    let ex = examples::puma_verotti2016();
    let cands = DMatrix::from_element(5, 6, 0.3);
    for count in [0, 6] {
        assert!(matches!(
            design_postures(&ex.arm, &cands, count, &DesignOptions::default()),
            Err(IdentifyError::InvalidParameter { what: "count", .. })
        ));
    }
    assert!(matches!(
        design_postures(&ex.arm, &DMatrix::zeros(5, 5), 2, &DesignOptions::default()),
        Err(IdentifyError::DimensionMismatch { .. })
    ));
    let opts = DesignOptions {
        loads: vec![],
        ..Default::default()
    };
    assert!(matches!(
        design_postures(&ex.arm, &cands, 2, &opts),
        Err(IdentifyError::InvalidParameter { what: "loads", .. })
    ));
}

#[test]
fn joint_fit_refuses_bad_input() {
    let ex = examples::puma_verotti2016();
    let data = synthesize_data(&ex.arm, &ex.kp, 3, 0.1, 0.0, 1);
    let opts = JointFitOptions::default();
    let mut bad = data.d.clone();
    bad[(0, 0)] = f64::NAN;
    assert_eq!(
        identify_joint_stiffness(&ex.arm, &data.q, &data.w, &bad, &opts),
        Err(IdentifyError::NonFinite { what: "D" })
    );
    assert!(matches!(
        identify_joint_stiffness(
            &ex.arm,
            &data.q.columns(0, 5).into_owned(),
            &data.w,
            &data.d,
            &opts
        ),
        Err(IdentifyError::DimensionMismatch {
            what: "Q columns",
            ..
        })
    ));
    // No deflection at all.
    assert!(matches!(
        identify_joint_stiffness(&ex.arm, &data.q, &data.w, &DMatrix::zeros(9, 6), &opts),
        Err(IdentifyError::TooFewMeasurements { .. })
    ));
    // A single posture with loads that never reach joint 6 (forces through the wrist axis): not identifiable.
    let q = DMatrix::from_element(1, 6, 0.0);
    let w = DMatrix::from_row_slice(1, 6, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(
        identify_joint_stiffness(&ex.arm, &q, &w, &DMatrix::from_element(1, 6, 1e-3), &opts)
            .is_err()
    );
    // Deflections against the loads: the spring would be negative.
    let neg = -&data.d;
    assert!(matches!(
        identify_joint_stiffness(&ex.arm, &data.q, &data.w, &neg, &opts),
        Err(IdentifyError::NonPositiveCompliance { .. })
    ));
    let bad_opts = JointFitOptions {
        huber_threshold: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        identify_joint_stiffness(&ex.arm, &data.q, &data.w, &data.d, &bad_opts),
        Err(IdentifyError::InvalidParameter {
            what: "huber_threshold",
            ..
        })
    ));
}

#[test]
fn cartesian_fit_refuses_bad_input() {
    let d = DMatrix::from_element(10, 6, 1e-3);
    assert!(matches!(
        fit_stiffness(&d, &DMatrix::zeros(10, 5), Point3::origin()),
        Err(IdentifyError::DimensionMismatch {
            what: "W columns",
            ..
        })
    ));
    assert!(matches!(
        fit_stiffness(
            &d.rows(0, 3).into_owned(),
            &DMatrix::zeros(3, 6),
            Point3::origin()
        ),
        Err(IdentifyError::TooFewMeasurements { .. })
    ));
    let mut w = DMatrix::from_element(10, 6, 1.0);
    w[(3, 2)] = f64::INFINITY;
    assert_eq!(
        fit_stiffness(&d, &w, Point3::origin()),
        Err(IdentifyError::NonFinite { what: "W" })
    );
    assert!(matches!(
        fit_stiffness(
            &DMatrix::zeros(10, 6),
            &DMatrix::zeros(10, 6),
            Point3::origin()
        ),
        Err(IdentifyError::TooFewMeasurements { .. })
    ));
}

/// `D Kᵀ`: row `i` is the wrench `K t_i`.
fn apply(d: &DMatrix<f64>, k: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(d.nrows(), 6, |i, j| {
        (0..6).map(|c| k[(j, c)] * d[(i, c)]).sum()
    })
}

fn random_twists(m: usize, seed: u64) -> DMatrix<f64> {
    let mut rng = Rng(seed);
    DMatrix::from_fn(m, 6, |_, c| rng.gauss() * if c < 3 { 1e-3 } else { 1e-2 })
}

fn scale_data(
    d: &DMatrix<f64>,
    w: &DMatrix<f64>,
    length: f64,
    force: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let d2 = DMatrix::from_fn(d.nrows(), 6, |i, c| {
        d[(i, c)] * if c < 3 { length } else { 1.0 }
    });
    let w2 = DMatrix::from_fn(w.nrows(), 6, |i, c| {
        w[(i, c)] * force * if c < 3 { 1.0 } else { length }
    });
    (d2, w2)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Exact data give the exact stiffness (relative 1e-9), unconstrained.
    #[test]
    fn exact_data_exact_stiffness(k in screw_core::strategies::spd_matrix6(), m in 10usize..40, seed in 0u64..1000) {
        let k = Matrix6::from_fn(|i, j| k[(i, j)] * if i < 3 && j < 3 { 1e4 } else if i >= 3 && j >= 3 { 1e2 } else { 1e3 });
        let k = (k + k.transpose()) * 0.5;
        prop_assume!(k.symmetric_eigenvalues().min() > 1e-6 * k.symmetric_eigenvalues().max());
        let d = random_twists(m, seed);
        let w = apply(&d, &k);
        let fit = fit_stiffness(&d, &w, Point3::new(0.1, 0.2, 0.3)).unwrap();
        prop_assert!((fit.stiffness.matrix - k).norm() <= 1e-9 * k.norm(), "relative error {} (constrained {}, excitation {:e})", (fit.stiffness.matrix - k).norm() / k.norm(), fit.constrained, fit.excitation.min());
        prop_assert_eq!(fit.warning.is_none(), fit.excitation.min() > isocomp::identify::EXCITATION_TOLERANCE);
        prop_assert!(!fit.constrained);
        prop_assert_eq!(fit.stiffness.point, Point3::new(0.1, 0.2, 0.3));
        prop_assert!(fit.residual_rms[0] <= 1e-9 * w.columns(0, 3).amax() && fit.residual_rms[1] <= 1e-9 * w.columns(3, 3).amax());
    }

    /// Millimetres instead of metres, kilonewtons instead of newtons: the fit of noisy (even inconsistent) data
    /// is the same stiffness in the new units, `K' = a S⁻¹ K S⁻¹ · s` (a congruence), to rounding.
    #[test]
    fn units_are_respected(length in prop::sample::select(vec![1e-3, 1e3, 0.0254, 7.0]), force in prop::sample::select(vec![1e-3, 1e3, 4.448]),
                           m in 6usize..30, seed in 0u64..1000, noise in 0.0..2.0f64) {
        let d = random_twists(m, seed);
        let mut rng = Rng(seed + 1);
        let k = Matrix6::from_diagonal(&Vector6::new(1e4, 2e4, 3e4, 50.0, 80.0, 20.0));
        let w = apply(&d, &k) + DMatrix::from_fn(m, 6, |_, c| noise * rng.gauss() * if c < 3 { 10.0 } else { 0.5 });
        let base = fit_stiffness(&d, &w, Point3::origin()).unwrap();
        let (d2, w2) = scale_data(&d, &w, length, force);
        let scaled = fit_stiffness(&d2, &w2, Point3::origin()).unwrap();
        // w' = diag(a, a·s) w, t' = diag(s, 1) t  ⇒  K' = diag(a, a s) K diag(1/s, 1).
        let expect = Matrix6::from_fn(|i, j| base.stiffness.matrix[(i, j)] * force * if i < 3 { 1.0 } else { length } / if j < 3 { length } else { 1.0 });
        let err = (scaled.stiffness.matrix - expect).norm() / expect.norm();
        // Exact (rounding) when the constraint is inactive; to the projected-gradient accuracy (about 1e-9
        // relative, see `fit_stiffness`) when active.
        let tol = if base.constrained { 1e-7 } else { 1e-9 };
        prop_assert!(err < tol, "relative difference {err} (constrained: {})", base.constrained);
        prop_assert_eq!(base.constrained, scaled.constrained);
        let se = Matrix6::from_fn(|i, j| base.stderr[(i, j)] * force * if i < 3 { 1.0 } else { length } / if j < 3 { length } else { 1.0 });
        // Exact data: standard errors at rounding level, compared against the stiffness itself.
        prop_assert!((scaled.stderr - se).norm() <= 1e-6 * se.norm() + 1e-9 * expect.norm());
    }

    /// Joint stiffnesses from exact linear-model data on random arms: exact to 1e-9, with every backend.
    #[test]
    fn joint_stiffness_exact(arm in screw_core::strategies::dh_chain(4), seed in 0u64..1000) {
        let n = arm.dof();
        let mut rng = Rng(seed);
        let kp: Vec<f64> = (0..n).map(|_| rng.range(50.0, 5000.0)).collect();
        let m = 30;
        let q = DMatrix::from_fn(m, n, |_, _| rng.range(-2.5, 2.5));
        let w = DMatrix::from_fn(m, 6, |_, _| rng.gauss());
        let mut d = DMatrix::zeros(m, 6);
        for i in 0..m {
            let qi: Vec<f64> = q.row(i).iter().copied().collect();
            let j = arm.jacobian(&qi, &Point3::origin()).unwrap();
            let c = DMatrix::from_diagonal(&DVector::from_iterator(n, kp.iter().map(|k| 1.0 / k)));
            let t = &j * c * j.transpose() * w.row(i).transpose();
            d.row_mut(i).copy_from(&t.transpose());
        }
        let fit = identify_joint_stiffness(&arm, &q, &w, &d, &JointFitOptions::default());
        prop_assume!(fit.as_ref().is_ok_and(|f| f.cond < 1e5));
        let fit = fit.unwrap();
        for (j, k) in kp.iter().enumerate() {
            prop_assert!((fit.k[j] - k).abs() <= 1e-9 * k, "joint {}: {} vs {}", j, fit.k[j], k);
        }
    }

    /// The three least-squares backends agree on well-conditioned problems.
    #[test]
    fn backends_agree(rows in 10usize..300, cols in 1usize..8, seed in 0u64..1000) {
        let mut rng = Rng(seed);
        let a = DMatrix::from_fn(rows, cols, |_, j| rng.gauss() * 10f64.powi(j as i32 - 3));
        let b = DVector::from_fn(rows, |_, _| rng.gauss());
        let reference = least_squares_with(&a, &b, Backend::NalgebraQr).unwrap();
        for backend in [Backend::default(), Backend::NormalEquations] {
            let other = least_squares_with(&a, &b, backend).unwrap();
            let scale = reference.x.norm().max(1e-300);
            prop_assert!((other.x - &reference.x).norm() <= 1e-8 * scale);
            prop_assert!((other.residual_norm - reference.residual_norm).abs() <= 1e-8 * (1.0 + reference.residual_norm));
        }
    }
}

#[test]
fn least_squares_rank_deficient_is_minimum_norm() {
    // Two identical columns: x₁ + x₂ = 1 is all the data say; the minimum-norm answer splits it.
    let a = DMatrix::from_row_slice(3, 2, &[1.0, 1.0, 2.0, 2.0, 3.0, 3.0]);
    let b = DVector::from_vec(vec![1.0, 2.0, 3.0]);
    let ls = least_squares_with(&a, &b, Backend::default()).unwrap();
    assert_eq!(ls.rank, 1);
    assert!(ls.cond.is_infinite());
    assert!((ls.x[0] - 0.5).abs() < 1e-12 && (ls.x[1] - 0.5).abs() < 1e-12);
    assert!(ls.normal_inverse[(0, 0)].is_infinite());
    assert!(matches!(
        least_squares_with(
            &DMatrix::zeros(1, 2),
            &DVector::zeros(1),
            Backend::default()
        ),
        Err(IdentifyError::TooFewMeasurements { .. })
    ));
}

// The constrained fits iterate (projected gradient, up to a few thousand 6 × 6 eigen-decompositions): fewer
// cases keep the unoptimised test build quick.
proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Whatever the data (random, inconsistent, rank-deficient), the fitted K is symmetric positive definite,
    /// and the warning is set exactly when a direction is not excited.
    #[test]
    fn fitted_stiffness_is_always_spd(m in 4usize..30, seed in 0u64..1000, dropped in 0usize..4, negate in any::<bool>()) {
        let mut rng = Rng(seed);
        let mut d = DMatrix::from_fn(m, 6, |_, c| rng.gauss() * if c < 3 { 1e-3 } else { 1e-2 });
        for c in 0..dropped {
            d.column_mut(5 - c).fill(0.0);
        }
        let mut w = DMatrix::from_fn(m, 6, |_, _| rng.gauss() * 10.0);
        if negate {
            // Wrenches that oppose the displacements: the unconstrained fit is negative definite.
            w = -apply(&d, &Matrix6::<f64>::from_diagonal(&Vector6::new(1e4, 1e4, 1e4, 10.0, 10.0, 10.0)));
        }
        let fit = fit_stiffness(&d, &w, Point3::origin()).unwrap();
        let k = fit.stiffness.matrix;
        prop_assert!((k - k.transpose()).norm() <= 1e-12 * k.norm());
        prop_assert!(k.cholesky().is_some(), "not positive definite: {}", k.symmetric_eigenvalues());
        prop_assert_eq!(fit.warning.is_some(), dropped > 0 || fit.excitation.min() <= 1e-3);
        if let Some(FitWarning::WeakExcitation { rank, directions }) = &fit.warning {
            prop_assert!(*rank <= 6 - dropped);
            prop_assert_eq!(directions.len(), 6 - *rank);
        }
        if negate {
            prop_assert!(fit.constrained);
        }
    }

    /// The constrained fit minimises the misfit over the cone: no worse than the eigenvalue-clipped
    /// unconstrained solution (the projection that ignores the data) nor than SPD perturbations of itself.
    #[test]
    fn constrained_fit_beats_projection(m in 8usize..30, seed in 0u64..1000) {
        let mut rng = Rng(seed);
        let d = DMatrix::from_fn(m, 6, |_, c| rng.gauss() * if c < 3 { 1e-3 } else { 1e-2 });
        // A "stiffness" with a negative direction: the constraint is active.
        let k = Matrix6::from_diagonal(&Vector6::new(1e4, 2e4, -3e3, 50.0, 80.0, 20.0));
        let w = apply(&d, &k) + DMatrix::from_fn(m, 6, |_, c| rng.gauss() * if c < 3 { 0.1 } else { 1e-3 });
        let fit = fit_stiffness(&d, &w, Point3::origin()).unwrap();
        prop_assert!(fit.constrained);
        // The fit's weights (see `fit_stiffness`): force residuals by rms|δp|², moment residuals by rms|δθ|².
        let rms = |x: &DMatrix<f64>, c0: usize| x.columns(c0, 3).norm();
        let (wl, wa) = (rms(&d, 0).powi(2), rms(&d, 3).powi(2));
        let misfit = |k: &Matrix6<f64>| {
            let r = &w - apply(&d, k);
            (0..m).map(|i| (0..6).map(|c| r[(i, c)].powi(2) * if c < 3 { wl } else { wa }).sum::<f64>()).sum::<f64>()
        };
        // The unconstrained symmetric least squares, then its eigenvalues clipped at zero.
        let pairs: Vec<(usize, usize)> = (0..6).flat_map(|p| (p..6).map(move |q| (p, q))).collect();
        let a = DMatrix::from_fn(6 * m, 21, |row, col| {
            let (i, r) = (row / 6, row % 6);
            let (p, q) = pairs[col];
            let s = if r < 3 { wl.sqrt() } else { wa.sqrt() };
            s * (if r == p { d[(i, q)] } else { 0.0 } + if r == q && p != q { d[(i, p)] } else { 0.0 })
        });
        let b = DVector::from_fn(6 * m, |row, _| w[(row / 6, row % 6)] * if row % 6 < 3 { wl.sqrt() } else { wa.sqrt() });
        let x = least_squares_with(&a, &b, Backend::NalgebraQr).unwrap().x;
        let mut k0 = Matrix6::zeros();
        for (col, (p, q)) in pairs.iter().enumerate() {
            k0[(*p, *q)] = x[col];
            k0[(*q, *p)] = x[col];
        }
        let e = k0.symmetric_eigen();
        let clipped = e.eigenvectors * Matrix6::from_diagonal(&e.eigenvalues.map(|l| l.max(0.0))) * e.eigenvectors.transpose();
        let best = misfit(&fit.stiffness.matrix);
        prop_assert!(best <= misfit(&clipped) * (1.0 + 1e-9), "{} vs projection {}", best, misfit(&clipped));
        for _ in 0..10 {
            let p = Matrix6::from_fn(|_, _| rng.gauss());
            let trial = fit.stiffness.matrix + (p + p.transpose()) * (1e-4 * fit.stiffness.matrix.norm());
            if trial.cholesky().is_some() {
                prop_assert!(best <= misfit(&trial) * (1.0 + 1e-9));
            }
        }
    }
}
