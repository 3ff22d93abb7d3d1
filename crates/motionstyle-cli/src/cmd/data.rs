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

    /// The data set these arguments select (with `styles` when given).
    fn spec(&self, styles: &[String]) -> anyhow::Result<DatasetSpec> {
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
        Ok(spec)
    }

    /// Reads the selected takes, restricted to `styles` when given.
    pub fn load(&self, styles: &[String]) -> anyhow::Result<Dataset> {
        let data = Dataset::load(&self.spec(styles)?)?;
        if data.takes().is_empty() {
            anyhow::bail!("{}: no take matches the filters", self.data.display());
        }
        Ok(data)
    }

    /// The selected takes as labelled clips.
    pub fn labelled(&self, styles: &[String]) -> anyhow::Result<Vec<LabelledClip>> {
        Ok(LabelledClip::from_dataset(&self.load(styles)?))
    }

    /// Checks the styles that flags name against the labels table (after the filters), before any motion file is
    /// read: `named` pairs a flag (`--neutral`) with the styles it gave.
    ///
    /// # Errors
    /// A style the selected takes do not have (the message names the flag and lists the known styles), or the
    /// labels table cannot be read.
    pub fn check_styles(&self, named: &[(&str, &[String])]) -> anyhow::Result<()> {
        let rows = self.spec(&[])?.select()?;
        let mut known: Vec<&str> = rows.iter().map(|r| r.style.as_str()).collect();
        known.sort_unstable();
        known.dedup();
        for (flag, styles) in named {
            if let Some(s) = styles.iter().find(|s| !known.contains(&s.as_str())) {
                anyhow::bail!(
                    "{flag}: unknown style `{s}`; the selected takes have {}",
                    known.join(", ")
                );
            }
        }
        Ok(())
    }

    /// Every file the selection reads: the labels table and the selected takes (none of them is read).
    ///
    /// # Errors
    /// As [`DatasetSpec::select`].
    pub fn input_files(&self) -> anyhow::Result<Vec<PathBuf>> {
        let spec = self.spec(&[])?;
        let mut files = vec![spec.labels_path()];
        files.extend(spec.select()?.iter().map(|r| spec.dir().join(&r.file)));
        Ok(files)
    }

    /// Refuses to write `output` over the labels table or a selected take.
    ///
    /// # Errors
    /// When it is one of them (the message names both), or the labels table cannot be read.
    pub fn refuse_overwrite(&self, output: &std::path::Path) -> anyhow::Result<()> {
        let files = self.input_files()?;
        let inputs: Vec<(&str, &std::path::Path)> =
            files.iter().map(|f| ("of --data", f.as_path())).collect();
        crate::files::refuse_overwrite(output, &inputs)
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
