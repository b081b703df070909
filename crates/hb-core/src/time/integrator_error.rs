//! The integrator's failures in the words of this crate: ode_solvers calls the independent
//! variable `x`, which here is time (`x` is usually a state's name), so its messages are
//! reworded with `t`, and with what to do.

use ode_solvers::dop_shared::IntegrationError;

use crate::error::number;

/// What `e` means, with time called `t`.
pub(crate) fn describe(e: &IntegrationError) -> String {
    match e {
        IntegrationError::MaxNumStepReached { x, n_step } => format!(
            "the integrator stopped at t = {}: it needed more than {n_step} steps (a fast or \
             stiff right-hand side)",
            number(*x)
        ),
        IntegrationError::StepSizeUnderflow { x } => {
            format!(
                "the integrator's step size underflowed at t = {}",
                number(*x)
            )
        }
        IntegrationError::StiffnessDetected { x } => format!(
            "the problem seems to become stiff at t = {} (an explicit integrator cannot go on)",
            number(*x)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_is_called_t() {
        let e = IntegrationError::StiffnessDetected { x: 3.38 };
        assert_eq!(
            describe(&e),
            "the problem seems to become stiff at t = 3.38 (an explicit integrator cannot go on)"
        );
        let e = IntegrationError::MaxNumStepReached { x: 1.5, n_step: 10 };
        assert!(describe(&e).starts_with("the integrator stopped at t = 1.5"));
    }
}
