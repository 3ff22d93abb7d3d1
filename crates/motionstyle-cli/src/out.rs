//! Standard output and standard error, checked.
//!
//! Everything the program prints to standard output goes through [`print()`] (or the `outln!` macro). Two ways a
//! write can fail, and what each means:
//! - the reader closed the pipe (`motionstyle inspect --json F | head`): the reader has what it wanted, so the
//!   program ends quietly with status 0, printing nothing more ([`Closed`], which `main` turns into success);
//! - any other failure (a full disk, `> /dev/full`): one error line on standard error, status 1.
//!
//! Diagnostics on standard error ([`note_line`], the `note!` macro) are best effort: a failure to write there
//! cannot be reported anywhere, and is never a panic.

use std::io::Write;

/// Standard output was closed by its reader (a broken pipe): the end of the program, not a failure.
#[derive(Debug)]
pub struct Closed;

impl std::fmt::Display for Closed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output was closed by its reader")
    }
}

impl std::error::Error for Closed {}

/// Writes `text` to standard output and flushes it.
///
/// # Errors
/// [`Closed`] when the reader has gone (broken pipe); otherwise the I/O error, in the context "writing to
/// standard output".
pub fn print(text: &str) -> anyhow::Result<()> {
    if cfg!(test) {
        // Unit tests that run a command: the test harness captures `print!`, not a locked stdout.
        print!("{text}");
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Closed.into()),
        Err(e) => Err(anyhow::Error::new(e).context("writing to standard output")),
    }
}

/// Writes a value as JSON and a newline to standard output, pretty-printed or on one line.
///
/// # Errors
/// As [`print()`]; serialisation errors (a map with non-string keys) too.
pub fn json(value: &impl serde::Serialize, pretty: bool) -> anyhow::Result<()> {
    let mut text = if pretty {
        serde_json::to_string_pretty(value)?
    } else {
        serde_json::to_string(value)?
    };
    text.push('\n');
    print(&text)
}

/// Whether `e` is (or was caused by) [`Closed`].
pub fn is_closed(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.is::<Closed>())
}

/// One line on standard error, best effort (see the module's documentation).
pub fn note_line(line: std::fmt::Arguments<'_>) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{line}");
    let _ = err.flush();
}

/// `outln!("...", args)`: one formatted line on standard output through [`print()`]; evaluates to its `Result`.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::out::print(&(format!($($arg)*) + "\n"))
    };
}

/// `note!("...", args)`: one formatted line on standard error through [`note_line`].
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::out::note_line(format_args!($($arg)*))
    };
}

pub(crate) use {note, outln};
