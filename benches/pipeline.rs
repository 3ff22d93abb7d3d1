//! A model fitted to real walks (Bandai dataset-2: normal, youthful and elderly, neutral `normal`), fitted once
//! outside the timed closures: classify one gait cycle, translate one gait cycle, classify and translate a
//! 4-cycle take, and train on a small subset. File parsing is never timed: the clips are cut in memory to cycles
//! the model's own segmentation found. Run with `cargo bench -p motionstyle --bench pipeline`; without
//! `../shared/data` it prints why it skips and registers nothing (under `MOTIONSTYLE_REQUIRE_DATA=1` it fails).
//!
//! The issue-15 targets these figures are judged on: classify ≤ 100 µs and translate ≤ 50 µs per cycle
//! (`classify_session_*` classifies through one reused `ClassifySession` and verdict, and `translate_session_*`
//! translates through one reused `TranslateSession`, as a caller handling clip after clip would). The `bandai_stream` group streams a whole neutral take frame by frame through a
//! `StyleStream` (created, fed, finished and drained in each iteration), with each `StreamLatency`; its rate is
//! frames per second, the issue-17 target ≤ 5 µs per frame.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motionstyle::mocap::dataset::{Dataset, DatasetSpec};
use motionstyle::{
    ClassifySession, Clip, ClipClassification, LabelledClip, StreamLatency, StyleModel,
    StyleModelParams, StyleStream, TranslateOptions, TranslateSession, classify_style,
    translate_style,
};

/// The styles the model knows; the first is the neutral one the translations start from.
const STYLES: [&str; 3] = ["normal", "youthful", "elderly"];
/// The style the benches translate into.
const TARGET: &str = "elderly";
/// Takes per style in the training bench's subset.
const TRAIN_TAKES_PER_STYLE: usize = 4;

/// The shared Bandai data, or `None` (skipping, or failing under `MOTIONSTYLE_REQUIRE_DATA=1`) when absent.
fn data_dir() -> Option<PathBuf> {
    motionstyle_testdata::bandai()
}

fn walks(dir: &Path) -> Vec<LabelledClip> {
    let spec = DatasetSpec::new(dir)
        .filter("subset=dataset-2".parse().expect("filter"))
        .filter("content=walk".parse().expect("filter"))
        .styles(&STYLES);
    LabelledClip::from_dataset(&Dataset::load(&spec).expect("load the Bandai walks"))
}

/// The first `per_style` takes of each style, in table order.
fn subset(takes: &[LabelledClip], per_style: usize) -> Vec<LabelledClip> {
    STYLES
        .iter()
        .flat_map(|s| takes.iter().filter(move |t| t.style == *s).take(per_style))
        .cloned()
        .collect()
}

/// A neutral take cut in memory to its first `cycles` gait cycles as the model segments it (from the first
/// cycle's start to the last one's end), with the number of sequences `classify_style` then finds in it.
fn cut(model: &StyleModel, takes: &[LabelledClip], cycles: usize) -> (Clip, usize) {
    for t in takes.iter().filter(|t| t.style == STYLES[0]) {
        let (seqs, whole) = model.sequences(&t.clip).expect("sequences");
        if whole || seqs.len() < cycles {
            continue;
        }
        let range = seqs[0].range.start..seqs[cycles - 1].range.end;
        let clip = t.clip.slice_frames(range.clone()).expect("cut");
        let c = classify_style(model, &clip).expect("classify the cut");
        eprintln!(
            "{cycles}-cycle clip: frames {range:?} of {} ({} frames); classify finds {} sequence(s){}, says {}",
            t.name,
            clip.frames(),
            c.cycles.len(),
            if c.whole_clip { " (whole clip)" } else { "" },
            c.style
        );
        return (clip, c.cycles.len());
    }
    panic!("no {} take with {cycles} gait cycles", STYLES[0]);
}

fn pipeline(c: &mut Criterion) {
    let Some(dir) = data_dir() else { return };
    let takes = walks(&dir);
    let params = StyleModelParams::new().neutral(Some(STYLES[0].into()));
    let model = params.fit(&takes).expect("fit the model");
    let (one, one_sequences) = cut(&model, &takes, 1);
    let (four, four_sequences) = cut(&model, &takes, 4);

    let mut g = c.benchmark_group("bandai_fitted_model");
    g.sample_size(50);
    for (name, clip, sequences) in [
        ("1_cycle", &one, one_sequences),
        ("4_cycles", &four, four_sequences),
    ] {
        // Elements = the sequences classify votes on: criterion's rate is then cycles per second.
        g.throughput(Throughput::Elements(sequences as u64));
        g.bench_function(format!("classify_{name}_{}_frames", clip.frames()), |b| {
            b.iter(|| classify_style(black_box(&model), black_box(clip)).expect("classify"))
        });
        // A caller classifying clip after clip: one session and one verdict reused.
        g.bench_function(
            format!("classify_session_{name}_{}_frames", clip.frames()),
            |b| {
                let mut session = ClassifySession::new(&model).expect("session");
                let mut out = ClipClassification::default();
                b.iter(|| {
                    session
                        .classify_into(black_box(&model), black_box(clip), &mut out)
                        .expect("classify");
                    out.cycles.len()
                })
            },
        );
        g.bench_function(format!("translate_{name}_{}_frames", clip.frames()), |b| {
            b.iter(|| {
                translate_style(black_box(&model), black_box(clip), TARGET, 1.0).expect("translate")
            })
        });
        // A caller translating clip after clip: one session reused.
        g.bench_function(
            format!("translate_session_{name}_{}_frames", clip.frames()),
            |b| {
                let mut session = TranslateSession::new(&model).expect("session");
                let options = TranslateOptions::new();
                b.iter(|| {
                    session
                        .translate(
                            black_box(&model),
                            black_box(clip),
                            &[(TARGET, 1.0)],
                            &options,
                        )
                        .expect("translate")
                })
            },
        );
    }
    g.finish();

    let model = std::sync::Arc::new(model);
    let take = &takes
        .iter()
        .find(|t| t.style == STYLES[0])
        .expect("a neutral take")
        .clip;
    let frames: Vec<Vec<f64>> = take
        .motion()
        .rows()
        .into_iter()
        .map(|r| r.to_vec())
        .collect();
    let mut g = c.benchmark_group("bandai_stream");
    g.sample_size(20);
    g.throughput(Throughput::Elements(frames.len() as u64));
    for (name, latency) in [
        ("one_cycle", StreamLatency::OneCycle),
        ("cycle_closed", StreamLatency::CycleClosed),
    ] {
        g.bench_function(format!("stream_{}_frames_{name}", frames.len()), |b| {
            let mut out = vec![0.0; take.skeleton().num_channels()];
            b.iter(|| {
                let mut s =
                    StyleStream::new(std::sync::Arc::clone(&model), TARGET, 1.0).expect("stream");
                s.set_latency(latency).expect("before the first frame");
                for f in &frames {
                    s.push(black_box(f)).expect("push");
                    while s.pull(&mut out).expect("pull") {}
                }
                s.finish().expect("finish");
                while s.pull(&mut out).expect("pull") {}
                s.frames_out()
            })
        });
    }
    g.finish();

    let small = subset(&takes, TRAIN_TAKES_PER_STYLE);
    let mut g = c.benchmark_group("bandai_train");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(20));
    g.bench_function(format!("train_{}_takes_3_styles", small.len()), |b| {
        b.iter(|| black_box(&params).fit(black_box(&small)).expect("fit"))
    });
    g.finish();
}

criterion_group!(benches, pipeline);
criterion_main!(benches);
