//! Parameters of gait-cycle detection.

use serde::{Deserialize, Serialize};

use crate::{MocapError, Result};

/// The longest duration, in seconds, any cycle-detection setting may have (the longest cycle, the floor window):
/// a minute, far beyond any gait cycle, and small enough that the windows it sizes stay small.
pub const MAX_SECONDS: f64 = 60.0;

/// Parameters of [`detect_cycles`](super::detect_cycles) and [`segment`](super::segment).
///
/// Every threshold is relative to the take itself (its own foot-height range, foot speeds and walking speed), so
/// one set of defaults serves takes in centimetres or metres, at 30 or 120 fps, slow or fast.
///
/// Equality compares the settings, not how they were chosen: the record of whether the up axis was set
/// ([`CycleParams::given_up_axis`]) is not stored in model files and not compared.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CycleParams {
    pub(super) left_foot: Option<String>,
    pub(super) up_axis: usize,
    /// Whether `up_axis` was set with [`CycleParams::up_axis`] rather than left at its default.
    #[serde(skip)]
    pub(super) up_axis_given: bool,
    pub(super) smoothing_s: f64,
    pub(super) height_fraction: f64,
    pub(super) floor_window_s: f64,
    pub(super) foot_speed_fraction: f64,
    pub(super) min_stance_s: f64,
    pub(super) slow_fraction: f64,
    pub(super) length_tolerance: f64,
    pub(super) min_cycle_s: f64,
    pub(super) max_cycle_s: f64,
}

impl Default for CycleParams {
    fn default() -> Self {
        Self {
            left_foot: None,
            up_axis: 1,
            up_axis_given: false,
            smoothing_s: 0.1,
            height_fraction: 0.25,
            floor_window_s: 1.5,
            foot_speed_fraction: 0.25,
            min_stance_s: 0.1,
            slow_fraction: 0.75,
            length_tolerance: 0.2,
            min_cycle_s: 0.4,
            max_cycle_s: 3.0,
        }
    }
}

impl PartialEq for CycleParams {
    fn eq(&self, other: &Self) -> bool {
        // Every setting but `up_axis_given` (see the type's documentation).
        let Self {
            left_foot,
            up_axis,
            up_axis_given: _,
            smoothing_s,
            height_fraction,
            floor_window_s,
            foot_speed_fraction,
            min_stance_s,
            slow_fraction,
            length_tolerance,
            min_cycle_s,
            max_cycle_s,
        } = self;
        *left_foot == other.left_foot
            && *up_axis == other.up_axis
            && *smoothing_s == other.smoothing_s
            && *height_fraction == other.height_fraction
            && *floor_window_s == other.floor_window_s
            && *foot_speed_fraction == other.foot_speed_fraction
            && *min_stance_s == other.min_stance_s
            && *slow_fraction == other.slow_fraction
            && *length_tolerance == other.length_tolerance
            && *min_cycle_s == other.min_cycle_s
            && *max_cycle_s == other.max_cycle_s
    }
}

impl CycleParams {
    /// The default parameters.
    pub fn new() -> Self {
        Self::default()
    }

    /// The joint whose strikes delimit cycles (its own name, exactly as in the file). Default: found from the
    /// joint names (`Foot_L`, `LeftFoot`, `lfoot`, `l_foot`, `LeftAnkle`, ..., ignoring case, separators and a
    /// `namespace:` prefix).
    pub fn left_foot(mut self, name: impl Into<String>) -> Self {
        self.left_foot = Some(name.into());
        self
    }

    /// The vertical axis of the world: 0 = x, 1 = y, 2 = z. Default 1 (Y up, as in BVH files); a style model
    /// left at the default detects it from its training takes instead (see
    /// `motionstyle_pipeline::StyleModelParams::with_detected_up`).
    pub fn up_axis(mut self, axis: usize) -> Self {
        self.up_axis = axis;
        self.up_axis_given = true;
        self
    }

    /// The up axis when it was set with [`CycleParams::up_axis`], `None` when it is the default (1). Not kept
    /// in model files: a model's stored settings are taken as given.
    pub fn given_up_axis(&self) -> Option<usize> {
        self.up_axis_given.then_some(self.up_axis)
    }

    /// The vertical axis used: 0 = x, 1 = y, 2 = z.
    pub fn up(&self) -> usize {
        self.up_axis
    }

    /// Width in seconds of the moving average applied to positions before differencing. Default 0.1 s.
    pub fn smoothing(mut self, seconds: f64) -> Self {
        self.smoothing_s = seconds;
        self
    }

    /// A foot is low when its height above the local floor is below its take's 5th percentile plus this fraction
    /// of the range between its 5th and 95th percentiles. Default 0.25.
    pub fn height_fraction(mut self, f: f64) -> Self {
        self.height_fraction = f;
        self
    }

    /// Width in seconds of the window in which the foot's lowest height is taken as the local floor, so that a
    /// drifting capture or a sloping floor does not hide stances. It must be longer than a swing phase (about
    /// 40 % of a cycle). Default 1.5 s.
    pub fn floor_window(mut self, seconds: f64) -> Self {
        self.floor_window_s = seconds;
        self
    }

    /// A foot is still when its horizontal speed is below this fraction of its take's 90th-percentile speed
    /// (the speed of a swing). Default 0.25.
    pub fn foot_speed_fraction(mut self, f: f64) -> Self {
        self.foot_speed_fraction = f;
        self
    }

    /// Shortest stance, in seconds: shorter low-and-still spells are noise, and shorter interruptions of a stance
    /// are closed. Default 0.1 s.
    pub fn min_stance(mut self, seconds: f64) -> Self {
        self.min_stance_s = seconds;
        self
    }

    /// Start and stop cycles are dropped when the body's mean horizontal speed over the cycle is below this
    /// fraction of the median speed of the take's cycles. Default 0.75. Takes walked in place (median speed
    /// below 5 % of a leg length per second) skip this test.
    pub fn slow_fraction(mut self, f: f64) -> Self {
        self.slow_fraction = f;
        self
    }

    /// Cycles whose length differs from the median length of the kept cycles by more than this fraction of it are
    /// dropped (repeated until all agree). Default 0.2.
    pub fn length_tolerance(mut self, f: f64) -> Self {
        self.length_tolerance = f;
        self
    }

    /// Plausible cycle durations in seconds; cycles outside are dropped, and the hip-angle fallback searches
    /// periods in this range. Default 0.4..3.0 s.
    pub fn cycle_duration(mut self, min_s: f64, max_s: f64) -> Self {
        self.min_cycle_s = min_s;
        self.max_cycle_s = max_s;
        self
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] naming the first parameter out of its range: `up_axis` > 2, a negative or
    /// non-finite smoothing or stance length, a fraction outside [0, 1] (`length_tolerance` outside (0, 1)),
    /// cycle durations that are not `0 < min < max ≤` [`MAX_SECONDS`], a smoothing or stance longer than the
    /// longest cycle, or a floor window outside (0, [`MAX_SECONDS`]].
    pub fn check(&self) -> Result<()> {
        let bad =
            |name: &'static str, reason: String| Err(MocapError::InvalidParameter { name, reason });
        if self.up_axis > 2 {
            return bad(
                "up_axis",
                format!("must be 0, 1 or 2, got {}", self.up_axis),
            );
        }
        for (name, v) in [
            ("smoothing", self.smoothing_s),
            ("min_stance", self.min_stance_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    name,
                    format!("must be a non-negative number of seconds, got {v}"),
                );
            }
        }
        for (name, v) in [
            ("height_fraction", self.height_fraction),
            ("foot_speed_fraction", self.foot_speed_fraction),
            ("slow_fraction", self.slow_fraction),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad(name, format!("must lie in [0, 1], got {v}"));
            }
        }
        if !(self.length_tolerance > 0.0 && self.length_tolerance < 1.0) {
            return bad(
                "length_tolerance",
                format!("must lie in (0, 1), got {}", self.length_tolerance),
            );
        }
        if !(self.min_cycle_s > 0.0
            && self.min_cycle_s < self.max_cycle_s
            && self.max_cycle_s.is_finite())
        {
            return bad(
                "cycle_duration",
                format!(
                    "needs 0 < min < max, got {}..{}",
                    self.min_cycle_s, self.max_cycle_s
                ),
            );
        }
        // Upper bounds: these durations size moving windows and period searches (frames = seconds × fps), and a
        // model file may carry any number; a minute is far beyond any gait cycle (0.4-3 s by default).
        if self.max_cycle_s > MAX_SECONDS {
            return bad(
                "cycle_duration",
                format!(
                    "the longest cycle must be at most {MAX_SECONDS} s, got {}",
                    self.max_cycle_s
                ),
            );
        }
        for (name, v) in [
            ("smoothing", self.smoothing_s),
            ("min_stance", self.min_stance_s),
        ] {
            // A smoothing window or a stance longer than the longest cycle would average or hold whole cycles.
            if v > self.max_cycle_s {
                return bad(
                    name,
                    format!(
                        "must be at most the longest cycle ({} s), got {v}",
                        self.max_cycle_s
                    ),
                );
            }
        }
        if !(self.floor_window_s > 0.0 && self.floor_window_s <= MAX_SECONDS) {
            return bad(
                "floor_window",
                format!(
                    "must lie in (0, {MAX_SECONDS}] s, got {}",
                    self.floor_window_s
                ),
            );
        }
        if self.left_foot.as_deref() == Some("") {
            return bad("left_foot", "is empty".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rejected(p: CycleParams) -> &'static str {
        match p.check() {
            Err(MocapError::InvalidParameter { name, .. }) => name,
            other => panic!("expected a rejection, got {other:?}"),
        }
    }

    /// Issue 14: durations size windows, so they are bounded above as well as below.
    #[test]
    fn durations_are_bounded() {
        let d = CycleParams::default;
        assert!(d().check().is_ok());
        assert!(d().cycle_duration(0.4, MAX_SECONDS).check().is_ok());
        assert!(d().smoothing(3.0).min_stance(3.0).check().is_ok());
        assert_eq!(rejected(d().cycle_duration(0.4, 61.0)), "cycle_duration");
        assert_eq!(rejected(d().smoothing(1e12)), "smoothing");
        assert_eq!(rejected(d().min_stance(3.5)), "min_stance");
        assert_eq!(rejected(d().floor_window(0.0)), "floor_window");
        assert_eq!(rejected(d().floor_window(1e300)), "floor_window");
        assert_eq!(rejected(d().floor_window(f64::NAN)), "floor_window");
    }
}
