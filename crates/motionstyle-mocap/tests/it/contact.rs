//! Foot contacts on the synthetic walker: alternating stance, planting feet that slide, remapping, typed errors.

use motionstyle_mocap::analysis::{MotionStatsParams, motion_stats};
use motionstyle_mocap::contact::{ContactParams, foot_contacts, plant_feet};
use motionstyle_mocap::{ChannelKind, Clip, MocapError};

use crate::{slid as test_slid, walker};

#[test]
fn contacts_alternate_and_cover_the_stance() {
    let clip = walker();
    let c = foot_contacts(&clip, &ContactParams::new()).unwrap();
    for f in 0..2 {
        let share = c.contact[f].iter().filter(|&&v| v).count() as f64 / clip.frames() as f64;
        // Measured: 0.498 for each foot (a stance is about half of a gait cycle).
        assert!((0.45..0.55).contains(&share), "foot {f}: {share}");
    }
    // Walking: some frame has each foot alone on the floor.
    assert!((0..clip.frames()).any(|t| c.contact[0][t] && !c.contact[1][t]));
    assert!((0..clip.frames()).any(|t| c.contact[1][t] && !c.contact[0][t]));
}

#[test]
fn planting_removes_an_added_slide_and_keeps_the_pose() {
    let clip = walker();
    let contacts = foot_contacts(&clip, &ContactParams::new()).unwrap();
    let root = 0;
    // A slide of 40 units/s, and a bob that lifts the feet off the floor.
    let slid = test_slid(&clip, 40.0, |t| 3.0 * (t as f64 * 0.3).sin());
    let planted = plant_feet(&slid, root, &contacts, 1, None).unwrap();
    let stats = |c: &Clip| motion_stats(c, &MotionStatsParams::new()).unwrap();
    let (orig, bad, fixed) = (stats(&clip), stats(&slid), stats(&planted));
    // The clip's own low frames alone plant the feet too.
    let mut none = contacts.clone();
    none.contact = [0, 1].map(|_| vec![false; clip.frames()]);
    let own = plant_feet(&slid, root, &none, 1, Some(0.1)).unwrap();
    // Measured foot skating: the walker 2.63, slid 40.75, planted 1.89, planted from its own low frames 15.66.
    let own = stats(&own).foot_skating;
    assert!(own < 0.42 * bad.foot_skating, "{own} {bad:?}");
    assert!(
        bad.foot_skating > orig.foot_skating + 35.0,
        "{orig:?} {bad:?}"
    );
    assert!(
        fixed.foot_skating < 0.8 * orig.foot_skating,
        "{orig:?} {fixed:?}"
    );
    // Only the root's translation changed.
    let root_translation: Vec<usize> = [
        ChannelKind::XPosition,
        ChannelKind::YPosition,
        ChannelKind::ZPosition,
    ]
    .into_iter()
    .filter_map(|kind| clip.skeleton().column(root, kind))
    .collect();
    for (c, (a, b)) in slid
        .motion()
        .columns()
        .into_iter()
        .zip(planted.motion().columns())
        .enumerate()
    {
        if !root_translation.contains(&c) {
            assert_eq!(a, b, "column {c}");
        }
    }
    // The feet in contact are back at the heights they had.
    let after = foot_contacts(&planted, &ContactParams::new()).unwrap();
    let worst = (0..clip.frames())
        .filter(|&t| contacts.contact[0][t] && contacts.contact[1][t])
        .map(|t| (after.height[0][t] - contacts.height[0][t]).abs())
        .fold(0.0, f64::max);
    // Measured: 0.24.
    assert!(worst < 0.3, "height error in double support {worst}");
}

#[test]
fn remap_and_bad_input() {
    let clip = walker();
    let c = foot_contacts(&clip, &ContactParams::new()).unwrap();
    let r = c.remap(&[0.0, 2.4, 1e9]);
    assert_eq!(
        r.contact[0],
        vec![
            c.contact[0][0],
            c.contact[0][2],
            c.contact[0][clip.frames() - 1]
        ]
    );
    let short = c.remap(&[0.0]);
    let e = plant_feet(&clip, 0, &short, 1, None).unwrap_err();
    assert!(
        matches!(
            e,
            MocapError::InvalidParameter {
                name: "contacts",
                ..
            }
        ),
        "{e:?}"
    );
    let e = plant_feet(&clip, 999, &c, 1, None).unwrap_err();
    assert!(
        matches!(e, MocapError::InvalidParameter { name: "joint", .. }),
        "{e:?}"
    );
    // A foot that is no joint of the skeleton (an End Site's point index, or beyond).
    let mut off = c.clone();
    off.feet[1] = clip.skeleton().len();
    let e = plant_feet(&clip, 0, &off, 1, None).unwrap_err();
    assert!(
        matches!(&e, MocapError::InvalidParameter { name: "contacts", reason } if reason.contains("foot joint")),
        "{e:?}"
    );
    let e = foot_contacts(&clip, &ContactParams::new().speed_fraction(0.0)).unwrap_err();
    assert!(
        matches!(
            e,
            MocapError::InvalidParameter {
                name: "speed_fraction",
                ..
            }
        ),
        "{e:?}"
    );
}
