//! Progress bars, with indicatif kept in this one place: a bar on stderr only when stderr is a
//! terminal and the user did not ask for quiet; otherwise nothing at all (no escape codes in logs).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A progress bar that may be invisible; cheap to share across rayon workers (`&Progress`).
pub struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar of `len` steps labelled `what`; hidden when `quiet` or when stderr is not a terminal.
    pub fn new(len: u64, what: &str, quiet: bool) -> Progress {
        if quiet || !std::io::stderr().is_terminal() {
            return Progress { bar: None };
        }
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        bar.set_style(style);
        bar.set_prefix(what.to_string());
        Progress { bar: Some(bar) }
    }

    /// Like [`Progress::new`], with the rate and the estimated time left (long runs: sweeps).
    pub fn with_eta(len: u64, what: &str, quiet: bool) -> Progress {
        let p = Progress::new(len, what, quiet);
        if let Some(b) = &p.bar {
            let style = ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} {per_sec} elapsed {elapsed} ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            b.set_style(style);
        }
        p
    }

    /// Advances by `n` steps.
    pub fn inc_by(&self, n: u64) {
        if let Some(b) = &self.bar {
            b.inc(n);
        }
    }

    /// Whether a bar is being drawn.
    pub fn visible(&self) -> bool {
        self.bar.is_some()
    }

    /// Advances by one step.
    pub fn inc(&self) {
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_bar_is_invisible_and_harmless() {
        let p = Progress::new(3, "x", true);
        assert!(!p.visible());
        p.inc();
        p.finish();
    }
}
