//! `motionstyle translate`: a take read from a file, translated into a style by a model file, written to a file
//! ([`motionstyle_pipeline::translate_with_options`]).

use std::path::{Path, PathBuf};

use motionstyle_mocap::Clip;
use motionstyle_mocap::formats::{self, ReadOptions, WriteOptions};
use motionstyle_pipeline::{
    ClassifySession, StyleModel, Timing, TranslateOptions, translate_with_options,
};
use rayon::prelude::*;

use crate::{ExperimentsError, Result};

/// Reads a take as the commands that take one do: `.bvh`, or `.amc` with its `asf` skeleton and `fps` (default
/// 120, CMU's rate).
///
/// # Errors
/// The readers' errors, naming the file and line; options that do not fit the format (an `asf` for a BVH).
pub fn read_take(input: &Path, asf: Option<&Path>, fps: Option<f64>) -> Result<Clip> {
    let options = ReadOptions {
        asf: asf.map(Path::to_path_buf),
        fps,
        ..ReadOptions::default()
    };
    Ok(formats::read_motion(input, &options)?)
}

/// The inputs a job reads, each with the name the user knows it by, for
/// [`crate::files::refuse_overwrite`]: `IN`, `--model` and, when given, `--asf`.
pub fn take_and_model<'a>(
    input: &'a Path,
    model: &'a Path,
    asf: Option<&'a Path>,
) -> Vec<(&'static str, &'a Path)> {
    let mut inputs = vec![("IN", input), ("--model", model)];
    inputs.extend(asf.map(|a| ("--asf", a)));
    inputs
}

/// A take, a model and a style, and where to write the result: the options `motionstyle translate` and
/// `motionstyle stream` share.
#[derive(Clone, Debug, Default)]
pub struct StyleJob {
    /// The model file (written by `train --neutral N`).
    pub model: PathBuf,
    /// The target style.
    pub style: String,
    /// How much of the style: 0 gives back the input, 1 the translation.
    pub intensity: f64,
    /// Other styles blended in, each `STYLE:WEIGHT` ([`crate::selection::translation_targets`]).
    pub blend: Vec<String>,
    /// The take to read (`.bvh`, or `.amc` with [`Self::asf`]).
    pub input: PathBuf,
    /// The ASF skeleton of an `.amc` input.
    pub asf: Option<PathBuf>,
    /// Frames per second of an `.amc` input (default 120).
    pub fps: Option<f64>,
    /// Where to write the result (`.bvh`, `.glb`, `.gltf`).
    pub output: PathBuf,
}

impl StyleJob {
    /// Refuses an output that is one of the inputs, then checks the styles and weights: the targets.
    ///
    /// # Errors
    /// [`ExperimentsError::WouldOverwrite`]; [`ExperimentsError::BadOption`] for a bad intensity or blend.
    pub fn targets(&self) -> Result<Vec<(String, f64)>> {
        let inputs = take_and_model(&self.input, &self.model, self.asf.as_deref());
        crate::files::refuse_overwrite(&self.output, &inputs)?;
        crate::selection::translation_targets(&self.style, self.intensity, &self.blend)
    }

    /// Reads the take ([`read_take`]).
    ///
    /// # Errors
    /// The readers' errors, naming the file and line.
    pub fn read_take(&self) -> Result<Clip> {
        read_take(&self.input, self.asf.as_deref(), self.fps)
    }
}

/// What to translate into what: the options of `motionstyle translate`.
#[derive(Clone, Debug, Default)]
pub struct TranslateJob {
    /// The take, model, style and output.
    pub take: StyleJob,
    /// Keep the input's timing and body path ([`Timing::Input`]) instead of the style's.
    pub keep_timing: bool,
    /// glTF output: add a skinned stick body.
    pub body: bool,
}

/// What [`translate_file`] did.
#[derive(Clone, Debug)]
pub struct Translated {
    /// The translation, as written.
    pub clip: Clip,
    /// Frames of the input take.
    pub input_frames: usize,
}

/// Runs the job: refuses an output that is one of the inputs, reads the model and the take, translates it and
/// writes the result. When the take is on another skeleton than the model's, `retargeted` is called with the
/// number of joints mapped between the two before the translation starts.
///
/// # Errors
/// [`ExperimentsError::WouldOverwrite`] when the output is one of the inputs; [`ExperimentsError::BadOption`]
/// for a bad intensity or blend; the model file's and the readers' errors; [`ExperimentsError::InInput`] naming
/// the take when the translation fails (an unknown style, a skeleton that cannot be retargeted).
pub fn translate_file(job: &TranslateJob, retargeted: &mut dyn FnMut(usize)) -> Result<Translated> {
    let t = &job.take;
    let targets = t.targets()?;
    let model = StyleModel::load(&t.model)?;
    let clip = t.read_take()?;
    let refs: Vec<(&str, f64)> = targets.iter().map(|(s, w)| (s.as_str(), *w)).collect();
    let at = |e| ExperimentsError::in_input(&t.input, e);
    if let Some(mapped) = model.joint_mapping(&clip).map_err(at)? {
        retargeted(mapped.len());
    }
    let timing = match job.keep_timing {
        true => Timing::Input,
        false => Timing::Style,
    };
    let options = TranslateOptions::new().timing(timing);
    let out = translate_with_options(&model, &clip, &refs, &options).map_err(at)?;
    let write = WriteOptions {
        body: job.body,
        ..WriteOptions::default()
    };
    formats::write_motion(&t.output, &[(t.style.as_str(), &out)], &write)?;
    Ok(Translated {
        clip: out,
        input_frames: clip.frames(),
    })
}

/// Reads one take of `motionstyle classify` and classifies it: `asf` and `fps` apply to an `.amc` file only (a
/// BVH has its own skeleton and rate, and refuses them).
///
/// # Errors
/// The readers' errors, naming the file and line; [`ExperimentsError::InInput`] naming the take when the model
/// cannot classify it.
pub fn classify_file(
    model: &StyleModel,
    file: &Path,
    asf: Option<&Path>,
    fps: Option<f64>,
) -> Result<motionstyle_pipeline::ClipClassification> {
    let clip = read_to_classify(file, asf, fps)?;
    motionstyle_pipeline::classify_style(model, &clip)
        .map_err(|e| ExperimentsError::in_input(file, e))
}

/// A take to classify: `asf` and `fps` apply to an `.amc` file only.
fn read_to_classify(file: &Path, asf: Option<&Path>, fps: Option<f64>) -> Result<Clip> {
    let amc = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("amc"));
    read_take(file, asf.filter(|_| amc), fps.filter(|_| amc))
}

/// [`classify_file`] of each of `files`, in their order: the files are read and classified in parallel (one
/// [`ClassifySession`] per worker thread), each verdict the one [`classify_file`] gives, whatever the thread
/// count.
///
/// # Errors
/// The model's warping plan refused (only a damaged model has one); each file's own errors are its entry's.
pub fn classify_files(
    model: &StyleModel,
    files: &[PathBuf],
    asf: Option<&Path>,
    fps: Option<f64>,
) -> Result<Vec<Result<motionstyle_pipeline::ClipClassification>>> {
    let session = ClassifySession::new(model)?;
    Ok(files
        .par_iter()
        .map_init(
            || session.clone(),
            |session, file| {
                let clip = read_to_classify(file, asf, fps)?;
                session
                    .classify(model, &clip)
                    .map_err(|e| ExperimentsError::in_input(file, e))
            },
        )
        .collect())
}
