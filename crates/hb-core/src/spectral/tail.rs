//! The spectral tail of an orbit: how large its highest kept harmonics still are, the measure
//! of whether `H` resolves it.
//!
//! A truncated Fourier series of a smooth periodic orbit converges geometrically (an analytic
//! one) or algebraically (a kink): the harmonics beyond `H`, which the solution does not
//! carry, are of the order of the last ones it does carry. The tail is therefore measured on
//! the top of the kept spectrum, relative to each state's size:
//!
//! `tail = max_i ( max_{k in top_i} |c_ik| ) / s_i`,  with `|c_ik| = sqrt(cos_ik^2 + sin_ik^2)`,
//!
//! where `top_i` are the kept harmonics `k >= H - 1` of state `i` (the last two indices, so
//! that an odd or even spectrum is measured on its own top; a list selection without either
//! is measured on its highest kept harmonic) and `s_i = max(|mean_i|, max_k |c_ik|)` is the
//! state's size. States that keep no harmonic, and states identically zero (`s_i` below
//! `1e-14` of the largest state's), do not count. With `H = 1` the only harmonic is the top
//! one: the tail is then of order 1 and says only that nothing can be concluded.

use crate::spectral::orbit::Orbit;

/// States smaller than this fraction of the largest state are zero for the tail.
const NEGLIGIBLE_STATE: f64 = 1e-14;

impl Orbit {
    /// The relative spectral tail of this orbit (the module documentation defines it): `0`
    /// when no state keeps a harmonic or every state is zero.
    ///
    /// ```
    /// use hb_core::{HarmonicSelection, Orbit, SpectralBasis};
    /// // x = 2 cos t + 1e-6 cos 3t at H = 3: the top harmonics (2, 3) hold 1e-6 of 2.
    /// let basis = SpectralBasis::new(3, &[HarmonicSelection::All], Some(3), None)?;
    /// let mut x = vec![0.0; basis.len()];
    /// x[1] = 2.0; // cos 1
    /// x[5] = 1e-6; // cos 3
    /// let orbit = Orbit::new(basis, x, 1.0);
    /// assert!((orbit.tail() - 5e-7).abs() < 1e-18);
    /// # Ok::<(), hb_core::HbError>(())
    /// ```
    pub fn tail(&self) -> f64 {
        let h = self.basis().harmonics();
        let sizes: Vec<(f64, f64)> = (0..self.dim()).map(|i| self.state_tail(i, h)).collect();
        let largest = sizes.iter().map(|&(s, _)| s).fold(0.0, f64::max);
        sizes
            .iter()
            .filter(|&&(s, _)| s > NEGLIGIBLE_STATE * largest && s > 0.0)
            .map(|&(s, top)| top / s)
            .fold(0.0, f64::max)
    }

    /// `(size, largest top amplitude)` of state `i` at harmonic count `h` (`(0, 0)` when it
    /// keeps no harmonic).
    fn state_tail(&self, i: usize, h: usize) -> (f64, f64) {
        let mut size = self.mean(i).abs();
        // The largest amplitude among k >= h - 1, and the highest kept harmonic's.
        let (mut top, mut highest): (Option<f64>, Option<f64>) = (None, None);
        for (k, c, s) in self.harmonics(i) {
            let a = c.hypot(s);
            size = size.max(a);
            if k + 1 >= h {
                top = Some(top.map_or(a, |t| t.max(a)));
            }
            highest = Some(a);
        }
        match top.or(highest) {
            Some(t) => (size, t),
            None => (0.0, 0.0),
        }
    }
}
