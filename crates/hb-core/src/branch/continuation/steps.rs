//! Step control: the three step sizes of a run, checked, and the rule that grows or shrinks
//! the step after each corrector.
//!
//! The step grows by 1.5 after a corrector that took at most 3 iterations, shrinks by 0.6
//! after one that took more than 6, and stays otherwise, within `[min, max]`. A failed
//! corrector halves the step and retries (the tracer does that); below `min` the branch
//! stops.

use crate::branch::continuation::options::ContinuationOptions;
use crate::error::{number, HbError};

/// The option of a continuation run that [`check_steps`] refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepOption {
    /// `from` / `to`.
    Interval,
    /// `step`.
    Step,
    /// `min_step`.
    MinStep,
    /// `max_step`.
    MaxStep,
}

/// Why [`check_steps`] refused the options: which one, and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StepError {
    /// The option at fault (a caller maps it to where the user wrote it).
    pub option: StepOption,
    /// What is wrong and what was expected.
    pub message: String,
}

impl From<StepError> for HbError {
    fn from(e: StepError) -> Self {
        HbError::InvalidInput(e.message)
    }
}

/// The one check of a run's interval and steps (the continuation functions call it, and the
/// CLI's loader maps its [`StepError`] to the spec's position): a finite, non-empty
/// interval; each step given positive and finite; `min_step <= step <= max_step` among those
/// given; after the defaults, `min_step` at most the first step. A `max_step` that is only
/// below a default step is raised to it.
pub fn check_steps(options: &ContinuationOptions) -> Result<(), StepError> {
    Steps::checked(options).map(|_| ())
}

/// The three step sizes of a run, checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Steps {
    /// The first step.
    pub step: f64,
    /// The smallest step.
    pub min: f64,
    /// The largest step.
    pub max: f64,
}

impl Steps {
    /// The steps of `options`, defaults filled in: `step = |to - from| / 100`,
    /// `min = 1e-6 step`, `max = 10 step` (raised to `step` if below it).
    pub fn of(options: &ContinuationOptions) -> Result<Self, HbError> {
        Ok(Self::checked(options)?)
    }

    /// [`Steps::of`] with the refused option named.
    fn checked(o: &ContinuationOptions) -> Result<Self, StepError> {
        let refuse = |option, message: String| Err(StepError { option, message });
        let span = o.to - o.from;
        if !(span.is_finite() && span != 0.0 && o.from.is_finite()) {
            return refuse(
                StepOption::Interval,
                format!(
                    "continuation interval [{}, {}] is empty or not finite",
                    number(o.from),
                    number(o.to)
                ),
            );
        }
        for (v, option, name) in [
            (o.step, StepOption::Step, "step"),
            (o.min_step, StepOption::MinStep, "min_step"),
            (o.max_step, StepOption::MaxStep, "max_step"),
        ] {
            if let Some(v) = v {
                if !(v > 0.0 && v.is_finite()) {
                    return refuse(
                        option,
                        format!("`{name}` must be positive and finite, got {}", number(v)),
                    );
                }
            }
        }
        if let (Some(lo), Some(hi)) = (o.min_step, o.max_step) {
            if lo > hi {
                return refuse(
                    StepOption::MaxStep,
                    format!(
                        "`max_step` ({}) is below `min_step` ({})",
                        number(hi),
                        number(lo)
                    ),
                );
            }
        }
        if let Some(st) = o.step {
            if o.min_step.is_some_and(|lo| st < lo) || o.max_step.is_some_and(|hi| st > hi) {
                return refuse(
                    StepOption::Step,
                    "`step` must lie between `min_step` and `max_step`".into(),
                );
            }
        }
        let step = o.step.unwrap_or(span.abs() / 100.0);
        if !(step > 0.0 && step.is_finite()) {
            return refuse(
                StepOption::Interval,
                format!(
                    "the default first step |to - from| / 100 = {} is not a positive finite \
                     number: give `step`",
                    number(step)
                ),
            );
        }
        let min = o.min_step.unwrap_or(1e-6 * step);
        if min > step {
            return refuse(
                StepOption::MinStep,
                format!(
                    "`min_step` ({}) is above the first step ({}, the default |to - from| / \
                     100): lower it or give `step`",
                    number(min),
                    number(step)
                ),
            );
        }
        let max = o.max_step.unwrap_or(10.0 * step).max(step);
        Ok(Self { step, min, max })
    }

    /// The step after a corrector that took `iterations` (grow after an easy one, shrink
    /// after a hard one).
    pub fn after(self, ds: f64, iterations: usize) -> f64 {
        if iterations <= 3 {
            (ds * 1.5).min(self.max)
        } else if iterations > 6 {
            (ds * 0.6).max(self.min)
        } else {
            ds
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_interval() {
        let s = Steps::of(&ContinuationOptions::new(0, 0.5, 2.5)).unwrap();
        assert_eq!(s.step, 0.02);
        assert_eq!(s.min, 1e-6 * 0.02);
        assert_eq!(s.max, 10.0 * 0.02);
        // Backwards intervals give the same positive steps.
        assert_eq!(
            Steps::of(&ContinuationOptions::new(0, 2.5, 0.5)).unwrap(),
            s
        );
    }

    #[test]
    fn a_max_step_below_the_default_step_is_raised_below_a_given_step_refused() {
        let o = ContinuationOptions {
            max_step: Some(0.005),
            ..ContinuationOptions::new(0, 0.0, 1.0)
        };
        let s = Steps::of(&o).unwrap();
        assert_eq!((s.step, s.max), (0.01, 0.01));
        let o = ContinuationOptions {
            step: Some(0.1),
            max_step: Some(0.01),
            ..ContinuationOptions::new(0, 0.0, 1.0)
        };
        assert_eq!(check_steps(&o).unwrap_err().option, StepOption::Step);
    }

    #[test]
    fn bad_intervals_and_steps_are_refused() {
        for (from, to) in [(1.0, 1.0), (0.0, f64::INFINITY), (f64::NAN, 1.0)] {
            assert!(Steps::of(&ContinuationOptions::new(0, from, to)).is_err());
        }
        let min_above_step = ContinuationOptions {
            step: Some(0.01),
            min_step: Some(0.1),
            ..ContinuationOptions::new(0, 0.0, 1.0)
        };
        assert!(Steps::of(&min_above_step).is_err());
        let zero = ContinuationOptions {
            step: Some(0.0),
            ..ContinuationOptions::new(0, 0.0, 1.0)
        };
        assert!(Steps::of(&zero).is_err());
        let e = check_steps(&min_above_step).unwrap_err();
        assert_eq!(e.option, StepOption::Step);
        let e = check_steps(&zero).unwrap_err();
        assert_eq!(
            (e.option, e.message.as_str()),
            (
                StepOption::Step,
                "`step` must be positive and finite, got 0"
            )
        );
        // Tiny values are printed short, not as hundreds of digits.
        let tiny = ContinuationOptions {
            min_step: Some(5e-324),
            max_step: Some(1e-320),
            step: Some(-1e-300),
            ..ContinuationOptions::new(0, 0.0, 1.0)
        };
        assert_eq!(
            check_steps(&tiny).unwrap_err().message,
            "`step` must be positive and finite, got -1e-300"
        );
        let below_default = ContinuationOptions {
            min_step: Some(0.5),
            ..ContinuationOptions::new(0, 0.0, 1.0)
        };
        assert_eq!(
            check_steps(&below_default).unwrap_err().option,
            StepOption::MinStep
        );
        let huge = ContinuationOptions::new(0, -f64::MAX, f64::MAX);
        assert_eq!(check_steps(&huge).unwrap_err().option, StepOption::Interval);
    }

    #[test]
    fn easy_correctors_grow_the_step_and_hard_ones_shrink_it() {
        let s = Steps {
            step: 0.1,
            min: 0.01,
            max: 0.2,
        };
        assert_eq!(s.after(0.1, 0), 0.1 * 1.5);
        assert_eq!(s.after(0.1, 3), 0.1 * 1.5);
        assert_eq!(s.after(0.19, 2), 0.2);
        for it in 4..=6 {
            assert_eq!(s.after(0.1, it), 0.1);
        }
        assert_eq!(s.after(0.1, 7), 0.1 * 0.6);
        assert_eq!(s.after(0.012, 12), 0.01);
    }
}
