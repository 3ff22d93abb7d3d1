//! Criterion benches of deep skeletons (issue 14, category 6): forward kinematics (plan and one frame), the BVH
//! writer and reader, and GLB export on chains of 1 000, 10 000 and 100 000 joints. Linear code takes about ten
//! times as long per tenfold size; the allocation-counting tests (`tests/it/cost.rs`) check the same without
//! timing anything.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use motionstyle_mocap::fk::{FkBuffer, ForwardKinematics};
use motionstyle_mocap::{bvh, gltf};
use ndarray::Array2;

const SIZES: [usize; 3] = [1_000, 10_000, 100_000];

#[path = "deep/chain.rs"]
mod chain;
use chain::chain;

fn deep(c: &mut Criterion) {
    let mut group = c.benchmark_group("deep_chain");
    group.sample_size(10);
    for n in SIZES {
        let clip = chain(n, 1);
        let text = bvh::to_string(&clip, &bvh::WriteOptions::new());
        group.bench_with_input(BenchmarkId::new("fk_plan", n), &clip, |b, clip| {
            b.iter(|| ForwardKinematics::new(black_box(clip.skeleton())))
        });
        let fk = ForwardKinematics::new(clip.skeleton());
        let mut out = Array2::zeros((fk.num_points(), 3));
        let mut buf = FkBuffer::default();
        group.bench_with_input(BenchmarkId::new("fk_frame", n), &clip, |b, clip| {
            b.iter(|| fk.positions_into(black_box(clip.motion().row(0)), out.view_mut(), &mut buf))
        });
        group.bench_with_input(BenchmarkId::new("bvh_write", n), &clip, |b, clip| {
            b.iter(|| bvh::to_string(black_box(clip), &bvh::WriteOptions::new()))
        });
        group.bench_with_input(BenchmarkId::new("bvh_read", n), &text, |b, text| {
            b.iter(|| bvh::parse(black_box(text), "chain.bvh").expect("the written chain parses"))
        });
        group.bench_with_input(BenchmarkId::new("glb", n), &clip, |b, clip| {
            b.iter(|| {
                gltf::to_glb(&[("chain", black_box(clip))], &gltf::WriteOptions::new())
                    .expect("the chain exports")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, deep);
criterion_main!(benches);
