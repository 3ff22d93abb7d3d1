//! A C ABI over motionstyle, for game engines and other native hosts (Unity through P/Invoke, Unreal, Godot
//! through GDExtension): load a fitted style model, load motion takes and read their frames, translate a BVH take
//! into a style, stream live frames through a style (issue 17, items 3 and 4). The declarations are in
//! `include/motionstyle.h`; a test checks that every `extern "C"` function here is declared there with the same
//! signature.
//!
//! # Conventions
//! - Objects (`MsModel`, `MsClip`, `MsStream`) are opaque pointers made by a `*_load` function and released by its `*_free`
//!   (which ignores NULL). Objects are independent: a model is read-only once loaded and may serve many threads.
//! - Failures never crash: a function returning a pointer returns NULL, one returning a count returns 0, one
//!   returning `int` returns a negative `MS_ERR_*` code, and [`ms_last_error`] gives the reason (UTF-8, naming
//!   the parameter, file or line). NULL pointers, non-UTF-8 strings, wrong lengths or indices, unknown styles and
//!   bad files are all such failures. No panic crosses the boundary: every entry point runs under
//!   `catch_unwind`, and a panic (a bug) becomes `MS_ERR_PANIC` with its text as the message (the default panic
//!   hook still prints it on stderr).
//! - The only mutable global state is each thread's last error message.
//!
//! What the caller must still guarantee, as with any C library: non-NULL pointers are live objects of the right
//! type from this library (not freed), strings are NUL-terminated.
//!
//! Live streams (`ms_stream_new/push/pull/finish/set_style/free`, over the pipeline's `StyleStream`, one per
//! character): an `MsStream` is used by one thread at a time, streams are independent of each other, and each
//! holds its own reference to its model, so [`ms_model_free`] while streams run is safe. Frame lengths are
//! checked against [`ms_model_channels`].
//!
//! ```
//! use std::ffi::CStr;
//! use motionstyle_ffi::{ms_last_error, ms_model_channels, ms_model_load};
//!
//! // SAFETY: NULL is a valid argument to both; the error string is read before the next call.
//! let model = unsafe { ms_model_load(std::ptr::null()) };
//! assert!(model.is_null());
//! let why = unsafe { CStr::from_ptr(ms_last_error()) }.to_str()?;
//! assert_eq!(why, "`path` is NULL");
//! assert_eq!(unsafe { ms_model_channels(model) }, 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![doc(test(attr(deny(warnings))))]

mod args;
mod clip;
mod error;
mod model;
mod stream;
mod translate;

use std::ffi::c_char;

pub use clip::{
    MsClip, ms_clip_channels, ms_clip_frame, ms_clip_frames, ms_clip_free, ms_clip_load,
    ms_clip_load_amc,
};
pub use error::{
    MS_ERR_ARGUMENT, MS_ERR_FAILED, MS_ERR_FILE, MS_ERR_MODEL, MS_ERR_NULL, MS_ERR_PANIC,
    MS_ERR_SKELETON, MS_ERR_UNKNOWN_STYLE, MS_ERR_UTF8, MS_OK,
};
pub use model::{MsModel, ms_model_channels, ms_model_free, ms_model_load};
pub use stream::{
    MS_LATENCY_CYCLE_CLOSED, MS_LATENCY_ONE_CYCLE, MsStream, ms_stream_finish, ms_stream_free,
    ms_stream_latency_frames, ms_stream_new, ms_stream_playback_rate, ms_stream_pull,
    ms_stream_push, ms_stream_set_frame_time, ms_stream_set_latency, ms_stream_set_skeleton,
    ms_stream_set_style,
};
pub use translate::ms_translate_bvh;

/// This thread's last failure message, UTF-8 and NUL-terminated; `""` before any failure. The pointer stays
/// valid until the next call into this library on the same thread (today only a later failure replaces the
/// text); copy the text to keep it. Never NULL.
#[unsafe(no_mangle)]
pub extern "C" fn ms_last_error() -> *const c_char {
    error::last_error_ptr()
}
