//! The ASF and AMC readers on arbitrary bytes: the input is an ASF text, a NUL byte, then an AMC text (decoded
//! lossily). Nothing may panic; whatever parses must map onto a clip or fail with a typed error, and a mapped
//! clip must export to glTF or fail with a typed error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motionstyle_mocap::{asf, gltf};

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let skeleton_text = String::from_utf8_lossy(&data[..split]);
    let motion_text = String::from_utf8_lossy(data.get(split + 1..).unwrap_or(&[]));
    let Ok(skeleton) = asf::parse_asf(&skeleton_text, "fuzz.asf") else {
        return;
    };
    for (b, bone) in skeleton.bones.iter().enumerate() {
        assert!(bone.parent.is_none_or(|p| p < b), "parents come first");
        assert!(bone.limits.is_empty() || bone.limits.len() == bone.dof.len());
    }
    let Ok(motion) = asf::parse_amc(&motion_text, "fuzz.amc", &skeleton) else {
        return;
    };
    assert_eq!(motion.values().ncols(), skeleton.num_values());
    let Ok(clip) = asf::to_clip(&skeleton, &motion, &asf::ImportOptions::default()) else {
        return;
    };
    assert_eq!(clip.frames(), motion.frames());
    assert_eq!(clip.skeleton().len(), skeleton.bones.len() + 1);
    let _ = gltf::to_glb(&[("fuzz", &clip)], &gltf::WriteOptions::new());
});
