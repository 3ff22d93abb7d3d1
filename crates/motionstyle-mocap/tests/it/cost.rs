//! Issue 14, category 6, "cost blow-ups": forward kinematics, the BVH writer and reader, glTF export, the ASF/AMC
//! import and joint dropping cost work in proportion to the joint count, however deep the skeleton. Nothing here
//! is timed: the tests count the bytes written and the allocations made (per thread, by the counting allocator
//! of `main.rs`) on chains of 1 000 to 16 000 joints, where a quadratic step would show as a 16-fold growth per
//! joint. Speed itself is measured by `benches/deep.rs`.

use motionstyle_mocap::fk::ForwardKinematics;
use motionstyle_mocap::{asf, bvh, edit, gltf};

use crate::counting;

#[path = "../../benches/deep/chain.rs"]
mod chain;
use chain::chain;

/// An ASF chain of `n` bones below the root and a two-frame AMC for it.
fn asf_chain(n: usize) -> (String, String) {
    let mut asf =
        String::from(":units\n length 1\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n");
    asf.push_str(" position 0 0 0\n orientation 0 0 0\n:bonedata\n");
    for b in 0..n {
        asf.push_str(&format!(
            " begin\n  name b{b}\n  direction 0 1 0\n  length 1\n  axis 0 0 0 XYZ\n  dof rx rz\n end\n"
        ));
    }
    asf.push_str(":hierarchy\n begin\n  root b0\n");
    for b in 1..n {
        asf.push_str(&format!("  b{} b{b}\n", b - 1));
    }
    asf.push_str(" end\n");
    let mut amc = String::from(":DEGREES\n");
    for f in 1..=2 {
        amc.push_str(&format!("{f}\nroot 0 0 0 0 0 0\n"));
        for b in 0..n {
            amc.push_str(&format!("b{b} {f} 0\n"));
        }
    }
    (asf, amc)
}

const SIZES: [usize; 3] = [1_000, 4_000, 16_000];

/// Allocations and bytes allocated per joint by `run` on chains of [`SIZES`] joints (inputs built outside).
fn per_joint<I, T>(input: impl Fn(usize) -> I, run: impl Fn(&I) -> T) -> Vec<(f64, f64)> {
    SIZES
        .iter()
        .map(|&n| {
            let data = input(n);
            let (_, allocations, bytes) = counting::measure(|| run(&data));
            (allocations as f64 / n as f64, bytes as f64 / n as f64)
        })
        .collect()
}

/// Allowed growth of a per-joint figure over a 16-fold growth of the chain: buffers that double as they grow
/// may allocate up to twice what they hold, and fixed costs fall; a quadratic step would grow it 16-fold.
const SLACK: f64 = 2.5;

#[test]
fn deep_skeletons_cost_allocations_in_proportion_to_their_joints() {
    let cases: Vec<(&str, Vec<(f64, f64)>)> = vec![
        (
            "forward kinematics (plan and 3 frames)",
            per_joint(
                |n| chain(n, 3),
                |c| {
                    ForwardKinematics::new(c.skeleton())
                        .positions(c.motion())
                        .unwrap()
                },
            ),
        ),
        (
            "BVH write",
            per_joint(
                |n| chain(n, 3),
                |c| bvh::to_string(c, &bvh::WriteOptions::new()),
            ),
        ),
        (
            "BVH read",
            per_joint(
                |n| bvh::to_string(&chain(n, 3), &bvh::WriteOptions::new()),
                |text| bvh::parse(text, "chain.bvh").unwrap(),
            ),
        ),
        (
            "GLB export",
            per_joint(
                |n| chain(n, 3),
                |c| gltf::to_glb(&[("chain", c)], &gltf::WriteOptions::new().skin(true)).unwrap(),
            ),
        ),
        (
            "drop the lower half",
            per_joint(
                |n| (chain(n, 3), format!("j{}", n / 2)),
                |(c, name)| edit::drop_joints(c, &[name.as_str()]).unwrap(),
            ),
        ),
        (
            "ASF/AMC import",
            per_joint(asf_chain, |(asf_text, amc_text)| {
                let skeleton = asf::parse_asf(asf_text, "chain.asf").unwrap();
                let motion = asf::parse_amc(amc_text, "chain.amc", &skeleton).unwrap();
                asf::to_clip(&skeleton, &motion, &asf::ImportOptions::default()).unwrap()
            }),
        ),
    ];
    for (what, figures) in cases {
        let (first, last) = (figures[0], figures[figures.len() - 1]);
        eprintln!("{what}: per joint {figures:.1?}");
        assert!(
            last.0 <= SLACK * first.0 && last.1 <= SLACK * first.1,
            "{what}: (allocations, bytes) per joint grow from {first:?} to {last:?} over {SIZES:?} joints"
        );
    }
}

#[test]
fn bvh_output_of_a_deep_chain_grows_linearly_and_its_lines_stay_short() {
    let texts: Vec<String> = [8_000, 16_000]
        .iter()
        .map(|&n| bvh::to_string(&chain(n, 1), &bvh::WriteOptions::new()))
        .collect();
    let ratio = texts[1].len() as f64 / texts[0].len() as f64;
    assert!(
        (1.95..2.05).contains(&ratio),
        "doubling the chain multiplies the output by {ratio}"
    );
    // Indentation stops at 64 tabs; the longest line is a CHANNELS line or the motion row.
    let longest_hierarchy_line = texts[1]
        .lines()
        .take_while(|l| *l != "MOTION")
        .map(str::len)
        .max()
        .unwrap();
    assert!(
        longest_hierarchy_line <= 64 + 40,
        "{longest_hierarchy_line}"
    );
    // Still the same clip.
    assert_eq!(bvh::parse(&texts[1], "deep.bvh").unwrap(), chain(16_000, 1));
}

#[test]
fn children_and_end_site_lookups_answer_from_precomputed_lists() {
    let clip = chain(100_000, 1);
    let skeleton = clip.skeleton();
    // One pass over every joint's children: 100 000 steps now, 10¹⁰ with a scan of all joints per joint.
    let total: usize = (0..skeleton.len())
        .map(|j| skeleton.children(j).count())
        .sum();
    assert_eq!(total, skeleton.len() - 1);
    assert_eq!(skeleton.children(41).collect::<Vec<_>>(), [42]);
    assert_eq!(skeleton.children(99_999).count(), 0);
    assert_eq!(skeleton.children(usize::MAX).count(), 0);
    let fk = ForwardKinematics::new(skeleton);
    let with_site: Vec<usize> = (0..skeleton.len())
        .filter_map(|j| fk.end_site_of(j))
        .collect();
    assert_eq!(with_site, [100_000]);
    // On a branching body, the lists are what a scan of the parents finds, in index order.
    let walker = crate::walker();
    let body = walker.skeleton();
    for j in 0..body.len() {
        let scanned: Vec<usize> = (0..body.len())
            .filter(|&k| body.joint(k).parent == Some(j))
            .collect();
        assert_eq!(body.children(j).collect::<Vec<_>>(), scanned, "joint {j}");
        let site = ForwardKinematics::new(body)
            .points()
            .iter()
            .position(|p| p.kind == motionstyle_mocap::fk::PointKind::EndSite(j));
        assert_eq!(
            ForwardKinematics::new(body).end_site_of(j),
            site,
            "joint {j}"
        );
    }
}
