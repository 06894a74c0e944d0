//! The claims of Fasse & Broenink 1997 as tests: Claim 1 and 3 (spatial affinity), the wrench as
//! the differential of the potential (eq. 15 vs eq. 18), Claim 2 (critical points, Morse indices, the
//! stiffness at `H_v`, eq. 52–56) and Claim 4 (dissipativity).

use isocomp::impedance::{ImpedanceError, MovingFrame, SpatialCompliance, SpatialDamping};
use nalgebra::{
    Isometry3, Matrix3, Matrix6, Point3, Rotation3, SymmetricEigen, Translation3, UnitQuaternion,
    Vector3, Vector6,
};
use proptest::prelude::*;
use screw_core::{skew, strategies, Twist};

/// The SE(3) exponential of a linear-first body twist `ξ = [v; ω]`: `exp(ξ̂) = (exp(ω̃), V v)`.
fn se3_exp(xi: &Vector6<f64>) -> Isometry3<f64> {
    let v = Vector3::new(xi[0], xi[1], xi[2]);
    let w = Vector3::new(xi[3], xi[4], xi[5]);
    let th = w.norm();
    let wx = skew(&w);
    let (a, b) = if th < 1e-6 {
        (0.5 - th * th / 24.0, 1.0 / 6.0 - th * th / 120.0)
    } else {
        (
            (1.0 - th.cos()) / (th * th),
            (th - th.sin()) / (th * th * th),
        )
    };
    let vmat = Matrix3::identity() + wx * a + wx * wx * b;
    Isometry3::from_parts(
        Translation3::from(vmat * v),
        UnitQuaternion::from_scaled_axis(w),
    )
}

/// `H exp(ε e_i)`-perturbed potential, as a function of exponential coordinates.
fn u_at(
    c: &SpatialCompliance,
    h_r: &Isometry3<f64>,
    h_v: &Isometry3<f64>,
    x: &Vector6<f64>,
) -> f64 {
    c.potential(&(h_r * se3_exp(x)), h_v).unwrap()
}

/// Central-difference gradient of `U(H_r exp(x))` at `x = 0`.
fn fd_gradient(c: &SpatialCompliance, h_r: &Isometry3<f64>, h_v: &Isometry3<f64>) -> Vector6<f64> {
    let h = 1e-6;
    Vector6::from_fn(|i, _| {
        let e = Vector6::ith(i, h);
        (u_at(c, h_r, h_v, &e) - u_at(c, h_r, h_v, &-e)) / (2.0 * h)
    })
}

/// Second-difference Hessian of `U(H_r exp(x))` at `x = 0` with step `h`.
fn fd_hessian_step(
    c: &SpatialCompliance,
    h_r: &Isometry3<f64>,
    h_v: &Isometry3<f64>,
    h: f64,
) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| {
        let (ei, ej) = (Vector6::ith(i, h), Vector6::ith(j, h));
        (u_at(c, h_r, h_v, &(ei + ej))
            - u_at(c, h_r, h_v, &(ei - ej))
            - u_at(c, h_r, h_v, &(ej - ei))
            + u_at(c, h_r, h_v, &(-ei - ej)))
            / (4.0 * h * h)
    })
}

/// Second-difference Hessian of `U(H_r exp(x))` at `x = 0`.
fn fd_hessian(c: &SpatialCompliance, h_r: &Isometry3<f64>, h_v: &Isometry3<f64>) -> Matrix6<f64> {
    fd_hessian_step(c, h_r, h_v, FD_STEP)
}

const FD_STEP: f64 = 1e-4;

/// The error of [`fd_hessian`] as measured, not guessed: the truncation error of a central second difference
/// is `c h² + O(h⁴)`, so `‖H(2h) − H(h)‖ ≈ 3 c h²` bounds it; the rounding error is at most
/// `4 ε |U|_max / (4 h²)` per entry, `|U|_max` the size of the terms of `U` (`½ Δpᵀ K Δp` and `Σ λ_i`).
fn fd_hessian_error(c: &SpatialCompliance, h_r: &Isometry3<f64>, h_v: &Isometry3<f64>) -> f64 {
    let truncation = (fd_hessian_step(c, h_r, h_v, 2.0 * FD_STEP) - fd_hessian(c, h_r, h_v)).norm();
    let dp = h_r.translation.vector - h_v.translation.vector;
    let scale = 0.5 * dp.norm_squared() * c.translational_stiffness().norm()
        + c.co_stiffnesses().sum()
        + 1.0;
    let rounding = 6.0 * 4.0 * f64::EPSILON * scale / (FD_STEP * FD_STEP);
    truncation + rounding
}

fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    strategies::pose().prop_map(|p| p.rotation.to_rotation_matrix())
}

/// Three co-stiffnesses, pairwise at least 0.2 apart (Claim 2's distinctness with margin for FD).
fn distinct_lambdas() -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(0.0..10.0f64)
        .prop_filter("distinct, two positive", |l| {
            (l[0] - l[1]).abs() > 0.2 && (l[1] - l[2]).abs() > 0.2 && (l[0] - l[2]).abs() > 0.2
        })
        .prop_map(Vector3::from)
}

fn compliance() -> impl Strategy<Value = SpatialCompliance> {
    (
        rotation(),
        prop::array::uniform3(1.0..100.0f64),
        distinct_lambdas(),
    )
        .prop_map(|(r, g, l)| {
            SpatialCompliance::new(r, Vector3::from(g), l).expect("valid parameters")
        })
}

fn damping() -> impl Strategy<Value = SpatialDamping> {
    (
        rotation(),
        prop::array::uniform3(0.1..50.0f64),
        prop::array::uniform3(0.0..5.0f64),
        0usize..3,
    )
        .prop_map(|(r, g, mut l, zero)| {
            // At most one co-damping is zero (Claim 4 allows it); the others are pushed away from zero.
            for (i, x) in l.iter_mut().enumerate() {
                *x = if i == zero { 0.0 } else { *x + 0.1 };
            }
            SpatialDamping::new(r, Vector3::from(g), Vector3::from(l)).expect("valid parameters")
        })
}

fn body_twist() -> impl Strategy<Value = Twist> {
    (strategies::vector3(1.0), strategies::vector3(1.0))
        .prop_map(|(v, w)| Twist::new(v, w, Point3::origin()))
}

fn positive_count(m: &Matrix6<f64>) -> usize {
    SymmetricEigen::new(*m)
        .eigenvalues
        .iter()
        .filter(|&&e| e > 0.0)
        .count()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Claim 1: π_b* ∘ C_{σ(s),n} ∘ σ = π_b* ∘ C_{s,n}.
    #[test]
    fn claim1_compliance_is_spatially_affine(
        c in compliance(), h_r in strategies::pose(), h_v in strategies::pose(), sigma in strategies::pose()
    ) {
        let w = c.body_wrench(&h_r, &h_v).unwrap();
        let w_sigma = c.moved_by(&sigma).body_wrench(&(sigma * h_r), &(sigma * h_v)).unwrap();
        prop_assert!((w.to_vector() - w_sigma.to_vector()).norm() < 1e-9 * (1.0 + w.to_vector().norm()));
        // The potential is invariant too, and the world wrench is the body wrench in world axes.
        let u = c.potential(&h_r, &h_v).unwrap();
        let u_sigma = c.moved_by(&sigma).potential(&(sigma * h_r), &(sigma * h_v)).unwrap();
        prop_assert!((u - u_sigma).abs() < 1e-9 * (1.0 + u.abs()));
        let ws = c.wrench(&h_r, &h_v).unwrap();
        prop_assert!((ws.to_vector() - w.expressed_in(&h_r).to_vector()).norm() < 1e-9 * (1.0 + w.to_vector().norm()));
    }

    /// Eq. 15 and eq. 18 agree: the body wrench is the gradient of U along body twists H_r exp(ε ξ).
    #[test]
    fn body_wrench_is_gradient_of_potential(c in compliance(), h_r in strategies::pose(), h_v in strategies::pose()) {
        let w = c.body_wrench(&h_r, &h_v).unwrap().to_vector();
        let g = fd_gradient(&c, &h_r, &h_v);
        prop_assert!((w - g).norm() < 1e-5 * (1.0 + w.norm()), "analytic {w} vs fd {g}");
    }

    /// The analytic linearisation K_b is the derivative of the body wrench, at any configuration, and its
    /// symmetric part is the Hessian of U in exponential coordinates.
    #[test]
    fn body_stiffness_is_wrench_derivative(c in compliance(), h_r in strategies::pose(), h_v in strategies::pose()) {
        let k = c.body_stiffness(&h_r, &h_v).unwrap();
        let h = 1e-6;
        let fd = Matrix6::from_fn(|i, j| {
            let e = Vector6::ith(j, h);
            let wp = c.body_wrench(&(h_r * se3_exp(&e)), &h_v).unwrap().to_vector();
            let wm = c.body_wrench(&(h_r * se3_exp(&-e)), &h_v).unwrap().to_vector();
            (wp[i] - wm[i]) / (2.0 * h)
        });
        prop_assert!((k - fd).norm() < 1e-5 * (1.0 + k.norm()), "analytic {k} vs fd {fd}");
        let hess = fd_hessian(&c, &h_r, &h_v);
        let sym = c.hessian(&h_r, &h_v).unwrap();
        let bound = fd_hessian_error(&c, &h_r, &h_v);
        prop_assert!((hess - sym).norm() <= bound, "analytic {sym} vs fd {hess}: beyond the FD error {bound:e}");
    }

    /// Claim 2: the four points of eq. 23 have zero wrench, their FD Hessians have 6, 5, 4, 3 positive
    /// eigenvalues, and at H_v the stiffness in world axes is blockdiag(K_t, R_v diag(λ2+λ3, λ3+λ1, λ1+λ2) R_vᵀ).
    #[test]
    fn claim2_critical_points_and_morse_indices(c in compliance(), h_v in strategies::pose()) {
        prop_assert!(c.check_morse().is_ok());
        let points = c.critical_points(&h_v).unwrap();
        let mut indices = Vec::new();
        for h_c in &points {
            prop_assert!((h_c.translation.vector - h_v.translation.vector).norm() < 1e-12);
            prop_assert!(c.body_wrench(h_c, &h_v).unwrap().to_vector().norm() < 1e-9);
            let hess = fd_hessian(&c, h_c, &h_v);
            let analytic = c.body_stiffness(h_c, &h_v).unwrap();
            let bound = fd_hessian_error(&c, h_c, &h_v);
            prop_assert!((hess - analytic).norm() <= bound, "fd {hess} vs {analytic}: beyond {bound:e}");
            indices.push(positive_count(&hess));
        }
        prop_assert_eq!(indices[0], 6, "H_v is the minimum");
        let mut sorted = indices.clone();
        sorted.sort_unstable();
        prop_assert_eq!(sorted, vec![3, 4, 5, 6]);
        // H_v is the global minimum: compare with the other critical points (all have higher U).
        let u_v = c.potential(&h_v, &h_v).unwrap();
        for h_c in &points[1..] {
            prop_assert!(c.potential(h_c, &h_v).unwrap() > u_v);
        }
        // Eq. 54 in linear-first order, world axes: Ad_R H Ad_Rᵀ with Ad_R = blockdiag(R_v, R_v).
        let r_v = h_v.rotation.to_rotation_matrix().into_inner();
        let mut ad = Matrix6::zeros();
        ad.fixed_view_mut::<3, 3>(0, 0).copy_from(&r_v);
        ad.fixed_view_mut::<3, 3>(3, 3).copy_from(&r_v);
        let world = ad * fd_hessian(&c, &h_v, &h_v) * ad.transpose();
        let mut expected = Matrix6::zeros();
        expected.fixed_view_mut::<3, 3>(0, 0).copy_from(c.translational_stiffness());
        expected.fixed_view_mut::<3, 3>(3, 3).copy_from(
            &(r_v * Matrix3::from_diagonal(&c.effective_rotational_stiffnesses()) * r_v.transpose()),
        );
        let bound = fd_hessian_error(&c, &h_v, &h_v);
        prop_assert!((world - expected).norm() <= bound, "fd {world} vs eq. 54 {expected}: beyond {bound:e}");
        let analytic = c.stiffness(&h_v, &h_v).unwrap();
        prop_assert!((analytic.matrix - expected).norm() < 1e-9 * expected.norm());
    }

    /// Claim 2: H_v is the global minimum of U, U(H_v) = −(λ1 + λ2 + λ3) ≤ U(H) for every pose H.
    #[test]
    fn claim2_virtual_frame_is_global_minimum(c in compliance(), h_v in strategies::pose(), h in strategies::pose()) {
        let u_v = c.potential(&h_v, &h_v).unwrap();
        prop_assert!((u_v + c.co_stiffnesses().sum()).abs() < 1e-12 * (1.0 + u_v.abs()));
        prop_assert!(c.potential(&h, &h_v).unwrap() >= u_v - 1e-12);
    }

    /// Claim 3: π_b* ∘ D_{σ(ŝ),n̂} ∘ Tσ = π_b* ∘ D_{ŝ,n̂} (body velocities are unchanged by σ, eq. 11).
    #[test]
    fn claim3_damping_is_spatially_affine(
        d in damping(), h_r in strategies::pose(), h_v in strategies::pose(), sigma in strategies::pose(),
        v_r in body_twist(), v_v in body_twist()
    ) {
        let r = MovingFrame::new(h_r, v_r);
        let v = MovingFrame::new(h_v, v_v);
        let w = d.body_wrench(&r, &v).unwrap();
        let w_sigma = d.moved_by(&sigma).body_wrench(&r.moved_by(&sigma), &v.moved_by(&sigma)).unwrap();
        prop_assert!((w.to_vector() - w_sigma.to_vector()).norm() < 1e-9 * (1.0 + w.to_vector().norm()));
        let p = d.power(&r, &v).unwrap();
        let p_sigma = d.moved_by(&sigma).power(&r.moved_by(&sigma), &v.moved_by(&sigma)).unwrap();
        prop_assert!((p - p_sigma).abs() < 1e-9 * (1.0 + p.abs()));
    }

    /// The power of eq. 28 (matrix form of eq. 26) is the pairing of the wrench of eq. 27 with the velocity.
    #[test]
    fn damping_power_is_wrench_velocity_pairing(
        d in damping(), h_r in strategies::pose(), h_v in strategies::pose(), v_r in body_twist(), v_v in body_twist()
    ) {
        let r = MovingFrame::new(h_r, v_r);
        let v = MovingFrame::new(h_v, v_v);
        let p = d.power(&r, &v).unwrap();
        let pairing = d.body_wrench(&r, &v).unwrap().pairing(&v_r);
        prop_assert!((p - pairing).abs() < 1e-9 * (1.0 + p.abs()));
    }

    /// Claim 4: with Ḣ_v = 0 the damping power is positive for every non-zero end-effector velocity, and
    /// D (eq. 27) equals D' (eq. 29).
    #[test]
    fn claim4_damping_is_dissipative(
        d in damping(), h_r in strategies::pose(), h_v in strategies::pose(), v_r in body_twist()
    ) {
        prop_assume!(v_r.to_vector().norm() > 1e-3);
        let r = MovingFrame::new(h_r, v_r);
        let v = MovingFrame::at_rest(h_v);
        let p = d.power(&r, &v).unwrap();
        prop_assert!(p > 0.0, "P = {p}");
        // Lower bound from eq. 61: P ≥ min(eigenvalues) |velocity|².
        let min_coeff = d.translational_dampings().min().min(d.rotational_dampings().min());
        prop_assert!(p >= min_coeff * v_r.to_vector().norm_squared() * (1.0 - 1e-9));
        let w = d.body_wrench(&r, &v).unwrap().to_vector();
        let w_prime = d.body_wrench_inertial(&r).unwrap().to_vector();
        prop_assert!((w - w_prime).norm() < 1e-9 * (1.0 + w.norm()));
    }
}

/// Eq. 53 and 56 at the paper's critical points, with `λ1 > λ2 > λ3`, in body axes linear-first.
#[test]
fn golden_rotational_blocks_eq53_eq56() {
    let l = Vector3::new(5.0, 3.0, 1.0);
    let c =
        SpatialCompliance::new(Rotation3::identity(), Vector3::new(10.0, 20.0, 30.0), l).unwrap();
    let h_v = Isometry3::new(Vector3::new(0.3, -0.2, 0.1), Vector3::new(0.2, 0.4, -0.3));
    let [_, h1, h2, h3] = c.critical_points(&h_v).unwrap();
    let rot = |h: &Isometry3<f64>| {
        let k = c.body_stiffness(h, &h_v).unwrap();
        Vector3::new(k[(3, 3)], k[(4, 4)], k[(5, 5)])
    };
    assert!((rot(&h_v) - Vector3::new(4.0, 6.0, 8.0)).norm() < 1e-12); // eq. 53
    assert!((rot(&h1) - Vector3::new(-4.0, 4.0, 2.0)).norm() < 1e-12); // eq. 56: −λ2−λ3, λ1−λ3, λ1−λ2
    assert!((rot(&h2) - Vector3::new(2.0, -6.0, -2.0)).norm() < 1e-12); // λ2−λ3, −λ3−λ1, λ2−λ1
    assert!((rot(&h3) - Vector3::new(-2.0, -4.0, -8.0)).norm() < 1e-12); // λ3−λ2, λ3−λ1, −λ1−λ2
                                                                         // Morse indices 6, 5, 4, 3 in this ordering.
    let idx: Vec<usize> = [h_v, h1, h2, h3]
        .iter()
        .map(|h| positive_count(&fd_hessian(&c, h, &h_v)))
        .collect();
    assert_eq!(idx, vec![6, 5, 4, 3]);
    // The global minimum value is −(λ1 + λ2 + λ3).
    assert!((c.potential(&h_v, &h_v).unwrap() + 9.0).abs() < 1e-12);
}

/// A small rotation about e_iv meets the effective stiffness λ_j + λ_k (the meaning of eq. 53).
#[test]
fn effective_rotational_stiffness_from_small_rotation() {
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::repeat(100.0),
        Vector3::new(3.0, 2.0, 0.5),
    )
    .unwrap();
    let h_v = Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.5, -0.3, 0.8));
    let eps = 1e-5;
    for i in 0..3 {
        let h_r = h_v * Isometry3::new(Vector3::zeros(), Vector3::ith(i, eps));
        let m = c.body_wrench(&h_r, &h_v).unwrap().angular;
        let k = c.effective_rotational_stiffnesses()[i];
        assert!(
            (m[i] / eps - k).abs() < 1e-6 * k,
            "axis {i}: {} vs {k}",
            m[i] / eps
        );
        assert!(m.norm() - m[i].abs() < 1e-12);
    }
}

#[test]
fn rejects_invalid_parameters() {
    let r = Rotation3::identity();
    let l = Vector3::new(3.0, 2.0, 1.0);
    assert_eq!(
        SpatialCompliance::new(r, Vector3::new(1.0, 0.0, 1.0), l),
        Err(ImpedanceError::NonPositive {
            what: "gamma_t",
            index: 1,
            value: 0.0
        })
    );
    assert_eq!(
        SpatialCompliance::new(r, Vector3::repeat(1.0), Vector3::new(3.0, -2.0, 1.0)),
        Err(ImpedanceError::Negative {
            what: "lambda_o",
            index: 1,
            value: -2.0
        })
    );
    assert_eq!(
        SpatialCompliance::new(r, Vector3::repeat(1.0), Vector3::new(0.0, 0.0, 1.0)),
        Err(ImpedanceError::TooFewPositive {
            what: "lambda_o",
            positive: 1
        })
    );
    assert_eq!(
        SpatialCompliance::new(r, Vector3::new(1.0, f64::NAN, 1.0), l),
        Err(ImpedanceError::NonFinite { what: "gamma_t" })
    );
    // One zero co-stiffness is allowed (Claim 2 needs two positive), and distinct values pass check_morse.
    let c = SpatialCompliance::new(r, Vector3::repeat(1.0), Vector3::new(0.0, 2.0, 1.0)).unwrap();
    assert!(c.check_morse().is_ok());
    let c = SpatialCompliance::new(r, Vector3::repeat(1.0), Vector3::new(1.0, 2.0, 1.0)).unwrap();
    assert_eq!(
        c.check_morse(),
        Err(ImpedanceError::RepeatedCoStiffness {
            i: 0,
            j: 2,
            value: 1.0
        })
    );
    assert!(matches!(
        SpatialDamping::new(r, Vector3::new(1.0, 1.0, -1.0), l),
        Err(ImpedanceError::NonPositive {
            what: "gamma_hat_t",
            index: 2,
            ..
        })
    ));
    assert!(matches!(
        SpatialDamping::new(r, Vector3::repeat(1.0), Vector3::new(1.0, 0.0, 0.0)),
        Err(ImpedanceError::TooFewPositive {
            what: "lambda_hat_o",
            positive: 1
        })
    ));
}

/// Repeated co-stiffnesses (eq. 51): a continuum of critical points, still no panic and H_v still a minimum.
#[test]
fn repeated_co_stiffnesses_give_a_critical_circle() {
    let l = Vector3::new(2.0, 2.0, 1.0);
    let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(1.0), l).unwrap();
    assert!(c.check_morse().is_err());
    let h_v = Isometry3::identity();
    for theta in [0.0f64, 0.4, 1.3, 2.9] {
        // Eq. 51: R(θ) = [[cos, −sin, 0], [−sin, −cos, 0], [0, 0, −1]].
        let m = Matrix3::new(
            theta.cos(),
            -theta.sin(),
            0.0,
            -theta.sin(),
            -theta.cos(),
            0.0,
            0.0,
            0.0,
            -1.0,
        );
        let r = Rotation3::from_matrix_unchecked(m);
        let h = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_rotation_matrix(&r),
        );
        assert!(c.body_wrench(&h, &h_v).unwrap().to_vector().norm() < 1e-12);
    }
    assert_eq!(positive_count(&c.hessian(&h_v, &h_v).unwrap()), 6);
}

#[test]
fn non_finite_poses_are_errors_not_nan() {
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::repeat(1.0),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .unwrap();
    let bad = Isometry3::translation(f64::NAN, 0.0, 0.0);
    let good = Isometry3::identity();
    assert_eq!(
        c.potential(&bad, &good),
        Err(ImpedanceError::NonFinite { what: "H_r" })
    );
    assert_eq!(
        c.body_wrench(&good, &bad).unwrap_err(),
        ImpedanceError::NonFinite { what: "H_v" }
    );
    assert!(c.body_stiffness(&bad, &good).is_err());
    assert!(c.critical_points(&bad).is_err());
    let d = SpatialDamping::new(
        Rotation3::identity(),
        Vector3::repeat(1.0),
        Vector3::repeat(1.0),
    )
    .unwrap();
    let moving = MovingFrame::new(
        good,
        Twist::new(
            Vector3::new(f64::INFINITY, 0.0, 0.0),
            Vector3::zeros(),
            Point3::origin(),
        ),
    );
    assert!(matches!(
        d.power(&moving, &MovingFrame::at_rest(good)),
        Err(ImpedanceError::NonFinite { .. })
    ));
    assert!(d.body_wrench_inertial(&moving).is_err());
}

#[test]
fn pose_and_rotation_conversions_validate() {
    use isocomp::impedance::{pose_from_matrix, rotation_from_matrix};
    use nalgebra::Matrix4;
    let h = Isometry3::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.4, -0.5, 0.6));
    let back = pose_from_matrix(&h.to_homogeneous(), "H").unwrap();
    assert!((back.to_homogeneous() - h.to_homogeneous()).norm() < 1e-12);
    let mut m = h.to_homogeneous();
    m[(3, 0)] = 0.1;
    assert!(matches!(
        pose_from_matrix(&m, "H"),
        Err(ImpedanceError::NotRigid { what: "H", .. })
    ));
    let mut m = Matrix4::identity();
    m[(0, 0)] = 1.1;
    assert!(matches!(
        pose_from_matrix(&m, "H"),
        Err(ImpedanceError::NotRigid { .. })
    ));
    m[(0, 0)] = f64::NAN;
    assert_eq!(
        pose_from_matrix(&m, "H"),
        Err(ImpedanceError::NonFinite { what: "H" })
    );
    assert!(rotation_from_matrix(&(Matrix3::identity() * 2.0), "R").is_err());
}
