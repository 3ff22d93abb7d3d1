//! `motionstyle retarget`: a take moved onto another humanoid skeleton ([`motionstyle_mocap::retarget`]).

use std::path::{Path, PathBuf};

use motionstyle_mocap::formats::{self, ReadOptions, WriteOptions};
use motionstyle_mocap::retarget::{HumanJoint, JointMap, Retargeter};
use motionstyle_mocap::{Clip, bvh};

use crate::{ExperimentsError, Result};

/// What to retarget where: the options of `motionstyle retarget`.
#[derive(Clone, Debug, Default)]
pub struct RetargetJob {
    /// The take to read (`.bvh`, or `.amc` with [`Self::asf`]).
    pub input: PathBuf,
    /// The ASF skeleton of an `.amc` input.
    pub asf: Option<PathBuf>,
    /// A BVH file whose skeleton the take is moved onto (its motion is not used).
    pub to: PathBuf,
    /// The input skeleton's joint map (JSON, [`JointMap::load`]); found by name when `None`.
    pub map_from: Option<PathBuf>,
    /// The target skeleton's joint map; found by name when `None`.
    pub map_to: Option<PathBuf>,
    /// Where to write the result (`.bvh`, `.glb`, `.gltf`).
    pub output: PathBuf,
}

/// What [`retarget_file`] did.
#[derive(Clone, Debug)]
pub struct Retargeted {
    /// The take on the target skeleton.
    pub clip: Clip,
    /// Each target joint that follows an input joint: (canonical role, input joint, target joint).
    pub mapped: Vec<(HumanJoint, String, String)>,
    /// Target leg length over input leg length: the factor on the body's travel.
    pub scale: f64,
}

/// Runs the job: reads the take and the target skeleton, maps both (from the files given, else by name), moves
/// the motion and writes it.
///
/// # Errors
/// [`crate::ExperimentsError::WouldOverwrite`] when the output is one of the inputs; the readers' errors, naming
/// the file and line; [`motionstyle_mocap::MocapError::Unmapped`] listing the canonical joints a skeleton lacks.
pub fn retarget_file(job: &RetargetJob) -> Result<Retargeted> {
    let mut inputs = vec![("IN", job.input.as_path()), ("--to", job.to.as_path())];
    for (flag, path) in [
        ("--asf", &job.asf),
        ("--map-from", &job.map_from),
        ("--map-to", &job.map_to),
    ] {
        if let Some(p) = path {
            inputs.push((flag, p.as_path()));
        }
    }
    crate::files::refuse_overwrite(&job.output, &inputs)?;
    let options = ReadOptions {
        asf: job.asf.clone(),
        ..ReadOptions::default()
    };
    let clip = formats::read_motion(&job.input, &options)?;
    let target = bvh::read_file(&job.to)?;
    // Errors of the mapping name the file whose skeleton they are about.
    let map = |file: &Option<PathBuf>, clip: &Clip, name: &Path| -> Result<JointMap> {
        let map = match file {
            Some(f) => JointMap::load(f),
            None => JointMap::auto(clip.skeleton()),
        };
        map.map_err(|e| ExperimentsError::from(e).in_step(name.display().to_string()))
    };
    let from = map(&job.map_from, &clip, &job.input)?;
    let to = map(&job.map_to, &target, &job.to)?;
    let plan = Retargeter::new(clip.skeleton(), &from, target.skeleton(), &to).map_err(|e| {
        let step = format!("{} onto {}", job.input.display(), job.to.display());
        ExperimentsError::from(e).in_step(step)
    })?;
    let out = plan.run(&clip)?;
    let name = stem(&job.output);
    formats::write_motion(&job.output, &[(name, &out)], &WriteOptions::default())?;
    Ok(Retargeted {
        clip: out,
        mapped: plan.mapped().to_vec(),
        scale: plan.scale(),
    })
}

impl Retargeted {
    /// `{"output", "frames", "scale", "mapped": [{"joint", "from", "to"}]}`, what `retarget --json` prints.
    pub fn json(&self, output: &Path) -> serde_json::Value {
        let mapped: Vec<_> = (self.mapped.iter())
            .map(|(h, from, to)| serde_json::json!({"joint": h.name(), "from": from, "to": to}))
            .collect();
        let frames = self.clip.frames();
        serde_json::json!({"output": output, "frames": frames, "scale": self.scale, "mapped": mapped})
    }

    /// The one line `retarget` prints.
    pub fn text(&self, output: &Path) -> String {
        let (frames, joints) = (self.clip.frames(), self.mapped.len());
        let out = output.display();
        format!(
            "wrote {out}: {frames} frames, {joints} joints mapped, travel ×{:.4}\n",
            self.scale
        )
    }
}

fn stem(path: &Path) -> &str {
    path.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("motion")
}
