//! Output functionals: named scalars computed from a periodic solution, with their gradients
//! with respect to the coefficients.
//!
//! Generic functionals exist for every state: [`Output::Mean`], [`Output::Amplitude`] (of the
//! first kept harmonic `k >= 1`), [`Output::Harmonic`] (amplitude of harmonic `k`),
//! [`Output::Rms`], [`Output::Max`], [`Output::Min`] (hb-cli reads them from names such as
//! `amplitude(x)`). A system adds its own by implementing [`Outputs`] and returning it from
//! [`Dynamics::outputs`] (e.g. the sleigh's `v_net`). Gradients are exact for the generic ones (for `max`/`min` by the envelope
//! theorem: the derivative of an extremum is the basis evaluated at the extremal time) and by
//! central differences for system outputs.

use crate::model::dynamics::Dynamics;
use crate::spectral::basis::Coefficient;
use crate::spectral::orbit::Orbit;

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
    /// The root mean square of a state over one period.
    Rms(usize),
    /// The maximum of a state over one period.
    Max(usize),
    /// The minimum of a state over one period.
    Min(usize),
    /// The system's own output with this index in [`Outputs::output_names`].
    System(usize),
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

    /// The value on `orbit` at parameters `p`.
    pub fn eval(&self, system: &dyn Dynamics, orbit: &Orbit, p: &[f64]) -> f64 {
        match *self {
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
            Output::System(_) => {
                let mut xx = x.to_vec();
                for j in 0..xx.len() {
                    let h = 1e-7 * (1.0 + x[j].abs());
                    xx[j] = x[j] + h;
                    let fp = self.eval(
                        system,
                        &Orbit::new(basis.clone(), xx.clone(), orbit.omega()),
                        p,
                    );
                    xx[j] = x[j] - h;
                    let fm = self.eval(
                        system,
                        &Orbit::new(basis.clone(), xx.clone(), orbit.omega()),
                        p,
                    );
                    xx[j] = x[j];
                    grad[j] = (fp - fm) / (2.0 * h);
                }
            }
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
