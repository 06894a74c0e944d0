//! Synthesis cost per posture (Verotti et al. 2016 §10) on the §11 PUMA: the validated-once `Synthesizer`
//! (six-joint kernels) into a reused result and into a new one, the free `synthesize` (checks, engine, result),
//! the report on demand, the n-joint route for reference, and the batch. Targets: single call ≤ 250 ns,
//! FK + J ≤ 80 ns, batch ≤ 100 ns/posture/core.
//!
//! ```text
//! cargo bench -p isocomp --bench synthesis -- --warm-up-time 1 --measurement-time 3
//! ```
//!
//! Instruction counts (stable on a loaded machine): with `KINESTAT_COUNT=<kernel>:<N>` the binary runs that
//! kernel `N` times and exits without criterion, so that
//!
//! ```text
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/deps/synthesis-<hash> # N = 0 and N
//! ```
//!
//! gives instructions per call as `(I(N) − I(0)) / N`. Kernels: `fk_j`, `fast_parallel`, `fast_serial`
//! (`Synthesizer::synthesize_into`), `exact_cond`, `general_parallel` (free `synthesize`), `report`,
//! `fast_batch` (N postures in one batch call, `k_c` only), `fast_batch_full` (the same with `J`, `K_p`,
//! `K_c`, `k_c`).
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput};
use isocomp::classify::ClassifyParams;
use isocomp::mapping::{cartesian_compliance, JointStiffness};
use isocomp::synthesis::{
    synthesize, synthesize_batch, synthesize_n_joint_route, Arrangement, BatchOutputs, BatchStatus,
    SynthesisParams, Synthesizer, Target,
};
use nalgebra::{Matrix6, Matrix6xX, Point3};
use screw_core::SerialChain;
use std::hint::black_box;

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).expect("finite DH table")
}

const QE_DEG: [f64; 6] = [0.0, 15.0, -40.0, 30.0, 44.0, 66.0];
const KP: [f64; 6] = [550.0, 470.0, 630.0, 770.0, 660.0, 530.0];

fn kp() -> JointStiffness {
    JointStiffness::diagonal(&KP).expect("positive")
}

fn target() -> Target {
    Target::local(2.0e-3, 1.7e-3)
}

/// `n` postures around `q_e` (row-major), all well away from singularity.
fn postures(n: usize) -> Vec<f64> {
    let q = QE_DEG.map(f64::to_radians);
    (0..n)
        .flat_map(|i| {
            let s = (i % 1000) as f64 * 1e-3;
            q.map(|x| x + s)
        })
        .collect()
}

fn fast(arrangement: Arrangement) -> Synthesizer {
    Synthesizer::new(
        &puma(),
        &kp(),
        &target(),
        arrangement,
        &SynthesisParams::default(),
    )
    .expect("valid inputs")
}

/// The batch status buffers.
struct Status {
    ok: Vec<bool>,
    cond: Vec<f64>,
}

impl Status {
    fn new(n: usize) -> Self {
        Self {
            ok: vec![false; n],
            cond: vec![0.0; n],
        }
    }

    fn slices(&mut self) -> BatchStatus<'_> {
        BatchStatus {
            ok: &mut self.ok,
            cond: &mut self.cond,
        }
    }
}

fn run_batch(f: &Synthesizer, qs: &[f64], kc: &mut [f64], status: &mut Status) {
    f.synthesize_batch_into(
        qs,
        BatchOutputs {
            kc_joint: kc,
            ..BatchOutputs::default()
        },
        status.slices(),
    )
    .expect("sizes match");
}

/// The four outputs of the Python bench's headline row: `J`, `K_p`, `K_c`, `k_c` (each `36 N`).
struct FullOutputs {
    j: Vec<f64>,
    kp: Vec<f64>,
    kc: Vec<f64>,
    kcj: Vec<f64>,
}

impl FullOutputs {
    fn new(n: usize) -> Self {
        Self {
            j: vec![0.0; 36 * n],
            kp: vec![0.0; 36 * n],
            kc: vec![0.0; 36 * n],
            kcj: vec![0.0; 36 * n],
        }
    }
}

fn run_batch_full(f: &Synthesizer, qs: &[f64], o: &mut FullOutputs, status: &mut Status) {
    f.synthesize_batch_into(
        qs,
        BatchOutputs {
            jacobian: &mut o.j,
            k_p: &mut o.kp,
            k_c: &mut o.kc,
            kc_joint: &mut o.kcj,
            ..BatchOutputs::default()
        },
        status.slices(),
    )
    .expect("sizes match");
}

fn bench(c: &mut Criterion) {
    let arm = puma();
    let q = QE_DEG.map(f64::to_radians);
    let kp = kp();
    let target = target();
    let params = SynthesisParams::default();
    let mut j = Matrix6xX::zeros(6);
    let mut j6 = Matrix6::zeros();
    c.bench_function("jacobian_into (6R, Matrix6xX)", |b| {
        b.iter(|| arm.jacobian_into(black_box(&q), &Point3::origin(), &mut j))
    });
    c.bench_function("fk+J: jacobian_into (6R, Matrix6)", |b| {
        b.iter(|| arm.jacobian_into(black_box(&q), &Point3::origin(), &mut j6))
    });
    c.bench_function("cartesian_compliance (6R, diagonal k_p)", |b| {
        b.iter(|| cartesian_compliance(black_box(&j), &kp, Point3::origin()))
    });
    for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
        let f = fast(arrangement);
        let mut out = f.synthesize(&q).expect("regular posture");
        c.bench_function(
            &format!("Synthesizer::synthesize_into local {arrangement:?} (6R, reused result)"),
            |b| b.iter(|| f.synthesize_into(black_box(&q), &mut out)),
        );
        c.bench_function(
            &format!("Synthesizer::synthesize local {arrangement:?} (6R, new result)"),
            |b| b.iter(|| f.synthesize(black_box(&q))),
        );
        c.bench_function(
            &format!("synthesize local {arrangement:?} (6R, checks + engine + result)"),
            |b| b.iter(|| synthesize(&arm, black_box(&q), &kp, &target, arrangement, &params)),
        );
        c.bench_function(
            &format!("n-joint route local {arrangement:?} (6R, reference)"),
            |b| {
                b.iter(|| {
                    synthesize_n_joint_route(
                        &arm,
                        black_box(&q),
                        &kp,
                        &target,
                        arrangement,
                        &params,
                    )
                })
            },
        );
        let s = f.synthesize(&q).expect("regular posture");
        let cp = ClassifyParams::default();
        c.bench_function(
            &format!("report on demand local {arrangement:?} (6R)"),
            |b| b.iter(|| black_box(&s).report(&cp)),
        );
    }
    let s = fast(Arrangement::Parallel)
        .synthesize(&q)
        .expect("regular posture");
    c.bench_function("exact cond(J) (6x6 symmetric eigen of J J^T)", |b| {
        b.iter(|| black_box(&s).jacobian_cond())
    });

    let n = 100_000;
    let qs = postures(n);
    let f = fast(Arrangement::Parallel);
    let mut kc = vec![0.0; 36 * n];
    let mut status = Status::new(n);
    let mut group = c.benchmark_group("batch local Parallel");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        group.bench_with_input(
            BenchmarkId::new(
                "fast synthesize_batch_into (k_c only)",
                format!("{threads} threads"),
            ),
            &threads,
            |b, _| b.iter(|| pool.install(|| run_batch(&f, black_box(&qs), &mut kc, &mut status))),
        );
        let mut full = FullOutputs::new(n);
        group.bench_with_input(
            BenchmarkId::new(
                "fast synthesize_batch_into (J, K_p, K_c, k_c)",
                format!("{threads} threads"),
            ),
            &threads,
            |b, _| {
                b.iter(|| {
                    pool.install(|| run_batch_full(&f, black_box(&qs), &mut full, &mut status))
                })
            },
        );
    }
    let qs_small = postures(1000);
    group.throughput(Throughput::Elements(1000));
    group.bench_function(
        "synthesize_batch (owned, every output), 1000 postures",
        |b| {
            b.iter(|| {
                synthesize_batch(
                    &arm,
                    black_box(&qs_small),
                    &kp,
                    &target,
                    Arrangement::Parallel,
                    &params,
                )
            })
        },
    );
    group.finish();
}

/// `KINESTAT_COUNT=<kernel>:<N>`: run a kernel N times for instruction counting (see the module docs).
fn count(spec: &str) {
    let (kernel, n) = spec.split_once(':').unwrap_or((spec, "1000"));
    let n: usize = n.parse().unwrap_or(1000);
    let arm = puma();
    let q = QE_DEG.map(f64::to_radians);
    let mut j6 = Matrix6::zeros();
    let par = fast(Arrangement::Parallel);
    let ser = fast(Arrangement::Serial);
    let s = par.synthesize(&q).expect("regular posture");
    let (mut out_par, mut out_ser) = (s.clone(), ser.synthesize(&q).expect("regular posture"));
    match kernel {
        "fk_j" => (0..n).for_each(|_| {
            black_box(arm.jacobian_into(black_box(&q), &Point3::origin(), &mut j6)).ok();
        }),
        "fast_parallel" => (0..n).for_each(|_| {
            black_box(par.synthesize_into(black_box(&q), &mut out_par)).ok();
        }),
        "fast_serial" => (0..n).for_each(|_| {
            black_box(ser.synthesize_into(black_box(&q), &mut out_ser)).ok();
        }),
        "report" => (0..n).for_each(|_| {
            black_box(black_box(&s).report(&ClassifyParams::default())).ok();
        }),
        "exact_cond" => (0..n).for_each(|_| {
            black_box(black_box(&s).jacobian_cond());
        }),
        "general_parallel" => (0..n).for_each(|_| {
            black_box(synthesize(
                &arm,
                black_box(&q),
                &kp(),
                &target(),
                Arrangement::Parallel,
                &SynthesisParams::default(),
            ))
            .ok();
        }),
        "fast_batch" => {
            let qs = postures(n.max(1));
            let mut kc = vec![0.0; 36 * qs.len() / 6];
            let mut status = Status::new(qs.len() / 6);
            if n > 0 {
                run_batch(&par, &qs, &mut kc, &mut status);
            }
            black_box(&kc);
        }
        "fast_batch_full" => {
            let qs = postures(n.max(1));
            let mut full = FullOutputs::new(qs.len() / 6);
            let mut status = Status::new(qs.len() / 6);
            if n > 0 {
                run_batch_full(&par, &qs, &mut full, &mut status);
            }
            black_box(&full.kcj);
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
