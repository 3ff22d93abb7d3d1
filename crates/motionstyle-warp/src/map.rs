//! A warp as a value: a monotone, piecewise-linear map from output time to input time.

use ndarray::{Array2, ArrayView2, ArrayViewMut2};

use crate::error::{Result, WarpError};

/// A time warp: for every output frame (the target's time base), the input time (in frames of the warped
/// sequence) to read from, as a piecewise-linear map through knots.
///
/// COW gives knots at the segment boundaries (`target_boundaries[k]` → `sample_boundaries[k]`); DTW gives one knot
/// per target frame (the mean of the sample frames the path matches to it). The same warp applies to any matrix
/// with the input's number of frames, e.g. the root displacement of the sequence whose angles chose the warp, and
/// [`Warp::inverse`] maps the other way, for stitching outputs back onto the input's timing.
#[derive(Debug, Clone, PartialEq)]
pub struct Warp {
    output: Vec<f64>,
    input: Vec<f64>,
    output_len: usize,
    input_len: usize,
}

impl Warp {
    /// The warp through the knots `(output[k], input[k])`.
    ///
    /// `output` must be strictly increasing from 0 to `output_len - 1`, `input` non-decreasing from 0 to
    /// `input_len - 1` (both ends fixed), both of the same length, at least 2 knots (1 when both lengths are 1).
    ///
    /// # Errors
    /// [`WarpError::InvalidWarp`] when these conditions do not hold.
    pub fn from_knots(output: Vec<f64>, input: Vec<f64>) -> Result<Warp> {
        let (output_len, input_len) = check_knots(&output, &input)?;
        Ok(Warp {
            output_len,
            input_len,
            output,
            input,
        })
    }

    /// [`Warp::from_knots`] into this warp, reusing its knot buffers: a loop that warps many sequences allocates
    /// nothing once the longest knot list has been seen. On error the warp is left the one-frame identity.
    ///
    /// # Errors
    /// As [`Warp::from_knots`].
    pub fn set_knots(&mut self, output: &[f64], input: &[f64]) -> Result<()> {
        self.assign(output.iter().copied(), input.iter().copied())
    }

    /// Replaces the knots by `output` and `input`, checked as [`Warp::from_knots`] checks them.
    pub(crate) fn assign(
        &mut self,
        output: impl IntoIterator<Item = f64>,
        input: impl IntoIterator<Item = f64>,
    ) -> Result<()> {
        self.output.clear();
        self.output.extend(output);
        self.input.clear();
        self.input.extend(input);
        match check_knots(&self.output, &self.input) {
            Ok((output_len, input_len)) => {
                (self.output_len, self.input_len) = (output_len, input_len);
                Ok(())
            }
            Err(e) => {
                // A warp that maps nothing is no warp: leave a valid one behind.
                self.output.clear();
                self.output.push(0.0);
                self.input.clear();
                self.input.push(0.0);
                (self.output_len, self.input_len) = (1, 1);
                Err(e)
            }
        }
    }

    /// The warp that leaves an `n`-frame sequence as it is.
    ///
    /// # Panics
    /// If `n == 0`.
    pub fn identity(n: usize) -> Warp {
        assert!(n > 0, "a warp needs at least one frame");
        let knots: Vec<f64> = if n == 1 {
            vec![0.0]
        } else {
            vec![0.0, (n - 1) as f64]
        };
        Warp {
            output: knots.clone(),
            input: knots,
            output_len: n,
            input_len: n,
        }
    }

    /// Linear resampling from `input_len` to `output_len` frames.
    ///
    /// # Panics
    /// If either length is 0, or only one of them is 1.
    pub fn linear(output_len: usize, input_len: usize) -> Warp {
        assert!(
            output_len > 1 && input_len > 1 || output_len == 1 && input_len == 1,
            "lengths must allow a map"
        );
        if output_len == 1 {
            return Warp::identity(1);
        }
        Warp {
            output: vec![0.0, (output_len - 1) as f64],
            input: vec![0.0, (input_len - 1) as f64],
            output_len,
            input_len,
        }
    }

    /// Frames of the output (the target's time base).
    pub fn output_len(&self) -> usize {
        self.output_len
    }

    /// Frames of the input the warp reads from.
    pub fn input_len(&self) -> usize {
        self.input_len
    }

    /// The knots: output times and the input times they map to.
    pub fn knots(&self) -> (&[f64], &[f64]) {
        (&self.output, &self.input)
    }

    /// The input time for output time `t` (clamped to the ends).
    pub fn input_time(&self, t: f64) -> f64 {
        interp_knots(&self.output, &self.input, t)
    }

    /// Input time of every output frame, written to `out` (length [`Warp::output_len`]).
    ///
    /// # Panics
    /// If `out.len() != self.output_len()`.
    pub fn input_times_into(&self, out: &mut [f64]) {
        assert_eq!(out.len(), self.output_len, "output buffer length");
        let mut k = 0;
        for (f, slot) in out.iter_mut().enumerate() {
            let t = f as f64;
            while k + 2 < self.output.len() && self.output[k + 1] <= t {
                k += 1;
            }
            *slot = segment_value(&self.output, &self.input, k, t);
        }
    }

    /// Applies the warp to `x` (rows = input frames, columns = channels): a matrix of `output_len` rows, each the
    /// linear interpolation of `x` at that frame's input time.
    ///
    /// # Errors
    /// [`WarpError::FrameMismatch`] when `x` does not have `input_len` rows.
    pub fn apply(&self, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((self.output_len, x.ncols()));
        self.apply_into(x, out.view_mut())?;
        Ok(out)
    }

    /// [`Warp::apply`] into a caller's buffer of shape `output_len × x.ncols()`.
    ///
    /// # Errors
    /// [`WarpError::FrameMismatch`] when `x` does not have `input_len` rows or `out` not `output_len` rows.
    ///
    /// # Panics
    /// If `out` and `x` have different column counts.
    pub fn apply_into(
        &self,
        x: ArrayView2<'_, f64>,
        mut out: ArrayViewMut2<'_, f64>,
    ) -> Result<()> {
        if x.nrows() != self.input_len {
            return Err(WarpError::FrameMismatch {
                expected: self.input_len,
                got: x.nrows(),
            });
        }
        if out.nrows() != self.output_len {
            return Err(WarpError::FrameMismatch {
                expected: self.output_len,
                got: out.nrows(),
            });
        }
        assert_eq!(out.ncols(), x.ncols(), "output and input column counts");
        let mut k = 0;
        for (f, mut row) in out.rows_mut().into_iter().enumerate() {
            let t = f as f64;
            while k + 2 < self.output.len() && self.output[k + 1] <= t {
                k += 1;
            }
            let s = segment_value(&self.output, &self.input, k, t);
            interpolate_row(x, s, &mut row);
        }
        Ok(())
    }

    /// The inverse map: from the input's time base back to the output's. Exact when the input knots are strictly
    /// increasing (always so for COW); where several output knots share one input time (a DTW path that holds a
    /// sample frame), they are merged into one knot at their mean output time.
    pub fn inverse(&self) -> Warp {
        let mut out = Warp {
            output: Vec::with_capacity(self.input.len()),
            input: Vec::with_capacity(self.input.len()),
            output_len: 0,
            input_len: 0,
        };
        self.inverse_into(&mut out);
        out
    }

    /// [`Warp::inverse`] into `out` (the same knots, to the bit), reusing its knot buffers: no allocation once
    /// `out` has held as many knots.
    pub fn inverse_into(&self, out: &mut Warp) {
        out.output.clear();
        out.input.clear();
        let mut i = 0;
        while i < self.input.len() {
            let mut j = i;
            let mut sum = 0.0;
            while j < self.input.len() && self.input[j] == self.input[i] {
                sum += self.output[j];
                j += 1;
            }
            // Ends stay fixed: a run at either end maps to that end, not to the run's mean (the first run to
            // the start, also when it is the only one: the whole output on one input frame).
            let t = if i == 0 {
                0.0
            } else if j == self.input.len() {
                self.output[j - 1]
            } else {
                sum / (j - i) as f64
            };
            out.output.push(self.input[i]);
            out.input.push(t);
            i = j;
        }
        out.output_len = self.input_len;
        out.input_len = self.output_len;
    }
}

/// The output and input lengths of the warp through these knots, if they form one ([`Warp::from_knots`]'s rules).
fn check_knots(output: &[f64], input: &[f64]) -> Result<(usize, usize)> {
    let bad = |reason| Err(WarpError::InvalidWarp { reason });
    if output.len() != input.len() || output.is_empty() {
        return bad("knot lists must be non-empty and of equal length");
    }
    if output.iter().chain(input).any(|v| !v.is_finite()) {
        return bad("knots must be finite");
    }
    if output[0] != 0.0 || input[0] != 0.0 {
        return bad("the first knot must be (0, 0)");
    }
    if output.windows(2).any(|w| w[1] <= w[0]) {
        return bad("output knots must be strictly increasing");
    }
    if input.windows(2).any(|w| w[1] < w[0]) {
        return bad("input knots must be non-decreasing");
    }
    let (last_out, last_in) = (output[output.len() - 1], input[input.len() - 1]);
    if last_out.fract() != 0.0 || last_in.fract() != 0.0 {
        return bad("the last knot must be at whole frames");
    }
    Ok((last_out as usize + 1, last_in as usize + 1))
}

/// Value at `t` of the knot segment `k`, k+1.
#[inline]
fn segment_value(xs: &[f64], ys: &[f64], k: usize, t: f64) -> f64 {
    if xs.len() == 1 {
        return ys[0];
    }
    let (x0, x1, y0, y1) = (xs[k], xs[k + 1], ys[k], ys[k + 1]);
    if t >= x1 {
        return y1;
    }
    if t <= x0 {
        return y0;
    }
    y0 + (t - x0) * (y1 - y0) / (x1 - x0)
}

fn interp_knots(xs: &[f64], ys: &[f64], t: f64) -> f64 {
    let k = xs
        .partition_point(|&x| x <= t)
        .saturating_sub(1)
        .min(xs.len().saturating_sub(2));
    segment_value(xs, ys, k, t)
}

/// Writes the row of `x` at fractional frame `s` (linear interpolation) into `row`.
#[inline]
fn interpolate_row(x: ArrayView2<'_, f64>, s: f64, row: &mut ndarray::ArrayViewMut1<'_, f64>) {
    let last = x.nrows() - 1;
    let i0 = (s.floor().max(0.0) as usize).min(last);
    let w = s - i0 as f64;
    if w == 0.0 || i0 == last {
        row.assign(&x.row(i0));
    } else {
        let (a, b) = (x.row(i0), x.row(i0 + 1));
        let lerp = |(o, (&u, &v)): (&mut f64, (&f64, &f64))| *o = u + w * (v - u);
        // Contiguous rows as slices, so that the loop vectorises; any layout otherwise.
        match (row.as_slice_mut(), a.as_slice(), b.as_slice()) {
            (Some(o), Some(a), Some(b)) => o.iter_mut().zip(a.iter().zip(b)).for_each(lerp),
            _ => row.iter_mut().zip(a.iter().zip(b.iter())).for_each(lerp),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn identity_and_linear_apply() {
        let x = array![[0.0, 10.0], [1.0, 11.0], [2.0, 12.0]];
        assert_eq!(Warp::identity(3).apply(x.view()).unwrap(), x);
        let y = Warp::linear(5, 3).apply(x.view()).unwrap();
        assert_eq!(y.column(0).to_vec(), vec![0.0, 0.5, 1.0, 1.5, 2.0]);
    }

    #[test]
    fn inverse_of_strict_map_round_trips() {
        let w = Warp::from_knots(vec![0.0, 4.0, 9.0], vec![0.0, 6.0, 12.0]).unwrap();
        let inv = w.inverse();
        assert_eq!((inv.output_len(), inv.input_len()), (13, 10));
        for t in 0..10 {
            let s = w.input_time(t as f64);
            assert!((inv.input_time(s) - t as f64).abs() < 1e-12);
        }
    }

    /// `inverse_into` gives `inverse`'s warp whatever its `out` held before: a map that holds an input frame
    /// (merged into one knot), a strict one, and one onto a single input frame, through one reused `out`, in
    /// both orders.
    #[test]
    fn inverse_into_gives_inverse_through_one_reused_warp() {
        let maps = [
            Warp::from_knots(vec![0.0, 2.0, 3.0, 5.0, 8.0], vec![0.0, 2.0, 2.0, 4.0, 6.0]).unwrap(),
            Warp::from_knots(vec![0.0, 4.0, 9.0], vec![0.0, 6.0, 12.0]).unwrap(),
            Warp::from_knots(vec![0.0, 4.0], vec![0.0, 0.0]).unwrap(),
        ];
        let mut out = Warp::identity(1);
        for w in maps.iter().chain(maps.iter().rev()) {
            w.inverse_into(&mut out);
            assert_eq!(out, w.inverse());
        }
        // The held frame 2 (outputs 2 and 3) is one knot at their mean, 2.5.
        assert_eq!(
            maps[0].inverse().knots(),
            (&[0.0, 2.0, 4.0, 6.0][..], &[0.0, 2.5, 5.0, 8.0][..])
        );
        assert_eq!(maps[2].inverse().knots(), (&[0.0][..], &[0.0][..]));
    }

    #[test]
    fn bad_knots_are_errors() {
        let reason = |output, input| match Warp::from_knots(output, input) {
            Err(WarpError::InvalidWarp { reason }) => reason,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            reason(vec![0.0, 0.0], vec![0.0, 1.0]),
            "output knots must be strictly increasing"
        );
        assert_eq!(
            reason(vec![0.0, 2.0], vec![0.0, 1.5]),
            "the last knot must be at whole frames"
        );
        assert_eq!(
            reason(vec![1.0, 2.0], vec![0.0, 1.0]),
            "the first knot must be (0, 0)"
        );
    }
}
