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
        "solve", "continue", "simulate", "validate", "target", "sweep", "modes", "systems",
    ] {
        let text = help(&[command, "--help"]);
        assert!(
            text.contains("Example") && text.contains(&format!("hb {command}")),
            "hb {command} --help has no example:\n{text}"
        );
    }
}

#[test]
fn systems_help_lists_only_the_flags_it_takes() {
    let text = help(&["systems", "--help"]);
    for refused in ["--set", "--harmonics", "--plot", "--force"] {
        assert!(
            !text.contains(refused),
            "`hb systems --help` lists {refused}:\n{text}"
        );
    }
    assert!(text.contains("--json") && text.contains("--out"), "{text}");
    // The flag is unknown to clap (a usage error, exit 2), not accepted and then refused.
    let o = hb(&["systems", "--set", "A=1"]);
    assert_eq!(o.status.code(), Some(2));
    // Spec commands still take every flag.
    let text = help(&["solve", "--help"]);
    for flag in [
        "--set",
        "--harmonics",
        "--plot",
        "--force",
        "--json",
        "--out",
    ] {
        assert!(text.contains(flag), "`hb solve --help` lacks {flag}");
    }
}
