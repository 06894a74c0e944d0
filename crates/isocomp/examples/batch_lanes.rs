//! Wall-clock ns/posture of the batch synthesis on one thread, widest lanes (AVX2 + FMA where available)
//! against the portable, bit-reproducible four-lane packs, and of FK + Jacobian alone on packs: the figures
//! of `docs/performance.md`.
//!
//! ```sh
//! cargo run --release -p isocomp --example batch_lanes [N]
//! ```

use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    Arrangement, BatchOutputs, BatchStatus, SynthesisParams, Synthesizer, Target,
};
use nalgebra::Point3;
use screw_core::lanes::{with_widest_lanes, LaneKernel, Lanes};
use screw_core::SerialChain;
use std::time::Instant;

/// FK + Jacobian over every pack of `qs` (row-major `N × 6`), summing two entries so nothing is optimised away.
struct FkJacobian<'a> {
    arm: &'a SerialChain,
    qs: &'a [f64],
}

impl LaneKernel for FkJacobian<'_> {
    type Output = f64;

    #[inline(always)]
    fn run<L: Lanes>(self) -> f64 {
        let mut acc = L::splat(0.0);
        let mut cols = [[L::splat(0.0); 6]; 6];
        for chunk in self.qs.chunks_exact(6 * L::N) {
            let mut q = [L::splat(0.0); 6];
            for (j, x) in q.iter_mut().enumerate() {
                *x = L::from_fn(|l| chunk[6 * l + j]);
            }
            if self
                .arm
                .jacobian_lanes(&q, &Point3::origin(), &mut cols)
                .is_ok()
            {
                acc += cols[2][1] + cols[5][0];
            }
        }
        acc.lane(0)
    }
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let puma = SerialChain::from_dh(&d, &a, &alpha).expect("PUMA DH table");
    let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).expect("k_p");
    let f = Synthesizer::new(
        &puma,
        &kp,
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .expect("valid synthesizer");
    let qs: Vec<f64> = (0..6 * n)
        .map(|i| ((i as f64) * 0.618).sin() * 1.5)
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    let mut kc = vec![0.0; 36 * n];
    let mut full = [vec![0.0; 36 * n], vec![0.0; 36 * n], vec![0.0; 36 * n]];
    let (mut ok, mut cond) = (vec![false; n], vec![0.0; n]);
    let per = |t: Instant| t.elapsed().as_nanos() as f64 / n as f64;
    // One timed batch call on one thread, on the chosen lanes; ns per posture.
    let timed = |out: BatchOutputs<'_>, ok: &mut [bool], cond: &mut [f64], reproducible: bool| {
        let t = Instant::now();
        let status = BatchStatus { ok, cond };
        pool.install(|| {
            if reproducible {
                f.synthesize_batch_into_reproducible(&qs, out, status)
            } else {
                f.synthesize_batch_into(&qs, out, status)
            }
        })
        .expect("sizes match");
        per(t)
    };
    for round in 0..3 {
        for (name, reproducible) in [("widest", false), ("portable", true)] {
            let lean = BatchOutputs {
                kc_joint: &mut kc,
                ..BatchOutputs::default()
            };
            let lean = timed(lean, &mut ok, &mut cond, reproducible);
            let [j, kpm, kcm] = &mut full;
            let all = BatchOutputs {
                jacobian: j,
                k_p: kpm,
                k_c: kcm,
                kc_joint: &mut kc,
                ..BatchOutputs::default()
            };
            let all = timed(all, &mut ok, &mut cond, reproducible);
            println!(
                "round {round} {name:>8}: k_c only {lean:6.0} ns/posture, J K_p K_c k_c {all:6.0} ns/posture"
            );
        }
    }
    for _ in 0..3 {
        let t = Instant::now();
        let check = with_widest_lanes(FkJacobian {
            arm: &puma,
            qs: &qs,
        });
        println!("FK + J on packs: {:.0} ns/posture ({check:.3})", per(t));
    }
    let accepted = ok.iter().filter(|s| **s).count();
    println!("{accepted} of {n} postures accepted");
}
