//! Fuzz bodies for `isocomp`: the synthesis of Verotti et al. 2016 (arbitrary `q`, `k_p`, `c_d`, `c_r`, task wrench,
//! offset, tool point, thresholds; from a chain and from a raw Jacobian), the classification, the compliance
//! mapping, and the spatial impedance law of Fasse & Broenink 1997.
//!
//! Each body asserts: no panic, and every `Ok` result is finite. Included with `#[path]` by
//! `fuzz/fuzz_targets/*.rs` and `crates/isocomp/tests/robustness_*.rs`.

use crate::bytes::{all_finite, Bytes};
use isocomp::classify::{classify, ClassifyParams};
use isocomp::impedance::{
    centre_of_compliance, ControlInput, DampingLaw, ImpedanceController, MovingFrame,
    SpatialCompliance, SpatialDamping,
};
use isocomp::mapping::{cartesian_compliance, stiffness_blocks, ComplianceBlocks, JointStiffness};
use isocomp::synthesis::{
    synthesize, synthesize_from_jacobian, Arrangement, IsotropyKind, Synthesis, SynthesisParams,
    Target,
};
use screw_core::nalgebra::{
    DMatrix, Isometry3, Matrix6, Matrix6xX, Point3, Rotation3, Translation3, UnitQuaternion,
    Vector3,
};
use screw_core::{Compliance, SerialChain, Stiffness, Twist, Wrench};

/// The PUMA-like arm of Verotti et al. 2016 §11 (Table 2).
pub fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    // Invariant: finite DH rows of equal length always build.
    SerialChain::from_dh(&d, &a, &alpha).expect("PUMA DH table is valid")
}

/// The Verotti et al. 2016 §11 passive joint stiffnesses.
pub const PUMA_KP: [f64; 6] = [550.0, 470.0, 630.0, 770.0, 660.0, 530.0];

fn check_synthesis(s: &Synthesis, classify: &ClassifyParams) {
    let mats: [(&str, &[f64]); 4] = [
        ("j", s.j.as_slice()),
        ("K_p", s.k_p.matrix.as_slice()),
        ("K_c", s.k_c.matrix.as_slice()),
        ("k_c", s.kc_joint.as_slice()),
    ];
    for (what, m) in mats {
        assert!(all_finite(m), "Ok synthesis has a non-finite {what}: {m:?}");
    }
    assert!(all_finite(s.c_p.matrix.iter()));
    assert!(all_finite(s.target.stiffness.matrix.iter()));
    assert!(all_finite(s.target.compliance.matrix.iter()));
    assert!(!s.cond.is_nan());
    if let Some(c) = &s.c_c {
        assert!(all_finite(c.matrix.iter()), "C_c");
    }
    // The realisation and the report are computed on demand: a typed error or finite values.
    if let Ok(r) = s.realise() {
        for (what, m) in [
            ("K", r.k.matrix.as_slice()),
            ("C", r.c.matrix.as_slice()),
            ("total", r.total_joint.as_slice()),
        ] {
            assert!(
                all_finite(m),
                "Ok realisation has a non-finite {what}: {m:?}"
            );
        }
        if let Some(c) = &r.cc_joint {
            assert!(all_finite(c.iter()), "c_c joint");
        }
    }
    let Ok(r) = s.report(classify) else {
        return;
    };
    // `+inf` only when the caller set `max_cond = inf` (never refuse) for a rank-deficient J: documented.
    assert!(
        !r.jacobian_cond.is_nan() && r.jacobian_cond >= 1.0 - 1e-9,
        "{}",
        r.jacobian_cond
    );
    assert!(!r.target_residual.is_nan(), "target residual is NaN");
    assert!(!r.min_joint_eigenvalue.is_nan(), "eigenvalue is NaN");
    assert!(r.joint_sym_eigenvalues.iter().all(|v| !v.is_nan()));
    for c in &r.checks {
        assert!(c.angle_deg.is_none_or(|a| !a.is_nan()), "{c:?}");
        assert!(c.distance.is_none_or(|a| !a.is_nan()), "{c:?}");
    }
}

fn target(b: &mut Bytes<'_>) -> Target {
    let (c_d, c_r) = if b.flag() {
        (2.0e-3, 1.7e-3)
    } else {
        (b.f64(), b.f64())
    };
    let wrench = Wrench::new(
        Vector3::from(b.f64s::<3>()),
        Vector3::from(b.f64s::<3>()),
        Point3::from(b.f64s::<3>()),
    );
    let t = match b.index(4) {
        0 => Target::local(c_d, c_r),
        1 => Target::screw(c_d, c_r, wrench, Vector3::from(b.f64s::<3>())),
        2 => Target::screw_a(c_d, c_r, wrench),
        _ => Target::screw_b(c_d, c_r, wrench),
    };
    let t = if b.flag() {
        t.with_tool_point(Point3::from(b.f64s::<3>()))
    } else {
        t
    };
    // Sometimes the kind disagrees with the wrench field (a screw kind without a wrench).
    if b.byte() == 255 {
        Target { wrench: None, ..t }
    } else {
        t
    }
}

/// The synthesis thresholds and the report's classification tolerances.
fn params(b: &mut Bytes<'_>) -> (SynthesisParams, ClassifyParams) {
    let mut p = SynthesisParams::default();
    let mut classify = ClassifyParams::default();
    if b.flag() {
        p.max_cond = b.f64();
        p.max_cc_cond = b.f64();
        p.pitch_tol = b.f64();
        p.offset_tol = b.f64();
        p.point_tol = b.f64();
        p.project_offset = b.flag();
    }
    if b.flag() {
        classify = ClassifyParams {
            angle_tol_deg: b.f64(),
            distance_tol: b.f64(),
            zero_tol: b.f64(),
        };
    }
    (p, classify)
}

fn joint_stiffness(b: &mut Bytes<'_>, n: usize) -> Option<JointStiffness> {
    match b.index(3) {
        0 => JointStiffness::diagonal(&PUMA_KP[..n.min(6)]).ok(),
        1 => JointStiffness::diagonal(&b.f64_vec(n)).ok(),
        _ => JointStiffness::full(DMatrix::from_row_slice(n, n, &b.f64_vec(n * n))).ok(),
    }
}

/// The synthesis on the PUMA (or a 7-joint variant) at arbitrary postures, stiffnesses, targets and thresholds.
pub fn synthesis(data: &[u8]) {
    let mut b = Bytes::new(data);
    let arm = puma();
    let arm = if b.flag() {
        arm
    } else {
        // Invariant: a finite tool offset on a valid chain.
        arm.try_with_tool(Isometry3::translation(0.0, 0.0, 0.1))
            .expect("finite tool")
    };
    let q: Vec<f64> = if b.flag() {
        // Near the §11 posture: the numerics past every input check.
        [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0]
            .iter()
            .map(|d| d.to_radians() + 0.3 * b.f64().clamp(-1.0, 1.0))
            .collect()
    } else {
        let extra = usize::from(b.byte() == 255); // sometimes one joint too many
        b.f64_vec(6 + extra)
    };
    let Some(kp) = joint_stiffness(&mut b, 6) else {
        return;
    };
    let t = target(&mut b);
    let (p, classify) = params(&mut b);
    let arrangement = if b.flag() {
        Arrangement::Parallel
    } else {
        Arrangement::Serial
    };
    match synthesize(&arm, &q, &kp, &t, arrangement, &p) {
        Ok(s) => check_synthesis(&s, &classify),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

/// The synthesis from an arbitrary 6×n Jacobian (n = 5..8) and reference point.
pub fn synthesis_from_jacobian(data: &[u8]) {
    let mut b = Bytes::new(data);
    let n = 5 + b.index(4);
    let j = Matrix6xX::from_iterator(n, b.f64_vec(6 * n));
    let point = Point3::from(b.f64s::<3>());
    let Some(kp) = joint_stiffness(&mut b, n) else {
        return;
    };
    let t = target(&mut b);
    let (p, classify) = params(&mut b);
    let arrangement = if b.flag() {
        Arrangement::Parallel
    } else {
        Arrangement::Serial
    };
    match synthesize_from_jacobian(j, point, &kp, &t, arrangement, &p) {
        Ok(s) => check_synthesis(&s, &classify),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

/// Classification of arbitrary compliances against arbitrary wrenches; compliance mapping and Schur blocks.
pub fn classify_and_map(data: &[u8]) {
    let mut b = Bytes::new(data);
    let m = Matrix6::from_iterator(b.f64_vec(36));
    let point = Point3::from(b.f64s::<3>());
    let c = Compliance::new(m, point);
    let w = Wrench::new(
        Vector3::from(b.f64s::<3>()),
        Vector3::from(b.f64s::<3>()),
        Point3::from(b.f64s::<3>()),
    );
    let params = if b.flag() {
        ClassifyParams::default()
    } else {
        ClassifyParams {
            angle_tol_deg: b.f64(),
            distance_tol: b.f64(),
            zero_tol: b.f64(),
        }
    };
    if let Ok(v) = classify(&c, &w, &params) {
        assert!(all_finite(v.twist.to_vector().iter()), "{v:?}");
        for x in [
            v.force_displacement_deg,
            v.moment_rotation_deg,
            v.axes_deg,
            v.axes_distance,
            v.wrench_axis_distance,
            v.twist_axis_distance,
            v.wrench_pitch,
            v.twist_pitch,
        ]
        .into_iter()
        .flatten()
        {
            assert!(!x.is_nan(), "{v:?}");
        }
        for kind in IsotropyKind::ALL {
            let _ = v.holds(kind);
        }
    }
    if let Ok(k) = stiffness_blocks(&ComplianceBlocks::of(&m)) {
        assert!(all_finite(k.to_matrix().iter()));
    }
    let n = 1 + b.index(8);
    let j = Matrix6xX::from_iterator(n, b.f64_vec(6 * n));
    if let Some(kp) = joint_stiffness(&mut b, n) {
        if let Ok(c) = cartesian_compliance(&j, &kp, point) {
            assert!(
                all_finite(c.matrix.iter()),
                "C = J k^-1 J^T overflowed silently"
            );
        }
    }
}

fn rotation(b: &mut Bytes<'_>) -> Rotation3<f64> {
    Rotation3::from_scaled_axis(Vector3::from(b.f64s::<3>()))
}

fn pose(b: &mut Bytes<'_>) -> Isometry3<f64> {
    if b.flag() {
        Isometry3::from_parts(
            Translation3::from(Vector3::from(b.f64s::<3>())),
            UnitQuaternion::from_scaled_axis(Vector3::from(b.f64s::<3>())),
        )
    } else {
        // Arbitrary quaternion components, not normalised: what a careless caller might build.
        Isometry3::from_parts(
            Translation3::from(Vector3::from(b.f64s::<3>())),
            UnitQuaternion::new_unchecked(screw_core::nalgebra::Quaternion::new(
                b.f64(),
                b.f64(),
                b.f64(),
                b.f64(),
            )),
        )
    }
}

/// The spatial impedance law (Fasse & Broenink 1997): compliance and damping families, wrenches, potential, centre of
/// compliance, and one control tick of the controller on the PUMA.
pub fn impedance(data: &[u8]) {
    let mut b = Bytes::new(data);
    let compliance = SpatialCompliance::new(
        rotation(&mut b),
        Vector3::from(b.f64s::<3>()),
        Vector3::from(b.f64s::<3>()),
    );
    let (h_r, h_v) = (pose(&mut b), pose(&mut b));
    if let Ok(c) = &compliance {
        if let Ok(u) = c.potential(&h_r, &h_v) {
            assert!(u.is_finite(), "potential {u}");
        }
        for w in [c.body_wrench(&h_r, &h_v), c.wrench(&h_r, &h_v)]
            .into_iter()
            .flatten()
        {
            assert!(all_finite(w.to_vector().iter()), "{w:?}");
        }
    }
    let damping = SpatialDamping::new(
        rotation(&mut b),
        Vector3::from(b.f64s::<3>()),
        Vector3::from(b.f64s::<3>()),
    );
    let vel = |b: &mut Bytes<'_>| {
        Twist::new(
            Vector3::from(b.f64s::<3>()),
            Vector3::from(b.f64s::<3>()),
            Point3::origin(),
        )
    };
    let r = MovingFrame::new(h_r, vel(&mut b));
    let v = MovingFrame::new(h_v, vel(&mut b));
    if let Ok(d) = &damping {
        for w in [
            d.body_wrench(&r, &v),
            d.wrench(&r, &v),
            d.body_wrench_inertial(&r),
        ]
        .into_iter()
        .flatten()
        {
            assert!(all_finite(w.to_vector().iter()), "{w:?}");
        }
        if let Ok(p) = d.power(&r, &v) {
            assert!(p.is_finite());
        }
    }
    let k = Stiffness::new(
        Matrix6::from_iterator(b.f64_vec(36)),
        Point3::from(b.f64s::<3>()),
    );
    if let Ok(cc) = centre_of_compliance(&k) {
        assert!(all_finite(cc.point.coords.iter()), "{cc:?}");
        assert!(all_finite(
            cc.translational_compliances
                .iter()
                .chain(cc.rotational_compliances.iter())
        ));
    }
    // One control tick.
    let Ok(c) = compliance else { return };
    let law = match (b.index(4), damping) {
        (1, Ok(d)) => DampingLaw::Spatial(d),
        (2, Ok(d)) => DampingLaw::Inertial(d),
        (3, _) => DampingLaw::Joint(DMatrix::from_row_slice(6, 6, &b.f64_vec(36))),
        _ => DampingLaw::None,
    };
    let Ok(ctl) = ImpedanceController::new(puma(), c, law, b.f64()) else {
        return;
    };
    let q = b.f64_vec(6);
    let qdot = b.f64_vec(6);
    let gravity = b.f64_vec(6);
    let input = ControlInput {
        q: &q,
        qdot: &qdot,
        virtual_frame: v,
        sensed_wrench: Wrench::new(
            Vector3::from(b.f64s::<3>()),
            Vector3::from(b.f64s::<3>()),
            Point3::from(b.f64s::<3>()),
        ),
        gravity_compensation: b.flag().then_some(gravity.as_slice()),
        friction_compensation: None,
    };
    if let Ok(tau) = ctl.torque(&input) {
        assert!(all_finite(tau.iter()), "Ok torque is not finite: {tau}");
    }
}

/// The validated-once synthesizer on a 6-joint arm (the fixed-size kernels): `Synthesizer::new`, `synthesize`
/// and `synthesize_batch_into` with arbitrary postures, stiffnesses, targets, thresholds and buffer sizes. `Ok`
/// results are finite; a refused posture of a batch is `ok = false`, a refusal and NaN-masked outputs
/// (documented).
pub fn fast_synthesis(data: &[u8]) {
    use isocomp::synthesis::{BatchOutputs, BatchStatus, Synthesizer};
    let mut b = Bytes::new(data);
    let Some(kp) = joint_stiffness(&mut b, 6) else {
        return;
    };
    let t = target(&mut b);
    let (p, _) = params(&mut b);
    let arrangement = if b.flag() {
        Arrangement::Parallel
    } else {
        Arrangement::Serial
    };
    let fast = match Synthesizer::new(&puma(), &kp, &t, arrangement, &p) {
        Ok(f) => f,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    let near = b.flag();
    let posture = |b: &mut Bytes<'_>| -> Vec<f64> {
        if near {
            [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0]
                .iter()
                .map(|d| d.to_radians() + 0.3 * b.f64().clamp(-1.0, 1.0))
                .collect()
        } else {
            b.f64_vec(6)
        }
    };
    let q = posture(&mut b);
    if let Ok(s) = fast.synthesize(&q) {
        for m in [
            s.j.as_slice(),
            s.c_p.matrix.as_slice(),
            s.k_p.matrix.as_slice(),
            s.k_c.matrix.as_slice(),
            s.kc_joint.as_slice(),
        ] {
            assert!(
                all_finite(m.iter()),
                "Ok fast synthesis is not finite: {s:?}"
            );
        }
        if let Some(c) = &s.c_c {
            assert!(all_finite(c.matrix.iter()));
        }
        assert!(!s.jacobian_cond().is_nan());
    }
    let count = b.index(4);
    let mut qs = Vec::new();
    for _ in 0..count {
        qs.extend(posture(&mut b));
    }
    if b.byte() == 255 {
        qs.push(0.0); // not a multiple of 6
    }
    let len = |b: &mut Bytes<'_>| {
        if b.byte() == 255 {
            36 * count + 1
        } else {
            36 * count
        }
    };
    let (mut kc, mut kcart) = (vec![0.0; len(&mut b)], vec![0.0; len(&mut b)]);
    let status_len = if b.byte() == 255 { count + 1 } else { count };
    let (mut ok, mut cond) = (vec![false; status_len], vec![0.0; status_len]);
    let out = BatchOutputs {
        kc_joint: &mut kc,
        k_c: &mut kcart,
        ..BatchOutputs::default()
    };
    let status = BatchStatus {
        ok: &mut ok,
        cond: &mut cond,
    };
    if let Ok(refusals) = fast.synthesize_batch_into(&qs, out, status) {
        assert_eq!(refusals.len(), ok.iter().filter(|o| !**o).count());
        for (i, st) in ok.iter().enumerate() {
            if *st {
                assert!(
                    all_finite(kc[36 * i..36 * i + 36].iter()),
                    "posture {i}: {:?}",
                    &kc[36 * i..36 * i + 36]
                );
                assert!(all_finite(kcart[36 * i..36 * i + 36].iter()));
            }
        }
        // The reproducible batch (portable packs) is the single call bit for bit, refusals included.
        let (mut ok2, mut cond2) = (vec![false; ok.len()], vec![0.0; ok.len()]);
        let mut kc2 = vec![0.0; kc.len()];
        let out = BatchOutputs {
            kc_joint: &mut kc2,
            ..BatchOutputs::default()
        };
        let status = BatchStatus {
            ok: &mut ok2,
            cond: &mut cond2,
        };
        if let Ok(refusals2) = fast.synthesize_batch_into_reproducible(&qs, out, status) {
            let mut status2: Vec<Result<f64, isocomp::IsotropyError>> =
                cond2.iter().map(|c| Ok(*c)).collect();
            for (i, e) in refusals2 {
                assert!(!ok2[i]);
                status2[i] = Err(e);
            }
            for (i, st) in status2.iter().enumerate() {
                let single = fast.synthesize(&qs[6 * i..6 * i + 6]);
                match (st, &single) {
                    (Ok(c), Ok(s)) => {
                        assert_eq!(c.to_bits(), s.cond.to_bits(), "posture {i}");
                        let row: Vec<f64> = s.kc_joint.transpose().iter().copied().collect();
                        assert!(
                            kc2[36 * i..36 * i + 36]
                                .iter()
                                .zip(&row)
                                .all(|(a, b)| a.to_bits() == b.to_bits()),
                            "posture {i}"
                        );
                    }
                    (Err(a), Err(b)) => assert_eq!(a, b, "posture {i}"),
                    _ => panic!("posture {i}: batch {st:?} vs single {single:?}"),
                }
            }
        }
    }
}
