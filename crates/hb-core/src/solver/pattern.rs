//! The sparsity pattern of a square Jacobian in compressed sparse column form.
//!
//! Built once per problem from the list of structurally non-zero `(row, col)` positions;
//! values then live in a flat array in the pattern's order, refilled every iteration.

/// A square compressed-sparse-column pattern with sorted row indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SparsityPattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl SparsityPattern {
    /// The pattern of an `n x n` matrix with the given positions (duplicates allowed).
    ///
    /// Positions outside the matrix are dropped.
    pub fn from_positions(n: usize, mut positions: Vec<(usize, usize)>) -> Self {
        positions.retain(|&(r, c)| r < n && c < n);
        positions.sort_unstable_by_key(|&(r, c)| (c, r));
        positions.dedup();
        let mut col_ptr = vec![0usize; n + 1];
        for &(_, c) in &positions {
            col_ptr[c + 1] += 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let row_idx = positions.into_iter().map(|(r, _)| r).collect();
        Self {
            n,
            col_ptr,
            row_idx,
        }
    }

    /// The dense pattern of an `n x n` matrix.
    pub fn dense(n: usize) -> Self {
        Self::from_positions(
            n,
            (0..n).flat_map(|c| (0..n).map(move |r| (r, c))).collect(),
        )
    }

    /// The dimension `n`.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Column pointers (length `n + 1`).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices, sorted within each column.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// The index in the value array of entry `(row, col)`, if it is in the pattern.
    pub fn slot(&self, row: usize, col: usize) -> Option<usize> {
        if col >= self.n {
            return None;
        }
        let (a, b) = (self.col_ptr[col], self.col_ptr[col + 1]);
        self.row_idx[a..b].binary_search(&row).ok().map(|p| a + p)
    }

    /// The pattern grown by `extra` rows and columns at the end, all of them dense: the
    /// structure of a bordered system (an extra unknown and an extra equation).
    pub fn bordered(&self, extra: usize) -> Self {
        let m = self.n + extra;
        let mut positions = Vec::with_capacity(self.nnz() + 2 * extra * m);
        for c in 0..self.n {
            for &r in &self.row_idx[self.col_ptr[c]..self.col_ptr[c + 1]] {
                positions.push((r, c));
            }
        }
        for e in self.n..m {
            for k in 0..m {
                positions.push((e, k));
                positions.push((k, e));
            }
        }
        Self::from_positions(m, positions)
    }

    /// `(row, col)` of every slot, in slot order.
    pub fn positions(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.n).flat_map(move |c| {
            self.row_idx[self.col_ptr[c]..self.col_ptr[c + 1]]
                .iter()
                .map(move |&r| (r, c))
        })
    }

    /// The values as a dense row-major `n x n` array.
    pub fn to_dense(&self, values: &[f64]) -> Vec<f64> {
        let mut d = vec![0.0; self.n * self.n];
        for ((r, c), v) in self.positions().zip(values) {
            d[r * self.n + c] = *v;
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_csc_and_finds_slots() {
        let p = SparsityPattern::from_positions(3, vec![(2, 0), (0, 0), (1, 2), (0, 0), (2, 2)]);
        assert_eq!(p.col_ptr(), &[0, 2, 2, 4]);
        assert_eq!(p.row_idx(), &[0, 2, 1, 2]);
        assert_eq!(p.slot(2, 2), Some(3));
        assert_eq!(p.slot(1, 1), None);
        let b = p.bordered(1);
        assert_eq!(b.dim(), 4);
        assert!(b.slot(3, 1).is_some() && b.slot(1, 3).is_some() && b.slot(1, 1).is_none());
    }
}
