//! Time-domain simulation of any [`Dynamics`], with its auxiliary quantities, by the adaptive
//! 8th-order Dormand-Prince method (DOP853) of the `ode_solvers` crate.
//!
//! Why DOP853 from `ode_solvers`: validation needs tight tolerances (relative errors near
//! `1e-12` over hundreds of periods) on non-stiff periodic systems, where a high-order explicit
//! method with step control is the standard reference (Hairer, Norsett and Wanner, *Solving
//! ODEs I*, section II.10). `ode_solvers` is a small, maintained, pure-Rust port of Hairer's
//! DOP853 with its 7th-order dense output, which we use to sample the trajectory on a uniform
//! grid (e.g. a fixed number of samples per forcing period) independent of the steps taken.

use ode_solvers::{DVector, Dop853, OutputType, System};

use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::model::simulation;
use crate::time::integrator_error;

/// Options of the integrator. Every default is documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationOptions {
    /// Relative tolerance. Default `1e-12`.
    pub rtol: f64,
    /// Absolute tolerance. Default `1e-12`.
    pub atol: f64,
    /// The cap on integration steps. Default `50_000_000`.
    pub max_steps: u32,
}

impl SimulationOptions {
    /// A DOP853 stepper for `rhs` from `(t0, y0)` to `t_end` with these tolerances and step cap,
    /// output step `dt`, steps at most `h_max` long, and `output` (dense for uniform samples,
    /// sparse for the integrator's own last step). The step controller keeps Hairer's defaults
    /// (safety 0.9, no stabilisation, step ratios in [0.333, 6], a stiffness test every 1000
    /// steps, the initial step chosen by the integrator), the same for every use in hb.
    pub(crate) fn stepper<F: System<f64, DVector<f64>>>(
        &self,
        rhs: F,
        span: (f64, f64, f64),
        y0: DVector<f64>,
        h_max: f64,
        output: OutputType,
    ) -> Dop853<f64, DVector<f64>, F> {
        self.stepper_from(rhs, span, y0, (h_max, 0.0), output)
    }

    /// [`Self::stepper`] with a first step `h0` (`0`: the integrator chooses it).
    pub(crate) fn stepper_from<F: System<f64, DVector<f64>>>(
        &self,
        rhs: F,
        (t0, t_end, dt): (f64, f64, f64),
        y0: DVector<f64>,
        (h_max, h0): (f64, f64),
        output: OutputType,
    ) -> Dop853<f64, DVector<f64>, F> {
        Dop853::from_param(
            rhs,
            t0,
            t_end,
            dt,
            y0,
            self.rtol,
            self.atol,
            0.9,
            0.0,
            0.333,
            6.0,
            h_max,
            h0,
            self.max_steps,
            1000,
            output,
        )
    }
}

impl Default for SimulationOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-12,
            atol: 1e-12,
            max_steps: 50_000_000,
        }
    }
}

/// A sampled trajectory: the states followed by the auxiliary quantities at each output time.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Output times, uniformly spaced from the start to the end.
    pub times: Vec<f64>,
    /// `values[s]` holds the states then the auxiliary quantities at `times[s]`.
    pub values: Vec<Vec<f64>>,
    /// The number of states (the auxiliary quantities follow them).
    pub dim: usize,
}

impl Trajectory {
    /// The state (or auxiliary, from index `dim` on) `i` along the trajectory.
    pub fn component(&self, i: usize) -> Vec<f64> {
        self.values.iter().map(|v| v[i]).collect()
    }

    /// The last sample.
    pub fn last(&self) -> Option<&[f64]> {
        self.values.last().map(|v| v.as_slice())
    }
}

struct Rhs<'a> {
    system: &'a dyn Dynamics,
    p: &'a [f64],
    n: usize,
}

/// The right-hand side made autonomous: time is carried as the last component (`t' = 1`).
///
/// `ode_solvers` 0.6.2's DOP853 tableau has `c_12 = 0` instead of 1, so the 12th stage of a
/// non-autonomous system is evaluated at the wrong time and the step-size control collapses
/// (reported as "stiffness"). Carrying `t` as a state gives every stage its exact time,
/// `x + h * sum_j a_sj = x + h * c_s`, whatever the tableau's `c` says; `t' = 1` is integrated
/// exactly by any Runge-Kutta method and adds nothing to the error estimate.
impl System<f64, DVector<f64>> for Rhs<'_> {
    fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let y = y.as_slice();
        let t = y[y.len() - 1];
        let (x, z) = y[..y.len() - 1].split_at(self.n);
        let dy = dy.as_mut_slice();
        let last = dy.len() - 1;
        dy[last] = 1.0;
        let (dx, dz) = dy[..last].split_at_mut(self.n);
        self.system.rhs(t, x, self.p, dx);
        if let (false, Some(extras)) = (z.is_empty(), self.system.simulation()) {
            extras.auxiliary_rhs(t, x, z, self.p, dz);
        }
    }
}

/// The stage of a failed [`simulate`].
pub(crate) const SIMULATION: &str = "the time integration";

/// Integrates `system` at parameters `p` from the states `x0` and auxiliary values `z0` at
/// time `t0` to `t_end`, returning samples at `t0 + k dt` up to `t_end`. A piecewise-smooth
/// system ([`Dynamics::switched`]) is integrated mode by mode with its switches located
/// ([`crate::time::switched`]).
///
/// ```
/// use std::sync::LazyLock;
/// use hb_core::{simulate, Dynamics, FrequencyKind, Parameter, SimulationOptions, SystemInfo};
/// struct Decay;
/// static DECAY: LazyLock<SystemInfo> = LazyLock::new(|| {
///     SystemInfo::new("decay", ["x"], vec![Parameter::new("Omega", 1.0, "")], FrequencyKind::Parameter(0))
/// });
/// impl Dynamics for Decay {
///     fn info(&self) -> &SystemInfo { &DECAY }
///     fn rhs(&self, _t: f64, x: &[f64], _p: &[f64], out: &mut [f64]) { out[0] = -x[0]; }
///     fn jacobian(&self, _t: f64, _x: &[f64], _p: &[f64], v: &mut [f64]) { v[0] = -1.0; }
/// }
/// let traj = simulate(&Decay, &[1.0], &[1.0], &[], 0.0, 1.0, 0.5, &SimulationOptions::default())?;
/// assert!((traj.last().unwrap()[0] - (-1.0f64).exp()).abs() < 1e-11);
/// # Ok::<(), hb_core::HbError>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    system: &dyn Dynamics,
    p: &[f64],
    x0: &[f64],
    z0: &[f64],
    t0: f64,
    t_end: f64,
    dt: f64,
    options: &SimulationOptions,
) -> Result<Trajectory, HbError> {
    let n = system.info().dim();
    let n_aux = simulation::auxiliary_names(system).len();
    if x0.len() != n || z0.len() != n_aux {
        return Err(HbError::InvalidInput(format!(
            "initial values: expected {n} states and {n_aux} auxiliary values, got {} and {}",
            x0.len(),
            z0.len()
        )));
    }
    let ordered = t_end.is_finite() && t0.is_finite() && t_end > t0 && dt > 0.0 && dt.is_finite();
    if !ordered {
        return Err(HbError::InvalidInput(format!(
            "simulation span [{t0}, {t_end}] with output step {dt} is not valid"
        )));
    }
    if x0.iter().chain(z0).any(|v| !v.is_finite()) {
        return Err(HbError::InvalidInput(
            "initial values must be finite".to_string(),
        ));
    }
    if let Some(switched) = system.switched() {
        return crate::time::switched::simulate_switched(
            switched,
            p,
            (x0, z0),
            (t0, t_end, dt),
            options,
        );
    }
    let mut y0 = DVector::zeros(n + n_aux + 1);
    y0.as_mut_slice()[..n].copy_from_slice(x0);
    y0.as_mut_slice()[n..n + n_aux].copy_from_slice(z0);
    y0.as_mut_slice()[n + n_aux] = t0;
    let rhs = Rhs { system, p, n };
    // ode_solvers' dense output at the very end of the span is less accurate than inside it
    // (the last, shortened step is interpolated with the previous step length): integrate one
    // output step further and drop the samples past `t_end`.
    let mut stepper = options.stepper(
        rhs,
        (t0, t_end + dt, dt),
        y0,
        t_end - t0 + dt,
        OutputType::Dense,
    );
    stepper.integrate().map_err(|e| {
        HbError::integration(Stage::new(SIMULATION), integrator_error::describe(&e))
    })?;
    // The dense output advances its grid by repeated addition of `dt`; the grid is relabelled
    // `t0 + k dt` (the drift is a few ulps) and cut after the sample at `t_end`.
    let wanted = ((t_end - t0) / dt + 1e-9).floor() as usize + 1;
    let keep = wanted.min(stepper.x_out().len());
    let times: Vec<f64> = (0..keep).map(|k| t0 + k as f64 * dt).collect();
    let values: Vec<Vec<f64>> = stepper.y_out()[..keep]
        .iter()
        .map(|y| y.as_slice()[..n + n_aux].to_vec())
        .collect();
    finite(Trajectory {
        times,
        values,
        dim: n,
    })
}

/// `traj`, or the failure at its first non-finite sample.
pub(crate) fn finite(traj: Trajectory) -> Result<Trajectory, HbError> {
    if let Some((s, _)) = traj
        .values
        .iter()
        .enumerate()
        .find(|(_, v)| v.iter().any(|x| !x.is_finite()))
    {
        return Err(HbError::integration(
            Stage::new(SIMULATION),
            format!(
                "the solution became non-finite at t = {}",
                crate::error::number(traj.times[s])
            ),
        ));
    }
    Ok(traj)
}
