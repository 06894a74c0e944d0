//! The exponential and logarithm of SO(3), SE(3) and SE(2): round-trips, the derivative at the identity, and
//! agreement with the screw motion they describe.
mod common;
use nalgebra::{Isometry2, Isometry3, Point3, Vector2, Vector3, Vector6};
use proptest::prelude::*;
use screw_core::lie::{se2_exp, se2_log, se3_exp, se3_log, so3_exp, so3_log};
use screw_core::strategies::{pose, unit_vector3, vector3};
use screw_core::ScrewError;

/// A twist whose rotation angle is below `π − 1e-3` (where log ∘ exp is the identity), or tiny (Taylor branch).
fn twist6() -> impl Strategy<Value = Vector6<f64>> {
    (
        vector3(2.0),
        unit_vector3(),
        prop_oneof![0.0..(std::f64::consts::PI - 1e-3), 0.0..2e-4],
    )
        .prop_map(|(v, u, th)| {
            let w = u * th;
            Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
        })
}

proptest! {
    #![proptest_config(common::config(512))]

    #[test]
    fn se3_log_inverts_exp(xi in twist6()) {
        let back = se3_log(&se3_exp(&xi).unwrap());
        prop_assert!((back - xi).norm() <= 1e-12 * (1.0 + xi.norm()), "{xi} -> {back}");
    }

    #[test]
    fn se3_exp_inverts_log(h in pose()) {
        let back = se3_exp(&se3_log(&h)).unwrap();
        prop_assert!((back.to_homogeneous() - h.to_homogeneous()).norm() < 1e-12);
    }

    #[test]
    fn so3_log_inverts_exp(u in unit_vector3(), th in 0.0..(std::f64::consts::PI - 1e-3)) {
        let w = u * th;
        prop_assert!((so3_log(&so3_exp(&w).unwrap()) - w).norm() < 1e-13);
    }

    /// exp(ξ) is the screw motion of ξ: a point on the twist's axis moves only along the axis, by ν θ.
    #[test]
    fn se3_exp_is_the_screw_motion(c in vector3(1.0), u in unit_vector3(), th in 0.1..3.0f64, pitch in -0.5..0.5f64) {
        // Twist of a screw through c along u: ω = θ u, v = −ω × c + ν ω (velocity of the origin).
        let w = u * th;
        let v = -w.cross(&c) + pitch * w;
        let h = se3_exp(&Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)).unwrap();
        let moved = h * Point3::from(c);
        prop_assert!((moved.coords - (c + pitch * w)).norm() < 1e-12);
        prop_assert!((h.rotation.scaled_axis() - w).norm() < 1e-12);
    }

    /// The derivative of exp at ξ = 0 is the identity: exp(εξ) ≈ I + ε ξ^ to second order (central difference).
    #[test]
    fn se3_exp_derivative_at_identity(xi in twist6()) {
        let eps = 1e-6;
        let plus = se3_exp(&(xi * eps)).unwrap();
        let minus = se3_exp(&(xi * -eps)).unwrap();
        let dp = (plus.translation.vector - minus.translation.vector) / (2.0 * eps);
        let dw = (plus.rotation.scaled_axis() - minus.rotation.scaled_axis()) / (2.0 * eps);
        let d = Vector6::new(dp.x, dp.y, dp.z, dw.x, dw.y, dw.z);
        prop_assert!((d - xi).norm() < 1e-8 * (1.0 + xi.norm()));
    }

    /// SE(2) is SE(3) restricted to the plane: the same motion for a twist about z.
    #[test]
    fn se2_agrees_with_se3_in_the_plane(vx in -2.0..2.0f64, vy in -2.0..2.0f64, w in -3.1..3.1f64) {
        let planar = se2_exp(&Vector3::new(vx, vy, w)).unwrap();
        let spatial = se3_exp(&Vector6::new(vx, vy, 0.0, 0.0, 0.0, w)).unwrap();
        let t3 = spatial.translation.vector;
        prop_assert!((planar.translation.vector - Vector2::new(t3.x, t3.y)).norm() < 1e-13);
        prop_assert!((planar.rotation.angle() - spatial.rotation.scaled_axis().z).abs() < 1e-13);
        let back = se2_log(&planar);
        prop_assert!((back - Vector3::new(vx, vy, w)).norm() < 1e-12 * (1.0 + vx.abs() + vy.abs()));
    }
}

#[test]
fn identity_and_small_angles() {
    assert_eq!(se3_log(&Isometry3::identity()), Vector6::zeros());
    assert_eq!(se2_log(&Isometry2::identity()), Vector3::zeros());
    // Across the Taylor threshold the maps are continuous to rounding.
    for th in [0.99e-4, 1.01e-4] {
        let xi = Vector6::new(0.3, -0.1, 0.2, th, 0.0, 0.0);
        let err = (se3_log(&se3_exp(&xi).unwrap()) - xi).norm();
        assert!(err < 1e-15, "{th}: {err}");
        let p = Vector3::new(0.3, -0.1, th);
        assert!((se2_log(&se2_exp(&p).unwrap()) - p).norm() < 1e-15);
    }
}

#[test]
fn non_finite_twists_are_refused() {
    let nan = Vector6::new(0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(se3_exp(&nan), Err(ScrewError::NonFinite { .. })));
    let overflow = Vector6::new(0.0, 0.0, 0.0, 1e308, 1e308, 0.0);
    assert!(matches!(
        se3_exp(&overflow),
        Err(ScrewError::NonFinite { .. })
    ));
    assert!(matches!(
        so3_exp(&Vector3::new(1e308, 1e308, 0.0)),
        Err(ScrewError::NonFinite { .. })
    ));
    assert!(matches!(
        se2_exp(&Vector3::new(f64::INFINITY, 0.0, 0.0)),
        Err(ScrewError::NonFinite { .. })
    ));
    // Huge but finite angles are fine.
    assert!(se3_exp(&Vector6::new(1.0, 2.0, 3.0, 0.0, 0.0, 1e154)).is_ok());
}
