//! Ctrl-C (SIGINT), SIGTERM and SIGHUP for the long commands, `hb continue` and `hb sweep`.
//!
//! [`catch`] replaces the default "die at once" with a flag: the command checks it between
//! points, stops starting new work, writes what it has (every file complete, nothing torn,
//! the summary and `--out FILE.json` included) and ends with exit code [`exit_code`],
//! 128 + the signal's number (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP), as a shell
//! reports a process ended by that signal. A second signal while it winds down ends the
//! process at once, with the same kind of code: the points streamed so far are on disk
//! already, flushed one by one. Other commands keep the default, since a single solve has
//! nothing partial worth saving.
//!
//! The test hook `HB_TEST_INTERRUPT=SIGNAL:N` (SIGNAL one of `INT`, `TERM`, `HUP`, `KILL`) makes the
//! run raise that signal to itself after its N-th point (continue) or row (sweep), so the
//! interrupt tests do not depend on the machine's speed. It is read only by [`catch`], is
//! meant for the test suite, and is documented in docs/reliability.md.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, LazyLock};

use hb_cli::error::CliError;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

/// The signals a long run winds down on.
const SIGNALS: [i32; 3] = [SIGINT, SIGTERM, SIGHUP];

/// The environment variable of the test hook (see the module documentation).
pub const TEST_HOOK_ENV: &str = "HB_TEST_INTERRUPT";

/// Set by the first signal once [`catch`] has been called.
static INTERRUPTED: LazyLock<Arc<AtomicBool>> = LazyLock::new(|| Arc::new(AtomicBool::new(false)));

/// The number of the first signal (0 before any).
static SIGNAL: LazyLock<Arc<AtomicUsize>> = LazyLock::new(|| Arc::new(AtomicUsize::new(0)));

/// The test hook: the signal to raise and after how many points or rows.
static HOOK: LazyLock<Option<(i32, usize)>> = LazyLock::new(|| {
    let v = std::env::var(TEST_HOOK_ENV).ok()?;
    let (name, n) = v.split_once(':')?;
    let sig = match name {
        "INT" => SIGINT,
        "TERM" => SIGTERM,
        "HUP" => SIGHUP,
        "KILL" => signal_hook::consts::SIGKILL,
        _ => return None,
    };
    Some((sig, n.parse().ok()?))
});

/// Points or rows finished, for the test hook.
static DONE: AtomicUsize = AtomicUsize::new(0);

/// From now on, SIGINT, SIGTERM and SIGHUP set the flag [`interrupted`] reads instead of
/// killing the process (a second one kills it with 128 + its number). If a handler cannot be
/// installed the default stays (a warning says so): the streamed files are still flushed
/// point by point.
pub fn catch() {
    for sig in SIGNALS {
        // Registration order is run order: the shutdown sees the flag of an earlier signal
        // only, so the first signal sets the flag and the second ends the process.
        let installed = signal_hook::flag::register_conditional_shutdown(
            sig,
            128 + sig,
            Arc::clone(&INTERRUPTED),
        )
        .and_then(|_| signal_hook::flag::register_usize(sig, Arc::clone(&SIGNAL), sig as usize))
        .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&INTERRUPTED)));
        if let Err(e) = installed {
            crate::stderr::line(&format!(
                "warning: signal {sig} cannot be caught ({e}); it will end the run at once"
            ));
        }
    }
}

/// Counts one finished point or row; under the test hook, raises its signal after the N-th.
pub fn finished_one() {
    let n = DONE.fetch_add(1, Ordering::SeqCst) + 1;
    if let Some((sig, after)) = *HOOK {
        if n == after {
            // Best effort: a failed raise leaves the run uninterrupted, which the test sees.
            let _ = signal_hook::low_level::raise(sig);
        }
    }
}

/// Whether a signal has arrived since [`catch`].
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// The flag itself, for code that polls it (the sweep's rows).
pub fn flag() -> &'static AtomicBool {
    &INTERRUPTED
}

/// The exit code of an interrupted run: 128 + the number of the signal that stopped it (130
/// if none was recorded).
pub fn exit_code() -> u8 {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => 128 + 2,
        s => u8::try_from(128 + s).unwrap_or(u8::MAX),
    }
}

/// The signal that stopped the run, by name, for messages.
pub fn signal_name() -> &'static str {
    match SIGNAL.load(Ordering::SeqCst) as i32 {
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "Ctrl-C (SIGINT)",
    }
}

/// How a command ends when it does not succeed.
#[derive(Debug)]
pub enum Ended {
    /// An error with its exit code (1 or 2).
    Failed(CliError),
    /// A signal: what was computed is printed and written; the message says how to resume.
    Interrupted(String),
}

impl From<CliError> for Ended {
    fn from(e: CliError) -> Self {
        Ended::Failed(e)
    }
}

impl From<serde_json::Error> for Ended {
    fn from(e: serde_json::Error) -> Self {
        Ended::Failed(CliError::Encode(e))
    }
}
