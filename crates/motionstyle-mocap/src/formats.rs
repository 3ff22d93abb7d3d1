//! Reading and writing motion files by extension: the one entry point per direction that the command line uses.
//!
//! | extension | read | write |
//! |---|---|---|
//! | `.bvh` | [`crate::bvh`] | one clip, [`crate::bvh`] |
//! | `.amc` | with its `.asf` skeleton ([`ReadOptions::asf`]), [`crate::asf`] | — |
//! | `.glb` | — | any number of clips as animations, [`crate::gltf`] |
//! | `.gltf` | — | as `.glb`, JSON with a `.bin` beside it |
//!
//! Extensions are matched ignoring ASCII case.
//!
//! ```no_run
//! use std::path::Path;
//! use motionstyle_mocap::formats::{self, ReadOptions, WriteOptions};
//!
//! let options = ReadOptions { asf: Some("12.asf".into()), ..ReadOptions::default() };
//! let clip = formats::read_motion(Path::new("02_01.amc"), &options)?; // 120 fps unless `fps` says otherwise
//! formats::write_motion(Path::new("walk.glb"), &[("walk", &clip)], &WriteOptions::default())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::{Path, PathBuf};

use crate::{Clip, MocapError, Result, asf, bvh, gltf};

/// A file format, as told by an extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.bvh`: Biovision hierarchy.
    Bvh,
    /// `.amc`: Acclaim motion (needs its `.asf` skeleton).
    Amc,
    /// `.glb`: binary glTF 2.0.
    Glb,
    /// `.gltf`: glTF 2.0 JSON with a separate `.bin`.
    Gltf,
}

impl Format {
    /// The format of `path`, from its extension (ASCII case ignored).
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] (`path`) for a missing or unknown extension.
    pub fn of(path: &Path) -> Result<Self> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        Ok(match ext.to_ascii_lowercase().as_str() {
            "bvh" => Self::Bvh,
            "amc" => Self::Amc,
            "glb" => Self::Glb,
            "gltf" => Self::Gltf,
            _ => {
                return Err(MocapError::InvalidParameter {
                    name: "path",
                    reason: format!(
                        "`{}`: unknown extension `{ext}` (known: .bvh, .amc with --asf, .glb, .gltf)",
                        path.display()
                    ),
                });
            }
        })
    }
}

/// How [`read_motion`] reads. All fields default to `None`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadOptions {
    /// The ASF skeleton of an `.amc` input (required for `.amc`, refused for other inputs).
    pub asf: Option<PathBuf>,
    /// Frames per second of an `.amc` input; `None` is [`asf::DEFAULT_FPS`] (120, CMU's rate). Refused for BVH,
    /// which stores its frame time.
    pub fps: Option<f64>,
    /// Output length units per ASF unit for an `.amc` input; `None` gives centimetres (see [`crate::asf`]).
    /// Refused for BVH, whose lengths are read as written.
    pub scale: Option<f64>,
}

/// How [`write_motion`] writes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WriteOptions {
    /// glTF: metres per length unit of the clips. Default 0.01 (centimetres, as BVH and [`crate::asf`] give).
    pub scale: f64,
    /// glTF: write a skin over the joints. Default `false`.
    pub skin: bool,
    /// glTF: add a skinned stick body (a box per bone, [`gltf::WriteOptions::body`]) so that any viewer shows the
    /// motion, not only engines that retarget the joints; implies the skin. Default `false`.
    pub body: bool,
    /// BVH: fixed decimals for motion values; default `None`, the shortest exact text.
    pub bvh_precision: Option<usize>,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            scale: 0.01,
            skin: false,
            body: false,
            bvh_precision: None,
        }
    }
}

fn refuse(name: &'static str, reason: String) -> MocapError {
    MocapError::InvalidParameter { name, reason }
}

/// Reads the motion in `path`, by extension: `.bvh`, or `.amc` with [`ReadOptions::asf`].
///
/// # Errors
/// [`MocapError::InvalidParameter`] for an unknown or write-only extension (`path`), an `.amc` without `asf`, or
/// `asf`, `fps` or `scale` given for a BVH; otherwise the errors of [`bvh::read_file`] and [`asf::read_file`].
pub fn read_motion(path: &Path, options: &ReadOptions) -> Result<Clip> {
    match Format::of(path)? {
        Format::Bvh => {
            let extra = [
                (options.asf.is_some(), "asf"),
                (options.fps.is_some(), "fps"),
                (options.scale.is_some(), "scale"),
            ];
            if let Some((_, name)) = extra.into_iter().find(|(given, _)| *given) {
                return Err(refuse(
                    name,
                    format!("applies to .amc input only, not to `{}`", path.display()),
                ));
            }
            bvh::read_file(path)
        }
        Format::Amc => {
            let skeleton = options.asf.as_deref().ok_or_else(|| {
                refuse(
                    "asf",
                    format!("`{}` needs its ASF skeleton (--asf)", path.display()),
                )
            })?;
            let import = asf::ImportOptions {
                fps: options.fps.unwrap_or(asf::DEFAULT_FPS),
                scale: options.scale,
            };
            asf::read_file(skeleton, path, &import)
        }
        Format::Glb | Format::Gltf => Err(refuse(
            "path",
            format!(
                "`{}`: glTF is written, not read (read .bvh or .amc)",
                path.display()
            ),
        )),
    }
}

/// Writes `clips` (each with its animation name) to `path`, by extension: `.bvh` (exactly one clip), `.glb`, or
/// `.gltf` (with a `.bin` of the same stem).
///
/// # Errors
/// [`MocapError::InvalidParameter`] for an unknown or read-only extension (`path`), or several clips (or none) for
/// BVH; otherwise the errors of [`bvh::write_file`], [`gltf::write_glb`] and [`gltf::write_gltf`].
pub fn write_motion(path: &Path, clips: &[(&str, &Clip)], options: &WriteOptions) -> Result<()> {
    let glb = gltf::WriteOptions::new()
        .scale(options.scale)
        .skin(options.skin)
        .body(options.body);
    match Format::of(path)? {
        Format::Bvh => match clips {
            [(_, clip)] => bvh::write_file(
                path,
                clip,
                &bvh::WriteOptions::new().precision(options.bvh_precision),
            ),
            _ => Err(refuse(
                "clips",
                format!("a BVH file holds one clip, got {}", clips.len()),
            )),
        },
        Format::Glb => gltf::write_glb(path, clips, &glb),
        Format::Gltf => gltf::write_gltf(path, clips, &glb),
        Format::Amc => Err(refuse(
            "path",
            format!(
                "`{}`: AMC is read, not written (write .bvh, .glb or .gltf)",
                path.display()
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_pick_formats_ignoring_case_and_unknown_ones_are_refused() {
        assert_eq!(Format::of(Path::new("a/walk.BVH")).unwrap(), Format::Bvh);
        assert_eq!(Format::of(Path::new("x.Glb")).unwrap(), Format::Glb);
        assert_eq!(Format::of(Path::new("x.gltf")).unwrap(), Format::Gltf);
        assert_eq!(Format::of(Path::new("02_01.amc")).unwrap(), Format::Amc);
        for bad in ["walk.fbx", "walk", "walk.bvh.txt"] {
            let err = Format::of(Path::new(bad)).unwrap_err();
            assert!(
                matches!(err, MocapError::InvalidParameter { name: "path", .. }),
                "{bad}: {err}"
            );
        }
    }

    #[test]
    fn amc_without_skeleton_and_options_that_bvh_ignores_are_refused() {
        let err = read_motion(Path::new("walk.amc"), &ReadOptions::default()).unwrap_err();
        assert!(
            matches!(err, MocapError::InvalidParameter { name: "asf", .. }),
            "{err}"
        );
        let with_fps = ReadOptions {
            fps: Some(60.0),
            ..ReadOptions::default()
        };
        let err = read_motion(Path::new("walk.bvh"), &with_fps).unwrap_err();
        assert!(
            matches!(err, MocapError::InvalidParameter { name: "fps", .. }),
            "{err}"
        );
        let err = read_motion(Path::new("walk.glb"), &ReadOptions::default()).unwrap_err();
        assert!(
            matches!(err, MocapError::InvalidParameter { name: "path", .. }),
            "{err}"
        );
    }
}
