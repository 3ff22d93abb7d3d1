//! Gait parameters, named styles and actors: the `P`, `S` and `w` of the paper's model `Y = P + w·S + e` (§3),
//! expressed on interpretable gait parameters rather than on raw channels.

use super::rng::{SplitMix64, derive, fnv1a};
use motionstyle_mocap::{MocapError, Result};

/// The parameters of one procedural walk. Angles in degrees, lengths in centimetres.
///
/// A walker's gait is its actor's own neutral gait (`P`, including the actor's personal offsets) plus `w` times its
/// style's difference (`S`, see [`Style::apply`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Gait {
    /// Walking speed at full pace, cm/s.
    pub speed: f64,
    /// Steps per minute at full pace (two steps make a cycle).
    pub cadence: f64,
    /// Lateral distance between the two feet's tracks.
    pub step_width: f64,
    /// Arm swing: half the peak-to-peak shoulder flexion.
    pub arm_swing: f64,
    /// Mean shoulder flexion (positive = arms held forward).
    pub arm_forward: f64,
    /// Shoulder abduction (arms away from the body).
    pub arm_abduction: f64,
    /// Mean elbow flexion.
    pub elbow: f64,
    /// Forward bend of the spine (split between `Spine` and `Spine1`).
    pub spine_lean: f64,
    /// Forward bend of neck and head (negative = head up).
    pub head_pitch: f64,
    /// Shoulders dropped and rounded forward.
    pub shoulder_slump: f64,
    /// How much lower the pelvis rides than the straight-legged height (bent knees).
    pub pelvis_drop: f64,
    /// Vertical excursion of the pelvis over a step (peak to peak).
    pub bob: f64,
    /// Forward tilt of the pelvis.
    pub pelvis_tilt: f64,
    /// Pelvis rotation about the vertical (half peak to peak).
    pub pelvis_twist: f64,
    /// Pelvis list (drop of the swing side, half peak to peak).
    pub pelvis_roll: f64,
    /// Lateral sway of the pelvis towards the stance foot.
    pub sway: f64,
    /// Peak lift of the swing foot above its straight path.
    pub clearance: f64,
    /// Heel lift at toe-off (foot plantar flexion).
    pub toe_off: f64,
    /// Toes up at heel strike (foot dorsiflexion).
    pub heel_strike: f64,
}

impl Gait {
    /// A plain adult walk: 125 cm/s at 112 steps/min (a 1.07 s cycle, 32 frames at 30 fps), 16° arm swing.
    pub fn neutral() -> Self {
        Self {
            speed: 125.0,
            cadence: 112.0,
            step_width: 14.0,
            arm_swing: 16.0,
            arm_forward: 3.0,
            arm_abduction: 7.0,
            elbow: 15.0,
            spine_lean: 2.0,
            head_pitch: 4.0,
            shoulder_slump: 0.0,
            pelvis_drop: 3.0,
            bob: 4.0,
            pelvis_tilt: 4.0,
            pelvis_twist: 5.0,
            pelvis_roll: 4.0,
            sway: 2.5,
            clearance: 4.0,
            toe_off: 30.0,
            heel_strike: 15.0,
        }
    }

    /// All fields, in declaration order: the one place that lists them, for arithmetic on gaits.
    fn fields_mut(&mut self) -> [&mut f64; 19] {
        [
            &mut self.speed,
            &mut self.cadence,
            &mut self.step_width,
            &mut self.arm_swing,
            &mut self.arm_forward,
            &mut self.arm_abduction,
            &mut self.elbow,
            &mut self.spine_lean,
            &mut self.head_pitch,
            &mut self.shoulder_slump,
            &mut self.pelvis_drop,
            &mut self.bob,
            &mut self.pelvis_tilt,
            &mut self.pelvis_twist,
            &mut self.pelvis_roll,
            &mut self.sway,
            &mut self.clearance,
            &mut self.toe_off,
            &mut self.heel_strike,
        ]
    }

    fn zero() -> Self {
        let mut g = Self::neutral();
        for f in g.fields_mut() {
            *f = 0.0;
        }
        g
    }

    /// Checks that the gait can be walked: finite values, positive speed and cadence, amplitudes not negative.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<()> {
        let mut g = self.clone();
        let names = [
            "speed",
            "cadence",
            "step_width",
            "arm_swing",
            "arm_forward",
            "arm_abduction",
            "elbow",
            "spine_lean",
            "head_pitch",
            "shoulder_slump",
            "pelvis_drop",
            "bob",
            "pelvis_tilt",
            "pelvis_twist",
            "pelvis_roll",
            "sway",
            "clearance",
            "toe_off",
            "heel_strike",
        ];
        for (name, v) in names.into_iter().zip(g.fields_mut()) {
            let v = *v;
            let bad = if !v.is_finite() {
                Some("is not finite")
            } else if (name == "speed" || name == "cadence") && v <= 0.0 {
                Some("must be positive")
            } else if ["arm_swing", "bob", "clearance", "step_width", "pelvis_drop"].contains(&name)
                && v < 0.0
            {
                Some("must not be negative")
            } else {
                None
            };
            if let Some(why) = bad {
                return Err(MocapError::InvalidParameter {
                    name: "gait",
                    reason: format!("`{name}` = {v} {why}"),
                });
            }
        }
        if self.cadence > 200.0 || self.speed > 300.0 {
            return Err(MocapError::InvalidParameter {
                name: "gait",
                reason: format!(
                    "speed {} cm/s at {} steps/min is running, not walking",
                    self.speed, self.cadence
                ),
            });
        }
        Ok(())
    }
}

/// A named style: the difference `S` it makes to a gait.
///
/// In `delta`, `speed` and `cadence` are relative changes (`0.2` = 20 % faster); every other field is added in
/// degrees or centimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// The label written to data sets.
    pub name: String,
    /// The style's effect at intensity 1.
    pub delta: Gait,
}

/// Names of the built-in styles, in the order [`Style::preset`] knows them.
pub const STYLE_NAMES: [&str; 7] = [
    "neutral",
    "happy",
    "sad",
    "energetic",
    "tired",
    "young",
    "old",
];

impl Style {
    /// A built-in style, or `None` for an unknown name (see [`STYLE_NAMES`]).
    ///
    /// The styles differ the way captured ones do: happy and energetic walks are faster, with longer steps,
    /// bigger arm swing and the head up; sad and tired ones are slow with short steps, little arm swing and the
    /// head and spine bent forward; old walkers are stooped, slow, with bent knees, a wider stance and low feet;
    /// young ones are brisk and bouncy.
    pub fn preset(name: &str) -> Option<Self> {
        let mut d = Gait::zero();
        match name {
            "neutral" => {}
            "happy" => {
                (d.speed, d.cadence, d.arm_swing, d.elbow, d.head_pitch) =
                    (0.18, 0.07, 12.0, 8.0, -9.0);
                (d.spine_lean, d.bob, d.clearance, d.pelvis_twist) = (-2.0, 1.5, 1.5, 2.0);
                (d.arm_abduction, d.sway) = (4.0, 0.5);
            }
            "sad" => {
                (d.speed, d.cadence, d.arm_swing, d.elbow, d.head_pitch) =
                    (-0.3, -0.14, -11.0, -5.0, 22.0);
                (d.spine_lean, d.shoulder_slump, d.bob, d.clearance) = (9.0, 8.0, -1.5, -1.5);
                (d.toe_off, d.pelvis_twist, d.arm_abduction) = (-8.0, -2.0, -4.0);
            }
            "energetic" => {
                (d.speed, d.cadence, d.arm_swing, d.elbow, d.head_pitch) =
                    (0.28, 0.12, 16.0, 30.0, -5.0);
                (d.spine_lean, d.bob, d.clearance, d.pelvis_twist) = (1.0, 1.0, 2.5, 3.0);
                d.toe_off = 6.0;
            }
            "tired" => {
                (d.speed, d.cadence, d.arm_swing, d.head_pitch, d.spine_lean) =
                    (-0.32, -0.16, -9.0, 14.0, 7.0);
                (d.pelvis_drop, d.bob, d.clearance, d.toe_off) = (3.0, -1.5, -2.0, -10.0);
                (d.sway, d.shoulder_slump, d.step_width) = (1.5, 5.0, 3.0);
            }
            "young" => {
                (d.speed, d.cadence, d.arm_swing, d.head_pitch, d.spine_lean) =
                    (0.1, 0.06, 6.0, -4.0, -2.0);
                (d.bob, d.clearance, d.toe_off, d.pelvis_twist) = (2.0, 1.0, 5.0, 1.5);
            }
            "old" => {
                (d.speed, d.cadence, d.arm_swing, d.elbow, d.head_pitch) =
                    (-0.35, -0.1, -8.0, 15.0, -6.0);
                (d.spine_lean, d.pelvis_tilt, d.pelvis_drop, d.step_width) = (18.0, 6.0, 5.0, 8.0);
                (d.bob, d.clearance, d.toe_off, d.heel_strike) = (-2.0, -2.0, -14.0, -8.0);
                (d.shoulder_slump, d.arm_abduction, d.sway, d.arm_forward) = (5.0, 5.0, 1.0, 6.0);
            }
            _ => return None,
        }
        Some(Self {
            name: name.to_owned(),
            delta: d,
        })
    }

    /// A built-in style by name.
    ///
    /// # Errors
    /// [`MocapError::InvalidParameter`] (`styles`) for an unknown name, listing the known ones.
    pub fn require(name: &str) -> Result<Self> {
        Self::preset(name).ok_or_else(|| MocapError::InvalidParameter {
            name: "styles",
            reason: format!(
                "unknown style `{name}`; known styles: {}",
                STYLE_NAMES.join(", ")
            ),
        })
    }

    /// `base + w·S`: speed and cadence scale by `1 + w·delta`, every other field moves by `w·delta`. Amplitudes
    /// that would turn negative are clamped to zero, and speed and cadence to a fifth of the base.
    pub fn apply(&self, base: &Gait, w: f64) -> Gait {
        let mut out = base.clone();
        let mut delta = self.delta.clone();
        for (i, (o, d)) in out
            .fields_mut()
            .into_iter()
            .zip(delta.fields_mut())
            .enumerate()
        {
            *o = if i < 2 {
                *o * (1.0 + w * *d).max(0.2)
            } else {
                *o + w * *d
            };
        }
        for v in [
            &mut out.arm_swing,
            &mut out.bob,
            &mut out.clearance,
            &mut out.step_width,
            &mut out.pelvis_drop,
        ] {
            *v = v.max(0.0);
        }
        out
    }
}

/// One synthetic performer: body size, personal gait (`P` of the model) and noise level (`e`).
#[derive(Clone, Debug, PartialEq)]
pub struct Actor {
    /// The label written to data sets.
    pub name: String,
    /// Bone lengths relative to the default skeleton.
    pub scale: f64,
    /// The actor's own neutral walk.
    pub gait: Gait,
    /// Amplitude of the smooth random wobble added to upper-body angles, in degrees.
    pub noise: f64,
}

impl Actor {
    /// A reproducible random actor: scale in [0.9, 1.1]; speed and cadence within ±8 % and ±5 % of
    /// [`Gait::neutral`] times `√scale` and `1/√scale` (so that stride length follows leg length); personal offsets of a few degrees on arm swing, elbow,
    /// spine, head and pelvis, a few centimetres on stance width; noise 0.4-1.0°.
    pub fn random(name: &str, seed: u64) -> Self {
        let mut r = SplitMix64::new(derive(seed, &[fnv1a("actor"), fnv1a(name)]));
        let scale = r.uniform(0.9, 1.1);
        let mut g = Gait::neutral();
        g.speed *= (1.0 + r.symmetric(0.08)) * scale.sqrt();
        // Dynamic similarity (equal Froude numbers): stride length in proportion to leg length.
        g.cadence *= (1.0 + r.symmetric(0.05)) / scale.sqrt();
        g.arm_swing += r.symmetric(4.0);
        g.arm_forward += r.symmetric(3.0);
        g.arm_abduction += r.symmetric(2.0);
        g.elbow += r.symmetric(6.0);
        g.spine_lean += r.symmetric(3.0);
        g.head_pitch += r.symmetric(4.0);
        g.pelvis_tilt += r.symmetric(3.0);
        g.pelvis_twist += r.symmetric(1.5);
        g.step_width += r.symmetric(3.0);
        g.bob += r.symmetric(1.0);
        let noise = r.uniform(0.4, 1.0);
        Self {
            name: name.to_owned(),
            scale,
            gait: g,
            noise,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_style_exists_and_neutral_changes_nothing() {
        for n in STYLE_NAMES {
            assert_eq!(Style::preset(n).unwrap().name, n);
        }
        assert!(Style::preset("angry").is_none());
        let g = Gait::neutral();
        assert_eq!(Style::preset("neutral").unwrap().apply(&g, 0.7), g);
    }

    #[test]
    fn intensity_scales_the_difference_linearly() {
        let g = Gait::neutral();
        let happy = Style::preset("happy").unwrap();
        let half = happy.apply(&g, 0.5);
        let full = happy.apply(&g, 1.0);
        assert!(
            ((full.arm_swing - g.arm_swing) - 2.0 * (half.arm_swing - g.arm_swing)).abs() < 1e-12
        );
        assert!(((full.speed - g.speed) - 2.0 * (half.speed - g.speed)).abs() < 1e-9);
    }

    #[test]
    fn validation_names_the_bad_field() {
        let mut g = Gait::neutral();
        g.bob = f64::NAN;
        let e = g.validate().unwrap_err().to_string();
        assert!(e.contains("bob"), "{e}");
        let mut g = Gait::neutral();
        g.cadence = 0.0;
        assert!(g.validate().unwrap_err().to_string().contains("cadence"));
        assert!(Gait::neutral().validate().is_ok());
        assert!(
            Style::require("grumpy")
                .unwrap_err()
                .to_string()
                .contains("neutral, happy")
        );
    }

    #[test]
    fn actors_are_reproducible_and_distinct() {
        assert_eq!(Actor::random("a", 5), Actor::random("a", 5));
        assert_ne!(Actor::random("a", 5), Actor::random("b", 5));
        for i in 0..20 {
            let a = Actor::random(&format!("x{i}"), 1);
            assert!((0.9..1.1).contains(&a.scale));
            assert!(a.gait.validate().is_ok());
        }
    }
}
