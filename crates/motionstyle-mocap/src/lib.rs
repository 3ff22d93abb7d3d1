//! Motion clips: skeletons, the motion matrix, a robust BVH reader and writer, forward kinematics, pose preparation
//! and gait-cycle segmentation (METHOD §0-§1 of the project's specification; §3 of Etemad & Arya 2013).
//!
//! # Layout of motion data
//! Everywhere in this workspace a motion is a matrix whose **rows are frames** and whose **columns are channels**,
//! in the order the skeleton lists them (joint by joint, in file order, each joint's channels in its own order).
//! Angles are in degrees, positions in the file's units.
//!
//! The numeric crates (warping, decomposition, networks) take plain matrices; this crate is the one that knows
//! about skeletons and files.
//!
//! # Example
//! Read a two-joint BVH clip from a string, look at its skeleton and motion, and write it back.
//!
//! ```rust
//! use motionstyle_mocap::{ChannelKind, bvh};
//!
//! let text = "\
//! HIERARCHY
//! ROOT Hips
//! {
//!   OFFSET 0 0 0
//!   CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
//!   JOINT LeftUpLeg
//!   {
//!     OFFSET 9 -6 0
//!     CHANNELS 3 Zrotation Yrotation Xrotation
//!     End Site
//!     {
//!       OFFSET 0 -43 0
//!     }
//!   }
//! }
//! MOTION
//! Frames: 3
//! Frame Time: 0.0333333
//! 0 90 0 0 0 0 0 0 10
//! 1 90 0 0 0 0 0 0 20
//! 2 90 0 0 0 0 0 0 30
//! ";
//! let clip = bvh::parse(text, "two-joints.bvh")?;
//!
//! // The skeleton: joints in file order, each with its parent, offset and channels.
//! let skeleton = clip.skeleton();
//! assert_eq!(skeleton.len(), 2);
//! let leg = skeleton.require("LeftUpLeg")?;
//! assert_eq!(skeleton.joint(leg).parent, Some(0));
//! assert_eq!(skeleton.joint(leg).offset, [9.0, -6.0, 0.0]);
//! assert_eq!(skeleton.num_channels(), 9);
//! assert_eq!(skeleton.channel_names()[8], "LeftUpLeg.Xrotation");
//!
//! // The motion: rows are frames, columns are channels.
//! assert_eq!(clip.motion().dim(), (3, 9));
//! let hip_x = clip.channel("LeftUpLeg", ChannelKind::XRotation).expect("the leg has an X rotation");
//! assert_eq!(hip_x.to_vec(), [10.0, 20.0, 30.0]);
//! assert!((clip.fps() - 30.0).abs() < 1e-3);
//!
//! // Writing and reading back gives the same clip, bit for bit.
//! let written = bvh::to_string(&clip, &bvh::WriteOptions::new());
//! assert!(written.starts_with("HIERARCHY\nROOT Hips\n"));
//! assert_eq!(bvh::parse(&written, "again.bvh")?, clip);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
// Bad data is an `Err`, never a panic: no unwrap or expect outside tests (issue 14).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![doc(test(attr(deny(warnings))))]

pub mod analysis;
pub mod asf;
/// The benches' real-data inputs, shared with the unit tests that compare the benchmarked paths.
#[cfg(test)]
#[path = "../benches/common/mod.rs"]
mod bench_inputs;
pub mod bounds;
pub mod bvh;
pub mod contact;
pub mod cycles;
pub mod dataset;
pub mod edit;
mod error;
pub mod fk;
pub mod formats;
pub mod gltf;
pub mod pose;
pub mod retarget;
pub mod rotation;
pub mod signal;
mod skeleton;
/// Reproducible pseudo-random numbers for the unit tests.
#[cfg(test)]
mod test_rng;

pub use error::{MocapError, Result};
pub use skeleton::{Channel, ChannelKind, Clip, Joint, Skeleton};
