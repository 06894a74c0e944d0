//! 7-DoF synthesis cost per posture beside the 6-DoF one, in one run: the fixed-size fast paths
//! (`isocomp::fast::Synthesizer7` on the Franka Panda, `Synthesizer6` on the PUMA of Verotti et al. 2016 §11),
//! single call and batch, and the general path for 7 joints. The figure to read is the ratio of the 7-DoF to
//! the 6-DoF cost per posture (target ≤ 1.4).
//!
//! ```text
//! cargo bench -p isocomp --bench seven -- --warm-up-time 1 --measurement-time 3
//! ```
//!
//! With `KINESTAT_COUNT=<kernel>:<N>` the binary runs that kernel `N` times and exits without criterion, for
//! instruction counts under callgrind (`(I(N) − I(0)) / N`, stable on a loaded machine). Kernels:
//! `fast6_parallel`, `fast6_serial`, `fast7_parallel`, `fast7_serial`, `fast7_parallel_nullspace`,
//! `fast6_batch`, `fast7_batch` (N postures in one call, `k_c` only).
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput};
use isocomp::examples;
use isocomp::fast::{BatchOutputs, BatchOutputs7, Synthesizer6, Synthesizer7};
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    synthesize_with_nullspace, Arrangement, NullspaceStiffness, SynthesisParams, Target,
};
use std::hint::black_box;

fn fast6(arrangement: Arrangement) -> Synthesizer6 {
    let ex = examples::puma_verotti2016();
    let kp = JointStiffness::diagonal(&ex.kp).expect("positive");
    Synthesizer6::new(
        &ex.arm,
        &kp,
        &Target::local(ex.cd, ex.cr),
        arrangement,
        &SynthesisParams::default(),
    )
    .expect("valid inputs")
}

fn fast7(arrangement: Arrangement, kn: Option<f64>) -> Synthesizer7 {
    let ex = examples::panda();
    let kp = JointStiffness::diagonal(&ex.kp).expect("positive");
    Synthesizer7::new(
        &ex.arm,
        &kp,
        &Target::local(ex.cd, ex.cr),
        arrangement,
        &SynthesisParams::default(),
        kn.map(NullspaceStiffness::Scalar).as_ref(),
    )
    .expect("valid inputs")
}

/// `n` postures of `dof` joints around `q` (row-major), well away from singularity.
fn postures(q: &[f64], n: usize) -> Vec<f64> {
    (0..n)
        .flat_map(|i| {
            let s = (i % 1000) as f64 * 1e-4;
            q.iter().map(move |x| x + s)
        })
        .collect()
}

fn batch6(
    f: &Synthesizer6,
    qs: &[f64],
    kc: &mut [f64],
    status: &mut [Result<f64, isocomp::IsotropyError>],
) {
    f.synthesize_batch_into(
        qs,
        BatchOutputs {
            kc_joint: kc,
            ..BatchOutputs::default()
        },
        status,
    )
    .expect("sizes match");
}

fn batch7(
    f: &Synthesizer7,
    qs: &[f64],
    kc: &mut [f64],
    status: &mut [Result<f64, isocomp::IsotropyError>],
) {
    f.synthesize_batch_into(
        qs,
        BatchOutputs7 {
            kc_joint: kc,
            ..BatchOutputs7::default()
        },
        status,
    )
    .expect("sizes match");
}

fn bench(c: &mut Criterion) {
    let q6 = examples::puma_verotti2016().q;
    let panda = examples::panda();
    let q7 = panda.q.clone();
    for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
        let (f6, f7, f7n) = (
            fast6(arrangement),
            fast7(arrangement, None),
            fast7(arrangement, Some(300.0)),
        );
        c.bench_function(
            &format!("6-DoF fast synthesize local {arrangement:?} (PUMA)"),
            |b| b.iter(|| f6.synthesize(black_box(&q6))),
        );
        c.bench_function(
            &format!("7-DoF fast synthesize local {arrangement:?} (Panda)"),
            |b| b.iter(|| f7.synthesize(black_box(&q7))),
        );
        c.bench_function(
            &format!("7-DoF fast synthesize local {arrangement:?} (Panda, nullspace_stiffness)"),
            |b| b.iter(|| f7n.synthesize(black_box(&q7))),
        );
    }
    let kp = JointStiffness::diagonal(&panda.kp).expect("positive");
    let kn = NullspaceStiffness::Scalar(300.0);
    let target = Target::local(panda.cd, panda.cr);
    let params = SynthesisParams::default();
    c.bench_function(
        "7-DoF general synthesize_with_nullspace Parallel (Panda, with report)",
        |b| {
            b.iter(|| {
                synthesize_with_nullspace(
                    &panda.arm,
                    black_box(&q7),
                    &kp,
                    &target,
                    Arrangement::Parallel,
                    &params,
                    &kn,
                )
            })
        },
    );

    let n = 100_000;
    let (qs6, qs7) = (postures(&q6, n), postures(&q7, n));
    let (f6, f7) = (
        fast6(Arrangement::Parallel),
        fast7(Arrangement::Parallel, Some(300.0)),
    );
    let (mut kc6, mut kc7) = (vec![0.0; 36 * n], vec![0.0; 49 * n]);
    let mut status = vec![Ok(0.0); n];
    let mut group = c.benchmark_group("batch 1e5 postures local Parallel (k_c only)");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        group.bench_with_input(
            BenchmarkId::new("6-DoF PUMA", format!("{threads} threads")),
            &threads,
            |b, _| b.iter(|| pool.install(|| batch6(&f6, black_box(&qs6), &mut kc6, &mut status))),
        );
        group.bench_with_input(
            BenchmarkId::new(
                "7-DoF Panda, nullspace_stiffness",
                format!("{threads} threads"),
            ),
            &threads,
            |b, _| b.iter(|| pool.install(|| batch7(&f7, black_box(&qs7), &mut kc7, &mut status))),
        );
    }
    group.finish();
}

/// `KINESTAT_COUNT=<kernel>:<N>`: run a kernel N times for instruction counting (see the module docs).
fn count(spec: &str) {
    let (kernel, n) = spec.split_once(':').unwrap_or((spec, "1000"));
    let n: usize = n.parse().unwrap_or(1000);
    let q6 = examples::puma_verotti2016().q;
    let q7 = examples::panda().q;
    let single6 =
        |f: Synthesizer6| (0..n).for_each(|_| drop(black_box(f.synthesize(black_box(&q6)))));
    let single7 =
        |f: Synthesizer7| (0..n).for_each(|_| drop(black_box(f.synthesize(black_box(&q7)))));
    match kernel {
        "fast6_parallel" => single6(fast6(Arrangement::Parallel)),
        "fast6_serial" => single6(fast6(Arrangement::Serial)),
        "fast7_parallel" => single7(fast7(Arrangement::Parallel, None)),
        "fast7_serial" => single7(fast7(Arrangement::Serial, None)),
        "fast7_parallel_nullspace" => single7(fast7(Arrangement::Parallel, Some(300.0))),
        "fast6_batch" => {
            let qs = postures(&q6, n.max(1));
            let (mut kc, mut st) = (vec![0.0; 36 * n.max(1)], vec![Ok(0.0); n.max(1)]);
            if n > 0 {
                batch6(&fast6(Arrangement::Parallel), &qs, &mut kc, &mut st);
            }
            black_box(&kc);
        }
        "fast7_batch" => {
            let qs = postures(&q7, n.max(1));
            let (mut kc, mut st) = (vec![0.0; 49 * n.max(1)], vec![Ok(0.0); n.max(1)]);
            if n > 0 {
                batch7(
                    &fast7(Arrangement::Parallel, Some(300.0)),
                    &qs,
                    &mut kc,
                    &mut st,
                );
            }
            black_box(&kc);
        }
        other => eprintln!("unknown kernel {other}"),
    }
}

fn main() {
    if let Ok(spec) = std::env::var("KINESTAT_COUNT") {
        count(&spec);
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
