//! [`SolveReport`]: what `hb solve` shows, computed once from an [`HbSolution`] and rendered
//! by the table, JSON and CSV writers.

use hb_core::{Coefficient, HbSolution, Stability, SystemInfo};

/// One kept harmonic `k >= 1` of a state.
#[derive(Clone, Debug, PartialEq)]
pub struct HarmonicReport {
    /// The harmonic index.
    pub k: usize,
    /// `cos_k`.
    pub cos: f64,
    /// `sin_k`.
    pub sin: f64,
    /// `sqrt(cos_k^2 + sin_k^2)`.
    pub amplitude: f64,
    /// The system's own names of `cos_k` and `sin_k`, where it has them (the sleigh: `B_u`, `A_u`).
    pub names: (Option<String>, Option<String>),
}

/// One state over one period.
#[derive(Clone, Debug, PartialEq)]
pub struct StateReport {
    /// The state name.
    pub name: String,
    /// The mean (0 when not kept).
    pub mean: f64,
    /// Whether the basis keeps the mean.
    pub mean_kept: bool,
    /// The system's own name of the mean, where it has one (the sleigh: `u_c`).
    pub mean_name: Option<String>,
    /// The minimum over one period (refined between samples).
    pub min: f64,
    /// The maximum over one period (refined between samples).
    pub max: f64,
    /// Every kept harmonic `k >= 1`, ascending.
    pub harmonics: Vec<HarmonicReport>,
}

/// The Floquet stability of a periodic solution (Hill's method).
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityReport {
    /// Whether every non-trivial multiplier lies inside the unit circle.
    pub stable: bool,
    /// The Floquet multipliers `(re, im)`, by descending modulus.
    pub multipliers: Vec<(f64, f64)>,
    /// For autonomous orbits, the index in `multipliers` of the trivial multiplier 1.
    pub trivial: Option<usize>,
    /// How many non-trivial multipliers lie outside the unit circle.
    pub unstable: usize,
    /// Whether the monodromy check confirmed Hill's verdict (`None`: not checked).
    pub trusted: Option<bool>,
}

impl StabilityReport {
    /// The report of hb-core's verdict.
    pub fn new(s: &Stability) -> Self {
        Self {
            stable: s.stable,
            multipliers: s.multipliers.iter().map(|m| (m.re, m.im)).collect(),
            trivial: s.trivial,
            unstable: s.unstable,
            trusted: s.trusted,
        }
    }
}

/// The result of `hb solve`.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveReport {
    /// The system name.
    pub system: String,
    /// Whether Newton converged.
    pub converged: bool,
    /// Newton iterations.
    pub iterations: usize,
    /// The final residual 2-norm.
    pub residual_norm: f64,
    /// Why Newton stopped.
    pub stop_reason: &'static str,
    /// `H`.
    pub harmonics: usize,
    /// Time samples per period.
    pub samples: usize,
    /// The base angular frequency.
    pub frequency: f64,
    /// The period `2 pi / omega`.
    pub period: f64,
    /// Parameter values, system order.
    pub parameters: Vec<(String, f64)>,
    /// Per state, system order.
    pub states: Vec<StateReport>,
    /// Output functionals, system order.
    pub outputs: Vec<(String, f64)>,
    /// Whether the base frequency was an unknown (an autonomous system).
    pub autonomous: bool,
    /// The Floquet stability (`None` when it could not be computed).
    pub stability: Option<StabilityReport>,
    /// The orbit's relative spectral tail ([`hb_core::Orbit::tail`]).
    pub tail: f64,
    /// What the result warns of (JSON `warnings`).
    pub warnings: Vec<String>,
}

impl SolveReport {
    /// The report of `solution` of the system described by `info` (`autonomous`: its
    /// frequency was solved for) with its stability, if computed, and no warnings (the
    /// command sets [`SolveReport::warnings`]).
    pub fn new(
        info: &SystemInfo,
        solution: &HbSolution,
        autonomous: bool,
        stability: Option<&Stability>,
    ) -> Self {
        let orbit = &solution.orbit;
        let states = solution
            .state_names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let (min, max) = orbit.extremes(i);
                let named = |c| info.coefficient_name(i, c).map(str::to_string);
                StateReport {
                    name: name.clone(),
                    mean: orbit.mean(i),
                    mean_kept: orbit.basis().state(i).has_mean,
                    mean_name: named(Coefficient::Mean),
                    min,
                    max,
                    harmonics: orbit
                        .harmonics(i)
                        .map(|(k, cos, sin)| HarmonicReport {
                            k,
                            cos,
                            sin,
                            amplitude: cos.hypot(sin),
                            names: (named(Coefficient::Cos(k)), named(Coefficient::Sin(k))),
                        })
                        .collect(),
                }
            })
            .collect();
        Self {
            system: info.name().to_string(),
            converged: solution.converged(),
            iterations: solution.report.iterations,
            residual_norm: solution.report.residual_norm,
            stop_reason: solution.report.reason.describe(),
            harmonics: orbit.basis().harmonics(),
            samples: orbit.basis().samples(),
            frequency: orbit.omega(),
            period: orbit.period(),
            parameters: solution
                .parameter_names
                .iter()
                .cloned()
                .zip(solution.parameters.iter().copied())
                .collect(),
            states,
            outputs: solution.outputs.clone(),
            autonomous,
            stability: stability.map(StabilityReport::new),
            tail: orbit.tail(),
            warnings: Vec::new(),
        }
    }
}
