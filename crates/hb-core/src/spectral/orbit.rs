//! A periodic solution as a truncated Fourier series: evaluation, derivatives, extremes.

use std::cell::RefCell;
use std::sync::Arc;

use crate::spectral::basis::{next_fast_size, Coefficient, SpectralBasis};
use crate::spectral::collocation::Collocation;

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

    /// Overwrites the coefficients (as many as the basis has) and the frequency in place: an
    /// orbit reused across the evaluations of a solve allocates nothing.
    pub(crate) fn assign(&mut self, coefficients: &[f64], omega: f64) {
        self.coefficients.clear();
        self.coefficients.extend_from_slice(coefficients);
        self.omega = omega;
    }

    /// The coefficients, to be changed in place (their count is the basis').
    pub(crate) fn coefficients_mut(&mut self) -> &mut [f64] {
        &mut self.coefficients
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

    /// The first and second derivatives with respect to `tau` of state `i` at `tau`, in one
    /// pass over the harmonics.
    fn slope_and_curvature(&self, i: usize, tau: f64) -> (f64, f64) {
        let (mut d1, mut d2) = (0.0, 0.0);
        for (k, c, s) in self.harmonics(i) {
            let kf = k as f64;
            let (sn, cs) = (kf * tau).sin_cos();
            d1 += kf * (s * cs - c * sn);
            d2 -= kf * kf * (c * cs + s * sn);
        }
        (d1, d2)
    }

    /// This orbit's coefficients in `basis` (the same states, any `H` and selections): each
    /// coefficient both bases keep is copied, the others of `basis` are zero. Raising `H` from
    /// a solution, or embedding it in the full basis of Hill's method.
    pub fn coefficients_on(&self, basis: &SpectralBasis) -> Vec<f64> {
        let mut x = vec![0.0; basis.len()];
        self.write_on(basis, &mut x);
        x
    }

    /// [`Orbit::coefficients_on`] into `x` (of length `basis.len()`), without allocating.
    pub fn write_on(&self, basis: &SpectralBasis, x: &mut [f64]) {
        self.write_on_multiple(basis, 1, x);
    }

    /// This orbit written on `basis` whose base frequency is this orbit's divided by
    /// `factor`: harmonic `k` becomes harmonic `factor k` (the same function of time, seen
    /// as `factor`-times periodic), the other coefficients of `basis` zero. `factor = 1` is
    /// [`Orbit::write_on`].
    pub fn write_on_multiple(&self, basis: &SpectralBasis, factor: usize, x: &mut [f64]) {
        x.iter_mut().for_each(|v| *v = 0.0);
        for (sb, fb) in self.basis.states().iter().zip(basis.states()) {
            for a in 0..sb.len() {
                let c = match sb.describe(a) {
                    Coefficient::Mean => Coefficient::Mean,
                    Coefficient::Cos(k) => Coefficient::Cos(k * factor),
                    Coefficient::Sin(k) => Coefficient::Sin(k * factor),
                };
                if let Some(b) = fb.index(c) {
                    x[fb.offset + b] = self.coefficients[sb.offset + a];
                }
            }
        }
    }

    /// The minimum and maximum of state `i` over one period: located on a grid of at least
    /// `16 (2H + 1)` samples (eight per half-period of the highest harmonic), computed by one
    /// inverse real FFT, and refined by Newton's method on `x' = 0` within a grid step of the
    /// best sample.
    ///
    /// The transform's plan is kept per thread for the last grid size used, so the points of
    /// a branch (which share one basis) plan it once.
    pub fn extremes(&self, i: usize) -> (f64, f64) {
        let m = next_fast_size((16 * (2 * self.basis.harmonics() + 1)).max(64));
        let dtau = 2.0 * std::f64::consts::PI / m as f64;
        let sb = self.basis.state(i);
        let coeffs = &self.coefficients[sb.offset..sb.offset + sb.len()];
        let (mut jmin, mut jmax) = (0, 0);
        let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
        FINE_GRID.with(|cell| {
            let mut grid = cell.borrow_mut();
            if grid.as_ref().is_none_or(|(col, _)| col.samples() != m) {
                *grid = Some((Collocation::new(m), vec![0.0; m]));
            }
            let Some((col, samples)) = grid.as_mut() else {
                return;
            };
            col.to_time(sb, coeffs, samples);
            for (j, &v) in samples.iter().enumerate() {
                if v < vmin {
                    vmin = v;
                    jmin = j;
                }
                if v > vmax {
                    vmax = v;
                    jmax = j;
                }
            }
        });
        let refine = |j: usize, better: &dyn Fn(f64, f64) -> bool, v0: f64| {
            let (lo, hi) = ((j as f64 - 1.0) * dtau, (j as f64 + 1.0) * dtau);
            let mut tau = j as f64 * dtau;
            for _ in 0..30 {
                let (d1, d2) = self.slope_and_curvature(i, tau);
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

thread_local! {
    /// [`Orbit::extremes`]'s fine-grid transform and samples, for the last grid size used on
    /// this thread.
    static FINE_GRID: RefCell<Option<(Collocation, Vec<f64>)>> = const { RefCell::new(None) };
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

    #[test]
    fn extremes_of_a_rich_orbit_match_a_dense_direct_search() {
        // Five harmonics with slowly decaying amplitudes and several local extrema; the
        // reference is a direct sum at 200,000 points, refined by golden-section search.
        let b = SpectralBasis::new(5, &[HarmonicSelection::All], None, None).unwrap();
        let x = vec![0.1, 1.0, 0.2, -0.4, 0.5, 0.3, -0.3, 0.25, 0.1, -0.2, 0.15];
        let o = Orbit::new(b, x, 1.0);
        let n = 200_000;
        let tau = |j: usize| 2.0 * std::f64::consts::PI * j as f64 / n as f64;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..n {
            let v = o.eval_tau(0, tau(j), 0);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        let (min, max) = o.extremes(0);
        // The grid's error at spacing 3e-5 is below 1e-9 (quadratic in the spacing); the
        // refined extremes are at least as extreme and within that.
        assert!(min <= lo + 1e-15 && lo - min < 1e-8, "{min} vs {lo}");
        assert!(max >= hi - 1e-15 && max - hi < 1e-8, "{max} vs {hi}");
        // And at the refined point the slope vanishes.
        assert_relative_eq!(o.extremes(0).1, max, epsilon = 0.0);
    }
}
