//! The BVH reader and writer on real files, on disk, and on random skeletons (issue 2).

use std::path::{Path, PathBuf};

use motionstyle_mocap::bounds::{MAX_FRAME_TIME, MAX_LENGTH, MIN_FRAME_TIME};
use motionstyle_mocap::bvh::{self, WriteOptions};
use motionstyle_mocap::{ChannelKind, Clip, Joint, MocapError, Skeleton};
use ndarray::Array2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// Asserts that two clips are the same skeleton, frame time and motion, bit for bit (so -0.0 ≠ 0.0).
fn assert_identical(a: &Clip, b: &Clip, what: &str) {
    assert_eq!(a.skeleton(), b.skeleton(), "{what}: skeleton");
    assert_eq!(
        a.frame_time().to_bits(),
        b.frame_time().to_bits(),
        "{what}: frame time"
    );
    assert_eq!(a.motion().shape(), b.motion().shape(), "{what}: shape");
    let differ = a
        .motion()
        .iter()
        .zip(b.motion().iter())
        .position(|(x, y)| x.to_bits() != y.to_bits());
    assert_eq!(differ, None, "{what}: first differing value (flat index)");
}

/// `(file, frames)` from the data set's `labels.csv`.
fn labelled_frames(root: &Path) -> Vec<(PathBuf, usize)> {
    let labels = std::fs::read_to_string(root.join("labels.csv")).unwrap();
    let mut lines = labels.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (file, frames) = (col("file"), col("frames"));
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (root.join(f[file]), f[frames].parse().unwrap())
        })
        .collect()
}

#[test]
fn every_bandai_file_parses_with_its_labelled_size_and_round_trips_exactly() {
    let Some(root) = motionstyle_testdata::bandai() else {
        return;
    };
    let files = labelled_frames(&root);
    assert_eq!(files.len(), 280, "labels.csv rows");
    let opts = WriteOptions::new();
    for (path, frames) in &files {
        let clip = bvh::read_file(path).unwrap_or_else(|e| panic!("{e}"));
        let name = path.display();
        assert_eq!(clip.skeleton().num_channels(), 132, "{name}");
        assert_eq!(clip.frames(), *frames, "{name}");
        assert!(
            clip.skeleton()
                .joints()
                .iter()
                .any(|j| j.end_site.is_some()),
            "{name}: End Sites kept"
        );
        let again = bvh::parse(&bvh::to_string(&clip, &opts), "rewritten").unwrap();
        assert_identical(&clip, &again, &name.to_string());
    }
}

#[test]
fn files_round_trip_through_disk_and_errors_name_the_path() {
    let dir = std::env::temp_dir().join(format!("motionstyle-bvh-it-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let clip = bvh::parse(
        "ROOT Hips {\nOFFSET 1 2 3\nCHANNELS 3 Xposition Yposition Zposition\nEnd Site { OFFSET 0 1 0 }\n}\n\
         MOTION\nFrames: 2\nFrame Time: 0.008\n0.1 0.2 0.3\n-0 1e-310 -2.5e-300\n",
        "inline",
    )
    .unwrap();
    let path = dir.join("clip.bvh");
    bvh::write_file(&path, &clip, &WriteOptions::new()).unwrap();
    assert_identical(&clip, &bvh::read_file(&path).unwrap(), "disk");

    let bad = dir.join("bad.bvh");
    std::fs::write(&bad, b"HIERARCHY\nROOT Hips\n{\nOFFSET 0 \xff 0\n").unwrap();
    match bvh::read_file(&bad) {
        Err(MocapError::Parse { file, line, .. }) => {
            assert_eq!((file, line), (bad.display().to_string(), 4))
        }
        other => panic!("{other:?}"),
    }
    std::fs::write(&bad, "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 1\nFrame Time: 1\n").unwrap();
    let msg = bvh::read_file(&bad).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("{}:10: expected 1 frames", bad.display())),
        "{msg}"
    );
    let missing = dir.join("missing.bvh");
    assert!(
        matches!(bvh::read_file(&missing), Err(MocapError::Io { path, .. }) if path == missing)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Finite `f64` of every class: zeros of both signs, subnormals, normals of any magnitude.
fn finite() -> impl Strategy<Value = f64> {
    use proptest::num::f64;
    f64::POSITIVE | f64::NEGATIVE | f64::NORMAL | f64::SUBNORMAL | f64::ZERO
}

/// A finite length within the readers' bound: [`finite`] folded into ±`MAX_LENGTH` (issue 14: larger lengths
/// are refused as absurd).
fn length() -> impl Strategy<Value = f64> {
    finite().prop_map(|v| v % MAX_LENGTH)
}

/// Names a file can hold: with spaces, ':' and non-ASCII letters inside.
fn joint_name() -> impl Strategy<Value = String> {
    "[A-Za-z_][A-Za-z0-9_: é.-]{0,10}[A-Za-z0-9]"
}

/// A skeleton in file (depth-first) order: joint `i`'s parent lies on the path from the root to joint `i - 1`.
fn skeleton() -> impl Strategy<Value = Skeleton> {
    let joint = (
        any::<prop::sample::Index>(),
        prop::array::uniform3(length()),
        Just(ChannelKind::ALL.to_vec()).prop_shuffle(),
        0..=6usize,
        prop::option::of(prop::array::uniform3(length())),
    );
    (
        prop::collection::vec(joint, 1..8),
        prop::collection::hash_set(joint_name(), 8),
    )
        .prop_map(|(specs, names)| {
            let mut names: Vec<String> = names.into_iter().collect();
            names.sort();
            let mut path: Vec<usize> = Vec::new();
            let joints = specs
                .into_iter()
                .enumerate()
                .map(|(i, (pick, offset, kinds, n, end_site))| {
                    let parent = (!path.is_empty()).then(|| {
                        let depth = pick.index(path.len());
                        path.truncate(depth + 1);
                        path[depth]
                    });
                    path.push(i);
                    Joint {
                        name: names[i].clone(),
                        parent,
                        offset,
                        channels: kinds[..n].to_vec(),
                        end_site,
                    }
                })
                .collect();
            Skeleton::new(joints).unwrap()
        })
}

fn clip() -> impl Strategy<Value = Clip> {
    (skeleton(), 0..6usize, MIN_FRAME_TIME..=MAX_FRAME_TIME).prop_flat_map(
        |(sk, frames, frame_time)| {
            let width = sk.num_channels();
            prop::collection::vec(finite(), frames * width).prop_map(move |values| {
                let mut motion = Array2::from_shape_vec((frames, width), values).unwrap();
                // Angles may be any finite number; positions are folded into the readers' bound as offsets are.
                for (c, channel) in sk.channels().enumerate() {
                    if channel.kind.is_position() {
                        motion.column_mut(c).mapv_inplace(|v| v % MAX_LENGTH);
                    }
                }
                Clip::new(sk.clone(), frame_time, motion).unwrap()
            })
        },
    )
}

fn config() -> Config {
    Config {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x5EED_B0A7),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn write_then_read_is_the_identity(clip in clip()) {
        let text = bvh::to_string(&clip, &WriteOptions::new());
        let again = bvh::parse(&text, "random").unwrap();
        assert_identical(&clip, &again, &text);
    }

    #[test]
    fn fixed_precision_is_within_half_a_unit_of_the_last_decimal(clip in clip(), decimals in 0..8usize) {
        let text = bvh::to_string(&clip, &WriteOptions::new().precision(Some(decimals)));
        let again = bvh::parse(&text, "rounded").unwrap();
        prop_assert_eq!(again.skeleton(), clip.skeleton());
        let half = 0.5 * 10f64.powi(-(decimals as i32));
        for (a, b) in again.motion().iter().zip(clip.motion().iter()) {
            // Decimal rounding of the printed digits, plus the representation error of the value printed.
            prop_assert!((a - b).abs() <= half * (1.0 + 1e-9) + b.abs() * f64::EPSILON, "{} vs {}", a, b);
        }
    }
}
