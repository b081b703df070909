//! End-to-end tests of `hb continue --switch K`: the doubled-period branch at the period
//! doubling of the two-well Duffing example, whose own period doubling (the next of the
//! cascade) is checked against shooting computed here: over two forcing periods, the
//! period-2 orbit's multiplier crosses -1 there. (tests/switch.rs checks the doubled
//! branch's orbits themselves against shooting.)

mod common;

use common::{assert_bad_input, example, f, hb, ok_json, tmp};
use hb_core::time::shooting::{shoot_forced, ShootingOptions};
use hb_core::{simulate, SimulationOptions};
use hb_systems::Duffing;

/// The builtin Duffing's parameters (zeta, gamma, F, Omega, alpha) of the example at `f`.
fn params(f: f64) -> Vec<f64> {
    vec![0.15, 1.0, f, 1.2, -1.0]
}

/// The smallest real part among the multipliers over two forcing periods of the period-2
/// orbit at `f`: seeded by 400 forcing periods of integration from the right well, then
/// shooting over two periods.
fn period_two_multiplier(f: f64) -> f64 {
    let t = 2.0 * std::f64::consts::PI / 1.2;
    let p = params(f);
    let traj = simulate(
        &Duffing,
        &p,
        &[1.0, 0.0],
        &[],
        0.0,
        400.0 * t,
        t,
        &SimulationOptions::default(),
    )
    .unwrap();
    let seed = traj.values.last().unwrap()[..2].to_vec();
    let r = shoot_forced(&Duffing, &p, &seed, 2.0 * t, &ShootingOptions::default()).unwrap();
    r.monodromy
        .multipliers
        .iter()
        .map(|m| m.re)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn switch_follows_the_doubled_period_branch_to_its_own_period_doubling() {
    let spec = example("two-well-duffing.toml");
    let first = ok_json(&["continue", &spec, "--json"]);
    let pd1 = first["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kind"] == "period_doubling")
        .map(|e| f(&e["parameter"]))
        .expect("the spec's branch period-doubles");

    let j = ok_json(&["continue", &spec, "--switch", "1", "--json"]);
    let points = j["points"].as_array().unwrap();
    assert!(points.len() > 5);
    // Half the forcing frequency, twice the harmonics, starting next to the event and going
    // up in F (where the doubled branch exists).
    assert!(points
        .iter()
        .all(|p| (f(&p["frequency"]) - 0.6).abs() < 1e-12));
    assert_eq!(j["harmonics"], 30);
    let from = f(&points[0]["parameter"]);
    assert!(
        from > pd1 && from - pd1 < 0.05,
        "starts at {from}, event at {pd1}"
    );

    let pd2 = j["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kind"] == "period_doubling")
        .map(|e| f(&e["parameter"]))
        .expect("the doubled branch period-doubles again");
    let below = period_two_multiplier(pd2 - 2e-3);
    let above = period_two_multiplier(pd2 + 2e-3);
    assert!(
        below > -1.0 && above < -1.0,
        "at F = {pd2} -+ 2e-3 shooting's multipliers are {below} and {above}"
    );
}

#[test]
fn switch_refuses_a_missing_event_and_resume() {
    let spec = example("two-well-duffing.toml");
    let o = hb(&["continue", &spec, "--switch", "5"]);
    assert_bad_input(
        &o,
        "--switch 5: the branch has 1 event (1 period_doubling at",
    );
    let out = tmp("switch.csv").display().to_string();
    let o = hb(&[
        "continue", &spec, "--switch", "1", "--resume", "--out", &out,
    ]);
    assert_bad_input(&o, "--switch cannot be combined with --resume");
    // A fold cannot be switched at.
    let o = hb(&["continue", &example("duffing-frc.toml"), "--switch", "1"]);
    assert_bad_input(&o, "not at a fold");
}

#[test]
fn switch_at_a_branch_point_follows_the_asymmetric_branch() {
    // The two-mass example's branch points are symmetry-breaking pitchforks (shown by
    // shooting in tests/continuation.rs): its own branch is symmetric, x(t + T/2) = -x(t), so
    // min = -max for every dof; the branch switched to at the first one is not.
    let spec = example("two-dof-cubic.toml");
    let asymmetry = |p: &serde_json::Value| {
        let q = &p["states"]["q1"];
        (f(&q["max"]) + f(&q["min"])).abs()
    };
    let own = ok_json(&["continue", &spec, "--json"]);
    assert!(own["points"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| asymmetry(p) < 1e-9));
    let bp = own["events"]
        .as_array()
        .unwrap()
        .iter()
        .position(|e| e["kind"] == "branch_point")
        .expect("a branch point");
    let k = (bp + 1).to_string();
    let j = ok_json(&["continue", &spec, "--switch", &k, "--json"]);
    let points = j["points"].as_array().unwrap();
    let start = f(&points[0]["parameter"]);
    let at = f(&own["events"][bp]["parameter"]);
    assert!(
        (start - at).abs() < 0.01,
        "starts at {start}, event at {at}"
    );
    // Off the symmetric branch from its first points on.
    assert!(
        points.iter().take(5).all(|p| asymmetry(p) > 1e-3),
        "{:?}",
        points.iter().take(5).map(asymmetry).collect::<Vec<_>>()
    );
}
