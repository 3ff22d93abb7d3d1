//! Integration tests of the pipeline: end to end on synthetic walkers (fast), and on real Bandai walks when the
//! shared data is present.

mod across;
mod across_data;
mod bandai;
mod classify_session;
mod model_file;
mod stream;
mod synthetic;
mod translate_session;

use motionstyle_pipeline::LabelledClip;

#[global_allocator]
static ALLOCATOR: motionstyle_testdata::counting::Counting =
    motionstyle_testdata::counting::Counting;
use motionstyle_synth::{SynthParams, SynthTake};

/// Synthetic takes as labelled clips; `held_out` takes (by take number) are returned separately.
pub fn synthetic(styles: &[&str], seed: u64) -> (Vec<LabelledClip>, Vec<LabelledClip>) {
    let takes: Vec<SynthTake> = SynthParams::new()
        .actors(3)
        .takes_per_style(3)
        .styles(styles)
        .seed(seed)
        .generate()
        .expect("synthetic walkers");
    let mut train = Vec::new();
    let mut test = Vec::new();
    for t in takes {
        let held_out = t.take.ends_with('3');
        let l = LabelledClip::from(t);
        if held_out {
            test.push(l)
        } else {
            train.push(l)
        }
    }
    (train, test)
}
