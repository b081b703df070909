//! Nonlinear modes of a structure by continuation in amplitude: backbone curves of
//! conservative structures and amplitude-dependent frequency and damping of damped ones, by
//! the extended periodic motion concept (EPMC, M. Krack, Computers & Structures 154, 2015, as
//! NLvib computes it).
//!
//! # Formulation
//! The free structure `M q'' + (D - xi M) q' + K q + f_nl(q, q') = 0` ([`free`]) is balanced
//! in second-order form with the frequency `omega` and the artificial damping `xi` as
//! unknowns, closed by a phase condition (`q_j'(0) = 0` on the chosen dof `j`) and an
//! amplitude condition (`q_j(0) = a`): [`system`]. `xi` makes a periodic motion exist: it
//! feeds back exactly the energy the structure dissipates over a period, so that
//! `xi = 0` on a conservative structure and the family of its periodic orbits becomes a regular
//! curve in `a`. The reported modal damping ratio is NLvib's `D = xi / (2 omega)`; on a
//! linear structure with proportional damping it is the damping ratio `-Re(lambda) / |lambda|`
//! of the complex eigenvalue `lambda` of the mode and `omega = |lambda|`.
//!
//! # The branch
//! The first point starts from the linear mode ([`linear`], ascending frequency, counted from
//! one) scaled to `q_j(0) = from`, with `omega` its frequency and `xi` its modal damping
//! `phi^T D phi` (mass-normalised `phi`), and is corrected by Newton with `a = from`. The
//! branch then follows pseudo-arclength continuation in `z = (Q, omega, xi, a)` with the
//! predictor, corrector, step control and end handling of [`crate::branch::continuation`]
//! (the same [`Newton`] and step rule), until `a` reaches `to` (the last point lands on it).
//!
//! `a = q_j(0)` is the value of dof `j` where its velocity vanishes: the maximum over the
//! period on a mode whose dofs move in step. Each point also reports the energy
//! ([`energy`]) and, on a conservative structure, Hill's stability of the orbit (two
//! multipliers are 1 there: the phase shift and the neighbouring orbit of the family); a
//! damped structure's EPMC orbit is not a motion of the structure, so it has no stability.

pub mod energy;
pub mod free;
pub mod linear;
pub mod system;

use crate::branch::continuation::options::ContinuationOptions;
use crate::branch::continuation::steps::Steps;
use crate::branch::continuation::BranchEnd;
use crate::branch::floquet::{Floquet, StabilityMethod};
use crate::branch::stability::{Stability, UNIT_CIRCLE_TOLERANCE};
use crate::error::{HbError, Stage};
use crate::model::first_order::FirstOrder;
use crate::model::mechanical::Mechanical;
use crate::problem::extended::Closure;
use crate::problem::HbProblem;
use crate::solver::newton::{Newton, NewtonOptions, NewtonSystem};
use crate::spectral::basis::Coefficient;
use crate::spectral::orbit::Orbit;

pub use free::FreeStructure;
pub use linear::{linear_modes, LinearMode};
use system::ModeSystem;

/// What nonlinear mode to follow and how. Every default is documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeOptions {
    /// The linear mode the branch starts from, counted from 1 in ascending frequency.
    pub mode: usize,
    /// The dof whose value at its turning point is the amplitude `a` (index in the dofs).
    pub dof: usize,
    /// The amplitude of the first point (positive).
    pub from: f64,
    /// The amplitude where the branch ends (above `from`).
    pub to: f64,
    /// The initial arclength step. Default `(to - from) / 100`.
    pub step: Option<f64>,
    /// The smallest step before giving up. Default `1e-6 * step`.
    pub min_step: Option<f64>,
    /// The largest step. Default `10 * step`.
    pub max_step: Option<f64>,
    /// The point budget. Default 5000.
    pub max_points: usize,
    /// Whether to compute Hill's stability on a conservative structure. Default `true`.
    pub stability: bool,
    /// The corrector's iteration cap. Default 12.
    pub max_corrector_iterations: usize,
}

impl ModeOptions {
    /// Options for mode `mode` measured on dof `dof` from amplitude `from` to `to`, defaults
    /// elsewhere.
    pub fn new(mode: usize, dof: usize, from: f64, to: f64) -> Self {
        let c = ContinuationOptions::new(0, from, to);
        Self {
            mode,
            dof,
            from,
            to,
            step: None,
            min_step: None,
            max_step: None,
            max_points: c.max_points,
            stability: c.stability,
            max_corrector_iterations: c.max_corrector_iterations,
        }
    }

    /// The same interval and steps as continuation options (parameter index 0), for the one
    /// check of steps ([`crate::branch::continuation::steps::check_steps`]).
    pub fn as_continuation(&self) -> ContinuationOptions {
        ContinuationOptions {
            step: self.step,
            min_step: self.min_step,
            max_step: self.max_step,
            max_points: self.max_points,
            stability: self.stability,
            max_corrector_iterations: self.max_corrector_iterations,
            ..ContinuationOptions::new(0, self.from, self.to)
        }
    }
}

/// One point of a nonlinear mode.
#[derive(Clone, Debug, PartialEq)]
pub struct ModePoint {
    /// The amplitude `a = q_j(0)` of the chosen dof.
    pub amplitude: f64,
    /// The periodic orbit (the dofs' harmonics on the problem's basis, `omega`).
    pub orbit: Orbit,
    /// The artificial damping `xi` of the extended periodic motion (0 when conservative).
    pub xi: f64,
    /// The energy at `t = 0` ([`energy`]); `None` for hysteretic structures.
    pub energy: Option<f64>,
    /// Hill's stability, on a conservative structure when asked for: the two multipliers
    /// nearest 1 (phase shift and family, `trivial` the nearest) are not judged.
    pub stability: Option<Stability>,
    /// Corrector iterations taken.
    pub iterations: usize,
}

impl ModePoint {
    /// The angular frequency `omega`.
    pub fn frequency(&self) -> f64 {
        self.orbit.omega()
    }

    /// The modal damping ratio `D = xi / (2 omega)`.
    pub fn damping(&self) -> f64 {
        self.xi / (2.0 * self.orbit.omega())
    }
}

/// A computed nonlinear mode.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeBranch {
    /// The linear mode it started from.
    pub linear: LinearMode,
    /// Whether the structure is conservative (no damping matrix, no velocity-dependent or
    /// hysteretic force): the branch is then a backbone, `xi = 0`.
    pub conservative: bool,
    /// The points, in order of arclength.
    pub points: Vec<ModePoint>,
    /// Why it ended.
    pub end: BranchEnd,
}

/// What a mode callback sees: each point as it is computed. `false` stops the run.
pub type OnModePoint<'c> = dyn FnMut(&ModePoint) -> bool + 'c;

/// Whether `structure` is conservative at `p`: a zero damping matrix and a force without
/// velocity dependence or memory.
pub fn is_conservative(structure: &dyn Mechanical, p: &[f64]) -> bool {
    let [_, dv, _] = linear::matrix_values(structure, p);
    dv.iter().all(|&d| d == 0.0)
        && structure.force_pattern().by_v.is_empty()
        && !structure.hysteretic()
}

/// The verdict on a conservative orbit: the two multipliers nearest 1 (the phase shift and
/// the neighbouring orbit of the family, a Jordan pair that Hill's method splits by about the
/// square root of its accuracy) are not judged; the orbit is stable when every other
/// multiplier lies within [`UNIT_CIRCLE_TOLERANCE`] of the unit circle or inside it.
fn conservative_verdict(mut st: Stability) -> Stability {
    let mut order: Vec<usize> = (0..st.multipliers.len()).collect();
    order.sort_by(|&a, &b| {
        (st.multipliers[a] - 1.0)
            .norm()
            .total_cmp(&(st.multipliers[b] - 1.0).norm())
    });
    st.trivial = order.first().copied();
    st.unstable = order
        .iter()
        .skip(2)
        .filter(|&&i| st.multipliers[i].norm() > 1.0 + UNIT_CIRCLE_TOLERANCE)
        .count();
    st.stable = st.unstable == 0;
    st
}

/// Follows the nonlinear mode `options.mode` of the structure that `problem` balances (its
/// system must view a structure, [`crate::Dynamics::mechanical`], in second-order form) at
/// `problem`'s parameters, harmonics and Newton options: see the module. The excitation and
/// the frequency parameter of the structure are ignored. `on_point` sees every point and may
/// stop the run; the branch so far is always returned.
///
/// ```
/// # use hb_core::{HbProblem, Dynamics};
/// # use hb_core::branch::modes::{nonlinear_modes, ModeOptions};
/// # fn demo(structure_view: &dyn Dynamics) -> Result<(), hb_core::HbError> {
/// let problem = HbProblem::new(structure_view, 9)?;
/// let options = ModeOptions::new(1, problem.state_index("q1")?, 0.01, 2.0);
/// let branch = nonlinear_modes(&problem, &options, &mut |_| true)?;
/// for p in &branch.points {
///     println!("a = {}, omega = {}, D = {}", p.amplitude, p.frequency(), p.damping());
/// }
/// # Ok(()) }
/// ```
pub fn nonlinear_modes(
    problem: &HbProblem<'_>,
    options: &ModeOptions,
    on_point: &mut OnModePoint<'_>,
) -> Result<ModeBranch, HbError> {
    let structure = match problem.system().mechanical() {
        Some(s) if problem.is_second_order() => s,
        _ => {
            return Err(HbError::InvalidInput(format!(
                "system `{}` is not a structure in second-order form: nonlinear modes need \
                 mass and stiffness matrices",
                problem.system().info().name()
            )))
        }
    };
    let steps = Steps::of(&options.as_continuation())?;
    let n = structure.info().dim();
    let names = structure.info().state_names();
    if options.dof >= n {
        return Err(HbError::InvalidInput(format!(
            "the structure has no dof with index {} (it has {n})",
            options.dof
        )));
    }
    if !(options.from > 0.0 && options.to > options.from) {
        return Err(HbError::InvalidInput(format!(
            "a nonlinear mode runs from a positive amplitude up: from = {}, to = {}",
            options.from, options.to
        )));
    }
    let p = problem.parameters().to_vec();
    let modes = linear_modes(structure, &p)?;
    let Some(linear) = options
        .mode
        .checked_sub(1)
        .and_then(|j| modes.get(j))
        .cloned()
    else {
        return Err(HbError::InvalidInput(format!(
            "mode {} does not exist: the structure has {n} dofs, modes 1 to {n}",
            options.mode
        )));
    };
    if linear.frequency <= 0.0 {
        return Err(HbError::InvalidInput(format!(
            "mode {} is a rigid-body mode (frequency 0): it has no oscillation to follow",
            options.mode
        )));
    }
    let at_dof = linear.shape[options.dof];
    let largest = linear.shape.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if at_dof.abs() <= 1e-8 * largest {
        return Err(HbError::InvalidInput(format!(
            "dof `{}` does not move in mode {} (a node of its shape): choose a dof that does",
            names[options.dof], options.mode
        )));
    }
    let conservative = is_conservative(structure, &p);
    let free = FreeStructure::new(structure);
    let basis = problem.shared_basis().clone();
    let mut sys = ModeSystem::new(&free, (*basis).clone(), &p, options.dof)?;
    let m = sys.coefficients();
    // The first guess: the linear mode at amplitude `from`, its frequency and modal damping.
    let mut z = vec![0.0; m + 3];
    for (i, sb) in basis.states().iter().enumerate() {
        if let Some(a) = sb.index(Coefficient::Cos(1)) {
            z[sb.offset + a] = options.from * linear.shape[i] / at_dof;
        }
    }
    let pats = structure.matrix_patterns();
    let mut d_vals = vec![0.0; pats.damping.len()];
    {
        let (mut mv, mut kv) = (vec![0.0; pats.mass.len()], vec![0.0; pats.stiffness.len()]);
        structure.matrix_values(&p, &mut mv, &mut d_vals, &mut kv);
    }
    let modal_damping: f64 = pats
        .damping
        .iter()
        .zip(&d_vals)
        .map(|(&(r, c), &d)| linear.shape[r] * d * linear.shape[c])
        .sum();
    z[m] = linear.frequency;
    z[m + 1] = modal_damping;
    z[m + 2] = options.from;
    let newton_options = problem.newton.clone();
    let mut newton = Newton::new(sys.pattern(), newton_options.clone())?;
    sys.closure = Closure::Fixed(options.from);
    let report = newton.solve(&mut sys, &mut z)?;
    if !report.converged {
        return Err(HbError::no_convergence(
            Stage::newton("the first point of the mode", report.iterations),
            format!(
                "no periodic motion found at amplitude {} from linear mode {} ({})",
                options.from,
                options.mode,
                report.reason.describe()
            ),
        ));
    }
    let view = FirstOrder::new(&free);
    let mut hill = if conservative && options.stability {
        Some(Floquet::new(&view, &basis, StabilityMethod::Auto)?)
    } else {
        None
    };
    let corrector = NewtonOptions {
        max_iterations: options.max_corrector_iterations,
        ..newton_options
    };
    let mut corrector_newton = Newton::new(sys.pattern(), corrector)?;
    let mut values = vec![0.0; sys.pattern().nnz()];
    let mut tangent = |sys: &mut ModeSystem<'_>,
                       newton: &mut Newton,
                       z: &[f64],
                       previous: &[f64]|
     -> Result<Vec<f64>, HbError> {
        sys.closure = Closure::Arclength {
            tangent: previous.to_vec(),
            predicted: z.to_vec(),
        };
        sys.jacobian(z, &mut values)?;
        let mut t = vec![0.0; m + 3];
        t[m + 2] = 1.0;
        newton.solve_linear(&values, &mut t)?;
        let norm = t.iter().map(|v| v * v).sum::<f64>().sqrt();
        let sign = if t.iter().zip(previous).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
            -1.0
        } else {
            1.0
        };
        t.iter_mut().for_each(|v| *v *= sign / norm);
        Ok(t)
    };
    let mut make_point = |sys: &ModeSystem<'_>, z: &[f64], iterations: usize| {
        let orbit = Orbit::new(basis.clone(), z[..m].to_vec(), z[m]);
        let stability = match hill.as_mut() {
            Some(h) => Some(conservative_verdict(
                h.stability(&orbit, &sys.parameters_at(z))?,
            )),
            None => None,
        };
        Ok::<_, HbError>(ModePoint {
            amplitude: z[m + 2],
            energy: energy::energy(structure, &p, &orbit),
            orbit,
            xi: z[m + 1],
            stability,
            iterations,
        })
    };
    let mut branch = ModeBranch {
        linear,
        conservative,
        points: Vec::new(),
        end: BranchEnd::PointBudget,
    };
    let mut along = vec![0.0; m + 3];
    along[m + 2] = 1.0;
    let mut t = tangent(&mut sys, &mut newton, &z, &along)?;
    let first = make_point(&sys, &z, report.iterations)?;
    let keep_going = on_point(&first);
    branch.points.push(first);
    if !keep_going {
        branch.end = BranchEnd::Stopped;
        return Ok(branch);
    }
    let (from, to) = (options.from, options.to);
    let margin = 1e-9 * (1.0 + (to - from).abs());
    let mut ds = steps.step;
    while branch.points.len() < options.max_points {
        let mut found = None;
        while found.is_none() {
            let predicted: Vec<f64> = z.iter().zip(&t).map(|(a, b)| a + ds * b).collect();
            sys.closure = Closure::Arclength {
                tangent: t.clone(),
                predicted: predicted.clone(),
            };
            let mut trial = predicted;
            match corrector_newton.solve(&mut sys, &mut trial) {
                Ok(rep) if rep.converged => found = Some((trial, rep.iterations)),
                _ => {
                    ds *= 0.5;
                    if ds < steps.min {
                        break;
                    }
                }
            }
        }
        let Some((mut z_new, mut it)) = found else {
            branch.end = BranchEnd::StepTooSmall(z[m + 2]);
            return Ok(branch);
        };
        let (a_old, a) = (z[m + 2], z_new[m + 2]);
        let passed_end = a > to;
        let left = a < from - margin;
        if passed_end {
            // Land exactly on `to`.
            let s = (to - a_old) / (a - a_old);
            let mut landed: Vec<f64> = z.iter().zip(&z_new).map(|(u, v)| u + s * (v - u)).collect();
            sys.closure = Closure::Fixed(to);
            if let Ok(rep) = corrector_newton.solve(&mut sys, &mut landed) {
                if rep.converged {
                    z_new = landed;
                    it = rep.iterations;
                }
            }
        }
        let t_new = tangent(&mut sys, &mut newton, &z_new, &t)?;
        ds = steps.after(ds, it);
        let point = make_point(&sys, &z_new, it)?;
        let keep_going = on_point(&point);
        branch.points.push(point);
        z = z_new;
        t = t_new;
        if !keep_going {
            branch.end = BranchEnd::Stopped;
            return Ok(branch);
        }
        if passed_end || left {
            branch.end = if left {
                BranchEnd::LeftThroughStart
            } else {
                BranchEnd::ReachedEnd
            };
            return Ok(branch);
        }
    }
    Ok(branch)
}
