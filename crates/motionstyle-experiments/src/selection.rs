//! A data-set selection as the commands take it ([`DatasetSpec`]: a folder, its labels table, filters and
//! styles): loaded only when it holds a take, its styles checked before any motion file is read, and the files
//! it reads kept from being written over.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use motionstyle_mocap::dataset::{Dataset, DatasetSpec, Filter};
use motionstyle_pipeline::LabelledClip;

use crate::error::{ExperimentsError, Result};

/// The selection of `--data DIR [--labels F] [--filter COL=VALUE]...`, restricted to `styles` when some are
/// given.
///
/// # Errors
/// A filter that is not `COL=VALUE`, in the step `--filter ITEM`.
pub fn spec(
    dir: &Path,
    labels: Option<&Path>,
    filters: &[String],
    styles: &[String],
) -> Result<DatasetSpec> {
    let mut spec = DatasetSpec::new(dir);
    if let Some(l) = labels {
        spec = spec.labels(l);
    }
    for f in filters {
        let filter: Filter = f.parse().map_err(|e: motionstyle_mocap::MocapError| {
            ExperimentsError::from(e).in_step(format!("--filter {f}"))
        })?;
        spec = spec.filter(filter);
    }
    if !styles.is_empty() {
        spec = spec.styles(styles);
    }
    Ok(spec)
}

/// Reads the selected takes.
///
/// # Errors
/// [`ExperimentsError::NoTakeMatches`] when the selection holds no take; those of [`Dataset::load`].
pub fn load(spec: &DatasetSpec) -> Result<Dataset> {
    let data = Dataset::load(spec)?;
    // The reader refuses a selection without takes already; this keeps an empty one from going further.
    if data.takes().is_empty() {
        return Err(ExperimentsError::NoTakeMatches {
            dir: spec.dir().display().to_string(),
        });
    }
    Ok(data)
}

/// The selected takes as labelled clips ([`load`]).
///
/// # Errors
/// As [`load`].
pub fn labelled(spec: &DatasetSpec) -> Result<Vec<LabelledClip>> {
    Ok(LabelledClip::from_owned_dataset(load(spec)?))
}

/// Checks the styles that options name against the labels table of `spec` (after its filters), before any
/// motion file is read: `named` pairs an option (`--neutral`) with the styles it gave.
///
/// # Errors
/// [`ExperimentsError::UnknownStyle`] for a style the selected takes do not have (naming the option and listing
/// the known styles); those of [`DatasetSpec::select`] when the labels table cannot be read.
pub fn check_styles(spec: &DatasetSpec, named: &[(&str, &[String])]) -> Result<()> {
    let rows = spec.select()?;
    let mut known: Vec<&str> = rows.iter().map(|r| r.style.as_str()).collect();
    known.sort_unstable();
    known.dedup();
    for (option, styles) in named {
        if let Some(s) = styles.iter().find(|s| !known.contains(&s.as_str())) {
            return Err(ExperimentsError::UnknownStyle {
                option: (*option).to_owned(),
                style: s.clone(),
                known: known.iter().map(|k| (*k).to_owned()).collect(),
            });
        }
    }
    Ok(())
}

/// The takes of each style in the selection, counted in its labels table (no motion file is read).
///
/// # Errors
/// As [`DatasetSpec::select`].
pub fn takes_per_style(spec: &DatasetSpec) -> Result<BTreeMap<String, usize>> {
    let mut counts = BTreeMap::new();
    for r in spec.select()? {
        *counts.entry(r.style).or_insert(0) += 1;
    }
    Ok(counts)
}

/// Every file the selection reads: the labels table and the selected takes (none of them is read).
///
/// # Errors
/// As [`DatasetSpec::select`].
pub fn input_files(spec: &DatasetSpec) -> Result<Vec<PathBuf>> {
    let mut files = vec![spec.labels_path()];
    files.extend(spec.select()?.iter().map(|r| spec.dir().join(&r.file)));
    Ok(files)
}

/// Refuses to write `output` over the labels table or a selected take; `name` is how the user gave the
/// selection (`of --data`).
///
/// # Errors
/// [`ExperimentsError::WouldOverwrite`] when it is one of them (naming both); as [`input_files`].
pub fn refuse_overwrite(spec: &DatasetSpec, name: &str, output: &Path) -> Result<()> {
    let files = input_files(spec)?;
    let inputs: Vec<(&str, &Path)> = files.iter().map(|f| (name, f.as_path())).collect();
    crate::files::refuse_overwrite(output, &inputs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dataset(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "motionstyle-selection-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let takes = motionstyle_synth::SynthParams::new()
            .styles(&["neutral", "happy"])
            .actors(1)
            .takes_per_style(1)
            .generate()
            .unwrap();
        motionstyle_mocap::dataset::write_synthetic(&dir, &takes).unwrap();
        dir
    }

    #[test]
    fn styles_are_checked_and_inputs_are_never_outputs() {
        let dir = dataset("styles");
        let spec = DatasetSpec::new(&dir);
        let none: &[String] = &[];
        check_styles(
            &spec,
            &[("--neutral", &["neutral".to_owned()]), ("--styles", none)],
        )
        .unwrap();
        match check_styles(
            &spec,
            &[("--styles", &["happy".to_owned(), "sad".to_owned()])],
        ) {
            Err(e @ ExperimentsError::UnknownStyle { .. }) => {
                assert_eq!(
                    e.to_string(),
                    "--styles: unknown style `sad`; the selected takes have happy, neutral"
                );
                let ExperimentsError::UnknownStyle {
                    option,
                    style,
                    known,
                } = e
                else {
                    unreachable!()
                };
                assert_eq!((option.as_str(), style.as_str()), ("--styles", "sad"));
                assert_eq!(known, ["happy", "neutral"]);
            }
            other => panic!("{other:?}"),
        }
        let files = input_files(&spec).unwrap();
        assert_eq!(files.len(), 3, "{files:?}");
        assert_eq!(files[0], dir.join("labels.csv"));
        match refuse_overwrite(&spec, "of --data", &files[1]) {
            Err(ExperimentsError::WouldOverwrite { name, .. }) => assert_eq!(name, "of --data"),
            other => panic!("{other:?}"),
        }
        refuse_overwrite(&spec, "of --data", &dir.join("report.md")).unwrap();
        assert_eq!(labelled(&spec).unwrap().len(), 2);
        let counts = takes_per_style(&spec).unwrap();
        assert_eq!(
            counts,
            BTreeMap::from([("happy".to_owned(), 1), ("neutral".to_owned(), 1)])
        );
        // A labels table with no row: the reader refuses it, naming the table.
        std::fs::write(dir.join("none.csv"), "file,style\n").unwrap();
        match load(&DatasetSpec::new(&dir).labels(dir.join("none.csv"))) {
            Err(e @ ExperimentsError::Mocap(_)) => {
                assert!(e.to_string().contains("none.csv matches []"), "{e}")
            }
            other => panic!("{other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// The styles and weights of `motionstyle translate`: `style` at `intensity`, then each `--blend STYLE:WEIGHT`.
///
/// # Errors
/// [`ExperimentsError::BadOption`] for an intensity or weight that is not a finite number ≥ 0, or a blend that is
/// not `STYLE:WEIGHT`.
pub fn translation_targets(
    style: &str,
    intensity: f64,
    blend: &[String],
) -> Result<Vec<(String, f64)>> {
    let bad = |option: String, reason: String| ExperimentsError::BadOption { option, reason };
    if !(intensity.is_finite() && intensity >= 0.0) {
        let reason = "must be a finite number ≥ 0".to_owned();
        return Err(bad(format!("--intensity {intensity}"), reason));
    }
    let mut targets = vec![(style.to_owned(), intensity)];
    for b in blend {
        let option = format!("--blend {b}");
        let (s, w) = b
            .rsplit_once(':')
            .ok_or_else(|| bad(option.clone(), "expected STYLE:WEIGHT".into()))?;
        let w: f64 = w
            .parse()
            .map_err(|_| bad(option.clone(), format!("`{w}` is not a number")))?;
        if !(w.is_finite() && w >= 0.0) {
            return Err(bad(option, "the weight must be a finite number ≥ 0".into()));
        }
        targets.push((s.to_owned(), w));
    }
    Ok(targets)
}

/// The `--pairs` of `motionstyle evaluate`, each item `a:b` (the comma-separated list already split).
///
/// # Errors
/// [`ExperimentsError::BadOption`] for an item not of the form `a:b` or an empty list.
pub fn parse_pairs(items: &[String]) -> Result<Vec<[String; 2]>> {
    let bad = |reason: String| ExperimentsError::BadOption {
        option: "--pairs".into(),
        reason,
    };
    let pairs = (items.iter())
        .map(|p| match p.split_once(':') {
            Some((a, b)) if !a.is_empty() && !b.is_empty() && !b.contains(':') => {
                Ok([a.to_owned(), b.to_owned()])
            }
            _ => Err(bad(format!("`{p}` is not of the form a:b"))),
        })
        .collect::<Result<Vec<_>>>()?;
    if pairs.is_empty() {
        return Err(bad("no pair given".into()));
    }
    Ok(pairs)
}

#[cfg(test)]
mod option_tests {
    use super::*;

    #[test]
    fn pairs_parse_or_say_why_not() {
        let items =
            |s: &str| -> Vec<String> { s.split(',').map(|x| x.trim().to_owned()).collect() };
        assert_eq!(
            parse_pairs(&items("a:b, c:d")).unwrap(),
            vec![
                ["a".to_owned(), "b".to_owned()],
                ["c".to_owned(), "d".to_owned()]
            ]
        );
        for bad in ["a", "a:", ":b", "a:b:c"] {
            let e = parse_pairs(&items(bad)).unwrap_err().to_string();
            assert_eq!(e, format!("--pairs: `{bad}` is not of the form a:b"));
        }
        assert_eq!(
            parse_pairs(&[]).unwrap_err().to_string(),
            "--pairs: no pair given"
        );
    }

    #[test]
    fn translation_targets_check_weights() {
        let blend = |b: &[&str]| b.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(
            translation_targets("sad", 0.5, &blend(&["happy:0.25"])).unwrap(),
            vec![("sad".to_owned(), 0.5), ("happy".to_owned(), 0.25)]
        );
        for (intensity, b, message) in [
            (
                f64::NAN,
                vec![],
                "--intensity NaN: must be a finite number ≥ 0",
            ),
            (1.0, vec!["happy"], "--blend happy: expected STYLE:WEIGHT"),
            (1.0, vec!["happy:x"], "--blend happy:x: `x` is not a number"),
            (
                1.0,
                vec!["happy:-1"],
                "--blend happy:-1: the weight must be a finite number ≥ 0",
            ),
        ] {
            let e = translation_targets("sad", intensity, &blend(&b)).unwrap_err();
            assert_eq!(e.to_string(), message);
        }
    }
}

/// What `motionstyle evaluate` reads and asks for, from its options ([`evaluate_options`]).
#[derive(Clone, Debug, PartialEq)]
pub struct EvaluateOptions {
    /// The styles of the pairs, the neutral style and the classes, sorted, each once: the takes to read.
    pub styles: Vec<String>,
    /// The styles of the pairs, in order (a style of two pairs twice).
    pub pair_styles: Vec<String>,
    /// The N-way classes (none, or at least two).
    pub classes: Vec<String>,
    /// The learning curve's training takes per style (none: no curve).
    pub train_takes: Vec<usize>,
}

/// The styles, classes and learning-curve ks of `motionstyle evaluate`: `pairs` as [`parse_pairs`] gave them,
/// `classes` and `train_takes` as the comma-separated lists `--classes` and `--train-takes` give (split).
///
/// # Errors
/// [`ExperimentsError::BadOption`] for a single class (`--classes a`) or a k that is not a whole number ≥ 1.
pub fn evaluate_options(
    pairs: &[[String; 2]],
    neutral: Option<&str>,
    classes: &[String],
    train_takes: &[String],
) -> Result<EvaluateOptions> {
    if classes.len() == 1 {
        return Err(ExperimentsError::BadOption {
            option: format!("--classes {}", classes.join(",")),
            reason: "N-way classification needs at least two classes".into(),
        });
    }
    let train_takes = (train_takes.iter())
        .map(|k| match k.parse::<usize>() {
            Ok(k) if k >= 1 => Ok(k),
            _ => Err(ExperimentsError::BadOption {
                option: "--train-takes".into(),
                reason: format!("`{k}` is not a whole number ≥ 1"),
            }),
        })
        .collect::<Result<Vec<usize>>>()?;
    let pair_styles: Vec<String> = pairs.iter().flatten().cloned().collect();
    let mut styles = pair_styles.clone();
    styles.extend(neutral.map(str::to_owned));
    styles.extend(classes.iter().cloned());
    styles.sort();
    styles.dedup();
    Ok(EvaluateOptions {
        styles,
        pair_styles,
        classes: classes.to_vec(),
        train_takes,
    })
}

#[cfg(test)]
mod evaluate_option_tests {
    use super::*;

    #[test]
    fn styles_are_gathered_and_bad_classes_or_ks_named() {
        let v = |s: &[&str]| -> Vec<String> { s.iter().map(|x| (*x).to_owned()).collect() };
        let pairs = [["b".to_owned(), "a".to_owned()]];
        let o = evaluate_options(&pairs, Some("n"), &v(&["c", "a"]), &v(&["2", "4"])).unwrap();
        assert_eq!(o.styles, v(&["a", "b", "c", "n"]));
        assert_eq!(o.pair_styles, v(&["b", "a"]));
        assert_eq!(o.train_takes, vec![2, 4]);
        let e = evaluate_options(&pairs, None, &v(&["c"]), &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--classes c: N-way classification needs at least two classes"
        );
        let e = evaluate_options(&pairs, None, &[], &v(&["0"])).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--train-takes: `0` is not a whole number ≥ 1"
        );
    }
}
