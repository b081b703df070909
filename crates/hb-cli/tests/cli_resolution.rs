//! End-to-end tests of resolution and trust: `--harmonics auto` / `max = "auto"`, the spectral
//! tail and the `warnings` of every result, the fall-back start of a forced solve, and
//! `[continuation] stability = false`. References are computed here by shooting.

mod common;

use common::{assert_bad_input, example, f, hb, json, ok_json, spec_path, stderr};
use hb_core::time::shooting::{shoot_autonomous, shoot_forced, ShootingOptions};
use hb_core::HbProblem;
use hb_systems::equations::EquationSystem;
use serde_json::Value;

const BRUSSELATOR: &str = r#"
[system]
states = ["x", "y"]
equations = { x = "a - (b + 1)*x + x^2*y", y = "b*x - x^2*y" }

[parameters]
a = 1.0
b = 3.0

[frequency]
autonomous = true
guess = 0.9

[harmonics]
max = 20
"#;

fn warnings(j: &Value) -> Vec<String> {
    j["warnings"]
        .as_array()
        .unwrap_or_else(|| panic!("`warnings` is an array: {j}"))
        .iter()
        .map(|w| w.as_str().unwrap_or_default().to_string())
        .collect()
}

/// The Brusselator's cycle (a = 1, b = 3) by shooting: its period.
fn brusselator_period() -> f64 {
    let system = EquationSystem::builder("brusselator")
        .state("x", "a - (b + 1)*x + x^2*y")
        .state("y", "b*x - x^2*y")
        .parameter("a", 1.0)
        .parameter("b", 3.0)
        .autonomous()
        .build()
        .unwrap();
    // Seeded by a rough HB orbit (H = 20, whose period is 5e-5 off); shooting converges on
    // its own equations.
    let rough = HbProblem::new(&system, 20).unwrap().solve(None).unwrap();
    let x0: Vec<f64> = (0..2).map(|i| rough.orbit.eval(i, 0.0, 0)).collect();
    let r = shoot_autonomous(
        &system,
        &[1.0, 3.0],
        &x0,
        rough.orbit.period(),
        0,
        &ShootingOptions::default(),
    )
    .unwrap();
    r.period
}

#[test]
fn auto_raises_h_until_the_brusselator_is_resolved() {
    let spec = spec_path("brusselator-auto.toml", BRUSSELATOR);
    let j = ok_json(&["solve", &spec, "--harmonics", "auto", "--json"]);
    let h = j["harmonics"].as_u64().unwrap();
    assert!(h > 60, "auto stopped at H = {h}");
    assert!(f(&j["tail"]) <= 1e-8, "tail {}", j["tail"]);
    assert!(warnings(&j).is_empty(), "{:?}", warnings(&j));
    let t_ref = brusselator_period();
    let t = f(&j["period"]);
    assert!((t - t_ref).abs() < 1e-9 * t_ref, "T {t}, shooting {t_ref}");

    // A fixed H = 60 converges but is under-resolved, and says so in `warnings` and on
    // stderr.
    let o = hb(&["solve", &spec, "--harmonics", "60", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    assert!(f(&j["tail"]) > 1e-8);
    let w = warnings(&j);
    assert!(w.iter().any(|w| w.contains("under-resolved")), "{w:?}");
    assert!(stderr(&o).contains("warning: the orbit may be under-resolved"));
}

#[test]
fn the_spec_can_ask_for_auto_with_its_own_tolerance() {
    let text = BRUSSELATOR.replace("max = 20", "max = \"auto\"\ntolerance = 1e-5");
    let spec = spec_path("brusselator-auto-spec.toml", &text);
    let j = ok_json(&["solve", &spec, "--json"]);
    let h = j["harmonics"].as_u64().unwrap();
    assert!(f(&j["tail"]) <= 1e-5, "tail {} at H = {h}", j["tail"]);
    // A looser tolerance needs no more harmonics than the default 1e-8 does.
    let tight = spec_path("brusselator-auto-tight.toml", &text.replace("1e-5", "1e-8"));
    let jt = ok_json(&["solve", &tight, "--json"]);
    assert!(
        h <= jt["harmonics"].as_u64().unwrap(),
        "H = {h}, tight {}",
        jt["harmonics"]
    );
    let t_ref = brusselator_period();
    assert!((f(&j["period"]) - t_ref).abs() < 1e-5 * t_ref);
}

#[test]
fn bad_harmonic_counts_and_tolerances_are_refused_at_the_value() {
    let spec = spec_path(
        "bad-auto.toml",
        &BRUSSELATOR.replace("max = 20", "max = \"many\""),
    );
    let o = hb(&["solve", &spec]);
    assert_bad_input(&o, "bad-auto.toml:");
    assert!(stderr(&o).contains("or \"auto\""), "{}", stderr(&o));
    let spec = spec_path(
        "bad-tolerance.toml",
        &BRUSSELATOR.replace("max = 20", "max = 20\ntolerance = -1"),
    );
    let o = hb(&["solve", &spec]);
    assert_bad_input(&o, "bad-tolerance.toml:");
    assert!(stderr(&o).contains("tolerance"), "{}", stderr(&o));
    let o = hb(&["solve", &example("duffing.toml"), "--harmonics", "lots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("\"auto\""), "{}", stderr(&o));
}

const PENDULUM: &str = r#"
[system]
states = ["x", "v"]
equations = { x = "v", v = "-0.1*v - sin(x) + 0.3*cos(Omega*t)" }

[parameters]
Omega = 0.8

[frequency]
parameter = "Omega"

[harmonics]
max = 24
"#;

#[test]
fn a_forced_pendulum_falls_back_to_a_steady_state_and_says_so() {
    let spec = spec_path("pendulum.toml", PENDULUM);
    let o = hb(&["solve", &spec, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["converged"], true);
    let w = warnings(&j);
    assert!(
        w.iter().any(|w| w.contains("Newton failed from the given start")
            && w.contains("steady state")),
        "{w:?}"
    );
    assert!(
        stderr(&o).contains("warning: Newton failed"),
        "{}",
        stderr(&o)
    );
    // The orbit: x(0) = mean + sum cos_k, v(0) likewise, against shooting from there.
    let at_zero = |s: &str| {
        let st = &j["states"][s];
        f(&st["mean"])
            + st["harmonics"]
                .as_array()
                .unwrap()
                .iter()
                .map(|h| f(&h["cos"]))
                .sum::<f64>()
    };
    let x0 = [at_zero("x"), at_zero("v")];
    let system = EquationSystem::builder("pendulum")
        .state("x", "v")
        .state("v", "-0.1*v - sin(x) + 0.3*cos(Omega*t)")
        .parameter("Omega", 0.8)
        .forced_by("Omega")
        .build()
        .unwrap();
    let period = 2.0 * std::f64::consts::PI / 0.8;
    let shot = shoot_forced(&system, &[0.8], &x0, period, &ShootingOptions::default()).unwrap();
    for i in 0..2 {
        assert!((x0[i] - shot.x0[i]).abs() < 1e-9, "{x0:?} vs {:?}", shot.x0);
    }
}

/// The folds of the Duffing defaults as hb itself located them (a regression value; the
/// independent check is `duffing_response_curve_passes_both_folds` in tests/continuation.rs,
/// by shooting).
const FOLDS: [f64; 2] = [1.2164431283, 1.4035981976];

#[test]
fn a_branch_without_stability_still_finds_its_folds() {
    let text = std::fs::read_to_string(example("duffing-frc.toml"))
        .unwrap()
        .replace("to = 2.5", "to = 2.5\nstability = false");
    let spec = spec_path("frc-no-stability.toml", &text);
    let j = ok_json(&["continue", &spec, "--json"]);
    let points = j["points"].as_array().unwrap();
    assert!(points.len() > 20);
    assert!(points
        .iter()
        .all(|p| p["stable"].is_null() && p["stability"].is_null()));
    let events = j["events"].as_array().unwrap();
    let mut folds: Vec<f64> = events
        .iter()
        .map(|e| {
            assert_eq!(e["kind"], "fold", "{e}");
            f(&e["parameter"])
        })
        .collect();
    folds.sort_by(f64::total_cmp);
    assert_eq!(folds.len(), 2, "{events:?}");
    for (got, want) in folds.iter().zip(FOLDS) {
        assert!((got - want).abs() < 1e-6, "fold {got}, expected {want}");
    }
    // Every point carries its tail; the branch its largest and its warnings.
    assert!(points.iter().all(|p| f(&p["tail"]) >= 0.0));
    assert!(f(&j["tail"]) > 0.0);
    assert!(j["warnings"].is_array());
}

#[test]
fn a_branch_with_auto_chooses_h_at_its_first_point() {
    let j = ok_json(&[
        "continue",
        &example("duffing-frc.toml"),
        "--harmonics",
        "auto",
        "--json",
    ]);
    let h = j["harmonics"].as_u64().unwrap();
    assert!(h > 7, "H = {h}");
    let first = &j["points"][0];
    assert!(f(&first["tail"]) <= 1e-8, "{first}");
    // The folds move by less than the H = 7 truncation error.
    let events = j["events"].as_array().unwrap();
    assert_eq!(events.len(), 2, "{events:?}");
    let mut folds: Vec<f64> = events.iter().map(|e| f(&e["parameter"])).collect();
    folds.sort_by(f64::total_cmp);
    for (got, want) in folds.iter().zip(FOLDS) {
        assert!((got - want).abs() < 1e-3, "fold {got}, H = 7 had {want}");
    }
}
