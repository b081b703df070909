//! What a new user meets first: the sleigh's table in the paper's notation, `--plot` saying
//! what it wrote (and the solve plot naming the system), and the small messages (a hint for
//! `x**3`, no `-0.0000000000`).

mod common;

use common::{example, hb, spec_path, stderr, stdout, tmp};

#[test]
fn the_sleighs_table_names_the_papers_coefficients() {
    let o = hb(&["solve", &example("sleigh.toml"), "--harmonics", "2"]);
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    // The paper's ansatz (11)-(12) at its Table values: (u_c, A_u, B_u, A_w, B_w) =
    // (0.6341, 0.1103, 0.1071, 0.2069, -0.7689).
    for (name, value) in [
        ("u_c", 0.6341),
        ("A_u", 0.1103),
        ("B_u", 0.1071),
        ("A_w", 0.2069),
        ("B_w", -0.7689),
    ] {
        let at = out
            .find(&format!("{name} = "))
            .unwrap_or_else(|| panic!("no {name} in\n{out}"));
        let shown: f64 = out[at + name.len() + 3..]
            .split_whitespace()
            .next()
            .and_then(|v| v.parse().ok())
            .unwrap();
        assert!(
            (shown - value).abs() < 6e-5,
            "{name} = {shown}, paper {value}"
        );
    }
    // A system without names: plain numbers in its harmonic rows and mean.
    let out = stdout(&hb(&["solve", &example("duffing.toml")]));
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()) && l.starts_with("  "))
        .collect();
    assert!(!rows.is_empty(), "{out}");
    assert!(rows.iter().all(|l| !l.contains('=')), "{out}");
    assert!(out.contains("state x  mean "), "{out}");
}

#[test]
fn plots_say_what_they_wrote_and_the_solve_plot_names_the_system() {
    let path = tmp("first-contact-orbit.svg");
    let _ = std::fs::remove_file(&path);
    let p = path.display().to_string();
    let o = hb(&["solve", &example("duffing.toml"), "--plot", &p]);
    assert_eq!(o.status.code(), Some(0));
    let err = stderr(&o);
    assert!(err.contains(&format!("plot written to {p}")), "{err}");
    assert!(err.contains("duffing: periodic orbit"), "{err}");
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.contains("duffing: periodic orbit (one period)"));
    assert!(svg.contains("duffing: phase plane (x, v)"));
    // The table on stdout is untouched by the message.
    assert!(!stdout(&o).contains("plot written"));
}

#[test]
fn python_powers_get_a_hint() {
    let path = spec_path(
        "python-power.toml",
        "[system]\nstates = [\"x\", \"v\"]\nequations = { x = \"v\", v = \"-x**3\" }\n\
         [frequency]\nautonomous = true\n[harmonics]\nmax = 3\n",
    );
    let o = hb(&["solve", &path]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("powers are written `^`: `x^3`, not `x**3`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn round_off_prints_no_negative_zero() {
    // Duffing's odd orbit has means at round-off (~1e-17), which printed as -0.0000000000.
    let o = hb(&[
        "validate",
        &example("duffing-user.toml"),
        "--harmonics",
        "15",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains(" 0.0000000000"), "{out}");
    assert!(!out.contains("-0.0000000000"), "{out}");
}
