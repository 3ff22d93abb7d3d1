//! The page's HTML: the report's Markdown rendered, the viewer's data and script, the figures.

use std::fmt::Write;

use super::{Extras, Section};
use crate::error::Result;

/// The page titled `title`: `markdown` rendered, then the viewer of `extras`, the figures of `sections` and the
/// plots of `extras`.
pub(super) fn render(
    title: &str,
    markdown: &str,
    sections: &[Section],
    extras: &Extras,
) -> Result<String> {
    let mut html = String::new();
    html.push_str(HEAD_START);
    html.push_str(&escape(title));
    html.push_str(HEAD_END);
    html.push_str(&markdown_to_html(markdown));
    if let Some(v) = &extras.viewer {
        html.push_str(
            "<h2>Viewer</h2><p>An input walk beside its translations, translated by a model trained on ",
        );
        html.push_str(&escape(&v.trained_on));
        html.push_str(
            "; each seen from its right side and from the front, walking in place (the travel is \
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

const HEAD_START: &str = "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>";

const HEAD_END: &str = "</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\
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
