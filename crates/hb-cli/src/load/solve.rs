//! `[solve]`: Newton's options and the starting guess.

use hb_core::spectral::basis::Coefficient;
use hb_core::{Condense, NewtonOptions, SpectralBasis};

use super::Checker;
use crate::error::CliError;
use crate::spec::{CondenseSpec, SolveSpec, StateGuess};

impl Checker<'_> {
    pub(super) fn solve(
        &self,
        s: Option<&SolveSpec>,
        states: &[String],
    ) -> Result<(NewtonOptions, Vec<(usize, StateGuess)>), CliError> {
        let mut newton = NewtonOptions::default();
        let mut guesses = Vec::new();
        let Some(s) = s else {
            return Ok((newton, guesses));
        };
        if let Some(t) = &s.tolerance {
            let v = *t.get_ref();
            if !(v > 0.0 && v.is_finite()) {
                return Err(self.at(
                    &t.span(),
                    format!("`tolerance` must be positive, got {v:e}"),
                ));
            }
            newton.tolerance = v;
        }
        if let Some(m) = &s.max_iterations {
            if *m.get_ref() == 0 {
                return Err(self.at(&m.span(), "`max_iterations` must be at least 1"));
            }
            newton.max_iterations = *m.get_ref();
        }
        newton.condense = match s.condense {
            None | Some(CondenseSpec::Auto) => Condense::Auto,
            Some(CondenseSpec::Choice(true)) => Condense::Always,
            Some(CondenseSpec::Choice(false)) => Condense::Never,
        };
        if let Some(g) = &s.guess {
            for (k, v) in g {
                let i = self.state_index(k, states)?;
                let sg = v.get_ref();
                let all = sg
                    .mean
                    .iter()
                    .chain(sg.cos.iter().flatten())
                    .chain(sg.sin.iter().flatten());
                if all.clone().any(|x| !x.is_finite()) {
                    return Err(self.at(&v.span(), "guess values must be finite"));
                }
                guesses.push((i, sg.clone()));
            }
        }
        Ok((newton, guesses))
    }

    /// The coefficient vector of the `[solve] guess` (`None` when there is none); values for
    /// coefficients the basis does not keep are dropped with a warning.
    pub(super) fn guess_vector(
        &mut self,
        basis: &SpectralBasis,
        guesses: &[(usize, StateGuess)],
        states: &[String],
    ) -> Option<Vec<f64>> {
        if guesses.is_empty() {
            return None;
        }
        let mut x = vec![0.0; basis.len()];
        for (i, g) in guesses {
            let Some(sb) = basis.states().get(*i) else {
                continue;
            };
            let mut ignored: Vec<String> = Vec::new();
            if let Some(m) = g.mean {
                match sb.index(Coefficient::Mean) {
                    Some(a) => x[sb.offset + a] = m,
                    None if m != 0.0 => ignored.push("mean".into()),
                    None => {}
                }
            }
            for (list, make, label) in [
                (&g.cos, Coefficient::Cos as fn(usize) -> Coefficient, "cos"),
                (&g.sin, Coefficient::Sin as fn(usize) -> Coefficient, "sin"),
            ] {
                for (j, v) in list.iter().flatten().enumerate() {
                    let k = j + 1;
                    match sb.index(make(k)) {
                        Some(a) => x[sb.offset + a] = *v,
                        None if *v != 0.0 => ignored.push(format!("{label}[k={k}]")),
                        None => {}
                    }
                }
            }
            if !ignored.is_empty() {
                self.warnings.push(format!(
                    "{}: the guess of state `{}` sets coefficients its basis does not keep \
                     (H = {}); ignored: {}",
                    self.source.name,
                    states.get(*i).map_or("?", String::as_str),
                    basis.harmonics(),
                    ignored.join(", ")
                ));
            }
        }
        Some(x)
    }
}
