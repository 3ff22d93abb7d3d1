//! The crate's one error type.

/// Everything that can go wrong when warping: bad parameters or data that the algorithms cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WarpError {
    /// A matrix has no frames or no channels.
    #[error("{what} is empty ({frames} frames x {channels} channels)")]
    Empty {
        /// Which input (`target`, `sample`, `sequence 3`...).
        what: String,
        /// Its number of rows.
        frames: usize,
        /// Its number of columns.
        channels: usize,
    },
    /// A matrix has fewer frames than the algorithm needs.
    #[error("{what} has {frames} frame(s); at least {min} are needed")]
    TooShort {
        /// Which input.
        what: String,
        /// Its number of rows.
        frames: usize,
        /// The smallest number of rows accepted.
        min: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what} has a non-finite value at frame {frame}, channel {channel}")]
    NonFinite {
        /// Which input.
        what: String,
        /// Row of the value.
        frame: usize,
        /// Column of the value.
        channel: usize,
    },
    /// The two matrices do not have the same number of channels.
    #[error("channel counts differ: target has {target}, sample has {sample}")]
    ChannelMismatch {
        /// Columns of the target.
        target: usize,
        /// Columns of the sample.
        sample: usize,
    },
    /// A parameter is outside its valid range.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given, as text.
        value: String,
        /// What is expected.
        reason: &'static str,
    },
    /// The COW segment is longer than one of the sequences (in split-remainder mode the target needs one point
    /// more than a segment, as `cow.m` divides it into `⌊(n_T−1)/m⌋` segments).
    #[error("segment length {segment} does not fit the sequence ({frames} frames)")]
    SegmentTooLong {
        /// The segment length in points.
        segment: usize,
        /// The shorter sequence's length.
        frames: usize,
    },
    /// The slack leaves fewer than two points for some segment (COW needs every segment, in intervals, to be
    /// longer than slack + 2).
    #[error(
        "slack {slack} is too large for a segment of {segment_intervals} intervals (needs > slack + 2)"
    )]
    SlackTooLarge {
        /// The slack.
        slack: usize,
        /// The shortest segment, in intervals (points - 1).
        segment_intervals: usize,
    },
    /// Without split-remainder mode, both sequences must give the same number of segments.
    #[error(
        "target gives {target} segments and sample {sample} with segment length {segment}; try split-remainder mode"
    )]
    SegmentCountMismatch {
        /// Segments in the target.
        target: usize,
        /// Segments in the sample.
        sample: usize,
        /// The segment length in points.
        segment: usize,
    },
    /// The band leaves no admissible warp (a COW boundary with no allowed position, or DTW ends further apart than
    /// the band).
    #[error("band {band} admits no warp for lengths {target} and {sample}")]
    BandTooNarrow {
        /// The band.
        band: usize,
        /// Target length.
        target: usize,
        /// Sample length.
        sample: usize,
    },
    /// A warp's knots are not a monotone map with fixed ends.
    #[error("invalid warp knots: {reason}")]
    InvalidWarp {
        /// What is wrong.
        reason: &'static str,
    },
    /// A matrix given to a warp has the wrong number of frames.
    #[error("the warp expects {expected} input frames, got {got}")]
    FrameMismatch {
        /// The warp's input length.
        expected: usize,
        /// The matrix's rows.
        got: usize,
    },
    /// A data set has no sequences.
    #[error("the data set has no sequences")]
    NoSequences,
}

impl WarpError {
    /// True when the error says only that the lengths do not suit the algorithm's segmentation (COW's segment,
    /// slack, band or segment counts), so that falling back to linear resampling is a reasonable choice.
    pub fn is_length_limit(&self) -> bool {
        matches!(
            self,
            WarpError::SegmentTooLong { .. }
                | WarpError::SlackTooLarge { .. }
                | WarpError::SegmentCountMismatch { .. }
                | WarpError::BandTooNarrow { .. }
                | WarpError::TooShort { .. }
        )
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, WarpError>;

/// Checks one input matrix: non-empty, at least `min_frames` rows, finite.
pub(crate) fn check_matrix(
    what: &str,
    x: ndarray::ArrayView2<'_, f64>,
    min_frames: usize,
) -> Result<()> {
    let (frames, channels) = x.dim();
    if frames == 0 || channels == 0 {
        return Err(WarpError::Empty {
            what: what.to_string(),
            frames,
            channels,
        });
    }
    if frames < min_frames {
        return Err(WarpError::TooShort {
            what: what.to_string(),
            frames,
            min: min_frames,
        });
    }
    // Fast scan of a contiguous matrix; the indexed walk only to name the culprit.
    // Blocks without an early exit inside, as an integer OR (which may be reordered), so that the test vectorises.
    let clean = match x.as_slice() {
        Some(v) => v.chunks(256).all(|b| {
            b.iter()
                .fold(0u64, |bad, v| bad | u64::from(!v.is_finite()))
                == 0
        }),
        None => x.iter().all(|v| v.is_finite()),
    };
    if clean {
        return Ok(());
    }
    if let Some(((frame, channel), _)) = x.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(WarpError::NonFinite {
            what: what.to_string(),
            frame,
            channel,
        });
    }
    Ok(())
}

/// Checks a target/sample pair and returns the channel count.
pub(crate) fn check_pair(
    target: ndarray::ArrayView2<'_, f64>,
    sample: ndarray::ArrayView2<'_, f64>,
    min_frames: usize,
) -> Result<usize> {
    check_matrix("target", target, min_frames)?;
    check_matrix("sample", sample, min_frames)?;
    if target.ncols() != sample.ncols() {
        return Err(WarpError::ChannelMismatch {
            target: target.ncols(),
            sample: sample.ncols(),
        });
    }
    Ok(target.ncols())
}

/// The rows of `x` as one row-major slice: the view's own memory when it has that layout, a copy in `buf`
/// otherwise.
pub(crate) fn row_major<'a>(x: ndarray::ArrayView2<'a, f64>, buf: &'a mut Vec<f64>) -> &'a [f64] {
    match x.to_slice() {
        Some(v) => v,
        None => {
            copy_rows(x, buf);
            buf
        }
    }
}

/// Copies `x` row by row into `out` (a plain copy when it is already row-major and contiguous).
pub(crate) fn copy_rows(x: ndarray::ArrayView2<'_, f64>, out: &mut Vec<f64>) {
    out.clear();
    match x.as_slice() {
        Some(v) => out.extend_from_slice(v),
        None => out.extend(x.rows().into_iter().flat_map(|r| r.into_iter().copied())),
    }
}
