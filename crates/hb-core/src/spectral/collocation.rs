//! FFT collocation (alternating frequency-time): coefficients to time samples and back.
//!
//! With `N` samples `tau_j = 2 pi j / N` and the real layout of [`crate::spectral::basis`], a state's
//! spectrum is `Z_0 = mean`, `Z_k = (cos_k - i sin_k) / 2`, and the samples are the inverse
//! real DFT `x_j = sum_k Z_k e^{i k tau_j}` (realfft's unnormalised `c2r`). The projection back
//! is the forward real DFT `F_k = sum_j x_j e^{-i k tau_j}`: `mean = F_0 / N`,
//! `cos_k = 2 Re F_k / N`, `sin_k = -2 Im F_k / N`. Plans and buffers are made once in
//! [`Collocation::new`]; the transforms do not allocate.

use std::sync::Arc;

use num_complex::Complex64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

use crate::spectral::basis::StateBasis;

/// FFT plans and scratch buffers for one sample count.
pub struct Collocation {
    n: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    spectrum: Vec<Complex64>,
    scratch_fwd: Vec<Complex64>,
    scratch_inv: Vec<Complex64>,
    real: Vec<f64>,
}

impl Collocation {
    /// Plans the real FFTs of size `n` (done once).
    pub fn new(n: usize) -> Self {
        let mut planner = RealFftPlanner::<f64>::new();
        let r2c = planner.plan_fft_forward(n);
        let c2r = planner.plan_fft_inverse(n);
        let spectrum = r2c.make_output_vec();
        let scratch_fwd = r2c.make_scratch_vec();
        let scratch_inv = c2r.make_scratch_vec();
        Self {
            n,
            r2c,
            c2r,
            spectrum,
            scratch_fwd,
            scratch_inv,
            real: vec![0.0; n],
        }
    }

    /// The sample count `N`.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// Writes the `N` samples of the state with basis `sb` and coefficients `coeffs`
    /// (its local slice of `X`) into `out`.
    pub fn to_time(&mut self, sb: &StateBasis, coeffs: &[f64], out: &mut [f64]) {
        self.spectrum
            .iter_mut()
            .for_each(|z| *z = Complex64::new(0.0, 0.0));
        if sb.has_mean {
            self.spectrum[0] = Complex64::new(coeffs[0], 0.0);
        }
        for (m, &k) in sb.harmonics.iter().enumerate() {
            let a = sb.cos_index(m);
            self.spectrum[k] = Complex64::new(0.5 * coeffs[a], -0.5 * coeffs[a + 1]);
        }
        // The c2r transform only fails on length mismatches, which `new` rules out.
        let _ = self.c2r.process_with_scratch(
            &mut self.spectrum,
            &mut out[..self.n],
            &mut self.scratch_inv,
        );
    }

    /// Projects `N` samples onto the kept harmonics of `sb`, writing the coefficients into
    /// `out` (length `sb.len()`). `samples` is left untouched.
    pub fn to_coeffs(&mut self, sb: &StateBasis, samples: &[f64], out: &mut [f64]) {
        self.forward(samples);
        let inv_n = 1.0 / self.n as f64;
        if sb.has_mean {
            out[0] = self.spectrum[0].re * inv_n;
        }
        for (m, &k) in sb.harmonics.iter().enumerate() {
            let a = sb.cos_index(m);
            out[a] = 2.0 * self.spectrum[k].re * inv_n;
            out[a + 1] = -2.0 * self.spectrum[k].im * inv_n;
        }
    }

    /// The normalised DFT `C_m = F_m / N`, `m = 0 ..= N/2`, of `samples`. For other `m` use
    /// [`spectrum_at`] (periodic in `m` with period `N`, `C_{-m} = conj(C_m)`).
    pub fn spectrum(&mut self, samples: &[f64]) -> &[Complex64] {
        self.forward(samples);
        let inv_n = 1.0 / self.n as f64;
        self.spectrum.iter_mut().for_each(|z| *z *= inv_n);
        &self.spectrum
    }

    fn forward(&mut self, samples: &[f64]) {
        self.real.copy_from_slice(&samples[..self.n]);
        // The r2c transform only fails on length mismatches, which `new` rules out.
        let _ = self.r2c.process_with_scratch(
            &mut self.real,
            &mut self.spectrum,
            &mut self.scratch_fwd,
        );
    }
}

/// `C_m` for any integer `m`, from the half spectrum `c` (`m = 0 ..= N/2`) of a real signal of
/// length `n`.
#[inline]
pub fn spectrum_at(c: &[Complex64], n: usize, m: i64) -> Complex64 {
    let r = m.rem_euclid(n as i64) as usize;
    if r < c.len() {
        c[r]
    } else {
        c[n - r].conj()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::basis::SpectralBasis;
    use crate::spectral::selection::HarmonicSelection;
    use approx::assert_relative_eq;

    /// Against a naive evaluation of the Fourier series, many sizes, odd and even.
    #[test]
    fn round_trip_matches_naive_series() {
        for &(h, n) in &[(1, 3), (2, 8), (3, 7), (5, 24), (7, 15), (16, 64), (20, 45)] {
            let b = SpectralBasis::new(h, &[HarmonicSelection::All], None, Some(n)).unwrap();
            let sb = b.state(0);
            let coeffs: Vec<f64> = (0..sb.len())
                .map(|i| ((i * 7 + 3) % 11) as f64 - 5.0)
                .collect();
            let mut col = Collocation::new(n);
            let mut x = vec![0.0; n];
            col.to_time(sb, &coeffs, &mut x);
            for (j, xj) in x.iter().enumerate() {
                let tau = b.tau(j);
                let mut naive = coeffs[0];
                for (m, &k) in sb.harmonics.iter().enumerate() {
                    let a = sb.cos_index(m);
                    naive +=
                        coeffs[a] * (k as f64 * tau).cos() + coeffs[a + 1] * (k as f64 * tau).sin();
                }
                assert_relative_eq!(*xj, naive, epsilon = 1e-12, max_relative = 1e-12);
            }
            let mut back = vec![0.0; sb.len()];
            col.to_coeffs(sb, &x, &mut back);
            for (a, b) in back.iter().zip(&coeffs) {
                assert_relative_eq!(*a, *b, epsilon = 1e-12);
            }
        }
    }
}
