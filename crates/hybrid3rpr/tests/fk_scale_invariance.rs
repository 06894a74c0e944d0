//! Kinematics has no preferred unit: the same wrist written in micrometres, metres or kilometres has the same
//! assembly modes, scaled. Scaling every length by `f = 10^s` (springs by `1/f`) scales the modes' positions by
//! `f`, keeps their angles and keeps their number, for `s ∈ [−9, 9]` and out to `10^±300`.

mod common;

use hybrid3rpr::{AssemblyModes, PlanarPose, Wrist3RPR, MAX_REGULAR_MODES};
use nalgebra::Vector3;
use proptest::prelude::*;

/// The wrist with every length multiplied by `f` (springs divided by `f`, so forces are unchanged).
fn scaled(w: &Wrist3RPR, f: f64) -> Wrist3RPR {
    Wrist3RPR::new(
        w.base_points().map(|p| p * f),
        w.platform_points().map(|p| p * f),
        (*w.spring_constants() / f).into(),
        (*w.rest_lengths() * f).into(),
    )
    .unwrap()
}

/// Every mode of `big` (scaled back by `1/f`) matches a mode of `small` and vice versa; same count.
fn same_modes(
    small: &AssemblyModes,
    big: &AssemblyModes,
    f: f64,
    scale: f64,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(
        small.len(),
        big.len(),
        "{:?}\nvs (scaled by {:e})\n{:?}",
        small.as_slice(),
        f,
        big.as_slice()
    );
    for m in big {
        let back = PlanarPose::new(m.pose.x / f, m.pose.y / f, m.pose.phi);
        let d = small
            .iter()
            .map(|n| n.pose.distance(&back, scale))
            .fold(f64::INFINITY, f64::min);
        // Modes near a fold are ill-conditioned (two roots √ε apart); regular ones agree to rounding.
        let tol = if m.cond < 1e6 { 1e-8 } else { 1e-4 };
        prop_assert!(
            d <= tol * scale,
            "mode {m:?} scaled back is {d:e} from every mode of {:?}",
            small.as_slice()
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn scaling_the_geometry_scales_the_modes_and_keeps_their_number(
        (w, pose) in common::wrist_and_pose(),
        s in -9.0..9.0f64,
    ) {
        let f = 10f64.powf(s);
        let l = w.inverse_kinematics(&pose).unwrap().lengths;
        let modes = w.forward_kinematics(&l).unwrap();
        let modes_f = scaled(&w, f).forward_kinematics(&(l * f)).unwrap();
        prop_assert!(modes.iter().filter(|m| !m.is_singular()).count() <= MAX_REGULAR_MODES);
        same_modes(&modes, &modes_f, f, w.scale())?;
        // The truth is among the scaled modes.
        let truth = PlanarPose::new(pose.x * f, pose.y * f, pose.phi);
        let near = modes_f.nearest(&truth, w.scale() * f).unwrap();
        prop_assert!(near.pose.distance(&truth, w.scale() * f) < 1e-8 * w.scale() * f);
    }

    #[test]
    fn the_tracker_is_scale_free((w, pose) in common::wrist_and_pose(), s in -9.0..9.0f64) {
        let f = 10f64.powf(s);
        let moved = pose.displaced_by(&Vector3::new(1e-3, -1e-3, 1e-2));
        prop_assume!(w.singularity(&moved) < 1e3);
        let l = w.inverse_kinematics(&moved).unwrap().lengths;
        let found = w.forward_kinematics_near(&l, &pose);
        let found_f = scaled(&w, f)
            .forward_kinematics_near(&(l * f), &PlanarPose::new(pose.x * f, pose.y * f, pose.phi));
        match (found, found_f) {
            (Ok(a), Ok(b)) => {
                let back = PlanarPose::new(b.x / f, b.y / f, b.phi);
                prop_assert!(a.distance(&back, w.scale()) < 1e-8 * w.scale(), "{a:?} vs {back:?}");
            }
            (a, b) => prop_assert_eq!(a.is_ok(), b.is_ok(), "{:?} vs {:?}", a, b),
        }
    }
}

/// Far outside physical units (`10^±100`, `10^±300`, where `P(φ)` in length⁶ over- or underflows) the modes
/// are still the example wrist's, scaled.
#[test]
fn extreme_units_give_the_same_modes() {
    let w = Wrist3RPR::example();
    let pose = PlanarPose::new(0.01, -0.11, 0.1);
    let l = w.inverse_kinematics(&pose).unwrap().lengths;
    let modes = w.forward_kinematics(&l).unwrap();
    assert!(modes.len() >= 2);
    for f in [1e-300, 1e-100, 1e-8, 1e-6, 1e6, 1e100, 1e300] {
        let modes_f = scaled(&w, f)
            .forward_kinematics(&(l * f))
            .unwrap_or_else(|e| panic!("f = {f:e}: {e}"));
        same_modes(&modes, &modes_f, f, w.scale()).unwrap_or_else(|e| panic!("f = {f:e}: {e}"));
    }
}

/// A wrist written in micrometres (legs of a few µm, given in metres) has the modes of the same wrist in
/// metres; the tracker follows it.
#[test]
fn a_micrometre_wrist_is_the_metre_wrist_scaled() {
    let w = Wrist3RPR::example();
    let micro = scaled(&w, 1e-6);
    let pose = PlanarPose::new(0.004, -0.118, 0.05);
    let l = w.inverse_kinematics(&pose).unwrap().lengths;
    let modes = w.forward_kinematics(&l).unwrap();
    let modes_um = micro.forward_kinematics(&(l * 1e-6)).unwrap();
    same_modes(&modes, &modes_um, 1e-6, w.scale()).unwrap();
    let tracked = micro
        .forward_kinematics_near(&(l * 1e-6), &PlanarPose::new(0.0, -0.12e-6, 0.0))
        .unwrap();
    assert!((tracked.x - pose.x * 1e-6).abs() < 1e-15);
    assert!((tracked.y - pose.y * 1e-6).abs() < 1e-15);
    assert!((tracked.phi - pose.phi).abs() < 1e-9);
}

/// The measurement that showed the problem: 200 random wrists, each rewritten at `10^−8`, `10^−6`, `10^6`,
/// `10^±100`. Before the dimensionless form 7 of 200 changed their number of modes at `10^−6`, all collapsed to
/// one mode at `10^−8` and all were refused at `10^±100`; now every one keeps its modes.
#[test]
fn two_hundred_random_wrists_keep_their_modes_in_every_unit() {
    use proptest::strategy::{Strategy, ValueTree};
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &[21; 32]),
    );
    let strategy = common::wrist_and_pose();
    for _ in 0..200 {
        let (w, pose) = strategy.new_tree(&mut runner).unwrap().current();
        let l = w.inverse_kinematics(&pose).unwrap().lengths;
        let modes = w.forward_kinematics(&l).unwrap();
        assert!(!modes.is_empty());
        for f in [1e-8, 1e-6, 1e6, 1e-100, 1e100] {
            let modes_f = scaled(&w, f).forward_kinematics(&(l * f)).unwrap();
            same_modes(&modes, &modes_f, f, w.scale())
                .unwrap_or_else(|e| panic!("{w:?} {pose:?} at {f:e}: {e}"));
        }
    }
}
