//! `motionstyle inspect FILE [--asf F] [--json] [--left-foot NAME] [--up-axis y]`: what a motion file holds.
//!
//! `--json` prints one object: `{"file", "joints" (count), "channels" (count), "frames", "frame_time", "fps",
//! "duration_s", "cycles": [{"start", "end"}], "whole_clip", "cycle_method", "cycle_note", "skeleton": [{"name",
//! "parent", "offset", "channels", "rotation_order", "end_site"}]}`. `cycles` is the automatic segmentation (the
//! gait cycles, or the whole clip when there is none, `whole_clip` saying which); `cycle_note` is `null`, or says
//! why no cycles could be looked for (e.g. no joint looks like a left foot), in which case `cycles` is the whole
//! clip.

use motionstyle::mocap::cycles::{Cycle, CycleMethod, Segmentation, segment};
use motionstyle::mocap::rotation::EulerOrder;
use motionstyle::mocap::{Clip, Joint};
use serde::Serialize;

use super::cycles::{Detection, Input};

/// Arguments of `motionstyle inspect`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: Input,
    #[command(flatten)]
    detection: Detection,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct JointInfo<'a> {
    name: &'a str,
    parent: Option<&'a str>,
    offset: [f64; 3],
    channels: Vec<&'static str>,
    rotation_order: Option<&'static str>,
    end_site: Option<[f64; 3]>,
}

#[derive(Serialize)]
struct Info<'a> {
    file: String,
    joints: usize,
    channels: usize,
    frames: usize,
    frame_time: f64,
    fps: f64,
    duration_s: f64,
    cycles: Vec<Cycle>,
    whole_clip: bool,
    cycle_method: CycleMethod,
    cycle_note: Option<String>,
    skeleton: Vec<JointInfo<'a>>,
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

/// Runs the command.
///
/// # Errors
/// When the file cannot be read or parsed (the message names the file and line).
pub fn run(args: Args) -> anyhow::Result<()> {
    let clip = args.input.read()?;
    // A file without a recognisable left foot is still a valid file: say why there are no cycles, don't fail.
    let (cycles, whole_clip, method, note) =
        match segment(&clip, Segmentation::Auto, &args.detection.params()) {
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
    let info = Info {
        file: args.input.name(),
        joints: sk.len(),
        channels: sk.num_channels(),
        frames: clip.frames(),
        frame_time: clip.frame_time(),
        fps: clip.fps(),
        duration_s: clip.duration(),
        cycles,
        whole_clip,
        cycle_method: method,
        cycle_note: note,
        skeleton: sk.joints().iter().map(|j| joint_info(&clip, j)).collect(),
    };
    if args.json {
        crate::out::json(&info, true)
    } else {
        crate::out::print(&text(&info))
    }
}

fn text(info: &Info<'_>) -> String {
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
