//! Output names as specs and flags spell them: `mean(x)`, `amplitude(x)`, `harmonic(x, k)`,
//! `cos(x, k)`, `sin(x, k)`, `phase(x, k)` (`k >= 1`), `rms(x)`, `max(x)`, `min(x)` for any
//! state `x`, or one of the system's own outputs (the
//! sleigh's `v_net`), read into hb-core's typed [`Output`].

use hb_core::model::output::names;
use hb_core::{Dynamics, Output};
use thiserror::Error;

/// A name that is no output of the system.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("unknown output `{name}`: expected one of {expected} with STATE in {states}")]
pub struct UnknownOutput {
    /// The name as given (trimmed).
    pub name: String,
    /// The system's own outputs and the generic functionals, comma separated.
    pub expected: String,
    /// The system's states, comma separated.
    pub states: String,
}

/// Reads `name` (surrounding blanks ignored) as an output of `system`: one of its own names
/// first, then a generic functional of one of its states.
pub fn parse(name: &str, system: &dyn Dynamics) -> Result<Output, UnknownOutput> {
    let name = name.trim();
    if let Some(own) = Output::named(system, name) {
        return Ok(own);
    }
    // The balanced states: a structure's dofs (its velocities are not on the orbit).
    let states = hb_core::balanced_info(system).state_names();
    let bad = || {
        let mut expected: Vec<String> = names(system).to_vec();
        expected.push(
            "mean(STATE), amplitude(STATE), harmonic(STATE, k), cos(STATE, k), sin(STATE, k), \
             phase(STATE, k), rms(STATE), max(STATE), min(STATE)"
                .into(),
        );
        if system.mechanical().is_some() {
            expected.push("max(v_STATE), min(v_STATE) (velocities)".into());
        }
        UnknownOutput {
            name: name.to_string(),
            expected: expected.join(", "),
            states: states.join(", "),
        }
    };
    let open = name.find('(').ok_or_else(bad)?;
    if !name.ends_with(')') {
        return Err(bad());
    }
    let func = name[..open].trim();
    let args: Vec<&str> = name[open + 1..name.len() - 1]
        .split(',')
        .map(str::trim)
        .collect();
    let state = |s: &str| states.iter().position(|n| n == s).ok_or_else(bad);
    // A structure's velocity `v_q` of dof `q` (the time derivative of the dof on the orbit).
    let velocity = |s: &str| {
        s.strip_prefix("v_")
            .filter(|_| system.mechanical().is_some())
            .and_then(|q| states.iter().position(|n| n == q))
    };
    match (func, args.as_slice()) {
        ("max", [s]) if velocity(s).is_some() => {
            Ok(Output::VelocityMax(velocity(s).ok_or_else(bad)?))
        }
        ("min", [s]) if velocity(s).is_some() => {
            Ok(Output::VelocityMin(velocity(s).ok_or_else(bad)?))
        }
        ("mean", [s]) => Ok(Output::Mean(state(s)?)),
        ("amplitude", [s]) => Ok(Output::Amplitude(state(s)?)),
        ("rms", [s]) => Ok(Output::Rms(state(s)?)),
        ("max", [s]) => Ok(Output::Max(state(s)?)),
        ("min", [s]) => Ok(Output::Min(state(s)?)),
        ("harmonic", [s, k]) => {
            let k: usize = k.parse().map_err(|_| bad())?;
            Ok(Output::Harmonic(state(s)?, k))
        }
        ("cos" | "sin" | "phase", [s, k]) => {
            let k: usize = k.parse().ok().filter(|&k| k >= 1).ok_or_else(bad)?;
            let i = state(s)?;
            Ok(match func {
                "cos" => Output::Cos(i, k),
                "sin" => Output::Sin(i, k),
                _ => Output::Phase(i, k),
            })
        }
        _ => Err(bad()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hb_systems::{Duffing, Sleigh};

    #[test]
    fn generic_functionals_name_a_state() {
        assert_eq!(parse("mean(x)", &Duffing), Ok(Output::Mean(0)));
        assert_eq!(
            parse(" amplitude( v ) ", &Duffing),
            Ok(Output::Amplitude(1))
        );
        assert_eq!(
            parse("harmonic(x, 3)", &Duffing),
            Ok(Output::Harmonic(0, 3))
        );
        assert_eq!(parse("rms(v)", &Duffing), Ok(Output::Rms(1)));
        assert_eq!(parse("max(x)", &Duffing), Ok(Output::Max(0)));
        assert_eq!(parse("min(x)", &Duffing), Ok(Output::Min(0)));
        assert_eq!(parse("cos(x, 1)", &Duffing), Ok(Output::Cos(0, 1)));
        assert_eq!(parse("sin(v,3)", &Duffing), Ok(Output::Sin(1, 3)));
        assert_eq!(parse("phase(x, 2)", &Duffing), Ok(Output::Phase(0, 2)));
    }

    #[test]
    fn a_systems_own_output_comes_first() {
        assert_eq!(parse("v_net", &Sleigh), Ok(Output::System(0)));
        assert_eq!(Output::named(&Sleigh, "v_net"), Some(Output::System(0)));
        assert_eq!(Output::named(&Duffing, "v_net"), None);
    }

    #[test]
    fn anything_else_is_refused_with_what_is_allowed() {
        for bad in [
            "speed",
            "amplitude(q)",
            "amplitude(x",
            "harmonic(x)",
            "harmonic(x, -1)",
            "median(x)",
            "cos(x)",
            "sin(x, 0)",
            "phase(x, 1.5)",
        ] {
            assert!(parse(bad, &Duffing).is_err(), "{bad}");
        }
        let e = parse("speed", &Sleigh).unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown output `speed`: expected one of v_net, mean(STATE), amplitude(STATE), \
             harmonic(STATE, k), cos(STATE, k), sin(STATE, k), phase(STATE, k), rms(STATE), \
             max(STATE), min(STATE) with STATE in u, w"
        );
    }
}
