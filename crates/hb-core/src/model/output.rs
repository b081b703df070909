//! Output functionals: named scalars computed from a periodic solution, with their gradients
//! with respect to the coefficients.
//!
//! Generic functionals exist for every state: [`Output::Mean`], [`Output::Amplitude`] (of the
//! first kept harmonic `k >= 1`), [`Output::Harmonic`] (amplitude of harmonic `k`),
//! [`Output::Cos`], [`Output::Sin`] (its coefficients), [`Output::Phase`]
//! (`atan2(sin_k, cos_k)`), [`Output::Rms`], [`Output::Max`], [`Output::Min`], and the
//! extremes of a state's time derivative [`Output::VelocityMax`], [`Output::VelocityMin`]
//! (hb-cli reads them from names such as `amplitude(x)` and, on a structure, `max(v_q1)`). The functionals of one harmonic read 0 when the
//! basis does not keep it; [`Output::reads_harmonic`] lets a front end refuse them. A system adds its own by implementing [`Outputs`] and returning it from
//! [`Dynamics::outputs`] (e.g. the sleigh's `v_net`). Gradients are exact for the generic ones (for `max`/`min` by the envelope
//! theorem: the derivative of an extremum is the basis evaluated at the extremal time) and by
//! central differences for system outputs.

use crate::model::dynamics::Dynamics;
use crate::spectral::basis::Coefficient;
use crate::spectral::orbit::Orbit;
#[cfg(doc)]
use crate::spectral::selection::HarmonicSelection;

/// A system's own named scalar functionals of a periodic solution (a capability found through
/// [`Dynamics::outputs`]).
pub trait Outputs: Send + Sync {
    /// The output names (e.g. `v_net`), in index order.
    fn output_names(&self) -> &[String];

    /// Evaluates output `index` of [`Outputs::output_names`] on a periodic solution at
    /// parameters `p`.
    fn output(&self, index: usize, orbit: &Orbit, p: &[f64]) -> f64;
}

/// The names of `system`'s own outputs (none when it has no [`Outputs`]).
pub fn names(system: &dyn Dynamics) -> &[String] {
    system.outputs().map_or(&[], |o| o.output_names())
}

/// Evaluates `system`'s own output `index` (`NaN` when it has no such output).
pub fn system_output(system: &dyn Dynamics, index: usize, orbit: &Orbit, p: &[f64]) -> f64 {
    system
        .outputs()
        .filter(|o| index < o.output_names().len())
        .map_or(f64::NAN, |o| o.output(index, orbit, p))
}

/// A scalar functional of a periodic solution.
#[derive(Clone, Debug, PartialEq)]
pub enum Output {
    /// The mean of a state.
    Mean(usize),
    /// The amplitude of the first kept harmonic `k >= 1` of a state.
    Amplitude(usize),
    /// The amplitude `sqrt(cos_k^2 + sin_k^2)` of harmonic `k` of a state.
    Harmonic(usize, usize),
    /// The coefficient `cos_k` of harmonic `k >= 1` of a state.
    Cos(usize, usize),
    /// The coefficient `sin_k` of harmonic `k >= 1` of a state.
    Sin(usize, usize),
    /// The phase `atan2(sin_k, cos_k)` of harmonic `k >= 1` of a state, in radians in
    /// `(-pi, pi]`: the state's harmonic is `A cos(k omega t - phase)`.
    Phase(usize, usize),
    /// The root mean square of a state over one period.
    Rms(usize),
    /// The maximum of a state over one period.
    Max(usize),
    /// The minimum of a state over one period.
    Min(usize),
    /// The maximum over one period of the time derivative of a state: on a structure's
    /// orbit (the dofs), the velocity `v_q` of dof `q`.
    VelocityMax(usize),
    /// The minimum over one period of the time derivative of a state.
    VelocityMin(usize),
    /// The system's own output with this index in [`Outputs::output_names`].
    System(usize),
}

/// The time derivative of `orbit` (every state's `d/dt`, on the same basis and frequency).
pub fn velocity_orbit(orbit: &Orbit) -> Orbit {
    let mut v = vec![0.0; orbit.coefficients().len()];
    orbit.basis().differentiate(orbit.coefficients(), &mut v);
    v.iter_mut().for_each(|c| *c *= orbit.omega());
    Orbit::new(orbit.shared_basis().clone(), v, orbit.omega())
}

impl Output {
    /// The system's own output `name` (e.g. the sleigh's `v_net`), looked up in
    /// [`Outputs::output_names`]; `None` when the system has no output of that name. (The
    /// `amplitude(x)`-style names of the generic functionals are the CLI's to parse.)
    pub fn named(system: &dyn Dynamics, name: &str) -> Option<Self> {
        names(system)
            .iter()
            .position(|n| n == name)
            .map(Output::System)
    }

    /// The `(state, k)` of the one harmonic this output reads (`k = 0`: the mean), for the
    /// functionals of one harmonic; `None` for the others. A front end refuses such an output
    /// when the basis does not keep that harmonic ([`HarmonicSelection::keeps`]), since it
    /// would read 0 whatever the orbit.
    ///
    /// ```
    /// use hb_core::{HarmonicSelection, Output};
    ///
    /// assert_eq!(Output::Phase(0, 2).reads_harmonic(), Some((0, 2)));
    /// assert_eq!(Output::Max(0).reads_harmonic(), None);
    /// assert!(!HarmonicSelection::Odd.keeps(2, 5));
    /// ```
    pub fn reads_harmonic(&self) -> Option<(usize, usize)> {
        match *self {
            Output::Harmonic(i, k)
            | Output::Cos(i, k)
            | Output::Sin(i, k)
            | Output::Phase(i, k) => Some((i, k)),
            _ => None,
        }
    }

    /// The value on `orbit` at parameters `p`.
    pub fn eval(&self, system: &dyn Dynamics, orbit: &Orbit, p: &[f64]) -> f64 {
        match *self {
            Output::Cos(i, k) => orbit.harmonic(i, k).map_or(0.0, |(c, _)| c),
            Output::Sin(i, k) => orbit.harmonic(i, k).map_or(0.0, |(_, s)| s),
            Output::Phase(i, k) => orbit.harmonic(i, k).map_or(0.0, |(c, s)| s.atan2(c)),
            Output::Mean(i) => orbit.mean(i),
            Output::Amplitude(i) => orbit
                .harmonics(i)
                .next()
                .map_or(0.0, |(_, c, s)| c.hypot(s)),
            Output::Harmonic(i, k) => {
                if k == 0 {
                    orbit.mean(i).abs()
                } else {
                    orbit.harmonic(i, k).map_or(0.0, |(c, s)| c.hypot(s))
                }
            }
            Output::Rms(i) => {
                let m = orbit.mean(i);
                let h: f64 = orbit
                    .harmonics(i)
                    .map(|(_, c, s)| 0.5 * (c * c + s * s))
                    .sum();
                (m * m + h).sqrt()
            }
            Output::Max(i) => orbit.extremes(i).1,
            Output::Min(i) => orbit.extremes(i).0,
            Output::VelocityMax(i) => velocity_orbit(orbit).extremes(i).1,
            Output::VelocityMin(i) => velocity_orbit(orbit).extremes(i).0,
            Output::System(k) => system_output(system, k, orbit, p),
        }
    }

    /// Writes `d output / d X` into `grad` (length of the coefficient vector).
    pub fn gradient(&self, system: &dyn Dynamics, orbit: &Orbit, p: &[f64], grad: &mut [f64]) {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let basis = orbit.basis();
        let x = orbit.coefficients();
        let unit = |i: usize, c: Coefficient| {
            let sb = basis.state(i);
            sb.index(c).map(|a| sb.offset + a)
        };
        match *self {
            Output::Mean(i) => {
                if let Some(a) = unit(i, Coefficient::Mean) {
                    grad[a] = 1.0;
                }
            }
            Output::Amplitude(i) | Output::Harmonic(i, _) => {
                let k = match *self {
                    Output::Harmonic(_, k) => Some(k),
                    _ => basis.state(i).harmonics.first().copied(),
                };
                match k {
                    Some(0) => {
                        if let Some(a) = unit(i, Coefficient::Mean) {
                            grad[a] = x[a].signum();
                        }
                    }
                    Some(k) => {
                        if let (Some(a), Some(b)) =
                            (unit(i, Coefficient::Cos(k)), unit(i, Coefficient::Sin(k)))
                        {
                            let amp = x[a].hypot(x[b]);
                            if amp > 0.0 {
                                grad[a] = x[a] / amp;
                                grad[b] = x[b] / amp;
                            }
                        }
                    }
                    None => {}
                }
            }
            Output::Cos(i, k) => {
                if let Some(a) = unit(i, Coefficient::Cos(k)) {
                    grad[a] = 1.0;
                }
            }
            Output::Sin(i, k) => {
                if let Some(a) = unit(i, Coefficient::Sin(k)) {
                    grad[a] = 1.0;
                }
            }
            Output::Phase(i, k) => {
                if let (Some(a), Some(b)) =
                    (unit(i, Coefficient::Cos(k)), unit(i, Coefficient::Sin(k)))
                {
                    let r2 = x[a] * x[a] + x[b] * x[b];
                    if r2 > 0.0 {
                        grad[a] = -x[b] / r2;
                        grad[b] = x[a] / r2;
                    }
                }
            }
            Output::Rms(i) => {
                let rms = self.eval(system, orbit, p);
                if rms > 0.0 {
                    let sb = basis.state(i);
                    for a in 0..sb.len() {
                        let w = if sb.describe(a) == Coefficient::Mean {
                            1.0
                        } else {
                            0.5
                        };
                        grad[sb.offset + a] = w * x[sb.offset + a] / rms;
                    }
                }
            }
            Output::Max(i) | Output::Min(i) => {
                let target = self.eval(system, orbit, p);
                // The extremal time: where the orbit attains the value (refined in `extremes`).
                let tau = extremal_tau(orbit, i, target);
                let sb = basis.state(i);
                for a in 0..sb.len() {
                    grad[sb.offset + a] = match sb.describe(a) {
                        Coefficient::Mean => 1.0,
                        Coefficient::Cos(k) => (k as f64 * tau).cos(),
                        Coefficient::Sin(k) => (k as f64 * tau).sin(),
                    };
                }
            }
            Output::VelocityMax(i) | Output::VelocityMin(i) => {
                // v(tau) = omega sum_k k (s_k cos k tau - c_k sin k tau), at its extremal time.
                let target = self.eval(system, orbit, p);
                let tau = extremal_tau(&velocity_orbit(orbit), i, target);
                let w = orbit.omega();
                let sb = basis.state(i);
                for a in 0..sb.len() {
                    grad[sb.offset + a] = match sb.describe(a) {
                        Coefficient::Mean => 0.0,
                        Coefficient::Cos(k) => -w * k as f64 * (k as f64 * tau).sin(),
                        Coefficient::Sin(k) => w * k as f64 * (k as f64 * tau).cos(),
                    };
                }
            }
            Output::System(_) => self.differences(system, &mut orbit.clone(), p, grad),
        }
    }

    /// [`Output::gradient`], perturbing `orbit` in place (and restoring it exactly) where the
    /// gradient is taken by differences: a system's own outputs then cost no allocation.
    pub fn gradient_in_place(
        &self,
        system: &dyn Dynamics,
        orbit: &mut Orbit,
        p: &[f64],
        grad: &mut [f64],
    ) {
        match self {
            Output::System(_) => self.differences(system, orbit, p, grad),
            _ => self.gradient(system, orbit, p, grad),
        }
    }

    /// The gradient by central differences in each coefficient of `orbit`, which is
    /// perturbed and restored.
    fn differences(&self, system: &dyn Dynamics, orbit: &mut Orbit, p: &[f64], grad: &mut [f64]) {
        for (j, g) in grad.iter_mut().enumerate().take(orbit.coefficients().len()) {
            let x = orbit.coefficients()[j];
            let h = 1e-7 * (1.0 + x.abs());
            orbit.coefficients_mut()[j] = x + h;
            let fp = self.eval(system, orbit, p);
            orbit.coefficients_mut()[j] = x - h;
            let fm = self.eval(system, orbit, p);
            orbit.coefficients_mut()[j] = x;
            *g = (fp - fm) / (2.0 * h);
        }
    }
}

/// The `tau` at which state `i` of `orbit` is nearest `value`, found on a fine grid then
/// refined by Newton on `x(tau) - value` through `x'` = 0 neighbourhoods (secant on `x'`).
fn extremal_tau(orbit: &Orbit, i: usize, value: f64) -> f64 {
    let m = (16 * (2 * orbit.basis().harmonics() + 1)).max(64);
    let dtau = 2.0 * std::f64::consts::PI / m as f64;
    let mut best = (f64::INFINITY, 0.0);
    for j in 0..m {
        let tau = j as f64 * dtau;
        let d = (orbit.eval_tau(i, tau, 0) - value).abs();
        if d < best.0 {
            best = (d, tau);
        }
    }
    let mut tau = best.1;
    for _ in 0..30 {
        let (d1, d2) = (orbit.eval_tau(i, tau, 1), orbit.eval_tau(i, tau, 2));
        if d2 == 0.0 || !d2.is_finite() {
            break;
        }
        let next = (tau - d1 / d2).clamp(best.1 - dtau, best.1 + dtau);
        if (next - tau).abs() < 1e-15 {
            break;
        }
        tau = next;
    }
    tau
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_models::LinearOscillator;
    use crate::spectral::basis::SpectralBasis;
    use crate::spectral::selection::HarmonicSelection;

    /// Every generic functional's gradient against central differences of its value, on a
    /// two-state orbit with three harmonics (values away from kinks: no coefficient is zero).
    #[test]
    fn gradients_match_central_differences() {
        let basis = SpectralBasis::new(
            3,
            &[HarmonicSelection::All, HarmonicSelection::All],
            None,
            None,
        )
        .unwrap();
        let x: Vec<f64> = (0..basis.len())
            .map(|j| 0.3 + 0.7 * ((j as f64) * 1.3).sin())
            .collect();
        let orbit = Orbit::new(basis.clone(), x.clone(), 1.4);
        let system = LinearOscillator;
        let outputs = [
            Output::Mean(1),
            Output::Amplitude(0),
            Output::Harmonic(1, 2),
            Output::Cos(0, 3),
            Output::Sin(1, 1),
            Output::Phase(0, 2),
            Output::Rms(1),
            Output::Max(0),
            Output::Min(1),
            Output::VelocityMax(0),
            Output::VelocityMin(1),
        ];
        let mut grad = vec![0.0; x.len()];
        for out in &outputs {
            out.gradient(&system, &orbit, &[], &mut grad);
            for j in 0..x.len() {
                let h = 1e-6;
                let mut xp = x.clone();
                xp[j] += h;
                let mut xm = x.clone();
                xm[j] -= h;
                let fp = out.eval(&system, &Orbit::new(basis.clone(), xp, 1.4), &[]);
                let fm = out.eval(&system, &Orbit::new(basis.clone(), xm, 1.4), &[]);
                let fd = (fp - fm) / (2.0 * h);
                assert!(
                    (grad[j] - fd).abs() < 1e-7,
                    "{out:?}, coefficient {j}: {} vs {fd}",
                    grad[j]
                );
            }
        }
    }

    #[test]
    fn the_coefficients_and_phase_of_a_known_orbit() {
        // x = 2 cos(tau - 0.5): cos_1 = 2 cos 0.5, sin_1 = 2 sin 0.5, phase 0.5.
        let basis = SpectralBasis::new(1, &[HarmonicSelection::All], None, None).unwrap();
        let orbit = Orbit::new(
            basis,
            vec![0.0, 2.0 * 0.5f64.cos(), 2.0 * 0.5f64.sin()],
            1.0,
        );
        let system = LinearOscillator;
        let v = |o: Output| o.eval(&system, &orbit, &[]);
        assert!((v(Output::Cos(0, 1)) - 2.0 * 0.5f64.cos()).abs() < 1e-15);
        assert!((v(Output::Sin(0, 1)) - 2.0 * 0.5f64.sin()).abs() < 1e-15);
        assert!((v(Output::Phase(0, 1)) - 0.5).abs() < 1e-15);
        assert!((v(Output::Max(0)) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn velocity_extremes_are_those_of_the_sampled_derivative() {
        // x = 0.3 + cos(tau) + 0.4 sin(2 tau) at omega = 1.7: its derivative by central
        // differences of the orbit's values on a fine grid, independent of the coefficients'
        // differentiation.
        let basis = SpectralBasis::new(2, &[HarmonicSelection::All], None, None).unwrap();
        let orbit = Orbit::new(basis, vec![0.3, 1.0, 0.0, 0.0, 0.4], 1.7);
        let (period, n) = (orbit.period(), 20_000);
        let h = 1e-6;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..n {
            let t = period * j as f64 / n as f64;
            let d = (orbit.eval(0, t + h, 0) - orbit.eval(0, t - h, 0)) / (2.0 * h);
            lo = lo.min(d);
            hi = hi.max(d);
        }
        let system = LinearOscillator;
        let vmax = Output::VelocityMax(0).eval(&system, &orbit, &[]);
        let vmin = Output::VelocityMin(0).eval(&system, &orbit, &[]);
        // The grid's extremes are within (grid step)^2 of the refined ones, inside them up to
        // the differences' rounding (about 1e-10).
        assert!(vmax >= hi - 1e-9 && vmax - hi < 1e-6, "{vmax} vs {hi}");
        assert!(vmin <= lo + 1e-9 && lo - vmin < 1e-6, "{vmin} vs {lo}");
    }
}
