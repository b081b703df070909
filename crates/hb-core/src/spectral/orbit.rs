//! A periodic solution as a truncated Fourier series: evaluation, derivatives, extremes.

use std::sync::Arc;

use crate::spectral::basis::SpectralBasis;

/// A periodic orbit `x_i(t) = mean_i + sum_k (cos_ik cos(k omega t) + sin_ik sin(k omega t))`.
///
/// Built by the solvers; output functionals ([`crate::Outputs`]) read it. The basis is shared
/// (behind an [`Arc`]): the orbits of one problem, e.g. the points of a branch, hold one basis
/// between them, and cloning an orbit copies only its coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    basis: Arc<SpectralBasis>,
    coefficients: Vec<f64>,
    omega: f64,
}

impl Orbit {
    /// An orbit from a basis (owned, or shared as an `Arc`), its coefficient vector (layout of
    /// [`crate::spectral::basis`]) and the base angular frequency.
    pub fn new(basis: impl Into<Arc<SpectralBasis>>, coefficients: Vec<f64>, omega: f64) -> Self {
        Self {
            basis: basis.into(),
            coefficients,
            omega,
        }
    }

    /// The spectral basis.
    pub fn basis(&self) -> &SpectralBasis {
        &self.basis
    }

    /// The spectral basis as shared: cloning it shares the basis with this orbit.
    pub fn shared_basis(&self) -> &Arc<SpectralBasis> {
        &self.basis
    }

    /// The coefficient vector `X`.
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// The base angular frequency `omega`.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// The period `2 pi / omega`.
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega
    }

    /// The number of states.
    pub fn dim(&self) -> usize {
        self.basis.states().len()
    }

    /// The mean of state `i` (0 when the mean is not kept).
    pub fn mean(&self, i: usize) -> f64 {
        let sb = self.basis.state(i);
        if sb.has_mean {
            self.coefficients[sb.offset]
        } else {
            0.0
        }
    }

    /// `(cos_k, sin_k)` of state `i`, or `None` when harmonic `k >= 1` is not kept.
    pub fn harmonic(&self, i: usize, k: usize) -> Option<(f64, f64)> {
        let sb = self.basis.state(i);
        let m = sb.harmonics.iter().position(|&q| q == k)?;
        let a = sb.offset + sb.cos_index(m);
        Some((self.coefficients[a], self.coefficients[a + 1]))
    }

    /// The kept harmonics of state `i` as `(k, cos_k, sin_k)`, ascending in `k`.
    pub fn harmonics(&self, i: usize) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
        let sb = self.basis.state(i);
        sb.harmonics.iter().enumerate().map(move |(m, &k)| {
            let a = sb.offset + sb.cos_index(m);
            (k, self.coefficients[a], self.coefficients[a + 1])
        })
    }

    /// The `order`-th time derivative of state `i` at time `t` (`order = 0`: the value).
    pub fn eval(&self, i: usize, t: f64, order: u32) -> f64 {
        self.eval_tau(i, self.omega * t, order) * self.omega.powi(order as i32)
    }

    /// The `order`-th derivative with respect to `tau = omega t` of state `i` at `tau`.
    pub fn eval_tau(&self, i: usize, tau: f64, order: u32) -> f64 {
        let mut v = if order == 0 { self.mean(i) } else { 0.0 };
        for (k, c, s) in self.harmonics(i) {
            let kf = k as f64;
            let (sn, cs) = (kf * tau).sin_cos();
            // d^n/dtau^n of c cos + s sin cycles through (c cos + s sin), k(s cos - c sin), ...
            let term = match order % 4 {
                0 => c * cs + s * sn,
                1 => s * cs - c * sn,
                2 => -(c * cs + s * sn),
                _ => -(s * cs - c * sn),
            };
            v += term * kf.powi(order as i32);
        }
        v
    }

    /// The minimum and maximum of state `i` over one period, located by sampling and refined by
    /// Newton's method on `x' = 0` between samples.
    pub fn extremes(&self, i: usize) -> (f64, f64) {
        let m = (16 * (2 * self.basis.harmonics() + 1)).max(64);
        let dtau = 2.0 * std::f64::consts::PI / m as f64;
        let (mut jmin, mut jmax) = (0, 0);
        let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..m {
            let v = self.eval_tau(i, j as f64 * dtau, 0);
            if v < vmin {
                vmin = v;
                jmin = j;
            }
            if v > vmax {
                vmax = v;
                jmax = j;
            }
        }
        let refine = |j: usize, better: &dyn Fn(f64, f64) -> bool, v0: f64| {
            let (lo, hi) = ((j as f64 - 1.0) * dtau, (j as f64 + 1.0) * dtau);
            let mut tau = j as f64 * dtau;
            for _ in 0..30 {
                let d1 = self.eval_tau(i, tau, 1);
                let d2 = self.eval_tau(i, tau, 2);
                if d2 == 0.0 || !d2.is_finite() {
                    break;
                }
                let next = (tau - d1 / d2).clamp(lo, hi);
                if (next - tau).abs() < 1e-15 * (1.0 + tau.abs()) {
                    tau = next;
                    break;
                }
                tau = next;
            }
            let v = self.eval_tau(i, tau, 0);
            if better(v, v0) {
                v
            } else {
                v0
            }
        };
        let min = refine(jmin, &|a, b| a < b, vmin);
        let max = refine(jmax, &|a, b| a > b, vmax);
        (min, max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::selection::HarmonicSelection;
    use approx::assert_relative_eq;

    #[test]
    fn extremes_are_refined_between_samples() {
        // x = 0.3 + cos(tau - 0.1234): max 1.3, min -0.7
        let b = SpectralBasis::new(1, &[HarmonicSelection::All], None, None).unwrap();
        let (c, s) = (0.1234f64.cos(), 0.1234f64.sin());
        let o = Orbit::new(b, vec![0.3, c, s], 2.0);
        let (lo, hi) = o.extremes(0);
        assert_relative_eq!(hi, 1.3, epsilon = 1e-14);
        assert_relative_eq!(lo, -0.7, epsilon = 1e-14);
        assert_relative_eq!(o.eval(0, 0.0617, 0), 1.3, epsilon = 1e-14);
        assert_relative_eq!(o.period(), std::f64::consts::PI, epsilon = 1e-15);
    }
}
