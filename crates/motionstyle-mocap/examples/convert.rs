//! `convert IN OUT [--asf SKELETON.asf] [--fps N] [--scale S]`: the library side of `motionstyle convert`, to try
//! the format readers and writers without the command line.

use std::path::PathBuf;

use motionstyle_mocap::formats::{self, ReadOptions, WriteOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut files = Vec::new();
    let mut read = ReadOptions::default();
    let mut write = WriteOptions::default();
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--asf" => read.asf = Some(PathBuf::from(value()?)),
            "--fps" => read.fps = Some(value()?.parse()?),
            "--scale" => write.scale = value()?.parse()?,
            "--skin" => write.skin = true,
            _ => files.push(PathBuf::from(a)),
        }
    }
    let [input, output] = files.as_slice() else {
        return Err(
            "usage: convert IN OUT [--asf SKELETON.asf] [--fps N] [--scale S] [--skin]".into(),
        );
    };
    let clip = formats::read_motion(input, &read)?;
    let name = input
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("motion");
    formats::write_motion(output, &[(name, &clip)], &write)?;
    println!(
        "{}: {} frames, {} joints, {} fps -> {}",
        input.display(),
        clip.frames(),
        clip.skeleton().len(),
        clip.fps(),
        output.display()
    );
    Ok(())
}
