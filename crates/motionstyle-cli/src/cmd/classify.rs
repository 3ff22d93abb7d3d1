//! `motionstyle classify`: the style of motion files, by a trained model.

use std::path::PathBuf;

use motionstyle::mocap::formats::{ReadOptions, read_motion};
use motionstyle::pipeline::{StyleModel, classify_style};

/// Arguments of `classify`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file written by `train`.
    #[arg(long, value_name = "MODEL.json")]
    model: PathBuf,
    /// Motion files to classify.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// Print a JSON array of `{"file", "style", "votes": {style: share}, "cycles"}`.
    #[arg(long)]
    json: bool,
}

/// Runs `classify`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let model = StyleModel::load(&a.model)?;
    let mut out = Vec::new();
    for f in &a.files {
        let clip = read_motion(f, &ReadOptions::default())?;
        let c =
            classify_style(&model, &clip).map_err(|e| anyhow::anyhow!("{}: {e}", f.display()))?;
        if !a.json {
            let share = c.votes.get(&c.style).copied().unwrap_or(0.0);
            println!(
                "{}: {} ({:.0} % of {} cycles)",
                f.display(),
                c.style,
                100.0 * share,
                c.cycles.len()
            );
        }
        out.push(serde_json::json!({
            "file": f, "style": c.style, "votes": c.votes, "cycles": c.cycles, "whole_clip": c.whole_clip,
        }));
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    }
    Ok(())
}
