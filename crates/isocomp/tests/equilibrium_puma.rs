//! Verotti et al. 2016 §11.2, quasi-static limit: the PUMA example with the local-isotropy control of eq. 89, loaded by
//! 0.2 N along each axis and 0.5 N m about each axis, solved as a nonlinear equilibrium.
use isocomp::equilibrium::{linear_response, solve, Equilibrium, EquilibriumParams};
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
use nalgebra::{DMatrix, DVector, Matrix6, Point3, Vector3, Vector6};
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

fn q_e() -> [f64; 6] {
    [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians)
}

fn k_p() -> DMatrix<f64> {
    DMatrix::from_diagonal(&DVector::from_row_slice(&K_P))
}

/// The paper's control: parallel arrangement, local isotropic compliance (Verotti et al. 2016 §9.1, eq. 56–70), from
/// `isocomp::synthesis`; checked against eq. 89 in `control_matches_eq89`.
fn k_c() -> DMatrix<f64> {
    let kp = JointStiffness::diagonal(&K_P).unwrap();
    synthesize(
        &puma(),
        &q_e(),
        &kp,
        &Target::local(C_D, C_R),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap()
    .kc_joint
}

/// The same control computed by hand, `K_c = diag(I/c_d, I/c_r) − K_p`, `k_c = Jᵀ K_c J`: an independent
/// cross-check of the synthesis this simulation verifies.
fn k_c_by_hand() -> DMatrix<f64> {
    let j = puma().jacobian(&q_e(), &Point3::origin()).unwrap();
    let c_p = &j * k_p().try_inverse().unwrap() * j.transpose();
    let k_p_cart = Matrix6::from_iterator(c_p.iter().copied())
        .try_inverse()
        .unwrap();
    let target = Matrix6::from_diagonal(&Vector6::new(
        1.0 / C_D,
        1.0 / C_D,
        1.0 / C_D,
        1.0 / C_R,
        1.0 / C_R,
        1.0 / C_R,
    ));
    j.transpose() * (target - k_p_cart) * &j
}

fn tool_point() -> Point3<f64> {
    Point3::from(puma().base_from_tip(&q_e()).unwrap().translation.vector)
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a.dot(b) / (a.norm() * b.norm()))
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn force(axis: usize, magnitude: f64) -> Wrench {
    let mut f = Vector3::zeros();
    f[axis] = magnitude;
    Wrench::new(f, Vector3::zeros(), tool_point())
}

fn moment(axis: usize, magnitude: f64) -> Wrench {
    let mut m = Vector3::zeros();
    m[axis] = magnitude;
    Wrench::new(Vector3::zeros(), m, tool_point())
}

fn solve_puma(k: &DMatrix<f64>, w: &Wrench) -> Equilibrium {
    solve(&puma(), &q_e(), k, w, &EquilibriumParams::default()).unwrap()
}

#[test]
fn control_matches_eq89() {
    let k_c = k_c();
    assert!((&k_c - k_c_by_hand()).norm() < 1e-8 * k_c.norm());
    // Printed to two decimals in eq. 89.
    for (r, c, want) in [
        (0, 0, 221.94),
        (0, 3, 524.00),
        (1, 2, 772.06),
        (3, 3, -163.36),
        (4, 5, 0.00),
        (5, 5, 78.24),
    ] {
        assert!(
            (k_c[(r, c)] - want).abs() <= 0.005 + 1e-9,
            "k_c[{r},{c}] = {} vs {want}",
            k_c[(r, c)]
        );
    }
    // docs/math.md §4: k_p + k_c is positive definite, smallest eigenvalue ≈ 8.31.
    let total = k_p() + k_c;
    let sym = (&total + total.transpose()) * 0.5;
    let min = sym.symmetric_eigenvalues().min();
    assert!((min - 8.31).abs() < 0.01, "smallest eigenvalue {min}");
}

#[test]
fn forces_with_control_are_isotropic() {
    let k = k_p() + k_c();
    for axis in 0..3 {
        let w = force(axis, 0.2);
        let eq = solve_puma(&k, &w);
        let ratio = eq.displacement.norm() / 0.2;
        let angle = angle_deg(&eq.displacement, &w.linear);
        println!(
            "F{axis}: |δp|/|F| = {ratio:.6e}, angle = {angle:.4}°, |θ| = {:.3e} rad, {} iterations, residual {:.1e}",
            eq.rotation.norm(),
            eq.iterations,
            eq.residual
        );
        assert!((ratio / C_D - 1.0).abs() < 0.01, "ratio {ratio}");
        assert!(angle < 0.5, "angle {angle}°");
        assert!(eq.rotation.norm() < 1e-5, "rotation {}", eq.rotation.norm());
        assert!(eq.residual < 1e-10);
    }
}

#[test]
fn moments_with_control_are_isotropic() {
    let k = k_p() + k_c();
    for axis in 0..3 {
        let w = moment(axis, 0.5);
        let eq = solve_puma(&k, &w);
        let ratio = eq.rotation.norm() / 0.5;
        let angle = angle_deg(&eq.rotation, &w.angular);
        println!(
            "M{axis}: |θ|/|M| = {ratio:.6e}, angle = {angle:.4}°, |δp| = {:.3e} m, {} iterations",
            eq.displacement.norm(),
            eq.iterations
        );
        assert!((ratio / C_R - 1.0).abs() < 0.01, "ratio {ratio}");
        assert!(angle < 0.5, "angle {angle}°");
        // Cross-talk: micrometres of tool-point motion, against tens of micrometres without control
        // (next test).
        assert!(
            eq.displacement.norm() < 1e-5,
            "displacement {}",
            eq.displacement.norm()
        );
    }
}

#[test]
fn without_control_the_response_is_far_from_isotropic() {
    let k = k_p();
    let mut worst_force = 0.0f64;
    let mut worst_moment = 0.0f64;
    for axis in 0..3 {
        let wf = force(axis, 0.2);
        let ef = solve_puma(&k, &wf);
        let af = angle_deg(&ef.displacement, &wf.linear);
        let wm = moment(axis, 0.5);
        let em = solve_puma(&k, &wm);
        let am = angle_deg(&em.rotation, &wm.angular);
        println!(
            "axis {axis}: force angle {af:.2}° (|θ| = {:.2e} rad), moment angle {am:.2}° (|δp| = {:.2e} m)",
            ef.rotation.norm(),
            em.displacement.norm()
        );
        worst_force = worst_force.max(af);
        worst_moment = worst_moment.max(am);
        // Cross-talk without control is orders of magnitude above the controlled bound.
        assert!(ef.rotation.norm() > 1e-4);
        assert!(em.displacement.norm() > 1e-5);
    }
    // Measured: 37.85°, 2.90°, 45.17° for forces; 34.01°, 6.06°, 4.09° for moments.
    assert!(worst_force > 30.0, "worst force angle {worst_force}");
    assert!(worst_moment > 30.0, "worst moment angle {worst_moment}");
}

/// The nonlinear response tends to `C w` at first order: `‖t(s w) − s C w‖ = O(s²)`, so halving the load
/// divides the error by 4 (and the relative error by 2).
#[test]
fn converges_to_linear_prediction_at_first_order() {
    let chain = puma();
    let k = k_p() + k_c();
    let params = EquilibriumParams::default();
    let base = Wrench::new(
        Vector3::new(0.2, -0.1, 0.15),
        Vector3::new(0.3, 0.2, -0.4),
        tool_point(),
    );
    let error = |s: f64| {
        let w = Wrench::new(base.linear * s, base.angular * s, base.point);
        let eq = solve(&chain, &q_e(), &k, &w, &params).unwrap();
        let lin = linear_response(&chain, &q_e(), &k, &w, &params).unwrap();
        (eq.twist().to_vector() - lin.to_vector()).norm()
    };
    let e = [error(1.0), error(0.5), error(0.25)];
    let (r1, r2) = (e[0] / e[1], e[1] / e[2]);
    println!("errors {e:?}, ratios {r1:.4} {r2:.4}");
    for r in [r1, r2] {
        assert!((r - 4.0).abs() < 0.4, "ratio {r}");
    }
}

#[test]
fn linear_prediction_is_the_isotropic_compliance() {
    // With the control, C = J k⁻¹ Jᵀ = diag(c_d I, c_r I): the linear response is exactly the target.
    let chain = puma();
    let k = k_p() + k_c();
    let w = Wrench::new(
        Vector3::new(1.0, 2.0, 3.0),
        Vector3::new(-1.0, 0.5, 2.0),
        tool_point(),
    );
    let t = linear_response(&chain, &q_e(), &k, &w, &EquilibriumParams::default()).unwrap();
    assert!((t.linear - w.linear * C_D).norm() < 1e-9);
    assert!((t.angular - w.angular * C_R).norm() < 1e-9);
}

/// How far the isotropy holds as loads grow: the direction error of the finite response grows linearly with
/// the load (second-order displacement over first-order displacement), so doubling a small load doubles the
/// angle; the paper's 0.2 N is well inside the isotropic range, 5 N is not.
#[test]
fn isotropy_degrades_linearly_with_load() {
    let k = k_p() + k_c();
    let angle = |f: f64| {
        let w = force(0, f);
        let eq = solve_puma(&k, &w);
        angle_deg(&eq.displacement, &w.linear)
    };
    let (a1, a2, a4) = (angle(0.1), angle(0.2), angle(0.4));
    assert!((a2 / a1 - 2.0).abs() < 0.05, "{a1} {a2}");
    assert!((a4 / a2 - 2.0).abs() < 0.05, "{a2} {a4}");
    // Measured: 0.116° at 0.2 N, 0.58° at 1 N, 2.83° at 5 N (see `cargo run --example quasi_static`).
    assert!(a2 < 0.5 && angle(5.0) > 2.0);
}
