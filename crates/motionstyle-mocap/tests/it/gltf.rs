//! glTF export: read back with the `gltf` crate and compared with our forward kinematics; validated by the Khronos
//! glTF-Validator when Node.js and the validator are installed (issue 8), with and without the stick body
//! (issue 17 item 5, whose own tests are in `gltf_body` and `gltf_three`).

use std::path::PathBuf;
use std::process::Command;

use motionstyle_mocap::fk::ForwardKinematics;
use motionstyle_mocap::rotation::Quat;
use motionstyle_mocap::{ChannelKind, Clip, Joint, MocapError, Skeleton, asf, bvh, gltf};
use ndarray::Array2;

pub(crate) fn bandai_walks() -> Option<Vec<PathBuf>> {
    let names = [
        "dataset-2/dataset-2_walk_normal_001.bvh",
        "dataset-2/dataset-2_walk_normal_002.bvh",
        "dataset-2/dataset-2_walk_normal_003.bvh",
        "dataset-1/dataset-1_walk_happy_001.bvh",
    ];
    // Every walk, or `None` at the first one absent (skipping, or failing under `MOTIONSTYLE_REQUIRE_DATA=1`).
    names
        .iter()
        .map(|n| motionstyle_testdata::shared("data/bandai-namco", n).map(|d| d.join(n)))
        .collect()
}

fn joint(name: &str, parent: Option<usize>, offset: [f64; 3], channels: &[ChannelKind]) -> Joint {
    Joint {
        name: name.into(),
        parent,
        offset,
        channels: channels.to_vec(),
        end_site: None,
    }
}

/// A walker-like skeleton exercising what the writer must handle: names with blanks and `:`, every kind of
/// channel list (six, three in an unusual order, two, one, none), a non-root joint whose position moves, and
/// angles that sweep past ±180° (so quaternion signs must be kept continuous).
fn synthetic(phase: f64, frames: usize) -> Clip {
    use ChannelKind::*;
    let joints = vec![
        joint(
            "Hips",
            None,
            [0.0, 90.0, 0.0],
            &[
                XPosition, YPosition, ZPosition, ZRotation, XRotation, YRotation,
            ],
        ),
        joint(
            "Spine 1",
            Some(0),
            [0.0, 10.0, 0.0],
            &[XRotation, YRotation, ZRotation],
        ),
        Joint {
            end_site: Some([0.0, 12.0, 0.0]),
            ..joint("mixamorig:Head", Some(1), [0.0, 20.0, 1.0], &[YRotation])
        },
        joint(
            "LeftLeg",
            Some(0),
            [10.0, -5.0, 0.0],
            &[
                XPosition, YPosition, ZPosition, YRotation, ZRotation, XRotation,
            ],
        ),
        joint(
            "LeftFoot",
            Some(3),
            [0.0, -40.0, 0.0],
            &[ZRotation, XRotation],
        ),
        joint("Static", Some(0), [-10.0, -5.0, 0.0], &[]),
    ];
    let skeleton = Skeleton::new(joints).unwrap();
    let mut motion = Array2::zeros((frames, skeleton.num_channels()));
    for f in 0..frames {
        let t = f as f64 / 60.0 + phase;
        let values = [
            30.0 * t,
            90.0 + 3.0 * (6.0 * t).sin(),
            -80.0 * t,
            20.0 * (2.0 * t).sin(),
            400.0 * (1.3 * t).sin(),
            250.0 * t,
            35.0 * (3.0 * t).cos(),
            -70.0 * (2.0 * t).sin(),
            190.0 * (t).sin(),
            60.0 * (4.0 * t).sin(),
            10.0 + 2.0 * (5.0 * t).sin(),
            -5.0,
            0.5 * t,
            45.0 * t.cos(),
            -120.0 * (2.0 * t).sin(),
            89.9,
            -30.0 * (2.0 * t).cos(),
            15.0 * t.sin(),
        ];
        motion.row_mut(f).assign(&ndarray::arr1(&values));
    }
    Clip::new(skeleton, 1.0 / 60.0, motion).unwrap()
}

/// World rotation and position (metres, f64) of every node at every key of animation `index`, from the GLB alone:
/// the nodes' rest transforms, overridden by each channel's key at that frame.
pub(crate) fn glb_world(bytes: &[u8], index: usize, frames: usize) -> Vec<Vec<(Quat, [f64; 3])>> {
    let file = ::gltf::Gltf::from_slice(bytes).expect("the gltf crate reads the GLB");
    let blob = file.blob.clone().expect("a BIN chunk");
    let doc = &file.document;
    let nodes: Vec<::gltf::Node<'_>> = doc.nodes().collect();
    let mut parent = vec![None; nodes.len()];
    for n in &nodes {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    let rest: Vec<([f32; 3], [f32; 4])> = nodes
        .iter()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            assert_eq!(s, [1.0; 3]);
            (t, r)
        })
        .collect();
    let mut translations: Vec<Vec<[f32; 3]>> = rest.iter().map(|(t, _)| vec![*t; frames]).collect();
    let mut rotations: Vec<Vec<[f32; 4]>> = rest.iter().map(|(_, r)| vec![*r; frames]).collect();
    let animation = doc.animations().nth(index).expect("the animation");
    for channel in animation.channels() {
        assert_eq!(
            channel.sampler().interpolation(),
            ::gltf::animation::Interpolation::Linear
        );
        let reader = channel.reader(|_| Some(&blob[..]));
        let node = channel.target().node().index();
        assert_eq!(reader.read_inputs().unwrap().count(), frames);
        match reader.read_outputs().unwrap() {
            ::gltf::animation::util::ReadOutputs::Translations(it) => {
                translations[node] = it.collect()
            }
            ::gltf::animation::util::ReadOutputs::Rotations(it) => {
                rotations[node] = it.into_f32().collect()
            }
            _ => panic!("only translations and rotations are written"),
        }
    }
    (0..frames)
        .map(|f| {
            let mut world: Vec<(Quat, [f64; 3])> = Vec::with_capacity(nodes.len());
            for j in 0..nodes.len() {
                let [x, y, z, w] = rotations[j][f].map(f64::from);
                let local = Quat::new(w, x, y, z);
                let t = translations[j][f].map(f64::from);
                // Nodes come parents first, as the writer emits them.
                world.push(match parent[j] {
                    None => (local, t),
                    Some(p) => {
                        let (pr, pp) = world[p];
                        let d = pr.rotate(t);
                        (pr * local, [pp[0] + d[0], pp[1] + d[1], pp[2] + d[2]])
                    }
                });
            }
            world
        })
        .collect()
}

/// The positions of [`glb_world`].
fn glb_positions(bytes: &[u8], index: usize, frames: usize) -> Vec<Vec<[f64; 3]>> {
    glb_world(bytes, index, frames)
        .into_iter()
        .map(|frame| frame.into_iter().map(|(_, p)| p).collect())
        .collect()
}

/// Largest distance (metres) between the GLB's node positions and our FK of `clip`, scaled to metres.
fn round_trip_error(clip: &Clip, bytes: &[u8], index: usize, scale: f64) -> f64 {
    let fk = ForwardKinematics::new(clip.skeleton());
    let ours = fk.positions(clip.motion()).unwrap();
    let theirs = glb_positions(bytes, index, clip.frames());
    let mut worst: f64 = 0.0;
    for (f, frame) in theirs.iter().enumerate() {
        for (j, p) in frame.iter().enumerate() {
            let d: f64 = (0..3)
                .map(|a| (p[a] - ours[[f, j, a]] * scale).powi(2))
                .sum::<f64>()
                .sqrt();
            worst = worst.max(d);
        }
    }
    eprintln!("GLB vs FK, largest joint position difference: {worst:.3e} m");
    worst
}

#[test]
fn synthetic_clip_reads_back_with_the_same_joint_positions_names_and_times() {
    let clip = synthetic(0.0, 181);
    let bytes = gltf::to_glb(&[("walk", &clip)], &gltf::WriteOptions::new()).unwrap();
    let err = round_trip_error(&clip, &bytes, 0, 0.01);
    assert!(err < 1e-6, "largest joint position difference {err} m");

    let file = ::gltf::Gltf::from_slice(&bytes).unwrap();
    let names: Vec<&str> = file.document.nodes().map(|n| n.name().unwrap()).collect();
    let expected: Vec<&str> = clip
        .skeleton()
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(names, expected);
    let blob = file.blob.clone().unwrap();
    let animation = file.document.animations().next().unwrap();
    assert_eq!(animation.name(), Some("walk"));
    let mut targets = Vec::new();
    for channel in animation.channels() {
        let reader = channel.reader(|_| Some(&blob[..]));
        let times: Vec<f32> = reader.read_inputs().unwrap().collect();
        let exact: Vec<f32> = (0..clip.frames())
            .map(|f| (f as f64 / 60.0) as f32)
            .collect();
        assert_eq!(times, exact);
        let input = channel.sampler().input();
        assert_eq!(input.min().unwrap(), serde_json::json!([0.0]));
        assert_eq!(
            input.max().unwrap(),
            serde_json::json!([f64::from(exact[180])])
        );
        if let ::gltf::animation::util::ReadOutputs::Rotations(it) = reader.read_outputs().unwrap()
        {
            let keys: Vec<[f32; 4]> = it.into_f32().collect();
            for k in &keys {
                let norm = k.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>().sqrt();
                assert!((norm - 1.0).abs() < 1e-6, "quaternion norm {norm}");
            }
            for w in keys.windows(2) {
                let dot: f32 = (0..4).map(|i| w[0][i] * w[1][i]).sum();
                assert!(dot > 0.0, "consecutive keys in opposite hemispheres: {w:?}");
            }
        }
        targets.push((
            channel.target().node().index(),
            format!("{:?}", channel.target().property()),
        ));
    }
    // A rotation channel for each joint with rotation channels; translations for the root and the moving leg.
    let mut expected_targets = vec![
        (0, "Translation"),
        (0, "Rotation"),
        (1, "Rotation"),
        (2, "Rotation"),
        (3, "Translation"),
        (3, "Rotation"),
        (4, "Rotation"),
    ];
    expected_targets.sort();
    targets.sort();
    let targets: Vec<(usize, &str)> = targets.iter().map(|(n, p)| (*n, p.as_str())).collect();
    assert_eq!(targets, expected_targets);
}

#[test]
fn several_clips_become_several_animations_over_one_skeleton() {
    let styles = [synthetic(0.0, 60), synthetic(0.7, 75), synthetic(1.9, 40)];
    let named: Vec<(&str, &Clip)> = ["happy", "sad", "tired"].into_iter().zip(&styles).collect();
    let bytes = gltf::to_glb(&named, &gltf::WriteOptions::new().scale(0.025).skin(true)).unwrap();
    let file = ::gltf::Gltf::from_slice(&bytes).unwrap();
    let names: Vec<&str> = file
        .document
        .animations()
        .map(|a| a.name().unwrap())
        .collect();
    assert_eq!(names, ["happy", "sad", "tired"]);
    assert_eq!(file.document.skins().next().unwrap().joints().count(), 6);
    for (i, clip) in styles.iter().enumerate() {
        let err = round_trip_error(clip, &bytes, i, 0.025);
        assert!(err < 1e-6, "animation {i}: {err} m");
    }
}

#[test]
fn clips_that_cannot_share_nodes_and_bad_options_are_typed_errors() {
    let a = synthetic(0.0, 10);
    let mut joints: Vec<Joint> = a.skeleton().joints().to_vec();
    joints[1].offset[1] += 1.0;
    let taller = Clip::new(
        Skeleton::new(joints).unwrap(),
        a.frame_time(),
        a.motion().to_owned(),
    )
    .unwrap();
    let options = gltf::WriteOptions::new();
    let cases: Vec<(Vec<(&str, &Clip)>, gltf::WriteOptions)> = vec![
        (vec![], options),
        (vec![("a", &a), ("b", &taller)], options),
        (vec![("a", &a), ("a", &a)], options),
        (vec![("a", &a)], options.scale(0.0)),
        (vec![("a", &a)], options.scale(f64::NAN)),
    ];
    for (clips, opts) in cases {
        let err = gltf::to_glb(&clips, &opts).unwrap_err();
        assert!(matches!(err, MocapError::InvalidParameter { .. }), "{err}");
    }
}

#[test]
fn bandai_walk_reads_back_with_the_bvh_joint_positions() {
    let Some(walks) = bandai_walks() else { return };
    let clip = bvh::read_file(&walks[0]).unwrap();
    let bytes = gltf::to_glb(&[("walk", &clip)], &gltf::WriteOptions::new()).unwrap();
    let err = round_trip_error(&clip, &bytes, 0, 0.01);
    assert!(err < 1e-6, "largest joint position difference {err} m");
}

/// The validator's install folder and our driver script ([`motionstyle_testdata::gltf_validator`]).
fn validator() -> Option<(PathBuf, PathBuf)> {
    motionstyle_testdata::gltf_validator()
}

#[test]
fn exported_files_pass_the_khronos_validator_without_errors_or_warnings() {
    let Some((dir, script)) = validator() else {
        return;
    };
    let out = std::env::temp_dir().join(format!("motionstyle-gltf-it-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let mut files: Vec<(PathBuf, usize)> = Vec::new();
    let walker = synthetic(0.0, 181);
    let styles = [synthetic(0.0, 60), synthetic(0.7, 75)];
    let multi: Vec<(&str, &Clip)> = vec![("happy", &styles[0]), ("sad", &styles[1])];
    let path = out.join("synthetic.glb");
    gltf::write_glb(&path, &[("walk", &walker)], &gltf::WriteOptions::new()).unwrap();
    files.push((path, 1));
    let path = out.join("styles skinned.glb");
    gltf::write_glb(&path, &multi, &gltf::WriteOptions::new().skin(true)).unwrap();
    files.push((path, 2));
    let path = out.join("styles.gltf");
    gltf::write_gltf(&path, &multi, &gltf::WriteOptions::new()).unwrap();
    files.push((path, 2));
    // With the stick body (issue 17 item 5): the synthetic walkers in three styles, as GLB and as .gltf.
    let body = gltf::WriteOptions::new().body(true);
    let walkers = crate::gltf_body::synthetic_styles();
    let walkers = crate::gltf_body::named(&walkers);
    let path = out.join("walkers body.glb");
    gltf::write_glb(&path, &walkers, &body).unwrap();
    files.push((path, 3));
    let path = out.join("walkers body.gltf");
    gltf::write_gltf(&path, &walkers, &body).unwrap();
    files.push((path, 3));
    let path = out.join("synthetic body.glb");
    gltf::write_glb(&path, &[("walk", &walker)], &body).unwrap();
    files.push((path, 1));
    for walk in bandai_walks().unwrap_or_default() {
        let clip = bvh::read_file(&walk).unwrap();
        let path = out.join(walk.file_name().unwrap()).with_extension("glb");
        gltf::write_glb(&path, &[("walk", &clip)], &gltf::WriteOptions::new()).unwrap();
        let bodied = path.with_extension("body.glb");
        files.push((path, 1));
        let path = bodied;
        gltf::write_glb(&path, &[("walk", &clip)], &body).unwrap();
        files.push((path, 1));
    }
    if let Some(styles) = crate::gltf_body::bandai_styles() {
        let path = out.join("bandai styles body.glb");
        gltf::write_glb(&path, &crate::gltf_body::named(&styles), &body).unwrap();
        files.push((path, 2));
    }
    if let Some(cmu) = motionstyle_testdata::cmu() {
        let clip = asf::read_file(
            &cmu.join("12.asf"),
            &cmu.join("02_01.amc"),
            &asf::ImportOptions::default(),
        )
        .unwrap();
        let path = out.join("cmu.glb");
        gltf::write_glb(&path, &[("02_01", &clip)], &gltf::WriteOptions::new()).unwrap();
        files.push((path, 1));
        let path = out.join("cmu body.glb");
        gltf::write_glb(&path, &[("02_01", &clip)], &body).unwrap();
        files.push((path, 1));
    }
    let output = Command::new("node")
        .arg(&script)
        .arg(&dir)
        .args(files.iter().map(|(p, _)| p))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "validator failed: {stdout} {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let reports: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(reports.len(), files.len(), "{stdout}");
    for (report, (path, animations)) in reports.iter().zip(&files) {
        let name = path.display();
        assert_eq!(report["errors"], 0, "{name}: {report}");
        assert_eq!(report["warnings"], 0, "{name}: {report}");
        assert_eq!(report["animations"], *animations, "{name}: {report}");
    }
    eprintln!(
        "glTF-Validator: {} files, 0 errors, 0 warnings",
        files.len()
    );
    std::fs::remove_dir_all(&out).unwrap();
}
