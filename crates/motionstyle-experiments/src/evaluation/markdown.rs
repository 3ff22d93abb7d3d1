//! The report as markdown: tables shaped like the paper's Tables 3 and 4, and the ablations.

use std::fmt::Write;

use super::classification::ClassificationRow;
use super::run::Report;
use super::translation::Figures;

impl Report {
    /// The report as a markdown document: classification accuracy like the paper's Table 3 (take-grouped
    /// folds, then the leave-one-cycle-out figures), translation recognition like its Table 4 with the
    /// measured figures and controls, and the ablations.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        // Writing to a String cannot fail.
        let _ = self.write_markdown(&mut md);
        md
    }

    fn write_markdown(&self, md: &mut String) -> std::fmt::Result {
        writeln!(md, "# motionstyle evaluation\n")?;
        let takes: Vec<String> = self.takes.iter().map(|(s, n)| format!("{s} {n}")).collect();
        writeln!(
            md,
            "Takes per style: {}. Runtime {:.1} s.\n",
            takes.join(", "),
            self.runtime_s
        )?;
        writeln!(
            md,
            "## Classification (Table 3 analogue)\n\nAccuracy per cycle over take-grouped folds (one take of \
             each style left out per fold; warping reference, PCA and classifiers fitted inside each fold).\n"
        )?;
        classification_table(md, &self.classification)?;
        if !self.leave_one_cycle_out.is_empty() {
            writeln!(
                md,
                "\n### Leave-one-cycle-out (optimistic: other cycles of the test take train; reference and PCA \
                 fitted on all takes)\n"
            )?;
            classification_table(md, &self.leave_one_cycle_out)?;
        }
        if let Some(t) = &self.style_features {
            writeln!(
                md,
                "\n## Style features (Table 2 analogue)\n\nRMSE per DOF of Gaussian-RBF models of the style \
                 features (stylistic − paired neutral trajectories, warped onto one reference) against the number \
                 M of RBFs per DOF; M = 0 is the RMS of the style features themselves.\n"
            )?;
            let ms: Vec<String> = (0..=t.max_rbf).map(|m| format!("M = {m}")).collect();
            writeln!(md, "| style | pairs | {} |", ms.join(" | "))?;
            writeln!(md, "|---|---|{}", "---|".repeat(t.max_rbf + 1))?;
            for (style, row) in &t.rmse_per_dof {
                let cells: Vec<String> =
                    std::iter::once(t.rms_per_dof.get(style).copied().unwrap_or(f64::NAN))
                        .chain(row.iter().copied())
                        .map(|v| format!("{v:.2}"))
                        .collect();
                writeln!(
                    md,
                    "| {style} | {} | {} |",
                    t.pairs.get(style).copied().unwrap_or(0),
                    cells.join(" | ")
                )?;
            }
        }
        if !self.translation.is_empty() {
            writeln!(
                md,
                "\n## Translation (Table 4 analogue)\n\nHeld-out neutral takes translated into each style, judged \
                 by a three-way classifier trained on real cycles (target, neutral, opposite). Distance ratio: \
                 nearest-real-target-cycle distance of the outputs over the inputs'. Variety: spread of the \
                 outputs over the inputs'. Worst frame: 95th percentile over frames of the distance to the nearest real \
                 target pose, over the inputs'. Floor penetration: deepest foot below the floor per take (the \
                 input's floor for translations), per leg length. Foot skating in length units per second, jerk \
                 in units per s³.\n"
            )?;
            figures_header(md, "outputs")?;
            for e in &self.translation {
                let name = format!("{} → {}", e.from, e.to);
                figures_row(md, &name, "RBF networks", &e.translation)?;
                figures_row(
                    md,
                    &name,
                    "control: mean target cycle",
                    &e.controls.mean_target,
                )?;
                figures_row(
                    md,
                    &name,
                    "control: input + mean offset",
                    &e.controls.mean_offset,
                )?;
                figures_row(
                    md,
                    &name,
                    "control: real target takes",
                    &e.controls.real_target,
                )?;
                writeln!(
                    md,
                    "| {name} | untranslated inputs | neutral {:.2} | {} | 1 | 1 | 1 | – | {:.1} | {:.0} |",
                    e.inputs_recognized_as_neutral,
                    counts(&e.input_confusion),
                    e.input_foot_skating,
                    e.input_jerk
                )?;
            }
        }
        if !self.translation_settings.is_empty() {
            writeln!(
                md,
                "\nResidual networks' settings chosen inside each outer fold's training takes (spread, λ per \
                 pair, neuron cap; `linear`: no network beat the linear part on the inner folds):\n"
            )?;
            writeln!(md, "| style | per outer fold |\n|---|---|")?;
            for c in &self.translation_settings {
                let folds: Vec<String> = c
                    .folds
                    .iter()
                    .map(|f| match f {
                        Some(t) => format!("{}, {}, {}", t.spread, t.lambda, t.neurons),
                        None => "linear".to_owned(),
                    })
                    .collect();
                writeln!(md, "| {} | {} |", c.style, folds.join("; "))?;
            }
        }
        if !self.learning_curve.is_empty() {
            writeln!(
                md,
                "\n### Learning curve\n\nEach outer fold's training takes subsampled to k per style ({} \
                 seeded draws per fold); the judge and the real cycles distances are measured to use all of \
                 the fold's training takes.\n",
                super::classification::LEARNING_DRAWS
            )?;
            figures_header(md, "k, outputs")?;
            for r in &self.learning_curve {
                let e = &r.evaluation;
                let name = format!("{} → {}", e.from, e.to);
                let k = r.train_takes;
                figures_row(md, &name, &format!("k = {k}, RBF networks"), &e.translation)?;
                figures_row(
                    md,
                    &name,
                    &format!("k = {k}, control: input + mean offset"),
                    &e.controls.mean_offset,
                )?;
                figures_row(
                    md,
                    &name,
                    &format!("k = {k}, control: real target takes"),
                    &e.controls.real_target,
                )?;
            }
        }
        if !self.learning_curve_classification.is_empty() {
            writeln!(
                md,
                "\n### Classification learning curve (average accuracy, take-grouped folds)\n"
            )?;
            writeln!(
                md,
                "| pair | k | features | classifier | average |\n|---|---|---|---|---|"
            )?;
            for r in &self.learning_curve_classification {
                writeln!(
                    md,
                    "| {} | {} | {} | {} | {:.3} |",
                    r.pair, r.train_takes, r.features, r.classifier, r.average
                )?;
            }
        }
        if let Some(first) = self.multiclass.first() {
            writeln!(
                md,
                "\n## {}-way classification\n\nAll of {} at once, take-grouped folds.\n",
                first.classes.len(),
                first.classes.join(", ")
            )?;
            writeln!(
                md,
                "| features | classifier | per style | average |\n|---|---|---|---|"
            )?;
            for r in &self.multiclass {
                let per: Vec<String> = r
                    .accuracy
                    .iter()
                    .map(|(k, v)| format!("{k} {v:.3}"))
                    .collect();
                writeln!(
                    md,
                    "| {} | {} | {} | **{:.3}** |",
                    r.features,
                    r.classifier,
                    per.join(", "),
                    r.average
                )?;
            }
        }
        if !self.translation_ablations.is_empty() {
            writeln!(
                md,
                "\n### Translation ablations\n\nThe same translations with one training setting changed. \
                 `pairing = nearest`: each stylistic training cycle paired with its most similar neutral cycle \
                 (METHOD §6 as written) instead of the default balanced pairs, where every neutral cycle is used \
                 about equally often. `form = direct`: the paper's networks, which learn the stylistic trajectory \
                 itself (free bias, plain OLS), in place of the residual over the linear method.\n"
            )?;
            figures_header(md, "setting")?;
            for t in &self.translation_ablations {
                let e = &t.evaluation;
                figures_row(
                    md,
                    &format!("{} → {}", e.from, e.to),
                    &format!("{} = {}", t.ablation, t.setting),
                    &e.translation,
                )?;
            }
        }
        if !self.ablations.is_empty() {
            writeln!(
                md,
                "\n## Ablations (take-grouped folds; RBF networks on PC features, and 1-NN Euclidean where the \
                 setting concerns it)\n"
            )?;
            writeln!(
                md,
                "| pair | ablation | setting | classifier | per style | average |"
            )?;
            writeln!(md, "|---|---|---|---|---|---|")?;
            for a in &self.ablations {
                writeln!(
                    md,
                    "| {} | {} | {}{} | {} {} | {} | {:.3} |",
                    a.result.pair,
                    a.ablation,
                    a.setting,
                    if a.default { " (default)" } else { "" },
                    a.result.features,
                    a.result.classifier,
                    per_style(&a.result),
                    a.result.average
                )?;
            }
        }
        Ok(())
    }
}

fn classification_table(md: &mut String, rows: &[ClassificationRow]) -> std::fmt::Result {
    let mut pairs: Vec<&str> = Vec::new();
    for r in rows {
        if !pairs.contains(&r.pair.as_str()) {
            pairs.push(&r.pair);
        }
    }
    let mut header = String::from("| features | classifier |");
    let mut rule = String::from("|---|---|");
    for p in &pairs {
        for s in p.split(':') {
            let _ = write!(header, " {s} |");
            rule.push_str("---|");
        }
        let _ = write!(header, " {p} average |");
        rule.push_str("---|");
    }
    writeln!(md, "{header}\n{rule}")?;
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in rows {
        let k = (r.features.as_str(), r.classifier.as_str());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.sort_by_key(|(f, c)| (*f != "pca", *c != "rbfnn", *c));
    for (features, classifier) in keys {
        let mut line = format!("| {features} | {classifier} |");
        for p in &pairs {
            match rows
                .iter()
                .find(|r| r.pair == *p && r.features == features && r.classifier == classifier)
            {
                Some(r) => {
                    for s in p.split(':') {
                        let _ = write!(
                            line,
                            " {:.3} |",
                            r.accuracy.get(s).copied().unwrap_or(f64::NAN)
                        );
                    }
                    let _ = write!(line, " **{:.3}** |", r.average);
                }
                None => line.push_str(&" – |".repeat(p.split(':').count() + 1)),
            }
        }
        writeln!(md, "{line}")?;
    }
    Ok(())
}

/// The header of a table of [`figures_row`]s, `what` naming the second column.
fn figures_header(md: &mut String, what: &str) -> std::fmt::Result {
    writeln!(
        md,
        "| translation | {what} | recognised as target | judged (counts) | distance ratio | variety | worst frame | \
         floor penetration | foot skating | jerk |\n|---|---|---|---|---|---|---|---|---|---|"
    )
}

fn figures_row(md: &mut String, name: &str, what: &str, f: &Figures) -> std::fmt::Result {
    writeln!(
        md,
        "| {name} | {what} | {:.2} | {} | {:.3} | {:.2} | {:.2} | {:.4} | {:.1} | {:.0} |",
        f.recognized_as_target,
        counts(&f.confusion),
        f.distance_ratio,
        f.variety,
        f.worst_frame_ratio,
        f.floor_penetration,
        f.foot_skating,
        f.jerk
    )
}

fn counts(m: &std::collections::BTreeMap<String, usize>) -> String {
    m.iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn per_style(r: &ClassificationRow) -> String {
    r.accuracy
        .iter()
        .map(|(k, v)| format!("{k} {v:.3}"))
        .collect::<Vec<_>>()
        .join(", ")
}
