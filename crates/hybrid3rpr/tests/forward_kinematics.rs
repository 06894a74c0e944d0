//! Forward kinematics: every mode reproduces the leg lengths; the true pose is among the modes; the tracker.

mod common;

use hybrid3rpr::{HybridError, PlanarPose, Wrist3RPR};
use nalgebra::Vector3;
use proptest::prelude::*;

fn leg_error(w: &Wrist3RPR, pose: &PlanarPose, l: &Vector3<f64>) -> f64 {
    (w.inverse_kinematics(pose).unwrap().lengths - l).amax()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn every_mode_reproduces_the_legs_and_the_truth_is_found((w, pose) in common::wrist_and_pose()) {
        let l = w.inverse_kinematics(&pose).unwrap().lengths;
        let modes = w.forward_kinematics(&l).unwrap();
        prop_assert!(modes.len() <= 6, "{} modes", modes.len());
        for m in &modes {
            prop_assert!(leg_error(&w, &m.pose, &l) <= 1e-9);
        }
        let near = modes.nearest(&pose, w.scale());
        prop_assert!(near.is_some());
        prop_assert!(near.unwrap().pose.distance(&pose, w.scale()) < 1e-8,
            "truth {pose:?} not among {:?}", modes.as_slice());
    }

    #[test]
    fn tracker_follows_a_small_motion((w, pose) in common::wrist_and_pose(),
                                      d in prop::array::uniform3(-1.0..1.0f64)) {
        let moved = pose.displaced_by(&(Vector3::from(d) * 2e-3));
        // Near a singularity two modes merge and "the same mode" becomes ambiguous (a straight leg-length path
        // between two poses near a fold can leave the workspace): require the whole motion to stay regular.
        prop_assume!((0..=20).all(|i| {
            let p = pose.displaced_by(&(Vector3::from(d) * 2e-3 * (i as f64 / 20.0)));
            w.singularity(&p) < 1e3
        }));
        let l = w.inverse_kinematics(&moved).unwrap().lengths;
        let found = w.forward_kinematics_near(&l, &pose).unwrap();
        prop_assert!(found.distance(&moved, w.scale()) < 1e-9,
            "found {found:?} moved {moved:?} cond {} {} modes {:?}", w.singularity(&pose), w.singularity(&moved),
            w.forward_kinematics(&l).unwrap().iter().map(|m| m.pose.distance(&moved, w.scale())).collect::<Vec<_>>());
    }
}

#[test]
fn example_wrist_has_several_modes_and_all_are_distinct() {
    let w = Wrist3RPR::example();
    let truth = PlanarPose::new(0.01, -0.11, 0.1);
    let l = w.inverse_kinematics(&truth).unwrap().lengths;
    let modes = w.forward_kinematics(&l).unwrap();
    // The complex roots of the direct problem pair up: for generic data the number of real modes is even.
    assert!(modes.len() >= 2, "{:?}", modes.as_slice());
    assert_eq!(modes.len() % 2, 0);
    for (i, a) in modes.iter().enumerate() {
        for b in modes.iter().skip(i + 1) {
            assert!(a.pose.distance(&b.pose, 0.1) > 1e-6);
        }
    }
}

#[test]
fn unreachable_lengths_give_no_mode() {
    let w = Wrist3RPR::example();
    let modes = w
        .forward_kinematics(&Vector3::new(1e-3, 1e-3, 1e-3))
        .unwrap();
    assert!(modes.is_empty());
    assert_eq!(
        w.forward_kinematics_near(
            &Vector3::new(1e-3, 1e-3, 1e-3),
            &PlanarPose::new(0.0, -0.12, 0.0)
        ),
        Err(HybridError::NoAssembly)
    );
}

#[test]
fn bad_lengths_are_errors() {
    let w = Wrist3RPR::example();
    assert!(matches!(
        w.forward_kinematics(&Vector3::new(0.1, -0.1, 0.1)),
        Err(HybridError::InvalidParameter {
            what: "leg length",
            ..
        })
    ));
    assert!(matches!(
        w.forward_kinematics(&Vector3::new(0.1, f64::NAN, 0.1)),
        Err(HybridError::NonFinite { .. })
    ));
}

#[test]
fn architecturally_singular_wrist_is_a_continuum() {
    // All base pivots at one point and all platform pivots at one point: every leg is the same circle and
    // any φ solves the direct problem.
    let z = nalgebra::Vector2::zeros();
    let w = Wrist3RPR::new([z; 3], [z; 3], [1.0; 3], [0.1; 3]).unwrap();
    assert_eq!(
        w.forward_kinematics(&Vector3::new(0.1, 0.1, 0.1)),
        Err(HybridError::ContinuumOfSolutions)
    );
}

#[test]
fn a_pose_at_phi_equal_pi_is_found() {
    // φ = π is t = ∞ of the plain half-angle substitution; the φ₀ shift must still find it.
    let w = Wrist3RPR::example();
    let truth = PlanarPose::new(0.0, -0.15, std::f64::consts::PI);
    let l = w.inverse_kinematics(&truth).unwrap().lengths;
    let modes = w.forward_kinematics(&l).unwrap();
    assert!(
        modes
            .nearest(&truth, 0.1)
            .unwrap()
            .pose
            .distance(&truth, 0.1)
            < 1e-9
    );
}
