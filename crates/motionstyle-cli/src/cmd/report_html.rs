//! `report.html` of `motionstyle evaluate`: the report's tables, its plots (inline SVG) and a stick-figure viewer
//! that plays an input walk beside its translations. One self-contained file: no network, no external script.

use std::fmt::Write;

use motionstyle::decomp::RmseTable;
use motionstyle::mocap::fk::ForwardKinematics;
use motionstyle::pipeline::prepare::{LabelledClip, WarpPlan};
use motionstyle::pipeline::reports::{encode_set, pca_report};
use motionstyle::pipeline::{StyleModel, StyleModelParams, WarpMethod, translate_style};
use motionstyle::warp::select_reference;
use ndarray::ArrayView2;
use serde::Serialize;

use crate::plot::{Series, chart_svg, cumulative_percent, pc_scatter, rmse_series};

/// The figures of the page besides the report's tables.
pub struct Extras {
    /// (caption, SVG document).
    pub plots: Vec<(String, String)>,
    /// The stick-figure clips, when a neutral style was given.
    pub viewer: Option<Viewer>,
}

/// Side views of an input walk and its translations, joint positions per frame.
#[derive(Serialize)]
pub struct Viewer {
    /// Parent joint of each joint (−1 for the root).
    parents: Vec<i64>,
    /// Frames per second.
    fps: f64,
    /// The clips: the input first.
    clips: Vec<ViewerClip>,
}

#[derive(Serialize)]
struct ViewerClip {
    name: String,
    /// Per frame, per joint: [forward, up], rounded to a tenth of the length unit.
    frames: Vec<Vec<[f32; 2]>>,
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

/// The first neutral take and its translations into every style, as side views; the model translating it is
/// trained on every other take, so the page shows a held-out translation.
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
    let fk = ForwardKinematics::new(sk);
    let joints = sk.len();
    let mut out = Vec::new();
    for (name, clip) in clips {
        let pos = fk.positions(clip.motion())?;
        let n = pos.shape()[0];
        let horizontal: Vec<usize> = (0..3).filter(|&a| a != up).collect();
        // Forward is the direction the root travels over the clip.
        let (a, b) = (horizontal[0], horizontal[1]);
        let (dx, dz) = (
            pos[[n - 1, 0, a]] - pos[[0, 0, a]],
            pos[[n - 1, 0, b]] - pos[[0, 0, b]],
        );
        let len = (dx * dx + dz * dz).sqrt().max(1e-9);
        let (fx, fz) = (dx / len, dz / len);
        let frames = (0..n)
            .map(|t| {
                let root = pos[[t, 0, a]] * fx + pos[[t, 0, b]] * fz;
                (0..joints)
                    .map(|j| {
                        let forward = pos[[t, j, a]] * fx + pos[[t, j, b]] * fz - root;
                        [tenth(forward), tenth(pos[[t, j, up]])]
                    })
                    .collect()
            })
            .collect();
        out.push(ViewerClip { name, frames });
    }
    Ok(Some(Viewer {
        parents: sk
            .joints()
            .iter()
            .map(|j| j.parent.map_or(-1, |p| p as i64))
            .collect(),
        fps: input.clip.fps(),
        clips: out,
    }))
}

fn tenth(v: f64) -> f32 {
    ((v * 10.0).round() / 10.0) as f32
}

/// The page: `markdown` (the report's tables) rendered, then the plots and the viewer.
pub fn page(markdown: &str, extras: &Extras) -> anyhow::Result<String> {
    let mut html = String::new();
    html.push_str(HEAD);
    html.push_str(&markdown_to_html(markdown));
    if let Some(v) = &extras.viewer {
        html.push_str(
            "<h2>Viewer</h2><p>An input walk beside its translations (side views, walking in place), translated \
             by a model trained on every other take. Frame <span id=\"frame\">0</span>.</p>\
             <div id=\"viewer\"></div>\n<script type=\"application/json\" id=\"motion\">",
        );
        // JSON inside a script element: only `</` could end it early.
        html.push_str(&serde_json::to_string(v)?.replace("</", "<\\/"));
        html.push_str("</script>\n");
        html.push_str(VIEWER_JS);
    }
    html.push_str("<h2>Plots</h2>\n");
    for (caption, svg) in &extras.plots {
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
    html.push_str("</body></html>\n");
    Ok(html)
}

const HEAD: &str = "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>motionstyle evaluation\
</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}td,th{border:1px solid #bbb;padding:3px 8px}\
th{background:#eee}figure{margin:1.5em 0}figcaption{font-size:0.9em;color:#555}\
#viewer{display:flex;flex-wrap:wrap;gap:8px}#viewer div{text-align:center;font-size:0.9em}\
canvas{border:1px solid #ccc;background:#fafafa}</style></head><body>\n";

const VIEWER_JS: &str = r#"<script>
(function () {
  var data = JSON.parse(document.getElementById('motion').textContent);
  var box = document.getElementById('viewer');
  var panels = data.clips.map(function (clip) {
    var div = document.createElement('div');
    var canvas = document.createElement('canvas');
    canvas.width = 220; canvas.height = 300;
    div.appendChild(canvas);
    div.appendChild(document.createElement('br'));
    div.appendChild(document.createTextNode(clip.name));
    box.appendChild(div);
    var lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    clip.frames.forEach(function (f) { f.forEach(function (p) {
      for (var k = 0; k < 2; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
    }); });
    var scale = 0.9 * Math.min(canvas.width / (hi[0] - lo[0] + 1e-9), canvas.height / (hi[1] - lo[1] + 1e-9));
    return { clip: clip, ctx: canvas.getContext('2d'), lo: lo, hi: hi, scale: scale, canvas: canvas };
  });
  var frame = 0, segments = 0;
  function draw() {
    segments = 0;
    panels.forEach(function (p) {
      var f = p.clip.frames[frame % p.clip.frames.length], c = p.ctx, w = p.canvas.width, h = p.canvas.height;
      var x = function (v) { return w / 2 + (v - (p.lo[0] + p.hi[0]) / 2) * p.scale; };
      var y = function (v) { return h - 10 - (v - p.lo[1]) * p.scale; };
      c.clearRect(0, 0, w, h);
      c.strokeStyle = '#999'; c.beginPath(); c.moveTo(0, y(p.lo[1])); c.lineTo(w, y(p.lo[1])); c.stroke();
      c.strokeStyle = '#1f77b4'; c.lineWidth = 2;
      data.parents.forEach(function (parent, j) {
        if (parent < 0) return;
        c.beginPath(); c.moveTo(x(f[parent][0]), y(f[parent][1])); c.lineTo(x(f[j][0]), y(f[j][1])); c.stroke();
        segments++;
      });
    });
    document.getElementById('frame').textContent = String(frame);
    document.body.setAttribute('data-frame', String(frame));
    document.body.setAttribute('data-segments', String(segments));
  }
  draw();
  setInterval(function () { frame++; draw(); }, 1000 / data.fps);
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
