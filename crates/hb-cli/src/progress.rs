//! A progress bar on stderr for the long commands (`continue`, `sweep`, `simulate`,
//! `validate`): how far along, out of what total, and an estimate of the time left. Drawn only
//! when stderr is a terminal, so pipes and logs stay clean (the bar is hidden otherwise, and
//! its updates cost an atomic read).

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The steps of a [`Progress::fraction`] bar.
const FRACTION_STEPS: u64 = 1000;

/// Whether progress is drawn: stderr is a terminal.
pub fn on_terminal() -> bool {
    std::io::stderr().is_terminal()
}

/// A progress bar; redrawn at most 10 times a second by indicatif, erased by
/// [`Progress::finish`] (or when dropped).
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A bar of `total` steps counted in `unit` (e.g. "rows"), hidden unless stderr is a
    /// terminal.
    pub fn counted(total: u64, unit: &str) -> Self {
        Self::with(total, &format!("{{pos}}/{{len}} {unit}"))
    }

    /// A bar of the fraction of `what` done (e.g. "the interval"), in steps of 1/1000 (set
    /// with [`Progress::set_fraction`]).
    pub fn fraction(what: &str) -> Self {
        Self::with(FRACTION_STEPS, &format!("{{percent}}% of {what}"))
    }

    fn with(total: u64, count: &str) -> Self {
        let terminal = on_terminal();
        let target = if terminal {
            ProgressDrawTarget::stderr_with_hz(10)
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(Some(total.max(1)), target);
        // The template is a constant indicatif accepts; a refusal would only lose the style,
        // never the run.
        if let Ok(style) = ProgressStyle::with_template(&format!(
            "  [{{elapsed_precise}}] {{bar:20}} {count}, about {{eta}} left  {{wide_msg}}"
        )) {
            bar.set_style(style.progress_chars("=> "));
        }
        if terminal {
            // The elapsed time moves while one long step runs.
            bar.enable_steady_tick(Duration::from_millis(250));
        }
        Self { bar }
    }

    /// Moves a [`Progress::fraction`] bar to `fraction` (clamped to [0, 1]) with `message`.
    pub fn set_fraction(&self, fraction: f64, message: String) {
        let f = if fraction.is_finite() {
            fraction.clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.set((f * FRACTION_STEPS as f64).round() as u64, message);
    }

    /// Moves to step `position` with `message` after the estimate.
    pub fn set(&self, position: u64, message: String) {
        self.bar.set_position(position);
        self.bar.set_message(message);
    }

    /// Starts at step `position` (the steps of an earlier run, resumed): the estimate of the
    /// time left counts only the steps from here.
    pub fn start_at(&self, position: u64) {
        self.bar.set_position(position);
        self.bar.reset_eta();
    }

    /// Moves to step `position` only.
    pub fn set_position(&self, position: u64) {
        self.bar.set_position(position);
    }

    /// Erases the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
