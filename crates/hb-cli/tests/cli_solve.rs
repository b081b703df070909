//! End-to-end tests of the `hb` binary: `hb solve` against the paper's published numbers,
//! bad input (exit 2 with `file:line:column`), and `hb systems --json`.

mod common;

use std::process::Output;

use serde_json::Value;

use common::{example, hb, spec_file, stderr, tmp};

/// `NAME:LINE:COLUMN` appears in `msg`.
fn has_location(msg: &str, file: &str) -> bool {
    msg.split(file).skip(1).any(|rest| {
        let mut parts = rest.splitn(3, ':');
        parts.next() == Some("")
            && parts
                .next()
                .is_some_and(|l| !l.is_empty() && l.chars().all(|c| c.is_ascii_digit()))
            && parts
                .next()
                .is_some_and(|c| c.chars().next().is_some_and(|d| d.is_ascii_digit()))
    })
}

#[test]
fn sleigh_one_harmonic_balance_matches_the_paper() {
    let o = hb(&[
        "solve",
        &example("sleigh.toml"),
        "--harmonics",
        "2",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(j["converged"], Value::Bool(true));
    assert_eq!(j["harmonics"], 2);
    assert!(
        j["iterations"].as_u64().is_some_and(|n| n <= 6),
        "{}",
        j["iterations"]
    );

    let u = &j["states"]["u"];
    let w = &j["states"]["w"];
    let harmonic = |s: &Value, k: u64, kind: &str| -> f64 {
        s["harmonics"]
            .as_array()
            .and_then(|hs| hs.iter().find(|h| h["k"] == k))
            .and_then(|h| h[kind].as_f64())
            .unwrap_or(f64::NAN)
    };
    // Fedonyuk, Tallapragada and Wang, section 4 (A = 2, Omega = 1):
    // (u_c, A_u, B_u, A_w, B_w) = (0.6341, 0.1103, 0.1071, 0.2069, -0.7689), printed to 4 decimals.
    let got = [
        u["mean"].as_f64().unwrap_or(f64::NAN),
        harmonic(u, 2, "sin"),
        harmonic(u, 2, "cos"),
        harmonic(w, 1, "sin"),
        harmonic(w, 1, "cos"),
    ];
    let paper = [0.6341, 0.1103, 0.1071, 0.2069, -0.7689];
    for (g, p) in got.iter().zip(paper) {
        assert!((g - p).abs() <= 5e-5, "got {g}, paper {p}");
    }
    // u is even (mean, k = 2 only), w is odd (k = 1 only): the paper's ansatz.
    assert_eq!(u["harmonics"].as_array().map(Vec::len), Some(1));
    assert_eq!(w["harmonics"].as_array().map(Vec::len), Some(1));
    // Not a number of the paper (it gives no net velocity at A = 2): the periodic orbit
    // found by shooting has v_net = 0.54054 (computed in cli_simulate.rs,
    // `v_net_by_shooting`), and the paper's two-harmonic ansatz lands within 3e-4 of it.
    let v_net = j["outputs"]["v_net"].as_f64().unwrap_or(f64::NAN);
    assert!((v_net - 0.54054).abs() < 5e-4, "v_net = {v_net}");
    // The amplitude is sqrt(cos^2 + sin^2) and the period 2 pi / Omega.
    assert!((harmonic(w, 1, "amplitude") - 0.2069f64.hypot(0.7689)).abs() < 1e-4);
    assert!((j["period"].as_f64().unwrap_or(0.0) - std::f64::consts::TAU).abs() < 1e-12);
}

#[test]
fn the_table_and_csv_carry_the_same_numbers() {
    let csv = tmp("sleigh.csv");
    let o = hb(&[
        "solve",
        &example("sleigh.toml"),
        "--harmonics",
        "2",
        "--out",
        &csv.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("converged"), "{table}");
    assert!(table.contains("0.6340"), "{table}");
    let text = std::fs::read_to_string(&csv).expect("the CSV is written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("name,k,kind,value"));
    let row = text
        .lines()
        .find(|l| l.starts_with("w,1,cos,"))
        .and_then(|l| l.rsplit(',').next())
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or(f64::NAN);
    assert!((row + 0.7689).abs() <= 5e-5, "{row}");
    assert!(text.lines().any(|l| l.starts_with("v_net,,output,")));
}

#[test]
fn duffing_example_solves() {
    let o = hb(&["solve", &example("duffing.toml"), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(j["system"], "duffing");
    assert_eq!(j["harmonics"], 7);
    // At Omega = 1 the single response is stable: two multipliers, both inside the circle.
    let st = &j["stability"];
    assert_eq!(st["stable"], Value::Bool(true), "{st}");
    let mus = st["floquet_multipliers"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert_eq!(mus.len(), 2, "{st}");
    for mu in &mus {
        let re = mu[0].as_f64().unwrap_or(f64::NAN);
        let im = mu[1].as_f64().unwrap_or(f64::NAN);
        assert!(re.hypot(im) < 1.0, "{mu}");
    }
    assert!(
        st.get("trivial_index").is_none(),
        "a forced orbit has no trivial multiplier"
    );
    // The state v is the derivative of x: v's k = 1 coefficients are omega (sin_x, -cos_x).
    let h1 = |s: &str, kind: &str| {
        j["states"][s]["harmonics"][0][kind]
            .as_f64()
            .unwrap_or(f64::NAN)
    };
    assert!((h1("v", "cos") - h1("x", "sin")).abs() < 1e-9);
    assert!((h1("v", "sin") + h1("x", "cos")).abs() < 1e-9);
}

fn assert_bad_input(o: &Output, file: &str, needle: &str) {
    let msg = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(has_location(&msg, file), "no {file}:line:column in: {msg}");
    assert!(msg.contains(needle), "`{needle}` not in: {msg}");
}

#[test]
fn an_unknown_key_is_bad_input_at_its_position() {
    let p = spec_file(
        "unknown_key.toml",
        "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nmax = 2\nmaximum = 3\n",
    );
    let o = hb(&["solve", &p.display().to_string()]);
    assert_bad_input(&o, "unknown_key.toml", "unknown_key.toml:5:1");
    assert!(stderr(&o).contains("maximum"));
}

#[test]
fn a_wrong_type_is_bad_input_at_its_position() {
    let p = spec_file(
        "wrong_type.toml",
        "[system]\nbuiltin = \"sleigh\"\n[parameters]\nA = \"two\"\n[harmonics]\nmax = 2\n",
    );
    let o = hb(&["solve", &p.display().to_string()]);
    assert_bad_input(&o, "wrong_type.toml", "wrong_type.toml:4:5");
}

#[test]
fn an_unknown_parameter_in_set_is_bad_input() {
    let o = hb(&["solve", &example("sleigh.toml"), "--set", "Omgea=1.5"]);
    assert_bad_input(&o, "sleigh.toml", "Omgea");
}

#[test]
fn zero_harmonics_is_bad_input() {
    let p = spec_file(
        "zero_h.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 0\n",
    );
    let o = hb(&["solve", &p.display().to_string()]);
    assert_bad_input(&o, "zero_h.toml", "zero_h.toml:4:7");
    let o = hb(&["solve", &example("duffing.toml"), "--harmonics", "0"]);
    assert_bad_input(&o, "duffing.toml", "--harmonics 0");
}

#[test]
fn non_convergence_prints_the_iterate_and_exits_1() {
    let p = spec_file(
        "one_iteration.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 5\n[solve]\nmax_iterations = 1\n",
    );
    let o = hb(&["solve", &p.display().to_string(), "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(j["converged"], Value::Bool(false));
    assert!(stderr(&o).contains("did not converge"));
}

#[test]
fn pending_commands_check_the_spec_then_exit_2() {
    let p = spec_file(
        "bad_continuation.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 3\n[continuation]\nparameter = \"W\"\nfrom = 0.5\nto = 1.0\n",
    );
    let o = hb(&["continue", &p.display().to_string()]);
    assert_bad_input(&o, "bad_continuation.toml", "bad_continuation.toml:6:13");
}

#[test]
fn systems_json_lists_the_builtins() {
    let o = hb(&["systems", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let systems = j["systems"].as_array().cloned().unwrap_or_default();
    let sleigh = systems
        .iter()
        .find(|s| s["name"] == "sleigh")
        .expect("the sleigh is listed");
    assert_eq!(sleigh["frequency"]["parameter"], "Omega");
    assert!(sleigh["parameters"]
        .as_array()
        .is_some_and(|ps| ps.iter().any(|p| p["name"] == "A" && p["default"] == 2.0)));
    assert!(systems.iter().any(|s| s["name"] == "duffing"));
}
