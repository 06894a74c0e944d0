//! Every refusal of the synthesis is triggered here and is a typed error, never a panic or NaN.

use isocomp::classify::ClassifyParams;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    synthesize, synthesize_batch, synthesize_from_jacobian, Arrangement, BatchOutputs, BatchStatus,
    IsotropyKind, SynthesisParams, Synthesizer, Target,
};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, DVector, Matrix6xX, Point3, Vector3};
use screw_core::{SerialChain, Wrench};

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

fn tip(q: &[f64]) -> Point3<f64> {
    Point3::from(puma().base_from_tip(q).unwrap().translation.vector)
}

/// A wrench at the PUMA tip at q_e: force along base y through P + (0.05, 0, 0), pitch 0.02 m.
fn task() -> Wrench {
    let p = tip(&qe());
    Wrench::new(
        Vector3::y(),
        Vector3::y() * 0.02,
        p + Vector3::new(0.05, 0.0, 0.0),
    )
}

fn run(target: &Target, arrangement: Arrangement) -> Result<(), IsotropyError> {
    synthesize(
        &puma(),
        &qe(),
        &kp(),
        target,
        arrangement,
        &SynthesisParams::default(),
    )
    .map(|_| ())
}

#[test]
fn singular_posture() {
    // q = 0: joints 4 and 6 aligned (wrist singularity), rank(J) = 5.
    let e = synthesize(
        &puma(),
        &[0.0; 6],
        &kp(),
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, IsotropyError::SingularPosture { cond, .. } if cond > 1e4),
        "{e:?}"
    );
}

#[test]
fn near_singular_posture_with_configurable_threshold() {
    // cond(J) at q_e is about 15: a threshold of 10 refuses it, the default accepts it.
    let strict = SynthesisParams {
        max_cond: 10.0,
        ..Default::default()
    };
    let e = synthesize(
        &puma(),
        &qe(),
        &kp(),
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &strict,
    )
    .unwrap_err();
    assert!(
        matches!(e, IsotropyError::SingularPosture { cond, max_cond } if cond > 14.0 && cond < 16.0 && max_cond == 10.0)
    );
    assert!(run(&Target::local(2e-3, 1.7e-3), Arrangement::Parallel).is_ok());
    // Near the wrist singularity: q5 = 1e-6 rad gives cond(J) ≈ 1e6.
    let mut q = qe();
    q[4] = 1e-6;
    let e = synthesize(
        &puma(),
        &q,
        &kp(),
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(e, IsotropyError::SingularPosture { .. }), "{e:?}");
    let bad = SynthesisParams {
        max_cond: -1.0,
        ..Default::default()
    };
    let e = synthesize(
        &puma(),
        &qe(),
        &kp(),
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &bad,
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::NonPositive {
            what: "max_cond",
            ..
        }
    ));
}

#[test]
fn non_positive_or_non_finite_stiffness() {
    assert!(matches!(
        JointStiffness::diagonal(&[550.0, 0.0, 630.0, 770.0, 660.0, 530.0]),
        Err(IsotropyError::NonPositive { value, .. }) if value == 0.0
    ));
    // Built without the validating constructor: synthesize validates it anyway.
    let raw = JointStiffness::Diagonal(DVector::from_column_slice(&[
        550.0, -1.0, 630.0, 770.0, 660.0, 530.0,
    ]));
    let e = synthesize(
        &puma(),
        &qe(),
        &raw,
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(e, IsotropyError::NonPositive { value, .. } if value == -1.0));
    let nan = JointStiffness::Diagonal(DVector::from_column_slice(&[
        550.0,
        f64::NAN,
        630.0,
        770.0,
        660.0,
        530.0,
    ]));
    let e = synthesize(
        &puma(),
        &qe(),
        &nan,
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(e, IsotropyError::NonFinite { .. }));
    let mut indefinite = DMatrix::<f64>::identity(6, 6) * 100.0;
    indefinite[(0, 1)] = 200.0;
    indefinite[(1, 0)] = 200.0;
    let full = JointStiffness::Full(indefinite);
    let e = synthesize(
        &puma(),
        &qe(),
        &full,
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(e, IsotropyError::NotPositiveDefinite { .. }));
}

#[test]
fn non_positive_or_non_finite_target() {
    for (cd, cr, what) in [(0.0, 1e-3, "c_d"), (-1e-3, 1e-3, "c_d"), (1e-3, 0.0, "c_r")] {
        let e = run(&Target::local(cd, cr), Arrangement::Parallel).unwrap_err();
        assert!(
            matches!(e, IsotropyError::NonPositive { what: w, .. } if w == what),
            "{e:?}"
        );
    }
    let e = run(&Target::local(f64::INFINITY, 1e-3), Arrangement::Parallel).unwrap_err();
    assert!(matches!(e, IsotropyError::NonFinite { what: "c_d" }));
    let e = run(&Target::local(1e-3, f64::NAN), Arrangement::Serial).unwrap_err();
    assert!(matches!(e, IsotropyError::NonFinite { what: "c_r" }));
    let bad_tool = Target::local(1e-3, 1e-3).with_tool_point(Point3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(
        run(&bad_tool, Arrangement::Parallel),
        Err(IsotropyError::NonFinite { .. })
    ));
    let mut w = task();
    w.angular.x = f64::NAN;
    let e = run(&Target::screw_a(2e-3, 1.7e-3, w), Arrangement::Parallel).unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::NonFinite {
            what: "task wrench"
        }
    ));
}

#[test]
fn screw_kinds_need_a_proper_task_wrench() {
    let p = tip(&qe());
    for kind in [
        IsotropyKind::Screw,
        IsotropyKind::ScrewA,
        IsotropyKind::ScrewB,
    ] {
        let mut t = Target::screw_a(2e-3, 1.7e-3, task());
        t.kind = kind;
        t.wrench = None;
        assert_eq!(
            run(&t, Arrangement::Parallel),
            Err(IsotropyError::MissingTaskWrench { kind })
        );
        t.wrench = Some(Wrench::zero(p));
        assert_eq!(
            run(&t, Arrangement::Parallel),
            Err(IsotropyError::ZeroWrench)
        );
        t.wrench = Some(Wrench::new(Vector3::zeros(), Vector3::z(), p));
        assert_eq!(run(&t, Arrangement::Serial), Err(IsotropyError::PureCouple));
        // λ = 0: a pure force through P (no moment about its own axis).
        t.wrench = Some(Wrench::new(Vector3::x(), Vector3::zeros(), p));
        assert!(
            matches!(run(&t, Arrangement::Parallel), Err(IsotropyError::ZeroPitch { pitch, .. }) if pitch == 0.0)
        );
        // λ = 0 with an offset axis: the moment about P is perpendicular to f.
        t.wrench = Some(Wrench::new(
            Vector3::x(),
            Vector3::zeros(),
            p + Vector3::new(0.0, 0.3, 0.0),
        ));
        assert!(matches!(
            run(&t, Arrangement::Parallel),
            Err(IsotropyError::ZeroPitch { .. })
        ));
    }
    // The local kind ignores the wrench.
    let mut local = Target::local(2e-3, 1.7e-3);
    local.wrench = Some(Wrench::zero(p));
    assert!(run(&local, Arrangement::Parallel).is_ok());
}

#[test]
fn twist_axis_offset_must_be_perpendicular_or_projected() {
    // Task force along y: r with a y component is refused by default…
    let r = Vector3::new(0.0, 0.1, 0.2);
    let t = Target::screw(2e-3, 1.7e-3, task(), r);
    let e = run(&t, Arrangement::Parallel).unwrap_err();
    assert!(
        matches!(e, IsotropyError::OffsetNotPerpendicular { along } if (along - 0.1).abs() < 1e-12),
        "{e:?}"
    );
    // …and projected on request: the same twist axis line, offset (0, 0, 0.2).
    let params = SynthesisParams {
        project_offset: true,
        ..Default::default()
    };
    let s = synthesize(&puma(), &qe(), &kp(), &t, Arrangement::Parallel, &params).unwrap();
    let used = s.target.twist_axis_offset.unwrap();
    assert!((used - Vector3::new(0.0, 0.0, 0.2)).norm() < 1e-12);
    assert!(
        s.report(&ClassifyParams::default())
            .unwrap()
            .all_checks_hold,
        "{}",
        s.report(&ClassifyParams::default()).unwrap()
    );
    let check = &s.report(&ClassifyParams::default()).unwrap().checks[0];
    assert_eq!(check.label, "task");
    assert!((check.classification.twist_axis_distance.unwrap() - 0.2).abs() < 1e-6);
    // Perpendicular offsets are accepted as given.
    assert!(run(
        &Target::screw(2e-3, 1.7e-3, task(), Vector3::new(0.0, 0.0, 0.2)),
        Arrangement::Serial
    )
    .is_ok());
}

#[test]
fn screw_b_needs_the_wrench_axis_through_the_tool_point() {
    let e = run(
        &Target::screw_b(2e-3, 1.7e-3, task()),
        Arrangement::Parallel,
    )
    .unwrap_err();
    assert!(
        matches!(e, IsotropyError::AxisNotThroughPoint { distance } if (distance - 0.05).abs() < 1e-12)
    );
    let through = Wrench::new(Vector3::y(), Vector3::y() * 0.02, tip(&qe()));
    assert!(run(
        &Target::screw_b(2e-3, 1.7e-3, through),
        Arrangement::Parallel
    )
    .is_ok());
}

#[test]
fn singular_control_compliance_in_the_serial_arrangement() {
    // J = I, k_p = 100 I: C_p = 0.01 I. A target with c_d = 0.01 leaves C_c with a zero translational block.
    let j = Matrix6xX::<f64>::identity(6);
    let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    let e = synthesize_from_jacobian(
        j.clone(),
        Point3::origin(),
        &kp,
        &Target::local(0.01, 0.02),
        Arrangement::Serial,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, IsotropyError::Singular { what, .. } if what.starts_with("C_c")),
        "{e:?}"
    );
    // The parallel arrangement of the same target is fine: K_c has a zero block (C_c is the serial one's only).
    let s = synthesize_from_jacobian(
        j,
        Point3::origin(),
        &kp,
        &Target::local(0.01, 0.02),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap();
    assert!(s.c_c.is_none());
    assert!(
        s.report(&ClassifyParams::default())
            .unwrap()
            .all_checks_hold
    );
}

#[test]
fn dimension_mismatches_and_too_few_joints() {
    let e = synthesize(
        &puma(),
        &qe()[..5],
        &kp(),
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            what: "q",
            expected: 6,
            found: 5
        }
    ));
    let kp7 = JointStiffness::diagonal(&[500.0; 7]).unwrap();
    let e = synthesize(
        &puma(),
        &qe(),
        &kp7,
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            expected: 6,
            found: 7,
            ..
        }
    ));
    let mut q = qe();
    q[2] = f64::NAN;
    let e = synthesize(
        &puma(),
        &q,
        &kp(),
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(e, IsotropyError::NonFinite { what: "q" }));
    let five = SerialChain::from_dh(&[0.1; 5], &[0.2; 5], &[0.5; 5]).unwrap();
    let kp5 = JointStiffness::diagonal(&[500.0; 5]).unwrap();
    let e = synthesize(
        &five,
        &[0.1; 5],
        &kp5,
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert_eq!(e, IsotropyError::TooFewJoints { n: 5 });
    let e = synthesize_batch(
        &five,
        &[0.1; 10],
        &kp5,
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert_eq!(e, IsotropyError::TooFewJoints { n: 5 });
}

#[test]
fn batch_reports_per_posture_and_checks_its_shape() {
    let params = SynthesisParams::default();
    let target = Target::local(2e-3, 1.7e-3);
    let e = synthesize_batch(
        &puma(),
        &[0.0; 13],
        &kp(),
        &target,
        Arrangement::Parallel,
        &params,
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            found: 13,
            expected: 18,
            ..
        }
    ));
    let mut qs = Vec::new();
    for i in 0..8 {
        let mut q = qe();
        q[0] += 0.1 * i as f64;
        qs.extend_from_slice(&q);
    }
    qs.extend_from_slice(&[0.0; 6]); // singular
    let out =
        synthesize_batch(&puma(), &qs, &kp(), &target, Arrangement::Parallel, &params).unwrap();
    assert_eq!(
        (out.count, out.dof, out.ok.len(), out.cond.len()),
        (9, 6, 9, 9)
    );
    // The portable lanes give the single path's bits; the widest lanes (fused multiply-adds) its values to
    // rounding.
    let f = Synthesizer::new(&puma(), &kp(), &target, Arrangement::Parallel, &params).unwrap();
    let (mut kc, mut ok, mut cond) = (vec![0.0; 36 * 9], vec![false; 9], vec![0.0; 9]);
    let refusals = f
        .synthesize_batch_into_reproducible(
            &qs,
            BatchOutputs {
                kc_joint: &mut kc,
                ..BatchOutputs::default()
            },
            BatchStatus {
                ok: &mut ok,
                cond: &mut cond,
            },
        )
        .unwrap();
    assert_eq!(refusals.len(), 1);
    for i in 0..8 {
        let single = synthesize(
            &puma(),
            &qs[i * 6..i * 6 + 6],
            &kp(),
            &target,
            Arrangement::Parallel,
            &params,
        )
        .unwrap();
        assert!(out.ok[i] && ok[i]);
        assert_eq!(cond[i], single.cond);
        let rows: Vec<f64> = single.kc_joint.transpose().as_slice().to_vec();
        assert_eq!(&kc[36 * i..36 * i + 36], &rows[..]);
        let scale = single.kc_joint.amax();
        for (a, b) in out.kc_joint[36 * i..36 * i + 36].iter().zip(&rows) {
            assert!((a - b).abs() <= 64.0 * f64::EPSILON * scale, "{a} vs {b}");
        }
        let j: Vec<f64> = single.j.transpose().as_slice().to_vec();
        for (a, b) in out.jacobian[36 * i..36 * i + 36].iter().zip(&j) {
            assert!(
                (a - b).abs() <= 64.0 * f64::EPSILON * single.j.amax(),
                "{a} vs {b}"
            );
        }
    }
    assert!(!out.ok[8] && out.kc_joint[36 * 8].is_nan());
    assert!(matches!(
        out.refusals[..],
        [(8, IsotropyError::SingularPosture { .. })]
    ));
    let empty =
        synthesize_batch(&puma(), &[], &kp(), &target, Arrangement::Parallel, &params).unwrap();
    assert!(empty.count == 0 && empty.ok.is_empty() && empty.refusals.is_empty());
}
