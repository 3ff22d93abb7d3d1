//! `motionstyle train`: a style model from a labelled data set.

use std::path::PathBuf;

use motionstyle::pipeline::{Pairing, StyleModel, StyleModelParams, WarpMethod};

use super::data::{DataArgs, list};

/// Arguments of `train`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    data: DataArgs,
    /// Styles to learn, comma-separated (default: every style in the selected takes).
    #[arg(long, value_name = "A,B")]
    styles: Option<String>,
    /// The neutral style: the model also learns to translate it into every other style (it joins the styles).
    #[arg(long, value_name = "N")]
    neutral: Option<String>,
    /// Time warping: cow (default), dtw or linear.
    #[arg(long, default_value = "cow")]
    warp: String,
    /// Translation training pairs: balanced (default; every neutral cycle used about equally often) or nearest
    /// (each stylistic cycle with its most similar neutral cycle).
    #[arg(long, default_value = "balanced")]
    pairing: String,
    /// Spread factor of the translation networks (a multiple of the median distance between their inputs;
    /// default 1, the classifiers' too). `evaluate` reports the factor its inner folds chose.
    #[arg(long, value_name = "F")]
    translate_spread: Option<f64>,
    /// Goal of the translation networks, a fraction of the targets' variance (default 0.01, the classifiers'
    /// too). `evaluate` reports the goal its inner folds chose.
    #[arg(long, value_name = "F")]
    translate_goal: Option<f64>,
    /// Principal components for classification.
    #[arg(long, default_value_t = 10)]
    components: usize,
    /// Where to write the model file (JSON).
    #[arg(long, short = 'o', value_name = "MODEL.json")]
    out: PathBuf,
    /// Print a JSON summary instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `train`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut styles = a.styles.as_deref().map(list).unwrap_or_default();
    if let Some(n) = &a.neutral
        && !styles.is_empty()
        && !styles.contains(n)
    {
        styles.push(n.clone());
    }
    let takes = a.data.labelled(&styles)?;
    let mut params = StyleModelParams::new()
        .segmentation(a.data.mode()?)
        .warp(a.warp.parse::<WarpMethod>()?)
        .pairing(a.pairing.parse::<Pairing>()?)
        .components(a.components)
        .neutral(a.neutral.clone());
    if let Some(f) = a.translate_spread {
        params = params.translate_spread_factor(f);
    }
    if let Some(f) = a.translate_goal {
        params = params.translate_goal_fraction(f);
    }
    eprintln!("training on {} takes ...", takes.len());
    let mut bar = crate::progress::Bar::new();
    let model = StyleModel::fit_with_progress(&params, &takes, &mut |p| bar.update(p));
    bar.finish();
    let model = model?;
    model.save(&a.out)?;
    let d = model.describe();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "model": a.out, "styles": d.styles, "neutral": d.neutral, "translates_to": d.translates_to,
                "sequences": d.sequences, "takes": d.training_files.len(), "reference_frames": d.reference_frames,
                "components": d.components, "warp": d.warp, "resampled": model.summary().resampled,
                "whole_takes": model.summary().whole_takes.len(),
            }))?
        );
    } else {
        println!(
            "wrote {}: styles {:?}, {} sequences from {} takes, reference {} frames, {} PCs, warp {}{}",
            a.out.display(),
            d.styles,
            d.sequences,
            d.training_files.len(),
            d.reference_frames,
            d.components,
            d.warp,
            if d.translates_to.is_empty() {
                String::new()
            } else {
                format!(", translates to {:?}", d.translates_to)
            }
        );
    }
    Ok(())
}
