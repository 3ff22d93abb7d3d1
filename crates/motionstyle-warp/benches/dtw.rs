//! DTW over realistic sizes: 1-D full grids up to 10 000 frames, multichannel walk cycles (30-300 frames ×
//! 1-100 channels), full and banded. Inputs are built outside the timed closures.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use motionstyle_warp::Dtw;

/// A random walk per channel (deterministic LCG), rows = frames.
mod common;
use common::walk;

fn one_dimensional(c: &mut Criterion) {
    let mut g = c.benchmark_group("dtw_1d_full");
    g.sample_size(10);
    for n in [100usize, 300, 1000, 10_000] {
        let (a, b) = (walk(n, 1, 1), walk(n, 1, 2));
        let (a, b) = (a.column(0).to_vec(), b.column(0).to_vec());
        let mut dtw = Dtw::params().check().unwrap();
        g.throughput(Throughput::Elements((n * n) as u64));
        g.bench_with_input(
            BenchmarkId::new("distance", format!("n={n}")),
            &n,
            |bench, _| bench.iter(|| dtw.distance_1d(black_box(&a), black_box(&b)).unwrap()),
        );
    }
    g.finish();
}

fn multichannel(c: &mut Criterion) {
    let mut g = c.benchmark_group("dtw_multichannel");
    g.sample_size(10);
    for frames in [30usize, 100, 200, 300] {
        for channels in [1usize, 20, 60, 100] {
            for band in [None, Some(frames / 10)] {
                let (a, b) = (walk(frames, channels, 3), walk(frames, channels, 4));
                let mut dtw = Dtw::params().band(band).check().unwrap();
                let cells = dtw.cells(frames, frames).unwrap();
                g.throughput(Throughput::Elements(cells as u64));
                let id = format!(
                    "frames={frames}/channels={channels}/band={}",
                    band.map_or("full".into(), |b| b.to_string())
                );
                g.bench_with_input(BenchmarkId::new("distance", &id), &id, |bench, _| {
                    bench.iter(|| {
                        dtw.distance(black_box(a.view()), black_box(b.view()))
                            .unwrap()
                    })
                });
                if frames == 200 && channels == 60 {
                    g.bench_with_input(BenchmarkId::new("distance+path", &id), &id, |bench, _| {
                        bench.iter(|| dtw.align(black_box(a.view()), black_box(b.view())).unwrap())
                    });
                }
            }
        }
    }
    g.finish();
}

criterion_group!(benches, one_dimensional, multichannel);
criterion_main!(benches);
