//! Pose preparation (METHOD §0): a fitted, invertible encoding of clips as the feature matrices the numeric crates
//! learn from.
//!
//! [`PoseEncoderParams::fit`] looks at a training set once and decides the encoding; [`PoseEncoder::encode`] turns a
//! frame range of a clip (a whole take, or a gait cycle cut from it) into an [`Encoded`]: a pose matrix (frames ×
//! pose features: joint rotations) and a displacement matrix (frames × 3: where the body goes); and
//! [`PoseEncoder::decode`] turns such matrices back into a full clip with the training skeleton. Rows are frames.
//!
//! ```
//! use motionstyle_mocap::pose::{PoseEncoderParams, Representation};
//! use motionstyle_mocap::{ChannelKind::*, Clip, Joint, Skeleton};
//! use ndarray::Array2;
//!
//! let joint = |name: &str, parent, channels| Joint {
//!     name: name.into(), parent, offset: [0.0, 10.0, 0.0], channels, end_site: None,
//! };
//! let skeleton = Skeleton::new(vec![
//!     joint("Hips", None, vec![XPosition, YPosition, ZPosition, ZRotation, XRotation, YRotation]),
//!     joint("Spine", Some(0), vec![ZRotation, XRotation, YRotation]),
//!     joint("Toe", Some(0), vec![XRotation]),
//! ])?;
//! // A walk towards −z: 40 frames, the spine swaying.
//! let motion = Array2::from_shape_fn((40, 10), |(t, c)| {
//!     let t = t as f64;
//!     match c { 1 => 90.0, 2 => -3.0 * t, 5 => 180.0, 6 => 10.0 * (t / 5.0).sin(), 7 => 80.0, 9 => 5.0, _ => 0.0 }
//! });
//! let clip = Clip::new(skeleton, 1.0 / 30.0, motion)?;
//!
//! let encoder = PoseEncoderParams::new().representation(Representation::RotationVector).fit(&[&clip])?;
//! assert_eq!(encoder.dropped_joint_names(), ["Toe"]);
//! let cycle = encoder.encode(&clip, 10..30)?;
//! assert_eq!(cycle.pose.dim(), (20, encoder.n_pose_features()));
//! // Turned to the heading, the walker moves along +z.
//! assert!(cycle.displacement[[19, 2]] > 50.0);
//! let back = encoder.decode(cycle.pose.view(), cycle.displacement.view(), &cycle.placement)?;
//! assert!((back.motion()[[19, 2]] - clip.motion()[[29, 2]]).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # What is learned
//! - **Rotations of the kept joints.** Joints whose names match a drop pattern (by default fingers, thumbs, the
//!   hands' finger joints and toes, as the paper left out HDM05's; see [`DEFAULT_DROP`]) are not learned; a keep
//!   pattern overrides a drop pattern. Name patterns that the user gives and that match no joint are an error, so a
//!   typo does not silently learn the wrong joints.
//! - **The body's displacement**: see below. It is a separate matrix, because it is in length units and must not be
//!   mixed with angles (METHOD §4 fits PCA on pose channels only).
//! - Position channels of joints outside the root chain (Bandai's joints all carry them) are never learned.
//! - A channel is **constant** when its values over every frame of every training clip stay within
//!   [`PoseEncoderParams::constant_tolerance`]; it carries no information and is not learned. A joint whose rotation
//!   channels are all constant (Bandai's static `joint_Root`) is not learned at all.
//!
//! Everything not learned is written back on decode: constant channels with their value, other channels with their
//! training mean (for the rotations of dropped joints, the Euler angles of their mean rotation). Learned channels
//! therefore come back as they were; the others come back as a typical value, which is what the paper did with
//! fingers and toes.
//!
//! # The root chain, the body joint and the displacement
//! Files put the global motion in different places: CMU and Mixamo on the root `Hips`; Bandai on `Hips` below a
//! static `joint_Root`, except in four clips where `joint_Root` carries the travel and `Hips` only the bobbing. The
//! encoder therefore follows the **root chain**: from the root down through joints with a single child, to the first
//! joint with several (the pelvis, `Hips` in all of these). That last joint is the **body joint**; its rotation is
//! the body's orientation. The joints above it must not rotate (checked at fitting time: their rotation channels
//! must be constant). The body's **translation** is the sum of the position channels along the chain, each turned
//! by its parent's (constant) rotation; offsets are left out, so actors of different size agree. On decode it is
//! written into the deepest chain joint whose position channels vary over the training set (the one that actually
//! carries the translation), the other chain joints' position channels getting their training values.
//!
//! The displacement is the translation relative to the range's first frame, so every cycle starts at the origin;
//! [`Placement::start`] keeps the start to invert.
//!
//! # Heading
//! With [`PoseEncoderParams::normalise_heading`] (the default), the **heading** of a range is the direction of the
//! body's horizontal travel from its first to its last frame (the mean horizontal velocity), measured about the
//! vertical axis ([`PoseEncoderParams::up`], y by default) from the forward axis (z when y is up; x when z is up; y
//! when x is up). Both the displacement and the body joint's rotation are turned by minus the heading: the body's world
//! rotation `W = P·R` (`P` the constant rotation above it) becomes `Y(−h)·W`, and its channels are re-extracted in its
//! own Euler order. Subtracting the heading from the yaw channel alone would be right only when yaw is the first axis
//! of the joint's order, which Bandai's `Z X Y` is not. After turning, every walker travels towards +forward, so a walk
//! towards −z and one towards +x give the same numbers. A range that does not travel (walking on the spot, a single
//! frame) has no direction: its heading is 0 and nothing is turned. Decoding turns back by [`Placement::heading_deg`],
//! which may be any heading.
//!
//! # Angles: continuous, one branch
//! Every rotation has two Euler triples, `(α, β, γ)` and `(α + 180°, 180° − β, γ + 180°)`, each up to 360° per angle,
//! and files switch between them (near the middle angle's ±90° especially, where a writer's principal values flip).
//! Over the **whole clip**, before the range is cut (so a cycle gets the same numbers as its take), each three-axis
//! joint's track is made continuous: per frame, the triple or its alternative, whichever is nearer the previous
//! frame, then each angle moved by 360° to within ±180° of the previous frame. The track is then put, as a whole, on
//! the **canonical** equivalent: the branch and the 360° multiples that bring its mean nearest the joint's
//! reference triple, the principal Euler angles of its mean rotation over the training set. One posture thus has
//! one set of numbers in every sequence. Joints with a constant rotation channel keep their branch (switching would
//! move the constant); joints with one or two rotation channels are unwrapped channel by channel.
//!
//! # Representations
//! [`Representation::Euler`] learns the channels as above (the paper's). Near gimbal lock, where the middle angle
//! approaches ±90° (the Bandai spine's x angle sits at 77-88°), the outer two angles swing against each other by
//! large amounts for small rotations, and a model learning them independently can produce postures far from the
//! data. [`Representation::RotationVector`] learns, per three-axis joint, `v` with `R = R_mean · exp(v)` (degrees),
//! which is smooth everywhere a joint goes (up to half a turn from its mean); decode converts back to each joint's
//! own Euler order, continuous in time and canonical.
//!
//! Round trip: `decode(encode(x))` gives back the learned joints' rotations and the body's translation to rounding
//! (as rotations: Euler triples may differ by the branch equivalence).
//!
//! # Frame rate
//! Nothing here changes the frame rate, and the encoder does not look at frame times: clips of different rates
//! encode side by side. Resample first with [`crate::edit::resample`] when a model must see one rate; it is never
//! done silently. [`Placement::frame_time`] carries the source's frame time to the decoded clip.
//!
//! # Limits
//! - At exact gimbal lock (a middle angle of exactly ±90°) only the sum or difference of the outer angles is
//!   defined; the Euler track then jumps in those two angles (the rotation does not). Use
//!   [`Representation::RotationVector`] for joints that go there.
//! - Position channels below the body joint that vary across the training set (the same bone measured differently
//!   in different files) are not learned: they come back as their training mean.
//! - Encoding a range reads the whole clip (to make its angles continuous), so encoding many cycles of one take
//!   costs one pass over the take per cycle.

pub(crate) mod branch;
mod codec;
mod fit;
mod heading;
mod params;
mod validate;

use ndarray::Array2;
use serde::{Deserialize, Serialize};

use crate::Skeleton;
use crate::rotation::{EulerOrder, Quat};

pub use codec::CodecScratch;
pub use params::{Axis, DEFAULT_DROP, PoseEncoderParams, Representation, ValidPoseEncoderParams};

/// Where an encoded range was in the world, to put a decoded one back (or elsewhere).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// The heading, degrees about the vertical from the forward axis (0 without heading normalisation).
    pub heading_deg: f64,
    /// The body's translation (the chain's position channels, offsets left out) on the range's first frame.
    pub start: [f64; 3],
    /// Seconds between frames of the decoded clip (the source's, when encoding).
    pub frame_time: f64,
}

/// One encoded frame range.
#[derive(Clone, Debug, PartialEq)]
pub struct Encoded {
    /// Frames × pose features (see [`PoseEncoder::pose_feature_names`]).
    pub pose: Array2<f64>,
    /// Frames × 3: the body's translation relative to the first frame, in the heading frame (columns x, y, z).
    pub displacement: Array2<f64>,
    /// Heading, start and frame time, to decode back into place.
    pub placement: Placement,
    /// The name of each pose column (the encoder's list, shared: an encoding does not copy it).
    pub pose_names: std::sync::Arc<[String]>,
}

impl Default for Encoded {
    /// No frame, at the origin, with a frame time of 0: a buffer for [`PoseEncoder::encode_into`] to fill.
    fn default() -> Self {
        Self {
            pose: Array2::zeros((0, 0)),
            displacement: Array2::zeros((0, 3)),
            placement: Placement {
                heading_deg: 0.0,
                start: [0.0; 3],
                frame_time: 0.0,
            },
            pose_names: std::sync::Arc::from([]),
        }
    }
}

/// How one learned joint becomes features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Coding {
    /// A three-axis joint as Euler angles; only the `learned` channels are features.
    Euler {
        order: EulerOrder,
        columns: [usize; 3],
        learned: [bool; 3],
        reference: [f64; 3],
        allow_alternative: bool,
    },
    /// A three-axis joint as the rotation vector (degrees) relative to its mean rotation.
    RotationVector {
        order: EulerOrder,
        columns: [usize; 3],
        mean: Quat,
        reference: [f64; 3],
    },
    /// A joint with one or two rotation channels: each varying one as an unwrapped angle.
    Angles {
        columns: Vec<usize>,
        reference: Vec<f64>,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct LearnedJoint {
    joint: usize,
    coding: Coding,
    first_feature: usize,
    /// The body joint under heading normalisation: turned before encoding and after decoding.
    is_body: bool,
}

/// The fitted encoding (see the module docs); serialisable, so that a model file can carry it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseEncoder {
    skeleton: Skeleton,
    frame_time: f64,
    representation: Representation,
    normalise_heading: bool,
    up: Axis,
    dropped: Vec<bool>,
    constant: Vec<bool>,
    write_back: Vec<f64>,
    chain: heading::RootChain,
    joints: Vec<LearnedJoint>,
    pose_names: std::sync::Arc<[String]>,
    /// Set once [`PoseEncoder::validate`] has passed (never written to a file: a read encoder is checked anew).
    #[serde(skip)]
    checked: Checked,
}

/// Whether an encoder passed its validation. An encoder cannot change once built or read, so one pass is enough;
/// encode and decode, which validate on every call, then cost no more for it. Not part of an encoder's value:
/// any two compare equal.
#[derive(Clone, Debug, Default)]
struct Checked(std::sync::OnceLock<()>);

impl PartialEq for Checked {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Names of the displacement columns.
const DISPLACEMENT_NAMES: [&str; 3] = ["displacement.x", "displacement.y", "displacement.z"];

impl PoseEncoder {
    /// The training skeleton (the first training clip's), which decoded clips have.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The first training clip's frame time.
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// The rotation representation.
    pub fn representation(&self) -> Representation {
        self.representation
    }

    /// The vertical axis: the displacement's other two columns are the horizontal plane.
    pub fn up(&self) -> Axis {
        self.up
    }

    /// Number of pose features (columns of [`Encoded::pose`]).
    pub fn n_pose_features(&self) -> usize {
        self.pose_names.len()
    }

    /// Number of displacement features (columns of [`Encoded::displacement`]): always 3.
    pub fn n_displacement_features(&self) -> usize {
        DISPLACEMENT_NAMES.len()
    }

    /// The pose columns' names: `Joint.Zrotation` for Euler channels, `Joint.rotvec_x` (y, z) for rotation
    /// vectors.
    pub fn pose_feature_names(&self) -> &[String] {
        &self.pose_names
    }

    /// The displacement columns' names: `displacement.x`, `.y`, `.z` (world axes after turning to the heading).
    pub fn displacement_feature_names(&self) -> [&'static str; 3] {
        DISPLACEMENT_NAMES
    }

    /// Every feature's name: the pose columns, then the displacement columns.
    pub fn feature_names(&self) -> Vec<String> {
        let mut v = self.pose_names.to_vec();
        v.extend(DISPLACEMENT_NAMES.iter().map(|s| (*s).to_owned()));
        v
    }

    /// The joints left out by the drop/keep patterns, in skeleton order.
    pub fn dropped_joint_names(&self) -> Vec<&str> {
        self.skeleton
            .joints()
            .iter()
            .zip(&self.dropped)
            .filter(|(_, d)| **d)
            .map(|(j, _)| j.name.as_str())
            .collect()
    }

    /// Columns of the channels found constant over the training set, ascending.
    pub fn constant_channels(&self) -> Vec<usize> {
        (0..self.constant.len())
            .filter(|&c| self.constant[c])
            .collect()
    }

    /// The value written into channel `column` wherever it is not learned (constant value or training mean).
    ///
    /// # Panics
    /// If `column >= self.skeleton().num_channels()`.
    pub fn write_back_value(&self, column: usize) -> f64 {
        self.write_back[column]
    }

    /// The body joint's name: the last joint of the root chain, whose rotation is the body's orientation.
    pub fn body_joint(&self) -> &str {
        &self.skeleton.joint(self.chain.body()).name
    }

    /// The name of the joint whose position channels receive the decoded translation, if any joint of the root
    /// chain has position channels.
    pub fn translation_joint(&self) -> Option<&str> {
        self.chain
            .translation_joint
            .map(|k| self.skeleton.joint(self.chain.joints[k]).name.as_str())
    }
}
