//! Malformed ASF and AMC text: typed parse errors naming the line.

use motionstyle_mocap::{MocapError, asf};

const SMALL_ASF: &str = ":units\n length 1\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n\
position 0 0 0\n orientation 0 0 0\n:bonedata\n begin\n  name femur\n  direction 0 -1 0\n  length 2\n\
  axis 0 0 0 XYZ\n  dof rx rz\n end\n:hierarchy\n begin\n  root femur\n end\n";

/// Every malformed input gives a parse error naming this line and mentioning this text.
#[test]
fn malformed_asf_and_amc_are_parse_errors_naming_the_line() {
    let asf_cases: &[(&str, &str, usize, &str)] = &[
        (
            "missing hierarchy",
            &SMALL_ASF.replace(":hierarchy\n begin\n  root femur\n end\n", ""),
            16,
            ":hierarchy",
        ),
        ("missing root", ":units\n length 1\n", 2, ":root"),
        (
            "bad number",
            &SMALL_ASF.replace("length 2", "length 2.x"),
            13,
            "2.x",
        ),
        (
            "NaN direction",
            &SMALL_ASF.replace("direction 0 -1 0", "direction 0 nan 0"),
            12,
            "nan",
        ),
        (
            "unknown dof",
            &SMALL_ASF.replace("dof rx rz", "dof rx qz"),
            15,
            "qz",
        ),
        (
            "dof twice",
            &SMALL_ASF.replace("dof rx rz", "dof rx rx"),
            15,
            "twice",
        ),
        (
            "bad axis order",
            &SMALL_ASF.replace("0 0 0 XYZ", "0 0 0 XXZ"),
            14,
            "XXZ",
        ),
        (
            "limit count",
            &SMALL_ASF.replace("dof rx rz\n", "dof rx rz\n  limits (-1 1)\n"),
            16,
            "limit",
        ),
        (
            "unknown bone field",
            &SMALL_ASF.replace("  dof rx rz\n", "  dfo rx rz\n"),
            15,
            "dfo",
        ),
        (
            "bone without name",
            &SMALL_ASF.replace("  name femur\n", ""),
            10,
            "name",
        ),
        (
            "unknown parent",
            &SMALL_ASF.replace("root femur", "pelvis femur"),
            19,
            "pelvis",
        ),
        (
            "unknown child",
            &SMALL_ASF.replace("root femur", "root tibia"),
            19,
            "tibia",
        ),
        (
            "unattached bone",
            &SMALL_ASF.replace("  root femur\n", ""),
            17,
            "femur",
        ),
        (
            "bad angle unit",
            &SMALL_ASF.replace("angle deg", "angle grad"),
            3,
            "grad",
        ),
        ("stray text", &format!("hello\n{SMALL_ASF}"), 1, "hello"),
    ];
    for (what, text, line, needle) in asf_cases {
        check_error(
            what,
            asf::parse_asf(text, "bad.asf").map(|_| ()),
            *line,
            needle,
        );
    }
    let skeleton = asf::parse_asf(SMALL_ASF, "small.asf").unwrap();
    let good = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nfemur 1 2\n2\nroot 0 0 0 0 0 0\nfemur 3 4\n";
    assert_eq!(
        asf::parse_amc(good, "good.amc", &skeleton)
            .unwrap()
            .frames(),
        2
    );
    let amc_cases: &[(&str, String, usize, &str)] = &[
        (
            "unknown bone",
            good.replace("femur 3 4", "tibia 3 4"),
            8,
            "tibia",
        ),
        (
            "too few values",
            good.replace("femur 1 2", "femur 1"),
            5,
            "2 value(s)",
        ),
        (
            "too many values",
            good.replace("root 0 0 0 0 0 0\nfemur 3", "root 0 0 0 0 0 0 0\nfemur 3"),
            7,
            "6 value(s)",
        ),
        (
            "bad number",
            good.replace("femur 3 4", "femur 3 4e"),
            8,
            "4e",
        ),
        (
            "infinite value",
            good.replace("femur 3 4", "femur 3 inf"),
            8,
            "inf",
        ),
        (
            "bone twice",
            good.replace("femur 1 2\n", "femur 1 2\nfemur 1 2\n"),
            6,
            "femur",
        ),
        ("bone missing", good.replace("femur 1 2\n", ""), 3, "femur"),
        (
            "frame skipped",
            good.replace("\n2\n", "\n3\n"),
            6,
            "frame 2",
        ),
        (
            "data before a frame",
            good.replace("1\nroot", "root 0 0 0 0 0 0\n1\nroot"),
            3,
            "frame number",
        ),
        (
            "no frame",
            ":FULLY-SPECIFIED\n:DEGREES\n".into(),
            2,
            "frame",
        ),
    ];
    for (what, text, line, needle) in amc_cases {
        check_error(
            what,
            asf::parse_amc(text, "bad.amc", &skeleton).map(|_| ()),
            *line,
            needle,
        );
    }
}

fn check_error(what: &str, result: motionstyle_mocap::Result<()>, line: usize, needle: &str) {
    match result {
        Err(e @ MocapError::Parse { line: l, .. }) => {
            let message = e.to_string();
            assert_eq!(l, line, "{what}: {message}");
            assert!(
                message.contains(needle),
                "{what}: `{message}` should mention `{needle}`"
            );
        }
        other => panic!("{what}: expected a parse error, got {other:?}"),
    }
}
