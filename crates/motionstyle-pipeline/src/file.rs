//! Model files: versioned, self-describing JSON.
//!
//! A file is one JSON object: `format` (always `"motionstyle-model"`), `version` (this library writes and reads
//! [`FORMAT_VERSION`]), `written_by`, a readable `description` (styles, neutral style, skeleton signature, warping
//! and PCA settings, training files), and `model`, the fitted state. Floats are written so that they read back
//! bit for bit.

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

    /// The model as a model-file JSON string.
    ///
    /// # Errors
    /// Only if serialisation fails (it does not for a fitted model).
    pub fn to_json(&self) -> Result<String> {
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
    /// version, or is damaged (the reason gives the line and column).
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
        Ok(env.model)
    }

    /// Writes the model file (replacing `path` if it exists: the caller named it as the output).
    ///
    /// # Errors
    /// [`PipelineError::ModelFile`] when the file cannot be written.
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
