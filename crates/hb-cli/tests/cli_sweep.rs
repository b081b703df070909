//! `hb sweep` maps and `hb merge`: the map's fingerprint (spec text, `--set`, `--harmonics`)
//! on its first line, `--resume` refusing a map of other flags or another spec, shards merged
//! into the unsharded run's file byte for byte, shards of different maps refused with the file
//! and line; and the rules for the files a command writes (an output that is an input, a
//! symbolic link, a second run on the same output).

mod common;

use std::path::{Path, PathBuf};

use common::{assert_bad_input, hb, spec_path, stderr, tmp};

/// A small sleigh map: 7 rows of 4 points.
const MAP: &str = r#"
[system]
builtin = "sleigh"

[parameters]
A = 1.0
Omega = 1.0

[harmonics]
max = 2

[sweep]
rows = { parameter = "A", from = 0.5, to = 2.5, count = 7 }
columns = { parameter = "Omega", from = 0.5, to = 2.0, count = 4 }
outputs = ["v_net", "amplitude(w)"]
"#;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).expect("the file exists")
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// Runs `hb sweep spec --out path extra...` and expects exit 0.
fn sweep(spec: &str, path: &Path, extra: &[&str]) {
    let mut args = vec!["sweep", spec, "--out"];
    let out = s(path);
    args.push(&out);
    args.extend_from_slice(extra);
    let o = hb(&args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
}

fn shard_path(name: &str, i: usize) -> PathBuf {
    tmp(&format!("{name}-part{i}.csv"))
}

#[test]
fn shards_merge_into_the_unsharded_file_byte_for_byte() {
    let spec = spec_path("merge-map.toml", MAP);
    let whole = tmp("merge-whole.csv");
    sweep(&spec, &whole, &[]);
    let whole_text = read(&whole);
    assert_eq!(whole_text.lines().count(), 2 + 7 * 4);
    for n in [2, 3, 7] {
        let parts: Vec<PathBuf> = (0..n)
            .map(|i| shard_path(&format!("merge{n}"), i))
            .collect();
        for (i, p) in parts.iter().enumerate() {
            sweep(&spec, p, &["--shard", &format!("{i}/{n}")]);
            let first = read(p).lines().next().unwrap_or_default().to_string();
            assert!(first.ends_with(&format!(" shard={i}/{n}")), "{first}");
        }
        let merged = tmp(&format!("merge{n}-whole.csv"));
        // In any order.
        let mut args = vec!["merge".to_string()];
        args.extend(parts.iter().rev().map(|p| s(p)));
        args.extend(["--out".to_string(), s(&merged)]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = hb(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(read(&merged), whole_text, "{n} shards");
    }
}

#[test]
fn merge_refuses_shards_of_other_maps_missing_or_incomplete_shards_with_file_and_line() {
    let spec = spec_path("merge-bad.toml", MAP);
    let a = shard_path("bad", 0);
    let b = shard_path("bad", 1);
    sweep(&spec, &a, &["--shard", "0/2"]);
    sweep(&spec, &b, &["--shard", "1/2", "--set", "Omega=1.0"]);
    let out = tmp("merge-bad-whole.csv");
    let _ = std::fs::remove_file(&out);
    let merge = |parts: &[&Path]| {
        let mut args = vec!["merge".to_string()];
        args.extend(parts.iter().map(|p| s(p)));
        args.extend(["--out".to_string(), s(&out)]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        hb(&args)
    };
    // Other --set flags: another fingerprint.
    let o = merge(&[&a, &b]);
    assert_bad_input(&o, &format!("{}:1:", s(&b)));
    assert!(stderr(&o).contains("is not the map of"), "{}", stderr(&o));
    assert!(!out.exists(), "nothing is written");
    // Another spec (a comment added): another fingerprint.
    let other = spec_path("merge-other.toml", &format!("# edited\n{MAP}"));
    sweep(&other, &b, &["--shard", "1/2"]);
    assert_bad_input(&merge(&[&a, &b]), &format!("{}:1:", s(&b)));
    // A missing shard, a shard given twice.
    assert_bad_input(&merge(&[&a]), "shard 1/2 is missing");
    assert_bad_input(&merge(&[&a, &a]), "is given twice");
    // An incomplete shard (a row cut away) and a torn last line.
    sweep(&spec, &b, &["--shard", "1/2"]);
    let text = read(&b);
    let cut: Vec<&str> = text.lines().collect();
    std::fs::write(&b, format!("{}\n", cut[..cut.len() - 1].join("\n"))).unwrap();
    assert_bad_input(&merge(&[&a, &b]), "is missing: the shard is incomplete");
    std::fs::write(&b, &text[..text.len() - 5]).unwrap();
    assert_bad_input(&merge(&[&a, &b]), "a torn last line");
    // A file that is not a map.
    let not_map = spec_path("merge-not-a-map.csv", "row,col,A\n0,0,1\n");
    assert_bad_input(&merge(&[&a, Path::new(&not_map)]), &format!("{not_map}:1:"));
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn resume_refuses_a_map_of_other_flags_or_another_spec() {
    let spec = spec_path("resume-map.toml", MAP);
    let csv = tmp("resume-map.csv");
    sweep(&spec, &csv, &[]);
    let before = read(&csv);
    let out = s(&csv);
    for extra in [
        vec!["--harmonics", "3"],
        vec!["--set", "Omega=1.5"],
        vec!["--shard", "0/2"],
    ] {
        let mut args = vec!["sweep", spec.as_str(), "--out", &out, "--resume"];
        args.extend_from_slice(&extra);
        let o = hb(&args);
        assert_bad_input(&o, "changed since that run");
        assert_eq!(read(&csv), before, "{extra:?}: the map is untouched");
    }
    let edited = spec_path(
        "resume-map-edited.toml",
        &MAP.replace("max = 2", "max = 2 # H"),
    );
    let o = hb(&["sweep", &edited, "--out", &out, "--resume"]);
    assert_bad_input(&o, "fingerprint");
    // The same run resumes (nothing to compute) and leaves the file as it was.
    sweep(&spec, &csv, &["--resume"]);
    assert_eq!(read(&csv), before);
}

#[test]
fn an_output_that_is_an_input_is_refused_also_through_a_link() {
    let dir = tmp("out-is-input");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // A spec whose name ends in .json, given as its own --out.
    let spec = dir.join("spec.json");
    std::fs::write(&spec, MAP).unwrap();
    let o = hb(&["solve", &s(&spec), "--out", &s(&spec)]);
    assert_bad_input(&o, "is an input of this command");
    assert_eq!(read(&spec), MAP);
    // Through a symbolic link, and through the journal of `continue --out`.
    let link = dir.join("result.csv");
    std::os::unix::fs::symlink(&spec, &link).unwrap();
    let o = hb(&["sweep", &s(&spec), "--out", &s(&link)]);
    assert_bad_input(&o, "is an input of this command");
    assert_eq!(read(&spec), MAP);
    let journal_named = dir.join("b.csv.journal");
    std::fs::write(&journal_named, MAP).unwrap();
    let o = hb(&[
        "continue",
        &s(&journal_named),
        "--out",
        &s(&dir.join("b.csv")),
    ]);
    assert_bad_input(&o, "b.csv.journal");
    assert_eq!(read(&journal_named), MAP);
    // A shard given to merge as the output.
    let part = dir.join("p.csv");
    sweep(&s(&spec), &part, &[]);
    let o = hb(&["merge", &s(&part), "--out", &s(&part)]);
    assert_bad_input(&o, "is an input of this command");
}

#[test]
fn a_symbolic_link_as_output_is_written_through_by_every_command() {
    let dir = tmp("out-link");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let spec = spec_path("link-map.toml", MAP);
    let target = dir.join("target.csv");
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    // sweep (streamed, then replaced in grid order), solve (written whole), continue
    // (streamed): each time the link stays a link and the file it names holds the result.
    sweep(&spec, &link, &[]);
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let map = read(&target);
    assert!(map.starts_with("# hb map "), "{map}");
    let whole = tmp("link-whole.csv");
    sweep(&spec, &whole, &[]);
    assert_eq!(map, read(&whole));
    let json_target = dir.join("target.json");
    let json_link = dir.join("link.json");
    std::os::unix::fs::symlink(&json_target, &json_link).unwrap();
    let o = hb(&["solve", &spec, "--out", &s(&json_link)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&json_link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(read(&json_target).contains("\"converged\": true"));
}

#[test]
fn a_second_run_on_a_locked_output_is_refused() {
    let spec = spec_path("lock-map.toml", MAP);
    let csv = tmp("locked.csv");
    sweep(&spec, &csv, &[]);
    let before = read(&csv);
    // Hold the lock as a running hb would.
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(tmp(".locked.csv.lock"))
        .unwrap();
    assert!(fs4::fs_std::FileExt::try_lock_exclusive(&lock).unwrap());
    let o = hb(&["sweep", &spec, "--out", &s(&csv)]);
    assert_bad_input(&o, "another hb run is writing this file");
    assert_eq!(read(&csv), before, "the file is untouched");
    drop(lock);
    sweep(&spec, &csv, &[]);
    assert_eq!(read(&csv), before);
}
