//! Online gait cycles: the strikes a live stream finds against the offline segmentation of the same take.

use std::path::PathBuf;

use motionstyle_mocap::cycles::online::{OnlineCycles, Strike};
use motionstyle_mocap::cycles::{CycleParams, Segmentation, segment};
use motionstyle_mocap::{Clip, MocapError, bvh};

/// Every strike of `clip` pushed frame by frame, and the kept cycles.
fn online(clip: &Clip) -> (Vec<usize>, Vec<(usize, usize)>) {
    let mut det = OnlineCycles::new(clip.skeleton(), clip.frame_time(), &CycleParams::default())
        .expect("a detector");
    let mut strikes = Vec::new();
    let mut kept = Vec::new();
    for row in clip.motion().rows() {
        if let Some(Strike { frame, cycle }) = det.push(row).expect("push") {
            strikes.push(frame);
            if let Some((c, None)) = cycle {
                kept.push((c.start, c.end));
            }
        }
    }
    (strikes, kept)
}

/// Offline strikes matched by online ones: (matched, offline total, largest frame offset of a match).
fn matched(offline: &[usize], online: &[usize], within: usize) -> (usize, usize) {
    let mut n = 0;
    let mut worst = 0;
    for &s in offline {
        if let Some(d) = online
            .iter()
            .map(|&o| o.abs_diff(s))
            .min()
            .filter(|&d| d <= within)
        {
            n += 1;
            worst = worst.max(d);
        }
    }
    (n, worst)
}

#[test]
fn synthetic_walks_strike_online_where_they_strike_offline() {
    let takes = motionstyle_synth::SynthParams::new()
        .actors(3)
        .takes_per_style(1)
        .cycles_per_take(4)
        .generate()
        .unwrap();
    for t in &takes {
        let rep = segment(&t.clip, Segmentation::Cycles, &CycleParams::default()).unwrap();
        let (strikes, kept) = online(&t.clip);
        let what = format!(
            "{} {}: offline {:?}, online {strikes:?}",
            t.style, t.actor, rep.strikes
        );
        // Each take starts standing: a strike before the foot has first moved has no contact threshold yet
        // online, and thresholds from the first strides are a frame off. From the second second on, every
        // strike is found at its offline frame.
        let fps = 1.0 / t.clip.frame_time();
        let late = |from: usize| -> Vec<usize> {
            rep.strikes.iter().copied().filter(|&s| s >= from).collect()
        };
        assert_eq!(strikes.len(), late(fps as usize).len(), "{what}");
        assert_eq!(
            matched(&late(fps as usize), &strikes, 1).0,
            strikes.len(),
            "{what}"
        );
        let steady = late((2.0 * fps) as usize);
        assert!(steady.iter().all(|s| strikes.contains(s)), "{what}");
        // The offline kept cycles are all kept online (online keeps the acceleration cycle too, having no walking
        // speed yet to call it slow against).
        let offline: Vec<(usize, usize)> = rep.cycles.iter().map(|c| (c.start, c.end)).collect();
        let near = |a: &(usize, usize)| {
            kept.iter()
                .any(|k| k.0.abs_diff(a.0) <= 1 && k.1.abs_diff(a.1) <= 1)
        };
        assert!(
            offline.iter().all(near),
            "{what}: kept {kept:?}, offline {offline:?}"
        );
    }
}

#[test]
fn bandai_walks_strike_online_within_a_frame_of_offline() {
    let Some(dir) = motionstyle_testdata::shared("data/bandai-namco", "dataset-2") else {
        return;
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("dataset-2"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().contains("walk_"))
        .collect();
    files.sort();
    // Every walk: 175 takes of seven styles.
    let (mut strikes, mut found, mut worst) = (0, 0, 0);
    let (mut cycles, mut same_cycles) = (0, 0);
    // The take with the smallest share of its offline cycles kept online.
    let mut poorest = (f64::INFINITY, String::new());
    for f in &files {
        let clip = bvh::read_file(f).unwrap();
        let rep = segment(&clip, Segmentation::Cycles, &CycleParams::default()).unwrap();
        let (on, kept) = online(&clip);
        let (n, w) = matched(&rep.strikes, &on, 1);
        strikes += rep.strikes.len();
        found += n;
        worst = worst.max(w);
        let same = rep
            .cycles
            .iter()
            .filter(|c| {
                kept.iter()
                    .any(|k| k.0.abs_diff(c.start) <= 1 && k.1.abs_diff(c.end) <= 1)
            })
            .count();
        cycles += rep.cycles.len();
        same_cycles += same;
        let share = same as f64 / rep.cycles.len().max(1) as f64;
        if share < poorest.0 {
            poorest = (
                share,
                format!("{} ({same}/{})", f.display(), rep.cycles.len()),
            );
        }
    }
    eprintln!(
        "strikes {found}/{strikes} within {worst} frame(s); kept cycles {same_cycles}/{cycles}; fewest kept: \
         {}",
        poorest.1
    );
    // Measured: 1303/1360 strikes within a frame, 1124/1184 kept cycles the same to a frame at each end, and at
    // least 5 of 7 in every take. Before the length rule counted dropped cycles: 1115/1184, none of 5 in
    // `masculine_012` and of 7 in `normal_009` (a spurious strike in its first second made a 23-frame cycle the
    // median that the 33-frame cycles after it failed, to the end of the take).
    assert!(found as f64 >= 0.95 * strikes as f64);
    assert!(same_cycles as f64 >= 0.945 * cycles as f64);
    assert!(poorest.0 >= 0.5, "{}", poorest.1);
    assert!(worst <= 1);
}

#[test]
fn pushing_frames_allocates_nothing() {
    let clip = crate::walker();
    let mut det =
        OnlineCycles::new(clip.skeleton(), clip.frame_time(), &CycleParams::default()).unwrap();
    let motion = clip.motion();
    let (strikes, allocations, _) = crate::counting::measure(|| {
        motion
            .rows()
            .into_iter()
            .filter(|r| det.push(r.view()).unwrap().is_some())
            .count()
    });
    assert!(strikes >= 4, "{strikes} strikes");
    assert_eq!(allocations, 0);
}

#[test]
fn bad_frames_are_typed_errors_and_change_nothing() {
    let clip = crate::walker();
    let mut det =
        OnlineCycles::new(clip.skeleton(), clip.frame_time(), &CycleParams::default()).unwrap();
    let n = clip.skeleton().num_channels();
    let short = vec![0.0; n - 1];
    let err = det.push(ndarray::ArrayView1::from(&short)).unwrap_err();
    assert!(
        matches!(err, MocapError::ChannelMismatch { expected, got } if expected == n && got == n - 1),
        "{err}"
    );
    let mut nan = clip.motion().row(0).to_vec();
    nan[5] = f64::NAN;
    let err = det.push(ndarray::ArrayView1::from(&nan)).unwrap_err();
    assert!(
        matches!(
            err,
            MocapError::NonFinite {
                frame: 0,
                channel: 5
            }
        ),
        "{err}"
    );
    assert_eq!(det.frames(), 0);
    let err = OnlineCycles::new(clip.skeleton(), 0.0, &CycleParams::default()).unwrap_err();
    assert!(
        matches!(
            err,
            MocapError::InvalidParameter {
                name: "frame_time",
                ..
            }
        ),
        "{err}"
    );
}

/// Walking in place (the root's horizontal position frozen from the middle of the take on) is what the
/// start-and-stop rule drops. Online it compares each cycle's progress, from the body's centroid at its two
/// strikes, with the recent accepted cycles': the cycles walked in place are dropped as slow, and the median
/// they are compared with is the root's walking speed over the cycles kept before.
#[test]
fn cycles_walked_in_place_are_dropped_as_slow_online() {
    use motionstyle_mocap::cycles::DropReason;
    let mut clip = motionstyle_synth::SynthParams::new()
        .actors(1)
        .takes_per_style(1)
        .cycles_per_take(8)
        .styles(&["neutral"])
        .generate()
        .unwrap()
        .remove(0)
        .clip;
    let params = CycleParams::default();
    let sk = clip.skeleton().clone();
    let horizontal: Vec<usize> = sk
        .channel_range(0)
        .zip(&sk.joint(0).channels)
        // The default up axis is Y.
        .filter(|(_, k)| k.is_position() && k.axis() != 1)
        .map(|(c, _)| c)
        .collect();
    assert_eq!(horizontal.len(), 2);
    let (frames, freeze) = (clip.frames(), clip.frames() / 2);
    let walked = clip.motion().to_owned();
    for &c in &horizontal {
        let held = walked[[freeze, c]];
        clip.motion_mut()
            .column_mut(c)
            .slice_mut(ndarray::s![freeze..])
            .fill(held);
    }
    let fps = 1.0 / clip.frame_time();
    let root_speed = |a: usize, b: usize| {
        let d = [0, 1].map(|i| walked[[b, horizontal[i]]] - walked[[a, horizontal[i]]]);
        d[0].hypot(d[1]) * fps / (b - a) as f64
    };
    let mut det = OnlineCycles::new(&sk, clip.frame_time(), &params).unwrap();
    let (mut kept_speeds, mut slow, mut in_place) = (Vec::new(), 0, 0);
    for row in clip.motion().rows() {
        let Some(Strike {
            cycle: Some((c, verdict)),
            ..
        }) = det.push(row).unwrap()
        else {
            continue;
        };
        if c.end <= freeze {
            assert_eq!(verdict, None, "cycle {c:?} before the freeze");
            kept_speeds.push(root_speed(c.start, c.end));
        }
        if c.start >= freeze {
            in_place += 1;
            if let Some(DropReason::Slow { speed, median }) = verdict {
                slow += 1;
                assert!(
                    speed < 0.02 * median,
                    "cycle {c:?}: {speed} against {median}"
                );
                let mut s = kept_speeds.clone();
                s.sort_by(f64::total_cmp);
                let root = s[s.len() / 2];
                assert!(
                    (median / root - 1.0).abs() < 0.005,
                    "median {median}, the root's {root} (frames {frames})"
                );
            }
        }
    }
    assert!(
        kept_speeds.len() >= 2 && in_place >= 2,
        "{kept_speeds:?}, {in_place}"
    );
    assert_eq!(slow, in_place);
}
