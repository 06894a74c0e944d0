//! The damped Newton solver: quadratic convergence on a known root, the step limit, the step tolerance, and
//! each error variant.
use nalgebra::{DMatrix, DVector, Dyn, Matrix2, Vector2, U2};
use proptest::prelude::*;
use screw_core::newton::{
    lu_solve_in_place, solve, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace,
};

/// The circle `x² + y² = ρ²` cut by the line `y = m x`; records every residual norm it is asked for.
struct CircleLine {
    rho: f64,
    m: f64,
    norms: Vec<f64>,
}

impl CircleLine {
    fn new(rho: f64, m: f64) -> Self {
        Self {
            rho,
            m,
            norms: Vec::new(),
        }
    }

    fn root(&self) -> Vector2<f64> {
        let x = self.rho / (1.0 + self.m * self.m).sqrt();
        Vector2::new(x, self.m * x)
    }
}

impl NewtonProblem<U2> for CircleLine {
    type Error = NewtonError;
    fn residual(&mut self, x: &Vector2<f64>, r: &mut Vector2<f64>) -> Result<(), NewtonError> {
        *r = Vector2::new(x.norm_squared() - self.rho * self.rho, x.y - self.m * x.x);
        self.norms.push(r.norm());
        Ok(())
    }
    fn tangent(&mut self, x: &Vector2<f64>, t: &mut Matrix2<f64>) -> Result<(), NewtonError> {
        *t = Matrix2::new(2.0 * x.x, 2.0 * x.y, -self.m, 1.0);
        Ok(())
    }
}

#[test]
fn converges_quadratically_to_the_known_root() {
    let mut p = CircleLine::new(2.0, 0.5);
    let mut x = Vector2::new(2.0, 2.0);
    let report = solve(
        &mut p,
        &mut x,
        &mut NewtonWorkspace::new_fixed(),
        &NewtonParams {
            tolerance: 1e-13,
            ..Default::default()
        },
    )
    .unwrap();
    // ‖T⁻¹‖ ≈ 0.6 at the root: the error is at most that times the tolerance.
    assert!((x - p.root()).amax() < 1e-13, "{x} vs {}", p.root());
    assert!(report.residual <= 1e-13);
    // From this start every full step is accepted: the recorded norms are the iterates' residuals.
    assert_eq!(p.norms.len(), report.iterations + 1);
    // Quadratic: r_{k+1} ≤ C r_k² with a C of order |T⁻¹|·|r''| (here about 1), on the steps above round-off.
    let pairs: Vec<_> = p
        .norms
        .windows(2)
        .filter(|w| w[0] > 1e-6 && w[0] < 0.5)
        .collect();
    assert!(pairs.len() >= 2, "norms {:?}", p.norms);
    for w in pairs {
        assert!(w[1] <= 2.0 * w[0] * w[0], "not quadratic: {:?}", p.norms);
    }
}

proptest! {
    #[test]
    fn finds_the_root_from_anywhere_in_the_quadrant(
        rho in 0.1f64..10.0, m in 0.1f64..10.0, x0 in 0.05f64..20.0, y0 in 0.05f64..20.0,
    ) {
        let mut p = CircleLine::new(rho, m);
        let mut x = Vector2::new(x0, y0);
        let params = NewtonParams { tolerance: 1e-12 * rho * rho, ..Default::default() };
        let report = solve(&mut p, &mut x, &mut NewtonWorkspace::new_fixed(), &params).unwrap();
        prop_assert!(report.residual <= params.tolerance);
        // First order, the error is T⁻¹ r at the root: bounded by ‖T⁻¹‖ times the tolerance (twice, for the
        // second-order remainder).
        let root = p.root();
        let t = Matrix2::new(2.0 * root.x, 2.0 * root.y, -m, 1.0);
        let bound = 2.0 * t.try_inverse().unwrap().norm() * params.tolerance;
        prop_assert!((x - root).norm() <= bound, "{} vs {}, bound {}", x, root, bound);
    }
}

/// `x³ = c` for each coordinate, dynamic size; a problem that can refuse to be evaluated.
struct Cubes {
    c: Vec<f64>,
    refuse_above: f64,
}

#[derive(Debug, PartialEq)]
enum CubeError {
    Newton(NewtonError),
    Refused,
}

impl From<NewtonError> for CubeError {
    fn from(e: NewtonError) -> Self {
        CubeError::Newton(e)
    }
}

impl NewtonProblem<Dyn> for Cubes {
    type Error = CubeError;
    fn residual(&mut self, x: &DVector<f64>, r: &mut DVector<f64>) -> Result<(), CubeError> {
        if x.amax() > self.refuse_above {
            return Err(CubeError::Refused);
        }
        for i in 0..x.len() {
            r[i] = x[i].powi(3) - self.c[i];
        }
        Ok(())
    }
    fn tangent(&mut self, x: &DVector<f64>, t: &mut DMatrix<f64>) -> Result<(), CubeError> {
        t.fill(0.0);
        for i in 0..x.len() {
            t[(i, i)] = 3.0 * x[i] * x[i];
        }
        Ok(())
    }
}

fn cubes() -> Cubes {
    Cubes {
        c: vec![1.0, 8.0, 27.0],
        refuse_above: f64::INFINITY,
    }
}

#[test]
fn dynamic_size_and_problem_errors() {
    let mut x = DVector::from_element(3, 1.0);
    let mut ws = NewtonWorkspace::new(3);
    solve(&mut cubes(), &mut x, &mut ws, &NewtonParams::default()).unwrap();
    // The error is at most r / (3 xᵢ²) ≤ 1e-12 / 3.
    assert!((&x - DVector::from_vec(vec![1.0, 2.0, 3.0])).amax() < 1e-12 / 3.0);
    assert!(ws.residual().amax() <= 1e-12);
    // A problem error ends the solve as itself.
    let mut p = Cubes {
        refuse_above: 0.5,
        ..cubes()
    };
    let err = solve(&mut p, &mut x, &mut ws, &NewtonParams::default()).unwrap_err();
    assert_eq!(err, CubeError::Refused);
    // A workspace of the wrong size is refused.
    let err = solve(
        &mut cubes(),
        &mut x,
        &mut NewtonWorkspace::new(2),
        &NewtonParams::default(),
    )
    .unwrap_err();
    assert!(matches!(
        err,
        CubeError::Newton(NewtonError::InvalidParameter {
            what: "workspace",
            ..
        })
    ));
}

#[test]
fn singular_tangent_reports_iteration_and_condition() {
    // x³ = 1 from x = 0: the tangent 3x² is zero at the start.
    let mut x = DVector::from_element(3, 0.0);
    let err = solve(
        &mut cubes(),
        &mut x,
        &mut NewtonWorkspace::new(3),
        &NewtonParams::default(),
    )
    .unwrap_err();
    match err {
        CubeError::Newton(NewtonError::SingularTangent { iteration, cond }) => {
            assert_eq!(iteration, 1);
            assert!(cond.is_infinite(), "cond {cond}");
        }
        other => panic!("expected SingularTangent, got {other:?}"),
    }
    // Nearly singular (one coordinate at 1e-9: pivot 3e-18 against max 3): refused with a huge condition.
    let mut x = DVector::from_vec(vec![1.0, 1e-9, 1.0]);
    match solve(
        &mut cubes(),
        &mut x,
        &mut NewtonWorkspace::new(3),
        &NewtonParams::default(),
    ) {
        Err(CubeError::Newton(NewtonError::SingularTangent { iteration: 1, cond })) => {
            assert!(cond > 1e17, "cond {cond}")
        }
        other => panic!("expected SingularTangent, got {other:?}"),
    }
}

#[test]
fn no_convergence_reports_iterations_residual_and_tolerance() {
    let mut x = DVector::from_element(3, 10.0);
    let params = NewtonParams {
        max_iterations: 2,
        ..Default::default()
    };
    match solve(&mut cubes(), &mut x, &mut NewtonWorkspace::new(3), &params) {
        Err(CubeError::Newton(NewtonError::NoConvergence {
            iterations,
            residual,
            tolerance,
        })) => {
            assert_eq!(iterations, 2);
            assert_eq!(tolerance, 1e-12);
            assert!(residual > tolerance && residual.is_finite());
        }
        other => panic!("expected NoConvergence, got {other:?}"),
    }
    // No descent along the Newton direction: r(x) = x² + 1 has no root, Newton stalls near x = 0.
    struct NoRoot;
    impl NewtonProblem<nalgebra::U1> for NoRoot {
        type Error = NewtonError;
        fn residual(
            &mut self,
            x: &nalgebra::Vector1<f64>,
            r: &mut nalgebra::Vector1<f64>,
        ) -> Result<(), NewtonError> {
            r[0] = x[0] * x[0] + 1.0;
            Ok(())
        }
        fn tangent(
            &mut self,
            x: &nalgebra::Vector1<f64>,
            t: &mut nalgebra::Matrix1<f64>,
        ) -> Result<(), NewtonError> {
            t[0] = 2.0 * x[0];
            Ok(())
        }
    }
    let mut x = nalgebra::Vector1::new(0.3);
    match solve(
        &mut NoRoot,
        &mut x,
        &mut NewtonWorkspace::new_fixed(),
        &NewtonParams::default(),
    ) {
        Err(NewtonError::NoConvergence { residual, .. }) => {
            assert!(residual >= 1.0);
            // Left at the last accepted iterate, which is no worse than the start.
            assert!(x[0].abs() <= 0.3);
        }
        Err(NewtonError::SingularTangent { .. }) => {}
        other => panic!("expected NoConvergence, got {other:?}"),
    }
}

#[test]
fn non_finite_start_and_step_are_reported() {
    let mut x = DVector::from_vec(vec![1.0, f64::NAN, 1.0]);
    match solve(
        &mut cubes(),
        &mut x,
        &mut NewtonWorkspace::new(3),
        &NewtonParams::default(),
    ) {
        Err(CubeError::Newton(NewtonError::NonFinite { iteration: 0 })) => {}
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // A finite residual but an overflowing step: x³ = 1e150 from x = 1e-100, step 1e150 / 3e-200.
    let mut p = Cubes {
        c: vec![1e150],
        refuse_above: f64::INFINITY,
    };
    let mut x = DVector::from_element(1, 1e-100);
    match solve(
        &mut p,
        &mut x,
        &mut NewtonWorkspace::new(1),
        &NewtonParams::default(),
    ) {
        Err(CubeError::Newton(NewtonError::NonFinite { iteration: 1 })) => {}
        other => panic!("expected NonFinite at iteration 1, got {other:?}"),
    }
    // Without backtracking a full step that lands where the residual overflows is reported, not taken on:
    // x³ = 1 from x = 1e-60, the first step to about 3e119, where x³ overflows.
    let mut x = DVector::from_element(1, 1e-60);
    let no_backtracking = NewtonParams {
        max_backtracks: 0,
        ..Default::default()
    };
    match solve(
        &mut Cubes {
            c: vec![1.0],
            refuse_above: f64::INFINITY,
        },
        &mut x,
        &mut NewtonWorkspace::new(1),
        &no_backtracking,
    ) {
        Err(CubeError::Newton(NewtonError::NonFinite { iteration: 1 })) => {}
        other => panic!("expected NonFinite at iteration 1, got {other:?}"),
    }
}

#[test]
fn invalid_parameters_are_refused() {
    for (params, what) in [
        (
            NewtonParams {
                tolerance: -1.0,
                ..Default::default()
            },
            "tolerance",
        ),
        (
            NewtonParams {
                tolerance: f64::NAN,
                ..Default::default()
            },
            "tolerance",
        ),
        (
            NewtonParams {
                step_tolerance: f64::INFINITY,
                ..Default::default()
            },
            "step_tolerance",
        ),
        (
            NewtonParams {
                max_step: 0.0,
                ..Default::default()
            },
            "max_step",
        ),
    ] {
        let mut x = DVector::from_element(3, 1.0);
        match solve(&mut cubes(), &mut x, &mut NewtonWorkspace::new(3), &params) {
            Err(CubeError::Newton(NewtonError::InvalidParameter { what: w, .. })) => {
                assert_eq!(w, what)
            }
            other => panic!("expected InvalidParameter {what}, got {other:?}"),
        }
    }
}

#[test]
fn step_limit_and_step_tolerance() {
    // From x = 1e-3 the first Newton step for x³ = 8 is about 2.7e6: limited to 0.5 it cannot overshoot.
    let mut p = Cubes {
        c: vec![8.0],
        refuse_above: 10.0,
    };
    let mut x = DVector::from_element(1, 1e-3);
    let params = NewtonParams {
        max_step: 0.5,
        max_backtracks: 0,
        max_iterations: 100,
        ..Default::default()
    };
    solve(&mut p, &mut x, &mut NewtonWorkspace::new(1), &params).unwrap();
    // The error is at most r / 12 ≤ 1e-12 / 12.
    assert!((x[0] - 2.0).abs() < 1e-13);
    // Without the limit and without backtracking the first step leaves the domain the problem accepts.
    let mut x = DVector::from_element(1, 1e-3);
    let unlimited = NewtonParams {
        max_step: f64::INFINITY,
        ..params
    };
    assert_eq!(
        solve(&mut p, &mut x, &mut NewtonWorkspace::new(1), &unlimited).unwrap_err(),
        CubeError::Refused
    );
    // Residual tolerance 0 (never met): the step tolerance ends the solve at round-off.
    let mut x = DVector::from_element(1, 3.0);
    let report = solve(
        &mut cubes_one(),
        &mut x,
        &mut NewtonWorkspace::new(1),
        &NewtonParams {
            tolerance: 0.0,
            step_tolerance: 1e-13,
            ..Default::default()
        },
    )
    .unwrap();
    assert!((x[0] - 2.0).abs() < 1e-15 && report.residual < 1e-13);
}

fn cubes_one() -> Cubes {
    Cubes {
        c: vec![8.0],
        refuse_above: f64::INFINITY,
    }
}

#[test]
fn lu_matches_nalgebra_and_refuses_singular() {
    let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, -1.0, 4.0, 3.0, 0.5, -2.0]);
    let b = DVector::from_vec(vec![1.0, 2.0, 3.0]);
    let expected = a.clone().lu().solve(&b).unwrap();
    let (mut a1, mut b1) = (a.clone(), b.clone());
    assert!(lu_solve_in_place(&mut a1, &mut b1));
    assert!((b1 - expected).amax() < 1e-15);
    let mut rank2 = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0]);
    assert!(!lu_solve_in_place(&mut rank2, &mut b.clone()));
    let mut nan = DMatrix::from_element(3, 3, f64::NAN);
    assert!(!lu_solve_in_place(&mut nan, &mut b.clone()));
}
