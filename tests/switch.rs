//! Branch switching at a period doubling: the doubled-period branch of the two-well Duffing
//! oscillator x'' + 0.3 x' - x + x^3 = F cos(1.2 t), against shooting over two forcing periods
//! computed here.

use hb::branch::switch::switch_start;
use hb::systems::Duffing;
use hb::time::shooting::{shoot_forced, ShootingOptions};
use hb::{continuation, continuation_from, ContinuationOptions, EventKind, HbProblem};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

fn two_well(h: usize) -> HbProblem<'static> {
    HbProblem::new(&Duffing, h)
        .unwrap()
        .with_parameter("alpha", -1.0)
        .unwrap()
        .with_parameter("gamma", 1.0)
        .unwrap()
        .with_parameter("zeta", 0.15)
        .unwrap()
        .with_parameter("Omega", 1.2)
        .unwrap()
}

#[test]
fn the_doubled_period_branch_matches_shooting_over_two_periods() {
    let problem = two_well(15);
    let f = problem.parameter_index("F").unwrap();
    let mut guess = vec![0.0; problem.basis().len()];
    guess[0] = 1.0; // in the right well
    let opts = ContinuationOptions {
        step: Some(0.005),
        ..ContinuationOptions::new(f, 0.05, 0.45)
    };
    let branch = continuation(&problem, &opts, Some(&guess), &mut |_, _| true).unwrap();
    let pd = branch
        .events
        .iter()
        .find(|e| e.kind == EventKind::PeriodDoubling)
        .expect("the branch period-doubles");
    let start = switch_start(&problem, pd, f).unwrap();
    assert_eq!(start.problem.subharmonic(), 2);
    let sol = &start.solution;
    // The base frequency is half the forcing's.
    assert!((sol.orbit.omega() - 0.6).abs() < 1e-14);
    let f_start = start.problem.parameters()[f];
    assert!((f_start - pd.parameter).abs() < 0.05);

    // Shooting over two forcing periods from the HB state at t = 0 converges to the same
    // state, and the orbit does not repeat after one period.
    let x0: Vec<f64> = (0..2).map(|i| sol.orbit.eval(i, 0.0, 0)).collect();
    let two_periods = 2.0 * TWO_PI / 1.2;
    let shot = shoot_forced(
        &Duffing,
        start.problem.parameters(),
        &x0,
        two_periods,
        &ShootingOptions::default(),
    )
    .unwrap();
    for (a, b) in x0.iter().zip(&shot.x0) {
        assert!((a - b).abs() < 1e-8, "HB {x0:?}, shooting {:?}", shot.x0);
    }
    let half = TWO_PI / 1.2;
    let x_half: Vec<f64> = (0..2).map(|i| sol.orbit.eval(i, half, 0)).collect();
    let gap = x0
        .iter()
        .zip(&x_half)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap > 1e-3, "x(T) - x(0) = {gap}: not a period-2 orbit");

    // The doubled branch is followed from there like any other, its points period-2 orbits.
    let to = if f_start > pd.parameter { 0.45 } else { 0.05 };
    let doubled = continuation_from(
        &start.problem,
        sol,
        &ContinuationOptions {
            step: Some(0.002),
            max_points: 60,
            ..ContinuationOptions::new(f, f_start, to)
        },
        &mut |_, _| true,
    )
    .unwrap();
    assert!(doubled.points.len() > 5);
    let last = doubled.points.last().unwrap();
    assert!((last.orbit.omega() - 0.6).abs() < 1e-14);
    let xl: Vec<f64> = (0..2).map(|i| last.orbit.eval(i, 0.0, 0)).collect();
    let shot = shoot_forced(
        &Duffing,
        &last.parameters,
        &xl,
        two_periods,
        &ShootingOptions::default(),
    )
    .unwrap();
    for (a, b) in xl.iter().zip(&shot.x0) {
        assert!(
            (a - b).abs() < 1e-8,
            "at F = {}: HB {xl:?}, shooting {:?}",
            last.parameter,
            shot.x0
        );
    }
}
