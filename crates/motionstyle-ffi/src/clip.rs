//! `MsClip`: a motion take read from a file, its frames laid out for C.

use std::ffi::c_char;
use std::path::{Path, PathBuf};

use motionstyle_mocap::Clip;
use motionstyle_mocap::formats::{ReadOptions, read_motion};

use crate::args;
use crate::error::{Failure, MS_ERR_ARGUMENT, guard};

/// A motion take (opaque to C): its frames row-major, `frames × channels` doubles in the file's channel order.
#[derive(Debug)]
pub struct MsClip {
    pub(crate) clip: Clip,
    /// The motion, contiguous and row-major, so that a frame is one pointer.
    values: Vec<f64>,
}

impl MsClip {
    fn new(clip: Clip) -> MsClip {
        let values = clip.motion().iter().copied().collect();
        MsClip { clip, values }
    }
}

fn load(path: &str, options: &ReadOptions) -> Result<*mut MsClip, Failure> {
    let clip = read_motion(Path::new(path), options).map_err(Failure::from)?;
    Ok(Box::into_raw(Box::new(MsClip::new(clip))))
}

/// Reads a BVH file (UTF-8 path), as `motionstyle` commands read one. Returns NULL on failure (NULL or non-UTF-8
/// path, unknown extension, an `.amc` without its skeleton: use [`ms_clip_load_amc`], a file that cannot be read
/// or parsed, naming the line); [`crate::ms_last_error`] says why. Free with [`ms_clip_free`].
///
/// # Safety
/// `path` is NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_clip_load(path: *const c_char) -> *mut MsClip {
    guard(std::ptr::null_mut(), || {
        // SAFETY: the caller's contract on `path`.
        let path = unsafe { args::string(path, "path") }?;
        load(path, &ReadOptions::default())
    })
}

/// Reads an Acclaim `.amc` take with its `.asf` skeleton, as `motionstyle ... --asf` does. `fps` is the take's
/// frame rate; 0 means CMU's 120. NULL on failure (as [`ms_clip_load`]; a negative or non-finite `fps` too).
///
/// # Safety
/// `amc_path` and `asf_path` are NULL or NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_clip_load_amc(
    amc_path: *const c_char,
    asf_path: *const c_char,
    fps: f64,
) -> *mut MsClip {
    guard(std::ptr::null_mut(), || {
        // SAFETY: the caller's contract on both paths.
        let amc = unsafe { args::string(amc_path, "amc_path") }?;
        // SAFETY: as above.
        let asf = unsafe { args::string(asf_path, "asf_path") }?;
        let options = ReadOptions {
            asf: Some(PathBuf::from(asf)),
            fps: (fps != 0.0).then_some(fps),
            ..ReadOptions::default()
        };
        load(amc, &options)
    })
}

/// Frees a clip from [`ms_clip_load`] or [`ms_clip_load_amc`]; NULL is ignored. Frame pointers from
/// [`ms_clip_frame`] die with it.
///
/// # Safety
/// `clip` is NULL or a pointer from a clip loader not freed before, used by no other call during or after this
/// one.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_clip_free(clip: *mut MsClip) {
    if !clip.is_null() {
        // SAFETY: made by Box::into_raw in `load` and not freed yet (the caller's contract).
        drop(unsafe { Box::from_raw(clip) });
    }
}

/// The clip's frame count; 0 for NULL (with the error set).
///
/// # Safety
/// `clip` is NULL or a live clip pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_clip_frames(clip: *const MsClip) -> usize {
    guard(0, || {
        // SAFETY: the caller's contract on `clip`.
        Ok(unsafe { args::object(clip, "clip") }?.clip.frames())
    })
}

/// Values per frame of the clip (its skeleton's channel count); 0 for NULL (with the error set).
///
/// # Safety
/// `clip` is NULL or a live clip pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_clip_channels(clip: *const MsClip) -> usize {
    guard(0, || {
        // SAFETY: the caller's contract on `clip`.
        Ok(unsafe { args::object(clip, "clip") }?
            .clip
            .skeleton()
            .num_channels())
    })
}

/// Frame `index` (0-based): [`ms_clip_channels`] doubles, valid until [`ms_clip_free`]. NULL for a NULL clip or
/// an index past the last frame (with the error set).
///
/// # Safety
/// `clip` is NULL or a live clip pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_clip_frame(clip: *const MsClip, index: usize) -> *const f64 {
    guard(std::ptr::null(), || {
        // SAFETY: the caller's contract on `clip`.
        let c = unsafe { args::object(clip, "clip") }?;
        let (frames, width) = (c.clip.frames(), c.clip.skeleton().num_channels());
        if index >= frames {
            return Err(Failure::new(
                MS_ERR_ARGUMENT,
                format!("frame index {index} is out of range: the clip has {frames} frames"),
            ));
        }
        // `values` holds frames × width doubles: the slice exists for every index < frames.
        c.values
            .get(index * width..)
            .map(<[f64]>::as_ptr)
            .ok_or_else(|| Failure::new(MS_ERR_ARGUMENT, format!("frame index {index}")))
    })
}
