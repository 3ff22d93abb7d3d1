//! `motionstyle train`: a style model from a labelled data set.

use std::path::PathBuf;

use motionstyle::experiments::reports::{training_line, training_summary};
use motionstyle::experiments::training::TrainSettings;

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
    /// Spread of the translation networks, a multiple of each DOF's median distance between neutral training
    /// trajectories (default: chosen by inner take-grouped folds from 0.5, 1, 2).
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    translate_spread: Option<f64>,
    /// Ridge parameter λ of the translation networks per training pair (default: chosen by inner folds from
    /// 0.01, 0.1, 1).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    translate_lambda: Option<f64>,
    /// Neuron cap per translation network (default: chosen by inner folds from 5, 10, 20).
    #[arg(long, value_name = "N")]
    translate_neurons: Option<usize>,
    /// Goal of the translation networks, a fraction of their targets' mean square (default 0.01, the
    /// classifiers' too).
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    translate_goal: Option<f64>,
    /// Ridge parameter λ of the classification networks per training sequence (default: chosen by inner
    /// folds from 0, 0.001, 0.01, 0.1).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    classify_lambda: Option<f64>,
    /// Use the defaults (spread 1, λ 0.1, 10 neurons; classification λ 0) instead of choosing the settings not
    /// given by inner folds.
    #[arg(long)]
    no_auto: bool,
    /// The paper's translation networks, which learn the stylistic trajectory itself, instead of the residual
    /// over input + the style's mean offset.
    #[arg(long)]
    direct: bool,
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
    let neutral: Vec<String> = a.neutral.iter().cloned().collect();
    a.data
        .check_styles(&[("--neutral", &neutral), ("--styles", &styles)])?;
    a.data.refuse_overwrite(&a.out)?;
    // Everything that can be checked is checked before the progress line is drawn; the line is erased before
    // any later error is printed, so an error is always the first line the user sees.
    let params = TrainSettings {
        segmentation: a.data.mode()?,
        warp: a.warp.clone(),
        pairing: a.pairing.clone(),
        components: a.components,
        neutral: a.neutral.clone(),
        translate_spread: a.translate_spread,
        translate_goal: a.translate_goal,
        translate_lambda: a.translate_lambda,
        translate_neurons: a.translate_neurons,
        classify_lambda: a.classify_lambda,
        auto: !a.no_auto,
        residual: !a.direct,
    }
    .params()?;
    let takes = a.data.labelled(&styles)?;
    let mut bar = crate::progress::Bar::new(format!("training on {} takes", takes.len()));
    let model = params.fit_with_progress(&takes, &mut |p| bar.update(p));
    bar.finish();
    let model = model?;
    model.save(&a.out)?;
    if a.json {
        crate::out::json(&training_summary(&model, &a.out), true)
    } else {
        crate::out::print(&(training_line(&model, &a.out) + "\n"))
    }
}
