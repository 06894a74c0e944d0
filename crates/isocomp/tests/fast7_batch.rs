//! The 7-joint batch on SIMD packs (diagonal `k_p`, local target, parallel, no self-motion stiffness) against
//! the single call, posture by posture: random 7R arms and the example arms, postures from well conditioned to
//! near-singular and refused, non-finite ones, batch sizes that leave a partial last pack, any subset of the
//! outputs wanted. `synthesize_batch_into` and `synthesize_batch_into_reproducible` give the single call's bits
//! (the packs run unfused lanes for 7 joints); the refusals are the same (indices, variants, fields), and every
//! entry of every wanted output is written (sentinel-filled buffers).

use isocomp::examples;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    Arrangement, BatchOutputs, BatchStatus, Refusals, Synthesis, SynthesisParams, Synthesizer,
    Target,
};
use isocomp::IsotropyError;
use proptest::prelude::*;
use screw_core::strategies::chain_and_posture_away_from_singularity;
use screw_core::SerialChain;

/// A value no synthesis produces: an entry still holding it was not written.
const SENTINEL: f64 = -7.777_777e77;

/// The five outputs of a batch, row-major; an empty vector where not wanted.
struct Outs {
    j: Vec<f64>,
    c_p: Vec<f64>,
    k_p: Vec<f64>,
    k_c: Vec<f64>,
    kc: Vec<f64>,
    ok: Vec<bool>,
    cond: Vec<f64>,
    refusals: Refusals,
}

fn run_batch(f: &Synthesizer, qs: &[f64], want: [bool; 5], reproducible: bool) -> Outs {
    let n = qs.len() / 7;
    let buf = |w: bool, size: usize| {
        if w {
            vec![SENTINEL; size * n]
        } else {
            Vec::new()
        }
    };
    let mut o = Outs {
        j: buf(want[0], 42),
        c_p: buf(want[1], 36),
        k_p: buf(want[2], 36),
        k_c: buf(want[3], 36),
        kc: buf(want[4], 49),
        ok: vec![false; n],
        cond: vec![SENTINEL; n],
        refusals: Vec::new(),
    };
    let out = BatchOutputs {
        jacobian: &mut o.j,
        c_p: &mut o.c_p,
        k_p: &mut o.k_p,
        k_c: &mut o.k_c,
        kc_joint: &mut o.kc,
    };
    let status = BatchStatus {
        ok: &mut o.ok,
        cond: &mut o.cond,
    };
    o.refusals = if reproducible {
        f.synthesize_batch_into_reproducible(qs, out, status)
    } else {
        f.synthesize_batch_into(qs, out, status)
    }
    .unwrap();
    o
}

/// Row-major entries of the single call's outputs, in the batch order.
fn single_rows(s: &Synthesis) -> [Vec<f64>; 5] {
    [
        s.j.transpose().as_slice().to_vec(),
        s.c_p.matrix.transpose().as_slice().to_vec(),
        s.k_p.matrix.transpose().as_slice().to_vec(),
        s.k_c.matrix.transpose().as_slice().to_vec(),
        s.kc_joint.transpose().as_slice().to_vec(),
    ]
}

/// Check the batch `o` against the single call posture by posture: every wanted output and the condition
/// figure bit for bit, NaN and the same error where the single call refuses; the number of accepted postures.
fn check(f: &Synthesizer, qs: &[f64], o: &Outs, want: [bool; 5]) -> Result<usize, TestCaseError> {
    let n = qs.len() / 7;
    let mut expected_refusals: Vec<(usize, IsotropyError)> = Vec::new();
    let mut packed = 0;
    let outs = [&o.j, &o.c_p, &o.k_p, &o.k_c, &o.kc];
    let sizes = [42, 36, 36, 36, 49];
    for i in 0..n {
        match f.synthesize(&qs[7 * i..7 * i + 7]) {
            Ok(s) => {
                prop_assert!(o.ok[i], "posture {i} accepted by the single call");
                let rows = single_rows(&s);
                prop_assert_eq!(o.cond[i].to_bits(), s.cond.to_bits());
                for k in 0..5 {
                    if want[k] {
                        let got = &outs[k][sizes[k] * i..sizes[k] * (i + 1)];
                        let a: Vec<u64> = got.iter().map(|x| x.to_bits()).collect();
                        let b: Vec<u64> = rows[k].iter().map(|x| x.to_bits()).collect();
                        prop_assert_eq!(a, b, "output {} of posture {}", k, i);
                    }
                }
                packed += 1;
            }
            Err(e) => {
                prop_assert!(!o.ok[i], "posture {i} refused by the single call: {e:?}");
                let c = match &e {
                    IsotropyError::SingularPosture { cond, .. } => *cond,
                    _ => f64::NAN,
                };
                prop_assert_eq!(o.cond[i].to_bits(), c.to_bits());
                for k in 0..5 {
                    if want[k] {
                        let got = &outs[k][sizes[k] * i..sizes[k] * (i + 1)];
                        prop_assert!(got.iter().all(|x| x.is_nan()), "NaN for refused {i}");
                    }
                }
                expected_refusals.push((i, e));
            }
        }
    }
    prop_assert_eq!(&o.refusals, &expected_refusals);
    for (k, out) in outs.iter().enumerate() {
        prop_assert_eq!(out.is_empty(), !want[k]);
        prop_assert!(
            out.iter().all(|x| *x != SENTINEL),
            "output {} entry left unwritten",
            k
        );
    }
    prop_assert!(o.cond.iter().all(|x| *x != SENTINEL));
    Ok(packed)
}

/// Postures around `q`: a walk `q + 1e-3 i`, every fifth one pulled towards `q = 0` (the strategy's arms
/// and the example arms are singular or nearly so there, by `t` down to `1e-7`), one exactly zero and, when
/// `nonfinite`, one NaN and one infinite coordinate.
fn postures(q: &[f64], count: usize, nonfinite: bool, shrink: &[f64]) -> Vec<f64> {
    let mut qs: Vec<f64> = (0..count)
        .flat_map(|i| {
            let t = if i % 5 == 4 {
                shrink[i % shrink.len()]
            } else {
                1.0
            };
            q.iter().map(move |x| t * (x + 1e-3 * i as f64))
        })
        .collect();
    if count > 2 {
        qs[7..14].fill(0.0);
    }
    if nonfinite && count > 5 {
        qs[7 * 3 + 2] = f64::NAN;
        qs[7 * 5 + 6] = f64::INFINITY;
    }
    qs
}

fn synthesizer(arm: &SerialChain, kp: &[f64], cd: f64, cr: f64, max_cond: f64) -> Synthesizer {
    Synthesizer::new(
        arm,
        &JointStiffness::diagonal(kp).unwrap(),
        &Target::local(cd, cr),
        Arrangement::Parallel,
        &SynthesisParams {
            max_cond,
            ..Default::default()
        },
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random 7R arms: both entry points bit for bit the single call, the same refusals.
    #[test]
    fn fast7_pack_batch_is_the_single_call(
        (arm, q) in chain_and_posture_away_from_singularity(7, 100.0),
        kp in prop::collection::vec(50.0f64..5e3, 7),
        count in 1usize..70,
        max_cond in prop::sample::select(vec![30.0, 1e3, 1e6]),
        want in prop::array::uniform5(any::<bool>()),
        shrink in prop::collection::vec(prop::sample::select(vec![1e-1, 1e-3, 1e-5, 1e-7]), 1..4),
        nonfinite in any::<bool>(),
    ) {
        let f = synthesizer(&arm, &kp, 2e-3, 5e-3, max_cond);
        let qs = postures(&q, count, nonfinite, &shrink);
        for reproducible in [false, true] {
            let o = run_batch(&f, &qs, want, reproducible);
            check(&f, &qs, &o, want)?;
        }
    }
}

/// The example arms (Panda, xArm7) on a walk through near-singular postures, every output wanted and only
/// `J`, `k_c` (the lean case), full and partial packs: most postures go through the packs and agree.
#[test]
fn example_arms_pack_batch() {
    for ex in [examples::panda(), examples::xarm7()] {
        let f = synthesizer(&ex.arm, &ex.kp, ex.cd, ex.cr, 1e4);
        for count in [1, 3, 4, 5, 257, 263] {
            let qs = postures(&ex.q, count, true, &[0.5, 1e-2, 1e-4, 1e-6]);
            for want in [[true; 5], [true, false, false, false, true]] {
                for reproducible in [false, true] {
                    let o = run_batch(&f, &qs, want, reproducible);
                    let packed = check(&f, &qs, &o, want).unwrap();
                    assert!(packed * 2 >= count, "{}: {packed} of {count}", ex.name);
                }
            }
        }
    }
}

/// Links so long (`1e154`) that `C_p = J k_p⁻¹ Jᵀ` overflows: those postures refused with the single call's
/// typed error (the pack's bound is not finite, the lane goes to the single call), the others as by the single
/// call, full and partial packs.
#[test]
fn overflowing_compliance_is_refused_as_by_the_single_call() {
    let arm = SerialChain::from_dh(
        &[0.0; 7],
        &[1e154; 7],
        &[1.0, -0.7, 1.2, 0.4, -1.1, 0.9, 0.3],
    )
    .unwrap();
    let f = synthesizer(&arm, &[1.0; 7], 1e-3, 1e-2, 1e4);
    let qs = postures(&[0.3, -0.5, 0.8, -1.2, 0.6, 1.0, -0.4], 7, false, &[1.0]);
    for reproducible in [false, true] {
        let o = run_batch(&f, &qs, [true; 5], reproducible);
        let accepted = check(&f, &qs, &o, [true; 5]).unwrap();
        let overflows = o
            .refusals
            .iter()
            .filter(|(_, e)| matches!(e, IsotropyError::NonFinite { .. }))
            .count();
        assert!(overflows >= 4, "{overflows} overflows, {accepted} accepted");
    }
}
