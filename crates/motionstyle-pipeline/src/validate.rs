//! The check of a whole [`StyleModel`] read from a model file (issue 14): every field in its range, every array
//! of the shape its consumer expects, and the parts consistent with each other, so that a damaged or hand-edited
//! file is refused when it is loaded, naming the field at fault, instead of panicking, allocating without bound,
//! or giving silently wrong answers later (when it would look like a fault of the clip being classified).
//!
//! The ranges are the ones training enforces, by the same checks where a lower crate has them
//! ([`CycleParams::check`](motionstyle_mocap::cycles::CycleParams::check), the COW plan's check,
//! [`PoseEncoder::validate`](motionstyle_mocap::pose::PoseEncoder::validate), the networks' `validate`). Upper
//! bounds are set only where a number sizes an allocation or a loop by itself; arrays stored in full (the
//! reference, the networks, the means) cost the file's own size, so their sizes only have to agree.

use std::fmt::Display;

use motionstyle_mocap::MocapError;
use motionstyle_warp::{Cow, WarpError};
use ndarray::{Array1, Array2};

use crate::model::{StyleModel, Translator};
use crate::translators::TranslationSetting;

/// The longest typical sequence a style's timing may give, in seconds: translated sequences are resampled to
/// this duration (cycle_seconds / frame time frames each), so it sizes an allocation. Gait cycles last 0.4-3 s
/// (the cycle detector allows at most [`motionstyle_mocap::cycles::MAX_SECONDS`]), but a model trained on whole
/// takes (segmentation `whole`) has the takes' durations here, which can be minutes; ten minutes at 120 fps and
/// 300 channels is 170 MB per translated sequence, a bound that refuses damage (1e6 s) without refusing a long
/// recording.
pub(crate) const MAX_CYCLE_SECONDS: f64 = 600.0;

/// What is wrong with a model: `model.<field path>: <why>`.
type Fault = String;

fn fault(field: impl Display, why: impl Display) -> Fault {
    format!("model.{field}: {why}")
}

/// A number as a reason shows it: plainly, or in exponent form when it is very large or very small.
fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Checks the whole model; the first fault found names its field path (`model.translators[1].scale: ...`).
pub(crate) fn validate(m: &StyleModel) -> Result<(), Fault> {
    styles(m)?;
    cycles(m)?;
    m.encoder
        .validate()
        .map_err(|e| mocap_fault("encoder", e))?;
    let p = m.encoder.n_pose_features();
    let frames = reference(m, p)?;
    plan(m, frames)?;
    pca(m, p)?;
    classifier(m, frames)?;
    if !(m.classify_lambda.is_finite() && m.classify_lambda >= 0.0) {
        return Err(fault(
            "classify_lambda",
            format!("{} is not a finite number ≥ 0", num(m.classify_lambda)),
        ));
    }
    translators(m, frames, p)?;
    timing(m)?;
    // `blend_frames` needs no bound: stitching never ramps further than half of either neighbouring block.
    summary(m)
}

fn mocap_fault(part: &str, e: MocapError) -> Fault {
    match e {
        MocapError::InvalidParameter { name, reason } => fault(format!("{part}.{name}"), reason),
        e => fault(part, e),
    }
}

fn styles(m: &StyleModel) -> Result<(), Fault> {
    if m.styles.len() < 2 {
        return Err(fault(
            "styles",
            format!("{:?}: a model knows at least two styles", m.styles),
        ));
    }
    for (i, s) in m.styles.iter().enumerate() {
        if s.is_empty() {
            return Err(fault(format!("styles[{i}]"), "an empty name"));
        }
        if i > 0 && m.styles[i - 1] >= *s {
            let why = if m.styles[i - 1] == *s {
                format!("`{s}` is given twice")
            } else {
                format!(
                    "`{s}` after `{}`: training keeps the styles sorted",
                    m.styles[i - 1]
                )
            };
            return Err(fault(format!("styles[{i}]"), why));
        }
    }
    if let Some(n) = &m.neutral
        && !m.styles.contains(n)
    {
        return Err(fault(
            "neutral",
            format!("`{n}` is not one of the styles {:?}", m.styles),
        ));
    }
    Ok(())
}

fn cycles(m: &StyleModel) -> Result<(), Fault> {
    m.cycles.check().map_err(|e| match e {
        // The check names the setters; the file names the fields.
        MocapError::InvalidParameter { name, reason } => {
            let field = match name {
                "smoothing" => "smoothing_s",
                "min_stance" => "min_stance_s",
                "floor_window" => "floor_window_s",
                "cycle_duration" => "min_cycle_s/max_cycle_s",
                other => other,
            };
            fault(format!("cycles.{field}"), reason)
        }
        e => fault("cycles", e),
    })
}

/// The reference's frame count, once its shape and values are checked.
fn reference(m: &StyleModel, p: usize) -> Result<usize, Fault> {
    let (frames, cols) = m.reference.dim();
    if frames < 2 {
        return Err(fault(
            "reference",
            format!("{frames} frames: warping needs at least 2"),
        ));
    }
    if cols != p {
        return Err(fault(
            "reference",
            format!("{cols} columns, the encoder has {p} pose features"),
        ));
    }
    finite("reference", &m.reference)?;
    Ok(frames)
}

fn plan(m: &StyleModel, frames: usize) -> Result<(), Fault> {
    let (segment, slack) = (m.plan.segment, m.plan.slack);
    // Every plan holds a valid COW segment and slack (training fits them whatever the method).
    Cow::params(segment, slack).check().map_err(|e| match e {
        WarpError::InvalidParameter { name, .. } => fault(format!("plan.{name}"), e),
        e => fault("plan.segment/slack", e),
    })?;
    // Training makes the segment the smallest valid one at least a fraction (≤ 1) of the reference long; a
    // slack longer than the reference could never be used, and it sizes COW's search band.
    if slack > frames {
        return Err(fault(
            "plan.slack",
            format!("{slack} frames, the reference has {frames}"),
        ));
    }
    if segment > frames.max(Cow::min_segment(slack)) {
        return Err(fault(
            "plan.segment",
            format!("{segment} points, the reference has {frames} frames"),
        ));
    }
    Ok(())
}

fn pca(m: &StyleModel, p: usize) -> Result<(), Fault> {
    // Deserialisation has checked the PCA's own parts (mean, components, spectrum) fit together and are finite.
    if m.pca.n_features() != p {
        return Err(fault(
            "pca.mean",
            format!(
                "{} features, the reference has {p} pose features",
                m.pca.n_features()
            ),
        ));
    }
    if m.pca.n_components() < 2 {
        return Err(fault(
            "pca.components",
            format!(
                "{} components: classification needs at least 2",
                m.pca.n_components()
            ),
        ));
    }
    Ok(())
}

fn classifier(m: &StyleModel, frames: usize) -> Result<(), Fault> {
    let c = &m.classifier;
    c.validate().map_err(|e| fault("classifier", e))?;
    if c.labels() != m.styles.as_slice() {
        return Err(fault(
            "classifier.labels",
            format!("{:?}, the model's styles are {:?}", c.labels(), m.styles),
        ));
    }
    if c.frames() != frames {
        return Err(fault(
            "classifier.frames",
            format!("{}, the reference has {frames} frames", c.frames()),
        ));
    }
    if c.components() != m.pca.n_components() {
        return Err(fault(
            "classifier.components",
            format!(
                "{}, the PCA keeps {} components",
                c.components(),
                m.pca.n_components()
            ),
        ));
    }
    Ok(())
}

fn translators(m: &StyleModel, frames: usize, p: usize) -> Result<(), Fault> {
    let Some(neutral) = &m.neutral else {
        if m.translators.is_empty() {
            return Ok(());
        }
        return Err(fault(
            "translators",
            format!(
                "{} translators, but the model has no neutral style to translate from",
                m.translators.len()
            ),
        ));
    };
    for (k, t) in m.translators.iter().enumerate() {
        let at = format!("translators[{k}]");
        if !m.styles.contains(&t.style) || t.style == *neutral {
            return Err(fault(
                format!("{at}.style"),
                format!(
                    "`{}` is not one of the styles other than the neutral `{neutral}`",
                    t.style
                ),
            ));
        }
        if m.translators[..k].iter().any(|u| u.style == t.style) {
            return Err(fault(
                format!("{at}.style"),
                format!("a second translator into `{}`", t.style),
            ));
        }
        translator(t, &at, frames, p)?;
    }
    // Training makes one translator into every style but the neutral one.
    if let Some(s) = m
        .styles
        .iter()
        .find(|s| *s != neutral && !m.translators.iter().any(|t| &t.style == *s))
    {
        return Err(fault("translators", format!("no translator into `{s}`")));
    }
    Ok(())
}

fn translator(t: &Translator, at: &str, frames: usize, p: usize) -> Result<(), Fault> {
    let per_feature = |name: &str, v: &Array1<f64>, positive: bool| -> Result<(), Fault> {
        if v.len() != p {
            return Err(fault(
                format!("{at}.{name}"),
                format!("{} values, the reference has {p} pose features", v.len()),
            ));
        }
        if let Some((j, x)) = v
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && (!positive || **x > 0.0)))
        {
            let want = if positive {
                "a finite number > 0"
            } else {
                "finite"
            };
            return Err(fault(
                format!("{at}.{name}[{j}]"),
                format!("{} is not {want}", num(*x)),
            ));
        }
        Ok(())
    };
    per_feature("mean", &t.mean, false)?;
    per_feature("scale", &t.scale, true)?;
    // Residual translators divide their input by `input_scale`; other ones do not use it (old files hold none).
    if t.residual || !t.input_scale.is_empty() {
        per_feature("input_scale", &t.input_scale, true)?;
    }
    // Trajectories (reference frames × pose features); files written before they were kept hold empty ones,
    // which only the paper's form can do without.
    let trajectory = |name: &str, a: &Array2<f64>, required: bool| -> Result<(), Fault> {
        if a.is_empty() && !required {
            return Ok(());
        }
        if a.dim() != (frames, p) {
            return Err(fault(
                format!("{at}.{name}"),
                format!(
                    "{} × {}, the reference is {frames} frames × {p} pose features",
                    a.nrows(),
                    a.ncols()
                ),
            ));
        }
        finite(&format!("{at}.{name}"), a)
    };
    trajectory("style_mean", &t.style_mean, t.residual)?;
    trajectory("neutral_mean", &t.neutral_mean, t.residual)?;
    trajectory("low", &t.low, false)?;
    trajectory("high", &t.high, !t.low.is_empty())?;
    if t.high.dim() != t.low.dim() {
        return Err(fault(
            format!("{at}.low"),
            format!("{:?}, but `high` is {:?}", t.low.dim(), t.high.dim()),
        ));
    }
    if let Some(((f, j), _)) = t.low.indexed_iter().find(|(ij, lo)| **lo > t.high[*ij]) {
        return Err(fault(
            format!("{at}.low"),
            format!("above `high` at frame {f}, feature {j}"),
        ));
    }
    match &t.ensemble {
        Some(e) => {
            let field = format!("{at}.ensemble");
            e.validate().map_err(|err| fault(&field, err))?;
            if e.frames() != frames || e.dofs() != p {
                return Err(fault(
                    field,
                    format!(
                        "{} frames × {} DOFs, the reference is {frames} frames × {p} pose features",
                        e.frames(),
                        e.dofs()
                    ),
                ));
            }
        }
        None if !t.residual => {
            return Err(fault(
                format!("{at}.ensemble"),
                "none, but the paper's form (not residual) needs its networks",
            ));
        }
        None => {}
    }
    if let Some(s) = &t.setting {
        setting(s, &format!("{at}.setting"))?;
    }
    if let Some(c) = &t.choice {
        for (i, (s, _)) in c.candidates.iter().enumerate() {
            setting(s, &format!("{at}.choice.candidates[{i}]"))?;
        }
    }
    Ok(())
}

/// A translation setting in the ranges training's parameter check allows.
fn setting(s: &TranslationSetting, at: &str) -> Result<(), Fault> {
    if !(s.spread.is_finite() && s.spread > 0.0) {
        return Err(fault(
            format!("{at}.spread"),
            format!("{} is not a finite number > 0", num(s.spread)),
        ));
    }
    if !(s.lambda.is_finite() && s.lambda >= 0.0) {
        return Err(fault(
            format!("{at}.lambda"),
            format!("{} is not a finite number ≥ 0", num(s.lambda)),
        ));
    }
    if s.neurons == 0 {
        return Err(fault(format!("{at}.neurons"), "0: at least 1"));
    }
    Ok(())
}

fn timing(m: &StyleModel) -> Result<(), Fault> {
    for (k, t) in m.timing.iter().enumerate() {
        let at = format!("timing[{k}]");
        if !m.styles.contains(&t.style) {
            return Err(fault(
                format!("{at}.style"),
                format!("`{}` is not one of the styles {:?}", t.style, m.styles),
            ));
        }
        if m.timing[..k].iter().any(|u| u.style == t.style) {
            return Err(fault(
                format!("{at}.style"),
                format!("a second timing of `{}`", t.style),
            ));
        }
        if !(t.cycle_seconds > 0.0 && t.cycle_seconds <= MAX_CYCLE_SECONDS) {
            return Err(fault(
                format!("{at}.cycle_seconds"),
                format!(
                    "{} is not in (0, {MAX_CYCLE_SECONDS}] s",
                    num(t.cycle_seconds)
                ),
            ));
        }
        if !(t.speed.is_finite() && t.speed >= 0.0) {
            return Err(fault(
                format!("{at}.speed"),
                format!("{} is not a finite number ≥ 0", num(t.speed)),
            ));
        }
        if t.sequences == 0 {
            return Err(fault(
                format!("{at}.sequences"),
                "0: a style is timed from at least one training sequence",
            ));
        }
    }
    if let Some(s) = m
        .styles
        .iter()
        .find(|s| !m.timing.iter().any(|t| &t.style == *s))
    {
        return Err(fault("timing", format!("no timing of `{s}`")));
    }
    Ok(())
}

fn summary(m: &StyleModel) -> Result<(), Fault> {
    let s = &m.summary;
    let takes = s.takes.len();
    for (i, q) in s.sequences.iter().enumerate() {
        if q.take >= takes || q.start >= q.end {
            return Err(fault(
                format!("summary.sequences[{i}]"),
                format!(
                    "take {} frames {}..{}: needs a take of the {takes} and a non-empty range",
                    q.take, q.start, q.end
                ),
            ));
        }
    }
    if let Some((i, k)) = s.whole_takes.iter().enumerate().find(|(_, k)| **k >= takes) {
        return Err(fault(
            format!("summary.whole_takes[{i}]"),
            format!("take {k} of {takes}"),
        ));
    }
    if !s.sequences.is_empty() && s.reference >= s.sequences.len() {
        return Err(fault(
            "summary.reference",
            format!("sequence {} of {}", s.reference, s.sequences.len()),
        ));
    }
    if s.resampled > s.sequences.len() {
        return Err(fault(
            "summary.resampled",
            format!("{} of {} sequences", s.resampled, s.sequences.len()),
        ));
    }
    Ok(())
}

fn finite(field: &str, a: &Array2<f64>) -> Result<(), Fault> {
    match a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        Some(((f, j), v)) => Err(fault(field, format!("{v} at frame {f}, feature {j}"))),
        None => Ok(()),
    }
}
