//! The crate's error type.

use std::path::PathBuf;

/// Result with [`MocapError`].
pub type Result<T, E = MocapError> = std::result::Result<T, E>;

/// Everything that can go wrong reading, writing or preparing motion data.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MocapError {
    /// Reading or writing a file failed. The message names the file; the I/O error is its `source()`, so that
    /// error chains (as the command line prints them) give the reason once.
    #[error("{path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A text file does not follow its format. `line` is 1-based.
    #[error("{file}:{line}: expected {expected}, found {found}")]
    Parse {
        /// The file (or `<memory>` when parsing a string).
        file: String,
        /// 1-based line number.
        line: usize,
        /// What the reader expected there.
        expected: String,
        /// What it found.
        found: String,
    },
    /// The motion matrix does not have one column per channel of the skeleton.
    #[error("motion has {got} channels but the skeleton has {expected}")]
    ChannelMismatch {
        /// Channels of the skeleton.
        expected: usize,
        /// Columns of the motion matrix.
        got: usize,
    },
    /// A value is NaN or infinite.
    #[error("non-finite value at frame {frame}, channel {channel}")]
    NonFinite {
        /// 0-based frame (row).
        frame: usize,
        /// 0-based channel (column).
        channel: usize,
    },
    /// A finite value outside the range this crate accepts (see [`crate::bounds`]), or one that a conversion
    /// (unit scale, `f64` → `f32`) would take out of range.
    #[error("{file}{}: {what} is {value:e}, outside [{min:e}, {max:e}]", line.map(|l| format!(":{l}")).unwrap_or_default())]
    OutOfRange {
        /// The file read or written (or `<memory>`).
        file: String,
        /// 1-based line of the value, for a text file being read.
        line: Option<usize>,
        /// What the value is, e.g. `channel Hips.Xposition of frame 3` or `Frame Time`.
        what: String,
        /// The value, after any conversion.
        value: f64,
        /// Smallest accepted value.
        min: f64,
        /// Largest accepted value.
        max: f64,
    },
    /// A joint name that the skeleton does not have.
    #[error("unknown joint `{0}`")]
    UnknownJoint(String),
    /// A clip too short for what was asked of it (a data fault, not a parameter).
    #[error("{what} need(s) at least {need} frames, the clip has {got}")]
    TooFewFrames {
        /// What needs the frames.
        what: &'static str,
        /// Frames needed.
        need: usize,
        /// Frames the clip has.
        got: usize,
    },
    /// A clip whose skeleton differs from the one expected (joints, parents or channels).
    #[error("{what}: its skeleton layout (joints, parents or channels) differs from {expected}")]
    SkeletonMismatch {
        /// Which clip.
        what: &'static str,
        /// The skeleton it was compared with.
        expected: &'static str,
    },
    /// A skeleton that does not map onto the canonical humanoid of [`crate::retarget`]: the canonical joints
    /// (snake_case names, e.g. `left_upper_leg`) for which no joint of the skeleton was found.
    #[error("{skeleton}: no joint found for {}", missing.join(", "))]
    Unmapped {
        /// Which skeleton, e.g. `source skeleton (root `joint_Root`)`.
        skeleton: String,
        /// The canonical joints it lacks, in canonical order.
        missing: Vec<String>,
    },
    /// A parameter outside its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Why it is invalid.
        reason: String,
    },
}
