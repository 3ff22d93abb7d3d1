//! `MsStream`: a live style stream over the pipeline's [`StyleStream`], one per character.
//!
//! The engine pushes one neutral pose per frame (in the model's channel layout, [`crate::ms_model_channels`]
//! values) and pulls styled poses in order; a pose is ready a bounded number of frames after it was pushed
//! ([`ms_stream_latency_frames`]). A stream holds its own reference to the model, so it stays valid after
//! [`crate::ms_model_free`]: the model's memory goes when its last stream is freed.

use std::ffi::{c_char, c_int};

use motionstyle_pipeline::{StreamLatency, StyleStream};

use crate::args;
use crate::clip::MsClip;
use crate::error::{Failure, MS_ERR_ARGUMENT, MS_ERR_NULL, guard, guard_int, guard_status};

/// A live style stream (opaque to C). One thread at a time may call it; different streams are independent and
/// may run on different threads at once, over one model.
#[derive(Debug)]
pub struct MsStream {
    stream: StyleStream,
}

/// The stream behind `ptr`, for a call that changes it.
///
/// # Safety
/// `ptr` is NULL or a live pointer from [`ms_stream_new`] that no other call uses meanwhile.
unsafe fn stream_mut<'a>(ptr: *mut MsStream) -> Result<&'a mut StyleStream, Failure> {
    // SAFETY: by the caller's contract a non-NULL `ptr` is a live MsStream, not aliased during this call.
    unsafe { ptr.as_mut() }
        .map(|s| &mut s.stream)
        .ok_or_else(|| Failure::new(MS_ERR_NULL, "`stream` is NULL"))
}

/// `len` doubles at `ptr` as a frame of `channels` values, `name` and `len_name` naming the parameters.
fn check_frame(ptr_is_null: bool, len: usize, channels: usize, name: &str) -> Result<(), Failure> {
    if ptr_is_null {
        return Err(Failure::new(MS_ERR_NULL, format!("`{name}` is NULL")));
    }
    if len != channels {
        return Err(Failure::new(
            MS_ERR_ARGUMENT,
            format!(
                "`len` is {len}: the stream's frames have {channels} values (ms_model_channels)"
            ),
        ));
    }
    Ok(())
}

/// A stream translating into `style` (UTF-8) at `intensity` (0: the input, 1: the translation, above 1
/// exaggerates), at the model's frame time until [`ms_stream_set_frame_time`]. NULL on failure
/// ([`crate::ms_last_error`]: a NULL model or style, an unknown style, a negative or non-finite intensity).
/// Free with [`ms_stream_free`]; the stream may outlive the model (it holds its own reference).
///
/// # Safety
/// `model` is NULL or a live pointer from `ms_model_load`; `style` is NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_new(
    model: *const crate::MsModel,
    style: *const c_char,
    intensity: f64,
) -> *mut MsStream {
    guard(std::ptr::null_mut(), || {
        // SAFETY: the caller's contract on `model`.
        let model = unsafe { args::object(model, "model") }?;
        // SAFETY: the caller's contract on `style`.
        let style = unsafe { args::string(style, "style") }?;
        let stream =
            StyleStream::new(model.model.clone(), style, intensity).map_err(Failure::from)?;
        Ok(Box::into_raw(Box::new(MsStream { stream })))
    })
}

/// Frees a stream from [`ms_stream_new`]; NULL is ignored. The model is freed with it when it was its last user.
///
/// # Safety
/// `stream` is NULL or a pointer from [`ms_stream_new`] not freed before, used by no other call during or after
/// this one.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_free(stream: *mut MsStream) {
    if !stream.is_null() {
        // SAFETY: made by Box::into_raw in ms_stream_new and not freed yet (the caller's contract).
        drop(unsafe { Box::from_raw(stream) });
    }
}

/// Sets the seconds between the frames the engine will push (default: the model's); only before the first
/// push. `MS_OK`, or `MS_ERR_ARGUMENT` for a time that is not positive and finite or a stream already fed.
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], used by no other call meanwhile.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_set_frame_time(stream: *mut MsStream, seconds: f64) -> c_int {
    guard_status(|| {
        // SAFETY: the caller's contract on `stream`.
        let s = unsafe { stream_mut(stream) }?;
        s.set_frame_time(seconds).map_err(Failure::from)
    })
}

/// Sets the skeleton of the character the engine animates, from a clip on it (its bone offsets; the joints and
/// channels must be the model's): foot strikes are then found where the offline translation of its takes finds
/// them. Default: the model's skeleton. Only before the first push; the clip may be freed afterwards. `MS_OK`,
/// or `MS_ERR_NULL`, `MS_ERR_SKELETON` (another layout) or `MS_ERR_ARGUMENT` (a stream already fed).
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], used by no other call meanwhile; `clip` is NULL or
/// a live pointer from [`crate::ms_clip_load`] or [`crate::ms_clip_load_amc`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_set_skeleton(
    stream: *mut MsStream,
    clip: *const MsClip,
) -> c_int {
    guard_status(|| {
        // SAFETY: the caller's contract on `stream` and `clip`.
        let s = unsafe { stream_mut(stream) }?;
        let clip = unsafe { args::object(clip, "clip") }?;
        s.set_skeleton(clip.clip.skeleton()).map_err(Failure::from)
    })
}

/// [`ms_stream_set_latency`]: a frame leaves at most one gait cycle after its push; a cycle's first frames (up
/// to the confirmation of its strike) take the last cycle's change ([`StreamLatency::OneCycle`], the default).
pub const MS_LATENCY_ONE_CYCLE: c_int = 0;
/// [`ms_stream_set_latency`]: a frame leaves once its cycle has closed, with that cycle's own change, as the
/// offline translation that keeps the input's timing ([`StreamLatency::CycleClosed`]).
pub const MS_LATENCY_CYCLE_CLOSED: c_int = 1;

/// Sets when frames leave the stream (`MS_LATENCY_ONE_CYCLE`, the default, or `MS_LATENCY_CYCLE_CLOSED`); only
/// before the first push. `MS_OK`, or `MS_ERR_ARGUMENT` for another value or a stream already fed.
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], used by no other call meanwhile.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_set_latency(stream: *mut MsStream, latency: c_int) -> c_int {
    guard_status(|| {
        // SAFETY: the caller's contract on `stream`.
        let s = unsafe { stream_mut(stream) }?;
        let latency = match latency {
            MS_LATENCY_ONE_CYCLE => StreamLatency::OneCycle,
            MS_LATENCY_CYCLE_CLOSED => StreamLatency::CycleClosed,
            other => {
                return Err(Failure::new(
                    MS_ERR_ARGUMENT,
                    format!(
                        "`latency` is {other}: MS_LATENCY_ONE_CYCLE ({MS_LATENCY_ONE_CYCLE}) or \
                         MS_LATENCY_CYCLE_CLOSED ({MS_LATENCY_CYCLE_CLOSED})"
                    ),
                ));
            }
        };
        s.set_latency(latency).map_err(Failure::from)
    })
}

/// Pushes one input frame: `len` doubles at `frame`, which must be the model's channel count. `MS_OK`, or
/// `MS_ERR_NULL` / `MS_ERR_ARGUMENT` (a wrong `len`, a value that is not finite); nothing is pushed on failure.
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], used by no other call meanwhile; `frame` is NULL
/// or points to `len` readable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_push(
    stream: *mut MsStream,
    frame: *const f64,
    len: usize,
) -> c_int {
    guard_status(|| {
        // SAFETY: the caller's contract on `stream`.
        let s = unsafe { stream_mut(stream) }?;
        check_frame(frame.is_null(), len, s.channels(), "frame")?;
        // SAFETY: not NULL (checked), `len` readable doubles by the caller's contract.
        let frame = unsafe { std::slice::from_raw_parts(frame, len) };
        s.push(frame).map_err(Failure::from)
    })
}

/// Pulls the next styled frame into `out` (`len` doubles, the model's channel count). Returns 1 when a frame was
/// written, 0 when none is ready yet (push more, or [`ms_stream_finish`]), a negative `MS_ERR_*` code on failure
/// (`out` untouched).
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], used by no other call meanwhile; `out` is NULL or
/// points to `len` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_pull(stream: *mut MsStream, out: *mut f64, len: usize) -> c_int {
    guard_int(|| {
        // SAFETY: the caller's contract on `stream`.
        let s = unsafe { stream_mut(stream) }?;
        check_frame(out.is_null(), len, s.channels(), "out")?;
        // SAFETY: not NULL (checked), `len` writable doubles by the caller's contract.
        let out = unsafe { std::slice::from_raw_parts_mut(out, len) };
        Ok(c_int::from(s.pull(out).map_err(Failure::from)?))
    })
}

/// Ends the input: every frame the stream still holds becomes ready to pull. `MS_OK` or a negative code.
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], used by no other call meanwhile.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_finish(stream: *mut MsStream) -> c_int {
    guard_status(|| {
        // SAFETY: the caller's contract on `stream`.
        let s = unsafe { stream_mut(stream) }?;
        s.finish().map_err(Failure::from)
    })
}

/// Changes the style or its intensity mid-stream, crossfading over `blend_seconds` (0: at once). `MS_OK`, or
/// `MS_ERR_UNKNOWN_STYLE`, `MS_ERR_ARGUMENT` (a negative or non-finite intensity or blend time), `MS_ERR_NULL`;
/// the stream goes on in its old style on failure.
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], used by no other call meanwhile; `style` is NULL or
/// a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_set_style(
    stream: *mut MsStream,
    style: *const c_char,
    intensity: f64,
    blend_seconds: f64,
) -> c_int {
    guard_status(|| {
        // SAFETY: the caller's contract on `stream`.
        let s = unsafe { stream_mut(stream) }?;
        // SAFETY: the caller's contract on `style`.
        let style = unsafe { args::string(style, "style") }?;
        s.set_style(style, intensity, blend_seconds)
            .map_err(Failure::from)
    })
}

/// The largest delay so far from a frame's push to its being ready, in frames (at most about one gait cycle);
/// 0 for NULL (with the error set).
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], not being changed by another call meanwhile.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_latency_frames(stream: *const MsStream) -> usize {
    guard(0, || {
        // SAFETY: the caller's contract on `stream`.
        let s = unsafe { args::object(stream, "stream") }?;
        Ok(s.stream.latency_frames())
    })
}

/// The style's tempo over the input's, a hint for the engine's playback rate (1 when the style keeps the
/// input's); 0 for NULL (with the error set).
///
/// # Safety
/// `stream` is NULL or a live pointer from [`ms_stream_new`], not being changed by another call meanwhile.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_stream_playback_rate(stream: *const MsStream) -> f64 {
    guard(0.0, || {
        // SAFETY: the caller's contract on `stream`.
        let s = unsafe { args::object(stream, "stream") }?;
        Ok(s.stream.playback_rate())
    })
}
