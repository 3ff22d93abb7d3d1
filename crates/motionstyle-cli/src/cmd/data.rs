//! The data-set arguments shared by `train`, `pca`, `sf-model` and `evaluate`.

use std::path::PathBuf;

use anyhow::Context;
use motionstyle::mocap::cycles::Segmentation;
use motionstyle::mocap::dataset::{Dataset, DatasetSpec, Filter};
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

    /// Reads the selected takes, restricted to `styles` when given.
    pub fn load(&self, styles: &[String]) -> anyhow::Result<Dataset> {
        let mut spec = DatasetSpec::new(&self.data);
        if let Some(l) = &self.labels {
            spec = spec.labels(l);
        }
        for f in &self.filters {
            let f: Filter = f.parse().with_context(|| format!("--filter {f}"))?;
            spec = spec.filter(f);
        }
        if !styles.is_empty() {
            spec = spec.styles(styles);
        }
        let data = Dataset::load(&spec)?;
        if data.takes().is_empty() {
            anyhow::bail!("{}: no take matches the filters", self.data.display());
        }
        Ok(data)
    }

    /// The selected takes as labelled clips.
    pub fn labelled(&self, styles: &[String]) -> anyhow::Result<Vec<LabelledClip>> {
        Ok(LabelledClip::from_dataset(&self.load(styles)?))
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
