//! COW's segmentation: segment boundaries of both sequences and the range each sample boundary may move in.

use crate::error::{Result, WarpError};

/// Boundaries and their admissible ranges, for one (target length, sample length) pair.
#[derive(Debug, Clone, Default)]
pub(crate) struct Segmentation {
    /// Target boundaries, `N + 1` of them, from 0 to `n_T - 1`.
    pub target: Vec<usize>,
    /// The sample's unwarped boundaries, from 0 to `n_X - 1`.
    pub sample: Vec<usize>,
    /// Lowest admissible position of each sample boundary.
    pub lo: Vec<usize>,
    /// Highest admissible position of each sample boundary.
    pub hi: Vec<usize>,
}

/// The settings that fix a segmentation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SegmentSpec {
    pub segment: usize,
    pub slack: usize,
    pub split_remainder: bool,
    pub band: Option<usize>,
}

impl Segmentation {
    /// Fills `self` for target length `n_t` and sample length `n_x` (both ≥ 2), reusing its vectors.
    ///
    /// `N = ⌊(n_T−1)/(m−1)⌋` segments sharing boundaries, or in split-remainder mode `N = ⌊(n_T−1)/m⌋` (`m`, not
    /// `m−1`, as `cow.m`'s `Options(3)` branch has it) with each sequence's own interval length `L = ⌊(n−1)/N⌋`.
    /// The true remainder goes to the last segment of each sequence (`cow.m` adds `(n−1) mod L` instead, which is
    /// short of the end when the remainder exceeds `L` in split-remainder mode, e.g. n_X = 34, N = 7, L = 4).
    pub fn plan(&mut self, spec: SegmentSpec, n_t: usize, n_x: usize) -> Result<()> {
        let SegmentSpec {
            segment: m,
            slack: t,
            split_remainder,
            band,
        } = spec;
        if m > n_t.min(n_x) {
            return Err(WarpError::SegmentTooLong {
                segment: m,
                frames: n_t.min(n_x),
            });
        }
        let (n_seg, len_t, len_x) = if split_remainder {
            let n_seg = (n_t - 1) / m;
            if n_seg == 0 {
                // Only when n_T = m: cow.m would divide by zero.
                return Err(WarpError::SegmentTooLong {
                    segment: m,
                    frames: n_t,
                });
            }
            (n_seg, (n_t - 1) / n_seg, (n_x - 1) / n_seg)
        } else {
            let n_seg = (n_t - 1) / (m - 1);
            let n_seg_x = (n_x - 1) / (m - 1);
            if n_seg_x != n_seg {
                return Err(WarpError::SegmentCountMismatch {
                    target: n_seg,
                    sample: n_seg_x,
                    segment: m,
                });
            }
            (n_seg, m - 1, m - 1)
        };
        let shortest = len_t.min(len_x);
        if shortest <= t + 2 {
            return Err(WarpError::SlackTooLarge {
                slack: t,
                segment_intervals: shortest,
            });
        }
        fill_bounds(&mut self.target, n_seg, len_t, n_t);
        fill_bounds(&mut self.sample, n_seg, len_x, n_x);
        self.lo.clear();
        self.hi.clear();
        for (k, &b) in self.sample.iter().enumerate() {
            let reach = t * k.min(n_seg - k);
            let (mut lo, mut hi) = (b - reach, b + reach);
            if let Some(band) = band {
                // The band is measured from the straight line between the fixed ends.
                let line = self.target[k] as f64 * (n_x - 1) as f64 / (n_t - 1) as f64;
                lo = lo.max((line - band as f64).ceil().max(0.0) as usize);
                hi = hi.min((line + band as f64).floor() as usize);
                if lo > hi {
                    return Err(WarpError::BandTooNarrow {
                        band,
                        target: n_t,
                        sample: n_x,
                    });
                }
            }
            self.lo.push(lo);
            self.hi.push(hi);
        }
        Ok(())
    }

    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.target.len() - 1
    }
}

fn fill_bounds(out: &mut Vec<usize>, n_seg: usize, len: usize, n: usize) {
    out.clear();
    out.extend((0..n_seg).map(|k| k * len));
    out.push(n - 1);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(segment: usize, slack: usize, split_remainder: bool) -> SegmentSpec {
        SegmentSpec {
            segment,
            slack,
            split_remainder,
            band: None,
        }
    }

    #[test]
    fn remainder_goes_to_last_segment() {
        let mut s = Segmentation::default();
        s.plan(spec(25, 5, false), 212, 212).unwrap();
        assert_eq!(s.target, vec![0, 24, 48, 72, 96, 120, 144, 168, 211]);
        assert_eq!((s.lo[1], s.hi[1]), (19, 29));
        assert_eq!((s.lo[8], s.hi[8]), (211, 211));
    }

    /// Issue 3: split-remainder mode must use the true remainder (cow.m would stop the sample at frame 29:
    /// 28 + 33 mod 4). Issue 14 item 8: N = ⌊30/4⌋ = 7 segments there, as in cow.m, not ⌊30/3⌋ = 10.
    #[test]
    fn split_remainder_reaches_the_end() {
        let mut s = Segmentation::default();
        s.plan(spec(4, 0, true), 31, 34).unwrap();
        assert_eq!(s.segments(), 7);
        assert_eq!(s.target, vec![0, 4, 8, 12, 16, 20, 24, 30]);
        assert_eq!(s.sample, vec![0, 4, 8, 12, 16, 20, 24, 33]);
    }

    #[test]
    fn split_remainder_needs_one_more_point_than_a_segment() {
        let mut s = Segmentation::default();
        assert!(matches!(
            s.plan(spec(8, 2, true), 8, 12),
            Err(WarpError::SegmentTooLong {
                segment: 8,
                frames: 8
            })
        ));
        s.plan(spec(8, 2, true), 9, 12).unwrap();
        assert_eq!(s.segments(), 1);
    }

    #[test]
    fn typed_errors() {
        let mut s = Segmentation::default();
        assert!(matches!(
            s.plan(spec(5, 3, false), 50, 50),
            Err(WarpError::SlackTooLarge { .. })
        ));
        assert!(matches!(
            s.plan(spec(10, 2, false), 50, 80),
            Err(WarpError::SegmentCountMismatch { .. })
        ));
        assert!(matches!(
            s.plan(spec(60, 2, false), 50, 80),
            Err(WarpError::SegmentTooLong { .. })
        ));
    }
}
