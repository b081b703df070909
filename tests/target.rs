//! The paper's feedforward control (section 5.2): the torque amplitude A that gives a wanted
//! net speed, checked against the paper and against simulation run here.

use hb::systems::sleigh::paper;
use hb::systems::Sleigh;
use hb::time::measure::last_period;
use hb::{simulate, HbProblem, Output, SimulationOptions};

const SAMPLES: usize = 128;

/// The typed arguments of [`HbProblem::solve_target`] from parameter and output names.
fn by_name(
    problem: &HbProblem,
    free: &[&str],
    goals: &[(&str, f64)],
) -> (Vec<usize>, Vec<(Output, f64)>) {
    let free = free
        .iter()
        .map(|f| problem.parameter_index(f).unwrap())
        .collect();
    let goals = goals
        .iter()
        .map(|&(g, v)| (hb_cli::output_name::parse(g, problem.system()).unwrap(), v))
        .collect();
    (free, goals)
}

/// v_net and the first harmonic of w of the settled simulation at parameters `p`.
fn simulated(p: &[f64], omega: f64) -> (f64, f64) {
    let period = 2.0 * std::f64::consts::PI / omega;
    let traj = simulate(
        &Sleigh,
        p,
        &[0.0, 0.0],
        &[0.0; 3],
        0.0,
        200.0 * period,
        period / SAMPLES as f64,
        &SimulationOptions::default(),
    )
    .unwrap();
    let n = traj.values.len();
    let (a, b) = (&traj.values[n - 1], &traj.values[n - 1 - SAMPLES]);
    let v = ((a[3] - b[3]).powi(2) + (a[4] - b[4]).powi(2)).sqrt() / period;
    let w = last_period(&traj, 1, SAMPLES, 3).unwrap();
    let (_, c, s) = w.harmonics[0];
    (v, c.hypot(s))
}

#[test]
fn the_paper_feedforward_is_reproduced() {
    // Start from A = -1 (the paper's sign; +1 gives the mirrored orbit with A = +1.1403).
    let problem = HbProblem::new(&Sleigh, 2)
        .unwrap()
        .with_parameter("A", -1.0)
        .unwrap();
    let (free, goals) = by_name(&problem, &["A"], &[("v_net", 0.2)]);
    let t = problem.solve_target(&free, &goals, None).unwrap();
    assert!(t.converged());
    assert!(
        t.solution.report.iterations <= 6,
        "{} iterations",
        t.solution.report.iterations
    );
    let a = t.free[0].1;
    let want = paper::TARGET_V02;
    assert!((a - want[5]).abs() < 5e-5, "A = {a}");
    let o = &t.solution.orbit;
    let (b_u, a_u) = o.harmonic(0, 2).unwrap();
    let (b_w, a_w) = o.harmonic(1, 1).unwrap();
    // The paper prints its coefficients cut (not rounded) to four decimals: agree within 1e-4.
    for (x, w) in [o.mean(0), a_u, b_u, a_w, b_w].iter().zip(want) {
        assert!((x - w).abs() < 1e-4, "{x} vs the paper's {w}");
    }
    // The mirror: A = +1.1403 from a positive start, same u, w negated.
    let mirror = HbProblem::new(&Sleigh, 2)
        .unwrap()
        .with_parameter("A", 1.0)
        .unwrap();
    let m = mirror.solve_target(&free, &goals, None).unwrap();
    assert!((m.free[0].1 + a).abs() < 1e-10);
    assert!((m.solution.orbit.harmonic(1, 1).unwrap().0 + b_w).abs() < 1e-10);
}

#[test]
fn at_a_converged_h_the_chosen_torque_gives_the_wanted_speed_in_simulation() {
    let problem = HbProblem::new(&Sleigh, 12)
        .unwrap()
        .with_parameter("A", -1.0)
        .unwrap();
    let (free, goals) = by_name(&problem, &["A"], &[("v_net", 0.2)]);
    let t = problem.solve_target(&free, &goals, None).unwrap();
    assert!(t.converged());
    let (v, _) = simulated(&t.solution.parameters, 1.0);
    assert!(
        (v - 0.2).abs() < 1e-7,
        "simulated v_net = {v} at A = {}",
        t.free[0].1
    );
    // The paper's own simulation (0.20049) was less accurate than its HB prediction.
    assert!((v - paper::SIMULATED_V_NET).abs() > 4e-4);
}

#[test]
fn two_goals_at_once() {
    // Wanted: v_net = 0.33 and a first-harmonic amplitude of w of 0.6; free A and Omega.
    let problem = HbProblem::new(&Sleigh, 12)
        .unwrap()
        .with_parameter("A", 1.5)
        .unwrap()
        .with_parameter("Omega", 1.0)
        .unwrap();
    let (free, goals) = by_name(
        &problem,
        &["A", "Omega"],
        &[("v_net", 0.33), ("amplitude(w)", 0.6)],
    );
    let t = problem.solve_target(&free, &goals, None).unwrap();
    assert!(t.converged(), "{:?}", t.solution.report);
    for (_, want, got) in &t.goals {
        assert!((want - got).abs() < 1e-9);
    }
    let omega = t.free[1].1;
    let (v, aw) = simulated(&t.solution.parameters, omega);
    assert!((v - 0.33).abs() < 1e-7, "simulated v_net {v}");
    assert!((aw - 0.6).abs() < 1e-7, "simulated amplitude of w {aw}");
    assert_eq!(
        hb_cli::output_name::parse("amplitude(w)", &Sleigh),
        Ok(Output::Amplitude(1))
    );
    assert_eq!(hb::model::output::names(&Sleigh), ["v_net".to_string()]);
}

#[test]
fn an_unreachable_goal_reports_the_closest_reachable_value() {
    // v_net rises with A to a maximum (hb finds about 1.217 near A = 6.07 at Omega = 1) and
    // falls again: 5 is out of reach, and the closest reachable value is that maximum.
    let problem = HbProblem::new(&Sleigh, 6)
        .unwrap()
        .with_parameter("A", 0.1)
        .unwrap();
    let closest = problem
        .closest_reachable(
            problem.parameter_index("A").unwrap(),
            &Output::named(&Sleigh, "v_net").unwrap(),
            5.0,
            (0.1, 10.0),
        )
        .unwrap();
    assert_eq!(closest.seen.1, closest.value, "{closest:?}");
    // The closest value is near the maximum: direct solves on either side of it differ from
    // it by less than 1e-3 (a property of the answer, not a number pasted from it). Not
    // closer: the maximum is located coarsely; a direct solve at A - 0.05 is 4.8e-4 higher
    // than the value reported (a known limit, docs/reliability.md).
    let v_at = |a: f64| {
        HbProblem::new(&Sleigh, 6)
            .unwrap()
            .with_parameter("A", a)
            .unwrap()
            .solve(None)
            .unwrap()
            .output("v_net")
            .unwrap()
    };
    for da in [-0.05, 0.05] {
        let v = v_at(closest.parameter + da);
        assert!(
            (v - closest.value).abs() < 1e-3,
            "v_net {v} at A + {da} against {closest:?}"
        );
    }
    // An independent solve at that A gives the reported value.
    let at = HbProblem::new(&Sleigh, 6)
        .unwrap()
        .with_parameter("A", closest.parameter)
        .unwrap()
        .solve(None)
        .unwrap();
    assert!((at.output("v_net").unwrap() - closest.value).abs() < 1e-9);
    // The inverse solve itself does not converge there.
    let start = HbProblem::new(&Sleigh, 6)
        .unwrap()
        .with_parameter("A", 2.0)
        .unwrap();
    let (free, goals) = by_name(&start, &["A"], &[("v_net", 5.0)]);
    let t = start.solve_target(&free, &goals, None).unwrap();
    // 5 is above the maximum: a converged inverse solve would be wrong.
    assert!(!t.converged(), "{:?}", t.goals);
}

#[test]
fn a_control_map_over_a_and_omega() {
    use hb::branch::sweep::{sweep, Axis};
    let problem = HbProblem::new(&Sleigh, 6).unwrap();
    let rows = Axis::linspace(problem.parameter_index("A").unwrap(), 0.5, 2.5, 5);
    let cols = Axis::linspace(problem.parameter_index("Omega").unwrap(), 0.5, 2.0, 4);
    let v_net = [Output::named(&Sleigh, "v_net").unwrap()];
    let map = sweep(&problem, &rows, Some(&cols), &v_net, (0, 1), &|_| {}).unwrap();
    assert_eq!(map.len(), 20);
    assert!(map.iter().all(|p| p.converged));
    // Each point equals an independent solve.
    let p = &map[7];
    let own = HbProblem::new(&Sleigh, 6)
        .unwrap()
        .with_parameter("A", p.parameters.0)
        .unwrap()
        .with_parameter("Omega", p.parameters.1)
        .unwrap()
        .solve(None)
        .unwrap();
    assert!((own.output("v_net").unwrap() - p.outputs[0]).abs() < 1e-10);
    // Shards partition the rows.
    let a = sweep(&problem, &rows, Some(&cols), &v_net, (0, 2), &|_| {}).unwrap();
    let b = sweep(&problem, &rows, Some(&cols), &v_net, (1, 2), &|_| {}).unwrap();
    assert_eq!(a.len() + b.len(), 20);
}

#[test]
fn a_frequency_pushed_off_the_positive_axis_is_a_numerical_failure_in_newton() {
    // The forward problem solves at Omega = 1e-300 (almost static), but the difference
    // column of Omega steps below zero in the first Newton iteration: the input was fine,
    // the iteration failed.
    let problem = HbProblem::new(&hb::systems::Duffing, 7)
        .unwrap()
        .with_parameter("Omega", 1e-300)
        .unwrap();
    let (free, goals) = by_name(&problem, &["Omega"], &[("amplitude(x)", 1.5)]);
    let e = problem.solve_target(&free, &goals, None).unwrap_err();
    let hb::HbError::Numerical { stage, detail } = &e else {
        panic!("expected a numerical failure, got {e:?}");
    };
    assert_eq!(stage.what, "the bordered system");
    assert_eq!(stage.newton_iteration, Some(1));
    assert!(
        detail.starts_with("the base frequency left the positive axis"),
        "{detail}"
    );
    assert!(!e.is_input());
    assert!(
        e.to_string()
            .starts_with("Newton on the bordered system, iteration 1: the base frequency"),
        "{e}"
    );
}

/// Phase resonance written directly as goals: the Duffing oscillator (defaults) forced at the
/// frequency and amplitude where its response is in quadrature with the forcing
/// (`cos(x, 1) = 0`) with a peak of 1.5 (`max(x) = 1.5`). The answer is checked against the
/// exact periodic orbit of the same parameters, found by shooting from the HB orbit's start
/// and sampled by DOP853 (independent of HB): its first cosine coefficient and its maximum.
#[test]
fn phase_resonance_is_a_target_written_directly() {
    use hb::systems::Duffing;
    use hb::time::shooting::{shoot_forced, ShootingOptions};
    let problem = HbProblem::new(&Duffing, 9).unwrap();
    let (free, goals) = by_name(
        &problem,
        &["F", "Omega"],
        &[("max(x)", 1.5), ("cos(x, 1)", 0.0)],
    );
    let found = problem.solve_target(&free, &goals, None).unwrap();
    assert!(found.converged());
    let p = found.solution.parameters.clone();
    let (f, omega) = (p[free[0]], p[free[1]]);
    // The backbone of x'' + 0.1 x' + x + 0.1 x^3: quadrature at 1.5 is near
    // omega^2 = 1 + 0.75 gamma A^2 = 1.17 and F = 2 zeta omega A.
    assert!((omega - 1.17f64.sqrt()).abs() < 0.02, "Omega = {omega}");
    assert!((f - 0.1 * omega * 1.5).abs() < 0.02, "F = {f}");

    let period = 2.0 * std::f64::consts::PI / omega;
    let x0: Vec<f64> = (0..2)
        .map(|i| found.solution.orbit.eval(i, 0.0, 0))
        .collect();
    let shot = shoot_forced(&Duffing, &p, &x0, period, &ShootingOptions::default()).unwrap();
    let traj = simulate(
        &Duffing,
        &p,
        &shot.x0,
        &[],
        0.0,
        period,
        period / SAMPLES as f64,
        &SimulationOptions::default(),
    )
    .unwrap();
    let measured = last_period(&traj, 0, SAMPLES, 9).unwrap();
    let (_, cos_1, _) = measured.harmonics[0];
    assert!(cos_1.abs() < 1e-9, "cos(x, 1) = {cos_1} by shooting");
    assert!(
        (measured.max - 1.5).abs() < 1e-9,
        "max(x) = {} by shooting",
        measured.max
    );
}
