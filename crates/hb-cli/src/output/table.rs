//! The readable table of `hb solve`: a convergence line, the discretisation, the parameters,
//! per state the mean, min, max and every kept harmonic (cos, sin, amplitude; with the
//! system's own names of the coefficients where it has them), the outputs.

use std::fmt::Write;

use hb_cli::number::exact;

use crate::output::report::{SolveReport, StabilityReport};

/// A number in a fixed-width-friendly form: 6 decimals in `[1e-4, 1e6)`, otherwise scientific.
pub fn num(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else if !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v:.6}")
    } else {
        format!("{v:.4e}")
    }
}

/// `v` with `decimals` decimals, without the sign of a value that rounds to zero (round-off
/// such as `-3e-17` prints `0.0000000000`, not `-0.0000000000`); a magnitude of `1e15` or
/// more in scientific form with as many decimals (not hundreds of digits).
pub fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() && v.abs() >= 1e15 {
        return format!("{v:.decimals$e}");
    }
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => s,
    }
}

/// A value with the system's own name of it, when it has one (`B_u = 0.107134`).
fn named(name: Option<&str>, v: f64) -> String {
    match name {
        Some(n) => format!("{n} = {}", num(v)),
        None => num(v),
    }
}

/// The table of a solve report.
pub fn solve(r: &SolveReport) -> String {
    let mut out = String::new();
    // `write!` into a String cannot fail.
    let status = if r.converged {
        "converged"
    } else {
        "NOT converged"
    };
    let _ = writeln!(
        out,
        "{}: {status} after {} Newton iterations ({}; residual norm {:.2e})",
        r.system, r.iterations, r.stop_reason, r.residual_norm
    );
    let _ = writeln!(
        out,
        "H = {}, {} samples per period, omega = {}{}, period = {}, spectral tail {:.1e}",
        r.harmonics,
        r.samples,
        exact(r.frequency),
        if r.autonomous { " (solved for)" } else { "" },
        num(r.period),
        r.tail
    );
    let params: Vec<String> = r
        .parameters
        .iter()
        .map(|(n, v)| format!("{n} = {}", exact(*v)))
        .collect();
    let _ = writeln!(out, "parameters: {}", params.join(", "));
    let width = r.states.iter().map(|s| s.name.len()).max().unwrap_or(1);
    for s in &r.states {
        let mean = if s.mean_kept {
            named(s.mean_name.as_deref(), s.mean)
        } else {
            "0 (not kept)".to_string()
        };
        let _ = writeln!(
            out,
            "\nstate {:<width$}  mean {mean}  min {}  max {}",
            s.name,
            num(s.min),
            num(s.max)
        );
        if s.harmonics.is_empty() {
            let _ = writeln!(out, "  (no harmonic k >= 1 kept)");
            continue;
        }
        let _ = writeln!(
            out,
            "  {:>5}  {:>14}  {:>14}  {:>14}",
            "k", "cos", "sin", "amplitude"
        );
        for h in &s.harmonics {
            let _ = writeln!(
                out,
                "  {:>5}  {:>14}  {:>14}  {:>14}",
                h.k,
                named(h.names.0.as_deref(), h.cos),
                named(h.names.1.as_deref(), h.sin),
                num(h.amplitude)
            );
        }
    }
    if !r.outputs.is_empty() {
        let _ = writeln!(out, "\noutputs");
        for (n, v) in &r.outputs {
            let _ = writeln!(out, "  {n} = {}", num(*v));
        }
    }
    let _ = writeln!(out);
    out.push_str(&stability(r.stability.as_ref()));
    out
}

/// A complex number as `a + bi`.
pub fn complex(re: f64, im: f64) -> String {
    let sign = if im < 0.0 { '-' } else { '+' };
    format!("{} {sign} {}i", num(re), num(im.abs()))
}

/// The stability lines: the verdict, then every Floquet multiplier with its modulus (the
/// trivial one of an autonomous orbit marked).
pub fn stability(s: Option<&StabilityReport>) -> String {
    let mut out = String::new();
    let Some(s) = s else {
        let _ = writeln!(out, "stability: not available");
        return out;
    };
    let verdict = if s.stable {
        "stable".to_string()
    } else {
        format!(
            "unstable ({} multiplier{} outside the unit circle)",
            s.unstable,
            if s.unstable == 1 { "" } else { "s" }
        )
    };
    let _ = writeln!(out, "stability: {verdict}");
    let _ = writeln!(
        out,
        "  {:>3}  {:>30}  {:>14}",
        "", "Floquet multiplier", "modulus"
    );
    for (i, &(re, im)) in s.multipliers.iter().enumerate() {
        let note = if s.trivial == Some(i) {
            "  (trivial: the phase shift along the orbit)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  {:>3}  {:>30}  {:>14}{note}",
            i + 1,
            complex(re, im),
            num(re.hypot(im))
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{fixed, num};

    #[test]
    fn round_off_prints_no_sign() {
        assert_eq!(fixed(-3e-17, 10), "0.0000000000");
        assert_eq!(fixed(-0.0, 4), "0.0000");
        assert_eq!(fixed(-1e-3, 10), "-0.0010000000");
        assert_eq!(fixed(2.5, 2), "2.50");
        assert_eq!(fixed(1e300, 4), "1.0000e300");
        assert_eq!(fixed(-2.5e20, 2), "-2.50e20");
    }

    #[test]
    fn numbers_are_readable() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(0.63412), "0.634120");
        assert_eq!(num(-1.5e-9), "-1.5000e-9");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(1e300), "1.0000e300");
    }

    #[test]
    fn a_huge_frequency_or_parameter_prints_in_a_few_characters() {
        let r = crate::output::report::SolveReport {
            system: "duffing".to_string(),
            converged: false,
            iterations: 0,
            residual_norm: 1.0,
            stop_reason: "singular Jacobian",
            harmonics: 1,
            samples: 4,
            frequency: 1e300,
            period: std::f64::consts::TAU / 1e300,
            parameters: vec![("Omega".to_string(), 1e300), ("F".to_string(), 1e-300)],
            states: Vec::new(),
            outputs: Vec::new(),
            autonomous: false,
            stability: None,
            tail: 0.0,
            warnings: Vec::new(),
        };
        let text = super::solve(&r);
        assert!(text.contains("omega = 1e300,"), "{text}");
        assert!(
            text.contains("parameters: Omega = 1e300, F = 1e-300"),
            "{text}"
        );
        // No line holds a long run of digits.
        let longest = text
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest < 20, "{text}");
    }
}
