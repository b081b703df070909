//! A first guess from the time domain: integrate until the motion is periodic, measure the
//! period, and project the last period onto the basis.
//!
//! Used when an autonomous system comes without a frequency guess (or Newton fails from it),
//! so that e.g. Van der Pol at `mu = 10` solves from its spec alone; and, for a forced system,
//! as the fall-back start when Newton fails from the spec's start ([`guess_from_steady_state`]):
//! a forced pendulum at `Omega = 0.8` that Newton cannot reach from rest.

use std::f64::consts::PI;

use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::model::simulation;
use crate::spectral::basis::SpectralBasis;
use crate::spectral::collocation::Collocation;
use crate::time::period::settled_period;
use crate::time::simulate::{simulate, SimulationOptions};
use crate::time::validation::{run_simulation, SimulationSetup};

/// The relative variation below which the warm start's motion counts as at rest: at rest,
/// its dense output at [`WARM_START_TOLERANCE`] still wanders by ten to a hundred times the
/// tolerance (`1.6e-4` for a Brusselator below its Hopf point, states near 1.5), so the bound
/// is 300 times it.
const REST_SPREAD: f64 = 300.0 * WARM_START_TOLERANCE;

/// The step budget of each time integration of [`guess_from_steady_state`], and of every
/// eight chunks of [`guess_from_simulation`].
pub const WARM_START_MAX_STEPS: u32 = 5_000_000;

/// The integration tolerance (relative and absolute) of [`guess_from_simulation`]: the
/// guess only has to bring Newton into its quadratic range, and the period test asks for
/// `1e-4`.
pub const WARM_START_TOLERANCE: f64 = 1e-6;

/// The stage of a failed warm start.
const WARM_START: &str = "the warm start by time integration";

/// Output samples per unit of [`guess_from_simulation`] (the period hint, or `40 / 12` time
/// units without one).
const SAMPLES_PER_UNIT: usize = 200;

/// The reach of [`guess_from_simulation`] in units: what its former eight doubling attempts
/// from 12 units covered.
const REACH_UNITS: usize = 12 * 255;

/// The span a period test looks at, at least, in units (later the second half of what has
/// been integrated, so that a period far longer than the hint is still found).
const WINDOW_UNITS: usize = 12;

pub use crate::time::period::estimate_period;

/// Integrates `system` from `x0` until its motion has settled on a cycle (three successive
/// periods of state 0 and the states at their ends agree to `1e-4`,
/// [`settled_period`]), then returns the coefficients of one period projected on `basis` and
/// the angular frequency `2 pi / T`.
///
/// The integration goes in chunks of one unit (`period_hint`, or `40 / 12` time units
/// without it), 200 samples each, later an eighth of the time integrated so far, and the test
/// runs after each chunk on the last 12 units or the second half, whichever is longer: a
/// motion that settles within a few periods stops within a period of settling, not after a
/// fixed span. The reach is 3060 units (what 12 units doubled seven times covered before);
/// then the error says whether the motion came to rest.
pub fn guess_from_simulation(
    system: &dyn Dynamics,
    p: &[f64],
    x0: &[f64],
    basis: &SpectralBasis,
    period_hint: Option<f64>,
) -> Result<(Vec<f64>, f64), HbError> {
    let n = system.info().dim();
    let n_aux = simulation::auxiliary_names(system).len();
    // Each chunk may take an eighth of the former per-attempt budget: about as many steps in
    // all as the eight attempts could take (the chunks grow geometrically, some sixty over
    // the reach), so a stiff system fails with a typed error in seconds, not after the
    // default 5e7 steps of each chunk.
    let opts = SimulationOptions {
        rtol: WARM_START_TOLERANCE,
        atol: WARM_START_TOLERANCE,
        max_steps: WARM_START_MAX_STEPS / 8,
    };
    let unit = period_hint.unwrap_or(40.0 / 12.0);
    let dt = unit / SAMPLES_PER_UNIT as f64;
    let aux = vec![0.0; n_aux];
    // The record of states, its front dropped once no window can reach it.
    let mut times = vec![0.0];
    let mut values = vec![x0.to_vec()];
    let mut total = 1usize;
    let window = |total: usize| (WINDOW_UNITS * SAMPLES_PER_UNIT).max(total / 2);
    while total < REACH_UNITS * SAMPLES_PER_UNIT {
        let chunk = SAMPLES_PER_UNIT.max(total / 8);
        let (t0, start) = match (times.last(), values.last()) {
            (Some(&t), Some(v)) => (t, v.clone()),
            _ => return Err(HbError::integration(Stage::new(WARM_START), "empty record")),
        };
        let traj = simulate(
            system,
            p,
            &start,
            &aux,
            t0,
            t0 + chunk as f64 * dt,
            dt,
            &opts,
        )?;
        times.extend_from_slice(&traj.times[1..]);
        values.extend(traj.values[1..].iter().map(|v| v[..n].to_vec()));
        total += traj.values.len().saturating_sub(1);
        let from = values.len().saturating_sub(window(total));
        if let Some(t) = settled_period(&times[from..], &values[from..], n) {
            return last_period(system, p, values.last().map_or(x0, |v| v), basis, t, &opts);
        }
        times.drain(..from);
        values.drain(..from);
    }
    let advice = if period_hint.is_some() {
        "give [solve] guess, a starting orbit near the cycle"
    } else {
        "give [frequency] guess (and [solve] guess, a starting orbit near the cycle)"
    };
    let t_end = times.last().copied().unwrap_or(0.0);
    let message = match equilibrium_spread(&values, n) {
        Some(spread) => format!(
            "the time integration settled on an equilibrium (every state varies by at most \
             {spread:.1e} over the second half of {t_end:.0} time units): no limit cycle attracts this \
             start, and there may be none at these parameters; if one exists, {advice}"
        ),
        None => format!("the time integration did not settle on a periodic motion: {advice}"),
    };
    Err(HbError::integration(Stage::new(WARM_START), message))
}

/// One period `t` from the states `x`, sampled on the basis' grid and projected on `basis`,
/// with the angular frequency `2 pi / t`.
fn last_period(
    system: &dyn Dynamics,
    p: &[f64],
    x: &[f64],
    basis: &SpectralBasis,
    t: f64,
    opts: &SimulationOptions,
) -> Result<(Vec<f64>, f64), HbError> {
    let ns = basis.samples();
    let aux = vec![0.0; simulation::auxiliary_names(system).len()];
    let one = simulate(system, p, x, &aux, 0.0, t, t / ns as f64, opts)?;
    if one.values.len() < ns {
        return Err(HbError::integration(
            Stage::new(WARM_START),
            "too few samples over one period",
        ));
    }
    Ok((project(basis, &one.values[..ns]), 2.0 * PI / t))
}

/// The largest variation of any state over `values` (states first; the warm start keeps the
/// second half of its integration) when it is within [`REST_SPREAD`] of the states' size,
/// else `None`. Only asked when no period was found: the motion has come to rest.
fn equilibrium_spread(values: &[Vec<f64>], n: usize) -> Option<f64> {
    let tail = values;
    let mut spread: f64 = 0.0;
    let mut size: f64 = 0.0;
    for i in 0..n {
        let (lo, hi) = tail
            .iter()
            .map(|v| v[i])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        spread = spread.max(hi - lo);
        size = size.max(lo.abs()).max(hi.abs());
    }
    (!tail.is_empty() && spread <= REST_SPREAD * (1.0 + size)).then_some(spread)
}

/// The coefficients on `basis` of one period sampled at the basis' grid: `values[j]` holds
/// the states at `t0 + j T / N` (at least the basis' states first; more are ignored).
fn project(basis: &SpectralBasis, values: &[Vec<f64>]) -> Vec<f64> {
    let mut col = Collocation::new(basis.samples());
    let mut x = vec![0.0; basis.len()];
    for (i, sb) in basis.states().iter().enumerate() {
        let samples: Vec<f64> = values.iter().map(|v| v[i]).collect();
        col.to_coeffs(sb, &samples, &mut x[sb.offset..sb.offset + sb.len()]);
    }
    x
}

/// The periods a steady-state fall-back integrates at most ([`guess_from_steady_state`]).
pub const STEADY_STATE_MAX_PERIODS: usize = 2_000;

/// The period-to-period change below which the fall-back's motion counts as settled.
pub const STEADY_STATE_CHANGE: f64 = 1e-7;

/// The stage of a failed steady-state fall-back.
const STEADY_STATE: &str = "the fall-back start by time integration to a steady state";

/// A start for a forced system at parameters `p` (its forcing period `T = 2 pi / Omega` from
/// them): integrate from `x0` (DOP853 at `1e-10`) in chunks of 10 periods until the state at
/// the forcing phase changes by less than [`STEADY_STATE_CHANGE`] (absolute, largest over the
/// states) from one period to the next, at most [`STEADY_STATE_MAX_PERIODS`] periods, then project the
/// last period (sampled at whole multiples of `T`, so the phase is the forcing's) onto `basis`.
///
/// Returns the coefficients and the periods integrated. A motion that does not settle at the
/// forcing period in the budget (a subharmonic, quasi-periodic or chaotic response, or a slow
/// transient) is an integration error that says so.
pub fn guess_from_steady_state(
    system: &dyn Dynamics,
    p: &[f64],
    x0: &[f64],
    basis: &SpectralBasis,
) -> Result<(Vec<f64>, usize), HbError> {
    let ns = basis.samples();
    let setup = SimulationSetup {
        samples_per_period: ns,
        until_steady: Some(STEADY_STATE_CHANGE),
        max_periods: STEADY_STATE_MAX_PERIODS,
        initial: Some(x0.to_vec()),
        // No measures are needed; 0 keeps the samples per period at the basis' own.
        harmonics: 0,
        integrator: SimulationOptions {
            rtol: 1e-10,
            atol: 1e-10,
            max_steps: WARM_START_MAX_STEPS,
        },
        keep_samples: false,
        ..SimulationSetup::default()
    };
    let run = run_simulation(system, p, &setup)?;
    if run.steady != Some(true) {
        return Err(HbError::integration(
            Stage::new(STEADY_STATE),
            format!(
                "the motion from rest did not settle at the forcing period in {} periods (last \
                 period-to-period change {:.1e}): the response may be subharmonic, \
                 quasi-periodic or chaotic, or its transient slower than that",
                run.periods,
                run.change()
            ),
        ));
    }
    let (_, values) = run.last_period_samples();
    if values.len() < ns {
        return Err(HbError::integration(
            Stage::new(STEADY_STATE),
            "too few samples over the last period",
        ));
    }
    Ok((project(basis, &values[..ns]), run.periods))
}
