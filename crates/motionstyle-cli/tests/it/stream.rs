//! Issue 17 item 2: `motionstyle stream` feeds a take frame by frame through a live style stream and writes what
//! comes out, on the demo's model (synthetic walkers).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn motionstyle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motionstyle"))
        .args(args)
        .output()
        .expect("run motionstyle")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The demo's folder (model.json and its takes), written once per test run.
fn demo() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir =
            std::env::temp_dir().join(format!("motionstyle-it-stream-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let out = motionstyle(&["demo", "--out", dir.to_str().unwrap()]);
        assert!(out.status.success(), "demo: {}", text(&out.stderr));
        dir
    })
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_streamed_take_keeps_every_frame_its_skeleton_and_its_frame_time() {
    let dir = demo();
    let (model, take) = (dir.join("model.json"), dir.join("neutral_actor1_003.bvh"));
    let out_path = dir.join("streamed.bvh");
    let args = ["stream", "--model", s(&model), "--style", "happy", s(&take)];
    let out = motionstyle(&[&args[..], &["-o", s(&out_path), "--json"]].concat());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let input = motionstyle::mocap::bvh::read_file(&take).unwrap();
    let streamed = motionstyle::mocap::bvh::read_file(&out_path).expect("the output is BVH");
    assert_eq!(report["frames_in"], input.frames());
    assert_eq!(report["frames_out"], report["frames_in"]);
    assert_eq!(streamed.frames(), input.frames());
    assert_eq!(streamed.skeleton(), input.skeleton());
    assert_eq!(streamed.frame_time(), input.frame_time());
    // Frames come out while the take goes in: the delay is at most a cycle (211 frames; cycles of 33-34 frames,
    // 33 measured), and longer when frames wait for their cycle to close (43).
    let latency = report["latency_frames"].as_u64().unwrap() as usize;
    assert!((1..=34).contains(&latency), "{report}");
    let closed = motionstyle(
        &[
            &args[..],
            &["-o", s(&out_path), "--json", "--latency", "cycle-closed"],
        ]
        .concat(),
    );
    assert_eq!(closed.status.code(), Some(0), "{}", text(&closed.stderr));
    let closed: serde_json::Value = serde_json::from_slice(&closed.stdout).expect("JSON");
    let later = closed["latency_frames"].as_u64().unwrap() as usize;
    assert!(
        (latency + 5..input.frames() / 2).contains(&later),
        "{closed} {report}"
    );
    let (mean, max) = (
        report["per_frame_us"]["mean"].as_f64().unwrap(),
        report["per_frame_us"]["max"].as_f64().unwrap(),
    );
    assert!(mean > 0.0 && max >= mean, "{report}");
    let keys: Vec<&String> = report.as_object().unwrap().keys().collect();
    assert_eq!(
        keys,
        ["frames_in", "frames_out", "latency_frames", "per_frame_us"]
    );
    // The style shows: the stream's output differs from its input.
    assert_ne!(streamed.motion(), input.motion());
    // As `translate`, an output that is not an input is replaced (here by the same frames: deterministic).
    let again = motionstyle(&[&args[..], &["-o", s(&out_path)]].concat());
    assert_eq!(again.status.code(), Some(0), "{}", text(&again.stderr));
    let replaced = motionstyle::mocap::bvh::read_file(&out_path).unwrap();
    assert_eq!(replaced.motion(), streamed.motion());
}

#[test]
fn an_unknown_style_an_output_over_an_input_and_another_skeleton_are_refused() {
    let dir = demo();
    let (model, take) = (dir.join("model.json"), dir.join("neutral_actor1_003.bvh"));
    let never = dir.join("never.bvh");
    // `stream --model M --style STYLE TAKE -o OUT`, which must fail: its message.
    let refused = |style: &str, take: &Path, out: &Path| {
        let args = [
            "stream",
            "--model",
            s(&model),
            "--style",
            style,
            s(take),
            "-o",
            s(out),
        ];
        let run = motionstyle(&args);
        assert_eq!(run.status.code(), Some(1));
        text(&run.stderr)
    };
    assert_eq!(
        refused("nope", &take, &never),
        format!(
            "motionstyle: {}: unknown style `nope`; the model knows [\"happy\", \"old\", \"sad\", \"young\"]\n",
            take.display()
        )
    );
    assert!(!never.exists());
    let before = std::fs::read(&take).unwrap();
    assert_eq!(
        refused("happy", &take, &take),
        format!(
            "motionstyle: {0}: refusing to write over the input file IN ({0})\n",
            take.display()
        )
    );
    assert_eq!(std::fs::read(&take).unwrap(), before, "the input is intact");
    // Another skeleton (a hand dropped) is refused, naming the take: a stream takes the model's layout.
    let other = dir.join("no_hand.bvh");
    let out = motionstyle(&["convert", s(&take), s(&other), "--drop-joints", "LeftHand"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(
        refused("happy", &other, &never),
        format!(
            "motionstyle: {}: the take to stream: its skeleton differs from the model's (joints, parents or \
             channels)\n",
            other.display()
        )
    );
    assert!(!never.exists());
    assert_eq!(
        refused("happy", &take, &model),
        format!(
            "motionstyle: {0}: refusing to write over the input file --model ({0})\n",
            model.display()
        )
    );
}
