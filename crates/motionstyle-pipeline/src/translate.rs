//! Translating a take into a style (METHOD §6, translation mode): each gait cycle through the style's
//! per-DOF networks, timing and speed following the style, seams blended, the take's skeleton and heading kept.
//!
//! # How a take is rebuilt
//! The take is cut into cycles as the model was trained. For each cycle the networks see what they saw in
//! training (the cycle encoded on its own, warped onto the reference) and give the stylistic cycle; what is kept
//! is the **change** they make, `Σ wₛ (translatedₛ − input)`, mapped back from the reference's time base onto
//! the cycle's own (the inverse warp). The change is added to the take's own encoding, so with intensity 0 the
//! take comes back unchanged, frames outside cycles (the start and stop of a walk, mostly partial steps) take
//! the change of the cycle frame, among all the take's cycles, whose pose is most like theirs, and changes are
//! blended across seams.
//! Each cycle is then resampled to the style's typical duration (by intensity: `n + Σ wₛ (nₛ − n)` frames), and
//! its travel scaled to the style's typical speed.
//! Channels the model does not learn (dropped joints such as fingers and toes, constant channels) are the input's,
//! resampled with the same timing. The networks' change is low-passed over frames (a 5-tap binomial kernel):
//! they map each frame separately and leave frame-to-frame noise a style does not have.
//!
//! # Inputs unlike the training walks
//! In the residual form ([`crate::translators`], the default) a cycle becomes input + the style's mean offset +
//! the networks' residual; the networks have no bias, so far from every training input their residual is
//! zero by construction and the translation is the linear method's. Two guards remain for the exception: a
//! DOF whose network has no unit near the input has its residual faded out, and the residual may not take a
//! value past the range of the stylistic training cycles (the linear part itself is kept as it is). Models in
//! the paper's form (networks that map to the stylistic trajectory, with a bias) get the same guards on their
//! outputs, falling back to input + mean offset.
//!
//! # Feet
//! New leg motion over the input's body path would slide on the floor. So the rebuilt take's feet are planted
//! ([`motionstyle_mocap::contact::plant_feet`]) where the input's feet were planted (mapped through the new
//! timing) and wherever the new pose brings a foot to the floor, and the body is lifted wherever a foot would
//! still go below the input's floor ([`motionstyle_mocap::contact::keep_above_floor`]): the body's translation
//! is corrected, never a rotation. The correction scales with the translation's weight, so intensity 0 still
//! gives back the input.

use std::ops::Range;

use motionstyle_mocap::Clip;
use motionstyle_mocap::analysis::floor_from_contacts;
use motionstyle_mocap::contact::{
    ContactParams, foot_contacts_with_positions, keep_above_floor, plant_feet,
};
use motionstyle_mocap::fk::ForwardKinematics;
use motionstyle_mocap::pose::Encoded;
use motionstyle_warp::Warp;
use ndarray::{Array1, Array2, Array3, ArrayView1, ArrayView2, Axis, s};
use serde::{Deserialize, Serialize};

use crate::across::Across;
use crate::model::{StyleModel, Translator};
use crate::prepare::{horizontal_travel, sequences_with_positions};
use crate::stitch::concat_blended;
use crate::{PipelineError, Result};

mod session;

pub use session::TranslateSession;

/// Translates `clip` into `style` at `intensity` (0 gives back the input, 1 the translation, values between
/// interpolate and values above 1 exaggerate).
///
/// The output has the input's skeleton, joint names, channel order, frame time and heading; its length follows
/// the style's tempo. Inputs that are not neutral translate too (the paper fed an old walk to a neutral → young
/// ensemble): the networks map whatever they are given.
///
/// # Errors
/// As [`translate_blend`].
pub fn translate_style(
    model: &StyleModel,
    clip: &Clip,
    style: &str,
    intensity: f64,
) -> Result<Clip> {
    translate_blend(model, clip, &[(style, intensity)])
}

/// Translates `clip` into a blend of styles: `targets` pairs each style with its weight (eq. 1 of the paper,
/// `Y = P + Σ wₛ Sₛ`, with the learned translations as the style terms).
///
/// # Errors
/// [`PipelineError::UnknownStyle`] for a style the model does not translate into (the neutral style itself, or
/// a model trained without a neutral style); [`PipelineError::InvalidParameter`] for no target or a weight that
/// is negative or not finite; [`PipelineError::NotRetargetable`] for a clip on another skeleton that does not
/// map onto the model's; the lower crates' errors.
///
/// A clip on another humanoid skeleton than the model's is retargeted onto the model's through the canonical
/// humanoid ([`motionstyle_mocap::retarget`], joints mapped by name: [`StyleModel::joint_mapping`]), translated
/// there, and carried back: the output has the clip's own skeleton, joint names, channel order and frame time.
pub fn translate_blend(model: &StyleModel, clip: &Clip, targets: &[(&str, f64)]) -> Result<Clip> {
    translate_with(model, clip, targets, TranslationMethod::Networks)
}

/// What maps a warped cycle to its stylistic version. The networks are the method; the other two are the
/// baselines an evaluation compares them with (METHOD §7 d), run through the same rebuilding of the take (inverse
/// warp, timing, speed, seams), so only the mapping differs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum TranslationMethod {
    /// The style's per-DOF RBF networks (the paper's translation ensembles).
    #[default]
    Networks,
    /// The style's mean training cycle, whatever the input: a template that ignores the input.
    MeanStyle,
    /// The input plus the style's mean offset from neutral (mean style cycle − mean neutral cycle): the classic
    /// linear method, eq. 1 of the paper with one style feature for every input.
    MeanOffset,
}

/// Whose timing a translated take follows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Timing {
    /// The style's: each cycle resampled to the style's typical duration and its travel scaled to the style's
    /// typical speed, both by the style's weight (the default; a tired walk is slower).
    #[default]
    Style,
    /// The input's: every frame kept where it was and the body's horizontal path left as it was, only the pose
    /// changed (and the body lifted, by one height for the take, where a foot would go below the input's floor).
    /// The feet are not planted, since planting moves the body: a new stride over the same path may slide a
    /// little, which an engine's foot IK takes up. What a game engine wants when its locomotion controller owns
    /// the character's speed and root motion, and what a streamed translation can give (it cannot stretch time it
    /// has not seen).
    Input,
}

/// How [`translate_with_options`] translates: the mapping and the timing. Defaults: the networks, the style's
/// timing, as [`translate_blend`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TranslateOptions {
    method: TranslationMethod,
    timing: Timing,
}

impl TranslateOptions {
    /// The defaults: [`TranslationMethod::Networks`], [`Timing::Style`].
    pub fn new() -> Self {
        Self::default()
    }

    /// What maps a cycle to its stylistic version. Default [`TranslationMethod::Networks`].
    pub fn method(mut self, method: TranslationMethod) -> Self {
        self.method = method;
        self
    }

    /// Whose timing the output follows. Default [`Timing::Style`].
    pub fn timing(mut self, timing: Timing) -> Self {
        self.timing = timing;
        self
    }
}

/// [`translate_blend`] with the mapping chosen by `method`.
///
/// # Errors
/// As [`translate_blend`]; [`PipelineError::IncompleteModel`] for a baseline method on a model file written
/// before the style means were stored.
pub fn translate_with(
    model: &StyleModel,
    clip: &Clip,
    targets: &[(&str, f64)],
    method: TranslationMethod,
) -> Result<Clip> {
    translate_with_options(
        model,
        clip,
        targets,
        &TranslateOptions::new().method(method),
    )
}

/// [`translate_blend`] with the mapping and the timing chosen by `options`. With [`Timing::Input`] the output has
/// the input's frames, one for one, and the input's body travel.
///
/// # Errors
/// As [`translate_with`].
pub fn translate_with_options(
    model: &StyleModel,
    clip: &Clip,
    targets: &[(&str, f64)],
    options: &TranslateOptions,
) -> Result<Clip> {
    TranslateSession::new(model)?.translate(model, clip, targets, options)
}

impl TranslateSession {
    /// [`translate_with_options`] with this session's buffers.
    ///
    /// # Errors
    /// As [`translate_with_options`].
    pub fn translate(
        &mut self,
        model: &StyleModel,
        clip: &Clip,
        targets: &[(&str, f64)],
        options: &TranslateOptions,
    ) -> Result<Clip> {
        if let Some(across) = Across::new(model, clip, "the clip to translate")? {
            let on_model = across.onto_model(clip)?;
            let out = self.translate(model, &on_model, targets, options)?;
            return across.back_onto(clip, &out);
        }
        translate_on_model(self, model, clip, targets, options)
    }
}

/// [`TranslateSession::translate`] of a clip on the model's skeleton.
fn translate_on_model(
    session: &mut TranslateSession,
    model: &StyleModel,
    clip: &Clip,
    targets: &[(&str, f64)],
    options: &TranslateOptions,
) -> Result<Clip> {
    let timing = options.timing;
    let targets = weighted_targets(model, clip.frame_time(), targets)?;
    let n = clip.frames();
    // The input's world positions, computed once: segmentation and the input's foot contacts both need them.
    let positions = ForwardKinematics::without_names(clip.skeleton()).positions(clip.motion())?;
    let (mut ranges, _) =
        sequences_with_positions(clip, model.segmentation, &model.cycles, &positions)?;
    if ranges.is_empty() {
        ranges.push(0..n);
    }
    // The cycles and the whole take, encoded together (the whole-take work done once).
    let (take, encoded) = model.encoder.encode_whole_and_ranges(clip, &ranges)?;
    let changes = ranges
        .iter()
        .zip(&encoded)
        .map(|(r, e)| cycle_change(session, model, clip, r, e, &targets, options))
        .collect::<Result<Vec<_>>>()?;
    let (out, source) = rebuild(model, clip, &take, &ranges, &changes)?;
    if !model.foot_planting {
        return Ok(out);
    }
    // Planting scales in with the translation's weight, so intensity 0 still gives back the input itself.
    let strength = targets.iter().map(|t| t.weight).sum::<f64>().min(1.0);
    if strength == 0.0 {
        return Ok(out);
    }
    let planted = plant_like_input(
        model,
        clip,
        &positions,
        &out,
        source.as_slice_memory_order(),
        timing,
    )?;
    if strength == 1.0 {
        return Ok(planted);
    }
    let mut motion = out.motion().to_owned();
    motion.scaled_add(strength, &(&planted.motion() - &out.motion()));
    Ok(out.with_motion(motion)?)
}

/// One style of a translation: its translator, its weight, and its typical cycle length in frames of the clip.
pub(crate) struct Target<'a> {
    pub(crate) translator: &'a Translator,
    pub(crate) weight: f64,
    frames: f64,
}

/// The requested styles checked (known, weights finite and ≥ 0) and looked up.
pub(crate) fn weighted_targets<'a>(
    model: &'a StyleModel,
    frame_time: f64,
    targets: &[(&str, f64)],
) -> Result<Vec<Target<'a>>> {
    if targets.is_empty() {
        return Err(PipelineError::InvalidParameter {
            name: "targets",
            reason: "no style to translate into".into(),
        });
    }
    targets
        .iter()
        .map(|&(style, weight)| {
            check_weight(style, weight)?;
            let translator = model.translator(style)?;
            // The clip's frame rate may differ from training's.
            let frames = typical_frames(model, style, frame_time).unwrap_or(0.0);
            Ok(Target {
                translator,
                weight,
                frames: frames.max(0.0),
            })
        })
        .collect()
}

/// A target's weight is a finite number ≥ 0; [`PipelineError::InvalidParameter`] (`intensity`) otherwise.
fn check_weight(style: &str, weight: f64) -> Result<()> {
    if weight.is_finite() && weight >= 0.0 {
        Ok(())
    } else {
        Err(PipelineError::InvalidParameter {
            name: "intensity",
            reason: format!("the weight of `{style}` must be a finite number ≥ 0, got {weight}"),
        })
    }
}

/// The style's typical cycle length in frames of `frame_time` seconds, when the model holds its timing.
pub(crate) fn typical_frames(model: &StyleModel, style: &str, frame_time: f64) -> Option<f64> {
    model
        .timing
        .iter()
        .find(|x| x.style == style)
        .map(|x| x.cycle_seconds / frame_time)
}

/// What the translation does to one cycle of the take.
struct CycleChange {
    /// The pose change, in the cycle's own time base (its frames × pose features).
    delta: Array2<f64>,
    /// The cycle's length in the output.
    frames: usize,
    /// Factor on the cycle's horizontal travel.
    speed_factor: f64,
}

/// The change the targets make to the cycle at `range` (its pose, length and speed), by the options' method and
/// timing.
fn cycle_change(
    session: &mut TranslateSession,
    model: &StyleModel,
    clip: &Clip,
    range: &Range<usize>,
    e: &Encoded,
    targets: &[Target<'_>],
    options: &TranslateOptions,
) -> Result<CycleChange> {
    let TranslateOptions { method, timing } = *options;
    // The networks map each frame's value separately, so their change carries frame-to-frame noise that a
    // style does not have; a minimal low-pass removes it (before the change is warped back).
    let mut delta = Array2::zeros((0, 0));
    session.weighted_change_into(
        model,
        e.pose.view(),
        targets.iter().map(|t| (t.translator, t.weight)),
        method,
        &mut delta,
    )?;
    if timing == Timing::Input {
        return Ok(CycleChange {
            delta,
            frames: range.len(),
            speed_factor: 1.0,
        });
    }
    let len = range.len() as f64;
    let target_len = len
        + targets
            .iter()
            .map(|t| t.weight * (t.frames - len))
            .sum::<f64>();
    // Travel: the cycle's own speed moved towards each style's typical speed by its weight.
    let up = model.encoder.up().index();
    let dt = clip.frame_time();
    let own_speed =
        horizontal_travel(e.displacement.view(), up) / ((range.len().max(2) - 1) as f64 * dt);
    let target_speed = own_speed
        + targets
            .iter()
            .map(|t| {
                let s = model
                    .timing
                    .iter()
                    .find(|x| x.style == t.translator.style)
                    .map_or(own_speed, |x| x.speed);
                t.weight * (s - own_speed)
            })
            .sum::<f64>();
    Ok(CycleChange {
        delta,
        frames: (target_len.round() as usize).max(2),
        speed_factor: if own_speed > 0.0 {
            (target_speed / own_speed).max(0.0)
        } else {
            1.0
        },
    })
}

/// Every frame of the take in one segment: a cycle (with its index among `ranges`), or a stretch between or
/// around cycles.
fn segments(ranges: &[Range<usize>], n: usize) -> Vec<(Range<usize>, Option<usize>)> {
    let mut out = Vec::with_capacity(2 * ranges.len() + 1);
    let mut at = 0;
    for (k, r) in ranges.iter().enumerate() {
        if r.start > at {
            out.push((at..r.start, None));
        }
        out.push((r.clone(), Some(k)));
        at = r.end;
    }
    if at < n {
        out.push((at..n, None));
    }
    out
}

/// The rebuilt take, segment by segment: each cycle's pose, change, raw channels and steps resampled to its new
/// length (steps scaled to its new speed), the stretches outside cycles at the input's timing with changes
/// borrowed from the cycles, the changes blended across seams. Also which input frame each output
/// frame comes from (for planting the feet as the input's were).
fn rebuild(
    model: &StyleModel,
    clip: &Clip,
    take: &Encoded,
    ranges: &[Range<usize>],
    changes: &[CycleChange],
) -> Result<(Clip, Array1<f64>)> {
    let up = model.encoder.up().index();
    let segments = segments(ranges, clip.frames());
    let inc = increments(take.displacement.view());
    let mut base_blocks = Vec::with_capacity(segments.len());
    let mut delta_blocks = Vec::with_capacity(segments.len());
    let mut inc_blocks = Vec::with_capacity(segments.len());
    let mut raw_blocks = Vec::with_capacity(segments.len());
    let mut source_blocks = Vec::with_capacity(segments.len());
    // Every cycle's poses and changes, stacked, for the frames outside cycles to borrow from (the take has at
    // least one range: the whole take when it holds no cycle).
    let poses: Vec<ArrayView2<'_, f64>> = ranges
        .iter()
        .map(|r| take.pose.slice(s![r.clone(), ..]))
        .collect();
    let deltas: Vec<ArrayView2<'_, f64>> = changes.iter().map(|c| c.delta.view()).collect();
    let lender_poses = ndarray::concatenate(Axis(0), &poses).map_err(shape_error)?;
    let lender_deltas = ndarray::concatenate(Axis(0), &deltas).map_err(shape_error)?;
    for (r, cycle) in &segments {
        let frames = Array2::from_shape_fn((r.len(), 1), |(t, _)| (r.start + t) as f64);
        let pose = take.pose.slice(s![r.clone(), ..]);
        let raw = clip.motion().slice(s![r.clone(), ..]).to_owned();
        let step = inc.slice(s![r.clone(), ..]);
        match *cycle {
            Some(k) => {
                let change = &changes[k];
                let len = change.frames;
                let resample = Warp::linear(len, r.len());
                base_blocks.push(resample.apply(pose)?);
                delta_blocks.push(resample.apply(change.delta.view())?);
                raw_blocks.push(resample.apply(raw.view())?);
                source_blocks.push(resample.apply(frames.view())?);
                // Per-frame steps: stretched in time, each step shorter or longer so the total travel follows
                // the target speed over the new duration.
                let mut st = resample.apply(step)?;
                let time_ratio = r.len() as f64 / len as f64;
                for mut row in st.rows_mut() {
                    for (c, v) in row.iter_mut().enumerate() {
                        *v *= if c == up {
                            time_ratio
                        } else {
                            change.speed_factor * time_ratio
                        };
                    }
                }
                inc_blocks.push(st);
            }
            None => {
                // Outside cycles, at the input's own timing: each frame takes the change of the cycle frame,
                // among all the take's cycles, whose pose is most like its own.
                let d = borrowed_change(pose, lender_poses.view(), lender_deltas.view());
                base_blocks.push(pose.to_owned());
                delta_blocks.push(smooth_frames(d.view()));
                raw_blocks.push(raw);
                source_blocks.push(frames);
                inc_blocks.push(step.to_owned());
            }
        }
    }
    let mut pose = concat_rows(&base_blocks)?;
    pose += &concat_blended(&delta_blocks, model.blend_frames);
    let displacement = cumulative(concat_rows(&inc_blocks)?.view(), take.displacement.row(0));
    let decoded = model
        .encoder
        .decode(pose.view(), displacement.view(), &take.placement)?;
    let raw = concat_rows(&raw_blocks)?;
    let (_, frame_time, mut motion) = decoded.into_parts();
    for c in not_learned_columns(model) {
        motion.column_mut(c).assign(&raw.column(c));
    }
    // The input's skeleton (its own offsets), not the first training clip's.
    let out = Clip::new(clip.skeleton().clone(), frame_time, motion)?;
    let source = concat_rows(&source_blocks)?.column(0).to_owned();
    Ok((out, source))
}

/// The blocks stacked along the frames.
fn concat_rows(blocks: &[Array2<f64>]) -> Result<Array2<f64>> {
    let views: Vec<ArrayView2<'_, f64>> = blocks.iter().map(|b| b.view()).collect();
    ndarray::concatenate(Axis(0), &views).map_err(shape_error)
}

/// `out` with its feet planted where the input's were (at the input frames `source` maps each output frame to)
/// and where its own feet are low, so a translated walk does not slide on the floor; unchanged when the skeleton
/// has no recognisable feet or no joint that carries the body's translation. `input_positions` are the input's
/// world positions.
fn plant_like_input(
    model: &StyleModel,
    input: &Clip,
    input_positions: &Array3<f64>,
    out: &Clip,
    source: Option<&[f64]>,
    timing: Timing,
) -> Result<Clip> {
    let up = model.encoder.up().index();
    let params = ContactParams::new().up_axis(up);
    let joint = model
        .encoder
        .translation_joint()
        .and_then(|name| input.skeleton().find(name));
    let contacts = foot_contacts_with_positions(input, &params, input_positions);
    let (Some(joint), Some(source), Ok(contacts)) = (joint, source, contacts) else {
        return Ok(out.clone());
    };
    // Planted where the input's feet were planted, and wherever the new pose puts a foot near the floor; not
    // when the input's timing is kept, for the body's path is then the input's (a game engine's root motion).
    let planted = match timing {
        Timing::Style => plant_feet(out, joint, &contacts.remap(source), up, Some(0.1))?,
        Timing::Input => out.clone(),
    };
    // New leg angles can still take a foot below the input's floor between contacts: the body is lifted there.
    // (Contacts of the input are at hand: its floor costs no second forward-kinematics pass.)
    let floor = floor_from_contacts(input.skeleton(), &contacts, &params)?;
    Ok(keep_above_floor(
        &planted,
        joint,
        contacts.feet,
        floor.height,
        up,
    )?)
}

/// A DOF's network covers an input that lies within two spreads of one of its centres (largest activation at
/// least 1/16, [`motionstyle_rbfnn::RbfNetwork::max_activation`]).
const COVERED: f64 = 1.0 / 16.0;

/// Columns of a clip that the model does not learn: copied from the input.
pub(crate) fn not_learned_columns(model: &StyleModel) -> Vec<usize> {
    let enc = model.encoder();
    let sk = enc.skeleton();
    let constant: std::collections::BTreeSet<usize> = enc.constant_channels().into_iter().collect();
    let dropped: Vec<&str> = enc.dropped_joint_names();
    let translation = enc.translation_joint();
    let mut out = Vec::new();
    for (j, joint) in sk.joints().iter().enumerate() {
        let is_dropped = dropped.contains(&joint.name.as_str());
        for (c, kind) in sk.channel_range(j).zip(&joint.channels) {
            let learned = if kind.is_rotation() {
                !is_dropped && !constant.contains(&c)
            } else {
                translation == Some(joint.name.as_str())
            };
            if !learned {
                out.push(c);
            }
        }
    }
    out
}

/// Per-frame displacement steps: row t is `d[t+1] − d[t]`; the last row repeats the previous step.
fn increments(d: ArrayView2<'_, f64>) -> Array2<f64> {
    let n = d.nrows();
    let mut out = Array2::zeros(d.raw_dim());
    for t in 0..n.saturating_sub(1) {
        out.row_mut(t).assign(&(&d.row(t + 1) - &d.row(t)));
    }
    if n >= 2 {
        let prev = out.row(n - 2).to_owned();
        out.row_mut(n - 1).assign(&prev);
    }
    out
}

/// Positions from steps: row 0 is `start`, row t is `start + Σ_{u<t} step[u]`.
fn cumulative(steps: ArrayView2<'_, f64>, start: ndarray::ArrayView1<'_, f64>) -> Array2<f64> {
    let mut out = Array2::zeros(steps.raw_dim());
    let mut at = start.to_owned();
    for (t, mut row) in out.rows_mut().into_iter().enumerate() {
        row.assign(&at);
        at += &steps.row(t);
    }
    out
}

/// [`inverse_spreads_into`] as an array (for the tests).
#[cfg(test)]
fn inverse_spreads(x: ArrayView2<'_, f64>) -> Array1<f64> {
    let mut weight = Vec::new();
    inverse_spreads_into(x, &mut weight, &mut Vec::new());
    Array1::from(weight)
}

/// Per column of `x`, `1 / σ²` for its population standard deviation σ over the rows, or 0 where σ is 0 (below
/// 1e-12) or not finite, into `weight`, with `mean` for the running means (both resized to `x`'s columns). σ is
/// what ndarray's `std_axis(Axis(0), 0.0)` gives: Welford's steps in its order, each `mul_add` fused (a single
/// rounding however it is computed), so the same bits; on x86-64 CPUs with FMA the loop runs compiled for it, the
/// fused steps single instructions instead of library calls.
pub(crate) fn inverse_spreads_into(
    x: ArrayView2<'_, f64>,
    weight: &mut Vec<f64>,
    mean: &mut Vec<f64>,
) {
    // The sums of squared deviations first, then the weights in their place.
    for v in [&mut *weight, &mut *mean] {
        v.clear();
        v.resize(x.ncols(), 0.0);
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU supports FMA (checked just above), the only requirement of `welford_fma`.
        unsafe { welford_fma(x, weight, mean) };
        spreads_to_weights(weight, x.nrows());
        return;
    }
    welford(x, weight, mean);
    spreads_to_weights(weight, x.nrows());
}

/// [`welford`] compiled for FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
fn welford_fma(x: ArrayView2<'_, f64>, sum_sq: &mut [f64], mean: &mut [f64]) {
    welford(x, sum_sq, mean);
}

/// Welford's running sums of squared deviations per column of `x` (rows in order), into `sum_sq` (zeros, one per
/// column), as ndarray's `var_axis` runs them, with the running means in `mean` (zeros as well).
#[inline(always)]
fn welford(x: ArrayView2<'_, f64>, sum_sq: &mut [f64], mean: &mut [f64]) {
    for (i, row) in x.rows().into_iter().enumerate() {
        let count = (i + 1) as f64;
        for ((m, q), &v) in mean.iter_mut().zip(sum_sq.iter_mut()).zip(row) {
            let delta = v - *m;
            *m += delta / count;
            *q = (v - *m).mul_add(delta, *q);
        }
    }
}

/// `1 / σ²` in place of the sums of squared deviations of `n` rows (σ² = sum / n), 0 where σ is not above 1e-12
/// or not finite.
fn spreads_to_weights(sum_sq: &mut [f64], n: usize) {
    for q in sum_sq {
        let s = (*q / n as f64).sqrt();
        *q = if s > 1e-12 && s.is_finite() {
            1.0 / (s * s)
        } else {
            0.0
        };
    }
}

/// For each frame of `poses` (a stretch outside cycles), the row of `change` (cycles' changes, one row per frame
/// of `cycle`, the cycles' poses stacked) at the cycle frame whose pose is nearest, each feature measured in
/// units of its spread over those frames (features constant over them are left out).
///
/// The frames before a take's first cycle and after its last are mostly partial steps: a change that depends on
/// the gait phase (the stride, the swing) belongs on them as much as on the cycles, and the nearest pose finds
/// the phase without a phase estimate. A standing frame finds the cycle's stance frames.
pub(crate) fn borrowed_change(
    poses: ArrayView2<'_, f64>,
    cycle: ArrayView2<'_, f64>,
    change: ArrayView2<'_, f64>,
) -> Array2<f64> {
    let mut out = Array2::zeros((poses.nrows(), change.ncols()));
    if cycle.nrows() == 0 {
        return out;
    }
    let (mut weight, mut nearest) = (Vec::new(), Vec::new());
    inverse_spreads_into(cycle, &mut weight, &mut Vec::new());
    nearest_frames_into(poses, cycle, &weight, &mut nearest);
    for (mut row, &j) in out.rows_mut().into_iter().zip(&nearest) {
        row.assign(&change.row(j));
    }
    out
}

/// For each frame of `poses`, the frame of `cycle` whose pose is nearest in the `weight`ed distance (the
/// features' [`inverse_spreads_into`] over `cycle`), into `nearest`: the search of [`borrowed_change`]. Nothing
/// for an empty `cycle`.
pub(crate) fn nearest_frames_into(
    poses: ArrayView2<'_, f64>,
    cycle: ArrayView2<'_, f64>,
    weight: &[f64],
    nearest: &mut Vec<usize>,
) {
    nearest.clear();
    if cycle.nrows() == 0 {
        return;
    }
    // The search starts at the previous frame's nearest (neighbouring frames have neighbouring poses), and a
    // candidate's sum is abandoned once it passes the best so far; ties go to the first candidate, as in a
    // plain scan, so the result is the plain scan's.
    let mut hint = 0;
    for p in poses.rows() {
        let at = |j: usize| cycle.row(j);
        let mut best = (
            weighted_distance_within(p, at(hint), weight, f64::INFINITY),
            hint,
        );
        for j in (0..cycle.nrows()).filter(|&j| j != hint) {
            let d = weighted_distance_within(p, at(j), weight, best.0);
            if d < best.0 || (d == best.0 && j < best.1) {
                best = (d, j);
            }
        }
        hint = best.1;
        nearest.push(best.1);
    }
}

/// `Σ wᵢ (aᵢ − bᵢ)²` summed in order, or a partial sum above `bound` once one passes it (checked every 4 terms
/// of rows that are slices, every 8 otherwise): the terms are ≥ 0 and rounding is monotone, so the full sum would
/// pass it too.
fn weighted_distance_within(
    a: ArrayView1<'_, f64>,
    b: ArrayView1<'_, f64>,
    w: &[f64],
    bound: f64,
) -> f64 {
    // Rows of standard-layout arrays are slices (the same sums, read without strides, four terms at a time).
    if let (Some(a), Some(b)) = (a.as_slice(), b.as_slice()) {
        let n = a.len().min(b.len()).min(w.len());
        let mut s = 0.0;
        let whole = n - n % 4;
        for i in (0..whole).step_by(4) {
            let (x, y, v) = (&a[i..i + 4], &b[i..i + 4], &w[i..i + 4]);
            for k in 0..4 {
                s += v[k] * (x[k] - y[k]) * (x[k] - y[k]);
            }
            if s > bound {
                return s;
            }
        }
        for i in whole..n {
            s += w[i] * (a[i] - b[i]) * (a[i] - b[i]);
        }
        return s;
    }
    distance_within(a.iter().zip(&b).zip(w), bound)
}

/// The sum of `w (x − y)²` over `terms` in order, abandoned above `bound` as [`weighted_distance_within`] says.
#[inline(always)]
fn distance_within<'a>(
    terms: impl Iterator<Item = ((&'a f64, &'a f64), &'a f64)>,
    bound: f64,
) -> f64 {
    let mut s = 0.0;
    for (k, ((x, y), w)) in terms.enumerate() {
        s += w * (x - y) * (x - y);
        if k % 8 == 7 && s > bound {
            return s;
        }
    }
    s
}

fn shape_error(e: ndarray::ShapeError) -> PipelineError {
    PipelineError::InvalidParameter {
        name: "segments",
        reason: e.to_string(),
    }
}

/// Each column low-passed along the frames with the binomial kernel [1, 4, 6, 4, 1] / 16 (ends clamped).
pub(crate) fn smooth_frames(x: ArrayView2<'_, f64>) -> Array2<f64> {
    let mut out = Array2::zeros(x.raw_dim());
    smooth_frames_into(x, out.view_mut());
    out
}

/// [`smooth_frames`] into `out`, of `x`'s shape.
pub(crate) fn smooth_frames_into(x: ArrayView2<'_, f64>, mut out: ndarray::ArrayViewMut2<'_, f64>) {
    const K: [f64; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];
    out.fill(0.0);
    let n = x.nrows();
    for t in 0..n {
        for (k, w) in K.iter().enumerate() {
            let u = (t + k).saturating_sub(2).min(n - 1);
            out.row_mut(t).scaled_add(*w, &x.row(u));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::session::StyleChange;
    use super::*;
    use motionstyle_rbfnn::TranslationEnsemble;
    use ndarray::{Array1, ArrayView1};

    /// Frames outside cycles take the change of the cycle frame with the nearest pose: here a stretch that
    /// replays frames 7, 2 and 5 of a cycle (plus a constant feature, which must not count) gets those rows.
    #[test]
    fn outside_frames_borrow_the_change_of_the_nearest_pose() {
        let cycle = Array2::from_shape_fn((10, 3), |(t, j)| match j {
            0 => (t as f64 * 0.6).sin(),
            1 => (t as f64 * 0.6).cos() * 40.0,
            _ => 5.0,
        });
        let change = Array2::from_shape_fn((10, 2), |(t, j)| (t * 10 + j) as f64);
        let mut stretch =
            ndarray::stack(Axis(0), &[cycle.row(7), cycle.row(2), cycle.row(5)]).expect("stack");
        stretch.column_mut(2).fill(-100.0);
        let d = borrowed_change(stretch.view(), cycle.view(), change.view());
        assert_eq!(d.column(0).to_vec(), vec![70.0, 20.0, 50.0]);
        assert_eq!(d.column(1).to_vec(), vec![71.0, 21.0, 51.0]);
    }

    /// The spreads' weights are those of ndarray's `std_axis` to the bit, from the FMA and the portable loop:
    /// columns of mixed scales, a constant one (weight 0), one with a NaN (weight 0), and one row.
    #[test]
    fn spread_weights_are_std_axis_to_the_bit() {
        let reference = |x: ArrayView2<'_, f64>| {
            x.std_axis(Axis(0), 0.0).mapv(|s| {
                if s > 1e-12 && s.is_finite() {
                    1.0 / (s * s)
                } else {
                    0.0
                }
            })
        };
        let bits = |a: &Array1<f64>| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for rows in [1, 2, 7, 35] {
            let mut x = Array2::from_shape_fn((rows, 6), |(t, j)| match j {
                0 => (t as f64 * 0.37).sin() * 40.0 + 1e3,
                1 => 5.0,
                2 => (t * t) as f64 * 1e-7,
                _ => ((t * 31 + j * 17) % 23) as f64 * 17.3 - 190.0,
            });
            x[[0, 5]] = f64::NAN;
            let got = inverse_spreads(x.view());
            assert_eq!(bits(&got), bits(&reference(x.view())), "{rows} rows");
            // The portable loop (the one CPUs without FMA run) too.
            let (mut sum_sq, mut mean) = (vec![0.0; x.ncols()], vec![0.0; x.ncols()]);
            welford(x.view(), &mut sum_sq, &mut mean);
            spreads_to_weights(&mut sum_sq, rows);
            assert_eq!(bits(&Array1::from(sum_sq)), bits(&got));
            assert_eq!((got[1], got[5]), (0.0, 0.0));
        }
    }

    /// The pruned search starting from the previous frame's nearest picks what a plain scan picks. Frame 1 is
    /// nearest row 0 (the previous frame's), but row 1 comes within 5 % of it in its first 8 features alone
    /// before it ends farther; frame 3 lies exactly halfway between rows 0 and 1, after a frame on row 1, and
    /// the first row wins the tie.
    #[test]
    fn the_pruned_nearest_pose_search_is_the_plain_scan() {
        let near: Vec<f64> = [[0.3; 8], [0.5; 8]].concat();
        let cycle = ndarray::stack(
            Axis(0),
            &[
                Array1::zeros(16).view(),
                ArrayView1::from(&near),
                Array1::ones(16).view(),
            ],
        )
        .expect("stack");
        let change = Array2::from_shape_fn((3, 1), |(t, _)| t as f64);
        let towards: Vec<f64> = [[0.0; 8], [0.3; 8]].concat();
        let between = cycle.row(1).mapv(|v| v / 2.0);
        let poses = ndarray::stack(
            Axis(0),
            &[
                cycle.row(0),
                ArrayView1::from(&towards),
                cycle.row(1),
                between.view(),
            ],
        )
        .expect("stack");
        let d = borrowed_change(poses.view(), cycle.view(), change.view());
        assert_eq!(d.column(0).to_vec(), vec![0.0, 0.0, 1.0, 0.0]);
    }

    /// The translated trajectory of `x` by `t`'s networks: `x` plus their change.
    fn run_translator(t: &Translator, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        let mut change = Array2::zeros((0, 0));
        StyleChange::default().change_into(
            t,
            &x.to_owned(),
            TranslationMethod::Networks,
            &mut change,
        )?;
        Ok(change + x)
    }

    /// A translator of 2 DOFs over 5 frames from 4 pairs, standardised with mean 1 and scale 2.
    fn translator() -> (Translator, Vec<Array2<f64>>) {
        let pair = |n: f64| {
            let x = Array2::from_shape_fn((5, 2), |(t, j)| (t as f64 + n + j as f64).sin());
            let y = x.mapv(|v| 1.5 * v + 0.3);
            (x, y)
        };
        let (inputs, outputs): (Vec<_>, Vec<_>) = (0..4).map(|n| pair(n as f64 * 0.4)).unzip();
        let ensemble = TranslationEnsemble::params(0.5)
            .max_neurons(4)
            .fit(&inputs, &outputs)
            .expect("fit");
        let t = Translator {
            style: "s".into(),
            ensemble: Some(ensemble),
            residual: false,
            input_scale: Array1::zeros(0),
            setting: None,
            choice: None,
            mean: Array1::from_elem(2, 1.0),
            scale: Array1::from_elem(2, 2.0),
            style_mean: Array2::from_shape_fn((5, 2), |(t, j)| t as f64 + 10.0 * j as f64),
            neutral_mean: Array2::from_shape_fn((5, 2), |(t, _)| 0.5 * t as f64),
            low: Array2::from_elem((5, 2), -100.0),
            high: Array2::from_elem((5, 2), 100.0),
        };
        (t, inputs)
    }

    #[test]
    fn covered_inputs_get_the_networks_and_far_ones_the_mean_offset() {
        let (t, inputs) = translator();
        // A training input (standardised): every DOF's network covers it, the output is the networks'.
        let x = inputs[1].mapv(|v| v * 2.0 + 1.0);
        let networks = t
            .ensemble
            .as_ref()
            .unwrap()
            .predict(inputs[1].view())
            .expect("predict")
            * 2.0
            + 1.0;
        let max_diff = |a: ArrayView1<'_, f64>, b: ArrayView1<'_, f64>| {
            (&a - &b).iter().fold(0.0f64, |m, v| m.max(v.abs()))
        };
        let out = run_translator(&t, x.view()).expect("run");
        for j in 0..2 {
            // (x − mean) / scale gives back the training input up to rounding only.
            assert!(max_diff(out.column(j), networks.column(j)) < 1e-9);
        }
        // DOF 1 moved far off: it gets input + (style mean − neutral mean); DOF 0 keeps the network's.
        let mut far = x.clone();
        far.column_mut(1).mapv_inplace(|v| v + 1e4);
        let out = run_translator(&t, far.view()).expect("run");
        assert!(max_diff(out.column(0), networks.column(0)) < 1e-9);
        let offset = &t.style_mean.column(1) - &t.neutral_mean.column(1);
        let want = &far.column(1) + &offset;
        assert!(max_diff(out.column(1), want.view()) < 1e-9);
    }

    #[test]
    fn partly_covered_inputs_blend_linearly_in_the_activation() {
        let (t, inputs) = translator();
        let x = inputs[2].clone();
        // Push DOF 0 along the first frame until the activation is 1/32 (half the cover threshold).
        let net = &t.ensemble.as_ref().unwrap().ensemble().members()[0];
        let mut probe = x.clone();
        let mut step = 0.0;
        while net.max_activation(probe.column(0)).expect("support") > COVERED / 2.0 {
            step += 1e-3;
            probe[[0, 0]] = x[[0, 0]] + step;
        }
        let a = net.max_activation(probe.column(0)).expect("support");
        let keep = a / COVERED;
        assert!((0.45..0.5).contains(&keep), "{keep}");
        let raw = probe.mapv(|v| v * 2.0 + 1.0);
        let out = run_translator(&t, raw.view()).expect("run");
        let networks = t
            .ensemble
            .as_ref()
            .unwrap()
            .predict(probe.view())
            .expect("predict");
        let offset = (&t.style_mean.column(0) - &t.neutral_mean.column(0)) / 2.0;
        let fallback = &probe.column(0) + &offset;
        let want = (&networks.column(0) * keep + &fallback * (1.0 - keep)) * 2.0 + 1.0;
        let err = (&out.column(0) - &want)
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-9, "{err:e}");
    }

    #[test]
    fn network_outputs_stay_inside_the_training_range() {
        let (mut t, inputs) = translator();
        let networks = t
            .ensemble
            .as_ref()
            .unwrap()
            .predict(inputs[0].view())
            .expect("predict");
        // A range that the networks' output leaves at one cell on each side.
        t.low = networks.clone();
        t.high = networks.clone();
        t.low[[2, 0]] += 0.25;
        t.high[[2, 0]] += 0.5;
        t.high[[3, 1]] -= 0.25;
        t.low[[3, 1]] -= 0.5;
        let x = inputs[0].mapv(|v| v * 2.0 + 1.0);
        let out = run_translator(&t, x.view()).expect("run");
        let standard = out.mapv(|v| (v - 1.0) / 2.0);
        assert!((standard[[2, 0]] - t.low[[2, 0]]).abs() < 1e-12);
        assert!((standard[[3, 1]] - t.high[[3, 1]]).abs() < 1e-12);
        assert!((standard[[0, 0]] - networks[[0, 0]]).abs() < 1e-9);
    }
}
