//! The model-file loader on arbitrary bytes: JSON → `StyleModel::from_json` (which validates the whole model) →
//! classify and translate one small synthetic take. Nothing may panic: a model that loads must answer with a
//! result or a typed error.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use motionstyle_mocap::Clip;
use motionstyle_pipeline::{StyleModel, classify_style, translate_style};
use motionstyle_synth::{Actor, Style, WalkParams};

/// One neutral walk of two full-pace cycles at 15 fps, built on first use and shared by every iteration (the
/// seeds are models fitted to such walkers, of the same skeleton, so that mutated models reach classification).
fn take() -> &'static Clip {
    static TAKE: OnceLock<Clip> = OnceLock::new();
    TAKE.get_or_init(|| {
        let style = Style::require("neutral").expect("a preset style");
        WalkParams::new(Actor::random("fuzz", 3), style)
            .cycles(2)
            .fps(15.0)
            .seed(3)
            .generate()
            .expect("the synthetic take")
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(model) = StyleModel::from_json(text, "fuzz.json") else {
        return;
    };
    assert!(model.validate().is_ok(), "a loaded model passes its check");
    let clip = take();
    let _ = classify_style(&model, clip);
    // One target style keeps an iteration cheap; the mutations reach every translator over the run.
    if let Some(style) = model.translation_styles().first() {
        let _ = translate_style(&model, clip, style, 1.0);
    }
});
