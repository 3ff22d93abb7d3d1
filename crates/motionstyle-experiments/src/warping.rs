//! One matrix time-warped onto another with COW or DTW, and timed: the job of `motionstyle warp`.
//!
//! What [`warp_matrices`] returns besides its report: the sample on the target's time base (as many rows as the
//! target). For COW, each sample segment resampled linearly onto its target segment; for DTW, the sample read,
//! for each target frame, at the mean of the sample frames the optimal path matches to it (linear interpolation
//! between frames).
//!
//! What [`WarpJob::repeat`] times (`seconds_per_call`, the median of N in-process runs after the first): for COW
//! the whole warp (boundaries, benefit and the warped sample); for DTW the distance, as dtaidistance's
//! `distance_fast` computes it (the path, when asked for, is computed once outside the timing).

use std::num::NonZeroUsize;
use std::time::Instant;

use motionstyle_pipeline::StyleModelParams;
use motionstyle_warp::{Centering, Cow, Dtw};
use ndarray::{Array2, ArrayView2};
use serde_json::{Value, json};

use crate::error::{ExperimentsError, Result};

/// The most `repeat` runs (the timings are kept in memory to take their median).
pub const MAX_REPEAT: usize = 1_000_000;

/// Warping method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Correlation optimised warping (the paper's CoTW).
    Cow,
    /// Dynamic time warping.
    Dtw,
}

/// What to warp and how: the flags of `motionstyle warp`.
#[derive(Clone, Debug)]
pub struct WarpJob {
    /// The method.
    pub method: Method,
    /// COW segment length in points; `None`: the smallest valid one ≥ target frames / 8 (training's rule).
    pub segment: Option<usize>,
    /// COW slack in frames.
    pub slack: usize,
    /// COW correlation power.
    pub power: i32,
    /// COW segment centring.
    pub centering: Centering,
    /// COW split-remainder mode.
    pub split_remainder: bool,
    /// COW boundaries within B frames of the diagonal; DTW cells with |i − j| ≤ B. A band at least as long as the
    /// longer sequence is no band.
    pub band: Option<usize>,
    /// Time this many more runs (at most [`MAX_REPEAT`]).
    pub repeat: Option<NonZeroUsize>,
    /// DTW: put the path in the report.
    pub path: bool,
    /// Return the warped sample (DTW computes the path for it).
    pub warped: bool,
}

/// The band to plan with: a band at least as long as the longer sequence admits every cell (|i − j| < that
/// length) and every COW boundary, so it is no band; saying so keeps a huge band out of the index arithmetic.
fn effective_band(
    band: Option<usize>,
    t: ArrayView2<'_, f64>,
    s: ArrayView2<'_, f64>,
) -> Option<usize> {
    band.filter(|&b| b < t.nrows().max(s.nrows()))
}

/// Warps `s` (the sample) onto `t` (the target), both frames × channels: the report (COW: `target_boundaries`,
/// `sample_boundaries`, `benefit`, `segment`, `slack`; DTW: `distance`, `cells` and the `path` when asked; then
/// `repeat`, `seconds_per_call` and `timed` when timed; and `method`) and, for COW or when asked, the sample on
/// the target's time base.
///
/// # Errors
/// [`ExperimentsError::Step`] (`COW parameters`, `COW`, `DTW`) around the warping crate's errors, which say what
/// does not fit; a warp that cannot be applied.
pub fn warp_matrices(
    job: &WarpJob,
    t: ArrayView2<'_, f64>,
    s: ArrayView2<'_, f64>,
) -> Result<(Value, Option<Array2<f64>>)> {
    let (mut report, warped) = match job.method {
        Method::Cow => cow(job, t, s)?,
        Method::Dtw => dtw(job, t, s)?,
    };
    report["method"] = json!(match job.method {
        Method::Cow => "cow",
        Method::Dtw => "dtw",
    });
    Ok((report, warped))
}

/// The report of [`warp_matrices`] as text: one `key: value` line per entry (the JSON value), the path left
/// out.
pub fn report_text(report: &Value) -> String {
    let mut text = String::new();
    for (k, v) in report.as_object().into_iter().flatten() {
        if k != "path" {
            text.push_str(&format!("{k}: {v}\n"));
        }
    }
    text
}

fn step(what: &str) -> impl FnOnce(motionstyle_warp::WarpError) -> ExperimentsError {
    move |e| ExperimentsError::from(e).in_step(what)
}

fn cow(
    job: &WarpJob,
    t: ArrayView2<'_, f64>,
    s: ArrayView2<'_, f64>,
) -> Result<(Value, Option<Array2<f64>>)> {
    // The library's rule for the default segment (training's: the smallest valid one ≥ frames / 8).
    let segment = job.segment.unwrap_or_else(|| {
        StyleModelParams::new()
            .slack(job.slack)
            .warp_plan(t.nrows())
            .segment
    });
    let mut cow = Cow::params(segment, job.slack)
        .power(job.power)
        .centering(job.centering)
        .split_remainder(job.split_remainder)
        .band(effective_band(job.band, t, s))
        .check()
        .map_err(step("COW parameters"))?;
    let mut fit = cow.align(t, s).map_err(step("COW"))?;
    let mut warped = fit.warp()?.apply(s)?;
    let mut report = json!({
        "target_boundaries": fit.target_boundaries,
        "sample_boundaries": fit.sample_boundaries,
        "benefit": fit.benefit,
        "segment": segment,
        "slack": job.slack,
    });
    if let Some(n) = job.repeat {
        let secs = median_time(n, || {
            cow.align_into(t, s, &mut fit)?;
            fit.warp()?.apply_into(s, warped.view_mut())?;
            Ok(())
        })?;
        add_timing(&mut report, n, secs, "align+apply");
    }
    Ok((report, Some(warped)))
}

fn dtw(
    job: &WarpJob,
    t: ArrayView2<'_, f64>,
    s: ArrayView2<'_, f64>,
) -> Result<(Value, Option<Array2<f64>>)> {
    let mut dtw = Dtw::params().band(effective_band(job.band, t, s)).check()?;
    let (mut report, warped) = if job.path || job.warped {
        let a = dtw.align(t, s).map_err(step("DTW"))?;
        let path: Vec<[usize; 2]> = a.path.iter().map(|&(i, j)| [i, j]).collect();
        let mut r = json!({ "distance": a.distance });
        if job.path {
            r["path"] = json!(path);
        }
        let warped = if job.warped {
            Some(a.warp()?.apply(s)?)
        } else {
            None
        };
        (r, warped)
    } else {
        let d = dtw.distance(t, s).map_err(step("DTW"))?;
        (json!({ "distance": d }), None)
    };
    report["cells"] = json!(dtw.cells(t.nrows(), s.nrows())?);
    if let Some(n) = job.repeat {
        let secs = median_time(n, || {
            std::hint::black_box(dtw.distance(t, s)?);
            Ok(())
        })?;
        add_timing(&mut report, n, secs, "distance");
    }
    Ok((report, warped))
}

fn add_timing(report: &mut Value, n: NonZeroUsize, secs: f64, what: &str) {
    report["repeat"] = json!(n.get());
    report["seconds_per_call"] = json!(secs);
    report["timed"] = json!(what);
}

/// Median wall time of `n` calls (at most [`MAX_REPEAT`]).
fn median_time(
    n: NonZeroUsize,
    mut f: impl FnMut() -> motionstyle_warp::Result<()>,
) -> Result<f64> {
    let n = n.get().min(MAX_REPEAT);
    let mut times = Vec::with_capacity(n);
    for _ in 0..n {
        let start = Instant::now();
        f()?;
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    // n ≥ 1: the middle element exists.
    Ok(times[times.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(method: Method) -> WarpJob {
        WarpJob {
            method,
            segment: None,
            slack: 2,
            power: 1,
            centering: Centering::PerChannel,
            split_remainder: false,
            band: None,
            repeat: None,
            path: true,
            warped: true,
        }
    }

    fn wave(n: usize, rate: f64) -> Array2<f64> {
        Array2::from_shape_fn((n, 2), |(i, c)| ((i as f64) * rate + c as f64).sin())
    }

    #[test]
    fn a_sample_lands_on_the_target_time_base() {
        let (t, s) = (wave(40, 0.2), wave(40, 0.23));
        let (report, warped) = warp_matrices(&job(Method::Cow), t.view(), s.view()).unwrap();
        assert_eq!(report["method"], "cow");
        // Training's rule for the default segment.
        let segment = StyleModelParams::new().slack(2).warp_plan(40).segment;
        assert_eq!(report["segment"], segment);
        assert_eq!(warped.unwrap().dim(), (40, 2));
        let (t, s) = (wave(30, 0.2), wave(22, 0.27));
        let mut j = job(Method::Dtw);
        j.repeat = NonZeroUsize::new(3);
        let (report, warped) = warp_matrices(&j, t.view(), s.view()).unwrap();
        assert_eq!(report["method"], "dtw");
        assert_eq!(report["repeat"], 3);
        assert_eq!(report["cells"], 30 * 22);
        let path = report["path"].as_array().unwrap();
        assert_eq!(path.first().unwrap(), &json!([0, 0]));
        assert_eq!(path.last().unwrap(), &json!([29, 21]));
        assert_eq!(warped.unwrap().dim(), (30, 2));
        // Without the path nor the warped sample: the distance alone, the same.
        j.path = false;
        j.warped = false;
        let (alone, none) = warp_matrices(&j, t.view(), s.view()).unwrap();
        assert!(none.is_none() && alone.get("path").is_none());
        assert_eq!(alone["distance"], report["distance"]);
    }

    #[test]
    fn a_warp_that_does_not_fit_is_told_in_its_step() {
        let (t, s) = (wave(60, 0.2), wave(47, 0.2));
        match warp_matrices(&job(Method::Cow), t.view(), s.view()) {
            Err(ExperimentsError::Step { step, source }) => {
                assert_eq!(step, "COW");
                assert!(matches!(*source, ExperimentsError::Warp(_)), "{source:?}");
            }
            other => panic!("{other:?}"),
        }
    }
}
