//! Issue 14 (reliability: hostile input, no panic, no silent wrong answer), the command-line categories: each
//! row of [`CASES`] is a malformed or hostile invocation, named by its category, with the exit status and the
//! specific message (a substring naming the flag or file and what is wrong) it must get. Beside the table:
//! standard output closed early or on a full disk (category 1), `dtw --band u64::MAX` against no band (4), inputs
//! left intact by refused writes (5), and the error as the first line on stderr (7).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;

use motionstyle::mocap::dataset::write_synthetic;
use motionstyle::synth::SynthParams;

const BIG: &str = "18446744073709551615";

/// The scratch files every case may name.
struct Fixture {
    dir: PathBuf,
    data: PathBuf,
    model: PathBuf,
    take: PathBuf,
}

/// Writes a small synthetic data set (neutral, happy, sad), trains a model on it, and writes a few CSV matrices
/// and links, once per test run.
fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir =
            std::env::temp_dir().join(format!("motionstyle-it-hostile-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let data = dir.join("data");
        let takes = SynthParams::new()
            .styles(&["neutral", "happy", "sad"])
            .actors(2)
            .takes_per_style(2)
            .generate()
            .expect("synthetic takes");
        let files = write_synthetic(&data, &takes).expect("write the takes");
        let take = files
            .iter()
            .find(|f| f.to_string_lossy().contains("neutral"))
            .expect("a neutral take")
            .clone();
        let model = dir.join("model.json");
        let out = motionstyle(&[
            "train",
            "--data",
            &s(&data),
            "--neutral",
            "neutral",
            "--no-auto",
            "-o",
            &s(&model),
        ]);
        assert!(out.status.success(), "train: {}", stderr(&out));
        let t: String = (0..40)
            .map(|i| format!("{}\n", (i as f64 * 0.3).sin()))
            .collect();
        let smp: String = (0..30)
            .map(|i| format!("{}\n", (i as f64 * 0.4).sin()))
            .collect();
        std::fs::write(dir.join("t.csv"), t).expect("t.csv");
        std::fs::write(dir.join("s.csv"), smp).expect("s.csv");
        std::fs::write(dir.join("ragged.csv"), "1,2\n3\n").expect("ragged.csv");
        std::fs::write(dir.join("nan.csv"), "1\nNaN\n").expect("nan.csv");
        std::fs::write(dir.join("header.csv"), "a,b\n").expect("header.csv");
        std::fs::write(dir.join("latin1.csv"), b"1\n\xe9\n").expect("latin1.csv");
        std::fs::hard_link(&take, dir.join("take_link.bvh")).expect("hard link to a take");
        std::fs::hard_link(dir.join("s.csv"), dir.join("s_link.csv")).expect("hard link to s.csv");
        std::fs::write(dir.join("file"), "not a folder").expect("file");
        // A body standing still: every frame is the take's first.
        let text = std::fs::read_to_string(&take).expect("take");
        let (head, motion) = text.split_once("Frame Time:").expect("a Frame Time line");
        let mut lines = motion.lines();
        let frame_time = lines.next().expect("the frame time");
        let first = lines.next().expect("a first frame");
        let frames = lines.count() + 1;
        let still = format!(
            "{head}Frame Time:{frame_time}\n{}",
            format!("{first}\n").repeat(frames)
        );
        std::fs::write(dir.join("still.bvh"), still).expect("still.bvh");
        let user = dir.join("user");
        std::fs::create_dir_all(&user).expect("user folder");
        std::fs::write(user.join("model.json"), "mine").expect("user's model.json");
        Fixture {
            dir,
            data,
            model,
            take,
        }
    })
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn motionstyle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motionstyle"))
        .args(args)
        .output()
        .expect("run motionstyle")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// One hostile invocation: `{dir}`, `{data}`, `{model}` and `{take}` in `args` stand for the fixture's paths.
struct Case {
    category: &'static str,
    args: &'static [&'static str],
    code: i32,
    /// Substrings the first line of stderr must hold.
    message: &'static [&'static str],
}

const fn case(
    category: &'static str,
    args: &'static [&'static str],
    code: i32,
    message: &'static [&'static str],
) -> Case {
    Case {
        category,
        args,
        code,
        message,
    }
}

const HUGE: &str = "4 huge integer flag";
const OVERWRITE: &str = "5 output path = an input";
const MESSAGE: &str = "7 messages";
const CSV: &str = "malformed CSV";
const STILL: &str = "constant channels (no gait cycle)";

const CASES: &[Case] = &[
    case(
        HUGE,
        &[
            "convert",
            "{take}",
            "{dir}/p.bvh",
            "--precision",
            "4294967296",
        ],
        2,
        &["invalid value '4294967296' for '--precision <N>'", "0..=20"],
    ),
    case(
        HUGE,
        &[
            "warp",
            "--method",
            "dtw",
            "--target",
            "{dir}/t.csv",
            "--sample",
            "{dir}/s.csv",
            "--repeat",
            BIG,
        ],
        2,
        &["for '--repeat <N>'", "1..=1000000"],
    ),
    case(
        HUGE,
        &[
            "warp",
            "--method",
            "cow",
            "--target",
            "{dir}/t.csv",
            "--sample",
            "{dir}/s.csv",
            "--slack",
            BIG,
        ],
        1,
        &["--slack 18446744073709551615: must be smaller than the target's 40 frames"],
    ),
    case(
        HUGE,
        &[
            "warp",
            "--method",
            "cow",
            "--target",
            "{dir}/t.csv",
            "--sample",
            "{dir}/s.csv",
            "--segment",
            "5",
            "--slack",
            BIG,
        ],
        1,
        &["--slack 18446744073709551615: must be smaller than the target's 40 frames"],
    ),
    case(
        HUGE,
        &[
            "sf-model",
            "--data",
            "{data}",
            "--neutral",
            "neutral",
            "--styles",
            "happy",
            "--max-rbf",
            BIG,
        ],
        2,
        &["for '--max-rbf <M>'", "1..=1000"],
    ),
    case(
        HUGE,
        &[
            "warp",
            "--method",
            "cow",
            "--target",
            "{dir}/t.csv",
            "--sample",
            "{dir}/s.csv",
            "--power",
            "2147483648",
        ],
        2,
        &["invalid value '2147483648' for '--power <POWER>'"],
    ),
    case(
        OVERWRITE,
        &[
            "translate",
            "--model",
            "{model}",
            "--style",
            "happy",
            "{take}",
            "-o",
            "{dir}/take_link.bvh",
        ],
        1,
        &["take_link.bvh: refusing to write over the input file IN ("],
    ),
    case(
        OVERWRITE,
        &[
            "translate",
            "--model",
            "{model}",
            "--style",
            "happy",
            "{take}",
            "-o",
            "{model}",
        ],
        1,
        &["model.json: refusing to write over the input file --model ("],
    ),
    case(
        OVERWRITE,
        &["convert", "{take}", "{dir}/take_link.bvh"],
        1,
        &["take_link.bvh: refusing to write over the input file IN ("],
    ),
    case(
        OVERWRITE,
        &[
            "warp",
            "--method",
            "dtw",
            "--target",
            "{dir}/t.csv",
            "--sample",
            "{dir}/s.csv",
            "-o",
            "{dir}/t.csv",
        ],
        1,
        &["t.csv: refusing to write over the input file --target ("],
    ),
    case(
        OVERWRITE,
        &[
            "warp",
            "--method",
            "cow",
            "--target",
            "{dir}/t.csv",
            "--sample",
            "{dir}/s.csv",
            "-o",
            "{dir}/s_link.csv",
        ],
        1,
        &["s_link.csv: refusing to write over the input file --sample ("],
    ),
    case(
        OVERWRITE,
        &["train", "--data", "{data}", "-o", "{data}/labels.csv"],
        1,
        &["labels.csv: refusing to write over the input file of --data ("],
    ),
    case(
        OVERWRITE,
        &["demo", "--out", "{dir}/user"],
        1,
        &[
            "--out ",
            "user: the folder is not empty (it holds model.json)",
            "--force",
        ],
    ),
    case(
        MESSAGE,
        &[
            "sf-model",
            "--data",
            "{data}",
            "--neutral",
            "nosuch",
            "--styles",
            "happy",
        ],
        1,
        &[
            "motionstyle: --neutral: unknown style `nosuch`; the selected takes have happy, neutral, sad",
        ],
    ),
    case(
        MESSAGE,
        &[
            "sf-model",
            "--data",
            "{data}",
            "--neutral",
            "neutral",
            "--styles",
            "happy,nosuch",
        ],
        1,
        &["motionstyle: --styles: unknown style `nosuch`"],
    ),
    case(
        MESSAGE,
        &[
            "sf-model",
            "--data",
            "{data}",
            "--neutral",
            "neutral",
            "--styles",
            "happy",
            "--max-rbf",
            "0",
        ],
        2,
        &["error: invalid value '0' for '--max-rbf <M>': 0 is not in 1..=1000"],
    ),
    case(
        MESSAGE,
        &[
            "train",
            "--data",
            "{data}",
            "-o",
            "{dir}/m.json",
            "--neutral",
            "nosuch",
        ],
        1,
        &["motionstyle: --neutral: unknown style `nosuch`"],
    ),
    case(
        MESSAGE,
        &[
            "train",
            "--data",
            "{data}",
            "-o",
            "{dir}/m.json",
            "--styles",
            "happy",
        ],
        1,
        &["motionstyle: training needs at least two styles"],
    ),
    case(
        MESSAGE,
        &[
            "train",
            "--data",
            "{data}",
            "-o",
            "{dir}/m.json",
            "--neutral",
            "neutral",
            "--translate-goal",
            "-1",
        ],
        1,
        &["motionstyle: --translate-goal: must be zero or positive, got -1"],
    ),
    case(
        MESSAGE,
        &[
            "evaluate",
            "--data",
            "{data}",
            "-o",
            "{dir}/ev",
            "--pairs",
            "happy:nosuch",
        ],
        1,
        &["motionstyle: --pairs: unknown style `nosuch`"],
    ),
    case(
        MESSAGE,
        &[
            "evaluate",
            "--data",
            "{data}",
            "-o",
            "{dir}/ev",
            "--pairs",
            "happy:sad",
            "--classes",
            "happy",
        ],
        1,
        &["motionstyle: --classes happy: N-way classification needs at least two classes"],
    ),
    case(
        MESSAGE,
        &[
            "translate",
            "--model",
            "{model}",
            "--style",
            "happy",
            "--intensity",
            "-1",
            "{take}",
            "-o",
            "{dir}/x.bvh",
        ],
        1,
        &["motionstyle: --intensity -1: must be a finite number ≥ 0"],
    ),
    case(
        MESSAGE,
        &[
            "warp",
            "--method",
            "cow",
            "--target",
            "{dir}/t.csv",
            "--sample",
            "{dir}/s.csv",
            "--power",
            "-1",
        ],
        1,
        &["parameter `power` = -1 is invalid"],
    ),
    case(
        MESSAGE,
        &["pca", "--data", "{data}", "--plot", "{dir}/file/plots"],
        1,
        &["motionstyle: --plot ", "file/plots: Not a directory"],
    ),
    case(
        STILL,
        &["classify", "--model", "{model}", "{dir}/still.bvh"],
        0,
        &[
            "motionstyle: warning: ",
            "still.bvh: no complete gait cycle; the whole clip was classified as one sequence",
        ],
    ),
    case(
        CSV,
        &[
            "warp",
            "--method",
            "dtw",
            "--target",
            "{dir}/ragged.csv",
            "--sample",
            "{dir}/s.csv",
        ],
        1,
        &["ragged.csv:2: expected 2 fields, as the lines above have, found 1"],
    ),
    case(
        CSV,
        &[
            "warp",
            "--method",
            "dtw",
            "--target",
            "{dir}/nan.csv",
            "--sample",
            "{dir}/s.csv",
        ],
        1,
        &["nan.csv:2: field 1 (`NaN`) is not a finite number"],
    ),
    case(
        CSV,
        &[
            "rbf-fit",
            "--inputs",
            "{dir}/header.csv",
            "--targets",
            "{dir}/s.csv",
            "--spread",
            "1",
        ],
        1,
        &["header.csv: a header but no numeric rows"],
    ),
    case(
        CSV,
        &[
            "warp",
            "--method",
            "dtw",
            "--target",
            "{dir}/latin1.csv",
            "--sample",
            "{dir}/s.csv",
        ],
        1,
        &["latin1.csv: not UTF-8 text (invalid byte at offset 2)"],
    ),
    // Issue 14 leftover: `evaluate --train-takes` is bounded by the takes the folds leave (4 per style here, one
    // held out per fold), before any motion file is read; 0 and what is not a number are refused by name.
    case(
        HUGE,
        &[
            "evaluate",
            "--data",
            "{data}",
            "--pairs",
            "happy:sad",
            "--train-takes",
            "2,4",
            "-o",
            "{dir}/ev",
        ],
        1,
        &[
            "motionstyle: --train-takes: 4 training takes per style: more than the 3 the folds leave of `happy` \
           (4 takes, one held out per fold)",
        ],
    ),
    case(
        HUGE,
        &[
            "evaluate",
            "--data",
            "{data}",
            "--pairs",
            "happy:sad",
            "--neutral",
            "neutral",
            "--train-takes",
            BIG,
            "-o",
            "{dir}/ev",
        ],
        1,
        &[
            "--train-takes: 18446744073709551615 training takes per style: more than the 3 the folds leave of",
        ],
    ),
    case(
        HUGE,
        &[
            "evaluate",
            "--data",
            "{data}",
            "--pairs",
            "happy:sad",
            "--train-takes",
            "1,0",
            "-o",
            "{dir}/ev",
        ],
        1,
        &["motionstyle: --train-takes: `0` is not a whole number ≥ 1"],
    ),
    case(
        HUGE,
        &[
            "evaluate",
            "--data",
            "{data}",
            "--pairs",
            "happy:sad",
            "--train-takes",
            "99999999999999999999999",
            "-o",
            "{dir}/ev",
        ],
        1,
        &["motionstyle: --train-takes: `99999999999999999999999` is not a whole number ≥ 1"],
    ),
];

fn expand(arg: &str, f: &Fixture) -> String {
    arg.replace("{dir}", &s(&f.dir))
        .replace("{data}", &s(&f.data))
        .replace("{model}", &s(&f.model))
        .replace("{take}", &s(&f.take))
}

#[test]
fn hostile_invocations_get_their_status_and_a_message_naming_what_is_wrong() {
    let f = fixture();
    let mut failures = Vec::new();
    for c in CASES {
        let args: Vec<String> = c.args.iter().map(|a| expand(a, f)).collect();
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = motionstyle(&refs);
        let err = stderr(&out);
        let first = err.lines().next().unwrap_or("");
        let code = out.status.code();
        if code != Some(c.code) || !c.message.iter().all(|m| first.contains(m)) {
            failures.push(format!(
                "[{}] motionstyle {}\n  expected status {} and {:?} in the first stderr line\n  got {code:?}: {err}",
                c.category,
                c.args.join(" "),
                c.code,
                c.message
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Category 5: a refused write leaves the input as it was (the hard link's target, the user's own file).
#[test]
fn refused_writes_leave_the_inputs_intact() {
    let f = fixture();
    let take = std::fs::read(&f.take).expect("take");
    let out = motionstyle(&[
        "translate",
        "--model",
        &s(&f.model),
        "--style",
        "happy",
        &s(&f.take),
        "-o",
        &s(&f.dir.join("take_link.bvh")),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(std::fs::read(&f.take).expect("take"), take);
    let out = motionstyle(&["demo", "--out", &s(&f.dir.join("user"))]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(
        std::fs::read_to_string(f.dir.join("user/model.json")).expect("model.json"),
        "mine"
    );
    assert!(!f.dir.join("user/labels.csv").exists());
}

/// Category 5: the demo writes a new folder, writes it again (its own, marked), and writes into a user's
/// folder only with `--force`.
#[test]
fn demo_writes_its_own_folder_again_and_a_users_only_with_force() {
    let f = fixture();
    let dir = f.dir.join("demo");
    for _ in 0..2 {
        let out = motionstyle(&["demo", "--out", &s(&dir)]);
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(dir.join(".motionstyle-demo").is_file());
    }
    let user = f.dir.join("user-forced");
    std::fs::create_dir_all(&user).expect("folder");
    std::fs::write(user.join("notes.txt"), "mine").expect("notes");
    let out = motionstyle(&["demo", "--out", &s(&user), "--force"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(user.join("model.json").is_file());
    assert_eq!(
        std::fs::read_to_string(user.join("notes.txt")).expect("notes"),
        "mine"
    );
}

/// Category 4: `dtw --band u64::MAX` is no band (it used to wrap in release and overflow in debug builds), so
/// its distance is the full grid's, and so is that of a band just wide enough to hold every cell.
#[test]
fn a_band_longer_than_the_sequences_is_no_band() {
    let f = fixture();
    let distance = |extra: &[&str]| {
        let mut args = vec![
            "warp".to_owned(),
            "--method".into(),
            "dtw".into(),
            "--target".into(),
            s(&f.dir.join("t.csv")),
            "--sample".into(),
            s(&f.dir.join("s.csv")),
            "--json".into(),
            "--no-path".into(),
        ];
        args.extend(extra.iter().map(|a| a.to_string()));
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = motionstyle(&refs);
        assert!(out.status.success(), "{extra:?}: {}", stderr(&out));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        (
            v["distance"].as_f64().expect("distance"),
            v["cells"].clone(),
        )
    };
    let full = distance(&[]);
    assert_eq!(full.1, serde_json::json!(40 * 30));
    assert_eq!(distance(&["--band", BIG]), full);
    assert_eq!(distance(&["--band", "39"]), full);
    // A narrower band is a real constraint: fewer cells.
    assert!(distance(&["--band", "12"]).1.as_u64().expect("cells") < 1200);
}

/// Category 1: a reader that closes the pipe early ends the program quietly with status 0. The output is larger
/// than a pipe's buffer, so the program does meet the closed pipe (it used to panic, status 101).
#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    let f = fixture();
    let predict = f.dir.join("predict.csv");
    let rows: String = (0..20_000)
        .map(|i| format!("{}\n", i as f64 * 1e-3))
        .collect();
    std::fs::write(&predict, rows).expect("predict.csv");
    for json in [true, false] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_motionstyle"));
        cmd.args(["rbf-fit", "--spread", "1", "--inputs"])
            .arg(f.dir.join("t.csv"))
            .arg("--targets")
            .arg(f.dir.join("t.csv"))
            .arg("--predict")
            .arg(&predict);
        if json {
            cmd.arg("--json");
        }
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn");
        let mut head = [0u8; 16];
        std::io::Read::read_exact(child.stdout.as_mut().expect("stdout"), &mut head).expect("read");
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("wait");
        assert_eq!(out.status.code(), Some(0), "json {json}: {}", stderr(&out));
        assert_eq!(stderr(&out), "", "json {json}: a closed pipe says nothing");
    }
}

/// Category 1: output on a full disk is one error line and status 1, for data and for `--help`.
#[test]
fn a_full_disk_is_one_error_and_status_1() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        println!("skipped: no /dev/full on this system");
        return;
    };
    let f = fixture();
    for args in [
        vec!["inspect".to_owned(), "--json".into(), s(&f.take)],
        vec!["cycles".to_owned(), s(&f.take)],
        vec!["--help".to_owned()],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_motionstyle"))
            .args(&args)
            .stdout(Stdio::from(full.try_clone().expect("dup /dev/full")))
            .output()
            .expect("run");
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert_eq!(
            stderr(&out),
            "motionstyle: writing to standard output: No space left on device (os error 28)\n",
            "{args:?}"
        );
    }
}

/// `classify` reads and classifies its files in parallel but reports them in the order given, each verdict the
/// one of the file alone; with bad files among them, the error names the first bad one in that order.
#[test]
fn classify_reports_files_in_their_order_and_the_first_bad_one() {
    let f = fixture();
    let model = s(&f.model);
    let mut takes: Vec<String> = std::fs::read_dir(&f.data)
        .expect("the data folder")
        .filter_map(|e| e.ok().map(|e| s(&e.path())))
        .filter(|p| p.ends_with(".bvh"))
        .collect();
    takes.sort();
    takes.reverse();
    assert!(takes.len() >= 6, "{takes:?}");
    let json = |args: &[&str]| -> serde_json::Value {
        let out = motionstyle(args);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        serde_json::from_slice(&out.stdout).expect("JSON")
    };
    let mut args = vec!["classify", "--model", model.as_str(), "--json"];
    args.extend(takes.iter().map(String::as_str));
    let all = json(&args);
    let rows = all.as_array().expect("an array");
    assert_eq!(rows.len(), takes.len());
    for (row, take) in rows.iter().zip(&takes) {
        assert_eq!(row["file"].as_str(), Some(take.as_str()));
        let alone = json(&["classify", "--model", &model, "--json", take]);
        assert_eq!(*row, alone[0], "{take}");
    }
    let (bad1, bad2) = (f.dir.join("t.csv"), f.dir.join("nan.csv"));
    let (bad1, bad2) = (s(&bad1), s(&bad2));
    let mut args = vec!["classify", "--model", model.as_str()];
    args.extend([
        takes[0].as_str(),
        bad1.as_str(),
        takes[1].as_str(),
        bad2.as_str(),
    ]);
    let out = motionstyle(&args);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("t.csv") && !err.contains("nan.csv"), "{err}");
}

/// Category 7: `classify` and `translate` take the `--asf` their message on an `.amc` asks for. The CMU take's
/// skeleton is not the synthetic model's: it is retargeted onto it (both map to the canonical humanoid), so the
/// verdict and the translation (on the CMU skeleton, 31 joints) show the AMC was read.
#[test]
fn classify_and_translate_read_amc_with_its_asf() {
    let Some(cmu) = motionstyle_testdata::cmu() else {
        return;
    };
    let f = fixture();
    let (asf, amc) = (s(&cmu.join("12.asf")), s(&cmu.join("02_01.amc")));
    let model = s(&f.model);
    let out = motionstyle(&["classify", "--model", &model, &amc]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("needs its ASF skeleton (--asf)"),
        "{}",
        stderr(&out)
    );
    let out = motionstyle(&["classify", "--model", &model, "--asf", &asf, &amc, "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let x = f.dir.join("amc.bvh");
    let args = [
        "translate",
        "--model",
        &model,
        "--style",
        "happy",
        "--asf",
        &asf,
        &amc,
        "-o",
        &s(&x),
    ];
    let out = motionstyle(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("02_01.amc: on another skeleton: retargeted through"),
        "{}",
        stderr(&out)
    );
    let translated = motionstyle::mocap::bvh::read_file(&x).expect("the translation");
    assert_eq!(
        translated.skeleton().len(),
        31,
        "the CMU skeleton, End Sites aside"
    );
}

/// `retarget`: a Bandai walk onto the CMU skeleton (the AMC converted to BVH), what `--json` says was mapped,
/// a skeleton that does not map, and an output that is an input.
#[test]
fn retarget_moves_a_take_onto_another_skeleton() {
    let (Some(bandai), Some(cmu)) = (motionstyle_testdata::bandai(), motionstyle_testdata::cmu())
    else {
        return;
    };
    let f = fixture();
    let take = s(&bandai.join("dataset-2/dataset-2_walk_normal_003.bvh"));
    let (asf, amc) = (s(&cmu.join("12.asf")), s(&cmu.join("02_01.amc")));
    let cmu_bvh = s(&f.dir.join("cmu.bvh"));
    let out = motionstyle(&["convert", "--asf", &asf, &amc, &cmu_bvh]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let on_cmu = f.dir.join("on_cmu.bvh");
    let out = motionstyle(&[
        "retarget",
        &take,
        "--to",
        &cmu_bvh,
        "-o",
        &s(&on_cmu),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(report["frames"], 280);
    let mapped = report["mapped"].as_array().expect("mapped");
    assert!(
        mapped
            .iter()
            .any(|m| m["joint"] == "hips" && m["from"] == "Hips" && m["to"] == "root")
    );
    // Leg lengths: CMU 78.612 cm over Bandai 80.067 cm (measured by the retarget tests).
    let scale = report["scale"].as_f64().expect("scale");
    assert!((scale - 78.612 / 80.067).abs() < 1e-3, "{scale}");
    let written = motionstyle::mocap::bvh::read_file(&on_cmu).expect("the retargeted take");
    assert_eq!(written.skeleton().joint(0).name, "root");
    assert_eq!(written.frames(), 280);
    // A skeleton without recognisable hips is named, with what it lacks.
    let odd = f.dir.join("odd.bvh");
    std::fs::write(
        &odd,
        std::fs::read_to_string(&cmu_bvh)
            .expect("cmu")
            .replacen("ROOT root", "ROOT bone0", 1),
    )
    .expect("write");
    let out = motionstyle(&[
        "retarget",
        &s(&odd),
        "--to",
        &cmu_bvh,
        "-o",
        &s(&f.dir.join("y.bvh")),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out)
            .contains("odd.bvh: skeleton with root `bone0` (31 joints): no joint found for hips"),
        "{}",
        stderr(&out)
    );
    // The output may not be an input.
    let out = motionstyle(&["retarget", &take, "--to", &cmu_bvh, "-o", &cmu_bvh]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("refusing to write over the input file --to"),
        "{}",
        stderr(&out)
    );
}
