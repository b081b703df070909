//! Step control: the three step sizes of a run, checked, and the rule that grows or shrinks
//! the step after each corrector.
//!
//! The step grows by 1.5 after a corrector that took at most 3 iterations, shrinks by 0.6
//! after one that took more than 6, and stays otherwise, within `[min, max]`. A failed
//! corrector halves the step and retries (the tracer does that); below `min` the branch
//! stops.

use crate::branch::continuation::options::ContinuationOptions;
use crate::error::HbError;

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
        let span = options.to - options.from;
        if !(span.is_finite() && span != 0.0 && options.from.is_finite()) {
            return Err(HbError::InvalidInput(format!(
                "continuation interval [{}, {}] is empty or not finite",
                options.from, options.to
            )));
        }
        let step = options.step.unwrap_or(span.abs() / 100.0).abs();
        let min = options.min_step.unwrap_or(1e-6 * step).abs();
        let max = options.max_step.unwrap_or(10.0 * step).abs().max(step);
        if !(step > 0.0 && step.is_finite() && min > 0.0 && min <= step) {
            return Err(HbError::InvalidInput(format!(
                "continuation steps must satisfy 0 < min_step <= step <= max_step (got {min}, {step}, {max})"
            )));
        }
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
    fn a_max_step_below_the_step_is_raised() {
        let o = ContinuationOptions {
            step: Some(0.1),
            max_step: Some(0.01),
            ..ContinuationOptions::new(0, 0.0, 1.0)
        };
        let s = Steps::of(&o).unwrap();
        assert_eq!((s.step, s.max), (0.1, 0.1));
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
