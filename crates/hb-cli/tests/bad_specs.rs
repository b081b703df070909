//! The bad-spec corpus of `tests/bad-specs/*.toml` (at the workspace root): every file is bad
//! input. Each starts with `# expect: <substring of the message>` and may give `# line: L`
//! and `# column: C`; `hb solve FILE` must exit 2 with that substring, with `FILE:L:C` when
//! given, and must not panic.

mod common;

use std::path::{Path, PathBuf};

use common::root;

/// The smallest corpus accepted.
const MIN_FILES: usize = 30;

fn corpus_dir() -> PathBuf {
    root().join("tests/bad-specs")
}

/// What a corpus file's header demands.
#[derive(Debug)]
struct Expectation {
    message: String,
    line: Option<usize>,
    column: Option<usize>,
}

fn header_value<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    let prefix = format!("# {key}:");
    text.lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.strip_prefix(prefix.as_str()))
        .map(str::trim)
}

fn expectation(path: &Path, text: &str) -> Expectation {
    let first = text.lines().next().unwrap_or("");
    assert!(
        first.starts_with("# expect:"),
        "{}: the first line must be `# expect: <message>`, got {first:?}",
        path.display()
    );
    let number = |key: &str| {
        header_value(text, key).map(|v| {
            v.parse::<usize>()
                .unwrap_or_else(|_| panic!("{}: `# {key}: {v}` is not a number", path.display()))
        })
    };
    let e = Expectation {
        message: header_value(text, "expect").unwrap_or("").to_string(),
        line: number("line"),
        column: number("column"),
    };
    assert!(
        !e.message.is_empty(),
        "{}: empty expectation",
        path.display()
    );
    assert!(
        e.column.is_none() || e.line.is_some(),
        "{}: a column needs a line",
        path.display()
    );
    e
}

fn corpus() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .expect("tests/bad-specs exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_bad_spec_is_bad_input_with_its_message() {
    let files = corpus();
    assert!(
        files.len() >= MIN_FILES,
        "the corpus has {} files, at least {MIN_FILES} expected",
        files.len()
    );
    let mut failures = Vec::new();
    for path in &files {
        // Lossy: one file is deliberately not UTF-8 (its header lines are).
        let bytes = std::fs::read(path).expect("the corpus file is readable");
        let text = String::from_utf8_lossy(&bytes);
        let want = expectation(path, &text);
        let out = common::hb(&["solve", &path.display().to_string()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut problems = Vec::new();
        if out.status.code() == Some(101) || stderr.contains("panicked") {
            problems.push("it panicked".to_string());
        }
        if out.status.code() != Some(2) {
            problems.push(format!("exit code {:?}, expected 2", out.status.code()));
        }
        if !stderr.contains(&want.message) {
            problems.push(format!("the message lacks {:?}", want.message));
        }
        if let Some(line) = want.line {
            let location = match want.column {
                Some(c) => format!("{name}:{line}:{c}:"),
                None => format!("{name}:{line}:"),
            };
            if !stderr.contains(&location) {
                problems.push(format!("the message lacks the location {location}"));
            }
        }
        if !out.stdout.is_empty() {
            problems.push("something was printed on stdout".to_string());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{name}: {}\n  stderr: {stderr}",
                problems.join("; ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} corpus files failed:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn the_corpus_covers_every_section() {
    let names: Vec<String> = corpus()
        .iter()
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    for prefix in [
        "toml-",
        "system-",
        "states-",
        "parameters-",
        "frequency-",
        "harmonics-",
        "harmonics-samples-",
        "harmonics-select-",
        "solve-",
        "solve-guess-",
        "continuation-",
        "target-",
        "simulate-",
        "expr-",
        "nonfinite-",
    ] {
        assert!(
            names.iter().any(|n| n.starts_with(prefix)),
            "no corpus file for `{prefix}*`"
        );
    }
}
