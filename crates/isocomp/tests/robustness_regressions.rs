//! Regression tests for the failures the fuzzers found in `isocomp` (see `docs/errors.md`), and one test per
//! invalid-input class of the synthesis.

use isocomp::impedance::{centre_of_compliance, ImpedanceError};
use isocomp::mapping::{cartesian_compliance, JointStiffness};
use isocomp::synthesis::{synthesize, Arrangement, IsotropyKind, SynthesisParams, Target};
use isocomp::IsotropyError;
use nalgebra::{Matrix6, Matrix6xX, Point3, Vector3};
use screw_core::{SerialChain, Stiffness, Wrench};

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).unwrap()
}

fn qe() -> [f64; 6] {
    [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians)
}

fn kp() -> JointStiffness {
    JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap()
}

/// Found by `classify_and_map`: `C = J k⁻¹ Jᵀ` overflowed for finite huge `J` (or tiny `k`) and was returned.
#[test]
fn cartesian_compliance_overflow_is_a_typed_error() {
    let j = Matrix6xX::from_element(6, 1e200);
    let k = JointStiffness::diagonal(&[1.0; 6]).unwrap();
    assert!(matches!(
        cartesian_compliance(&j, &k, Point3::origin()),
        Err(IsotropyError::NonFinite { .. })
    ));
    let tiny = JointStiffness::diagonal(&[5e-324; 6]).unwrap();
    let j1 = Matrix6xX::from_element(6, 1.0);
    assert!(matches!(
        cartesian_compliance(&j1, &tiny, Point3::origin()),
        Err(IsotropyError::NonFinite { .. })
    ));
}

/// Found by `impedance`: a finite stiffness with entries near `f64::MAX` overflowed inside the centre
/// computation, and the centre came back as `Ok` with NaN coordinates.
#[test]
fn centre_of_compliance_overflow_is_a_typed_error() {
    let k = Stiffness::new(
        Matrix6::from_diagonal_element(1e308) + Matrix6::from_element(1e307),
        Point3::origin(),
    );
    match centre_of_compliance(&k) {
        Ok(cc) => panic!("Ok with {cc:?}"),
        Err(e) => assert!(
            matches!(
                e,
                ImpedanceError::NonFinite { .. }
                    | ImpedanceError::Singular { .. }
                    | ImpedanceError::NoUniqueCentre { .. }
            ),
            "{e:?}"
        ),
    }
}

/// Found by `synthesis` on arbitrary bit patterns: with huge `c_d`, `c_r` the Frobenius norm of `C_target`
/// overflowed and the report's `target_residual` was `inf / inf = NaN`.
#[test]
fn target_residual_is_never_nan() {
    for (c_d, c_r) in [(1e300, 1e300), (1e160, 1e-3), (2e-3, 1e200)] {
        for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
            match synthesize(
                &puma(),
                &qe(),
                &kp(),
                &Target::local(c_d, c_r),
                arrangement,
                &SynthesisParams::default(),
            ) {
                Ok(s) => {
                    // The report is computed on demand: a typed error (a realisation that overflows) or a
                    // residual that is a number.
                    match s.report(&isocomp::classify::ClassifyParams::default()) {
                        Ok(r) => {
                            assert!(!r.target_residual.is_nan(), "{c_d} {c_r} {arrangement:?}")
                        }
                        Err(e) => assert!(!e.to_string().is_empty()),
                    }
                    assert!(s.k_c.matrix.iter().all(|v| v.is_finite()));
                }
                Err(e) => assert!(!e.to_string().is_empty()),
            }
        }
    }
}

/// One test per invalid-input class of the synthesis.
#[test]
fn synthesis_invalid_input_classes() {
    let arm = puma();
    let p = SynthesisParams::default();
    let local = Target::local(2e-3, 1.7e-3);
    let run = |q: &[f64], kp: &JointStiffness, t: &Target, p: &SynthesisParams| {
        synthesize(&arm, q, kp, t, Arrangement::Parallel, p)
    };
    // Wrong sizes.
    assert!(matches!(
        run(&qe()[..5], &kp(), &local, &p),
        Err(IsotropyError::DimensionMismatch { .. })
    ));
    let kp5 = JointStiffness::diagonal(&[1.0; 5]).unwrap();
    assert!(matches!(
        run(&qe(), &kp5, &local, &p),
        Err(IsotropyError::DimensionMismatch { .. })
    ));
    // Too few joints.
    let planar = SerialChain::from_dh(&[0.0; 2], &[1.0; 2], &[0.0; 2]).unwrap();
    assert!(matches!(
        synthesize(&planar, &[0.0; 2], &kp(), &local, Arrangement::Parallel, &p),
        Err(IsotropyError::TooFewJoints { n: 2 })
    ));
    // Non-finite q, coefficients, tool point, wrench.
    let mut q = qe();
    q[2] = f64::NAN;
    assert!(matches!(
        run(&q, &kp(), &local, &p),
        Err(IsotropyError::NonFinite { .. })
    ));
    assert!(matches!(
        run(&qe(), &kp(), &Target::local(f64::INFINITY, 1.0), &p),
        Err(IsotropyError::NonFinite { .. })
    ));
    assert!(matches!(
        run(
            &qe(),
            &kp(),
            &local.with_tool_point(Point3::new(f64::NAN, 0.0, 0.0)),
            &p
        ),
        Err(IsotropyError::NonFinite { .. })
    ));
    let nan_w = Wrench::new(
        Vector3::new(f64::NAN, 0.0, 1.0),
        Vector3::zeros(),
        Point3::origin(),
    );
    assert!(matches!(
        run(&qe(), &kp(), &Target::screw_a(2e-3, 1.7e-3, nan_w), &p),
        Err(IsotropyError::NonFinite { .. })
    ));
    // Non-positive stiffness and coefficients.
    assert!(matches!(
        JointStiffness::diagonal(&[1.0, 0.0]),
        Err(IsotropyError::NonPositive { .. })
    ));
    assert!(matches!(
        JointStiffness::diagonal(&[1.0, -3.0]),
        Err(IsotropyError::NonPositive { .. })
    ));
    assert!(matches!(
        run(&qe(), &kp(), &Target::local(0.0, 1.0), &p),
        Err(IsotropyError::NonPositive { .. })
    ));
    assert!(matches!(
        run(&qe(), &kp(), &Target::local(1.0, -1.0), &p),
        Err(IsotropyError::NonPositive { .. })
    ));
    // Non-positive or NaN thresholds.
    for bad in [0.0, -1.0, f64::NAN] {
        let p_bad = SynthesisParams {
            max_cond: bad,
            ..p.clone()
        };
        assert!(matches!(
            run(&qe(), &kp(), &local, &p_bad),
            Err(IsotropyError::NonPositive { .. })
        ));
    }
    // Singular posture: q = 0 aligns joints 4 and 6.
    assert!(matches!(
        run(&[0.0; 6], &kp(), &local, &p),
        Err(IsotropyError::SingularPosture { .. })
    ));
    // Degenerate task wrenches.
    let zero = Wrench::new(Vector3::zeros(), Vector3::zeros(), Point3::origin());
    let couple = Wrench::new(Vector3::zeros(), Vector3::z(), Point3::origin());
    let no_pitch = Wrench::new(Vector3::z(), Vector3::zeros(), Point3::origin());
    assert!(matches!(
        run(&qe(), &kp(), &Target::screw_a(2e-3, 1.7e-3, zero), &p),
        Err(IsotropyError::ZeroWrench)
    ));
    assert!(matches!(
        run(&qe(), &kp(), &Target::screw_a(2e-3, 1.7e-3, couple), &p),
        Err(IsotropyError::PureCouple)
    ));
    assert!(matches!(
        run(&qe(), &kp(), &Target::screw_a(2e-3, 1.7e-3, no_pitch), &p),
        Err(IsotropyError::ZeroPitch { .. })
    ));
    let missing = Target {
        kind: IsotropyKind::ScrewA,
        ..local
    };
    assert!(matches!(
        run(&qe(), &kp(), &missing, &p),
        Err(IsotropyError::MissingTaskWrench { .. })
    ));
    let pitched = Wrench::new(Vector3::z(), Vector3::z() * 0.05, Point3::origin());
    assert!(matches!(
        run(
            &qe(),
            &kp(),
            &Target::screw(2e-3, 1.7e-3, pitched, Vector3::z()),
            &p
        ),
        Err(IsotropyError::OffsetNotPerpendicular { .. })
    ));
    let off_axis = Wrench::new(
        Vector3::z(),
        Vector3::z() * 0.05,
        Point3::new(1.0, 0.0, 0.0),
    );
    assert!(matches!(
        run(&qe(), &kp(), &Target::screw_b(2e-3, 1.7e-3, off_axis), &p),
        Err(IsotropyError::AxisNotThroughPoint { .. })
    ));
}

/// Found by `classify_and_map`: a finite wrench whose shift to the compliance's point (or whose twist `C w`)
/// overflowed was classified, with inf/NaN in the returned twist.
#[test]
fn classify_overflow_is_a_typed_error() {
    use isocomp::classify::{classify, ClassifyParams};
    let c = screw_core::Compliance::new(Matrix6::identity() * 1e300, Point3::origin());
    let w = Wrench::new(
        Vector3::new(1e10, 0.0, 0.0),
        Vector3::zeros(),
        Point3::origin(),
    );
    assert!(matches!(
        classify(&c, &w, &ClassifyParams::default()),
        Err(IsotropyError::NonFinite { .. })
    ));
    let far = Wrench::new(
        Vector3::new(1e300, 1e300, 0.0),
        Vector3::zeros(),
        Point3::new(0.0, 0.0, 1e300),
    );
    let c1 = screw_core::Compliance::new(Matrix6::identity(), Point3::origin());
    assert!(matches!(
        classify(&c1, &far, &ClassifyParams::default()),
        Err(IsotropyError::NonFinite { .. })
    ));
}

/// Found by `impedance`: finite poses far apart overflowed the potential `½ Δpᵀ K_t Δp` (inf, or NaN against
/// the orientation term) and the wrench `K_t Δp`.
#[test]
fn impedance_overflow_is_a_typed_error() {
    use isocomp::impedance::SpatialCompliance;
    use nalgebra::{Isometry3, Rotation3};
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::repeat(1e10),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .unwrap();
    let h_r = Isometry3::translation(1e300, 0.0, 0.0);
    let h_v = Isometry3::identity();
    assert!(matches!(
        c.potential(&h_r, &h_v),
        Err(ImpedanceError::NonFinite { .. })
    ));
    assert!(matches!(
        c.body_wrench(&h_r, &h_v),
        Err(ImpedanceError::NonFinite { .. })
    ));
    assert!(matches!(
        c.wrench(&h_r, &h_v),
        Err(ImpedanceError::NonFinite { .. })
    ));
    // Moderate poses are unaffected.
    assert!(c
        .potential(&Isometry3::translation(0.1, 0.0, 0.0), &h_v)
        .unwrap()
        .is_finite());
}

/// Found by `impedance`: a control tick with finite but huge set-points returned `Ok` with inf/NaN torques.
#[test]
fn control_torque_overflow_is_a_typed_error() {
    use isocomp::impedance::{
        ControlInput, DampingLaw, ImpedanceController, MovingFrame, SpatialCompliance,
    };
    use nalgebra::{Isometry3, Rotation3};
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::repeat(1e300),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .unwrap();
    let ctl = ImpedanceController::new(puma(), c, DampingLaw::None, 1.0).unwrap();
    let q = qe();
    let qdot = [0.0; 6];
    let mut input = ControlInput {
        q: &q,
        qdot: &qdot,
        virtual_frame: MovingFrame::at_rest(Isometry3::translation(1e10, 0.0, 0.0)),
        sensed_wrench: Wrench::new(Vector3::zeros(), Vector3::zeros(), Point3::origin()),
        gravity_compensation: None,
        friction_compensation: None,
    };
    assert!(matches!(
        ctl.torque(&input),
        Err(ImpedanceError::NonFinite { .. })
    ));
    let mut ws = ctl.workspace();
    let mut out = [0.0; 6];
    assert!(matches!(
        ctl.compliance_torque_into(&q, &input.virtual_frame.pose, &mut ws, &mut out),
        Err(ImpedanceError::NonFinite { .. })
    ));
    input.virtual_frame = MovingFrame::at_rest(Isometry3::identity());
    assert!(ctl.torque(&input).unwrap().iter().all(|t| t.is_finite()));
}

/// Found by `synthesis`: a subnormal `c_d` (or `c_r`) passed the `> 0` check, but `1 / c_d` is infinite: the
/// synthesis returned `Ok` with an infinite target stiffness.
#[test]
fn subnormal_coefficients_are_refused() {
    for (c_d, c_r) in [(5e-324, 1.7e-3), (2e-3, 1e-310)] {
        let r = synthesize(
            &puma(),
            &qe(),
            &kp(),
            &Target::local(c_d, c_r),
            Arrangement::Parallel,
            &SynthesisParams::default(),
        );
        assert!(matches!(r, Err(IsotropyError::NonFinite { .. })), "{r:?}");
    }
    // Screw kinds: extreme pitch ratios overflow ν = c_d / (c_r λ).
    let w = Wrench::new(Vector3::z(), Vector3::z() * 1e-9 * 2.0, Point3::origin());
    let r = synthesize(
        &puma(),
        &qe(),
        &kp(),
        &Target::screw_a(1e300, 1e-300, w),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    );
    assert!(r.is_err(), "{r:?}");
}

/// Found by `impedance`: damping wrenches and power overflowed for finite velocities near `f64::MAX`.
#[test]
fn damping_overflow_is_a_typed_error() {
    use isocomp::impedance::{MovingFrame, SpatialDamping};
    use nalgebra::{Isometry3, Rotation3};
    let d = SpatialDamping::new(
        Rotation3::identity(),
        Vector3::repeat(1e10),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .unwrap();
    let fast = screw_core::Twist::new(
        Vector3::new(1e300, 0.0, 0.0),
        Vector3::zeros(),
        Point3::origin(),
    );
    let r = MovingFrame::new(Isometry3::identity(), fast);
    let v = MovingFrame::at_rest(Isometry3::identity());
    assert!(matches!(
        d.body_wrench(&r, &v),
        Err(ImpedanceError::NonFinite { .. })
    ));
    assert!(matches!(
        d.wrench(&r, &v),
        Err(ImpedanceError::NonFinite { .. })
    ));
    assert!(matches!(
        d.body_wrench_inertial(&r),
        Err(ImpedanceError::NonFinite { .. })
    ));
    assert!(matches!(
        d.power(&r, &v),
        Err(ImpedanceError::NonFinite { .. })
    ));
}

/// Found by `classify_and_map` (cargo-fuzz): finite compliance blocks near `f64::MAX` passed every inverse but
/// overflowed in `G = −E D B⁻¹`, and `stiffness_blocks` returned `Ok` with inf.
#[test]
fn stiffness_blocks_overflow_is_a_typed_error() {
    use isocomp::mapping::{stiffness_blocks, ComplianceBlocks};
    let mut c = Matrix6::identity() * 1e-300;
    for i in 0..3 {
        c[(i, i + 3)] = 1e-301;
        c[(i + 3, i)] = 1e-301;
    }
    match stiffness_blocks(&ComplianceBlocks::of(&c)) {
        Ok(k) => assert!(
            k.to_matrix().iter().all(|x| x.is_finite()),
            "{:?}",
            k.to_matrix()
        ),
        Err(e) => assert!(
            matches!(
                e,
                IsotropyError::NonFinite { .. } | IsotropyError::Singular { .. }
            ),
            "{e:?}"
        ),
    }
}

/// Found by `classify_and_map` (cargo-fuzz, 60 s run): `C = J k⁻¹ Jᵀ` with entries above `f64::MAX / 2` was
/// finite, but its symmetrisation `(C + Cᵀ) / 2` overflowed to inf.
#[test]
fn symmetrisation_does_not_overflow() {
    let mut j = Matrix6xX::zeros(6);
    j[(0, 0)] = 1.2e154;
    j[(1, 0)] = 1.2e154;
    for i in 1..6 {
        j[(i, i)] = 1.0;
    }
    let k = JointStiffness::diagonal(&[1.0; 6]).unwrap();
    let c = cartesian_compliance(&j, &k, Point3::origin()).unwrap();
    assert!(c.matrix.iter().all(|x| x.is_finite()));
    assert_eq!(c.matrix[(0, 1)], c.matrix[(1, 0)]);
}
