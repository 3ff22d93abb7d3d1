//! `motionstyle pca`: explained variance of the postures of a data set (the paper's Figs. 7 and 8).

use std::path::PathBuf;

use anyhow::Context;

use motionstyle::experiments::plot::pca_plots;
use motionstyle::experiments::reports::{encode_set, pca_report};
use motionstyle::pipeline::StyleModelParams;

use super::data::DataArgs;

/// The plots `--plot DIR` writes: the variance curve, PC1-PC2 and PC1-PC8.
const PLOTS: [&str; 3] = ["pca_variance.svg", "pca_pc1_pc2.svg", "pca_pc1_pc8.svg"];

/// Arguments of `pca`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    data: DataArgs,
    /// Print JSON: `explained_variance_ratio` (every component) and `components_for` 90/95/99 %.
    #[arg(long)]
    json: bool,
    /// Write SVG plots into DIR: the variance curve (Fig. 7) and PC1-PC2, PC1-PC8 scatters by style (Fig. 8).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// Runs `pca`.
pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(dir) = &a.plot {
        for name in PLOTS {
            a.data.refuse_overwrite(&dir.join(name))?;
        }
    }
    let takes = a.data.labelled(&[])?;
    let params = StyleModelParams::new().segmentation(a.data.mode()?);
    let set = encode_set(&params, &takes)?;
    let (pca, report) = pca_report(&set)?;
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("--plot {}", dir.display()))?;
        pca_plots(dir, &PLOTS, &set, &pca, &report)?;
    }
    if a.json {
        crate::out::json(&report, true)?;
    } else {
        let six: f64 = report.explained_variance_ratio.iter().take(6).sum();
        crate::out::outln!(
            "{} postures × {} pose features from {} sequences: 6 PCs explain {:.1} %; 90/95/99 % need {:?}",
            report.samples,
            report.features,
            report.sequences,
            100.0 * six,
            report.components_for
        )?;
    }
    Ok(())
}
