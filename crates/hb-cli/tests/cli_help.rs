//! `hb --help` and every subcommand's help show at least one example and the exit codes or
//! the pending status.

use std::process::Command;

fn help(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_hb"))
        .args(args)
        .output()
        .expect("the hb binary runs");
    assert_eq!(o.status.code(), Some(0), "{args:?}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn every_help_shows_an_example() {
    let top = help(&["--help"]);
    for needle in [
        "Examples:",
        "hb solve examples/",
        "states = [",
        "Exit codes",
        "docs/spec.md",
    ] {
        assert!(top.contains(needle), "`{needle}` not in hb --help:\n{top}");
    }
    for command in [
        "solve", "continue", "simulate", "validate", "target", "sweep", "systems",
    ] {
        let text = help(&[command, "--help"]);
        assert!(
            text.contains("Example") && text.contains(&format!("hb {command}")),
            "hb {command} --help has no example:\n{text}"
        );
    }
}
