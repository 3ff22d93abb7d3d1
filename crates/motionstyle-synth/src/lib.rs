//! Seeded synthetic walkers: a skeleton, a procedural walk and labelled data sets of styled walks, for tests,
//! benches and the demo (the test data of METHOD §0-§1 of the project's specification; the motion model of §3 of
//! Etemad & Arya 2013).
//!
//! The walks follow the paper's model of a motion as primary action plus weighted style plus noise,
//! `Y = P + w·S + e` (§3 of Etemad & Arya 2013), on interpretable gait parameters ([`Gait`]): `P` is an
//! [`Actor`]'s own neutral walk (body size, speed, cadence, personal posture), `S` a [`Style`]'s difference
//! (arm swing, step length, tempo, head and spine posture...), `w` the style intensity, and `e` smooth random
//! wobble of the upper body plus scatter in where the feet land.
//!
//! A take starts at rest, accelerates over one gait cycle, walks its cycles at full pace and brakes over one more
//! cycle. Legs are posed by exact two-bone inverse kinematics, so a stance foot is still and flat on the floor
//! (`y = 0` under the sole) while the pelvis passes over it. Takes walk towards −Z or +X (by default alternately),
//! the two headings of real captures that a pipeline must bring into one frame (METHOD §0). Note that the root's
//! `Z Y X` Euler angles are near their gimbal lock (y = 90°) for a walk towards +X, as in real CMU files.
//!
//! Everything is deterministic: the same parameters and seed give the same bits. Every take draws from its own seed
//! derived from the data-set seed, the style name and the actor and take numbers, so adding a style does not
//! change the walks of the others.
//!
//! The walkers build [`motionstyle_mocap`] clips and report bad parameters as its
//! [`MocapError::InvalidParameter`]; a take with its labels is [`SynthTake`], the type
//! [`motionstyle_mocap::dataset::write_synthetic`] writes as a labelled folder.
//!
//! ```rust
//! use motionstyle_synth::{Actor, Style, SynthParams, WalkParams};
//!
//! // One walk: a sad walk by a random actor, 2 full-pace cycles, as a clip.
//! let clip = WalkParams::new(Actor::random("actor1", 7), Style::require("sad")?).cycles(2).seed(7).generate()?;
//! assert_eq!(clip.skeleton().len(), 23);
//! assert_eq!(clip.skeleton().joint(0).name, "Hips");
//! assert!((clip.fps() - 30.0).abs() < 1e-12);
//! assert!(clip.frames() > 60);
//!
//! // A labelled data set: every style × actor × take.
//! let takes = SynthParams::new().actors(2).takes_per_style(1).styles(&["neutral", "sad"]).generate()?;
//! assert_eq!(takes.len(), 4);
//! assert_eq!((takes[3].style.as_str(), takes[3].actor.as_str(), takes[3].take.as_str()), ("sad", "actor2", "001"));
//! // Every actor has its own body size: the same joints, other bone lengths.
//! assert!(takes.iter().all(|t| t.clip.skeleton().channel_names() == clip.skeleton().channel_names()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
// Bad data is an `Err`, never a panic: no unwrap or expect outside tests (issue 14).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![doc(test(attr(deny(warnings))))]

mod body;
mod rig;
mod rng;
mod rot;
mod style;
mod walk;

pub use body::skeleton;
pub use rig::{Rig, rig_skeleton};
pub use style::{Actor, Gait, STYLE_NAMES, Style};

pub use motionstyle_mocap::dataset::SynthTake;
use motionstyle_mocap::{Clip, MocapError, Result};
use rng::{SplitMix64, derive, fnv1a};

/// Largest magnitude of a start coordinate ([`WalkParams::origin`]), in centimetres: a hundredth of
/// [`motionstyle_mocap::bounds::MAX_LENGTH`].
const MAX_ORIGIN: f64 = motionstyle_mocap::bounds::MAX_LENGTH / 100.0;

fn invalid(name: &'static str, reason: String) -> MocapError {
    MocapError::InvalidParameter { name, reason }
}

/// Parameters of one walk; see [`WalkParams::generate`].
#[derive(Clone, Debug)]
pub struct WalkParams {
    actor: Actor,
    style: Style,
    intensity: f64,
    cycles: usize,
    heading: f64,
    origin: [f64; 2],
    fps: f64,
    seed: u64,
    rig: Rig,
}

impl WalkParams {
    /// A walk of `actor` in `style`.
    pub fn new(actor: Actor, style: Style) -> Self {
        Self {
            actor,
            style,
            intensity: 1.0,
            cycles: 4,
            heading: 180.0,
            origin: [0.0, 0.0],
            fps: 30.0,
            seed: 0,
            rig: Rig::Standard,
        }
    }

    /// The skeleton of the walk (default [`Rig::Standard`], on which the walk is generated; another rig gets the
    /// same walk retargeted onto it with [`motionstyle_mocap::retarget`], its travel scaled by the ratio of leg
    /// lengths).
    pub fn rig(mut self, rig: Rig) -> Self {
        self.rig = rig;
        self
    }

    /// Style intensity `w` (default 1; 0 is the actor's neutral walk, values above 1 exaggerate).
    pub fn intensity(mut self, w: f64) -> Self {
        self.intensity = w;
        self
    }

    /// Gait cycles at full pace (default 4), between one cycle of acceleration and one of braking.
    pub fn cycles(mut self, n: usize) -> Self {
        self.cycles = n;
        self
    }

    /// Walking direction, degrees about +Y from +Z (default 180: towards −Z; 90 is towards +X).
    pub fn heading(mut self, degrees: f64) -> Self {
        self.heading = degrees;
        self
    }

    /// Start position on the floor, `[x, z]` in centimetres (default the origin); each within ±10⁶ cm (10 km), so
    /// that the take stays inside the readers' bounds.
    pub fn origin(mut self, xz: [f64; 2]) -> Self {
        self.origin = xz;
        self
    }

    /// Frames per second (default 30).
    pub fn fps(mut self, fps: f64) -> Self {
        self.fps = fps;
        self
    }

    /// Seed of the noise (default 0).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    fn gait(&self) -> Result<style::Gait> {
        if !self.intensity.is_finite() {
            return Err(invalid(
                "intensity",
                format!("must be finite, got {}", self.intensity),
            ));
        }
        let g = self.style.apply(&self.actor.gait, self.intensity);
        g.validate()?;
        Ok(g)
    }

    fn validate(&self) -> Result<()> {
        if !(1..=1000).contains(&self.cycles) {
            return Err(invalid(
                "cycles",
                format!("must be 1 to 1000, got {}", self.cycles),
            ));
        }
        if !(self.fps.is_finite() && (1.0..=1000.0).contains(&self.fps)) {
            return Err(invalid(
                "fps",
                format!("must be 1 to 1000, got {}", self.fps),
            ));
        }
        if !self.heading.is_finite() || self.origin.iter().any(|v| !v.is_finite()) {
            return Err(invalid(
                "heading",
                format!(
                    "heading {} and origin {:?} must be finite",
                    self.heading, self.origin
                ),
            ));
        }
        // A take walks at most 1000 cycles (some 1.5 km) from its origin: starting within 10 km keeps every
        // position inside what the readers accept (`motionstyle_mocap::bounds::MAX_LENGTH`), so a written take
        // reads back.
        if let Some(v) = self.origin.iter().find(|v| v.abs() > MAX_ORIGIN) {
            return Err(invalid(
                "origin",
                format!("{v:e} cm is beyond the ±{MAX_ORIGIN:e} cm a take may start at"),
            ));
        }
        let a = &self.actor;
        if !(a.scale.is_finite() && (0.25..=4.0).contains(&a.scale)) {
            return Err(invalid(
                "actor",
                format!("`{}` has scale {}; it must be 0.25 to 4", a.name, a.scale),
            ));
        }
        if !(a.noise.is_finite() && a.noise >= 0.0) {
            return Err(invalid(
                "actor",
                format!("`{}` has noise {}; it must be ≥ 0", a.name, a.noise),
            ));
        }
        Ok(())
    }

    /// Generates the walk.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] for a parameter out of range (named in the error) or a style that, at this
    /// intensity, gives an impossible gait (e.g. a negative speed).
    pub fn generate(&self) -> Result<Clip> {
        self.validate()?;
        let g = self.gait()?;
        rig::onto(
            walk::generate(&g, &self.setup())?,
            self.rig,
            self.actor.scale,
        )
    }

    fn setup(&self) -> walk::WalkSetup {
        walk::WalkSetup {
            scale: self.actor.scale,
            noise: self.actor.noise,
            cycles: self.cycles,
            fps: self.fps,
            heading: self.heading,
            origin: self.origin,
            seed: self.seed,
        }
    }
}

/// Parameters of a synthetic data set: every style × actor × take; see [`SynthParams::generate`].
#[derive(Clone, Debug)]
pub struct SynthParams {
    actors: usize,
    takes: usize,
    cycles: usize,
    seed: u64,
    styles: Vec<String>,
    intensity: f64,
    fps: f64,
    headings: Vec<f64>,
    variation: f64,
    rig: Rig,
}

impl Default for SynthParams {
    fn default() -> Self {
        Self::new()
    }
}

/// The styles of [`SynthParams::new`]: the paper's own themes (young, old) and HDM05's (neutral, happy, sad).
pub const DEFAULT_STYLES: [&str; 5] = ["neutral", "happy", "sad", "young", "old"];

impl SynthParams {
    /// The demo data set: 5 styles ([`DEFAULT_STYLES`]) × 3 actors × 3 takes of 4 full cycles, seed 2013.
    pub fn new() -> Self {
        Self {
            actors: 3,
            takes: 3,
            cycles: 4,
            seed: 2013,
            styles: DEFAULT_STYLES.iter().map(|s| (*s).to_owned()).collect(),
            intensity: 1.0,
            fps: 30.0,
            headings: vec![180.0, 90.0],
            variation: 1.0,
            rig: Rig::Standard,
        }
    }

    /// Number of actors (default 3), named `actor1`, `actor2`, ...
    pub fn actors(mut self, n: usize) -> Self {
        self.actors = n;
        self
    }

    /// Takes of every style by every actor (default 3).
    pub fn takes_per_style(mut self, k: usize) -> Self {
        self.takes = k;
        self
    }

    /// Full-pace gait cycles per take (default 4), between one cycle of acceleration and one of braking.
    pub fn cycles_per_take(mut self, c: usize) -> Self {
        self.cycles = c;
        self
    }

    /// Seed of everything random: actors, take variation, noise (default 2013).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Style names (default [`DEFAULT_STYLES`]); each must be one of [`STYLE_NAMES`].
    pub fn styles(mut self, names: &[&str]) -> Self {
        self.styles = names.iter().map(|s| (*s).to_owned()).collect();
        self
    }

    /// Style intensity `w` of every take (default 1).
    pub fn intensity(mut self, w: f64) -> Self {
        self.intensity = w;
        self
    }

    /// Frames per second (default 30).
    pub fn fps(mut self, fps: f64) -> Self {
        self.fps = fps;
        self
    }

    /// Walking directions in degrees about +Y from +Z, used in turn by successive takes (default `[180, 90]`:
    /// towards −Z, then towards +X).
    pub fn headings(mut self, degrees: &[f64]) -> Self {
        self.headings = degrees.to_vec();
        self
    }

    /// Scale of the take-to-take variation of one actor's style (default 1: speed ±4 %, cadence ±2.5 %, arm swing
    /// ±2°, head and spine ±1.5°; 0 makes an actor's takes of a style differ only by noise and heading).
    pub fn take_variation(mut self, v: f64) -> Self {
        self.variation = v;
        self
    }

    /// The skeleton of every take (default [`Rig::Standard`]); see [`WalkParams::rig`]. The takes of one seed are
    /// the same walks on every rig.
    pub fn rig(mut self, rig: Rig) -> Self {
        self.rig = rig;
        self
    }

    fn validated_styles(&self) -> Result<Vec<Style>> {
        if self.styles.is_empty() {
            return Err(invalid("styles", "at least one style is needed".into()));
        }
        for (i, s) in self.styles.iter().enumerate() {
            if self.styles[..i].contains(s) {
                return Err(invalid("styles", format!("style `{s}` is listed twice")));
            }
        }
        self.styles.iter().map(|s| Style::require(s)).collect()
    }

    /// Generates every take: styles in the given order, then actors, then takes.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] naming the parameter: no actors, takes or cycles, an unknown or repeated
    /// style, a non-finite intensity, heading or variation, an fps outside 1-1000, or no heading.
    pub fn generate(&self) -> Result<Vec<SynthTake>> {
        let styles = self.validated_styles()?;
        for (name, n) in [("actors", self.actors), ("takes_per_style", self.takes)] {
            if n == 0 {
                return Err(invalid(name, "must be at least 1".into()));
            }
        }
        if self.headings.is_empty() {
            return Err(invalid("headings", "at least one heading is needed".into()));
        }
        if !(self.variation.is_finite() && self.variation >= 0.0) {
            return Err(invalid(
                "take_variation",
                format!("must be ≥ 0, got {}", self.variation),
            ));
        }
        let actors: Vec<Actor> = (1..=self.actors)
            .map(|i| Actor::random(&format!("actor{i}"), self.seed))
            .collect();
        let mut out = Vec::with_capacity(styles.len() * self.actors * self.takes);
        for style in &styles {
            for (a, actor) in actors.iter().enumerate() {
                for k in 0..self.takes {
                    out.push(self.take(style, actor, a, k)?);
                }
            }
        }
        Ok(out)
    }

    fn take(&self, style: &Style, actor: &Actor, a: usize, k: usize) -> Result<SynthTake> {
        let seed = derive(self.seed, &[fnv1a(&style.name), a as u64, k as u64]);
        let mut r = SplitMix64::new(seed);
        let v = self.variation;
        let mut actor = actor.clone();
        let g = &mut actor.gait;
        g.speed *= 1.0 + v * r.symmetric(0.04);
        g.cadence *= 1.0 + v * r.symmetric(0.025);
        g.arm_swing += v * r.symmetric(2.0);
        g.head_pitch += v * r.symmetric(1.5);
        g.spine_lean += v * r.symmetric(1.5);
        let heading = self.headings[(a + k) % self.headings.len()];
        let origin = [r.symmetric(100.0), r.symmetric(100.0)];
        let clip = WalkParams::new(actor.clone(), style.clone())
            .intensity(self.intensity)
            .cycles(self.cycles)
            .heading(heading)
            .origin(origin)
            .fps(self.fps)
            .seed(r.next_u64())
            .rig(self.rig)
            .generate()?;
        Ok(SynthTake {
            clip,
            style: style.name.clone(),
            actor: actor.name,
            take: format!("{:03}", k + 1),
            heading,
        })
    }
}
