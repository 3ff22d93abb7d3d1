//! The glTF body in Blender (issue 17 item 5): Blender's own glTF importer, a real client, must make the file an
//! armature with one bone per joint, the body as a mesh deformed by it, and one action per style (a file without
//! the body imports as one empty per joint, each with its own action).
//!
//! Runs `blender -b` (Debian packages `blender` and `python3-numpy`) with a plain system PATH, as a user would;
//! without Blender it says why and skips, unless `MOTIONSTYLE_REQUIRE_BLENDER` is set.

use std::path::Path;
use std::process::Command;

use motionstyle_mocap::fk::ForwardKinematics;
use motionstyle_mocap::{Clip, gltf};

use crate::gltf_body::{bandai_styles, named, synthetic_styles};

/// Imports `GLB` and prints one line `RESULT {json}`: objects by type, the armature's bone count, the mesh's
/// vertex count and deforming modifier, the action names. Blender 3.4 as Debian 12 ships it fails on any mesh
/// with its default shading option (`np.bool`, gone from NumPy 1.24): on that error alone the import is retried
/// with flat shading, which our boxes have anyway, and the result says so.
const SCRIPT: &str = r#"
import bpy, json, sys
glb = sys.argv[sys.argv.index("--") + 1]
def load(shading):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=glb, import_shading=shading)
retried = None
try:
    load("NORMALS")
except Exception as e:
    if "has no attribute 'bool'" not in str(e):
        raise
    retried = next(l.strip() for l in str(e).splitlines() if "has no attribute 'bool'" in l)
    load("FLAT")
objects = {}
for o in bpy.context.scene.objects:
    objects[o.type] = objects.get(o.type, 0) + 1
arms = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
def centre(frame):
    # The deformed mesh's bounding-box centre at `frame`, in Blender's Z-up world.
    bpy.context.scene.frame_set(frame)
    ev = meshes[0].evaluated_get(bpy.context.evaluated_depsgraph_get())
    me = ev.to_mesh()
    pts = [ev.matrix_world @ v.co for v in me.vertices]
    ev.to_mesh_clear()
    return [(min(p[i] for p in pts) + max(p[i] for p in pts)) / 2 for i in range(3)]
span = None
if arms and meshes and arms[0].animation_data and arms[0].animation_data.action:
    first, last = arms[0].animation_data.action.frame_range
    span = {"action": arms[0].animation_data.action.name, "first": centre(int(first)), "last": centre(int(last))}
print("RESULT " + json.dumps({
    "version": bpy.app.version_string,
    "objects": objects,
    "bones": [len(a.data.bones) for a in arms],
    "mesh_vertices": [len(m.data.vertices) for m in meshes],
    "deformed_by": [[md.object.name for md in m.modifiers if md.type == "ARMATURE" and md.object] for m in meshes],
    "armatures": [a.name for a in arms],
    "actions": sorted(a.name for a in bpy.data.actions),
    "retried_flat": retried,
    "mesh_centre": span,
}))
"#;

/// Blender on the system PATH, or `None` (skipping, unless MOTIONSTYLE_REQUIRE_BLENDER is set).
fn blender() -> Option<()> {
    let found = plain(Command::new("blender").arg("--version"))
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("MOTIONSTYLE_REQUIRE_BLENDER").is_none(),
            "MOTIONSTYLE_REQUIRE_BLENDER is set but no blender was found on /usr/bin:/bin"
        );
        eprintln!(
            "skipping the Blender import: no blender on /usr/bin:/bin (Debian packages `blender`, `python3-numpy`)"
        );
        return None;
    }
    Some(())
}

/// `command` with the environment a desktop user's Blender has: a system PATH, a home, nothing from cargo.
fn plain(command: &mut Command) -> &mut Command {
    command
        .env_clear()
        .env("PATH", "/usr/bin:/bin")
        .env("HOME", std::env::temp_dir())
}

fn import(glb: &Path) -> serde_json::Value {
    let output = plain(
        Command::new("blender")
            .args(["-b", "--factory-startup", "--python-expr", SCRIPT, "--"])
            .arg(glb),
    )
    .output()
    .expect("run blender");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("RESULT "))
        .unwrap_or_else(|| {
            panic!(
                "Blender printed no result for {}: {stdout} {}",
                glb.display(),
                String::from_utf8_lossy(&output.stderr)
            )
        });
    serde_json::from_str(line).expect("the script's JSON")
}

/// Writes `clips` with and without the body and checks what Blender makes of each.
fn check(dir: &Path, what: &str, clips: &[(&str, &Clip)]) {
    let joints = clips[0].1.skeleton().len();
    let bodied = dir.join(format!("{what} body.glb"));
    gltf::write_glb(&bodied, clips, &gltf::WriteOptions::new().body(true)).expect("write");
    let r = import(&bodied);
    eprintln!("Blender, {what} with the body: {r}");
    assert_eq!(
        r["objects"],
        serde_json::json!({"ARMATURE": 1, "MESH": 1}),
        "{what}: {r}"
    );
    assert_eq!(r["bones"], serde_json::json!([joints]), "{what}: {r}");
    assert_eq!(
        r["deformed_by"],
        serde_json::json!([[r["armatures"][0]]]),
        "{what}: {r}"
    );
    // One action per style, named after it (Blender 3.4 appends the armature's name).
    let actions: Vec<&str> = r["actions"]
        .as_array()
        .expect("actions")
        .iter()
        .filter_map(|a| a.as_str())
        .collect();
    assert_eq!(actions.len(), clips.len(), "{what}: {r}");
    for (style, _) in clips {
        assert_eq!(
            actions.iter().filter(|a| a.starts_with(style)).count(),
            1,
            "{what}: no single action for `{style}`: {r}"
        );
    }
    // The active action is the first clip's, and it moves the mesh: its centre travels as the hips do (FK, in
    // Blender's Z-up axes: glTF x, y, z are Blender x, −z, y), within 5 cm (measured: 1 cm on both).
    let (style, clip) = clips[0];
    let centre = &r["mesh_centre"];
    assert!(
        centre["action"]
            .as_str()
            .is_some_and(|a| a.starts_with(style)),
        "{what}: {r}"
    );
    let fk = ForwardKinematics::new(clip.skeleton());
    let p = fk.positions(clip.motion()).expect("FK");
    let hips = clip
        .skeleton()
        .joints()
        .iter()
        .position(|j| j.name == "Hips")
        .expect("a Hips joint");
    let last = clip.frames() - 1;
    let travel = [
        (p[[last, hips, 0]] - p[[0, hips, 0]]) * 0.01,
        -(p[[last, hips, 2]] - p[[0, hips, 2]]) * 0.01,
    ];
    let c = |k: &str, a: usize| centre[k][a].as_f64().expect("a coordinate");
    let moved = [c("last", 0) - c("first", 0), c("last", 1) - c("first", 1)];
    let off = ((moved[0] - travel[0]).powi(2) + (moved[1] - travel[1]).powi(2)).sqrt();
    let length = (travel[0].powi(2) + travel[1].powi(2)).sqrt();
    eprintln!(
        "Blender, {what}: the mesh travels {moved:.3?} m, the hips {travel:.3?} m ({off:.3} m apart)"
    );
    assert!(
        length > 1.0 && off < 0.05,
        "{what}: mesh {moved:?} vs hips {travel:?}"
    );
    // Today's file without the body, for the record: empties, an action each.
    let plain_glb = dir.join(format!("{what}.glb"));
    gltf::write_glb(&plain_glb, &clips[..1], &gltf::WriteOptions::new()).expect("write");
    let r = import(&plain_glb);
    eprintln!("Blender, {what} without the body: {r}");
    assert_eq!(
        r["objects"],
        serde_json::json!({"EMPTY": joints}),
        "{what}: {r}"
    );
}

#[test]
fn blender_imports_the_body_as_an_armature_with_a_mesh_and_one_action_per_style() {
    let Some(()) = blender() else { return };
    let dir = std::env::temp_dir().join(format!("motionstyle-gltf-blender-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let styles = synthetic_styles();
    check(&dir, "synthetic", &named(&styles));
    if let Some(styles) = bandai_styles() {
        check(&dir, "bandai", &named(&styles));
    }
    std::fs::remove_dir_all(&dir).expect("clean up");
}
