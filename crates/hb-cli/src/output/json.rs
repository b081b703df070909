//! JSON renderings with the stable keys of docs/cli.md ("JSON keys"). Maps keep the system's order (states,
//! parameters, outputs as the system lists them); non-finite numbers become `null`.

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use crate::output::report::{HarmonicReport, SolveReport, StabilityReport, StateReport};

/// Name-value pairs serialized as a JSON object in their order.
pub struct Ordered<'a, T>(pub &'a [(String, T)]);

impl<T: Serialize> Serialize for Ordered<'_, T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// One harmonic in JSON: `{ k, cos, sin, amplitude }` (docs/cli.md), for solve and simulate alike.
#[derive(Serialize)]
pub struct HarmonicJson {
    k: usize,
    cos: f64,
    sin: f64,
    amplitude: f64,
}

impl HarmonicJson {
    /// Harmonic `k` with coefficients `cos` and `sin` (amplitude `hypot(cos, sin)`).
    pub fn new(k: usize, cos: f64, sin: f64) -> Self {
        Self {
            k,
            cos,
            sin,
            amplitude: cos.hypot(sin),
        }
    }
}

#[derive(Serialize)]
struct StateJson {
    mean: f64,
    min: f64,
    max: f64,
    harmonics: Vec<HarmonicJson>,
}

#[derive(Serialize)]
struct SolveJson<'a> {
    system: &'a str,
    converged: bool,
    iterations: usize,
    residual_norm: f64,
    harmonics: usize,
    samples: usize,
    frequency: f64,
    period: f64,
    parameters: Ordered<'a, f64>,
    states: Ordered<'a, StateJson>,
    outputs: Ordered<'a, f64>,
    stability: Option<StabilityJson>,
    tail: f64,
    warnings: &'a [String],
}

/// The `stability` object: the verdict, the multipliers as `[re, im]` pairs, the index of the
/// trivial multiplier (autonomous orbits only) and the count outside the unit circle.
#[derive(Serialize)]
pub struct StabilityJson {
    stable: bool,
    floquet_multipliers: Vec<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    trivial_index: Option<usize>,
    unstable_count: usize,
    trusted: Option<bool>,
}

impl StabilityJson {
    /// The JSON form of a stability report.
    pub fn new(s: &StabilityReport) -> Self {
        Self {
            stable: s.stable,
            floquet_multipliers: s.multipliers.iter().map(|&(re, im)| [re, im]).collect(),
            trivial_index: s.trivial,
            unstable_count: s.unstable,
            trusted: s.trusted,
        }
    }
}

fn harmonic(h: &HarmonicReport) -> HarmonicJson {
    HarmonicJson {
        k: h.k,
        cos: h.cos,
        sin: h.sin,
        amplitude: h.amplitude,
    }
}

fn state(s: &StateReport) -> (String, StateJson) {
    (
        s.name.clone(),
        StateJson {
            mean: s.mean,
            min: s.min,
            max: s.max,
            harmonics: s.harmonics.iter().map(harmonic).collect(),
        },
    )
}

/// The `hb solve` JSON object of a report as a serializable value, for embedding in larger
/// objects (the `"hb"` object of `hb validate`).
pub struct SolveObject<'a>(pub &'a SolveReport);

impl Serialize for SolveObject<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let report = self.0;
        let states: Vec<(String, StateJson)> = report.states.iter().map(state).collect();
        SolveJson {
            system: &report.system,
            converged: report.converged,
            iterations: report.iterations,
            residual_norm: report.residual_norm,
            harmonics: report.harmonics,
            samples: report.samples,
            frequency: report.frequency,
            period: report.period,
            parameters: Ordered(&report.parameters),
            states: Ordered(&states),
            outputs: Ordered(&report.outputs),
            stability: report.stability.as_ref().map(StabilityJson::new),
            tail: report.tail,
            warnings: &report.warnings,
        }
        .serialize(serializer)
    }
}

/// The `hb solve` JSON object (pretty-printed, with a trailing newline).
pub fn solve(report: &SolveReport) -> Result<String, serde_json::Error> {
    pretty(&SolveObject(report))
}

/// Any serializable value as pretty JSON with a trailing newline.
pub fn pretty<T: Serialize>(value: &T) -> Result<String, serde_json::Error> {
    let mut s = serde_json::to_string_pretty(value)?;
    s.push('\n');
    Ok(s)
}
