//! Acclaim ASF/AMC files (the CMU and HDM05 motion databases): a reader for both, and their mapping onto [`Clip`].
//!
//! An ASF file describes a skeleton (`:units`, `:root`, `:bonedata`, `:hierarchy`); an AMC file holds numbered
//! frames of values for that skeleton's degrees of freedom. [`parse_asf`] and [`parse_amc`] read them into
//! [`Asf`] and [`Amc`], which keep everything the files say (units, root order, per-bone `axis`, `dof`, `limits`);
//! [`to_clip`] turns the pair into a BVH-like [`Clip`], so everything downstream works unchanged.
//!
//! # ASF semantics used
//! All angles are in the ASF's `:units angle` (AMC values in the AMC's `:DEGREES`/`:RADIANS` when it says so).
//! A rotation sequence such as `axis 0 0 20 XYZ` or `dof rx ry rz` turns about **fixed axes, first listed first**,
//! so `XYZ` with angles `(a, b, c)` is the matrix `Rz(c)·Ry(b)·Rx(a)` (column vectors), as in the Acclaim
//! specification and the CMU viewer. For bone `b` with `axis` matrix `C_b` and motion matrix `M_b` (its rotation
//! dofs in `dof` order, missing axes zero), the bone's local rotation in the skeleton's global rest frame is
//! `L_b = C_b·M_b·C_b⁻¹`, and its world rotation is `W_b = W_parent·L_b` (`W_root` for bones under the root).
//! The bone starts at its parent's end (the root's position for bones under the root) and ends at
//! `start + W_parent·C_b·t + W_b·(length + l)·direction`, with `t` the bone's `tx ty tz` dofs in its own axis frame
//! and `l` its length dof (`direction` is normalised). The root's world rotation is `O·M_root`, `O` the
//! pre-set `orientation` composed in the root's `axis` order and `M_root` the rotation tokens of `order` in their
//! listed order; its position is `position + (TX, TY, TZ)`. Vicon, CMU and HDM05 files set `position` and
//! `orientation` to zero, where these choices make no difference.
//!
//! # Mapping onto a clip
//! One joint per ASF bone, plus the root (named `root`), in depth-first order of `:hierarchy` (children in the
//! order listed). Joint `b` sits at the **start** of bone `b` (where it turns), so:
//! - its offset is the parent bone's rest vector `length·direction·scale` (zero under the root), in the parent's
//!   frame, which is the global rest frame because ASF rest poses carry no rotation; a leaf bone's own vector is
//!   its End Site;
//! - a bone with any rotation dof gets three rotation channels holding `L_b` as Euler angles, in the order that
//!   reproduces the dof order exactly when `C_b` is the identity (`dof rx ry rz` becomes `Zrotation Yrotation
//!   Xrotation`, so for CMU's spine and legs with zero `axis` the channel values are the AMC values); the bone's
//!   `axis` pre-rotation is folded into the angles by the conjugation `C_b·M_b·C_b⁻¹`. Angles are unwrapped in time
//!   (each frame takes, of its two Euler solutions and their 360° shifts, the one nearest the previous frame);
//! - a bone with translation or length dofs moves its children: each child joint gets `Xposition Yposition
//!   Zposition` channels holding `(C_b·M_b⁻¹·t + (length + l)·direction)·scale` per frame, which is where the child
//!   starts in bone `b`'s rotated frame. The End Site of a leaf with such dofs keeps its rest length;
//! - the root gets position channels holding `(position + T)·scale` when `order` has translations, and rotation
//!   channels for `O·M_root` when it has rotations or a non-zero `orientation`.
//!
//! Forward kinematics of the clip therefore puts every joint at the start of its ASF bone, exactly (the
//! integration tests check this against an independent ASF implementation on the CMU walk).
//!
//! # Units and frame rate
//! Lengths are multiplied by `scale`: by default `2.54 / length` from `:units`, i.e. the CMU convention that ASF
//! lengths are inches times `length`, giving **centimetres** like the BVH files this workspace trains on (and the
//! glTF writer's default 0.01 m per unit). AMC files store no frame rate: [`ImportOptions::fps`] gives it, 120 by
//! default (the CMU database's rate).
//!
//! # Errors
//! Every problem in the text is a [`MocapError::Parse`] naming the file and 1-based line: a missing `:root` or
//! `:hierarchy`, bad numbers, an unknown `dof` or rotation order, a limit count that differs from the dof count,
//! a bone without name, two bones with one name, a bone missing from (or listed twice in) `:hierarchy`, an AMC
//! line before the first frame number, an unknown bone, a wrong number of values for a bone's dofs, a bone given
//! twice in a frame or missing from it, frame numbers that do not count up by one.
//!
//! Finite but absurd lengths are a [`MocapError::OutOfRange`] (issue 14; the bounds of [`crate::bounds`]): a root
//! `position`, a bone `length` or an AMC translation or length value beyond ±1e8 ASF units names the file and
//! line; a value that only the unit conversion to centimetres takes beyond ±1e8 names `<ASF/AMC import>` and the
//! joint. An [`ImportOptions::fps`] outside 0.1 to 100 000 frames per second is an invalid parameter. Angles may
//! be any finite number.
//!
//! ```
//! use motionstyle_mocap::asf;
//!
//! let asf_text = ":units\n length 1\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n\
//!                 position 0 0 0\n orientation 0 0 0\n:bonedata\n begin\n  name femur\n  direction 0 -1 0\n\
//!                 length 2.54\n  axis 0 0 0 XYZ\n  dof rx\n  limits (-160 20)\n end\n\
//!                 :hierarchy\n begin\n  root femur\n end\n";
//! let skeleton = asf::parse_asf(asf_text, "walk.asf")?;
//! let amc = asf::parse_amc(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nfemur 30\n", "walk.amc", &skeleton)?;
//! let clip = asf::to_clip(&skeleton, &amc, &asf::ImportOptions::default())?;
//! assert_eq!(clip.skeleton().len(), 2); // root and femur
//! assert_eq!(clip.skeleton().joint(1).end_site, Some([0.0, -2.54 * 2.54, 0.0]));
//! assert_eq!(clip.frame_time(), 1.0 / 120.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod amc;
mod lex;
mod mapping;
mod parse;

use std::path::Path;

use ndarray::{Array2, ArrayView2};

use crate::{Clip, MocapError, Result};

/// The unit of every angle in a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AngleUnit {
    /// `deg`.
    Degrees,
    /// `rad`.
    Radians,
}

impl AngleUnit {
    /// `value` in this unit, converted to degrees.
    pub fn to_degrees(self, value: f64) -> f64 {
        match self {
            Self::Degrees => value,
            Self::Radians => value.to_degrees(),
        }
    }
}

/// The `:units` section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    /// `mass` multiplier (kept, not used).
    pub mass: f64,
    /// `length` multiplier: ASF lengths are inches times this (0.45 in CMU files).
    pub length: f64,
    /// `angle`: `deg` or `rad`.
    pub angle: AngleUnit,
}

impl Default for Units {
    fn default() -> Self {
        Self {
            mass: 1.0,
            length: 1.0,
            angle: AngleUnit::Degrees,
        }
    }
}

/// One degree of freedom: a token of a bone's `dof` line or of the root's `order` line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dof {
    /// `tx`: translation along x.
    Tx,
    /// `ty`.
    Ty,
    /// `tz`.
    Tz,
    /// `rx`: rotation about x.
    Rx,
    /// `ry`.
    Ry,
    /// `rz`.
    Rz,
    /// `l`: change of the bone's length along its direction.
    L,
}

impl Dof {
    /// Parses a token (ASCII case ignored): `tx ty tz rx ry rz l`.
    pub fn from_token(token: &str) -> Option<Self> {
        Some(match token.to_ascii_lowercase().as_str() {
            "tx" => Self::Tx,
            "ty" => Self::Ty,
            "tz" => Self::Tz,
            "rx" => Self::Rx,
            "ry" => Self::Ry,
            "rz" => Self::Rz,
            "l" => Self::L,
            _ => return None,
        })
    }

    /// The axis (0 = x, 1 = y, 2 = z) of a rotation dof, else `None`.
    pub fn rotation_axis(self) -> Option<usize> {
        match self {
            Self::Rx => Some(0),
            Self::Ry => Some(1),
            Self::Rz => Some(2),
            _ => None,
        }
    }

    /// The axis of a translation dof, else `None` (also for `l`).
    pub fn translation_axis(self) -> Option<usize> {
        match self {
            Self::Tx => Some(0),
            Self::Ty => Some(1),
            Self::Tz => Some(2),
            _ => None,
        }
    }
}

/// The `:root` section.
#[derive(Clone, Debug, PartialEq)]
pub struct Root {
    /// `order`: the root's AMC values, in file order (and its rotation sequence, first listed first).
    pub order: Vec<Dof>,
    /// `axis`: the sequence (0 = x, 1 = y, 2 = z, first applied first) of the pre-set `orientation`.
    pub axis_order: [usize; 3],
    /// `position`: pre-set position, in ASF length units.
    pub position: [f64; 3],
    /// `orientation`: pre-set orientation, in the ASF angle unit.
    pub orientation: [f64; 3],
}

/// One bone of `:bonedata`.
#[derive(Clone, Debug, PartialEq)]
pub struct Bone {
    /// `id`, when given.
    pub id: Option<i64>,
    /// `name`, exactly as written.
    pub name: String,
    /// `direction` in the global rest frame, normalised (zero stays zero).
    pub direction: [f64; 3],
    /// `length`, in ASF length units.
    pub length: f64,
    /// `axis` angles, in the ASF angle unit.
    pub axis: [f64; 3],
    /// The rotation sequence of `axis` (0 = x, 1 = y, 2 = z, first applied first).
    pub axis_order: [usize; 3],
    /// `dof`, in file order: the order of the bone's AMC values and of its rotations.
    pub dof: Vec<Dof>,
    /// `limits`: one `(min, max)` per dof, in dof order (empty when the file gives none; may be infinite).
    pub limits: Vec<(f64, f64)>,
    /// Index of the parent in [`Asf::bones`]; `None` for a bone attached to the root.
    pub parent: Option<usize>,
}

/// A parsed ASF skeleton. Bones are in depth-first order of `:hierarchy`: a parent before its children.
#[derive(Clone, Debug, PartialEq)]
pub struct Asf {
    /// `:name`, when given.
    pub name: Option<String>,
    /// `:units`.
    pub units: Units,
    /// `:root`.
    pub root: Root,
    /// The bones, parents first.
    pub bones: Vec<Bone>,
}

impl Asf {
    /// Index of the bone named `name` (exactly).
    pub fn find(&self, name: &str) -> Option<usize> {
        self.bones.iter().position(|b| b.name == name)
    }

    /// Number of AMC values per frame: the root's `order` plus every bone's `dof`.
    pub fn num_values(&self) -> usize {
        self.root.order.len() + self.bones.iter().map(|b| b.dof.len()).sum::<usize>()
    }
}

/// A parsed AMC motion for one [`Asf`].
#[derive(Clone, Debug, PartialEq)]
pub struct Amc {
    angle: AngleUnit,
    first_frame: i64,
    values: Array2<f64>,
}

impl Amc {
    /// The unit of the angle values (`:DEGREES`/`:RADIANS`, else the ASF's).
    pub fn angle(&self) -> AngleUnit {
        self.angle
    }

    /// The number of the first frame (usually 1).
    pub fn first_frame(&self) -> i64 {
        self.first_frame
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.values.nrows()
    }

    /// The raw values: rows are frames, columns are the root's `order` followed by each bone's `dof`, bones in
    /// [`Asf::bones`] order (shape frames × [`Asf::num_values`]). Lengths in ASF units, angles in [`Amc::angle`].
    pub fn values(&self) -> ArrayView2<'_, f64> {
        self.values.view()
    }
}

/// How [`to_clip`] maps an ASF/AMC pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportOptions {
    /// Frames per second (AMC files do not store it). Default 120, the CMU database's rate.
    pub fps: f64,
    /// Output length units per ASF length unit. Default `None`: `2.54 / units.length` (centimetres).
    pub scale: Option<f64>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            fps: DEFAULT_FPS,
            scale: None,
        }
    }
}

/// The frame rate assumed for AMC files when none is given: 120 fps, the CMU database's.
pub const DEFAULT_FPS: f64 = 120.0;

/// Parses ASF text. `file` names the input in error messages.
///
/// # Errors
/// [`MocapError::Parse`] naming the line, for the problems listed in the [module docs](self), and
/// [`MocapError::OutOfRange`] for a root position or bone length beyond the bounds.
pub fn parse_asf(text: &str, file: &str) -> Result<Asf> {
    parse::parse_asf(text, file)
}

/// Parses AMC text for skeleton `asf`. `file` names the input in error messages.
///
/// # Errors
/// [`MocapError::Parse`] naming the line, for the problems listed in the [module docs](self), and
/// [`MocapError::OutOfRange`] for a translation or length value beyond the bounds.
pub fn parse_amc(text: &str, file: &str, asf: &Asf) -> Result<Amc> {
    amc::parse_amc(text, file, asf)
}

/// Maps a skeleton and its motion onto a [`Clip`], as described in the [module docs](self).
///
/// # Errors
/// [`MocapError::InvalidParameter`] when `options.fps` or `options.scale` is not a positive finite number (or the
/// default scale is not, from a zero `:units length`) or `options.fps` is outside 0.1 to 100 000,
/// [`MocapError::ChannelMismatch`] when `amc` was not parsed for a skeleton with this many values per frame, and
/// [`MocapError::OutOfRange`] (file `<ASF/AMC import>`) when the scale takes an offset or position beyond
/// ±[`MAX_LENGTH`](crate::bounds::MAX_LENGTH).
pub fn to_clip(asf: &Asf, amc: &Amc, options: &ImportOptions) -> Result<Clip> {
    mapping::to_clip(asf, amc, options)
}

/// Reads an ASF skeleton file.
///
/// # Errors
/// [`MocapError::Io`] when it cannot be read, [`MocapError::Parse`] as [`parse_asf`].
pub fn read_asf(path: &Path) -> Result<Asf> {
    parse_asf(&read_text(path)?, &path.display().to_string())
}

/// Reads an AMC motion file for `asf`.
///
/// # Errors
/// [`MocapError::Io`] when it cannot be read, [`MocapError::Parse`] as [`parse_amc`].
pub fn read_amc(path: &Path, asf: &Asf) -> Result<Amc> {
    parse_amc(&read_text(path)?, &path.display().to_string(), asf)
}

/// Reads an ASF skeleton and an AMC motion and maps them onto a [`Clip`].
///
/// # Errors
/// As [`read_asf`], [`read_amc`] and [`to_clip`].
pub fn read_file(asf_path: &Path, amc_path: &Path, options: &ImportOptions) -> Result<Clip> {
    let asf = read_asf(asf_path)?;
    let amc = read_amc(amc_path, &asf)?;
    to_clip(&asf, &amc, options)
}

fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|source| MocapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    String::from_utf8(bytes).map_err(|e| MocapError::Parse {
        file: path.display().to_string(),
        line: 1 + e.as_bytes()[..e.utf8_error().valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count(),
        expected: "UTF-8 text".into(),
        found: "invalid UTF-8".into(),
    })
}
