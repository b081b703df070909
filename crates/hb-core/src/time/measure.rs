//! Measures of one period of a sampled trajectory: mean, extremes, half peak-to-peak amplitude
//! and Fourier coefficients, as the paper reads them off its simulations.

use crate::error::HbError;
use crate::spectral::basis::SpectralBasis;
use crate::spectral::collocation::Collocation;
use crate::spectral::orbit::Orbit;
use crate::spectral::selection::HarmonicSelection;
use crate::time::simulate::Trajectory;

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
///
/// The extremes are those of the trigonometric interpolant of the samples (every harmonic
/// below `N/2`), refined between samples as [`Orbit::extremes`] does: for a smooth periodic
/// signal this is spectrally accurate, where the extreme sample would be off by `O(1/N^2)`.
pub fn period_measures(samples: &[f64], harmonics: usize) -> Result<PeriodMeasures, HbError> {
    let s = samples.len();
    let full_h = (s.saturating_sub(1) / 2).max(1);
    let h = harmonics.clamp(1, full_h);
    let full = SpectralBasis::new(full_h, &[HarmonicSelection::All], Some(1), Some(s))?;
    let mut col = Collocation::new(s);
    let mut all = vec![0.0; full.state(0).len()];
    col.to_coeffs(full.state(0), samples, &mut all);
    let interpolant = Orbit::new(full, all, 1.0);
    let (min, max) = interpolant.extremes(0);
    let basis = SpectralBasis::new(h, &[HarmonicSelection::All], Some(1), Some(s))?;
    let sb = basis.state(0);
    let coeffs = &interpolant.coefficients()[..sb.len()];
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
