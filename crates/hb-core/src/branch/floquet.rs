//! The stability verdict of a periodic solution, by the method that suits the system: the
//! monodromy matrix of the linearisation about the orbit
//! ([`crate::time::orbit_monodromy`]) for systems of at most
//! [`crate::branch::stability::CHECKED_STATES`] states, Hill's method ([`Hill`]) above.
//!
//! Both judge the same linearisation, `y' = J(t) y` about the harmonic-balance orbit. Hill's
//! method truncates it to `n (2H + 1)` Fourier unknowns and must pick `n` of the `n (2H + 1)`
//! eigenvalues by a sorting rule, which can fail at low `H`; its dense eigenproblem costs
//! `O((n (2H + 1))^3)`. The monodromy matrix is the same linearisation integrated over one
//! period to an estimated `1e-9` relative to `max(1, |Phi|)` before its Richardson
//! extrapolation (Gauss-Legendre collocation with an error estimate), whose `n`
//! eigenvalues are the multipliers themselves: no sorting, and a cost of `O(n^3)` per step that
//! hardly grows with `H`. For small `n` it is both cheaper and exact, so it is the default
//! there; its verdicts are `trusted`, but for one doubt: an orbit that `H` does not resolve
//! (spectral tail above [`PARITY_TAIL`]) is not an exact orbit, and the multipliers of its
//! linearisation need not change where the harmonic-balance branch folds. Such a verdict is
//! checked against the branch itself (forced systems of at most [`PARITY_LIMIT`]
//! harmonic-balance unknowns): the sign of `det(-dR/dX)` is the
//! parity of the real multipliers in `(0, 1)` for an orbit that the HB Jacobian and the
//! monodromy judge alike (on a basis that keeps harmonics of one parity per state, the parity
//! of the real eigenvalues in `(0, 1)` of the half-period map `S Phi(T/2)`, whose squares are
//! the multipliers: [`OrbitMonodromy::half_map`]); a verdict whose parity disagrees is marked untrusted (it makes no
//! event). When its integration fails (it does not converge within
//! [`crate::time::orbit_monodromy::MAX_STEPS`] steps), Hill's method answers instead, for
//! that orbit and every later one of the set-up.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd;
use faer::{Mat, Par};
use num_complex::Complex64;

use crate::balance::residual::Balance;
use crate::branch::stability::{trivial_index, verdict, Hill, Stability, CHECKED_STATES};
use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::model::info::FrequencyKind;
use crate::spectral::basis::SpectralBasis;
use crate::spectral::orbit::Orbit;
use crate::time::half_wave::kept_parity;
use crate::time::orbit_monodromy::OrbitMonodromy;

/// Orbits whose spectral tail ([`Orbit::tail`]) exceeds this have their monodromy verdicts
/// checked against the parity of the harmonic-balance Jacobian (module docs).
pub const PARITY_TAIL: f64 = 1e-6;

/// The most harmonic-balance unknowns for which that parity check computes its dense
/// determinant (above, verdicts are not checked).
pub const PARITY_LIMIT: usize = 600;

/// How stability is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StabilityMethod {
    /// The monodromy of the orbit's linearisation for at most
    /// [`CHECKED_STATES`] states, Hill's method above (the default).
    #[default]
    Auto,
    /// Hill's method, its verdicts checked against a monodromy matrix for small systems
    /// ([`Hill::with_check`]).
    Hill,
    /// The monodromy matrix of the linearisation about the orbit, whatever the size.
    Monodromy,
}

/// The stability set-up of one system on one orbit basis, made once per branch.
pub struct Floquet<'a> {
    system: &'a dyn Dynamics,
    basis: SpectralBasis,
    monodromy: Option<OrbitMonodromy>,
    hill: Option<Hill<'a>>,
    check: Option<bool>,
    /// The harmonic-balance residual on the orbits' basis, for the parity check of
    /// under-resolved orbits (forced systems whose orbits carry every state), with its
    /// buffers.
    parity: Option<(Balance<'a>, Vec<f64>, Vec<f64>)>,
    /// Whether each state of the basis keeps harmonics of one parity only (odd, or the mean
    /// and even ones): the parity check then counts the half-period map's eigenvalues.
    one_parity: bool,
    /// The monodromy matrix for faer, the eigenvalues and the eigensolver's workspace.
    matrix: Mat<f64>,
    re: Diag<f64>,
    im: Diag<f64>,
    scratch: MemBuffer,
}

impl<'a> Floquet<'a> {
    /// The set-up for orbits of `system` on `basis` by `method`. Structures with hysteretic
    /// forces have no pointwise Jacobian: refused.
    pub fn new(
        system: &'a dyn Dynamics,
        basis: &SpectralBasis,
        method: StabilityMethod,
    ) -> Result<Self, HbError> {
        let n = system.info().dim();
        let use_monodromy = match method {
            StabilityMethod::Auto => n <= CHECKED_STATES,
            StabilityMethod::Hill => false,
            StabilityMethod::Monodromy => true,
        };
        let hill = if use_monodromy {
            if system.mechanical().is_some_and(|m| m.hysteretic()) {
                // The same refusal as Hill's, with its message.
                Hill::new(system, basis)?;
            }
            None
        } else {
            Some(Hill::new(system, basis)?)
        };
        let monodromy = use_monodromy.then(|| {
            let mut m = OrbitMonodromy::new(system);
            m.reserve(basis.harmonics());
            m
        });
        let parity = match system.info().frequency() {
            FrequencyKind::Parameter(_)
                if use_monodromy && basis.states().len() == n && basis.len() <= PARITY_LIMIT =>
            {
                let balance = Balance::new(system, basis.clone())?;
                let (len, nnz) = (balance.len(), balance.pattern().nnz());
                Some((balance, vec![0.0; len], vec![0.0; nnz]))
            }
            _ => None,
        };
        let scratch = evd::evd_scratch::<f64>(
            n,
            evd::ComputeEigenvectors::No,
            evd::ComputeEigenvectors::No,
            Par::Seq,
            Default::default(),
        );
        Ok(Self {
            system,
            basis: basis.clone(),
            monodromy,
            hill,
            check: None,
            parity,
            one_parity: basis.states().iter().all(|s| kept_parity(s).is_some()),
            matrix: Mat::zeros(n, n),
            re: Diag::zeros(n),
            im: Diag::zeros(n),
            scratch: MemBuffer::new(scratch),
        })
    }

    /// Turns Hill's monodromy check on or off (`None`: its default, on for at most
    /// [`CHECKED_STATES`] states). Verdicts from the orbit's monodromy need no check.
    pub fn with_check(mut self, check: Option<bool>) -> Self {
        self.check = check;
        if let Some(c) = check {
            self.hill = self.hill.take().map(|h| h.with_check(c));
        }
        self
    }

    /// The stability of `orbit` (on the basis this set-up was made for) at parameters `p`.
    pub fn stability(&mut self, orbit: &Orbit, p: &[f64]) -> Result<Stability, HbError> {
        self.stability_with_parity(orbit, p, None)
    }

    /// [`Floquet::stability`] with the sign of `det(-dR/dX)` at the orbit given when the
    /// caller knows it (`parity`: a continuation reads it from its tangent's factorisation),
    /// so that the parity check of an under-resolved orbit (module docs) computes no
    /// determinant of its own. `dR/dX` is the Jacobian of the first-order harmonic-balance
    /// residual on this set-up's basis.
    pub fn stability_with_parity(
        &mut self,
        orbit: &Orbit,
        p: &[f64],
        parity: Option<f64>,
    ) -> Result<Stability, HbError> {
        if let Some(mono) = self.monodromy.as_mut() {
            match mono.monodromy(self.system, orbit, p) {
                Ok((phi, steps)) => {
                    load(&mut self.matrix, phi);
                    let mut verdict = self.verdict(orbit)?;
                    verdict.steps = Some(steps);
                    if !self.parity_agrees(orbit, p, &verdict.multipliers, parity)? {
                        verdict.trusted = Some(false);
                    }
                    return Ok(verdict);
                }
                // The neighbouring orbits of a branch are alike: after one integration that
                // did not converge, Hill's method answers for the rest of the set-up's life
                // instead of each orbit paying for the whole ladder of step counts again.
                Err(_) => self.monodromy = None,
            }
        }
        if self.hill.is_none() {
            let hill = Hill::new(self.system, &self.basis)?;
            self.hill = Some(match self.check {
                Some(c) => hill.with_check(c),
                None => hill,
            });
        }
        match self.hill.as_mut() {
            Some(h) => h.stability(orbit, p),
            None => Err(HbError::InvalidInput("no stability method".into())),
        }
    }

    /// [`Floquet::stability_with_parity`] without moving the step count that the next
    /// [`Floquet::stability`] starts from: for trial orbits (an event's location) between the
    /// points of a branch, so that the points' integrations do not depend on where events
    /// were looked for.
    pub fn probe(&mut self, orbit: &Orbit, p: &[f64]) -> Result<Stability, HbError> {
        let start = self.monodromy.as_ref().map(OrbitMonodromy::start);
        let result = self.stability_with_parity(orbit, p, None);
        if let (Some(mono), Some(start)) = (self.monodromy.as_mut(), start) {
            mono.set_start(start);
        }
        result
    }

    /// Puts the set-up in the state it was in right after the verdict `done` of `orbit` at
    /// parameters `p` (the last point of an interrupted branch): its monodromy integration is
    /// redone from the step count it took, which sets the count the next orbit starts from
    /// exactly as it was; a verdict from Hill's method where the monodromy would have been
    /// used means the monodromy had failed, and Hill's method goes on answering.
    pub fn resume(&mut self, orbit: &Orbit, p: &[f64], done: &Stability) -> Result<(), HbError> {
        let Some(mono) = self.monodromy.as_mut() else {
            return Ok(());
        };
        match done.steps {
            Some(steps) => {
                mono.set_start(steps / 2);
                if mono.monodromy(self.system, orbit, p).is_err() {
                    self.monodromy = None;
                }
            }
            None => self.monodromy = None,
        }
        Ok(())
    }

    /// Whether the sign of `det(-dR/dX)` at `orbit` (`known`, or computed) is `(-1)^q`, `q`
    /// the number of real multipliers in `(0, 1)`; `true` without a check (a resolved orbit,
    /// an autonomous system, a determinant that is zero or not finite). On a basis of one
    /// parity per state (module docs) `q` counts the real eigenvalues in `(0, 1)` of the
    /// half-period map instead, and there is no check when the orbit's integration was not
    /// halved.
    fn parity_agrees(
        &mut self,
        orbit: &Orbit,
        p: &[f64],
        multipliers: &[Complex64],
        known: Option<f64>,
    ) -> Result<bool, HbError> {
        let Some((balance, x, values)) = self.parity.as_mut() else {
            return Ok(true);
        };
        if orbit.tail() <= PARITY_TAIL {
            return Ok(true);
        }
        let det = match known {
            Some(sign) => sign,
            None => {
                orbit.write_on(balance.basis(), x);
                balance.jacobian(x, orbit.omega(), p, values)?;
                let m = balance.len();
                let dense = balance.pattern().to_dense(values);
                Mat::<f64>::from_fn(m, m, |i, j| -dense[i * m + j]).determinant()
            }
        };
        if !(det.is_finite() && det != 0.0) {
            return Ok(true);
        }
        let inside = if self.one_parity {
            let Some(map) = self.monodromy.as_ref().and_then(OrbitMonodromy::half_map) else {
                return Ok(true);
            };
            load(&mut self.matrix, map);
            self.eigenvalues()?;
            real_in_unit_interval((0..self.re.dim()).map(|j| (self.re[j], self.im[j])))
        } else {
            real_in_unit_interval(multipliers.iter().map(|mu| (mu.re, mu.im)))
        };
        Ok((det > 0.0) == (inside % 2 == 0))
    }

    /// The eigenvalues of `self.matrix` into `self.re` and `self.im`.
    fn eigenvalues(&mut self) -> Result<(), HbError> {
        evd::evd_real(
            self.matrix.as_ref(),
            self.re.as_mut(),
            self.im.as_mut(),
            None,
            None,
            Par::Seq,
            MemStack::new(&mut self.scratch),
            Default::default(),
        )
        .map_err(|e| {
            HbError::numerical(
                Stage::new("the monodromy eigenproblem"),
                format!("the eigenvalues of the monodromy matrix failed: {e:?}"),
            )
        })
    }

    /// The verdict from the monodromy matrix in `self.matrix`.
    fn verdict(&mut self, orbit: &Orbit) -> Result<Stability, HbError> {
        let n = self.matrix.nrows();
        self.eigenvalues()?;
        let period = orbit.period();
        let mut multipliers: Vec<Complex64> = (0..n)
            .map(|j| Complex64::new(self.re[j], self.im[j]))
            .collect();
        multipliers.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        let exponents = multipliers
            .iter()
            .map(|mu| Complex64::new(mu.norm().max(f64::MIN_POSITIVE).ln(), mu.arg()) / period)
            .collect();
        let trivial = trivial_index(self.system, &multipliers);
        Ok(verdict(multipliers, exponents, trivial, Some(true)))
    }
}

/// Copies the row-major square matrix `row_major` into `matrix`.
fn load(matrix: &mut Mat<f64>, row_major: &[f64]) {
    let n = matrix.nrows();
    for r in 0..n {
        for c in 0..n {
            matrix[(r, c)] = row_major[r * n + c];
        }
    }
}

/// How many of the eigenvalues `(re, im)` are real and in `(0, 1)`.
fn real_in_unit_interval(values: impl Iterator<Item = (f64, f64)>) -> usize {
    values
        .filter(|&(re, im)| im == 0.0 && re > 0.0 && re < 1.0)
        .count()
}

/// The stability of `orbit` of `system` at parameters `p` by the default method
/// ([`StabilityMethod::Auto`]): a [`Floquet`] set-up made for this one orbit. Along a
/// branch, make the set-up once and call [`Floquet::stability`] instead.
///
/// ```
/// use hb_core::{floquet_stability, test_models::LinearOscillator, HbProblem};
///
/// // x'' + 0.2 x' + x = cos(t): both multipliers have modulus exp(-zeta T), zeta = 0.1.
/// let problem = HbProblem::new(&LinearOscillator, 3)?;
/// let solution = problem.solve(None)?;
/// let s = floquet_stability(&LinearOscillator, &solution.orbit, &solution.parameters)?;
/// let expected = (-0.1 * 2.0 * std::f64::consts::PI).exp();
/// assert!(s.stable);
/// assert!(s.multipliers.iter().all(|mu| (mu.norm() - expected).abs() < 1e-12));
/// # Ok::<(), hb_core::HbError>(())
/// ```
pub fn floquet_stability(
    system: &dyn Dynamics,
    orbit: &Orbit,
    p: &[f64],
) -> Result<Stability, HbError> {
    Floquet::new(system, orbit.basis(), StabilityMethod::Auto)?.stability(orbit, p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_models::{linear, LinearOscillator};
    use crate::problem::HbProblem;

    #[test]
    fn a_monodromy_that_cannot_converge_hands_over_to_hill() {
        // x'' + 2 zeta x' + w0^2 x = cos t with w0 = 1e4: 1e4 oscillations of the
        // variational equations per period, beyond the collocation's 65536 steps. Hill's
        // method (exact for a constant Jacobian) answers: multipliers exp((-zeta +- i wd) T).
        let problem = HbProblem::new(&LinearOscillator, 3)
            .unwrap()
            .with_parameter("w0", 1e4)
            .unwrap();
        let solution = problem.solve(None).unwrap();
        let (orbit, p) = (&solution.orbit, &solution.parameters);
        let mut mono = OrbitMonodromy::new(&LinearOscillator);
        assert!(mono.monodromy(&LinearOscillator, orbit, p).is_err());
        let mut floquet =
            Floquet::new(&LinearOscillator, orbit.basis(), StabilityMethod::Auto).unwrap();
        for _ in 0..2 {
            let s = floquet.stability(orbit, p).unwrap();
            let modulus = (-p[linear::ZETA] * orbit.period()).exp();
            assert_eq!(s.multipliers.len(), 2);
            for mu in &s.multipliers {
                assert!((mu.norm() - modulus).abs() < 1e-9 * modulus, "{mu}");
            }
            assert!(s.stable);
        }
        assert!(
            floquet.monodromy.is_none(),
            "Hill's method answers from then on"
        );
    }
}
