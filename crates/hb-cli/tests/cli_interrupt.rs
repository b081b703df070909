//! Interrupted runs lose nothing: `hb continue` and `hb sweep` stopped midway by SIGINT,
//! SIGTERM or SIGHUP (exit 128 + the signal, files complete, the summary and `--out
//! FILE.json` written) or SIGKILL (a torn last line at worst) keep every point flushed before
//! the signal, and `--resume` completes the branch or map with exactly the points of an
//! uninterrupted run (byte-for-byte the same CSV).
//!
//! The signals are raised by the run itself after its N-th point or row, through the test
//! hook `HB_TEST_INTERRUPT=SIGNAL:N` of the binary (see docs/reliability.md): where the
//! signal lands does not depend on the machine's speed.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{json, spec_path, stderr, stdout, tmp};

/// A Duffing response curve with a small fixed step: about a thousand points with stability
/// and both folds.
const BRANCH: &str = r#"
[system]
builtin = "duffing"

[harmonics]
max = 5

[continuation]
parameter = "Omega"
from = 0.5
to = 2.5
step = 0.02
max_step = 0.02
"#;

/// A sleigh control map of 40 rows of 30 points.
const MAP: &str = r#"
[system]
builtin = "sleigh"

[parameters]
A = 1.0
Omega = 1.0

[harmonics]
max = 8

[sweep]
rows = { parameter = "A", from = 0.2, to = 3.0, count = 40 }
columns = { parameter = "Omega", from = 0.3, to = 2.5, count = 30 }
outputs = ["v_net", "amplitude(w)"]
"#;

/// Runs `hb args`, raising `signal` (`INT`, `TERM`, `HUP`, `KILL`) after the `n`-th point or
/// row.
fn hb_interrupted(signal: &str, n: usize, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hb"))
        .args(args)
        .env("HB_TEST_INTERRUPT", format!("{signal}:{n}"))
        .output()
        .expect("hb runs")
}

/// The complete lines of a map or branch CSV (a torn last line, without its newline,
/// dropped), after the map's first line if there is one, each checked to have the header's
/// number of fields, every field empty, a boolean or a number.
fn complete_rows(path: &Path) -> (String, Vec<String>) {
    let text = std::fs::read_to_string(path).expect("the CSV exists");
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let mut lines = text[..complete]
        .lines()
        .skip_while(|l| l.starts_with("# hb map"));
    let header = lines.next().expect("a header").to_string();
    let width = header.split(',').count();
    let rows: Vec<String> = lines.map(str::to_string).collect();
    for r in &rows {
        let cells: Vec<&str> = r.split(',').collect();
        assert_eq!(cells.len(), width, "row `{r}` against header `{header}`");
        for c in cells {
            assert!(
                c.is_empty() || c == "true" || c == "false" || c.parse::<f64>().is_ok(),
                "`{c}` in `{r}`"
            );
        }
    }
    (header, rows)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).expect("the file exists")
}

fn cut_last_bytes(path: &Path, n: usize) {
    let text = read(path);
    std::fs::write(path, &text.as_bytes()[..text.len() - n]).expect("the file is cut");
}

#[test]
fn an_interrupted_branch_resumes_to_the_uninterrupted_branch() {
    let spec = spec_path("interrupt-branch.toml", BRANCH);
    let whole_csv = tmp("branch-whole.csv");
    let whole = common::hb(&[
        "continue",
        &spec,
        "--json",
        "--out",
        &whole_csv.display().to_string(),
    ]);
    assert_eq!(whole.status.code(), Some(0), "{}", stderr(&whole));
    let whole_json = json(&whole);
    let (_, whole_rows) = complete_rows(&whole_csv);
    assert!(whole_rows.len() > 500, "{} points", whole_rows.len());
    assert_eq!(whole_json["end"]["reason"], "reached_end");
    assert_eq!(whole_json["events"].as_array().map(Vec::len), Some(2));

    // SIGINT midway: exit 130, every point written so far intact, the JSON of those points.
    let csv = tmp("branch-int.csv");
    let out = csv.display().to_string();
    let _ = std::fs::remove_file(&csv);
    let o = hb_interrupted("INT", 200, &["continue", &spec, "--json", "--out", &out]);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    let (_, rows) = complete_rows(&csv);
    assert!(
        read(&csv).ends_with('\n'),
        "an interrupted run leaves no torn line"
    );
    // The run stops after the point at which the signal arrived.
    assert_eq!(rows.len(), 200);
    assert_eq!(rows[..], whole_rows[..rows.len()]);
    let part = json(&o);
    assert_eq!(part["end"]["reason"], "interrupted");
    let points = part["points"].as_array().expect("points");
    assert_eq!(points.len(), rows.len());
    assert_eq!(
        points[..],
        whole_json["points"].as_array().expect("points")[..rows.len()]
    );

    // --resume completes it: the same CSV byte for byte, the same points and events.
    let r = common::hb(&["continue", &spec, "--json", "--out", &out, "--resume"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert_eq!(read(&csv), read(&whole_csv));
    let resumed = json(&r);
    assert_eq!(resumed["points"], whole_json["points"]);
    assert_eq!(resumed["events"], whole_json["events"]);
    assert_eq!(resumed["end"]["reason"], "reached_end");

    // SIGKILL midway, then a torn last line (as a kill in the middle of a write leaves it):
    // the complete rows are intact, the torn record is dropped, and --resume completes it.
    let _ = std::fs::remove_file(&csv);
    let o = hb_interrupted("KILL", 200, &["continue", &spec, "--out", &out]);
    assert_eq!(o.status.code(), None, "killed by a signal");
    let (_, rows) = complete_rows(&csv);
    assert_eq!(rows.len(), 200);
    assert_eq!(rows[..], whole_rows[..rows.len()]);
    let journal = tmp("branch-int.csv.journal");
    cut_last_bytes(&journal, 25);
    cut_last_bytes(&csv, 9);
    let (_, rows) = complete_rows(&csv);
    assert_eq!(rows[..], whole_rows[..rows.len()]);
    let r = common::hb(&["continue", &spec, "--out", &out, "--resume"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(stderr(&r).contains("torn"), "{}", stderr(&r));
    assert_eq!(read(&csv), read(&whole_csv));

    // Resuming a finished branch computes nothing and changes nothing.
    let again = common::hb(&["continue", &spec, "--out", &out, "--resume"]);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    assert_eq!(read(&csv), read(&whole_csv));
}

#[test]
fn resume_refuses_a_changed_spec_or_a_missing_journal() {
    let spec = spec_path(
        "interrupt-short.toml",
        &BRANCH.replace("to = 2.5", "to = 0.6"),
    );
    let csv = tmp("branch-short.csv");
    let out = csv.display().to_string();
    let o = common::hb(&["continue", &spec, "--out", &out]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let changed = common::hb(&[
        "continue", &spec, "--out", &out, "--resume", "--set", "F=0.6",
    ]);
    common::assert_bad_input(&changed, "another spec");
    let missing = tmp("never-written.csv").display().to_string();
    let o = common::hb(&["continue", &spec, "--out", &missing, "--resume"]);
    common::assert_bad_input(&o, "no journal");
    let o = common::hb(&["continue", &spec, "--resume"]);
    common::assert_bad_input(&o, "--resume needs --out");
}

#[test]
fn an_interrupted_sweep_resumes_to_the_uninterrupted_map() {
    let spec = spec_path("interrupt-map.toml", MAP);
    let whole_csv = tmp("map-whole.csv");
    let whole = common::hb(&["sweep", &spec, "--out", &whole_csv.display().to_string()]);
    assert_eq!(whole.status.code(), Some(0), "{}", stderr(&whole));
    let (_, whole_rows) = complete_rows(&whole_csv);
    assert_eq!(whole_rows.len(), 40 * 30);

    let csv = tmp("map-int.csv");
    let out = csv.display().to_string();
    let _ = std::fs::remove_file(&csv);
    let o = hb_interrupted("INT", 4, &["sweep", &spec, "--out", &out]);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let (_, rows) = complete_rows(&csv);
    assert!(rows.len() >= 4 * 30 && rows.len() < whole_rows.len());
    assert_eq!(rows.len() % 30, 0, "only whole rows are kept");
    // Every point written is the uninterrupted run's.
    for r in &rows {
        assert!(whole_rows.contains(r), "{r}");
    }

    let r = common::hb(&["sweep", &spec, "--out", &out, "--resume"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert_eq!(read(&csv), read(&whole_csv));

    // SIGKILL, then a row cut short by a torn line: the whole rows stay, the rest is redone.
    let _ = std::fs::remove_file(&csv);
    let o = hb_interrupted("KILL", 4, &["sweep", &spec, "--out", &out]);
    assert_eq!(o.status.code(), None, "killed by a signal");
    assert!(complete_rows(&csv).1.len() >= 4 * 30);
    cut_last_bytes(&csv, 40);
    let r = common::hb(&["sweep", &spec, "--out", &out, "--resume"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(stderr(&r).contains("dropped"), "{}", stderr(&r));
    assert_eq!(read(&csv), read(&whole_csv));
}

#[test]
fn sigterm_and_sighup_end_like_ctrl_c_with_128_plus_the_signal() {
    // SIGTERM on a branch: exit 143, the summary on stdout, --out FILE.json complete with
    // the points so far, the hint to resume.
    let spec = spec_path("interrupt-term.toml", BRANCH);
    let out = tmp("branch-term.json");
    let _ = std::fs::remove_file(&out);
    let o = hb_interrupted(
        "TERM",
        50,
        &["continue", &spec, "--out", &out.display().to_string()],
    );
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("SIGTERM") && stderr(&o).contains("--resume"),
        "{}",
        stderr(&o)
    );
    assert!(
        stdout(&o).contains("Omega"),
        "the summary table: {}",
        stdout(&o)
    );
    let written: serde_json::Value =
        serde_json::from_str(&read(&out)).expect("the JSON file is complete");
    assert_eq!(written["end"]["reason"], "interrupted");
    assert_eq!(written["points"].as_array().map(Vec::len), Some(50));

    // SIGHUP on a map: exit 129, the summary, only whole rows in the CSV.
    let spec = spec_path("interrupt-hup.toml", MAP);
    let csv = tmp("map-hup.csv");
    let _ = std::fs::remove_file(&csv);
    let o = hb_interrupted(
        "HUP",
        3,
        &["sweep", &spec, "--out", &csv.display().to_string()],
    );
    assert_eq!(o.status.code(), Some(129), "{}", stderr(&o));
    assert!(stdout(&o).contains("written to"), "{}", stdout(&o));
    let (_, rows) = complete_rows(&csv);
    assert!(
        rows.len() >= 3 * 30 && rows.len() % 30 == 0,
        "{} lines",
        rows.len()
    );
}
