//! 7-DoF synthesis cost per posture beside the 6-DoF one, in one run, through the front door
//! `isocomp::synthesis::Synthesizer` (its fixed-size engines: 7 joints on the Franka Panda, 6 on the PUMA of
//! Verotti et al. 2016 §11), single call (`synthesize_into`, no allocation) and batch, and the n-joint route for
//! 7 joints. The figure to read is the ratio of the 7-DoF to the 6-DoF cost per posture (target ≤ 1.4).
//!
//! ```text
//! cargo bench -p isocomp --bench seven -- --warm-up-time 1 --measurement-time 3
//! ```
//!
//! With `KINESTAT_COUNT=<kernel>:<N>` the binary runs that kernel `N` times and exits without criterion, for
//! instruction counts under callgrind (`(I(N) − I(0)) / N`, stable on a loaded machine). Kernels:
//! `fast6_parallel`, `fast6_serial`, `fast7_parallel`, `fast7_serial`, `fast7_parallel_nullspace`,
//! `fast6_batch`, `fast7_batch_plain` (the 7-DoF SIMD packs), `fast7_batch` (with `nullspace_stiffness`: the
//! single call per posture) (N postures in one call, `k_c` only).
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput};
use isocomp::examples;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    synthesize_n_joint_route, Arrangement, BatchOutputs, BatchStatus, NullspaceStiffness,
    SynthesisParams, Synthesizer, Target,
};
use std::hint::black_box;

fn params(kn: Option<f64>) -> SynthesisParams {
    SynthesisParams {
        nullspace_stiffness: kn.map(NullspaceStiffness::Scalar),
        ..Default::default()
    }
}

fn synthesizer(
    ex: &examples::RobotExample,
    arrangement: Arrangement,
    kn: Option<f64>,
) -> Synthesizer {
    let kp = JointStiffness::diagonal(&ex.kp).expect("positive");
    Synthesizer::new(
        &ex.arm,
        &kp,
        &Target::local(ex.cd, ex.cr),
        arrangement,
        &params(kn),
    )
    .expect("valid inputs")
}

fn fast6(arrangement: Arrangement) -> Synthesizer {
    synthesizer(&examples::puma_verotti2016(), arrangement, None)
}

fn fast7(arrangement: Arrangement, kn: Option<f64>) -> Synthesizer {
    synthesizer(&examples::panda(), arrangement, kn)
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

/// The batch writing `k_c` only.
fn batch(f: &Synthesizer, qs: &[f64], kc: &mut [f64], ok: &mut [bool], cond: &mut [f64]) {
    f.synthesize_batch_into(
        qs,
        BatchOutputs {
            kc_joint: kc,
            ..BatchOutputs::default()
        },
        BatchStatus { ok, cond },
    )
    .expect("sizes match");
}

/// The single call into a reused result (the control-loop form: no allocation).
fn single(f: &Synthesizer, q: &[f64]) -> impl FnMut() {
    let mut out = f.synthesize(q).expect("regular posture");
    let q = q.to_vec();
    let f = f.clone();
    move || {
        f.synthesize_into(black_box(&q), &mut out)
            .expect("regular posture");
        black_box(&out);
    }
}

fn bench(c: &mut Criterion) {
    let q6 = examples::puma_verotti2016().q;
    let panda = examples::panda();
    let q7 = panda.q.clone();
    for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
        let mut s6 = single(&fast6(arrangement), &q6);
        let mut s7 = single(&fast7(arrangement, None), &q7);
        let mut s7n = single(&fast7(arrangement, Some(300.0)), &q7);
        c.bench_function(
            &format!("6-DoF fast synthesize local {arrangement:?} (PUMA)"),
            |b| b.iter(&mut s6),
        );
        c.bench_function(
            &format!("7-DoF fast synthesize local {arrangement:?} (Panda)"),
            |b| b.iter(&mut s7),
        );
        c.bench_function(
            &format!("7-DoF fast synthesize local {arrangement:?} (Panda, nullspace_stiffness)"),
            |b| b.iter(&mut s7n),
        );
    }
    let kp = JointStiffness::diagonal(&panda.kp).expect("positive");
    let target = Target::local(panda.cd, panda.cr);
    let p = params(Some(300.0));
    c.bench_function(
        "7-DoF n-joint route Parallel (Panda, nullspace_stiffness)",
        |b| {
            b.iter(|| {
                synthesize_n_joint_route(
                    &panda.arm,
                    black_box(&q7),
                    &kp,
                    &target,
                    Arrangement::Parallel,
                    &p,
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
    let (mut ok, mut cond) = (vec![false; n], vec![0.0; n]);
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
            |b, _| {
                b.iter(|| {
                    pool.install(|| batch(&f6, black_box(&qs6), &mut kc6, &mut ok, &mut cond))
                })
            },
        );
        group.bench_with_input(
            BenchmarkId::new(
                "7-DoF Panda, nullspace_stiffness",
                format!("{threads} threads"),
            ),
            &threads,
            |b, _| {
                b.iter(|| {
                    pool.install(|| batch(&f7, black_box(&qs7), &mut kc7, &mut ok, &mut cond))
                })
            },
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
    let run = |f: Synthesizer, q: &[f64]| {
        let mut s = single(&f, q);
        (0..n).for_each(|_| s());
    };
    let many = |f: Synthesizer, q: &[f64], dof: usize| {
        let m = n.max(1);
        let qs = postures(q, m);
        let (mut kc, mut ok, mut cond) = (vec![0.0; dof * dof * m], vec![false; m], vec![0.0; m]);
        if n > 0 {
            batch(&f, &qs, &mut kc, &mut ok, &mut cond);
        }
        black_box(&kc);
    };
    match kernel {
        "fast6_parallel" => run(fast6(Arrangement::Parallel), &q6),
        "fast6_serial" => run(fast6(Arrangement::Serial), &q6),
        "fast7_parallel" => run(fast7(Arrangement::Parallel, None), &q7),
        "fast7_serial" => run(fast7(Arrangement::Serial, None), &q7),
        "fast7_parallel_nullspace" => run(fast7(Arrangement::Parallel, Some(300.0)), &q7),
        "fast6_batch" => many(fast6(Arrangement::Parallel), &q6, 6),
        "fast7_batch_plain" => many(fast7(Arrangement::Parallel, None), &q7, 7),
        "fast7_batch" => many(fast7(Arrangement::Parallel, Some(300.0)), &q7, 7),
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
