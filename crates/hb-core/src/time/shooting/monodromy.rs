//! The monodromy matrix `M = Phi(t0 + T)` of a trajectory, from the state integrated with its
//! variational equations `Phi' = J(t, x(t)) Phi`, and its eigenvalues (the Floquet multipliers).

use std::cell::RefCell;

use faer::Mat;
use num_complex::Complex64;
use ode_solvers::{DVector, OutputType, System};

use super::check_system;
use crate::error::{HbError, Stage};
use crate::model::dynamics::{Dynamics, JacobianEntry};
use crate::time::simulate::SimulationOptions;

/// The monodromy matrix of a trajectory over one period, with its end state and eigenvalues.
#[derive(Clone, Debug, PartialEq)]
pub struct Monodromy {
    /// `Phi(t0 + T)`, the state transition matrix over the period, row-major `n x n`:
    /// `matrix[i * n + j] = d x_i(t0 + T) / d x_j(t0)`.
    pub matrix: Vec<f64>,
    /// The state `x(t0 + T)` reached from the initial state.
    pub end_state: Vec<f64>,
    /// The eigenvalues of `matrix` (the Floquet multipliers when the trajectory is periodic),
    /// sorted by descending modulus.
    pub multipliers: Vec<Complex64>,
}

impl Monodromy {
    /// The number of states `n`.
    pub fn dim(&self) -> usize {
        self.end_state.len()
    }

    /// The entry `d x_i(t0 + T) / d x_j(t0)`.
    pub fn entry(&self, i: usize, j: usize) -> f64 {
        self.matrix[i * self.dim() + j]
    }
}

/// The state with its variational equations, and time as the last component.
///
/// Layout of `y`: `x` (n), `Phi` row-major (n^2), `t` (1). Time is a state for the reason given
/// in [`crate::simulate()`]: `ode_solvers` 0.6.2's DOP853 tableau has `c_12 = 0`.
struct Variational<'a> {
    system: &'a dyn Dynamics,
    p: &'a [f64],
    n: usize,
    pattern: Vec<JacobianEntry>,
    /// The Jacobian values in the order of `pattern`.
    values: RefCell<Vec<f64>>,
    /// The dense row-major Jacobian.
    dense: RefCell<Vec<f64>>,
}

impl System<f64, DVector<f64>> for Variational<'_> {
    fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let n = self.n;
        let m = n + n * n;
        let y = y.as_slice();
        let t = y[m];
        let (x, phi) = y[..m].split_at(n);
        let dy = dy.as_mut_slice();
        dy[m] = 1.0;
        let (dx, dphi) = dy[..m].split_at_mut(n);
        self.system.rhs(t, x, self.p, dx);

        let mut values = self.values.borrow_mut();
        let mut jac = self.dense.borrow_mut();
        self.system.jacobian(t, x, self.p, &mut values);
        jac.iter_mut().for_each(|v| *v = 0.0);
        for (e, v) in self.pattern.iter().zip(values.iter()) {
            jac[e.row * n + e.col] = *v;
        }
        // dPhi = J Phi.
        for i in 0..n {
            let row = &jac[i * n..(i + 1) * n];
            let out = &mut dphi[i * n..(i + 1) * n];
            out.iter_mut().for_each(|v| *v = 0.0);
            for (k, &jik) in row.iter().enumerate() {
                if jik != 0.0 {
                    let phi_k = &phi[k * n..(k + 1) * n];
                    for (o, &pkj) in out.iter_mut().zip(phi_k) {
                        *o += jik * pkj;
                    }
                }
            }
        }
    }
}

/// The eigenvalues of the row-major `n x n` matrix, sorted by descending modulus.
fn sorted_eigenvalues(n: usize, matrix: &[f64]) -> Result<Vec<Complex64>, HbError> {
    let a = Mat::<f64>::from_fn(n, n, |i, j| matrix[i * n + j]);
    let mut eig = a.eigenvalues().map_err(|e| {
        HbError::integration(
            Stage::new(MONODROMY),
            format!("the eigenvalues of the monodromy matrix could not be computed: {e:?}"),
        )
    })?;
    eig.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    Ok(eig)
}

/// The stage of the monodromy matrix's integration and eigenvalues.
const MONODROMY: &str = "the monodromy matrix";

/// Integrates `system` at parameters `p` from `x0` at time `t0` over one `period` together with
/// its variational equations, and returns the monodromy matrix `Phi(t0 + period)`, the end state
/// and the eigenvalues of the matrix (the Floquet multipliers when the trajectory is periodic).
///
/// The integration is DOP853 with `options.rtol` and `options.atol` applied to the state and the
/// matrix alike; the end values are those of the integrator's last step, which ends exactly at
/// `t0 + period` (no dense-output interpolation).
///
/// Errors: [`HbError::InvalidInput`] for wrong lengths, non-finite values, a Jacobian pattern
/// outside `n x n` or a non-positive period; [`HbError::Integration`] when the integrator fails
/// or the solution becomes non-finite.
pub fn monodromy(
    system: &dyn Dynamics,
    p: &[f64],
    x0: &[f64],
    t0: f64,
    period: f64,
    options: &SimulationOptions,
) -> Result<Monodromy, HbError> {
    let n = check_system(system, p, x0)?;
    if !(period.is_finite() && period > 0.0 && t0.is_finite()) {
        return Err(HbError::InvalidInput(format!(
            "monodromy: start time {t0} and period {period} must be finite, the period positive"
        )));
    }
    let pattern = system.jacobian_pattern();
    if let Some(e) = pattern.iter().find(|e| e.row >= n || e.col >= n) {
        return Err(HbError::InvalidInput(format!(
            "the Jacobian pattern entry ({}, {}) lies outside the {n} x {n} Jacobian",
            e.row, e.col
        )));
    }
    let m = n + n * n;
    let mut y0 = DVector::zeros(m + 1);
    {
        let y = y0.as_mut_slice();
        y[..n].copy_from_slice(x0);
        for i in 0..n {
            y[n + i * n + i] = 1.0;
        }
        y[m] = t0;
    }
    let n_values = pattern.len();
    let rhs = Variational {
        system,
        p,
        n,
        pattern,
        values: RefCell::new(vec![0.0; n_values]),
        dense: RefCell::new(vec![0.0; n * n]),
    };
    // Sparse output records the solution after every accepted step; the last step is shortened
    // to end exactly at `t0 + period`, so its value is the integrator's own, not interpolated.
    let mut stepper = options.stepper(
        rhs,
        (t0, t0 + period, period),
        y0,
        period,
        OutputType::Sparse,
    );
    stepper.integrate().map_err(|e| {
        HbError::integration(
            Stage::new(MONODROMY),
            format!("monodromy over [{t0}, {}]: {e}", t0 + period),
        )
    })?;
    let last = stepper.y_out().last().ok_or_else(|| {
        HbError::integration(Stage::new(MONODROMY), "the integrator returned no output")
    })?;
    let last = last.as_slice();
    if last.iter().any(|v| !v.is_finite()) {
        return Err(HbError::integration(
            Stage::new(MONODROMY),
            format!(
                "the state or its variational matrix became non-finite before t = {}",
                crate::error::number(t0 + period)
            ),
        ));
    }
    let end_state = last[..n].to_vec();
    let matrix = last[n..m].to_vec();
    let multipliers = sorted_eigenvalues(n, &matrix)?;
    Ok(Monodromy {
        matrix,
        end_state,
        multipliers,
    })
}
