//! `report.html` of `motionstyle evaluate`: the report's tables, its plots (inline SVG: learning curves, confusion
//! matrices, PCA, style features, warping) and a stick-figure viewer that plays an input walk beside its
//! translations, from the side and from the front. One self-contained file: no network, no external script.

use std::fmt::Write;

use motionstyle::decomp::RmseTable;
use motionstyle::mocap::fk::{ForwardKinematics, Point, PointKind};
use motionstyle::pipeline::evaluation::{MulticlassRow, Report, TranslationEvaluation};
use motionstyle::pipeline::prepare::{LabelledClip, WarpPlan};
use motionstyle::pipeline::reports::{encode_set, pca_report};
use motionstyle::pipeline::{StyleModel, StyleModelParams, WarpMethod, translate_style};
use motionstyle::warp::select_reference;
use ndarray::ArrayView2;
use serde::Serialize;

use crate::plot::{
    Series, category_chart_svg, chart_svg, confusion_svg, cumulative_percent, pc_scatter,
    rmse_series,
};

/// The figures of the page besides the report's tables.
pub struct Extras {
    /// (caption, SVG document).
    pub plots: Vec<(String, String)>,
    /// The stick-figure clips, when a neutral style was given.
    pub viewer: Option<Viewer>,
}

/// An input walk and its translations walking in place, the body's points per frame.
#[derive(Serialize)]
pub struct Viewer {
    /// Parent point of each point (−1 for the body's root).
    parents: Vec<i64>,
    /// Side of each point: 1 left, −1 right, 0 the middle.
    side: Vec<i8>,
    /// The top point and its parent, where the head is drawn.
    head: Option<[usize; 2]>,
    /// The head's radius.
    head_radius: f32,
    /// Frames per second.
    fps: f64,
    /// The clips: the input first.
    clips: Vec<ViewerClip>,
}

#[derive(Serialize)]
struct ViewerClip {
    name: String,
    /// Per frame, per point: [forward, left, up], rounded to a tenth of the length unit.
    frames: Vec<Vec<[f32; 3]>>,
}

/// Computes the plots (PCA variance, a PC scatter, RMSE against M from `style_features`, one warp before and
/// after) and the viewer
/// clips (a model trained on every take but the input) for `takes`.
///
/// # Errors
/// Those of encoding, PCA, the RBF models, training and translation.
pub fn extras(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    style_features: Option<&RmseTable>,
    neutral: Option<&str>,
) -> anyhow::Result<Extras> {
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
    plots.push(warp_plot(&set.poses, &set.feature_names)?);
    let viewer = match neutral {
        Some(n) => viewer(params, takes, n)?,
        None => None,
    };
    Ok(Extras { plots, viewer })
}

/// One pose channel of a sequence against the reference, before and after COW (Figs. 5-6).
fn warp_plot(poses: &[ndarray::Array2<f64>], names: &[String]) -> anyhow::Result<(String, String)> {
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
    let plan = WarpPlan::new(WarpMethod::Cow, r.nrows(), 1.0 / 8.0, 2);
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

/// The first neutral take and its translations into every style, as side and front views walking in place;
/// the model translating it is trained on every other take, so the page shows a held-out translation.
fn viewer(
    params: &StyleModelParams,
    takes: &[LabelledClip],
    neutral: &str,
) -> anyhow::Result<Option<Viewer>> {
    let Some(input) = takes.iter().find(|t| t.style == neutral) else {
        return Ok(None);
    };
    let others: Vec<LabelledClip> = takes
        .iter()
        .filter(|t| !std::ptr::eq(*t, input))
        .cloned()
        .collect();
    let model = StyleModel::fit(&params.clone().neutral(Some(neutral.to_owned())), &others)?;
    let mut clips = vec![(format!("{neutral} (input)"), input.clip.clone())];
    for style in model.translation_styles() {
        clips.push((
            style.to_owned(),
            translate_style(&model, &input.clip, style, 1.0)?,
        ));
    }
    let sk = input.clip.skeleton();
    let up = model.encoder().up().index();
    let carrier = model
        .encoder()
        .translation_joint()
        .and_then(|name| sk.find(name));
    let fk = ForwardKinematics::new(sk);
    let mut views = Vec::with_capacity(clips.len());
    for (name, clip) in clips {
        let pos = fk.positions(clip.motion())?;
        // About a gait cycle: one second.
        let window = clip.fps().round().max(1.0) as usize;
        views.push((name, body_frames(&pos, fk.points(), carrier, up, window)));
    }
    let (_, first) = &views[0];
    let figure = figure_layout(&first.frames, &first.parents);
    Ok(Some(Viewer {
        parents: first
            .parents
            .iter()
            .map(|p| p.map_or(-1, |p| p as i64))
            .collect(),
        side: figure.side,
        head: figure.head,
        head_radius: tenth(figure.head_radius),
        fps: input.clip.fps(),
        clips: views
            .into_iter()
            .map(|(name, b)| ViewerClip {
                name,
                frames: b
                    .frames
                    .iter()
                    .map(|f| f.iter().map(|p| p.map(tenth)).collect())
                    .collect(),
            })
            .collect(),
    }))
}

/// The points a stick figure draws, per frame `[forward, left, up]`, and each point's parent among them.
struct BodyFrames {
    frames: Vec<Vec<[f64; 3]>>,
    parents: Vec<Option<usize>>,
}

/// The body of `pos` (frames × points × 3, [`ForwardKinematics::positions`]) walking in place in its own frame.
///
/// The body is the subtree of `carrier`, the joint that carries the translation (Bandai's hips, below a root
/// that never moves), or every point when there is none; End Sites at their joint's position are left out.
/// Forward is the direction of the body's own horizontal travel (the least-squares line through the track of
/// the carrier, or of the mean of the body's points, over time); without travel (a walk on the spot) it is
/// across the body's widest horizontal spread. Left is `up × forward`. The track's moving average over
/// `window` frames (about a gait cycle) is subtracted, so the walk stays in place, through starts, stops and
/// changes of speed, but keeps the sway and surge within a step.
fn body_frames(
    pos: &ndarray::Array3<f64>,
    points: &[Point],
    carrier: Option<usize>,
    up: usize,
    window: usize,
) -> BodyFrames {
    let (n, m) = (pos.shape()[0], pos.shape()[1]);
    // Keep the carrier's subtree (points are ordered parents first).
    let mut keep = vec![carrier.is_none(); m];
    if let Some(c) = carrier {
        keep[c] = true;
    }
    for (i, p) in points.iter().enumerate() {
        if let Some(q) = p.parent
            && keep[q]
        {
            keep[i] = true;
        }
        if keep[i] && matches!(p.kind, PointKind::EndSite(_)) && n > 0 {
            let q = p.parent.unwrap_or(i);
            let d: f64 = (0..3)
                .map(|a| (pos[[0, i, a]] - pos[[0, q, a]]).powi(2))
                .sum();
            if d.sqrt() < 1e-6 {
                keep[i] = false;
            }
        }
    }
    let kept: Vec<usize> = (0..m).filter(|&i| keep[i]).collect();
    let mut index = vec![None; m];
    for (k, &i) in kept.iter().enumerate() {
        index[i] = Some(k);
    }
    let parents = kept
        .iter()
        .map(|&i| points[i].parent.and_then(|q| index[q]))
        .collect();
    let horizontal: Vec<usize> = (0..3).filter(|&a| a != up).collect();
    let (a, b) = (horizontal[0], horizontal[1]);
    let track = |axis: usize| -> Vec<f64> {
        (0..n)
            .map(|t| match carrier {
                Some(c) => pos[[t, c, axis]],
                None => {
                    kept.iter().map(|&i| pos[[t, i, axis]]).sum::<f64>() / kept.len().max(1) as f64
                }
            })
            .collect()
    };
    let (ta, tb) = (track(a), track(b));
    let ((_, a1), (_, b1)) = (line_fit(&ta), line_fit(&tb));
    let height = (0..n)
        .map(|t| {
            let ups = kept.iter().map(|&i| pos[[t, i, up]]);
            ups.clone().fold(f64::NEG_INFINITY, f64::max) - ups.fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / n.max(1) as f64;
    let travel = (a1 * a1 + b1 * b1).sqrt() * n.saturating_sub(1) as f64;
    let (fa, fb) = if travel > 0.1 * height {
        let len = (a1 * a1 + b1 * b1).sqrt();
        (a1 / len, b1 / len)
    } else {
        // Across the widest horizontal spread of the body about its track.
        let (mut saa, mut sab, mut sbb) = (0.0, 0.0, 0.0);
        for t in 0..n {
            for &i in &kept {
                let (x, z) = (pos[[t, i, a]] - ta[t], pos[[t, i, b]] - tb[t]);
                saa += x * x;
                sab += x * z;
                sbb += z * z;
            }
        }
        // The major axis' angle; forward is perpendicular to it.
        let theta = 0.5 * (2.0 * sab).atan2(saa - sbb);
        (-theta.sin(), theta.cos())
    };
    let mut forward = [0.0; 3];
    forward[a] = fa;
    forward[b] = fb;
    let mut vertical = [0.0; 3];
    vertical[up] = 1.0;
    let left = cross(vertical, forward);
    let (ma, mb) = (moving_average(&ta, window), moving_average(&tb, window));
    let frames = (0..n)
        .map(|t| {
            kept.iter()
                .map(|&i| {
                    let mut p = [pos[[t, i, 0]], pos[[t, i, 1]], pos[[t, i, 2]]];
                    p[a] -= ma[t];
                    p[b] -= mb[t];
                    [dot(p, forward), dot(p, left), p[up]]
                })
                .collect()
        })
        .collect();
    BodyFrames { frames, parents }
}

/// The centred moving average of `v` over `window` frames (fewer at the ends, where the window is cut).
fn moving_average(v: &[f64], window: usize) -> Vec<f64> {
    let half = window / 2;
    let mut prefix = vec![0.0; v.len() + 1];
    for (i, x) in v.iter().enumerate() {
        prefix[i + 1] = prefix[i] + x;
    }
    (0..v.len())
        .map(|t| {
            let (lo, hi) = (t.saturating_sub(half), (t + half + 1).min(v.len()));
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// Intercept and slope of the least-squares line through `(t, v[t])`.
fn line_fit(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.len() < 2 {
        return (v.first().copied().unwrap_or(0.0), 0.0);
    }
    let mt = (n - 1.0) / 2.0;
    let mv = v.iter().sum::<f64>() / n;
    let (mut stv, mut stt) = (0.0, 0.0);
    for (t, x) in v.iter().enumerate() {
        let dt = t as f64 - mt;
        stv += dt * (x - mv);
        stt += dt * dt;
    }
    let slope = stv / stt;
    (mv - slope * mt, slope)
}

fn cross(u: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

fn dot(u: [f64; 3], v: [f64; 3]) -> f64 {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

/// What the viewer needs besides positions: each point's side, and where the head is.
struct FigureLayout {
    /// 1 left, −1 right, 0 the middle, from the point's mean `left` coordinate or its parent's side.
    side: Vec<i8>,
    /// (top point, its parent): the highest point of the body on average, and the point it hangs from.
    head: Option<[usize; 2]>,
    /// A sixteenth of the body's mean height.
    head_radius: f64,
}

fn figure_layout(frames: &[Vec<[f64; 3]>], parents: &[Option<usize>]) -> FigureLayout {
    let m = parents.len();
    let n = frames.len().max(1) as f64;
    let mean = |k: usize, axis: usize| frames.iter().map(|f| f[k][axis]).sum::<f64>() / n;
    let height = frames
        .iter()
        .map(|f| {
            let ups = f.iter().map(|p| p[2]);
            ups.clone().fold(f64::NEG_INFINITY, f64::max) - ups.fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / n;
    let centre = (0..m)
        .find(|&k| parents[k].is_none())
        .map_or(0.0, |r| mean(r, 1));
    // A point off the middle is on its side, and so is everything below it (a narrow stance's legs).
    let mut side: Vec<i8> = Vec::with_capacity(m);
    for (k, parent) in parents.iter().enumerate() {
        let inherited = parent.map_or(0, |p| side.get(p).copied().unwrap_or(0));
        let l = mean(k, 1) - centre;
        side.push(if inherited != 0 {
            inherited
        } else if l > 0.025 * height {
            1
        } else if l < -0.025 * height {
            -1
        } else {
            0
        });
    }
    let head = (0..m)
        .filter(|&k| parents[k].is_some())
        .max_by(|&x, &y| mean(x, 2).total_cmp(&mean(y, 2)))
        .and_then(|k| parents[k].map(|p| [k, p]));
    FigureLayout {
        side,
        head,
        head_radius: height / 16.0,
    }
}

fn tenth(v: f64) -> f32 {
    ((v * 10.0).round() / 10.0) as f32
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
pub fn report_sections(report: &Report) -> anyhow::Result<Vec<Section>> {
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

fn distance_ratio_curves(report: &Report) -> anyhow::Result<Option<Section>> {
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

fn accuracy_curves(report: &Report) -> anyhow::Result<Option<Section>> {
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
pub fn report_page(report: &Report, markdown: &str, extras: &Extras) -> anyhow::Result<String> {
    render(markdown, &report_sections(report)?, extras)
}

fn render(markdown: &str, sections: &[Section], extras: &Extras) -> anyhow::Result<String> {
    let mut html = String::new();
    html.push_str(HEAD);
    html.push_str(&markdown_to_html(markdown));
    if let Some(v) = &extras.viewer {
        html.push_str(
            "<h2>Viewer</h2><p>An input walk beside its translations, translated by a model trained on every \
             other take; each seen from its right side and from the front, walking in place (the travel is \
             subtracted, forward is the body's own travel). Blue: left limbs, red: right limbs. \
             <button id=\"play\">pause</button> frame <input id=\"scrub\" type=\"range\" min=\"0\" value=\"0\"> \
             <span id=\"frame\">0</span></p>\
             <div id=\"viewer\"></div>\n<script type=\"application/json\" id=\"motion\">",
        );
        // JSON inside a script element: only `</` could end it early.
        html.push_str(&serde_json::to_string(v)?.replace("</", "<\\/"));
        html.push_str("</script>\n");
        html.push_str(VIEWER_JS);
    }
    html.push_str("<h2>Plots</h2>\n");
    for section in sections {
        let _ = writeln!(
            html,
            "<h3>{}</h3><p>{}</p><div class=\"charts\">",
            escape(&section.title),
            escape(&section.intro)
        );
        for (caption, svg) in &section.figures {
            push_figure(&mut html, caption, svg);
        }
        html.push_str("</div>\n");
    }
    if !sections.is_empty() {
        html.push_str("<h3>Postures, style features and warping</h3>\n");
    }
    for (caption, svg) in &extras.plots {
        push_figure(&mut html, caption, svg);
    }
    html.push_str("</body></html>\n");
    Ok(html)
}

fn push_figure(html: &mut String, caption: &str, svg: &str) {
    let svg = svg.trim_start_matches(|c| c != '<');
    let svg = svg
        .strip_prefix("<?xml version=\"1.0\" encoding=\"UTF-8\"?>")
        .unwrap_or(svg);
    let _ = writeln!(
        html,
        "<figure>{svg}<figcaption>{}</figcaption></figure>",
        escape(caption)
    );
}

const HEAD: &str = "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>motionstyle evaluation\
</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}td,th{border:1px solid #bbb;padding:3px 8px}\
th{background:#eee}figure{margin:1.5em 0}figcaption{font-size:0.9em;color:#555}\
.charts{display:flex;flex-wrap:wrap;gap:12px}.charts figure{margin:0.5em 0;max-width:520px}\
#viewer{display:flex;flex-wrap:wrap;gap:14px}.clip{text-align:center;font-size:0.9em}\
.views{display:flex;gap:4px}.views figure{margin:0}.views figcaption{font-size:0.8em}\
canvas{border:1px solid #ccc;background:#fafafa}</style></head><body>\n";

const VIEWER_JS: &str = r#"<script>
(function () {
  var data = JSON.parse(document.getElementById('motion').textContent);
  var box = document.getElementById('viewer');
  // One scale for every clip and view: bounds over all frames of all clips, per axis [forward, left, up].
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  data.clips.forEach(function (clip) { clip.frames.forEach(function (f) { f.forEach(function (p) {
    for (var k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
  }); }); });
  var r = data.head_radius || 0;
  var H = 300, pad = 14;
  var scale = (H - 2 * pad) / (hi[2] - lo[2] + 2 * r + 1e-9);
  scale = Math.min(scale, (320 - 2 * pad) / (hi[0] - lo[0] + 2 * r + 1e-9), (320 - 2 * pad) / (hi[1] - lo[1] + 2 * r + 1e-9));
  // Side: screen x forward, seen from the body's right (the right limbs are nearer). Front: screen x is the
  // body's left (the viewer faces the body), the forward points are nearer.
  var views = [
    { name: 'side', axis: 0, near: function (p) { return -p[1]; }, far: 1 },
    { name: 'front', axis: 1, near: function (p) { return p[0]; }, far: 0 }
  ];
  var colours = { '1': '#1f77b4', '-1': '#d62728', '0': '#333333' };
  var panels = [];
  data.clips.forEach(function (clip) {
    var div = document.createElement('div');
    div.className = 'clip';
    var row = document.createElement('div');
    row.className = 'views';
    views.forEach(function (v) {
      var fig = document.createElement('figure');
      var canvas = document.createElement('canvas');
      canvas.width = Math.max(110, Math.ceil((hi[v.axis] - lo[v.axis] + 2 * r) * scale + 2 * pad));
      canvas.height = H;
      canvas.setAttribute('data-view', v.name);
      canvas.setAttribute('data-clip', clip.name);
      var cap = document.createElement('figcaption');
      cap.textContent = v.name;
      fig.appendChild(canvas); fig.appendChild(cap); row.appendChild(fig);
      panels.push({ clip: clip, view: v, canvas: canvas, ctx: canvas.getContext('2d') });
    });
    div.appendChild(row);
    var name = document.createElement('div');
    name.textContent = clip.name;
    div.appendChild(name);
    box.appendChild(div);
  });
  var longest = Math.max.apply(null, data.clips.map(function (c) { return c.frames.length; }));
  var scrub = document.getElementById('scrub');
  scrub.max = String(longest - 1);
  var frame = 0, segments = 0, playing = true;
  function draw() {
    segments = 0;
    panels.forEach(function (p) {
      var f = p.clip.frames[frame % p.clip.frames.length], c = p.ctx, w = p.canvas.width, v = p.view;
      var mid = (lo[v.axis] + hi[v.axis]) / 2;
      var x = function (q) { return w / 2 + (q[v.axis] - mid) * scale; };
      var y = function (q) { return H - pad - (q[2] - lo[2]) * scale; };
      c.clearRect(0, 0, w, H);
      c.strokeStyle = '#cccccc'; c.lineWidth = 1;
      c.beginPath(); c.moveTo(0, y([0, 0, lo[2]]) + 0.5); c.lineTo(w, y([0, 0, lo[2]]) + 0.5); c.stroke();
      var bones = [];
      data.parents.forEach(function (parent, j) {
        if (parent >= 0) bones.push([parent, j, (v.near(f[parent]) + v.near(f[j])) / 2]);
      });
      bones.sort(function (a, b) { return a[2] - b[2]; });
      c.lineCap = 'round'; c.lineWidth = 3;
      bones.forEach(function (b) {
        var s = data.side[b[1]];
        c.strokeStyle = colours[String(s)];
        c.globalAlpha = (v.name === 'side' && s === 1) ? 0.6 : 1;
        c.beginPath(); c.moveTo(x(f[b[0]]), y(f[b[0]])); c.lineTo(x(f[b[1]]), y(f[b[1]])); c.stroke();
        segments++;
      });
      c.globalAlpha = 1;
      if (data.head && r > 0) {
        var top = f[data.head[0]], below = f[data.head[1]];
        var d = [top[0] - below[0], top[1] - below[1], top[2] - below[2]];
        var len = Math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) || 1;
        // A head joint with a head-top End Site: the circle ends at the top; a short head bone: it sits on it.
        var along = len >= 2 * r ? len - r : Math.max(len, r);
        var centre = [below[0] + d[0] / len * along, below[1] + d[1] / len * along, below[2] + d[2] / len * along];
        c.fillStyle = '#fafafa'; c.strokeStyle = colours['0']; c.lineWidth = 2.5;
        c.beginPath(); c.arc(x(centre), y(centre), r * scale, 0, 2 * Math.PI); c.fill(); c.stroke();
      }
    });
    document.getElementById('frame').textContent = String(frame);
    scrub.value = String(frame % longest);
    document.body.setAttribute('data-frame', String(frame));
    document.body.setAttribute('data-segments', String(segments));
  }
  document.getElementById('play').addEventListener('click', function () {
    playing = !playing;
    this.textContent = playing ? 'pause' : 'play';
  });
  scrub.addEventListener('input', function () { playing = false; document.getElementById('play').textContent = 'play'; frame = Number(scrub.value); draw(); });
  draw();
  setInterval(function () { if (playing) { frame++; draw(); } }, 1000 / data.fps);
})();
</script>
"#;

/// The markdown the report writes (headings, paragraphs, pipe tables, `**bold**`) as HTML.
fn markdown_to_html(md: &str) -> String {
    let mut out = String::new();
    let mut in_table = false;
    let mut header = false;
    for line in md.lines() {
        let line = line.trim_end();
        if line.starts_with('|') {
            let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
            if cells.iter().all(|c| c.chars().all(|ch| ch == '-')) {
                continue;
            }
            if !in_table {
                out.push_str("<table>\n");
                in_table = true;
                header = true;
            }
            let tag = if header { "th" } else { "td" };
            header = false;
            out.push_str("<tr>");
            for c in cells {
                let _ = write!(out, "<{tag}>{}</{tag}>", inline(c));
            }
            out.push_str("</tr>\n");
            continue;
        }
        if in_table {
            out.push_str("</table>\n");
            in_table = false;
        }
        let level = line.chars().take_while(|&c| c == '#').count();
        if level > 0 {
            let _ = writeln!(out, "<h{level}>{}</h{level}>", inline(line[level..].trim()));
        } else if !line.is_empty() {
            let _ = writeln!(out, "<p>{}</p>", inline(line));
        }
    }
    if in_table {
        out.push_str("</table>\n");
    }
    out
}

/// Escaped text with `**bold**` spans.
fn inline(s: &str) -> String {
    escape(s)
        .split("**")
        .enumerate()
        .map(|(i, part)| {
            if i % 2 == 1 {
                format!("<b>{part}</b>")
            } else {
                part.to_owned()
            }
        })
        .collect()
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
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
            render("# T\n", &[], &extras).unwrap()
        );
    }

    /// Bandai's layout: a root that never moves, hips that carry the travel (here along −x, y up), a head above
    /// them, and a left and a right foot swinging forward and back.
    #[test]
    fn bodies_walk_in_place_facing_their_own_travel() {
        let point = |name: &str, parent: Option<usize>, joint: usize| Point {
            name: name.to_owned(),
            kind: PointKind::Joint(joint),
            parent,
        };
        let points = vec![
            point("root", None, 0),
            point("hips", Some(0), 1),
            point("head", Some(1), 2),
            point("foot_l", Some(1), 3),
            point("foot_r", Some(1), 4),
        ];
        let n = 90;
        let mut pos = ndarray::Array3::<f64>::zeros((n, 5, 3));
        for t in 0..n {
            let phase = t as f64 / 30.0 * std::f64::consts::TAU;
            let hips = [-2.0 * t as f64, 90.0 + 2.0 * phase.cos(), 0.0];
            for (k, d) in [
                [0.0, 0.0, 0.0],
                [0.0, 70.0, 0.0],
                [20.0 * phase.sin(), -85.0, 10.0],
                [-20.0 * phase.sin(), -85.0, -10.0],
            ]
            .iter()
            .enumerate()
            {
                for a in 0..3 {
                    pos[[t, k + 1, a]] = hips[a] + d[a];
                }
            }
        }
        let body = body_frames(&pos, &points, Some(1), 1, 30);
        // The still root is not drawn; the hips are the body's root.
        assert_eq!(body.parents, [None, Some(0), Some(0), Some(0)]);
        for f in &body.frames[15..75] {
            // In place: the hips stay over the origin (the mean over a cycle is taken out).
            assert!(f[0][0].abs() < 1e-9 && f[0][1].abs() < 1e-9, "{f:?}");
        }
        // Forward is −x, so left (up × forward) is +z: the +z foot is the left one, and its swing is
        // along forward, the feet are apart across it.
        let f = &body.frames[37];
        let swing = 20.0 * (37.0 / 30.0 * std::f64::consts::TAU).sin();
        assert!((f[2][0] - (-swing)).abs() < 1e-9, "{f:?}");
        assert!(
            (f[2][1] - 10.0).abs() < 1e-9 && (f[3][1] + 10.0).abs() < 1e-9,
            "{f:?}"
        );
        assert!((f[1][2] - f[0][2] - 70.0).abs() < 1e-9);
        let layout = figure_layout(&body.frames, &body.parents);
        assert_eq!(layout.side, [0, 0, 1, -1]);
        assert_eq!(layout.head, Some([1, 0]));
    }

    #[test]
    fn markdown_tables_and_headings_become_html() {
        let html = markdown_to_html("# T\n\nsome <text>\n\n| a | b |\n|---|---|\n| 1 | **2** |\n");
        assert_eq!(
            html,
            "<h1>T</h1>\n<p>some &lt;text&gt;</p>\n<table>\n<tr><th>a</th><th>b</th></tr>\n\
             <tr><td>1</td><td><b>2</b></td></tr>\n</table>\n"
        );
    }
}
