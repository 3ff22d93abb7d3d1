//! `motionstyle evaluate` on the synthetic walkers: the report's schema, and report.html rendered and animated in
//! headless Chromium, its viewer drawing bodies (with width as well as height) from the side and the front, also
//! when, as in Bandai's files, a root that never moves sits above the hips that carry the travel. The demo's
//! report.html is checked the same way.

use std::path::{Path, PathBuf};
use std::process::Command;

use motionstyle::mocap::dataset::write_synthetic;
use motionstyle::synth::SynthParams;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("motionstyle-it-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Writes the synthetic data set, runs `evaluate` on it, and returns the output folder.
fn evaluated() -> PathBuf {
    let data = scratch("data");
    let takes = SynthParams::new()
        .styles(&["neutral", "happy", "sad"])
        .generate()
        .expect("synthetic takes");
    write_synthetic(&data, &takes).expect("write");
    evaluate(&data, "report")
}

/// Runs `evaluate` (happy:sad, neutral, no ablations) on `data` into a scratch folder named `name`.
fn evaluate(data: &Path, name: &str) -> PathBuf {
    let out = scratch(name);
    let status = Command::new(env!("CARGO_BIN_EXE_motionstyle"))
        .args(["evaluate", "--data"])
        .arg(data)
        .args([
            "--pairs",
            "happy:sad",
            "--neutral",
            "neutral",
            "--no-ablations",
            "-o",
        ])
        .arg(&out)
        .status()
        .expect("run motionstyle");
    assert!(status.success(), "evaluate failed");
    out
}

#[test]
fn evaluate_writes_the_report_schema_and_a_page_that_renders_and_animates() {
    let out = evaluated();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).expect("json"))
            .expect("parse");
    let rows = json["classification"].as_array().expect("classification");
    // Nine classifiers on two feature sets.
    assert_eq!(rows.len(), 18, "{rows:?}");
    for r in rows {
        assert_eq!(r["pair"], "happy:sad");
        assert!(["raw", "pca"].contains(&r["features"].as_str().unwrap()));
        let avg = r["average"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&avg), "{r}");
        assert!(
            r["accuracy"]["happy"].is_number() && r["accuracy"]["sad"].is_number(),
            "{r}"
        );
    }
    let rbf = rows
        .iter()
        .find(|r| r["classifier"] == "rbfnn" && r["features"] == "pca")
        .expect("rbfnn row");
    assert!(rbf["average"].as_f64().unwrap() >= 0.9, "{rbf}");
    let translations = json["translation"].as_array().expect("translation");
    assert_eq!(translations.len(), 2);
    for t in translations {
        for key in [
            "recognized_as_target",
            "inputs_recognized_as_neutral",
            "distance_ratio",
            "variety",
            "foot_skating",
            "jerk",
        ] {
            assert!(t[key].is_number(), "{key} in {t}");
        }
        for control in ["mean_target", "mean_offset", "real_target"] {
            assert!(
                t["controls"][control]["variety"].is_number(),
                "{control} in {t}"
            );
        }
    }
    assert!(json["runtime_s"].as_f64().unwrap() > 0.0);
    let md = std::fs::read_to_string(out.join("report.md")).expect("md");
    for part in [
        "## Classification (Table 3 analogue)",
        "| pca | rbfnn |",
        "## Style features (Table 2 analogue)",
        "## Translation (Table 4 analogue)",
    ] {
        assert!(md.contains(part), "report.md lacks {part}");
    }
    assert!(json["style_features"]["rmse_per_dof"]["happy"].is_array());
    let html = std::fs::read_to_string(out.join("report.html")).expect("html");
    // Self-contained: nothing loaded from elsewhere (SVG namespace URIs are names, not fetches).
    for fetch in ["src=\"http", "href=\"http", "url(http", "@import", "<link"] {
        assert!(
            !html.contains(fetch),
            "the page loads something from outside: {fetch}"
        );
    }
    check_in_chromium(&out.join("report.html"));
}

/// Issue 16 item 7: `motionstyle demo` writes report.html beside report.md (people would rather look than read):
/// self-contained, titled as the demo's, its viewer playing the held-out neutral walk and its four translations
/// as bodies in headless Chromium (screenshot `viewer.png` beside the page), its confusion matrix drawn.
#[test]
fn the_demo_writes_a_page_that_renders_and_animates_bodies() {
    let out = scratch("demo-page");
    let run = Command::new(env!("CARGO_BIN_EXE_motionstyle"))
        .args(["demo", "--json", "--out"])
        .arg(&out)
        .output()
        .expect("run motionstyle");
    assert!(
        run.status.success(),
        "demo failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).expect("the demo's JSON");
    let page = out.join("report.html");
    assert_eq!(json["job"]["page"], page.display().to_string());
    let html = std::fs::read_to_string(&page).expect("report.html");
    let md = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    assert!(html.contains("<title>motionstyle demo</title>"), "title");
    assert!(md.starts_with("# motionstyle demo\n"));
    // The report's tables, rendered; the viewer's sentence says what the model was trained on.
    assert!(html.contains("<h1>motionstyle demo</h1>") && html.contains("<table>"));
    assert!(html.contains(
        "translated by a model trained on the takes 001-002 (the input is a held-out take 003)"
    ));
    // The held-out verdicts: 5 styles × 3 actors, one take 003 each, in the confusion matrix's cells.
    let counted: usize = html
        .split("data-count=\"")
        .skip(1)
        .filter_map(|c| c.split('"').next()?.parse::<usize>().ok())
        .sum();
    assert_eq!(counted, 15);
    for fetch in ["src=\"http", "href=\"http", "url(http", "@import", "<link"] {
        assert!(
            !html.contains(fetch),
            "the page loads something from outside: {fetch}"
        );
    }
    check_in_chromium(&page);
}

/// A synthetic take rewritten the way Bandai's files are: a `joint_Root` whose channels are all zero above the
/// hips, so the hips carry the travel and the skeleton's root never moves.
fn still_root_above_the_hips(bvh: &str) -> String {
    let (hierarchy, motion) = bvh.split_once("MOTION").expect("a MOTION section");
    let hierarchy = hierarchy.replacen(
        "ROOT Hips\n{",
        "ROOT joint_Root\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation \
         Yrotation\nJOINT Hips\n{",
        1,
    );
    assert!(
        hierarchy.contains("joint_Root"),
        "the synthetic root is not `Hips`"
    );
    let mut out = format!("{}}}\nMOTION", hierarchy.trim_end());
    let mut frames = false;
    for line in motion.lines() {
        if frames && !line.trim().is_empty() {
            out.push_str("0 0 0 0 0 0 ");
        }
        out.push_str(line);
        out.push('\n');
        frames |= line.starts_with("Frame Time");
    }
    out
}

#[test]
fn the_viewer_draws_bodies_when_a_still_root_sits_above_the_moving_hips() {
    let data = scratch("still-root-data");
    let takes = SynthParams::new()
        .styles(&["neutral", "happy", "sad"])
        .actors(1)
        .generate()
        .expect("synthetic takes");
    write_synthetic(&data, &takes).expect("write");
    let mut rewritten = 0;
    for entry in std::fs::read_dir(&data).expect("data folder") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "bvh") {
            let bvh = std::fs::read_to_string(&path).expect("bvh");
            std::fs::write(&path, still_root_above_the_hips(&bvh)).expect("rewrite");
            rewritten += 1;
        }
    }
    assert!(rewritten >= 6, "{rewritten} takes");
    let out = evaluate(&data, "still-root-report");
    let html = std::fs::read_to_string(out.join("report.html")).expect("html");
    // The still root is not drawn: the body's points start at the hips.
    assert!(
        html.contains("\"parents\":[-1,0,"),
        "the viewer's body does not start at the hips"
    );
    check_in_chromium(&out.join("report.html"));
}

/// Runs headless `chromium` on `page` with two seconds of virtual time and the `extra` arguments.
fn headless(chromium: &str, page: &Path, extra: &[&str]) -> std::process::Output {
    let flags = [&["--disable-gpu", "--virtual-time-budget=2000"], extra].concat();
    motionstyle_testdata::headless_chromium(chromium, page, &std::env::temp_dir(), &flags)
}

/// Opens the page in headless Chromium, lets it run for two seconds of virtual time, and checks the DOM it
/// leaves: the viewer drew its stick figures and its frame counter advanced. Then [`check_bodies`].
fn check_in_chromium(page: &Path) {
    let Some(chromium) = motionstyle_testdata::chromium("the browser check") else {
        return;
    };
    let output = headless(chromium, page, &["--dump-dom"]);
    let dom = String::from_utf8_lossy(&output.stdout);
    let attr = |name: &str| -> usize {
        let key = format!("{name}=\"");
        dom.find(&key)
            .and_then(|i| dom[i + key.len()..].split('"').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or(0)
    };
    assert!(
        attr("data-segments") > 10,
        "the viewer drew no stick figure; stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        attr("data-frame") > 5,
        "the animation did not advance (frame {})",
        attr("data-frame")
    );
    assert!(
        dom.contains("<table>") && dom.contains("<svg"),
        "tables or plots missing"
    );
    check_bodies(chromium, page);
}

/// What the probe measures in every viewer canvas, several times while the walk plays: the bounding box of the
/// limbs' pixels (the coloured ones: left limbs blue, right limbs red; not the grey spine and head, whose circle
/// alone would give a line some width, nor the background or the ground line). Per canvas `view`, the smallest
/// height seen, the largest width / height seen, and the canvas height.
const PROBE: &str = r#"<script>
(function () {
  var viewer = document.getElementById('viewer');
  document.body.insertBefore(viewer, document.body.firstChild);
  var seen = [];
  function measure() {
    document.querySelectorAll('#viewer canvas').forEach(function (c, i) {
      var d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      var x0 = c.width, x1 = -1, y0 = c.height, y1 = -1;
      for (var y = 0; y < c.height; y++) for (var x = 0; x < c.width; x++) {
        var k = 4 * (y * c.width + x);
        var max = Math.max(d[k], d[k + 1], d[k + 2]), min = Math.min(d[k], d[k + 1], d[k + 2]);
        if (d[k + 3] > 100 && max - min > 60) {
          x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
        }
      }
      var w = Math.max(0, x1 - x0 + 1), h = Math.max(0, y1 - y0 + 1);
      var s = seen[i] || { view: c.getAttribute('data-view'), h: Infinity, ratio: 0, canvas: c.height };
      s.h = Math.min(s.h, h);
      s.ratio = Math.max(s.ratio, h > 0 ? w / h : 0);
      seen[i] = s;
    });
    document.body.setAttribute('data-figures', seen.map(function (s) {
      return s.view + ' ' + s.h + ' ' + s.ratio.toFixed(3) + ' ' + s.canvas;
    }).join(';'));
  }
  [150, 450, 750, 1050, 1350].forEach(function (t) { setTimeout(measure, t); });
})();
</script>
"#;

/// The drawn figures are bodies, not lines: a copy of the page with [`PROBE`] (the viewer moved to the top) is
/// screenshot (`viewer.png` beside the page, for a person to look at) and its DOM read back. Every clip has a
/// side and a front view; in each the limbs span at least 40% of the canvas' height at every measurement, and
/// at some moment they are at least 0.12 as wide as they are high (limbs drawn on a vertical line are a few
/// pixels wide).
fn check_bodies(chromium: &str, page: &Path) {
    let html = std::fs::read_to_string(page).expect("page");
    let probe = page.with_file_name("viewer-probe.html");
    std::fs::write(&probe, html.replace("</body>", &format!("{PROBE}</body>"))).expect("probe");
    let shot = page.with_file_name("viewer.png");
    let shot_arg = format!("--screenshot={}", shot.display());
    let _ = headless(chromium, &probe, &[&shot_arg, "--window-size=1200,900"]);
    let png = std::fs::metadata(&shot).map_or(0, |m| m.len());
    // A blank 1200 × 900 page is about 6 kB; the viewer's figures make it several times that.
    assert!(
        png > 20_000,
        "the screenshot {} is blank ({png} bytes)",
        shot.display()
    );
    eprintln!("viewer screenshot: {}", shot.display());
    let output = headless(chromium, &probe, &["--dump-dom"]);
    let dom = String::from_utf8_lossy(&output.stdout);
    let figures = dom
        .split("data-figures=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap_or_else(|| {
            panic!(
                "the probe measured nothing; stderr: {}",
                String::from_utf8_lossy(&output.stderr)
            )
        });
    let mut views = std::collections::BTreeMap::<String, usize>::new();
    for f in figures.split(';') {
        let v: Vec<&str> = f.split(' ').collect();
        assert_eq!(v.len(), 4, "{figures}");
        let (h, ratio, canvas): (f64, f64, f64) = (
            v[1].parse().unwrap(),
            v[2].parse().unwrap(),
            v[3].parse().unwrap(),
        );
        assert!(
            h >= 0.4 * canvas,
            "a {} view's figure is {h} px high in a {canvas} px canvas ({figures})",
            v[0]
        );
        assert!(
            ratio >= 0.12,
            "a {} view's figure is never wider than {ratio} of its height: a line, not a body ({figures})",
            v[0]
        );
        *views.entry(v[0].to_owned()).or_default() += 1;
    }
    assert!(
        views.get("side") == views.get("front") && views.get("side").is_some_and(|&n| n >= 3),
        "every clip (the input and two translations) needs a side and a front view: {views:?}"
    );
}
