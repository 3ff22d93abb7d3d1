//! `motionstyle inspect FILE [--asf F] [--json] [--left-foot NAME] [--up-axis y]`: what a motion file holds.
//!
//! `--json` prints one object: `{"file", "joints" (count), "channels" (count), "frames", "frame_time", "fps",
//! "duration_s", "cycles": [{"start", "end"}], "whole_clip", "cycle_method", "cycle_note", "skeleton": [{"name",
//! "parent", "offset", "channels", "rotation_order", "end_site"}]}`. `cycles` is the automatic segmentation (the
//! gait cycles, or the whole clip when there is none, `whole_clip` saying which); `cycle_note` is `null`, or says
//! why no cycles could be looked for (e.g. no joint looks like a left foot), in which case `cycles` is the whole
//! clip.

use motionstyle::experiments::inspect::inspect;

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

/// Runs the command.
///
/// # Errors
/// When the file cannot be read or parsed (the message names the file and line).
pub fn run(args: Args) -> anyhow::Result<()> {
    let clip = args.input.read()?;
    let info = inspect(args.input.name(), &clip, &args.detection.params());
    if args.json {
        crate::out::json(&info, true)
    } else {
        crate::out::print(&info.text())
    }
}
