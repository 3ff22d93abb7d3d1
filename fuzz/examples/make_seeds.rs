//! Writes the seed corpus of every fuzz target under `corpus/<target>/seed-*`, from synthetic walkers and
//! hand-written snippets only (never the shared capture data, whose licence forbids copying it).
//!
//! Run from `fuzz/`: `cargo +nightly run --release --example make_seeds`. The output is deterministic.

use std::fs;
use std::path::Path;

use motionstyle_mocap::bvh;
use motionstyle_pipeline::{LabelledClip, StyleModelParams};
use motionstyle_synth::{Actor, Style, SynthParams, WalkParams};

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn write(target: &str, name: &str, bytes: &[u8]) -> Result<()> {
    let dir = Path::new("corpus").join(target);
    fs::create_dir_all(&dir)?;
    fs::write(dir.join(format!("seed-{name}")), bytes)?;
    Ok(())
}

const TWO_JOINTS: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition \
Zrotation Yrotation Xrotation\n  JOINT LeftUpLeg\n  {\n    OFFSET 9 -6 0\n    CHANNELS 3 Zrotation Yrotation \
Xrotation\n    End Site\n    {\n      OFFSET 0 -43 0\n    }\n  }\n}\nMOTION\nFrames: 3\nFrame Time: 0.0333333\n\
0 90 0 0 0 0 0 0 10\n1 90 0 0 0 0 0 0 20\n2 90 0 0 0 0 0 0 30\n";

const ODD_BVH: &str = "\u{feff}ROOT a:b c {\r\n\tOFFSET 1e1 -0.5 2\r\n\tCHANNELS 3 XPOSITION zrotation Yrotation\r\n\
\tJOINT d {\r\n\t\tOFFSET 0 1 0\r\n\t\tCHANNELS 0\r\n\t\tend site { OFFSET 0 1 0 }\r\n\t}\r\n}\r\nmotion\r\n\
Frames:2\r\nFrame Time:0.008\r\n\r\n1.5 -180 720\r\n\r\n-2e-3 0 1e3\r\n";

const ASF: &str = "# synthetic\n:version 1.10\n:name test\n:units\n  mass 1.0\n  length 1\n  angle deg\n\
:documentation\n  hand-written\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n\
  orientation 0 0 0\n:bonedata\n  begin\n    id 1\n    name lhip\n    direction 0 -1 0\n    length 5\n\
    axis 0 0 20 XYZ\n    dof rx ry rz\n    limits (-160 20)\n           (-70 70)\n           (-60 70)\n  end\n\
  begin\n    id 2\n    name lknee\n    direction 0 -1 0\n    length 4\n    axis 0 0 0 XYZ\n    dof rx\n\
    limits (-10 170)\n  end\n:hierarchy\n  begin\n    root lhip\n    lhip lknee\n  end\n";

const AMC: &str = "#!OML:ASF test.asf\n:FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 10 0 0 0 0\nlhip 10 0 5\n\
lknee 20\n2\nroot 1 10 0 0 5 0\nlhip 15 0 5\nlknee 25\n";

fn main() -> Result<()> {
    // BVH: hand-written files, and a few frames of a synthetic walker (every real-file feature it has).
    write("bvh_parse", "two-joints.bvh", TWO_JOINTS.as_bytes())?;
    write("bvh_parse", "odd-but-valid.bvh", ODD_BVH.as_bytes())?;
    let walk = WalkParams::new(Actor::random("seed", 1), Style::require("happy")?)
        .cycles(1)
        .seed(1)
        .generate()?;
    let short = walk.slice_frames(0..3)?;
    write(
        "bvh_parse",
        "walker-3-frames.bvh",
        bvh::to_string(&short, &bvh::WriteOptions::new().precision(Some(2))).as_bytes(),
    )?;

    // ASF, a NUL byte, AMC.
    write(
        "asf_amc_parse",
        "two-bones",
        format!("{ASF}\0{AMC}").as_bytes(),
    )?;

    // Labels tables: what `write_synthetic` writes, and the CSV features the reader handles.
    write(
        "labels_parse",
        "synthetic.csv",
        b"file,style,actor,take\nneutral_actor1_001.bvh,neutral,actor1,001\nhappy_actor1_001.bvh,happy,actor1,001\n",
    )?;
    write(
        "labels_parse",
        "quoted.csv",
        "\u{feff}file,style,\"note, with comma\"\r\n\"a \"\"b\"\".bvh\",sad,\"two\nlines\"\r\n\r\nc/d.bvh, old ,\r\n"
            .as_bytes(),
    )?;

    // Numeric CSV matrices (the CLI's reader).
    write("csv_parse", "header.csv", b"a,b,c\n1,2,3\n4.5,-6e2,7\n")?;
    write(
        "csv_parse",
        "plain.csv",
        b"\xef\xbb\xbf1, 2\r\n\r\n3 ,4\r\n",
    )?;

    // Model files: small models (15 fps walkers, 3 components, 3-neuron classifiers, 2-neuron translators, fixed
    // settings) of the skeleton the fuzz target's take uses, so that one iteration stays cheap.
    let takes: Vec<LabelledClip> = SynthParams::new()
        .actors(2)
        .takes_per_style(2)
        .cycles_per_take(2)
        .fps(15.0)
        .styles(&["neutral", "happy"])
        .generate()?
        .into_iter()
        .map(LabelledClip::from)
        .collect();
    let small = StyleModelParams::new()
        .components(3)
        .classify_neurons(3)
        .translate_neurons(2)
        .auto_settings(false);
    let model = small.clone().neutral(Some("neutral".into())).fit(&takes)?;
    write(
        "model_load",
        "neutral-happy.json",
        model.to_json()?.as_bytes(),
    )?;
    let linear = small
        .clone()
        .neutral(Some("neutral".into()))
        .residual(false)
        .fit(&takes)?;
    write("model_load", "linear.json", linear.to_json()?.as_bytes())?;
    let plain = small.fit(&takes)?;
    write("model_load", "no-neutral.json", plain.to_json()?.as_bytes())?;
    Ok(())
}
