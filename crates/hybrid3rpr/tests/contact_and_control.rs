//! Contact models (reciprocity, dimensions), the hybrid step (force and motion it produces, on the real wrist),
//! the unique decomposition, rejection/projection of requests outside the spaces, and the 3R arm.

mod common;

use hybrid3rpr::{
    Arm3R, ContactModel, Elbow, HybridController, HybridError, OutsidePolicy, PlanarPose,
};
use nalgebra::{Matrix3, Vector2, Vector3};
use proptest::prelude::*;

fn models(p: Vector2<f64>, angle: f64) -> Vec<(&'static str, ContactModel)> {
    vec![
        (
            "frictionless point",
            ContactModel::frictionless_point(&p, angle),
        ),
        (
            "point with friction",
            ContactModel::point_with_friction(&p, angle),
        ),
        (
            "frictionless planar",
            ContactModel::frictionless_planar(&p, angle),
        ),
        ("anchored", ContactModel::anchored()),
        ("free", ContactModel::free()),
    ]
}

fn vec3(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-scale..scale).prop_map(Vector3::from)
}

/// The controller of `k` and `contact`. A decomposition that is not unique is reported, not computed: a rejected
/// case (counted, so that a generator that only produced these would fail the test), and only above the
/// documented threshold; any other error fails the test.
fn controller(k: &Matrix3<f64>, contact: &ContactModel) -> Result<HybridController, TestCaseError> {
    match HybridController::new(k, contact) {
        Ok(c) => Ok(c),
        Err(HybridError::Singular { cond, .. }) => {
            prop_assert!(
                cond > hybrid3rpr::SINGULAR_COND || cond.is_nan(),
                "refused below the threshold: cond {cond:e}"
            );
            Err(TestCaseError::reject("singular decomposition"))
        }
        Err(e) => Err(TestCaseError::fail(format!("{e}"))),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn every_contact_model_is_reciprocal_and_complete(x in -2.0..2.0f64, y in -2.0..2.0f64, a in -3.2..3.2f64) {
        for (name, m) in models(Vector2::new(x, y), a) {
            prop_assert_eq!(m.dim_t() + m.dim_w(), 3, "{}", name);
            for i in 0..m.dim_w() {
                for j in 0..m.dim_t() {
                    prop_assert!(m.wrench(i).dot(&m.twist(j)).abs() < 1e-12, "{}: Wᵀ T ≠ 0", name);
                }
            }
            prop_assert!(m.split_basis().determinant().abs() > 1e-12, "{}: T ⊕ W ≠ ℝ³", name);
        }
    }

    #[test]
    fn table1_placed_by_frame_change_matches_direct_construction(x in -2.0..2.0f64, y in -2.0..2.0f64, a in -3.2..3.2f64) {
        let frame = PlanarPose::new(x, y, a);
        let origin = Vector2::zeros();
        let pairs = [
            (ContactModel::frictionless_point(&origin, 0.0), ContactModel::frictionless_point(&Vector2::new(x, y), a)),
            (ContactModel::point_with_friction(&origin, 0.0), ContactModel::point_with_friction(&Vector2::new(x, y), a)),
            (ContactModel::frictionless_planar(&origin, 0.0), ContactModel::frictionless_planar(&Vector2::new(x, y), a)),
        ];
        for (local, direct) in pairs {
            let placed = local.to_parent(&frame);
            prop_assert!((placed.split_basis() - direct.split_basis()).norm() < 1e-12);
            prop_assert!(placed.reciprocity_residual() < 1e-12);
        }
    }

    #[test]
    fn custom_models_from_twists_are_reciprocal(t1 in vec3(1.0), t2 in vec3(1.0), n in 0usize..4) {
        let ts = [t1, t2, t1.cross(&t2) + t1];
        prop_assume!(t1.norm() > 0.1 && t1.cross(&t2).norm() > 0.1);
        let m = ContactModel::from_twists(&ts[..n]).unwrap();
        prop_assert_eq!(m.dim_t(), n);
        prop_assert_eq!(m.dim_w(), 3 - n);
        prop_assert!(m.reciprocity_residual() < 1e-12);
    }

    #[test]
    fn hybrid_step_produces_the_requested_force_and_motion(
        (w, rel) in common::wrist_and_pose(),
        g in (-0.5..0.5f64, -0.5..0.5f64, -3.0..3.0f64),
        contact_ix in 0usize..4, px in -0.5..0.5f64, angle in -1.0..1.0f64,
        coords in vec3(1.0),
    ) {
        // Wrist base at G in the ground, workpiece (= platform) at X = G ∘ rel.
        let base = PlanarPose::new(g.0, g.1, g.2);
        let work = base.compose(&rel);
        let k_ground = w.rigidity_in(&base, &work).unwrap();
        let contact = models(Vector2::new(px, 0.0), angle).swap_remove(contact_ix).1;
        let ctl = controller(&k_ground, &contact)?;
        let (nt, nw) = (contact.dim_t(), contact.dim_w());
        // μ in newtons, ε in metres/radians, scaled to small increments.
        let mu: Vec<f64> = coords.iter().take(nw).map(|v| v * 1.0).collect();
        let eps: Vec<f64> = coords.iter().skip(nw).take(nt).map(|v| v * 1e-3).collect();
        let mut eps_full = vec![0.0; nt];
        for (i, v) in eps.iter().enumerate() { eps_full[i] = *v; }
        let step = ctl.step_coordinates(&mu, &eps_full).unwrap();
        // Linearized model: the relative displacement −δD_F changes the reaction by δŵ_a; δD_E moves the
        // workpiece; and the step decomposes as δD_F + δD_E.
        prop_assert!((-k_ground * step.delta_d_f - step.delta_w_a).norm() <= 1e-9 * (1.0 + step.delta_w_a.norm()));
        prop_assert!((step.delta_d_g - step.delta_d_f - step.delta_d_e).norm() <= 1e-15 * (step.delta_d_f.norm() + step.delta_d_e.norm()));
        prop_assert!(contact.split_twist(&step.delta_d_e).1.norm() <= 1e-12);
        // The real wrist: displace the base by h δD_G and the workpiece by h δD_E (finite rigid motions); the
        // wrench the wrist measures (base frame) changes by h e⁻¹ δŵ_a to first order (central difference).
        // Scale the FD step so the actual motion is ~1e-5 m/rad whatever |δD_G| (large near singular K). Not
        // smaller: the sensed wrench carries the preload (~10² N), whose evaluation round-off (~1e-10 relative)
        // the difference quotient amplifies by 1/h — a 1e-7 motion left 7e-3 N of noise in one CI case (seed kept
        // in the regressions file), while the central difference's truncation error at 1e-5 is still ~1e-6 N.
        let h = 1e-5 / step.delta_d_g.norm().max(step.delta_d_e.norm()).max(1e-12);
        let sensed = |s: f64| {
            let b = base.displaced_by(&(step.delta_d_g * s));
            let x = work.displaced_by(&(step.delta_d_e * s));
            w.wrench(&b.inverse().compose(&x)).unwrap()
        };
        let fd = (sensed(h) - sensed(-h)) / (2.0 * h);
        let expected = base.wrench_frame_change().try_inverse().unwrap() * step.delta_w_a;
        let tol = 1e-5 * (1.0 + expected.norm() + k_ground.norm() * step.delta_d_g.norm());
        prop_assert!((fd - expected).norm() <= tol, "FD {fd} vs e⁻¹δŵ_a {expected}");
    }

    #[test]
    fn decomposition_is_unique_and_inverts_composition(
        (w, rel) in common::wrist_and_pose(), contact_ix in 0usize..4, d in vec3(1e-3), coords in vec3(1.0),
    ) {
        let k = w.rigidity(&rel).unwrap();
        let contact = models(Vector2::new(0.02, -0.2), 0.3).swap_remove(contact_ix).1;
        let ctl = controller(&k, &contact)?;
        // δD_G → (ε, μ) → δD_G.
        // Round-off of the round trip grows with the conditioning of K (each K⁻¹ application) times that of
        // A = [T | −K⁻¹W] (the coordinates can be much larger than δD_G): ~ε cond(K) cond(A), both ≤ SINGULAR_COND.
        let tol = 1e-15 * (ctl.decomposition_cond() * ctl.rigidity_cond()).max(1e6);
        let dec = ctl.decompose(&d).unwrap();
        prop_assert!((dec.delta_d_f + dec.delta_d_e - d).norm() <= tol * d.norm().max(1e-12),
            "residual {} of |d| {}, cond {} condK {}, contact {} K {}", (dec.delta_d_f + dec.delta_d_e - d).norm(), d.norm(), ctl.decomposition_cond(), ctl.rigidity_cond(), contact_ix, k);
        // (ε, μ) → δD_G → (ε, μ).
        let (nt, nw) = (contact.dim_t(), contact.dim_w());
        let mu: Vec<f64> = coords.iter().take(nw).copied().collect();
        let eps: Vec<f64> = coords.iter().skip(nw).take(nt).map(|v| v * 1e-3).collect();
        let step = ctl.step_coordinates(&mu, &eps).unwrap();
        let back = ctl.decompose(&step.delta_d_g).unwrap();
        let k_scale = k.norm();
        for (i, m) in mu.iter().enumerate() {
            prop_assert!((back.mu[i] - m).abs() <= tol * (1.0 + m.abs()) * k_scale.max(1.0));
        }
        for (i, e) in eps.iter().enumerate() { prop_assert!((back.eps[i] - e).abs() <= tol * (1e-3 + step.delta_d_g.norm())); }
    }

    #[test]
    fn requests_outside_the_spaces_are_rejected_or_projected(dw in vec3(10.0), dd in vec3(1e-2)) {
        let contact = ContactModel::frictionless_point(&Vector2::new(0.3, 0.0), 0.0);
        let k = Matrix3::new(3000.0, 100.0, 20.0, 80.0, 4000.0, -30.0, 10.0, -25.0, 60.0);
        let ctl = HybridController::new(&k, &contact).unwrap();
        prop_assume!(dw.x.abs() > 1e-3 && dd.y.abs() > 1e-6);
        // dw has a tangential force, dd a normal motion: both outside.
        let reject = ctl.step(&dw, &Vector3::zeros(), OutsidePolicy::Reject);
        let is_outside_force = matches!(reject, Err(HybridError::OutsideSubspace { what: "force variation δŵ_a", .. }));
        prop_assert!(is_outside_force);
        let reject = ctl.step(&Vector3::zeros(), &dd, OutsidePolicy::Reject);
        let is_outside_motion = matches!(reject, Err(HybridError::OutsideSubspace { what: "position change δD_E", .. }));
        prop_assert!(is_outside_motion);
        let p = ctl.step(&dw, &dd, OutsidePolicy::Project).unwrap();
        prop_assert!((p.delta_w_a + p.uncontrollable_force - dw).norm() < 1e-12 * dw.norm());
        prop_assert!((p.delta_d_e + p.uncontrollable_motion - dd).norm() < 1e-12 * dd.norm());
        prop_assert!(contact.split_wrench(&p.delta_w_a).1.norm() < 1e-9 * dw.norm());
        prop_assert!(contact.split_twist(&p.delta_d_e).1.norm() < 1e-9 * dd.norm());
        // The dropped parts are exactly the uncontrollable ones in the contact frame at P = (0.3, 0): the
        // tangential force and the moment about P; the normal motion of P.
        let m_p = dw.z - 0.3 * dw.y; // moment about P: m_P = m_O − (P × f)_z
        // [f_x, 0] with couple m_P; about O the tangential force through P adds no moment (P on the x axis).
        prop_assert!((p.uncontrollable_force - Vector3::new(dw.x, 0.0, m_p)).norm() < 1e-9 * dw.norm());
        let normal_motion_of_p = dd.y + dd.z * 0.3; // δr_P = δr_O + δφ k × P
        prop_assert!((p.uncontrollable_motion - Vector3::new(0.0, normal_motion_of_p, 0.0)).norm() < 1e-9 * dd.norm());
    }

    #[test]
    fn arm_jacobian_is_the_derivative_of_the_wrist_base_pose(psi in vec3(3.0), d in vec3(1.0)) {
        let arm = Arm3R::new(Vector2::new(0.1, 0.6), [0.45, 0.40, 0.10], PlanarPose::new(0.02, -0.03, 0.4)).unwrap();
        let psi = Vector3::from(psi);
        let j = arm.jacobian(&psi);
        let h = 1e-6;
        let p0 = arm.wrist_base_pose(&psi);
        let (pp, pm) = (arm.wrist_base_pose(&(psi + d * h)), arm.wrist_base_pose(&(psi - d * h)));
        let rate = Vector3::new(pp.x - pm.x, pp.y - pm.y, pp.phi - pm.phi) / (2.0 * h);
        // Pose rate → displacement about the ground origin (inverse of PlanarPose::pose_rate).
        let dd = Vector3::new(rate.x + rate.z * p0.y, rate.y - rate.z * p0.x, rate.z);
        prop_assert!((j * d - dd).norm() < 1e-7);
    }

    #[test]
    fn arm_inverse_kinematics_round_trips(psi in vec3(3.0)) {
        let arm = Arm3R::new(Vector2::new(0.1, 0.6), [0.45, 0.40, 0.10], PlanarPose::new(0.02, -0.03, 0.4)).unwrap();
        prop_assume!(psi[1].sin().abs() > 1e-3);
        let target = arm.wrist_base_pose(&psi);
        let elbow = if psi[1].sin() < 0.0 { Elbow::Up } else { Elbow::Down };
        let back = arm.inverse_kinematics(&target, elbow).unwrap();
        prop_assert!(arm.wrist_base_pose(&back).distance(&target, 1.0) < 1e-10);
    }
}

#[test]
fn custom_model_validation() {
    assert!(matches!(
        ContactModel::from_twists(&[Vector3::x(), Vector3::x() * 2.0]),
        Err(HybridError::InvalidContact { .. })
    ));
    assert!(matches!(
        ContactModel::from_twists(&[Vector3::zeros()]),
        Err(HybridError::InvalidContact { .. })
    ));
    assert!(matches!(
        ContactModel::from_bases(&[Vector3::x()], &[Vector3::y()]),
        Err(HybridError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        ContactModel::from_twists(&[Vector3::new(f64::NAN, 0.0, 0.0)]),
        Err(HybridError::NonFinite { .. })
    ));
}

#[test]
fn non_unique_decomposition_is_reported() {
    // K invertible but Tᵀ K T = 0 for T = ⟨x⟩: the decomposition of §5.5.2 is not unique.
    let k = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let contact = ContactModel::frictionless_planar(&Vector2::zeros(), 0.0);
    assert!(matches!(
        HybridController::new(&k, &contact),
        Err(HybridError::Singular {
            what: "decomposition [T | −K⁻¹W]",
            ..
        })
    ));
}

#[test]
fn anchored_step_is_minus_k_inverse_times_the_force() {
    // §5.5.1: δD_F = −K⁻¹ δŵ, δψ = J⁻¹ δD_F.
    let w = hybrid3rpr::Wrist3RPR::example();
    let k = w.rigidity(&PlanarPose::new(0.0, -0.11, 0.0)).unwrap();
    let ctl = HybridController::new(&k, &ContactModel::anchored()).unwrap();
    let dw = Vector3::new(1.0, -2.0, 0.05);
    let step = ctl
        .step(&dw, &Vector3::zeros(), OutsidePolicy::Reject)
        .unwrap();
    assert!((k * step.delta_d_g + dw).norm() < 1e-12);
    assert_eq!(step.delta_d_e, Vector3::zeros());
    // A non-zero motion request is outside T = ⟨⟩.
    assert!(ctl
        .step(&dw, &Vector3::new(1e-3, 0.0, 0.0), OutsidePolicy::Reject)
        .is_err());
}

#[test]
fn arm_singularity_and_reach_are_reported() {
    let arm = Arm3R::new(Vector2::zeros(), [1.0, 1.0, 0.5], PlanarPose::identity()).unwrap();
    assert!(matches!(
        arm.joint_increments(&Vector3::zeros(), &Vector3::new(1e-3, 0.0, 0.0)),
        Err(HybridError::Singular {
            what: "arm Jacobian J",
            ..
        })
    ));
    assert_eq!(
        arm.inverse_kinematics(&PlanarPose::new(5.0, 0.0, 0.0), Elbow::Up),
        Err(HybridError::Unreachable)
    );
}
