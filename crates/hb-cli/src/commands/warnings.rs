//! The warnings a result carries (JSON `warnings`, and `warning: ...` lines on stderr): what
//! the loader noticed, an under-resolved orbit, a start found by a fall-back, a stability
//! verdict that cannot be trusted.

use hb_cli::load::Loaded;
use hb_core::{HbSolution, Stability};

/// The warning of an orbit whose spectral tail `tail` at `h` harmonics is above `tolerance`
/// (`auto`: `H` was raised to its cap without meeting it), or `None`.
pub fn under_resolved(tail: f64, tolerance: f64, h: usize, auto: bool) -> Option<String> {
    if tail <= tolerance {
        return None;
    }
    Some(if auto {
        format!(
            "the orbit is not resolved: at H = {h}, where --harmonics auto stopped, its spectral \
             tail is {tail:.1e}, above the tolerance {tolerance:.0e} ([harmonics] tolerance)"
        )
    } else {
        format!(
            "the orbit may be under-resolved: its spectral tail (the relative size of its \
             highest harmonics) is {tail:.1e} at H = {h}, above the tolerance {tolerance:.0e}; \
             raise H or use --harmonics auto"
        )
    })
}

/// The warning of a solution whose start came from a fall-back, or `None`.
pub fn fallback(solution: &HbSolution) -> Option<String> {
    solution.fallback.as_ref().map(ToString::to_string)
}

/// What one solution warns of beyond the loader's warnings: its start's, its resolution's
/// (`auto`: it came from `--harmonics auto`), its stability verdict's.
pub fn of_solution(
    loaded: &Loaded,
    solution: &HbSolution,
    auto: bool,
    stability: Option<&Stability>,
) -> Vec<String> {
    let h = solution.orbit.basis().harmonics();
    let mut warnings: Vec<String> = fallback(solution).into_iter().collect();
    if solution.converged() {
        let tail = solution.orbit.tail();
        warnings.extend(under_resolved(tail, loaded.tolerance, h, auto));
    }
    let untrusted = stability.is_some_and(|s| s.trusted == Some(false));
    warnings.extend(untrusted_stability(usize::from(untrusted), 1));
    warnings
}

/// Prints `computed` (the loader's were printed when it finished) and returns every warning
/// of the result, the loader's first.
pub fn report(loaded: &Loaded, computed: Vec<String>) -> Vec<String> {
    super::warn(&computed);
    let mut all = loaded.warnings.clone();
    all.extend(computed);
    all
}

/// The warning of `untrusted` stability verdicts among `total` (points of a branch, or 1 for a
/// solve), or `None`.
pub fn untrusted_stability(untrusted: usize, total: usize) -> Option<String> {
    (untrusted > 0).then(|| {
        let what = if total == 1 {
            "the stability verdict".to_string()
        } else {
            format!("the stability verdict of {untrusted} of {total} points")
        };
        format!(
            "{what} is doubtful at this H (`trusted`: false): either Hill's eigenvalue \
             sorting was contradicted by a monodromy check from the orbit's initial state \
             (the verdict reported is then the monodromy's), or the orbit is under-resolved \
             and the monodromy of its linearisation disagrees with the parity of its \
             harmonic-balance Jacobian; no bifurcation event is made from it; raise H"
        )
    })
}
