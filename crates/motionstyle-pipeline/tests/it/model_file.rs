//! Issue 14, item 2: a model file is checked as a whole when it is loaded. Each case damages one field of a
//! saved model and expects [`PipelineError::ModelFile`] naming that field.

use std::sync::OnceLock;

use motionstyle_mocap::cycles::CycleParams;
use motionstyle_pipeline::{LabelledClip, PipelineError, StyleModel, StyleModelParams};
use motionstyle_synth::SynthParams;
use serde_json::{Value, json};

/// A small model (neutral, happy, sad; translators into happy and sad) trained on synthetic walkers, as JSON.
fn saved() -> &'static Value {
    static TEXT: OnceLock<Value> = OnceLock::new();
    TEXT.get_or_init(|| {
        let takes: Vec<LabelledClip> = SynthParams::new()
            .actors(2)
            .takes_per_style(2)
            .styles(&["neutral", "happy", "sad"])
            .seed(14)
            .generate()
            .expect("synthetic walkers")
            .into_iter()
            .map(LabelledClip::from)
            .collect();
        let params = StyleModelParams::new()
            .neutral(Some("neutral".into()))
            .auto_settings(false);
        let model = params.fit(&takes).expect("training");
        serde_json::from_str(&model.to_json().expect("json")).expect("value")
    })
}

/// Reads the saved model with `edit` applied to its `model` object.
fn load_edited(edit: &dyn Fn(&mut Value)) -> Result<StyleModel, PipelineError> {
    let mut v = saved().clone();
    edit(&mut v["model"]);
    StyleModel::from_json(&v.to_string(), "damaged.json")
}

/// The `data` list of a serialised ndarray array.
fn data(a: &mut Value) -> &mut Vec<Value> {
    a["data"].as_array_mut().expect("an ndarray's data")
}

/// Adds one frame (a copy of the first) to a serialised frames × features array.
fn add_frame(a: &mut Value) {
    let cols = a["dim"][1].as_u64().expect("columns") as usize;
    let first: Vec<Value> = data(a)[..cols].to_vec();
    data(a).extend(first);
    a["dim"][0] = json!(a["dim"][0].as_u64().expect("rows") + 1);
}

type Edit = Box<dyn Fn(&mut Value)>;

fn cases() -> Vec<(&'static str, &'static str, Edit)> {
    vec![
        // (what, the field path the reason must name, the damage)
        (
            "cycle_seconds 0",
            "model.timing[0].cycle_seconds: 0 is not in (0, 600] s",
            Box::new(|m| m["timing"][0]["cycle_seconds"] = json!(0.0)),
        ),
        (
            "cycle_seconds -1",
            "model.timing[0].cycle_seconds",
            Box::new(|m| m["timing"][0]["cycle_seconds"] = json!(-1.0)),
        ),
        (
            "cycle_seconds 1e6",
            "model.timing[1].cycle_seconds",
            Box::new(|m| m["timing"][1]["cycle_seconds"] = json!(1e6)),
        ),
        (
            "cycle_seconds 1e300",
            "model.timing[2].cycle_seconds",
            Box::new(|m| m["timing"][2]["cycle_seconds"] = json!(1e300)),
        ),
        (
            "negative speed",
            "model.timing[0].speed",
            Box::new(|m| m["timing"][0]["speed"] = json!(-1.0)),
        ),
        (
            "no sequence",
            "model.timing[0].sequences",
            Box::new(|m| m["timing"][0]["sequences"] = json!(0)),
        ),
        (
            "timing of an unknown style",
            "model.timing[1].style",
            Box::new(|m| m["timing"][1]["style"] = json!("angry")),
        ),
        (
            "two timings of a style",
            "model.timing[1].style",
            Box::new(|m| m["timing"][1]["style"] = m["timing"][0]["style"].clone()),
        ),
        (
            "a style without timing",
            "model.timing: no timing of",
            Box::new(|m| {
                m["timing"].as_array_mut().expect("timing").pop();
            }),
        ),
        (
            "smoothing 1e12",
            "model.cycles.smoothing_s",
            Box::new(|m| m["cycles"]["smoothing_s"] = json!(1e12)),
        ),
        (
            "negative smoothing",
            "model.cycles.smoothing_s",
            Box::new(|m| m["cycles"]["smoothing_s"] = json!(-0.1)),
        ),
        (
            "longest cycle 1e6 s",
            "model.cycles.min_cycle_s/max_cycle_s",
            Box::new(|m| m["cycles"]["max_cycle_s"] = json!(1e6)),
        ),
        (
            "floor window 1e300 s",
            "model.cycles.floor_window_s",
            Box::new(|m| m["cycles"]["floor_window_s"] = json!(1e300)),
        ),
        (
            "up axis 3",
            "model.cycles.up_axis",
            Box::new(|m| m["cycles"]["up_axis"] = json!(3)),
        ),
        (
            "fraction 2",
            "model.cycles.height_fraction",
            Box::new(|m| m["cycles"]["height_fraction"] = json!(2.0)),
        ),
        (
            "truncated write_back",
            "model.encoder.write_back",
            Box::new(|m| {
                m["encoder"]["write_back"]
                    .as_array_mut()
                    .expect("write_back")
                    .truncate(5);
            }),
        ),
        (
            "encoder frame time 0",
            "model.encoder.frame_time",
            Box::new(|m| m["encoder"]["frame_time"] = json!(0.0)),
        ),
        (
            "encoder feature names cut",
            "model.encoder.pose_names",
            Box::new(|m| {
                m["encoder"]["pose_names"]
                    .as_array_mut()
                    .expect("names")
                    .pop();
            }),
        ),
        (
            "translator scale of the wrong length",
            "model.translators[1].scale: 3 values, the reference has",
            Box::new(|m| {
                let s = &mut m["translators"][1]["scale"];
                data(s).truncate(3);
                s["dim"] = json!([3]);
            }),
        ),
        (
            "translator scale 0",
            "model.translators[0].scale[2]: 0 is not a finite number > 0",
            Box::new(|m| data(&mut m["translators"][0]["scale"])[2] = json!(0.0)),
        ),
        (
            "translator mean too long",
            "model.translators[0].mean",
            Box::new(|m| {
                let s = &mut m["translators"][0]["mean"];
                data(s).push(json!(1.0));
                s["dim"] = json!([s["dim"][0].as_u64().expect("len") + 1]);
            }),
        ),
        (
            "translator input_scale empty",
            "model.translators[0].input_scale",
            Box::new(|m| {
                m["translators"][0]["input_scale"] = json!({"v": 1, "dim": [0], "data": []})
            }),
        ),
        (
            "translator style_mean with a frame more",
            "model.translators[1].style_mean",
            Box::new(|m| add_frame(&mut m["translators"][1]["style_mean"])),
        ),
        (
            "translator neutral_mean empty",
            "model.translators[0].neutral_mean",
            Box::new(|m| {
                m["translators"][0]["neutral_mean"] = json!({"v": 1, "dim": [0, 0], "data": []})
            }),
        ),
        (
            "translator low above high",
            "model.translators[0].low",
            Box::new(|m| {
                let t = &mut m["translators"][0];
                let hi = data(&mut t["high"])[0].as_f64().expect("high");
                data(&mut t["low"])[0] = json!(hi + 1.0);
            }),
        ),
        (
            "translator high of another shape",
            "model.translators[0].high",
            Box::new(|m| add_frame(&mut m["translators"][0]["high"])),
        ),
        (
            "translator into an unknown style",
            "model.translators[0].style",
            Box::new(|m| m["translators"][0]["style"] = json!("angry")),
        ),
        (
            "translator into the neutral style",
            "model.translators[0].style",
            Box::new(|m| m["translators"][0]["style"] = json!("neutral")),
        ),
        (
            "two translators into a style",
            "model.translators[1].style",
            Box::new(|m| m["translators"][1]["style"] = m["translators"][0]["style"].clone()),
        ),
        (
            "a style without translator",
            "model.translators: no translator into",
            Box::new(|m| {
                m["translators"].as_array_mut().expect("translators").pop();
            }),
        ),
        (
            "translators without neutral",
            "model.translators: 2 translators, but the model has no neutral",
            Box::new(|m| m["neutral"] = Value::Null),
        ),
        (
            "translator setting with spread 0",
            "model.translators[0].setting.spread",
            Box::new(|m| {
                m["translators"][0]["setting"] = json!({"spread": 0.0, "lambda": 0.1, "neurons": 5})
            }),
        ),
        (
            "translator network of another width",
            "model.translators[0].ensemble: DOF 0",
            Box::new(|m| {
                m["translators"][0]["ensemble"]["ensemble"]["members"][0]["width"] = json!(99.0);
            }),
        ),
        (
            "translator networks for more frames",
            "model.translators[0].ensemble",
            Box::new(|m| {
                let e = &mut m["translators"][0]["ensemble"];
                e["frames"] = json!(e["frames"].as_u64().expect("frames") + 1);
            }),
        ),
        (
            "reference with a frame more",
            "model.classifier.frames",
            Box::new(|m| add_frame(&mut m["reference"])),
        ),
        (
            "reference of one frame",
            "model.reference: 1 frames",
            Box::new(|m| {
                let r = &mut m["reference"];
                let cols = r["dim"][1].as_u64().expect("cols") as usize;
                data(r).truncate(cols);
                r["dim"][0] = json!(1);
            }),
        ),
        (
            "PCA one feature wider",
            "model.pca.mean",
            Box::new(|m| {
                let p = &mut m["pca"];
                data(&mut p["mean"]).push(json!(0.0));
                p["mean"]["dim"] = json!([p["mean"]["dim"][0].as_u64().expect("len") + 1]);
                // The components (features × kept components) get a zero row, so the PCA itself stays consistent.
                let k = p["components"]["dim"][1].as_u64().expect("k") as usize;
                data(&mut p["components"]).extend(std::iter::repeat_n(json!(0.0), k));
                p["components"]["dim"][0] =
                    json!(p["components"]["dim"][0].as_u64().expect("p") + 1);
            }),
        ),
        (
            "unknown neutral",
            "model.neutral: `calm` is not one of the styles",
            Box::new(|m| m["neutral"] = json!("calm")),
        ),
        (
            "duplicate styles",
            "model.styles[1]: `happy` is given twice",
            Box::new(|m| m["styles"] = json!(["happy", "happy", "sad"])),
        ),
        (
            "unsorted styles",
            "model.styles[1]",
            Box::new(|m| m["styles"] = json!(["neutral", "happy", "sad"])),
        ),
        (
            "one style",
            "model.styles",
            Box::new(|m| m["styles"] = json!(["neutral"])),
        ),
        (
            "classifier labels of other styles",
            "model.classifier.labels",
            Box::new(|m| m["classifier"]["labels"][0] = json!("angry")),
        ),
        (
            "classifier network damaged",
            "model.classifier: style `happy` member 0",
            Box::new(|m| {
                m["classifier"]["styles"][0]["members"][0]["width"] = json!(-1.0);
            }),
        ),
        (
            "classifier for more components",
            "model.classifier",
            Box::new(|m| m["classifier"]["components"] = json!(11)),
        ),
        (
            "negative classify_lambda",
            "model.classify_lambda",
            Box::new(|m| m["classify_lambda"] = json!(-0.5)),
        ),
        (
            "COW segment 1",
            "model.plan.segment",
            Box::new(|m| m["plan"]["segment"] = json!(1)),
        ),
        (
            "COW slack past the segment",
            "model.plan.segment/slack",
            Box::new(|m| m["plan"]["slack"] = json!(1_000_000_000_000u64)),
        ),
        (
            "COW segment past the reference",
            "model.plan.segment",
            Box::new(|m| m["plan"]["segment"] = json!(100_000)),
        ),
        (
            "summary reference past the sequences",
            "model.summary.reference",
            Box::new(|m| m["summary"]["reference"] = json!(100_000)),
        ),
        (
            "summary sequence of an unknown take",
            "model.summary.sequences[0]",
            Box::new(|m| m["summary"]["sequences"][0]["take"] = json!(100_000)),
        ),
    ]
}

#[test]
fn damaged_fields_are_named() {
    let mut failures = Vec::new();
    for (what, field, edit) in cases() {
        match load_edited(&*edit) {
            Err(PipelineError::ModelFile { path, reason }) => {
                assert_eq!(path, "damaged.json");
                if !reason.contains(field) {
                    failures.push(format!("{what}: expected `{field}` in `{reason}`"));
                }
            }
            Err(e) => failures.push(format!("{what}: not a model-file error: {e}")),
            Ok(_) => failures.push(format!("{what}: loaded")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_saved_model_and_valid_edge_values_load() {
    load_edited(&|_| {}).expect("the model as saved");
    for (what, edit) in [
        (
            "cycle_seconds 59",
            Box::new(|m: &mut Value| m["timing"][0]["cycle_seconds"] = json!(59.0)) as Edit,
        ),
        (
            "cycle_seconds 600 (a whole take of ten minutes)",
            Box::new(|m: &mut Value| m["timing"][0]["cycle_seconds"] = json!(600.0)),
        ),
        (
            "cycle_seconds 1e-3",
            Box::new(|m: &mut Value| m["timing"][0]["cycle_seconds"] = json!(1e-3)),
        ),
        (
            "smoothing 0",
            Box::new(|m: &mut Value| m["cycles"]["smoothing_s"] = json!(0.0)),
        ),
        (
            "speed 0",
            Box::new(|m: &mut Value| m["timing"][0]["speed"] = json!(0.0)),
        ),
        (
            "classify_lambda 0.1",
            Box::new(|m: &mut Value| m["classify_lambda"] = json!(0.1)),
        ),
        // Fields files written before they existed do without.
        (
            "no cycle settings",
            Box::new(|m: &mut Value| {
                m.as_object_mut().expect("model").remove("cycles");
            }),
        ),
        (
            "no foot planting flag",
            Box::new(|m: &mut Value| {
                m.as_object_mut().expect("model").remove("foot_planting");
            }),
        ),
        (
            "no classification lambda",
            Box::new(|m: &mut Value| {
                m.as_object_mut().expect("model").remove("classify_lambda");
            }),
        ),
        (
            "translator without low/high",
            Box::new(|m: &mut Value| {
                let t = m["translators"][0].as_object_mut().expect("translator");
                t.remove("low");
                t.remove("high");
            }),
        ),
    ] {
        if let Err(e) = load_edited(&*edit) {
            panic!("{what}: {e}");
        }
    }
}

/// JSON holds no NaN or infinity: serde_json writes them as `null`, and an overflowing literal is no number. Both
/// are refused while reading, with the line and column.
#[test]
fn non_finite_values_are_refused_while_reading() {
    for (what, edit) in [
        (
            "null speed",
            Box::new(|m: &mut Value| m["timing"][0]["speed"] = Value::Null) as Edit,
        ),
        (
            "absent speed",
            Box::new(|m: &mut Value| {
                m["timing"][0]
                    .as_object_mut()
                    .expect("timing")
                    .remove("speed");
            }),
        ),
        (
            "null reference value",
            Box::new(|m: &mut Value| data(&mut m["reference"])[0] = Value::Null),
        ),
    ] {
        match load_edited(&*edit) {
            Err(PipelineError::ModelFile { reason, .. }) => {
                assert!(reason.starts_with("damaged:"), "{what}: {reason}")
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    let text = saved().to_string();
    let at = text.find("\"cycle_seconds\":").expect("a timing") + "\"cycle_seconds\":".len();
    let end = at + text[at..].find([',', '}']).expect("number end");
    let huge = format!("{}1e999{}", &text[..at], &text[end..]);
    match StyleModel::from_json(&huge, "huge.json") {
        Err(PipelineError::ModelFile { reason, .. }) => assert!(
            reason.starts_with("damaged:") || reason.contains("cycle_seconds"),
            "{reason}"
        ),
        other => panic!("1e999: {other:?}"),
    }
}

/// A model changed in memory into one that would not load is not written either.
#[test]
fn an_invalid_model_is_not_saved() {
    let mut m = load_edited(&|_| {}).expect("model");
    m.set_cycle_params(CycleParams::default().smoothing(1e12));
    match m.to_json() {
        Err(PipelineError::ModelFile { reason, .. }) => {
            assert!(reason.contains("model.cycles.smoothing_s"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
    let dir = std::env::temp_dir().join(format!("motionstyle-model-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("bad.json");
    assert!(matches!(
        m.save(&path),
        Err(PipelineError::ModelFile { .. })
    ));
    assert!(!path.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A model trained on real Bandai walks (dataset-2, when `../shared/data` is present) passes the check: the
/// bounds hold for real data, by cycles and by whole takes.
#[test]
fn models_of_real_walks_pass_the_check() {
    use motionstyle_mocap::cycles::Segmentation;
    use motionstyle_mocap::dataset::{Dataset, DatasetSpec};
    let Some(dir) = motionstyle_testdata::bandai() else {
        return;
    };
    let spec = DatasetSpec::new(&dir)
        .filter("subset=dataset-2".parse().expect("filter"))
        .filter("content=walk".parse().expect("filter"))
        .styles(&["normal", "elderly", "youthful"]);
    let takes = LabelledClip::from_dataset(&Dataset::load(&spec).expect("load"));
    for mode in [Segmentation::Auto, Segmentation::Whole] {
        let params = StyleModelParams::new()
            .neutral(Some("normal".into()))
            .segmentation(mode)
            .auto_settings(false);
        let model = params.fit(&takes).expect("train");
        let text = model.to_json().unwrap_or_else(|e| panic!("{mode:?}: {e}"));
        StyleModel::from_json(&text, "bandai.json").unwrap_or_else(|e| panic!("{mode:?}: {e}"));
        eprintln!("{mode:?}: timing {:?}", model.timing());
    }
}
