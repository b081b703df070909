//! `hb target` (the inverse problem, one goal and two) and `hb sweep` (control maps; shards
//! and merging in cli_sweep.rs),
//! run as the binary.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

use common::{hb_at_root as hb, json, num, sleigh_v_net_by_shooting, stderr, stdout};

/// A scratch directory for this test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hb-cli-target-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

/// The harmonic `k` of state `s` as (cos, sin).
fn harmonic(j: &Value, s: &str, k: u64) -> (f64, f64) {
    let h = j["states"][s]["harmonics"]
        .as_array()
        .and_then(|hs| hs.iter().find(|h| h["k"].as_u64() == Some(k)))
        .unwrap_or_else(|| panic!("no harmonic {k} of {s}"));
    (num(&h["cos"]), num(&h["sin"]))
}

#[test]
fn the_paper_feedforward_torque_is_found() {
    let o = hb(&[
        "target",
        "examples/sleigh.toml",
        "--harmonics",
        "2",
        "--free",
        "A",
        "--output",
        "v_net",
        "--value",
        "0.2",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["converged"], true);
    assert!(
        j["iterations"].as_u64().is_some_and(|n| n <= 6),
        "{}",
        j["iterations"]
    );
    let t = &j["target"];
    assert_eq!(t["free"], "A");
    assert_eq!(t["output"], "v_net");
    assert_eq!(num(&t["goal"]), 0.2);
    let a = num(&t["value"]);
    assert!((a.abs() - 1.1403).abs() < 5e-5, "A = {a}");
    assert_eq!(num(&j["parameters"]["A"]), a);
    assert!((num(&j["outputs"]["v_net"]) - 0.2).abs() < 1e-10);
    // The paper's (u_c, A_u, B_u, A_w, B_w) for A = -1.1403; A > 0 is the mirror, w negated.
    let mirror = if a > 0.0 { -1.0 } else { 1.0 };
    let (b_u, a_u) = harmonic(&j, "u", 2);
    let (b_w, a_w) = harmonic(&j, "w", 1);
    let ours = [
        num(&j["states"]["u"]["mean"]),
        a_u,
        b_u,
        mirror * a_w,
        mirror * b_w,
    ];
    let paper = [0.2106, 0.0466, 0.0208, -0.0400, 0.4571];
    for (x, p) in ours.iter().zip(paper) {
        // The paper truncates to four decimals.
        assert!((x - p).abs() < 1e-4, "{ours:?} vs the paper's {paper:?}");
    }
}

#[test]
fn the_target_table_ends_with_the_target_line() {
    let o = hb(&["target", "examples/sleigh-target.toml"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.starts_with("sleigh: converged after"), "{text}");
    // `target: A = <A> gives v_net = <v> (goal 0.2)`, the last line: the paper's A = -1.1403
    // (four decimals) and the goal met to the table's six decimals.
    let last = text.lines().last().unwrap_or_default();
    let words: Vec<&str> = last.split_whitespace().collect();
    assert_eq!(
        (words[0], words[1], words[4], words[5], words[8], words[9]),
        ("target:", "A", "gives", "v_net", "(goal", "0.2)"),
        "{last}"
    );
    let a: f64 = words[3].parse().unwrap_or(f64::NAN);
    let v: f64 = words[7].parse().unwrap_or(f64::NAN);
    assert!((a + 1.1403).abs() < 5e-5, "{last}");
    assert!((v - 0.2).abs() <= 5e-7, "{last}");
}

#[test]
fn two_goals_are_met_and_the_simulation_agrees() {
    let o = hb(&[
        "target",
        "examples/sleigh.toml",
        "--harmonics",
        "12",
        "--free",
        "A",
        "--free",
        "Omega",
        "--output",
        "v_net",
        "--output",
        "amplitude(w)",
        "--value",
        "0.33",
        "--value",
        "0.6",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["converged"], true);
    let t = &j["target"];
    assert_eq!(t["free"], serde_json::json!(["A", "Omega"]));
    assert_eq!(t["output"], serde_json::json!(["v_net", "amplitude(w)"]));
    let (a, omega) = (num(&t["value"][0]), num(&t["value"][1]));
    for (k, goal) in [0.33, 0.6].into_iter().enumerate() {
        assert_eq!(num(&t["goal"][k]), goal);
        assert!((num(&t["reached"][k]) - goal).abs() < 1e-9, "{t}");
    }
    let (c, s) = harmonic(&j, "w", 1);
    assert!((c.hypot(s) - 0.6).abs() < 1e-9);
    assert!((num(&j["frequency"]) - omega).abs() < 1e-15);
    // The simulation at the found A and Omega settles on the same speed and amplitude.
    let sim = hb(&[
        "simulate",
        "examples/sleigh.toml",
        "--set",
        &format!("A={a:?}"),
        "--set",
        &format!("Omega={omega:?}"),
        "--json",
    ]);
    assert_eq!(sim.status.code(), Some(0), "{}", stderr(&sim));
    let sj = json(&sim);
    let v = num(&sj["outputs"]["v_net"]);
    assert!((v - 0.33).abs() < 1e-6, "simulated v_net = {v}");
    let w1 = sj["last_period"]["w"]["harmonics"]
        .as_array()
        .and_then(|hs| hs.iter().find(|h| h["k"].as_u64() == Some(1)))
        .map(|h| num(&h["amplitude"]))
        .unwrap_or(f64::NAN);
    assert!((w1 - 0.6).abs() < 1e-5, "simulated amplitude(w) = {w1}");
}

#[test]
fn at_a_converged_h_the_simulated_speed_is_the_goal() {
    let o = hb(&[
        "target",
        "examples/sleigh-target.toml",
        "--harmonics",
        "12",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let a = num(&json(&o)["target"]["value"]);
    // The reference: the A whose periodic orbit by shooting has v_net = 0.2, by a secant on
    // the shooting v_net (hb-core's time module, independent of HB).
    let g = |a: f64| sleigh_v_net_by_shooting(a, 1.0) - 0.2;
    let reference = secant(&g, -1.14, -1.141);
    assert!(
        (a - reference).abs() < 1e-6,
        "A = {a}, shooting {reference}"
    );
    let sim = hb(&[
        "simulate",
        "examples/sleigh.toml",
        "--set",
        &format!("A={a:?}"),
        "--json",
    ]);
    assert_eq!(sim.status.code(), Some(0), "{}", stderr(&sim));
    let v = num(&json(&sim)["outputs"]["v_net"]);
    assert!((v - 0.2).abs() < 1e-7, "simulated v_net = {v}");
}

#[test]
fn an_unreachable_goal_reports_the_closest_value() {
    let o = hb(&["target", "examples/sleigh-target.toml", "--value", "5"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains(
            "v_net = 5 is out of reach for A in [-10, 10]: the closest reachable value is"
        ),
        "{err}"
    );
    assert!(err.contains("(seen range "), "{err}");
    assert!(stdout(&o).contains("is out of reach"), "{}", stdout(&o));
    assert!(!err.contains("panicked"));

    let o = hb(&[
        "target",
        "examples/sleigh-target.toml",
        "--value",
        "5",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let j = json(&o);
    assert_eq!(j["converged"], false);
    let c = &j["closest"];
    assert_eq!(c["free"], "A");
    assert_eq!(c["range"], serde_json::json!([-10.0, 10.0]));
    let (value, seen) = (num(&c["value"]), [num(&c["seen"][0]), num(&c["seen"][1])]);
    assert!(seen[0] <= value && value == seen[1], "{c}");
    // The closest value is the v_net of the orbit at the reported A: a solve there gives it,
    // and the orbit by shooting there agrees to the truncation of the spec's H = 2 (1.2e-2
    // at this A = 5.7, where the motion is far from the paper's two-harmonic ansatz; 3e-4 at
    // A = 2). How close that A is to the true maximum is a known limit
    // (docs/reliability.md); tests/target.rs holds it to 1e-3 of direct solves.
    let at = num(&c["parameter"]);
    let solve = hb(&[
        "solve",
        "examples/sleigh-target.toml",
        "--set",
        &format!("A={at:?}"),
        "--json",
    ]);
    assert_eq!(solve.status.code(), Some(0), "{}", stderr(&solve));
    let direct = num(&json(&solve)["outputs"]["v_net"]);
    assert!(
        (value - direct).abs() < 1e-9,
        "closest {value}, solve at A = {at}: {direct}"
    );
    let reference = sleigh_v_net_by_shooting(at, 1.0);
    assert!(
        (value - reference).abs() < 2e-2,
        "closest {value} at A = {at}, shooting {reference}"
    );
}

/// The root of `g` by the secant method from `a` and `b`.
fn secant(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let (mut ga, mut gb) = (g(a), g(b));
    for _ in 0..20 {
        if gb.abs() < 1e-13 || (b - a).abs() < 1e-14 {
            break;
        }
        let c = b - gb * (b - a) / (gb - ga);
        (a, ga) = (b, gb);
        b = c;
        gb = g(b);
    }
    b
}

#[test]
fn a_frequency_that_newton_pushes_off_the_axis_is_a_numerical_failure_not_bad_input() {
    // The guess 1e-300 is acceptable (positive; the forward problem solves there), but the
    // first Newton iteration on the bordered system steps below zero: exit 1, naming the
    // stage, where it used to be exit 2 as if the spec were wrong.
    let dir = scratch("off-axis");
    let spec = |guess: &str| {
        format!(
            "[system]\nbuiltin = \"duffing\"\n\n[harmonics]\nmax = 3\n\n[target]\n\
             free = \"Omega\"\noutput = \"amplitude(x)\"\nvalue = 1.5\nguess = {guess}\n"
        )
    };
    let tiny = write_spec(&dir, "tiny.toml", &spec("1e-300"));
    let o = hb(&["target", &tiny]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(
            "numerical failure: Newton on the bordered system, iteration 1: the base \
             frequency left the positive axis"
        ),
        "{err}"
    );
    assert!(!err.contains("invalid input"), "{err}");
    // The same flags through --set on an example.
    let o = hb(&[
        "target",
        "examples/duffing.toml",
        "--free",
        "Omega",
        "--output",
        "amplitude(x)",
        "--value",
        "1.5",
        "--set",
        "Omega=1e-300",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("Newton on the bordered system, iteration 1"));
    // A guess that is not a frequency at all stays bad input, refused at its position.
    let negative = write_spec(&dir, "negative.toml", &spec("-1"));
    let o = hb(&["target", &negative]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(
            "negative.toml:11:9: `guess` for `Omega` must be positive: it is the base \
             frequency, got -1"
        ),
        "{err}"
    );
}

fn write_spec(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("the spec is written");
    p.display().to_string()
}

const SLEIGH: &str = "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nmax = 2\n";

/// `hb COMMAND` on [`SLEIGH`] plus `section`, written to `dir/name`: exit 2 with `message`
/// at `name` + `location`.
fn assert_bad_section(
    dir: &Path,
    command: &str,
    name: &str,
    section: &str,
    message: &str,
    location: &str,
) -> Output {
    let path = write_spec(dir, name, &format!("{SLEIGH}{section}"));
    let o = hb(&[command, &path]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{section}: {err}");
    assert!(err.contains(message), "{section}: {err}");
    assert!(
        err.contains(&format!("{name}{location}")),
        "{section}: {err}"
    );
    o
}

#[test]
fn bad_targets_are_bad_input_with_a_location() {
    let dir = scratch("bad-target");
    let cases: &[(&str, &str, &str)] = &[
        (
            "[target]\nfree = [\"A\", \"Omega\"]\noutput = [\"v_net\"]\nvalue = [0.3, 0.6]\n",
            "`output` has 1 entry but `free` has 2 entries",
            ":7:10:",
        ),
        (
            "[target]\nfree = [\"A\", \"Omega\"]\noutput = [\"v_net\", \"amplitude(q)\"]\nvalue = [0.3, 0.6]\n",
            "system `sleigh` has no output `amplitude(q)`",
            ":7:20:",
        ),
        (
            "[target]\nfree = [\"A\", \"A\"]\noutput = [\"v_net\", \"amplitude(w)\"]\nvalue = [0.3, 0.6]\n",
            "parameter `A` is freed twice",
            ":6:14:",
        ),
        (
            "[target]\nfree = \"A\"\noutput = \"v_net\"\nvalue = 0.3\nrange = [3, 1]\n",
            "`range` must be [a, b] with a < b",
            ":9:9:",
        ),
        (
            "[target]\nfree = \"A\"\noutput = \"v_net\"\nvalue = 0.3\nguess = [1, 2]\n",
            "`guess` has 2 entries but `free` has 1 entry",
            ":9:9:",
        ),
    ];
    for (n, (section, message, location)) in cases.iter().enumerate() {
        let name = format!("t{n}.toml");
        assert_bad_section(&dir, "target", &name, section, message, location);
    }
    // Flags of unequal counts.
    let o = hb(&[
        "target",
        "examples/sleigh.toml",
        "--free",
        "A",
        "--free",
        "Omega",
        "--output",
        "v_net",
        "--value",
        "0.2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--output is given 1 time but --free is given 2 times"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_one_parameter_sweep_prints_csv_json_and_a_plot() {
    let dir = scratch("line");
    let spec = write_spec(
        &dir,
        "line.toml",
        &format!(
            "{SLEIGH}[sweep]\nrows = {{ parameter = \"A\", from = 0.5, to = 2.5, count = 5 }}\n\
             outputs = [\"v_net\", \"harmonic(w, 1)\"]\n"
        ),
    );
    let o = hb(&["sweep", &spec]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines[0].starts_with("# hb map fingerprint=") && lines[0].ends_with(" rows=5 columns=1"),
        "{text}"
    );
    assert_eq!(lines[1], "row,col,A,converged,v_net,\"harmonic(w, 1)\"");
    assert_eq!(lines.len(), 7);
    assert!(lines[2].starts_with("0,0,0.5,true,"), "{text}");
    let plot = dir.join("line.svg");
    let o = hb(&[
        "sweep",
        &spec,
        "--json",
        "--plot",
        &plot.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["rows"]["parameter"], "A");
    assert_eq!(j["columns"], Value::Null);
    assert_eq!(j["points"].as_array().map(Vec::len), Some(5));
    // The middle point, A = 1.5, against the orbit by shooting, to the truncation of H = 2.
    assert_eq!(
        num(&j["points"][2]["parameters"]["A"]),
        1.5,
        "{}",
        j["points"][2]
    );
    let v = num(&j["points"][2]["outputs"]["v_net"]);
    let reference = sleigh_v_net_by_shooting(1.5, 1.0);
    assert!(
        (v - reference).abs() < 1e-3,
        "v_net {v}, shooting {reference}"
    );
    assert!(std::fs::metadata(&plot).is_ok_and(|m| m.len() > 100));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_heat_map_is_drawn_for_two_parameters() {
    let dir = scratch("heat");
    let spec = write_spec(
        &dir,
        "heat.toml",
        &format!(
            "{SLEIGH}[sweep]\nrows = {{ parameter = \"A\", from = 0.5, to = 2.5, count = 4 }}\n\
             columns = {{ parameter = \"Omega\", from = 0.5, to = 2.0, count = 3 }}\n\
             outputs = [\"v_net\"]\n"
        ),
    );
    // The unsharded map: its rows 1 and 3 are what shard 1/2 must hold, value for value.
    let whole = hb(&["sweep", &spec]);
    assert_eq!(whole.status.code(), Some(0), "{}", stderr(&whole));
    let whole = stdout(&whole);
    let odd_rows: Vec<&str> = whole
        .lines()
        .skip(2)
        .filter(|l| l.starts_with("1,") || l.starts_with("3,"))
        .collect();
    assert_eq!(odd_rows.len(), 6, "{whole}");
    for ext in ["svg", "png"] {
        let plot = dir.join(format!("heat.{ext}"));
        let o = hb(&[
            "sweep",
            &spec,
            "--shard",
            "1/2",
            "--plot",
            &plot.display().to_string(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        // The map's line, the header, and the rows 1 and 3 of shard 1/2 only.
        let text = stdout(&o);
        assert!(
            text.starts_with("# hb map ")
                && text
                    .lines()
                    .next()
                    .is_some_and(|l| l.ends_with("shard=1/2")),
            "{text}"
        );
        let rows: Vec<&str> = text.lines().skip(2).collect();
        assert_eq!(rows, odd_rows, "{text}");
        assert!(std::fs::metadata(&plot).is_ok_and(|m| m.len() > 100));
    }
    // The rows of the other shard are grey.
    let svg = std::fs::read_to_string(dir.join("heat.svg")).unwrap_or_default();
    assert!(svg.contains("not converged"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_sweeps_are_bad_input_with_a_location() {
    let dir = scratch("bad-sweep");
    let rows = "rows = { parameter = \"A\", from = 0.5, to = 2.5, count = 5 }\n";
    let cases: Vec<(String, &str, &str)> = vec![
        (
            format!("[sweep]\n{rows}outputs = [\"v_net\"]\nsteps = 3\n"),
            "unknown field `steps`",
            ":8:1:",
        ),
        (
            "[sweep]\nrows = { parameter = \"A\", from = 0.5, to = 2.5, count = 0 }\noutputs = [\"v_net\"]\n".into(),
            "`count` must be between 1 and",
            ":6:57:",
        ),
        (
            "[sweep]\nrows = { parameter = \"B\", from = 0.5, to = 2.5, count = 5 }\noutputs = [\"v_net\"]\n".into(),
            "system `sleigh` has no parameter `B`",
            ":6:22:",
        ),
        (
            format!("[sweep]\n{rows}outputs = [\"v_net\", \"speed\"]\n"),
            "system `sleigh` has no output `speed`",
            ":7:21:",
        ),
        (
            format!("[sweep]\n{rows}outputs = []\n"),
            "`outputs` must name at least one output",
            ":7:11:",
        ),
        (
            format!("[sweep]\n{rows}columns = {{ parameter = \"Omega\", from = 0.0, to = 2, count = 3 }}\noutputs = [\"v_net\"]\n"),
            "`from` must be positive: `Omega` is the base frequency",
            ":7:41:",
        ),
        (
            format!("[sweep]\n{rows}columns = {{ parameter = \"A\", from = 1, to = 2, count = 3 }}\noutputs = [\"v_net\"]\n"),
            "`columns` sweeps `A` like `rows`",
            ":7:25:",
        ),
        (
            "[sweep]\noutputs = [\"v_net\"]\n".into(),
            "missing field `rows`",
            ":5:1:",
        ),
    ];
    for (n, (section, message, location)) in cases.iter().enumerate() {
        let name = format!("s{n}.toml");
        let o = assert_bad_section(&dir, "sweep", &name, section, message, location);
        assert!(stdout(&o).is_empty());
    }
    // No [sweep] at all, and shards out of range.
    let o = hb(&["sweep", "examples/sleigh.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no [sweep] section"), "{}", stderr(&o));
    // Nothing to point at: no caret under whatever line (a comment) happens to come first.
    assert!(!stderr(&o).contains('^'), "{}", stderr(&o));
    for shard in ["2/2", "0/0", "a/2", "1"] {
        let o = hb(&["sweep", "examples/sleigh-map.toml", "--shard", shard]);
        assert_eq!(o.status.code(), Some(2), "--shard {shard}");
        assert!(stderr(&o).contains("i/n"), "{}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
