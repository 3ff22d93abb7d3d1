//! Translating a live stream of frames: [`StyleStream`], for a game whose locomotion controller gives one neutral
//! pose per frame.
//!
//! # How
//! The stream does online what [`crate::translate_with_options`] does with [`Timing::Input`] on a whole take:
//! - Gait cycles are found as frames arrive ([`OnlineCycles`]: foot strikes from past frames only), with the feet
//!   placed on the model's skeleton or on the character's own ([`StyleStream::set_skeleton`]).
//! - When a cycle closes (its end strike is confirmed), the cycle is encoded, warped onto the model's reference and
//!   run through each target style's networks; the change they make, mapped back onto the cycle's own frames, is
//!   added to the cycle's pose, exactly as the offline translation does it.
//! - Frames outside accepted cycles (the start of a walk, a stumble, standing) take the change of the last cycle's
//!   frame whose pose is most like theirs; before the first cycle they pass through unchanged, and the first
//!   cycle's change fades in over that cycle, so the style arrives without a pop.
//! - Changes are blended across the seams between pieces as offline.
//! - The input's timing and root path are kept: the engine owns the character's speed. The styles' typical tempo
//!   is offered as a playback-rate hint ([`StyleStream::playback_rate`]).
//!
//! # Latency
//! A cycle's change depends on the whole cycle (it is warped onto the reference as a whole), and a cycle is known
//! only when its closing strike is confirmed: the contact must last the detector's `min_stance` (0.1 s by
//! default) and the foot signals are smoothed over 0.1 s, so the confirmation comes some 0.2 s after the strike
//! (5 frames at 30 fps). A frame of a cycle therefore cannot have its own cycle's change within one cycle of its
//! push. [`StreamLatency`] says which of the two gives way:
//! - [`StreamLatency::OneCycle`] (the default): when a strike is confirmed, the frames since it leave at once,
//!   with the just closed cycle's change at the most similar pose (as frames outside cycles); when their own cycle
//!   closes, its change takes over from the first frame not yet out, the jump taken up over twice the seam blend.
//!   A frame leaves at most the span between the confirmations of its cycle's strikes after its push: one cycle
//!   (34 frames at most on the Bandai walks of the tests, cycles of up to 35). The cycle's first frames, up to
//!   the confirmation and the crossfade, differ from the offline translation by the change's variation from one
//!   cycle to the next (up to 13° on those walks); the rest of a cycle matches it within 1°.
//! - [`StreamLatency::CycleClosed`]: a frame leaves once its own cycle has closed, with that cycle's own change:
//!   interior cycles match the offline translation within 1°. The first frame of a cycle waits for the cycle's
//!   length plus the confirmation, and the last frames of a piece wait for the next piece's seam blend (the
//!   model's `blend_frames`, 4 by default): 44 frames at most on those walks.
//!
//! Either way [`StyleStream::latency_frames`] reports the largest delay seen. A stretch that cannot become a
//! cycle any more (longer than the detector would accept) leaves as it settles.
//!
//! # Cost
//! A frame that closes no cycle costs one forward-kinematics pass and some bookkeeping; a frame that closes a
//! cycle does that cycle's translation (encoding, warping, the networks, decoding). Every buffer is kept from
//! piece to piece, so once two cycles have closed no push or pull allocates. Only a piece longer than every piece
//! before grows them (every buffer that takes turns at once), and a style first weighed after a change of style
//! gets its buffers when its first cycle closes.

use std::collections::VecDeque;
use std::sync::Arc;

use motionstyle_mocap::cycles::online::{OnlineCycles, Strike};
use motionstyle_mocap::edit::RotationContinuity;
use motionstyle_mocap::pose::{CodecScratch, Encoded};
use motionstyle_mocap::signal::smoothstep;
use motionstyle_mocap::{Clip, Skeleton};
use ndarray::{Array2, ArrayView1, s};

use crate::model::StyleModel;
use crate::prepare::{resize, zeroed};
use crate::translate::{
    TranslateSession, TranslationMethod, inverse_spreads_into, nearest_frames_into,
    not_learned_columns, smooth_frames_into, typical_frames, weighted_targets,
};
use crate::{PipelineError, Result};

#[cfg(doc)]
use crate::Timing;

/// A weight schedule: from frame `start` on, the weights move from `from` to `to` over `frames` frames.
#[derive(Clone, Debug)]
struct Fade {
    start: usize,
    frames: usize,
    from: Vec<f64>,
    to: Vec<f64>,
}

impl Fade {
    fn weight(&self, style: usize, frame: usize) -> f64 {
        let x = if self.frames == 0 {
            1.0
        } else {
            (frame.saturating_sub(self.start)) as f64 / self.frames as f64
        };
        let k = if frame < self.start {
            0.0
        } else {
            smoothstep(x)
        };
        self.from[style] + k * (self.to[style] - self.from[style])
    }
}

/// When a stream's frames leave it: the choice between the shortest wait and the offline translation's frames
/// (see the [module docs](self#latency)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum StreamLatency {
    /// A frame leaves at most one gait cycle after its push (the default). The frames from a strike to its
    /// confirmation leave at once, with the last cycle's change at the most similar pose; the cycle's own change
    /// takes over from there when the cycle closes.
    #[default]
    OneCycle,
    /// A frame leaves once its own cycle has closed: every frame of an interior cycle gets that cycle's own change,
    /// as [`crate::translate_with_options`] with [`Timing::Input`] gives it, one cycle plus the strike's
    /// confirmation plus the seam blend after its push.
    CycleClosed,
}

/// What a piece of the stream is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// A kept gait cycle: the change its own translation makes.
    Cycle,
    /// Frames outside cycles: the last cycle's change at the most similar pose.
    Outside,
    /// The frames from a strike to its confirmation: as frames outside cycles, but released at once, since the
    /// cycle they begin is not known yet.
    Confirming,
}

/// A piece of the stream being rebuilt: its input frames' encoding and the change added to it.
#[derive(Clone, Debug, Default)]
struct Piece {
    start: usize,
    /// The encoding of the piece's input frames as a clip of their own.
    encoded: Encoded,
    /// The input frames (frames × channels).
    raw: Array2<f64>,
    /// The change, frames × pose features.
    delta: Array2<f64>,
    /// Frames of the piece already released (from its start; a cycle's first frames left before it closed).
    released: usize,
}

/// The last translated cycle: its pose and each style's change, lent to frames outside cycles.
#[derive(Clone, Debug, Default)]
struct LastCycle {
    pose: Array2<f64>,
    /// The features' weights in the nearest-pose search (their inverse spreads over the cycle).
    weight: Vec<f64>,
    /// Each translation style's change, where `used` (a style no frame of the cycle weighs is not run).
    changes: Vec<Array2<f64>>,
    used: Vec<bool>,
}

/// Buffers reused from piece to piece, so that after the first cycles nothing allocates.
#[derive(Clone, Debug, Default)]
struct Scratch {
    codec: CodecScratch,
    /// Pieces released whole, their buffers for the next.
    pieces: Vec<Piece>,
    /// The cycle before the last, its buffers for the next.
    cycle: LastCycle,
    /// The change lent to frames outside cycles, before smoothing.
    lent: Array2<f64>,
    nearest: Vec<usize>,
    mean: Vec<f64>,
    /// The jump at a seam.
    jump: Vec<f64>,
    /// Frames of the longest piece so far: every buffer above has room for as many.
    room: usize,
    /// Pose and change of the frames being released, and their decoding.
    pose: Array2<f64>,
    motion: Array2<f64>,
}

/// A translator of a live stream of frames into a style (see the [module docs](self)).
///
/// ```
/// use std::sync::Arc;
/// use motionstyle_pipeline::{LabelledClip, StyleModelParams, StyleStream};
/// use motionstyle_synth::SynthParams;
///
/// let takes: Vec<LabelledClip> = SynthParams::new().actors(2).takes_per_style(2)
///     .styles(&["neutral", "happy"]).generate()?.into_iter().map(LabelledClip::from).collect();
/// let model = Arc::new(StyleModelParams::new().neutral(Some("neutral".into())).fit(&takes)?);
/// let walk = &takes.iter().find(|t| t.style == "neutral").expect("a neutral take").clip;
///
/// let mut stream = StyleStream::new(model, "happy", 1.0)?;
/// let mut out = vec![0.0; stream.channels()];
/// let mut styled = 0;
/// for frame in walk.motion().rows() {
///     stream.push(frame.as_slice().expect("a standard-layout row"))?;
///     while stream.pull(&mut out)? {
///         styled += 1; // hand `out` to the character
///     }
/// }
/// stream.finish()?;
/// while stream.pull(&mut out)? {
///     styled += 1;
/// }
/// assert_eq!(styled, walk.frames());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct StyleStream {
    model: Arc<StyleModel>,
    /// The cycles' warps and networks' buffers, reused from cycle to cycle.
    session: TranslateSession,
    frame_time: f64,
    channels: usize,
    detector: OnlineCycles,
    /// The skeleton the detector places the feet with: the model's, or the character's own.
    skeleton: Skeleton,
    latency_mode: StreamLatency,
    /// Schedules in time order; the last holds from its start on.
    fades: Vec<Fade>,
    /// Input frames from frame `input_start` on: those not yet in a piece (from frame `unplaced`), and before
    /// them those of a cycle that may still close, released already.
    input: VecDeque<f64>,
    input_start: usize,
    unplaced: usize,
    /// The last piece placed (its last frames may wait for the next piece's seam).
    pending: Option<Piece>,
    last_cycle: Option<LastCycle>,
    /// Frames ready to pull (flat, `channels` each), with the frame index of each.
    output: VecDeque<f64>,
    /// The last frame released (empty before the first), for continuous Euler branches.
    last_out: Vec<f64>,
    /// How released frames continue `last_out`'s Euler branches, planned once.
    continuity: RotationContinuity,
    not_learned: Vec<usize>,
    scratch: Scratch,
    frames_in: usize,
    frames_out: usize,
    latency: usize,
    playback: f64,
    finished: bool,
}

impl StyleStream {
    /// A stream translating live frames into `style` at `intensity` (0 passes the input through, 1 the
    /// translation, values above 1 exaggerate). Frames are in the layout of the model's skeleton
    /// ([`StyleStream::channels`] values each), at the model's training frame time unless
    /// [`StyleStream::set_frame_time`] says otherwise.
    ///
    /// # Errors
    /// As [`StyleStream::with_targets`].
    pub fn new(model: Arc<StyleModel>, style: &str, intensity: f64) -> Result<Self> {
        Self::with_targets(model, &[(style, intensity)])
    }

    /// A stream translating into a blend of styles, each with its weight, as [`crate::translate_blend`].
    ///
    /// # Errors
    /// [`PipelineError::UnknownStyle`] for a style the model does not translate into;
    /// [`PipelineError::InvalidParameter`] for no target or a weight that is negative or not finite, and (`model`)
    /// for a model that cuts takes whole ([`motionstyle_mocap::cycles::Segmentation::Whole`]: a stream has no
    /// whole take); the mocap crate's errors for a skeleton without a recognisable left foot.
    pub fn with_targets(model: Arc<StyleModel>, targets: &[(&str, f64)]) -> Result<Self> {
        if model.segmentation() == motionstyle_mocap::cycles::Segmentation::Whole {
            return Err(PipelineError::InvalidParameter {
                name: "model",
                reason: "it translates whole takes (segmentation `whole`), and a stream has no whole take; \
                         train it with cycle segmentation"
                    .into(),
            });
        }
        let to = dense_weights(&model, targets)?;
        let frame_time = model.encoder().frame_time();
        let detector = OnlineCycles::new(model.skeleton(), frame_time, model.cycle_params())?;
        let channels = model.skeleton().num_channels();
        let n = to.len();
        Ok(Self {
            session: TranslateSession::new(&model)?,
            not_learned: not_learned_columns(&model),
            continuity: RotationContinuity::new(model.skeleton()),
            frame_time,
            channels,
            detector,
            skeleton: model.skeleton().clone(),
            latency_mode: StreamLatency::default(),
            fades: vec![Fade {
                start: 0,
                frames: 0,
                from: vec![0.0; n],
                to,
            }],
            input: VecDeque::with_capacity(channels * 256),
            input_start: 0,
            unplaced: 0,
            pending: None,
            last_cycle: None,
            output: VecDeque::with_capacity(channels * 256),
            last_out: Vec::with_capacity(channels),
            scratch: Scratch::default(),
            frames_in: 0,
            frames_out: 0,
            latency: 0,
            playback: 1.0,
            finished: false,
            model,
        })
    }

    /// Sets the seconds between pushed frames (default: the model's training frame time).
    ///
    /// # Errors
    /// [`PipelineError::InvalidParameter`] (`frame_time`) for a value that is not a finite number > 0, or once
    /// frames were pushed.
    pub fn set_frame_time(&mut self, seconds: f64) -> Result<()> {
        if self.frames_in > 0 {
            return Err(PipelineError::InvalidParameter {
                name: "frame_time",
                reason: "the frame time is set before the first frame is pushed".into(),
            });
        }
        self.detector = OnlineCycles::new(&self.skeleton, seconds, self.model.cycle_params())
            .map_err(|e| PipelineError::InvalidParameter {
                name: "frame_time",
                reason: e.to_string(),
            })?;
        self.frame_time = seconds;
        Ok(())
    }

    /// Sets the skeleton of the character whose frames are pushed: the model's channel layout, with the
    /// character's own bone offsets (default: the model's skeleton). Foot strikes are found from where the feet
    /// are, so a character whose legs are longer or shorter than the training skeleton's has its strikes found
    /// where the offline translation of its take finds them (a frame apart otherwise, now and then).
    ///
    /// # Errors
    /// [`PipelineError::SkeletonMismatch`] for a skeleton whose joints or channels differ from the model's;
    /// [`PipelineError::InvalidParameter`] (`skeleton`) once frames were pushed, and for a skeleton whose left
    /// foot is not recognisable.
    pub fn set_skeleton(&mut self, skeleton: &Skeleton) -> Result<()> {
        if self.frames_in > 0 {
            return Err(PipelineError::InvalidParameter {
                name: "skeleton",
                reason: "the skeleton is set before the first frame is pushed".into(),
            });
        }
        if !skeleton.same_layout(self.model.skeleton()) {
            return Err(PipelineError::SkeletonMismatch {
                what: "the stream's skeleton (its joints and channels must be the model's)".into(),
            });
        }
        self.detector = OnlineCycles::new(skeleton, self.frame_time, self.model.cycle_params())
            .map_err(|e| PipelineError::InvalidParameter {
                name: "skeleton",
                reason: e.to_string(),
            })?;
        self.skeleton = skeleton.clone();
        Ok(())
    }

    /// Sets when frames leave the stream (default [`StreamLatency::OneCycle`]).
    ///
    /// # Errors
    /// [`PipelineError::InvalidParameter`] (`latency`) once frames were pushed.
    pub fn set_latency(&mut self, latency: StreamLatency) -> Result<()> {
        if self.frames_in > 0 {
            return Err(PipelineError::InvalidParameter {
                name: "latency",
                reason: "the latency is set before the first frame is pushed".into(),
            });
        }
        self.latency_mode = latency;
        Ok(())
    }

    /// When frames leave the stream.
    pub fn latency(&self) -> StreamLatency {
        self.latency_mode
    }

    /// Seconds between frames.
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// Values per frame, pushed and pulled: one per channel of the model's skeleton.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Frames pushed so far.
    pub fn frames_in(&self) -> usize {
        self.frames_in
    }

    /// Frames pulled so far.
    pub fn frames_out(&self) -> usize {
        self.frames_out
    }

    /// The largest delay seen so far, in frames, between a frame's push and the moment it was ready to pull (0: it
    /// was ready after its own push).
    pub fn latency_frames(&self) -> usize {
        self.latency
    }

    /// The targets' typical tempo against the input's over the last cycle (`n / (n + Σ wₛ (nₛ − n))` for a cycle
    /// of `n` frames and styles of typical length `nₛ`): a playback-rate hint for an engine that wants the style's
    /// tempo as well (below 1: slower). 1 before the first cycle.
    pub fn playback_rate(&self) -> f64 {
        self.playback
    }

    /// Feeds one frame (one value per channel of the model's skeleton, in its order and units).
    ///
    /// # Errors
    /// [`PipelineError::InvalidParameter`] (`frame`) for a frame of the wrong length or with a NaN or infinite
    /// value (nothing is recorded then), or after [`StyleStream::finish`]; errors of the translation of a cycle
    /// this frame closes.
    pub fn push(&mut self, frame: &[f64]) -> Result<()> {
        if self.finished {
            return Err(PipelineError::InvalidParameter {
                name: "frame",
                reason: "the stream was finished; start a new one".into(),
            });
        }
        if frame.len() != self.channels {
            return Err(PipelineError::InvalidParameter {
                name: "frame",
                reason: format!(
                    "expected {} values (the model skeleton's channels), got {}",
                    self.channels,
                    frame.len()
                ),
            });
        }
        // The detector checks the values first and records nothing for a frame it refuses.
        let strike = match self.detector.push(ArrayView1::from(frame)) {
            Err(motionstyle_mocap::MocapError::NonFinite { channel: c, .. }) => {
                return Err(PipelineError::InvalidParameter {
                    name: "frame",
                    reason: format!(
                        "value {} (channel {c}) of frame {} is not finite",
                        frame[c], self.frames_in
                    ),
                });
            }
            other => other?,
        };
        self.input.extend(frame);
        self.frames_in += 1;
        if let Some(Strike { frame: at, cycle }) = strike {
            let early = self.latency_mode == StreamLatency::OneCycle;
            match cycle {
                // A kept cycle whose frames are all held (always, but for a defence).
                Some((c, None)) if c.start >= self.input_start => {
                    // Frames before the cycle that are in no piece yet are outside cycles.
                    self.place(self.unplaced, c.start, Kind::Outside)?;
                    self.place(c.start, c.end, Kind::Cycle)?;
                }
                // No cycle a strike begins can take frames before it: they leave as frames outside cycles
                // (however few: waiting for more would make them wait for the next cycle to close).
                _ => self.place(self.unplaced, at, Kind::Outside)?,
            }
            if early {
                // The frames since the strike begin a cycle that closes one cycle from now: they leave now.
                self.place(self.unplaced.max(at), self.frames_in, Kind::Confirming)?;
            }
        }
        let outside = self.outside_until();
        if outside > self.unplaced && self.worth_placing(outside) {
            self.place(self.unplaced, outside, Kind::Outside)?;
        }
        self.forget_input();
        Ok(())
    }

    /// Writes the next styled frame into `out` and returns `true`; `false` when none is ready yet.
    ///
    /// # Errors
    /// [`PipelineError::InvalidParameter`] (`out`) when `out` does not have [`StyleStream::channels`] values.
    pub fn pull(&mut self, out: &mut [f64]) -> Result<bool> {
        if out.len() != self.channels {
            return Err(PipelineError::InvalidParameter {
                name: "out",
                reason: format!(
                    "room for {} values (the model skeleton's channels) needed, got {}",
                    self.channels,
                    out.len()
                ),
            });
        }
        if self.output.len() < self.channels {
            return Ok(false);
        }
        let mut at = 0;
        copy_range(&self.output, 0, self.channels, |part| {
            out[at..at + part.len()].copy_from_slice(part);
            at += part.len();
        });
        self.output.drain(..self.channels);
        self.frames_out += 1;
        Ok(true)
    }

    /// Ends the input: every frame still held becomes ready to pull (frames after the last cycle take its change
    /// as frames outside cycles do). Pushing afterwards is an error.
    ///
    /// # Errors
    /// Errors of the translation of the frames still held.
    pub fn finish(&mut self) -> Result<()> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        self.place(self.unplaced, self.frames_in, Kind::Outside)?;
        if let Some(mut piece) = self.pending.take() {
            let end = piece.raw.nrows();
            self.release(&mut piece, end)?;
            self.scratch.pieces.push(piece);
        }
        Ok(())
    }

    /// Changes the style (or only the intensity), crossfading over `blend_seconds` of stream time from the next
    /// frame pushed (0: at once).
    ///
    /// # Errors
    /// As [`StyleStream::set_targets`].
    pub fn set_style(&mut self, style: &str, intensity: f64, blend_seconds: f64) -> Result<()> {
        self.set_targets(&[(style, intensity)], blend_seconds)
    }

    /// Changes the targets to a blend of styles, crossfading over `blend_seconds` of stream time from the next
    /// frame pushed (0: at once). Frames already pushed keep the weights they were pushed under.
    ///
    /// # Errors
    /// As [`StyleStream::with_targets`] for the targets; [`PipelineError::InvalidParameter`] (`blend_seconds`) for
    /// a value that is negative or not finite.
    pub fn set_targets(&mut self, targets: &[(&str, f64)], blend_seconds: f64) -> Result<()> {
        if !(blend_seconds.is_finite() && blend_seconds >= 0.0) {
            return Err(PipelineError::InvalidParameter {
                name: "blend_seconds",
                reason: format!("must be a finite number of seconds ≥ 0, got {blend_seconds}"),
            });
        }
        let to = dense_weights(&self.model, targets)?;
        let start = self.frames_in;
        let from = (0..to.len()).map(|s| self.weight(s, start)).collect();
        // Schedules that no frame still to be placed uses any more are dropped (placed frames have their change).
        while self.fades.len() > 1 && self.fades[1].start <= self.input_start {
            self.fades.remove(0);
        }
        self.fades.push(Fade {
            start,
            frames: (blend_seconds / self.frame_time).round() as usize,
            from,
            to,
        });
        Ok(())
    }

    /// The weight of translation style `style` at input frame `frame`.
    fn weight(&self, style: usize, frame: usize) -> f64 {
        weight_at(&self.fades, style, frame)
    }

    /// The first frame of the cycle that may still close: the last strike, unless the frames after it are too many
    /// for a cycle the detector keeps.
    fn cycle_start(&self) -> Option<usize> {
        let s = self.detector.last_strike()?;
        (self.detector.settled() <= s + self.detector.longest_cycle()).then_some(s)
    }

    /// Frames before this one can no longer be in an accepted cycle that is still to come.
    fn outside_until(&self) -> usize {
        let settled = self.detector.settled();
        self.cycle_start().map_or(settled, |s| s.min(settled))
    }

    /// Drops the input frames no piece to come needs: those before the cycle that may still close and before the
    /// first frame not yet placed.
    fn forget_input(&mut self) {
        let keep = self
            .cycle_start()
            .map_or(self.unplaced, |s| s.min(self.unplaced))
            .max(self.input_start);
        self.input
            .drain(..(keep - self.input_start) * self.channels);
        self.input_start = keep;
    }

    /// Input frames `start..end` (held) into `rows`, frames × channels, in its storage.
    fn input_rows(&self, start: usize, end: usize, rows: &mut Array2<f64>) -> Result<()> {
        let mut values = std::mem::take(rows).into_raw_vec_and_offset().0;
        values.clear();
        values.reserve((end - start) * self.channels);
        let at = |f: usize| (f - self.input_start) * self.channels;
        copy_range(&self.input, at(start), at(end), |part| {
            values.extend_from_slice(part)
        });
        *rows = Array2::from_shape_vec((end - start, self.channels), values).map_err(|e| {
            PipelineError::InvalidParameter {
                name: "frame",
                reason: e.to_string(),
            }
        })?;
        Ok(())
    }

    /// Whether the frames outside cycles up to `until` are worth a piece now: at once while they pass through
    /// (no cycle translated yet), otherwise in pieces of a tenth of a second at least (each is encoded as a
    /// clip).
    fn worth_placing(&self, until: usize) -> bool {
        if self.last_cycle.is_none() {
            return true;
        }
        let chunk = ((0.1 / self.frame_time).round() as usize)
            .max(2 * self.model.blend_frames)
            .max(2);
        until - self.unplaced >= chunk
    }

    /// Puts input frames `start..end` into a new piece of `kind` (the first frames of a cycle may have left
    /// already: those before `unplaced`), blends it with the pending piece at their seam, and releases every
    /// frame no later seam can change.
    fn place(&mut self, start: usize, end: usize, kind: Kind) -> Result<()> {
        if end <= self.unplaced {
            // Nothing new.
            return Ok(());
        }
        if kind != Kind::Cycle && self.last_cycle.is_none() {
            self.pass_through(end);
            return Ok(());
        }
        self.make_room(end - start);
        let mut piece = match self.scratch.pieces.pop() {
            Some(piece) => piece,
            None => self.new_piece(),
        };
        self.input_rows(start, end, &mut piece.raw)?;
        let done = self.unplaced - start;
        self.unplaced = end;
        piece.start = start;
        match kind {
            Kind::Cycle => self.cycle_piece(&mut piece, done)?,
            Kind::Outside | Kind::Confirming => self.outside_piece(&mut piece)?,
        }
        piece.released = done;
        let len = piece.raw.nrows();
        let blend = self.model.blend_frames;
        if let Some(mut prev) = self.pending.take() {
            let fresh = piece.delta.slice_mut(s![done.., ..]);
            if prev.released < prev.raw.nrows() {
                crate::stitch::blend_seam(
                    prev.delta.view_mut(),
                    fresh,
                    blend,
                    &mut self.scratch.jump,
                );
            } else {
                // The earlier side has left: the later one takes up the whole jump, over both sides' frames.
                crate::stitch::blend_after(
                    prev.delta.view(),
                    fresh,
                    2 * blend,
                    &mut self.scratch.jump,
                );
            }
            let all = prev.raw.nrows();
            self.release(&mut prev, all)?;
            self.scratch.pieces.push(prev);
        }
        // The last frames wait for the next piece's seam, but frames that begin a cycle leave at once.
        let hold = match kind {
            Kind::Confirming => 0,
            Kind::Cycle | Kind::Outside => blend.min((len - done) / 2),
        };
        self.release(&mut piece, len - hold)?;
        self.pending = Some(piece);
        Ok(())
    }

    /// Input frames `unplaced..end`, released as they are (before the first cycle), without allocating.
    fn pass_through(&mut self, end: usize) {
        let newest = self.frames_in.saturating_sub(1);
        self.latency = self.latency.max(newest.saturating_sub(self.unplaced));
        let at = |f: usize| (f - self.input_start) * self.channels;
        let output = &mut self.output;
        copy_range(&self.input, at(self.unplaced), at(end), |part| {
            output.extend(part)
        });
        let last = self.output.len() - self.channels..self.output.len();
        self.last_out.clear();
        self.last_out.extend(self.output.range(last));
        self.unplaced = end;
    }

    /// Gives every buffer kept for pieces and cycles (those in use too) room for `rows` frames when that is more
    /// than the longest piece so far: the buffers that take turns (the pieces in the pool, the last cycle and the
    /// one before) then grow together, at the piece longer than all before, not one after another later.
    fn make_room(&mut self, rows: usize) {
        if rows <= self.scratch.room {
            return;
        }
        self.scratch.room = rows;
        let pieces = self.scratch.pieces.iter_mut().chain(self.pending.as_mut());
        for p in pieces {
            for a in [
                &mut p.raw,
                &mut p.encoded.pose,
                &mut p.encoded.displacement,
                &mut p.delta,
            ] {
                reserve_rows(a, rows);
            }
        }
        for c in std::iter::once(&mut self.scratch.cycle).chain(self.last_cycle.as_mut()) {
            reserve_rows(&mut c.pose, rows);
            for a in &mut c.changes {
                reserve_rows(a, rows);
            }
        }
    }

    /// A piece with room for the longest piece so far ([`Self::make_room`]).
    fn new_piece(&self) -> Piece {
        let rows = self.scratch.room;
        let features = self.model.encoder().n_pose_features();
        Piece {
            raw: room(rows, self.channels),
            encoded: Encoded {
                pose: room(rows, features),
                displacement: room(rows, 3),
                ..Encoded::default()
            },
            delta: room(rows, features),
            ..Piece::default()
        }
    }

    /// Encodes the piece's input frames (`piece.raw`) as a clip of their own into `piece.encoded`.
    fn encode(&mut self, piece: &mut Piece) -> Result<()> {
        let raw = std::mem::take(&mut piece.raw);
        let clip = Clip::new(self.model.skeleton().clone(), self.frame_time, raw)?;
        let encoder = self.model.encoder();
        let encoded = encoder.encode_into(
            &clip,
            0..clip.frames(),
            &mut self.scratch.codec,
            &mut piece.encoded,
        );
        piece.raw = clip.into_parts().2;
        Ok(encoded?)
    }

    /// A cycle (`piece.raw`): its change from the target styles' networks, as the offline translation computes
    /// it. Its first `done` frames have left already.
    fn cycle_piece(&mut self, piece: &mut Piece, done: usize) -> Result<()> {
        self.encode(piece)?;
        let (start, len) = (piece.start, piece.raw.nrows());
        let model = Arc::clone(&self.model);
        self.session.warp_cycle(&model, piece.encoded.pose.view())?;
        // The new cycle goes into the buffers of the one before the last.
        let mut cycle = std::mem::take(&mut self.scratch.cycle);
        let styles = model.translators.len();
        // Room for the longest piece, as a new piece has.
        let rows = self.scratch.room;
        let features = model.encoder().n_pose_features();
        if cycle.changes.is_empty() {
            cycle.pose = room(rows, features);
        }
        cycle.changes.resize_with(styles, || room(rows, features));
        cycle.used.resize(styles, false);
        for (s, t) in model.translators.iter().enumerate() {
            // A style no frame of the cycle weighs is not run (its networks cost most of a cycle's work).
            cycle.used[s] = (start..start + len).any(|f| self.weight(s, f) != 0.0);
            if cycle.used[s] {
                self.session.warped_change_into(
                    t,
                    TranslationMethod::Networks,
                    &mut cycle.changes[s],
                )?;
            }
        }
        let delta = &mut piece.delta;
        zeroed(delta, piece.encoded.pose.dim());
        // The first cycle's change fades in over its frames still held: those before passed through unchanged.
        let first = self.last_cycle.is_none();
        let ramp = (len - done).max(2) - 1;
        for (r, mut row) in delta.rows_mut().into_iter().enumerate() {
            let gain = if first {
                smoothstep(r.saturating_sub(done) as f64 / ramp as f64)
            } else {
                1.0
            };
            for (s, c) in cycle.changes.iter().enumerate() {
                if cycle.used[s] {
                    row.scaled_add(gain * self.weight(s, start + r), &c.row(r));
                }
            }
        }
        self.playback = self.tempo(start, len);
        resize(&mut cycle.pose, piece.encoded.pose.dim());
        cycle.pose.assign(&piece.encoded.pose);
        inverse_spreads_into(cycle.pose.view(), &mut cycle.weight, &mut self.scratch.mean);
        if let Some(old) = self.last_cycle.replace(cycle) {
            self.scratch.cycle = old;
        }
        Ok(())
    }

    /// Frames outside cycles (`piece.raw`): each takes the change of the last cycle's frame whose pose is most
    /// like its own (smoothed as offline), or passes through before the first cycle.
    fn outside_piece(&mut self, piece: &mut Piece) -> Result<()> {
        self.encode(piece)?;
        let (start, dim) = (piece.start, piece.encoded.pose.dim());
        let lent = &mut self.scratch.lent;
        zeroed(lent, dim);
        // Before the first cycle (`place` passes such frames through) there is no change to lend.
        if let Some(last) = &self.last_cycle {
            let nearest = &mut self.scratch.nearest;
            nearest_frames_into(
                piece.encoded.pose.view(),
                last.pose.view(),
                &last.weight,
                nearest,
            );
            for (s, c) in last.changes.iter().enumerate() {
                if last.used[s] {
                    for (r, (mut row, &j)) in
                        lent.rows_mut().into_iter().zip(nearest.iter()).enumerate()
                    {
                        row.scaled_add(weight_at(&self.fades, s, start + r), &c.row(j));
                    }
                }
            }
        }
        resize(&mut piece.delta, dim);
        smooth_frames_into(lent.view(), piece.delta.view_mut());
        Ok(())
    }

    /// The playback-rate hint after a cycle of `len` frames starting at `start`.
    fn tempo(&self, start: usize, len: usize) -> f64 {
        let n = len as f64;
        let target = n + self
            .model
            .translators
            .iter()
            .enumerate()
            .map(|(s, t)| {
                let typical = typical_frames(&self.model, &t.style, self.frame_time).unwrap_or(n);
                self.weight(s, start + len - 1) * (typical - n)
            })
            .sum::<f64>();
        if target > 0.0 { n / target } else { 1.0 }
    }

    /// Decodes the piece's frames `piece.released..upto` and makes them ready to pull.
    fn release(&mut self, piece: &mut Piece, upto: usize) -> Result<()> {
        let from = piece.released;
        if upto <= from {
            return Ok(());
        }
        let rows = s![from..upto, ..];
        let e = &piece.encoded;
        let pose = &mut self.scratch.pose;
        resize(pose, (upto - from, e.pose.ncols()));
        ndarray::Zip::from(&mut *pose)
            .and(e.pose.slice(rows))
            .and(piece.delta.slice(rows))
            .for_each(|p, &a, &d| *p = a + d);
        let motion = &mut self.scratch.motion;
        self.model.encoder().decode_into(
            pose.view(),
            e.displacement.slice(rows),
            &e.placement,
            &mut self.scratch.codec,
            motion,
        )?;
        // Channels the model does not learn keep their input values, copied row by row.
        let n = self.channels;
        match (motion.as_slice_mut(), piece.raw.as_slice()) {
            (Some(out), Some(raw)) if n > 0 => {
                let raw = raw[from * n..upto * n].chunks_exact(n);
                for (o, r) in out.chunks_exact_mut(n).zip(raw) {
                    for &c in &self.not_learned {
                        o[c] = r[c];
                    }
                }
            }
            _ => {
                for &c in &self.not_learned {
                    motion
                        .column_mut(c)
                        .assign(&piece.raw.slice(s![from..upto, c]));
                }
            }
        }
        if !self.last_out.is_empty() {
            self.continuity.apply(
                ArrayView1::from(self.last_out.as_slice()),
                motion.view_mut(),
            );
        }
        let newest = self.frames_in.saturating_sub(1);
        self.latency = self.latency.max(newest.saturating_sub(piece.start + from));
        match motion.as_slice() {
            Some(values) => self.output.extend(values),
            None => motion
                .rows()
                .into_iter()
                .for_each(|r| self.output.extend(r)),
        }
        self.last_out.clear();
        self.last_out
            .extend(motion.row(motion.nrows() - 1).iter().copied());
        piece.released = upto;
        Ok(())
    }
}

/// `a` with room for `rows` rows of its columns, its values kept.
fn reserve_rows(a: &mut Array2<f64>, rows: usize) {
    let dim = a.dim();
    let mut values = std::mem::take(a).into_raw_vec_and_offset().0;
    values.reserve((rows * dim.1).saturating_sub(values.len()));
    *a = Array2::from_shape_vec(dim, values).unwrap_or_else(|_| Array2::zeros(dim));
}

/// An empty array of `cols` columns with room for `rows` rows.
fn room(rows: usize, cols: usize) -> Array2<f64> {
    Array2::from_shape_vec((0, cols), Vec::with_capacity(rows * cols))
        .unwrap_or_else(|_| Array2::zeros((0, cols)))
}

/// The weight of translation style `style` at input frame `frame` under `fades` (in time order, the last holding
/// from its start on).
fn weight_at(fades: &[Fade], style: usize, frame: usize) -> f64 {
    match fades
        .iter()
        .rev()
        .find(|f| f.start <= frame)
        .or(fades.first())
    {
        Some(fade) => fade.weight(style, frame),
        None => 0.0,
    }
}

/// Values `from..to` of `queue`, handed to `put` in order as at most two slices: copied slice by slice, they cost
/// a copy instead of a value-by-value walk.
fn copy_range(queue: &VecDeque<f64>, from: usize, to: usize, mut put: impl FnMut(&[f64])) {
    let (front, back) = queue.as_slices();
    let split = front.len();
    if from < split {
        put(&front[from..to.min(split)]);
    }
    if to > split {
        put(&back[from.max(split) - split..to - split]);
    }
}

/// The targets as one weight per translation style of the model (its order), checked as
/// [`crate::translate_blend`] checks them.
fn dense_weights(model: &StyleModel, targets: &[(&str, f64)]) -> Result<Vec<f64>> {
    let mut w = vec![0.0; model.translators.len()];
    for t in weighted_targets(model, model.encoder().frame_time(), targets)? {
        if let Some(k) = model
            .translators
            .iter()
            .position(|x| std::ptr::eq(x, t.translator))
        {
            w[k] += t.weight;
        }
    }
    Ok(w)
}
