//! `motionstyle retarget IN -o OUT --to SKELETON.bvh [--map-from F.json] [--map-to F.json] [--json]`: a take moved
//! onto another humanoid skeleton (`motionstyle::experiments::retargeting`). Joints are mapped to a canonical
//! humanoid by name (Bandai, CMU, Mixamo, SMPL, the synthetic walkers) unless a map file is given; `--json` prints
//! `{"output", "frames", "scale", "mapped": [{"joint", "from", "to"}]}`.

use std::path::PathBuf;

use motionstyle::experiments::retargeting::{RetargetJob, retarget_file};

/// Arguments of `retarget`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The take: `.bvh`, or `.amc` with `--asf`.
    #[arg(value_name = "IN")]
    input: PathBuf,
    /// The ASF skeleton of an `.amc` input.
    #[arg(long, value_name = "SKELETON.asf")]
    asf: Option<PathBuf>,
    /// A BVH file whose skeleton receives the motion (its own motion is not used).
    #[arg(long, value_name = "SKELETON.bvh")]
    to: PathBuf,
    /// The input skeleton's joint map (JSON: {"joints": {"hips": "Hips", ...}}); by name when absent.
    #[arg(long, value_name = "F.json")]
    map_from: Option<PathBuf>,
    /// The target skeleton's joint map; by name when absent.
    #[arg(long, value_name = "F.json")]
    map_to: Option<PathBuf>,
    /// Where to write the result (.bvh, .glb or .gltf).
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    output: PathBuf,
    /// Print what was mapped as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `retarget`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let output = a.output.clone();
    let job = RetargetJob {
        input: a.input,
        asf: a.asf,
        to: a.to,
        map_from: a.map_from,
        map_to: a.map_to,
        output: a.output,
    };
    let r = retarget_file(&job)?;
    match a.json {
        true => crate::out::json(&r.json(&output), true),
        false => crate::out::print(&r.text(&output)),
    }
}
