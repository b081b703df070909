//! [`SampleBatch`]: the right-hand side or its Jacobian at all `N` collocation samples of an
//! orbit in one call ([`Dynamics::rhs_samples`](crate::Dynamics::rhs_samples),
//! [`Dynamics::jacobian_samples`](crate::Dynamics::jacobian_samples)).
//!
//! A batch holds the sample times, the states at every sample, the parameters, the output
//! buffer and the scratch of the per-sample default, all sized when it is made
//! ([`SampleBatch::new`] checks every length), so that an implementation only reads
//! [`SampleBatch::parts`] and writes columns, and nothing allocates. Layouts are those the
//! harmonic-balance evaluator keeps: states state-major (`x_i` at sample `j` is
//! `states[i * N + j]`), outputs quantity-major (`f_i` at sample `j` is `values[i * N + j]`;
//! Jacobian entry `e` of [`Dynamics::jacobian_pattern`](crate::Dynamics::jacobian_pattern) at
//! sample `j` is `values[e * N + j]`).

use crate::error::HbError;

/// The scratch the per-sample default needs: one state and one sample's outputs. Made once
/// (at set-up) for a system of `dim` states and `count` outputs per sample (`dim` for the
/// right-hand side, the pattern's length for the Jacobian).
#[derive(Clone, Debug)]
pub struct SampleScratch {
    x: Vec<f64>,
    out: Vec<f64>,
}

impl SampleScratch {
    /// Scratch for `dim` states and `count` outputs per sample.
    pub fn new(dim: usize, count: usize) -> Self {
        Self {
            x: vec![0.0; dim],
            out: vec![0.0; count],
        }
    }

    /// The number of states.
    pub fn dim(&self) -> usize {
        self.x.len()
    }

    /// The number of outputs per sample.
    pub fn count(&self) -> usize {
        self.out.len()
    }
}

/// The inputs of a batch, a view that can be copied out of it while its output is written.
#[derive(Clone, Copy, Debug)]
pub struct Samples<'a> {
    times: &'a [f64],
    states: &'a [f64],
    parameters: &'a [f64],
}

impl<'a> Samples<'a> {
    /// The number of samples `N`.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The sample times `t_j`, `N` of them.
    pub fn times(&self) -> &'a [f64] {
        self.times
    }

    /// State `i` at every sample (`N` values).
    pub fn state(&self, i: usize) -> &'a [f64] {
        let n = self.len();
        &self.states[i * n..(i + 1) * n]
    }

    /// Every state at every sample, state-major (`states[i * N + j]`).
    pub fn states(&self) -> &'a [f64] {
        self.states
    }

    /// The parameters, in the order of the system's parameters.
    pub fn parameters(&self) -> &'a [f64] {
        self.parameters
    }
}

/// The right-hand side or its Jacobian to be evaluated at all samples of an orbit; see the
/// module documentation for the layouts. Made by the caller with every length checked, so an
/// implementation can index without checking.
#[derive(Debug)]
pub struct SampleBatch<'a> {
    inputs: Samples<'a>,
    values: &'a mut [f64],
    scratch: &'a mut SampleScratch,
}

impl<'a> SampleBatch<'a> {
    /// A batch of `N = times.len()` samples of a system with `scratch.dim()` states and
    /// `scratch.count()` outputs per sample: `states` must have `dim * N` entries
    /// (state-major), `values` `count * N` (quantity-major). `parameters` is passed on as
    /// given. An [`HbError::InvalidInput`] if a length does not fit.
    pub fn new(
        times: &'a [f64],
        states: &'a [f64],
        parameters: &'a [f64],
        values: &'a mut [f64],
        scratch: &'a mut SampleScratch,
    ) -> Result<Self, HbError> {
        let n = times.len();
        let fits = |len: usize, per: usize| per.checked_mul(n) == Some(len);
        if !fits(states.len(), scratch.dim()) || !fits(values.len(), scratch.count()) {
            return Err(HbError::InvalidInput(format!(
                "a sample batch of {n} samples, {} states and {} outputs needs {} state and {} \
                 output values, got {} and {}",
                scratch.dim(),
                scratch.count(),
                scratch.dim() * n,
                scratch.count() * n,
                states.len(),
                values.len()
            )));
        }
        Ok(Self {
            inputs: Samples {
                times,
                states,
                parameters,
            },
            values,
            scratch,
        })
    }

    /// The number of samples `N`.
    pub fn len(&self) -> usize {
        self.inputs.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.inputs.is_empty()
    }

    /// The number of outputs per sample.
    pub fn count(&self) -> usize {
        self.scratch.count()
    }

    /// The inputs, and the output: `count * N` values, quantity-major (`values[c * N + j]`).
    pub fn parts(&mut self) -> (Samples<'a>, &mut [f64]) {
        (self.inputs, self.values)
    }

    /// Fills the output one sample at a time: for each sample `j`, `eval(t_j, x, p, out)`
    /// with the state `x` at that sample and `out` the sample's `count` outputs. What the
    /// default batched methods do with the per-sample ones.
    pub fn each_sample(&mut self, mut eval: impl FnMut(f64, &[f64], &[f64], &mut [f64])) {
        let Samples {
            times,
            states,
            parameters,
        } = self.inputs;
        let n = times.len();
        let SampleScratch { x, out } = &mut *self.scratch;
        for (j, &t) in times.iter().enumerate() {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = states[i * n + j];
            }
            eval(t, x, parameters, out);
            for (c, &v) in out.iter().enumerate() {
                self.values[c * n + j] = v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_that_do_not_fit_are_refused() {
        let (times, states, mut values) = ([0.0, 1.0], [0.0; 4], [0.0; 6]);
        let mut scratch = SampleScratch::new(2, 3);
        assert!(SampleBatch::new(&times, &states, &[], &mut values, &mut scratch).is_ok());
        let mut short = [0.0; 5];
        let err = SampleBatch::new(&times, &states, &[], &mut short, &mut scratch).unwrap_err();
        assert!(err
            .to_string()
            .contains("needs 4 state and 6 output values, got 4 and 5"));
        assert!(SampleBatch::new(&times, &states[..3], &[], &mut values, &mut scratch).is_err());
    }

    #[test]
    fn each_sample_gathers_states_and_scatters_outputs() {
        // f = (x0 + x1, x0 * x1, t) at samples t = 10, 20, 30.
        let times = [10.0, 20.0, 30.0];
        let states = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let mut values = [0.0; 9];
        let mut scratch = SampleScratch::new(2, 3);
        let mut batch =
            SampleBatch::new(&times, &states, &[], &mut values, &mut scratch).expect("fits");
        batch.each_sample(|t, x, _, out| {
            out[0] = x[0] + x[1];
            out[1] = x[0] * x[1];
            out[2] = t;
        });
        assert_eq!(values, [5.0, 7.0, 9.0, 4.0, 10.0, 18.0, 10.0, 20.0, 30.0]);
    }
}
