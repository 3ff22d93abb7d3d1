//! `motionstyle evaluate`: the paper's tables on a labelled data set, with baselines, translation metrics and
//! ablations, written as `report.json`, `report.md` and `report.html`.

use std::path::PathBuf;

use motionstyle::experiments::evaluation::{
    EvaluationParams, evaluate, export_features, feature_files,
};
use motionstyle::experiments::page::{REPORT_FILES, extras, write_reports};
use motionstyle::experiments::selection::{evaluate_options, parse_pairs};
use motionstyle::pipeline::StyleModelParams;

use super::data::{DataArgs, list};

/// Arguments of `evaluate`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "DIR is created when missing. report.json, report.md and report.html in it are replaced; \
    nothing else in it is touched."
)]
pub struct Args {
    #[command(flatten)]
    data: DataArgs,
    /// Binary pairs of styles to classify, `a:b,c:d` (pairs should not mix themes).
    #[arg(long, value_name = "A:B,C:D")]
    pairs: String,
    /// The neutral style: its held-out takes are translated into each style of each pair.
    #[arg(long, value_name = "N")]
    neutral: Option<String>,
    /// Seed of the take order in folds.
    #[arg(long, default_value_t = 2013)]
    seed: u64,
    /// A learning curve: training takes per style, comma-separated (`2,4`); each outer fold's training takes
    /// are subsampled to k per style (3 seeded draws per fold) for translation and classification. Each k must be
    /// smaller than the fewest takes of a style of the pairs and the neutral style (every fold holds one out).
    #[arg(long, value_name = "K,K")]
    train_takes: Option<String>,
    /// Styles to classify all at once (N-way, take-grouped folds), comma-separated.
    #[arg(long, value_name = "A,B,C")]
    classes: Option<String>,
    /// Skip the ablations (warping, representation, joints, spread).
    #[arg(long)]
    no_ablations: bool,
    /// Also write each pair's cycle features (reference and PCA fitted on all its takes) as CSV into DIR:
    /// `A_B_raw.csv`, `A_B_pca.csv` and `A_B_meta.csv` (`label,group`), the inputs of
    /// `crates/motionstyle-eval/peers/sklearn_baselines.py --features ... --meta ...`.
    #[arg(long, value_name = "DIR")]
    export_features: Option<PathBuf>,
    /// Folder for the reports.
    #[arg(long, short = 'o', value_name = "DIR")]
    out: PathBuf,
    /// Print report.json to standard output as well.
    #[arg(long)]
    json: bool,
}

/// Runs `evaluate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let pairs = parse_pairs(&list(&a.pairs))?;
    let mode = a.data.mode()?;
    let classes = a.classes.as_deref().map(list).unwrap_or_default();
    let train_takes = a.train_takes.as_deref().map(list).unwrap_or_default();
    let o = evaluate_options(&pairs, a.neutral.as_deref(), &classes, &train_takes)?;
    let neutral: Vec<String> = a.neutral.iter().cloned().collect();
    a.data.check_styles(&[
        ("--pairs", &o.pair_styles),
        ("--neutral", &neutral),
        ("--classes", &o.classes),
    ])?;
    let params = EvaluationParams::new(pairs.clone(), a.neutral.clone())
        .model(StyleModelParams::new().segmentation(mode))
        .seed(a.seed)
        .train_takes(o.train_takes)
        .classes(o.classes)
        .ablations(!a.no_ablations);
    // Before any motion file is read: a k the folds cannot give is refused, naming the flag (issue 14).
    params
        .check_train_takes(&a.data.takes_per_style(&o.styles)?)
        .map_err(|e| anyhow::anyhow!("--train-takes: {e}"))?;
    let mut outputs: Vec<PathBuf> = REPORT_FILES.iter().map(|f| a.out.join(f)).collect();
    if let Some(dir) = &a.export_features {
        outputs.extend(feature_files(dir, &pairs));
    }
    for output in &outputs {
        a.data.refuse_overwrite(output)?;
    }
    let takes = a.data.labelled(&o.styles)?;
    if let Some(dir) = &a.export_features {
        export_features(
            dir,
            &StyleModelParams::new().segmentation(mode),
            &takes,
            &pairs,
        )?;
    }
    // The progress line is erased before any error is printed (see `progress`): an error is the first line seen.
    let mut bar = crate::progress::Bar::new(format!("evaluating on {} takes", takes.len()));
    let report = evaluate(&params, &takes, &mut |(name, done, total)| {
        bar.update_named(name, done, total)
    });
    bar.finish();
    let report = report?;
    bar.status("plots and viewer ...");
    let extras = extras(
        &StyleModelParams::new().segmentation(mode),
        &takes,
        report.style_features.as_ref(),
        a.neutral.as_deref(),
    );
    bar.finish();
    write_reports(&a.out, &report, &extras?)?;
    if a.json {
        crate::out::json(&report, true)
    } else {
        crate::out::outln!(
            "wrote {}/report.{{json,md,html}} in {:.1} s",
            a.out.display(),
            report.runtime_s
        )
    }
}
