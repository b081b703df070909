//! The residual of a system in whichever form it is balanced: first order
//! ([`Balance`], the harmonics of every state `x`) or second order ([`MechanicalBalance`], the
//! harmonics of the displacements `q` of a structure only).
//!
//! A system is balanced in second-order form when [`Dynamics::mechanical`] gives the structure
//! it views ([`crate::model::first_order::FirstOrder`]); the problem layer builds a
//! [`FormBalance`] and never needs to know which form it holds.

use crate::balance::mechanical::MechanicalBalance;
use crate::balance::residual::Balance;
use crate::error::HbError;
use crate::model::dynamics::Dynamics;
use crate::solver::pattern::SparsityPattern;
use crate::spectral::basis::SpectralBasis;

/// The two evaluators.
enum Form<'a> {
    First(Box<Balance<'a>>),
    Second(Box<MechanicalBalance<'a>>),
}

/// The AFT evaluator of a system in its form, with the system (its first-order view for a
/// structure) for outputs and time-domain tools.
pub struct FormBalance<'a> {
    system: &'a dyn Dynamics,
    form: Form<'a>,
}

impl<'a> FormBalance<'a> {
    /// The evaluator of `system` on `basis`: second order when `system` views a structure and
    /// `second_order` is asked for (the basis then has one state per dof), first order
    /// otherwise.
    pub fn new(
        system: &'a dyn Dynamics,
        basis: SpectralBasis,
        second_order: bool,
    ) -> Result<Self, HbError> {
        let form = match system.mechanical().filter(|_| second_order) {
            Some(structure) => Form::Second(Box::new(MechanicalBalance::new(structure, basis)?)),
            None => Form::First(Box::new(Balance::new(system, basis)?)),
        };
        Ok(Self { system, form })
    }

    /// The system (for a structure: its first-order view).
    pub fn system(&self) -> &'a dyn Dynamics {
        self.system
    }

    /// Whether this is the second-order form.
    pub fn is_second_order(&self) -> bool {
        matches!(self.form, Form::Second(_))
    }

    /// The spectral basis of the unknowns.
    pub fn basis(&self) -> &SpectralBasis {
        match &self.form {
            Form::First(b) => b.basis(),
            Form::Second(b) => b.basis(),
        }
    }

    /// The sparsity pattern of `dR/dX`.
    pub fn pattern(&self) -> &SparsityPattern {
        match &self.form {
            Form::First(b) => b.pattern(),
            Form::Second(b) => b.pattern(),
        }
    }

    /// The coefficients condensation may eliminate (sorted; they come first in every packed
    /// layout): none in first-order form, the linear dofs' in second-order form
    /// ([`MechanicalBalance::eliminable`]).
    pub fn eliminable(&self) -> &[usize] {
        match &self.form {
            Form::First(_) => &[],
            Form::Second(b) => b.eliminable(),
        }
    }

    /// The number of unknown coefficients.
    pub fn len(&self) -> usize {
        self.basis().len()
    }

    /// Whether there are no unknowns.
    pub fn is_empty(&self) -> bool {
        self.basis().is_empty()
    }

    /// Writes `R(X)` into `r`.
    pub fn residual(
        &mut self,
        x: &[f64],
        omega: f64,
        p: &[f64],
        r: &mut [f64],
    ) -> Result<(), HbError> {
        match &mut self.form {
            Form::First(b) => b.residual(x, omega, p, r),
            Form::Second(b) => b.residual(x, omega, p, r),
        }
    }

    /// Writes the values of `dR/dX` in the order of [`FormBalance::pattern`].
    pub fn jacobian(
        &mut self,
        x: &[f64],
        omega: f64,
        p: &[f64],
        values: &mut [f64],
    ) -> Result<(), HbError> {
        match &mut self.form {
            Form::First(b) => b.jacobian(x, omega, p, values),
            Form::Second(b) => b.jacobian(x, omega, p, values),
        }
    }

    /// Writes `dR/domega` at `x` into `out`: `D X` in first-order form; in second-order form
    /// the derivative of the dynamic stiffness and of the velocity samples (see
    /// [`MechanicalBalance::frequency_derivative`]).
    pub fn frequency_derivative(
        &mut self,
        x: &[f64],
        omega: f64,
        p: &[f64],
        out: &mut [f64],
    ) -> Result<(), HbError> {
        match &mut self.form {
            Form::First(b) => {
                b.basis().differentiate(x, out);
                Ok(())
            }
            Form::Second(b) => b.frequency_derivative(x, omega, p, out),
        }
    }
}
