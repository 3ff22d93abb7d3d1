//! Checked reading of the C arguments: NULL pointers and non-UTF-8 strings become failures naming the parameter.

use std::ffi::{CStr, c_char};

use crate::error::{Failure, MS_ERR_NULL, MS_ERR_UTF8};

/// The UTF-8 string behind `ptr`, named `name` in the failure.
///
/// # Safety
/// `ptr` is NULL or points to a NUL-terminated string that stays valid and unchanged for `'a`.
pub(crate) unsafe fn string<'a>(ptr: *const c_char, name: &str) -> Result<&'a str, Failure> {
    if ptr.is_null() {
        return Err(Failure::new(MS_ERR_NULL, format!("`{name}` is NULL")));
    }
    // SAFETY: not NULL (checked above); NUL-terminated and valid for 'a by the caller's contract.
    let bytes = unsafe { CStr::from_ptr(ptr) };
    bytes.to_str().map_err(|e| {
        Failure::new(
            MS_ERR_UTF8,
            format!(
                "`{name}` is not UTF-8 (invalid byte at offset {})",
                e.valid_up_to()
            ),
        )
    })
}

/// The object behind `ptr`, named `name` in the failure.
///
/// # Safety
/// `ptr` is NULL or points to a live `T` (made by this library and not yet freed) that no one mutates for `'a`.
pub(crate) unsafe fn object<'a, T>(ptr: *const T, name: &str) -> Result<&'a T, Failure> {
    // SAFETY: by the caller's contract a non-NULL `ptr` points to a live, unaliased-for-writing `T`.
    unsafe { ptr.as_ref() }.ok_or_else(|| Failure::new(MS_ERR_NULL, format!("`{name}` is NULL")))
}
