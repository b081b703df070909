//! Time integration of a piecewise-smooth system ([`Switched`]) with its switches located.
//!
//! A Runge-Kutta step across a kink (a contact closing, a slider starting to slip) loses the
//! method's order: its error estimate sees the jump in a derivative, and the step controller
//! either shrinks the step around the kink many times or accepts a step whose error is far
//! above the tolerance. Here no step straddles a switch. The system is integrated by the same
//! DOP853 as [`simulate`](crate::simulate) in fixed modes, whose right-hand side is smooth (the
//! smooth extension of each mode past its switch). After every accepted step the switching
//! functions are evaluated at the step's end; when one has become negative the step is
//! discarded and the instant where it crossed zero is found by the Illinois variant of
//! regula falsi on the switching function of the integrated motion: each trial instant `c` is
//! reached by one DOP853 step from the discarded step's start (at most as long as the step
//! the controller had accepted, so as accurate), until the bracket is a few ulps of `t` wide
//! ([`EVENT_TOLERANCE`]). The element then changes its mode ([`Switched::switch`]) at the
//! bracket's far end (where the old mode no longer holds) and the integration restarts from
//! there. The accuracy is that of the integrator at its tolerance, not of an interpolant.
//!
//! The output grid `t0 + k dt` is reached exactly: the integration goes from one output time to
//! the next (with the step length carried over), so samples need no interpolation across a
//! switch. Switches whose function changes sign twice within one step (a graze) are not seen;
//! steps are at most the output step `dt` long.

use std::cell::Cell;

use ode_solvers::{DVector, OutputType, System};

use crate::error::{number, HbError, Stage};
use crate::model::switched::Switched;
use crate::time::integrator_error;
use crate::time::simulate::{finite, SimulationOptions, Trajectory, SIMULATION};

/// The width of the final bracket around a switch, relative to `max(|t|, 1)`: a few ulps.
pub const EVENT_TOLERANCE: f64 = 8.0 * f64::EPSILON;

/// Switches at one instant after which the integration gives up (the modes chatter).
const MAX_IMMEDIATE: usize = 16;

/// The right-hand side in fixed modes, time carried as the last component (as in
/// [`simulate`](crate::simulate), for the same reason: the DOP853 tableau's `c_12`).
struct ModeRhs<'a> {
    system: &'a dyn Switched,
    p: &'a [f64],
    n: usize,
    modes: &'a [i8],
    /// When watching: set once an accepted step ends where a mode no longer holds (the
    /// integration then stops), and the buffer for the switching functions.
    watch: Option<(&'a Cell<bool>, Vec<f64>)>,
}

impl<'a> ModeRhs<'a> {
    /// The right-hand side in `modes`, watching the switches when `hit` is given.
    fn new(
        system: &'a dyn Switched,
        p: &'a [f64],
        n: usize,
        modes: &'a [i8],
        hit: Option<&'a Cell<bool>>,
    ) -> Self {
        Self {
            system,
            p,
            n,
            modes,
            watch: hit.map(|h| (h, vec![0.0; modes.len()])),
        }
    }

    fn split(&self, y: &[f64]) -> (f64, usize) {
        let last = y.len() - 1;
        (y[last], last)
    }
}

impl System<f64, DVector<f64>> for ModeRhs<'_> {
    fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let y = y.as_slice();
        let (t, last) = self.split(y);
        let (x, z) = y[..last].split_at(self.n);
        let dy = dy.as_mut_slice();
        dy[last] = 1.0;
        let (dx, dz) = dy[..last].split_at_mut(self.n);
        self.system.rhs(t, x, z, self.modes, self.p, dx, dz);
    }

    fn solout(&mut self, _t: f64, y: &DVector<f64>, _dy: &DVector<f64>) -> bool {
        let y = y.as_slice();
        let (t, last) = self.split(y);
        let (system, n, modes, p) = (self.system, self.n, self.modes, self.p);
        let Some((hit, g)) = self.watch.as_mut() else {
            return false;
        };
        let (x, z) = y[..last].split_at(n);
        system.switching(t, x, z, modes, p, g);
        let crossed = g.iter().any(|&v| v < 0.0);
        if crossed {
            hit.set(true);
        }
        crossed
    }
}

/// Accepted steps of one run: the states (time last) at the start and after each step.
type Steps = Vec<DVector<f64>>;

/// The integration's state between runs.
struct Integrator<'a> {
    system: &'a dyn Switched,
    p: &'a [f64],
    n: usize,
    options: &'a SimulationOptions,
    modes: Vec<i8>,
    /// The switching functions at a step's start and end.
    g_start: Vec<f64>,
    g_end: Vec<f64>,
    /// The step length to try first (0: the integrator's own choice).
    h: f64,
    /// Steps accepted so far (capped by the options' `max_steps`).
    steps: u32,
}

/// The time of an integrated state (its last component).
fn time(y: &DVector<f64>) -> f64 {
    y[y.len() - 1]
}

impl Integrator<'_> {
    /// Integrates in the current modes from `y` to time `to`, stopping after the first
    /// accepted step that ends where a mode no longer holds when `watch`. Returns the steps
    /// and whether it stopped so.
    fn run(&mut self, y: &DVector<f64>, to: f64, watch: bool) -> Result<(Steps, bool), HbError> {
        let t = time(y);
        let span = to - t;
        if span <= 1e4 * f64::EPSILON * t.abs().max(1.0) {
            // Too short for a step the integrator accepts: one Euler step (its error is
            // `span^2 |y''| / 2`, below 1e-18 here).
            let mut dy = DVector::zeros(y.len());
            ModeRhs::new(self.system, self.p, self.n, &self.modes, None).system(t, y, &mut dy);
            let mut end = y + dy * span;
            let last = end.len() - 1;
            end[last] = to;
            return Ok((vec![y.clone(), end], false));
        }
        let hit = Cell::new(false);
        let rhs = ModeRhs::new(
            self.system,
            self.p,
            self.n,
            &self.modes,
            watch.then_some(&hit),
        );
        let mut options = self.options.clone();
        options.max_steps = self.options.max_steps.saturating_sub(self.steps).max(1);
        let h0 = if self.h > 0.0 { self.h.min(span) } else { 0.0 };
        let mut stepper = options.stepper_from(
            rhs,
            (t, to, span),
            y.clone(),
            (span, h0),
            OutputType::Sparse,
        );
        let stats = stepper.integrate().map_err(|e| {
            HbError::integration(Stage::new(SIMULATION), integrator_error::describe(&e))
        })?;
        self.steps = self.steps.saturating_add(stats.accepted_steps);
        let states = stepper.y_out().clone();
        // The longest step but the last (cut short by `to`, or discarded at a switch).
        let longest = states
            .windows(2)
            .rev()
            .skip(1)
            .map(|w| time(&w[1]) - time(&w[0]))
            .fold(0.0, f64::max);
        if longest > 0.0 {
            self.h = longest;
        }
        Ok((states, hit.get()))
    }

    /// The state reached from `y` at time `to` in the current modes.
    fn advance(&mut self, y: &DVector<f64>, to: f64) -> Result<DVector<f64>, HbError> {
        let (mut states, _) = self.run(y, to, false)?;
        let mut end = states.pop().unwrap_or_else(|| y.clone());
        // The run's end is `to` up to rounding; the time is exact.
        let last = end.len() - 1;
        end[last] = to;
        Ok(end)
    }

    /// The switching functions at `y` into `out`.
    fn switching(&self, y: &DVector<f64>, out: &mut [f64]) {
        let y = y.as_slice();
        let last = y.len() - 1;
        let (x, z) = y[..last].split_at(self.n);
        self.system
            .switching(y[last], x, z, &self.modes, self.p, out);
    }

    /// The first switch in the step from `a` to `b` (where a function is negative): the
    /// element and the state at the far end of the final bracket.
    fn locate(
        &mut self,
        a: &DVector<f64>,
        b: &DVector<f64>,
    ) -> Result<(usize, DVector<f64>), HbError> {
        let mut g_start = std::mem::take(&mut self.g_start);
        let mut g_end = std::mem::take(&mut self.g_end);
        self.switching(a, &mut g_start);
        self.switching(b, &mut g_end);
        let mut best: Option<(usize, DVector<f64>)> = None;
        for k in 0..g_end.len() {
            if g_end[k] >= 0.0 || g_end[k].is_nan() {
                continue;
            }
            let found = if g_start[k] <= 0.0 {
                // The mode did not hold at the start already: switch there.
                a.clone()
            } else {
                self.root(k, a, g_start[k], b, g_end[k])?
            };
            if best.as_ref().is_none_or(|(_, y)| time(&found) < time(y)) {
                best = Some((k, found));
            }
        }
        self.g_start = g_start;
        self.g_end = g_end;
        best.ok_or_else(|| {
            HbError::integration(
                Stage::new(SIMULATION),
                format!("a switch near t = {} could not be located", number(time(b))),
            )
        })
    }

    /// The zero of switching function `k` between `a` (positive there, `fa`) and `b`
    /// (negative, `fb`): Illinois regula falsi, every fifth trial a bisection, to
    /// [`EVENT_TOLERANCE`]. Returns the state at the bracket's negative end.
    fn root(
        &mut self,
        k: usize,
        a: &DVector<f64>,
        fa: f64,
        b: &DVector<f64>,
        fb: f64,
    ) -> Result<DVector<f64>, HbError> {
        let (mut ta, mut fa) = (time(a), fa);
        let (mut tb, mut fb, mut yb) = (time(b), fb, b.clone());
        let mut g = vec![0.0; self.modes.len()];
        let mut side = 0i8;
        for trial in 1..=200 {
            if tb - ta <= EVENT_TOLERANCE * tb.abs().max(1.0) || fb == 0.0 {
                break;
            }
            let secant = tb - fb * (tb - ta) / (fb - fa);
            let c = if trial % 5 == 0 || !(secant > ta && secant < tb) {
                0.5 * (ta + tb)
            } else {
                secant
            };
            let yc = self.advance(a, c)?;
            self.switching(&yc, &mut g);
            let fc = g[k];
            if fc <= 0.0 {
                (tb, fb, yb) = (c, fc, yc);
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                (ta, fa) = (c, fc);
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
        }
        Ok(yb)
    }
}

/// Integrates the switched system from `(x0, z0)` at `t0` to `t_end`, sampled at `t0 + k dt`
/// (the arguments checked by [`simulate`](crate::simulate), which calls this).
pub(crate) fn simulate_switched(
    system: &dyn Switched,
    p: &[f64],
    (x0, z0): (&[f64], &[f64]),
    (t0, t_end, dt): (f64, f64, f64),
    options: &SimulationOptions,
) -> Result<Trajectory, HbError> {
    let n = x0.len();
    let m = system.switch_count();
    let mut y = DVector::zeros(n + z0.len() + 1);
    y.as_mut_slice()[..n].copy_from_slice(x0);
    y.as_mut_slice()[n..n + z0.len()].copy_from_slice(z0);
    y[n + z0.len()] = t0;
    let mut it = Integrator {
        system,
        p,
        n,
        options,
        modes: vec![0; m],
        g_start: vec![0.0; m],
        g_end: vec![0.0; m],
        h: 0.0,
        steps: 0,
    };
    {
        let (x, z) = y.as_mut_slice()[..n + z0.len()].split_at_mut(n);
        system.initial_modes(t0, x, z, p, &mut it.modes);
    }
    let samples = ((t_end - t0) / dt + 1e-9).floor() as usize + 1;
    let mut times = Vec::with_capacity(samples);
    let mut values = Vec::with_capacity(samples);
    let record = |y: &DVector<f64>, values: &mut Vec<Vec<f64>>| {
        values.push(y.as_slice()[..y.len() - 1].to_vec());
    };
    times.push(t0);
    record(&y, &mut values);
    for k in 1..samples {
        let to = t0 + k as f64 * dt;
        let mut immediate = 0;
        loop {
            let (mut states, hit) = it.run(&y, to, true)?;
            // A run holds its start and at least one step.
            let (Some(b), Some(a)) = (states.pop(), states.pop()) else {
                return Err(HbError::integration(
                    Stage::new(SIMULATION),
                    format!("the integrator took no step at t = {}", number(time(&y))),
                ));
            };
            if !hit {
                y = b;
                let last = y.len() - 1;
                y[last] = to;
                break;
            }
            let (e, mut ye) = it.locate(&a, &b)?;
            immediate = if time(&ye) == time(&a) {
                immediate + 1
            } else {
                0
            };
            if immediate > MAX_IMMEDIATE {
                return Err(HbError::integration(
                    Stage::new(SIMULATION),
                    format!(
                        "the modes switch back and forth at t = {} (no mode holds there)",
                        number(time(&ye))
                    ),
                ));
            }
            let te = time(&ye);
            let (x, z) = ye.as_mut_slice()[..n + z0.len()].split_at_mut(n);
            system.switch(e, te, x, z, &mut it.modes, p);
            y = ye;
        }
        times.push(to);
        record(&y, &mut values);
    }
    finite(Trajectory {
        times,
        values,
        dim: n,
    })
}

#[cfg(test)]
mod tests {
    use std::sync::LazyLock;

    use super::*;
    use crate::model::dynamics::Dynamics;
    use crate::model::info::{FrequencyKind, SystemInfo};
    use crate::simulate;

    /// `x' = 1` going up (mode 0) until `x = 1`, `x' = -1` going down (mode 1) until `x = 0`:
    /// a triangle wave, which every Runge-Kutta step follows exactly, so only the location of
    /// the turns is tested. With `stuck`, no mode ever holds.
    struct Triangle {
        stuck: bool,
    }

    static INFO: LazyLock<SystemInfo> =
        LazyLock::new(|| SystemInfo::new("triangle", ["x"], vec![], FrequencyKind::Autonomous));

    impl Dynamics for Triangle {
        fn info(&self) -> &SystemInfo {
            &INFO
        }
        fn rhs(&self, _t: f64, _x: &[f64], _p: &[f64], out: &mut [f64]) {
            out[0] = 1.0;
        }
        fn jacobian(&self, _t: f64, _x: &[f64], _p: &[f64], v: &mut [f64]) {
            v[0] = 0.0;
        }
        fn switched(&self) -> Option<&dyn Switched> {
            Some(self)
        }
    }

    impl Switched for Triangle {
        fn switch_count(&self) -> usize {
            1
        }
        fn initial_modes(&self, _t: f64, _x: &[f64], _z: &mut [f64], _p: &[f64], m: &mut [i8]) {
            m[0] = 0;
        }
        fn rhs(
            &self,
            _t: f64,
            _x: &[f64],
            _z: &[f64],
            modes: &[i8],
            _p: &[f64],
            dx: &mut [f64],
            _dz: &mut [f64],
        ) {
            dx[0] = 1.0 - 2.0 * f64::from(modes[0]);
        }
        fn switching(&self, _t: f64, x: &[f64], _z: &[f64], m: &[i8], _p: &[f64], out: &mut [f64]) {
            out[0] = match (self.stuck, m[0]) {
                (true, _) => -1.0,
                (false, 0) => 1.0 - x[0],
                (false, _) => x[0],
            };
        }
        fn switch(
            &self,
            k: usize,
            _t: f64,
            _x: &[f64],
            _z: &mut [f64],
            modes: &mut [i8],
            _p: &[f64],
        ) {
            modes[k] = 1 - modes[k];
        }
    }

    #[test]
    fn the_turns_of_a_triangle_wave_are_located_to_rounding() {
        let opts = SimulationOptions::default();
        let traj = simulate(
            &Triangle { stuck: false },
            &[],
            &[0.0],
            &[],
            0.0,
            10.0,
            0.3,
            &opts,
        )
        .unwrap();
        assert_eq!(traj.times.len(), 34);
        for (t, v) in traj.times.iter().zip(&traj.values) {
            let phase = t % 2.0;
            let exact = if phase <= 1.0 { phase } else { 2.0 - phase };
            assert!((v[0] - exact).abs() < 1e-13, "t = {t}: {} vs {exact}", v[0]);
        }
    }

    #[test]
    fn modes_that_never_hold_are_refused() {
        let opts = SimulationOptions::default();
        let e = simulate(
            &Triangle { stuck: true },
            &[],
            &[0.0],
            &[],
            0.0,
            1.0,
            0.5,
            &opts,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("switch back and forth at t = 0"),
            "{e}"
        );
    }
}
