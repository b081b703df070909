//! Linear solves with a fixed sparsity pattern: dense LU for small systems, sparse LU for large
//! ones, chosen automatically with an override.
//!
//! Both paths analyse once and refactor numerically each time into buffers made at set-up:
//! the dense path runs faer's in-place partial-pivoting LU (sequential, which is faster than
//! faer's parallel default below a few hundred unknowns), the sparse path keeps faer's symbolic
//! LU (fill-reducing ordering and supernodal analysis, shared with every solver of an equal
//! pattern on the thread: [`crate::solver::analysis`]) and refactors with the new values.
//! Knows nothing of harmonics.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor as dense_factor, solve as dense_solve};
use faer::sparse::linalg::lu::{LuRef, NumericLu};
use faer::sparse::SparseColMatRef;
use faer::{Conj, Mat, MatMut, Par};

use crate::solver::analysis::SparseAnalysis;
pub use crate::solver::analysis::{release_cached_analysis, symbolic_analyses};
use crate::solver::condensed::CondensedSolver;
use crate::solver::finite::all_finite;
use crate::solver::pattern::SparsityPattern;
use crate::solver::small_lu::{self, SMALL_LU_LIMIT};

/// Which factorisation to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LinearSolverKind {
    /// Dense when the matrix is tiny (`n <= 64`), small and not too sparse (`n <= 400` with
    /// `nnz >= n^2 / 8`) or nearly full (`nnz >= n^2 / 2`, `n <= 3000`); sparse otherwise.
    /// Measured in benches/solver_choices.rs (docs/performance.md): at 25% density sparse LU
    /// wins from about 500 unknowns (2.6 ms against 5.6 ms at 514, 14 ms against 40 ms at 1026).
    #[default]
    Auto,
    /// Dense LU with partial pivoting.
    Dense,
    /// Sparse LU with a fill-reducing ordering.
    Sparse,
}

impl LinearSolverKind {
    /// The concrete kind `Auto` picks for a pattern.
    pub fn resolve(self, pattern: &SparsityPattern) -> LinearSolverKind {
        self.resolve_size(pattern.dim(), pattern.nnz())
    }

    /// The concrete kind `Auto` picks for an `n x n` pattern with `nnz` entries (the rule
    /// above, from the sizes alone: [`crate::resources`] uses it before any pattern exists).
    pub fn resolve_size(self, n: usize, nnz: usize) -> LinearSolverKind {
        match self {
            LinearSolverKind::Auto => {
                let (n2, nnz) = ((n as u128) * (n as u128), nnz as u128);
                if n <= 64 || (n <= 400 && 8 * nnz >= n2) || (2 * nnz >= n2 && n <= 3000) {
                    LinearSolverKind::Dense
                } else {
                    LinearSolverKind::Sparse
                }
            }
            k => k,
        }
    }
}

/// Why a linear solve failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LinearError {
    /// The factorisation met a zero pivot or produced non-finite values.
    #[error("singular matrix")]
    Singular,
    /// The sparse analysis failed (out of memory or an index overflow).
    #[error("sparse analysis failed: {0}")]
    Analysis(String),
}

#[allow(clippy::large_enum_variant)] // one per solver, made once
enum Backend {
    /// [`small_lu`] on a column-major copy; `offsets` places each pattern value in it, `sign`
    /// is the last factorisation's determinant sign.
    Small {
        pattern: SparsityPattern,
        a: Vec<f64>,
        pivots: Vec<usize>,
        offsets: Vec<usize>,
        sign: f64,
    },
    /// faer's LU; `sign` is the last factorisation's determinant sign, `seen` the scratch
    /// of the permutation's parity.
    Dense {
        pattern: SparsityPattern,
        mat: Mat<f64>,
        perm: Vec<usize>,
        perm_inv: Vec<usize>,
        buf: MemBuffer,
        sign: f64,
        seen: Vec<bool>,
    },
    Sparse {
        analysis: Arc<SparseAnalysis>,
        numeric: NumericLu<usize, f64>,
        buf: MemBuffer,
    },
    Condensed {
        pattern: SparsityPattern,
        solver: Box<CondensedSolver>,
    },
}

/// A reusable factor-and-solve for matrices with one fixed pattern.
pub struct LinearSolver {
    kind: LinearSolverKind,
    backend: Backend,
    factored: bool,
}

impl LinearSolver {
    /// Sets up the solver for `pattern`: allocates the dense matrix or takes the sparse
    /// symbolic analysis ([`SparseAnalysis::of`]: the one this thread made last for an equal
    /// pattern, or a new one), and sizes all scratch.
    pub fn new(pattern: &SparsityPattern, kind: LinearSolverKind) -> Result<Self, LinearError> {
        let n = pattern.dim();
        let kind = kind.resolve(pattern);
        let backend = match kind {
            LinearSolverKind::Sparse => {
                let analysis = SparseAnalysis::of(pattern)?;
                let lu = analysis.lu();
                let req = StackReq::any_of(&[
                    lu.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
                    lu.solve_in_place_scratch::<f64>(1, Par::Seq),
                ]);
                Backend::Sparse {
                    analysis,
                    numeric: NumericLu::new(),
                    buf: MemBuffer::new(req),
                }
            }
            _ if n <= SMALL_LU_LIMIT => Backend::Small {
                pattern: pattern.clone(),
                a: vec![0.0; n * n],
                pivots: vec![0; n],
                offsets: pattern.positions().map(|(r, c)| c * n + r).collect(),
                sign: 1.0,
            },
            _ => {
                let req = StackReq::any_of(&[
                    dense_factor::lu_in_place_scratch::<usize, f64>(
                        n,
                        n,
                        Par::Seq,
                        Default::default(),
                    ),
                    dense_solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
                ]);
                Backend::Dense {
                    pattern: pattern.clone(),
                    mat: Mat::zeros(n, n),
                    perm: vec![0; n],
                    perm_inv: vec![0; n],
                    buf: MemBuffer::new(req),
                    sign: 1.0,
                    seen: vec![false; n],
                }
            }
        };
        Ok(Self {
            kind,
            backend,
            factored: false,
        })
    }

    /// A solver that eliminates the unknowns `eliminate` by a Schur complement
    /// ([`CondensedSolver`]): sparse LU of their block, dense LU of the complement. Reports
    /// [`LinearSolverKind::Sparse`] as its kind and `true` from
    /// [`LinearSolver::is_condensed`].
    pub fn condensed(pattern: &SparsityPattern, eliminate: &[usize]) -> Result<Self, LinearError> {
        Ok(Self {
            kind: LinearSolverKind::Sparse,
            backend: Backend::Condensed {
                pattern: pattern.clone(),
                solver: Box::new(CondensedSolver::new(pattern, eliminate)?),
            },
            factored: false,
        })
    }

    /// The concrete kind in use (never `Auto`).
    pub fn kind(&self) -> LinearSolverKind {
        self.kind
    }

    /// Whether the solves condense (a Schur complement, [`LinearSolver::condensed`]).
    pub fn is_condensed(&self) -> bool {
        matches!(self.backend, Backend::Condensed { .. })
    }

    /// The pattern this solver was built for.
    pub fn pattern(&self) -> &SparsityPattern {
        match &self.backend {
            Backend::Small { pattern, .. }
            | Backend::Dense { pattern, .. }
            | Backend::Condensed { pattern, .. } => pattern,
            Backend::Sparse { analysis, .. } => analysis.pattern(),
        }
    }

    /// Factors the matrix whose values, in pattern order, are `values`.
    pub fn factor(&mut self, values: &[f64]) -> Result<(), LinearError> {
        self.factored = false;
        if !all_finite(values) {
            return Err(LinearError::Singular);
        }
        match &mut self.backend {
            Backend::Small {
                a,
                pivots,
                offsets,
                sign,
                ..
            } => {
                a.fill(0.0);
                for (&o, &v) in offsets.iter().zip(values) {
                    a[o] = v;
                }
                let n = pivots.len();
                *sign = small_lu::lu_in_place(a, pivots, n).ok_or(LinearError::Singular)?;
                if tiny_pivot((0..n).map(|i| a[i * n + i])) {
                    return Err(LinearError::Singular);
                }
            }
            Backend::Dense {
                pattern,
                mat,
                perm,
                perm_inv,
                buf,
                sign,
                seen,
            } => {
                mat.fill(0.0);
                for ((r, c), v) in pattern.positions().zip(values) {
                    mat[(r, c)] = *v;
                }
                dense_factor::lu_in_place(
                    mat.as_mut(),
                    perm,
                    perm_inv,
                    Par::Seq,
                    MemStack::new(buf),
                    Default::default(),
                );
                let n = mat.nrows();
                if tiny_pivot((0..n).map(|i| mat[(i, i)])) {
                    return Err(LinearError::Singular);
                }
                *sign = permutation_parity(perm, seen);
                for i in 0..n {
                    if mat[(i, i)] < 0.0 {
                        *sign = -*sign;
                    }
                }
            }
            Backend::Sparse {
                analysis,
                numeric,
                buf,
            } => {
                let a = SparseColMatRef::new(analysis.matrix(), values);
                analysis
                    .lu()
                    .factorize_numeric_lu(
                        numeric,
                        a,
                        Par::Seq,
                        MemStack::new(buf),
                        Default::default(),
                    )
                    .map_err(|_| LinearError::Singular)?;
            }
            Backend::Condensed { solver, .. } => solver.factor(values)?,
        }
        self.factored = true;
        Ok(())
    }

    /// The sign of the determinant of the last factored matrix (`+1` or `-1`), read from a
    /// dense factorisation at no cost; `None` for the sparse and condensed paths or when the
    /// last factorisation failed.
    pub fn determinant_sign(&self) -> Option<f64> {
        if !self.factored {
            return None;
        }
        match &self.backend {
            Backend::Small { sign, .. } => Some(*sign),
            Backend::Dense { sign, .. } => Some(*sign),
            Backend::Sparse { .. } | Backend::Condensed { .. } => None,
        }
    }

    /// Solves `A x = rhs` with the last factorisation, overwriting `rhs` with `x`.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearError> {
        if !self.factored {
            return Err(LinearError::Singular);
        }
        let n = rhs.len();
        if let Backend::Condensed { solver, .. } = &mut self.backend {
            solver.solve_in_place(rhs)?;
            return if rhs.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(LinearError::Singular)
            };
        }
        if let Backend::Small { a, pivots, .. } = &self.backend {
            small_lu::lu_solve(a, pivots, n, rhs, 1);
            return if rhs.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(LinearError::Singular)
            };
        }
        let rhs_mat = MatMut::from_column_major_slice_mut(rhs, n, 1);
        match &mut self.backend {
            Backend::Dense {
                mat,
                perm,
                perm_inv,
                buf,
                ..
            } => {
                // Safety of the permutation: `perm`/`perm_inv` come from `lu_in_place`.
                let p = unsafe { faer::perm::PermRef::new_unchecked(perm, perm_inv, n) };
                dense_solve::solve_in_place(
                    mat.as_ref(),
                    mat.as_ref(),
                    p,
                    rhs_mat,
                    Par::Seq,
                    MemStack::new(buf),
                );
            }
            Backend::Sparse {
                analysis,
                numeric,
                buf,
            } => {
                LuRef::new_unchecked(analysis.lu(), numeric).solve_in_place_with_conj(
                    Conj::No,
                    rhs_mat,
                    Par::Seq,
                    MemStack::new(buf),
                );
            }
            Backend::Small { .. } | Backend::Condensed { .. } => {}
        }
        if rhs.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(LinearError::Singular)
        }
    }
}

/// `+1` for an even permutation `perm`, `-1` for an odd one (a cycle of length `l` is `l - 1`
/// transpositions); `seen` is scratch of the same length.
fn permutation_parity(perm: &[usize], seen: &mut [bool]) -> f64 {
    seen.fill(false);
    let mut sign = 1.0;
    for start in 0..perm.len() {
        let mut i = start;
        let mut length = 0usize;
        while !seen[i] {
            seen[i] = true;
            i = perm[i];
            length += 1;
        }
        if length > 0 && length % 2 == 0 {
            sign = -sign;
        }
    }
    sign
}

/// Whether the diagonal of `U` has a pivot at or below `1e-14` of the largest, or one that is
/// not finite: the factorisation is then treated as singular (both dense paths).
fn tiny_pivot(diagonal: impl Iterator<Item = f64>) -> bool {
    let (mut dmax, mut dmin, mut any) = (0.0_f64, f64::INFINITY, false);
    for d in diagonal {
        let d = d.abs();
        dmax = dmax.max(d);
        dmin = dmin.min(d);
        any = true;
    }
    any && (dmin.partial_cmp(&(1e-14 * dmax)) != Some(std::cmp::Ordering::Greater)
        || !dmax.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn check(kind: LinearSolverKind) {
        // [[4, 1, 0], [1, 3, 0], [0, 2, 5]] x = [1, 2, 3]
        let p = SparsityPattern::from_positions(
            3,
            vec![(0, 0), (1, 0), (0, 1), (1, 1), (2, 1), (2, 2)],
        );
        let vals = [4.0, 1.0, 1.0, 3.0, 2.0, 5.0];
        let mut s = LinearSolver::new(&p, kind).unwrap();
        s.factor(&vals).unwrap();
        let mut b = [1.0, 2.0, 3.0];
        s.solve_in_place(&mut b).unwrap();
        let x0 = 1.0 / 11.0;
        let x1 = 7.0 / 11.0;
        assert_relative_eq!(b[0], x0, epsilon = 1e-14);
        assert_relative_eq!(b[1], x1, epsilon = 1e-14);
        assert_relative_eq!(b[2], (3.0 - 2.0 * x1) / 5.0, epsilon = 1e-14);
    }

    #[test]
    fn dense_and_sparse_solve() {
        check(LinearSolverKind::Dense);
        check(LinearSolverKind::Sparse);
    }

    #[test]
    fn both_dense_paths_sign_the_determinant_as_faer_computes_it() {
        // Matrices of 5 and 120 unknowns (the small LU and faer's), from a fixed sequence.
        let mut next = crate::solver::small_lu::tests::sequence(7);
        for n in [5, 120] {
            for _ in 0..4 {
                let p = SparsityPattern::dense(n);
                let vals: Vec<f64> = (0..p.nnz()).map(|_| next()).collect();
                let mut s = LinearSolver::new(&p, LinearSolverKind::Dense).unwrap();
                s.factor(&vals).unwrap();
                let dense = p.to_dense(&vals);
                let det = faer::Mat::<f64>::from_fn(n, n, |i, j| dense[i * n + j]).determinant();
                assert_eq!(s.determinant_sign(), Some(det.signum()), "n = {n}");
            }
        }
        let mut sparse =
            LinearSolver::new(&SparsityPattern::dense(3), LinearSolverKind::Sparse).unwrap();
        sparse
            .factor(&[2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0])
            .unwrap();
        assert_eq!(sparse.determinant_sign(), None);
    }

    #[test]
    fn singular_is_an_error() {
        let p = SparsityPattern::dense(2);
        let mut s = LinearSolver::new(&p, LinearSolverKind::Dense).unwrap();
        assert_eq!(s.factor(&[1.0, 2.0, 2.0, 4.0]), Err(LinearError::Singular));
    }
}
