//! The 7-joint engine of the front door (`synthesis::synthesize`, `Synthesizer`, the batch) against the
//! n-joint route (`synthesize_n_joint_route`): every output agrees to rounding on random 7R arms for every kind,
//! both arrangements, diagonal and full `k_p`, with and without a self-motion stiffness
//! (`SynthesisParams::nullspace_stiffness`); refusals are the same; the batch is the single call bit for bit;
//! the example arms meet the figures.

use isocomp::classify::ClassifyParams;
use isocomp::examples;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    synthesize, synthesize_n_joint_route, Arrangement, BatchOutputs, BatchStatus, IsotropyKind,
    NullspaceStiffness, Synthesis, SynthesisParams, Synthesizer, Target,
};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, Matrix6, Point3, Vector3};
use proptest::prelude::*;
use screw_core::strategies::{chain_and_posture_away_from_singularity, unit_vector3};
use screw_core::{SerialChain, Wrench};

fn rel6(a: &Matrix6<f64>, b: &Matrix6<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

fn reld(a: &[f64], b: &[f64]) -> f64 {
    let m = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()))
        / m
}

fn target(kind: IsotropyKind, point: Point3<f64>, u: Vector3<f64>, cd: f64, cr: f64) -> Target {
    let w = Wrench::new(
        u,
        u * 0.05 + Vector3::new(0.01, -0.02, 0.03).cross(&u),
        point,
    );
    match kind {
        IsotropyKind::Local => Target::local(cd, cr),
        IsotropyKind::Screw => Target::screw(cd, cr, w, Vector3::zeros()),
        IsotropyKind::ScrewA => Target::screw_a(cd, cr, w),
        IsotropyKind::ScrewB => Target::screw_b(cd, cr, Wrench::new(u, u * 0.05, point)),
    }
}

fn params_with(kn: Option<f64>) -> SynthesisParams {
    SynthesisParams {
        nullspace_stiffness: kn.map(NullspaceStiffness::Scalar),
        ..Default::default()
    }
}

/// Compare every output of the 7-joint engine (`f`) with the n-joint route (`g`), the realisations and the
/// reported self-motion stiffness included.
fn agree(f: &Synthesis, g: &Synthesis, tol: f64) -> Result<(), TestCaseError> {
    prop_assert!(reld(f.j.as_slice(), g.j.as_slice()) <= 1e-15);
    for (what, a, b) in [
        ("C_p", &f.c_p.matrix, &g.c_p.matrix),
        ("K_p", &f.k_p.matrix, &g.k_p.matrix),
        ("K_c", &f.k_c.matrix, &g.k_c.matrix),
    ] {
        prop_assert!(rel6(a, b) <= tol, "{what}: {}", rel6(a, b));
    }
    prop_assert!(
        reld(f.kc_joint.as_slice(), g.kc_joint.as_slice()) <= tol,
        "k_c: {}",
        reld(f.kc_joint.as_slice(), g.kc_joint.as_slice())
    );
    prop_assert_eq!(f.c_c.is_some(), g.c_c.is_some());
    prop_assert_eq!(&f.nullspace_stiffness, &g.nullspace_stiffness);
    let (rf, rg) = (f.realise().unwrap(), g.realise().unwrap());
    if let (Some(a), Some(b)) = (&rf.cc_joint, &rg.cc_joint) {
        prop_assert!(reld(a.as_slice(), b.as_slice()) <= tol, "c_c,joint");
    }
    prop_assert!(
        reld(rf.total_joint.as_slice(), rg.total_joint.as_slice()) <= tol,
        "k total"
    );
    let cp = ClassifyParams::default();
    let smf = f.report(&cp).unwrap().self_motion_stiffness.unwrap()[(0, 0)];
    let smg = g.report(&cp).unwrap().self_motion_stiffness.unwrap()[(0, 0)];
    prop_assert!((smf - smg).abs() <= tol * smg.abs(), "{smf} vs {smg}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn fast7_agrees_with_the_general_path(
        (arm, q) in chain_and_posture_away_from_singularity(7, 100.0),
        kp in prop::collection::vec(50.0..2000.0f64, 7),
        (ld, lr) in (-3.7..-1.7f64, -3.7..-1.7f64),
        u in unit_vector3(),
        kind in prop::sample::select(IsotropyKind::ALL.to_vec()),
        arrangement in prop::sample::select(vec![Arrangement::Parallel, Arrangement::Serial]),
        full in any::<bool>(),
        kn in prop::option::of(1.0..5.0f64),
    ) {
        let (cd, cr) = (10f64.powf(ld), 10f64.powf(lr));
        let kp = if full {
            let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(kp.clone()));
            let off = DMatrix::from_fn(7, 7, |r, c| if r == c { 0.0 } else { 5.0 });
            JointStiffness::full(d + off).unwrap()
        } else {
            JointStiffness::diagonal(&kp).unwrap()
        };
        let point = Point3::from(arm.base_from_tip(&q).unwrap().translation.vector);
        let t = target(kind, point, u, cd, cr);
        let p = params_with(kn.map(|l| 10f64.powf(l)));
        let f = synthesize(&arm, &q, &kp, &t, arrangement, &p);
        let g = synthesize_n_joint_route(&arm, &q, &kp, &t, arrangement, &p);
        match (f, g) {
            (Ok(f), Ok(g)) => {
                // Rounding of the general path's own products, which grows with cond(C_p) (and with the
                // conditioning of the total joint stiffness when a self-motion stiffness is requested).
                let tol = 1e-9 * g.jacobian_cond().powi(2).max(1.0);
                agree(&f, &g, tol)?;
            }
            (Err(IsotropyError::Singular { .. }), Err(IsotropyError::Singular { .. })) => {}
            (f, g) => prop_assert!(false, "fast {:?} vs general {:?}", f.err(), g.err()),
        }
    }

    /// The batch writes what the single call returns, bit for bit, and NaN where it refuses.
    #[test]
    fn fast7_batch_is_the_single_call(
        (arm, q) in chain_and_posture_away_from_singularity(7, 100.0),
        arrangement in prop::sample::select(vec![Arrangement::Parallel, Arrangement::Serial]),
        count in 1usize..600,
    ) {
        let kp = JointStiffness::diagonal(&[300.0, 400.0, 500.0, 600.0, 200.0, 300.0, 250.0]).unwrap();
        let fast = Synthesizer::new(&arm, &kp, &Target::local(2e-3, 5e-3), arrangement,
            &params_with(Some(77.0))).unwrap();
        let mut qs: Vec<f64> = (0..count).flat_map(|i| q.iter().map(move |x| x + 1e-3 * i as f64)).collect();
        qs[..7].copy_from_slice(&[0.0; 7]); // zero posture of the strategy's arms: possibly singular
        let (mut j, mut kc) = (vec![0.0; 42 * count], vec![0.0; 49 * count]);
        let (mut cp, mut kpo, mut kco) = (vec![0.0; 36 * count], vec![0.0; 36 * count], vec![0.0; 36 * count]);
        let (mut ok, mut cond) = (vec![false; count], vec![0.0; count]);
        let refusals = fast.synthesize_batch_into(&qs, BatchOutputs {
            jacobian: &mut j, c_p: &mut cp, k_p: &mut kpo, k_c: &mut kco, kc_joint: &mut kc,
        }, BatchStatus { ok: &mut ok, cond: &mut cond }).unwrap();
        let rows = |m: &DMatrix<f64>| m.transpose().as_slice().to_vec();
        for i in 0..count {
            match fast.synthesize(&qs[7 * i..7 * i + 7]) {
                Ok(s) => {
                    prop_assert!(ok[i]);
                    prop_assert_eq!(cond[i], s.cond);
                    prop_assert_eq!(j[42 * i..42 * i + 42].to_vec(), s.j.transpose().as_slice().to_vec());
                    prop_assert_eq!(cp[36 * i..36 * i + 36].to_vec(), s.c_p.matrix.transpose().as_slice().to_vec());
                    prop_assert_eq!(kpo[36 * i..36 * i + 36].to_vec(), s.k_p.matrix.transpose().as_slice().to_vec());
                    prop_assert_eq!(kco[36 * i..36 * i + 36].to_vec(), s.k_c.matrix.transpose().as_slice().to_vec());
                    prop_assert_eq!(kc[49 * i..49 * i + 49].to_vec(), rows(&s.kc_joint));
                }
                Err(e) => {
                    prop_assert!(!ok[i]);
                    prop_assert!(refusals.iter().any(|(k, r)| *k == i && *r == e));
                    prop_assert!(kc[49 * i..49 * i + 49].iter().all(|x| x.is_nan()));
                    prop_assert!(j[42 * i].is_nan());
                }
            }
        }
    }
}

/// The example arms through the front door: `C` realised from joint space vs the target ≤ 1e-12 relative, the
/// reported self-motion stiffness vs the request ≤ 1e-9, both arrangements.
#[test]
fn example_arms_on_the_fast_path() {
    for ex in [examples::panda(), examples::xarm7()] {
        let kp = JointStiffness::diagonal(&ex.kp).unwrap();
        for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
            for kn in [None, Some(2e3), Some(2e4)] {
                let f = Synthesizer::new(
                    &ex.arm,
                    &kp,
                    &Target::local(ex.cd, ex.cr),
                    arrangement,
                    &params_with(kn),
                )
                .unwrap();
                let s = f.synthesize(&ex.q).unwrap();
                let c = s.realise().unwrap().c.matrix;
                let want = Matrix6::from_diagonal(&nalgebra::Vector6::new(
                    ex.cd, ex.cd, ex.cd, ex.cr, ex.cr, ex.cr,
                ));
                let err = (c - want).norm() / want.norm();
                assert!(err <= 1e-12, "{} {arrangement:?} {kn:?}: {err}", ex.name);
                let report = s.report(&ClassifyParams::default()).unwrap();
                let got = report.self_motion_stiffness.unwrap()[(0, 0)];
                if let Some(kn) = kn {
                    assert!((got - kn).abs() <= 1e-9 * kn, "{got} vs {kn}");
                }
            }
        }
    }
}

#[test]
fn fast7_refusals_are_typed() {
    let ex = examples::panda();
    let kp = JointStiffness::diagonal(&ex.kp).unwrap();
    let p = SynthesisParams::default();
    let t = Target::local(ex.cd, ex.cr);
    let f = Synthesizer::new(&ex.arm, &kp, &t, Arrangement::Parallel, &p).unwrap();
    assert!(matches!(
        f.synthesize(&[0.0; 7]),
        Err(IsotropyError::SingularPosture { .. })
    ));
    assert!(matches!(
        f.synthesize(&[0.0; 6]),
        Err(IsotropyError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        f.synthesize(&[f64::NAN; 7]),
        Err(IsotropyError::NonFinite { .. })
    ));
    let kp6 = JointStiffness::diagonal(&[1e4; 6]).unwrap();
    assert!(matches!(
        Synthesizer::new(&ex.arm, &kp6, &t, Arrangement::Parallel, &p),
        Err(IsotropyError::DimensionMismatch {
            expected: 7,
            found: 6,
            ..
        })
    ));
    assert!(matches!(
        Synthesizer::new(
            &ex.arm,
            &kp,
            &t,
            Arrangement::Serial,
            &params_with(Some(-1.0))
        ),
        Err(IsotropyError::NonPositive { .. })
    ));
    assert!(matches!(
        Synthesizer::new(
            &ex.arm,
            &kp,
            &Target::local(-1.0, 1.0),
            Arrangement::Serial,
            &p
        ),
        Err(IsotropyError::NonPositive { .. })
    ));
    // A self-motion stiffness for a 6-joint arm: it has no self-motion.
    let puma = examples::puma_verotti2016();
    let kpp = JointStiffness::diagonal(&puma.kp).unwrap();
    assert!(matches!(
        Synthesizer::new(
            &puma.arm,
            &kpp,
            &t,
            Arrangement::Parallel,
            &params_with(Some(1e3))
        ),
        Err(IsotropyError::DimensionMismatch { expected: 0, .. })
    ));
    let arm8: SerialChain = SerialChain::from_dh(&[0.1; 8], &[0.1; 8], &[0.5; 8]).unwrap();
    assert!(matches!(
        Synthesizer::new(&arm8, &kp, &t, Arrangement::Parallel, &p),
        Err(IsotropyError::DimensionMismatch {
            expected: 8,
            found: 7,
            ..
        })
    ));
}
