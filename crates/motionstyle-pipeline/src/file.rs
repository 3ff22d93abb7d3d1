//! Model files: versioned, self-describing JSON.
//!
//! A file is one JSON object: `format` (always `"motionstyle-model"`), `version` (this library writes and reads
//! [`FORMAT_VERSION`]), `written_by`, a readable `description` (styles, neutral style, skeleton signature, warping
//! and PCA settings, training files), and `model`, the fitted state. Floats are written so that they read back
//! bit for bit.
//!
//! Reading checks the whole model once ([`StyleModel::validate`]: ranges, shapes, consistency between parts), so
//! a damaged or hand-edited file is refused when it is loaded, naming the field at fault, rather than failing
//! later as if the clip being classified were at fault; writing runs the same check, so no file is written that
//! would not load.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::model::StyleModel;
use crate::{PipelineError, Result};

/// The model-file format version this library writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const FORMAT_NAME: &str = "motionstyle-model";

/// What a model file says about itself, readable without the fitted state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelDescription {
    /// Styles the model classifies.
    pub styles: Vec<String>,
    /// The neutral style, when it translates.
    pub neutral: Option<String>,
    /// Styles it translates into.
    pub translates_to: Vec<String>,
    /// `name(parent)[channels]` for every joint: the layout clips must have.
    pub skeleton: Vec<String>,
    /// Segmentation mode.
    pub segmentation: String,
    /// Warping method, COW segment and slack.
    pub warp: String,
    /// Frames of the reference time base.
    pub reference_frames: usize,
    /// Principal components used for classification.
    pub components: usize,
    /// Training takes.
    pub training_files: Vec<String>,
    /// Training sequences.
    pub sequences: usize,
}

#[derive(Serialize, Deserialize)]
struct Envelope<M> {
    format: String,
    version: u32,
    written_by: String,
    description: ModelDescription,
    model: M,
}

#[derive(Deserialize)]
struct Header {
    format: Option<String>,
    version: Option<u32>,
}

impl StyleModel {
    /// What the model file would say about this model.
    pub fn describe(&self) -> ModelDescription {
        let sk = self.skeleton();
        ModelDescription {
            styles: self.styles.clone(),
            neutral: self.neutral.clone(),
            translates_to: self
                .translation_styles()
                .into_iter()
                .map(String::from)
                .collect(),
            skeleton: sk
                .joints()
                .iter()
                .map(|j| {
                    let parent = j.parent.map_or(String::new(), |p| sk.joint(p).name.clone());
                    let ch: Vec<&str> = j.channels.iter().map(|c| c.bvh_name()).collect();
                    format!("{}({parent})[{}]", j.name, ch.join(" "))
                })
                .collect(),
            segmentation: self.segmentation.to_string(),
            warp: format!(
                "{:?} segment {} slack {}",
                self.plan.method, self.plan.segment, self.plan.slack
            ),
            reference_frames: self.reference_frames(),
            components: self.pca.n_components(),
            training_files: self.summary.takes.clone(),
            sequences: self.summary.sequences.len(),
        }
    }

    /// Checks the whole model as loading a model file does: every number finite and in the range training
    /// allows (with upper bounds where a number alone sizes an allocation, e.g. a style's `cycle_seconds` in
    /// (0, 600] s), every array of the shape its consumer expects (the reference frames × pose features, the PCA,
    /// the networks, each translator's standardisation and trajectories), and the parts consistent (styles
    /// sorted and distinct, the neutral style among them, one translator into every other style and one timing
    /// per style).
    ///
    /// # Errors
    /// [`PipelineError::ModelFile`] (path `<memory>`) whose reason names the first field at fault, as
    /// `model.<field path>: <why>`.
    pub fn validate(&self) -> Result<()> {
        crate::validate::validate(self).map_err(|reason| PipelineError::ModelFile {
            path: "<memory>".into(),
            reason,
        })
    }

    /// The model as a model-file JSON string.
    ///
    /// The model is checked first ([`StyleModel::validate`]), so that no file is written that would not load.
    ///
    /// # Errors
    /// [`PipelineError::ModelFile`] for a model that fails the check (a fitted model passes it), or if
    /// serialisation fails.
    pub fn to_json(&self) -> Result<String> {
        self.validate()?;
        let env = Envelope {
            format: FORMAT_NAME.into(),
            version: FORMAT_VERSION,
            written_by: concat!("motionstyle ", env!("CARGO_PKG_VERSION")).into(),
            description: self.describe(),
            model: self,
        };
        serde_json::to_string(&env).map_err(|e| PipelineError::ModelFile {
            path: "<memory>".into(),
            reason: e.to_string(),
        })
    }

    /// Reads a model from a model-file JSON string; `name` is used in error messages.
    ///
    /// # Errors
    /// [`PipelineError::ModelFile`] when the text is not a motionstyle model file, was written by a newer format
    /// version, or is damaged: unreadable JSON (the reason gives the line and column), or a model that fails the
    /// check of the whole model (the reason names the field at fault, e.g. `model.timing[0].cycle_seconds: 0 is
    /// not in (0, 600] s`; see [`StyleModel::validate`]).
    pub fn from_json(text: &str, name: &str) -> Result<StyleModel> {
        let bad = |reason: String| PipelineError::ModelFile {
            path: name.to_owned(),
            reason,
        };
        let header: Header =
            serde_json::from_str(text).map_err(|e| bad(format!("not a model file: {e}")))?;
        if header.format.as_deref() != Some(FORMAT_NAME) {
            return Err(bad(format!(
                "not a motionstyle model file (format {:?})",
                header.format
            )));
        }
        match header.version {
            Some(FORMAT_VERSION) => {}
            Some(v) if v > FORMAT_VERSION => {
                return Err(bad(format!(
                    "written in format version {v} by a newer motionstyle; this one reads version {FORMAT_VERSION}"
                )));
            }
            v => return Err(bad(format!("unsupported format version {v:?}"))),
        }
        let env: Envelope<StyleModel> =
            serde_json::from_str(text).map_err(|e| bad(format!("damaged: {e}")))?;
        crate::validate::validate(&env.model).map_err(bad)?;
        Ok(env.model)
    }

    /// Writes the model file (replacing `path` if it exists: the caller named it as the output).
    ///
    /// # Errors
    /// [`PipelineError::ModelFile`] when the model fails its check ([`StyleModel::validate`]) or the file cannot
    /// be written.
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = self.to_json()?;
        std::fs::write(path, text).map_err(|e| PipelineError::ModelFile {
            path: path.display().to_string(),
            reason: e.to_string(),
        })
    }

    /// Reads a model file.
    ///
    /// # Errors
    /// [`PipelineError::ModelFile`] when it cannot be read or is not a usable model file.
    pub fn load(path: &Path) -> Result<StyleModel> {
        let text = std::fs::read_to_string(path).map_err(|e| PipelineError::ModelFile {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::from_json(&text, &path.display().to_string())
    }
}
