//! Progress reporting on standard error.
//!
//! Every run expected to take longer than about a second (a long transient,
//! a frequency sweep, a Monte Carlo batch) reports through [`Progress`]: a bar
//! of known length ([`Progress::new`]), drawn only when standard error is a
//! terminal and the run is not quiet; otherwise every call does nothing, so
//! piped output and logs stay clean.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::borrow::Cow;
use std::io::IsTerminal;

/// A progress bar on standard error (silent when not a terminal
/// or when quiet). The bar is cleared on [`finish`](Progress::finish) or drop.
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
}

/// Whether a bar should be drawn: stderr is a terminal and not `quiet`.
fn visible(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

fn target(quiet: bool) -> ProgressDrawTarget {
    if visible(quiet) {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    }
}

impl Progress {
    /// A bar for `len` steps of work (points of a sweep, samples, …).
    pub fn new(len: u64, message: impl Into<Cow<'static, str>>, quiet: bool) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(len), target(quiet));
        bar.set_style(
            ProgressStyle::with_template(
                "{msg} [{bar:40.cyan/blue}] {pos}/{len} ({elapsed_precise}, ETA {eta})",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_message(message);
        Progress { bar }
    }

    /// Advances by `n` steps.
    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
    }

    /// Sets the position to `pos` steps.
    pub fn set_position(&self, pos: u64) {
        self.bar.set_position(pos);
    }

    /// The current position (steps done).
    pub fn position(&self) -> u64 {
        self.bar.position()
    }

    /// Prints `line` on standard error above the bar (always, drawn or not),
    /// so that it is neither overwritten by the bar nor interleaved with
    /// another thread's line.
    pub fn println(&self, line: impl AsRef<str>) {
        self.bar.suspend(|| eprintln!("{}", line.as_ref()));
    }

    /// Ends the bar and clears it from the terminal (callers print their own
    /// summary line).
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if !self.bar.is_finished() {
            self.bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_bars_are_hidden_and_count() {
        let p = Progress::new(10, "sweep", true);
        assert!(p.bar.is_hidden());
        p.inc(3);
        p.inc(2);
        assert_eq!(p.position(), 5);
        p.finish();
    }
}
