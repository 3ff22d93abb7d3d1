//! Gait cycles found online: the strikes of [`super::segment`] from past frames only, one frame at a time.
//!
//! A live source (a game's locomotion controller) gives one pose per frame and cannot wait for the take's end.
//! [`OnlineCycles`] follows the offline method step for step, each step made causal:
//!
//! - **Signals.** The same foot points (the left foot joint, everything below it, their End Sites), the same
//!   centred smoothing and central-difference speed. A centred window needs `half` frames after the one it
//!   smooths, and the speed one more, so the signals of frame `f` are known when frame `f + half + 1` arrives.
//!   A pushed frame places only the foot points and their ancestors; the body's centroid (the mean of all
//!   joints, for the start-and-stop rule) is only needed at strikes, so it is computed from the last frames
//!   kept once a strike is known.
//! - **Floor.** The offline floor is the lowest foot height within ±`floor_window / 2` of each frame; online it is
//!   the lowest over the same window length ending at the frame.
//! - **Thresholds.** Offline, the contact thresholds are quantiles over the whole take (5 % and 95 % of the height
//!   above the floor, 90 % of the ankle's speed); online over the frames of the last [`HISTORY_SECONDS`],
//!   recomputed every [`REFRESH_SECONDS`].
//! - **Strikes.** A contact (low and still) that has lasted `min_stance` frames, gaps shorter than that closed, is
//!   a strike at its first frame: known `min_stance − 1` frames after it, plus the signals' delay.
//! - **Drop rules.** Duration bounds as offline; the start-and-stop rule compares a cycle's speed with the median
//!   of the last [`RECENT_CYCLES`] accepted cycles instead of the take's, and the length rule its length with the
//!   median of the last [`RECENT_CYCLES`] cycles of a plausible duration, accepted or not (a first cycle is judged
//!   by its duration only). Offline, the length median is the take's, so one odd cycle cannot move it; online,
//!   a median of accepted cycles alone would let one spurious strike early in a walk (thresholds still settling)
//!   make its short cycle the measure that every real cycle after it fails. Counting the dropped ones, the real
//!   length takes the median back within a cycle or two.
//!
//! The hip-flexion fallback of the offline method (for clips whose feet give no cycle) is not followed: a live
//! walk either strikes the floor or has no cycle. Pushing a frame allocates nothing.

use ndarray::ArrayView1;

use super::detect::{far_in_length, implausible_duration, walks};
use super::{Cycle, CycleParams, DropReason, names};
use crate::fk::{FkBuffer, ForwardKinematics, PointKind};
use crate::{MocapError, Result, Skeleton};

/// Seconds of past frames the contact thresholds are computed over.
pub const HISTORY_SECONDS: f64 = 5.0;
/// Seconds between two updates of the contact thresholds.
pub const REFRESH_SECONDS: f64 = 0.25;
/// Cycles the start-and-stop rule (accepted ones) and the length rule (of a plausible duration) compare a new
/// cycle with.
pub const RECENT_CYCLES: usize = 5;

/// What a pushed frame revealed: a strike, and the cycle it closes with its verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strike {
    /// The frame of the strike (the first frame of the contact).
    pub frame: usize,
    /// The candidate cycle from the previous strike to this one, when there was one, and why it was dropped
    /// (`None`: kept).
    pub cycle: Option<(Cycle, Option<DropReason>)>,
}

/// The median of `value` over the values `ring` holds (at most [`RECENT_CYCLES`]), `None` when it holds none.
fn ring_median<T: Copy + Default>(ring: &Ring<T>, value: impl Fn(&T) -> f64) -> Option<f64> {
    let held = ring.held();
    if held.is_empty() {
        return None;
    }
    let mut v = [0.0; RECENT_CYCLES];
    let n = held.len().min(RECENT_CYCLES);
    for (k, i) in held.take(n).enumerate() {
        v[k] = value(&ring.at(i));
    }
    Some(crate::signal::quantile(&mut v[..n], 0.5))
}

/// A fixed-capacity ring of values, oldest first: pushing past the capacity forgets the oldest.
///
/// The storage is a power of two at least the capacity, so that a value's slot is a mask of its index (a
/// division per read was a measurable share of a push); the capacity alone says what is held.
#[derive(Clone, Debug)]
struct Ring<T> {
    data: Vec<T>,
    cap: usize,
    /// `data.len() − 1`.
    mask: usize,
    /// Values pushed in all (the next value's index).
    pushed: usize,
}

impl<T: Copy + Default> Ring<T> {
    fn new(cap: usize) -> Self {
        let len = cap.max(1).next_power_of_two();
        Self {
            data: vec![T::default(); len],
            cap: cap.max(1),
            mask: len - 1,
            pushed: 0,
        }
    }

    fn push(&mut self, v: T) {
        let at = self.pushed & self.mask;
        self.data[at] = v;
        self.pushed += 1;
    }

    /// The value pushed as number `i` (still held).
    fn at(&self, i: usize) -> T {
        debug_assert!(i < self.pushed && i + self.cap >= self.pushed);
        self.data[i & self.mask]
    }

    /// Indices of the values held.
    fn held(&self) -> std::ops::Range<usize> {
        self.pushed.saturating_sub(self.cap)..self.pushed
    }

    /// The value the next push forgets, when the ring is full.
    fn leaving(&self) -> Option<T> {
        (self.pushed >= self.cap).then(|| self.at(self.pushed - self.cap))
    }
}

/// The last values pushed (a [`Ring`] of them) and the same values sorted by [`f64::total_cmp`], kept in step, so
/// that their quantiles are lookups ([`crate::signal::quantile_sorted`]): selecting them anew at every threshold
/// update was a measurable share of a push. A push costs two binary searches and a shift of the sorted values
/// between the leaving one's place and the coming one's; the storage is reserved at creation.
#[derive(Clone, Debug)]
struct SortedWindow {
    recent: Ring<f64>,
    sorted: Vec<f64>,
}

impl SortedWindow {
    fn new(cap: usize) -> Self {
        Self {
            recent: Ring::new(cap),
            sorted: Vec::with_capacity(cap.max(1)),
        }
    }

    /// Adds `coming`; the oldest value leaves once the window is full.
    fn push(&mut self, coming: f64) {
        let v = &mut self.sorted;
        // Values not above `coming` (a prefix).
        let j = v.partition_point(|x| x.total_cmp(&coming).is_le());
        // Equal under `total_cmp` is equal to the bit: whichever copy is found is the value that leaves.
        let leaving = self.recent.leaving();
        match leaving.and_then(|l| v.binary_search_by(|x| x.total_cmp(&l)).ok()) {
            None => v.insert(j, coming),
            // The leaving value is in the prefix: the rest of the prefix moves down, `coming` ends it.
            Some(i) if i < j => {
                v.copy_within(i + 1..j, i);
                v[j - 1] = coming;
            }
            // It lies above `coming`: the values between move up, `coming` goes before them.
            Some(i) => {
                v.copy_within(j..i, j + 1);
                v[j] = coming;
            }
        }
        self.recent.push(coming);
    }

    /// The values held, sorted.
    fn sorted(&self) -> &[f64] {
        &self.sorted
    }
}

/// Online gait-cycle detection on one skeleton (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct OnlineCycles {
    params: CycleParams,
    fps: f64,
    fk: ForwardKinematics,
    buf: FkBuffer,
    /// The foot points' joints and their ancestors: all a frame's push places.
    chain: Vec<usize>,
    /// The last pushed frames (`channels` values each, frame `t` in slot `t mod slots`, a power of two): the body's centroid is
    /// only needed around strikes, and is computed from them once a strike is known.
    past: Vec<f64>,
    slots: usize,
    /// Points of the left foot (joint, points below it, End Sites) and the foot joint's own point.
    foot_points: Vec<usize>,
    foot: usize,
    joints: usize,
    channels: usize,
    up: usize,
    horizontal: [usize; 2],
    half: usize,
    leg: f64,
    min_len: usize,
    floor_len: usize,
    refresh: usize,
    /// Raw (unsmoothed) per frame: per foot point its height and horizontal position.
    raw: Ring<[f64; 3]>,
    /// Per frame whose signals are known: the lowest smoothed foot height, the lowest foot-point speed, the
    /// ankle's speed.
    height: Ring<f64>,
    above: SortedWindow,
    ankle: SortedWindow,
    /// The smoothed centroid at the last strike.
    strike_centroid: Option<[f64; 2]>,
    thresholds: Option<(f64, f64)>,
    /// Frames pushed.
    frames: usize,
    /// Frames whose signals are known (`frames − half − 1`, once positive).
    known: usize,
    run_start: Option<usize>,
    last_contact: Option<usize>,
    run_confirmed: bool,
    last_strike: Option<usize>,
    /// The last accepted cycles: length and speed.
    recent: Ring<(usize, f64)>,
    /// The lengths of the last cycles of a plausible duration, accepted or not.
    lengths: Ring<usize>,
}

impl OnlineCycles {
    /// Online detection on `skeleton` at `frame_time` seconds per frame, with the offline method's parameters.
    ///
    /// # Errors
    /// As [`super::detect_cycles`] for invalid parameters or a skeleton without a recognisable left foot;
    /// [`MocapError::InvalidParameter`] (`frame_time`) for a frame time that is not a finite number > 0.
    pub fn new(skeleton: &Skeleton, frame_time: f64, params: &CycleParams) -> Result<Self> {
        params.check()?;
        if !(frame_time.is_finite() && frame_time > 0.0) {
            return Err(MocapError::InvalidParameter {
                name: "frame_time",
                reason: format!("must be a finite number of seconds > 0, got {frame_time}"),
            });
        }
        let fps = 1.0 / frame_time;
        let foot = names::left_foot(skeleton, params.left_foot.as_deref())?;
        let fk = ForwardKinematics::without_names(skeleton);
        let foot_points = super::detect::foot_points(&fk, skeleton, foot);
        let half = (0.5 * params.smoothing_s * fps).round() as usize;
        let up = params.up_axis;
        let history = ((HISTORY_SECONDS * fps).round() as usize).max(1);
        let window = ((0.5 * params.floor_window_s * fps).round() as usize).max(1);
        let points = foot_points.len();
        // One pass over a zero frame sizes the kinematics' scratch, so that pushing allocates nothing.
        let joints_of: Vec<usize> = fk
            .point_kinds()
            .enumerate()
            .filter(|(i, _)| foot_points.contains(i))
            .map(|(_, kind)| match kind {
                PointKind::Joint(j) | PointKind::EndSite(j) => j,
            })
            .collect();
        let chain = fk.chain(&joints_of);
        let mut buf = FkBuffer::default();
        fk.joint_transforms(
            ndarray::Array1::zeros(skeleton.num_channels()).view(),
            &mut buf,
        );
        let min_len = ((params.min_stance_s * fps).round() as usize).max(1);
        // A strike is confirmed less than `2 min_len` frames after it (a contact run may close gaps), and its
        // centroid is smoothed over `half` frames either side; the signals lag `half + 1` frames.
        let slots = (2 * half + 2 * min_len + 4).next_power_of_two();
        Ok(Self {
            chain,
            past: vec![0.0; slots * skeleton.num_channels()],
            slots,
            buf,
            joints: skeleton.len(),
            channels: skeleton.num_channels(),
            fk,
            fps,
            foot,
            up,
            horizontal: [(up + 1) % 3, (up + 2) % 3],
            half,
            leg: super::detect::leg_length(skeleton, foot),
            min_len,
            floor_len: 2 * window + 1,
            refresh: ((REFRESH_SECONDS * fps).round() as usize).max(1),
            raw: Ring::new(points * (2 * half + 3)),
            height: Ring::new(history.max(2 * window + 1)),
            above: SortedWindow::new(history),
            ankle: SortedWindow::new(history),
            strike_centroid: None,
            thresholds: None,
            frames: 0,
            known: 0,
            run_start: None,
            last_contact: None,
            run_confirmed: false,
            last_strike: None,
            recent: Ring::new(RECENT_CYCLES),
            lengths: Ring::new(RECENT_CYCLES),
            foot_points,
            params: params.clone(),
        })
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The frame of the last strike found, if any.
    pub fn last_strike(&self) -> Option<usize> {
        self.last_strike
    }

    /// Every strike still to be found lies at or after this frame: frames before it are settled.
    pub fn settled(&self) -> usize {
        let known = self.known;
        match (self.run_start, self.run_confirmed) {
            (Some(s), false) => s.min(known),
            _ => known,
        }
    }

    /// The longest cycle, in frames, that a strike found now could still close and have kept: the duration bound,
    /// and the length rule's bound once cycles of a plausible duration were seen.
    pub fn longest_cycle(&self) -> usize {
        let by_duration = (self.params.max_cycle_s * self.fps).floor() as usize;
        match self.length_median() {
            Some(m) => by_duration.min(((1.0 + self.params.length_tolerance) * m).floor() as usize),
            None => by_duration,
        }
    }

    /// Adds one frame (one value per channel of the skeleton) and says what it revealed.
    ///
    /// # Errors
    /// [`MocapError::ChannelMismatch`] for a frame of the wrong length; [`MocapError::NonFinite`] for a NaN or
    /// infinite value (nothing is recorded then).
    pub fn push(&mut self, frame: ArrayView1<'_, f64>) -> Result<Option<Strike>> {
        let channels = self.channels;
        if frame.len() != channels {
            return Err(MocapError::ChannelMismatch {
                expected: channels,
                got: frame.len(),
            });
        }
        // The frame goes into its slot of the past frames, then is checked there (contiguous, so in one
        // vectorised pass; the offender's place only when there is one). A refused frame's slot is the next
        // push's, which overwrites it before anything reads it.
        let slot = self.past_slot(self.frames);
        let kept = &mut self.past[slot.clone()];
        match frame.as_slice() {
            Some(values) => kept.copy_from_slice(values),
            None => kept.iter_mut().zip(&frame).for_each(|(v, &x)| *v = x),
        }
        if !crate::skeleton::all_finite(kept)
            && let Some(channel) = kept.iter().position(|v| !v.is_finite())
        {
            return Err(MocapError::NonFinite {
                frame: self.frames,
                channel,
            });
        }
        let values = &self.past[slot];
        self.fk
            .chain_transforms(ArrayView1::from(values), &self.chain, &mut self.buf);
        let [h0, h1] = self.horizontal;
        for &p in &self.foot_points {
            let q = self.fk.point_position(p, &self.buf);
            self.raw.push([q[self.up], q[h0], q[h1]]);
        }
        self.frames += 1;
        if self.frames < self.half + 2 {
            return Ok(None);
        }
        let f = self.frames - self.half - 2;
        self.known = f + 1;
        Ok(self.settle(f))
    }

    /// The smoothed value `v` of point slot `p` at frame `g`, over the frames pushed so far (the window cut at the
    /// take's start, as the offline moving average cuts it).
    fn smoothed(&self, p: usize, g: usize, v: usize) -> f64 {
        let points = self.foot_points.len();
        let (a, b) = (
            g.saturating_sub(self.half),
            (g + self.half + 1).min(self.frames),
        );
        let mut s = 0.0;
        for t in a..b {
            s += self.raw.at(t * points + p)[v];
        }
        s / (b - a) as f64
    }

    fn speed_at(&self, p: usize, g: usize) -> f64 {
        let (a, b) = (g.saturating_sub(1), g + 1);
        let d0 = self.smoothed(p, b, 1) - self.smoothed(p, a, 1);
        let d1 = self.smoothed(p, b, 2) - self.smoothed(p, a, 2);
        d0.hypot(d1) * self.fps / (b - a) as f64
    }

    /// Frame `f`'s signals are now known: record them, update the contact run, and report a strike.
    fn settle(&mut self, f: usize) -> Option<Strike> {
        let mut height = f64::INFINITY;
        let mut still = f64::INFINITY;
        let mut ankle = 0.0;
        for (slot, &p) in self.foot_points.iter().enumerate() {
            height = height.min(self.smoothed(slot, f, 0));
            let v = self.speed_at(slot, f);
            still = still.min(v);
            if p == self.foot {
                ankle = v;
            }
        }
        self.height.push(height);
        let held = self.height.held();
        let from = (f + 1).saturating_sub(self.floor_len).max(held.start);
        let floor = (from..=f)
            .map(|t| self.height.at(t))
            .fold(f64::INFINITY, f64::min);
        let above = height - floor;
        self.above.push(above);
        self.ankle.push(ankle);
        if self.thresholds.is_none() || f.is_multiple_of(self.refresh) {
            self.thresholds = self.contact_thresholds();
        }
        let contact = self
            .thresholds
            .is_some_and(|(h, v)| above <= h && still <= v);
        if !contact {
            // A run too short to be a contact, and past closing: it can no longer become a strike.
            if let (false, Some(last)) = (self.run_confirmed, self.last_contact)
                && f - last >= self.min_len
            {
                self.run_start = None;
            }
            return None;
        }
        let merged = match (self.run_start, self.last_contact) {
            (Some(_), Some(last)) => f - (last + 1) < self.min_len,
            _ => false,
        };
        if !merged {
            self.run_start = Some(f);
            self.run_confirmed = false;
        }
        self.last_contact = Some(f);
        let start = self.run_start?;
        if self.run_confirmed || f + 1 - start < self.min_len {
            return None;
        }
        self.run_confirmed = true;
        // A contact under way at the first frame began before the stream: not a strike.
        if start == 0 {
            return None;
        }
        let centroid = self.centroid_at(start);
        let cycle = self.last_strike.map(|s| {
            let c = Cycle {
                start: s,
                end: start,
            };
            let speed = self.mean_speed(&c, centroid);
            let verdict = self.judge(&c, speed);
            if verdict.is_none() {
                self.recent.push((c.len(), speed));
            }
            if !matches!(verdict, Some(DropReason::Duration { .. })) {
                self.lengths.push(c.len());
            }
            (c, verdict)
        });
        self.last_strike = Some(start);
        self.strike_centroid = Some(centroid);
        Some(Strike {
            frame: start,
            cycle,
        })
    }

    /// Height and speed thresholds of a contact from the recent frames; `None` while the foot has not moved.
    fn contact_thresholds(&self) -> Option<(f64, f64)> {
        use crate::signal::quantile_sorted;
        let lo = quantile_sorted(self.above.sorted(), 0.05);
        let hi = quantile_sorted(self.above.sorted(), 0.95);
        // Also `None` for NaN quantiles (no frame yet).
        if hi - lo <= 1e-3 * self.leg.max(f64::MIN_POSITIVE) || hi.is_nan() || lo.is_nan() {
            return None;
        }
        let fast = quantile_sorted(self.ankle.sorted(), 0.9);
        Some((
            lo + self.params.height_fraction * (hi - lo),
            self.params.foot_speed_fraction * fast,
        ))
    }

    /// The median of `value` over the last accepted cycles.
    fn recent_median(&self, value: impl Fn(&(usize, f64)) -> f64) -> Option<f64> {
        ring_median(&self.recent, value)
    }

    /// The median length of the last cycles of a plausible duration.
    fn length_median(&self) -> Option<f64> {
        ring_median(&self.lengths, |&n| n as f64)
    }

    /// Why the candidate `c`, whose mean horizontal speed is `speed`, is dropped, by the offline rules against
    /// the recent accepted cycles.
    fn judge(&self, c: &Cycle, speed: f64) -> Option<DropReason> {
        let p = &self.params;
        if let Some(reason) = implausible_duration(p, c, self.fps) {
            return Some(reason);
        }
        if let Some(median) = self.recent_median(|r| r.1)
            && walks(median, self.leg)
            && speed < p.slow_fraction * median
        {
            return Some(DropReason::Slow { speed, median });
        }
        if let Some(median) = self.length_median()
            && far_in_length(p, c, median)
        {
            return Some(DropReason::Length { median });
        }
        None
    }

    /// The body's net horizontal progress per second over `c` (its centroid from the last strike's to `end`,
    /// the centroid at `c.end`).
    fn mean_speed(&self, c: &Cycle, end: [f64; 2]) -> f64 {
        let a = self.strike_centroid.unwrap_or(end);
        (end[0] - a[0]).hypot(end[1] - a[1]) * self.fps / c.len().max(1) as f64
    }

    /// Where frame `t`'s values are kept in `past`.
    fn past_slot(&self, t: usize) -> std::ops::Range<usize> {
        let start = (t & (self.slots - 1)) * self.channels;
        start..start + self.channels
    }

    /// The smoothed horizontal centroid of the joints at frame `g` (a strike just confirmed), from the past
    /// frames around it, with the offline centroid's operations: the mean of the joints' positions per frame,
    /// then the moving average cut at the take's start.
    fn centroid_at(&mut self, g: usize) -> [f64; 2] {
        let (a, b) = (
            g.saturating_sub(self.half),
            (g + self.half + 1).min(self.frames),
        );
        let [h0, h1] = self.horizontal;
        let k = 1.0 / self.joints as f64;
        let mut s = [0.0; 2];
        for t in a..b {
            let slot = self.past_slot(t);
            self.fk
                .joint_transforms(ArrayView1::from(&self.past[slot]), &mut self.buf);
            let (mut c0, mut c1) = (0.0, 0.0);
            for q in self.buf.joint_positions() {
                c0 += q[h0];
                c1 += q[h1];
            }
            s[0] += c0 * k;
            s[1] += c1 * k;
        }
        s.map(|v| v / (b - a) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::SortedWindow;

    /// The sorted window holds exactly the values its ring holds, in `total_cmp` order, through repeats, signed
    /// zeros and the ring's wrap-around.
    #[test]
    fn a_sorted_window_holds_what_its_ring_holds() {
        let mut state = crate::test_rng::lcg(5);
        let mut next = move || match (state() >> 33) % 9 {
            0 => -0.0,
            1 => 0.0,
            k => (k as f64 - 4.0) * 0.5,
        };
        for cap in [1, 2, 7, 16] {
            let mut window = SortedWindow::new(cap);
            let reserved = window.sorted.capacity();
            let mut pushed = Vec::new();
            for _ in 0..5 * cap + 3 {
                let v = next();
                window.push(v);
                pushed.push(v);
                let mut held = pushed[pushed.len().saturating_sub(cap)..].to_vec();
                held.sort_by(f64::total_cmp);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(window.sorted()), bits(&held), "capacity {cap}");
                assert_eq!(window.sorted.capacity(), reserved, "no growth");
            }
        }
    }
}
