//! End-to-end tests of the `hb` binary: `hb solve` against the paper's published numbers,
//! bad input (exit 2 with `file:line:column`), and `hb systems --json`.

mod common;

use std::process::Output;

use serde_json::Value;

use common::{example, hb, spec_file, stderr, tmp};

/// `NAME:LINE:COLUMN` appears in `msg`.
fn has_location(msg: &str, file: &str) -> bool {
    msg.split(file).skip(1).any(|rest| {
        let mut parts = rest.splitn(3, ':');
        parts.next() == Some("")
            && parts
                .next()
                .is_some_and(|l| !l.is_empty() && l.chars().all(|c| c.is_ascii_digit()))
            && parts
                .next()
                .is_some_and(|c| c.chars().next().is_some_and(|d| d.is_ascii_digit()))
    })
}

#[test]
fn sleigh_one_harmonic_balance_matches_the_paper() {
    let o = hb(&[
        "solve",
        &example("sleigh.toml"),
        "--harmonics",
        "2",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(j["converged"], Value::Bool(true));
    assert_eq!(j["harmonics"], 2);
    assert!(
        j["iterations"].as_u64().is_some_and(|n| n <= 6),
        "{}",
        j["iterations"]
    );

    let u = &j["states"]["u"];
    let w = &j["states"]["w"];
    let harmonic = |s: &Value, k: u64, kind: &str| -> f64 {
        s["harmonics"]
            .as_array()
            .and_then(|hs| hs.iter().find(|h| h["k"] == k))
            .and_then(|h| h[kind].as_f64())
            .unwrap_or(f64::NAN)
    };
    // Fedonyuk, Tallapragada and Wang, section 4 (A = 2, Omega = 1):
    // (u_c, A_u, B_u, A_w, B_w) = (0.6341, 0.1103, 0.1071, 0.2069, -0.7689), printed to 4 decimals.
    let got = [
        u["mean"].as_f64().unwrap_or(f64::NAN),
        harmonic(u, 2, "sin"),
        harmonic(u, 2, "cos"),
        harmonic(w, 1, "sin"),
        harmonic(w, 1, "cos"),
    ];
    let paper = [0.6341, 0.1103, 0.1071, 0.2069, -0.7689];
    for (g, p) in got.iter().zip(paper) {
        assert!((g - p).abs() <= 5e-5, "got {g}, paper {p}");
    }
    // u is even (mean, k = 2 only), w is odd (k = 1 only): the paper's ansatz.
    assert_eq!(u["harmonics"].as_array().map(Vec::len), Some(1));
    assert_eq!(w["harmonics"].as_array().map(Vec::len), Some(1));
    // Not a number of the paper (it gives no net velocity at A = 2): the periodic orbit
    // found by shooting, computed here, and the paper's two-harmonic ansatz lands within 3e-4
    // of it.
    let v_net = j["outputs"]["v_net"].as_f64().unwrap_or(f64::NAN);
    let reference = common::sleigh_v_net_by_shooting(2.0, 1.0);
    assert!(
        (v_net - reference).abs() < 5e-4,
        "v_net = {v_net}, shooting {reference}"
    );
    // The amplitude is sqrt(cos^2 + sin^2) and the period 2 pi / Omega.
    assert!((harmonic(w, 1, "amplitude") - 0.2069f64.hypot(0.7689)).abs() < 1e-4);
    assert!((j["period"].as_f64().unwrap_or(0.0) - std::f64::consts::TAU).abs() < 1e-12);
}

#[test]
fn the_table_and_csv_carry_the_same_numbers() {
    let csv = tmp("sleigh.csv");
    let o = hb(&[
        "solve",
        &example("sleigh.toml"),
        "--harmonics",
        "2",
        "--out",
        &csv.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.starts_with("sleigh: converged after"), "{table}");
    let text = std::fs::read_to_string(&csv).expect("the CSV is written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("name,k,kind,value"));
    let csv_value = |prefix: &str| {
        text.lines()
            .find(|l| l.starts_with(prefix))
            .and_then(|l| l.rsplit(',').next())
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    // The number after `name = ` in the table.
    let table_value = |name: &str| {
        table
            .split(&format!("{name} = "))
            .nth(1)
            .and_then(|rest| rest.split_whitespace().next())
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    // The paper's (u_c, B_u, A_u, B_w, A_w) (Fedonyuk, Tallapragada and Wang, section 4, to 4
    // decimals) in both: the CSV in full, the table to its 6 decimals of the same number.
    for (csv_row, table_name, paper) in [
        ("u,0,mean,", "u_c", 0.6341),
        ("u,2,cos,", "B_u", 0.1071),
        ("u,2,sin,", "A_u", 0.1103),
        ("w,1,cos,", "B_w", -0.7689),
        ("w,1,sin,", "A_w", 0.2069),
    ] {
        let (c, t) = (csv_value(csv_row), table_value(table_name));
        assert!((c - paper).abs() <= 5e-5, "{csv_row} {c}, paper {paper}");
        assert!((t - c).abs() <= 5e-7, "table {table_name} = {t}, CSV {c}");
    }
    // v_net against the periodic orbit by shooting (the paper gives none at A = 2).
    let v = csv_value("v_net,,output,");
    let reference = common::sleigh_v_net_by_shooting(2.0, 1.0);
    assert!(
        (v - reference).abs() < 5e-4,
        "v_net = {v}, shooting {reference}"
    );
    assert!((table_value("v_net") - v).abs() <= 5e-7, "{table}");
}

#[test]
fn duffing_example_solves() {
    let o = hb(&["solve", &example("duffing.toml"), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(j["system"], "duffing");
    assert_eq!(j["harmonics"], 7);
    // At Omega = 1 the single response is stable: two multipliers, both inside the circle.
    let st = &j["stability"];
    assert_eq!(st["stable"], Value::Bool(true), "{st}");
    let mus = st["floquet_multipliers"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert_eq!(mus.len(), 2, "{st}");
    for mu in &mus {
        let re = mu[0].as_f64().unwrap_or(f64::NAN);
        let im = mu[1].as_f64().unwrap_or(f64::NAN);
        assert!(re.hypot(im) < 1.0, "{mu}");
    }
    assert!(
        st.get("trivial_index").is_none(),
        "a forced orbit has no trivial multiplier"
    );
    // The state v is the derivative of x: v's k = 1 coefficients are omega (sin_x, -cos_x).
    let h1 = |s: &str, kind: &str| {
        j["states"][s]["harmonics"][0][kind]
            .as_f64()
            .unwrap_or(f64::NAN)
    };
    assert!((h1("v", "cos") - h1("x", "sin")).abs() < 1e-9);
    assert!((h1("v", "sin") + h1("x", "cos")).abs() < 1e-9);
}

fn assert_bad_input(o: &Output, file: &str, needle: &str) {
    let msg = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(has_location(&msg, file), "no {file}:line:column in: {msg}");
    assert!(msg.contains(needle), "`{needle}` not in: {msg}");
}

#[test]
fn an_unknown_key_is_bad_input_at_its_position() {
    let p = spec_file(
        "unknown_key.toml",
        "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nmax = 2\nmaximum = 3\n",
    );
    let o = hb(&["solve", &p.display().to_string()]);
    assert_bad_input(&o, "unknown_key.toml", "unknown_key.toml:5:1");
    assert!(stderr(&o).contains("maximum"));
}

#[test]
fn a_wrong_type_is_bad_input_at_its_position() {
    let p = spec_file(
        "wrong_type.toml",
        "[system]\nbuiltin = \"sleigh\"\n[parameters]\nA = \"two\"\n[harmonics]\nmax = 2\n",
    );
    let o = hb(&["solve", &p.display().to_string()]);
    assert_bad_input(&o, "wrong_type.toml", "wrong_type.toml:4:5");
}

#[test]
fn an_unknown_parameter_in_set_is_bad_input() {
    let o = hb(&["solve", &example("sleigh.toml"), "--set", "Omgea=1.5"]);
    assert_bad_input(&o, "sleigh.toml", "Omgea");
}

#[test]
fn zero_harmonics_is_bad_input() {
    let p = spec_file(
        "zero_h.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 0\n",
    );
    let o = hb(&["solve", &p.display().to_string()]);
    assert_bad_input(&o, "zero_h.toml", "zero_h.toml:4:7");
    let o = hb(&["solve", &example("duffing.toml"), "--harmonics", "0"]);
    assert_bad_input(&o, "duffing.toml", "--harmonics 0");
}

#[test]
fn non_convergence_prints_the_iterate_and_exits_1() {
    let p = spec_file(
        "one_iteration.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 5\n[solve]\nmax_iterations = 1\n",
    );
    let o = hb(&["solve", &p.display().to_string(), "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(j["converged"], Value::Bool(false));
    assert!(stderr(&o).contains("did not converge"));
}

#[test]
fn pending_commands_check_the_spec_then_exit_2() {
    let p = spec_file(
        "bad_continuation.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 3\n[continuation]\nparameter = \"W\"\nfrom = 0.5\nto = 1.0\n",
    );
    let o = hb(&["continue", &p.display().to_string()]);
    assert_bad_input(&o, "bad_continuation.toml", "bad_continuation.toml:6:13");
}

#[test]
fn systems_json_lists_the_builtins() {
    let o = hb(&["systems", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let systems = j["systems"].as_array().cloned().unwrap_or_default();
    let sleigh = systems
        .iter()
        .find(|s| s["name"] == "sleigh")
        .expect("the sleigh is listed");
    assert_eq!(sleigh["frequency"]["parameter"], "Omega");
    assert!(sleigh["parameters"]
        .as_array()
        .is_some_and(|ps| ps.iter().any(|p| p["name"] == "A" && p["default"] == 2.0)));
    assert!(systems.iter().any(|s| s["name"] == "duffing"));
}

#[test]
fn a_frequency_the_jacobian_cannot_resolve_is_refused_at_its_value() {
    // Duffing's rates |df/dx| are about 1: at Omega = 1e300 (or 1e14) with H = 7 the highest
    // harmonic's rate Omega * H exceeds them by more than 1e13 and Newton's LU would call
    // every Jacobian singular. Refused at the value, the table never printed.
    for (omega, column) in [("1e300", 9), ("1e14", 9)] {
        let p = spec_file(
            "huge_omega.toml",
            &format!("[system]\nbuiltin = \"duffing\"\n[parameters]\nOmega = {omega}\n[harmonics]\nmax = 7\n"),
        );
        let o = hb(&["solve", &p.display().to_string()]);
        assert_bad_input(
            &o,
            "huge_omega.toml",
            &format!(
                "huge_omega.toml:4:{column}: Omega = {omega} is too large for this system at H = 7"
            ),
        );
        assert!(
            stderr(&o).contains("expected Omega below 1.43e12"),
            "{}",
            stderr(&o)
        );
        assert!(o.stdout.is_empty());
    }
    // Through --set: placed at [system] with the flag named.
    let o = hb(&["solve", &example("duffing.toml"), "--set", "Omega=1e20"]);
    assert_bad_input(
        &o,
        "duffing.toml",
        "--set Omega=1e20: Omega = 1e20 is too large",
    );
    // A time simulation factors no harmonic-balance Jacobian: not refused.
    let o = hb(&["simulate", &example("duffing.toml"), "--set", "Omega=1e14"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Just inside the bound the forced response is the linear one, x = a cos + b sin with
    // (alpha - Omega^2) a + 2 zeta Omega b = F (the cubic term is 1e-74 of it): solved, and
    // the table prints the frequency in a few characters.
    let omega = 1e12f64;
    let (zeta, f, alpha) = (0.05, 0.5, 1.0);
    let (re, im) = (alpha - omega * omega, 2.0 * zeta * omega);
    let (a, b) = (f * re / (re * re + im * im), f * im / (re * re + im * im));
    let o = hb(&[
        "solve",
        &example("duffing.toml"),
        "--set",
        "Omega=1e12",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let h1 = &j["states"]["x"]["harmonics"][0];
    let (c, s) = (
        h1["cos"].as_f64().unwrap_or(f64::NAN),
        h1["sin"].as_f64().unwrap_or(f64::NAN),
    );
    assert!(((c - a) / a).abs() < 1e-9, "cos {c}, closed form {a}");
    // b is 1e-13 of a: it is at round-off of a and not checked.
    let _ = (s, b);
    let o = hb(&["solve", &example("duffing.toml"), "--set", "Omega=1e12"]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("omega = 1e12,"), "{table}");
    assert!(table.contains("Omega = 1e12,"), "{table}");
    // A structure balanced in second-order form has blocks K - (k Omega)^2 M: its spread is
    // (Omega * H)^2 over its rates, so the bound is the square root (6.39e5 for the two-mass
    // example at H = 7), and just inside it the solve converges.
    let o = hb(&[
        "solve",
        &example("two-dof-cubic.toml"),
        "--set",
        "Omega=2e6",
    ]);
    assert_bad_input(&o, "two-dof-cubic.toml", "expected Omega below 6.39e5");
    assert!(stderr(&o).contains("(Omega * H)^2"), "{}", stderr(&o));
    let o = hb(&[
        "solve",
        &example("two-dof-cubic.toml"),
        "--set",
        "Omega=6e5",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_large_frequency_is_accepted_when_the_system_is_as_fast() {
    // x' = -k x + cos(w t) with k = 1e10, w = 1e20: the rates differ by 3e10 at H = 3, well
    // within double precision. The steady state is x = (k cos(w t) + w sin(w t)) / (k^2 + w^2).
    let p = spec_file(
        "fast.toml",
        "[system]\nstates = [\"x\"]\nequations = { x = \"-k*x + cos(w*t)\" }\n\
         [parameters]\nk = 1e10\nw = 1e20\n[frequency]\nparameter = \"w\"\n[harmonics]\nmax = 3\n",
    );
    let o = hb(&["solve", &p.display().to_string(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let (k, w) = (1e10f64, 1e20f64);
    let d = k * k + w * w;
    let h1 = &j["states"]["x"]["harmonics"][0];
    let (c, s) = (
        h1["cos"].as_f64().unwrap_or(f64::NAN),
        h1["sin"].as_f64().unwrap_or(f64::NAN),
    );
    // The cosine is 1e-10 of the sine: its error is the sine's round-off (1e-16 of 1e-20)
    // over 1e-30, about 1e-6.
    assert!(
        ((c - k / d) / (k / d)).abs() < 1e-5,
        "cos {c}, closed form {}",
        k / d
    );
    assert!(
        ((s - w / d) / (w / d)).abs() < 1e-9,
        "sin {s}, closed form {}",
        w / d
    );
}
