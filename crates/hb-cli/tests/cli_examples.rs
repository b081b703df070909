//! Every shipped example runs under every command its docs show: the pairs
//! `hb COMMAND examples/NAME.toml` written anywhere in README.md, docs/, the examples' own
//! comments and `hb --help` are collected, each must be in [`RUNS`], and each run must
//! succeed (exit 0) with a result on stdout. A new example, or a doc that shows an example
//! under a new command, fails here until it is listed and works.

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{hb_at_root, root, stderr, stdout};

/// Each documented pair with the flags a run needs (those the docs give where the spec alone
/// is not enough, e.g. a goal for `hb target` on a spec without `[target]`).
const RUNS: &[(&str, &str, &str)] = &[
    ("solve", "sleigh", "--harmonics 2"),
    ("solve", "duffing", ""),
    ("solve", "duffing-user", ""),
    ("solve", "van-der-pol", ""),
    ("solve", "van-der-pol-user", ""),
    ("solve", "rayleigh", ""),
    ("solve", "brusselator", ""),
    ("solve", "pendulum", ""),
    ("continue", "duffing-frc", ""),
    ("continue", "duffing", ""),
    ("continue", "duffing-user", ""),
    ("continue", "van-der-pol", ""),
    ("continue", "rayleigh", ""),
    ("continue", "two-well-duffing", ""),
    ("continue", "rossler", ""),
    ("continue", "cycle-fold", ""),
    ("simulate", "sleigh", ""),
    ("simulate", "van-der-pol", ""),
    ("validate", "sleigh", "--harmonics 2"),
    ("validate", "duffing-user", "--harmonics 15"),
    ("validate", "rayleigh", ""),
    (
        "target",
        "sleigh",
        "--harmonics 2 --free A --output v_net --value 0.2",
    ),
    ("target", "sleigh-target", ""),
    (
        "target",
        "duffing",
        "--free F --output amplitude(x) --value 1.5",
    ),
    ("sweep", "sleigh-map", ""),
    // Structures (docs/mechanical.md and the examples' headers).
    ("solve", "two-dof-cubic", ""),
    ("continue", "two-dof-cubic", ""),
    ("simulate", "two-dof-cubic", ""),
    ("validate", "two-dof-cubic", ""),
    ("modes", "two-dof-cubic", ""),
    (
        "target",
        "two-dof-cubic",
        "--free F --output max(v_q1) --value 0.4",
    ),
    ("solve", "contact", ""),
    ("validate", "contact", ""),
    ("solve", "jenkins-damper", ""),
    ("continue", "jenkins-damper", ""),
    ("simulate", "jenkins-damper", ""),
    ("validate", "jenkins-damper", ""),
    ("solve", "beam", ""),
];

/// Documented sessions that show bad input on purpose, with their exit code: `hb sweep` on a
/// spec without `[sweep]` (docs/cli.md).
const FAILS_ON_PURPOSE: &[(&str, &str, i32)] = &[("sweep", "sleigh", 2)];

/// The `(command, example)` pairs written as `hb COMMAND examples/NAME.toml` in `text`.
fn pairs_in(text: &str, into: &mut BTreeSet<(String, String)>) {
    let mut rest = text;
    while let Some(i) = rest.find("hb ") {
        rest = &rest[i + 3..];
        let mut words = rest.split_whitespace();
        let (Some(command), Some(spec)) = (words.next(), words.next()) else {
            continue;
        };
        let Some(name) = spec
            .strip_prefix("examples/")
            .and_then(|s| s.strip_suffix(".toml"))
        else {
            continue;
        };
        if command.chars().all(|c| c.is_ascii_lowercase()) {
            into.insert((command.to_string(), name.to_string()));
        }
    }
}

fn files_in(dir: &Path, ext: &str) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

#[test]
fn every_documented_pair_is_listed_and_every_example_is_shown() {
    let root = root();
    let mut texts = vec![
        root.join("README.md"),
        root.join("crates/hb-cli/src/cli.rs"),
    ];
    texts.extend(files_in(&root.join("docs"), "md"));
    texts.extend(files_in(&root.join("examples"), "toml"));
    let mut documented = BTreeSet::new();
    for path in &texts {
        pairs_in(&std::fs::read_to_string(path).unwrap(), &mut documented);
    }
    let listed: BTreeSet<(String, String)> = RUNS
        .iter()
        .map(|(c, e, _)| (c.to_string(), e.to_string()))
        .chain(
            FAILS_ON_PURPOSE
                .iter()
                .map(|(c, e, _)| (c.to_string(), e.to_string())),
        )
        .collect();
    let missing: Vec<_> = documented.difference(&listed).collect();
    assert!(
        missing.is_empty(),
        "documented but not run here: {missing:?}"
    );
    for spec in files_in(&root.join("examples"), "toml") {
        let name = spec.file_stem().unwrap().to_string_lossy().into_owned();
        assert!(
            listed.iter().any(|(_, e)| *e == name),
            "examples/{name}.toml is shown under no command"
        );
    }
}

#[test]
fn every_example_runs_under_every_command_its_docs_show() {
    let mut failures = Vec::new();
    for (command, example, flags) in RUNS {
        let spec = format!("examples/{example}.toml");
        let mut args = vec![*command, spec.as_str()];
        args.extend(flags.split_whitespace());
        let o = hb_at_root(&args);
        if o.status.code() != Some(0) || stdout(&o).trim().is_empty() {
            failures.push(format!(
                "hb {}: {:?}\n{}",
                args.join(" "),
                o.status.code(),
                stderr(&o)
            ));
        }
    }
    for (command, example, code) in FAILS_ON_PURPOSE {
        let spec = format!("examples/{example}.toml");
        let o = hb_at_root(&[command, &spec]);
        if o.status.code() != Some(*code) {
            failures.push(format!(
                "hb {command} {spec}: {:?}, not {code}",
                o.status.code()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_validate_whose_simulation_fails_prints_the_hb_solution() {
    // Rayleigh without its `[simulate] initial`: started at rest the simulation stays on the
    // equilibrium and finds no period (exit 1), but the HB solve converged.
    let text = std::fs::read_to_string(root().join("examples/rayleigh.toml")).unwrap();
    let at_rest = text.replace("initial = { x = 2.0 }", "");
    assert_ne!(at_rest, text);
    let path = common::spec_path("rayleigh-at-rest.toml", &at_rest);
    let o = common::hb(&["validate", &path]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains(": converged after"), "{out}");
    // The period the HB solution found is Van der Pol's at mu = 1, 6.6632868593 (the
    // literature value the example cites).
    assert!(out.contains("period = 6.66328"), "{out}");
    assert!(stderr(&o).contains("[simulate] initial"), "{}", stderr(&o));
}
