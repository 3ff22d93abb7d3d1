//! BVH (Biovision hierarchy) files: our own reader and writer.
//!
//! # What the reader accepts
//! Everything real capture files contain: any rotation order per joint, six channels on non-root joints, joints
//! with no channels (`CHANNELS 0`, or no `CHANNELS` line at all), `End Site` in any case, channel names in any
//! case (`Xposition`, `XPosition`), LF or CRLF line ends, tabs or spaces, a UTF-8 byte-order mark, a brace on the
//! keyword's line (`JOINT Hips {`), `Frame Time:0.008` with or without blanks, scientific notation, joint names
//! with `:` or spaces (a name is the rest of its line up to a `{`, trimmed), blank lines anywhere in the motion
//! section. The `HIERARCHY` keyword may be left out; the other keywords are matched ignoring ASCII case.
//!
//! # What it refuses
//! Each problem is a [`MocapError::Parse`] naming the file, the 1-based line, what was expected and what was
//! found: an empty or non-BVH file, a missing `MOTION`, an unclosed brace, a missing or invalid `Frames:` (not a
//! whole number) or `Frame Time:` (not a positive finite number), a motion line whose value count differs from
//! the channel count, fewer rows than `Frames:` declares, **more rows than it declares** (the file is
//! inconsistent and we do not guess which part is right), a malformed number (`1.2.3`), NaN or infinite values,
//! a channel listed twice by one joint and two joints with one name. `Frames: 0` is a valid clip without frames; a
//! skeleton without any channel has one (blank) line per frame, as the writer writes it.
//! No input makes the reader panic, and nesting depth is bounded only by memory (the reader does not recurse).
//!
//! # Bounds on finite values
//! A number can be finite and still be no measurement (issue 14). Values outside these ranges are a
//! [`MocapError::OutOfRange`] naming the file, the line, what the value is (`Frame Time`, ``OFFSET z of joint
//! `LeftUpLeg` ``, `channel 1 (Hips.Xposition) of frame 3`), the value and the range (see [`crate::bounds`]):
//! - `Frame Time:` from [`MIN_FRAME_TIME`](crate::bounds::MIN_FRAME_TIME) = 1e-5 s to
//!   [`MAX_FRAME_TIME`](crate::bounds::MAX_FRAME_TIME) = 10 s (100 000 down to 0.1 frames per second);
//! - OFFSETs, End Site offsets and position channels within ±[`MAX_LENGTH`](crate::bounds::MAX_LENGTH) = 1e8
//!   file units (1 000 km in centimetres, 100 km in millimetres);
//! - rotation channels: any finite number of degrees (unwrapped angles of a spinning joint grow without bound,
//!   and an angle is only ever used through its sine and cosine).
//!
//! # What the writer produces
//! Joints in depth-first order (the only order BVH can express; a [`Skeleton`](crate::Skeleton) built in another
//! order is written with its joints, and the motion's columns, reordered), tabs for indentation (one per level,
//! up to 64 levels: deeper joints are indented as the 64th, so the output stays linear in the joint count), LF
//! line ends.
//! Offsets and the frame time are always written in the shortest form that reads back to the same `f64`; so is
//! the motion by default, or with a fixed number of decimals ([`WriteOptions::precision`]). Writing and reading
//! back a parsed clip therefore gives an identical skeleton (End Sites included) and bit-identical motion.
//!
//! ```
//! use motionstyle_mocap::bvh;
//!
//! let text = "HIERARCHY\nROOT Hips {\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition \
//!             Zrotation Xrotation Yrotation\n  End Site { OFFSET 0 10 0 }\n}\n\
//!             MOTION\nFrames: 2\nFrame Time: 0.5\n0 90 0 0 0 0\n1 90 0 0 1e1 -0.25\n";
//! let clip = bvh::parse(text, "example.bvh")?;
//! assert_eq!((clip.frames(), clip.skeleton().num_channels()), (2, 6));
//! let again = bvh::parse(&bvh::to_string(&clip, &bvh::WriteOptions::new()), "again.bvh")?;
//! assert_eq!(again, clip);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod reader;
#[cfg(test)]
mod tests;
mod writer;

use std::path::Path;

use crate::{Clip, MocapError, Result};

/// Parses BVH text. `file` names the input in error messages (a path, or something like `<memory>`).
///
/// # Errors
/// [`MocapError::Parse`] with the 1-based line for every problem listed in the [module docs](self), and
/// [`MocapError::OutOfRange`] with the line for a finite value outside the
/// [bounds](self#bounds-on-finite-values).
pub fn parse(text: &str, file: &str) -> Result<Clip> {
    reader::parse(text, file)
}

/// Reads and parses a BVH file; errors name `path`.
///
/// # Errors
/// [`MocapError::Io`] when the file cannot be read, and [`MocapError::Parse`] when it is not UTF-8 text (the
/// line of the first bad byte) or not valid BVH (see [`parse`]).
pub fn read_file(path: &Path) -> Result<Clip> {
    let bytes = std::fs::read(path).map_err(|source| MocapError::Io {
        path: path.to_owned(),
        source,
    })?;
    let name = path.display().to_string();
    match std::str::from_utf8(&bytes) {
        Ok(text) => parse(text, &name),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = 1 + good.iter().filter(|&&b| b == b'\n').count();
            let bad = bytes.get(e.valid_up_to()).copied().unwrap_or_default();
            Err(MocapError::Parse {
                file: name,
                line,
                expected: "UTF-8 text".into(),
                found: format!("byte 0x{bad:02x}"),
            })
        }
    }
}

/// Most decimals [`WriteOptions::precision`] writes: 1074, the fractional digits of the smallest subnormal
/// `f64` (2⁻¹⁰⁷⁴), which every finite `f64` needs at most to be written exactly. Larger requests are clamped to
/// it: they would write the same value followed by zeros.
pub const MAX_PRECISION: usize = 1074;

/// How [`to_string`] and [`write_file`] format numbers.
///
/// Construction cannot fail; every setting has a default that reproduces the clip exactly.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WriteOptions {
    precision: Option<usize>,
}

impl WriteOptions {
    /// The defaults: shortest round-trip formatting of every number.
    pub fn new() -> Self {
        Self::default()
    }

    /// Decimals written for each motion value. Default `None`: the shortest text that reads back to the same
    /// `f64` (exact). `Some(n)` writes fixed `n` decimals (smaller files, rounded values). Offsets and the frame
    /// time are always written exactly, so the skeleton survives either way.
    ///
    /// `n` is clamped to [`MAX_PRECISION`] (1074): every `f64` is written exactly with that many decimals, so
    /// more would only append zeros (and Rust's formatter panics beyond 65 535 decimals; issue 14 item 4).
    /// [`WriteOptions::decimals`] returns the clamped value.
    pub fn precision(mut self, decimals: Option<usize>) -> Self {
        self.precision = decimals.map(|n| n.min(MAX_PRECISION));
        self
    }

    /// The decimals set by [`WriteOptions::precision`].
    pub fn decimals(&self) -> Option<usize> {
        self.precision
    }
}

/// Writes `clip` as BVH text.
///
/// Joint names are written as they are; one that is empty, holds `{` or a line break, or starts or ends with a
/// blank would not read back the same ([`write_file`] refuses those, [`check_names`] tells in advance).
pub fn to_string(clip: &Clip, opts: &WriteOptions) -> String {
    writer::write(clip, opts)
}

/// Checks that every joint name of `clip` reads back unchanged after writing.
///
/// # Errors
/// [`MocapError::InvalidParameter`] naming the first joint name that is empty, holds `{` or a line break, or
/// starts or ends with a blank.
pub fn check_names(clip: &Clip) -> Result<()> {
    writer::check_names(clip.skeleton())
}

/// Writes `clip` to `path` as BVH (see [`to_string`]).
///
/// # Errors
/// [`MocapError::InvalidParameter`] for a joint name that would not read back (see [`check_names`]), and
/// [`MocapError::Io`] when the file cannot be written.
pub fn write_file(path: &Path, clip: &Clip, opts: &WriteOptions) -> Result<()> {
    check_names(clip)?;
    std::fs::write(path, to_string(clip, opts)).map_err(|source| MocapError::Io {
        path: path.to_owned(),
        source,
    })
}
