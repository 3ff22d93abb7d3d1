//! `motionstyle sf-model`: how well M Gaussian RBFs model style features (the paper's Table 2 and Fig. 3).

use std::path::PathBuf;

use anyhow::Context;

use motionstyle::experiments::plot::rmse_plot;
use motionstyle::experiments::reports::{encode_set, sf_rmse_table};
use motionstyle::pipeline::StyleModelParams;

use super::data::{DataArgs, list};

/// The plot `--plot DIR` writes.
const PLOT: &str = "sf_rmse.svg";

/// Arguments of `sf-model`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    data: DataArgs,
    /// The neutral style the style features are measured from.
    #[arg(long, value_name = "STYLE")]
    neutral: String,
    /// The stylistic styles, comma-separated.
    #[arg(long, value_name = "A,B")]
    styles: String,
    /// Largest number of RBFs per DOF, 1 to 1000 (more RBFs than a cycle has frames model nothing more).
    #[arg(long, default_value_t = 8, value_name = "M",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    max_rbf: usize,
    /// Print JSON: `rmse_per_dof` as `{style: [RMSE for M = 1..max]}`.
    #[arg(long)]
    json: bool,
    /// Write an SVG plot of RMSE/DOF against M into DIR (Fig. 3).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// Runs `sf-model`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let styles = list(&a.styles);
    if styles.is_empty() {
        anyhow::bail!("--styles: give at least one style");
    }
    let neutral = [a.neutral.clone()];
    a.data
        .check_styles(&[("--neutral", &neutral), ("--styles", &styles)])?;
    let mut wanted = styles.clone();
    wanted.push(a.neutral.clone());
    if let Some(dir) = &a.plot {
        a.data.refuse_overwrite(&dir.join(PLOT))?;
    }
    let takes = a.data.labelled(&wanted)?;
    let params = StyleModelParams::new().segmentation(a.data.mode()?);
    let set = encode_set(&params, &takes)?;
    let table = sf_rmse_table(&params, &set, &a.neutral, &styles, a.max_rbf)?;
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("--plot {}", dir.display()))?;
        rmse_plot(&dir.join(PLOT), &table)?;
    }
    if a.json {
        crate::out::json(&table, true)?;
    } else {
        for (s, row) in &table.rmse_per_dof {
            let cells: Vec<String> = row.iter().map(|r| format!("{r:.2}")).collect();
            crate::out::outln!("{s:>12}: {}", cells.join(" "))?;
        }
    }
    Ok(())
}
