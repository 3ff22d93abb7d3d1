//! The procedural walk: foot plants from the walker's forward progress, pelvis motion, exact two-bone leg IK, and
//! periodic upper-body angles with smooth noise.
//!
//! Why IK rather than prescribed leg angles: a stance foot must stay put while the pelvis passes over it, which
//! summed harmonics only approximate; with IK the planted foot is still to rounding error, so foot-strike detection
//! and foot-skating measures see a clean signal. The legs' angles still come out periodic.

use std::f64::consts::TAU;

use ndarray::Array2;

use super::body::{
    self, ANKLE_HEIGHT, FOOT_FORWARD, HEEL_BACK, HIP_DOWN, HIP_SIDE, SHIN, THIGH, idx,
};
use super::rng::{SplitMix64, derive};
use super::rot::{self, Mat3, Vec3};
use super::style::Gait;
use motionstyle_mocap::signal::smoothstep;
use motionstyle_mocap::{Clip, Result};

/// Fraction of a cycle each foot is on the ground.
const DUTY: f64 = 0.6;
/// End of the heel rocker and start of the toe rocker, as fractions of the cycle after the foot's strike.
const HEEL_ROCKER_END: f64 = 0.08;
const TOE_ROCKER_START: f64 = 0.38;
/// Where within the stance the pelvis passes over the flat foot.
const MID_FLAT: f64 = 0.23;
/// Cycles spent accelerating at the start of a take and braking at its end.
const RAMP_CYCLES: f64 = 1.0;

/// Everything one walk needs besides the gait.
pub(crate) struct WalkSetup {
    pub scale: f64,
    pub noise: f64,
    pub cycles: usize,
    pub fps: f64,
    /// Walking direction: degrees about +Y from +Z (90 = +X, 180 = −Z).
    pub heading: f64,
    /// Where the walk starts on the floor, `[x, z]`.
    pub origin: [f64; 2],
    pub seed: u64,
}

/// Forward progress of the walker, tabulated per frame against the gait phase (cycles since the first strike).
struct Progress {
    phase: Vec<f64>,
    forward: Vec<f64>,
    total: f64,
}

impl Progress {
    fn new(g: &Gait, cycles: usize, fps: f64) -> Self {
        let total = cycles as f64 + 2.0 * RAMP_CYCLES;
        let freq = g.cadence / 120.0;
        let ramp = |p: f64| smoothstep(p / RAMP_CYCLES) * smoothstep((total - p) / RAMP_CYCLES);
        // Braking walkers shorten steps and slow their tempo; the tempo never drops below 3/4.
        let rate = |p: f64| freq * (0.75 + 0.25 * ramp(p));
        let dt = 1.0 / fps;
        let (mut phase, mut forward) = (vec![0.0], vec![0.0]);
        let (mut p, mut x) = (0.0, 0.0);
        while p < total {
            let mid = p + 0.5 * dt * rate(p);
            x += dt * g.speed * ramp(mid);
            p += dt * rate(mid);
            phase.push(p);
            forward.push(x);
        }
        Self {
            phase,
            forward,
            total,
        }
    }

    fn ramp(&self, p: f64) -> f64 {
        smoothstep(p / RAMP_CYCLES) * smoothstep((self.total - p) / RAMP_CYCLES)
    }

    /// Forward position at phase `p`, held constant before the first and after the last frame.
    fn forward_at(&self, p: f64) -> f64 {
        let n = self.phase.len();
        if p <= self.phase[0] {
            return self.forward[0];
        }
        if p >= self.phase[n - 1] {
            return self.forward[n - 1];
        }
        let i = self.phase.partition_point(|&q| q <= p).clamp(1, n - 1);
        let (p0, p1) = (self.phase[i - 1], self.phase[i]);
        let u = (p - p0) / (p1 - p0);
        self.forward[i - 1] + u * (self.forward[i] - self.forward[i - 1])
    }
}

/// One foot's target for a frame: ankle position (heading frame) and foot pitch (positive = heel up).
struct FootTarget {
    ankle: Vec3,
    pitch: f64,
}

struct Feet<'a> {
    progress: &'a Progress,
    g: &'a Gait,
    s: f64,
    jitter: f64,
    seed: u64,
}

impl Feet<'_> {
    /// Ankle position of plant `k` of foot `side` (+1 left, −1 right) when the foot is flat.
    fn plant(&self, side: f64, k: i64) -> Vec3 {
        let offset = if side > 0.0 { 0.0 } else { 0.5 };
        let mut r = SplitMix64::new(derive(self.seed, &[side.to_bits(), k as u64]));
        let z = self.progress.forward_at(k as f64 + offset + MID_FLAT) + r.symmetric(self.jitter);
        let x = side * 0.5 * self.g.step_width + r.symmetric(0.5 * self.jitter);
        [x, ANKLE_HEIGHT * self.s, z]
    }

    fn stance(&self, plant: Vec3, p: f64) -> FootTarget {
        let (h, f, b) = (
            ANKLE_HEIGHT * self.s,
            FOOT_FORWARD * self.s,
            HEEL_BACK * self.s,
        );
        if p < HEEL_ROCKER_END {
            let pitch = -self.g.heel_strike * (1.0 - smoothstep(p / HEEL_ROCKER_END));
            let heel = rot::add(plant, [0.0, -h, -b]);
            let ankle = rot::add(heel, rot::apply(&rot::rx(pitch), [0.0, h, b]));
            FootTarget { ankle, pitch }
        } else if p < TOE_ROCKER_START {
            FootTarget {
                ankle: plant,
                pitch: 0.0,
            }
        } else {
            let u = (p - TOE_ROCKER_START) / (DUTY - TOE_ROCKER_START);
            let pitch = self.g.toe_off * u.min(1.0).powi(2);
            let toe = rot::add(plant, [0.0, -h, f]);
            let ankle = rot::add(toe, rot::apply(&rot::rx(pitch), [0.0, h, -f]));
            FootTarget { ankle, pitch }
        }
    }

    fn target(&self, side: f64, phase: f64) -> FootTarget {
        let q = phase - if side > 0.0 { 0.0 } else { 0.5 };
        let k = q.floor();
        let p = q - k;
        let k = k as i64;
        if p < DUTY {
            return self.stance(self.plant(side, k), p);
        }
        let s = (p - DUTY) / (1.0 - DUTY);
        let from = self.stance(self.plant(side, k), DUTY);
        let to = self.stance(self.plant(side, k + 1), 0.0);
        let e = smoothstep(s);
        let lift = self.g.clearance * self.s * (std::f64::consts::PI * s).sin();
        let ankle = [0, 1, 2].map(|i| {
            from.ankle[i] + e * (to.ankle[i] - from.ankle[i]) + if i == 1 { lift } else { 0.0 }
        });
        FootTarget {
            ankle,
            pitch: from.pitch + e * (to.pitch - from.pitch),
        }
    }

    fn on_ground(phase: f64, side: f64) -> bool {
        let q = phase - if side > 0.0 { 0.0 } else { 0.5 };
        q - q.floor() < DUTY
    }
}

/// Hip `[z, y, x]` and knee flexion (degrees) putting the ankle at `v`, given in the pelvis frame from the hip joint.
fn leg_ik(v: Vec3, thigh: f64, shin: f64) -> ([f64; 3], f64) {
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let d = len.clamp((thigh - shin).abs() + 1e-6, 0.9999 * (thigh + shin));
    let v = if len > 0.0 {
        v.map(|c| c * d / len)
    } else {
        [0.0, -d, 0.0]
    };
    let cos_knee = ((d * d - thigh * thigh - shin * shin) / (2.0 * thigh * shin)).clamp(-1.0, 1.0);
    let knee = cos_knee.acos();
    let (uy, uz) = (-thigh - shin * knee.cos(), -shin * knee.sin());
    let abduction = v[0].atan2(-v[1]);
    let wy = -(v[0] * v[0] + v[1] * v[1]).sqrt();
    let flexion = rot::nearest_turn((v[2].atan2(wy) - uz.atan2(uy)).to_degrees(), 0.0);
    ([abduction.to_degrees(), 0.0, flexion], knee.to_degrees())
}

/// Smooth wobble for one channel: three sinusoids of random frequency (0.15-1.2 Hz) and phase.
struct Wobble([(f64, f64, f64); 3]);

impl Wobble {
    fn new(r: &mut SplitMix64, amplitude: f64) -> Self {
        Self([0; 3].map(|_| {
            let a = amplitude / 3f64.sqrt() * r.uniform(0.5, 1.5);
            (a, r.uniform(0.15, 1.2) * TAU, r.uniform(0.0, TAU))
        }))
    }

    fn at(&self, t: f64) -> f64 {
        self.0
            .iter()
            .map(|&(a, w, ph)| a * (w * t + ph).sin())
            .sum()
    }
}

/// Pelvis and feet of one frame, in the heading frame.
struct Frame {
    phase: f64,
    amp: f64,
    twist: f64,
    roll: f64,
    pelvis: Mat3,
    root: Vec3,
    feet: [FootTarget; 2],
    hips: [Vec3; 2],
}

/// How far the pelvis must come down at each frame so that every planted foot stays within 99.5 % of the leg's
/// reach, spread over neighbouring frames (a running maximum, then a running mean of the same width, which never
/// falls below the need) so that the pelvis does not jerk.
fn pelvis_lowering(frames: &[Frame], leg: f64) -> Vec<f64> {
    let reach = 0.995 * leg;
    let need: Vec<f64> = frames
        .iter()
        .map(|fr| {
            let mut low: f64 = 0.0;
            for (k, side) in [1.0, -1.0].into_iter().enumerate() {
                if Feet::on_ground(fr.phase, side) {
                    let a = fr.feet[k].ankle;
                    let h = rot::add(fr.root, fr.hips[k]);
                    let (dx, dz) = (a[0] - h[0], a[2] - h[2]);
                    let top = a[1] + (reach * reach - dx * dx - dz * dz).max(0.0).sqrt();
                    low = low.max(h[1] - top);
                }
            }
            low
        })
        .collect();
    let w = 3;
    let n = need.len();
    let window = |i: usize| i.saturating_sub(w)..(i + w + 1).min(n);
    let peak: Vec<f64> = (0..n)
        .map(|i| need[window(i)].iter().fold(0.0, |a: f64, &b| a.max(b)))
        .collect();
    (0..n)
        .map(|i| {
            let r = window(i);
            // Near the ends the window is cut; taking the larger of mean and need keeps the guarantee.
            let mean = peak[r.clone()].iter().sum::<f64>() / r.len() as f64;
            mean.max(need[i])
        })
        .collect()
}

/// Generates one walk. The gait must have been validated.
pub(crate) fn generate(g: &Gait, w: &WalkSetup) -> Result<Clip> {
    let s = w.scale;
    let skeleton = body::skeleton(s)?;
    let progress = Progress::new(g, w.cycles, w.fps);
    let feet = Feet {
        progress: &progress,
        g,
        s,
        jitter: 0.6 * w.noise,
        seed: derive(w.seed, &[1]),
    };
    let mut r = SplitMix64::new(derive(w.seed, &[2]));
    let wobble: Vec<Wobble> = (0..skeleton.num_channels())
        .map(|_| Wobble::new(&mut r, w.noise))
        .collect();
    let (thigh, shin) = (THIGH * s, SHIN * s);
    let standing = thigh + shin + (ANKLE_HEIGHT + HIP_DOWN) * s;
    let mut frames: Vec<Frame> = progress
        .phase
        .iter()
        .enumerate()
        .map(|(i, &phase)| {
            let t = i as f64 / w.fps;
            let amp = 0.4 + 0.6 * progress.ramp(phase);
            let (s1, c1) = (TAU * phase).sin_cos();
            let twist = -g.pelvis_twist * amp * c1 + 0.5 * wobble[3].at(t);
            let roll = g.pelvis_roll * amp * s1 + 0.5 * wobble[4].at(t);
            let tilt = g.pelvis_tilt + amp * (TAU * 2.0 * phase).cos() + 0.5 * wobble[5].at(t);
            let pelvis = rot::mul(&rot::ry(twist), &rot::mul(&rot::rx(tilt), &rot::rz(roll)));
            // Lowest in double support (phase 0 and 0.5), highest over the stance foot.
            let bob = g.bob * amp * s * 0.5 * (1.0 + (TAU * 2.0 * phase).cos());
            let root = [
                g.sway * amp * s1,
                standing - g.pelvis_drop * s - bob,
                progress.forward_at(phase),
            ];
            let hips = [1.0, -1.0]
                .map(|side| rot::apply(&pelvis, [side * HIP_SIDE * s, -HIP_DOWN * s, 0.0]));
            Frame {
                phase,
                amp,
                twist,
                roll,
                pelvis,
                root,
                feet: [feet.target(1.0, phase), feet.target(-1.0, phase)],
                hips,
            }
        })
        .collect();
    let lowering = pelvis_lowering(&frames, thigh + shin);
    for (fr, low) in frames.iter_mut().zip(lowering) {
        fr.root[1] -= low;
    }

    let heading = rot::ry(w.heading);
    let mut motion = Array2::zeros((frames.len(), skeleton.num_channels()));
    let mut prev_root: Option<[f64; 3]> = None;
    let mut prev_ankle: [Option<[f64; 3]>; 2] = [None, None];
    for (i, (fr, mut row)) in frames.iter().zip(motion.rows_mut()).enumerate() {
        let t = i as f64 / w.fps;
        let (phase, amp, twist, roll) = (fr.phase, fr.amp, fr.twist, fr.roll);
        let world = rot::add(
            rot::apply(&heading, fr.root),
            [w.origin[0], 0.0, w.origin[1]],
        );
        let root_rot = rot::to_zyx(&rot::mul(&heading, &fr.pelvis), prev_root);
        prev_root = Some(root_rot);
        for (c, v) in world.into_iter().chain(root_rot).enumerate() {
            row[c] = v;
        }
        // Legs: exact IK and no noise on the angles (the noise is in where the feet land).
        for (k, first) in [idx::LEFT_UP_LEG, idx::RIGHT_UP_LEG]
            .into_iter()
            .enumerate()
        {
            let hip = rot::add(fr.root, fr.hips[k]);
            let v = rot::apply(&rot::transpose(&fr.pelvis), rot::sub(fr.feet[k].ankle, hip));
            let (hip_zyx, knee) = leg_ik(v, thigh, shin);
            let shank = rot::mul(
                &fr.pelvis,
                &rot::mul(&rot::from_zyx(hip_zyx), &rot::rx(knee)),
            );
            let foot = rot::mul(&rot::transpose(&shank), &rot::rx(fr.feet[k].pitch));
            let ankle = rot::to_zyx(&foot, prev_ankle[k]);
            prev_ankle[k] = Some(ankle);
            let toe = [0.0, 0.0, -fr.feet[k].pitch.max(0.0)];
            for (j, a) in [hip_zyx, [0.0, 0.0, knee], ankle, toe]
                .into_iter()
                .enumerate()
            {
                let c = 3 + 3 * (first + j);
                for (m, v) in a.into_iter().enumerate() {
                    row[c + m] = v;
                }
            }
        }
        let mut set = |joint: usize, zyx: [f64; 3]| {
            let c = 3 + 3 * joint;
            for (a, v) in zyx.into_iter().enumerate() {
                row[c + a] = v + wobble[c + a].at(t);
            }
        };
        // Trunk and head: lean forward, counter-rotate against the pelvis, keep the head facing forward.
        let breath = 0.5 * amp * (TAU * 2.0 * phase).cos();
        set(
            idx::SPINE,
            [-0.4 * roll, -0.8 * twist, 0.5 * g.spine_lean + breath],
        );
        set(idx::SPINE1, [-0.3 * roll, -0.8 * twist, 0.5 * g.spine_lean]);
        set(idx::NECK, [0.2 * roll, 0.3 * twist, 0.5 * g.head_pitch]);
        set(idx::HEAD, [0.2 * roll, 0.3 * twist, 0.5 * g.head_pitch]);
        for (first, side) in [(idx::LEFT_SHOULDER, 1.0), (idx::RIGHT_SHOULDER, -1.0)] {
            // Each arm swings with the opposite leg, a little behind it.
            let swing = -side * g.arm_swing * amp * (TAU * (phase - 0.03)).cos();
            let slump = g.shoulder_slump;
            set(
                first,
                [-side * 0.6 * slump, -side * (slump + 0.1 * swing), 0.0],
            );
            set(
                first + 1,
                [side * g.arm_abduction, 0.0, -(g.arm_forward + swing)],
            );
            set(first + 2, [0.0, 0.0, -(g.elbow + 0.35 * swing).max(2.0)]);
            set(first + 3, [side * 3.0, 0.0, -5.0]);
            set(first + 4, [0.0, 0.0, -15.0]);
        }
    }
    Clip::new(skeleton, 1.0 / w.fps, motion)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leg_ik_reaches_the_target() {
        for v in [[0.0, -80.0, 20.0], [5.0, -70.0, -30.0], [-3.0, -84.0, 1.0]] {
            let (hip, knee) = leg_ik(v, THIGH, SHIN);
            let m = rot::from_zyx(hip);
            let u = rot::add(
                rot::apply(&m, [0.0, -THIGH, 0.0]),
                rot::apply(&rot::mul(&m, &rot::rx(knee)), [0.0, -SHIN, 0.0]),
            );
            for a in 0..3 {
                assert!((u[a] - v[a]).abs() < 1e-9, "{v:?} -> {u:?}");
            }
            assert!(knee >= 0.0);
        }
    }

    #[test]
    fn progress_is_monotone_and_reaches_the_last_cycle() {
        let p = Progress::new(&Gait::neutral(), 3, 30.0);
        assert!(p.phase.windows(2).all(|w| w[1] > w[0]));
        assert!(p.forward.windows(2).all(|w| w[1] >= w[0]));
        assert!(*p.phase.last().unwrap() >= 5.0);
        // Full pace: one cycle covers speed / (cadence / 120) centimetres.
        let g = Gait::neutral();
        let stride = p.forward_at(3.0) - p.forward_at(2.0);
        let expected = g.speed * 120.0 / g.cadence;
        assert!(
            (stride - expected).abs() < 0.02 * expected,
            "{stride} vs {expected}"
        );
    }
}
