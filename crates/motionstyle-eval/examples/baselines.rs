//! Runs the eight baselines over take-grouped folds (or leave-one-out) on exported features and prints JSON.
//!
//! ```text
//! cargo run -p motionstyle-eval --example baselines -- FEATURES.csv META.csv [--seed N] [--loo] [--f32-cache]
//! ```
//!
//! `--f32-cache` rounds the SVMs' kernel cache to f32 as libsvm does, to reproduce scikit-learn's iterates.
//!
//! FEATURES.csv: one sample per line, comma-separated numbers, no header. META.csv: a `label,group` header,
//! then one line of two non-negative integers per sample. The output holds the folds' test indices, and per
//! classifier the per-class accuracy, their mean and each sample's prediction (and, for SVMs on two classes,
//! its decision value, positive for the larger label), so that a peer can be run on
//! exactly the same folds (`peers/sklearn_baselines.py` does).

use std::collections::BTreeMap;
use std::fs;

use anyhow::{Context, Result, bail};
use motionstyle_eval::{Baseline, Fold, GroupFolds, Svm, confusion_over_folds, leave_one_out};
use ndarray::{Array2, Axis};
use serde_json::json;

fn read_features(path: &str) -> Result<Array2<f64>> {
    let text = fs::read_to_string(path).with_context(|| format!("reading {path}"))?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (n, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let row = line
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<std::result::Result<Vec<_>, _>>()
            .with_context(|| format!("{path} line {}: expected comma-separated numbers", n + 1))?;
        if let Some(first) = rows.first()
            && first.len() != row.len()
        {
            bail!(
                "{path} line {}: {} values, the first line has {}",
                n + 1,
                row.len(),
                first.len()
            );
        }
        rows.push(row);
    }
    let n_cols = rows.first().map_or(0, Vec::len);
    Ok(Array2::from_shape_fn((rows.len(), n_cols), |(i, j)| {
        rows[i][j]
    }))
}

fn read_meta(path: &str) -> Result<(Vec<usize>, Vec<usize>)> {
    let text = fs::read_to_string(path).with_context(|| format!("reading {path}"))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    match lines.next() {
        Some((_, h)) if h.trim() == "label,group" => {}
        _ => bail!("{path} line 1: expected the header `label,group`"),
    }
    let (mut labels, mut groups) = (Vec::new(), Vec::new());
    for (n, line) in lines {
        let parse = |v: Option<&str>| -> Result<usize> {
            v.map(str::trim)
                .context("missing field")?
                .parse()
                .context("not a non-negative integer")
        };
        let mut fields = line.split(',');
        labels.push(parse(fields.next()).with_context(|| format!("{path} line {}: label", n + 1))?);
        groups.push(parse(fields.next()).with_context(|| format!("{path} line {}: group", n + 1))?);
    }
    Ok((labels, groups))
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut positional = Vec::new();
    let (mut seed, mut loo, mut f32_cache) = (None, false, false);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--seed" => seed = Some(it.next().context("--seed needs a value")?.parse()?),
            "--loo" => loo = true,
            "--f32-cache" => f32_cache = true,
            _ => positional.push(a.as_str()),
        }
    }
    let [features, meta] = positional[..] else {
        bail!("usage: baselines FEATURES.csv META.csv [--seed N] [--loo] [--f32-cache]");
    };
    let x = read_features(features)?;
    let (labels, groups) = read_meta(meta)?;
    if labels.len() != x.nrows() {
        bail!(
            "{meta} has {} samples, {features} has {}",
            labels.len(),
            x.nrows()
        );
    }
    let folds: Vec<Fold> = if loo {
        // The example prints every fold, so it keeps them all (n² indices; its inputs are small).
        leave_one_out(x.nrows())?.iter().collect::<Result<_, _>>()?
    } else {
        GroupFolds::params()
            .seed(seed)
            .split(&labels, &groups)?
            .into_folds()
    };
    let binary = {
        let mut c = labels.clone();
        c.sort_unstable();
        c.dedup();
        c.len() == 2
    };
    let mut classifiers = Vec::new();
    for baseline in Baseline::ALL {
        // SVMs go fold by fold here, to set the cache precision and print decision values beside the labels.
        let mut decisions = vec![None; x.nrows()];
        let predictions = match baseline.kernel() {
            Some(kernel) => {
                let mut all = Vec::new();
                for f in &folds {
                    let train_labels: Vec<usize> = f.train().iter().map(|&i| labels[i]).collect();
                    let svm = Svm::params(kernel)
                        .single_precision_cache(f32_cache)
                        .fit(x.select(Axis(0), f.train()).view(), &train_labels)?;
                    let test = x.select(Axis(0), f.test());
                    if binary {
                        let d = svm.decision_function(test.view())?;
                        for (&i, &v) in f.test().iter().zip(d.column(0)) {
                            decisions[i] = Some(v);
                        }
                    }
                    all.push(svm.predict(test.view())?);
                }
                all
            }
            _ => baseline.cross_validate(x.view(), &labels, &folds)?,
        };
        let table = confusion_over_folds(&labels, &folds, &predictions)?;
        let mut per_sample = vec![None; x.nrows()];
        for (f, p) in folds.iter().zip(&predictions) {
            for (&i, &label) in f.test().iter().zip(p) {
                per_sample[i] = Some(label);
            }
        }
        let accuracy: BTreeMap<String, f64> = table
            .per_class()
            .into_iter()
            .map(|(c, a)| (c.to_string(), a))
            .collect();
        classifiers.push(json!({
            "classifier": baseline.name(),
            "accuracy": accuracy,
            "average": table.average(),
            "predictions": per_sample,
            "decision": decisions,
        }));
    }
    let folds_json: Vec<&[usize]> = folds.iter().map(Fold::test).collect();
    let out = json!({
        "n_samples": x.nrows(),
        "n_features": x.ncols(),
        "folds": folds_json,
        "classifiers": classifiers,
    });
    println!("{}", serde_json::to_string(&out)?);
    Ok(())
}
