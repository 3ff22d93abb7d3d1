//! The data-set arguments shared by `train`, `pca`, `sf-model` and `evaluate`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use motionstyle::experiments::selection;
use motionstyle::mocap::cycles::Segmentation;
use motionstyle::mocap::dataset::DatasetSpec;
use motionstyle::pipeline::LabelledClip;

/// Where the labelled takes are and which of them to use.
#[derive(clap::Args, Debug, Clone)]
pub struct DataArgs {
    /// Folder of motion files with a labels table.
    #[arg(long, value_name = "DIR")]
    pub data: PathBuf,
    /// The labels table: CSV with columns `file,style` (optional `actor`, `content`, `take`, others kept as
    /// metadata). Default: DIR/labels.csv.
    #[arg(long, value_name = "F")]
    pub labels: Option<PathBuf>,
    /// Keep only takes whose COLUMN equals VALUE (repeatable; all must hold).
    #[arg(long = "filter", value_name = "COL=VALUE")]
    pub filters: Vec<String>,
    /// How takes become sequences: `auto` (gait cycles, or the whole take when it holds none), `cycles` (takes
    /// without a cycle are skipped with a warning) or `whole` (each file is one sequence).
    #[arg(long, default_value = "auto", value_name = "MODE")]
    pub segmentation: String,
}

impl DataArgs {
    /// The segmentation mode.
    pub fn mode(&self) -> anyhow::Result<Segmentation> {
        self.segmentation
            .parse::<Segmentation>()
            .map_err(|e| anyhow::anyhow!("--segmentation: {e}"))
    }

    /// The data set these arguments select (with `styles` when given).
    fn spec(&self, styles: &[String]) -> anyhow::Result<DatasetSpec> {
        let labels = self.labels.as_deref();
        Ok(selection::spec(&self.data, labels, &self.filters, styles)?)
    }

    /// The selected takes as labelled clips, restricted to `styles` when given.
    pub fn labelled(&self, styles: &[String]) -> anyhow::Result<Vec<LabelledClip>> {
        Ok(selection::labelled(&self.spec(styles)?)?)
    }

    /// Checks the styles that flags name (`named` pairs a flag, `--neutral`, with the styles it gave) against
    /// the labels table, after the filters, before any motion file is read (`selection::check_styles`).
    pub fn check_styles(&self, named: &[(&str, &[String])]) -> anyhow::Result<()> {
        Ok(selection::check_styles(&self.spec(&[])?, named)?)
    }

    /// The takes of each style the selection (restricted to `styles`) holds, counted in the labels table.
    pub fn takes_per_style(&self, styles: &[String]) -> anyhow::Result<BTreeMap<String, usize>> {
        Ok(selection::takes_per_style(&self.spec(styles)?)?)
    }

    /// Refuses to write `output` over the labels table or a selected take (the message names both).
    pub fn refuse_overwrite(&self, output: &std::path::Path) -> anyhow::Result<()> {
        Ok(selection::refuse_overwrite(
            &self.spec(&[])?,
            "of --data",
            output,
        )?)
    }
}

/// Splits a comma-separated list, dropping empty items.
pub fn list(s: &str) -> Vec<String> {
    s.split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(String::from)
        .collect()
}
