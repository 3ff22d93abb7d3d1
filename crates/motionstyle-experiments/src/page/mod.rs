//! The report page (`report.html` of `motionstyle evaluate`): the report's tables, its plots (inline SVG:
//! learning curves, confusion matrices, PCA, style features, warping) and a stick-figure viewer that plays an
//! input walk beside its translations, from the side and from the front. One self-contained file: no network, no
//! external script.
//!
//! [`extras`] computes what the page shows besides the report (it trains a held-out model for the viewer), and
//! [`report_page`] writes the HTML, [`write_reports`] the three report files.

mod html;
mod viewer;

use std::path::Path;

use motionstyle_decomp::RmseTable;
use motionstyle_pipeline::{LabelledClip, StyleModelParams};
use motionstyle_warp::select_reference;
use ndarray::ArrayView2;

use self::html::render;
pub use self::viewer::Viewer;
use crate::error::{ExperimentsError, Result};
use crate::evaluation::{MulticlassRow, Report, TranslationEvaluation};
use crate::plot::{
    Series, category_chart_svg, chart_svg, confusion_svg, cumulative_percent, pc_scatter,
    rmse_series,
};
use crate::reports::{encode_set, pca_report};

/// The figures of the page besides the report's tables.
pub struct Extras {
    /// (caption, SVG document).
    pub plots: Vec<(String, String)>,
    /// The stick-figure clips, when a neutral style was given.
    pub viewer: Option<Viewer>,
}

/// Computes the plots (PCA variance, a PC scatter, RMSE against M from `style_features`, one warp before and
/// after) and the viewer clips (a model trained on every take but the input) for `takes`.
///
/// # Errors
/// Those of encoding, PCA, the RBF models, training and translation.
pub fn extras(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    style_features: Option<&RmseTable>,
    neutral: Option<&str>,
) -> Result<Extras> {
    let set = encode_set(params, takes)?;
    let (pca, report) = pca_report(&set)?;
    let mut plots = Vec::new();
    let curve = cumulative_percent(&report.explained_variance_ratio, 30);
    plots.push((
        "Variance explained by the first principal components of the postures".to_owned(),
        chart_svg(
            "PCA: cumulative explained variance",
            "components",
            "cumulative %",
            &[Series {
                label: "explained variance".into(),
                points: curve,
            }],
            true,
        )?,
    ));
    let scatter = pc_scatter(&set, &pca, (0, 1), 3)?;
    plots.push((
        "Postures on the first two principal components, by style (every third frame)".to_owned(),
        chart_svg("PC1 against PC2", "PC1", "PC2", &scatter, false)?,
    ));
    if let Some(table) = style_features {
        plots.push((
            "RMSE per DOF of Gaussian-RBF models of the style features against M (Table 2, Fig. 3)"
                .to_owned(),
            chart_svg(
                "RBF models of style features",
                "M (RBFs per DOF)",
                "RMSE per DOF",
                &rmse_series(table),
                true,
            )?,
        ));
    }
    plots.push(warp_plot(params, &set.poses, &set.feature_names)?);
    let viewer = match neutral {
        Some(n) => viewer::viewer(params, takes, n)?,
        None => None,
    };
    Ok(Extras { plots, viewer })
}

/// One pose channel of a sequence against the reference, before and after COW (Figs. 5-6).
fn warp_plot(
    params: &StyleModelParams,
    poses: &[ndarray::Array2<f64>],
    names: &[String],
) -> Result<(String, String)> {
    let views: Vec<ArrayView2<'_, f64>> = poses.iter().map(|p| p.view()).collect();
    let reference = select_reference(&views)?.index;
    let r = &poses[reference];
    // The sequence whose length differs most from the reference's shows the warp best.
    let sample = (0..poses.len())
        .filter(|&i| i != reference)
        .max_by_key(|&i| poses[i].nrows().abs_diff(r.nrows()))
        .unwrap_or(reference);
    let s = &poses[sample];
    let channel = (0..r.ncols())
        .max_by(|&a, &b| {
            let var = |c: usize| r.column(c).var(0.0);
            var(a).total_cmp(&var(b))
        })
        .unwrap_or(0);
    // The warping plan training would use with these parameters (CoTW by default).
    let plan = params.warp_plan(r.nrows());
    let (warp, _) = plan.warp(r.view(), s.view())?;
    let warped = warp.apply(s.view())?;
    let line = |label: &str, m: &ndarray::Array2<f64>| Series {
        label: label.to_owned(),
        points: m
            .column(channel)
            .iter()
            .enumerate()
            .map(|(t, v)| (t as f64, *v))
            .collect(),
    };
    let name = names.get(channel).map_or("channel", |n| n.as_str());
    Ok((
        format!(
            "One sequence against the reference on `{name}`, before and after CoTW (Figs. 5-6)"
        ),
        chart_svg(
            &format!("COW on {name}"),
            "frame",
            name,
            &[
                line("reference", r),
                line("sequence", s),
                line("sequence after COW", &warped),
            ],
            true,
        )?,
    ))
}

/// Figures drawn from the report itself, under their headings.
pub struct Section {
    title: String,
    intro: String,
    /// (caption, SVG document).
    figures: Vec<(String, String)>,
}

/// The report's learning curves (distance ratio per target style, accuracy per pair, against the training
/// takes per style with "all" at the right) and the confusion matrices of the N-way classification; sections
/// whose data the report lacks are left out.
///
/// # Errors
/// Those of drawing a chart.
pub fn report_sections(report: &Report) -> Result<Vec<Section>> {
    let mut out = Vec::new();
    out.extend(distance_ratio_curves(report)?);
    out.extend(accuracy_curves(report)?);
    out.extend(confusion_matrices(report));
    Ok(out)
}

/// The k values of a learning curve as categories, "all" last.
fn categories(ks: &[usize]) -> Vec<String> {
    ks.iter()
        .map(|k| k.to_string())
        .chain(std::iter::once("all".to_owned()))
        .collect()
}

fn sorted_unique(mut v: Vec<usize>) -> Vec<usize> {
    v.sort_unstable();
    v.dedup();
    v
}

fn first_appearances<'a>(names: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for n in names {
        if !out.contains(&n) {
            out.push(n);
        }
    }
    out
}

const SMALL: (u32, u32) = (500, 360);

fn distance_ratio_curves(report: &Report) -> Result<Option<Section>> {
    if report.learning_curve.is_empty() {
        return Ok(None);
    }
    let ks = sorted_unique(
        report
            .learning_curve
            .iter()
            .map(|r| r.train_takes)
            .collect(),
    );
    let cats = categories(&ks);
    let styles = first_appearances(
        report.translation.iter().map(|t| t.to.as_str()).chain(
            report
                .learning_curve
                .iter()
                .map(|r| r.evaluation.to.as_str()),
        ),
    );
    type Pick = fn(&TranslationEvaluation) -> f64;
    let lines: [(&str, Pick); 4] = [
        ("RBF networks", |e| e.translation.distance_ratio),
        ("control: input + mean offset", |e| {
            e.controls.mean_offset.distance_ratio
        }),
        ("control: mean target cycle", |e| {
            e.controls.mean_target.distance_ratio
        }),
        ("control: real target takes", |e| {
            e.controls.real_target.distance_ratio
        }),
    ];
    let mut figures = Vec::new();
    for style in styles {
        let at: Vec<(f64, &TranslationEvaluation)> = ks
            .iter()
            .enumerate()
            .filter_map(|(i, &k)| {
                report
                    .learning_curve
                    .iter()
                    .find(|r| r.train_takes == k && r.evaluation.to == style)
                    .map(|r| (i as f64, &r.evaluation))
            })
            .chain(
                report
                    .translation
                    .iter()
                    .find(|t| t.to == style)
                    .map(|t| (ks.len() as f64, t)),
            )
            .collect();
        let Some((_, any)) = at.first() else {
            continue;
        };
        let series: Vec<Series> = lines
            .iter()
            .map(|(label, pick)| Series {
                label: (*label).to_owned(),
                points: at
                    .iter()
                    .map(|(x, e)| (*x, pick(e)))
                    .filter(|p| p.1.is_finite())
                    .collect(),
            })
            .collect();
        let top = series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .fold(0.0_f64, f64::max);
        let title = format!("{} → {style}", any.from);
        figures.push((
            format!("Distance ratio of the translations into {style} (lower is closer to real {style} cycles)"),
            category_chart_svg(
                &title,
                "training takes per style",
                "distance ratio",
                &cats,
                &series,
                (0.0, if top > 0.0 { 1.15 * top } else { 1.0 }),
                SMALL,
            )?,
        ));
    }
    Ok(Some(Section {
        title: "Learning curve: translation".to_owned(),
        intro: "Distance ratio (nearest-real-target-cycle distance of the outputs over the inputs') of the RBF \
                networks and the three controls with each outer fold's training takes subsampled to k per style, \
                and with all of them (\"all\", the translation table's figures). The x axis is categorical; where lines \
                coincide (the networks reduce to their linear part), the one listed first is drawn on top."
            .to_owned(),
        figures,
    }))
}

fn accuracy_curves(report: &Report) -> Result<Option<Section>> {
    let rows = &report.learning_curve_classification;
    if rows.is_empty() {
        return Ok(None);
    }
    let ks = sorted_unique(rows.iter().map(|r| r.train_takes).collect());
    let cats = categories(&ks);
    let mut figures = Vec::new();
    for pair in first_appearances(rows.iter().map(|r| r.pair.as_str())) {
        let all = |c: &str, f: &str| {
            report
                .classification
                .iter()
                .find(|r| r.pair == pair && r.classifier == c && r.features == f)
                .map(|r| r.average)
        };
        let curve = |c: &str, f: &str| -> Vec<(f64, f64)> {
            ks.iter()
                .enumerate()
                .filter_map(|(i, &k)| {
                    rows.iter()
                        .find(|r| {
                            r.pair == pair
                                && r.train_takes == k
                                && r.classifier == c
                                && r.features == f
                        })
                        .map(|r| (i as f64, r.average))
                })
                .chain(all(c, f).map(|a| (ks.len() as f64, a)))
                .filter(|p| p.1.is_finite())
                .collect()
        };
        let keys = first_appearances(
            rows.iter()
                .filter(|r| r.pair == pair)
                .map(|r| r.classifier.as_str()),
        );
        let mut series = Vec::new();
        if keys.contains(&"rbfnn") {
            series.push(Series {
                label: "rbfnn, pca".to_owned(),
                points: curve("rbfnn", "pca"),
            });
        }
        // The best of each baseline family (knn, svm): highest accuracy with all takes, then highest mean over
        // the curve.
        let families = first_appearances(
            keys.iter()
                .filter(|c| **c != "rbfnn")
                .map(|c| c.split('-').next().unwrap_or(c)),
        );
        for family in families {
            let best = rows
                .iter()
                .filter(|r| {
                    r.pair == pair
                        && r.classifier != "rbfnn"
                        && r.classifier.split('-').next() == Some(family)
                })
                .map(|r| (r.classifier.as_str(), r.features.as_str()))
                .map(|(c, f)| {
                    let pts = curve(c, f);
                    let mean = pts.iter().map(|p| p.1).sum::<f64>() / pts.len().max(1) as f64;
                    (all(c, f).unwrap_or(-1.0), mean, c, f, pts)
                })
                .max_by(|x, y| {
                    x.0.total_cmp(&y.0)
                        .then(x.1.total_cmp(&y.1))
                        .then_with(|| (y.2, y.3).cmp(&(x.2, x.3)))
                });
            if let Some((_, _, c, f, pts)) = best {
                series.push(Series {
                    label: format!("{c}, {f} (best {family})"),
                    points: pts,
                });
            }
        }
        let low = series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .fold(0.5_f64, f64::min);
        figures.push((
            format!("Take-grouped accuracy on {pair} against the training takes per style"),
            category_chart_svg(
                &format!("accuracy, {pair}"),
                "training takes per style",
                "mean accuracy",
                &cats,
                &series,
                ((low - 0.05).max(0.0), 1.02),
                SMALL,
            )?,
        ));
    }
    Ok(Some(Section {
        title: "Learning curve: classification".to_owned(),
        intro: "Mean per-style accuracy of the PCA + RBF-network ensemble and of the best KNN and SVM baselines \
                (best with all takes, then over the curve) with the training takes subsampled to k per style, and \
                with all of them (\"all\", the classification table's figures)."
            .to_owned(),
        figures,
    }))
}

fn confusion_matrices(report: &Report) -> Option<Section> {
    let rows = &report.multiclass;
    let rbf = rows
        .iter()
        .find(|r| r.classifier == "rbfnn" && r.features == "pca");
    let baseline = rows
        .iter()
        .filter(|r| r.classifier != "rbfnn")
        .max_by(|x, y| {
            x.average
                .total_cmp(&y.average)
                .then_with(|| (&y.classifier, &y.features).cmp(&(&x.classifier, &x.features)))
        });
    let chosen: Vec<(&MulticlassRow, &str)> = rbf
        .map(|r| (r, "the PCA + RBF-network ensemble"))
        .into_iter()
        .chain(baseline.map(|r| (r, "the best baseline")))
        .collect();
    if chosen.is_empty() {
        return None;
    }
    let figures = chosen
        .into_iter()
        .map(|(r, what)| {
            (
                format!(
                    "Confusion of {what} ({}, {}) on {}: true style per row, predicted per column; cells \
                     coloured by the share of their row",
                    r.classifier,
                    r.features,
                    r.classes.join(", ")
                ),
                confusion_svg(
                    &format!("{}, {}: mean accuracy {:.3}", r.classifier, r.features, r.average),
                    &r.classes,
                    &r.confusion,
                ),
            )
        })
        .collect();
    Some(Section {
        title: "N-way classification: confusion".to_owned(),
        intro: "Cycles of each style (rows) by the style they were classified as (columns), over take-grouped \
                folds."
            .to_owned(),
        figures,
    })
}

/// The page: `markdown` (the report's tables) rendered, then the viewer, the plots and the figures drawn from
/// `report` ([`report_sections`]: learning curves, confusion matrices).
///
/// # Errors
/// Those of drawing a chart and of serialising the viewer.
pub fn report_page(report: &Report, markdown: &str, extras: &Extras) -> Result<String> {
    render(
        "motionstyle evaluation",
        markdown,
        &report_sections(report)?,
        extras,
    )
}

/// The demo's page (`report.html` of `motionstyle demo`), titled "motionstyle demo": its `markdown` rendered,
/// the `viewer` of its translations, then `plots` ((caption, SVG document) each).
///
/// # Errors
/// Those of serialising the viewer.
pub fn demo_page(markdown: &str, viewer: Viewer, plots: Vec<(String, String)>) -> Result<String> {
    let extras = Extras {
        plots,
        viewer: Some(viewer),
    };
    render("motionstyle demo", markdown, &[], &extras)
}

/// The files [`write_reports`] writes (and replaces) in its folder.
pub const REPORT_FILES: [&str; 3] = ["report.json", "report.md", "report.html"];

/// Writes `report.json` (pretty JSON), `report.html` ([`report_page`] with `extras`) and `report.md` into `dir`,
/// creating it when missing; nothing else in it is touched.
///
/// # Errors
/// [`ExperimentsError::Io`] naming the folder or file that cannot be written; those of [`report_page`].
pub fn write_reports(dir: &Path, report: &Report, extras: &Extras) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| ExperimentsError::io(dir, e))?;
    let write = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| ExperimentsError::io(&path, e))
    };
    write("report.json", serde_json::to_string_pretty(report)?)?;
    let markdown = report.markdown();
    write("report.html", report_page(report, &markdown, extras)?)?;
    write("report.md", markdown)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{Value, json};

    fn figures(distance_ratio: f64) -> Value {
        json!({
            "recognized_as_target": 1.0, "confusion": {}, "distance_ratio": distance_ratio, "variety": 1.0,
            "foot_skating": 1.0, "jerk": 1.0, "worst_frame_ratio": 1.0, "floor_penetration": 0.0,
            "takes": 2, "cycles": 4
        })
    }

    /// A `translation` entry into `to`: the networks' distance ratio, then the controls' (offset, mean, real).
    fn translation(to: &str, ratios: [f64; 4], train_takes: Option<usize>) -> Value {
        let mut v = figures(ratios[0]);
        let extra = json!({
            "from": "normal", "to": to, "opposite": if to == "happy" { "sad" } else { "happy" },
            "inputs_recognized_as_neutral": 1.0, "input_confusion": {}, "input_foot_skating": 1.0,
            "input_jerk": 1.0,
            "controls": {
                "mean_offset": figures(ratios[1]), "mean_target": figures(ratios[2]),
                "real_target": figures(ratios[3])
            }
        });
        for (k, x) in extra.as_object().unwrap() {
            v[k] = x.clone();
        }
        if let Some(k) = train_takes {
            v["train_takes"] = json!(k);
        }
        v
    }

    fn accuracy(
        classifier: &str,
        features: &str,
        average: f64,
        train_takes: Option<usize>,
    ) -> Value {
        match train_takes {
            Some(k) => json!({
                "train_takes": k, "pair": "happy:sad", "classifier": classifier, "features": features,
                "average": average
            }),
            None => json!({
                "pair": "happy:sad", "classifier": classifier, "features": features, "accuracy": {},
                "average": average, "protocol": "take-grouped", "folds": 2, "cycles": 10
            }),
        }
    }

    fn multiclass(classifier: &str, features: &str, average: f64) -> Value {
        json!({
            "classes": ["happy", "sad", "normal"], "classifier": classifier, "features": features,
            "accuracy": {}, "average": average,
            "confusion": {"happy": {"happy": 7, "normal": 3}, "sad": {"sad": 9, "happy": 1}, "normal": {"normal": 5}},
            "folds": 2, "cycles": 25
        })
    }

    fn report(with_curves: bool) -> Report {
        let v = json!({
            "classification": [
                accuracy("rbfnn", "pca", 0.95, None),
                accuracy("knn-euclidean", "pca", 0.9, None),
                accuracy("knn-cityblock", "raw", 1.0, None),
                accuracy("svm-linear", "raw", 0.8, None),
            ],
            "leave_one_cycle_out": [],
            "translation": [
                translation("happy", [0.30, 0.35, 0.20, 0.50], None),
                translation("sad", [0.25, 0.40, 0.15, 0.45], None),
            ],
            "translation_settings": [],
            "learning_curve": if with_curves { json!([
                translation("happy", [0.60, 0.55, 0.25, 0.52], Some(1)),
                translation("sad", [0.50, 0.45, 0.20, 0.47], Some(1)),
                translation("happy", [0.40, 0.42, 0.22, 0.51], Some(2)),
                translation("sad", [0.35, 0.41, 0.18, 0.46], Some(2)),
            ]) } else { json!([]) },
            "learning_curve_classification": if with_curves { json!([
                accuracy("rbfnn", "pca", 0.7, Some(1)),
                accuracy("knn-euclidean", "pca", 0.8, Some(1)),
                accuracy("knn-cityblock", "raw", 0.6, Some(1)),
                accuracy("svm-linear", "raw", 0.65, Some(1)),
                accuracy("rbfnn", "pca", 0.9, Some(2)),
                accuracy("knn-euclidean", "pca", 0.85, Some(2)),
                accuracy("knn-cityblock", "raw", 0.9, Some(2)),
                accuracy("svm-linear", "raw", 0.7, Some(2)),
            ]) } else { json!([]) },
            "multiclass": if with_curves { json!([
                multiclass("rbfnn", "pca", 0.86),
                multiclass("knn-euclidean", "raw", 0.9),
                multiclass("svm-linear", "pca", 0.7),
            ]) } else { json!([]) },
            "translation_ablations": [],
            "ablations": [],
            "style_features": null,
            "takes": {"happy": 2, "sad": 2, "normal": 2},
            "runtime_s": 1.0
        });
        serde_json::from_value(v).expect("the test's report matches Report's schema")
    }

    #[test]
    fn learning_curves_and_confusion_matrices_come_from_the_report() {
        let sections = report_sections(&report(true)).unwrap();
        let titles: Vec<&str> = sections.iter().map(|s| s.title.as_str()).collect();
        assert_eq!(
            titles,
            [
                "Learning curve: translation",
                "Learning curve: classification",
                "N-way classification: confusion"
            ]
        );
        // One distance-ratio chart per target style, each with the networks and the three controls, k = 1, 2
        // and "all".
        let ratio = &sections[0].figures;
        assert_eq!(ratio.len(), 2);
        assert!(ratio[0].1.contains("normal → happy") && ratio[1].1.contains("normal → sad"));
        for (_, svg) in ratio {
            for label in [
                "RBF networks",
                "control: input + mean offset",
                "control: mean target cycle",
                "control: real target takes",
                ">\n1\n<",
                ">\n2\n<",
                ">\nall\n<",
            ] {
                assert!(svg.contains(label), "{label}");
            }
        }
        // The best of each baseline family by the all-takes accuracy, beside the PCA + RBF ensemble.
        let acc = &sections[1].figures[0].1;
        assert!(acc.contains("rbfnn, pca"), "{acc}");
        assert!(acc.contains("knn-cityblock, raw (best knn)"), "{acc}");
        assert!(acc.contains("svm-linear, raw (best svm)"), "{acc}");
        assert!(!acc.contains("knn-euclidean"));
        // The ensemble's confusion and the best baseline's (1-NN raw, 0.9).
        let conf = &sections[2].figures;
        assert_eq!(conf.len(), 2);
        assert!(conf[0].1.contains("rbfnn, pca: mean accuracy 0.860"));
        assert!(
            conf[1]
                .1
                .contains("knn-euclidean, raw: mean accuracy 0.900")
        );
        assert!(
            conf[0]
                .1
                .contains("data-true=\"happy\" data-predicted=\"normal\" data-count=\"3\"")
        );
        let page = report_page(
            &report(true),
            "# T\n",
            &Extras {
                plots: Vec::new(),
                viewer: None,
            },
        )
        .unwrap();
        assert!(page.contains("<h3>Learning curve: translation</h3>"));
        assert!(page.contains("class=\"confusion\""));
    }

    #[test]
    fn a_report_without_curves_or_classes_adds_no_section() {
        assert!(report_sections(&report(false)).unwrap().is_empty());
        let extras = Extras {
            plots: Vec::new(),
            viewer: None,
        };
        assert_eq!(
            report_page(&report(false), "# T\n", &extras).unwrap(),
            render("motionstyle evaluation", "# T\n", &[], &extras).unwrap()
        );
    }
}
