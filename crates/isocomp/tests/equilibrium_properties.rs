//! Properties of the quasi-static equilibrium solver: the exact tangent against finite differences, the
//! solution against an independent residual, the linear limit, load stepping, and every error variant.
use isocomp::equilibrium::{
    linear_response, load_geometric_stiffness, solve, solve_into, EquilibriumError,
    EquilibriumParams, Workspace,
};
use nalgebra::{DMatrix, DVector, Point3, Vector3, Vector6};
use proptest::prelude::*;
use screw_core::{strategies, SerialChain, Wrench};

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 96,
        ..ProptestConfig::default()
    }
}

/// `τ(q) = J(q)ᵀ w` with `J` at the current tool point: the generalized load the tangent differentiates.
fn generalized_load(
    chain: &SerialChain,
    q: &[f64],
    tool: &Point3<f64>,
    w: &Vector6<f64>,
) -> DVector<f64> {
    chain.jacobian(q, tool).unwrap().transpose() * w
}

fn tool_point_at(chain: &SerialChain, q: &[f64], tool: &Point3<f64>) -> Point3<f64> {
    chain.base_from_tip(q).unwrap() * tool
}

fn stiffness_from(diag: &[f64], coupling: f64) -> DMatrix<f64> {
    let n = diag.len();
    DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            diag[i]
        } else {
            coupling * ((i + 2 * j) as f64).sin()
        }
    })
}

proptest! {
    #![proptest_config(config())]

    /// The analytic geometric stiffness equals central differences of `J(q)ᵀ w`, for revolute and prismatic
    /// joints, standard and modified DH, any tool point.
    #[test]
    fn geometric_stiffness_matches_finite_differences(
        chain in (1usize..=7).prop_flat_map(strategies::dh_chain),
        q_seed in prop::collection::vec(-3.0..3.0f64, 7),
        tool in strategies::vector3(0.3),
        f in strategies::vector3(2.0),
        m in strategies::vector3(2.0),
    ) {
        let n = chain.dof();
        let q = &q_seed[..n];
        let tool = Point3::from(tool);
        let w = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        let j = chain.jacobian(q, &tool).unwrap();
        let g = load_geometric_stiffness(&chain, &j, &w).unwrap();
        let h = 1e-6;
        for col in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[col] += h;
            qm[col] -= h;
            let fd = (generalized_load(&chain, &qp, &tool, &w) - generalized_load(&chain, &qm, &tool, &w)) / (2.0 * h);
            for row in 0..n {
                prop_assert!(
                    (g[(row, col)] - fd[row]).abs() < 1e-6 * (1.0 + fd[row].abs()),
                    "G[{},{}] = {} vs finite difference {}", row, col, g[(row, col)], fd[row]
                );
            }
        }
    }

    /// A dead force (no couple) is conservative: its geometric stiffness is the Hessian of `f·P(q)`, hence
    /// symmetric.
    #[test]
    fn geometric_stiffness_of_a_pure_force_is_symmetric(
        chain in (1usize..=7).prop_flat_map(strategies::dh_chain),
        q_seed in prop::collection::vec(-3.0..3.0f64, 7),
        f in strategies::vector3(2.0),
    ) {
        let n = chain.dof();
        let j = chain.jacobian(&q_seed[..n], &Point3::origin()).unwrap();
        let g = load_geometric_stiffness(&chain, &j, &Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)).unwrap();
        prop_assert!((&g - g.transpose()).norm() < 1e-12 * (1.0 + g.norm()));
    }

    /// The returned `q` satisfies the equilibrium equation, checked with an independent Jacobian evaluation,
    /// and the reported displacement is the forward-kinematics difference.
    #[test]
    fn solution_satisfies_equilibrium(
        (chain, q_e) in strategies::chain_and_posture_away_from_singularity(6, 50.0),
        diag in prop::collection::vec(50.0..500.0f64, 6),
        coupling in -10.0..10.0f64,
        f in strategies::vector3(1.0),
        m in strategies::vector3(0.5),
    ) {
        let k = stiffness_from(&diag, coupling);
        let p_e = tool_point_at(&chain, &q_e, &Point3::origin());
        let w = Wrench::new(f, m, p_e);
        let eq = solve(&chain, &q_e, &k, &w, &EquilibriumParams::default()).unwrap();
        let dq = DVector::from_iterator(6, eq.q.iter().zip(&q_e).map(|(a, b)| a - b));
        let r = &k * &dq - generalized_load(&chain, &eq.q, &Point3::origin(), &w.to_vector());
        prop_assert!(r.norm() < 1e-9, "residual {}", r.norm());
        prop_assert!((eq.residual - r.norm()).abs() < 1e-9);
        let p = tool_point_at(&chain, &eq.q, &Point3::origin());
        prop_assert!(((p - p_e) - eq.displacement).norm() < 1e-14);
        // Newton from q_e with the exact tangent: a handful of iterations for loads this small.
        prop_assert!(eq.iterations <= 8, "{} iterations", eq.iterations);
    }

    /// A wrench given about another point is the same load: it is referred to the tool point first.
    #[test]
    fn wrench_reference_point_does_not_matter(
        (chain, q_e) in strategies::chain_and_posture_away_from_singularity(6, 50.0),
        f in strategies::vector3(1.0),
        m in strategies::vector3(0.5),
        elsewhere in strategies::point3(),
    ) {
        let k = DMatrix::from_diagonal_element(6, 6, 300.0);
        let p_e = tool_point_at(&chain, &q_e, &Point3::origin());
        let w = Wrench::new(f, m, p_e);
        let params = EquilibriumParams::default();
        let a = solve(&chain, &q_e, &k, &w, &params).unwrap();
        let b = solve(&chain, &q_e, &k, &w.at(elsewhere), &params).unwrap();
        let dq: f64 = a.q.iter().zip(&b.q).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        prop_assert!(dq < 1e-10);
    }

    /// The finite response tends to `C w` at second order: halving a load quarters the error.
    #[test]
    fn error_to_linear_prediction_is_second_order(
        (chain, q_e) in strategies::chain_and_posture_away_from_singularity(6, 30.0),
        f in strategies::unit_vector3(),
        m in strategies::unit_vector3(),
    ) {
        let k = DMatrix::from_diagonal_element(6, 6, 200.0);
        let p_e = tool_point_at(&chain, &q_e, &Point3::origin());
        let params = EquilibriumParams::default();
        let error = |s: f64| {
            let w = Wrench::new(f * s, m * (0.5 * s), p_e);
            let eq = solve(&chain, &q_e, &k, &w, &params).unwrap();
            let lin = linear_response(&chain, &q_e, &k, &w, &params).unwrap();
            (eq.twist().to_vector() - lin.to_vector()).norm()
        };
        let (e1, e2) = (error(2.0), error(1.0));
        // Skip the rare loads whose second-order term nearly vanishes (the ratio is then round-off).
        prop_assume!(e2 > 1e-9);
        let ratio = e1 / e2;
        prop_assert!((ratio - 4.0).abs() < 0.6, "ratio {} ({} / {})", ratio, e1, e2);
    }

    /// Load stepping reaches the same (unique, small-load) equilibrium as one step, and the workspace
    /// variant returns what `solve` does.
    #[test]
    fn load_steps_and_workspace_agree(
        (chain, q_e) in strategies::chain_and_posture_away_from_singularity(6, 50.0),
        f in strategies::vector3(3.0),
        m in strategies::vector3(1.0),
        steps in 2usize..6,
    ) {
        let k = DMatrix::from_diagonal_element(6, 6, 150.0);
        let p_e = tool_point_at(&chain, &q_e, &Point3::origin());
        let w = Wrench::new(f, m, p_e);
        let one = solve(&chain, &q_e, &k, &w, &EquilibriumParams::default()).unwrap();
        let stepped = EquilibriumParams { load_steps: steps, max_iterations: 200, ..Default::default() };
        let mut ws = Workspace::new(6);
        let mut q = [0.0; 6];
        let many = solve_into(&chain, &q_e, &k, &w, &stepped, &mut ws, &mut q).unwrap();
        let dq: f64 = one.q.iter().zip(&q).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        prop_assert!(dq < 1e-9, "q differs by {}", dq);
        prop_assert!((many.displacement - one.displacement).norm() < 1e-9);
        prop_assert!(many.iterations >= one.iterations);
    }
}

fn one_link() -> SerialChain {
    SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap()
}

#[test]
fn one_link_arm_matches_closed_form() {
    // 1R arm of length L, k, tip force F along +y (dead): k q = F L cos q. Check q independently.
    let (k, f) = (2.0, 1.5);
    let arm = one_link();
    let w = Wrench::new(
        Vector3::y() * f,
        Vector3::zeros(),
        Point3::new(1.0, 0.0, 0.0),
    );
    let eq = solve(
        &arm,
        &[0.0],
        &DMatrix::from_element(1, 1, k),
        &w,
        &EquilibriumParams {
            abs_tolerance: 1e-14,
            rel_tolerance: 1e-14,
            ..Default::default()
        },
    )
    .unwrap();
    let q = eq.q[0];
    assert!((k * q - f * q.cos()).abs() < 1e-12, "q = {q}");
    // A large rotation (≈ 35°): the finite displacement is a chord, the rotation vector exact.
    assert!((eq.displacement - Vector3::new(q.cos() - 1.0, q.sin(), 0.0)).norm() < 1e-12);
    assert!((eq.rotation - Vector3::z() * q).norm() < 1e-12);
}

#[test]
fn zero_load_returns_the_reference_posture() {
    let arm = SerialChain::from_dh(&[0.1, 0.0], &[0.3, 0.4], &[0.5, 0.0]).unwrap();
    let q_e = [0.2, -0.7];
    let k = DMatrix::from_diagonal_element(2, 2, 10.0);
    let w = Wrench::zero(Point3::new(1.0, 2.0, 3.0));
    let eq = solve(&arm, &q_e, &k, &w, &EquilibriumParams::default()).unwrap();
    assert_eq!(eq.q, q_e.to_vec());
    assert_eq!(eq.iterations, 0);
    // Forward kinematics is recomputed at the (identical) result: round-off only.
    assert!(eq.displacement.norm() < 1e-15);
    assert!(eq.rotation.norm() < 1e-15);
}

#[test]
fn dimension_errors() {
    let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    let w = Wrench::zero(Point3::origin());
    let p = EquilibriumParams::default();
    let k2 = DMatrix::from_diagonal_element(2, 2, 1.0);
    assert_eq!(
        solve(&arm, &[0.0], &k2, &w, &p).unwrap_err(),
        EquilibriumError::DimensionMismatch {
            what: "q_e",
            expected: 2,
            found: 1
        }
    );
    assert_eq!(
        solve(&arm, &[0.0, 0.0], &DMatrix::zeros(2, 3), &w, &p).unwrap_err(),
        EquilibriumError::DimensionMismatch {
            what: "k columns",
            expected: 2,
            found: 3
        }
    );
    let mut ws = Workspace::new(3);
    let mut q = [0.0; 2];
    assert_eq!(
        solve_into(&arm, &[0.0, 0.0], &k2, &w, &p, &mut ws, &mut q).unwrap_err(),
        EquilibriumError::DimensionMismatch {
            what: "workspace joints",
            expected: 2,
            found: 3
        }
    );
    let mut ws = Workspace::new(2);
    let mut q = [0.0; 3];
    assert_eq!(
        solve_into(&arm, &[0.0, 0.0], &k2, &w, &p, &mut ws, &mut q).unwrap_err(),
        EquilibriumError::DimensionMismatch {
            what: "q_out",
            expected: 2,
            found: 3
        }
    );
}

#[test]
fn geometric_stiffness_checks_its_inputs() {
    let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    let j3 = nalgebra::Matrix6xX::zeros(3);
    assert_eq!(
        load_geometric_stiffness(&arm, &j3, &Vector6::zeros()).unwrap_err(),
        EquilibriumError::DimensionMismatch {
            what: "jacobian columns",
            expected: 2,
            found: 3
        }
    );
    let j2 = arm.jacobian(&[0.0, 0.0], &Point3::origin()).unwrap();
    let bad = Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        load_geometric_stiffness(&arm, &j2, &bad).unwrap_err(),
        EquilibriumError::NonFinite { .. }
    ));
}

#[test]
fn non_finite_inputs_are_rejected() {
    let arm = one_link();
    let k = DMatrix::from_element(1, 1, 1.0);
    let w = Wrench::new(Vector3::x(), Vector3::zeros(), Point3::origin());
    let p = EquilibriumParams::default();
    let nonfinite = |e: EquilibriumError| match e {
        EquilibriumError::NonFinite { what } => what,
        other => panic!("expected NonFinite, got {other:?}"),
    };
    assert_eq!(
        nonfinite(solve(&arm, &[f64::NAN], &k, &w, &p).unwrap_err()),
        "q_e"
    );
    assert_eq!(
        nonfinite(
            solve(
                &arm,
                &[0.0],
                &DMatrix::from_element(1, 1, f64::INFINITY),
                &w,
                &p
            )
            .unwrap_err()
        ),
        "k"
    );
    let bad_w = Wrench::new(
        Vector3::new(f64::NAN, 0.0, 0.0),
        Vector3::zeros(),
        Point3::origin(),
    );
    assert_eq!(
        nonfinite(solve(&arm, &[0.0], &k, &bad_w, &p).unwrap_err()),
        "wrench"
    );
    let bad_p = EquilibriumParams {
        tool_point: Point3::new(0.0, f64::INFINITY, 0.0),
        ..p
    };
    assert_eq!(
        nonfinite(solve(&arm, &[0.0], &k, &w, &bad_p).unwrap_err()),
        "tool_point"
    );
    assert_eq!(
        nonfinite(linear_response(&arm, &[f64::NAN], &k, &w, &p).unwrap_err()),
        "q_e"
    );
}

#[test]
fn invalid_parameters_are_rejected() {
    let arm = one_link();
    let k = DMatrix::from_element(1, 1, 1.0);
    let w = Wrench::zero(Point3::origin());
    for (params, which) in [
        (
            EquilibriumParams {
                load_steps: 0,
                ..Default::default()
            },
            "load_steps",
        ),
        (
            EquilibriumParams {
                abs_tolerance: -1.0,
                ..Default::default()
            },
            "abs_tolerance",
        ),
        (
            EquilibriumParams {
                rel_tolerance: f64::NAN,
                ..Default::default()
            },
            "rel_tolerance",
        ),
        (
            EquilibriumParams {
                abs_tolerance: 0.0,
                rel_tolerance: 0.0,
                ..Default::default()
            },
            "abs_tolerance",
        ),
    ] {
        match solve(&arm, &[0.0], &k, &w, &params).unwrap_err() {
            EquilibriumError::InvalidParameter { what, .. } => assert_eq!(what, which),
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }
}

#[test]
fn singular_tangent_is_reported() {
    // Zero stiffness and a couple about the (parallel) joint axes of a planar arm: the couple has no
    // geometric stiffness, so the tangent is the zero matrix.
    let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
    let w = Wrench::new(Vector3::zeros(), Vector3::z(), Point3::origin());
    let err = solve(
        &arm,
        &[0.1, 0.2],
        &DMatrix::zeros(2, 2),
        &w,
        &EquilibriumParams::default(),
    )
    .unwrap_err();
    match err {
        EquilibriumError::SingularTangent { iteration, cond } => {
            assert_eq!(iteration, 1);
            assert!(cond.is_infinite() || cond > 1e12, "cond {cond}");
        }
        other => panic!("expected SingularTangent, got {other:?}"),
    }
    // The linear prediction needs k⁻¹.
    let k = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
    match linear_response(&arm, &[0.1, 0.2], &k, &w, &EquilibriumParams::default()).unwrap_err() {
        EquilibriumError::SingularTangent { iteration: 0, cond } => {
            assert!(cond > 1e12, "cond {cond}")
        }
        other => panic!("expected SingularTangent, got {other:?}"),
    }
}

#[test]
fn iteration_budget_is_enforced() {
    // A large rotation needs several Newton steps; one is not enough.
    let arm = one_link();
    let w = Wrench::new(
        Vector3::y() * 1.5,
        Vector3::zeros(),
        Point3::new(1.0, 0.0, 0.0),
    );
    let params = EquilibriumParams {
        max_iterations: 1,
        ..Default::default()
    };
    match solve(&arm, &[0.0], &DMatrix::from_element(1, 1, 2.0), &w, &params).unwrap_err() {
        EquilibriumError::NoConvergence {
            iterations,
            residual,
            tolerance,
        } => {
            assert_eq!(iterations, 1);
            assert!(residual > tolerance && residual.is_finite());
        }
        other => panic!("expected NoConvergence, got {other:?}"),
    }
}

#[test]
fn buckled_branch_is_found_with_load_steps() {
    // 1R arm under a compressive tip force F > k/L plus a small couple: the straight posture is unstable
    // and the equilibrium is the buckled one, k q = F L sin q + m.
    let arm = one_link();
    let (k, f, m) = (1.0, 2.0, 0.05);
    let w = Wrench::new(
        Vector3::x() * -f,
        Vector3::z() * m,
        Point3::new(1.0, 0.0, 0.0),
    );
    let params = EquilibriumParams {
        load_steps: 20,
        max_iterations: 400,
        ..Default::default()
    };
    let eq = solve(&arm, &[0.0], &DMatrix::from_element(1, 1, k), &w, &params).unwrap();
    let q = eq.q[0];
    assert!((k * q - f * q.sin() - m).abs() < 1e-10, "q = {q}");
    assert!(q > 1.0, "buckled branch expected, q = {q}");
}
