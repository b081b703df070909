//! hb-core's folders are the method's layers (docs/architecture.md): every `crate::` path in
//! a module's code names a module of its own layer or of a layer below. This test reads the
//! sources and fails on an import that runs back up, so the layering cannot drift silently.

use std::fs;
use std::path::{Path, PathBuf};

/// The top-level modules of hb-core with their layers, as docs/architecture.md draws them.
const LAYERS: &[(&str, usize)] = &[
    ("error", 0),
    ("spectral", 1),
    ("solver", 1),
    ("model", 2),
    ("balance", 3),
    ("time", 3),
    ("problem", 4),
    ("branch", 5),
    ("resources", 6),
    ("check", 6),
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|&(_, l)| l)
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

/// The `crate::NAME` module names used on the code lines (not comments) of `text`, before its
/// test module, with their line numbers.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut found = Vec::new();
    for (i, line) in code.lines().enumerate() {
        let line = line.trim_start();
        if line.starts_with("//") {
            continue;
        }
        for (at, _) in line.match_indices("crate::") {
            let name: String = line[at + 7..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                .collect();
            if !name.is_empty() {
                found.push((i + 1, name));
            }
        }
    }
    found
}

#[test]
fn every_hb_core_module_imports_only_from_its_layer_or_below() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/hb-core/src");
    let mut files = Vec::new();
    sources(&root, &mut files);
    let mut upward = Vec::new();
    let mut checked = 0;
    for file in &files {
        let rel = file.strip_prefix(&root).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" {
            continue;
        }
        let own = layer(&top).unwrap_or_else(|| {
            panic!("`{top}` is a top-level module of hb-core that LAYERS does not place")
        });
        let text = fs::read_to_string(file).unwrap();
        for (line, name) in crate_paths(&text) {
            checked += 1;
            match layer(&name) {
                Some(l) if l > own => upward.push(format!(
                    "{}:{line}: layer {own} uses `crate::{name}` (layer {l})",
                    rel.display()
                )),
                _ => {}
            }
        }
    }
    assert!(
        checked > 100,
        "only {checked} crate paths found: is the source tree there?"
    );
    assert!(
        upward.is_empty(),
        "imports up a layer:\n{}",
        upward.join("\n")
    );
}

#[test]
fn the_check_sees_an_upward_import() {
    let paths = crate_paths(
        "//! see [`crate::branch`]\nuse crate::problem::HbProblem;\n#[cfg(test)]\nuse crate::check;\n",
    );
    assert_eq!(paths, vec![(2, "problem".to_string())]);
}
