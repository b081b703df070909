//! The finiteness check every AFT evaluation shares: after a quantity has been sampled at
//! all `N` times and stored quantity-major (`store[c * N + j]`), every kept value must be
//! finite, and the first that is not (by sample, then in the order kept) is reported as an
//! [`HbError::NonFinite`] naming the state, the sample and its time.
//!
//! [`Balance`](crate::balance::residual::Balance) checks the right-hand side and its Jacobian
//! entries this way, [`MechanicalBalance`](crate::balance::mechanical::MechanicalBalance) the
//! sampled forces less the excitation. The common case, everything finite, is one pass over
//! each kept column that the compiler vectorises; only a failure searches. Does not allocate.

use crate::error::HbError;
use crate::solver::finite::all_finite;

/// What one sampled quantity is called in an error.
pub(crate) struct FiniteCheck<'s> {
    /// The quantity's name in [`HbError::NonFinite`] (`"f"`, `"df/dx"`, ...).
    pub what: &'static str,
    /// The names of the states.
    pub names: &'s [String],
}

impl FiniteCheck<'_> {
    /// For each `(c, state)` of `kept`, the values `store[c * n .. (c + 1) * n]` at the `n`
    /// sample times `times` must be finite; an error names `names[state]` and the first
    /// sample `j` (and, within it, the first of `kept`) with a non-finite value.
    pub fn run(
        &self,
        times: &[f64],
        kept: impl Iterator<Item = (usize, usize)> + Clone,
        store: &[f64],
    ) -> Result<(), HbError> {
        let n = times.len();
        if kept
            .clone()
            .all(|(c, _)| all_finite(&store[c * n..(c + 1) * n]))
        {
            return Ok(());
        }
        for (j, &time) in times.iter().enumerate() {
            for (c, state) in kept.clone() {
                if !store[c * n + j].is_finite() {
                    return Err(HbError::NonFinite {
                        what: self.what,
                        state: self.names[state].clone(),
                        sample: j,
                        time,
                    });
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_non_finite_value_by_sample_is_reported() {
        let names = ["a".to_string(), "b".to_string()];
        let check = FiniteCheck {
            what: "f",
            names: &names,
        };
        let times = [0.0, 0.5, 1.0];
        // Column 0 is bad at sample 2, column 1 at sample 1: sample 1 comes first.
        let store = [1.0, 2.0, f64::NAN, 3.0, f64::INFINITY, 4.0];
        let both = [(0, 0), (1, 1)];
        match check.run(&times, both.iter().copied(), &store) {
            Err(HbError::NonFinite {
                what,
                state,
                sample,
                time,
            }) => assert_eq!((what, state.as_str(), sample, time), ("f", "b", 1, 0.5)),
            other => panic!("expected NonFinite, got {other:?}"),
        }
        // Column 1 not kept: column 0's NaN, named by the state it is kept for.
        let first = [(0, 1)];
        match check.run(&times, first.iter().copied(), &store) {
            Err(HbError::NonFinite { state, sample, .. }) => {
                assert_eq!((state.as_str(), sample), ("b", 2))
            }
            other => panic!("expected NonFinite, got {other:?}"),
        }
        assert!(check.run(&times, both.iter().copied(), &[1.0; 6]).is_ok());
    }
}
