//! `motionstyle classify`: the style of motion files, by a trained model.

use std::path::PathBuf;

use motionstyle::experiments::reports::{classified_json, classified_line};
use motionstyle::experiments::translation::classify_files;
use motionstyle::pipeline::StyleModel;

/// Arguments of `classify`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file written by `train`.
    #[arg(long, value_name = "MODEL.json")]
    model: PathBuf,
    /// Motion files to classify: `.bvh`, or `.amc` with `--asf`.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// The ASF skeleton of the `.amc` files (BVH files among them have their own).
    #[arg(long, value_name = "SKELETON.asf")]
    asf: Option<PathBuf>,
    /// Frames per second of the `.amc` files (default 120, CMU's rate).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    fps: Option<f64>,
    /// Print a JSON array of `{"file", "style", "votes": {style: share}, "cycles"}`.
    #[arg(long)]
    json: bool,
}

/// Runs `classify`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let model = StyleModel::load(&a.model)?;
    let mut out = Vec::new();
    // Classified in parallel, reported in the files' order (the first failing file's error, as one by one).
    let verdicts = classify_files(&model, &a.files, a.asf.as_deref(), a.fps)?;
    for (f, c) in a.files.iter().zip(verdicts) {
        let c = c?;
        if c.whole_clip {
            // Not a gait cycle: the answer is the style nearest to a clip of another kind (standing, too short).
            crate::out::note!(
                "motionstyle: warning: {}: no complete gait cycle; the whole clip was classified as one sequence",
                f.display()
            );
        }
        if !a.json {
            crate::out::outln!("{}", classified_line(f, &c))?;
        }
        out.push(classified_json(f, &c));
    }
    if a.json {
        crate::out::json(&out, true)?;
    }
    Ok(())
}
