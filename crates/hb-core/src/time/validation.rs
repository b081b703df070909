//! Harmonic balance checked against the time domain, as the paper does in its sections 3-4:
//! simulate to steady state, measure the last period, and compare.
//!
//! [`run_simulation`] integrates from an initial state, `periods` periods of the forcing (or,
//! for autonomous systems, a time span whose last period is measured with the period found by
//! upward crossings), reports the period-to-period change of the state at the forcing phase
//! (`max_i |x_i(kT) - x_i((k-1)T)|`, the steady-state measure) and can stop once it falls below
//! a tolerance. [`compare`] gives the paper's error (14) generalised to every state,
//! `e = sqrt(sum_i (mean_i - mean_i*)^2 + (A_i - A_i*)^2)` with `A` half the peak-to-peak range
//! (the paper's net amplitude; for the paper's one-harmonic ansatz it equals the harmonic's
//! amplitude), the error of every output the simulation also measures (e.g. `v_net`, eq. 19),
//! and the largest pointwise difference between the HB orbit and the simulated last period.

use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::model::info::FrequencyKind;
use crate::model::simulation;
use crate::spectral::orbit::Orbit;
use crate::time::measure::{last_period, PeriodMeasures};
use crate::time::simulate::{simulate, SimulationOptions, Trajectory};

/// How to simulate. Every default is documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationSetup {
    /// Forcing periods to integrate (forced systems). Default 400.
    pub periods: usize,
    /// For autonomous systems: the time span. Default `None`: 400 time units.
    pub span: Option<f64>,
    /// Output samples per period. Default 128.
    pub samples_per_period: usize,
    /// Stop once the period-to-period change falls below this. Default `None`.
    pub until_steady: Option<f64>,
    /// The cap on periods with `until_steady`. Default 20000.
    pub max_periods: usize,
    /// The initial state (`None`: rest).
    pub initial: Option<Vec<f64>>,
    /// Harmonics measured in the last period. Default 8.
    pub harmonics: usize,
    /// Integrator options. Default: DOP853 at `1e-12`.
    pub integrator: SimulationOptions,
    /// Keep every sample in [`SimulationRun::trajectory`] (for a file of samples or a plot of
    /// the transient). Default `true`. With `false` a forced run keeps only its last period
    /// and the one before it, so memory does not grow with `periods`; it then integrates in
    /// chunks of 10 periods (as `until_steady` does), which agrees with one piece to the
    /// integrator's tolerance, not bit for bit.
    pub keep_samples: bool,
}

/// What a simulation will hold and how long it integrates, from its setup alone
/// ([`SimulationSetup::estimate`]), before anything is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationEstimate {
    /// Samples held at once (`f64`: absurd setups overflow any integer).
    pub samples: f64,
    /// The memory of those samples, in bytes.
    pub bytes: f64,
    /// Output samples computed in all (the integrator's work is at least this many steps of
    /// the output grid, usually more).
    pub computed: f64,
}

impl SimulationSetup {
    /// The samples per period actually used (at least `2 harmonics + 2`).
    pub fn samples_used(&self) -> usize {
        self.samples_per_period.max(2 * self.harmonics + 2)
    }

    /// Estimates the samples and memory of a run of a system with `states` states and
    /// `auxiliary` auxiliary quantities, forced or `autonomous`: a forced run samples
    /// `periods` (or, until steady, `max_periods`) periods at [`Self::samples_used`] per
    /// period; an autonomous one its span at `min(span / 200000, 0.01)` (the rough pass that
    /// finds the period) plus one sampled period. Each sample is a vector of the states and
    /// auxiliary quantities with its time (`8 (n + 1) + 40` bytes with the vector's header and
    /// the allocator's overhead).
    pub fn estimate(
        &self,
        states: usize,
        auxiliary: usize,
        autonomous: bool,
    ) -> SimulationEstimate {
        let s = self.samples_used() as f64;
        let computed = if autonomous {
            let span = self.span.unwrap_or(400.0);
            let dt = (span / 200_000.0).min(0.01);
            span / dt + 1.0 + s
        } else {
            let periods = if self.until_steady.is_some() {
                self.max_periods
            } else {
                self.periods
            };
            periods as f64 * s + 1.0
        };
        let samples = if self.keep_samples || autonomous {
            computed
        } else {
            computed.min(2.0 * s + 1.0)
        };
        let per_sample = 8.0 * (states + auxiliary + 1) as f64 + 40.0;
        SimulationEstimate {
            samples,
            bytes: samples * per_sample,
            computed,
        }
    }
}

impl Default for SimulationSetup {
    fn default() -> Self {
        Self {
            periods: 400,
            span: None,
            samples_per_period: 128,
            until_steady: None,
            max_periods: 20_000,
            initial: None,
            harmonics: 8,
            integrator: SimulationOptions::default(),
            keep_samples: true,
        }
    }
}

/// What a simulation found.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationRun {
    /// The period used for the measures (forcing period, or measured for autonomous systems).
    pub period: f64,
    /// Periods integrated (forced systems).
    pub periods: usize,
    /// The final time.
    pub t_end: f64,
    /// The final states followed by the auxiliary quantities.
    pub final_state: Vec<f64>,
    /// The names of the states followed by the auxiliary quantities.
    pub names: Vec<String>,
    /// Measures of the last period for every state and auxiliary quantity, in `names` order.
    pub last_period: Vec<PeriodMeasures>,
    /// The system's simulation outputs over the last period.
    pub outputs: Vec<(String, f64)>,
    /// The period-to-period change after each period (forced systems).
    pub changes: Vec<f64>,
    /// Whether `until_steady` was met (`None` when it was not asked).
    pub steady: Option<bool>,
    /// Every sample (states and auxiliary quantities).
    pub trajectory: Trajectory,
}

impl SimulationRun {
    /// The last period-to-period change (`NaN` when not measured).
    pub fn change(&self) -> f64 {
        self.changes.last().copied().unwrap_or(f64::NAN)
    }

    /// The samples of the last period, its end included.
    pub fn last_period_samples(&self) -> (&[f64], &[Vec<f64>]) {
        let s = self.samples_per_period();
        let n = self.trajectory.values.len();
        let a = n.saturating_sub(s + 1);
        (&self.trajectory.times[a..], &self.trajectory.values[a..])
    }

    /// Samples per period of the trajectory.
    pub fn samples_per_period(&self) -> usize {
        let dt = self
            .trajectory
            .times
            .get(1)
            .map_or(self.period, |t1| t1 - self.trajectory.times[0]);
        (self.period / dt).round().max(1.0) as usize
    }
}

/// The system's simulation outputs evaluated on each whole period of `traj`, as
/// `(end time, values)`: how the measured outputs settle (the paper's Fig. 5).
pub fn period_outputs(
    system: &dyn Dynamics,
    p: &[f64],
    traj: &Trajectory,
    samples_per_period: usize,
) -> Vec<(f64, Vec<f64>)> {
    let names = simulation::output_names(system);
    let s = samples_per_period;
    let mut out = Vec::new();
    if s == 0 {
        // No period to step by (the loop below would not advance).
        return out;
    }
    let mut a = 0;
    while a + s < traj.values.len() {
        let times = &traj.times[a..=a + s];
        let values = &traj.values[a..=a + s];
        let v = match system.simulation() {
            Some(extras) => (0..names.len())
                .map(|k| extras.simulation_output(k, times, values, p))
                .collect(),
            None => Vec::new(),
        };
        out.push((times[s], v));
        a += s;
    }
    out
}

/// Integrates `system` at parameters `p` as `setup` says and measures the last period.
pub fn run_simulation(
    system: &dyn Dynamics,
    p: &[f64],
    setup: &SimulationSetup,
) -> Result<SimulationRun, HbError> {
    let n = system.info().dim();
    let n_aux = simulation::auxiliary_names(system).len();
    let s = setup.samples_per_period.max(2 * setup.harmonics + 2);
    let x0 = match &setup.initial {
        Some(x) if x.len() == n => x.clone(),
        Some(x) => {
            return Err(HbError::InvalidInput(format!(
                "the initial state has {} values, the system {n} states",
                x.len()
            )))
        }
        None => vec![0.0; n],
    };
    let mut names = system.info().state_names().to_vec();
    names.extend_from_slice(simulation::auxiliary_names(system));
    let (traj, period, periods, changes, steady) = match system.info().frequency() {
        FrequencyKind::Parameter(i) => {
            let omega = p.get(i).copied().unwrap_or(f64::NAN);
            if !(omega.is_finite() && omega > 0.0) {
                return Err(HbError::InvalidInput(format!(
                    "the forcing frequency must be positive, got {}",
                    crate::error::number(omega)
                )));
            }
            let period = 2.0 * std::f64::consts::PI / omega;
            forced_run(system, p, &x0, n_aux, period, s, setup)
                .map(|(t, k, c, st)| (t, period, k, c, st))?
        }
        FrequencyKind::Autonomous => {
            let span = setup.span.unwrap_or(400.0);
            let dt_fine = (span / 200_000.0).min(0.01);
            let z0 = vec![0.0; n_aux];
            let rough = simulate(system, p, &x0, &z0, 0.0, span, dt_fine, &setup.integrator)?;
            let period = crate::time::period::estimate_period(&rough).ok_or_else(|| {
                HbError::integration(
                    Stage::new("the validation's period estimate"),
                    "no periodic motion found in the span: lengthen it",
                )
            })?;
            // Measure one more period from the end, sampled uniformly.
            let last = rough.last().map(|v| v.to_vec()).unwrap_or_default();
            let tail = simulate(
                system,
                p,
                &last[..n],
                &last[n..],
                span,
                span + period,
                period / s as f64,
                &setup.integrator,
            )?;
            let mut traj = rough;
            // Keep the coarse transient and the sampled last period.
            traj.times.extend_from_slice(&tail.times[1..]);
            traj.values.extend_from_slice(&tail.values[1..]);
            (traj, period, 0, Vec::new(), None)
        }
    };
    let len = traj.values.len();
    let last_traj = Trajectory {
        times: traj.times[len.saturating_sub(s + 1)..].to_vec(),
        values: traj.values[len.saturating_sub(s + 1)..].to_vec(),
        dim: n,
    };
    let measures = (0..n + n_aux)
        .map(|i| last_period(&last_traj, i, s, setup.harmonics))
        .collect::<Result<Vec<_>, _>>()?;
    let outputs = match system.simulation() {
        Some(extras) => extras
            .simulation_output_names()
            .iter()
            .enumerate()
            .map(|(k, name)| {
                (
                    name.clone(),
                    extras.simulation_output(k, &last_traj.times, &last_traj.values, p),
                )
            })
            .collect(),
        None => Vec::new(),
    };
    Ok(SimulationRun {
        period,
        periods,
        t_end: traj.times.last().copied().unwrap_or(0.0),
        final_state: traj.values.last().cloned().unwrap_or_default(),
        names,
        last_period: measures,
        outputs,
        changes,
        steady,
        trajectory: traj,
    })
}

type ForcedResult = (Trajectory, usize, Vec<f64>, Option<bool>);

/// Integrates period chunks, recording the change at the forcing phase after each period.
fn forced_run(
    system: &dyn Dynamics,
    p: &[f64],
    x0: &[f64],
    n_aux: usize,
    period: f64,
    s: usize,
    setup: &SimulationSetup,
) -> Result<ForcedResult, HbError> {
    let n = x0.len();
    let dt = period / s as f64;
    let target = if setup.until_steady.is_some() {
        setup.max_periods
    } else {
        setup.periods
    };
    // In chunks of 10 periods when checking for steadiness or keeping only the last periods
    // (so that no chunk's samples pile up); else in one piece.
    let chunk = if setup.until_steady.is_some() || !setup.keep_samples {
        10
    } else {
        target.max(1)
    };
    let mut traj = Trajectory {
        times: vec![0.0],
        values: vec![[x0.to_vec(), vec![0.0; n_aux]].concat()],
        dim: n,
    };
    let mut changes = Vec::new();
    let mut done = 0usize;
    let mut steady = setup.until_steady.map(|_| false);
    while done < target {
        let k = chunk.min(target - done);
        let t0 = done as f64 * period;
        let start = traj.values.last().cloned().unwrap_or_default();
        let part = simulate(
            system,
            p,
            &start[..n],
            &start[n..],
            t0,
            t0 + k as f64 * period,
            dt,
            &setup.integrator,
        )?;
        for j in 1..part.values.len() {
            traj.times.push(t0 + j as f64 * dt);
            traj.values.push(part.values[j].clone());
            let idx = traj.values.len() - 1;
            if idx % s == 0 && idx >= s {
                let (a, b) = (&traj.values[idx], &traj.values[idx - s]);
                let c = a[..n]
                    .iter()
                    .zip(&b[..n])
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
                changes.push(c);
            }
        }
        done += k;
        if !setup.keep_samples && traj.values.len() > 2 * s + 1 {
            // Only the last period and the one before it are needed (the measures and the
            // next period-to-period change); `idx % s` above stays aligned because whole
            // periods are dropped.
            let drop = (traj.values.len() - (s + 1)) / s * s;
            traj.times.drain(..drop);
            traj.values.drain(..drop);
        }
        if let (Some(tol), Some(&c)) = (setup.until_steady, changes.last()) {
            if c < tol {
                steady = Some(true);
                break;
            }
        }
    }
    Ok((traj, done, changes, steady))
}

/// How one state compares.
#[derive(Clone, Debug, PartialEq)]
pub struct StateComparison {
    /// The state's name.
    pub name: String,
    /// Mean by HB and by simulation.
    pub mean: (f64, f64),
    /// Half peak-to-peak amplitude by HB and by simulation.
    pub amplitude: (f64, f64),
}

/// HB against simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Validation {
    /// The paper's error (14), generalised to every state.
    pub error: f64,
    /// Per-state means and amplitudes.
    pub states: Vec<StateComparison>,
    /// Outputs measured both ways: name, HB value, simulated value, absolute difference.
    pub outputs: Vec<(String, f64, f64, f64)>,
    /// The largest pointwise difference over the last period between the HB orbit and the
    /// simulation (after the best time shift for autonomous systems).
    pub max_pointwise: f64,
    /// The time shift applied to the HB orbit (0 for forced systems).
    pub shift: f64,
}

/// Compares an HB orbit and its outputs (name, value) with a simulation of the same system and
/// parameters. With an [`HbSolution`](crate::HbSolution) `sol`:
/// `compare(system, &sol.orbit, &sol.outputs, &run)`.
pub fn compare(
    system: &dyn Dynamics,
    orbit: &Orbit,
    outputs: &[(String, f64)],
    run: &SimulationRun,
) -> Validation {
    let n = orbit.dim();
    let mut states = Vec::with_capacity(n);
    let mut sum = 0.0;
    for (i, name) in system.info().state_names().iter().enumerate().take(n) {
        let (lo, hi) = orbit.extremes(i);
        let hb = (orbit.mean(i), 0.5 * (hi - lo));
        let m = &run.last_period[i];
        let sim = (m.mean, m.amplitude);
        sum += (hb.0 - sim.0).powi(2) + (hb.1 - sim.1).powi(2);
        states.push(StateComparison {
            name: name.clone(),
            mean: (hb.0, sim.0),
            amplitude: (hb.1, sim.1),
        });
    }
    let outputs = outputs
        .iter()
        .filter_map(|(name, v)| {
            run.outputs
                .iter()
                .find(|(s, _)| s == name)
                .map(|(_, w)| (name.clone(), *v, *w, (v - w).abs()))
        })
        .collect();
    let (times, values) = run.last_period_samples();
    let diff = |shift: f64| {
        times
            .iter()
            .zip(values)
            .map(|(t, v)| {
                (0..n)
                    .map(|i| (orbit.eval(i, t + shift, 0) - v[i]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    };
    let shift = match system.info().frequency() {
        FrequencyKind::Parameter(_) => 0.0,
        FrequencyKind::Autonomous => best_shift(&diff, orbit.period()),
    };
    Validation {
        error: sum.sqrt(),
        states,
        outputs,
        max_pointwise: diff(shift),
        shift,
    }
}

/// The shift in `[0, period)` minimising `f`, by a grid then golden-section refinement.
fn best_shift(f: &dyn Fn(f64) -> f64, period: f64) -> f64 {
    let m = 512;
    let h = period / m as f64;
    let (mut best, mut at) = (f64::INFINITY, 0.0);
    for j in 0..m {
        let v = f(j as f64 * h);
        if v < best {
            best = v;
            at = j as f64 * h;
        }
    }
    let (mut a, mut b) = (at - h, at + h);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}
