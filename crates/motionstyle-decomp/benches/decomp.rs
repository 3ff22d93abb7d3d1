//! Criterion benches: PCA fit and transform, RBF model fit.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use motionstyle_decomp::{Pca, RbfModel};
use ndarray::Array2;
use std::hint::black_box;

/// Deterministic walk-like data: a few phase-shifted harmonics per channel plus a little noise.
fn data(rows: usize, cols: usize) -> Array2<f64> {
    let mut state = 0x1234_5678_u64;
    Array2::from_shape_fn((rows, cols), |(t, c)| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let noise = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let phase = t as f64 / 32.0 * std::f64::consts::TAU + c as f64 * 0.37;
        10.0 * phase.sin() + 3.0 * (2.0 * phase + c as f64).cos() + noise
    })
}

fn pca(c: &mut Criterion) {
    let mut group = c.benchmark_group("pca_fit");
    group.sample_size(10);
    for rows in [5_000, 20_000, 50_000] {
        let x = data(rows, 60);
        group.bench_with_input(BenchmarkId::new("postures_x60", rows), &x, |b, x| {
            b.iter(|| Pca::params(10).fit(black_box(x.view())).unwrap())
        });
    }
    group.finish();
    let x = data(5_000, 60);
    let model = Pca::params(10).fit(x.view()).unwrap();
    let cycle = data(120, 60);
    let mut out = Array2::zeros((120, 10));
    c.bench_function("pca_transform_into/120x60_to_10", |b| {
        b.iter(|| {
            model
                .transform_into(black_box(cycle.view()), out.view_mut())
                .unwrap()
        })
    });
}

fn rbf(c: &mut Criterion) {
    let mut group = c.benchmark_group("rbf_fit");
    group.sample_size(10);
    for frames in [30, 100, 200] {
        let y = data(frames, 60);
        group.bench_with_input(BenchmarkId::new("M8_dofs60", frames), &y, |b, y| {
            b.iter(|| RbfModel::params(8).fit(black_box(y.view())).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, pca, rbf);
criterion_main!(benches);
