//! The glTF stick body (issue 17 item 5): read back with the `gltf` crate, skinned by hand the way the glTF spec
//! says (joint world matrix × inverse bind matrix × bind-pose vertex) and compared with our forward kinematics
//! at every frame of every animation, on Bandai takes and synthetic walkers.

use std::path::Path;

use motionstyle_mocap::fk::ForwardKinematics;
use motionstyle_mocap::rotation::Quat;
use motionstyle_mocap::{ChannelKind, Clip, Joint, MocapError, Skeleton, bvh, gltf};
use ndarray::Array2;

use crate::gltf::glb_world;

/// The synthetic walkers of one actor in three styles: one skeleton, three animations.
pub(crate) fn synthetic_styles() -> Vec<(String, Clip)> {
    motionstyle_synth::SynthParams::new()
        .actors(1)
        .takes_per_style(1)
        .styles(&["neutral", "happy", "sad"])
        .generate()
        .expect("the synthetic set generates")
        .into_iter()
        .map(|t| (t.style, t.clip))
        .collect()
}

/// Two Bandai dataset-2 walks of one actor (their hierarchies are the same text), as two styles; `None` when
/// the data is absent (skipping, or failing under `MOTIONSTYLE_REQUIRE_DATA=1`).
pub(crate) fn bandai_styles() -> Option<Vec<(String, Clip)>> {
    let dir = motionstyle_testdata::bandai()?;
    Some(
        ["normal", "masculine"]
            .into_iter()
            .map(|style| {
                let path = dir.join(format!("dataset-2/dataset-2_walk_{style}_001.bvh"));
                (
                    style.to_owned(),
                    bvh::read_file(&path).expect("a Bandai walk"),
                )
            })
            .collect(),
    )
}

pub(crate) fn named(clips: &[(String, Clip)]) -> Vec<(&str, &Clip)> {
    clips.iter().map(|(n, c)| (n.as_str(), c)).collect()
}

/// Whether joint `j`'s translation moves in any frame of any clip (its position channels are not constant): the
/// writer animates it, so no rigid box joins it to its parent.
pub(crate) fn moves(clips: &[(&str, &Clip)], j: usize) -> bool {
    let skeleton = clips[0].1.skeleton();
    let first = skeleton.channel_range(j).start;
    let joint = skeleton.joint(j);
    let reference = clips[0].1.motion().row(0).to_owned();
    joint
        .channels
        .iter()
        .enumerate()
        .filter(|(_, k)| k.is_position())
        .any(|(k, _)| {
            clips.iter().any(|(_, c)| {
                c.motion()
                    .column(first + k)
                    .iter()
                    .any(|v| *v != reference[first + k])
            })
        })
}

/// What the body must draw, from the skeleton alone: the bones as (carrying joint, FK point at the other end),
/// and the joints that get a cap (ending a bone, starting none). `scale` is metres per unit; `fk` numbers End
/// Sites after the joints.
fn expected_shapes(
    clips: &[(&str, &Clip)],
    fk: &ForwardKinematics,
    scale: f64,
) -> (Vec<(usize, usize)>, Vec<usize>) {
    let skeleton = clips[0].1.skeleton();
    let length = |v: [f64; 3]| scale * v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut bones = Vec::new();
    for (j, joint) in skeleton.joints().iter().enumerate() {
        if let Some(p) = joint.parent {
            // A joint's rest translation is its offset, or the constant value of its position channels.
            let mut t = joint.offset;
            let first = skeleton.channel_range(j).start;
            for (k, kind) in joint.channels.iter().enumerate() {
                if kind.is_position() {
                    t[kind.axis()] = clips[0].1.motion()[[0, first + k]];
                }
            }
            if !moves(clips, j) && length(t) >= 1e-6 {
                bones.push((p, j));
            }
        }
        if let Some(end) = joint.end_site
            && length(end) >= 1e-6
        {
            bones.push((j, fk.end_site_of(j).expect("an End Site point")));
        }
    }
    let caps = bones
        .iter()
        .filter(|(_, q)| *q < skeleton.len() && !bones.iter().any(|(j, _)| j == q))
        .map(|(_, q)| *q)
        .collect();
    bones.sort();
    (bones, caps)
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// Distance from `p` to the line through `a` and `b`.
fn off_line(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let w = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let c = [
        d[1] * w[2] - d[2] * w[1],
        d[2] * w[0] - d[0] * w[2],
        d[0] * w[1] - d[1] * w[0],
    ];
    distance(c, [0.0; 3]) / distance(d, [0.0; 3])
}

/// The body's boxes, skinned by hand at every frame of every animation, against our FK. Each box is 24 vertices
/// whose first four are the face at its far end and the next four the face at its near end (the writer's
/// layout), carried by one joint of weight 1. A bone's box must join its joint to the FK point at its other end,
/// a cap must lie on the line of its joint's bone through the joint, in every frame, and the boxes must be
/// exactly the expected bones and caps. Returns the largest distance found (metres).
fn check_body(clips: &[(&str, &Clip)], scale: f64) -> f64 {
    let options = gltf::WriteOptions::new().scale(scale).body(true);
    let bytes = gltf::to_glb(clips, &options).expect("writes with a body");
    let file = ::gltf::Gltf::from_slice(&bytes).expect("the gltf crate reads it");
    let blob = file.blob.clone().expect("a BIN chunk");
    let doc = &file.document;
    let skeleton = clips[0].1.skeleton();
    let n = skeleton.len();

    let node = doc.nodes().nth(n).expect("a node after the joints");
    assert_eq!(node.name(), Some("body"));
    let skin = node.skin().expect("the body node is skinned");
    assert_eq!(
        skin.joints().map(|j| j.index()).collect::<Vec<_>>(),
        (0..n).collect::<Vec<_>>()
    );
    let scene = doc.default_scene().expect("a scene");
    assert_eq!(scene.nodes().map(|s| s.index()).collect::<Vec<_>>(), [0, n]);
    let ibm: Vec<[[f32; 4]; 4]> = skin
        .reader(|_| Some(&blob[..]))
        .read_inverse_bind_matrices()
        .expect("inverse bind matrices")
        .collect();
    let mesh = node.mesh().expect("the body node has the mesh");
    let primitives: Vec<::gltf::Primitive<'_>> = mesh.primitives().collect();
    assert_eq!(primitives.len(), 1);
    let primitive = &primitives[0];
    assert_eq!(primitive.mode(), ::gltf::mesh::Mode::Triangles);
    assert_eq!(primitive.material().index(), Some(0));
    let reader = primitive.reader(|_| Some(&blob[..]));
    let positions: Vec<[f32; 3]> = reader.read_positions().expect("POSITION").collect();
    let joints: Vec<[u16; 4]> = reader
        .read_joints(0)
        .expect("JOINTS_0")
        .into_u16()
        .collect();
    let weights: Vec<[f32; 4]> = reader
        .read_weights(0)
        .expect("WEIGHTS_0")
        .into_f32()
        .collect();
    let indices: Vec<u32> = reader.read_indices().expect("indices").into_u32().collect();
    assert_eq!(positions.len() % 24, 0);
    assert_eq!(indices.len(), positions.len() / 24 * 36);
    assert!(indices.iter().all(|&i| (i as usize) < positions.len()));
    assert!(weights.iter().all(|w| *w == [1.0, 0.0, 0.0, 0.0]));

    let fk = ForwardKinematics::new(skeleton);
    let (expected_bones, expected_caps) = expected_shapes(clips, &fk, scale);
    // The bind-pose vertex in joint `j`'s frame, then posed by the joint's world transform.
    let skinned = |(r, t): (Quat, [f64; 3]), m: &[[f32; 4]; 4], v: [f64; 3]| -> [f64; 3] {
        let local = [0, 1, 2].map(|row| {
            (0..3).map(|c| f64::from(m[c][row]) * v[c]).sum::<f64>() + f64::from(m[3][row])
        });
        let p = r.rotate(local);
        [p[0] + t[0], p[1] + t[1], p[2] + t[2]]
    };
    let centre = |vs: &[[f32; 3]]| -> [f64; 3] {
        [0, 1, 2].map(|a| vs.iter().map(|v| f64::from(v[a])).sum::<f64>() / vs.len() as f64)
    };
    let mut worst: f64 = 0.0;
    let mut found_bones = Vec::new();
    let mut found_caps = Vec::new();
    for (index, (name, clip)) in clips.iter().enumerate() {
        let world = glb_world(&bytes, index, clip.frames());
        let ours = fk.positions(clip.motion()).expect("FK");
        for (b, corners) in positions.chunks(24).enumerate() {
            let j = usize::from(joints[24 * b][0]);
            assert!(
                joints[24 * b..24 * (b + 1)]
                    .iter()
                    .all(|k| *k == [j as u16, 0, 0, 0])
            );
            let (far, near) = (centre(&corners[..4]), centre(&corners[4..8]));
            let at = |f: usize, p: usize| [0, 1, 2].map(|a| ours[[f, p, a]] * scale);
            // A bone's box starts at its joint (in its frame, the origin); a cap starts behind it.
            let is_bone = distance(skinned(world[0][j], &ibm[j], near), at(0, j)) < 1e-5;
            let other = (0..fk.num_points())
                .filter(|&q| q != j)
                .min_by(|&p, &q| {
                    let d = |p| distance(skinned(world[0][j], &ibm[j], far), at(0, p));
                    d(p).total_cmp(&d(q))
                })
                .expect("more than one point");
            for (f, pose) in world.iter().enumerate() {
                let (a, z) = (
                    skinned(pose[j], &ibm[j], near),
                    skinned(pose[j], &ibm[j], far),
                );
                let error = if is_bone {
                    distance(a, at(f, j)).max(distance(z, at(f, other)))
                } else {
                    off_line(at(f, j), a, z)
                };
                assert!(
                    error < 1e-5,
                    "{name}, frame {f}, box {b} on `{}`: {error} m off",
                    skeleton.joint(j).name
                );
                worst = worst.max(error);
            }
            if index == 0 {
                if is_bone {
                    found_bones.push((j, other));
                } else {
                    found_caps.push(j);
                }
            }
        }
    }
    found_bones.sort();
    assert_eq!(found_bones, expected_bones, "the bones drawn");
    assert_eq!(found_caps, expected_caps, "the caps drawn");
    eprintln!(
        "body of {} boxes ({} bones, {} caps) on {} animations: skinned boxes vs FK, largest distance {worst:.2e} m",
        positions.len() / 24,
        expected_bones.len(),
        expected_caps.len(),
        clips.len()
    );
    worst
}

#[test]
fn synthetic_walkers_body_boxes_follow_their_bones_in_every_frame() {
    let styles = synthetic_styles();
    check_body(&named(&styles), 0.01);
    // Scale changes the units, not the fit.
    check_body(&named(&styles[..1]), 0.0254);
}

#[test]
fn bandai_body_boxes_follow_their_bones_in_every_frame() {
    let Some(styles) = bandai_styles() else {
        return;
    };
    check_body(&named(&styles), 0.01);
}

#[test]
fn bandai_body_draws_no_box_from_the_still_root_to_the_moving_hips_and_caps_head_hands_and_toes() {
    let Some(styles) = bandai_styles() else {
        return;
    };
    let clips = named(&styles);
    let skeleton = clips[0].1.skeleton();
    let fk = ForwardKinematics::new(skeleton);
    let (bones, caps) = expected_shapes(&clips, &fk, 0.01);
    let name = |j: usize| skeleton.joint(j).name.as_str();
    // joint_Root carries nothing (its only child, the hips, travels); every other joint but the hips ends a bone.
    assert!(
        bones.iter().all(|(j, _)| name(*j) != "joint_Root"),
        "{bones:?}"
    );
    assert_eq!(bones.len(), skeleton.len() - 2);
    let caps: Vec<&str> = caps.into_iter().map(name).collect();
    assert_eq!(caps, ["Head", "Hand_L", "Hand_R", "Toes_L", "Toes_R"]);
}

#[test]
fn the_body_is_off_by_default_and_adds_a_mesh_node_a_skin_and_a_material() {
    let styles = synthetic_styles();
    let clips = named(&styles);
    let plain = gltf::to_glb(&clips, &gltf::WriteOptions::new()).unwrap();
    assert_eq!(
        plain,
        gltf::to_glb(&clips, &gltf::WriteOptions::new().body(false)).unwrap()
    );
    assert!(!gltf::WriteOptions::new().has_body());
    let file = ::gltf::Gltf::from_slice(&plain).unwrap();
    assert_eq!(file.document.meshes().count(), 0);
    assert_eq!(file.document.skins().count(), 0);
    assert_eq!(file.document.nodes().count(), clips[0].1.skeleton().len());

    // The body brings its own skin: with or without skin(true) the file is the same.
    let options = gltf::WriteOptions::new().body(true);
    assert!(options.has_body() && !options.skinned());
    let bodied = gltf::to_glb(&clips, &options).unwrap();
    assert_eq!(bodied, gltf::to_glb(&clips, &options.skin(true)).unwrap());
    let file = ::gltf::Gltf::from_slice(&bodied).unwrap();
    let doc = &file.document;
    assert_eq!(doc.meshes().count(), 1);
    assert_eq!(doc.skins().count(), 1);
    let material = doc.materials().next().expect("a material");
    assert_eq!(material.name(), Some("body"));
    let pbr = material.pbr_metallic_roughness();
    assert_eq!(pbr.base_color_factor(), [0.8, 0.5, 0.3, 1.0]);
    assert_eq!(pbr.metallic_factor(), 0.0);
    // The animations are those of the plain file: same channels on the same nodes.
    let plain_doc = ::gltf::Gltf::from_slice(&plain).unwrap().document;
    let targets = |d: &::gltf::Document| -> Vec<(usize, String)> {
        d.animations()
            .flat_map(|a| {
                a.channels()
                    .map(|c| {
                        (
                            c.target().node().index(),
                            format!("{:?}", c.target().property()),
                        )
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    assert_eq!(targets(doc), targets(&plain_doc));
    // The skeleton's 23 joints: 22 bones and 5 End Sites, no cap; 24 vertices and 12 triangles a box.
    let primitive = doc.meshes().next().unwrap().primitives().next().unwrap();
    let blob = file.blob.clone().unwrap();
    let reader = primitive.reader(|_| Some(&blob[..]));
    assert_eq!(reader.read_positions().unwrap().count(), 27 * 24);
    assert_eq!(reader.read_indices().unwrap().into_u32().count(), 27 * 36);
}

#[test]
fn a_body_with_nothing_to_draw_is_a_typed_error_naming_the_body() {
    // A root and one child whose translation is animated: the only link stretches, so no box can be drawn.
    let joints = vec![
        Joint {
            name: "root".into(),
            parent: None,
            offset: [0.0; 3],
            channels: vec![ChannelKind::XPosition],
            end_site: None,
        },
        Joint {
            name: "slider".into(),
            parent: Some(0),
            offset: [10.0, 0.0, 0.0],
            channels: vec![ChannelKind::XPosition],
            end_site: Some([0.0; 3]),
        },
    ];
    let skeleton = Skeleton::new(joints).unwrap();
    let motion = Array2::from_shape_vec((2, 2), vec![0.0, 10.0, 1.0, 20.0]).unwrap();
    let clip = Clip::new(skeleton, 0.1, motion).unwrap();
    // Without a body the file is fine.
    gltf::to_glb(&[("slide", &clip)], &gltf::WriteOptions::new()).unwrap();
    let path = Path::new("/nonexistent-dir/slide.glb");
    match gltf::write_glb(
        path,
        &[("slide", &clip)],
        &gltf::WriteOptions::new().body(true),
    ) {
        Err(MocapError::InvalidParameter { name, reason }) => {
            assert_eq!(name, "body");
            assert!(reason.contains("no bone of 0.000001 m or more"), "{reason}");
        }
        other => panic!("wanted InvalidParameter(body), got {other:?}"),
    }
}
