//! Measures of one period of a sampled trajectory: mean, extremes, half peak-to-peak amplitude
//! and Fourier coefficients, as the paper reads them off its simulations.

use crate::basis::SpectralBasis;
use crate::collocation::Collocation;
use crate::error::HbError;
use crate::selection::HarmonicSelection;
use crate::simulate::Trajectory;

/// What one period of one component looks like.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodMeasures {
    /// The mean over the period.
    pub mean: f64,
    /// The smallest sample.
    pub min: f64,
    /// The largest sample.
    pub max: f64,
    /// Half the peak-to-peak range, `(max - min) / 2`.
    pub amplitude: f64,
    /// `(k, cos_k, sin_k)` for `k = 1 ..= harmonics`, phase referred to the period's start.
    pub harmonics: Vec<(usize, f64, f64)>,
}

/// The measures of component `i` (a state, or an auxiliary value from index `dim` on) over the
/// last `samples_per_period` samples of `traj` before its final sample, which must be sampled
/// uniformly with that many samples per period. Harmonics up to `harmonics` are computed by the
/// FFT (`harmonics < samples_per_period / 2`).
pub fn last_period(
    traj: &Trajectory,
    i: usize,
    samples_per_period: usize,
    harmonics: usize,
) -> Result<PeriodMeasures, HbError> {
    let s = samples_per_period;
    let len = traj.values.len();
    if s < 2 * harmonics + 1 || len < s + 1 {
        return Err(HbError::InvalidInput(format!(
            "{len} samples at {s} per period cannot give a period with {harmonics} harmonics"
        )));
    }
    let start = len - 1 - s;
    let samples: Vec<f64> = traj.values[start..len - 1].iter().map(|v| v[i]).collect();
    period_measures(&samples, harmonics)
}

/// The measures of one period given by `samples` (uniform, the period's end excluded).
pub fn period_measures(samples: &[f64], harmonics: usize) -> Result<PeriodMeasures, HbError> {
    let s = samples.len();
    let basis = SpectralBasis::new(
        harmonics.max(1),
        &[HarmonicSelection::All],
        Some(1),
        Some(s),
    )?;
    let sb = basis.state(0);
    let mut col = Collocation::new(s);
    let mut coeffs = vec![0.0; sb.len()];
    col.to_coeffs(sb, samples, &mut coeffs);
    let min = samples.iter().copied().fold(f64::INFINITY, f64::min);
    let max = samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(PeriodMeasures {
        mean: coeffs[0],
        min,
        max,
        amplitude: 0.5 * (max - min),
        harmonics: sb
            .harmonics
            .iter()
            .enumerate()
            .take(harmonics)
            .map(|(m, &k)| {
                let a = sb.cos_index(m);
                (k, coeffs[a], coeffs[a + 1])
            })
            .collect(),
    })
}
