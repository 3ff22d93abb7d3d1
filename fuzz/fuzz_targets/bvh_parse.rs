//! The BVH reader on arbitrary bytes (decoded lossily, so valid UTF-8 passes through unchanged): it must never
//! panic, and whatever it accepts must write and read back bit for bit.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motionstyle_mocap::bvh;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(clip) = bvh::parse(&text, "fuzz.bvh") else {
        return;
    };
    if bvh::check_names(&clip).is_err() {
        return;
    }
    let written = bvh::to_string(&clip, &bvh::WriteOptions::new());
    let again = bvh::parse(&written, "rewritten.bvh").expect("the writer's output must parse");
    assert_eq!(again.skeleton(), clip.skeleton());
    assert_eq!(again.frame_time().to_bits(), clip.frame_time().to_bits());
    assert_eq!(again.motion().shape(), clip.motion().shape());
    for (a, b) in again.motion().iter().zip(clip.motion().iter()) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
});
