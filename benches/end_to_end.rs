//! End to end on a fitted model: classify one take, translate one take (synthetic walkers, built outside the
//! timed closures). Run with `cargo bench -p motionstyle --bench end_to_end`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use motionstyle::synth::SynthParams;
use motionstyle::{LabelledClip, StyleModelParams, classify_style, translate_style};

fn takes() -> Vec<LabelledClip> {
    SynthParams::new()
        .generate()
        .expect("synthetic walkers")
        .into_iter()
        .map(LabelledClip::from)
        .collect()
}

fn end_to_end(c: &mut Criterion) {
    let takes = takes();
    let model = StyleModelParams::new()
        .neutral(Some("neutral".into()))
        .fit(&takes)
        .expect("model");
    let walk = &takes
        .iter()
        .find(|t| t.style == "neutral")
        .expect("a neutral take")
        .clip;
    let mut g = c.benchmark_group("fitted_model");
    g.sample_size(20);
    g.bench_function(format!("classify_take_{}_frames", walk.frames()), |b| {
        b.iter(|| classify_style(black_box(&model), black_box(walk)).expect("classify"))
    });
    g.bench_function(format!("translate_take_{}_frames", walk.frames()), |b| {
        b.iter(|| {
            translate_style(black_box(&model), black_box(walk), "sad", 1.0).expect("translate")
        })
    });
    g.finish();
    c.bench_function("train_45_synthetic_takes", |b| {
        b.iter(|| StyleModelParams::new().fit(black_box(&takes)).expect("fit"))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = end_to_end
}
criterion_main!(benches);
