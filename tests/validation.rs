//! The paper's sections 3-4 end to end: simulate the sleigh from rest, measure the last
//! period, and compare with HB at the paper's ansatz and at a converged H.

use hb::systems::sleigh::paper;
use hb::systems::{Duffing, Sleigh};
use hb::time::validation::{compare, period_outputs, run_simulation, SimulationSetup};
use hb::{Dynamics, HbProblem};

fn defaults(s: &dyn Dynamics) -> Vec<f64> {
    s.info().parameters().iter().map(|p| p.default).collect()
}

#[test]
fn the_papers_error_at_its_ansatz_and_at_a_converged_h() {
    let run = run_simulation(&Sleigh, &defaults(&Sleigh), &SimulationSetup::default()).unwrap();
    let at2 = HbProblem::new(&Sleigh, 2).unwrap().solve(None).unwrap();
    let v2 = compare(&Sleigh, &at2.orbit, &at2.outputs, &run);
    // The paper: e = 8.6e-3 (eq. 14).
    assert!(
        (v2.error - paper::ERROR_A2).abs() < 5e-4,
        "e = {}",
        v2.error
    );
    let at12 = HbProblem::new(&Sleigh, 12).unwrap().solve(None).unwrap();
    let v12 = compare(&Sleigh, &at12.orbit, &at12.outputs, &run);
    assert!(v12.error < 1e-7, "e = {}", v12.error);
    let (name, _, _, ev) = &v12.outputs[0];
    assert_eq!(name, "v_net");
    assert!(*ev < 1e-7, "e_v = {ev}");
    assert!(v12.max_pointwise < 1e-7, "{}", v12.max_pointwise);
}

#[test]
fn the_simulated_sleigh_settles_on_the_hb_limit_cycle() {
    let p = defaults(&Sleigh);
    let run = run_simulation(&Sleigh, &p, &SimulationSetup::default()).unwrap();
    let hb = HbProblem::new(&Sleigh, 12).unwrap().solve(None).unwrap();
    let v_sim = run.outputs.iter().find(|o| o.0 == "v_net").unwrap().1;
    assert!((v_sim - hb.output("v_net").unwrap()).abs() < 1e-6);
    // The figure-8 closes: the state one period apart agrees.
    assert!(run.change() < 1e-9, "change {}", run.change());
    // The heading settles: its mean over successive periods stops moving.
    let history = period_outputs(&Sleigh, &p, &run.trajectory, 128);
    let k = history.len();
    let (h1, h0) = (history[k - 1].1[1], history[k - 2].1[1]);
    assert!((h1 - h0).abs() < 1e-9, "heading {h0} then {h1}");
    // And v_net measured over late periods converges to the HB value (the paper's Fig. 5).
    let early = (history[2].1[0] - hb.output("v_net").unwrap()).abs();
    let late = (history[k - 1].1[0] - hb.output("v_net").unwrap()).abs();
    assert!(
        late < 1e-6 && early > 1e2 * late,
        "early {early:e}, late {late:e}"
    );
}

#[test]
fn until_steady_stops_early() {
    let setup = SimulationSetup {
        until_steady: Some(1e-10),
        ..SimulationSetup::default()
    };
    let run = run_simulation(&Sleigh, &defaults(&Sleigh), &setup).unwrap();
    assert_eq!(run.steady, Some(true));
    assert!(
        run.change() < 1e-10 && run.periods < 400,
        "{} periods",
        run.periods
    );
}

#[test]
fn the_same_validation_works_on_duffing() {
    let run = run_simulation(&Duffing, &defaults(&Duffing), &SimulationSetup::default()).unwrap();
    let sol = HbProblem::new(&Duffing, 15).unwrap().solve(None).unwrap();
    let v = compare(&Duffing, &sol.orbit, &sol.outputs, &run);
    assert!(v.error < 1e-7 && v.max_pointwise < 1e-6, "{v:?}");
}
