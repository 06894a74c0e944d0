//! The front door's six-joint kernels (`synthesis::synthesize`, `Synthesizer`) against the general n-joint
//! route (`synthesize_n_joint_route`): the PUMA golden values (Verotti et al. 2016 eq. 86–89), agreement on random 6R arms for every kind and both arrangements (diagonal and
//! full `k_p`), identical refusals, batch = single bit for bit, and a typed error for every refusal.

use isocomp::mapping::{cond6, JointStiffness};
use isocomp::synthesis::{
    synthesize_n_joint_route as synthesize, Arrangement, BatchOutputs, BatchStatus, IsotropyKind,
    Refusals, Synthesis, SynthesisParams, Synthesizer, Target,
};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, Isometry3, Matrix6, Matrix6xX, Point3, Vector3};
use proptest::prelude::*;
use screw_core::strategies::{chain_and_posture_away_from_singularity, spd_matrix6, unit_vector3};
use screw_core::{Joint, JointKind, SerialChain, Wrench};

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).unwrap()
}

const KP: [f64; 6] = [550.0, 470.0, 630.0, 770.0, 660.0, 530.0];

fn qe() -> [f64; 6] {
    [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians)
}

fn max_abs(m: &Matrix6<f64>) -> f64 {
    m.amax()
}

/// `max |a − b| / max |b|`.
fn rel(a: &Matrix6<f64>, b: &Matrix6<f64>) -> f64 {
    max_abs(&(a - b)) / max_abs(b)
}

fn dm6(m: &DMatrix<f64>) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| m[(r, c)])
}

fn jm6(m: &Matrix6xX<f64>) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| m[(r, c)])
}

#[test]
fn puma_golden_values_eq_86_to_89() {
    let kp = JointStiffness::diagonal(&KP).unwrap();
    let f = Synthesizer::new(
        &puma(),
        &kp,
        &Target::local(2.0e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap();
    let s = f.synthesize(&qe()).unwrap();
    // Printed digits of Verotti et al. 2016 (as in tests/golden/puma_verotti2016.json), 2 decimals.
    let close = |x: f64, y: f64| (x - y).abs() < 0.005;
    assert!(
        (s.j[(1, 0)] - 0.6050).abs() < 5e-5,
        "J[1,0] = {}",
        s.j[(1, 0)]
    );
    assert!(close(s.k_p.matrix[(0, 0)], 22809.98));
    assert!(close(s.k_p.matrix[(5, 5)], 1007.12));
    assert!(close(s.k_c.matrix[(0, 0)], -22309.98));
    assert!(close(s.k_c.matrix[(3, 3)], -2183.70));
    assert!(close(s.kc_joint[(0, 3)], 524.00));
    assert!(close(s.kc_joint[(3, 3)], -163.36));
    assert!(close(s.kc_joint[(4, 5)], 0.00));
    assert!(close(s.kc_joint[(5, 5)], 78.24));
    let g = synthesize(
        &puma(),
        &qe(),
        &kp,
        &Target::local(2.0e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap();
    // Well-conditioned (cond(J) ≈ 8): the two routes agree to rounding.
    assert!(rel(&s.k_p.matrix, &g.k_p.matrix) < 1e-13);
    assert!(rel(&s.k_c.matrix, &g.k_c.matrix) < 1e-13);
    assert!(rel(&dm6(&s.kc_joint), &dm6(&g.kc_joint)) < 1e-12);
    let cond = s.jacobian_cond();
    assert_eq!(cond, g.jacobian_cond());
    assert!(cond <= s.cond && s.cond <= 6.0 * cond);
}

/// Random task screw targets of every kind at the posture's tool point.
fn target(
    kind: IsotropyKind,
    u: Vector3<f64>,
    lambda: f64,
    r: Vector3<f64>,
    p: Point3<f64>,
) -> Target {
    let (cd, cr) = (2e-3, 1.7e-3);
    let perp = r - u * u.dot(&r);
    // A wrench of pitch λ along u whose axis passes through P + perp (through P for screw-B).
    let axis = if kind == IsotropyKind::ScrewB {
        Vector3::zeros()
    } else {
        perp
    };
    let w = Wrench::new(u, u * lambda + axis.cross(&u), p);
    match kind {
        IsotropyKind::Local => Target::local(cd, cr),
        IsotropyKind::Screw => Target::screw(cd, cr, w, perp * 0.5),
        IsotropyKind::ScrewA => Target::screw_a(cd, cr, w),
        IsotropyKind::ScrewB => Target::screw_b(cd, cr, w),
    }
}

/// Compare the fast and general results. `J` is computed by the same code (bit-identical); `C_p` is the same sum
/// of six rank-1 terms formed differently (scaled by `1/√k_i` instead of `1/k_i`), so it agrees to `O(ε)`. The
/// general `K_p` (Cholesky of `C_p`) carries a rounding error `≲ ε cond(C_p) ‖K_p‖` and its `k_c = Jᵀ K_c J` one
/// of `≲ ‖J‖² ‖ΔK_c‖`; the bounds below are those estimates with a factor 64 for the 6×6 constants.
fn assert_agree(fast: &Synthesis, general: &Synthesis) {
    let eps = f64::EPSILON;
    assert_eq!(fast.j, general.j);
    let tol_cp = 64.0 * eps * max_abs(&general.c_p.matrix);
    assert!(max_abs(&(fast.c_p.matrix - general.c_p.matrix)) <= tol_cp);
    assert_eq!(fast.point, general.point);
    let cond_cp = cond6(&general.c_p.matrix);
    let kp_norm = max_abs(&general.k_p.matrix);
    let tol_k = 64.0 * eps * cond_cp * kp_norm;
    assert!(
        max_abs(&(fast.k_p.matrix - general.k_p.matrix)) <= tol_k,
        "K_p differs by {:e} > {tol_k:e}",
        max_abs(&(fast.k_p.matrix - general.k_p.matrix))
    );
    let kc_norm = max_abs(&general.k_c.matrix);
    let cond_c = match &general.c_c {
        Some(c) => cond6(&c.matrix),
        None => 1.0,
    };
    let tol_kc = 64.0 * eps * (cond_cp * kp_norm + cond_c * kc_norm);
    let d_kc = max_abs(&(fast.k_c.matrix - general.k_c.matrix));
    assert!(d_kc <= tol_kc, "K_c differs by {d_kc:e} > {tol_kc:e}");
    let j_norm2 = fast.j.norm_squared();
    let tol_joint = j_norm2 * tol_kc + 64.0 * eps * max_abs(&dm6(&general.kc_joint));
    let d_joint = max_abs(&(dm6(&fast.kc_joint) - dm6(&general.kc_joint)));
    assert!(
        d_joint <= tol_joint,
        "k_c differs by {d_joint:e} > {tol_joint:e}"
    );
    match (&fast.c_c, &general.c_c) {
        (Some(a), Some(b)) => {
            let tol = tol_cp + 64.0 * eps * max_abs(&b.matrix);
            assert!(max_abs(&(a.matrix - b.matrix)) <= tol)
        }
        (None, _) => {}
        (Some(_), None) => panic!("the fast path has C_c where the general path has none"),
    }
}

fn kind_strategy() -> impl Strategy<Value = IsotropyKind> {
    prop::sample::select(IsotropyKind::ALL.to_vec())
}

fn arrangement_strategy() -> impl Strategy<Value = Arrangement> {
    prop::sample::select(vec![Arrangement::Parallel, Arrangement::Serial])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Every kind, both arrangements, diagonal k_p, random 6R arms with cond(J) < 100: the same result as the
    /// general path (within its rounding), or the same refusal.
    #[test]
    fn fast_agrees_with_general(
        (arm, q) in chain_and_posture_away_from_singularity(6, 100.0),
        kp in prop::collection::vec(50.0..2000.0f64, 6),
        kind in kind_strategy(),
        arrangement in arrangement_strategy(),
        u in unit_vector3(),
        lambda in prop_oneof![0.01..0.5f64, -0.5..-0.01f64],
        r in screw_core::strategies::vector3(0.3),
        tool in screw_core::strategies::vector3(0.1),
    ) {
        let kp = JointStiffness::diagonal(&kp).unwrap();
        let params = SynthesisParams::default();
        let tool = Point3::from(tool);
        let p = arm.base_from_tip(&q).unwrap() * tool;
        let t = target(kind, u, lambda, r, p).with_tool_point(tool);
        let fast = Synthesizer::new(&arm, &kp, &t, arrangement, &params).unwrap();
        let a = fast.synthesize(&q);
        let b = synthesize(&arm, &q, &kp, &t, arrangement, &params);
        match (a, b) {
            (Ok(a), Ok(b)) => assert_agree(&a, &b),
            (Err(a), Err(b)) => prop_assert_eq!(std::mem::discriminant(&a), std::mem::discriminant(&b)),
            (a, b) => prop_assert!(false, "fast {:?} vs general {:?}", a.map(|_| ()), b.map(|_| ())),
        }
    }

    /// A full SPD k_p (scaled to the same range): the same agreement.
    #[test]
    fn fast_agrees_with_general_full_kp(
        (arm, q) in chain_and_posture_away_from_singularity(6, 100.0),
        k in spd_matrix6(),
        arrangement in arrangement_strategy(),
    ) {
        let k = k * (500.0 / k.amax());
        let kp = JointStiffness::full(DMatrix::from_fn(6, 6, |r, c| k[(r, c)])).unwrap();
        let params = SynthesisParams::default();
        let t = Target::local(2e-3, 1.7e-3);
        let fast = Synthesizer::new(&arm, &kp, &t, arrangement, &params).unwrap();
        match (fast.synthesize(&q), synthesize(&arm, &q, &kp, &t, arrangement, &params)) {
            (Ok(a), Ok(b)) => {
                prop_assert_eq!(a.j, b.j);
                let tol = 64.0 * f64::EPSILON * cond6(&b.c_p.matrix);
                prop_assert!(rel(&a.c_p.matrix, &b.c_p.matrix) <= tol);
                prop_assert!(rel(&a.k_p.matrix, &b.k_p.matrix) <= tol);
            }
            (Err(a), Err(b)) => prop_assert_eq!(std::mem::discriminant(&a), std::mem::discriminant(&b)),
            (a, b) => prop_assert!(false, "fast {:?} vs general {:?}", a.map(|_| ()), b.map(|_| ())),
        }
    }

    /// PUMA postures near the wrist singularity (q5 → 0) and a random threshold: the fast path refuses exactly
    /// when the general path does (the Frobenius bound decides only when it is conclusive). Thresholds up to
    /// 1e6: beyond cond(J) ≈ 1e7 the general path also refuses because the Cholesky factorisation of C_p
    /// (condition cond(J)²) breaks down, where the fast path's LU of J does not.
    #[test]
    fn refusals_match_near_the_wrist_singularity(
        q in prop::collection::vec(-3.0..3.0f64, 6),
        log_q5 in -9.0..-0.5f64,
        log_max in 1.0..6.0f64,
    ) {
        let mut q = q;
        q[4] = 10f64.powf(log_q5);
        let params = SynthesisParams { max_cond: 10f64.powf(log_max), ..Default::default() };
        let kp = JointStiffness::diagonal(&KP).unwrap();
        let t = Target::local(2e-3, 1.7e-3);
        let fast = Synthesizer::new(&puma(), &kp, &t, Arrangement::Parallel, &params).unwrap();
        let a = fast.synthesize(&q);
        let b = synthesize(&puma(), &q, &kp, &t, Arrangement::Parallel, &params);
        match (&a, &b) {
            (Ok(_), Ok(_)) => {}
            (Err(IsotropyError::SingularPosture { cond: ca, .. }),
             Err(IsotropyError::SingularPosture { cond: cb, .. })) => prop_assert_eq!(ca, cb),
            _ => prop_assert!(false, "fast {:?} vs general {:?}", a.map(|_| ()), b.map(|_| ())),
        }
    }
}

/// The batch entry points under test: the portable one must be bit-for-bit the single path, the widest
/// (fused multiply-adds where the CPU has them) equal to it within 1e-12 relative. Both with the status as one
/// `Result` per posture, rebuilt from `ok`, `cond` and the refusals (checked consistent with each other).
type BatchFn = fn(
    &Synthesizer,
    &[f64],
    BatchOutputs<'_>,
    &mut [Result<f64, IsotropyError>],
) -> Result<(), IsotropyError>;

type RawBatchFn =
    fn(&Synthesizer, &[f64], BatchOutputs<'_>, BatchStatus<'_>) -> Result<Refusals, IsotropyError>;

fn with_status(
    batch: RawBatchFn,
    f: &Synthesizer,
    qs: &[f64],
    out: BatchOutputs<'_>,
    status: &mut [Result<f64, IsotropyError>],
) -> Result<(), IsotropyError> {
    let n = status.len();
    let (mut ok, mut cond) = (vec![false; n], vec![0.0; n]);
    let refusals = batch(
        f,
        qs,
        out,
        BatchStatus {
            ok: &mut ok,
            cond: &mut cond,
        },
    )?;
    assert!(
        refusals.windows(2).all(|w| w[0].0 < w[1].0),
        "refusals in index order"
    );
    assert_eq!(refusals.len(), ok.iter().filter(|o| !**o).count());
    for (st, c) in status.iter_mut().zip(&cond) {
        *st = Ok(*c);
    }
    for (i, e) in refusals {
        assert!(!ok[i]);
        let expected = match e {
            IsotropyError::SingularPosture { cond, .. } => cond,
            _ => f64::NAN,
        };
        assert_eq!(cond[i].to_bits(), expected.to_bits());
        status[i] = Err(e);
    }
    Ok(())
}

fn widest(
    f: &Synthesizer,
    qs: &[f64],
    out: BatchOutputs<'_>,
    status: &mut [Result<f64, IsotropyError>],
) -> Result<(), IsotropyError> {
    with_status(Synthesizer::synthesize_batch_into, f, qs, out, status)
}

fn portable(
    f: &Synthesizer,
    qs: &[f64],
    out: BatchOutputs<'_>,
    status: &mut [Result<f64, IsotropyError>],
) -> Result<(), IsotropyError> {
    with_status(
        Synthesizer::synthesize_batch_into_reproducible,
        f,
        qs,
        out,
        status,
    )
}

/// `|a − b|_max / max(|b|_max, 1e-300)`.
fn rel_max(a: &Matrix6<f64>, b: &Matrix6<f64>) -> f64 {
    max_abs(&(a - b)) / max_abs(b).max(1e-300)
}

#[test]
fn batch_equals_single_with_masked_refusals() {
    let kp = JointStiffness::diagonal(&KP).unwrap();
    let entry_points: [(BatchFn, bool); 2] = [(portable, true), (widest, false)];
    for ((batch, bitwise), arrangement) in entry_points
        .into_iter()
        .flat_map(|e| [(e, Arrangement::Parallel), (e, Arrangement::Serial)])
    {
        let f = Synthesizer::new(
            &puma(),
            &kp,
            &Target::local(2.0e-3, 1.7e-3),
            arrangement,
            &SynthesisParams::default(),
        )
        .unwrap();
        // 1000 postures (several rayon chunks, a partial last pack), every 7th at the singular q = 0, one NaN.
        let n = 1000;
        let qs: Vec<f64> = (0..n)
            .flat_map(|i| {
                let s = i as f64 * 1e-3;
                if i % 7 == 3 {
                    [0.0; 6]
                } else if i == 500 {
                    [f64::NAN; 6]
                } else {
                    qe().map(|x| x + s)
                }
            })
            .collect();
        let mut j = vec![0.0; 36 * n];
        let mut cp = vec![0.0; 36 * n];
        let mut kpc = vec![0.0; 36 * n];
        let mut kc = vec![0.0; 36 * n];
        let mut kcj = vec![0.0; 36 * n];
        let mut status = vec![Ok(0.0); n];
        let mut worst = 0.0f64;
        batch(
            &f,
            &qs,
            BatchOutputs {
                jacobian: &mut j,
                c_p: &mut cp,
                k_p: &mut kpc,
                k_c: &mut kc,
                kc_joint: &mut kcj,
            },
            &mut status,
        )
        .unwrap();
        for i in 0..n {
            let single = f.synthesize(&qs[6 * i..6 * i + 6]);
            if i % 7 == 3 || i == 500 {
                assert!(single.is_err(), "q = 0 is singular, NaN is refused");
            }
            let row = |buf: &[f64]| Matrix6::from_row_slice(&buf[36 * i..36 * i + 36]);
            match single {
                Ok(s) if bitwise => {
                    assert_eq!(status[i], Ok(s.cond));
                    assert_eq!(row(&j), jm6(&s.j));
                    assert_eq!(row(&cp), s.c_p.matrix);
                    assert_eq!(row(&kpc), s.k_p.matrix);
                    assert_eq!(row(&kc), s.k_c.matrix);
                    assert_eq!(row(&kcj), dm6(&s.kc_joint));
                }
                Ok(s) => {
                    let cond = *status[i].as_ref().unwrap();
                    assert!((cond - s.cond).abs() <= 1e-12 * s.cond);
                    // Serial K_c = C_c⁻¹ (and k_c = Jᵀ K_c J) inherit cond(C_c) (C_c = C_target − C_p cancels):
                    // two correct roundings of them differ by O(ε cond(C_c)), which is above 1e-12 near
                    // postures where C_p approaches C_target.
                    let cc_cond = match &s.c_c {
                        Some(c) => c.matrix.norm() * s.k_c.matrix.norm(),
                        None => 1.0,
                    };
                    let tol_cc = 1e-12f64.max(64.0 * f64::EPSILON * cc_cond);
                    for (buf, m, tol) in [
                        (&j, jm6(&s.j), 1e-12),
                        (&cp, s.c_p.matrix, 1e-12),
                        (&kpc, s.k_p.matrix, 1e-12),
                        (&kc, s.k_c.matrix, tol_cc),
                        (&kcj, dm6(&s.kc_joint), tol_cc),
                    ] {
                        let e = rel_max(&row(buf), &m);
                        assert!(
                            e <= tol,
                            "posture {i} {arrangement:?}: relative difference {e:e} > {tol:e}"
                        );
                        worst = worst.max(e / tol);
                    }
                }
                Err(e) => {
                    assert_eq!(status[i], Err(e));
                    for buf in [&j, &cp, &kpc, &kc, &kcj] {
                        assert!(row(buf).iter().all(|x| x.is_nan()));
                    }
                }
            }
        }
        eprintln!("{arrangement:?} bitwise={bitwise}: worst difference / tolerance {worst:.3}");
        // Only the wanted outputs: the others stay empty and the result is the same.
        let mut kcj2 = vec![0.0; 36 * n];
        let mut status2 = vec![Ok(0.0); n];
        batch(
            &f,
            &qs,
            BatchOutputs {
                kc_joint: &mut kcj2,
                ..BatchOutputs::default()
            },
            &mut status2,
        )
        .unwrap();
        assert_eq!(status, status2);
        let same = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
        };
        assert!(same(&kcj, &kcj2));
        // The pack forms only the wanted matrices (C_p without K_p, K_p without C_p): the same bits and
        // verdicts as with every output.
        let (mut cp3, mut status3) = (vec![0.0; 36 * n], vec![Ok(0.0); n]);
        batch(
            &f,
            &qs,
            BatchOutputs {
                c_p: &mut cp3,
                ..BatchOutputs::default()
            },
            &mut status3,
        )
        .unwrap();
        assert_eq!(status, status3);
        assert!(same(&cp, &cp3));
        let (mut kp4, mut kc4, mut status4) =
            (vec![0.0; 36 * n], vec![0.0; 36 * n], vec![Ok(0.0); n]);
        batch(
            &f,
            &qs,
            BatchOutputs {
                k_p: &mut kp4,
                k_c: &mut kc4,
                ..BatchOutputs::default()
            },
            &mut status4,
        )
        .unwrap();
        assert_eq!(status, status4);
        assert!(same(&kpc, &kp4) && same(&kc, &kc4));
    }
}

#[test]
fn batch_size_errors() {
    let kp = JointStiffness::diagonal(&KP).unwrap();
    let f = Synthesizer::new(
        &puma(),
        &kp,
        &Target::local(2.0e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap();
    let qs = [0.1; 12];
    let mut status = vec![Ok(0.0); 2];
    let e = f
        .synthesize_batch_into(
            &qs[..11],
            BatchOutputs::default(),
            BatchStatus {
                ok: &mut [false; 1],
                cond: &mut [0.0; 1],
            },
        )
        .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            expected: 12,
            found: 11,
            ..
        }
    ));
    let e = f
        .synthesize_batch_into(
            &qs,
            BatchOutputs::default(),
            BatchStatus {
                ok: &mut [false; 1],
                cond: &mut [0.0; 2],
            },
        )
        .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            expected: 2,
            found: 1,
            ..
        }
    ));
    let e = f
        .synthesize_batch_into(
            &qs,
            BatchOutputs::default(),
            BatchStatus {
                ok: &mut [false; 2],
                cond: &mut [0.0; 1],
            },
        )
        .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            what: "batch status cond (N)",
            expected: 2,
            found: 1,
        }
    ));
    let mut short = vec![0.0; 36];
    let e = widest(
        &f,
        &qs,
        BatchOutputs {
            k_p: &mut short,
            ..BatchOutputs::default()
        },
        &mut status,
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            expected: 72,
            found: 36,
            ..
        }
    ));
    // An empty batch is fine.
    assert!(widest(&f, &[], BatchOutputs::default(), &mut []).is_ok());
}

#[test]
fn constructor_refusals() {
    let kp = JointStiffness::diagonal(&KP).unwrap();
    let t = Target::local(2.0e-3, 1.7e-3);
    let p = SynthesisParams::default();
    let new = |arm: &SerialChain, kp: &JointStiffness, t: &Target, p: &SynthesisParams| {
        Synthesizer::new(arm, kp, t, Arrangement::Parallel, p).unwrap_err()
    };
    let arm5 = SerialChain::from_dh(&[0.0; 5], &[0.1; 5], &[0.5; 5]).unwrap();
    assert_eq!(
        new(&arm5, &kp, &t, &p),
        IsotropyError::TooFewJoints { n: 5 }
    );
    let kp5 = JointStiffness::diagonal(&[100.0; 5]).unwrap();
    assert!(matches!(
        new(&puma(), &kp5, &t, &p),
        IsotropyError::DimensionMismatch {
            expected: 6,
            found: 5,
            ..
        }
    ));
    let nan = SynthesisParams {
        max_cond: f64::NAN,
        ..p.clone()
    };
    assert!(matches!(
        new(&puma(), &kp, &t, &nan),
        IsotropyError::NonPositive {
            what: "max_cond",
            ..
        }
    ));
    let neg = SynthesisParams {
        max_cc_cond: -1.0,
        ..p.clone()
    };
    assert!(matches!(
        new(&puma(), &kp, &t, &neg),
        IsotropyError::NonPositive {
            what: "max_cc_cond",
            ..
        }
    ));
    let bad_tool = t.with_tool_point(Point3::new(f64::NAN, 0.0, 0.0));
    assert_eq!(
        new(&puma(), &kp, &bad_tool, &p),
        IsotropyError::NonFinite { what: "tool point" }
    );
    assert!(matches!(
        new(&puma(), &kp, &Target::local(-1.0, 1e-3), &p),
        IsotropyError::NonPositive { what: "c_d", .. }
    ));
    assert!(matches!(
        new(&puma(), &kp, &Target::local(1e-3, f64::INFINITY), &p),
        IsotropyError::NonFinite { what: "c_r" }
    ));
    let subnormal = JointStiffness::diagonal(&[1e-320, 1.0, 1.0, 1.0, 1.0, 1.0]).unwrap();
    assert!(matches!(
        new(&puma(), &subnormal, &t, &p),
        IsotropyError::NonFinite { .. }
    ));
    // A screw kind without its wrench is refused per posture, as by the general path.
    let screw = Target {
        kind: IsotropyKind::ScrewA,
        ..t
    };
    let f = Synthesizer::new(&puma(), &kp, &screw, Arrangement::Parallel, &p).unwrap();
    assert_eq!(
        f.synthesize(&qe()).unwrap_err(),
        synthesize(&puma(), &qe(), &kp, &screw, Arrangement::Parallel, &p).unwrap_err()
    );
}

#[test]
fn posture_refusals() {
    let kp = JointStiffness::diagonal(&KP).unwrap();
    let f = Synthesizer::new(
        &puma(),
        &kp,
        &Target::local(2.0e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap();
    assert!(matches!(
        f.synthesize(&[0.1; 5]).unwrap_err(),
        IsotropyError::DimensionMismatch {
            expected: 6,
            found: 5,
            ..
        }
    ));
    let mut q = qe();
    q[2] = f64::NAN;
    assert!(matches!(
        f.synthesize(&q).unwrap_err(),
        IsotropyError::NonFinite { .. }
    ));
    // q = 0: joints 4 and 6 aligned, rank 5.
    match f.synthesize(&[0.0; 6]).unwrap_err() {
        IsotropyError::SingularPosture { cond, max_cond } => {
            assert!(cond > max_cond && max_cond == 1e4)
        }
        e => panic!("{e:?}"),
    }
}

/// A Cartesian arm with a spherical wrist at the tool point: `J = I`, `C_p = diag(1/k)`. With `c_d = 1/k` the
/// translational block of `C_c = C_target − C_p` vanishes: the serial arrangement must refuse it.
#[test]
fn serial_singular_control_compliance_is_refused() {
    let prismatic = |axis: Vector3<f64>, name: &str| {
        Joint::new(
            name,
            JointKind::Prismatic,
            Isometry3::identity(),
            nalgebra::Unit::new_normalize(axis),
        )
    };
    let revolute = |axis: Vector3<f64>, name: &str| {
        Joint::new(
            name,
            JointKind::Revolute,
            Isometry3::identity(),
            nalgebra::Unit::new_normalize(axis),
        )
    };
    let arm = SerialChain::new(
        vec![
            prismatic(Vector3::x(), "x"),
            prismatic(Vector3::y(), "y"),
            prismatic(Vector3::z(), "z"),
            revolute(Vector3::x(), "rx"),
            revolute(Vector3::y(), "ry"),
            revolute(Vector3::z(), "rz"),
        ],
        Isometry3::identity(),
    )
    .unwrap();
    let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
    let q = [0.0; 6];
    let p = SynthesisParams::default();
    let t = Target::local(0.01, 0.02);
    let f = Synthesizer::new(&arm, &kp, &t, Arrangement::Serial, &p).unwrap();
    let a = f.synthesize(&q).unwrap_err();
    let b = synthesize(&arm, &q, &kp, &t, Arrangement::Serial, &p).unwrap_err();
    assert!(matches!(
        a,
        IsotropyError::Singular {
            what: "C_c = C_target - C_p",
            ..
        }
    ));
    assert_eq!(a, b);
    // The parallel arrangement is fine there: K_c = K_target − K_p = 0 in translation, k_c = diag(0, 0, 0, -50, ...).
    let f = Synthesizer::new(&arm, &kp, &t, Arrangement::Parallel, &p).unwrap();
    let s = f.synthesize(&q).unwrap();
    assert!((jm6(&s.j) - Matrix6::identity()).amax() < 1e-15);
    assert!(s.kc_joint.view((0, 0), (3, 3)).amax() < 1e-12);
    assert!((s.kc_joint[(4, 4)] + 50.0).abs() < 1e-12);
}

/// A pack that does not form `C_p` (only `K_p` wanted) must still refuse the postures where the scalar path's
/// `C_p` overflows: huge links (|J| ~ 1e150), a tiny joint stiffness (1/k = 1e10) and `max_cond` out of the way.
#[test]
fn unformed_matrices_that_would_overflow_are_refused_like_the_scalar_path() {
    let arm = SerialChain::from_dh(
        &[0.0; 6],
        &[1e150, 1e150, 1e150, 0.0, 0.0, 0.0],
        &[1.0, -0.5, 0.7, 1.2, -1.1, 0.0],
    )
    .unwrap();
    let kp = JointStiffness::diagonal(&[1e-10; 6]).unwrap();
    let params = SynthesisParams {
        max_cond: f64::MAX,
        ..Default::default()
    };
    let f = Synthesizer::new(
        &arm,
        &kp,
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &params,
    )
    .unwrap();
    let qs: Vec<f64> = (0..48).map(|i| 0.3 + (i as f64 * 0.71).sin()).collect();
    for (i, q) in qs.chunks_exact(6).enumerate() {
        assert!(
            matches!(f.synthesize(q), Err(IsotropyError::NonFinite { .. })),
            "posture {i}: the scalar path's C_p overflows"
        );
    }
    for batch in [widest as BatchFn, portable] {
        let (mut kp_out, mut status) = (vec![0.0; 36 * 8], vec![Ok(0.0); 8]);
        batch(
            &f,
            &qs,
            BatchOutputs {
                k_p: &mut kp_out,
                ..BatchOutputs::default()
            },
            &mut status,
        )
        .unwrap();
        assert!(
            status
                .iter()
                .all(|s| matches!(s, Err(IsotropyError::NonFinite { .. }))),
            "{status:?}"
        );
        assert!(kp_out.iter().all(|x| x.is_nan()));
    }
}
