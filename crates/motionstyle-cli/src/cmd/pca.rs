//! `motionstyle pca`: explained variance of the postures of a data set (the paper's Figs. 7 and 8).

use std::collections::BTreeMap;
use std::path::PathBuf;

use motionstyle::pipeline::StyleModelParams;
use motionstyle::pipeline::reports::{encode_set, pca_report};

use super::data::DataArgs;
use crate::plot::{Series, chart};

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
    let takes = a.data.labelled(&[])?;
    let params = StyleModelParams::new().segmentation(a.data.mode()?);
    let set = encode_set(&params, &takes)?;
    let (pca, report) = pca_report(&set)?;
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir)?;
        let mut cum = 0.0;
        let curve: Vec<(f64, f64)> = report
            .explained_variance_ratio
            .iter()
            .take(30)
            .enumerate()
            .map(|(i, r)| {
                cum += r;
                ((i + 1) as f64, 100.0 * cum)
            })
            .collect();
        chart(
            &dir.join("pca_variance.svg"),
            "Variance explained by the first PCs",
            "components",
            "cumulative %",
            &[Series {
                label: "cumulative explained variance".into(),
                points: curve,
            }],
            true,
        )?;
        for (a_, b_) in [(0usize, 1usize), (0, 7)] {
            if b_ >= pca.n_components() {
                continue;
            }
            let mut by_style: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
            for (pose, style) in set.poses.iter().zip(&set.styles) {
                let z = pca.transform(pose.view())?;
                by_style
                    .entry(style)
                    .or_default()
                    .extend(z.rows().into_iter().map(|r| (r[a_], r[b_])));
            }
            let series: Vec<Series> = by_style
                .into_iter()
                .map(|(s, p)| Series {
                    label: s.to_string(),
                    points: p,
                })
                .collect();
            chart(
                &dir.join(format!("pca_pc{}_pc{}.svg", a_ + 1, b_ + 1)),
                &format!("PC{} against PC{}", a_ + 1, b_ + 1),
                &format!("PC{}", a_ + 1),
                &format!("PC{}", b_ + 1),
                &series,
                false,
            )?;
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        let six: f64 = report.explained_variance_ratio.iter().take(6).sum();
        println!(
            "{} postures × {} pose features from {} sequences: 6 PCs explain {:.1} %; 90/95/99 % need {:?}",
            report.samples,
            report.features,
            report.sequences,
            100.0 * six,
            report.components_for
        );
    }
    Ok(())
}
