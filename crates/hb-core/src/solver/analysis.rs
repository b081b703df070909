//! The sparse symbolic analysis of a pattern (faer's fill-reducing column ordering and
//! supernodal structure), made once and shared while the pattern is unchanged.
//!
//! A Newton set-up analyses its pattern; the next set-up on the same thread with an equal
//! pattern (the first point of a continuation and its corrector, whose bordered Jacobian
//! condenses onto the same HB Jacobian; the points of a sweep) reuses that analysis instead of
//! running it again. The thread keeps the last analysis it made (one, so the memory held is
//! bounded by the largest problem's structure; [`release_cached_analysis`] gives it back).
//! [`symbolic_analyses`] counts the analyses actually run, for tests and benches.

use std::cell::{Cell, RefCell};
use std::sync::Arc;

use faer::sparse::linalg::lu::{factorize_symbolic_lu, SymbolicLu};
use faer::sparse::SymbolicSparseColMatRef;

use crate::solver::linear::LinearError;
use crate::solver::pattern::SparsityPattern;

thread_local! {
    /// The sparse symbolic analyses run on this thread ([`symbolic_analyses`]).
    static ANALYSES: Cell<usize> = const { Cell::new(0) };
    /// The last analysis made on this thread.
    static LAST: RefCell<Option<Arc<SparseAnalysis>>> = const { RefCell::new(None) };
}

/// The number of sparse symbolic analyses run on the calling thread so far (reuses not
/// counted): the difference across a solve or a branch is the analyses it ran.
pub fn symbolic_analyses() -> usize {
    ANALYSES.with(Cell::get)
}

/// Drops the analysis this thread keeps for reuse (the solvers using it keep theirs).
pub fn release_cached_analysis() {
    LAST.with(|last| last.borrow_mut().take());
}

/// A pattern with its symbolic LU.
#[derive(Debug)]
pub struct SparseAnalysis {
    pattern: SparsityPattern,
    lu: SymbolicLu<usize>,
}

impl SparseAnalysis {
    /// The analysis of `pattern`: the one this thread made last when its pattern is equal,
    /// otherwise a new one (which the thread then keeps).
    pub fn of(pattern: &SparsityPattern) -> Result<Arc<Self>, LinearError> {
        let cached = LAST.with(|last| {
            last.borrow()
                .as_ref()
                .filter(|a| a.pattern == *pattern)
                .cloned()
        });
        if let Some(a) = cached {
            return Ok(a);
        }
        // Free the previous analysis before making the next one (the peak is one of them).
        release_cached_analysis();
        let n = pattern.dim();
        let a =
            SymbolicSparseColMatRef::new_checked(n, n, pattern.col_ptr(), None, pattern.row_idx());
        ANALYSES.with(|c| c.set(c.get() + 1));
        let lu = factorize_symbolic_lu(a, Default::default())
            .map_err(|e| LinearError::Analysis(format!("{e:?}")))?;
        let analysis = Arc::new(Self {
            pattern: pattern.clone(),
            lu,
        });
        LAST.with(|last| *last.borrow_mut() = Some(analysis.clone()));
        Ok(analysis)
    }

    /// The analysed pattern.
    pub fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    /// faer's symbolic LU.
    pub fn lu(&self) -> &SymbolicLu<usize> {
        &self.lu
    }

    /// The pattern as faer's symbolic matrix (no copy).
    pub fn matrix(&self) -> SymbolicSparseColMatRef<'_, usize> {
        let n = self.pattern.dim();
        // Safety: a `SparsityPattern` holds `n + 1` non-decreasing column pointers from 0 to
        // its `nnz` row indices, each `< n` and strictly increasing within its column (built
        // only by `from_positions`, which sorts and deduplicates), which is what faer requires.
        unsafe {
            SymbolicSparseColMatRef::new_unchecked(
                n,
                n,
                self.pattern.col_ptr(),
                None,
                self.pattern.row_idx(),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_equal_pattern_reuses_the_analysis_and_another_runs_one() {
        let p = SparsityPattern::from_positions(3, vec![(0, 0), (1, 1), (2, 2), (0, 2)]);
        let q = SparsityPattern::from_positions(3, vec![(0, 0), (1, 1), (2, 2), (2, 0)]);
        let before = symbolic_analyses();
        let a = SparseAnalysis::of(&p).unwrap();
        let b = SparseAnalysis::of(&p.clone()).unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(symbolic_analyses() - before, 1);
        let c = SparseAnalysis::of(&q).unwrap();
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(symbolic_analyses() - before, 2);
        release_cached_analysis();
        let d = SparseAnalysis::of(&q).unwrap();
        assert!(!Arc::ptr_eq(&c, &d));
        assert_eq!(symbolic_analyses() - before, 3);
    }
}
