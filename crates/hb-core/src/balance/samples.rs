//! The per-sample loop every AFT evaluation shares: evaluate something at each time sample,
//! check every value it keeps for finiteness (naming the state, the sample and its time when
//! one is not) and store it state-major, `store[c * N + j]`.
//!
//! [`Balance`](crate::balance::residual::Balance) keeps the right-hand side and its Jacobian
//! entries this way, [`MechanicalBalance`](crate::balance::mechanical::MechanicalBalance)
//! subtracts the excitation from the sampled forces. Does not allocate.

use crate::error::HbError;

/// How a kept value enters the store.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Store {
    /// `store[c * N + j] = value`.
    Set,
    /// `store[c * N + j] -= value`.
    Subtract,
}

/// What one sampled quantity is called in an error and how its values are kept.
pub(crate) struct SampleLoop<'s> {
    /// The quantity's name in [`HbError::NonFinite`] (`"f"`, `"df/dx"`, ...).
    pub what: &'static str,
    /// The names of the states.
    pub names: &'s [String],
    /// How values enter the store.
    pub store: Store,
}

impl SampleLoop<'_> {
    /// For each sample `j < n`: `eval(j, at)` fills `at` and returns the sample's time; then
    /// for each `(c, state)` of `kept`, value `at[c]` enters `store[c * n + j]` and the stored
    /// value must be finite (an error names `names[state]`).
    pub fn run(
        &self,
        n: usize,
        kept: impl Iterator<Item = (usize, usize)> + Clone,
        at: &mut [f64],
        store: &mut [f64],
        mut eval: impl FnMut(usize, &mut [f64]) -> f64,
    ) -> Result<(), HbError> {
        for j in 0..n {
            let t = eval(j, at);
            for (c, state) in kept.clone() {
                let slot = &mut store[c * n + j];
                match self.store {
                    Store::Set => *slot = at[c],
                    Store::Subtract => *slot -= at[c],
                }
                if !slot.is_finite() {
                    return Err(HbError::NonFinite {
                        what: self.what,
                        state: self.names[state].clone(),
                        sample: j,
                        time: t,
                    });
                }
            }
        }
        Ok(())
    }
}
