//! Writes one synthetic walk on every rig as BVH, for a look: `cargo run -p motionstyle-synth --example rig_walks
//! -- DIR` writes `DIR/walk-standard.bvh`, `DIR/walk-mixamo.bvh` and `DIR/walk-smpl.bvh`.

use std::path::PathBuf;

use motionstyle_mocap::bvh;
use motionstyle_synth::{Actor, Rig, Style, WalkParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).ok_or("usage: rig_walks DIR")?);
    std::fs::create_dir_all(&dir)?;
    for rig in Rig::ALL {
        let clip = WalkParams::new(Actor::random("actor1", 2013), Style::require("happy")?)
            .cycles(3)
            .seed(7)
            .rig(rig)
            .generate()?;
        let path = dir.join(format!("walk-{}.bvh", rig.name()));
        bvh::write_file(&path, &clip, &bvh::WriteOptions::new())?;
        println!("{} ({} frames)", path.display(), clip.frames());
    }
    Ok(())
}
