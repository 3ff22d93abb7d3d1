//! `motionstyle translate`: a take in, the same take in another style out.

use std::path::PathBuf;

use motionstyle::mocap::formats::{WriteOptions, write_motion};
use motionstyle::pipeline::{StyleModel, Timing, TranslateOptions, translate_with_options};

/// Arguments of `translate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file written by `train --neutral N`.
    #[arg(long, value_name = "MODEL.json")]
    model: PathBuf,
    /// The target style.
    #[arg(long, value_name = "S")]
    style: String,
    /// How much of the style, a finite number ≥ 0: 0 gives back the input, 1 the translation.
    #[arg(
        long,
        default_value_t = 1.0,
        value_name = "W",
        allow_negative_numbers = true
    )]
    intensity: f64,
    /// Blend in another style with its weight (repeatable), e.g. `--blend tired:0.3`.
    #[arg(long, value_name = "S2:W2")]
    blend: Vec<String>,
    /// The input take: `.bvh`, or `.amc` with `--asf`.
    #[arg(value_name = "IN")]
    input: PathBuf,
    /// The ASF skeleton of an `.amc` input.
    #[arg(long, value_name = "SKELETON.asf")]
    asf: Option<PathBuf>,
    /// Frames per second of an `.amc` input (default 120, CMU's rate).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    fps: Option<f64>,
    /// Where to write the result (.bvh, .glb or .gltf).
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    output: PathBuf,
    /// Keep the input's timing and body path (every frame where it was; the pose changes only).
    #[arg(long)]
    keep_timing: bool,
    /// glTF output: add a skinned stick body (a box per bone) so that any viewer shows the motion.
    #[arg(long)]
    body: bool,
}

/// Runs `translate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut inputs = vec![("IN", a.input.as_path()), ("--model", a.model.as_path())];
    if let Some(asf) = &a.asf {
        inputs.push(("--asf", asf.as_path()));
    }
    motionstyle::experiments::files::refuse_overwrite(&a.output, &inputs)?;
    let targets =
        motionstyle::experiments::selection::translation_targets(&a.style, a.intensity, &a.blend)?;
    let model = StyleModel::load(&a.model)?;
    let input = super::cycles::Input {
        file: a.input.clone(),
        asf: a.asf.clone(),
        fps: a.fps,
    };
    let clip = input.read()?;
    let refs: Vec<(&str, f64)> = targets.iter().map(|(s, w)| (s.as_str(), *w)).collect();
    let at = |e| anyhow::anyhow!("{}: {e}", a.input.display());
    if let Some(mapped) = model.joint_mapping(&clip).map_err(at)? {
        let n = mapped.len();
        crate::out::note!(
            "{}: on another skeleton: retargeted through {n} mapped joints",
            a.input.display()
        );
    }
    let timing = if a.keep_timing {
        Timing::Input
    } else {
        Timing::Style
    };
    let options = TranslateOptions::new().timing(timing);
    let out = translate_with_options(&model, &clip, &refs, &options).map_err(at)?;
    let write = WriteOptions {
        body: a.body,
        ..WriteOptions::default()
    };
    write_motion(&a.output, &[(a.style.as_str(), &out)], &write)?;
    crate::out::outln!(
        "wrote {}: {} frames ({} in), style {} at {}",
        a.output.display(),
        out.frames(),
        clip.frames(),
        a.style,
        a.intensity
    )
}
