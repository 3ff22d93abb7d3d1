//! `motionstyle translate`: a take in, the same take in another style out.

use std::path::PathBuf;

use anyhow::Context;
use motionstyle::mocap::formats::{WriteOptions, write_motion};
use motionstyle::pipeline::{StyleModel, translate_blend};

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
}

/// Runs `translate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut inputs = vec![("IN", a.input.as_path()), ("--model", a.model.as_path())];
    if let Some(asf) = &a.asf {
        inputs.push(("--asf", asf.as_path()));
    }
    motionstyle::experiments::files::refuse_overwrite(&a.output, &inputs)?;
    if !(a.intensity.is_finite() && a.intensity >= 0.0) {
        anyhow::bail!("--intensity {}: must be a finite number ≥ 0", a.intensity);
    }
    let mut targets: Vec<(String, f64)> = vec![(a.style.clone(), a.intensity)];
    for b in &a.blend {
        let (s, w) = b
            .rsplit_once(':')
            .with_context(|| format!("--blend {b}: expected STYLE:WEIGHT"))?;
        let w: f64 = w
            .parse()
            .with_context(|| format!("--blend {b}: `{w}` is not a number"))?;
        if !(w.is_finite() && w >= 0.0) {
            anyhow::bail!("--blend {b}: the weight must be a finite number ≥ 0");
        }
        targets.push((s.to_string(), w));
    }
    let model = StyleModel::load(&a.model)?;
    let input = super::cycles::Input {
        file: a.input.clone(),
        asf: a.asf.clone(),
        fps: a.fps,
    };
    let clip = input.read()?;
    let refs: Vec<(&str, f64)> = targets.iter().map(|(s, w)| (s.as_str(), *w)).collect();
    let out = translate_blend(&model, &clip, &refs)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.input.display()))?;
    let name = a.style.clone();
    write_motion(
        &a.output,
        &[(name.as_str(), &out)],
        &WriteOptions::default(),
    )?;
    crate::out::outln!(
        "wrote {}: {} frames ({} in), style {} at {}",
        a.output.display(),
        out.frames(),
        clip.frames(),
        a.style,
        a.intensity
    )
}
