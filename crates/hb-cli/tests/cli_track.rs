//! End-to-end tests of `hb continue --track K`: the fold curve of the Duffing response in
//! (Omega, F) at H = 1 and its cusp, against the closed form of the one-harmonic amplitude
//! equation (tests/track.rs derives it), and bad input.

mod common;

use common::{assert_bad_input, example, f, hb, ok_json, spec_path};

const SPEC: &str = r#"
[system]
builtin = "duffing"

[harmonics]
max = 1

[continuation]
parameter = "Omega"
from = 0.5
to = 2.5
second = "F"
second_from = 0.05
second_to = 1.0
"#;

#[test]
fn the_fold_curve_has_the_closed_form_cusp() {
    let spec = spec_path("track.toml", SPEC);
    let j = ok_json(&["continue", &spec, "--track", "1", "--json"]);
    assert_eq!(j["tracked"], "fold");
    assert_eq!(j["second"], "F");
    let points = j["points"].as_array().unwrap();
    assert!(points.len() > 20);
    // Both ends leave the F range at its top.
    assert_eq!(j["end"], "left_range");
    let events = j["events"].as_array().unwrap();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0]["kind"], "cusp");
    // zeta = 0.05, gamma = 0.1: Omega_c = sqrt(3) zeta + sqrt(3 zeta^2 + 1), c A = 4 zeta
    // Omega_c / sqrt(3) with c = 3 gamma / 4, F_c^2 = A (u^2 + 4 zeta^2 Omega_c^2), u = -c A / 2.
    let (zeta, c) = (0.05_f64, 0.075_f64);
    let omega_c = 3f64.sqrt() * zeta + (3.0 * zeta * zeta + 1.0).sqrt();
    let a = 4.0 * zeta * omega_c / (3f64.sqrt() * c);
    let u = -c * a / 2.0;
    let f_c = (a * (u * u + 4.0 * zeta * zeta * omega_c * omega_c)).sqrt();
    assert!(
        (f(&events[0]["parameter"]) - omega_c).abs() < 1e-9,
        "{}",
        events[0]
    );
    assert!(
        (f(&events[0]["second"]) - f_c).abs() < 1e-9,
        "{}",
        events[0]
    );
}

#[test]
fn track_needs_a_second_parameter_and_a_fold() {
    let no_second = SPEC
        .replace("second = \"F\"\n", "")
        .replace("second_from = 0.05\n", "")
        .replace("second_to = 1.0\n", "");
    let spec = spec_path("track-no-second.toml", &no_second);
    assert_bad_input(
        &hb(&["continue", &spec, "--track", "1"]),
        "--track needs the second parameter",
    );
    let partial = SPEC.replace("second_to = 1.0\n", "");
    let spec = spec_path("track-partial.toml", &partial);
    assert_bad_input(
        &hb(&["continue", &spec]),
        "needs all of `second`, `second_from` and `second_to`",
    );
    let same = SPEC.replace("second = \"F\"", "second = \"Omega\"");
    let spec = spec_path("track-same.toml", &same);
    assert_bad_input(&hb(&["continue", &spec]), "`second` must differ");
    let spec = spec_path("track-k.toml", SPEC);
    assert_bad_input(
        &hb(&["continue", &spec, "--track", "7"]),
        "--track 7: the branch has 2 events",
    );
}

#[test]
fn an_autonomous_fold_of_cycles_is_tracked_on_its_closed_form() {
    // examples/cycle-fold.toml: the cycles are the circles r^2 = s, mu + b s - s^2 = 0,
    // omega = 1; they fold where the root is double, mu = -b^2/4 and r^2 = b/2.
    let j = ok_json(&[
        "continue",
        &example("cycle-fold.toml"),
        "--track",
        "1",
        "--json",
    ]);
    assert_eq!(j["tracked"], "fold");
    assert_eq!(j["second"], "b");
    let points = j["points"].as_array().unwrap();
    assert!(points.len() > 10, "{} points", points.len());
    for p in points {
        let (mu, b) = (f(&p["parameter"]), f(&p["second"]));
        assert!((mu + b * b / 4.0).abs() < 1e-9, "{p}");
        assert!((f(&p["frequency"]) - 1.0).abs() < 1e-9, "{p}");
        assert!(
            (f(&p["states"]["x"]["max"]) - (b / 2.0).sqrt()).abs() < 1e-9,
            "{p}"
        );
    }
}
