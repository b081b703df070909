//! User-defined systems through the `hb` binary: a user-written Duffing matches the builtin,
//! a user-written Van der Pol (autonomous) finds the literature period.

mod common;

use serde_json::Value;

use common::{example, hb, ok_json as solve_json, tmp};

/// Every coefficient of a solve result, labelled: `x mean`, `x cos1`, `v sin3`, ...
fn coefficients(j: &Value) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    let Some(states) = j["states"].as_object() else {
        return out;
    };
    for (name, s) in states {
        out.push((
            format!("{name} mean"),
            s["mean"].as_f64().unwrap_or(f64::NAN),
        ));
        for h in s["harmonics"].as_array().into_iter().flatten() {
            let k = h["k"].as_u64().unwrap_or(0);
            for kind in ["cos", "sin"] {
                out.push((
                    format!("{name} {kind}{k}"),
                    h[kind].as_f64().unwrap_or(f64::NAN),
                ));
            }
        }
    }
    out
}

fn assert_same_solution(user: &Value, builtin: &Value, tol: f64) {
    assert_eq!(user["converged"], Value::Bool(true));
    assert_eq!(builtin["converged"], Value::Bool(true));
    assert_eq!(user["harmonics"], builtin["harmonics"]);
    assert_eq!(user["samples"], builtin["samples"]);
    let a = coefficients(user);
    let b = coefficients(builtin);
    assert_eq!(
        a.iter().map(|c| &c.0).collect::<Vec<_>>(),
        b.iter().map(|c| &c.0).collect::<Vec<_>>()
    );
    assert!(a.len() > 20, "{a:?}");
    for ((name, u), (_, v)) in a.iter().zip(&b) {
        assert!((u - v).abs() <= tol, "{name}: user {u}, builtin {v}");
    }
    assert_eq!(
        user["stability"]["stable"], builtin["stability"]["stable"],
        "{} vs {}",
        user["stability"], builtin["stability"]
    );
}

#[test]
fn a_user_defined_duffing_matches_the_builtin() {
    let user = solve_json(&["solve", &example("duffing-user.toml"), "--json"]);
    let builtin = solve_json(&["solve", &example("duffing.toml"), "--json"]);
    assert_eq!(user["system"], "duffing-user");
    assert_same_solution(&user, &builtin, 1e-10);
}

#[test]
fn a_user_defined_duffing_matches_the_builtin_elsewhere_too() {
    // Overrides apply to user-defined parameters like to a builtin's.
    let args = [
        "--set",
        "F=0.3",
        "--set",
        "Omega=0.7",
        "--set",
        "gamma=0.3",
        "--harmonics",
        "9",
        "--json",
    ];
    let user_path = example("duffing-user.toml");
    let builtin_path = example("duffing.toml");
    let mut user_args = vec!["solve", user_path.as_str()];
    user_args.extend(args);
    let mut builtin_args = vec!["solve", builtin_path.as_str()];
    builtin_args.extend(args);
    let user = solve_json(&user_args);
    let builtin = solve_json(&builtin_args);
    assert_same_solution(&user, &builtin, 1e-10);
}

#[test]
fn a_user_defined_van_der_pol_finds_the_literature_period() {
    let j = solve_json(&[
        "solve",
        &example("van-der-pol-user.toml"),
        "--harmonics",
        "25",
        "--json",
    ]);
    assert_eq!(j["converged"], Value::Bool(true));
    let period = j["period"].as_f64().unwrap_or(f64::NAN);
    let reference = 6.663_286_859_3;
    assert!(
        ((period - reference) / reference).abs() < 1e-6,
        "period {period}, literature {reference}"
    );
    // The builtin agrees.
    let b = solve_json(&[
        "solve",
        &example("van-der-pol.toml"),
        "--harmonics",
        "25",
        "--json",
    ]);
    let pb = b["period"].as_f64().unwrap_or(f64::NAN);
    assert!((period - pb).abs() < 1e-8, "user {period}, builtin {pb}");
    // An autonomous orbit has the trivial multiplier 1.
    assert!(
        j["stability"].get("trivial_index").is_some(),
        "{}",
        j["stability"]
    );
}

#[test]
fn a_user_defined_van_der_pol_without_a_frequency_guess_solves() {
    // `[frequency] autonomous = true` alone: the start comes from a time integration.
    let path = tmp("vdp_no_guess.toml");
    std::fs::write(
        &path,
        "[system]\nstates = [\"x\", \"v\"]\nequations = { x = \"v\", v = \"mu*(1 - x^2)*v - x\" }\n\
         [parameters]\nmu = 1.0\n[frequency]\nautonomous = true\n[harmonics]\nmax = 25\n",
    )
    .expect("the spec is written");
    let j = solve_json(&["solve", &path.display().to_string(), "--json"]);
    let period = j["period"].as_f64().unwrap_or(f64::NAN);
    assert!((period - 6.663_286_859_3).abs() < 1e-5, "{period}");
}

#[test]
fn set_on_an_undeclared_user_parameter_is_bad_input() {
    let o = hb(&["solve", &example("duffing-user.toml"), "--set", "beta=1"]);
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("no parameter `beta`"), "{msg}");
    assert!(msg.contains("duffing-user.toml:"), "{msg}");
}

#[test]
fn a_user_defined_duffing_continues() {
    let o = hb(&[
        "continue",
        &example("duffing-user.toml"),
        "--harmonics",
        "5",
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert!(j["points"].as_array().is_some_and(|p| p.len() > 10));
}
