//! Issue 14, category 3, "absurd but finite input": values that `f64` holds but no capture produces are refused
//! with `MocapError::OutOfRange` naming the file, the line, what the value is and the accepted range; values at
//! the edges of the ranges, and angles of any finite size, are accepted.

use std::fmt::Debug;

use motionstyle_mocap::bounds::{MAX_FRAME_TIME, MAX_LENGTH, MIN_FRAME_TIME};
use motionstyle_mocap::{Clip, MocapError, asf, bvh, gltf};

/// Two joints, three frames. Line 4 is the root's OFFSET, 8 the leg's, 12 its End Site's; 18 the Frame Time;
/// 19-21 the motion rows (the root's X position first).
const BASE: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition \
Zrotation Yrotation Xrotation\n  JOINT LeftUpLeg\n  {\n    OFFSET 9 -6 0\n    CHANNELS 3 Zrotation Yrotation \
Xrotation\n    End Site\n    {\n      OFFSET 0 -43 0\n    }\n  }\n}\nMOTION\nFrames: 3\n\
Frame Time: 0.0333333\n0 90 0 0 0 0 0 0 10\n1 90 0 0 0 0 0 0 20\n2 90 0 0 0 0 0 0 30\n";

/// [`BASE`] with the first `from` replaced by `to`.
fn bvh_with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "`{from}` is not in the base file");
    BASE.replacen(from, to, 1)
}

/// A text edit of a table case: the first `.0` becomes `.1`.
type Edit = (&'static str, &'static str);

/// An accepted range, `(min, max)`.
type Range = (f64, f64);

/// What an `OutOfRange` must hold: line, a text its `what` contains, value, min, max.
struct Want {
    file: &'static str,
    line: Option<usize>,
    what: &'static str,
    value: f64,
    min: f64,
    max: f64,
}

fn assert_out_of_range<T: Debug>(case: &str, result: motionstyle_mocap::Result<T>, want: &Want) {
    match result {
        Err(MocapError::OutOfRange {
            file,
            line,
            what,
            value,
            min,
            max,
        }) => {
            assert_eq!(file, want.file, "{case}: file");
            assert_eq!(line, want.line, "{case}: line");
            assert!(
                what.contains(want.what),
                "{case}: `{what}` should name `{}`",
                want.what
            );
            assert_eq!(
                (value, min, max),
                (want.value, want.min, want.max),
                "{case}: value and range"
            );
        }
        other => panic!("{case}: wanted OutOfRange, got {other:?}"),
    }
}

#[test]
fn absurd_bvh_values_are_out_of_range_naming_file_line_and_channel() {
    let lengths = (-MAX_LENGTH, MAX_LENGTH);
    let times = (MIN_FRAME_TIME, MAX_FRAME_TIME);
    #[rustfmt::skip]
    let cases: &[(&str, Edit, usize, &str, f64, Range)] = &[
        ("root position 1e308", ("0 90 0 0 0 0 0 0 10", "1e308 90 0 0 0 0 0 0 10"), 19,
            "channel 1 (Hips.Xposition) of frame 1", 1e308, lengths),
        ("negative root position", ("2 90 0 0 0 0 0 0 30", "2 90 -2e8 0 0 0 0 0 30"), 21,
            "channel 3 (Hips.Zposition) of frame 3", -2e8, lengths),
        ("frame time 1e300", ("Frame Time: 0.0333333", "Frame Time: 1e300"), 18, "Frame Time", 1e300, times),
        ("frame time 1e-300", ("Frame Time: 0.0333333", "Frame Time: 1e-300"), 18, "Frame Time", 1e-300, times),
        ("frame time a minute", ("Frame Time: 0.0333333", "Frame Time: 60"), 18, "Frame Time", 60.0, times),
        ("joint offset", ("OFFSET 9 -6 0", "OFFSET 9 -6 1e9"), 8, "OFFSET z of joint `LeftUpLeg`", 1e9, lengths),
        ("root offset", ("  OFFSET 0 0 0", "  OFFSET -1e300 0 0"), 4, "OFFSET x of joint `Hips`", -1e300, lengths),
        ("End Site offset", ("OFFSET 0 -43 0", "OFFSET 0 -4.3e10 0"), 12,
            "OFFSET y of the End Site of joint `LeftUpLeg`", -4.3e10, lengths),
    ];
    for &(case, (from, to), line, what, value, (min, max)) in cases {
        let want = Want {
            file: "case.bvh",
            line: Some(line),
            what,
            value,
            min,
            max,
        };
        assert_out_of_range(case, bvh::parse(&bvh_with(from, to), "case.bvh"), &want);
    }
}

#[test]
fn values_at_the_edges_and_angles_of_any_size_are_accepted() {
    let cases: &[(&str, (&str, &str))] = &[
        (
            "10 000 fps",
            ("Frame Time: 0.0333333", "Frame Time: 0.0001"),
        ),
        ("100 000 fps", ("Frame Time: 0.0333333", "Frame Time: 1e-5")),
        ("0.1 fps", ("Frame Time: 0.0333333", "Frame Time: 10")),
        ("1 fps", ("Frame Time: 0.0333333", "Frame Time: 1")),
        (
            "position at the bound",
            ("0 90 0 0 0 0 0 0 10", "-1e8 1e8 0 0 0 0 0 0 10"),
        ),
        (
            "a real capture in millimetres, 50 m out",
            ("0 90 0 0 0 0 0 0 10", "50000 900 -50000 0 0 0 0 0 10"),
        ),
        (
            "offset at the bound",
            ("OFFSET 9 -6 0", "OFFSET 1e8 -1e8 0"),
        ),
        (
            "angles of any finite size",
            ("1 90 0 0 0 0 0 0 20", "1 90 0 1e308 -1e308 7e5 0 0 -1e300"),
        ),
    ];
    for &(case, (from, to)) in cases {
        let text = bvh_with(from, to);
        let clip = bvh::parse(&text, "edge.bvh").unwrap_or_else(|e| panic!("{case}: {e}"));
        // Whatever is accepted exports to glTF at the default 0.01 m per unit.
        gltf::to_glb(&[("edge", &clip)], &gltf::WriteOptions::new())
            .unwrap_or_else(|e| panic!("{case}: glTF export: {e}"));
    }
}

const ASF: &str = ":units\n length 1\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n\
position 0 0 0\n orientation 0 0 0\n:bonedata\n begin\n  name femur\n  direction 0 -1 0\n  length 2\n\
  axis 0 0 0 XYZ\n  dof rx rz l\n end\n:hierarchy\n begin\n  root femur\n end\n";

const AMC: &str =
    ":DEGREES\n1\nroot 0 1 0 0 0 0\nfemur 10 0 0\n2\nroot 1 1 0 0 0 0\nfemur 20 0 0.5\n";

#[test]
fn absurd_asf_and_amc_values_are_out_of_range_naming_file_line_and_dof() {
    let lengths = (-MAX_LENGTH, MAX_LENGTH);
    #[rustfmt::skip]
    let asf_cases: &[(&str, Edit, usize, &str, f64)] = &[
        ("root position", ("position 0 0 0", "position 0 1e9 0"), 7, "root position y", 1e9),
        ("bone length", ("length 2", "length 1e300"), 13, "length of bone `femur`", 1e300),
    ];
    for &(case, (from, to), line, what, value) in asf_cases {
        let want = Want {
            file: "case.asf",
            line: Some(line),
            what,
            value,
            min: lengths.0,
            max: lengths.1,
        };
        let result = asf::parse_asf(&ASF.replacen(from, to, 1), "case.asf");
        assert_out_of_range(case, result, &want);
    }
    let skeleton = asf::parse_asf(ASF, "case.asf").unwrap();
    #[rustfmt::skip]
    let amc_cases: &[(&str, Edit, usize, &str, f64)] = &[
        ("root translation", ("root 1 1 0 0 0 0", "root 1e308 1 0 0 0 0"), 6, "`root` Tx in frame 2", 1e308),
        ("bone length change", ("femur 20 0 0.5", "femur 20 0 -1e100"), 7, "`femur` L in frame 2", -1e100),
    ];
    for &(case, (from, to), line, what, value) in amc_cases {
        let want = Want {
            file: "case.amc",
            line: Some(line),
            what,
            value,
            min: lengths.0,
            max: lengths.1,
        };
        let result = asf::parse_amc(&AMC.replacen(from, to, 1), "case.amc", &skeleton);
        assert_out_of_range(case, result, &want);
    }
    // In range as read, out of range once the ASF length unit (1e-8 inches) scales it to centimetres.
    let tiny_unit =
        asf::parse_asf(&ASF.replace("length 1\n", "length 1e-8\n"), "tiny.asf").unwrap();
    let amc = asf::parse_amc(AMC, "case.amc", &tiny_unit).unwrap();
    let want = Want {
        file: "<ASF/AMC import>",
        line: None,
        what: "joint `femur`",
        value: -2.0 * (2.54 / 1e-8),
        min: lengths.0,
        max: lengths.1,
    };
    assert_out_of_range(
        "tiny length unit",
        asf::to_clip(&tiny_unit, &amc, &asf::ImportOptions::default()),
        &want,
    );
    for fps in [1e-300, 1e300, 0.05, 2e5] {
        let options = asf::ImportOptions { fps, scale: None };
        match asf::to_clip(
            &skeleton,
            &asf::parse_amc(AMC, "case.amc", &skeleton).unwrap(),
            &options,
        ) {
            Err(MocapError::InvalidParameter {
                name: "fps",
                reason,
            }) => {
                assert!(
                    reason.contains("outside [1e-5, 1e1] s"),
                    "fps {fps}: {reason}"
                );
            }
            other => panic!("fps {fps}: wanted InvalidParameter(fps), got {other:?}"),
        }
    }
}

#[test]
fn glb_export_refuses_values_beyond_f32_instead_of_writing_infinity() {
    let clip = bvh::parse(
        &bvh_with("0 90 0 0 0 0 0 0 10", "1e8 90 0 0 0 0 0 0 10"),
        "far.bvh",
    )
    .unwrap();
    let f32_range = (-f64::from(f32::MAX), f64::from(f32::MAX));
    let want = Want {
        file: "<memory>",
        line: None,
        what: "clip `far`: the translation of joint `Hips` at frame 1",
        value: 1e8 * 1e35,
        min: f32_range.0,
        max: f32_range.1,
    };
    let huge_scale = gltf::WriteOptions::new().scale(1e35);
    assert_out_of_range(
        "1e35 metres per unit",
        gltf::to_glb(&[("far", &clip)], &huge_scale),
        &want,
    );
    let want = Want {
        file: "<memory>",
        line: None,
        what: "the rest translation of joint `LeftUpLeg` in metres",
        value: 9.0 * 1e38,
        min: f32_range.0,
        max: f32_range.1,
    };
    assert_out_of_range(
        "1e38 metres per unit (node translations come first)",
        gltf::to_glb(&[("far", &clip)], &gltf::WriteOptions::new().scale(1e38)),
        &want,
    );
    // A clip built in memory may have any positive frame time; the key times must still fit `f32`.
    let (skeleton, _, motion) = clip.clone().into_parts();
    let slow = Clip::new(skeleton, 1e300, motion).unwrap();
    let want = Want {
        file: "<memory>",
        line: None,
        what: "clip `slow`: the time of frame 2",
        value: 1e300,
        min: f32_range.0,
        max: f32_range.1,
    };
    assert_out_of_range(
        "frame time 1e300 s",
        gltf::to_glb(&[("slow", &slow)], &gltf::WriteOptions::new()),
        &want,
    );
    // Writing to a file names it.
    let path = std::env::temp_dir().join(format!("motionstyle-bounds-{}.glb", std::process::id()));
    match gltf::write_glb(&path, &[("far", &clip)], &huge_scale) {
        Err(MocapError::OutOfRange { file, .. }) => assert_eq!(file, path.display().to_string()),
        other => panic!("wanted OutOfRange naming the file, got {other:?}"),
    }
    assert!(!path.exists(), "nothing is written");
}

/// The bounds reject no real capture: every BVH of the Bandai-Namco set and every ASF/AMC pair of the CMU
/// excerpt reads, and its values lie well inside the ranges.
#[test]
fn every_shared_capture_is_within_the_bounds() {
    let Some(bandai) = motionstyle_testdata::bandai() else {
        return;
    };
    let mut bvh_files: Vec<_> = std::fs::read_dir(&bandai)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .collect();
    let nested: Vec<_> = bvh_files
        .iter()
        .filter(|p| p.is_dir())
        .flat_map(|d| std::fs::read_dir(d).into_iter().flatten().flatten())
        .map(|e| e.path())
        .collect();
    bvh_files.extend(nested);
    bvh_files.retain(|p| p.extension().is_some_and(|e| e == "bvh"));
    let mut largest = 0.0f64;
    for path in &bvh_files {
        let clip = bvh::read_file(path).unwrap_or_else(|e| panic!("{e}"));
        assert!((MIN_FRAME_TIME..=MAX_FRAME_TIME).contains(&clip.frame_time()));
        for c in clip
            .skeleton()
            .channels()
            .enumerate()
            .filter(|(_, c)| c.kind.is_position())
        {
            largest = clip
                .motion()
                .column(c.0)
                .iter()
                .fold(largest, |m, v| m.max(v.abs()));
        }
    }
    eprintln!(
        "{} Bandai files; largest |position| {largest}",
        bvh_files.len()
    );
    assert!(
        largest < MAX_LENGTH / 1e3,
        "a real capture comes nowhere near the bound"
    );

    let Some(cmu) = motionstyle_testdata::cmu() else {
        return;
    };
    let asf_files: Vec<_> = std::fs::read_dir(&cmu)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "asf"))
        .collect();
    let amc_files: Vec<_> = std::fs::read_dir(&cmu)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "amc"))
        .collect();
    let mut pairs = 0;
    for asf_path in &asf_files {
        let subject = asf_path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        let skeleton = asf::read_asf(asf_path).unwrap_or_else(|e| panic!("{e}"));
        // CMU names a motion `<subject>_<trial>.amc`; a motion may also belong to another subject of one skeleton.
        for amc_path in &amc_files {
            let Ok(amc) = asf::read_amc(amc_path, &skeleton) else {
                continue;
            };
            let clip = asf::to_clip(&skeleton, &amc, &asf::ImportOptions::default())
                .unwrap_or_else(|e| panic!("{} with {subject}: {e}", amc_path.display()));
            assert!(clip.frames() > 0);
            pairs += 1;
        }
    }
    eprintln!("{pairs} CMU ASF/AMC pair(s)");
    assert!(
        asf_files.is_empty() || pairs > 0,
        "the CMU motion reads with a CMU skeleton"
    );
}
