//! The glTF JSON document and its binary buffer, built from clips.

use serde::Serialize;

use super::WriteOptions;
use super::body;
use super::glb::Buffer;
use crate::rotation::Quat;
use crate::{Clip, MocapError, Result, Skeleton, bounds};

const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
/// Buffer view targets: vertex attributes and triangle indices.
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// The body's colour (linear RGBA): a light clay, which reads against dark and light backgrounds alike.
const BODY_COLOUR: [f64; 4] = [0.8, 0.5, 0.3, 1.0];

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Document {
    asset: Asset,
    scene: usize,
    scenes: Vec<Scene>,
    nodes: Vec<Node>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    skins: Vec<Skin>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    meshes: Vec<Mesh>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    materials: Vec<Material>,
    animations: Vec<Animation>,
    accessors: Vec<Accessor>,
    buffer_views: Vec<BufferView>,
    buffers: Vec<BufferDef>,
}

#[derive(Serialize)]
struct Asset {
    version: &'static str,
    generator: &'static str,
}

#[derive(Serialize)]
struct Scene {
    nodes: Vec<usize>,
}

#[derive(Serialize)]
struct Node {
    name: String,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    children: Vec<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    translation: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mesh: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    skin: Option<usize>,
}

#[derive(Serialize)]
struct Mesh {
    name: &'static str,
    primitives: Vec<Primitive>,
}

#[derive(Serialize)]
struct Primitive {
    attributes: Attributes,
    indices: usize,
    material: usize,
}

#[derive(Serialize)]
struct Attributes {
    #[serde(rename = "POSITION")]
    position: usize,
    #[serde(rename = "NORMAL")]
    normal: usize,
    #[serde(rename = "JOINTS_0")]
    joints: usize,
    #[serde(rename = "WEIGHTS_0")]
    weights: usize,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Material {
    name: &'static str,
    pbr_metallic_roughness: Pbr,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Pbr {
    base_color_factor: [f64; 4],
    metallic_factor: f64,
    roughness_factor: f64,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Skin {
    inverse_bind_matrices: usize,
    skeleton: usize,
    joints: Vec<usize>,
}

#[derive(Serialize)]
struct Animation {
    name: String,
    channels: Vec<Channel>,
    samplers: Vec<Sampler>,
}

#[derive(Serialize)]
struct Channel {
    sampler: usize,
    target: Target,
}

#[derive(Serialize)]
struct Target {
    node: usize,
    path: &'static str,
}

#[derive(Serialize)]
struct Sampler {
    input: usize,
    output: usize,
    interpolation: &'static str,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Accessor {
    buffer_view: usize,
    component_type: u32,
    count: usize,
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    min: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max: Option<Vec<f64>>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct BufferView {
    buffer: usize,
    byte_offset: usize,
    byte_length: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    target: Option<u32>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct BufferDef {
    byte_length: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    uri: Option<String>,
}

/// Accessors over one growing buffer, one buffer view each.
#[derive(Default)]
struct Data {
    buffer: Buffer,
    views: Vec<BufferView>,
    accessors: Vec<Accessor>,
}

impl Data {
    /// Adds `values` as an accessor of `width` floats per element (`kind` "SCALAR", "VEC3"...). With `bounds`,
    /// min and max are the exact per-component extremes of the stored `f32`s, as the validator recomputes them.
    /// `target` is the buffer view's, for vertex attributes.
    fn add(
        &mut self,
        values: &[f32],
        width: usize,
        kind: &'static str,
        bounds: bool,
        target: Option<u32>,
    ) -> usize {
        let (min, max) = if bounds {
            let extreme = |pick: fn(f32, f32) -> f32| -> Vec<f64> {
                (0..width)
                    .map(|c| {
                        let column = values.iter().skip(c).step_by(width).copied();
                        f64::from(column.reduce(pick).unwrap_or(0.0))
                    })
                    .collect()
            };
            (Some(extreme(f32::min)), Some(extreme(f32::max)))
        } else {
            (None, None)
        };
        let view = self.buffer.push_f32(values);
        self.accessor(view, target, FLOAT, values.len() / width, kind, min, max)
    }

    /// Adds `values` as a VEC4 accessor of `u16` (joint indices), for the ARRAY_BUFFER.
    fn add_joints(&mut self, values: &[u16]) -> usize {
        let view = self.buffer.push_u16(values);
        let count = values.len() / 4;
        self.accessor(
            view,
            Some(ARRAY_BUFFER),
            UNSIGNED_SHORT,
            count,
            "VEC4",
            None,
            None,
        )
    }

    /// Adds triangle indices, as `u16` when they fit (any viewer reads those), else `u32`.
    fn add_indices(&mut self, values: &[u32]) -> usize {
        let short: Option<Vec<u16>> = values.iter().map(|&i| u16::try_from(i).ok()).collect();
        let (view, component) = match short {
            Some(short) => (self.buffer.push_u16(&short), UNSIGNED_SHORT),
            None => (self.buffer.push_u32(values), UNSIGNED_INT),
        };
        let target = Some(ELEMENT_ARRAY_BUFFER);
        self.accessor(view, target, component, values.len(), "SCALAR", None, None)
    }

    #[allow(clippy::too_many_arguments)]
    fn accessor(
        &mut self,
        (byte_offset, byte_length): (usize, usize),
        target: Option<u32>,
        component_type: u32,
        count: usize,
        kind: &'static str,
        min: Option<Vec<f64>>,
        max: Option<Vec<f64>>,
    ) -> usize {
        self.views.push(BufferView {
            buffer: 0,
            byte_offset,
            byte_length,
            target,
        });
        self.accessors.push(Accessor {
            buffer_view: self.views.len() - 1,
            component_type,
            count,
            kind,
            min,
            max,
        });
        self.accessors.len() - 1
    }
}

/// The local translation of joint `j` at one frame (file units): its offset, position channels replacing their
/// axis (the rule of [`crate::fk`]).
fn translation(skeleton: &Skeleton, j: usize, row: &[f64]) -> [f64; 3] {
    let joint = skeleton.joint(j);
    let first = skeleton.channel_range(j).start;
    let mut t = joint.offset;
    for (k, kind) in joint.channels.iter().enumerate() {
        if kind.is_position() {
            t[kind.axis()] = row[first + k];
        }
    }
    t
}

/// The local rotation of joint `j` at one frame: its rotation channels composed in listed order.
fn rotation(skeleton: &Skeleton, j: usize, row: &[f64]) -> Quat {
    let joint = skeleton.joint(j);
    let first = skeleton.channel_range(j).start;
    joint
        .channels
        .iter()
        .enumerate()
        .filter(|(_, kind)| kind.is_rotation())
        .fold(Quat::IDENTITY, |q, (k, kind)| {
            q * Quat::from_axis(kind.axis(), row[first + k])
        })
}

fn invalid(name: &'static str, reason: String) -> MocapError {
    MocapError::InvalidParameter { name, reason }
}

/// Checks the options, and that the clips are named once each, have frames and share one node tree.
fn check(clips: &[(&str, &Clip)], options: &WriteOptions) -> Result<()> {
    let Some((_, first)) = clips.first() else {
        return Err(invalid("clips", "at least one clip is needed".into()));
    };
    if !(options.metres_per_unit().is_finite() && options.metres_per_unit() > 0.0) {
        return Err(invalid(
            "scale",
            format!(
                "must be a positive finite number, got {}",
                options.metres_per_unit()
            ),
        ));
    }
    for (i, (name, clip)) in clips.iter().enumerate() {
        if clips[..i].iter().any(|(n, _)| n == name) {
            return Err(invalid(
                "clips",
                format!("two animations are named `{name}`"),
            ));
        }
        if clip.frames() == 0 {
            return Err(invalid("clips", format!("clip `{name}` has no frame")));
        }
        let same = clip.skeleton().same_layout(first.skeleton())
            && clip
                .skeleton()
                .joints()
                .iter()
                .zip(first.skeleton().joints())
                .all(|(a, b)| a.offset == b.offset);
        if !same {
            return Err(invalid(
                "clips",
                format!(
                    "clip `{name}` has another skeleton than `{}` (joints, channels or offsets differ)",
                    clips[0].0
                ),
            ));
        }
    }
    Ok(())
}

/// The JSON text and the binary buffer of a glTF asset holding `clips`. `uri` is the buffer's file for `.gltf`
/// output, `None` for GLB; `file` names the output in errors.
///
/// Every number written is checked after its last conversion (metres per unit, then `f32`): a value beyond
/// `f32` is a [`MocapError::OutOfRange`], never an infinity in the file.
pub(super) fn build(
    clips: &[(&str, &Clip)],
    options: &WriteOptions,
    uri: Option<String>,
    file: &str,
) -> Result<(String, Vec<u8>)> {
    check(clips, options)?;
    let skeleton = clips[0].1.skeleton();
    let scale = options.metres_per_unit();
    let rows = |clip: &Clip| -> Vec<Vec<f64>> {
        clip.motion()
            .rows()
            .into_iter()
            .map(|r| r.to_vec())
            .collect()
    };
    let all_rows: Vec<Vec<Vec<f64>>> = clips.iter().map(|(_, c)| rows(c)).collect();

    // A joint's translation is animated when it has position channels that move (the root's always is); a
    // constant one becomes the node's translation.
    let mut rest = Vec::with_capacity(skeleton.len());
    let mut animated = Vec::with_capacity(skeleton.len());
    for (j, joint) in skeleton.joints().iter().enumerate() {
        let has_positions = joint.channels.iter().any(|k| k.is_position());
        let first = translation(skeleton, j, &all_rows[0][0]);
        let moves = all_rows
            .iter()
            .flatten()
            .any(|row| translation(skeleton, j, row) != first);
        let animate = has_positions && (moves || joint.parent.is_none());
        rest.push(if animate { joint.offset } else { first });
        animated.push(animate);
    }
    // Children lists in one pass (asking the skeleton for each joint's children would scan all joints per joint).
    let mut children = vec![Vec::new(); skeleton.len()];
    for (j, joint) in skeleton.joints().iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p].push(j);
        }
    }
    let mut nodes: Vec<Node> = Vec::with_capacity(skeleton.len());
    for ((joint, children), rest) in skeleton.joints().iter().zip(children).zip(&rest) {
        let translation = if *rest == [0.0; 3] {
            None
        } else {
            let mut t = [0.0; 3];
            for (out, v) in t.iter_mut().zip(rest) {
                *out = v * scale;
                // Written as the `f64` it is, but a reader takes it as `f32`: it must fit one.
                bounds::to_f32(*out, file, || {
                    format!("the rest translation of joint `{}` in metres", joint.name)
                })?;
            }
            Some(t)
        };
        nodes.push(Node {
            name: joint.name.clone(),
            children,
            translation,
            mesh: None,
            skin: None,
        });
    }

    let mut data = Data::default();
    let mut animations = Vec::with_capacity(clips.len());
    for ((name, clip), rows) in clips.iter().zip(&all_rows) {
        let times = (0..clip.frames())
            .map(|f| {
                bounds::to_f32(f as f64 * clip.frame_time(), file, || {
                    format!("clip `{name}`: the time of frame {}", f + 1)
                })
            })
            .collect::<Result<Vec<f32>>>()?;
        if times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(invalid(
                "clips",
                format!(
                    "clip `{name}`: frame times {} s apart do not increase in 32-bit floats",
                    clip.frame_time()
                ),
            ));
        }
        let input = data.add(&times, 1, "SCALAR", true, None);
        let mut channels = Vec::new();
        let mut samplers = Vec::new();
        let mut sample = |output: usize, node: usize, path: &'static str| {
            samplers.push(Sampler {
                input,
                output,
                interpolation: "LINEAR",
            });
            channels.push(Channel {
                sampler: samplers.len() - 1,
                target: Target { node, path },
            });
        };
        for (j, joint) in skeleton.joints().iter().enumerate() {
            if animated[j] {
                let mut values = Vec::with_capacity(rows.len() * 3);
                for (f, r) in rows.iter().enumerate() {
                    for v in translation(skeleton, j, r) {
                        values.push(bounds::to_f32(v * scale, file, || {
                            format!(
                                "clip `{name}`: the translation of joint `{}` at frame {} in metres",
                                joint.name,
                                f + 1
                            )
                        })?);
                    }
                }
                sample(data.add(&values, 3, "VEC3", false, None), j, "translation");
            }
            if joint.channels.iter().any(|k| k.is_rotation()) {
                let mut previous = Quat::IDENTITY;
                let mut values = Vec::with_capacity(rows.len() * 4);
                for r in rows {
                    let mut q = rotation(skeleton, j, r).normalized();
                    // Slerp between keys follows the shorter arc only if consecutive keys lie in one hemisphere.
                    if q.dot(previous) < 0.0 {
                        q = -q;
                    }
                    previous = q;
                    // Unit quaternions of finite angles: every component in [-1, 1], so `f32` cannot overflow.
                    values.extend([q.x, q.y, q.z, q.w].map(|v| v as f32));
                }
                sample(data.add(&values, 4, "VEC4", false, None), j, "rotation");
            }
        }
        animations.push(Animation {
            name: (*name).to_owned(),
            channels,
            samplers,
        });
    }

    let world = rest_world(skeleton, &rest, scale);
    let skins = if options.skinned() || options.has_body() {
        vec![Skin {
            inverse_bind_matrices: data.add(
                &inverse_binds(skeleton, &world, file)?,
                16,
                "MAT4",
                false,
                None,
            ),
            skeleton: 0,
            joints: (0..skeleton.len()).collect(),
        }]
    } else {
        Vec::new()
    };
    let mut roots = vec![0];
    let mut meshes = Vec::new();
    let mut materials = Vec::new();
    if options.has_body() {
        let body = body::build(skeleton, &world, &animated, scale, file)?;
        let attributes = Attributes {
            position: data.add(&body.positions, 3, "VEC3", true, Some(ARRAY_BUFFER)),
            normal: data.add(&body.normals, 3, "VEC3", false, Some(ARRAY_BUFFER)),
            joints: data.add_joints(&body.joints),
            weights: data.add(&body.weights, 4, "VEC4", false, Some(ARRAY_BUFFER)),
        };
        meshes.push(Mesh {
            name: "body",
            primitives: vec![Primitive {
                attributes,
                indices: data.add_indices(&body.indices),
                material: 0,
            }],
        });
        materials.push(Material {
            name: "body",
            pbr_metallic_roughness: Pbr {
                base_color_factor: BODY_COLOUR,
                metallic_factor: 0.0,
                roughness_factor: 0.8,
            },
        });
        // A skinned mesh's node is a root of the scene without a transform of its own: the joints place it.
        roots.push(nodes.len());
        nodes.push(Node {
            name: "body".into(),
            children: Vec::new(),
            translation: None,
            mesh: Some(0),
            skin: Some(0),
        });
    }
    let bytes = std::mem::take(&mut data.buffer.bytes);
    let document = Document {
        asset: Asset {
            version: "2.0",
            generator: concat!("motionstyle-mocap ", env!("CARGO_PKG_VERSION")),
        },
        scene: 0,
        scenes: vec![Scene { nodes: roots }],
        nodes,
        skins,
        meshes,
        materials,
        animations,
        accessors: data.accessors,
        buffer_views: data.views,
        buffers: vec![BufferDef {
            byte_length: bytes.len(),
            uri,
        }],
    };
    let json = serde_json::to_string(&document).map_err(|e| invalid("clips", e.to_string()))?;
    Ok((json, bytes))
}

/// Each joint's rest position in metres (the bind pose): the rest translations, `rest` in file units, summed
/// down the tree. Nodes carry no rotation at rest.
fn rest_world(skeleton: &Skeleton, rest: &[[f64; 3]], scale: f64) -> Vec<[f64; 3]> {
    let mut world: Vec<[f64; 3]> = Vec::with_capacity(skeleton.len());
    for (j, joint) in skeleton.joints().iter().enumerate() {
        let base = joint.parent.map_or([0.0; 3], |p| world[p]);
        world.push([0, 1, 2].map(|a| base[a] + rest[j][a] * scale));
    }
    world
}

/// Inverse bind matrices (column-major 4×4) of the rest pose: nodes carry translations only, so each inverse is
/// the translation by minus the joint's rest position `world` (metres).
fn inverse_binds(skeleton: &Skeleton, world: &[[f64; 3]], file: &str) -> Result<Vec<f32>> {
    let mut out = Vec::with_capacity(16 * skeleton.len());
    for (joint, p) in skeleton.joints().iter().zip(world) {
        out.extend([1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        for v in p {
            out.push(bounds::to_f32(-v, file, || {
                format!("the rest position of joint `{}` in metres", joint.name)
            })?);
        }
        out.push(1.0);
    }
    Ok(out)
}
