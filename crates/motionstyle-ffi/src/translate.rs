//! Whole-take translation: a BVH file in, the same take in another style out.

use std::ffi::{c_char, c_int};
use std::path::Path;

use motionstyle_mocap::bvh;
use motionstyle_pipeline::translate_style;

use crate::args;
use crate::error::{Failure, MS_ERR_ARGUMENT, guard_status};

/// Whether `a` and `b` name one existing file (another spelling, a symbolic or a hard link).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return (x.dev(), x.ino()) == (y.dev(), y.ino());
        }
        false
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Translates the BVH take `in_path` into `style` at `intensity` (0 gives back the input, 1 the translation,
/// above 1 exaggerates) and writes it as BVH to `out_path`, as `motionstyle translate` does. The take must have
/// the model's skeleton. Returns 0, or a negative `MS_ERR_*` code with [`crate::ms_last_error`] set: NULL or
/// non-UTF-8 arguments, an unknown style, a negative or non-finite intensity, an output that is the input
/// (refused, nothing written), a file that cannot be read, parsed or written, a take without a gait cycle.
///
/// # Safety
/// `model` is NULL or a live pointer from `ms_model_load`; the strings are NULL or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_translate_bvh(
    model: *const crate::MsModel,
    in_path: *const c_char,
    style: *const c_char,
    intensity: f64,
    out_path: *const c_char,
) -> c_int {
    guard_status(|| {
        // SAFETY: the caller's contract on each argument.
        let model = unsafe { args::object(model, "model") }?;
        // SAFETY: as above.
        let input = unsafe { args::string(in_path, "in_path") }?;
        // SAFETY: as above.
        let style = unsafe { args::string(style, "style") }?;
        // SAFETY: as above.
        let output = unsafe { args::string(out_path, "out_path") }?;
        if !(intensity.is_finite() && intensity >= 0.0) {
            return Err(Failure::new(
                MS_ERR_ARGUMENT,
                format!("intensity {intensity}: must be a finite number >= 0"),
            ));
        }
        let (input, output) = (Path::new(input), Path::new(output));
        if same_file(input, output) {
            return Err(Failure::new(
                MS_ERR_ARGUMENT,
                format!(
                    "{}: refusing to write over the input file {}",
                    output.display(),
                    input.display()
                ),
            ));
        }
        let clip = bvh::read_file(input).map_err(Failure::from)?;
        let out = translate_style(&model.model, &clip, style, intensity).map_err(|e| {
            let f = Failure::from(e);
            Failure::new(f.code, format!("{}: {}", input.display(), f.message))
        })?;
        bvh::write_file(output, &out, &bvh::WriteOptions::new()).map_err(Failure::from)
    })
}
