//! `motionstyle convert IN OUT [--fps N] [--drop-joints A,B] [--precision N]`: rewrite a motion file.
//!
//! Reads `IN`, drops the named joints with their subtrees, resamples to `--fps` (the duration is kept; see
//! `motionstyle::mocap::edit::resample`), and writes `OUT` (`motionstyle::experiments::convert`). Formats follow
//! the extensions (see `motionstyle::mocap::formats`); without options a BVH is rewritten with the same skeleton
//! and bit-identical values. `OUT` must not be `IN`. On success one line on stdout says what was written.
//!
//! An `.amc` input needs its skeleton (`--asf`); AMC stores no frame rate, so there `--fps` is the input's rate
//! (default 120, CMU's, said on stderr) rather than a resampling. glTF outputs take `--scale` (metres per unit,
//! default 0.01 for centimetres), `--skin` and `--body`.

use std::path::PathBuf;

use motionstyle::experiments::convert::{Conversion, convert, is_amc, refuse_overwrite};

/// Arguments of `motionstyle convert`.
#[derive(clap::Args)]
pub struct Args {
    /// The motion file to read.
    pub input: PathBuf,
    /// The file to write; its extension picks the format. Must differ from the input.
    pub output: PathBuf,
    /// Resample to this many frames per second, keeping the duration (never done unless asked). For an `.amc`
    /// input: the input's frame rate instead (default 120).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub fps: Option<f64>,
    /// The ASF skeleton of an `.amc` input.
    #[arg(long, value_name = "SKELETON.asf")]
    pub asf: Option<PathBuf>,
    /// glTF output: metres per length unit of the input (default 0.01, centimetres).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub scale: Option<f64>,
    /// glTF output: also write a skin over the joints.
    #[arg(long)]
    pub skin: bool,
    /// glTF output: add a skinned stick body (a box per bone) so that any viewer shows the motion.
    #[arg(long)]
    pub body: bool,
    /// Joints to drop, each with its whole subtree: comma-separated names, exactly as in the file.
    #[arg(long, value_name = "A,B", value_delimiter = ',')]
    pub drop_joints: Vec<String>,
    /// Decimals for motion values, 0 to 20 (default: the shortest text that reads back exactly; more than 20
    /// decimals would only write digits beyond an f64's precision for any value of 1e-3 or more).
    #[arg(long, value_name = "N",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(0..=20))]
    pub precision: Option<usize>,
}

/// Runs the command.
///
/// # Errors
/// When `OUT` is `IN` or its `--asf` (also through another path or a hard link), when the input cannot be read
/// or parsed (the message names the file and line), when a joint to drop does not exist, `--fps` is not a
/// positive number, or the output cannot be written.
pub fn run(args: Args) -> anyhow::Result<()> {
    let conversion = Conversion {
        fps: args.fps,
        asf: args.asf.clone(),
        scale: args.scale,
        skin: args.skin,
        body: args.body,
        drop_joints: args.drop_joints.clone(),
        precision: args.precision,
    };
    refuse_overwrite(&args.input, &args.output, &conversion)?;
    if is_amc(&args.input) && args.fps.is_none() {
        crate::out::note!(
            "{}: AMC stores no frame rate: assumed 120 fps (CMU); use --fps",
            args.input.display()
        );
    }
    let clip = convert(&args.input, &args.output, &conversion)?;
    crate::out::outln!(
        "wrote {}: {} joints, {} channels, {} frames at {} fps",
        args.output.display(),
        clip.skeleton().len(),
        clip.skeleton().num_channels(),
        clip.frames(),
        clip.fps()
    )
}
