//! The HB equations extended by a free parameter `lambda` and one scalar closing equation:
//! the corrector system of pseudo-arclength continuation, also used to pin `lambda`.
//!
//! Unknowns `y = (X, [omega], lambda)` (`omega` only for autonomous systems, with the phase
//! condition of [`crate::problem::autonomous`]); the last equation is either the arclength condition
//! `t . (y - y_pred) = 0` or `lambda - value = 0`. The column `dR/dlambda` is a difference of
//! the residual (`h = 1e-7 (1 + |lambda|)`): forward from the residual the system evaluated
//! last when that was at the same point (Newton asks for the Jacobian where it evaluated the
//! residual, a continuation for its tangent where Newton stopped), else central. When
//! `lambda` is the forcing frequency, `omega` moves with it. Every other entry is exact.

use crate::error::HbError;
use crate::problem::bordered::{Bordered, DifferenceColumns, LastResidual};
use crate::problem::packed::PackedLayout;
use crate::problem::HbProblem;
use crate::solver::newton::NewtonSystem;
use crate::solver::pattern::SparsityPattern;

/// What the last equation says.
#[derive(Clone, Debug, PartialEq)]
pub enum Closure {
    /// `tangent . (y - predicted) = 0`.
    Arclength {
        /// The unit tangent at the previous point.
        tangent: Vec<f64>,
        /// The predicted point.
        predicted: Vec<f64>,
    },
    /// `lambda = value`.
    Fixed(f64),
}

/// The extended HB system in `y = (X, [omega], lambda)`.
pub struct ExtendedBalance<'a> {
    core: Bordered<'a>,
    lambda_col: Vec<(usize, Vec<usize>)>,
    last_row: Vec<usize>,
    fd: DifferenceColumns,
    last: LastResidual,
    /// The closing equation.
    pub closure: Closure,
}

impl<'a> ExtendedBalance<'a> {
    /// The extended system of `problem` with the parameter of index `lambda` free.
    pub fn new(problem: &HbProblem<'a>, lambda: usize) -> Result<Self, HbError> {
        let core = Bordered::new(problem, &[lambda])?;
        let n = core.pattern().dim();
        // lambda's column, and the closing equation's row at the same index.
        let l = core.layout().parameter_index(0);
        // The lambda column by differences for every row but the closing one (exact).
        let mut col: Vec<usize> = (0..n).map(|r| core.slot(r, l)).collect();
        col[l] = usize::MAX;
        let last_row = (0..n).map(|c| core.slot(l, c)).collect();
        Ok(Self {
            lambda_col: vec![(l, col)],
            last_row,
            fd: DifferenceColumns::default(),
            last: LastResidual::new(n),
            closure: Closure::Fixed(problem.parameters()[lambda]),
            core,
        })
    }

    /// The layout of the unknowns `y = (X, [omega], lambda)`: `lambda` is free parameter 0.
    pub fn layout(&self) -> PackedLayout {
        self.core.layout()
    }

    /// The number of HB coefficients `M`.
    pub fn coefficients(&self) -> usize {
        self.core.coefficients()
    }

    /// Whether the coefficients' block of the Jacobian is the first-order [`crate::Balance`]'s
    /// own (not a structure's second-order form).
    pub fn first_order(&self) -> bool {
        !self.core.balance().is_second_order()
    }

    /// Whether `omega` is an unknown.
    pub fn autonomous(&self) -> bool {
        self.core.autonomous()
    }

    /// The parameter vector with `lambda` set from `y`.
    pub fn parameters_at(&self, y: &[f64]) -> Vec<f64> {
        self.core.parameters_at(y)
    }

    /// The base frequency at `y`.
    pub fn omega_at(&self, y: &[f64]) -> f64 {
        self.core.omega_at(y)
    }

    /// Moves the phase condition's reference to the coefficients `x` (autonomous only).
    pub fn set_phase_reference(&mut self, x: &[f64]) -> Result<(), HbError> {
        self.last.forget();
        self.core.set_phase_reference(x)
    }
}

impl NewtonSystem for ExtendedBalance<'_> {
    fn len(&self) -> usize {
        self.core.pattern().dim()
    }

    fn pattern(&self) -> &SparsityPattern {
        self.core.pattern()
    }

    fn eliminable(&self) -> &[usize] {
        self.core.balance().eliminable()
    }

    /// `lambda` with its closing equation for a forced system (`dR/dX` is regular away from
    /// folds); none for an autonomous one, whose `dR/dX` is singular along the phase shift.
    fn border(&self) -> usize {
        if self.autonomous() {
            0
        } else {
            1
        }
    }

    fn residual(&mut self, y: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        self.core.equations(y, r)?;
        let layout = self.core.layout();
        *layout.parameter_mut(r, 0) = match &self.closure {
            Closure::Arclength { tangent, predicted } => tangent
                .iter()
                .zip(y.iter().zip(predicted))
                .map(|(t, (a, b))| t * (a - b))
                .sum(),
            Closure::Fixed(v) => layout.parameter(y, 0) - v,
        };
        self.last.store(y, r);
        Ok(())
    }

    fn jacobian(&mut self, y: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        self.jacobian_with(y, None, values)
    }
}

impl ExtendedBalance<'_> {
    /// The Jacobian at `y` whose closing row is `border^T` (the arclength condition's with
    /// tangent `border`), whatever the closure: the matrix a continuation's tangent solves
    /// with. The closure is left as it is.
    pub fn jacobian_bordered_by(
        &mut self,
        y: &[f64],
        border: &[f64],
        values: &mut [f64],
    ) -> Result<(), HbError> {
        self.jacobian_with(y, Some(border), values)
    }

    /// The Jacobian with the closing row `border^T`, or the closure's when `None`.
    fn jacobian_with(
        &mut self,
        y: &[f64],
        border: Option<&[f64]>,
        values: &mut [f64],
    ) -> Result<(), HbError> {
        self.core.jacobian_block(y, values)?;
        let row = match (border, &self.closure) {
            (Some(t), _) => Some(t),
            (None, Closure::Arclength { tangent, .. }) => Some(tangent.as_slice()),
            (None, Closure::Fixed(_)) => None,
        };
        match row {
            Some(t) => {
                for (&s, &v) in self.last_row.iter().zip(t) {
                    values[s] = v;
                }
            }
            None => values[self.last_row[self.core.layout().parameter_index(0)]] = 1.0,
        }
        let mut fd = std::mem::take(&mut self.fd);
        let cols = std::mem::take(&mut self.lambda_col);
        let last = std::mem::take(&mut self.last);
        let res = fd.fill(self, y, last.at(y), &cols, values);
        self.fd = fd;
        self.lambda_col = cols;
        self.last = last;
        res
    }
}
