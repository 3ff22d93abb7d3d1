//! Real Bandai Namco walks (skipped, saying why, when the data is absent).

use super::*;
use motionstyle_mocap::fk::ForwardKinematics;

fn bandai(file: &str) -> Option<Clip> {
    let path = motionstyle_testdata::shared("data/bandai-namco/dataset-2", file)?.join(file);
    Some(motionstyle_mocap::bvh::read_file(&path).unwrap())
}

#[test]
fn bandai_walks_towards_plus_and_minus_z_encode_alike() {
    // walk_normal_001 walks towards +z, walk_normal_002 towards −z.
    let (Some(plus), Some(minus)) = (
        bandai("dataset-2_walk_normal_001.bvh"),
        bandai("dataset-2_walk_normal_002.bvh"),
    ) else {
        return;
    };
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseEncoderParams::new()
            .representation(representation)
            .fit(&[&plus, &minus])
            .unwrap();
        assert_eq!(enc.body_joint(), "Hips");
        assert_eq!(enc.translation_joint(), Some("Hips"));
        assert_eq!(enc.dropped_joint_names(), ["Toes_L", "Toes_R"]);
        let (ep, em) = (
            enc.encode(&plus, 0..plus.frames()).unwrap(),
            enc.encode(&minus, 0..minus.frames()).unwrap(),
        );
        let (hp, hm) = (ep.placement.heading_deg, em.placement.heading_deg);
        assert!(
            wrap_deg(hp).abs() < 10.0 && (wrap_deg(hm).abs() - 180.0).abs() < 10.0,
            "headings {hp} {hm}"
        );
        // The body's orientation features: same mean posture in both walks (within a few degrees of swing).
        for f in 0..3 {
            let (mp, mm) = (
                ep.pose.column(f).mean().unwrap(),
                em.pose.column(f).mean().unwrap(),
            );
            assert!(
                (mp - mm).abs() < 8.0,
                "{representation:?} {}: {mp} vs {mm}",
                enc.pose_feature_names()[f]
            );
        }
        for e in [&ep, &em] {
            let last = e.displacement.row(e.displacement.nrows() - 1);
            assert!(last[2] > 800.0 && last[0].abs() < 50.0, "{last}");
        }
        for (clip, e) in [(&plus, &ep), (&minus, &em)] {
            let back = enc
                .decode(e.pose.view(), e.displacement.view(), &e.placement)
                .unwrap();
            assert_round_trip(&enc, clip, 0..clip.frames(), &back);
            // Every position channel but Hips' is constant in these files: all of them come back.
            let positions = clip
                .skeleton()
                .channels()
                .enumerate()
                .filter(|(_, ch)| ch.kind.is_position());
            for (c, _) in positions {
                for t in 0..clip.frames() {
                    let (a, b) = (clip.motion()[[t, c]], back.motion()[[t, c]]);
                    assert!(
                        (a - b).abs() < 1e-9 * (1.0 + a.abs()),
                        "channel {c} frame {t}: {a} vs {b}"
                    );
                }
            }
        }
    }
}

fn data_dir(subset: &str) -> Option<std::path::PathBuf> {
    motionstyle_testdata::shared("data/bandai-namco", subset).map(|d| d.join(subset))
}

/// World positions (frames × points × 3) of a motion on the encoder's skeleton.
fn world(enc: &PoseEncoder, motion: ndarray::ArrayView2<'_, f64>) -> ndarray::Array3<f64> {
    ForwardKinematics::new(enc.skeleton())
        .positions(motion)
        .unwrap()
}

/// The original motion with every channel the encoder does not learn given its written-back value (dropped joints'
/// rotations, position channels below the body), i.e. what a perfect round trip returns.
fn expected(enc: &PoseEncoder, clip: &Clip) -> Array2<f64> {
    let mut m = clip.motion().to_owned();
    let sk = clip.skeleton();
    let body = sk.require(enc.body_joint()).unwrap();
    let dropped: Vec<usize> = enc
        .dropped_joint_names()
        .iter()
        .map(|n| sk.require(n).unwrap())
        .collect();
    for (c, ch) in sk.channels().enumerate() {
        if dropped.contains(&ch.joint) || (ch.kind.is_position() && ch.joint > body) {
            m.column_mut(c).fill(enc.write_back_value(c));
        }
    }
    m
}

/// The largest difference between two sets of world positions, over every point from `first_point` on.
fn max_abs(a: &ndarray::Array3<f64>, b: &ndarray::Array3<f64>, first_point: usize) -> f64 {
    let (a, b) = (
        a.slice(s![.., first_point.., ..]),
        b.slice(s![.., first_point.., ..]),
    );
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
#[test]
fn every_dataset_2_walk_comes_back_through_both_representations() {
    let Some(dir) = data_dir("dataset-2") else {
        return;
    };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .collect();
    files.sort();
    let clips: Vec<Clip> = files
        .iter()
        .map(|p| motionstyle_mocap::bvh::read_file(p).unwrap())
        .collect();
    let refs: Vec<&Clip> = clips.iter().collect();
    for representation in [Representation::Euler, Representation::RotationVector] {
        let enc = PoseEncoderParams::new()
            .representation(representation)
            .fit(&refs)
            .unwrap();
        // 19 three-axis joints (22 less the static root and the two toes), no position channel but the body's.
        assert_eq!(enc.n_pose_features(), 57, "{representation:?}");
        let mut worst = 0.0_f64;
        // Mean body-orientation features of the takes walking towards +z and towards −z.
        let mut groups = [([0.0_f64; 3], 0_usize), ([0.0; 3], 0)];
        for (clip, file) in clips.iter().zip(&files) {
            let n = clip.frames();
            let e = enc.encode(clip, n / 4..n / 2).unwrap();
            let g = &mut groups[usize::from(e.placement.heading_deg.abs() > 90.0)];
            for f in 0..3 {
                g.0[f] += e.pose.column(f).mean().unwrap();
            }
            g.1 += 1;
            let back = enc
                .decode(e.pose.view(), e.displacement.view(), &e.placement)
                .unwrap();
            let want = expected(&enc, clip);
            let d = max_abs(
                &world(&enc, want.slice(s![n / 4..n / 2, ..])),
                &world(&enc, back.motion()),
                0,
            );
            assert!(
                d < 1e-8,
                "{}: world positions differ by {d}",
                file.display()
            );
            worst = worst.max(d);
        }
        eprintln!("{representation:?}: worst world-position round-trip error {worst:e} (cm)");
        let [(plus, np), (minus, nm)] = groups;
        assert!(np > 50 && nm > 50, "{np} takes towards +z, {nm} towards -z");
        for f in 0..3 {
            let (a, b) = (plus[f] / np as f64, minus[f] / nm as f64);
            eprintln!("{}: +z {a:.2}, -z {b:.2}", enc.pose_feature_names()[f]);
            // Without heading normalisation these differ by up to 180°.
            assert!(
                (a - b).abs() < 5.0,
                "{}: {a} vs {b}",
                enc.pose_feature_names()[f]
            );
        }
    }
}

#[test]
fn a_take_with_the_travel_on_joint_root_mixes_with_ordinary_takes() {
    // dataset-1 walk_normal_002 carries the travel on joint_Root and the bobbing on Hips (see the data's README).
    let (Some(d1), Some(d2)) = (data_dir("dataset-1"), data_dir("dataset-2")) else {
        return;
    };
    let odd = motionstyle_mocap::bvh::read_file(&d1.join("dataset-1_walk_normal_002.bvh")).unwrap();
    let usual =
        motionstyle_mocap::bvh::read_file(&d2.join("dataset-2_walk_normal_001.bvh")).unwrap();
    let enc = PoseEncoderParams::new().fit(&[&usual, &odd]).unwrap();
    assert_eq!(enc.translation_joint(), Some("Hips"));
    for clip in [&odd, &usual] {
        let n = clip.frames();
        let e = enc.encode(clip, 0..n).unwrap();
        let last = e.displacement.row(n - 1);
        assert!(last[2] > 100.0 && last[0].abs() < 0.2 * last[2], "{last}");
        let back = enc
            .decode(e.pose.view(), e.displacement.view(), &e.placement)
            .unwrap();
        // joint_Root (point 0) gets its training mean; the body and everything below it come back.
        let (want, got) = (
            world(&enc, expected(&enc, clip).view()),
            world(&enc, back.motion()),
        );
        let d = max_abs(&want, &got, 1);
        assert!(d < 1e-8, "world positions differ by {d}");
        assert!(
            max_abs(&want, &got, 0) > 1.0,
            "joint_Root is written back, not learned"
        );
    }
}
