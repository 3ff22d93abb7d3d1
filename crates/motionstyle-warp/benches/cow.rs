//! COW over realistic sizes (30-300 frames × 1-100 channels, segment/slack pairs), and every warper through
//! the one `Warper` trait, the way a user benchmarks warping algorithms. Inputs are built outside the timed
//! closures. Also reference selection at a training set's size.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use motionstyle_warp::{Centering, Cow, CowAlignment, Dtw, Linear, Warper, select_reference};

mod common;
use common::walk;

fn cow_sizes(c: &mut Criterion) {
    let mut g = c.benchmark_group("cow");
    g.sample_size(10);
    for frames in [30usize, 100, 200, 300] {
        for channels in [1usize, 20, 60, 100] {
            for (segment, slack) in [(8usize, 2usize), (20, 3), (30, 5)] {
                if segment > frames {
                    continue;
                }
                for centering in [Centering::PerChannel, Centering::Global] {
                    let (t, x) = (walk(frames, channels, 1), walk(frames, channels, 2));
                    let mut cow = Cow::params(segment, slack)
                        .centering(centering)
                        .check()
                        .unwrap();
                    let mut out = CowAlignment::default();
                    let id = format!(
                        "frames={frames}/channels={channels}/segment={segment}/slack={slack}/{centering:?}"
                    );
                    g.bench_with_input(BenchmarkId::new("align", &id), &id, |bench, _| {
                        bench.iter(|| {
                            cow.align_into(black_box(t.view()), black_box(x.view()), &mut out)
                                .unwrap()
                        })
                    });
                }
            }
        }
    }
    g.finish();
}

fn any_warper(c: &mut Criterion) {
    let mut g = c.benchmark_group("warper");
    g.sample_size(10);
    let (t, x) = (walk(120, 60, 5), walk(120, 60, 6));
    let mut warpers: Vec<(&str, Box<dyn Warper>)> = vec![
        (
            "cow_seg15_slack2",
            Box::new(Cow::params(15, 2).check().unwrap()),
        ),
        ("dtw_full", Box::new(Dtw::params().check().unwrap())),
        (
            "dtw_band12",
            Box::new(Dtw::params().band(Some(12)).check().unwrap()),
        ),
        ("linear", Box::new(Linear)),
    ];
    for (name, w) in warpers.iter_mut() {
        g.bench_with_input(
            BenchmarkId::new("warp+apply", format!("{name}/frames=120/channels=60")),
            name,
            |bench, _| {
                bench.iter(|| {
                    w.warp(black_box(t.view()), black_box(x.view()))
                        .unwrap()
                        .apply(x.view())
                        .unwrap()
                })
            },
        );
    }
    g.finish();
}

/// Reference selection over a training set's gait cycles: 250 sequences of 28-32 frames × 60 channels (the
/// pairwise similarity costs `k²/2` dot products; every training run makes one).
fn reference(c: &mut Criterion) {
    let mut g = c.benchmark_group("reference");
    g.sample_size(10);
    let sequences: Vec<_> = (0..250).map(|k| walk(28 + k % 5, 60, k as u64)).collect();
    let views: Vec<_> = sequences.iter().map(|s| s.view()).collect();
    g.bench_function("select/sequences=250/frames=28-32/channels=60", |bench| {
        bench.iter(|| select_reference(black_box(&views)).unwrap().index)
    });
    g.finish();
}

criterion_group!(benches, cow_sizes, any_warper, reference);
criterion_main!(benches);
