//! A model trained on Bandai-Namco walks translating the CMU ASF/AMC walk (issue 18): the output is a valid take
//! on the CMU skeleton (its BVH reads back exactly, its GLB passes the Khronos glTF-Validator when installed), and
//! its feet slide no more than the input's. Skips with a printed reason when ../shared/data is absent (fails
//! under `MOTIONSTYLE_REQUIRE_DATA=1`).

use std::process::Command;

use motionstyle_mocap::analysis::{MotionStatsParams, floor_levels, motion_stats};
use motionstyle_mocap::contact::ContactParams;
use motionstyle_mocap::dataset::{Dataset, DatasetSpec};
use motionstyle_mocap::retarget::detect_up;
use motionstyle_mocap::{asf, bvh, gltf};
use motionstyle_pipeline::{LabelledClip, StyleModelParams, translate_style};

#[test]
fn a_bandai_model_translates_the_cmu_walk_into_a_valid_cmu_take_that_does_not_skate_more() {
    let (Some(bandai), Some(cmu)) = (motionstyle_testdata::bandai(), motionstyle_testdata::cmu())
    else {
        return;
    };
    let spec = DatasetSpec::new(&bandai)
        .filter("subset=dataset-2".parse().expect("filter"))
        .filter("content=walk".parse().expect("filter"))
        .styles(&["normal", "youthful", "elderly"]);
    let takes = LabelledClip::from_dataset(&Dataset::load(&spec).expect("the Bandai walks load"));
    let params = StyleModelParams::new().neutral(Some("normal".into()));
    let model = params.fit(&takes).expect("training");
    let input = asf::read_file(
        &cmu.join("12.asf"),
        &cmu.join("02_01.amc"),
        &asf::ImportOptions::default(),
    )
    .expect("the CMU walk reads");
    let up = detect_up(&[&input]).expect("the CMU walker stands along an axis");
    let feet = ContactParams::new().up_axis(up.index());
    let floor = floor_levels(&input, &feet).expect("the input's floor");
    let stats = MotionStatsParams::new().feet(feet);
    let before = motion_stats(&input, &stats).expect("the input's figures");
    let out_dir = std::env::temp_dir().join(format!("motionstyle-across-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).expect("a temporary folder");
    let mut glbs = Vec::new();
    // Measured (foot skating, mean horizontal foot speed in contact, length units per second): the input 46.49;
    // translated into elderly 13.55, youthful 16.00 (14.06 and 17.55 while frames outside cycles borrowed from
    // the nearest cycle only). Without planting the feet again on the CMU skeleton (the way back from the
    // model's skeleton moves them with the CMU legs' proportions) elderly was 67.5.
    for (style, skating) in [("elderly", 13.55), ("youthful", 16.00)] {
        let out = translate_style(&model, &input, style, 1.0).expect("translation");
        assert_eq!(out.skeleton(), input.skeleton(), "{style}");
        assert_eq!(out.frame_time(), input.frame_time(), "{style}");
        // The BVH reads back to the bit.
        let text = bvh::to_string(&out, &bvh::WriteOptions::new());
        let back = bvh::parse(&text, "out.bvh").expect("the BVH reads back");
        assert!(back.skeleton().same_layout(out.skeleton()), "{style}");
        assert!(
            back.motion()
                .iter()
                .zip(out.motion())
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{style}: the BVH motion differs"
        );
        let path = out_dir.join(format!("cmu {style}.glb"));
        gltf::write_glb(&path, &[(style, &out)], &gltf::WriteOptions::new())
            .expect("the GLB writes");
        glbs.push(path);
        // Foot skating, against the input's floor, no worse than the input's.
        let after = motion_stats(&out, &stats.clone().floor(Some(floor))).expect("figures");
        eprintln!(
            "CMU walk → {style}: foot skating {:.3} (input {:.3})",
            after.foot_skating, before.foot_skating
        );
        assert!(after.foot_skating <= before.foot_skating, "{style}");
        assert!(
            (after.foot_skating - skating).abs() < 0.01,
            "{style}: {after:?}"
        );
    }
    assert!((before.foot_skating - 46.49).abs() < 0.01, "{before:?}");
    if let Some((dir, script)) = motionstyle_testdata::gltf_validator() {
        let output = Command::new("node")
            .arg(&script)
            .arg(&dir)
            .args(&glbs)
            .output()
            .expect("node runs");
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(output.status.success(), "validator failed: {stdout}");
        let reports: Vec<serde_json::Value> = stdout
            .lines()
            .map(|l| serde_json::from_str(l).expect("one JSON report a line"))
            .collect();
        assert_eq!(reports.len(), glbs.len(), "{stdout}");
        for (report, path) in reports.iter().zip(&glbs) {
            assert_eq!(report["errors"], 0, "{}: {report}", path.display());
            assert_eq!(report["warnings"], 0, "{}: {report}", path.display());
            assert_eq!(report["animations"], 1, "{}: {report}", path.display());
        }
    }
    std::fs::remove_dir_all(&out_dir).expect("the temporary folder goes");
}
