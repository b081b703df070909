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

/// The sleigh's net velocity at torque amplitude `a` and frequency `omega` (its other
/// parameters at their defaults), computed independently of the HB solver and of the long
/// transient of `hb simulate`: the periodic orbit of (u, w) by shooting (Newton on
/// phi_T(x0) - x0 with hb-core's time module, DOP853, from the end of a 40-period transient),
/// then v_net (eq. 10) measured over one period started on that orbit.
pub fn sleigh_v_net_by_shooting(a: f64, omega: f64) -> f64 {
    use hb_core::time::shooting::{shoot_forced, ShootingOptions};
    use hb_core::time::validation::{run_simulation, SimulationSetup};
    use hb_core::Dynamics;
    let sleigh = hb_systems::Sleigh;
    let info = sleigh.info();
    let p: Vec<f64> = info
        .parameters()
        .iter()
        .map(|q| match q.name.as_str() {
            "A" => a,
            "Omega" => omega,
            _ => q.default,
        })
        .collect();
    let period = 2.0 * std::f64::consts::PI / omega;
    let transient = SimulationSetup {
        periods: 40,
        ..SimulationSetup::default()
    };
    let guess = run_simulation(&sleigh, &p, &transient)
        .expect("a transient")
        .final_state;
    let orbit = shoot_forced(
        &sleigh,
        &p,
        &guess[..2],
        period,
        &ShootingOptions::default(),
    )
    .expect("shooting converges");
    let one = SimulationSetup {
        periods: 1,
        initial: Some(orbit.x0.clone()),
        ..SimulationSetup::default()
    };
    let run = run_simulation(&sleigh, &p, &one).expect("one period");
    run.outputs
        .iter()
        .find(|(n, _)| n == "v_net")
        .map_or(f64::NAN, |(_, v)| *v)
}
