//! Criterion benches of retargeting (issue 18: a 1 000-frame take in at most 2 ms): a synthetic walk onto the
//! Mixamo-like rig, and, when ../shared/data is present, a Bandai-Namco take onto the CMU skeleton, at 100, 300
//! and 1 000 frames. The plan ([`Retargeter::new`]) is built outside the timed closure, as a caller retargeting
//! many takes would; `plan` times it alone.

mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use motionstyle_mocap::retarget::{JointMap, Retargeter};
use motionstyle_mocap::{Clip, Skeleton, asf, bvh};
use motionstyle_synth::{Actor, Rig, Style, WalkParams, rig_skeleton};
use ndarray::Array2;

const FRAMES: [usize; 3] = [100, 300, 1_000];

/// The first `n` frames of `clip`, its rows repeated when it is shorter.
fn frames(clip: &Clip, n: usize) -> Clip {
    let m = clip.motion();
    let rows = m.nrows();
    let motion = Array2::from_shape_fn((n, m.ncols()), |(f, c)| m[[f % rows, c]]);
    clip.with_motion(motion).expect("same skeleton")
}

fn cases() -> Vec<(&'static str, Clip, Skeleton)> {
    let walk = WalkParams::new(
        Actor::random("bench", 3),
        Style::require("neutral").expect("a known style"),
    )
    .cycles(30)
    .generate()
    .expect("the walk generates");
    let rig = rig_skeleton(Rig::Mixamo, 1.0).expect("the rig builds");
    let mut out = vec![("synth_to_mixamo", walk, rig)];
    if let Some((take, cmu)) = common::bandai_and_cmu_walks() {
        out.push(("bandai_to_cmu", take, cmu.skeleton().clone()));
    }
    out
}

fn retarget(c: &mut Criterion) {
    let mut group = c.benchmark_group("retarget");
    for (name, clip, to) in cases() {
        let from_map = JointMap::auto(clip.skeleton()).expect("the source maps");
        let to_map = JointMap::auto(&to).expect("the target maps");
        group.bench_function(
            BenchmarkId::new(format!("{name}/plan"), clip.skeleton().len()),
            |b| {
                b.iter(|| {
                    Retargeter::new(black_box(clip.skeleton()), &from_map, &to, &to_map)
                        .expect("the plan builds")
                })
            },
        );
        let plan =
            Retargeter::new(clip.skeleton(), &from_map, &to, &to_map).expect("the plan builds");
        for n in FRAMES {
            let take = frames(&clip, n);
            group.bench_with_input(BenchmarkId::new(name, n), &take, |b, take| {
                b.iter(|| plan.run(black_box(take)).expect("the take retargets"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, retarget);
criterion_main!(benches);
