//! `StyleStream`: a live stream of frames translated as the offline translation that keeps the input's timing
//! translates the whole take.

use std::sync::Arc;

use motionstyle_mocap::Clip;
use motionstyle_mocap::cycles::online::{OnlineCycles, Strike};
use motionstyle_mocap::cycles::{Segmentation, segment};
use motionstyle_mocap::rotation::Quat;
use motionstyle_pipeline::{
    PipelineError, StyleModel, StyleModelParams, StyleStream, Timing, TranslateOptions,
    translate_with_options,
};

use crate::synthetic;

/// The clip fed frame by frame as a live source would (pulling after every push), then finished: the output
/// frames, and the latency the stream reports.
pub fn stream(stream: &mut StyleStream, clip: &Clip) -> (Clip, usize) {
    stream_with(stream, clip, |_, _| {})
}

/// [`stream`], calling `before(frame, stream)` before each frame is pushed (to change the style mid-stream).
fn stream_with(
    stream: &mut StyleStream,
    clip: &Clip,
    mut before: impl FnMut(usize, &mut StyleStream),
) -> (Clip, usize) {
    let mut out = Vec::with_capacity(clip.motion().len());
    let mut frame = vec![0.0; stream.channels()];
    for (f, row) in clip.motion().rows().into_iter().enumerate() {
        before(f, stream);
        stream.push(&row.to_vec()).expect("push");
        while stream.pull(&mut frame).expect("pull") {
            out.extend_from_slice(&frame);
        }
    }
    stream.finish().expect("finish");
    while stream.pull(&mut frame).expect("pull") {
        out.extend_from_slice(&frame);
    }
    let motion = ndarray::Array2::from_shape_vec((out.len() / frame.len(), frame.len()), out)
        .expect("whole frames");
    (
        clip.with_motion(motion).expect("same shape"),
        stream.latency_frames(),
    )
}

/// Per joint with a full Euler order, the rotation angle (degrees) between the two clips' rotations at `frame`.
pub fn joint_angles(a: &Clip, b: &Clip, frame: usize) -> Vec<f64> {
    let sk = a.skeleton();
    let mut out = Vec::new();
    for (j, joint) in sk.joints().iter().enumerate() {
        let Some(order) = joint.rotation_order() else {
            continue;
        };
        let triple = |c: &Clip| {
            let cols: Vec<usize> = sk
                .channel_range(j)
                .zip(&joint.channels)
                .filter(|(_, k)| k.is_rotation())
                .map(|(c, _)| c)
                .collect();
            let m = c.motion();
            Quat::from_euler(
                order,
                [
                    m[[frame, cols[0]]],
                    m[[frame, cols[1]]],
                    m[[frame, cols[2]]],
                ],
            )
        };
        out.push((triple(a).conjugate() * triple(b)).angle().to_degrees());
    }
    out
}

/// The largest joint-angle difference between `a` and `b` over the frames of `ranges`.
pub fn worst_angle(a: &Clip, b: &Clip, ranges: &[std::ops::Range<usize>]) -> f64 {
    ranges
        .iter()
        .flat_map(|r| r.clone())
        .flat_map(|f| joint_angles(a, b, f))
        .fold(0.0, f64::max)
}

/// The offline cycles of `clip` but its first and last (the interior cycles, whose neighbours are cycles too),
/// split into those the online detector finds with the same first and last frame (after its first cycle), and
/// the others.
pub fn interior_cycles(
    model: &StyleModel,
    clip: &Clip,
) -> (Vec<std::ops::Range<usize>>, Vec<std::ops::Range<usize>>) {
    let rep = segment(clip, Segmentation::Cycles, model.cycle_params()).expect("segment");
    let all: Vec<_> = rep.cycles.iter().map(|c| c.range()).collect();
    let interior = all.get(1..all.len().saturating_sub(1)).unwrap_or_default();
    let mut online = OnlineCycles::new(clip.skeleton(), clip.frame_time(), model.cycle_params())
        .expect("online");
    let mut kept = Vec::new();
    for row in clip.motion().rows() {
        if let Some(Strike {
            cycle: Some((c, None)),
            ..
        }) = online.push(row).expect("push")
        {
            kept.push(c.range());
        }
    }
    // The stream's first cycle fades its change in: it is compared with none.
    let after_first = kept.get(1..).unwrap_or_default();
    interior
        .iter()
        .cloned()
        .partition(|r| after_first.contains(r))
}

/// `clip` streamed into `style` (the output and the latency), and translated offline keeping its timing.
fn streamed_and_offline(m: &Arc<StyleModel>, clip: &Clip, style: &str) -> (Clip, usize, Clip) {
    let mut s = StyleStream::new(Arc::clone(m), style, 1.0).expect("stream");
    let (out, latency) = stream(&mut s, clip);
    let options = TranslateOptions::new().timing(Timing::Input);
    let offline = translate_with_options(m, clip, &[(style, 1.0)], &options).expect("offline");
    (out, latency, offline)
}

/// The first neutral take of `takes`.
fn neutral(takes: &[motionstyle_pipeline::LabelledClip]) -> &Clip {
    &takes
        .iter()
        .find(|t| t.style == "neutral")
        .expect("a neutral take")
        .clip
}

fn model() -> (Arc<StyleModel>, Vec<motionstyle_pipeline::LabelledClip>) {
    let (train, test) = synthetic(&["neutral", "happy", "sad"], 11);
    let params = StyleModelParams::new().neutral(Some("neutral".into()));
    (Arc::new(params.fit(&train).expect("training")), test)
}

#[test]
fn a_streamed_walk_matches_the_offline_translation_that_keeps_its_timing() {
    let (m, test) = model();
    let mut worst: f64 = 0.0;
    let (mut alike, mut interior) = (0, 0);
    for t in test.iter().filter(|t| t.style == "neutral") {
        for style in ["happy", "sad"] {
            let (out, latency, offline) = streamed_and_offline(&m, &t.clip, style);
            assert_eq!(out.frames(), t.clip.frames());
            let (same, moved) = interior_cycles(&m, &t.clip);
            let w = worst_angle(&out, &offline, &same);
            let off = worst_angle(&out, &offline, &moved);
            eprintln!(
                "{} {style}: {} interior cycles cut alike, worst {w:.4}°; {} cut a frame apart, worst {off:.3}°; \
                 latency {latency} frames",
                t.name,
                same.len(),
                moved.len()
            );
            worst = worst.max(w);
            alike += same.len();
            interior += same.len() + moved.len();
        }
    }
    // Measured: 10 of 12 interior cycles cut alike, worst 0.76°.
    assert!(alike * 6 >= interior * 5, "{alike}/{interior}");
    assert!(worst < 1.0, "{worst}°");
}

#[test]
fn intensity_zero_passes_the_input_through() {
    let (m, test) = model();
    let input = neutral(&test);
    let mut s = StyleStream::new(m, "sad", 0.0).expect("stream");
    let (out, _) = stream(&mut s, input);
    let worst = (&out.motion() - &input.motion())
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(worst < 1e-8, "{worst}");
}

#[test]
fn streams_are_deterministic() {
    let (m, test) = model();
    let input = neutral(&test);
    let run = || {
        stream(
            &mut StyleStream::new(Arc::clone(&m), "happy", 0.8).expect("stream"),
            input,
        )
        .0
    };
    assert_eq!(run().motion(), run().motion());
}

#[test]
fn bad_frames_and_requests_are_typed_errors() {
    let (m, test) = model();
    let input = neutral(&test);
    let unknown = StyleStream::new(Arc::clone(&m), "angry", 1.0).unwrap_err();
    assert!(
        matches!(unknown, PipelineError::UnknownStyle { ref style, .. } if style == "angry"),
        "{unknown}"
    );
    let neutral = StyleStream::new(Arc::clone(&m), "neutral", 1.0).unwrap_err();
    assert!(
        matches!(neutral, PipelineError::UnknownStyle { .. }),
        "{neutral}"
    );
    let negative = StyleStream::new(Arc::clone(&m), "sad", -1.0).unwrap_err();
    assert!(
        matches!(
            negative,
            PipelineError::InvalidParameter {
                name: "intensity",
                ..
            }
        ),
        "{negative}"
    );
    let mut s = StyleStream::new(Arc::clone(&m), "sad", 1.0).expect("stream");
    let n = s.channels();
    let short = s.push(&vec![0.0; n - 1]).unwrap_err();
    assert!(
        matches!(short, PipelineError::InvalidParameter { name: "frame", ref reason } if reason.contains(&format!("expected {n} values"))),
        "{short}"
    );
    let mut nan = input.motion().row(0).to_vec();
    nan[3] = f64::NAN;
    let bad = s.push(&nan).unwrap_err();
    assert!(
        matches!(bad, PipelineError::InvalidParameter { name: "frame", ref reason } if reason.contains("channel 3")),
        "{bad}"
    );
    assert_eq!(s.frames_in(), 0);
    let mut small = vec![0.0; 2];
    let out = s.pull(&mut small).unwrap_err();
    assert!(
        matches!(out, PipelineError::InvalidParameter { name: "out", .. }),
        "{out}"
    );
    let blend = s.set_style("happy", 1.0, f64::NAN).unwrap_err();
    assert!(
        matches!(
            blend,
            PipelineError::InvalidParameter {
                name: "blend_seconds",
                ..
            }
        ),
        "{blend}"
    );
    s.push(&input.motion().row(0).to_vec()).expect("push");
    let late = s.set_frame_time(0.01).unwrap_err();
    assert!(
        matches!(
            late,
            PipelineError::InvalidParameter {
                name: "frame_time",
                ..
            }
        ),
        "{late}"
    );
    s.finish().expect("finish");
    let after = s.push(&input.motion().row(1).to_vec()).unwrap_err();
    assert!(
        matches!(after, PipelineError::InvalidParameter { name: "frame", ref reason } if reason.contains("finished")),
        "{after}"
    );
}

/// Held-out Bandai walks (dataset-2, every third take): streamed into youthful and elderly, they are recognised
/// as often as the offline translations that keep their timing, and match them on interior cycles cut alike.
#[test]
fn bandai_streams_are_recognised_as_often_as_offline_translations() {
    use motionstyle_mocap::dataset::{Dataset, DatasetSpec};
    use motionstyle_pipeline::{LabelledClip, classify_style};
    let Some(dir) = motionstyle_testdata::bandai() else {
        return;
    };
    let spec = DatasetSpec::new(&dir)
        .filter("subset=dataset-2".parse().expect("filter"))
        .filter("content=walk".parse().expect("filter"))
        .styles(&["normal", "youthful", "elderly"]);
    let all = LabelledClip::from_dataset(&Dataset::load(&spec).expect("load"));
    let number = |t: &LabelledClip| -> u32 {
        t.name
            .rsplit('_')
            .next()
            .and_then(|s| s.strip_suffix(".bvh"))
            .and_then(|s| s.parse().ok())
            .unwrap_or(0)
    };
    let (test, train): (Vec<_>, Vec<_>) =
        all.into_iter().partition(|t| number(t).is_multiple_of(3));
    let params = StyleModelParams::new().neutral(Some("normal".into()));
    let m = Arc::new(params.fit(&train).expect("train"));
    let (mut streamed, mut offline_right, mut total) = (0, 0, 0);
    let (mut worst, mut alike, mut interior, mut latency): (f64, usize, usize, usize) =
        (0.0, 0, 0, 0);
    // The latency bound: the longest cycle, the strike's confirmation at 30 fps (a 3-frame contact, signals
    // smoothed over ±2 frames and differenced over ±1: 5 frames) and the seam (4 frames).
    let mut longest = 0;
    for t in test.iter().filter(|t| t.style == "normal") {
        for style in ["youthful", "elderly"] {
            let (out, l, offline) = streamed_and_offline(&m, &t.clip, style);
            let (same, moved) = interior_cycles(&m, &t.clip);
            longest = same
                .iter()
                .chain(&moved)
                .map(|r| r.len())
                .fold(longest, usize::max);
            worst = worst.max(worst_angle(&out, &offline, &same));
            alike += same.len();
            interior += same.len() + moved.len();
            latency = latency.max(l);
            streamed += usize::from(classify_style(&m, &out).expect("classify").style == style);
            offline_right +=
                usize::from(classify_style(&m, &offline).expect("classify").style == style);
            total += 1;
        }
    }
    eprintln!(
        "streamed {streamed}/{total} recognised, offline (input timing) {offline_right}/{total}; \
         {alike}/{interior} interior cycles cut alike, worst {worst:.4}°; latency {latency} frames"
    );
    // Measured: 15/16 streamed and 16/16 offline recognised; 58/74 interior cycles cut alike, worst 0.64°;
    // latency 44 frames.
    assert!(worst < 1.0, "{worst}°");
    assert!(alike * 4 >= interior * 3, "{alike}/{interior}");
    assert!(streamed as f64 >= offline_right as f64 - 0.1 * total as f64);
    assert!(
        latency <= longest + 5 + 4,
        "latency {latency}, longest cycle {longest}"
    );
}

/// Only a frame that closes a piece (a cycle, or frames outside cycles after the first cycle) allocates: every
/// other push and pull allocates nothing (frames passed through before the first cycle included).
#[test]
fn frames_that_close_no_piece_allocate_nothing() {
    use motionstyle_testdata::counting::measure;
    let (m, test) = model();
    for t in test.iter().filter(|t| t.style == "neutral") {
        let mut s = StyleStream::new(Arc::clone(&m), "happy", 1.0).expect("stream");
        let mut out = vec![0.0; s.channels()];
        let rows: Vec<Vec<f64>> = t
            .clip
            .motion()
            .rows()
            .into_iter()
            .map(|r| r.to_vec())
            .collect();
        let mut allocating = Vec::new();
        for (f, row) in rows.iter().enumerate() {
            let (_, n, _) = measure(|| {
                s.push(row).expect("push");
                while s.pull(&mut out).expect("pull") {}
            });
            if n > 0 {
                allocating.push(f);
            }
        }
        let rep = segment(&t.clip, Segmentation::Cycles, m.cycle_params()).expect("segment");
        let what = format!(
            "{}: allocating frames {allocating:?}; offline strikes {:?}",
            t.name, rep.strikes
        );
        // One allocating frame per cycle: the one that confirms its closing strike, 5 frames after it at 30 fps.
        assert_eq!(allocating.len(), rep.cycles.len(), "{what}");
        for f in &allocating {
            assert!(rep.strikes.iter().any(|s| f.abs_diff(s + 5) <= 1), "{what}");
        }
    }
}

/// The largest rotation, over joints, between consecutive frames of `clip` (degrees).
fn largest_step(clip: &Clip) -> f64 {
    (1..clip.frames())
        .flat_map(|f| {
            let (a, b) = (
                clip.slice_frames(f - 1..f).expect("frame"),
                clip.slice_frames(f..f + 1).expect("frame"),
            );
            joint_angles(&a, &b, 0)
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_style_change_crossfades_without_a_jump_and_settles_on_the_new_style() {
    let (m, test) = model();
    let input = neutral(&test);
    let pure = |style: &str| {
        stream(
            &mut StyleStream::new(Arc::clone(&m), style, 1.0).expect("stream"),
            input,
        )
        .0
    };
    let (happy, sad) = (pure("happy"), pure("sad"));
    let half = input.frames() / 2;
    let switched = |blend: f64| {
        let mut s = StyleStream::new(Arc::clone(&m), "happy", 1.0).expect("stream");
        let change = |f: usize, s: &mut StyleStream| {
            if f == half {
                s.set_style("sad", 1.0, blend).expect("set_style");
            }
        };
        stream_with(&mut s, input, change).0
    };
    let faded = switched(1.0);
    let steps = [
        largest_step(&happy),
        largest_step(&sad),
        largest_step(&faded),
        largest_step(&switched(0.0)),
    ];
    eprintln!("largest frame-to-frame rotation (happy, sad, crossfaded, at once): {steps:.2?}");
    // Measured: 19.53° and 19.13° for the pure streams, 19.53° crossfaded over a second, 21.66° switched at once
    // (the bound tells the two apart).
    let pure = steps[0].max(steps[1]);
    assert!(
        steps[2] <= 1.05 * pure && steps[3] > 1.05 * pure,
        "{steps:?}"
    );
    // Frames pushed before the change are the happy stream's; the last cycle, pushed after the fade ended, is the
    // sad stream's (seams aside).
    let cycles = segment(input, Segmentation::Cycles, m.cycle_params())
        .expect("segment")
        .cycles;
    // From the first cycle to the change, less the 4 frames the seam after it blends.
    let before_change = cycles.first().expect("a cycle").start..half - 4;
    let settled = cycles.last().expect("a cycle").range();
    eprintln!("happy frames {before_change:?}, sad frames {settled:?}, change at {half}");
    assert!(
        before_change.len() > 20 && settled.start > half + 30,
        "{before_change:?} {settled:?}"
    );
    assert!(worst_angle(&faded, &happy, std::slice::from_ref(&before_change)) < 1e-9);
    let after_fade = settled.start + 4..settled.end - 4;
    assert!(worst_angle(&faded, &sad, std::slice::from_ref(&after_fade)) < 1e-9);
}
