//! `motionstyle cycles FILE [--asf F] [--json] [--segmentation auto|cycles|whole] [--left-foot NAME] [--up-axis y]`:
//! gait cycles, left foot strike to left foot strike (METHOD §1).
//!
//! `--json` prints one object:
//! `{"file", "fps", "segmentation", "method", "whole_clip", "cycles": [{"start", "end"}], "strikes": [frame],
//! "dropped": [{"start", "end", "reason", ...}], "dropped_counts": {"duration", "slow", "length"}}`. Frames are
//! 0-based, `end` exclusive. `method` is `foot_strikes`, `hip_flexion` or `whole`; each dropped cycle says why
//! (`duration` with its `seconds`, `slow` with its `speed` and the take's `median`, `length` with the `median`).

use std::path::PathBuf;

use anyhow::Context;
use motionstyle::experiments::inspect::{CycleSummary, describe_cycles, parse_up_axis};
use motionstyle::experiments::translation::read_take;
use motionstyle::mocap::Clip;
use motionstyle::mocap::cycles::{CycleParams, Segmentation, segment};

/// The motion file to read, shared by `inspect` and `cycles`.
#[derive(clap::Args)]
pub struct Input {
    /// The motion file: `.bvh`, or `.amc` with `--asf`.
    pub file: PathBuf,
    /// The ASF skeleton of an `.amc` file.
    #[arg(long, value_name = "FILE.asf")]
    pub asf: Option<PathBuf>,
    /// Frames per second of an `.amc` file (default 120, CMU's rate).
    #[arg(long, allow_negative_numbers = true)]
    pub fps: Option<f64>,
}

impl Input {
    /// Reads the file (the error names the file and line).
    ///
    /// # Errors
    /// When the file cannot be read or parsed, or options do not fit its format.
    pub fn read(&self) -> anyhow::Result<Clip> {
        Ok(read_take(&self.file, self.asf.as_deref(), self.fps)?)
    }

    /// The file's name for messages.
    pub fn name(&self) -> String {
        self.file.display().to_string()
    }
}

/// Options of cycle detection, shared by `inspect` and `cycles`.
#[derive(clap::Args)]
pub struct Detection {
    /// The joint of the left foot, when its name is not one of the common conventions.
    #[arg(long, value_name = "NAME")]
    pub left_foot: Option<String>,
    /// The vertical axis of the file's world: x, y or z.
    #[arg(long, default_value = "y", value_parser = parse_up_axis)]
    pub up_axis: usize,
}

impl Detection {
    /// The cycle-detection parameters these options ask for.
    pub fn params(&self) -> CycleParams {
        let p = CycleParams::default().up_axis(self.up_axis);
        match &self.left_foot {
            Some(name) => p.left_foot(name.clone()),
            None => p,
        }
    }
}

/// Arguments of `motionstyle cycles`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: Input,
    #[command(flatten)]
    detection: Detection,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// `auto` (the cycles, or the whole clip when it has none), `cycles` (only complete cycles) or `whole`.
    #[arg(long, default_value = "auto")]
    pub segmentation: Segmentation,
}

/// Runs the command.
///
/// # Errors
/// When the file cannot be read, or no left foot is found (the message lists what was searched).
pub fn run(args: Args) -> anyhow::Result<()> {
    let clip = args.input.read()?;
    let file = args.input.name();
    let report = segment(&clip, args.segmentation, &args.detection.params())
        .with_context(|| format!("{file}: gait cycles"))?;
    if report.cycles.is_empty() {
        crate::out::note!("motionstyle: warning: {file}: no complete gait cycle");
    }
    if args.json {
        let out = CycleSummary {
            file,
            fps: clip.fps(),
            segmentation: args.segmentation,
            report: &report,
            dropped_counts: (&report).into(),
        };
        crate::out::json(&out, true)
    } else {
        crate::out::print(&describe_cycles(&report, clip.fps()))
    }
}
