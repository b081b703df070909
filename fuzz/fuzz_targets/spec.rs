//! Fuzzes the spec loader: any bytes, read as UTF-8 TOML text, are loaded for every command
//! (`Purpose`) with no flags and with a few `--set`/`--harmonics`/`--free`/... overrides. Each
//! load must give a spec or a bad-input error (exit 2) with a position, never a panic. On
//! success the HB problem is built and, when it is small, the HB residual and Jacobian are
//! evaluated once at the spec's starting guess (a cheap, bounded follow-up; nothing is solved).
#![no_main]

use hb_cli::assignment::Assignment;
use hb_cli::error::CliError;
use hb_cli::load::{load_str, Loaded, Overrides, Purpose};
use hb_cli::source::SourceFile;
use hb_cli::output_name;
use hb_core::{Balance, FrequencyKind};
use libfuzzer_sys::fuzz_target;

/// The most time samples for which the residual is evaluated (the sample count itself is
/// unbounded in a spec: see the resource-guard finding in docs/reliability.md).
const MAX_EVAL_SAMPLES: usize = 4096;
/// The most Jacobian slots (sum over df/dx entries of the block sizes) for which the Balance
/// is set up: its layout is quadratic in H.
const MAX_EVAL_SLOTS: usize = 100_000;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let defaults = Overrides::default();
    let mut first_ok: Option<Loaded> = None;
    for purpose in Purpose::ALL {
        if let Some(loaded) = load(text, &defaults, purpose) {
            follow_up(&loaded);
            first_ok.get_or_insert(loaded);
        }
    }
    // Fixed flags: a harmonic count, and parameters named like the examples'.
    for o in [
        Overrides {
            harmonics: Some(3),
            ..Overrides::default()
        },
        Overrides {
            set: vec![set("Omega", 0.0), set("mu", -1.0)],
            harmonics: Some(1),
            periods: Some(2),
            ..Overrides::default()
        },
    ] {
        if let Some(loaded) = load(text, &o, Purpose::Solve) {
            follow_up(&loaded);
        }
    }
    // Flags that the spec accepts: derived from the spec loaded without flags.
    let Some(base) = first_ok else { return };
    let names: Vec<String> = base.parameters.iter().map(|(n, _)| n.clone()).collect();
    let states = base.system.info().state_names().to_vec();
    let (Some(p), Some(q)) = (names.first(), names.last()) else {
        return;
    };
    let mut o = Overrides {
        set: vec![set(p, 1e300), set(q, 0.5)],
        harmonics: Some(base.harmonics.saturating_add(1)),
        ..Overrides::default()
    };
    for purpose in [Purpose::Solve, Purpose::Continue, Purpose::Sweep] {
        if let Some(loaded) = load(text, &o, purpose) {
            follow_up(&loaded);
        }
    }
    o.free = vec![p.clone()];
    o.output = vec![format!(
        "amplitude({})",
        states.first().map_or("x", String::as_str)
    )];
    o.value = vec![0.25];
    if let Some(loaded) = load(text, &o, Purpose::Target) {
        follow_up(&loaded);
    }
});

fn set(name: &str, value: f64) -> Assignment {
    Assignment {
        name: name.to_string(),
        value,
    }
}

/// Loads `text`; an error must be bad input (exit 2) and render with its position.
fn load(text: &str, overrides: &Overrides, purpose: Purpose) -> Option<Loaded> {
    match load_str(SourceFile::new("fuzz.toml", text), overrides, purpose) {
        Ok(loaded) => Some(loaded),
        Err(e) => {
            check_error(&e);
            None
        }
    }
}

fn check_error(e: &CliError) {
    let shown = e.to_string();
    assert_eq!(e.exit_code(), 2, "a load error must be bad input: {shown}");
    if let CliError::Spec { location, .. } = e {
        assert!(location.line >= 1 && location.column >= 1, "{shown}");
    }
}

/// What a command does after loading, short of solving: build the problem, check that the
/// loader's accepted names and vectors fit it, and evaluate the residual once when cheap.
fn follow_up(loaded: &Loaded) {
    let sys = loaded.system.as_ref();
    assert_eq!(loaded.parameters.len(), sys.info().parameters().len());
    for (i, _) in &loaded.selections {
        assert!(*i < sys.info().dim());
    }
    for name in loaded
        .sweep
        .iter()
        .flat_map(|s| s.output_names.iter())
        .chain(loaded.target.iter().flat_map(|t| t.output.iter()))
    {
        assert!(output_name::parse(name, sys).is_ok(), "accepted output `{name}`");
    }
    let problem = match loaded.problem() {
        Ok(p) => p,
        Err(e) => {
            // hb-core may still refuse what the loader let through; it must not be a panic.
            let _ = e.to_string();
            return;
        }
    };
    let basis = problem.basis();
    if let Some(g) = &loaded.guess {
        assert_eq!(g.len(), basis.len(), "the guess fits the basis");
    }
    let entries = sys.jacobian_pattern();
    let slots: usize = entries
        .iter()
        .map(|e| {
            let (a, b) = (basis.state(e.row).len(), basis.state(e.col).len());
            a.saturating_mul(b)
        })
        .fold(0usize, usize::saturating_add);
    if basis.samples() > MAX_EVAL_SAMPLES || slots > MAX_EVAL_SLOTS {
        return;
    }
    let omega = match sys.info().frequency() {
        FrequencyKind::Parameter(_) => match problem.forcing_frequency() {
            Ok(w) => w,
            Err(e) => {
                let _ = loaded.core_error(e).to_string();
                return;
            }
        },
        FrequencyKind::Autonomous => problem.frequency_guess().unwrap_or(1.0),
    };
    let Ok(mut balance) = Balance::new(sys, basis.clone()) else {
        return;
    };
    let x = loaded
        .guess
        .clone()
        .unwrap_or_else(|| vec![0.0; basis.len()]);
    let mut r = vec![0.0; basis.len()];
    if let Err(e) = balance.residual(&x, omega, problem.parameters(), &mut r) {
        let _ = loaded.core_error(e).to_string();
        return;
    }
    let mut values = vec![0.0; balance.pattern().nnz()];
    if let Err(e) = balance.jacobian(&x, omega, problem.parameters(), &mut values) {
        let _ = loaded.core_error(e).to_string();
    }
}
