//! A one-line progress bar on standard error, drawn only when it is a terminal (so logs and pipes stay clean).
//!
//! The line is redrawn in place and erased by [`Bar::finish`], which the commands call before they report an
//! error: whatever goes wrong, the error is the first line left on the screen, never a progress line above it.

use std::io::{IsTerminal, Write};

use motionstyle::pipeline::Progress;

/// Draws [`Progress`] reports as `intro  stage [#####.....] done/total`, redrawn in place.
pub struct Bar {
    enabled: bool,
    intro: String,
    last: Option<(String, usize)>,
}

impl Bar {
    /// A bar that draws when standard error is a terminal, each line starting with `intro` (e.g. "training on
    /// 45 takes").
    pub fn new(intro: impl Into<String>) -> Self {
        Self {
            enabled: std::io::stderr().is_terminal(),
            intro: intro.into(),
            last: None,
        }
    }

    /// Draws one training report (skipping redraws that would look the same).
    pub fn update(&mut self, p: Progress) {
        self.update_named(p.stage.name(), p.done, p.total);
    }

    /// Draws `intro  name [####....] done/total`.
    pub fn update_named(&mut self, name: &str, done: usize, total: usize) {
        const WIDTH: usize = 30;
        let filled = done
            .saturating_mul(WIDTH)
            .checked_div(total)
            .unwrap_or(WIDTH)
            .min(WIDTH);
        if self
            .last
            .as_ref()
            .is_some_and(|(n, f)| n == name && *f == filled)
        {
            return;
        }
        self.last = Some((name.to_owned(), filled));
        self.draw(&format!(
            "{name:<12} [{}{}] {done}/{total}",
            "#".repeat(filled),
            ".".repeat(WIDTH - filled),
        ));
    }

    /// Draws `intro  text` in place of the bar (a step without counts).
    pub fn status(&mut self, text: &str) {
        self.last = Some((text.to_owned(), 0));
        self.draw(text);
    }

    fn draw(&self, text: &str) {
        if !self.enabled {
            return;
        }
        let mut err = std::io::stderr().lock();
        // Best effort: a progress bar that cannot be drawn is not an error.
        let _ = write!(err, "\r{}  {text}\x1b[K", self.intro);
        let _ = err.flush();
    }

    /// Erases the line.
    pub fn finish(&mut self) {
        if self.enabled && self.last.take().is_some() {
            let mut err = std::io::stderr().lock();
            let _ = write!(err, "\r\x1b[K");
            let _ = err.flush();
        }
    }
}

impl Drop for Bar {
    /// An error that leaves the command early (`?`) still erases the line before `main` prints it.
    fn drop(&mut self) {
        self.finish();
    }
}
