//! `MsModel`: a fitted style model read from a model file.

use std::ffi::c_char;
use std::path::Path;
use std::sync::Arc;

use motionstyle_pipeline::StyleModel;

use crate::args;
use crate::error::{Failure, guard};

/// A fitted style model (opaque to C). Read-only once loaded, so one model serves many threads at once. Shared
/// with the streams made from it (`ms_stream_new`), each of which holds its own reference: freeing the model
/// while they run is safe, and its memory goes with the last of them.
#[derive(Debug)]
pub struct MsModel {
    pub(crate) model: Arc<StyleModel>,
}

/// Reads the model file at `path` (UTF-8). Returns NULL on failure; [`crate::ms_last_error`] says why (a NULL or
/// non-UTF-8 path, a file that cannot be read, a damaged model naming the field at fault). Free with
/// [`ms_model_free`].
///
/// # Safety
/// `path` is NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_model_load(path: *const c_char) -> *mut MsModel {
    guard(std::ptr::null_mut(), || {
        // SAFETY: the caller's contract on `path`.
        let path = unsafe { args::string(path, "path") }?;
        let model = StyleModel::load(Path::new(path)).map_err(Failure::from)?;
        Ok(Box::into_raw(Box::new(MsModel {
            model: Arc::new(model),
        })))
    })
}

/// Frees a model from [`ms_model_load`]; NULL is ignored. Streams made from it stay valid (they share the
/// model); its memory is released when the last of them is freed too.
///
/// # Safety
/// `model` is NULL or a pointer from [`ms_model_load`] not freed before, used by no other call during or after
/// this one.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_model_free(model: *mut MsModel) {
    if !model.is_null() {
        // SAFETY: made by Box::into_raw in ms_model_load and not freed yet (the caller's contract).
        drop(unsafe { Box::from_raw(model) });
    }
}

/// The values per frame the model expects: its skeleton's channel count. 0 for NULL (with the error set).
///
/// # Safety
/// `model` is NULL or a live pointer from [`ms_model_load`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ms_model_channels(model: *const MsModel) -> usize {
    guard(0, || {
        // SAFETY: the caller's contract on `model`.
        let m = unsafe { args::object(model, "model") }?;
        Ok(m.model.skeleton().num_channels())
    })
}
