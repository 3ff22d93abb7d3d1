//! `StyleStream`: a live stream of frames translated as the offline translation that keeps the input's timing
//! translates the whole take.

use std::sync::Arc;

use motionstyle_mocap::Clip;
use motionstyle_mocap::cycles::online::OnlineCycles;
use motionstyle_mocap::cycles::{Segmentation, segment};
use motionstyle_mocap::rotation::Quat;
use motionstyle_pipeline::{
    PipelineError, StreamLatency, StyleModel, StyleModelParams, StyleStream, Timing,
    TranslateOptions, translate_with_options,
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

/// The cycles the online detector keeps in `clip`, each with the frames whose pushes confirmed its first and
/// its last strike.
fn online_cycles(model: &StyleModel, clip: &Clip) -> Vec<(std::ops::Range<usize>, [usize; 2])> {
    let mut online = OnlineCycles::new(clip.skeleton(), clip.frame_time(), model.cycle_params())
        .expect("online");
    let (mut kept, mut confirmed) = (Vec::new(), Vec::new());
    for (f, row) in clip.motion().rows().into_iter().enumerate() {
        if let Some(strike) = online.push(row).expect("push") {
            if let Some((c, None)) = strike.cycle {
                let first = confirmed.iter().find(|(s, _)| *s == c.start).map(|p| p.1);
                kept.push((c.range(), [first.expect("its first strike was seen"), f]));
            }
            confirmed.push((strike.frame, f));
        }
    }
    kept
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
    let kept: Vec<_> = online_cycles(model, clip)
        .into_iter()
        .map(|c| c.0)
        .collect();
    // The stream's first cycle fades its change in: it is compared with none.
    let after_first = kept.get(1..).unwrap_or_default();
    interior
        .iter()
        .cloned()
        .partition(|r| after_first.contains(r))
}

/// The model's seam blend (the default).
const BLEND: usize = 4;

/// A take streamed and translated offline, compared.
#[derive(Debug, Default)]
struct Compared {
    /// Interior cycles cut alike by both detectors, and all interior cycles.
    alike: usize,
    interior: usize,
    /// The largest joint-angle difference (degrees) over the interior cycles cut alike, all their frames.
    worst: f64,
    /// The same over their frames that a [`StreamLatency::OneCycle`] stream gives their cycle's own change: from
    /// the confirmation of the cycle's first strike and a crossfade (twice the seam blend) to the seam blend
    /// before its end.
    worst_own: f64,
    /// The largest rotation of a joint from one frame to the next (degrees) where a [`StreamLatency::OneCycle`]
    /// stream's frames go from the previous cycle's change to their own: from a cycle's first strike to the end
    /// of the crossfade, for the cycles after the first.
    takeover_step: f64,
    /// The stream's largest delay, in frames.
    latency: usize,
    /// Over the kept cycles: the longest, and the longest span between the confirmations of a cycle's strikes.
    longest_cycle: usize,
    longest_span: usize,
}

impl Compared {
    fn add(&mut self, o: &Compared) {
        self.alike += o.alike;
        self.interior += o.interior;
        self.worst = self.worst.max(o.worst);
        self.worst_own = self.worst_own.max(o.worst_own);
        self.takeover_step = self.takeover_step.max(o.takeover_step);
        self.latency = self.latency.max(o.latency);
        self.longest_cycle = self.longest_cycle.max(o.longest_cycle);
        self.longest_span = self.longest_span.max(o.longest_span);
    }
}

/// `clip` streamed into `style` releasing frames as `latency` says and translated offline keeping its timing:
/// the comparison, the stream's output and the offline one.
fn compare(
    m: &Arc<StyleModel>,
    clip: &Clip,
    style: &str,
    latency: StreamLatency,
) -> (Compared, Clip, Clip) {
    let (out, delay, offline) = streamed_and_offline(m, clip, style, latency);
    assert_eq!(out.frames(), clip.frames());
    let (same, moved) = interior_cycles(m, clip);
    let kept = online_cycles(m, clip);
    let own: Vec<_> = same
        .iter()
        .filter_map(|r| kept.iter().find(|k| k.0 == *r))
        .map(|(r, [first, _])| first + 2 * BLEND..r.end - BLEND)
        .collect();
    let c = Compared {
        alike: same.len(),
        interior: same.len() + moved.len(),
        worst: worst_angle(&out, &offline, &same),
        worst_own: worst_angle(&out, &offline, &own),
        takeover_step: kept
            .iter()
            .skip(1)
            .map(|(r, [first, _])| largest_step(&out, r.start..first + 2 * BLEND + 1))
            .fold(0.0, f64::max),
        latency: delay,
        longest_cycle: kept.iter().map(|k| k.0.len()).max().unwrap_or(0),
        longest_span: kept.iter().map(|k| k.1[1] - k.1[0]).max().unwrap_or(0),
    };
    (c, out, offline)
}

/// `clip` streamed into `style` releasing frames as `latency` says (the output and the largest delay), and
/// translated offline keeping its timing.
fn streamed_and_offline(
    m: &Arc<StyleModel>,
    clip: &Clip,
    style: &str,
    latency: StreamLatency,
) -> (Clip, usize, Clip) {
    let mut s = StyleStream::new(Arc::clone(m), style, 1.0).expect("stream");
    s.set_latency(latency).expect("before the first frame");
    // The character's own bone offsets, as the offline translation has them.
    s.set_skeleton(clip.skeleton()).expect("the model's layout");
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

/// A stream whose frames leave once their cycle closed gives interior cycles the offline translation's frames; one
/// whose frames leave within a cycle gives them from the confirmation of their first strike on, and keeps its
/// delay within one cycle.
#[test]
fn a_streamed_walk_matches_the_offline_translation_that_keeps_its_timing() {
    let (m, test) = model();
    let mut by_mode = [Compared::default(), Compared::default()];
    for t in test.iter().filter(|t| t.style == "neutral") {
        for style in ["happy", "sad"] {
            for (k, mode) in [StreamLatency::CycleClosed, StreamLatency::OneCycle]
                .into_iter()
                .enumerate()
            {
                let (c, _, _) = compare(&m, &t.clip, style, mode);
                eprintln!("{} {style} {mode:?}: {c:?}", t.name);
                // Within one cycle: the longest span between the confirmations of a cycle's strikes.
                if mode == StreamLatency::OneCycle {
                    assert!(c.latency <= c.longest_span, "{c:?}");
                }
                by_mode[k].add(&c);
            }
        }
    }
    let [closed, early] = &by_mode;
    eprintln!("cycle closed: {closed:?}\none cycle: {early:?}");
    // Measured: 10 of 12 interior cycles cut alike. Frames leaving as their cycle closes: worst 0.76°, latency 43
    // frames. Leaving within one cycle: latency 33 frames (cycles of 32-34), worst 0.61° from the confirmation
    // of a cycle's first strike and the crossfade on, 14.2° before (the previous cycle's change there); the
    // largest frame-to-frame rotation where the change is taken over 23.52°, against 23.08° in the same frames
    // of the other stream.
    assert!(closed.alike * 6 >= closed.interior * 5, "{closed:?}");
    assert!(closed.worst < 1.0, "{closed:?}");
    assert!(early.worst_own < 1.0, "{early:?}");
    assert!(early.latency < closed.latency, "{early:?} {closed:?}");
    // Taking over the cycle's own change late makes no jump.
    assert!(
        early.takeover_step <= 1.05 * closed.takeover_step,
        "{early:?} {closed:?}"
    );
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
    // A skeleton without the model's last joint is not the model's layout.
    let joints = m.skeleton().joints();
    let fewer =
        motionstyle_mocap::Skeleton::new(joints[..joints.len() - 1].to_vec()).expect("skeleton");
    let other = s.set_skeleton(&fewer).unwrap_err();
    assert!(
        matches!(other, PipelineError::SkeletonMismatch { ref what } if what.contains("stream")),
        "{other}"
    );
    s.push(&input.motion().row(0).to_vec()).expect("push");
    let late = s.set_skeleton(m.skeleton()).unwrap_err();
    assert!(
        matches!(
            late,
            PipelineError::InvalidParameter {
                name: "skeleton",
                ..
            }
        ),
        "{late}"
    );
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
    let right = |clip: &Clip, style: &str| {
        usize::from(classify_style(&m, clip).expect("classify").style == style)
    };
    let mut by_mode = [Compared::default(), Compared::default()];
    let (mut streamed, mut offline_right, mut total) = ([0, 0], 0, 0);
    for t in test.iter().filter(|t| t.style == "normal") {
        for style in ["youthful", "elderly"] {
            for (k, mode) in [StreamLatency::CycleClosed, StreamLatency::OneCycle]
                .into_iter()
                .enumerate()
            {
                let (c, out, offline) = compare(&m, &t.clip, style, mode);
                if mode == StreamLatency::OneCycle {
                    offline_right += right(&offline, style);
                    total += 1;
                }
                streamed[k] += right(&out, style);
                by_mode[k].add(&c);
                let (late, what) = allocations_after_warm_up(&m, &t.clip, style, mode);
                assert!(late.is_empty(), "{}: {what}", t.name);
            }
        }
    }
    let [closed, early] = &by_mode;
    eprintln!(
        "recognised: streamed {streamed:?}/{total} (cycle closed, one cycle), offline (input timing) \
         {offline_right}/{total}\ncycle closed: {closed:?}\none cycle: {early:?}"
    );
    // Measured: 16/16 streamed (either way; 15/16 before the online length rule counted dropped cycles: one take
    // kept 1 cycle of 7) and 16/16 offline recognised; 60/74 interior cycles cut alike (58/74 before). Frames
    // leaving as their cycle closes: worst 0.64°, latency 44 frames. Leaving within one cycle: latency 34 frames
    // (cycles up to 35), worst 0.56° from the confirmation of a cycle's first strike and the crossfade on, 13.0°
    // before; the largest frame-to-frame rotation where the change is taken over 17.88° (17.70° in the same
    // frames of the other stream).
    assert!(closed.worst < 1.0, "{closed:?}");
    assert!(closed.alike * 4 >= closed.interior * 3, "{closed:?}");
    assert!(early.worst_own < 1.0, "{early:?}");
    assert!(
        early.takeover_step <= 1.05 * closed.takeover_step,
        "{early:?} {closed:?}"
    );
    for n in streamed {
        assert!(
            n as f64 >= offline_right as f64 - 0.1 * total as f64,
            "{streamed:?}"
        );
    }
    // Frames leaving as their cycle closes wait for the longest cycle, the strike's confirmation at 30 fps (a
    // 3-frame contact, signals smoothed over ±2 frames and differenced over ±1: 5 frames) and the seam (4 frames).
    assert!(closed.latency <= closed.longest_cycle + 5 + 4, "{closed:?}");
    assert!(early.latency <= early.longest_cycle, "{early:?}");
}

/// The frames of `clip`, streamed into `style` with `latency`, whose push and pulls allocate after the push that
/// closes the second cycle, but for those that close a cycle longer than every cycle before (its buffers grow,
/// as a vector's do, by doubling); and a description for a failure message.
fn allocations_after_warm_up(
    m: &Arc<StyleModel>,
    clip: &Clip,
    style: &str,
    latency: StreamLatency,
) -> (Vec<(usize, usize)>, String) {
    use motionstyle_testdata::counting::measure;
    let kept = online_cycles(m, clip);
    let mut s = StyleStream::new(Arc::clone(m), style, 1.0).expect("stream");
    s.set_latency(latency).expect("latency");
    let mut out = vec![0.0; s.channels()];
    let rows: Vec<Vec<f64>> = clip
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
            allocating.push((f, n));
        }
    }
    // The push that closes the second cycle: the confirmation of its last strike.
    let warm = kept.get(1).map_or(usize::MAX, |c| c.1[1]);
    let longer_than_before = |f: usize| {
        kept.iter()
            .enumerate()
            .any(|(k, c)| c.1[1] == f && kept[..k].iter().all(|b| b.0.len() < c.0.len()))
    };
    let what = format!(
        "{style} ({latency:?}): allocating frames (frame, allocations) {allocating:?}; cycles (range, [first \
         strike confirmed, last strike confirmed]) {kept:?}"
    );
    let late = allocating
        .into_iter()
        .filter(|&(f, _)| f > warm && !longer_than_before(f))
        .collect();
    (late, what)
}

/// Once two cycles have closed, no push or pull allocates, in either latency mode: the buffers of encoding,
/// warping, the networks, the lent changes, the seams and decoding are reused from piece to piece (they grow at
/// the first cycles, and again only for a cycle longer than any before).
#[test]
fn after_the_first_two_cycles_no_frame_allocates() {
    let (m, test) = model();
    for t in test.iter().filter(|t| t.style == "neutral") {
        assert!(online_cycles(&m, &t.clip).len() >= 4, "{}", t.name);
        for latency in [StreamLatency::OneCycle, StreamLatency::CycleClosed] {
            let (late, what) = allocations_after_warm_up(&m, &t.clip, "happy", latency);
            eprintln!("{}: {what}", t.name);
            assert!(late.is_empty(), "{}: {what}", t.name);
        }
    }
}

/// The largest rotation, over joints, between consecutive frames of `clip` within `frames` (degrees).
fn largest_step(clip: &Clip, frames: std::ops::Range<usize>) -> f64 {
    (frames.start.max(1)..frames.end.min(clip.frames()))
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
        largest_step(&happy, 0..usize::MAX),
        largest_step(&sad, 0..usize::MAX),
        largest_step(&faded, 0..usize::MAX),
        largest_step(&switched(0.0), 0..usize::MAX),
    ];
    eprintln!("largest frame-to-frame rotation (happy, sad, crossfaded, at once): {steps:.2?}");
    // Measured: 19.53° and 19.36° for the pure streams, 19.53° crossfaded over a second, 21.75° switched at once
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

/// A walk at 60 frames per second streamed through the 30 fps model (the stream told the frame time): the strike's
/// confirmation takes twice the frames, and a frame still leaves within one cycle, without a larger jump than
/// when frames wait for their cycle.
#[test]
fn a_faster_frame_rate_keeps_the_delay_within_a_cycle() {
    use motionstyle_synth::{Actor, Style, WalkParams};
    let (m, _) = model();
    let neutral = Style::require("neutral").expect("preset");
    let walk = WalkParams::new(Actor::random("sixty", 7), neutral)
        .fps(60.0)
        .cycles(5)
        .generate()
        .expect("walk");
    let kept = online_cycles(&m, &walk);
    let span = kept.iter().map(|k| k.1[1] - k.1[0]).max().unwrap_or(0);
    let mut seen = Vec::new();
    for mode in [StreamLatency::CycleClosed, StreamLatency::OneCycle] {
        let mut s = StyleStream::new(Arc::clone(&m), "happy", 1.0).expect("stream");
        s.set_frame_time(walk.frame_time())
            .expect("before the first frame");
        s.set_latency(mode).expect("before the first frame");
        let (out, latency) = stream(&mut s, &walk);
        assert_eq!(out.frames(), walk.frames());
        let step = largest_step(&out, 0..usize::MAX);
        eprintln!(
            "{mode:?}: {} cycles, the longest span between a cycle's confirmations {span} frames; latency \
             {latency}; largest frame-to-frame rotation {step:.2}° (input {:.2}°)",
            kept.len(),
            largest_step(&walk, 0..usize::MAX)
        );
        seen.push((latency, step));
    }
    // Measured: 5 cycles, span 69 frames; latency 82 (cycle closed) and 68 (one cycle); largest rotations 19.93°
    // and 19.89° (input 19.47°).
    let [(closed, closed_step), (early, early_step)] = seen[..] else {
        unreachable!("two modes")
    };
    assert!(early <= span && early < closed, "{seen:?} span {span}");
    assert!(early_step <= 1.05 * closed_step, "{seen:?}");
    // Interior cycles against the offline translation that keeps the timing, the feet placed on the model's
    // skeleton (the default) and on the walker's own (`set_skeleton`).
    let options = TranslateOptions::new().timing(Timing::Input);
    let offline = translate_with_options(&m, &walk, &[("happy", 1.0)], &options).expect("offline");
    let (same, moved) = interior_cycles(&m, &walk);
    let worst = |own: bool| {
        let mut s = StyleStream::new(Arc::clone(&m), "happy", 1.0).expect("stream");
        s.set_frame_time(walk.frame_time()).expect("frame time");
        s.set_latency(StreamLatency::CycleClosed).expect("latency");
        if own {
            s.set_skeleton(walk.skeleton()).expect("skeleton");
        }
        worst_angle(&stream(&mut s, &walk).0, &offline, &same)
    };
    let (model_skeleton, own) = (worst(false), worst(true));
    eprintln!(
        "interior cycles {same:?} (and {moved:?} cut otherwise): worst joint-angle difference from the offline \
         translation {model_skeleton:.2}° with the model's skeleton, {own:.2}° with the walker's"
    );
    // Measured: 4.79° with the model's skeleton (one strike found a frame early: the walker's legs are not the
    // training skeleton's), 0.00° with the walker's own.
    assert!(same.len() >= 3 && moved.is_empty(), "{same:?} {moved:?}");
    assert!(own < 1.0, "{own}");
}
