//! `motionstyle stream`: a take fed frame by frame through a live style stream, as a game would feed it
//! (`motionstyle::experiments::stream`); `--json` prints `{"frames_in", "frames_out", "latency_frames",
//! "per_frame_us": {"mean", "max"}}`.

use motionstyle::StreamLatency;
use motionstyle::experiments::stream::stream_file;

use super::translate::StyleArgs;

/// Arguments of `stream`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "IN must be on the model's skeleton: `motionstyle retarget IN --to TRAINING_TAKE.bvh` \
    moves a take onto it."
)]
pub struct Args {
    #[command(flatten)]
    take: StyleArgs,
    /// When frames leave the stream.
    #[arg(long, value_enum, default_value_t = LatencyArg::OneCycle)]
    latency: LatencyArg,
    /// Print the frame counts, the latency and the per-frame cost as JSON.
    #[arg(long)]
    json: bool,
}

/// When frames leave the stream (`StreamLatency`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LatencyArg {
    /// At most one gait cycle after their push; a cycle's first frames take the last cycle's change.
    OneCycle,
    /// Once their cycle has closed: each cycle's own change, as `translate --keep-timing`.
    CycleClosed,
}

/// Runs `stream`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let job = a.take.job();
    let latency = match a.latency {
        LatencyArg::OneCycle => StreamLatency::OneCycle,
        LatencyArg::CycleClosed => StreamLatency::CycleClosed,
    };
    let r = stream_file(&job, latency)?;
    if a.json {
        return crate::out::json(&r, true);
    }
    crate::out::outln!(
        "wrote {}: {} frames ({} in), style {} at {}; latency {} frames, {:.1} µs per frame (max {:.1})",
        job.output.display(),
        r.frames_out,
        r.frames_in,
        job.style,
        job.intensity,
        r.latency_frames,
        r.per_frame_us.mean,
        r.per_frame_us.max
    )
}
