//! `motionstyle translate`: a take in, the same take in another style out.

use std::path::PathBuf;

use anyhow::Context;
use motionstyle::mocap::formats::{ReadOptions, WriteOptions, read_motion, write_motion};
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
    /// How much of the style: 0 gives back the input, 1 the translation.
    #[arg(long, default_value_t = 1.0, value_name = "W")]
    intensity: f64,
    /// Blend in another style with its weight (repeatable), e.g. `--blend tired:0.3`.
    #[arg(long, value_name = "S2:W2")]
    blend: Vec<String>,
    /// The input take.
    #[arg(value_name = "IN")]
    input: PathBuf,
    /// Where to write the result (.bvh, .glb or .gltf).
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    output: PathBuf,
}

/// Runs `translate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    if same_file(&a.input, &a.output) {
        anyhow::bail!(
            "{}: refusing to overwrite the input with the output",
            a.output.display()
        );
    }
    let model = StyleModel::load(&a.model)?;
    let clip = read_motion(&a.input, &ReadOptions::default())?;
    let mut targets: Vec<(String, f64)> = vec![(a.style.clone(), a.intensity)];
    for b in &a.blend {
        let (s, w) = b
            .rsplit_once(':')
            .with_context(|| format!("--blend {b}: expected STYLE:WEIGHT"))?;
        let w: f64 = w
            .parse()
            .with_context(|| format!("--blend {b}: `{w}` is not a number"))?;
        targets.push((s.to_string(), w));
    }
    let refs: Vec<(&str, f64)> = targets.iter().map(|(s, w)| (s.as_str(), *w)).collect();
    let out = translate_blend(&model, &clip, &refs)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.input.display()))?;
    let name = a.style.clone();
    write_motion(
        &a.output,
        &[(name.as_str(), &out)],
        &WriteOptions::default(),
    )?;
    println!(
        "wrote {}: {} frames ({} in), style {} at {}",
        a.output.display(),
        out.frames(),
        clip.frames(),
        a.style,
        a.intensity
    );
    Ok(())
}

fn same_file(a: &std::path::Path, b: &std::path::Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}
