//! A stderr that cannot be written does not panic and does not change the exit code: `hb`
//! run with stderr on `/dev/full` (every write fails with "no space left on device") and
//! with stderr closed, for each way a run can end (success with a plot note, bad input,
//! a numerical failure, a branch that stops early). A panic would exit 101.
//!
//! Linux only: `/dev/full` is a Linux device, and closing the child's stderr goes through
//! `sh` (`exec 2>&-`).

#![cfg(target_os = "linux")]

mod common;

use std::fs::OpenOptions;
use std::process::{Command, Output, Stdio};

use common::{example, spec_path, stdout, tmp};

/// `hb args` with stderr on `/dev/full`.
fn hb_full_stderr(args: &[&str]) -> Output {
    let full = OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full exists on Linux");
    Command::new(env!("CARGO_BIN_EXE_hb"))
        .args(args)
        .stderr(Stdio::from(full))
        .output()
        .expect("hb runs")
}

/// `hb args` with stderr closed (file descriptor 2 not open when hb starts).
fn hb_closed_stderr(args: &[&str]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg("exec \"$0\" \"$@\" 2>&-")
        .arg(env!("CARGO_BIN_EXE_hb"))
        .args(args)
        .output()
        .expect("sh runs")
}

/// Each case: the arguments and the exit code hb gives with a writable stderr, checked here
/// too, so that the two unwritable runs are compared with the real outcome.
fn cases() -> Vec<(Vec<String>, i32)> {
    let plot = tmp("stderr-plot.svg").display().to_string();
    let bad = spec_path(
        "stderr-bad.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 0\n",
    );
    let one_iteration = spec_path(
        "stderr-one-iteration.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 5\n[solve]\nmax_iterations = 1\n",
    );
    let budget = spec_path(
        "stderr-budget.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 3\n[continuation]\n\
         parameter = \"Omega\"\nfrom = 0.5\nto = 2.5\nmax_points = 5\n",
    );
    let s = |v: &[&str]| v.iter().map(|a| (*a).to_string()).collect::<Vec<_>>();
    vec![
        // Success, with the "plot written to" note on stderr.
        (s(&["solve", &example("duffing.toml"), "--plot", &plot]), 0),
        // Bad input: the message with its position goes to stderr.
        (s(&["solve", &bad]), 2),
        // A numerical failure: the warning and the error go to stderr, the JSON to stdout.
        (s(&["solve", &one_iteration, "--json"]), 1),
        // A branch stopped by its point budget.
        (s(&["continue", &budget, "--json"]), 1),
    ]
}

#[test]
fn an_unwritable_stderr_keeps_the_exit_code_and_does_not_panic() {
    for (args, code) in cases() {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let normal = Command::new(env!("CARGO_BIN_EXE_hb"))
            .args(&args)
            .output()
            .expect("hb runs");
        assert_eq!(normal.status.code(), Some(code), "hb {args:?}");
        // Each of these runs says something on stderr: the runs below do try to write it.
        assert!(!normal.stderr.is_empty(), "hb {args:?} writes no stderr");
        for (how, o) in [
            ("stderr on /dev/full", hb_full_stderr(&args)),
            ("stderr closed", hb_closed_stderr(&args)),
        ] {
            assert_eq!(o.status.code(), Some(code), "{how}: hb {args:?}");
            // stdout is unaffected: the same table or JSON as with a writable stderr.
            assert_eq!(stdout(&o), stdout(&normal), "{how}: hb {args:?}");
        }
    }
}
