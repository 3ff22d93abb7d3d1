//! What a motion file holds and its gait cycles, as `motionstyle inspect` and `motionstyle cycles` print them
//! (the JSON documents are these types serialised).

use motionstyle_mocap::cycles::{
    Cycle, CycleMethod, CycleParams, CycleReport, Segmentation, segment,
};
use motionstyle_mocap::rotation::EulerOrder;
use motionstyle_mocap::{Clip, Joint};
use serde::Serialize;

/// One joint of [`ClipInfo::skeleton`].
#[derive(Serialize)]
pub struct JointInfo<'a> {
    /// Its name.
    pub name: &'a str,
    /// Its parent's name (`None` for a root).
    pub parent: Option<&'a str>,
    /// Offset from the parent.
    pub offset: [f64; 3],
    /// Its channels, by their BVH names.
    pub channels: Vec<&'static str>,
    /// The order of its rotation channels (`ZXY`...), when it has some.
    pub rotation_order: Option<&'static str>,
    /// Its End Site's offset, when it has one.
    pub end_site: Option<[f64; 3]>,
}

/// What a motion file holds (`motionstyle inspect`).
#[derive(Serialize)]
pub struct ClipInfo<'a> {
    /// The file, as named by the user.
    pub file: String,
    /// Joints.
    pub joints: usize,
    /// Channels.
    pub channels: usize,
    /// Frames.
    pub frames: usize,
    /// Seconds per frame.
    pub frame_time: f64,
    /// Frames per second.
    pub fps: f64,
    /// Seconds.
    pub duration_s: f64,
    /// The automatic segmentation: the gait cycles, or the whole clip when there is none.
    pub cycles: Vec<Cycle>,
    /// Whether `cycles` is the whole clip.
    pub whole_clip: bool,
    /// How the cycles were found.
    pub cycle_method: CycleMethod,
    /// `None`, or why no cycles could be looked for (then `cycles` is the whole clip).
    pub cycle_note: Option<String>,
    /// Every joint, parents first.
    pub skeleton: Vec<JointInfo<'a>>,
}

fn joint_info<'a>(clip: &'a Clip, j: &'a Joint) -> JointInfo<'a> {
    JointInfo {
        name: &j.name,
        parent: j.parent.map(|p| clip.skeleton().joint(p).name.as_str()),
        offset: j.offset,
        channels: j.channels.iter().map(|k| k.bvh_name()).collect(),
        rotation_order: j.rotation_order().map(EulerOrder::name),
        end_site: j.end_site,
    }
}

/// The vertical axis named by `--up-axis`: `x`, `y` or `z` (any case) as 0, 1 or 2.
///
/// # Errors
/// What was expected and what was given, for the option parser to show.
pub fn parse_up_axis(s: &str) -> std::result::Result<usize, String> {
    match s.to_ascii_lowercase().as_str() {
        "x" => Ok(0),
        "y" => Ok(1),
        "z" => Ok(2),
        _ => Err(format!("expected x, y or z, got `{s}`")),
    }
}

/// What `clip` (read from `file`) holds, its cycles found with `params`. A clip without a recognisable left foot
/// is still a valid clip: the note says why there are no cycles, and the whole clip is one.
pub fn inspect<'a>(file: String, clip: &'a Clip, params: &CycleParams) -> ClipInfo<'a> {
    let (cycles, whole_clip, cycle_method, cycle_note) =
        match segment(clip, Segmentation::Auto, params) {
            Ok(r) => (r.cycles, r.whole_clip, r.method, None),
            Err(e) => {
                let whole = (clip.frames() > 0).then_some(Cycle {
                    start: 0,
                    end: clip.frames(),
                });
                (
                    whole.into_iter().collect(),
                    true,
                    CycleMethod::Whole,
                    Some(e.to_string()),
                )
            }
        };
    let sk = clip.skeleton();
    ClipInfo {
        file,
        joints: sk.len(),
        channels: sk.num_channels(),
        frames: clip.frames(),
        frame_time: clip.frame_time(),
        fps: clip.fps(),
        duration_s: clip.duration(),
        cycles,
        whole_clip,
        cycle_method,
        cycle_note,
        skeleton: sk.joints().iter().map(|j| joint_info(clip, j)).collect(),
    }
}

/// Dropped cycles per reason.
#[derive(Serialize)]
pub struct DroppedCounts {
    /// Implausible durations.
    pub duration: usize,
    /// Starts and stops (slow cycles).
    pub slow: usize,
    /// Length outliers.
    pub length: usize,
}

impl From<&CycleReport> for DroppedCounts {
    fn from(r: &CycleReport) -> Self {
        let [duration, slow, length] = r.dropped_counts();
        Self {
            duration,
            slow,
            length,
        }
    }
}

/// The gait cycles of a file (`motionstyle cycles --json`).
#[derive(Serialize)]
pub struct CycleSummary<'a> {
    /// The file, as named by the user.
    pub file: String,
    /// Its frame rate.
    pub fps: f64,
    /// The segmentation asked for.
    pub segmentation: Segmentation,
    /// The cycles, strikes and dropped cycles.
    #[serde(flatten)]
    pub report: &'a CycleReport,
    /// Dropped cycles per reason.
    pub dropped_counts: DroppedCounts,
}

/// Human-readable lines about a segmentation (`motionstyle cycles`): how the cycles were found, one line per
/// cycle with its frames and seconds at `fps`, then what was dropped.
pub fn describe_cycles(report: &CycleReport, fps: f64) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let how = match report.method {
        CycleMethod::FootStrikes => "left foot strikes",
        CycleMethod::HipFlexion => "left hip flexion peaks",
        CycleMethod::Whole => "no detection",
    };
    let _ = writeln!(
        s,
        "{} cycle(s){} from {how} ({} strikes)",
        report.cycles.len(),
        if report.whole_clip {
            " (the whole clip)"
        } else {
            ""
        },
        report.strikes.len()
    );
    for (i, c) in report.cycles.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {:>3}: frames {:>5}..{:<5} {:>4} frames  {:.2} s",
            i + 1,
            c.start,
            c.end,
            c.len(),
            c.len() as f64 / fps
        );
    }
    let [d, sl, l] = report.dropped_counts();
    if d + sl + l > 0 {
        let _ = writeln!(
            s,
            "  dropped: {sl} start/stop (slow), {l} length outlier(s), {d} implausible duration(s)"
        );
    }
    s
}

impl ClipInfo<'_> {
    /// The information as `motionstyle inspect` prints it: the counts, one line per joint, then the cycles.
    pub fn text(&self) -> String {
        let info = self;
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "{}", info.file);
        let _ = writeln!(
            s,
            "  {} joints, {} channels, {} frames at {:.3} fps ({} s per frame), {:.2} s",
            info.joints, info.channels, info.frames, info.fps, info.frame_time, info.duration_s
        );
        for j in &info.skeleton {
            let _ = writeln!(
                s,
                "  {:<24} parent {:<20} {:>2} channels{}{}",
                j.name,
                j.parent.unwrap_or("-"),
                j.channels.len(),
                j.rotation_order
                    .map(|o| format!(", order {o}"))
                    .unwrap_or_default(),
                if j.end_site.is_some() {
                    ", End Site"
                } else {
                    ""
                }
            );
        }
        if info.whole_clip {
            let _ = writeln!(
                s,
                "  no complete gait cycle: the whole clip is one sequence"
            );
        } else {
            let lens: Vec<String> = info.cycles.iter().map(|c| c.len().to_string()).collect();
            let _ = writeln!(
                s,
                "  {} gait cycles, lengths {} frames",
                info.cycles.len(),
                lens.join(" ")
            );
        }
        if let Some(n) = &info.cycle_note {
            let _ = writeln!(s, "  ({n})");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_synthetic_walk_has_its_cycles_and_a_footless_clip_a_note() {
        let takes = motionstyle_synth::SynthParams::new()
            .styles(&["neutral"])
            .actors(1)
            .takes_per_style(1)
            .generate()
            .unwrap();
        let clip = &takes[0].clip;
        let info = inspect("walk.bvh".into(), clip, &CycleParams::default());
        assert_eq!(info.joints, clip.skeleton().len());
        assert_eq!(info.frames, clip.frames());
        assert!(
            !info.whole_clip && info.cycles.len() >= 3,
            "{:?}",
            info.cycles
        );
        assert!(info.cycle_note.is_none());
        assert_eq!(info.skeleton[0].parent, None);
        let footless = inspect(
            "walk.bvh".into(),
            clip,
            &CycleParams::default().left_foot("Nose"),
        );
        assert!(footless.whole_clip);
        assert_eq!(
            footless.cycles,
            [Cycle {
                start: 0,
                end: clip.frames()
            }]
        );
        assert!(footless.cycle_note.is_some_and(|n| n.contains("Nose")));
    }
}
