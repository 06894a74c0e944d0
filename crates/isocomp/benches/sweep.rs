//! The workspace-sweep metrics (`isocomp::sweep`) against the bare fast batch they are computed from, on the
//! §11 PUMA of Verotti et al. 2016 over 65,536 postures uniform in [−π, π]⁶: per-posture time of the batch
//! (`k_c` only), of the sweep with the synthesis metrics (`feasible`, `stability_margin`, `kc_max`,
//! `passive_angle`), with each kinematic metric, and with all of them.
//!
//! ```text
//! cargo bench -p isocomp --bench sweep -- --warm-up-time 1 --measurement-time 3
//! ```
#![allow(missing_docs)]

use criterion::{Criterion, Throughput};
use isocomp::examples::puma_verotti2016;
use isocomp::mapping::JointStiffness;
use isocomp::sweep::{Sweep, SweepOutputs};
use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
use isocomp::synthesis::{BatchOutputs, BatchStatus, Synthesizer};
use std::hint::black_box;

const N: usize = 65_536;

fn main() {
    let ex = puma_verotti2016();
    let kp = JointStiffness::diagonal(&ex.kp).unwrap();
    let t = Target::local(ex.cd, ex.cr);
    let p = SynthesisParams::default();
    let fast = Synthesizer::new(&ex.arm, &kp, &t, Arrangement::Parallel, &p).unwrap();
    let sweep = Sweep::new(&ex.arm, &kp, &t, Arrangement::Parallel, &p).unwrap();
    let qs: Vec<f64> = (0..6 * N)
        .map(|i| ((i as f64 * 0.618_033_988_749_895).fract() * 2.0 - 1.0) * std::f64::consts::PI)
        .collect();
    let mut kc = vec![0.0; 36 * N];
    let (mut ok, mut cond) = (vec![false; N], vec![0.0; N]);
    let mut v: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; N]);
    let mut feasible = vec![false; N];
    let mut c = Criterion::default().configure_from_args();
    let mut g = c.benchmark_group("sweep PUMA 65536 postures");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("bare batch (k_c only)", |b| {
        b.iter(|| {
            fast.synthesize_batch_into(
                black_box(&qs),
                BatchOutputs {
                    kc_joint: &mut kc,
                    ..BatchOutputs::default()
                },
                BatchStatus {
                    ok: &mut ok,
                    cond: &mut cond,
                },
            )
        })
    });
    g.bench_function("sweep synthesis metrics", |b| {
        b.iter(|| {
            let [_, _, _, margin, kcm, angle] = &mut v;
            sweep.run_into(
                black_box(&qs),
                SweepOutputs {
                    feasible: &mut feasible,
                    stability_margin: margin,
                    kc_max: kcm,
                    passive_angle: angle,
                    ..SweepOutputs::default()
                },
            )
        })
    });
    g.bench_function("sweep cond only", |b| {
        b.iter(|| {
            sweep.run_into(
                black_box(&qs),
                SweepOutputs {
                    cond: &mut v[0],
                    ..SweepOutputs::default()
                },
            )
        })
    });
    g.bench_function("sweep all metrics", |b| {
        b.iter(|| {
            let [cond, smin, manip, margin, kcm, angle] = &mut v;
            sweep.run_into(
                black_box(&qs),
                SweepOutputs {
                    cond,
                    sigma_min: smin,
                    manipulability: manip,
                    feasible: &mut feasible,
                    stability_margin: margin,
                    kc_max: kcm,
                    passive_angle: angle,
                },
            )
        })
    });
    g.finish();
    c.final_summary();
}
