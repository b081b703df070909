//! Resource guards of the `hb` binary: a problem whose estimated memory exceeds the limit is
//! refused before anything of its size is allocated (exit 2, the estimate and the limit in
//! the message, at the spec's `[harmonics]` line); `HB_MEMORY_LIMIT` sets the limit and
//! `--force` overrides it.
//!
//! Every run has a hang watchdog (a refusal does no work, but a regression that starts
//! allocating would run for a long time): the child is killed after [`WATCHDOG`].

mod common;

use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{example, spec_path, stderr};
use serde_json::Value;

/// Generous: a refusal takes milliseconds, the forced sleigh solve well under a second.
const WATCHDOG: Duration = Duration::from_secs(120);

/// Runs `hb args` with `HB_MEMORY_LIMIT` set to `limit` (or removed), killing it after the
/// watchdog.
fn hb_limited(args: &[&str], limit: Option<&str>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_hb"));
    cmd.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    match limit {
        Some(l) => cmd.env("HB_MEMORY_LIMIT", l),
        None => cmd.env_remove("HB_MEMORY_LIMIT"),
    };
    let mut child = cmd.spawn().expect("the hb binary starts");
    let start = Instant::now();
    loop {
        match child.try_wait().expect("the child can be waited on") {
            Some(_) => break,
            None if start.elapsed() > WATCHDOG => {
                let _ = child.kill();
                panic!("hb {args:?} still running after {WATCHDOG:?}: killed");
            }
            None => std::thread::sleep(Duration::from_millis(20)),
        }
    }
    child.wait_with_output().expect("the output is read")
}

/// Exit 2 with every needle in stderr.
fn refused(o: &Output, needles: &[&str]) {
    let msg = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    for n in needles {
        assert!(msg.contains(n), "`{n}` not in: {msg}");
    }
}

const HUGE: &str = "[system]\nbuiltin = \"duffing\"\n\n[harmonics]\nmax = 100000\n";

#[test]
fn a_huge_harmonic_count_is_refused_with_the_estimate() {
    let path = spec_path("resources-huge.toml", HUGE);
    // Without HB_MEMORY_LIMIT the limit is half of the machine's memory: the estimate
    // (the sparse LU and the Jacobian of 400002 unknowns; the stability of two states is the
    // orbit's small monodromy) is terabytes.
    let o = hb_limited(&["solve", &path], None);
    refused(
        &o,
        &[
            "resources-huge.toml:5:7:",
            "the problem needs about",
            "TiB",
            "sparse LU of 400002 unknowns",
            "above the limit of",
            "lower [harmonics] max",
            "--force",
            "max = 100000",
        ],
    );
    assert!(o.stdout.is_empty(), "nothing is computed or printed");
    // Every command that builds the problem checks.
    for (command, spec) in [
        ("validate", "sleigh.toml"),
        ("sweep", "sleigh-map.toml"),
        ("target", "sleigh-target.toml"),
    ] {
        let o = hb_limited(&[command, &example(spec), "--harmonics", "90000"], None);
        refused(&o, &["--harmonics 90000: the problem needs about"]);
    }
    // `continue` also counts the points its branch keeps.
    let cont = spec_path(
        "resources-continue.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 20\n[continuation]\n\
         parameter = \"Omega\"\nfrom = 0.5\nto = 1.5\nmax_points = 100000000\n",
    );
    let o = hb_limited(&["continue", &cont], Some("1GiB"));
    refused(
        &o,
        &[
            "resources-continue.toml:9:14:",
            "branch of up to 100000000 points",
            "lower [continuation] max_points",
        ],
    );
    // `sweep` counts the results it keeps: a 100000 x 100000 map is terabytes.
    let map = spec_path(
        "resources-map.toml",
        "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 3\n[sweep]\n\
         rows = { parameter = \"F\", from = 0.1, to = 1.0, count = 100000 }\n\
         columns = { parameter = \"Omega\", from = 0.5, to = 2.0, count = 100000 }\n\
         outputs = [\"max(x)\"]\n",
    );
    let o = hb_limited(&["sweep", &map], None);
    refused(
        &o,
        &[
            "resources-map.toml:6:",
            "sweep results of 10000000000 points",
            "lower the [sweep] counts",
        ],
    );
    // A harmonic count from the flag is blamed on the flag.
    let o = hb_limited(
        &["solve", &example("duffing.toml"), "--harmonics", "90000"],
        None,
    );
    refused(
        &o,
        &[
            "--harmonics 90000: the problem needs about",
            "lower --harmonics",
        ],
    );
}

#[test]
fn a_low_limit_refuses_a_moderate_problem_and_force_runs_it() {
    let sleigh = example("sleigh.toml");
    let args = ["solve", &sleigh, "--harmonics", "2", "--json"];
    let o = hb_limited(&args, Some("2KiB"));
    refused(
        &o,
        &[
            "sleigh.toml:",
            "--harmonics 2: the problem needs about",
            "KiB",
            "above the limit of 2.0 KiB (set by HB_MEMORY_LIMIT)",
        ],
    );
    let mut forced = args.to_vec();
    forced.push("--force");
    let o = hb_limited(&forced, Some("2KiB"));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    assert_eq!(j["converged"], Value::Bool(true));
    // Fedonyuk, Tallapragada and Wang, section 4: u_c = 0.6341 (4 decimals).
    let mean = j["states"]["u"]["mean"].as_f64().unwrap_or(f64::NAN);
    assert!((mean - 0.6341).abs() < 5e-5, "u_c = {mean}");
    // A generous limit lets it run without --force.
    let o = hb_limited(&args, Some("1GiB"));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn bad_limits_and_sample_counts_are_bad_input() {
    let sleigh = example("sleigh.toml");
    for bad in ["lots", "-1G", "0", "12 parsecs"] {
        let o = hb_limited(&["solve", &sleigh], Some(bad));
        refused(
            &o,
            &["HB_MEMORY_LIMIT=", "expected a number of bytes or a size"],
        );
    }
    // A sample count above the hard bound, at its line.
    let path = spec_path(
        "resources-samples.toml",
        "[system]\nbuiltin = \"duffing\"\n\n[harmonics]\nmax = 3\nsamples = 100000000\n",
    );
    let o = hb_limited(&["solve", &path], None);
    refused(
        &o,
        &[
            "resources-samples.toml:6:11:",
            "`samples` must be at most 16777216",
        ],
    );
    // Within the bound but above the limit: the samples are blamed.
    let path = spec_path(
        "resources-many-samples.toml",
        "[system]\nbuiltin = \"duffing\"\n\n[harmonics]\nmax = 3\nsamples = 16000000\n",
    );
    let o = hb_limited(&["solve", &path], Some("100MiB"));
    refused(
        &o,
        &[
            "resources-many-samples.toml:6:11:",
            "FFT buffers of 16000000 samples",
            "lower [harmonics] samples",
        ],
    );
}

#[test]
fn a_simulation_too_long_to_hold_is_refused_at_its_key_with_the_estimate() {
    // 1e9 forcing periods of the sleigh, every sample kept for the CSV: about 1.3e11 samples.
    let long = spec_path(
        "sim-long.toml",
        "[system]\nbuiltin = \"sleigh\"\n\n[simulate]\nperiods = 1000000000\n\n[harmonics]\nmax = 2\n",
    );
    let csv = common::tmp("sim-long.csv").display().to_string();
    let o = hb_limited(&["simulate", &long, "--out", &csv], None);
    refused(
        &o,
        &[
            "sim-long.toml:5:11",
            "1.280e11 samples",
            "lower [simulate] periods",
        ],
    );
    // The same through --periods, and for validate.
    let o = hb_limited(
        &[
            "simulate",
            &example("sleigh.toml"),
            "--periods",
            "1000000000",
            "--plot",
            "s.svg",
        ],
        None,
    );
    refused(&o, &["--periods 1000000000: ", "lower --periods"]);
    let o = hb_limited(
        &["validate", &long, "--harmonics", "2", "--plot", "v.svg"],
        None,
    );
    refused(&o, &["sim-long.toml:5:11"]);
    // Without a file of samples only the last periods are held, but the work is refused:
    // 1.28e11 samples to compute, above the bound of 1e8.
    let o = hb_limited(&["simulate", &long], None);
    refused(
        &o,
        &[
            "sim-long.toml:5:11",
            "compute about 1.280e11 samples, above the bound",
        ],
    );
    // An autonomous span of 1e300: refused at `span`.
    let span = spec_path(
        "sim-span.toml",
        "[system]\nbuiltin = \"van_der_pol\"\n\n[simulate]\nspan = 1e300\n\n[harmonics]\nmax = 2\n",
    );
    let o = hb_limited(&["simulate", &span], None);
    refused(&o, &["sim-span.toml:5:8", "lower [simulate] span"]);
}

#[test]
fn a_simulation_keeps_only_the_samples_its_output_needs_and_force_overrides() {
    // 2000 periods at 128 samples: 256,001 samples of 6 values (about 22 MiB) when every
    // sample is kept for --out FILE.csv; 257 without a file of samples.
    let spec = spec_path(
        "sim-keep.toml",
        "[system]\nbuiltin = \"sleigh\"\n\n[simulate]\nperiods = 2000\n\n[harmonics]\nmax = 2\n",
    );
    let csv = common::tmp("sim-keep.csv").display().to_string();
    let o = hb_limited(&["simulate", &spec, "--out", &csv], Some("1MiB"));
    refused(&o, &["sim-keep.toml:5:11", "above the limit of 1.0 MiB"]);
    let kept_all = hb_limited(
        &["simulate", &spec, "--json", "--out", &csv, "--force"],
        Some("1MiB"),
    );
    assert_eq!(kept_all.status.code(), Some(0), "{}", stderr(&kept_all));
    let last_only = hb_limited(&["simulate", &spec, "--json"], Some("1MiB"));
    assert_eq!(last_only.status.code(), Some(0), "{}", stderr(&last_only));
    // The CSV has every sample; both runs measure the same last period (chunked integration
    // agrees with one piece to the integrator's tolerance).
    let lines = std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count());
    assert_eq!(lines, 1 + 2000 * 128 + 1);
    let (a, b): (Value, Value) = (common::json(&kept_all), common::json(&last_only));
    let v = |j: &Value| j["outputs"]["v_net"].as_f64().unwrap_or(f64::NAN);
    assert!((v(&a) - v(&b)).abs() < 1e-9, "{} against {}", v(&a), v(&b));
}

#[test]
fn a_solve_without_stability_does_not_need_the_hill_eigenproblem() {
    // The 40-dof beam at H = 5: Hill's dense eigenproblem on the first-order view (880
    // unknowns) is most of the estimate; `[solve] stability = false` drops it.
    let text = std::fs::read_to_string(example("beam.toml"))
        .unwrap()
        .replace("\"beam-M.mtx\"", &format!("{:?}", example("beam-M.mtx")))
        .replace("\"beam-K.mtx\"", &format!("{:?}", example("beam-K.mtx")));
    let with = spec_path("beam-stability.toml", &text);
    let o = hb_limited(&["solve", &with], Some("50MB"));
    refused(
        &o,
        &["Hill eigenproblem of 880 unknowns", "above the limit"],
    );
    let without = spec_path(
        "beam-no-stability.toml",
        &format!("{text}\n[solve]\nstability = false\n"),
    );
    let o = hb_limited(&["solve", &without, "--json"], Some("50MB"));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["converged"], true);
    assert!(j["stability"].is_null());
}
