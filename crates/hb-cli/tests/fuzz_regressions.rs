//! Regressions from fuzzing (`fuzz/`, see docs/reliability.md): the invariants of the `spec`
//! fuzz target, checked on its committed seeds, and every input a fuzzer has crashed on,
//! minimised (`cargo fuzz tmin`), as its own test.
//!
//! The invariants: loading any text for any command gives a spec or a bad-input error (exit
//! code 2) with a position, never a panic; a loaded spec builds its HB problem (or hb-core
//! refuses it with an error value).
//!
//! Up to now no fuzz run has crashed (the record is in docs/reliability.md); a crash found
//! later goes here as `fn crash_<what>()` feeding the minimised input to `load_str` (or to
//! `hb_systems::equations::EquationSystem::new` for the `equations` target) and asserting a clean `Ok` or `Err`.

mod common;

use hb_cli::error::CliError;
use hb_cli::load::{load_str, Overrides, Purpose};
use hb_cli::source::SourceFile;

use common::root;

/// Loads `text` for every command with `overrides`: each result is a spec whose problem
/// builds or is refused with an error value, or an exit-2 error. Returns how many loaded.
fn load_everywhere(name: &str, text: &str, overrides: &Overrides) -> usize {
    let mut loaded = 0;
    for purpose in Purpose::ALL {
        match load_str(SourceFile::new(name, text), overrides, purpose) {
            Ok(l) => {
                loaded += 1;
                if let Err(e) = l.problem() {
                    assert!(!e.to_string().is_empty(), "{name} ({purpose:?})");
                }
            }
            Err(e) => {
                let shown = e.to_string();
                assert_eq!(e.exit_code(), 2, "{name} ({purpose:?}): {shown}");
                if let CliError::Spec { location, .. } = &e {
                    assert!(location.line >= 1 && location.column >= 1, "{shown}");
                    assert!(shown.starts_with(name), "{shown}");
                }
            }
        }
    }
    loaded
}

/// The seeds of the `spec` fuzz target (the examples and a selection of the bad specs) keep
/// the target's invariants for every command, with and without flags; every example loads
/// for `hb validate`.
#[test]
fn spec_seeds_keep_the_fuzz_invariants() {
    let dir = root().join("fuzz/seeds/spec");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(
        files.len() >= 40,
        "{} seeds in {}",
        files.len(),
        dir.display()
    );
    let flags = Overrides {
        harmonics: Some(hb_cli::harmonic_count::HarmonicCount::Fixed(3)),
        ..Overrides::default()
    };
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(path).unwrap();
        let loaded = load_everywhere(&name, &text, &Overrides::default());
        load_everywhere(&name, &text, &flags);
        if !name.starts_with("bad-") {
            assert!(loaded > 0, "example seed {name} loads for no command");
        }
    }
}
