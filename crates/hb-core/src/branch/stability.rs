//! Stability of a periodic solution by Hill's method.
//!
//! A perturbation `y = e^{lambda t} q(t)` of the orbit, `q` periodic, solves
//! `lambda q + q' = J(t) q`. Expanded on the full real Fourier basis (every state, every
//! `k <= H`, whatever selection the orbit was computed with), `q' - J q` is exactly the HB
//! Jacobian `dR/dX`, so the Floquet exponents are eigenvalues of the Hill matrix `-dR/dX`.
//! Each exponent appears `2H + 1` times, shifted by `i k omega`; only the members whose
//! eigenvectors are concentrated on the lowest harmonics are accurate in the truncation.
//!
//! # Sorting rule
//! For each eigenvector, written as complex exponentials `sum_k c_k e^{i k tau}`, the signed
//! centroid `sum_k k |c_k|^2 / sum_k |c_k|^2` is computed; eigenvalues are ranked by its
//! modulus (most central first, after Lazarus and Thomas, C. R. Mecanique 338, 2010). Walking
//! that ranking, an eigenvalue is taken unless its multiplier `mu = e^{lambda T}` equals one
//! already taken (the same exponent shifted by `i omega`, which happens for real negative
//! multipliers, whose two most central members are `rho +- i omega / 2`); if that leaves fewer
//! than `n`, the best remaining ones fill up. For autonomous orbits the multiplier nearest 1 is
//! the trivial one (the phase shift along the orbit) and is reported but not judged.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd;
use faer::{Mat, Par};
use num_complex::Complex64;

use crate::balance::residual::Balance;
use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::model::info::FrequencyKind;
use crate::spectral::basis::{Coefficient, SpectralBasis};
use crate::spectral::orbit::Orbit;
use crate::spectral::selection::HarmonicSelection;

/// The stability verdict of one periodic solution.
#[derive(Clone, Debug, PartialEq)]
pub struct Stability {
    /// Whether every (non-trivial) multiplier lies inside the unit circle (`|mu| < 1 + 1e-6`).
    pub stable: bool,
    /// The `n` Floquet multipliers, sorted by descending modulus.
    pub multipliers: Vec<Complex64>,
    /// The corresponding Floquet exponents (`mu = e^{lambda T}`), imaginary parts in
    /// `(-omega/2, omega/2]`.
    pub exponents: Vec<Complex64>,
    /// For autonomous orbits, the index in `multipliers` of the trivial multiplier 1.
    pub trivial: Option<usize>,
    /// How many (non-trivial) multipliers lie outside the unit circle.
    pub unstable: usize,
    /// Whether the verdict of Hill's method was confirmed by the monodromy check (see
    /// [`Hill`]): `Some(false)` when it disagreed, and the verdict and multipliers above are
    /// then the monodromy's; `None` when no check was made (more than
    /// [`CHECKED_STATES`] states, or an unsupported system).
    pub trusted: Option<bool>,
    /// The steps per period of the monodromy integration this verdict came from (the finer
    /// of its pair, [`crate::time::orbit_monodromy`]); `None` from Hill's method. A resumed
    /// continuation starts its next integration from it, as the uninterrupted one does.
    pub steps: Option<usize>,
}

/// Tolerance on `|mu| - 1` for calling a multiplier unstable.
pub const UNIT_CIRCLE_TOLERANCE: f64 = 1e-6;

/// Systems with at most this many states have every Hill verdict checked against the
/// monodromy matrix over one period from the orbit's initial state (its `n + n^2` variational
/// equations make the check costly beyond that).
pub const CHECKED_STATES: usize = 16;

/// Multipliers within this distance of the unit circle count on either side when Hill's
/// verdict is compared with the monodromy check (near a bifurcation both are legitimately
/// borderline).
pub const CHECK_BORDER: f64 = 1e-3;

/// The Hill set-up of one system on one orbit basis, made once and reused for every orbit on
/// that basis (every point of a branch, every bisection trial): the full basis, its
/// [`Balance`] with the FFT plans, and the buffers.
pub struct Hill<'a> {
    balance: Balance<'a>,
    x: Vec<f64>,
    values: Vec<f64>,
    /// Whether each verdict is checked against the monodromy matrix.
    check: bool,
}

impl<'a> Hill<'a> {
    /// The set-up for orbits of `system` on `basis`: the full basis keeps every state and
    /// every `k <= H` of `basis`, with at least `basis`' sample count and the alias-free
    /// default. For the first-order view of a structure (orbits of the dofs only), Hill's
    /// method runs on the view with the velocity harmonics built exactly from the dofs'.
    /// Structures with hysteretic forces have no pointwise Jacobian: refused.
    pub fn new(system: &'a dyn Dynamics, basis: &SpectralBasis) -> Result<Self, HbError> {
        if system.mechanical().is_some_and(|m| m.hysteretic()) {
            return Err(HbError::InvalidInput(format!(
                "`{}` has hysteretic elements: Hill's method needs a pointwise Jacobian, so its stability is not computed",
                system.info().name()
            )));
        }
        let n = system.info().dim();
        let h = basis.harmonics();
        let full_sel = vec![HarmonicSelection::All; n];
        let samples = basis.samples().max(crate::spectral::basis::default_samples(
            h,
            system.info().hints().polynomial_degree,
        ));
        let full = SpectralBasis::new(
            h,
            &full_sel,
            system.info().hints().polynomial_degree,
            Some(samples),
        )?;
        let balance = Balance::new(system, full)?;
        Ok(Self {
            x: vec![0.0; balance.len()],
            values: vec![0.0; balance.pattern().nnz()],
            balance,
            check: n <= CHECKED_STATES,
        })
    }

    /// Turns the monodromy check of every verdict on or off (default: on for systems with at
    /// most [`CHECKED_STATES`] states).
    pub fn with_check(mut self, check: bool) -> Self {
        self.check = check;
        self
    }

    /// Hill's method on `orbit` (on the basis this set-up was made for) at parameters `p`.
    pub fn stability(&mut self, orbit: &Orbit, p: &[f64]) -> Result<Stability, HbError> {
        let system = self.balance.system();
        let n = system.info().dim();
        let omega = orbit.omega();
        orbit.write_on(self.balance.basis(), &mut self.x);
        if system.mechanical().is_some() && 2 * orbit.dim() == n {
            add_velocities(orbit, self.balance.basis(), &mut self.x);
        }
        self.balance.jacobian(&self.x, omega, p, &mut self.values)?;
        let full = self.balance.basis();
        let m = full.len();
        let dense = self.balance.pattern().to_dense(&self.values);
        let hill = Mat::<f64>::from_fn(m, m, |i, j| -dense[i * m + j]);
        let (vals, vecs) = sequential_eigen(&hill)?;
        let period = orbit.period();
        // Rank by the modulus of the signed spectral centroid of each eigenvector.
        let mut ranked: Vec<(f64, Complex64)> = (0..m)
            .map(|c| {
                let mut num = 0.0;
                let mut den = 0.0;
                for sb in full.states() {
                    for a in 0..sb.len() {
                        if let Coefficient::Mean = sb.describe(a) {
                            den += vecs[(sb.offset + a, c)].norm_sqr();
                        }
                    }
                    for (q, &k) in sb.harmonics.iter().enumerate() {
                        let a = sb.offset + sb.cos_index(q);
                        let (cc, ss) = (vecs[(a, c)], vecs[(a + 1, c)]);
                        let i = Complex64::new(0.0, 1.0);
                        let plus = (cc - i * ss).norm_sqr() / 4.0;
                        let minus = (cc + i * ss).norm_sqr() / 4.0;
                        num += k as f64 * (plus - minus);
                        den += plus + minus;
                    }
                }
                let centroid = if den > 0.0 { num / den } else { f64::INFINITY };
                let lam = vals[c];
                (centroid.abs(), Complex64::new(lam.re, lam.im))
            })
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mu_of = |l: Complex64| (l * period).exp();
        let mut chosen: Vec<Complex64> = Vec::with_capacity(n);
        let mut used = vec![false; ranked.len()];
        for (r, &(_, lam)) in ranked.iter().enumerate() {
            if chosen.len() == n {
                break;
            }
            let mu = mu_of(lam);
            let dup = chosen
                .iter()
                .any(|&c| (mu_of(c) - mu).norm() <= 1e-6 * (1.0 + mu.norm()));
            if !dup {
                chosen.push(lam);
                used[r] = true;
            }
        }
        for (r, &(_, lam)) in ranked.iter().enumerate() {
            if chosen.len() == n {
                break;
            }
            if !used[r] {
                chosen.push(lam);
            }
        }
        // Principal exponents: imaginary parts folded into (-omega/2, omega/2].
        let exponents: Vec<Complex64> = chosen
            .iter()
            .map(|l| {
                let k = ((l.im / omega) + 0.5).ceil() - 1.0;
                Complex64::new(l.re, l.im - k * omega)
            })
            .collect();
        let mut pairs: Vec<(Complex64, Complex64)> =
            exponents.iter().map(|&l| (mu_of(l), l)).collect();
        pairs.sort_by(|a, b| b.0.norm().total_cmp(&a.0.norm()));
        let multipliers: Vec<Complex64> = pairs.iter().map(|p| p.0).collect();
        let exponents: Vec<Complex64> = pairs.iter().map(|p| p.1).collect();
        let trivial = trivial_index(system, &multipliers);
        let hill = verdict(multipliers, exponents, trivial, None);
        if !self.check {
            return Ok(hill);
        }
        Ok(checked(system, orbit, p, hill))
    }
}

/// For an autonomous `system`, the index of the trivial multiplier among `multipliers` (the
/// one nearest 1: the phase shift along the orbit); `None` for a forced one.
pub(crate) fn trivial_index(system: &dyn Dynamics, multipliers: &[Complex64]) -> Option<usize> {
    match system.info().frequency() {
        FrequencyKind::Autonomous => multipliers
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
            .map(|(i, _)| i),
        FrequencyKind::Parameter(_) => None,
    }
}

/// The verdict of `multipliers` (descending modulus) with their `exponents`, the trivial
/// one's index and whether it was confirmed.
pub(crate) fn verdict(
    multipliers: Vec<Complex64>,
    exponents: Vec<Complex64>,
    trivial: Option<usize>,
    trusted: Option<bool>,
) -> Stability {
    let unstable = multipliers
        .iter()
        .enumerate()
        .filter(|(i, mu)| Some(*i) != trivial && mu.norm() > 1.0 + UNIT_CIRCLE_TOLERANCE)
        .count();
    Stability {
        stable: unstable == 0,
        multipliers,
        exponents,
        trivial,
        unstable,
        trusted,
        steps: None,
    }
}

/// The non-trivial multipliers of `s` counted outside `1 + border` and outside `1 - border`.
fn outside(s: &Stability, border: f64) -> (usize, usize) {
    let count = |radius: f64| {
        s.multipliers
            .iter()
            .enumerate()
            .filter(|(i, mu)| Some(*i) != s.trivial && mu.norm() > radius)
            .count()
    };
    (count(1.0 + border), count(1.0 - border))
}

/// Hill's verdict `hill` on `orbit` checked against the monodromy matrix of `system` over one
/// period from the orbit's state at `t = 0` (DOP853 at `1e-7`; for the first-order view of a
/// structure, from the dofs and their velocities). The two agree when neither counts more
/// multipliers clearly outside the unit circle (beyond `1 + CHECK_BORDER`) than the other
/// counts outside `1 - CHECK_BORDER`. On agreement Hill's verdict is returned, trusted; on
/// disagreement the monodromy's (the sorting of the Hill spectrum fails first at low `H`),
/// marked untrusted; when the check itself fails, Hill's, unchecked.
fn checked(system: &dyn Dynamics, orbit: &Orbit, p: &[f64], hill: Stability) -> Stability {
    let n = system.info().dim();
    let mut x0: Vec<f64> = (0..orbit.dim()).map(|i| orbit.eval(i, 0.0, 0)).collect();
    if x0.len() * 2 == n && system.mechanical().is_some() {
        x0.extend((0..orbit.dim()).map(|i| orbit.eval(i, 0.0, 1)));
    }
    // The verdict compares counts beyond 1 -+ CHECK_BORDER (1e-3): multipliers to about 1e-6
    // are plenty, and cost a fifth of the steps of 1e-10.
    let options = crate::time::simulate::SimulationOptions {
        rtol: 1e-7,
        atol: 1e-7,
        ..Default::default()
    };
    let period = orbit.period();
    let Ok(m) = crate::time::shooting::monodromy(system, p, &x0, 0.0, period, &options) else {
        return hill;
    };
    let trivial = trivial_index(system, &m.multipliers);
    let exponents = m.multipliers.iter().map(|mu| mu.ln() / period).collect();
    let mono = verdict(m.multipliers, exponents, trivial, Some(false));
    let (hill_out, hill_near) = outside(&hill, CHECK_BORDER);
    let (mono_out, mono_near) = outside(&mono, CHECK_BORDER);
    if hill_out <= mono_near && mono_out <= hill_near {
        Stability {
            trusted: Some(true),
            ..hill
        }
    } else {
        mono
    }
}

/// Hill's method on `orbit` of `system` at parameters `p`: a [`Hill`] set-up made for this
/// one orbit. Along a branch, make the set-up once and call [`Hill::stability`] instead.
pub fn hill_stability(
    system: &dyn Dynamics,
    orbit: &Orbit,
    p: &[f64],
) -> Result<Stability, HbError> {
    Hill::new(system, orbit.basis())?.stability(orbit, p)
}

/// The orbit's coefficients in `full` (a basis with the same `H` keeping at least the orbit's
/// harmonics), zero where the orbit keeps nothing.
pub fn embed(orbit: &Orbit, full: &SpectralBasis) -> Vec<f64> {
    orbit.coefficients_on(full)
}

/// The eigenvalues and eigenvectors of the real `hill`, computed sequentially (`Par::Seq`).
///
/// faer's `Eigen::new_from_real` uses the global parallelism, whose per-thread workspaces
/// made the peak memory of one Hill eigenproblem vary from 21 MiB to 981 MiB on a loaded
/// two-core machine (Duffing, H = 150), and which is slower than sequential at these sizes
/// (docs/performance.md). The real eigenvectors are turned into complex ones as faer does:
/// a complex pair `S_re +- i S_im` holds `U[:, j] +- i U[:, j + 1]`.
fn sequential_eigen(hill: &Mat<f64>) -> Result<(Vec<Complex64>, Mat<Complex64>), HbError> {
    let n = hill.nrows();
    let mut u_real = Mat::<f64>::zeros(n, n);
    let mut s_re = Diag::<f64>::zeros(n);
    let mut s_im = Diag::<f64>::zeros(n);
    let scratch = evd::evd_scratch::<f64>(
        n,
        evd::ComputeEigenvectors::No,
        evd::ComputeEigenvectors::Yes,
        Par::Seq,
        Default::default(),
    );
    evd::evd_real(
        hill.as_ref(),
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        Some(u_real.as_mut()),
        Par::Seq,
        MemStack::new(&mut MemBuffer::new(scratch)),
        Default::default(),
    )
    .map_err(|e| {
        HbError::numerical(
            Stage::new("the Hill eigenproblem"),
            format!("Hill eigenproblem failed: {e:?}"),
        )
    })?;
    let mut vals = vec![Complex64::new(0.0, 0.0); n];
    let mut vecs = Mat::<Complex64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        let (re, im) = (s_re[j], s_im[j]);
        if im == 0.0 || j + 1 == n {
            vals[j] = Complex64::new(re, 0.0);
            for i in 0..n {
                vecs[(i, j)] = Complex64::new(u_real[(i, j)], 0.0);
            }
            j += 1;
        } else {
            vals[j] = Complex64::new(re, im);
            vals[j + 1] = Complex64::new(re, -im);
            for i in 0..n {
                let (a, b) = (u_real[(i, j)], u_real[(i, j + 1)]);
                vecs[(i, j)] = Complex64::new(a, b);
                vecs[(i, j + 1)] = Complex64::new(a, -b);
            }
            j += 2;
        }
    }
    Ok((vals, vecs))
}

/// For the first-order view of a structure, whose orbit carries the dofs `q` only: writes the
/// exact velocity harmonics `v = omega dq/dtau` of the dofs' coefficients (already embedded in
/// the first half of `x`) into the states `v_q` of `full`.
fn add_velocities(orbit: &Orbit, full: &SpectralBasis, x: &mut [f64]) {
    let dofs = orbit.dim();
    let omega = orbit.omega();
    for i in 0..dofs {
        let (qb, vb) = (full.state(i), full.state(dofs + i));
        for (m, &k) in qb.harmonics.iter().enumerate() {
            let a = qb.offset + qb.cos_index(m);
            let Some(b) = vb.index(Coefficient::Cos(k)) else {
                continue;
            };
            let kw = omega * k as f64;
            x[vb.offset + b] = kw * x[a + 1];
            x[vb.offset + b + 1] = -kw * x[a];
        }
    }
}
