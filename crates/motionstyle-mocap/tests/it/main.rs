//! The integration tests of motionstyle-mocap, one module per area.

mod analysis;
mod asf;
mod bounds;
mod bvh;
mod contact;
mod cost;
mod counting;
mod cycles;
mod cycles_online;
mod dataset;
mod fk;
mod gltf;
mod gltf_blender;
mod gltf_body;
mod gltf_three;
mod pose;
mod retarget;
mod retarget_data;
mod rotation;

use motionstyle_mocap::{ChannelKind, Clip};

/// One neutral synthetic take (the first of the default set with one actor and one take per style).
pub fn walker() -> Clip {
    motionstyle_synth::SynthParams::new()
        .actors(1)
        .takes_per_style(1)
        .generate()
        .expect("the default synthetic set generates")
        .swap_remove(0)
        .clip
}

/// `clip` with its root (joint 0) moved `speed` units per second along x and `lift(t)` units up at frame `t`:
/// feet that slide and leave the floor, for the foot-contact tests.
pub fn slid(clip: &Clip, speed: f64, lift: impl Fn(usize) -> f64) -> Clip {
    let column = |kind| {
        clip.skeleton()
            .column(0, kind)
            .expect("the root has translation channels")
    };
    let (x, y) = (
        column(ChannelKind::XPosition),
        column(ChannelKind::YPosition),
    );
    let mut motion = clip.motion().to_owned();
    for (t, mut row) in motion.rows_mut().into_iter().enumerate() {
        row[x] += speed * t as f64 * clip.frame_time();
        row[y] += lift(t);
    }
    clip.with_motion(motion).expect("same shape")
}
