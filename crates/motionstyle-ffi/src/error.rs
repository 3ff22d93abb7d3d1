//! Status codes, the thread-local last error, and the guard every entry point runs its body in.

use std::cell::RefCell;
use std::ffi::{CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

use motionstyle_mocap::MocapError;
use motionstyle_pipeline::PipelineError;

/// Success.
pub const MS_OK: c_int = 0;
/// A pointer argument was NULL.
pub const MS_ERR_NULL: c_int = -1;
/// A string argument was not UTF-8.
pub const MS_ERR_UTF8: c_int = -2;
/// An argument is out of its range: a length that does not match, an index past the end, an intensity that is
/// negative or not finite, an output path that is the input.
pub const MS_ERR_ARGUMENT: c_int = -3;
/// A style the model does not know (or does not translate into).
pub const MS_ERR_UNKNOWN_STYLE: c_int = -4;
/// A motion file that cannot be read, parsed or written.
pub const MS_ERR_FILE: c_int = -5;
/// A model file that cannot be read or is damaged.
pub const MS_ERR_MODEL: c_int = -6;
/// A clip whose skeleton is not the model's (joints, parents or channels) and cannot be retargeted onto it.
pub const MS_ERR_SKELETON: c_int = -7;
/// Any other failure of the library (e.g. a take without a gait cycle); the message says which.
pub const MS_ERR_FAILED: c_int = -8;
/// A bug: the library panicked. The panic was caught at the boundary; the message holds its text.
pub const MS_ERR_PANIC: c_int = -99;

/// A failure: its status code and its message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Failure {
    pub(crate) code: c_int,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn new(code: c_int, message: impl Into<String>) -> Self {
        Failure {
            code,
            message: message.into(),
        }
    }
}

impl From<PipelineError> for Failure {
    fn from(e: PipelineError) -> Self {
        let code = match e {
            PipelineError::Mocap(m) => return m.into(),
            PipelineError::UnknownStyle { .. } => MS_ERR_UNKNOWN_STYLE,
            PipelineError::ModelFile { .. } => MS_ERR_MODEL,
            PipelineError::SkeletonMismatch { .. } | PipelineError::NotRetargetable { .. } => {
                MS_ERR_SKELETON
            }
            PipelineError::InvalidParameter { .. } => MS_ERR_ARGUMENT,
            _ => MS_ERR_FAILED,
        };
        Failure::new(code, with_sources(&e))
    }
}

/// `e`'s message followed by each of its sources that the message does not already quote (an I/O error's
/// reason behind the file it names).
fn with_sources(e: &dyn std::error::Error) -> String {
    let mut message = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let text = s.to_string();
        if !message.contains(&text) {
            message = format!("{message}: {text}");
        }
        source = s.source();
    }
    message
}

impl From<MocapError> for Failure {
    fn from(e: MocapError) -> Self {
        let code = match &e {
            MocapError::InvalidParameter { .. } => MS_ERR_ARGUMENT,
            _ => MS_ERR_FILE,
        };
        Failure::new(code, with_sources(&e))
    }
}

thread_local! {
    /// This thread's last failure message; the only mutable state of the library.
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Records `message` as this thread's last error. A NUL inside it (from a file name, say) is shown as `\0`.
pub(crate) fn set_last_error(message: &str) {
    let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = text);
}

/// The pointer [`crate::ms_last_error`] returns: into the thread-local string, so it stays valid until the next
/// failure on this thread replaces it (or the thread ends).
pub(crate) fn last_error_ptr() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Runs `body`, turning a panic into a [`MS_ERR_PANIC`] failure that holds the panic's text.
fn run<T>(body: impl FnOnce() -> Result<T, Failure>) -> Result<T, Failure> {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".to_owned());
        Err(Failure::new(
            MS_ERR_PANIC,
            format!("internal error (a panic caught at the C boundary): {what}"),
        ))
    })
}

/// Runs `body` (no panic escapes) and returns its value, or `on_failure` after recording the failure's message:
/// for entry points that return a pointer or a count.
pub(crate) fn guard<T>(on_failure: T, body: impl FnOnce() -> Result<T, Failure>) -> T {
    run(body).unwrap_or_else(|f| {
        set_last_error(&f.message);
        on_failure
    })
}

/// Runs `body` (no panic escapes) and returns [`MS_OK`], or the failure's code after recording its message: for
/// entry points that return a status.
pub(crate) fn guard_status(body: impl FnOnce() -> Result<(), Failure>) -> c_int {
    match run(body) {
        Ok(()) => MS_OK,
        Err(f) => {
            set_last_error(&f.message);
            f.code
        }
    }
}

/// Runs `body` (no panic escapes) and returns its non-negative value, or the failure's code after recording its
/// message: for entry points whose `int` says more than success (`1` written, `0` none ready).
pub(crate) fn guard_int(body: impl FnOnce() -> Result<c_int, Failure>) -> c_int {
    match run(body) {
        Ok(v) => v,
        Err(f) => {
            set_last_error(&f.message);
            f.code
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    fn last() -> String {
        // SAFETY: the pointer is into this thread's live CString.
        unsafe { CStr::from_ptr(last_error_ptr()) }
            .to_str()
            .unwrap()
            .to_owned()
    }

    #[test]
    fn a_panic_becomes_ms_err_panic_with_its_text() {
        assert_eq!(guard(7usize, || panic!("boom {}", 1)), 7);
        assert_eq!(
            last(),
            "internal error (a panic caught at the C boundary): boom 1"
        );
        assert_eq!(guard_status(|| panic!("static text")), MS_ERR_PANIC);
        assert_eq!(
            last(),
            "internal error (a panic caught at the C boundary): static text"
        );
        assert_eq!(guard_status(|| Ok(())), MS_OK);
        assert_eq!(
            last(),
            "internal error (a panic caught at the C boundary): static text"
        );
    }

    #[test]
    fn guard_int_passes_values_and_turns_failures_and_panics_into_codes() {
        assert_eq!(guard_int(|| Ok(1)), 1);
        assert_eq!(guard_int(|| Ok(0)), 0);
        assert_eq!(
            guard_int(|| Err(Failure::new(MS_ERR_ARGUMENT, "bad len"))),
            MS_ERR_ARGUMENT
        );
        assert_eq!(last(), "bad len");
        assert_eq!(guard_int(|| panic!("pull")), MS_ERR_PANIC);
        assert_eq!(
            last(),
            "internal error (a panic caught at the C boundary): pull"
        );
    }

    #[test]
    fn a_nul_in_a_message_is_shown_not_cut() {
        set_last_error("a\0b");
        assert_eq!(last(), "a\\0b");
    }

    #[test]
    fn io_errors_give_their_reason_once() {
        let e = MocapError::Io {
            path: "x.bvh".into(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "gone"),
        };
        assert_eq!(Failure::from(e), Failure::new(MS_ERR_FILE, "x.bvh: gone"));
    }
}
