//! The tall dense least squares of `isocomp::identify` (joint-stiffness calibration of a 7-joint arm: 7
//! unknowns, 6 rows per measurement) at 10³, 10⁵ and 10⁶ rows: faer's QR, nalgebra's QR and the normal
//! equations with Cholesky, and the whole 21-unknown Cartesian fit at 10⁵ rows.
//!
//! ```text
//! cargo bench -p isocomp --bench identify -- --warm-up-time 1 --measurement-time 5
//! ```
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput};
use isocomp::identify::{fit_stiffness, least_squares_with, Backend};
use nalgebra::{DMatrix, DVector, Matrix6, Point3, Vector6};
use std::hint::black_box;

/// Deterministic pseudo-random entries in [−1, 1) (a linear congruential sequence).
fn filled(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed;
    DMatrix::from_fn(rows, cols, |_, j| {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * 10f64.powi(j as i32 % 3)
    })
}

fn bench_least_squares(c: &mut Criterion) {
    let mut group = c.benchmark_group("least_squares_7_columns");
    group.sample_size(10);
    let backends = [
        #[cfg(feature = "faer")]
        ("faer_qr", Backend::Faer),
        ("nalgebra_qr", Backend::NalgebraQr),
        ("normal_equations", Backend::NormalEquations),
    ];
    for rows in [1_000usize, 100_000, 1_000_000] {
        let a = filled(rows, 7, 1);
        let b = DVector::from_column_slice(filled(rows, 1, 2).as_slice());
        group.throughput(Throughput::Elements(rows as u64));
        for (name, backend) in &backends {
            group.bench_with_input(BenchmarkId::new(*name, rows), &rows, |bench, _| {
                bench.iter(|| {
                    least_squares_with(black_box(&a), black_box(&b), *backend).expect("full rank")
                })
            });
        }
    }
    group.finish();
}

fn bench_cartesian_fit(c: &mut Criterion) {
    let mut group = c.benchmark_group("fit_stiffness");
    group.sample_size(10);
    let k = Matrix6::from_diagonal(&Vector6::new(1e4, 2e4, 3e4, 50.0, 80.0, 20.0));
    for m in [1_000usize, 100_000] {
        let d = filled(m, 6, 3) * 1e-3;
        let w = DMatrix::from_fn(m, 6, |i, j| {
            (0..6).map(|c| k[(j, c)] * d[(i, c)]).sum::<f64>()
        }) + filled(m, 6, 4) * 1e-2;
        group.throughput(Throughput::Elements(m as u64));
        group.bench_with_input(BenchmarkId::from_parameter(m), &m, |bench, _| {
            bench.iter(|| {
                fit_stiffness(black_box(&d), black_box(&w), Point3::origin()).expect("fit")
            })
        });
    }
    group.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench_least_squares(&mut c);
    bench_cartesian_fit(&mut c);
    c.final_summary();
}
