//! `hb --help` and every subcommand's help show at least one example and the exit codes or
//! the pending status.

mod common;

use common::{hb, stdout};

fn help(args: &[&str]) -> String {
    let o = hb(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}");
    stdout(&o)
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
