//! Messages on stderr that cannot panic: the standard library's `eprintln!` panics when
//! stderr cannot be written (closed, a full disk behind a redirect), which would turn a
//! finished run into a crash and change its exit code. [`line`] writes to the locked stderr
//! and ignores a failure: the exit code still says how the run ended.

use std::io::Write;

/// Writes `text` and a newline to stderr, ignoring a failure to write.
pub fn line(text: &str) {
    let mut err = std::io::stderr().lock();
    // Nowhere left to report a failing stderr; the exit code carries the outcome.
    let _ = writeln!(err, "{text}").and_then(|()| err.flush());
}
