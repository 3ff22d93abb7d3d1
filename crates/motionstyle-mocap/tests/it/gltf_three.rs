//! The glTF body in a real viewer (issue 17 item 5): headless Chromium loads the GLB with three.js's GLTFLoader
//! (tests/three/render.html), poses it at the first frame of each animation and at the middle of the first, and
//! the test checks the pixels drawn: a figure as large as the joints' extent, centred where the joints are, with
//! every joint on it, and a body, not a line.
//!
//! Needs `chromium` on PATH and three.js (npm package `three`, pinned by tests/three/package-lock.json) under
//! `MOTIONSTYLE_THREE_DIR` (default: `motionstyle-three` in the temporary folder). When three.js is not there and
//! `npm` is, the test installs it there itself (`npm ci` from the lock file). Without Chromium or three.js it says
//! why and skips, unless `MOTIONSTYLE_REQUIRE_CHROMIUM` is set (no Chromium fails) or `MOTIONSTYLE_THREE_DIR` is
//! set (no three.js there fails), as CI sets them.

use std::path::{Path, PathBuf};
use std::process::Command;

use motionstyle_mocap::fk::ForwardKinematics;
use motionstyle_mocap::{Clip, gltf};

use crate::gltf_body::{bandai_styles, moves, named, synthetic_styles};

const WIDTH: usize = 480;
const HEIGHT: usize = 480;

/// The folder holding `node_modules/three`, installing it with `npm ci` when absent and npm is on PATH; `None`
/// (skipping) when it cannot be had, a failure instead when `MOTIONSTYLE_THREE_DIR` names the folder.
fn three() -> Option<PathBuf> {
    let required = std::env::var_os("MOTIONSTYLE_THREE_DIR");
    let dir = required
        .clone()
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("motionstyle-three"));
    let module = |d: &Path| d.join("node_modules/three/build/three.module.js");
    if !module(&dir).is_file() && Command::new("npm").arg("--version").output().is_ok() {
        let harness = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/three");
        let copied = std::fs::create_dir_all(&dir).is_ok()
            && ["package.json", "package-lock.json"]
                .iter()
                .all(|f| std::fs::copy(harness.join(f), dir.join(f)).is_ok());
        let installed = copied
            && Command::new("npm")
                .args(["ci", "--silent", "--no-audit", "--no-fund", "--prefix"])
                .arg(&dir)
                .status()
                .is_ok_and(|s| s.success());
        eprintln!(
            "installing three.js into {}: {}",
            dir.display(),
            if installed { "done" } else { "failed" }
        );
    }
    if module(&dir).is_file() {
        return Some(dir);
    }
    let problem = format!(
        "no three.js under {} (copy tests/three/package*.json there and run `npm ci --prefix DIR`, then set \
         MOTIONSTYLE_THREE_DIR=DIR)",
        dir.display()
    );
    assert!(
        required.is_none(),
        "MOTIONSTYLE_THREE_DIR is set but {problem}"
    );
    eprintln!("skipping the three.js render: {problem}");
    None
}

/// One pose to draw: an animation, a time, and the world positions (metres) of the joints the body covers.
struct Check {
    label: String,
    animation: usize,
    time: f64,
    joints: Vec<[f64; 3]>,
}

/// The points a box is drawn around, by our FK at `frame` of `clip` (metres): every joint linked rigidly to its
/// parent or to a child (Bandai's still `joint_Root`, joined to the body only through the travelling hips, is
/// not one), and every End Site with a length.
fn body_joints(clips: &[(&str, &Clip)], clip: &Clip, frame: usize, scale: f64) -> Vec<[f64; 3]> {
    let skeleton = clip.skeleton();
    let fk = ForwardKinematics::new(skeleton);
    let row = clip
        .motion()
        .slice(ndarray::s![frame..frame + 1, ..])
        .to_owned();
    let p = fk.positions(row.view()).expect("FK");
    let rigid: Vec<bool> = (0..skeleton.len()).map(|j| !moves(clips, j)).collect();
    let ends = (0..skeleton.len()).filter_map(|j| {
        let end = skeleton.joint(j).end_site?;
        (end != [0.0; 3]).then(|| fk.end_site_of(j)).flatten()
    });
    (0..skeleton.len())
        .filter(|&j| {
            let joint = skeleton.joint(j);
            (joint.parent.is_some() && rigid[j]) || skeleton.children(j).any(|c| rigid[c])
        })
        .chain(ends)
        .map(|j| [0, 1, 2].map(|a| p[[0, j, a]] * scale))
        .collect()
}

fn checks(clips: &[(&str, &Clip)]) -> Vec<Check> {
    let mut out: Vec<Check> = clips
        .iter()
        .enumerate()
        .map(|(i, (name, clip))| Check {
            label: format!("{name}, first frame"),
            animation: i,
            time: 0.0,
            joints: body_joints(clips, clip, 0, 0.01),
        })
        .collect();
    let (name, clip) = clips[0];
    let mid = clip.frames() / 2;
    out.push(Check {
        label: format!("{name}, frame {mid}"),
        animation: 0,
        time: mid as f64 * clip.frame_time(),
        joints: body_joints(clips, clip, mid, 0.01),
    });
    out
}

/// Writes the GLB and the page into `dir` (`body.glb`, `render.html`), renders it in Chromium and returns the
/// page's measurements; saves a screenshot as `dir/render.png`.
fn render(chromium: &str, three: &Path, dir: &Path, clips: &[(&str, &Clip)]) -> serde_json::Value {
    std::fs::create_dir_all(dir).expect("render folder");
    gltf::write_glb(
        &dir.join("body.glb"),
        clips,
        &gltf::WriteOptions::new().body(true),
    )
    .expect("write the GLB");
    let checks: Vec<serde_json::Value> = checks(clips)
        .into_iter()
        .map(|c| {
            serde_json::json!({
                "label": c.label, "animation": c.animation, "time": c.time, "joints": c.joints,
            })
        })
        .collect();
    let config = serde_json::json!({
        "glb": "body.glb", "width": WIDTH, "height": HEIGHT, "view": [1.0, 0.35, 1.4], "checks": checks,
    });
    let template = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/three/render.html"),
    )
    .expect("the page template");
    let three_url = format!("file://{}/node_modules/three", three.display());
    let page = dir.join("render.html");
    std::fs::write(
        &page,
        template
            .replace("THREE_URL", &three_url)
            .replace("CONFIG_JSON", &config.to_string()),
    )
    .expect("write the page");
    let run = |extra: &[&str]| {
        let gpu = [
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--allow-file-access-from-files",
            "--virtual-time-budget=20000",
        ];
        let flags = [&gpu[..], extra].concat();
        motionstyle_testdata::headless_chromium(chromium, &page, dir, &flags)
    };
    let shot = dir.join("render.png");
    let shot_arg = format!("--screenshot={}", shot.display());
    let width = format!("--window-size={},{}", 4 * (WIDTH + 24), HEIGHT + 40);
    let _ = run(&[&shot_arg, &width]);
    eprintln!("three.js render: {}", shot.display());
    let output = run(&["--dump-dom"]);
    let dom = String::from_utf8_lossy(&output.stdout);
    let result = dom
        .split("data-result=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap_or_else(|| {
            panic!(
                "the page reported nothing; stderr: {}",
                String::from_utf8_lossy(&output.stderr)
            )
        })
        .replace("&quot;", "\"")
        .replace("&amp;", "&");
    serde_json::from_str(&result).expect("the page's JSON")
}

/// The checks on one file's measurements, each bound near what was measured (see the report of issue 17).
fn assert_figures(what: &str, result: &serde_json::Value, animations: &[&str]) {
    assert!(result.get("error").is_none(), "{what}: {result}");
    assert_eq!(result["skinned_meshes"], 1, "{what}: {result}");
    assert_eq!(
        result["animations"],
        serde_json::json!(animations),
        "{what}"
    );
    let results = result["results"].as_array().expect("results");
    assert_eq!(results.len(), animations.len() + 1, "{what}: {result}");
    for r in results {
        let label = format!("{what}, {}", r["label"]);
        let v = |key: &str, k: usize| r[key][k].as_f64().expect("a number");
        let pixels = r["pixels"].as_f64().expect("pixels");
        let (x0, y0, x1, y1) = (v("bbox", 0), v("bbox", 1), v("bbox", 2), v("bbox", 3));
        let (jx0, jy0, jx1, jy1) = (
            v("joints_rect", 0),
            v("joints_rect", 1),
            v("joints_rect", 2),
            v("joints_rect", 3),
        );
        let (w, h) = (x1 - x0 + 1.0, y1 - y0 + 1.0);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let fill = pixels / (w * h);
        // How far the figure reaches beyond the joints' rectangle on each side (left, top, right, bottom).
        let beyond = [jx0 - x0, jy0 - y0, x1 - jx1, y1 - jy1];
        eprintln!(
            "{label}: {pixels} figure pixels covering {fill:.3} of their box {w}x{h} centred at ({cx}, {cy}); \
             beyond the joints by {:.1?} px",
            beyond
        );
        // Every joint a box is drawn around projects onto the figure.
        assert_eq!(
            r["misses"],
            serde_json::json!([]),
            "{label}: joints off the figure: {r}"
        );
        // As large as the joints' extent, and beyond it by no more than the boxes' thickness and, on Bandai, the
        // caps past the head, hands and toes (measured: up to 15 px on the walkers, 37 px on Bandai).
        for b in beyond {
            assert!(
                (-1.5..45.0).contains(&b),
                "{label}: {beyond:?} px beyond the joints: {r}"
            );
        }
        // The camera frames the joints: the figure fills much of the view's height, centred.
        assert!(
            h > 0.7 * HEIGHT as f64 && w > 0.18 * WIDTH as f64,
            "{label}: {w}x{h}"
        );
        assert!(
            (cx - WIDTH as f64 / 2.0).abs() < 0.05 * WIDTH as f64
                && (cy - HEIGHT as f64 / 2.0).abs() < 0.05 * HEIGHT as f64,
            "{label}: centred at ({cx}, {cy})"
        );
        // A body of boxes, not a line: a good part of its bounding box is covered (lines 2 px wide would cover
        // a few per cent).
        assert!(
            fill > 0.2,
            "{label}: the figure covers {fill:.3} of its box"
        );
    }
}

#[test]
fn three_js_draws_the_body_of_synthetic_and_bandai_walks() {
    let Some(chromium) = motionstyle_testdata::chromium("the three.js render") else {
        return;
    };
    let Some(three) = three() else { return };
    // One folder per run (several may run at once); after a pass only the screenshots stay, for a person to
    // look at, and a failure leaves the GLB and the page beside them.
    let root = std::env::temp_dir().join(format!("motionstyle-gltf-three-{}", std::process::id()));
    let styles = synthetic_styles();
    let clips = named(&styles);
    let result = render(chromium, &three, &root.join("synthetic"), &clips);
    assert_figures("synthetic", &result, &["neutral", "happy", "sad"]);
    let mut done = vec![root.join("synthetic")];
    if let Some(styles) = bandai_styles() {
        let clips = named(&styles);
        let result = render(chromium, &three, &root.join("bandai"), &clips);
        assert_figures("bandai", &result, &["normal", "masculine"]);
        done.push(root.join("bandai"));
    }
    for dir in done {
        for file in ["body.glb", "render.html"] {
            std::fs::remove_file(dir.join(file)).expect("clean up");
        }
    }
}
