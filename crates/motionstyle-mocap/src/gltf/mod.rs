//! glTF 2.0 export: clips → a binary `.glb`, or a `.gltf` with its `.bin`, for game engines (Bevy, Godot, Unity
//! with glTFast, Unreal, three.js all load glTF animations; none loads BVH at run time).
//!
//! # What is written
//! - **Nodes**: one per joint, in skeleton order (node `i` is joint `i`, node 0 the root and, without the body,
//!   the scene's only root node), named **exactly** as the joints are, with the rest offsets as translations (in
//!   metres) and no rotation. End Sites are not written (an engine has nothing to attach to them). A joint whose
//!   position channels never change takes their value as its translation (the Bandai files repeat each offset
//!   there).
//! - **Animations**: one per clip, named as given, each with one time accessor (frame `f` at `f × frame_time`
//!   seconds, rounded once to `f32`, with exact `min`/`max`), a `rotation` channel for every joint that has
//!   rotation channels (unit quaternions composed from the joint's own channels in their listed order, each key in
//!   the hemisphere of the previous one so that slerp takes the short way) and a `translation` channel for the root
//!   and for every other joint whose position channels move. Interpolation is `LINEAR`.
//! - **Units and axes**: positions are multiplied by [`WriteOptions::scale`] (metres per file unit, 0.01 by default
//!   for centimetre BVH); the axes are kept, so a Y-up source (BVH's convention, CMU's ASF) stays Y-up as glTF
//!   requires.
//! - **Skin** (on request, [`WriteOptions::skin`]): one skin over all joint nodes with the rest pose's inverse bind
//!   matrices, for engines that want a skeleton object; without the body no mesh is attached.
//! - **Body** (on request, [`WriteOptions::body`]): a skinned stick body, so that viewers which draw meshes only
//!   (most of them) show the motion, and Blender imports an armature deforming a mesh, one action per clip,
//!   instead of an empty per joint.
//!   - One mesh of one triangle primitive: a box along each bone, from a joint to each child whose translation
//!     does not move and to its End Site (a child whose translation is animated, as Bandai's hips under their
//!     still root, is joined by no box: the link stretches), and a short cap at each joint that ends a bone but
//!     starts none (Bandai's head, hands and toes). Boxes are 2.4 % of the body's longest path along its bones
//!     thick (4.7 cm on a Bandai actor, whose hand-to-foot path is 1.97 m); caps, and the boxes to the End Sites of
//!     joints with no other bone, 1.5 times that.
//!   - `POSITION` (bind pose, metres), `NORMAL` (flat, one per face), `JOINTS_0` and `WEIGHTS_0` with one joint
//!     of weight 1 per vertex (the joint the bone hangs from), `u16` indices (`u32` past 65 535 vertices), and one
//!     material (matte clay, `body`).
//!   - The skin above carries it (written whether or not [`WriteOptions::skin`] asks), from a node named `body`
//!     that comes after the joint nodes (node `i` is still joint `i`) and is a second root of the scene, without a
//!     transform, as glTF wants of a skinned mesh.
//!   - three.js computes a skinned mesh's culling sphere once, in its first pose: an application that plays a
//!     walk which travels far from where it starts should set `frustumCulled = false` on the mesh or recompute
//!     the sphere, as for any skinned glTF.
//! - One buffer, one buffer view per accessor, every view 4-byte aligned.
//!
//! Several clips go into one file as several animations over the same nodes, so they must share a skeleton
//! (same joints, parents, channels and offsets), which the styles of one translation do.
//!
//! ```
//! use motionstyle_mocap::{bvh, gltf};
//!
//! let text = "HIERARCHY\nROOT Hips {\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition \
//!             Zrotation Xrotation Yrotation\n  JOINT Spine {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation \
//!             Xrotation Yrotation\n    End Site { OFFSET 0 10 0 }\n  }\n}\n\
//!             MOTION\nFrames: 2\nFrame Time: 0.5\n0 90 0 0 0 0 0 0 0\n1 90 0 0 10 0 0 20 0\n";
//! let clip = bvh::parse(text, "walk.bvh")?;
//! let glb = gltf::to_glb(&[("walk", &clip)], &gltf::WriteOptions::new())?;
//! assert_eq!(&glb[..4], b"glTF");
//! assert_eq!(glb.len() % 4, 0);
//! // With a body of two boxes (hips to spine, spine to its End Site) that any viewer draws.
//! let shown = gltf::to_glb(&[("walk", &clip)], &gltf::WriteOptions::new().body(true))?;
//! assert!(shown.len() > glb.len() + 2 * 24 * 48);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod body;
mod document;
mod glb;

use std::path::Path;

use crate::{Clip, MocapError, Result};

/// Settings of the glTF writer. Construction cannot fail; [`to_glb`] and [`to_gltf`] validate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WriteOptions {
    scale: f64,
    skin: bool,
    body: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            scale: 0.01,
            skin: false,
            body: false,
        }
    }
}

impl WriteOptions {
    /// The defaults: 0.01 m per unit, no skin, no body.
    pub fn new() -> Self {
        Self::default()
    }

    /// Metres per length unit of the clips. Default 0.01 (centimetre BVH, and what [`crate::asf`] produces);
    /// must be positive and finite.
    pub fn scale(mut self, metres_per_unit: f64) -> Self {
        self.scale = metres_per_unit;
        self
    }

    /// Whether to write a skin over the joint nodes. Default `false` (a skin-less node hierarchy).
    pub fn skin(mut self, skin: bool) -> Self {
        self.skin = skin;
        self
    }

    /// Whether to add a skinned stick body (see the [module](self) docs), which implies the skin. Default
    /// `false`: the writer's plain output is the node hierarchy an engine retargets onto its own character,
    /// which a placeholder mesh would only be in the way of; a file meant to be looked at (the demo's, a
    /// viewer's) asks for the body.
    pub fn body(mut self, body: bool) -> Self {
        self.body = body;
        self
    }

    /// The scale set by [`WriteOptions::scale`].
    pub fn metres_per_unit(&self) -> f64 {
        self.scale
    }

    /// Whether [`WriteOptions::skin`] asked for a skin (the body writes one either way).
    pub fn skinned(&self) -> bool {
        self.skin
    }

    /// Whether [`WriteOptions::body`] asked for a body.
    pub fn has_body(&self) -> bool {
        self.body
    }
}

/// The clips as a binary glTF (`.glb`): one animation per `(name, clip)`.
///
/// # Errors
/// [`MocapError::InvalidParameter`] when `clips` is empty, a clip has no frame, two clips share a name, the clips
/// do not share one skeleton, the scale is not a positive finite number, a frame time is too small to give
/// increasing 32-bit key times, or the file would pass the 4 GiB limit of GLB; with `name` `body` when a body is
/// asked for and no bone is long enough to draw (every joint at one point, or every link animated) or the
/// skeleton has more than 65 536 joints; [`MocapError::OutOfRange`] when a time, translation, rest position or
/// body vertex would not fit an `f32` (the file would hold an infinity, which glTF forbids), naming the clip,
/// joint and frame.
pub fn to_glb(clips: &[(&str, &Clip)], options: &WriteOptions) -> Result<Vec<u8>> {
    glb_named(clips, options, "<memory>")
}

/// [`to_glb`], naming the output `file` in errors.
fn glb_named(clips: &[(&str, &Clip)], options: &WriteOptions, file: &str) -> Result<Vec<u8>> {
    let (json, bin) = document::build(clips, options, None, file)?;
    glb::container(&json, &bin).ok_or_else(|| MocapError::InvalidParameter {
        name: "clips",
        reason: "the GLB would be larger than 4 GiB".into(),
    })
}

/// The clips as glTF JSON text and its binary buffer, which the JSON refers to as `bin_uri` (a relative URI such
/// as `walk.bin`).
///
/// # Errors
/// As [`to_glb`].
pub fn to_gltf(
    clips: &[(&str, &Clip)],
    options: &WriteOptions,
    bin_uri: &str,
) -> Result<(String, Vec<u8>)> {
    document::build(clips, options, Some(bin_uri.to_owned()), "<memory>")
}

/// Writes the clips to `path` as GLB.
///
/// # Errors
/// As [`to_glb`], and [`MocapError::Io`] when the file cannot be written.
pub fn write_glb(path: &Path, clips: &[(&str, &Clip)], options: &WriteOptions) -> Result<()> {
    write(
        path,
        &glb_named(clips, options, &path.display().to_string())?,
    )
}

/// Writes the clips to `path` as `.gltf` JSON, with the buffer in a `.bin` file of the same stem beside it.
///
/// # Errors
/// As [`to_glb`]; [`MocapError::InvalidParameter`] when `path` has no file name; [`MocapError::Io`] when a file
/// cannot be written.
pub fn write_gltf(path: &Path, clips: &[(&str, &Clip)], options: &WriteOptions) -> Result<()> {
    let bin_path = path.with_extension("bin");
    let bin_name = bin_path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| MocapError::InvalidParameter {
            name: "path",
            reason: format!("`{}` has no UTF-8 file name", path.display()),
        })?;
    let uri: String = bin_name
        .bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' => {
                (b as char).to_string()
            }
            _ => format!("%{b:02X}"),
        })
        .collect();
    let (json, bin) = document::build(clips, options, Some(uri), &path.display().to_string())?;
    write(&bin_path, &bin)?;
    write(path, json.as_bytes())
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|source| MocapError::Io {
        path: path.to_owned(),
        source,
    })
}
