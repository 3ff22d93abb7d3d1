//! SVG charts of the reports (plotters' SVG backend: no system fonts or libraries needed).

use std::collections::BTreeMap;
use std::path::Path;

use motionstyle_decomp::{Pca, RmseTable};
use plotters::prelude::*;

use crate::error::{ExperimentsError, Result};
use crate::reports::EncodedSet;

/// The cumulative explained variance, in percent, of the first `max` components.
pub fn cumulative_percent(ratios: &[f64], max: usize) -> Vec<(f64, f64)> {
    let mut cum = 0.0;
    ratios
        .iter()
        .take(max)
        .enumerate()
        .map(|(i, r)| {
            cum += r;
            ((i + 1) as f64, 100.0 * cum)
        })
        .collect()
}

/// PC `a` against PC `b` of every `step`-th posture of `set`, one series per style.
pub fn pc_scatter(
    set: &EncodedSet,
    pca: &Pca,
    (a, b): (usize, usize),
    step: usize,
) -> Result<Vec<Series>> {
    let mut by_style: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
    for (pose, style) in set.poses.iter().zip(&set.styles) {
        let z = pca.transform(pose.view())?;
        by_style
            .entry(style)
            .or_default()
            .extend(z.rows().into_iter().step_by(step).map(|r| (r[a], r[b])));
    }
    Ok(by_style
        .into_iter()
        .map(|(s, p)| Series {
            label: s.to_owned(),
            points: p,
        })
        .collect())
}

/// RMSE per DOF against M, one series per style.
pub fn rmse_series(table: &RmseTable) -> Vec<Series> {
    table
        .rmse_per_dof
        .iter()
        .map(|(s, row)| Series {
            label: s.clone(),
            points: row
                .iter()
                .enumerate()
                .map(|(m, r)| ((m + 1) as f64, *r))
                .collect(),
        })
        .collect()
}

/// One named series of points.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn bounds(series: &[Series]) -> (f64, f64, f64, f64) {
    let mut b = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series {
        for &(x, y) in &s.points {
            b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
        }
    }
    if !b.0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        let d = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
        (lo - d, hi + d)
    };
    let (x0, x1) = pad(b.0, b.1);
    let (y0, y1) = pad(b.2, b.3);
    (x0, x1, y0, y1)
}

/// Writes the plots of `motionstyle pca --plot` into `dir`, named by `names`: the cumulative variance of the
/// first 30 components (Fig. 7), then PC1 against PC2 and PC1 against PC8 by style (Fig. 8; a scatter is left
/// out when the PCA has fewer components).
///
/// # Errors
/// Those of [`pc_scatter`] and [`chart`] (naming the file).
pub fn pca_plots(
    dir: &Path,
    names: &[&str; 3],
    set: &EncodedSet,
    pca: &Pca,
    report: &crate::reports::PcaReport,
) -> Result<()> {
    let curve = cumulative_percent(&report.explained_variance_ratio, 30);
    chart(
        &dir.join(names[0]),
        "Variance explained by the first PCs",
        "components",
        "cumulative %",
        &[Series {
            label: "cumulative explained variance".into(),
            points: curve,
        }],
        true,
    )?;
    for ((a, b), name) in [(0usize, 1usize), (0, 7)].into_iter().zip(&names[1..]) {
        if b >= pca.n_components() {
            continue;
        }
        let series = pc_scatter(set, pca, (a, b), 1)?;
        chart(
            &dir.join(name),
            &format!("PC{} against PC{}", a + 1, b + 1),
            &format!("PC{}", a + 1),
            &format!("PC{}", b + 1),
            &series,
            false,
        )?;
    }
    Ok(())
}

/// Writes the plot of `motionstyle sf-model --plot` to `path`: RMSE per DOF against M, a line per style
/// (Fig. 3).
///
/// # Errors
/// As [`chart`].
pub fn rmse_plot(path: &Path, table: &RmseTable) -> Result<()> {
    chart(
        path,
        "RBF models of style features",
        "M (RBFs per DOF)",
        "RMSE per DOF (degrees)",
        &rmse_series(table),
        true,
    )
}

/// Writes a chart of `series` to `path`: lines with markers when `lines`, a scatter otherwise.
pub fn chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    lines: bool,
) -> Result<()> {
    let svg = chart_svg(title, x_label, y_label, series, lines)?;
    std::fs::write(path, svg).map_err(|e| ExperimentsError::io(path, e))
}

/// The chart of [`chart`] as an SVG document.
pub fn chart_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    lines: bool,
) -> Result<String> {
    let (x0, x1, y0, y1) = bounds(series);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 520)).into_drawing_area();
        let draw = || -> std::result::Result<(), Box<dyn std::error::Error + '_>> {
            root.fill(&WHITE)?;
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 22))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .draw()?;
            for (k, s) in series.iter().enumerate() {
                let color = PALETTE[k % PALETTE.len()];
                let pts = s.points.clone();
                if lines {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
                        .label(s.label.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                        });
                    chart
                        .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))?;
                } else {
                    chart
                        .draw_series(
                            pts.into_iter()
                                .map(|p| Circle::new(p, 3, color.mix(0.6).filled())),
                        )?
                        .label(s.label.clone())
                        .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
                }
            }
            chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.85))
                .draw()?;
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| ExperimentsError::Chart {
            title: title.to_owned(),
            reason: e.to_string(),
        })?;
    }
    Ok(svg)
}

/// A line chart over named categories (x = category index in the series' points), e.g. a learning curve whose
/// x values are the training takes per style and then "all": `categories` label the x positions 0, 1, ...
/// evenly spaced. `y` is the value axis' range; `size` the picture's, in pixels, the legend (one row per series,
/// below the chart so it never hides a line) included. The first series is drawn last and widest: on top where
/// lines coincide.
pub fn category_chart_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    categories: &[String],
    series: &[Series],
    y: (f64, f64),
    size: (u32, u32),
) -> Result<String> {
    // Integer x coordinates, ten per category (plotters formats integer axes through the label formatter).
    let n = categories.len().max(1) as i32;
    let row = 20;
    let legend = 10 + row * series.len() as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (size.0, size.1 + legend)).into_drawing_area();
        let draw = || -> std::result::Result<(), Box<dyn std::error::Error + '_>> {
            root.fill(&WHITE)?;
            let (upper, lower) = root.split_vertically(size.1);
            let ticks: Vec<i32> = (0..n).map(|i| 10 * i).collect();
            let mut chart = ChartBuilder::on(&upper)
                .caption(title, ("sans-serif", 22))
                .margin(10)
                .x_label_area_size(48)
                .y_label_area_size(60)
                .build_cartesian_2d((-4..10 * n - 6).with_key_points(ticks), y.0..y.1)?;
            let label = |v: &i32| {
                if v % 10 == 0 && *v >= 0 {
                    categories
                        .get((v / 10) as usize)
                        .cloned()
                        .unwrap_or_default()
                } else {
                    String::new()
                }
            };
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .x_label_formatter(&label)
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", 16))
                .light_line_style(RGBColor(245, 245, 245))
                .disable_x_mesh()
                .draw()?;
            for (k, s) in series.iter().enumerate().rev() {
                let color = PALETTE[k % PALETTE.len()];
                let (width, radius) = if k == 0 { (4, 5) } else { (2, 4) };
                let pts: Vec<(i32, f64)> = s
                    .points
                    .iter()
                    .map(|&(x, v)| ((10.0 * x).round() as i32, v))
                    .collect();
                chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(width)))?;
                chart.draw_series(
                    pts.into_iter()
                        .map(|p| Circle::new(p, radius, color.filled())),
                )?;
            }
            for (k, s) in series.iter().enumerate() {
                let color = PALETTE[k % PALETTE.len()];
                let y = 6 + row as i32 * k as i32 + row as i32 / 2;
                let width = if k == 0 { 4 } else { 2 };
                lower.draw(&PathElement::new(
                    vec![(70, y), (100, y)],
                    color.stroke_width(width),
                ))?;
                lower.draw(&Circle::new((85, y), 4, color.filled()))?;
                lower.draw(&Text::new(
                    s.label.clone(),
                    (110, y - 8),
                    ("sans-serif", 16).into_font(),
                ))?;
            }
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| ExperimentsError::Chart {
            title: title.to_owned(),
            reason: e.to_string(),
        })?;
    }
    Ok(svg)
}

/// A confusion matrix as a heat map (SVG): `classes` in order as rows (true style) and columns (predicted),
/// each cell's count written in it and its colour the share of its row (white 0 to dark blue 1).
/// `confusion[true][predicted]` is a count; missing entries count 0.
pub fn confusion_svg(
    title: &str,
    classes: &[String],
    confusion: &BTreeMap<String, BTreeMap<String, usize>>,
) -> String {
    use std::fmt::Write;
    let cell = 56.0;
    let longest = classes.iter().map(|c| c.chars().count()).max().unwrap_or(1) as f64;
    let left = 40.0 + 7.5 * longest;
    let top = 78.0 + 6.0 * longest.min(14.0);
    let n = classes.len() as f64;
    let width = left + n * cell + 20.0;
    let height = top + n * cell + 20.0;
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
         viewBox=\"0 0 {width} {height}\" font-family=\"sans-serif\" class=\"confusion\">\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\
         <text x=\"{}\" y=\"20\" font-size=\"16\" text-anchor=\"middle\">{}</text>\
         <text x=\"{}\" y=\"40\" font-size=\"12\" text-anchor=\"middle\" fill=\"#555\">predicted</text>\
         <text x=\"14\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\" fill=\"#555\" \
         transform=\"rotate(-90 14 {})\">true</text>",
        width / 2.0,
        xml_escape(title),
        left + n * cell / 2.0,
        top + n * cell / 2.0,
        top + n * cell / 2.0,
    );
    for (j, c) in classes.iter().enumerate() {
        let x = left + (j as f64 + 0.5) * cell;
        let y = top - 8.0;
        let _ = write!(
            s,
            "<text x=\"{x}\" y=\"{y}\" font-size=\"12\" transform=\"rotate(-40 {x} {y})\">{}</text>",
            xml_escape(c)
        );
    }
    for (i, t) in classes.iter().enumerate() {
        let row = confusion.get(t);
        let count = |p: &String| row.and_then(|r| r.get(p)).copied().unwrap_or(0);
        let total: usize = classes.iter().map(count).sum();
        let y = top + i as f64 * cell;
        let _ = write!(
            s,
            "<text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"end\">{}</text>",
            left - 8.0,
            y + cell / 2.0 + 4.0,
            xml_escape(t)
        );
        for (j, p) in classes.iter().enumerate() {
            let c = count(p);
            let share = if total > 0 {
                c as f64 / total as f64
            } else {
                0.0
            };
            let (r, g, b) = heat(share);
            let x = left + j as f64 * cell;
            let ink = if share > 0.55 { "white" } else { "#222" };
            let weight = if i == j { " font-weight=\"bold\"" } else { "" };
            let _ = write!(
                s,
                "<rect x=\"{x}\" y=\"{y}\" width=\"{cell}\" height=\"{cell}\" fill=\"rgb({r},{g},{b})\" \
                 stroke=\"#999\" data-true=\"{}\" data-predicted=\"{}\" data-count=\"{c}\">\
                 <title>{} as {}: {c} of {total} ({:.0}%)</title></rect>\
                 <text x=\"{}\" y=\"{}\" font-size=\"15\" text-anchor=\"middle\" fill=\"{ink}\"{weight}>{c}</text>",
                xml_escape(t),
                xml_escape(p),
                xml_escape(t),
                xml_escape(p),
                100.0 * share,
                x + cell / 2.0,
                y + cell / 2.0 + 5.0,
            );
        }
    }
    s.push_str("</svg>");
    s
}

/// White (0) to dark blue (1).
fn heat(share: f64) -> (u8, u8, u8) {
    let t = share.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    (mix(255.0, 8.0), mix(255.0, 48.0), mix(255.0, 107.0))
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confusion_cells_hold_counts_and_row_shares() {
        let classes: Vec<String> = ["a", "b"].map(String::from).to_vec();
        let mut m = BTreeMap::new();
        m.insert(
            "a".to_owned(),
            BTreeMap::from([("a".to_owned(), 3), ("b".to_owned(), 1)]),
        );
        m.insert("b".to_owned(), BTreeMap::from([("b".to_owned(), 5)]));
        let svg = confusion_svg("t <x>", &classes, &m);
        assert!(svg.contains("t &lt;x&gt;"));
        assert!(svg.contains("data-true=\"a\" data-predicted=\"b\" data-count=\"1\""));
        // b has no entry for a: a zero cell.
        assert!(svg.contains("data-true=\"b\" data-predicted=\"a\" data-count=\"0\""));
        // 3 of 4 is 75%, 5 of 5 the darkest.
        assert!(svg.contains("3 of 4 (75%)"));
        assert!(svg.contains("fill=\"rgb(8,48,107)\""));
    }

    #[test]
    fn category_charts_label_their_categories() {
        let cats: Vec<String> = ["2", "4", "all"].map(String::from).to_vec();
        let svg = category_chart_svg(
            "c",
            "k",
            "v",
            &cats,
            &[Series {
                label: "s".into(),
                points: vec![(0.0, 0.2), (1.0, 0.3), (2.0, 0.5)],
            }],
            (0.0, 1.0),
            (400, 300),
        )
        .unwrap();
        for c in ["2", "4", "all"] {
            assert!(svg.contains(&format!(">\n{c}\n</text>")), "{c} in {svg}");
        }
    }
}
