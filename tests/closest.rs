//! `closest_reachable`: the closest value of an unreachable goal is refined to the output's
//! extremum, and a goal crossed along the branch is reached. References: direct forward
//! solves computed here (a parabola through solves on a fine grid locates the maximum
//! independently of the golden-section search under test).

use hb::systems::Sleigh;
use hb::{HbProblem, Output};

fn v_net_at(a: f64) -> f64 {
    HbProblem::new(&Sleigh, 6)
        .unwrap()
        .with_parameter("A", a)
        .unwrap()
        .solve(None)
        .unwrap()
        .output("v_net")
        .unwrap()
}

/// The maximum of v_net over A: the best of a grid of direct solves with step 0.01 on
/// [5.5, 6.5], refined by the parabola through it and its neighbours, twice (the second
/// grid of step 1e-4 around the first estimate).
fn v_net_maximum() -> (f64, f64) {
    let mut centre: f64 = 6.0;
    let mut half: f64 = 0.5;
    let mut best = (0.0, 0.0);
    for step in [0.01_f64, 1e-4] {
        let n = (2.0 * half / step).round() as i64;
        let grid: Vec<(f64, f64)> = (0..=n)
            .map(|j| {
                let a = centre - half + j as f64 * step;
                (a, v_net_at(a))
            })
            .collect();
        let i = (1..grid.len() - 1)
            .max_by(|&a, &b| grid[a].1.total_cmp(&grid[b].1))
            .unwrap();
        let ((_, f0), (a1, f1), (_, f2)) = (grid[i - 1], grid[i], grid[i + 1]);
        let a = a1 - 0.5 * step * (f2 - f0) / (f0 - 2.0 * f1 + f2);
        best = (a, v_net_at(a));
        centre = a;
        half = 20.0 * 1e-4;
    }
    best
}

#[test]
fn an_unreachable_goal_is_refined_to_the_maximum() {
    let problem = HbProblem::new(&Sleigh, 6)
        .unwrap()
        .with_parameter("A", 0.1)
        .unwrap();
    let v_net = Output::named(&Sleigh, "v_net").unwrap();
    let a = problem.parameter_index("A").unwrap();
    let closest = problem
        .closest_reachable(a, &v_net, 5.0, (0.1, 10.0))
        .unwrap();
    assert!(closest.reached.is_none());
    let (a_max, v_max) = v_net_maximum();
    // The value to the parabola's accuracy (a maximum is flat: the parameter only to about
    // the square root of that).
    assert!(
        (closest.value - v_max).abs() < 1e-9,
        "closest {} at A = {}, maximum {v_max} at A = {a_max}",
        closest.value,
        closest.parameter
    );
    assert!((closest.parameter - a_max).abs() < 1e-3);
    assert_eq!(closest.seen.1, closest.value);
}

#[test]
fn a_goal_crossed_along_the_branch_is_reached() {
    let problem = HbProblem::new(&Sleigh, 6)
        .unwrap()
        .with_parameter("A", 0.1)
        .unwrap();
    let v_net = Output::named(&Sleigh, "v_net").unwrap();
    let a = problem.parameter_index("A").unwrap();
    let closest = problem
        .closest_reachable(a, &v_net, 1.2, (0.1, 10.0))
        .unwrap();
    let reached = closest
        .reached
        .as_ref()
        .expect("1.2 is crossed below the maximum");
    assert!(reached.converged());
    assert!((closest.value - 1.2).abs() < 1e-9);
    // A forward solve at the A found gives the goal.
    assert!((v_net_at(closest.parameter) - 1.2).abs() < 1e-9);
}
