//! Regression tests for the failures the fuzzers found in `hybrid3rpr` (see `docs/errors.md`), and one test per
//! invalid-input class.

use hybrid3rpr::{HybridError, PlanarPose, Wrist3RPR};
use nalgebra::{Vector2, Vector3};

/// Found by `wrist_and_control`: a finite platform pose far away overflowed the spring forces and `wrench` /
/// `rigidity` returned `Ok` with inf/NaN.
#[test]
fn wrench_and_rigidity_overflow_is_a_typed_error() {
    let w = Wrist3RPR::example();
    let far = PlanarPose::new(1e300, 1e300, 0.0);
    assert!(matches!(w.wrench(&far), Err(HybridError::NonFinite { .. })));
    // The rigidity stays finite there (lines through the base pivots, ρ → 0): Ok, and finite.
    match w.rigidity(&far) {
        Ok(k) => assert!(k.iter().all(|x| x.is_finite()), "{k}"),
        Err(e) => assert!(matches!(e, HybridError::NonFinite { .. })),
    }
    let g = PlanarPose::identity();
    assert!(matches!(
        w.wrench_in(&g, &far),
        Err(HybridError::NonFinite { .. })
    ));
    if let Ok(k) = w.rigidity_in(&g, &far) {
        assert!(k.iter().all(|x| x.is_finite()), "{k}");
    }
    // A moderate pose is unaffected.
    assert!(w.wrench(&PlanarPose::new(0.0, -0.11, 0.02)).is_ok());
}

/// One test per invalid-input class: non-finite and non-positive leg lengths, unreachable lengths (no mode,
/// an empty list), non-finite geometry and springs.
#[test]
fn invalid_input_classes() {
    let w = Wrist3RPR::example();
    assert!(matches!(
        w.forward_kinematics(&Vector3::new(f64::NAN, 0.1, 0.1)),
        Err(HybridError::NonFinite { .. })
    ));
    assert!(matches!(
        w.forward_kinematics(&Vector3::new(0.1, 0.0, 0.1)),
        Err(HybridError::InvalidParameter { .. })
    ));
    assert!(matches!(
        w.forward_kinematics(&Vector3::new(0.1, -1.0, 0.1)),
        Err(HybridError::InvalidParameter { .. })
    ));
    // Unreachable: legs far too short to close the loop → no assembly mode (an empty list, documented).
    let modes = w
        .forward_kinematics(&Vector3::new(1e-6, 1e-6, 10.0))
        .unwrap();
    assert!(modes.is_empty());
    assert!(matches!(
        w.forward_kinematics_near(&Vector3::new(1e-6, 1e-6, 10.0), &PlanarPose::identity()),
        Err(HybridError::NoAssembly)
    ));
    let p = [
        Vector2::new(0.0, 0.0),
        Vector2::new(1.0, 0.0),
        Vector2::new(0.0, 1.0),
    ];
    let nan = [
        Vector2::new(f64::NAN, 0.0),
        Vector2::new(1.0, 0.0),
        Vector2::new(0.0, 1.0),
    ];
    assert!(matches!(
        Wrist3RPR::new(nan, p, [1.0; 3], [1.0; 3]),
        Err(HybridError::NonFinite { .. })
    ));
    assert!(matches!(
        Wrist3RPR::new(p, p, [1.0, 0.0, 1.0], [1.0; 3]),
        Err(HybridError::InvalidParameter { .. })
    ));
    assert!(matches!(
        Wrist3RPR::new(p, p, [1.0; 3], [1.0, -1.0, 1.0]),
        Err(HybridError::InvalidParameter { .. })
    ));
    assert!(matches!(
        w.wrench(&PlanarPose::new(f64::INFINITY, 0.0, 0.0)),
        Err(HybridError::NonFinite { .. })
    ));
    // Degenerate leg: a platform pivot on its base pivot.
    let b = *w.base_points();
    let c = *w.platform_points();
    let on_pivot = PlanarPose::new(b[0].x - c[0].x, b[0].y - c[0].y, 0.0);
    assert!(matches!(
        w.rigidity(&on_pivot),
        Err(HybridError::DegenerateLeg { .. })
    ));
}

/// Found by `wrist_and_control` (cargo-fuzz, input in `fuzz/seeds/wrist_and_control_known_failure/`): a finite
/// force request near `f64::MAX` overflows `K⁻¹ δŵ_a` and `HybridController::step` returns `Ok` with NaN.
/// Fixed by the crate owner in 03ce9a7.
#[test]
fn hybrid_step_overflow_is_a_typed_error() {
    use hybrid3rpr::{ContactModel, HybridController, OutsidePolicy};
    let ctl = HybridController::new(
        &(nalgebra::Matrix3::identity() * 1e-3),
        &ContactModel::anchored(),
    )
    .unwrap();
    let huge = Vector3::new(1.6e308, 5e307, 8e307);
    match ctl.step(&huge, &Vector3::zeros(), OutsidePolicy::Project) {
        Ok(s) => assert!(s.delta_d_g.iter().all(|x| x.is_finite()), "{s:?}"),
        Err(e) => assert!(matches!(e, HybridError::NonFinite { .. }), "{e:?}"),
    }
}

/// Found by `wrist_and_control` (cargo-fuzz, 60 s run): a finite displacement near `f64::MAX` overflowed the
/// arm solve, and `Arm3R::joint_increments` returned `Ok` with NaN.
#[test]
fn joint_increments_overflow_is_a_typed_error() {
    use hybrid3rpr::Arm3R;
    let arm = Arm3R::new(
        Vector2::new(0.0, 0.6),
        [0.45, 0.40, 0.10],
        PlanarPose::identity(),
    )
    .unwrap();
    let psi = Vector3::new(0.3, -0.5, 0.2);
    let r = arm.joint_increments(&psi, &Vector3::new(1.7e308, -1.7e308, 1.7e308));
    match r {
        Ok(d) => assert!(d.iter().all(|x| x.is_finite()), "{d:?}"),
        Err(e) => assert!(
            matches!(
                e,
                HybridError::NonFinite { .. } | HybridError::Singular { .. }
            ),
            "{e:?}"
        ),
    }
    assert!(arm
        .joint_increments(&psi, &Vector3::new(1e-3, 0.0, 0.0))
        .is_ok());
}

/// Found by `tests/python/test_robustness.py` (hypothesis): a finite platform pose near `f64::MAX` gave
/// infinite leg lengths from `inverse_kinematics` (and `legs_in`) as `Ok`.
#[test]
fn inverse_kinematics_overflow_is_a_typed_error() {
    let w = Wrist3RPR::example();
    let far = PlanarPose::new(1.7e308, -1.7e308, 0.0);
    assert!(matches!(
        w.inverse_kinematics(&far),
        Err(HybridError::NonFinite { .. })
    ));
    assert!(matches!(
        w.legs_in(&PlanarPose::identity(), &far),
        Err(HybridError::NonFinite { .. })
    ));
    assert!(w
        .inverse_kinematics(&PlanarPose::new(0.0, -0.11, 0.0))
        .is_ok());
}

/// Found by `wrist_and_control` (cargo-fuzz, second 60 s run): with `OutsidePolicy::Project`, the part of a
/// finite motion request outside `T` overflowed and `step` returned `Ok` with `uncontrollable_motion = inf`.
#[test]
fn projected_step_overflow_is_a_typed_error() {
    use hybrid3rpr::{ContactModel, HybridController, OutsidePolicy};
    let contact = ContactModel::frictionless_point(&Vector2::new(0.0, 0.0), 0.7);
    let ctl = HybridController::new(&nalgebra::Matrix3::identity(), &contact).unwrap();
    let huge = Vector3::new(1.7e308, -1.7e308, 1.7e308);
    for (dw, dd) in [(Vector3::zeros(), huge), (huge, Vector3::zeros())] {
        match ctl.step(&dw, &dd, OutsidePolicy::Project) {
            Ok(s) => {
                let all = [
                    s.delta_d_g,
                    s.delta_d_f,
                    s.delta_d_e,
                    s.delta_w_a,
                    s.uncontrollable_force,
                    s.uncontrollable_motion,
                ];
                assert!(all.iter().all(|v| v.iter().all(|x| x.is_finite())), "{s:?}");
            }
            Err(e) => assert!(matches!(e, HybridError::NonFinite { .. }), "{e:?}"),
        }
    }
}

/// Found by `scripts/fuzz.sh 25 424242` (`forward_kinematics`): the direct kinematics was not scale-invariant,
/// and a badly scaled wrist gave 7 "regular" modes. Written in micrometres, in metres and in units of `10^±100`
/// the example wrist now has the same modes, and never more than 6 regular ones.
#[test]
fn forward_kinematics_in_any_unit_has_at_most_six_regular_modes() {
    let w = Wrist3RPR::example();
    let l = w
        .inverse_kinematics(&PlanarPose::new(0.01, -0.11, 0.1))
        .unwrap()
        .lengths;
    let n = w.forward_kinematics(&l).unwrap().len();
    for f in [1e-100, 1e-8, 1e-6, 1.0, 1e3, 1e100] {
        let s = Wrist3RPR::new(
            w.base_points().map(|p| p * f),
            w.platform_points().map(|p| p * f),
            (*w.spring_constants() / f).into(),
            (*w.rest_lengths() * f).into(),
        )
        .unwrap();
        let modes = s.forward_kinematics(&(l * f)).unwrap();
        assert_eq!(modes.len(), n, "f = {f:e}");
        assert!(modes.iter().filter(|m| !m.is_singular()).count() <= 6);
    }
}
