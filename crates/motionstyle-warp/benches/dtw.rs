//! DTW over realistic sizes: 1-D full grids up to 10 000 frames, multichannel walk cycles (30-300 frames ×
//! 1-100 channels), full and banded; and, side by side in one group (`dtw_1d_peers`), a Rust peer on the same
//! 1-D inputs and band: `augurs-dtw` (1-D only, so it has no multichannel rows). Inputs are built outside the
//! timed closures. Run with `cargo bench -p motionstyle-warp --bench dtw -- dtw_1d_peers` for the peers alone.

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

/// Ours and `augurs-dtw` on the same 1-D random walks, full grid and a Sakoe-Chiba band of n/10 (augurs' window
/// `w` allows `|i − j| ≤ w`, as our band does). Both return √(smallest accumulated squared difference); the setup
/// asserts they agree before anything is timed, so the ratio compares one problem.
fn one_dimensional_peers(c: &mut Criterion) {
    let mut g = c.benchmark_group("dtw_1d_peers");
    g.sample_size(10);
    for n in [100usize, 1000, 10_000] {
        let (a, b) = (walk(n, 1, 1), walk(n, 1, 2));
        let (a, b) = (a.column(0).to_vec(), b.column(0).to_vec());
        for band in [None, Some(n / 10)] {
            let mut ours = Dtw::params().band(band).check().unwrap();
            let peer = match band {
                None => augurs_dtw::Dtw::euclidean(),
                Some(w) => augurs_dtw::Dtw::euclidean().with_window(w),
            };
            let (d_ours, d_peer) = (ours.distance_1d(&a, &b).unwrap(), peer.distance(&a, &b));
            assert!(
                (d_ours - d_peer).abs() <= 1e-9 * d_ours.max(1.0),
                "n={n} band={band:?}: motionstyle {d_ours} != augurs-dtw {d_peer}"
            );
            g.throughput(Throughput::Elements(ours.cells(n, n).unwrap() as u64));
            let id = format!(
                "n={n}/band={}",
                band.map_or("full".into(), |b| b.to_string())
            );
            g.bench_with_input(BenchmarkId::new("motionstyle", &id), &id, |bench, _| {
                bench.iter(|| ours.distance_1d(black_box(&a), black_box(&b)).unwrap())
            });
            g.bench_with_input(BenchmarkId::new("augurs-dtw", &id), &id, |bench, _| {
                bench.iter(|| peer.distance(black_box(&a), black_box(&b)))
            });
        }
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

criterion_group!(
    benches,
    one_dimensional,
    one_dimensional_peers,
    multichannel
);
criterion_main!(benches);
