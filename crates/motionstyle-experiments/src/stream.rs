//! `motionstyle stream`: a take fed frame by frame through a [`StyleStream`], as a live source (a game's
//! locomotion controller) would feed it, and what comes out written with the take's skeleton and frame time (as
//! BVH, or glTF by the output's extension), with the cost of every frame.
//!
//! Each input frame is pushed, then every frame that is ready is pulled; the time of that push and those pulls
//! is one frame's cost ([`PerFrame`]). At the end of the take the stream is told so
//! ([`StyleStream::finish`]) and the frames it still holds are pulled (not counted in the per-frame times: a
//! live source never ends that way mid-game).

use std::sync::Arc;
use std::time::Instant;

use motionstyle_mocap::Clip;
use motionstyle_mocap::formats::{self, WriteOptions};
use motionstyle_pipeline::{PipelineError, StreamLatency, StyleModel, StyleStream};
use ndarray::Array2;
use serde::Serialize;

use crate::translation::StyleJob;
use crate::{ExperimentsError, Result};

/// The wall-clock cost of one input frame (one push and the pulls after it), in microseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PerFrame {
    /// The mean over the input frames.
    pub mean: f64,
    /// The largest.
    pub max: f64,
}

/// What [`stream_file`] did; serialised as `motionstyle stream --json` prints it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StreamReport {
    /// Frames pushed: the take's.
    pub frames_in: usize,
    /// Frames pulled, all written.
    pub frames_out: usize,
    /// The largest delay from a frame's push to its being ready, in frames ([`StyleStream::latency_frames`]).
    pub latency_frames: usize,
    /// The cost of each input frame.
    pub per_frame_us: PerFrame,
    /// The style's tempo over the input's ([`StyleStream::playback_rate`]); not printed.
    #[serde(skip)]
    pub playback_rate: f64,
}

/// Runs the job: refuses an output that is one of the inputs, reads the model and the take, streams the take
/// through a [`StyleStream`] releasing frames as `latency` says, and writes what comes out.
///
/// # Errors
/// [`ExperimentsError::WouldOverwrite`] when the output is one of the inputs; [`ExperimentsError::BadOption`]
/// for a bad intensity or blend; the model file's and the readers' errors; [`ExperimentsError::InInput`]
/// naming the take for an unknown style or a take on another skeleton than the model's; the BVH writer's
/// errors.
pub fn stream_file(job: &StyleJob, latency: StreamLatency) -> Result<StreamReport> {
    let targets = job.targets()?;
    let model = Arc::new(StyleModel::load(&job.model)?);
    let clip = job.read_take()?;
    let at = |e| ExperimentsError::in_input(&job.input, e);
    if !clip.skeleton().same_layout(model.skeleton()) {
        return Err(at(PipelineError::SkeletonMismatch {
            what: "the take to stream".into(),
        }));
    }
    let refs: Vec<(&str, f64)> = targets.iter().map(|(s, w)| (s.as_str(), *w)).collect();
    let mut stream = StyleStream::with_targets(model, &refs).map_err(at)?;
    stream.set_frame_time(clip.frame_time()).map_err(at)?;
    stream.set_skeleton(clip.skeleton()).map_err(at)?;
    stream.set_latency(latency).map_err(at)?;
    let (out, report) = run(&mut stream, &clip).map_err(at)?;
    let out = Clip::new(clip.skeleton().clone(), clip.frame_time(), out)?;
    formats::write_motion(
        &job.output,
        &[(job.style.as_str(), &out)],
        &WriteOptions::default(),
    )?;
    Ok(report)
}

/// Streams every frame of `clip` through `stream` (set up and not yet fed), then finishes it: the frames out
/// (rows = frames, columns = channels) and the report.
///
/// # Errors
/// What the stream's calls return (a frame with a value that is not finite).
pub fn run(
    stream: &mut StyleStream,
    clip: &Clip,
) -> motionstyle_pipeline::Result<(Array2<f64>, StreamReport)> {
    let channels = stream.channels();
    // Rows pulled, one after another; reserved up front so that the loop allocates nothing.
    let mut pulled: Vec<f64> = Vec::with_capacity(clip.frames() * channels);
    let mut input = vec![0.0; channels];
    let mut frame = vec![0.0; channels];
    let (mut total, mut max) = (0.0_f64, 0.0_f64);
    for row in clip.motion().rows() {
        for (x, v) in input.iter_mut().zip(row) {
            *x = *v;
        }
        let start = Instant::now();
        stream.push(&input)?;
        while stream.pull(&mut frame)? {
            pulled.extend_from_slice(&frame);
        }
        let us = start.elapsed().as_secs_f64() * 1e6;
        total += us;
        max = max.max(us);
    }
    stream.finish()?;
    while stream.pull(&mut frame)? {
        pulled.extend_from_slice(&frame);
    }
    let frames_out = pulled.len() / channels.max(1);
    let out = Array2::from_shape_vec((frames_out, channels), pulled).map_err(|e| {
        PipelineError::InvalidParameter {
            name: "out",
            reason: e.to_string(),
        }
    })?;
    let frames_in = clip.frames();
    let report = StreamReport {
        frames_in,
        frames_out,
        latency_frames: stream.latency_frames(),
        per_frame_us: PerFrame {
            mean: total / frames_in.max(1) as f64,
            max,
        },
        playback_rate: stream.playback_rate(),
    };
    Ok((out, report))
}
