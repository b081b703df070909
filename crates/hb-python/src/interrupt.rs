//! The Python module's `interrupt`: hb-cli's own (the flag, [`Ended`]) except [`catch`],
//! which installs nothing: Ctrl-C belongs to Python here, and [`crate::run`] polls Python's
//! signals while a command runs and raises the flag the commands check between points.

#[path = "../../hb-cli/src/interrupt.rs"]
mod command;

pub use command::{exit_code, finished_one, flag, interrupted, Ended};

/// In Python, Ctrl-C stays Python's: nothing to install.
pub fn catch() {}
