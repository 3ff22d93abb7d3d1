//! `motionstyle translate`: a take in, the same take in another style out.

use std::path::PathBuf;

use motionstyle::experiments::translation::{StyleJob, TranslateJob, translate_file};

/// The take, model, style and output of `translate` and `stream`.
#[derive(clap::Args, Debug)]
pub struct StyleArgs {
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

impl StyleArgs {
    /// The job these arguments describe.
    pub fn job(self) -> StyleJob {
        StyleJob {
            model: self.model,
            style: self.style,
            intensity: self.intensity,
            blend: self.blend,
            input: self.input,
            asf: self.asf,
            fps: self.fps,
            output: self.output,
        }
    }
}

/// Arguments of `translate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    take: StyleArgs,
    /// Keep the input's timing and body path (every frame where it was; the pose changes only).
    #[arg(long)]
    keep_timing: bool,
    /// glTF output: add a skinned stick body (a box per bone) so that any viewer shows the motion.
    #[arg(long)]
    body: bool,
}

/// Runs `translate` (`motionstyle::experiments::translation::translate_file`).
pub fn run(a: Args) -> anyhow::Result<()> {
    let job = TranslateJob {
        take: a.take.job(),
        keep_timing: a.keep_timing,
        body: a.body,
    };
    let (t, input) = (&job.take, job.take.input.display());
    let out = translate_file(&job, &mut |n| {
        crate::out::note!("{input}: on another skeleton: retargeted through {n} mapped joints")
    })?;
    crate::out::outln!(
        "wrote {}: {} frames ({} in), style {} at {}",
        t.output.display(),
        out.clip.frames(),
        out.input_frames,
        t.style,
        t.intensity
    )
}
