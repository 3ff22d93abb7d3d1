//! The ranges of finite values the readers accept (issue 14, "absurd but finite input").
//!
//! A number can be finite and still be no measurement: a root 1e308 units away or a frame time of 1e-300 s is
//! accepted by `f64`, but every later step (squares in statistics, `f32` in glTF, time bases) overflows or
//! collapses, and a classifier then answers confidently about garbage. The readers ([`crate::bvh`],
//! [`crate::asf`]) refuse such values with [`MocapError::OutOfRange`], naming the file, the line, the value's
//! role (joint and channel, frame) and the range. The ranges are wide enough for any real capture:
//!
//! | quantity | accepted | why this wide |
//! |---|---|---|
//! | frame time | [`MIN_FRAME_TIME`] ..= [`MAX_FRAME_TIME`] s (0.1 to 100 000 fps) | keyframed animation at a frame every few seconds; high-speed optical capture at 10 000 fps with a tenfold margin |
//! | positions and offsets | \|v\| ≤ [`MAX_LENGTH`] file units | 1 000 km in centimetres, 100 km in millimetres, 2 500 km in inches: any capture volume, even an inertial suit walking across a city, in any unit |
//! | angles | any finite value | unwrapped channels grow without bound on a spinning joint; an angle enters only through sine and cosine, which stay finite |
//!
//! Every value is checked after each conversion that could overflow: the ASF/AMC import (unit scale) and the
//! glTF export (metres per unit, then `f32`) refuse a result outside these ranges or outside `f32` with the
//! same error.

use crate::{MocapError, Result};

/// Largest magnitude of a position channel, an OFFSET or an End Site offset, in the file's length unit.
pub const MAX_LENGTH: f64 = 1e8;

/// Shortest frame time, in seconds (100 000 frames per second).
pub const MIN_FRAME_TIME: f64 = 1e-5;

/// Longest frame time, in seconds (one frame every 10 s).
pub const MAX_FRAME_TIME: f64 = 10.0;

/// Checks that `value` is finite and within `min ..= max`; `what` (called only on failure) names it.
///
/// # Errors
/// [`MocapError::OutOfRange`] with `file`, `line` and the range.
pub(crate) fn check(
    value: f64,
    min: f64,
    max: f64,
    file: &str,
    line: Option<usize>,
    what: impl FnOnce() -> String,
) -> Result<f64> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(MocapError::OutOfRange {
            file: file.to_owned(),
            line,
            what: what(),
            value,
            min,
            max,
        })
    }
}

/// [`check`] against ±[`MAX_LENGTH`].
pub(crate) fn length(
    value: f64,
    file: &str,
    line: Option<usize>,
    what: impl FnOnce() -> String,
) -> Result<f64> {
    check(value, -MAX_LENGTH, MAX_LENGTH, file, line, what)
}

/// [`check`] against [`MIN_FRAME_TIME`] ..= [`MAX_FRAME_TIME`].
pub(crate) fn frame_time(
    value: f64,
    file: &str,
    line: Option<usize>,
    what: impl FnOnce() -> String,
) -> Result<f64> {
    check(value, MIN_FRAME_TIME, MAX_FRAME_TIME, file, line, what)
}

/// `value` as an `f32`, refused when the conversion leaves it non-finite (beyond ±`f32::MAX`).
///
/// # Errors
/// [`MocapError::OutOfRange`] with the `f32` range.
pub(crate) fn to_f32(value: f64, file: &str, what: impl FnOnce() -> String) -> Result<f32> {
    let max = f64::from(f32::MAX);
    check(value, -max, max, file, None, what).map(|v| v as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_edges_are_inside_and_f32_overflow_is_refused() {
        assert_eq!(
            length(MAX_LENGTH, "f", None, String::new).unwrap(),
            MAX_LENGTH
        );
        assert!(frame_time(MIN_FRAME_TIME, "f", None, String::new).is_ok());
        assert!(frame_time(MAX_FRAME_TIME, "f", None, String::new).is_ok());
        assert_eq!(to_f32(1.5, "f", String::new).unwrap(), 1.5);
        match to_f32(1e39, "out.glb", || "x".into()) {
            Err(MocapError::OutOfRange {
                file,
                line,
                value,
                max,
                ..
            }) => {
                assert_eq!((file.as_str(), line, value), ("out.glb", None, 1e39));
                assert_eq!(max, f64::from(f32::MAX));
            }
            other => panic!("wanted OutOfRange, got {other:?}"),
        }
    }
}
