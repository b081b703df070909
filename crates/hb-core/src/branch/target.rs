//! Inverse problems: free `k` parameters and demand `k` output values (the paper's
//! feedforward control, section 5.1, in general form).
//!
//! Unknowns `y = (X, [omega], p_free)`; equations `R(X) = 0`, the phase condition for
//! autonomous systems, and `output_j(X, p) - value_j = 0`. Newton runs on the joint system with
//! the bordered Jacobian: the HB block is exact, the output rows use
//! [`crate::model::output::Output::gradient`] (exact for generic outputs), the parameter columns are
//! central differences of the residual and outputs (exact up to rounding for parameters that
//! enter linearly, like the sleigh's torque `A`).

use crate::error::{HbError, Stage};
use crate::model::output::Output;
use crate::problem::bordered::{Bordered, DifferenceColumns};
use crate::problem::solution::HbSolution;
use crate::problem::HbProblem;
use crate::solver::newton::{Newton, NewtonReport, NewtonSystem};
use crate::solver::pattern::SparsityPattern;
use crate::spectral::orbit::Orbit;

/// The stage named by the numerical failures of the joint system.
const TARGET: &str = "the inverse problem's joint system";

/// The joint system of an inverse problem ([`HbProblem::solve_target`]): the HB equations
/// (with the phase condition for an autonomous system) bordered by one goal row per output
/// and one column per free parameter. After [`TargetBalance::new`] its residual and Jacobian
/// allocate nothing for outputs that read coefficients (means, harmonics, amplitudes, rms,
/// and system outputs that do the same, such as the sleigh's `v_net`).
pub struct TargetBalance<'a> {
    core: Bordered<'a>,
    /// The orbit the outputs read, overwritten in place at each evaluation.
    orbit: Orbit,
    outputs: Vec<Output>,
    values: Vec<f64>,
    /// Rows of the goals, per output: the slots of its entries against X.
    goal_rows: Vec<Vec<usize>>,
    /// The columns by differences: omega (autonomous; goal rows only) and the parameters.
    columns: Vec<(usize, Vec<usize>)>,
    grad: Vec<f64>,
    fd: DifferenceColumns,
}

impl<'a> TargetBalance<'a> {
    /// The joint system of `problem` with the parameters `free` (indices in the system's
    /// order) freed and the outputs of `goals` demanded, about the converged forward
    /// solution `first` at the problem's parameters; with the start of Newton's unknowns
    /// `(X, [omega], p_free)` from `first`.
    pub fn new(
        problem: &HbProblem<'a>,
        free: &[usize],
        goals: &[(Output, f64)],
        first: &HbSolution,
    ) -> Result<(Self, Vec<f64>), HbError> {
        let mut core = Bordered::new(problem, free)?;
        let layout = core.layout();
        let m = layout.coefficient_count();
        if layout.autonomous() {
            // The forward solution was accepted: one that does not oscillate is a numerical
            // failure of that solve (it fell onto an equilibrium), not bad input.
            core.set_phase_reference(first.orbit.coefficients())
                .map_err(|e| match e {
                    HbError::InvalidInput(detail) => HbError::numerical(
                        Stage::newton(
                            "the HB equations at the starting parameters",
                            first.report.iterations,
                        ),
                        detail,
                    ),
                    other => other,
                })?;
        }
        let n = core.pattern().dim();
        let goal_rows = (0..free.len())
            .map(|j| {
                (0..m)
                    .map(|i| core.slot(layout.parameter_index(j), i))
                    .collect()
            })
            .collect();
        // omega's column is exact in the balance rows (D X) and the phase row (0).
        let omega = layout.omega_index();
        let columns = (omega.unwrap_or(layout.free_start())..n)
            .map(|c| {
                let rows = (0..n)
                    .map(|r| {
                        if omega.is_some_and(|w| c == w && r <= w) {
                            usize::MAX
                        } else {
                            core.slot(r, c)
                        }
                    })
                    .collect();
                (c, rows)
            })
            .collect();
        let start_free: Vec<f64> = free.iter().map(|&i| problem.parameters()[i]).collect();
        let y = layout.pack(first.orbit.coefficients(), first.orbit.omega(), &start_free);
        let sys = TargetBalance {
            core,
            orbit: first.orbit.clone(),
            outputs: goals.iter().map(|g| g.0.clone()).collect(),
            values: goals.iter().map(|g| g.1).collect(),
            goal_rows,
            columns,
            grad: vec![0.0; m],
            fd: DifferenceColumns::default(),
        };
        Ok((sys, y))
    }

    /// Overwrites the orbit the outputs read with the coefficients and frequency in `y`.
    fn set_orbit(&mut self, y: &[f64]) {
        let omega = self.core.omega_at(y);
        self.orbit.assign(self.core.layout().coefficients(y), omega);
    }
}

impl NewtonSystem for TargetBalance<'_> {
    fn len(&self) -> usize {
        self.core.pattern().dim()
    }

    fn pattern(&self) -> &SparsityPattern {
        self.core.pattern()
    }

    fn eliminable(&self) -> &[usize] {
        self.core.balance().eliminable()
    }

    fn residual(&mut self, y: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        self.core.equations(y, r)?;
        self.set_orbit(y);
        let s = self.core.free_start();
        let system = self.core.balance().system();
        for (j, out) in self.outputs.iter().enumerate() {
            r[s + j] = out.eval(system, &self.orbit, self.core.parameters()) - self.values[j];
        }
        if r.iter().any(|v| !v.is_finite()) {
            return Err(HbError::numerical(
                Stage::new(TARGET),
                "an output is not finite",
            ));
        }
        Ok(())
    }

    fn jacobian(&mut self, y: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        self.core.jacobian_block(y, values)?;
        self.set_orbit(y);
        let system = self.core.balance().system();
        for (out, row) in self.outputs.iter().zip(&self.goal_rows) {
            out.gradient_in_place(
                system,
                &mut self.orbit,
                self.core.parameters(),
                &mut self.grad,
            );
            for (&slot, &g) in row.iter().zip(&self.grad) {
                values[slot] = g;
            }
        }
        let mut fd = std::mem::take(&mut self.fd);
        let cols = std::mem::take(&mut self.columns);
        let res = fd.fill(self, y, None, &cols, values);
        self.fd = fd;
        self.columns = cols;
        res
    }
}

/// The solution of an inverse problem.
#[derive(Clone, Debug)]
pub struct TargetSolution {
    /// The periodic solution at the found parameters.
    pub solution: HbSolution,
    /// The free parameters (indices in the system's order) with their found values.
    pub free: Vec<(usize, f64)>,
    /// Each goal: the output, the wanted value and the value reached.
    pub goals: Vec<(Output, f64, f64)>,
}

impl TargetSolution {
    /// Whether Newton converged on the joint system.
    pub fn converged(&self) -> bool {
        self.solution.converged()
    }
}

impl HbProblem<'_> {
    /// Frees the parameters `free` (indices in the system's order, from names by
    /// [`HbProblem::parameter_index`]; starting from their current values) and solves for the
    /// periodic solution whose outputs `goals` (output, wanted value; hb-cli reads outputs
    /// from names such as `amplitude(x)`, [`Output::named`] finds a system's own) are met. `start` is a guess of the coefficients at the starting
    /// parameters (as for [`HbProblem::solve`]).
    ///
    /// The forward problem is solved first at the starting parameters; then Newton runs on the
    /// joint unknowns. Not converging is not an error: see the solution's report.
    pub fn solve_target(
        &self,
        free: &[usize],
        goals: &[(Output, f64)],
        start: Option<&[f64]>,
    ) -> Result<TargetSolution, HbError> {
        if free.len() != goals.len() || free.is_empty() {
            return Err(HbError::InvalidInput(format!(
                "an inverse problem needs as many free parameters as goals (got {} and {})",
                free.len(),
                goals.len()
            )));
        }
        for (a, &i) in free.iter().enumerate() {
            let name = self.parameter_name(i)?;
            if free[..a].contains(&i) {
                return Err(HbError::InvalidInput(format!(
                    "parameter `{name}` is freed twice"
                )));
            }
        }
        let first = self.solve(start)?;
        if !first.converged() {
            return Err(HbError::no_convergence(
                Stage::newton(
                    "the HB equations at the starting parameters",
                    first.report.iterations,
                ),
                format!(
                    "no periodic solution at the starting parameters ({}): give a better guess",
                    first.report.reason.describe()
                ),
            ));
        }
        let (mut sys, mut y) = TargetBalance::new(self, free, goals, &first)?;
        let layout = sys.core.layout();
        let mut newton = Newton::for_system(&sys, self.newton.clone())?;
        let report: NewtonReport = newton.solve(&mut sys, &mut y)?;
        let omega = sys.core.omega_at(&y);
        let at_y = sys.core.parameters_at(&y);
        let found: Vec<(usize, f64)> = free.iter().map(|&i| (i, at_y[i])).collect();
        let mut at = self.clone();
        for &(i, v) in &found {
            at = at.with_parameter_index(i, v)?;
        }
        let solution = at.solution(layout.coefficients(&y).to_vec(), omega, report);
        let reached: Vec<(Output, f64, f64)> = goals
            .iter()
            .map(|(out, v)| {
                (
                    out.clone(),
                    *v,
                    out.eval(self.system(), &solution.orbit, &solution.parameters),
                )
            })
            .collect();
        Ok(TargetSolution {
            solution,
            free: found,
            goals: reached,
        })
    }
}
