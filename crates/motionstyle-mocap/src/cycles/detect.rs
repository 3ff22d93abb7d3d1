//! The detection itself: strikes from the feet (or the hip), candidate cycles, and the drop rules.

use ndarray::{Array3, ArrayView2};

use super::signal::{median_len, peaks, period, quantile, runs, smooth, speed};
use super::{Cycle, CycleMethod, CycleParams, CycleReport, DropReason, DroppedCycle, names};
use crate::fk::{FkBuffer, ForwardKinematics, PointKind};
use crate::{Clip, Result, Skeleton};

/// What the drop rules need to know about the take, besides the strikes.
struct Take<'a> {
    params: &'a CycleParams,
    fps: f64,
    /// Where the body's centroid (the mean of all joints) comes from: it is only needed at strikes.
    body: Body<'a>,
    /// The skeleton's joints (the centroid's points), the horizontal axes, and the half-width of the smoothing
    /// window, in frames.
    joints: usize,
    horizontal: [usize; 2],
    half: usize,
    /// Length of the left leg (hip to ankle at rest), to tell a walk in place from a walk.
    leg: f64,
}

/// The joints' world positions, or what computes them at a frame.
enum Body<'a> {
    /// Every point at every frame (frames × points × 3), the caller's.
    Positions(&'a Array3<f64>),
    /// The take's frames and its forward kinematics.
    Frames(&'a ForwardKinematics, ArrayView2<'a, f64>),
}

/// The report of `clip`, from its world positions `pos` when the caller has them (checked to be the clip's shape).
pub(super) fn detect(
    clip: &Clip,
    params: &CycleParams,
    pos: Option<&Array3<f64>>,
) -> Result<CycleReport> {
    let sk = clip.skeleton();
    let foot = names::left_foot(sk, params.left_foot.as_deref())?;
    let fk = ForwardKinematics::without_names(sk);
    let foot_points = foot_points(&fk, sk, foot);
    // The foot points' positions at every frame: the caller's, or computed for them alone (from their joints'
    // chain); the body's centroid is computed at the frames the drop rules look at.
    let computed;
    let (feet, at, body) = match pos {
        Some(pos) => (pos, foot_points.clone(), Body::Positions(pos)),
        None => {
            computed = fk.positions_of(clip.motion(), &foot_points)?;
            let at = (0..foot_points.len()).collect();
            (&computed, at, Body::Frames(&fk, clip.motion()))
        }
    };
    let fps = clip.fps();
    let half = (0.5 * params.smoothing_s * fps).round() as usize;
    let (up, h0, h1) = (
        params.up_axis,
        (params.up_axis + 1) % 3,
        (params.up_axis + 2) % 3,
    );

    let horizontal = |p: usize| -> Vec<[f64; 2]> {
        let a = smooth(&feet.slice(ndarray::s![.., p, h0]).to_vec(), half);
        let b = smooth(&feet.slice(ndarray::s![.., p, h1]).to_vec(), half);
        a.into_iter().zip(b).map(|(x, y)| [x, y]).collect()
    };
    let leg = leg_length(sk, foot);
    let take = Take {
        params,
        fps,
        body,
        joints: sk.len(),
        horizontal: [h0, h1],
        half,
        leg,
    };

    // Contact: some point of the foot (joint, toes, End Sites) low, and some point of it still.
    let n = clip.frames();
    let mut height = vec![f64::INFINITY; n];
    let mut still = vec![f64::INFINITY; n];
    let mut ankle_speed = Vec::new();
    for (&p, &column) in foot_points.iter().zip(&at) {
        let h = smooth(&feet.slice(ndarray::s![.., column, up]).to_vec(), half);
        let v = speed(&horizontal(column), fps);
        for f in 0..n {
            height[f] = height[f].min(h[f]);
            still[f] = still[f].min(v[f]);
        }
        if p == foot {
            ankle_speed = v;
        }
    }
    // Heights above the local floor: captures drift and floors slope by centimetres over a take (CMU 02_01 rises
    // 5 cm), as much as a stance differs from a swing. Every window longer than a swing holds a stance frame.
    let window = ((0.5 * params.floor_window_s * fps).round() as usize).max(1);
    let floor = sliding_min(&height, window);
    let height: Vec<f64> = height.iter().zip(&floor).map(|(h, f)| h - f).collect();
    let (lo, hi) = (quantile(&height, 0.05), quantile(&height, 0.95));
    let mut report = None;
    // A foot that never leaves the floor (or a frozen clip) says nothing about steps.
    if hi - lo > 1e-3 * leg.max(f64::MIN_POSITIVE) {
        let h_thr = lo + params.height_fraction * (hi - lo);
        let v_thr = params.foot_speed_fraction * quantile(&ankle_speed, 0.9);
        let mask: Vec<bool> = (0..n)
            .map(|f| height[f] <= h_thr && still[f] <= v_thr)
            .collect();
        let min_len = ((params.min_stance_s * fps).round() as usize).max(1);
        // A contact already under way at frame 0 began before the take: its onset is not a strike.
        let strikes: Vec<usize> = runs(&mask, min_len)
            .into_iter()
            .map(|r| r.0)
            .filter(|&s| s > 0)
            .collect();
        report = Some(take.cycles(strikes, CycleMethod::FootStrikes));
    }
    let hip =
        names::hip_of(sk, foot).filter(|_| report.as_ref().is_none_or(|r| r.cycles.is_empty()));
    if let Some(hip) = hip {
        let alt = take.cycles(hip_peaks(clip, hip, params), CycleMethod::HipFlexion);
        if !alt.cycles.is_empty() || report.is_none() {
            report = Some(alt);
        }
    }
    Ok(report.unwrap_or_else(|| take.cycles(Vec::new(), CycleMethod::FootStrikes)))
}

impl Take<'_> {
    /// Candidate cycles between consecutive strikes, with the drop rules applied in order.
    fn cycles(&self, strikes: Vec<usize>, method: CycleMethod) -> CycleReport {
        let p = self.params;
        let mut dropped = Vec::new();
        let mut kept = Vec::new();
        for w in strikes.windows(2) {
            let c = Cycle {
                start: w[0],
                end: w[1],
            };
            match implausible_duration(p, &c, self.fps) {
                Some(reason) => dropped.push(DroppedCycle { cycle: c, reason }),
                None => kept.push(c),
            }
        }
        // Start and stop: net progress of the body per second, against the median over the cycles.
        let speeds: Vec<f64> = kept.iter().map(|c| self.mean_speed(c)).collect();
        let median = quantile(&speeds, 0.5);
        if walks(median, self.leg) {
            let mut k = Vec::with_capacity(kept.len());
            for (c, s) in kept.into_iter().zip(speeds) {
                if s < p.slow_fraction * median {
                    dropped.push(DroppedCycle {
                        cycle: c,
                        reason: DropReason::Slow { speed: s, median },
                    });
                } else {
                    k.push(c);
                }
            }
            kept = k;
        }
        // Length outliers, until every kept cycle is within tolerance of the kept cycles' median.
        loop {
            let lens: Vec<usize> = kept.iter().map(Cycle::len).collect();
            let median = median_len(&lens);
            let far = |c: &Cycle| far_in_length(p, c, median);
            if !kept.iter().any(far) {
                break;
            }
            let (out, stay): (Vec<Cycle>, Vec<Cycle>) = kept.into_iter().partition(far);
            dropped.extend(out.into_iter().map(|cycle| DroppedCycle {
                cycle,
                reason: DropReason::Length { median },
            }));
            kept = stay;
        }
        dropped.sort_by_key(|d| (d.cycle.start, d.cycle.end));
        CycleReport {
            cycles: kept,
            whole_clip: false,
            strikes,
            method,
            dropped,
        }
    }

    fn mean_speed(&self, c: &Cycle) -> f64 {
        let (a, b) = (self.centroid_at(c.start), self.centroid_at(c.end));
        (b[0] - a[0]).hypot(b[1] - a[1]) * self.fps / c.len().max(1) as f64
    }

    /// The body's horizontal centroid at frame `g` (the last frame for one past it), averaged over the frames
    /// within `half` of it (clipped to the take), as the online detector computes it.
    fn centroid_at(&self, g: usize) -> [f64; 2] {
        let frames = match self.body {
            Body::Positions(pos) => pos.shape()[0],
            Body::Frames(_, motion) => motion.nrows(),
        };
        if frames == 0 {
            return [0.0; 2];
        }
        let g = g.min(frames - 1);
        let (a, b) = (g.saturating_sub(self.half), (g + self.half + 1).min(frames));
        let [h0, h1] = self.horizontal;
        let k = 1.0 / self.joints as f64;
        let mut buf = FkBuffer::default();
        let mut s = [0.0; 2];
        for t in a..b {
            let [c0, c1] = match self.body {
                Body::Positions(pos) => {
                    [h0, h1].map(|axis| (0..self.joints).map(|j| pos[[t, j, axis]]).sum::<f64>())
                }
                Body::Frames(fk, motion) => {
                    fk.joint_transforms(motion.row(t), &mut buf);
                    let q = buf.joint_positions();
                    [h0, h1].map(|axis| q.iter().map(|p| p[axis]).sum::<f64>())
                }
            };
            s[0] += c0 * k;
            s[1] += c1 * k;
        }
        s.map(|v| v / (b - a) as f64)
    }
}

/// The points of the foot joint `foot`: itself, the joints below it (toes) and their End Sites.
pub(super) fn foot_points(fk: &ForwardKinematics, sk: &Skeleton, foot: usize) -> Vec<usize> {
    fk.point_kinds()
        .enumerate()
        .filter(|(_, kind)| match *kind {
            PointKind::Joint(j) | PointKind::EndSite(j) => j == foot || is_below(sk, j, foot),
        })
        .map(|(i, _)| i)
        .collect()
}

/// The duration rule: a cycle shorter or longer than the parameters' bounds is dropped, saying how long it was.
pub(super) fn implausible_duration(p: &CycleParams, c: &Cycle, fps: f64) -> Option<DropReason> {
    let seconds = c.len() as f64 / fps;
    (seconds < p.min_cycle_s || seconds > p.max_cycle_s).then_some(DropReason::Duration { seconds })
}

/// The start-and-stop rule applies only to a body that walks: a median speed above 5 % of a leg per second.
pub(super) fn walks(median_speed: f64, leg: f64) -> bool {
    median_speed > 0.05 * leg
}

/// The length rule: a cycle farther from the median length than the tolerance allows.
pub(super) fn far_in_length(p: &CycleParams, c: &Cycle, median: f64) -> bool {
    (c.len() as f64 - median).abs() > p.length_tolerance * median
}

/// The minimum of `x` over `i - half ..= i + half` (clipped to the ends), for every `i`.
fn sliding_min(x: &[f64], half: usize) -> Vec<f64> {
    (0..x.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(x.len()));
            x[a..b].iter().copied().fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// True when joint `j` hangs (at any depth) below joint `ancestor`.
fn is_below(sk: &Skeleton, mut j: usize, ancestor: usize) -> bool {
    while let Some(p) = sk.joint(j).parent {
        if p == ancestor {
            return true;
        }
        j = p;
    }
    false
}

/// The rest length from the foot up to its grandparent (hip), or of the foot's own offset when the chain is short.
pub(crate) fn leg_length(sk: &Skeleton, foot: usize) -> f64 {
    let norm = |j: usize| {
        let o = sk.joint(j).offset;
        (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt()
    };
    match sk.joint(foot).parent {
        Some(knee) => norm(foot) + norm(knee),
        None => norm(foot),
    }
}

/// Maxima of the hip's most active rotation channel, at least 60 % of its period apart.
fn hip_peaks(clip: &Clip, hip: usize, params: &CycleParams) -> Vec<usize> {
    let sk = clip.skeleton();
    let motion = clip.motion();
    let fps = clip.fps();
    let best = sk
        .channel_range(hip)
        .filter(|&c| sk.joint(hip).channels[c - sk.channel_range(hip).start].is_rotation())
        .map(|c| {
            let x = motion.column(c).to_vec();
            let var = quantile(&x, 0.9) - quantile(&x, 0.1);
            (c, var)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
    let Some((col, spread)) = best else {
        return Vec::new();
    };
    if spread <= 0.0 {
        return Vec::new();
    }
    let half = (0.5 * params.smoothing_s * fps).round() as usize;
    let x = smooth(&motion.column(col).to_vec(), half);
    // A period is only trusted when the clip holds two of them: a lag past half the clip correlates too few
    // frames (a single looping cycle would otherwise yield a spurious shorter one).
    let (lo, hi) = (
        (params.min_cycle_s * fps).floor() as usize,
        ((params.max_cycle_s * fps).ceil() as usize).min(x.len() / 2),
    );
    let Some((lag, r)) = period(&x, lo, hi) else {
        return Vec::new();
    };
    if r < 0.3 {
        return Vec::new();
    }
    let mid = quantile(&x, 0.5);
    peaks(&x, ((0.6 * lag as f64).round() as usize).max(1), mid)
}
