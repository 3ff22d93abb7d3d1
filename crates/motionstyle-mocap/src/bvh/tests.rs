//! Unit tests of the reader and writer on small hand-written files.

use super::*;
use crate::rotation::EulerOrder;
use crate::{ChannelKind, MocapError};

/// A small valid file; the line numbers below refer to it (line 1 is `HIERARCHY`).
const BASE: &str = "HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Spine
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 5 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 4 5 6 7 8 9
-1 -2 -3 -4 -5 -6 -7 -8 -9.5
";

/// `BASE` with 1-based line `n` replaced by `with` (an empty replacement keeps the numbering of later lines).
fn edit(n: usize, with: &str) -> String {
    let mut lines: Vec<&str> = BASE.lines().collect();
    lines[n - 1] = with;
    lines.join("\n") + "\n"
}

fn base() -> Clip {
    parse(BASE, "base.bvh").unwrap()
}

#[test]
fn base_parses_with_everything_in_place() {
    let c = base();
    let s = c.skeleton();
    assert_eq!(s.len(), 2);
    assert_eq!(s.joint(1).name, "Spine");
    assert_eq!(s.joint(1).parent, Some(0));
    assert_eq!(s.joint(1).offset, [0.0, 10.0, 0.0]);
    assert_eq!(s.joint(1).end_site, Some([0.0, 5.0, 0.0]));
    assert_eq!(s.joint(0).end_site, None);
    assert_eq!(s.joint(1).rotation_order(), Some(EulerOrder::Zxy));
    assert_eq!(c.frame_time(), 0.0333333);
    assert_eq!(c.frames(), 2);
    assert_eq!(c.motion()[[1, 8]], -9.5);
    assert_eq!(c.motion()[[0, 0]], 1.0);
}

/// Asserts that `text` fails with a parse error on `line` whose `expected` part mentions `hint`.
fn assert_parse_error(case: &str, text: &str, line: usize, hint: &str) {
    match parse(text, "case.bvh") {
        Err(MocapError::Parse {
            file,
            line: got,
            expected,
            found,
        }) => {
            assert_eq!(file, "case.bvh", "{case}");
            assert_eq!(got, line, "{case}: expected {expected:?}, found {found:?}");
            assert!(
                expected.contains(hint),
                "{case}: `{expected}` does not mention `{hint}`"
            );
        }
        other => panic!("{case}: wanted a parse error on line {line}, got {other:?}"),
    }
}

#[test]
fn malformed_inputs_give_parse_errors_on_the_right_line() {
    let head: String = BASE.lines().take(15).map(|l| format!("{l}\n")).collect();
    let cases: Vec<(&str, String, usize, &str)> = vec![
        ("empty", String::new(), 1, "HIERARCHY"),
        ("blank lines only", "\n\n  \n".into(), 3, "HIERARCHY"),
        ("garbage", "hello world\n".into(), 1, "HIERARCHY or ROOT"),
        ("no root", "HIERARCHY\n".into(), 1, "ROOT"),
        ("no motion", head.clone(), 15, "MOTION"),
        ("second root", edit(16, "ROOT Other"), 16, "MOTION"),
        ("text after MOTION", edit(16, "MOTION 2"), 16, "end of line"),
        ("unclosed brace", edit(15, ""), 16, "`}`"),
        (
            "unclosed at end of file",
            head.replace("}\n}\n", ""),
            14,
            "`}` closing",
        ),
        ("joint without name", edit(6, "\tJOINT"), 6, "joint name"),
        ("joint without brace", edit(7, ""), 8, "`{`"),
        (
            "duplicate joint name",
            edit(6, "\tJOINT Hips"),
            6,
            "new joint name",
        ),
        ("missing offset", edit(8, ""), 14, "OFFSET"),
        (
            "second offset",
            edit(9, "\t\tOFFSET 1 1 1"),
            9,
            "one OFFSET",
        ),
        ("short offset", edit(8, "\t\tOFFSET 0 10"), 9, "OFFSET's z"),
        ("bad offset", edit(8, "\t\tOFFSET 0 1x 0"), 8, "OFFSET's y"),
        ("nan offset", edit(8, "\t\tOFFSET 0 NaN 0"), 8, "OFFSET's y"),
        (
            "too many channels",
            edit(9, "\t\tCHANNELS 7 Zrotation"),
            9,
            "0 to 6",
        ),
        (
            "negative channel count",
            edit(9, "\t\tCHANNELS -1"),
            9,
            "0 to 6",
        ),
        (
            "unknown channel",
            edit(9, "\t\tCHANNELS 3 Zrotation Wrotation Yrotation"),
            9,
            "channel 2 of 3",
        ),
        (
            "channel twice",
            edit(9, "\t\tCHANNELS 3 Zrotation Zrotation Yrotation"),
            9,
            "at most once",
        ),
        (
            "channels cut by brace",
            edit(9, "\t\tCHANNELS 3 Zrotation }"),
            9,
            "channel 2 of 3",
        ),
        ("end sight", edit(10, "\t\tEnd Sight"), 10, "`Site`"),
        ("end site without offset", edit(12, ""), 13, "`OFFSET`"),
        (
            "unknown keyword",
            edit(10, "\t\tSCALE 2"),
            10,
            "OFFSET, CHANNELS",
        ),
        ("no frames line", edit(17, ""), 18, "`Frames:`"),
        ("frames negative", edit(17, "Frames: -1"), 17, "frame count"),
        (
            "frames fractional",
            edit(17, "Frames: 2.5"),
            17,
            "frame count",
        ),
        (
            "frames without colon",
            edit(17, "Frames 2"),
            17,
            "`Frames:`",
        ),
        ("no frame time", edit(18, ""), 19, "`Frame Time:`"),
        ("zero frame time", edit(18, "Frame Time: 0"), 18, "positive"),
        (
            "negative frame time",
            edit(18, "Frame Time: -0.01"),
            18,
            "positive",
        ),
        (
            "nan frame time",
            edit(18, "Frame Time: nan"),
            18,
            "positive",
        ),
        ("short row", edit(19, "1 2 3 4 5 6 7 8"), 19, "9 values"),
        ("long row", edit(20, "1 2 3 4 5 6 7 8 9 10"), 20, "9 values"),
        (
            "bad number",
            edit(19, "1.2.3 2 3 4 5 6 7 8 9"),
            19,
            "channel 1 of frame 1",
        ),
        (
            "nan value",
            edit(20, "1 2 3 4 5 6 7 nan 9"),
            20,
            "channel 8 of frame 2",
        ),
        (
            "infinite value",
            edit(19, "1 2 3 4 5 6 7 8 inf"),
            19,
            "finite",
        ),
        (
            "overflowing value",
            edit(19, "1 2 3 4 5 6 7 8 1e999"),
            19,
            "finite",
        ),
        (
            "fewer rows than declared",
            edit(17, "Frames: 3"),
            21,
            "3 frames",
        ),
        (
            "no rows",
            edit(17, "Frames: 3").replace("1 2 3 4 5 6 7 8 9\n-1 -2 -3 -4 -5 -6 -7 -8 -9.5\n", ""),
            19,
            "3 frames",
        ),
        (
            "more rows than declared",
            edit(17, "Frames: 1"),
            20,
            "end of file after the 1 frames",
        ),
    ];
    for (case, text, line, hint) in &cases {
        assert_parse_error(case, text, *line, hint);
    }
}

#[test]
fn quirks_of_real_files_parse_to_the_same_clip() {
    let want = base();
    let variants: Vec<(&str, String)> = vec![
        ("crlf", BASE.replace('\n', "\r\n")),
        ("spaces for tabs", BASE.replace('\t', "    ")),
        ("mixed blanks", BASE.replace('\t', " \t ")),
        ("bom", format!("\u{feff}{BASE}")),
        (
            "brace on keyword line",
            BASE.replace("Hips\n{", "Hips {")
                .replace("Spine\n\t{", "Spine {"),
        ),
        ("brace glued to name", BASE.replace("Hips\n{", "Hips{")),
        (
            "one-line end site",
            BASE.replace(
                "End Site\n\t\t{\n\t\t\tOFFSET 0 5 0\n\t\t}",
                "End Site { OFFSET 0 5 0 }",
            ),
        ),
        ("end site lower case", BASE.replace("End Site", "End site")),
        (
            "capitalised channel names",
            BASE.replace("position", "Position")
                .replace("rotation", "ROTATION"),
        ),
        (
            "lower-case keywords",
            BASE.replace("OFFSET", "offset")
                .replace("JOINT", "joint")
                .replace("MOTION", "motion"),
        ),
        (
            "frame time without blank",
            BASE.replace("Frame Time: ", "Frame Time:"),
        ),
        (
            "frame time with tabs",
            BASE.replace("Frame Time: ", "Frame\tTime :\t"),
        ),
        (
            "frames without blank",
            BASE.replace("Frames: 2", "Frames:2"),
        ),
        (
            "scientific notation",
            BASE.replace("1 2 3 4", "1e0 2.0E+0 30e-1 0.4e1")
                .replace("-9.5", "-95E-1"),
        ),
        ("trailing blank lines", format!("{BASE}\n\n   \n\t\n")),
        ("blank line between rows", BASE.replace("9\n-1", "9\n\n-1")),
        ("no final newline", BASE.trim_end().to_owned()),
        (
            "no HIERARCHY keyword",
            BASE.replacen("HIERARCHY\n", "\n", 1),
        ),
    ];
    for (case, text) in &variants {
        let got = parse(text, case).unwrap_or_else(|e| panic!("{case}: {e}"));
        assert_eq!(got, want, "{case}");
    }
}

#[test]
fn names_keep_colons_and_spaces() {
    let text = BASE
        .replace("ROOT Hips", "ROOT mixamorig:Hips")
        .replace("JOINT Spine", "JOINT  Left Upper\tArm  {")
        .replace("\t{\n\t\tOFFSET 0 10", "\t\tOFFSET 0 10");
    let c = parse(&text, "names.bvh").unwrap();
    assert_eq!(c.skeleton().joint(0).name, "mixamorig:Hips");
    assert_eq!(c.skeleton().joint(1).name, "Left Upper\tArm");
    assert_eq!(
        parse(&to_string(&c, &WriteOptions::new()), "again").unwrap(),
        c
    );
}

#[test]
fn any_rotation_order_six_channel_joints_and_channelless_joints() {
    let text = BASE
        .replace(
            "CHANNELS 3 Zrotation Xrotation Yrotation",
            "CHANNELS 6 Yrotation Xposition Xrotation Yposition Zposition Zrotation",
        )
        .replace("9\n", "9 10 11 12\n")
        .replace("-9.5\n", "-9.5 1 2 3\n")
        .replace("\t\tEnd Site", "\t\tJOINT Tip\n\t\t{\n\t\t\tOFFSET 1 0 0\n\t\t\tCHANNELS 0\n\t\t}\n\t\tJOINT Bare { OFFSET 2 0 0 }\n\t\tEnd Site");
    let c = parse(&text, "orders.bvh").unwrap();
    let s = c.skeleton();
    assert_eq!(s.num_channels(), 12);
    assert_eq!(s.joint(1).rotation_order(), Some(EulerOrder::Yxz));
    assert_eq!(s.column(1, ChannelKind::ZRotation), Some(11));
    assert_eq!(
        (s.joint(2).name.as_str(), s.joint(2).channels.len()),
        ("Tip", 0)
    );
    assert_eq!(
        (s.joint(3).name.as_str(), s.joint(3).parent),
        ("Bare", Some(1))
    );
    assert_eq!(s.joint(1).end_site, Some([0.0, 5.0, 0.0]));
    assert_eq!(c.motion()[[1, 11]], 3.0);
    assert_eq!(
        parse(&to_string(&c, &WriteOptions::new()), "again").unwrap(),
        c
    );
}

#[test]
fn zero_frames_and_zero_channels_are_valid() {
    let empty =
        edit(17, "Frames: 0").replace("1 2 3 4 5 6 7 8 9\n-1 -2 -3 -4 -5 -6 -7 -8 -9.5\n", "");
    let c = parse(&empty, "empty.bvh").unwrap();
    assert_eq!((c.frames(), c.motion().ncols()), (0, 9));
    let still = "ROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 3\nFrame Time: 1\n\n\n\n";
    let c = parse(still, "still.bvh").unwrap();
    assert_eq!((c.frames(), c.motion().ncols()), (3, 0));
    assert_eq!(
        parse(&to_string(&c, &WriteOptions::new()), "again").unwrap(),
        c
    );
    assert_parse_error(
        "row without channels",
        &format!("{still}0\n"),
        12,
        "0 values",
    );
    let claimed = still.replace("Frames: 3", "Frames: 5");
    assert_parse_error("frames without lines", &claimed, 12, "5 frames");
}

#[test]
fn shortest_formatting_is_exact_and_compact() {
    let cases = [
        0.0,
        -0.0,
        1.0,
        -9.5,
        0.1,
        1.0 / 3.0,
        1e-300,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        12345.678,
        1e15,
        1e16,
    ];
    for v in cases {
        let mut s = String::new();
        writer::push_shortest(&mut s, v);
        let back: f64 = s.parse().unwrap();
        assert_eq!(back.to_bits(), v.to_bits(), "{v:e} written as {s}");
        assert!(s.len() <= 24, "{s} is long");
    }
}

#[test]
fn fixed_precision_rounds_motion_but_keeps_the_skeleton() {
    let mut c = base();
    c.motion_mut()[[0, 0]] = 1.23456789;
    let text = to_string(&c, &WriteOptions::new().precision(Some(3)));
    assert!(text.contains("\n1.235 2.000 "), "{text}");
    let back = parse(&text, "p3").unwrap();
    assert_eq!(back.skeleton(), c.skeleton());
    assert_eq!(back.frame_time(), c.frame_time());
    let worst = (&back.motion() - &c.motion())
        .iter()
        .fold(0.0f64, |m, d| m.max(d.abs()));
    assert!(worst <= 0.0005, "{worst}");
}

/// Issue 14 item 4: a fixed precision beyond Rust's formatter limit (65 535) panicked inside the writer. It is
/// clamped to `MAX_PRECISION`, the decimals that write every `f64` exactly, so the text reads back to the bit.
#[test]
fn huge_precisions_are_clamped_to_the_exact_decimals() {
    let mut c = base();
    // The smallest subnormal needs all 1074 decimals; a rotation channel takes any finite value.
    c.motion_mut()[[0, 3]] = f64::from_bits(1);
    c.motion_mut()[[1, 4]] = -1.0 / 3.0;
    let exact = to_string(&c, &WriteOptions::new().precision(Some(MAX_PRECISION)));
    for n in [1075, 65_535, 65_536, u32::MAX as usize, usize::MAX] {
        let opts = WriteOptions::new().precision(Some(n));
        assert_eq!(opts.decimals(), Some(MAX_PRECISION), "precision {n}");
        assert_eq!(to_string(&c, &opts), exact, "precision {n}");
    }
    assert_eq!(WriteOptions::new().precision(Some(20)).decimals(), Some(20));
    let back = parse(&exact, "p1074").unwrap();
    assert_eq!(back, c);
    assert_eq!(back.motion()[[0, 3]].to_bits(), 1);
}

#[test]
fn skeletons_not_in_file_order_are_written_depth_first() {
    use crate::{Joint, Skeleton};
    let joint = |name: &str, parent, channels: Vec<ChannelKind>| Joint {
        name: name.into(),
        parent,
        offset: [1.0, 2.0, 3.0],
        channels,
        end_site: None,
    };
    // Breadth-first: 0 → {1, 2}, 1 → 3. A file lists 0, 1, 3, 2.
    let sk = Skeleton::new(vec![
        joint("root", None, vec![ChannelKind::XPosition]),
        joint("a", Some(0), vec![ChannelKind::XRotation]),
        joint("b", Some(0), vec![ChannelKind::YRotation]),
        joint("a1", Some(1), vec![ChannelKind::ZRotation]),
    ])
    .unwrap();
    let c = Clip::new(sk, 0.1, ndarray::array![[0.0, 1.0, 2.0, 3.0]]).unwrap();
    let back = parse(&to_string(&c, &WriteOptions::new()), "bfs").unwrap();
    let names: Vec<&str> = back
        .skeleton()
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(names, ["root", "a", "a1", "b"]);
    assert_eq!(back.skeleton().joint(2).parent, Some(1));
    for (name, kind, v) in [
        ("a", ChannelKind::XRotation, 1.0),
        ("b", ChannelKind::YRotation, 2.0),
        ("a1", ChannelKind::ZRotation, 3.0),
    ] {
        assert_eq!(back.channel(name, kind).unwrap()[0], v, "{name}");
    }
}

#[test]
fn unwritable_names_are_refused_by_write_file() {
    let mut joints: Vec<crate::Joint> = base().skeleton().joints().to_vec();
    joints[1].name = "Spine {".into();
    let sk = crate::Skeleton::new(joints).unwrap();
    let c = Clip::new(sk, base().frame_time(), base().motion().to_owned()).unwrap();
    let path = std::env::temp_dir().join("motionstyle-bvh-unwritable.bvh");
    assert!(matches!(
        write_file(&path, &c, &WriteOptions::new()),
        Err(MocapError::InvalidParameter { .. })
    ));
    assert!(check_names(&base()).is_ok());
}

#[test]
fn deep_nesting_does_not_overflow_the_stack() {
    let depth = 100_000;
    let mut text = String::from("HIERARCHY\n");
    for i in 0..depth {
        text.push_str(if i == 0 {
            "ROOT j0 {\nOFFSET 0 0 0\n"
        } else {
            ""
        });
        if i > 0 {
            text.push_str(&format!("JOINT j{i} {{ OFFSET 0 0 0\n"));
        }
    }
    // Left unclosed on purpose: the error must come back, not a stack overflow.
    assert_parse_error("deep", &text, depth + 2, "`}` closing joint `j99999`");
}

#[test]
fn huge_declared_frame_count_does_not_reserve_memory() {
    assert_parse_error(
        "huge",
        &edit(17, &format!("Frames: {}", usize::MAX)),
        21,
        "frames as declared",
    );
}

#[test]
fn error_quotes_are_cut_to_a_readable_length() {
    let long = "x".repeat(500);
    match parse(&long, "long.bvh") {
        Err(MocapError::Parse { found, .. }) => assert!(found.chars().count() < 50, "{found}"),
        other => panic!("{other:?}"),
    }
    // A cut inside a multi-byte character must not panic.
    match parse(&"é".repeat(100), "utf8.bvh") {
        Err(MocapError::Parse {
            file, line, found, ..
        }) => {
            assert_eq!((file.as_str(), line), ("utf8.bvh", 1));
            assert!(found.chars().count() < 50, "{found}");
        }
        other => panic!("{other:?}"),
    }
}
