//! Every entry point on a small model trained from synthetic walkers: results equal the Rust API's, and each
//! bad argument gives its status code and message, never a crash.

use std::ffi::{CStr, CString, c_char};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use motionstyle_ffi::*;
use motionstyle_mocap::{Clip, bvh};
use motionstyle_pipeline::{LabelledClip, StyleModel, StyleModelParams, translate_style};
use motionstyle_synth::SynthParams;

/// A scratch folder with `model.json` (neutral and happy, from 2 actors × 3 takes) and `neutral.bvh`, made once
/// per test run.
pub(crate) struct Fixture {
    pub(crate) dir: PathBuf,
    pub(crate) model: StyleModel,
    pub(crate) walk: Clip,
}

pub(crate) fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("motionstyle-ffi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let takes: Vec<LabelledClip> = SynthParams::new()
            .actors(2)
            .takes_per_style(3)
            .styles(&["neutral", "happy"])
            .generate()
            .unwrap()
            .into_iter()
            .map(LabelledClip::from)
            .collect();
        let params = StyleModelParams::new().neutral(Some("neutral".into()));
        let model = params.fit(&takes).unwrap();
        model.save(&dir.join("model.json")).unwrap();
        let walk = takes
            .iter()
            .find(|t| t.style == "neutral")
            .unwrap()
            .clip
            .clone();
        bvh::write_file(&dir.join("neutral.bvh"), &walk, &bvh::WriteOptions::new()).unwrap();
        Fixture { dir, model, walk }
    })
}

pub(crate) fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

pub(crate) fn path(p: &Path) -> CString {
    c(p.to_str().unwrap())
}

pub(crate) fn last_error() -> String {
    // SAFETY: ms_last_error never returns NULL; the text is copied before the next call.
    unsafe { CStr::from_ptr(ms_last_error()) }
        .to_str()
        .unwrap()
        .to_owned()
}

/// Bytes that are not UTF-8, NUL-terminated.
const NOT_UTF8: &[u8] = b"caf\xe9\0";

fn not_utf8() -> *const c_char {
    NOT_UTF8.as_ptr().cast()
}

#[test]
fn a_loaded_model_and_clip_report_what_the_rust_api_does() {
    let f = fixture();
    // SAFETY: valid NUL-terminated paths; each object is freed once, after its last use.
    unsafe {
        let model = ms_model_load(path(&f.dir.join("model.json")).as_ptr());
        assert!(!model.is_null(), "{}", last_error());
        assert_eq!(ms_model_channels(model), f.model.skeleton().num_channels());
        let clip = ms_clip_load(path(&f.dir.join("neutral.bvh")).as_ptr());
        assert!(!clip.is_null(), "{}", last_error());
        let (frames, channels) = (ms_clip_frames(clip), ms_clip_channels(clip));
        assert_eq!(
            (frames, channels),
            (f.walk.frames(), f.walk.skeleton().num_channels())
        );
        for i in [0, frames / 2, frames - 1] {
            let row = std::slice::from_raw_parts(ms_clip_frame(clip, i), channels);
            let want: Vec<f64> = f.walk.motion().row(i).to_vec();
            assert_eq!(row, want.as_slice(), "frame {i}");
        }
        assert!(ms_clip_frame(clip, frames).is_null());
        assert_eq!(
            last_error(),
            format!("frame index {frames} is out of range: the clip has {frames} frames")
        );
        ms_clip_free(clip);
        ms_model_free(model);
    }
}

#[test]
fn translate_bvh_writes_what_translate_style_gives() {
    let f = fixture();
    let out = f.dir.join("happy.bvh");
    // SAFETY: valid arguments; the model is freed once, after its last use.
    unsafe {
        let model = ms_model_load(path(&f.dir.join("model.json")).as_ptr());
        assert!(!model.is_null(), "{}", last_error());
        let status = ms_translate_bvh(
            model,
            path(&f.dir.join("neutral.bvh")).as_ptr(),
            c("happy").as_ptr(),
            1.0,
            path(&out).as_ptr(),
        );
        assert_eq!(status, MS_OK, "{}", last_error());
        ms_model_free(model);
    }
    let want = translate_style(&f.model, &f.walk, "happy", 1.0).unwrap();
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        bvh::to_string(&want, &bvh::WriteOptions::new())
    );
}

#[test]
fn bad_arguments_give_their_code_and_message() {
    let f = fixture();
    let model_path = path(&f.dir.join("model.json"));
    let input = path(&f.dir.join("neutral.bvh"));
    let out = path(&f.dir.join("out.bvh"));
    let missing = path(&f.dir.join("missing.bvh"));
    let null = std::ptr::null::<c_char>();
    // A BVH with another skeleton, a damaged model, a text that is no BVH.
    let other = f.dir.join("other.bvh");
    std::fs::write(
        &other,
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation \
         Xrotation Yrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n\
         0 0 0 0 0 0\n",
    )
    .unwrap();
    let damaged = f.dir.join("damaged.json");
    std::fs::write(
        &damaged,
        "{\"format\": \"motionstyle-model\", \"version\": ",
    )
    .unwrap();
    let garbage = f.dir.join("garbage.bvh");
    std::fs::write(&garbage, "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n").unwrap();
    // SAFETY: every pointer is NULL, a valid NUL-terminated string or a live model; freed once at the end.
    unsafe {
        let model = ms_model_load(model_path.as_ptr());
        assert!(!model.is_null(), "{}", last_error());
        let translate =
            |m: *const MsModel, i: *const c_char, s: *const c_char, w: f64, o: *const c_char| {
                let code = ms_translate_bvh(m, i, s, w, o);
                (code, last_error())
            };
        let name = |p: &Path| p.display().to_string();
        let cases: Vec<(&str, (i32, String), i32, String)> = vec![
            (
                "NULL model",
                translate(
                    std::ptr::null(),
                    input.as_ptr(),
                    c("happy").as_ptr(),
                    1.0,
                    out.as_ptr(),
                ),
                MS_ERR_NULL,
                "`model` is NULL".into(),
            ),
            (
                "NULL input",
                translate(model, null, c("happy").as_ptr(), 1.0, out.as_ptr()),
                MS_ERR_NULL,
                "`in_path` is NULL".into(),
            ),
            (
                "NULL style",
                translate(model, input.as_ptr(), null, 1.0, out.as_ptr()),
                MS_ERR_NULL,
                "`style` is NULL".into(),
            ),
            (
                "NULL output",
                translate(model, input.as_ptr(), c("happy").as_ptr(), 1.0, null),
                MS_ERR_NULL,
                "`out_path` is NULL".into(),
            ),
            (
                "style not UTF-8",
                translate(model, input.as_ptr(), not_utf8(), 1.0, out.as_ptr()),
                MS_ERR_UTF8,
                "`style` is not UTF-8 (invalid byte at offset 3)".into(),
            ),
            (
                "unknown style",
                translate(model, input.as_ptr(), c("sad").as_ptr(), 1.0, out.as_ptr()),
                MS_ERR_UNKNOWN_STYLE,
                format!(
                    "{}: unknown style `sad`; the model knows [\"happy\"]",
                    name(&f.dir.join("neutral.bvh"))
                ),
            ),
            (
                "NaN intensity",
                translate(
                    model,
                    input.as_ptr(),
                    c("happy").as_ptr(),
                    f64::NAN,
                    out.as_ptr(),
                ),
                MS_ERR_ARGUMENT,
                "intensity NaN: must be a finite number >= 0".into(),
            ),
            (
                "negative intensity",
                translate(
                    model,
                    input.as_ptr(),
                    c("happy").as_ptr(),
                    -1.0,
                    out.as_ptr(),
                ),
                MS_ERR_ARGUMENT,
                "intensity -1: must be a finite number >= 0".into(),
            ),
            (
                "output is the input",
                translate(
                    model,
                    input.as_ptr(),
                    c("happy").as_ptr(),
                    1.0,
                    input.as_ptr(),
                ),
                MS_ERR_ARGUMENT,
                format!(
                    "{0}: refusing to write over the input file {0}",
                    name(&f.dir.join("neutral.bvh"))
                ),
            ),
            (
                "missing input",
                translate(
                    model,
                    missing.as_ptr(),
                    c("happy").as_ptr(),
                    1.0,
                    out.as_ptr(),
                ),
                MS_ERR_FILE,
                String::new(),
            ),
            (
                "another skeleton",
                translate(
                    model,
                    path(&other).as_ptr(),
                    c("happy").as_ptr(),
                    1.0,
                    out.as_ptr(),
                ),
                MS_ERR_SKELETON,
                String::new(),
            ),
        ];
        for (case, (code, message), want_code, want_message) in &cases {
            assert_eq!(code, want_code, "{case}: {message}");
            if want_message.is_empty() {
                assert!(!message.is_empty(), "{case}");
            } else {
                assert_eq!(message, want_message, "{case}");
            }
        }
        // The file errors name the file.
        let (_, m) = translate(
            model,
            missing.as_ptr(),
            c("happy").as_ptr(),
            1.0,
            out.as_ptr(),
        );
        assert_eq!(
            m,
            format!(
                "{}: No such file or directory (os error 2)",
                name(&f.dir.join("missing.bvh"))
            )
        );
        let (_, m) = translate(
            model,
            path(&other).as_ptr(),
            c("happy").as_ptr(),
            1.0,
            out.as_ptr(),
        );
        assert!(m.contains("its skeleton differs from the model's"), "{m}");
        assert!(
            !f.dir.join("out.bvh").exists(),
            "no failed call wrote the output"
        );
        ms_model_free(model);

        // Loaders: NULL, non-UTF-8, missing, damaged, not BVH, an .amc without its skeleton.
        assert!(ms_model_load(null).is_null());
        assert_eq!(last_error(), "`path` is NULL");
        assert!(ms_model_load(not_utf8()).is_null());
        assert_eq!(
            last_error(),
            "`path` is not UTF-8 (invalid byte at offset 3)"
        );
        assert!(ms_model_load(path(&damaged).as_ptr()).is_null());
        assert!(
            last_error().starts_with(&format!("model file {}: ", name(&damaged))),
            "{}",
            last_error()
        );
        assert!(ms_model_load(missing.as_ptr()).is_null());
        assert!(last_error().starts_with(&format!(
            "model file {}: ",
            name(&f.dir.join("missing.bvh"))
        )));
        assert!(ms_clip_load(null).is_null());
        assert_eq!(last_error(), "`path` is NULL");
        assert!(ms_clip_load(path(&garbage).as_ptr()).is_null());
        assert_eq!(
            last_error(),
            format!(
                "{}:4: expected the OFFSET's z (a finite number), found end of file",
                name(&garbage)
            )
        );
        assert!(ms_clip_load(c("walk.amc").as_ptr()).is_null());
        assert!(
            last_error().contains("needs its ASF skeleton"),
            "{}",
            last_error()
        );
        assert!(ms_clip_load_amc(c("walk.amc").as_ptr(), null, 0.0).is_null());
        assert_eq!(last_error(), "`asf_path` is NULL");
        // NULL objects: counts are 0, frames NULL, frees ignore them.
        assert_eq!(ms_model_channels(std::ptr::null()), 0);
        assert_eq!(last_error(), "`model` is NULL");
        assert_eq!(ms_clip_frames(std::ptr::null()), 0);
        assert_eq!(ms_clip_channels(std::ptr::null()), 0);
        assert!(ms_clip_frame(std::ptr::null(), 0).is_null());
        assert_eq!(last_error(), "`clip` is NULL");
        ms_model_free(std::ptr::null_mut());
        ms_clip_free(std::ptr::null_mut());
    }
}

#[test]
fn the_last_error_belongs_to_its_thread() {
    // SAFETY: NULL is a valid argument.
    assert!(unsafe { ms_model_load(std::ptr::null()) }.is_null());
    assert_eq!(last_error(), "`path` is NULL");
    let other = std::thread::spawn(|| {
        let before = last_error();
        // SAFETY: NULL is a valid argument.
        unsafe { ms_clip_frames(std::ptr::null()) };
        (before, last_error())
    })
    .join()
    .unwrap();
    assert_eq!(other, (String::new(), "`clip` is NULL".to_owned()));
    assert_eq!(
        last_error(),
        "`path` is NULL",
        "another thread's failure left this one's alone"
    );
}
