//! `hb` on structures (`[system] dofs`, `[matrices]`, `[[nonlinear]]`, `[forcing]`): every
//! command against the same model written as first-order equations or simulated in time, and
//! bad input with positions in the spec or in the `.mtx` file.

mod common;

use serde_json::Value;

use common::{example, f, hb, ok_json, spec_file, stderr};

/// The model of `examples/two-dof-cubic.toml` as first-order equations (D = 0.02 K).
const FIRST_ORDER: &str = r#"
[system]
states = ["q1", "q2", "v1", "v2"]
equations = { q1 = "v1", q2 = "v2", v1 = "-(2*q1 - q2) - 0.02*(2*v1 - v2) - 0.5*q1^3 - kc*(q1 - q2)^3 + F*cos(Omega*t)", v2 = "-(2*q2 - q1) - 0.02*(2*v2 - v1) + kc*(q1 - q2)^3" }
[parameters]
F = 0.3
Omega = 1.2
kc = 0.2
[frequency]
parameter = "Omega"
[harmonics]
max = 7
[continuation]
parameter = "Omega"
from = 0.8
to = 2.2
"#;

fn harmonic(j: &Value, state: &str, k: u64) -> (f64, f64) {
    let h = j["states"][state]["harmonics"]
        .as_array()
        .and_then(|hs| hs.iter().find(|h| h["k"] == k))
        .expect("harmonic present");
    (h["cos"].as_f64().unwrap(), h["sin"].as_f64().unwrap())
}

#[test]
fn solve_agrees_with_the_first_order_equations() {
    let first = spec_file("mech_first_order.toml", FIRST_ORDER);
    let a = ok_json(&["solve", &example("two-dof-cubic.toml"), "--json"]);
    let b = ok_json(&["solve", first.to_str().unwrap(), "--json"]);
    for s in ["q1", "q2"] {
        for k in 1..=7 {
            let (x, y) = (harmonic(&a, s, k), harmonic(&b, s, k));
            assert!(
                (x.0 - y.0).abs() < 1e-9 && (x.1 - y.1).abs() < 1e-9,
                "{s} {k}"
            );
        }
    }
    assert_eq!(a["stability"]["stable"], b["stability"]["stable"]);
}

#[test]
fn continue_finds_the_folds_of_the_first_order_equations() {
    let first = spec_file("mech_first_order_branch.toml", FIRST_ORDER);
    let a = ok_json(&["continue", &example("two-dof-cubic.toml"), "--json"]);
    let b = ok_json(&["continue", first.to_str().unwrap(), "--json"]);
    let folds = |j: &Value| -> Vec<f64> {
        j["events"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["kind"] == "fold")
            .map(|e| e["parameter"].as_f64().unwrap())
            .collect()
    };
    let (fa, fb) = (folds(&a), folds(&b));
    assert!(fa.len() >= 2, "{fa:?}");
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert!((x - y).abs() < 1e-5, "{x} vs {y}");
    }
    assert!(a["points"][0]["stable"].is_boolean());
}

#[test]
fn validate_and_simulate_run_the_structure_in_time() {
    // The contact example: HB at H = 40 against DOP853 of the same model (the kink limits
    // the agreement to about 1e-5 here).
    let o = hb(&["validate", &example("contact.toml"), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let e = j["error"].as_f64().expect("error e");
    assert!(e < 1e-4, "error {e}");
    let s = ok_json(&["simulate", &example("two-dof-cubic.toml"), "--json"]);
    assert!(
        s.to_string().contains("v_q1"),
        "velocities are simulated states"
    );
}

#[test]
fn target_and_sweep_take_a_structure() {
    let text = std::fs::read_to_string(example("two-dof-cubic.toml")).unwrap();
    let spec = format!(
        "{text}\n[target]\nfree = \"F\"\noutput = \"amplitude(q1)\"\nvalue = 0.2\n\n[sweep]\nrows = {{ parameter = \"Omega\", from = 0.9, to = 1.1, count = 3 }}\noutputs = [\"amplitude(q1)\"]\n"
    );
    let path = spec_file("mech_target_sweep.toml", &spec);
    let t = ok_json(&["target", path.to_str().unwrap(), "--json"]);
    // The target's F, solved again, gives the asked amplitude (an independent solve).
    let f = t["parameters"]["F"].as_f64().expect("F");
    let s = ok_json(&[
        "solve",
        path.to_str().unwrap(),
        "--set",
        &format!("F={f}"),
        "--json",
    ]);
    let (c, sn) = harmonic(&s, "q1", 1);
    assert!((c.hypot(sn) - 0.2).abs() < 1e-8, "{}", c.hypot(sn));
    let o = hb(&["sweep", path.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

fn bad(name: &str, text: &str) -> String {
    let path = spec_file(name, text);
    let o = hb(&["solve", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    stderr(&o)
}

const HEAD: &str = "[system]\ndofs = [\"x\"]\n[parameters]\nOmega = 1.0\n[frequency]\nparameter = \"Omega\"\n[matrices]\n";

#[test]
fn bad_structures_exit_2_at_the_spec_or_mtx_line() {
    let e = bad("mech_bad_rows.toml", &format!("{HEAD}M = [[1, 0]]\n"));
    assert!(
        e.contains("mech_bad_rows.toml:8:5: matrix M: row 1 has 2 entries, expected 1"),
        "{e}"
    );
    let e = bad("mech_bad_pd.toml", &format!("{HEAD}M = [[-1]]\n"));
    assert!(
        e.contains(":8:5:") && e.contains("not positive definite"),
        "{e}"
    );
    let e = bad(
        "mech_bad_dof.toml",
        &format!(
            "{HEAD}M = [[1]]\n[[nonlinear]]\nkind = \"cubic_spring\"\ndofs = [\"y\"]\nk3 = 1\n"
        ),
    );
    assert!(
        e.contains(":9:1:") && e.contains("there is no dof `y`"),
        "{e}"
    );
    let e = bad(
        "mech_bad_gap.toml",
        &format!("{HEAD}M = [[1]]\n[[nonlinear]]\nkind = \"unilateral_spring\"\ndofs = [\"x\"]\ngap = -0.1\nstiffness = 1\n"),
    );
    assert!(e.contains("gap must be at least 0"), "{e}");
    let mtx = common::tmp("mech_bad.mtx");
    std::fs::write(
        &mtx,
        "%%MatrixMarket matrix coordinate real general\n1 1 1\n2 1 1.0\n",
    )
    .unwrap();
    let e = bad(
        "mech_bad_mtx.toml",
        &format!("{HEAD}M = [[1]]\nK = {{ file = \"mech_bad.mtx\" }}\n"),
    );
    assert!(
        e.contains("mech_bad.mtx:3:1: K: entry (2, 1) is outside 1 x 1"),
        "{e}"
    );
    let e = bad(
        "mech_missing_mtx.toml",
        &format!("{HEAD}M = {{ file = \"nowhere.mtx\" }}\n"),
    );
    assert!(
        e.contains(":8:5:") && e.contains("cannot read the Matrix Market file"),
        "{e}"
    );
}

#[test]
fn a_jenkins_damper_solves_simulates_and_validates() {
    let spec = example("jenkins-damper.toml");
    let j = ok_json(&["solve", &spec, "--json"]);
    assert_eq!(j["converged"], Value::Bool(true));
    // The slider is integrated as a state with its stick-slip switches located.
    let s = ok_json(&["simulate", &spec, "--json"]);
    let end = &s["final_state"];
    let (x, z) = (f(&end["x"]), f(&end["slider_0"]));
    // Never stressed past its limit: |k (x - z)| <= slip_force (2 and mu = 0.2).
    assert!(
        (2.0 * (x - z)).abs() <= 0.2 * (1.0 + 1e-12),
        "x {x}, slider {z}"
    );
    // Forced by a cosine, the odd system's steady orbit is half-wave symmetric
    // (x(t + T/2) = -x(t)): no mean, no even harmonics.
    let last = &s["last_period"]["x"];
    assert!(f(&last["mean"]).abs() < 1e-10, "{last}");
    assert!(f(&last["harmonics"][1]["amplitude"]) < 1e-10, "{last}");
    // It slips: the amplitude exceeds the stick limit mu / k = 0.1 far.
    assert!(f(&last["amplitude"]) > 1.0, "{last}");
    // HB at the example's H = 15 against it: the kink allows about 1e-4.
    let o = hb(&["validate", &spec, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let e = f(&v["error"]);
    assert!(e > 0.0 && e < 5e-4, "error {e}");
    assert!(f(&v["max_pointwise"]) < 5e-4, "{v}");
    let sim_amplitude = f(&v["states"]["x"]["simulated_amplitude"]);
    assert!((sim_amplitude - f(&last["amplitude"])).abs() < 1e-9);
}

#[test]
fn the_beam_solves_alike_condensed_or_not() {
    // examples/beam.toml (40 dofs, 440 unknowns, 11 kept) with `[solve] condense` forced
    // each way; the .mtx paths made absolute for the temporary copy.
    let text = std::fs::read_to_string(example("beam.toml"))
        .unwrap()
        .replace("\"beam-M.mtx\"", &format!("{:?}", example("beam-M.mtx")))
        .replace("\"beam-K.mtx\"", &format!("{:?}", example("beam-K.mtx")));
    let runs: Vec<Value> = ["true", "false"]
        .iter()
        .map(|c| {
            let spec = format!("{text}\n[solve]\ncondense = {c}\n");
            let path = spec_file(&format!("beam-condense-{c}.toml"), &spec);
            ok_json(&["solve", path.to_str().unwrap(), "--json"])
        })
        .collect();
    for dof in ["w20", "w10", "r5"] {
        for k in [1, 3, 5] {
            let (a, b) = (harmonic(&runs[0], dof, k), harmonic(&runs[1], dof, k));
            assert!(
                (a.0 - b.0).abs() < 1e-10 && (a.1 - b.1).abs() < 1e-10,
                "{dof} k = {k}: {a:?} vs {b:?}"
            );
        }
    }
    assert!(harmonic(&runs[0], "w20", 1).0.abs() > 1e-3);
}

#[test]
fn a_velocity_output_is_the_derivative_of_the_orbit() {
    // `max(v_q1)`: the largest velocity of q1 over the period. Target it, then differentiate
    // the returned orbit of q1 numerically on a fine grid: its largest value is the target.
    let spec = example("two-dof-cubic.toml");
    let j = ok_json(&[
        "target",
        &spec,
        "--free",
        "F",
        "--output",
        "max(v_q1)",
        "--value",
        "0.4",
        "--json",
    ]);
    assert!(
        (j["target"]["reached"].as_f64().unwrap() - 0.4).abs() < 1e-10,
        "{j}"
    );
    let w = j["frequency"].as_f64().unwrap();
    let mean = j["states"]["q1"]["mean"].as_f64().unwrap_or(0.0);
    let hs: Vec<(f64, f64, f64)> = j["states"]["q1"]["harmonics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| {
            (
                h["k"].as_f64().unwrap(),
                h["cos"].as_f64().unwrap(),
                h["sin"].as_f64().unwrap(),
            )
        })
        .collect();
    let q = |t: f64| {
        mean + hs
            .iter()
            .map(|(k, c, s)| c * (k * w * t).cos() + s * (k * w * t).sin())
            .sum::<f64>()
    };
    let (period, n, h) = (2.0 * std::f64::consts::PI / w, 20_000, 1e-6);
    let vmax = (0..n)
        .map(|i| {
            let t = period * i as f64 / n as f64;
            (q(t + h) - q(t - h)) / (2.0 * h)
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((vmax - 0.4).abs() < 1e-6, "sampled max velocity {vmax}");
    // On a system that is not a structure, v_x is no state.
    let o = hb(&[
        "target",
        &example("duffing.toml"),
        "--free",
        "F",
        "--output",
        "max(v_x)",
        "--value",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
