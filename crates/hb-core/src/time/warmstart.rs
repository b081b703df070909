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
use crate::time::simulate::{simulate, SimulationOptions, Trajectory};
use crate::time::validation::{run_simulation, SimulationSetup};

/// The step budget of each time integration of [`guess_from_simulation`].
pub const WARM_START_MAX_STEPS: u32 = 5_000_000;

/// The stage of a failed warm start.
const WARM_START: &str = "the warm start by time integration";

/// Upward crossings of component 0 through `level` in `samples`, as interpolated times.
fn crossings(times: &[f64], values: &[Vec<f64>], level: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 1..values.len() {
        let (a, b) = (values[k - 1][0] - level, values[k][0] - level);
        if a < 0.0 && b >= 0.0 {
            let s = a / (a - b);
            out.push(times[k - 1] + s * (times[k] - times[k - 1]));
        }
    }
    out
}

/// The period of the motion in the second half of `traj`, from the last three intervals
/// between upward crossings of state 0 through its mean there, if they agree to `1e-4`.
pub fn estimate_period(traj: &Trajectory) -> Option<f64> {
    let half = traj.values.len() / 2;
    let tail = &traj.values[half..];
    if tail.is_empty() {
        return None;
    }
    let mean = tail.iter().map(|v| v[0]).sum::<f64>() / tail.len() as f64;
    let cross = crossings(&traj.times[half..], tail, mean);
    let k = cross.len();
    if k < 4 {
        return None;
    }
    let periods = [
        cross[k - 1] - cross[k - 2],
        cross[k - 2] - cross[k - 3],
        cross[k - 3] - cross[k - 4],
    ];
    let t = periods[0];
    let spread = periods.iter().map(|q| (q - t).abs()).fold(0.0, f64::max);
    (t > 0.0 && spread <= 1e-4 * t).then_some(t)
}

/// Integrates `system` from `x0` until three successive periods of state 0 agree to `1e-4`
/// relative (doubling the span up to a cap), then returns the coefficients of one period
/// projected on `basis` and the angular frequency `2 pi / T`.
///
/// `period_hint` sets the initial span (12 periods); without it, 40 time units. Each further
/// attempt continues from the last one's end over twice the span, eight attempts at most.
pub fn guess_from_simulation(
    system: &dyn Dynamics,
    p: &[f64],
    x0: &[f64],
    basis: &SpectralBasis,
    period_hint: Option<f64>,
) -> Result<(Vec<f64>, f64), HbError> {
    let n = system.info().dim();
    let n_aux = simulation::auxiliary_names(system).len();
    // A step budget per integration: the longest attempt spans 5120 time units, so 5e6
    // steps allow steps down to 1e-3 on average, far below what a non-stiff self-excited
    // system needs; a stiffer one fails with a typed error in seconds, not after the
    // default 5e7 steps of each of the five attempts.
    // Tolerances of 1e-8: the guess only has to bring Newton into its quadratic range, and
    // the period test asks for 1e-4.
    let opts = SimulationOptions {
        rtol: 1e-8,
        atol: 1e-8,
        max_steps: WARM_START_MAX_STEPS,
    };
    // Short spans first, each continuing from the last one's end and doubling, so that a
    // transient that dies fast costs little: 12 periods of the hint (or 40 time units), up to
    // 256 times that in all.
    let mut span = period_hint.map_or(40.0, |t| 12.0 * t);
    let mut start = x0.to_vec();
    let mut settled_at: Option<(f64, f64)> = None;
    for _attempt in 0..8 {
        let dt = period_hint.map_or(0.02, |t| t / 200.0).min(span / 2000.0);
        let traj = simulate(system, p, &start, &vec![0.0; n_aux], 0.0, span, dt, &opts)?;
        if let Some(t) = estimate_period(&traj) {
            // One more period from the final state, sampled on the basis' grid.
            let last = traj
                .last()
                .ok_or_else(|| HbError::integration(Stage::new(WARM_START), "empty trajectory"))?;
            let ns = basis.samples();
            let one = simulate(
                system,
                p,
                &last[..n],
                &vec![0.0; n_aux],
                0.0,
                t,
                t / ns as f64,
                &opts,
            )?;
            if one.values.len() < ns {
                return Err(HbError::integration(
                    Stage::new(WARM_START),
                    "too few samples over one period",
                ));
            }
            return Ok((project(basis, &one.values[..ns]), 2.0 * PI / t));
        }
        settled_at = equilibrium_spread(&traj, n)
            .map(|spread| (spread, traj.times.last().copied().unwrap_or(span)));
        if let Some(last) = traj.last() {
            start = last[..n].to_vec();
        }
        span *= 2.0;
    }
    let advice = if period_hint.is_some() {
        "give [solve] guess, a starting orbit near the cycle"
    } else {
        "give [frequency] guess (and [solve] guess, a starting orbit near the cycle)"
    };
    let message = match settled_at {
        Some((spread, t)) => format!(
            "the time integration settled on an equilibrium (every state varies by at most \
             {spread:.1e} over the second half of {t:.0} time units): no limit cycle attracts this \
             start, and there may be none at these parameters; if one exists, {advice}"
        ),
        None => format!("the time integration did not settle on a periodic motion: {advice}"),
    };
    Err(HbError::integration(Stage::new(WARM_START), message))
}

/// The largest variation of any state over the second half of `traj` when it is within
/// `1e-5` of the states' size, else `None`. Only asked when no period was found: the motion
/// has come to rest. (At rest, the warm start's dense output at tolerance `1e-8` still
/// wanders by some `1e-7` to `1e-6`, so the bound sits above that.)
fn equilibrium_spread(traj: &Trajectory, n: usize) -> Option<f64> {
    let tail = &traj.values[traj.values.len() / 2..];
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
    (!tail.is_empty() && spread <= 1e-5 * (1.0 + size)).then_some(spread)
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
