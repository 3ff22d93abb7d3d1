//! The deep-chain clip that `benches/deep.rs` times and `tests/it/cost.rs` counts: one copy, included by both
//! with `#[path]` (a bench and an integration test cannot share a module otherwise, and a test-only builder does
//! not belong in the library's API).

use motionstyle_mocap::{ChannelKind, Clip, Joint, Skeleton};
use ndarray::Array2;

/// A chain of `n` joints, each one unit above its parent: the root with six channels, the others with three
/// rotations, an End Site at the bottom; `frames` frames of small varying angles.
///
/// # Panics
/// For `n` = 0 (a skeleton needs a root).
pub fn chain(n: usize, frames: usize) -> Clip {
    let joints: Vec<Joint> = (0..n)
        .map(|i| Joint {
            name: format!("j{i}"),
            parent: i.checked_sub(1),
            offset: [0.0, 1.0, 0.0],
            channels: if i == 0 {
                ChannelKind::ALL.to_vec()
            } else {
                vec![
                    ChannelKind::ZRotation,
                    ChannelKind::XRotation,
                    ChannelKind::YRotation,
                ]
            },
            end_site: (i + 1 == n).then_some([0.0, 1.0, 0.0]),
        })
        .collect();
    let skeleton = Skeleton::new(joints).expect("a chain with a root is a valid skeleton");
    let width = skeleton.num_channels();
    let motion = Array2::from_shape_fn((frames, width), |(f, c)| ((f * 7 + c) % 13) as f64 * 0.1);
    Clip::new(skeleton, 1.0 / 30.0, motion).expect("small finite angles make a valid clip")
}
