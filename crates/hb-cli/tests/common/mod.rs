//! Helpers shared by the integration tests: running the `hb` binary, reading its output,
//! locating the examples and writing scratch specs.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `hb args`.
pub fn hb(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hb"))
        .args(args)
        .output()
        .expect("the hb binary runs")
}

/// Runs `hb args` in the workspace root.
pub fn hb_at_root(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hb"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("the hb binary runs")
}

/// The path of `examples/NAME`.
pub fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
        .display()
        .to_string()
}

/// `NAME` under Cargo's per-test temporary directory.
pub fn tmp(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// Writes `text` to a fresh spec file under Cargo's per-test temporary directory.
pub fn spec_file(name: &str, text: &str) -> PathBuf {
    let path = tmp(name);
    std::fs::write(&path, text).expect("the temporary spec is written");
    path
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The JSON on stdout.
pub fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("stdout is JSON: {e}: {}", stdout(o)))
}

/// Runs `hb args`, expects exit 0 and JSON on stdout.
pub fn ok_json(args: &[&str]) -> Value {
    let o = hb(args);
    assert_eq!(o.status.code(), Some(0), "hb {args:?}: {}", stderr(&o));
    json(&o)
}

/// A number, or NaN.
pub fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// A number; anything else panics.
pub fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// Exit 2 (bad input) with `needle` in the message.
pub fn assert_bad_input(o: &Output, needle: &str) {
    let msg = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains(needle), "`{needle}` not in: {msg}");
}

/// As [`spec_file`], the path as a string.
pub fn spec_path(name: &str, text: &str) -> String {
    spec_file(name, text).display().to_string()
}
