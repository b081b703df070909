//! [`estimate`]: the memory of a computation by component, from the system and the basis.

use crate::branch::floquet::PARITY_LIMIT;
use crate::branch::stability::CHECKED_STATES;
use crate::error::HbError;
use crate::model::dynamics::Dynamics;
use crate::model::info::FrequencyKind;
use crate::problem::HbProblem;
use crate::solver::linear::LinearSolverKind;
use crate::spectral::basis::{default_samples, SpectralBasis};
use crate::spectral::selection::HarmonicSelection;

use super::blocks::{second_order_sizes, sizes, sparse_fill, Sizes};
use super::workload::Workload;
use super::WARM_START_SAMPLES;

/// The kinds of [`MemoryComponent`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComponentKind {
    /// The FFT collocation's sample buffers (grow with the sample count).
    Samples,
    /// The Jacobian's structure and values (grow with its non-zeros).
    Jacobian,
    /// The LU factorisation of Newton's matrix.
    Factorisation,
    /// Hill's eigenproblem.
    Stability,
    /// The time integration of an autonomous warm start.
    WarmStart,
    /// The points of a continuation branch.
    Branch,
    /// The results of a sweep's grid points.
    Grid,
}

/// One part of a [`MemoryEstimate`].
#[derive(Clone, Debug, PartialEq)]
pub struct MemoryComponent {
    /// Which part.
    pub kind: ComponentKind,
    /// What it is, e.g. `dense LU of 70002 unknowns`.
    pub what: String,
    /// Its estimated size in bytes.
    pub bytes: u64,
}

/// The estimated memory of a computation, by component.
#[derive(Clone, Debug, PartialEq)]
pub struct MemoryEstimate {
    /// The sum of the components, in bytes.
    pub total: u64,
    /// The components, largest first.
    pub components: Vec<MemoryComponent>,
    /// The number of HB coefficients `M` (the length of `X`).
    pub coefficients: usize,
    /// The number of unknowns of the Newton system (with the frequency and free parameters).
    pub unknowns: usize,
    /// The number of time samples per period `N`.
    pub samples: usize,
    /// The structural non-zeros of `dR/dX` (`M x M`, before any bordering).
    pub jacobian_nnz: u64,
    /// The LU used (never `Auto`).
    pub solver: LinearSolverKind,
    /// The estimated entries of the LU factors (`M^2`-ish for dense LU).
    pub factor_entries: u64,
}

impl MemoryEstimate {
    /// [`HbError::TooLarge`] when the total exceeds `limit` bytes, with every component
    /// (largest first) as `(what, bytes)`.
    pub fn check(&self, limit: u64) -> Result<(), HbError> {
        if self.total > limit {
            Err(HbError::TooLarge {
                estimate: self.total,
                limit,
                components: self
                    .components
                    .iter()
                    .map(|c| (c.what.clone(), c.bytes))
                    .collect(),
            })
        } else {
            Ok(())
        }
    }
}

/// The estimated memory of `workload` on `system` with `h` harmonics, the per-state
/// `selections` (one per state), `samples` time samples (`None`: the default of
/// [`crate::spectral::basis`]) and the linear solver `solver` ([`LinearSolverKind::Auto`] is
/// resolved by its rule), computed from the sizes alone: nothing of the problem's size (time
/// samples, Jacobian, matrices) is built, only the kept harmonics of each state.
///
/// Errors: [`HbError::InvalidInput`] when `h` is out of range, the selections do not match
/// the states or the Jacobian pattern leaves the states.
pub fn estimate(
    system: &dyn Dynamics,
    h: usize,
    selections: &[HarmonicSelection],
    samples: Option<usize>,
    solver: LinearSolverKind,
    workload: &Workload,
) -> Result<MemoryEstimate, HbError> {
    let ns = samples.unwrap_or_else(|| default_samples(h, system.info().hints().polynomial_degree));
    let basis = kept(h, selections)?;
    let own = own_sizes(system, &basis)?;
    estimate_on(system, &basis, own, ns, solver, workload)
}

/// The sizes of the balanced problem on `basis`, with its state count and Jacobian pattern
/// entries (for the FFT buffers). A structure balanced in second-order form (one state per
/// dof on `basis`) is sized on its own patterns (`M`, `D` and `K` couple each harmonic with
/// itself; the nonlinear forces couple all), not on its first-order view's, whose `M^-1 K`
/// is dense for a finite-element model. Hill's method runs on the view and is sized there.
fn own_sizes(system: &dyn Dynamics, basis: &SpectralBasis) -> Result<(Sizes, usize, f64), HbError> {
    match system.mechanical() {
        Some(structure) if 2 * basis.states().len() == system.info().dim() => {
            let f = structure.force_pattern();
            let m = structure.matrix_patterns();
            let entries =
                m.mass.len() + m.damping.len() + m.stiffness.len() + f.by_q.len() + f.by_v.len();
            Ok((
                second_order_sizes(structure, basis)?,
                structure.info().dim(),
                entries as f64,
            ))
        }
        _ => Ok((
            sizes(system, basis)?,
            system.info().dim(),
            system.jacobian_pattern().len() as f64,
        )),
    }
}

/// The kept harmonics of each state as a basis ([`SpectralBasis::new`]); its sample count is
/// the smallest valid one, as the sizes do not depend on it.
fn kept(h: usize, selections: &[HarmonicSelection]) -> Result<SpectralBasis, HbError> {
    SpectralBasis::new(h, selections, None, Some(2 * h + 1))
}

/// [`estimate`] on the harmonics `basis` keeps with `ns` time samples (the basis' own sample
/// count is not used).
fn estimate_on(
    system: &dyn Dynamics,
    basis: &SpectralBasis,
    (s, n_states, entries): (Sizes, usize, f64),
    ns: usize,
    solver: LinearSolverKind,
    workload: &Workload,
) -> Result<MemoryEstimate, HbError> {
    let degree = system.info().hints().polynomial_degree;
    let h = basis.harmonics();
    let m: usize = s.lens.iter().sum();
    let autonomous = matches!(system.info().frequency(), FrequencyKind::Autonomous);
    let extra = workload.extra_unknowns + usize::from(autonomous);
    let nb = m + extra;
    let nbf = nb as f64;
    let border = 2.0 * extra as f64 * nbf - (extra * extra) as f64;
    let nnz_b = s.nnz + border;
    let parallel = workload.parallel.max(1) as f64;
    let mut parts: Vec<(ComponentKind, String, f64)> = Vec::new();

    // The evaluator's sample buffers and FFT plans.
    let fft = |n: usize| 8.0 * n as f64 * (2.0 * n_states as f64 + entries + 8.0);
    // Hill's method samples on at least the default count (its own evaluator).
    let ns_full = ns.max(default_samples(h, degree));
    let mut sample_bytes = fft(ns);
    // Stability by the default method: the orbit's monodromy for small systems (with, for
    // forced ones, the parity check's own evaluator and dense Jacobian), Hill's above.
    let n_dim = system.info().dim();
    let by_monodromy = n_dim <= CHECKED_STATES;
    let parity = by_monodromy && !autonomous && m <= PARITY_LIMIT;
    if workload.stability && !by_monodromy {
        sample_bytes += fft(ns_full);
    }
    if workload.stability && parity {
        sample_bytes += fft(ns);
    }
    parts.push((
        ComponentKind::Samples,
        format!("FFT buffers of {ns} samples"),
        parallel * sample_bytes,
    ));
    // The Jacobian's structure and values.
    let mut structure = 56.0 * s.nnz + 8.0 * nnz_b + 48.0 * nbf;
    if extra > 0 {
        structure += 40.0 * s.nnz + 16.0 * border;
    }
    parts.push((
        ComponentKind::Jacobian,
        format!("Jacobian of {} non-zeros", count(s.nnz)),
        parallel * structure,
    ));
    // The LU.
    let kind = solver.resolve_size(nb, nnz_b.min(usize::MAX as f64) as usize);
    let (lu_what, lu_bytes, factors) = match kind {
        LinearSolverKind::Sparse => {
            let fill = sparse_fill(&s) + 2.0 * extra as f64 * nbf;
            (
                format!(
                    "sparse LU of {nb} unknowns with about {} factor entries",
                    count(fill)
                ),
                14.0 * fill + 16.0 * nnz_b,
                fill,
            )
        }
        _ => (
            format!("dense LU of {nb} unknowns"),
            8.0 * nbf * nbf + 8.0 * nnz_b + 24.0 * nbf,
            nbf * nbf,
        ),
    };
    parts.push((ComponentKind::Factorisation, lu_what, parallel * lu_bytes));
    if workload.stability && by_monodromy {
        // Gauss-Legendre stage matrix and right-hand sides, the propagators, the Jacobian
        // blocks and the trigonometric tables; the parity check's dense dR/dX three times (the
        // pattern's dense copy, the matrix, its LU) and its Jacobian layout.
        let (nf, sn) = (n_dim as f64, 4.0 * n_dim as f64);
        let mut bytes = 8.0 * (sn * sn + 2.0 * sn * nf + 4.0 * nf * nf + 8.0 * (h as f64 + 1.0));
        if parity {
            bytes += 24.0 * (m * m) as f64 + 128.0 * s.nnz;
        }
        parts.push((
            ComponentKind::Stability,
            if parity {
                format!("orbit monodromy of {n_dim} states with a parity check of {m} unknowns")
            } else {
                format!("orbit monodromy of {n_dim} states")
            },
            parallel * bytes,
        ));
    }
    // Hill's method on the full basis.
    if workload.stability && !by_monodromy {
        let sf = sizes(
            system,
            &kept(h, &vec![HarmonicSelection::All; system.info().dim()])?,
        )?;
        let m_full: f64 = sf.lens.iter().map(|&l| l as f64).sum();
        let bytes = 48.0 * m_full * m_full + 64.0 * sf.nnz;
        parts.push((
            ComponentKind::Stability,
            format!("Hill eigenproblem of {m_full} unknowns"),
            parallel * bytes,
        ));
    }
    // The time integration of an autonomous warm start.
    if autonomous && workload.warm_start {
        let n_aux = crate::model::simulation::auxiliary_names(system).len() as f64;
        let per_sample = 16.0 * (n_states as f64 + n_aux) + 100.0;
        parts.push((
            ComponentKind::WarmStart,
            format!("warm-start integration of {WARM_START_SAMPLES} samples"),
            parallel * per_sample * WARM_START_SAMPLES as f64,
        ));
    }
    // The points of a branch.
    if workload.branch_points > 0 {
        let per_point = 16.0 * nbf + 128.0 * n_states as f64 + 256.0;
        parts.push((
            ComponentKind::Branch,
            format!("branch of up to {} points", workload.branch_points),
            per_point * workload.branch_points as f64,
        ));
    }

    // The results of a sweep: each point, kept per row and then in the sorted whole.
    if workload.grid.0 > 0 {
        let per_point = 2.0 * (96.0 + 8.0 * workload.grid.1 as f64);
        parts.push((
            ComponentKind::Grid,
            format!("sweep results of {} points", workload.grid.0),
            per_point * workload.grid.0 as f64,
        ));
    }

    parts.sort_by(|a, b| b.2.total_cmp(&a.2));
    let total: f64 = parts.iter().map(|p| p.2).sum();
    Ok(MemoryEstimate {
        total: to_bytes(total),
        components: parts
            .into_iter()
            .map(|(kind, what, b)| MemoryComponent {
                kind,
                what,
                bytes: to_bytes(b),
            })
            .collect(),
        coefficients: m,
        unknowns: nb,
        samples: ns,
        jacobian_nnz: to_bytes(s.nnz),
        solver: kind,
        factor_entries: to_bytes(factors),
    })
}

impl HbProblem<'_> {
    /// The estimated memory of `workload` on this problem ([`estimate`] with its basis and
    /// linear solver).
    pub fn memory_estimate(&self, workload: &Workload) -> Result<MemoryEstimate, HbError> {
        let basis = self.basis();
        estimate_on(
            self.system(),
            basis,
            own_sizes(self.system(), basis)?,
            basis.samples(),
            self.newton.linear_solver,
            workload,
        )
    }
}

/// A non-negative `f64` byte count as `u64` (saturating).
fn to_bytes(v: f64) -> u64 {
    if v.is_finite() && v > 0.0 {
        v.ceil() as u64
    } else if v > 0.0 {
        u64::MAX
    } else {
        0
    }
}

/// A count for messages: exact below a million, else like `2.6e9`.
fn count(v: f64) -> String {
    if v < 1e6 {
        format!("{}", v.round() as u64)
    } else {
        format!("{v:.1e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::balance::residual::Balance;
    use crate::model::test_models::{DenseDefault, Ring};

    #[test]
    fn sizes_match_the_real_basis_and_pattern() {
        let selections = [
            vec![HarmonicSelection::All; 3],
            vec![
                HarmonicSelection::Even,
                HarmonicSelection::Odd,
                HarmonicSelection::All,
            ],
            vec![
                HarmonicSelection::List(vec![0, 3, 3, 9, 1]),
                HarmonicSelection::Odd,
                HarmonicSelection::List(vec![2, 4]),
            ],
            vec![
                HarmonicSelection::Odd,
                HarmonicSelection::Odd,
                HarmonicSelection::Even,
            ],
        ];
        let system = Ring::new(3);
        for sels in &selections {
            for h in [1, 2, 5, 8] {
                for samples in [None, Some(4 * h + 7)] {
                    // A list can keep nothing at a low H: such a basis is refused.
                    let Ok(basis) = crate::SpectralBasis::new(h, sels, None, samples) else {
                        assert!(sels.iter().any(|s| s.resolve(h).is_empty()));
                        continue;
                    };
                    let balance = Balance::new(&system, basis.clone()).unwrap();
                    let e = estimate(
                        &system,
                        h,
                        sels,
                        samples,
                        LinearSolverKind::Auto,
                        &Workload::solve(),
                    )
                    .unwrap();
                    assert_eq!(e.coefficients, basis.len(), "{sels:?} H = {h}");
                    assert_eq!(e.samples, basis.samples());
                    assert_eq!(
                        e.jacobian_nnz,
                        balance.pattern().nnz() as u64,
                        "{sels:?} H = {h}"
                    );
                    assert_eq!(
                        e.solver,
                        LinearSolverKind::Auto.resolve(balance.pattern()),
                        "{sels:?} H = {h}"
                    );
                }
            }
        }
    }

    #[test]
    fn dense_default_pattern_counts_full_blocks() {
        // The default pattern: every entry varying, so dR/dX is dense.
        let e = estimate(
            &DenseDefault,
            10,
            &[HarmonicSelection::All, HarmonicSelection::All],
            None,
            LinearSolverKind::Auto,
            &Workload::solve(),
        )
        .unwrap();
        assert_eq!(e.jacobian_nnz, 42 * 42);
        // Autonomous: the frequency is one more unknown.
        assert_eq!(e.unknowns, 43);
        assert_eq!(e.solver, LinearSolverKind::Dense);
        assert!(e
            .components
            .iter()
            .any(|c| c.kind == ComponentKind::WarmStart));
    }

    #[test]
    fn huge_counts_are_estimated_without_overflow_and_refused() {
        let system = Ring::new(4);
        let sels = vec![HarmonicSelection::All; 4];
        let e = estimate(
            &system,
            100_000,
            &sels,
            None,
            LinearSolverKind::Dense,
            &Workload::solve(),
        )
        .unwrap();
        assert_eq!(e.unknowns, 4 * 200_001);
        let err = e.check(8 << 30).unwrap_err();
        let HbError::TooLarge {
            estimate: total,
            limit,
            components,
        } = &err
        else {
            panic!("expected TooLarge, got {err}");
        };
        assert!(
            components
                .iter()
                .any(|(what, _)| what == "dense LU of 800004 unknowns"),
            "{components:?}"
        );
        assert_eq!((*total, *limit), (e.total, 8 << 30));
        // hb-cli prints the sizes with units (its `memory` module tests the message).
        let msg = err.to_string();
        assert!(msg.contains("dense LU of 800004 unknowns"), "{msg}");
        assert!(msg.contains("above the limit of 8589934592 bytes"), "{msg}");
        // A sample count near the end of usize saturates instead of overflowing.
        let e = estimate(
            &system,
            10,
            &sels,
            Some(usize::MAX / 2),
            LinearSolverKind::Auto,
            &Workload::solve(),
        )
        .unwrap();
        assert_eq!(e.total, u64::MAX);
        assert!(e.check(u64::MAX - 1).is_err());
    }
}
