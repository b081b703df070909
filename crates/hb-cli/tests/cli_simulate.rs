//! End-to-end tests of `hb simulate` and `hb validate` (issue #5): the paper's error (14) at
//! its ansatz and at a converged H, the simulated net velocity against HB, the same validation
//! on Duffing (builtin and user-defined), and `--plot` for solve, continue, simulate and
//! validate.

mod common;

use std::path::Path;

use serde_json::Value;

use common::{example, f, hb, ok_json as json, sleigh_v_net_by_shooting, stderr, tmp};

#[test]
fn validate_reproduces_the_papers_error_at_its_ansatz() {
    let j = json(&[
        "validate",
        &example("sleigh.toml"),
        "--harmonics",
        "2",
        "--json",
    ]);
    // Fedonyuk, Tallapragada and Wang, section 4: e = 8.6e-3.
    let e = f(&j["error"]);
    assert!((e - 8.6e-3).abs() < 5e-4, "e = {e}");
    assert!((e - 8.70e-3).abs() < 1e-4, "e = {e}");
    // The embedded solve and simulate objects keep their own keys.
    assert_eq!(j["hb"]["harmonics"], 2);
    assert_eq!(j["hb"]["converged"], Value::Bool(true));
    assert!((f(&j["hb"]["states"]["u"]["mean"]) - 0.6341).abs() < 5e-5);
    assert_eq!(j["simulation"]["periods"], 400);
    assert!(j["simulation"]["last_period"]["u"]["amplitude"].is_f64());
    assert!(j["outputs_error"]["v_net"].is_f64());
    assert!(j["max_pointwise"].is_f64());
}

#[test]
fn validate_at_a_converged_h_agrees_to_1e_7() {
    let j = json(&[
        "validate",
        &example("sleigh.toml"),
        "--harmonics",
        "12",
        "--json",
    ]);
    let e = f(&j["error"]);
    let ev = f(&j["outputs_error"]["v_net"]);
    assert!(e < 1e-7, "e = {e}");
    assert!(ev < 1e-7, "e_v = {ev}");
    assert!(f(&j["max_pointwise"]) < 1e-7, "{}", j["max_pointwise"]);
    let reference = sleigh_v_net_by_shooting(2.0, 1.0);
    let v = f(&j["hb"]["outputs"]["v_net"]);
    assert!((v - reference).abs() < 1e-8, "HB {v}, shooting {reference}");
}

#[test]
fn the_simulated_sleigh_moves_at_the_hb_velocity_on_a_closed_figure_8() {
    let j = json(&["simulate", &example("sleigh.toml"), "--json"]);
    assert_eq!(j["periods"], 400);
    let t_end = f(&j["t_end"]);
    assert!(
        (t_end - 400.0 * std::f64::consts::TAU).abs() < 1e-6,
        "{t_end}"
    );
    let v = f(&j["outputs"]["v_net"]);
    let reference = sleigh_v_net_by_shooting(2.0, 1.0);
    assert!(
        (v - reference).abs() < 1e-6,
        "v_net = {v}, shooting {reference}"
    );
    // The figure-8 closes: the state one period apart agrees.
    let change = f(&j["change"]);
    assert!(change < 1e-9, "change = {change}");
    assert!(j["outputs"]["heading"].is_f64());
    assert_eq!(j["steady"], Value::Null);
    for name in ["u", "w", "theta", "x", "y"] {
        assert!(j["final_state"][name].is_f64(), "final_state.{name}");
    }
    let u = &j["last_period"]["u"];
    for key in ["mean", "min", "max", "amplitude"] {
        assert!(u[key].is_f64(), "last_period.u.{key}");
    }
    let hs = u["harmonics"].as_array().cloned().unwrap_or_default();
    assert_eq!(hs.len(), 8);
    // u carries the even harmonics: its k = 2 term is the paper's (A_u, B_u) ~ (0.11, 0.11).
    assert!((f(&hs[1]["amplitude"]) - 0.1569).abs() < 1e-3, "{}", hs[1]);
    assert!(f(&hs[0]["amplitude"]) < 1e-8, "{}", hs[0]);
}

#[test]
fn until_steady_stops_early_and_the_samples_are_written() {
    let csv = tmp("sleigh-samples.csv");
    let j = json(&[
        "simulate",
        &example("sleigh.toml"),
        "--until-steady",
        "1e-10",
        "--json",
        "--out",
        &csv.display().to_string(),
    ]);
    assert_eq!(j["steady"], Value::Bool(true));
    let periods = j["periods"].as_u64().unwrap_or(0);
    assert!(periods > 0 && periods < 400, "{periods} periods");
    assert!(f(&j["change"]) < 1e-10);
    let text = std::fs::read_to_string(&csv).expect("the CSV is written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,u,w,theta,x,y"));
    let rows = lines.count() as u64;
    assert_eq!(rows, periods * 128 + 1);
    // A cap that is too small: exit 1, the result still printed.
    let o = hb(&[
        "simulate",
        &example("sleigh.toml"),
        "--until-steady",
        "1e-14",
        "--periods",
        "20",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(j["steady"], Value::Bool(false));
    assert!(stderr(&o).contains("not steady"), "{}", stderr(&o));
    // A tolerance that is not positive is bad input.
    let o = hb(&["simulate", &example("sleigh.toml"), "--until-steady", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn validate_works_unchanged_on_duffing_builtin_and_user_defined() {
    for spec in ["duffing.toml", "duffing-user.toml"] {
        let j = json(&["validate", &example(spec), "--harmonics", "15", "--json"]);
        let e = f(&j["error"]);
        assert!(e < 1e-6, "{spec}: e = {e}");
        assert!(
            f(&j["max_pointwise"]) < 1e-6,
            "{spec}: {}",
            j["max_pointwise"]
        );
        assert!(j["outputs_error"].as_object().is_some_and(|o| o.is_empty()));
        assert!(j["simulation"]["last_period"]["x"]["amplitude"].is_f64());
    }
    // And the table form, at the spec's own H.
    let o = hb(&["validate", &example("duffing.toml")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("error e (eq. 14"), "{table}");
    assert!(table.contains("max pointwise difference"), "{table}");
}

#[test]
fn simulate_and_validate_tables_read_well() {
    let o = hb(&["simulate", &example("sleigh.toml"), "--periods", "50"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(t.contains("simulated 50 periods"), "{t}");
    assert!(t.contains("v_net = "), "{t}");
    assert!(t.contains("theta"), "{t}");
    let o = hb(&["validate", &example("sleigh.toml"), "--harmonics", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(t.contains("output v_net"), "{t}");
    assert!(t.contains("heading"), "{t}");
}

/// Whether `path` is an SVG document or a PNG image, as its extension says.
fn assert_image(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_default();
    if path.extension().is_some_and(|e| e == "svg") {
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("<svg"), "{} is not an SVG", path.display());
    } else {
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{} is not a PNG",
            path.display()
        );
    }
}

#[test]
fn every_command_plots_svg_and_png() {
    let sleigh = example("sleigh.toml");
    let frc = example("duffing-frc.toml");
    let cases: [(&str, Vec<&str>); 4] = [
        ("solve", vec!["solve", &sleigh, "--harmonics", "4"]),
        ("continue", vec!["continue", &frc]),
        ("simulate", vec!["simulate", &sleigh, "--periods", "20"]),
        ("validate", vec!["validate", &sleigh, "--periods", "60"]),
    ];
    for (name, args) in &cases {
        for ext in ["svg", "png"] {
            let path = tmp(&format!("plot-{name}.{ext}"));
            let _ = std::fs::remove_file(&path);
            let mut a = args.clone();
            let p = path.display().to_string();
            a.extend(["--plot", &p]);
            let o = hb(&a);
            assert_eq!(o.status.code(), Some(0), "hb {a:?}: {}", stderr(&o));
            // The numeric output is printed as well.
            assert!(!o.stdout.is_empty(), "hb {a:?} printed nothing");
            assert_image(&path);
        }
    }
}

#[test]
fn plot_failures_name_the_path() {
    let sleigh = example("sleigh.toml");
    // A bad extension is bad input, found before any computation.
    let o = hb(&["simulate", &sleigh, "--plot", "x.gif"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("x.gif"), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    // A directory that does not exist: refused before any computation, as for --out (exit
    // 2, the lock file beside the output cannot be made).
    let bad = tmp("no-such-dir/plot.svg");
    for flag in ["--plot", "--out"] {
        let path = bad.with_extension(if flag == "--plot" { "svg" } else { "json" });
        let o = hb(&[
            "solve",
            &sleigh,
            "--harmonics",
            "2",
            flag,
            &path.display().to_string(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("no-such-dir/"), "{}", stderr(&o));
        assert!(o.stdout.is_empty());
    }
    // A directory in the way of the file: found when writing, after the numbers are
    // printed; the same exit code (2) for --out and --plot, naming the path that failed.
    for name in ["taken.svg", "taken.json"] {
        let taken = tmp(name);
        let _ = std::fs::create_dir_all(&taken);
        let flag = if name.ends_with("svg") {
            "--plot"
        } else {
            "--out"
        };
        let path = taken.display().to_string();
        let o = hb(&["solve", &sleigh, "--harmonics", "2", flag, &path]);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("cannot write `{path}`")),
            "{}",
            stderr(&o)
        );
        assert!(String::from_utf8_lossy(&o.stdout).contains("converged"));
    }
}
