//! `motionstyle convert IN OUT [--fps N] [--drop-joints A,B] [--precision N]`: rewrite a motion file.
//!
//! Reads `IN`, drops the named joints with their subtrees, resamples to `--fps` (the duration is kept; see
//! `motionstyle::mocap::edit::resample`), and writes `OUT`. Formats follow the extensions (see
//! `motionstyle::mocap::formats`); without options a BVH is rewritten with the same skeleton and bit-identical
//! values. `OUT` must not be `IN`. On success one line on stdout says what was written.
//!
//! An `.amc` input needs its skeleton (`--asf`); AMC stores no frame rate, so there `--fps` is the input's rate
//! (default 120, CMU's, said on stderr) rather than a resampling. glTF outputs take `--scale` (metres per unit,
//! default 0.01 for centimetres) and `--skin`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use motionstyle::mocap::formats::{self, ReadOptions, WriteOptions};
use motionstyle::mocap::{Clip, edit};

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
    let mut inputs = vec![("IN", args.input.as_path())];
    if let Some(asf) = &args.asf {
        inputs.push(("--asf", asf.as_path()));
    }
    crate::files::refuse_overwrite(&args.output, &inputs)?;
    let amc = is_amc(&args.input);
    let clip = read(&args.input, &args, amc)?;
    let clip = transform(&clip, &args, amc).with_context(|| args.input.display().to_string())?;
    write(&args.output, &clip, &args)?;
    crate::out::outln!(
        "wrote {}: {} joints, {} channels, {} frames at {} fps",
        args.output.display(),
        clip.skeleton().len(),
        clip.skeleton().num_channels(),
        clip.frames(),
        clip.fps()
    )
}

/// Reads the input: the one place that knows how files become clips.
fn read(path: &Path, args: &Args, amc: bool) -> anyhow::Result<Clip> {
    let mut options = ReadOptions {
        asf: args.asf.clone(),
        ..ReadOptions::default()
    };
    if amc {
        options.fps = args.fps;
        if args.fps.is_none() {
            crate::out::note!(
                "{}: AMC stores no frame rate: assumed 120 fps (CMU); use --fps",
                path.display()
            );
        }
    }
    Ok(formats::read_motion(path, &options)?)
}

fn is_amc(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("amc"))
}

/// Writes the output: the one place that knows how clips become files.
fn write(path: &Path, clip: &Clip, args: &Args) -> anyhow::Result<()> {
    let options = WriteOptions {
        bvh_precision: args.precision,
        scale: args.scale.unwrap_or(WriteOptions::default().scale),
        skin: args.skin,
    };
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("motion");
    Ok(formats::write_motion(path, &[(name, clip)], &options)?)
}

/// Drops joints, then resamples (fewer columns to interpolate).
fn transform(clip: &Clip, args: &Args, amc: bool) -> anyhow::Result<Clip> {
    let names: Vec<&str> = args
        .drop_joints
        .iter()
        .map(|n| n.trim())
        .filter(|n| !n.is_empty())
        .collect();
    let mut out = if names.is_empty() {
        clip.clone()
    } else {
        edit::drop_joints(clip, &names)?
    };
    if let (Some(fps), false) = (args.fps, amc) {
        out = edit::resample(&out, fps)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use motionstyle::mocap::bvh;

    const FILE: &str = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n\
        \tJOINT Left Arm\n\t{\n\t\tOFFSET 1 0 0\n\t\tCHANNELS 1 Zrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 1 0 0\n\
        \t\t}\n\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 1 2 170\n1 2 3 -170\n";

    fn args(dir: &Path, extra: &[&str]) -> Args {
        use clap::Parser;
        #[derive(Parser)]
        struct Cli {
            #[command(flatten)]
            args: Args,
        }
        let input = dir.join("in.bvh");
        let output = dir.join("out.bvh");
        let mut argv = vec![
            "convert".to_owned(),
            input.display().to_string(),
            output.display().to_string(),
        ];
        argv.extend(extra.iter().map(|s| s.to_string()));
        Cli::parse_from(argv).args
    }

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("motionstyle-convert-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("in.bvh"), FILE).unwrap();
        dir
    }

    #[test]
    fn plain_conversion_is_exact() {
        let dir = scratch("plain");
        run(args(&dir, &[])).unwrap();
        let (a, b) = (
            bvh::read_file(&dir.join("in.bvh")).unwrap(),
            bvh::read_file(&dir.join("out.bvh")).unwrap(),
        );
        assert_eq!(a, b);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn options_drop_resample_and_round() {
        let dir = scratch("options");
        run(args(
            &dir,
            &[
                "--drop-joints",
                "Left Arm",
                "--fps",
                "4",
                "--precision",
                "2",
            ],
        ))
        .unwrap();
        let out = bvh::read_file(&dir.join("out.bvh")).unwrap();
        assert_eq!(out.skeleton().len(), 1);
        assert_eq!((out.frames(), out.frame_time()), (4, 0.25));
        assert_eq!(out.motion()[[1, 0]], 0.5);
        let text = std::fs::read_to_string(dir.join("out.bvh")).unwrap();
        assert!(text.contains("\n0.50 1.50 2.50\n"), "{text}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failures_name_the_file() {
        let dir = scratch("fail");
        let err = run(args(&dir, &["--drop-joints", "Tail"])).unwrap_err();
        let msg = format!("{err:#}");
        assert!(msg.contains("in.bvh") && msg.contains("Tail"), "{msg}");
        let err = run(args(&dir, &["--fps", "0"])).unwrap_err();
        assert!(format!("{err:#}").contains("fps"), "{err:#}");
        std::fs::write(dir.join("in.bvh"), FILE.replace("0 1 2 170", "0 1 2")).unwrap();
        let msg = format!("{:#}", run(args(&dir, &[])).unwrap_err());
        assert!(msg.contains("in.bvh:19: expected 4 values"), "{msg}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_input_is_never_overwritten() {
        let dir = scratch("same");
        let input = dir.join("in.bvh");
        let mut a = args(&dir, &[]);
        a.output = dir.join(".").join("in.bvh");
        assert!(run(a).unwrap_err().to_string().contains("refusing"));
        std::fs::hard_link(&input, dir.join("link.bvh")).unwrap();
        let mut a = args(&dir, &[]);
        a.output = dir.join("link.bvh");
        let e = run(a).unwrap_err();
        assert!(
            e.to_string()
                .contains("link.bvh: refusing to write over the input file IN ("),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&input).unwrap(), FILE);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
