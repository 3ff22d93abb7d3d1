//! A motion file rewritten, the job of `motionstyle convert`: the named joints dropped with their subtrees,
//! resampled to a frame rate (the duration is kept; see [`edit::resample`]), written in the format of the
//! output's extension (see [`formats`]). Without options a BVH is rewritten with the same skeleton and
//! bit-identical values.
//!
//! An `.amc` input needs its skeleton ([`Conversion::asf`]); AMC stores no frame rate, so there
//! [`Conversion::fps`] is the input's rate (default 120, CMU's) rather than a resampling. glTF outputs take
//! [`Conversion::scale`] (metres per unit, default 0.01 for centimetres), [`Conversion::skin`] and
//! [`Conversion::body`].

use std::path::{Path, PathBuf};

use motionstyle_mocap::formats::{self, ReadOptions, WriteOptions};
use motionstyle_mocap::{Clip, edit};

use crate::error::{ExperimentsError, Result};

/// What to do to the motion: the options of `motionstyle convert`, each `None`/empty for "leave as it is".
#[derive(Clone, Debug, Default)]
pub struct Conversion {
    /// Resample to this many frames per second, keeping the duration; for an `.amc` input its frame rate.
    pub fps: Option<f64>,
    /// The ASF skeleton of an `.amc` input.
    pub asf: Option<PathBuf>,
    /// glTF output: metres per length unit of the input (default 0.01).
    pub scale: Option<f64>,
    /// glTF output: also write a skin over the joints.
    pub skin: bool,
    /// glTF output: add a skinned stick body (a box per bone) so that any viewer shows the motion.
    pub body: bool,
    /// Joints to drop, each with its whole subtree, exactly as named in the file (blank names are ignored).
    pub drop_joints: Vec<String>,
    /// Decimals for BVH motion values (default: the shortest text that reads back exactly).
    pub precision: Option<usize>,
}

/// Whether `path` is an `.amc` file (whose frame rate is not stored in it).
pub fn is_amc(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("amc"))
}

/// Refuses an `output` that is `input` (named `IN`) or its ASF (`--asf`), also through another path or a hard
/// link: the check [`convert`] starts with.
///
/// # Errors
/// [`ExperimentsError::WouldOverwrite`] naming both files.
pub fn refuse_overwrite(input: &Path, output: &Path, c: &Conversion) -> Result<()> {
    let mut inputs = vec![("IN", input)];
    if let Some(asf) = &c.asf {
        inputs.push(("--asf", asf.as_path()));
    }
    crate::files::refuse_overwrite(output, &inputs)
}

/// Reads `input`, drops joints, then resamples (fewer columns to interpolate), and writes `output`; returns
/// the clip written.
///
/// # Errors
/// As [`refuse_overwrite`]; the reader's errors, naming the file and line; an unknown joint to drop
/// or an `fps` that is not a positive number, inside [`ExperimentsError::Step`] naming the input; the writer's.
pub fn convert(input: &Path, output: &Path, c: &Conversion) -> Result<Clip> {
    refuse_overwrite(input, output, c)?;
    let amc = is_amc(input);
    let options = ReadOptions {
        asf: c.asf.clone(),
        fps: c.fps.filter(|_| amc),
        ..ReadOptions::default()
    };
    let clip = formats::read_motion(input, &options)?;
    let clip = transform(&clip, c, amc)
        .map_err(|e| ExperimentsError::from(e).in_step(input.display().to_string()))?;
    let options = WriteOptions {
        bvh_precision: c.precision,
        scale: c.scale.unwrap_or(WriteOptions::default().scale),
        skin: c.skin,
        body: c.body,
    };
    let name = output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("motion");
    formats::write_motion(output, &[(name, &clip)], &options)?;
    Ok(clip)
}

fn transform(clip: &Clip, c: &Conversion, amc: bool) -> motionstyle_mocap::Result<Clip> {
    let names: Vec<&str> = c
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
    if let (Some(fps), false) = (c.fps, amc) {
        out = edit::resample(&out, fps)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use motionstyle_mocap::bvh;

    const FILE: &str = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n\
        \tJOINT Left Arm\n\t{\n\t\tOFFSET 1 0 0\n\t\tCHANNELS 1 Zrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 1 0 0\n\
        \t\t}\n\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 1 2 170\n1 2 3 -170\n";

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("motionstyle-convert-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("in.bvh"), FILE).unwrap();
        dir
    }

    fn run(dir: &Path, c: &Conversion) -> Result<Clip> {
        convert(&dir.join("in.bvh"), &dir.join("out.bvh"), c)
    }

    #[test]
    fn plain_conversion_is_exact() {
        let dir = scratch("plain");
        run(&dir, &Conversion::default()).unwrap();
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
        let c = Conversion {
            drop_joints: vec!["Left Arm".into(), " ".into()],
            fps: Some(4.0),
            precision: Some(2),
            ..Conversion::default()
        };
        let written = run(&dir, &c).unwrap();
        let out = bvh::read_file(&dir.join("out.bvh")).unwrap();
        assert_eq!(written.frames(), out.frames());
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
        let tail = Conversion {
            drop_joints: vec!["Tail".into()],
            ..Conversion::default()
        };
        match run(&dir, &tail) {
            Err(e @ ExperimentsError::Step { .. }) => {
                let msg = format!("{e}: {}", std::error::Error::source(&e).unwrap());
                assert!(msg.contains("in.bvh") && msg.contains("Tail"), "{msg}");
            }
            other => panic!("{other:?}"),
        }
        let zero = Conversion {
            fps: Some(0.0),
            ..Conversion::default()
        };
        match run(&dir, &zero) {
            Err(ExperimentsError::Step { source, .. }) => {
                assert!(source.to_string().contains("fps"), "{source}")
            }
            other => panic!("{other:?}"),
        }
        std::fs::write(dir.join("in.bvh"), FILE.replace("0 1 2 170", "0 1 2")).unwrap();
        match run(&dir, &Conversion::default()) {
            Err(e @ ExperimentsError::Mocap(_)) => {
                assert!(
                    e.to_string().contains("in.bvh:19: expected 4 values"),
                    "{e}"
                )
            }
            other => panic!("{other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_input_is_never_overwritten() {
        let dir = scratch("same");
        let input = dir.join("in.bvh");
        let c = Conversion::default();
        let e = convert(&input, &dir.join(".").join("in.bvh"), &c).unwrap_err();
        assert!(e.to_string().contains("refusing"), "{e}");
        std::fs::hard_link(&input, dir.join("link.bvh")).unwrap();
        match convert(&input, &dir.join("link.bvh"), &c) {
            Err(e @ ExperimentsError::WouldOverwrite { .. }) => assert!(
                e.to_string()
                    .contains("link.bvh: refusing to write over the input file IN ("),
                "{e}"
            ),
            other => panic!("{other:?}"),
        }
        assert_eq!(std::fs::read_to_string(&input).unwrap(), FILE);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
