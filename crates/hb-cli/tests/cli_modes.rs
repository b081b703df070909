//! `hb modes`: nonlinear modes of structures from the command line, against closed forms
//! (the linear modes and modal damping of the example, the conservative Duffing backbone by
//! the complete elliptic integral), and bad `[modes]` input with positions.

mod common;

use std::f64::consts::PI;

use common::{assert_bad_input, example, hb, num, ok_json, spec_path, stderr, stdout, tmp};

#[test]
fn the_example_s_first_mode_starts_at_the_linear_mode_with_its_modal_damping() {
    let spec = example("two-dof-cubic.toml");
    let j = ok_json(&["modes", &spec, "--json"]);
    assert_eq!(j["mode"], 1);
    assert_eq!(j["dof"], "q1");
    assert_eq!(j["conservative"], false);
    // K = [[2, -1], [-1, 2]], M = I: mode 1 is (1, 1) at w = 1, where neither the relative
    // spring kc nor the D = 0.02 K coupling acts; Rayleigh b = 0.02 gives
    // D = b w^2 / (2 w) = 0.01.
    assert!((num(&j["linear_frequency"]) - 1.0).abs() < 1e-12);
    let points = j["points"].as_array().unwrap();
    let first = &points[0];
    for key in [
        "amplitude",
        "frequency",
        "damping",
        "energy",
        "stable",
        "states",
    ] {
        assert!(first.get(key).is_some(), "no `{key}` in {first}");
    }
    assert!(
        first["stable"].is_null(),
        "a damped structure has no stability"
    );
    assert!((num(&first["frequency"]) - 1.0).abs() < 1e-4);
    assert!((num(&first["damping"]) - 0.01).abs() < 1e-5);
    for key in ["mean", "min", "max", "amplitude"] {
        assert!(first["states"]["q1"].get(key).is_some(), "{key}");
    }
    // The last point lands on `to`, where q1's maximum is the amplitude.
    let last = points.last().unwrap();
    assert!((num(&last["amplitude"]) - 2.5).abs() < 1e-12);
    assert!((num(&last["states"]["q1"]["max"]) - 2.5).abs() < 1e-9);
    assert!(
        num(&last["frequency"]) > 1.2,
        "the cubic springs harden the mode"
    );
    assert_eq!(j["end"]["reason"], "reached_end");

    let o = hb(&["modes", &spec]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("nonlinear mode 1 (extended periodic motion"),
        "{text}"
    );
    assert!(text.contains("linear mode 1: frequency 1.000000"), "{text}");
    assert!(
        text.contains("end: reached the end of the interval"),
        "{text}"
    );
}

#[test]
fn out_csv_and_plot_are_written() {
    let spec = example("two-dof-cubic.toml");
    let (csv, png) = (tmp("modes_out.csv"), tmp("modes_plot.png"));
    let o = hb(&[
        "modes",
        &spec,
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with(
        "point,amplitude,frequency,damping,energy,stable,q1_mean,q1_min,q1_max,q1_amplitude,"
    ));
    assert!(text.lines().count() > 10);
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    assert!(
        stderr(&o).contains("over the frequency response"),
        "{}",
        stderr(&o)
    );
}

const DUFFING: &str = r#"
[system]
dofs = ["q"]
[matrices]
M = [[1]]
K = [[1]]
[[nonlinear]]
kind = "cubic_spring"
dofs = ["q"]
k3 = 1.0
[harmonics]
max = 25
[modes]
mode = 1
dof = "q"
from = 0.05
to = 1.5
[frequency]
autonomous = true
"#;

/// `K(m)` by the arithmetic-geometric mean.
fn elliptic_k(m: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..40 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

#[test]
fn a_conservative_duffing_backbone_is_the_elliptic_closed_form() {
    // q'' + q + q^3 = 0 with amplitude a: period 4 K(m) / sqrt(1 + a^2),
    // m = a^2 / (2 (1 + a^2)).
    let path = spec_path("modes_duffing.toml", DUFFING);
    let j = ok_json(&["modes", &path, "--json"]);
    assert_eq!(j["conservative"], true);
    for p in j["points"].as_array().unwrap() {
        let a = num(&p["amplitude"]);
        let m = a * a / (2.0 * (1.0 + a * a));
        let w = 2.0 * PI * (1.0 + a * a).sqrt() / (4.0 * elliptic_k(m));
        assert!((num(&p["frequency"]) - w).abs() < 1e-8, "a = {a}");
        assert_eq!(p["stable"], true);
        assert!(num(&p["damping"]).abs() < 1e-12);
        let e = 0.5 * a * a + 0.25 * a.powi(4);
        assert!((num(&p["energy"]) - e).abs() < 1e-10);
    }
}

#[test]
fn bad_modes_sections_exit_2_at_their_position() {
    let with = |name: &str, modes: &str| {
        let text = DUFFING.replace(
            "[modes]\nmode = 1\ndof = \"q\"\nfrom = 0.05\nto = 1.5\n",
            modes,
        );
        let path = spec_path(name, &text);
        (path.clone(), hb(&["modes", &path]))
    };
    let (p, o) = with(
        "modes_bad_dof.toml",
        "[modes]\nmode = 1\ndof = \"q9\"\nfrom = 0.05\nto = 1.5\n",
    );
    assert_bad_input(&o, &format!("{p}:15:7: unknown state `q9`"));
    let (p, o) = with(
        "modes_bad_mode.toml",
        "[modes]\nmode = 2\ndof = \"q\"\nfrom = 0.05\nto = 1.5\n",
    );
    assert_bad_input(
        &o,
        &format!("{p}:14:8: mode 2 does not exist: the structure has 1 dofs"),
    );
    let (p, o) = with(
        "modes_bad_to.toml",
        "[modes]\nmode = 1\ndof = \"q\"\nfrom = 0.5\nto = 0.5\n",
    );
    assert_bad_input(&o, &format!("{p}:17:6: `to` must be above `from`"));
    let (p, o) = with(
        "modes_bad_from.toml",
        "[modes]\nmode = 1\ndof = \"q\"\nfrom = -1\nto = 0.5\n",
    );
    assert_bad_input(&o, &format!("{p}:16:8: `from` is the first amplitude"));
    let (_, o) = with("modes_missing.toml", "");
    assert_bad_input(&o, "no [modes] section");
    // A first-order system has no linear modes.
    let first_order = format!(
        "{}\n[modes]\nmode = 1\ndof = \"x\"\nfrom = 0.1\nto = 1\n",
        std::fs::read_to_string(example("duffing-user.toml")).unwrap()
    );
    let path = spec_path("modes_first_order.toml", &first_order);
    let o = hb(&["modes", &path]);
    assert_bad_input(&o, "[modes] needs a structure");
    assert!(stderr(&o).contains(&format!("{path}:")), "{}", stderr(&o));
}

#[test]
fn a_mode_that_runs_out_of_points_exits_1_with_the_points_computed() {
    let text = DUFFING.replace("to = 1.5\n", "to = 1.5\nmax_points = 3\n");
    let path = spec_path("modes_budget.toml", &text);
    let o = hb(&["modes", &path, "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(j["points"].as_array().unwrap().len(), 3);
    assert_eq!(j["end"]["reason"], "point_budget");
    assert!(stderr(&o).contains("point budget"), "{}", stderr(&o));
}
