//! The native part of the Python module `hb` (`hb._hb`): runs one `hb` command line in
//! process and reports how it ended. The Python package (python/hb/__init__.py) builds the
//! command line, reads the result from the `--out FILE.json` the command writes (the object
//! of `--json`) and turns failures into `hb.SpecError` / `hb.NumericalError`.
//!
//! The commands are the `hb` binary's own modules, compiled into the extension from
//! crates/hb-cli/src by path, so Python runs exactly the code the command runs (the binary's
//! modules are not part of the hb-cli library; moving them there would make these includes a
//! plain dependency). Only `interrupt` is this crate's own: Ctrl-C stays Python's.

#![allow(dead_code, unused_imports)]

#[path = "../../hb-cli/src/cli.rs"]
mod cli;
#[path = "../../hb-cli/src/commands/mod.rs"]
mod commands;
mod interrupt;
#[path = "../../hb-cli/src/journal.rs"]
mod journal;
#[path = "../../hb-cli/src/output/mod.rs"]
mod output;
#[path = "../../hb-cli/src/progress.rs"]
mod progress;
#[path = "../../hb-cli/src/stderr.rs"]
mod stderr;
#[path = "../../hb-cli/src/timed.rs"]
mod timed;

use std::sync::atomic::Ordering;
use std::time::Duration;

use clap::Parser;
use hb_cli::error::CliError;
use pyo3::prelude::*;

use crate::interrupt::Ended;

/// How a run ended: `(exit code, message, (file, line, column) or None)`; code 0 with an
/// empty message is success, 130 an interruption by Ctrl-C (the caller raises
/// KeyboardInterrupt).
type Outcome = (u8, String, Option<(String, usize, usize)>);

/// Runs `hb ARGS...` (without the program name). Python's signals are checked every 50 ms
/// while it runs; Ctrl-C raises the flag the long commands check between points, and the
/// KeyboardInterrupt is re-raised once the command has stopped.
#[pyfunction]
fn run(py: Python<'_>, args: Vec<String>) -> PyResult<Outcome> {
    output::QUIET.store(true, Ordering::SeqCst);
    interrupt::flag().store(false, Ordering::SeqCst);
    let mut argv = vec!["hb".to_string()];
    argv.extend(args);
    let cli = match cli::Cli::try_parse_from(&argv) {
        Ok(cli) => cli,
        Err(e) => return Ok((2, e.to_string().trim_end().to_string(), None)),
    };
    let worker = std::thread::spawn(move || commands::run(&cli));
    let mut signal: Option<PyErr> = None;
    while !worker.is_finished() {
        if let Err(e) = py.check_signals() {
            interrupt::flag().store(true, Ordering::SeqCst);
            signal.get_or_insert(e);
        }
        py.allow_threads(|| std::thread::sleep(Duration::from_millis(50)));
    }
    let ended = worker
        .join()
        .map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("hb panicked"))?;
    interrupt::flag().store(false, Ordering::SeqCst);
    if let Some(e) = signal {
        return Err(e);
    }
    Ok(match ended {
        Ok(()) => (0, String::new(), None),
        Err(Ended::Interrupted(how)) => (130, how, None),
        Err(Ended::Failed(e)) => {
            let location = match &e {
                CliError::Spec { location, .. } => {
                    Some((location.file.clone(), location.line, location.column))
                }
                _ => None,
            };
            (e.exit_code(), e.to_string(), location)
        }
    })
}

/// The module `hb._hb`.
#[pymodule]
fn _hb(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    Ok(())
}
