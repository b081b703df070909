//! Progress bars: with a total and an estimate of the time left on every long command
//! (`continue`, `sweep`, `simulate`, `validate`) when stderr is a terminal, and nothing of
//! them in piped output. The terminal is a pseudo-terminal made by util-linux `script`.

mod common;

use std::process::Command;

use common::{hb_at_root, root, stderr};

/// `hb args` with stdout discarded and stderr on a pseudo-terminal: what the terminal showed.
fn on_terminal(args: &str) -> String {
    let line = format!("{} {args} > /dev/null", env!("CARGO_BIN_EXE_hb"));
    let o = Command::new("script")
        .current_dir(root())
        .args(["-qec", &line, "/dev/null"])
        .output()
        .expect("util-linux `script` runs (it makes the pseudo-terminal of this test)");
    assert_eq!(o.status.code(), Some(0), "{line}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The long commands, each with what its bar counts.
const LONG: &[(&str, &str)] = &[
    (
        "continue examples/duffing-frc.toml",
        "% of Omega from 0.5 to 2.5",
    ),
    ("sweep examples/sleigh-map.toml", "/50 rows"),
    (
        "simulate examples/sleigh.toml --periods 2000",
        "% of the integration",
    ),
    (
        "validate examples/sleigh.toml --harmonics 2 --periods 2000",
        "% of the integration",
    ),
];

#[test]
fn long_commands_show_a_total_and_the_time_left_on_a_terminal() {
    for (args, total) in LONG {
        let shown = on_terminal(args);
        assert!(
            shown.contains(total),
            "hb {args}: no `{total}` in {shown:?}"
        );
        assert!(
            shown.contains(" left"),
            "hb {args}: no estimate in {shown:?}"
        );
    }
}

#[test]
fn piped_output_has_no_progress() {
    for (args, total) in LONG {
        let words: Vec<&str> = args.split(' ').collect();
        let o = hb_at_root(&words);
        assert_eq!(o.status.code(), Some(0), "hb {args}");
        let err = stderr(&o);
        assert!(
            !err.contains(total) && !err.contains('\r') && !err.contains('\x1b'),
            "hb {args}: progress in piped stderr {err:?}"
        );
    }
}
