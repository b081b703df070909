//! End-to-end tests of `hb continue` (the Duffing frequency-response curve with its two folds,
//! table, JSON and streamed CSV output, bad input) and of autonomous `hb solve` (Van der Pol:
//! the literature period and the trivial Floquet multiplier).

mod common;

use common::{assert_bad_input, example, f, hb, json, spec_path as spec_file, stderr, tmp};
use serde_json::Value;

/// The folds of the Duffing defaults (zeta = 0.05, gamma = 0.1, F = 0.5) as hb itself
/// located them, pasted here as a regression value. The independent check is in the workspace
/// tests: `duffing_response_curve_passes_both_folds` (tests/continuation.rs) computes both
/// folds of these defaults by shooting (det(M - I) = 0) and asserts hb's to 1e-6.
const FOLDS: [f64; 2] = [1.2164431283, 1.4035981976];

#[test]
fn duffing_frequency_response_has_the_two_folds() {
    let csv = tmp("frc.csv");
    let out_json = tmp("frc.json");
    let o = hb(&[
        "continue",
        &example("duffing-frc.toml"),
        "--json",
        "--out",
        &csv.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Not a terminal: no progress line on stderr.
    assert!(!stderr(&o).contains("point "), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["parameter"], "Omega");
    assert_eq!(j["end"]["reason"], "reached_end");

    let events = j["events"].as_array().cloned().unwrap_or_default();
    assert_eq!(events.len(), 2, "{events:?}");
    let mut at: Vec<f64> = events
        .iter()
        .map(|e| {
            assert_eq!(e["kind"], "fold", "{e}");
            f(&e["parameter"])
        })
        .collect();
    at.sort_by(f64::total_cmp);
    for (got, want) in at.iter().zip(FOLDS) {
        assert!((got - want).abs() < 1e-6, "fold at {got}, expected {want}");
    }

    let points = j["points"].as_array().cloned().unwrap_or_default();
    assert!(points.len() > 20, "{} points", points.len());
    let params: Vec<f64> = points.iter().map(|p| f(&p["parameter"])).collect();
    assert!((params[0] - 0.5).abs() < 1e-12, "starts at {}", params[0]);
    assert!(
        (params[params.len() - 1] - 2.5).abs() < 1e-9,
        "ends at {}",
        params[params.len() - 1]
    );
    assert!(params
        .iter()
        .all(|&p| (0.5 - 1e-9..=2.5 + 1e-9).contains(&p)));
    // Forced: the frequency is the parameter; the middle branch between the folds is unstable.
    for p in &points {
        assert!((f(&p["frequency"]) - f(&p["parameter"])).abs() < 1e-12);
        let x = &p["states"]["x"];
        for key in ["mean", "min", "max", "amplitude"] {
            assert!(x[key].is_number(), "{key} in {x}");
        }
        assert!(f(&x["min"]) <= f(&x["max"]));
        assert!(p["stable"].is_boolean());
    }
    let events_points: Vec<u64> = events.iter().filter_map(|e| e["point"].as_u64()).collect();
    let (a, b) = (events_points[0] as usize, events_points[1] as usize);
    assert!(a < b && b < points.len());
    assert!(points[(a + 2)..=b]
        .iter()
        .all(|p| p["stable"] == Value::Bool(false)));
    assert_eq!(points[0]["stable"], Value::Bool(true));

    // The CSV: a header, then one row per point, in order.
    let text = std::fs::read_to_string(&csv).expect("the CSV is written");
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    assert_eq!(
        header,
        "point,parameter,frequency,stable,x_mean,x_min,x_max,x_amplitude,\
         v_mean,v_min,v_max,v_amplitude"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), points.len());
    for (i, row) in rows.iter().enumerate() {
        let cols: Vec<&str> = row.split(',').collect();
        assert_eq!(cols.len(), 12, "{row}");
        assert_eq!(cols[0], i.to_string());
        let p: f64 = cols[1].parse().unwrap_or(f64::NAN);
        assert!((p - params[i]).abs() <= 1e-12 * p.abs(), "{row}");
        assert!(cols[3] == "true" || cols[3] == "false", "{row}");
        // The extremes are computed for the CSV (the table skips them): Duffing's orbit is
        // odd under the half-period shift, x(t + T/2) = -x(t), so min x = -max x.
        let (lo, hi): (f64, f64) = (
            cols[5].parse().unwrap_or(f64::NAN),
            cols[6].parse().unwrap_or(f64::NAN),
        );
        assert!(hi > 0.0 && (lo + hi).abs() <= 1e-9 * hi, "{row}");
    }

    // --out FILE.json writes what --json prints.
    let o2 = hb(&[
        "continue",
        &example("duffing-frc.toml"),
        "--out",
        &out_json.display().to_string(),
    ]);
    assert_eq!(o2.status.code(), Some(0), "{}", stderr(&o2));
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(&out_json).expect("the JSON is written"))
            .expect("the file is JSON");
    assert_eq!(written, j);
    // The table: one line per point, the events, the end.
    // The table's fold lines carry the JSON's fold parameters, to its 10 decimals.
    let table = String::from_utf8_lossy(&o2.stdout);
    for fold in &at {
        assert!(table.contains(&format!("Omega = {fold:.10}")), "{table}");
    }
    assert!(
        table.contains("end: reached the end of the interval"),
        "{table}"
    );
    assert_eq!(
        table
            .lines()
            .filter(|l| l.trim_start().starts_with("fold"))
            .count(),
        2
    );
}

#[test]
fn van_der_pol_period_and_trivial_multiplier() {
    let o = hb(&[
        "solve",
        &example("van-der-pol.toml"),
        "--set",
        "mu=1",
        "--harmonics",
        "25",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["converged"], Value::Bool(true));
    let period = f(&j["period"]);
    let literature = 6.6632868593;
    assert!(
        ((period - literature) / literature).abs() < 1e-6,
        "period {period}"
    );
    assert!((f(&j["frequency"]) * period - std::f64::consts::TAU).abs() < 1e-12);
    let st = &j["stability"];
    assert_eq!(st["stable"], Value::Bool(true), "{st}");
    let mus = st["floquet_multipliers"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert_eq!(mus.len(), 2, "{st}");
    let near_one: Vec<usize> = mus
        .iter()
        .enumerate()
        .filter(|(_, m)| (f(&m[0]) - 1.0).hypot(f(&m[1])) < 1e-6)
        .map(|(i, _)| i)
        .collect();
    assert_eq!(near_one.len(), 1, "{st}");
    assert_eq!(
        st["trivial_index"].as_u64(),
        Some(near_one[0] as u64),
        "{st}"
    );
    assert_eq!(st["unstable_count"], 0);
}

#[test]
fn van_der_pol_relaxation_oscillation_converges() {
    let o = hb(&[
        "solve",
        &example("van-der-pol.toml"),
        "--set",
        "mu=10",
        "--harmonics",
        "151",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["converged"], Value::Bool(true));
    // Relaxation oscillations: T ~ (3 - 2 ln 2) mu + O(mu^(-1/3)); 19.08 at mu = 10.
    let period = f(&j["period"]);
    assert!((period - 19.08).abs() < 0.01, "period {period}");
}

#[test]
fn van_der_pol_branch_without_a_frequency_guess_reaches_the_end() {
    let spec = spec_file(
        "vdp_branch.toml",
        "[system]\nbuiltin = \"van_der_pol\"\n[harmonics]\nmax = 15\n\
         [continuation]\nparameter = \"mu\"\nfrom = 0.5\nto = 3.0\n",
    );
    let o = hb(&["continue", &spec, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["autonomous"], Value::Bool(true));
    let points = j["points"].as_array().cloned().unwrap_or_default();
    assert!(points.len() > 3);
    // The limit cycle slows down as mu grows and stays stable.
    let w: Vec<f64> = points.iter().map(|p| f(&p["frequency"])).collect();
    assert!(w.windows(2).all(|p| p[1] < p[0]), "{w:?}");
    assert!(points.iter().all(|p| p["stable"] == Value::Bool(true)));
    assert_eq!(j["events"].as_array().map(Vec::len), Some(0));
}

#[test]
fn bad_continuation_sections_are_bad_input() {
    let base = "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 3\n";
    let spec = spec_file(
        "same_ends.toml",
        &format!("{base}[continuation]\nparameter = \"Omega\"\nfrom = 1.0\nto = 1.0\n"),
    );
    assert_bad_input(&hb(&["continue", &spec]), "same_ends.toml:8:6");
    let spec = spec_file(
        "negative_step.toml",
        &format!("{base}[continuation]\nparameter = \"F\"\nfrom = 0.1\nto = 1.0\nstep = -0.1\n"),
    );
    assert_bad_input(&hb(&["continue", &spec]), "negative_step.toml:9:8");
    let spec = spec_file("no_section.toml", base);
    assert_bad_input(&hb(&["continue", &spec]), "[continuation]");
    assert_bad_input(
        &hb(&["continue", &example("duffing-frc.toml"), "--plot", "b.txt"]),
        ".svg or .png",
    );
    assert_bad_input(
        &hb(&["continue", &example("duffing-frc.toml"), "--out", "b.txt"]),
        ".json or .csv",
    );
}

#[test]
fn help_texts_show_the_new_examples() {
    let o = hb(&["continue", "--help"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("hb continue examples/duffing-frc.toml"),
        "{text}"
    );
    let o = hb(&["solve", "--help"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("floquet_multipliers"), "{text}");
}

#[test]
fn a_branch_that_stops_early_exits_1_with_every_point_written() {
    // The point budget: 5 points, then exit 1 with all 5 in the CSV and the JSON.
    let budget = spec_file(
        "budget.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 3\n[continuation]\n\
         parameter = \"Omega\"\nfrom = 0.5\nto = 2.5\nmax_points = 5\n",
    );
    let csv = tmp("budget.csv");
    let o = hb(&[
        "continue",
        &budget,
        "--json",
        "--out",
        &csv.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("point budget of 5 points ran out"),
        "{}",
        stderr(&o)
    );
    let j = json(&o);
    assert_eq!(j["end"]["reason"], "point_budget", "{}", j["end"]);
    assert_eq!(j["points"].as_array().map(Vec::len), Some(5));
    let rows = std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count());
    assert_eq!(rows, 1 + 5);

    // The step floor: sqrt(1 - a) has no real value past a = 1, where the corrector fails at
    // every step; the branch stops below `min_step` close to a = 1 with exit 1, its points
    // written. The steady state of x' = -x + cos t + sqrt(1 - a) has the mean sqrt(1 - a),
    // checked on every point written.
    let floor = spec_file(
        "floor.toml",
        "[system]\nstates = [\"x\"]\nequations = { x = \"-x + cos(w*t) + sqrt(1 - a)\" }\n\
         [parameters]\na = 0.0\nw = 1.0\n[frequency]\nparameter = \"w\"\n[harmonics]\nmax = 2\n\
         [continuation]\nparameter = \"a\"\nfrom = 0.0\nto = 2.0\nstep = 0.1\nmin_step = 0.05\n\
         max_step = 0.1\n",
    );
    let floor_csv = tmp("floor.csv");
    let o = hb(&[
        "continue",
        &floor,
        "--json",
        "--out",
        &floor_csv.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("smallest step"), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["end"]["reason"], "step_too_small", "{}", j["end"]);
    let points = j["points"].as_array().cloned().unwrap_or_default();
    assert!(points.len() >= 5, "{} points", points.len());
    let rows = std::fs::read_to_string(&floor_csv).map_or(0, |t| t.lines().count());
    assert_eq!(rows, 1 + points.len(), "every point is in the CSV");
    for p in &points {
        let a = f(&p["parameter"]);
        assert!((0.0..=1.0).contains(&a), "a = {a}");
        let mean = f(&p["states"]["x"]["mean"]);
        assert!(
            (mean - (1.0 - a).sqrt()).abs() < 1e-8,
            "mean {mean} at a = {a}"
        );
    }
    assert!(f(&points[points.len() - 1]["parameter"]) > 0.9);

    // A first point that does not converge: x' = 1 + cos t has no periodic solution (its
    // mean slope is 1): a numerical failure, exit 1, not bad input.
    let none = spec_file(
        "no-periodic.toml",
        "[system]\nstates = [\"x\"]\nequations = { x = \"1 + a*cos(w*t)\" }\n\
         [parameters]\na = 1.0\nw = 1.0\n[frequency]\nparameter = \"w\"\n[harmonics]\nmax = 2\n\
         [continuation]\nparameter = \"a\"\nfrom = 1.0\nto = 2.0\n",
    );
    let o = hb(&["continue", &none]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    // The stage that failed, the branch's first point, and why (Newton's Jacobian is
    // singular: the mean of x does not enter x' = 1 + a cos(w t)).
    assert!(
        stderr(&o).contains("no periodic solution found at the start of the branch, a = 1"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("singular Jacobian"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}

#[test]
fn doubtful_verdicts_at_a_low_h_are_flagged_and_make_no_event() {
    // The Duffing curve at H = 1: its orbits are crude, and near the upper fold the monodromy
    // of their linearisation disagrees with the parity of their HB Jacobian (the exact curve
    // has two folds and no other bifurcation: tests/continuation.rs checks it by shooting).
    let o = hb(&[
        "continue",
        &example("duffing-frc.toml"),
        "--harmonics",
        "1",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    let kinds: Vec<&Value> = j["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| &e["kind"])
        .collect();
    assert_eq!(kinds, ["fold", "fold"], "{kinds:?}");
    let doubted = j["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["stability"]["trusted"] == false)
        .count();
    assert!((1..20).contains(&doubted), "{doubted} doubted verdicts");
    let warned = j["warnings"].as_array().unwrap().iter().any(|w| {
        w.as_str()
            .is_some_and(|w| w.contains(&format!("{doubted} of ")))
    });
    assert!(warned, "{}", j["warnings"]);
}
