//! The HB equations bordered by extra unknowns: the base frequency of an autonomous system
//! (with its phase condition) and any number of free parameters.
//!
//! Unknowns `y = (X, [omega], p_free...)`. [`Bordered`] evaluates `R(X)` and the phase
//! condition, fills their exact Jacobian block (`dR/dX`, `dR/domega = D X`, the phase row)
//! into the bordered pattern, and leaves the rows for whatever closes the system (an
//! arclength condition, goals on outputs) and the parameter columns to its users:
//! [`crate::problem::autonomous`], [`crate::problem::extended`] and [`crate::branch::target`].
//!
//! The phase condition is the integral condition `(D X_ref) . X = 0` (see
//! [`crate::problem::autonomous`]), with `D X_ref` normalised.

use crate::balance::form::FormBalance;
use crate::error::{HbError, Stage};
use crate::model::info::FrequencyKind;
use crate::problem::packed::PackedLayout;
use crate::problem::HbProblem;
use crate::solver::newton::NewtonSystem;
use crate::solver::pattern::SparsityPattern;

/// The stage named by the numerical failures of a bordered system (an iterate that leaves
/// its domain).
const BORDERED: &str = "the bordered system";

/// The bordered HB system's shared part.
pub struct Bordered<'a> {
    balance: FormBalance<'a>,
    parameters: Vec<f64>,
    free: Vec<usize>,
    /// `Some(i)`: forced with frequency parameter `i`; `None`: autonomous.
    frequency: Option<usize>,
    /// The base frequency is the forcing's divided by this ([`HbProblem::subharmonic`]).
    subharmonic: f64,
    layout: PackedLayout,
    pattern: SparsityPattern,
    inner_slots: Vec<usize>,
    omega_col: Vec<usize>,
    phase_row: Vec<usize>,
    phase: Vec<f64>,
    inner_values: Vec<f64>,
    dx: Vec<f64>,
}

impl<'a> Bordered<'a> {
    /// The bordered system of `problem` with the parameters `free` (indices) as unknowns and
    /// as many extra equations as free parameters.
    pub fn new(problem: &HbProblem<'a>, free: &[usize]) -> Result<Self, HbError> {
        let frequency = match problem.system().info().frequency() {
            FrequencyKind::Parameter(i) => Some(i),
            FrequencyKind::Autonomous => None,
        };
        let count = problem.parameters().len();
        if let Some(&bad) = free.iter().find(|&&k| k >= count) {
            return Err(HbError::InvalidInput(format!(
                "system `{}` has no parameter with index {bad} (it has {count})",
                problem.system().info().name()
            )));
        }
        let balance = problem.balance()?;
        let m = balance.len();
        let layout = PackedLayout::new(m, frequency.is_none(), free.len());
        let pattern = balance.pattern().bordered(layout.len() - m);
        let slot = |r: usize, c: usize| pattern.slot(r, c).unwrap_or(usize::MAX);
        let inner_slots = balance
            .pattern()
            .positions()
            .map(|(r, c)| slot(r, c))
            .collect();
        // The omega column and the phase row share omega's index.
        let (omega_col, phase_row) = match layout.omega_index() {
            Some(w) => (
                (0..m).map(|i| slot(i, w)).collect(),
                (0..m).map(|i| slot(w, i)).collect(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        Ok(Self {
            inner_values: vec![0.0; balance.pattern().nnz()],
            balance,
            parameters: problem.parameters().to_vec(),
            free: free.to_vec(),
            layout,
            frequency,
            subharmonic: problem.subharmonic() as f64,
            pattern,
            inner_slots,
            omega_col,
            phase_row,
            phase: vec![0.0; m],
            dx: vec![0.0; m],
        })
    }

    /// The layout of the unknowns `y`.
    pub fn layout(&self) -> PackedLayout {
        self.layout
    }

    /// The number of HB coefficients `M`.
    pub fn coefficients(&self) -> usize {
        self.layout.coefficient_count()
    }

    /// Whether `omega` is an unknown.
    pub fn autonomous(&self) -> bool {
        self.layout.autonomous()
    }

    /// The index in `y` of the first free parameter.
    pub fn free_start(&self) -> usize {
        self.layout.free_start()
    }

    /// The bordered pattern.
    pub fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    /// The slot of `(row, col)` in the bordered pattern (`usize::MAX` if absent).
    pub fn slot(&self, row: usize, col: usize) -> usize {
        self.pattern.slot(row, col).unwrap_or(usize::MAX)
    }

    /// The evaluator.
    pub fn balance(&self) -> &FormBalance<'a> {
        &self.balance
    }

    /// The parameter vector (free parameters as last set).
    pub fn parameters(&self) -> &[f64] {
        &self.parameters
    }

    /// The parameter vector with the free parameters taken from `y`.
    pub fn parameters_at(&self, y: &[f64]) -> Vec<f64> {
        let mut p = self.parameters.clone();
        for (&k, &v) in self.free.iter().zip(self.layout.parameters(y)) {
            p[k] = v;
        }
        p
    }

    /// The base frequency at `y`.
    pub fn omega_at(&self, y: &[f64]) -> f64 {
        match self.frequency {
            None => self.layout.omega(y).unwrap_or(f64::NAN),
            Some(i) => {
                let forcing = match self.free.iter().position(|&k| k == i) {
                    Some(j) => self.layout.parameter(y, j),
                    None => self.parameters[i],
                };
                forcing / self.subharmonic
            }
        }
    }

    /// Takes the free parameters from `y`; returns the base frequency, checked positive. An
    /// iterate outside that domain is a [`HbError::Numerical`] failure: the input was
    /// checked before the iteration started.
    fn set(&mut self, y: &[f64]) -> Result<f64, HbError> {
        for (&k, &v) in self.free.iter().zip(self.layout.parameters(y)) {
            if !v.is_finite() {
                return Err(HbError::numerical(
                    Stage::new(BORDERED),
                    "a free parameter became non-finite",
                ));
            }
            self.parameters[k] = v;
        }
        let omega = self.omega_at(y);
        if omega > 0.0 && omega.is_finite() {
            Ok(omega)
        } else {
            Err(HbError::numerical(
                Stage::new(BORDERED),
                format!("the base frequency left the positive axis ({omega})"),
            ))
        }
    }

    /// Moves the phase condition's reference orbit to the coefficients `x`.
    pub fn set_phase_reference(&mut self, x: &[f64]) -> Result<(), HbError> {
        self.balance.basis().differentiate(x, &mut self.phase);
        let norm: f64 = self.phase.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm.is_nan() || norm <= 1e-12 {
            return Err(HbError::InvalidInput(
                "the reference of an autonomous orbit must oscillate (a non-zero harmonic): the phase condition needs it"
                    .to_string(),
            ));
        }
        self.phase.iter_mut().for_each(|v| *v /= norm);
        Ok(())
    }

    /// Writes `R` and the phase condition at `y` into `r[..free_start()]`; returns `omega`.
    pub fn equations(&mut self, y: &[f64], r: &mut [f64]) -> Result<f64, HbError> {
        let omega = self.set(y)?;
        let x = self.layout.coefficients(y);
        self.balance
            .residual(x, omega, &self.parameters, self.layout.coefficients_mut(r))?;
        // The phase row sits where omega sits among the unknowns.
        if let Some(phase) = self.layout.omega_mut(r) {
            *phase = self.phase.iter().zip(x).map(|(a, b)| a * b).sum();
        }
        Ok(omega)
    }

    /// Zeroes `values` and fills the exact block of `R` and the phase condition: `dR/dX`,
    /// `dR/domega` (`D X` in first-order form) and the phase row. Returns `omega`.
    pub fn jacobian_block(&mut self, y: &[f64], values: &mut [f64]) -> Result<f64, HbError> {
        let omega = self.set(y)?;
        let x = self.layout.coefficients(y);
        self.balance
            .jacobian(x, omega, &self.parameters, &mut self.inner_values)?;
        values.iter_mut().for_each(|v| *v = 0.0);
        for (&s, &v) in self.inner_slots.iter().zip(&self.inner_values) {
            values[s] = v;
        }
        if self.layout.autonomous() {
            self.balance
                .frequency_derivative(x, omega, &self.parameters, &mut self.dx)?;
            for (i, (&dx, &phase)) in self.dx.iter().zip(&self.phase).enumerate() {
                values[self.omega_col[i]] = dx;
                values[self.phase_row[i]] = phase;
            }
        }
        Ok(omega)
    }
}

/// Buffers for difference columns of a bordered system.
#[derive(Default)]
pub struct DifferenceColumns {
    y: Vec<f64>,
    rp: Vec<f64>,
    rm: Vec<f64>,
}

impl DifferenceColumns {
    /// Writes difference columns of `system`'s residual into `values`: for each `(c, slots)` of
    /// `columns`, row `r` of `dR/dy_c` goes to `values[slots[r]]` unless that is `usize::MAX`.
    /// With the residual at `y` itself (`at_y`) the difference is forward, `(R(y + h e_c) -
    /// R(y)) / h`, one residual per column; without it central, `(R(y + h e_c) - R(y - h e_c))
    /// / 2h`, two; `h = 1e-7 (1 + |y_c|)`. The system's parameters are left as perturbed: every
    /// evaluation of a bordered system starts by taking them from its `y`.
    pub fn fill<S: NewtonSystem + ?Sized>(
        &mut self,
        system: &mut S,
        y: &[f64],
        at_y: Option<&[f64]>,
        columns: &[(usize, Vec<usize>)],
        values: &mut [f64],
    ) -> Result<(), HbError> {
        let n = y.len();
        self.y.clear();
        self.y.extend_from_slice(y);
        self.rp.resize(n, 0.0);
        self.rm.resize(n, 0.0);
        for (c, slots) in columns {
            let c = *c;
            let h = 1e-7 * (1.0 + y[c].abs());
            self.y[c] = y[c] + h;
            system.residual(&self.y, &mut self.rp)?;
            let (base, width) = match at_y {
                Some(r) => (r, h),
                None => {
                    self.y[c] = y[c] - h;
                    system.residual(&self.y, &mut self.rm)?;
                    (&self.rm[..], 2.0 * h)
                }
            };
            self.y[c] = y[c];
            for (r, &s) in slots.iter().enumerate() {
                if s != usize::MAX {
                    values[s] = (self.rp[r] - base[r]) / width;
                }
            }
        }
        Ok(())
    }
}

/// The last residual a system evaluated and where: a Jacobian at the same point takes its
/// difference columns forward from it ([`DifferenceColumns::fill`]). Newton asks for the
/// Jacobian where it last evaluated the residual, and a continuation's tangent where Newton
/// stopped.
#[derive(Default)]
pub struct LastResidual {
    y: Vec<f64>,
    r: Vec<f64>,
    valid: bool,
}

impl LastResidual {
    /// A record for systems of `n` unknowns.
    pub fn new(n: usize) -> Self {
        Self {
            y: vec![0.0; n],
            r: vec![0.0; n],
            valid: false,
        }
    }

    /// Records `r = R(y)`; does nothing on a record of another size (the empty one a system
    /// leaves in place while it differences its own residual).
    pub fn store(&mut self, y: &[f64], r: &[f64]) {
        if self.y.len() == y.len() && self.r.len() == r.len() {
            self.y.copy_from_slice(y);
            self.r.copy_from_slice(r);
            self.valid = true;
        }
    }

    /// Forgets the record (the residual's definition changed, e.g. a new phase reference).
    pub fn forget(&mut self) {
        self.valid = false;
    }

    /// The recorded residual if it was evaluated at exactly `y`.
    pub fn at(&self, y: &[f64]) -> Option<&[f64]> {
        (self.valid && self.y == y).then_some(&self.r[..])
    }
}
