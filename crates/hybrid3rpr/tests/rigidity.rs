//! The rigidity matrix K (eq. 5.8) against finite differences of eq. 5.6, its symmetry, and its frame change.

mod common;

use hybrid3rpr::{PlanarPose, Wrist3RPR};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

/// Central finite-difference Jacobian of ŵ(pose) along the platform displacement δD (appendix A).
fn fd_rigidity(w: &Wrist3RPR, pose: &PlanarPose) -> Matrix3<f64> {
    let h = 1e-6;
    let mut k = Matrix3::zeros();
    for c in 0..3 {
        let mut d = Vector3::zeros();
        d[c] = 1.0;
        let rate = pose.pose_rate(&d);
        let plus = w.wrench(&pose.offset(&rate, h)).unwrap();
        let minus = w.wrench(&pose.offset(&rate, -h)).unwrap();
        k.set_column(c, &((plus - minus) / (2.0 * h)));
    }
    k
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn rigidity_is_the_derivative_of_the_spring_wrench((w, pose) in common::wrist_and_pose()) {
        let k = w.rigidity(&pose).unwrap();
        let fd = fd_rigidity(&w, &pose);
        prop_assert!((k - fd).norm() <= 1e-6 * k.norm(), "K = {k}, FD = {fd}");
    }

    #[test]
    fn rigidity_is_the_derivative_under_exact_rigid_motions((w, pose) in common::wrist_and_pose(),
                                                            dir in prop::array::uniform3(-1.0..1.0f64)) {
        // The same check through PlanarPose::displaced_by (finite rigid motion), one random direction.
        let d = Vector3::from(dir) * 1e-6;
        let k = w.rigidity(&pose).unwrap();
        let fd = (w.wrench(&pose.displaced_by(&d)).unwrap() - w.wrench(&pose.displaced_by(&-d)).unwrap()) / 2.0;
        prop_assert!((k * d - fd).norm() <= 1e-6 * k.norm() * d.norm());
    }

    #[test]
    fn unloaded_rigidity_is_symmetric((w, pose) in common::wrist_and_pose()) {
        // ρ = 1: rest lengths equal to the current leg lengths.
        let l = w.inverse_kinematics(&pose).unwrap().lengths;
        let unloaded = Wrist3RPR::new(*w.base_points(), *w.platform_points(),
            (*w.spring_constants()).into(), l.into()).unwrap();
        let k = unloaded.rigidity(&pose).unwrap();
        prop_assert!((k - k.transpose()).norm() <= 1e-12 * k.norm());
        prop_assert!(unloaded.wrench(&pose).unwrap().norm() <= 1e-9);
    }

    #[test]
    fn rigidity_in_a_new_frame_is_et_k_e((w, pose) in common::wrist_and_pose(),
                                         a in -1.0..1.0f64, b in -1.0..1.0f64, phi in -3.0..3.0f64) {
        // New frame O'' at (a, b) rotated by φ in the wrist-base frame: recompute K from the pivots expressed
        // in O'' and compare with K'' = Eᵀ K E.
        let k = w.rigidity(&pose).unwrap();
        let frame = PlanarPose::new(a, b, phi);
        let k2 = screw_core::planar::stiffness_in_frame(&k, a, b, phi);
        let to_new = frame.inverse();
        let from_scratch = w.rigidity_in(&to_new, &to_new.compose(&pose)).unwrap();
        prop_assert!((k2 - from_scratch).norm() <= 1e-9 * k.norm().max(k2.norm()));
        // And back: K = e K'' eᵀ.
        prop_assert!((frame.stiffness_to_parent(&k2) - k).norm() <= 1e-9 * k.norm());
    }
}

#[test]
fn preloaded_rigidity_is_not_symmetric() {
    let w = Wrist3RPR::example();
    // Pushed 2 cm towards the base and rotated: compressed springs, ρ ≠ 1.
    let k = w.rigidity(&PlanarPose::new(0.005, -0.10, 0.1)).unwrap();
    let skew = (k - k.transpose()).norm();
    assert!(
        skew > 1e-3 * k.norm(),
        "skew part {skew} of |K| = {}",
        k.norm()
    );
}

#[test]
fn wrench_is_zero_at_rest_and_opposes_compression() {
    let w = Wrist3RPR::example();
    assert!(w.wrench(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap().norm() < 1e-12);
    // Platform pushed up 1 cm: holding it there needs an upward external force (f_y > 0).
    let up = w.wrench(&PlanarPose::new(0.0, -0.11, 0.0)).unwrap();
    assert!(up[1] > 0.0);
    // First-order value: K δD.
    let k = w.rigidity(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    let lin = k * Vector3::new(0.0, 0.01, 0.0);
    assert!((up - lin).norm() < 0.1 * lin.norm());
}

#[test]
fn degenerate_inputs_are_errors() {
    use hybrid3rpr::HybridError;
    let w = Wrist3RPR::example();
    assert_eq!(
        w.rigidity(&PlanarPose::new(f64::NAN, 0.0, 0.0))
            .unwrap_err(),
        HybridError::NonFinite {
            what: "platform pose"
        }
    );
    // Platform pivot 0 placed exactly on base pivot 0: zero-length leg.
    let b0 = w.base_points()[0];
    let c0 = w.platform_points()[0];
    let pose = PlanarPose::new(b0.x - c0.x, b0.y - c0.y, 0.0);
    assert_eq!(
        w.wrench(&pose).unwrap_err(),
        HybridError::DegenerateLeg { leg: 0 }
    );
    let p = *w.base_points();
    assert!(matches!(
        Wrist3RPR::new(p, p, [1.0; 3], [-1.0, 1.0, 1.0]),
        Err(HybridError::InvalidParameter {
            what: "rest length l0",
            ..
        })
    ));
    assert!(matches!(
        Wrist3RPR::new(p, p, [f64::INFINITY, 1.0, 1.0], [1.0; 3]),
        Err(HybridError::NonFinite { .. })
    ));
}

#[test]
fn singular_pose_is_detected() {
    use hybrid3rpr::HybridError;
    let w = Wrist3RPR::example();
    let regular = PlanarPose::new(0.0, -0.12, 0.0);
    assert!(w.check_regular(&regular).is_ok());
    // Rotate the platform until the three leg lines are concurrent: scan φ for the minimum of |det j|, which
    // for this symmetric wrist is exactly singular at some φ; the measure must blow up there.
    let mut worst = 0.0_f64;
    for i in 0..20000 {
        let phi = -3.1 + 6.2 * i as f64 / 20000.0;
        worst = worst.max(w.singularity(&PlanarPose::new(0.0, -0.12, phi)));
    }
    assert!(
        worst > 1e4,
        "no near-singular pose found (max cond {worst})"
    );
    // Exactly concurrent legs (platform pivots all at the platform origin) are reported as Singular.
    let point = Wrist3RPR::new(
        *w.base_points(),
        [nalgebra::Vector2::zeros(); 3],
        [1.0; 3],
        [0.1; 3],
    )
    .unwrap();
    assert!(matches!(
        point.check_regular(&PlanarPose::new(0.01, -0.1, 0.0)),
        Err(HybridError::Singular { .. })
    ));
}
