//! The conformance harness every [`Dynamics`] implementor's tests call.
//!
//! [`check_dynamics`] compares the exact `df/dx` against central differences at random states
//! and times, checks that entries outside the declared pattern vanish, that entries declared
//! constant are constant, that the batched methods ([`Dynamics::rhs_samples`],
//! [`Dynamics::jacobian_samples`]) give what the per-sample ones give at each sample, and that
//! even/odd harmonic selections agree with the equations.
//! [`check_balance_jacobian`] compares the assembled HB Jacobian against central differences of
//! the HB residual. tests/conformance.rs runs both over every builtin of hb-systems, over
//! equation-defined systems and over [`crate::test_models`].
//!
//! The HB checks evaluate the residual at a fixed base frequency: a forced system's forcing
//! frequency, and for an autonomous one its frequency guess or 1 ([`check_frequency`]).

use crate::model::batch::{SampleBatch, SampleScratch};
use crate::model::dynamics::Dynamics;
use crate::model::info::FrequencyKind;
use crate::problem::HbProblem;
use crate::spectral::basis::SpectralBasis;
use crate::spectral::collocation::Collocation;
use crate::spectral::selection::HarmonicSelection;

/// A small deterministic generator (SplitMix64) for reproducible random tests.
#[derive(Clone, Debug)]
pub struct SplitMix(u64);

impl SplitMix {
    /// A generator with a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// A uniform number in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Checks `system` at parameters `p` on `trials` random states in `[-scale, scale]` and random
/// times. Returns a description of the first failure.
pub fn check_dynamics(
    system: &dyn Dynamics,
    p: &[f64],
    scale: f64,
    trials: usize,
) -> Result<(), String> {
    let info = system.info();
    let n = info.dim();
    if p.len() != info.parameters().len() {
        return Err("parameter vector has the wrong length".into());
    }
    let declared = info.hints().harmonics.len();
    if declared != 0 && declared != n {
        return Err(format!(
            "the hints select harmonics for {declared} states but the system has {n}"
        ));
    }
    if let FrequencyKind::Parameter(i) = info.frequency() {
        if i >= p.len() {
            return Err(format!(
                "the frequency parameter index {i} is outside the {} parameters",
                p.len()
            ));
        }
    }
    let pattern = system.jacobian_pattern();
    let mut rng = SplitMix::new(0x5eed);
    let mut x = vec![0.0; n];
    let mut vals = vec![0.0; pattern.len()];
    let mut first_vals: Option<Vec<f64>> = None;
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..trials {
        x.iter_mut().for_each(|v| *v = rng.uniform(-scale, scale));
        let t = rng.uniform(0.0, 10.0);
        system.jacobian(t, &x, p, &mut vals);
        for j in 0..n {
            let h = 1e-6 * (1.0 + x[j].abs());
            let xj = x[j];
            x[j] = xj + h;
            system.rhs(t, &x, p, &mut fp);
            x[j] = xj - h;
            system.rhs(t, &x, p, &mut fm);
            x[j] = xj;
            for i in 0..n {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let exact = pattern
                    .iter()
                    .position(|e| e.row == i && e.col == j)
                    .map(|e| vals[e]);
                match exact {
                    Some(v) => {
                        if (v - fd).abs() > 1e-6 * (1.0 + fd.abs()) {
                            return Err(format!(
                                "df{i}/dx{j} = {v} but finite differences give {fd} at x = {x:?}, t = {t}"
                            ));
                        }
                    }
                    None => {
                        if fd.abs() > 1e-7 * (1.0 + fp[i].abs()) {
                            return Err(format!(
                                "df{i}/dx{j} is outside the pattern but finite differences give {fd}"
                            ));
                        }
                    }
                }
            }
        }
        match &first_vals {
            None => first_vals = Some(vals.clone()),
            Some(first) => {
                for (e, entry) in pattern.iter().enumerate() {
                    if !entry.varies && (vals[e] - first[e]).abs() > 1e-12 * (1.0 + first[e].abs())
                    {
                        return Err(format!(
                            "entry ({}, {}) is declared constant but changes from {} to {}",
                            entry.row, entry.col, first[e], vals[e]
                        ));
                    }
                }
            }
        }
    }
    check_batch(system, p, scale)?;
    check_selection(system, p, scale)
}

/// The batched methods against the per-sample ones at 37 random samples (two chunks of 16 and
/// a rest, for implementations that work in chunks), to `1e-12` relative (a batched
/// implementation may vectorise its arithmetic); a non-finite value must be matched by the
/// same non-finite value (any `NaN` by a `NaN`).
fn check_batch(system: &dyn Dynamics, p: &[f64], scale: f64) -> Result<(), String> {
    let dim = system.info().dim();
    let entries = system.jacobian_pattern().len();
    let n = 37;
    let mut rng = SplitMix::new(0xba7c);
    let times: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 10.0)).collect();
    let states: Vec<f64> = (0..dim * n).map(|_| rng.uniform(-scale, scale)).collect();
    let agree = |a: f64, b: f64| {
        a == b || (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    };
    for (what, count) in [("rhs", dim), ("jacobian", entries)] {
        let mut values = vec![0.0; count * n];
        let mut scratch = SampleScratch::new(dim, count);
        let mut batch = SampleBatch::new(&times, &states, p, &mut values, &mut scratch)
            .map_err(|e| e.to_string())?;
        let (mut x, mut one) = (vec![0.0; dim], vec![0.0; count]);
        if what == "rhs" {
            system.rhs_samples(&mut batch);
        } else {
            system.jacobian_samples(&mut batch);
        }
        for (j, &t) in times.iter().enumerate() {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = states[i * n + j];
            }
            if what == "rhs" {
                system.rhs(t, &x, p, &mut one);
            } else {
                system.jacobian(t, &x, p, &mut one);
            }
            for (c, &want) in one.iter().enumerate() {
                let got = values[c * n + j];
                if !agree(got, want) {
                    return Err(format!(
                        "{what}_samples gives {got} for output {c} at sample {j} but {what} \
                         gives {want} at x = {x:?}, t = {t}"
                    ));
                }
            }
        }
    }
    Ok(())
}

/// For states declared even or odd, `f_i` of an orbit with the declared selections must carry
/// only harmonics of that parity.
fn check_selection(system: &dyn Dynamics, p: &[f64], scale: f64) -> Result<(), String> {
    let n = system.info().dim();
    let sels: Vec<HarmonicSelection> = (0..n).map(|i| system.info().hints().harmonics(i)).collect();
    if sels
        .iter()
        .all(|s| !matches!(s, HarmonicSelection::Even | HarmonicSelection::Odd))
    {
        return Ok(());
    }
    let h = 3;
    let basis = SpectralBasis::new(h, &sels, Some(3), Some(64)).map_err(|e| e.to_string())?;
    let omega = match system.info().frequency() {
        FrequencyKind::Parameter(i) => p[i],
        FrequencyKind::Autonomous => 1.0,
    };
    let mut rng = SplitMix::new(7);
    let coeffs: Vec<f64> = (0..basis.len())
        .map(|_| rng.uniform(-scale, scale) / 3.0)
        .collect();
    let nsamp = basis.samples();
    let mut col = Collocation::new(nsamp);
    let mut xs = vec![0.0; n * nsamp];
    for (i, sb) in basis.states().iter().enumerate() {
        col.to_time(
            sb,
            &coeffs[sb.offset..sb.offset + sb.len()],
            &mut xs[i * nsamp..(i + 1) * nsamp],
        );
    }
    let mut fs = vec![0.0; n * nsamp];
    let (mut xa, mut fa) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..nsamp {
        for i in 0..n {
            xa[i] = xs[i * nsamp + j];
        }
        system.rhs(basis.tau(j) / omega, &xa, p, &mut fa);
        for i in 0..n {
            fs[i * nsamp + j] = fa[i];
        }
    }
    for (i, sel) in sels.iter().enumerate() {
        let parity = match sel {
            HarmonicSelection::Even => 0,
            HarmonicSelection::Odd => 1,
            _ => continue,
        };
        let c = col.spectrum(&fs[i * nsamp..(i + 1) * nsamp]);
        let total: f64 = c.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let wrong: f64 = c
            .iter()
            .enumerate()
            .filter(|(k, _)| k % 2 != parity)
            .map(|(_, z)| z.norm_sqr())
            .sum::<f64>()
            .sqrt();
        if wrong > 1e-10 * (1.0 + total) {
            return Err(format!(
                "state {i} is declared {sel:?} but its equation produces harmonics of the other parity ({wrong:e} of {total:e})"
            ));
        }
    }
    Ok(())
}

/// The base frequency the HB checks evaluate the residual at: the forcing frequency of a forced
/// system; for an autonomous one (whose `omega` is an unknown of the solve, not of `R(X)`),
/// its frequency guess, or 1 without one.
pub fn check_frequency(problem: &HbProblem<'_>) -> Result<f64, String> {
    if problem.is_autonomous() {
        Ok(problem.frequency_guess().unwrap_or(1.0))
    } else {
        problem.forcing_frequency().map_err(|e| e.to_string())
    }
}

/// The largest difference between the assembled HB Jacobian and central differences of the HB
/// residual, at the coefficients `x` and the frequency of [`check_frequency`], relative to
/// `1 + |entry|`.
pub fn check_balance_jacobian(problem: &HbProblem<'_>, x: &[f64]) -> Result<f64, String> {
    let omega = check_frequency(problem)?;
    let p = problem.parameters();
    let mut bal = problem.balance().map_err(|e| e.to_string())?;
    let m = bal.len();
    let mut values = vec![0.0; bal.pattern().nnz()];
    bal.jacobian(x, omega, p, &mut values)
        .map_err(|e| e.to_string())?;
    let dense = bal.pattern().to_dense(&values);
    let (mut rp, mut rm) = (vec![0.0; m], vec![0.0; m]);
    let mut xx = x.to_vec();
    let mut worst: f64 = 0.0;
    for j in 0..m {
        let h = 1e-6 * (1.0 + x[j].abs());
        xx[j] = x[j] + h;
        bal.residual(&xx, omega, p, &mut rp)
            .map_err(|e| e.to_string())?;
        xx[j] = x[j] - h;
        bal.residual(&xx, omega, p, &mut rm)
            .map_err(|e| e.to_string())?;
        xx[j] = x[j];
        for i in 0..m {
            let fd = (rp[i] - rm[i]) / (2.0 * h);
            let d = (dense[i * m + j] - fd).abs() / (1.0 + fd.abs());
            worst = worst.max(d);
        }
    }
    Ok(worst)
}

/// The HB Jacobian `omega D - P diag(df/dx) E` formed the slow way, from explicit dense
/// synthesis (`E`) and projection (`P`) matrices: an independent check of the block formulas.
/// Row-major `M x M`, at the frequency of [`check_frequency`]. Only for small problems: cost
/// `O(n^2 M^2 N)`.
pub fn explicit_jacobian(problem: &HbProblem<'_>, x: &[f64]) -> Result<Vec<f64>, String> {
    let omega = check_frequency(problem)?;
    let p = problem.parameters();
    let system = problem.system();
    let basis = problem.basis();
    let (n, m, ns) = (system.info().dim(), basis.len(), basis.samples());
    // E[j][a]: value of basis function a at sample j; P[a][j]: its projection weight.
    let mut e = vec![0.0; ns * m];
    let mut pw = vec![0.0; m * ns];
    for sb in basis.states() {
        for a in 0..sb.len() {
            let col = sb.offset + a;
            for j in 0..ns {
                let tau = basis.tau(j);
                let (val, w) = match sb.describe(a) {
                    crate::Coefficient::Mean => (1.0, 1.0 / ns as f64),
                    crate::Coefficient::Cos(k) => {
                        let c = (k as f64 * tau).cos();
                        (c, 2.0 * c / ns as f64)
                    }
                    crate::Coefficient::Sin(k) => {
                        let s = (k as f64 * tau).sin();
                        (s, 2.0 * s / ns as f64)
                    }
                };
                e[j * m + col] = val;
                pw[col * ns + j] = w;
            }
        }
    }
    // States at the samples.
    let mut xs = vec![0.0; ns * n];
    for (i, sb) in basis.states().iter().enumerate() {
        for j in 0..ns {
            xs[j * n + i] = (0..sb.len())
                .map(|a| e[j * m + sb.offset + a] * x[sb.offset + a])
                .sum();
        }
    }
    let pattern = system.jacobian_pattern();
    let mut vals = vec![0.0; pattern.len()];
    let mut jac = vec![0.0; m * m];
    for j in 0..ns {
        system.jacobian(basis.tau(j) / omega, &xs[j * n..(j + 1) * n], p, &mut vals);
        for (q, entry) in pattern.iter().enumerate() {
            let (si, sj) = (basis.state(entry.row), basis.state(entry.col));
            for a in 0..si.len() {
                let r = si.offset + a;
                for b in 0..sj.len() {
                    let c = sj.offset + b;
                    jac[r * m + c] -= pw[r * ns + j] * vals[q] * e[j * m + c];
                }
            }
        }
    }
    for sb in basis.states() {
        for (q, &k) in sb.harmonics.iter().enumerate() {
            let a = sb.offset + sb.cos_index(q);
            jac[a * m + a + 1] += omega * k as f64;
            jac[(a + 1) * m + a] -= omega * k as f64;
        }
    }
    Ok(jac)
}

/// The assembled HB Jacobian at `x` (and the frequency of [`check_frequency`]) as a dense
/// row-major `M x M` array.
pub fn assembled_jacobian(problem: &HbProblem<'_>, x: &[f64]) -> Result<Vec<f64>, String> {
    let omega = check_frequency(problem)?;
    let mut bal = problem.balance().map_err(|e| e.to_string())?;
    let mut values = vec![0.0; bal.pattern().nnz()];
    bal.jacobian(x, omega, problem.parameters(), &mut values)
        .map_err(|e| e.to_string())?;
    Ok(bal.pattern().to_dense(&values))
}
