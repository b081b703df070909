//! Linear solves by condensation: a Schur complement onto the unknowns that are not
//! eliminated.
//!
//! With the unknowns split into eliminated `e` and kept `k`,
//! `[[A, B], [C, D]] [x_e; x_k] = [b_e; b_k]` is solved as
//! `S x_k = b_k - C A^-1 b_e` with `S = D - C W`, `W = A^-1 B`, then `x_e = A^-1 b_e - W x_k`.
//! `A` is factored by sparse LU; `S` (dense, `n_k x n_k`) by dense LU. The point is reuse:
//! `A`, `W` and `C W` are recomputed only when the values of `A`, of a column of `B` or of `C`
//! change, so a sequence of factorisations in which only `D` changes (Newton at a fixed
//! frequency on a structure whose nonlinear forces touch only the kept unknowns) costs one
//! small dense LU each. Knows nothing of harmonics. All buffers are made in
//! [`CondensedSolver::new`]; [`CondensedSolver::factor`] and
//! [`CondensedSolver::solve_in_place`] do not allocate.

use crate::solver::linear::{LinearError, LinearSolver, LinearSolverKind};
use crate::solver::pattern::SparsityPattern;

/// Whether Newton's linear solves condense the unknowns a system marks as eliminable
/// ([`crate::solver::newton::NewtonSystem::eliminable`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Condense {
    /// Condense when the system has at least 400 unknowns, at most one in ten is kept and
    /// at most 300 are (see [`Condense::applies`]). Measured in benches/mechanical.rs
    /// (docs/performance.md) on beams of 440 to 22,000 unknowns with 11 kept: a Newton
    /// iteration 3 to 4 times faster from 440 unknowns, a branch as fast at 440 and 2,200 and
    /// 10 times faster at 22,000. The cap bounds `W = A^-1 B` (`8 n_e n_k` bytes) and the
    /// dense LU of the complement.
    #[default]
    Auto,
    /// Condense whenever the system marks any unknown eliminable and keeps at least one.
    Always,
    /// Never: one LU of the whole Jacobian.
    Never,
}

impl Condense {
    /// Whether to condense a system of `n` unknowns of which `eliminable` may be eliminated.
    pub fn applies(self, n: usize, eliminable: usize) -> bool {
        let possible = eliminable > 0 && eliminable < n;
        match self {
            Condense::Auto => {
                let kept = n - eliminable;
                possible && n >= 400 && 10 * kept <= n && kept <= 300
            }
            Condense::Always => possible,
            Condense::Never => false,
        }
    }
}

/// Where each slot of the full pattern goes.
#[derive(Clone, Copy, Debug)]
enum Part {
    /// Slot of `A`.
    A(usize),
    /// Entry of `B`: (index into `b_values`).
    B(usize),
    /// Entry of `C`: (index into `c_values`).
    C(usize),
    /// Dense position in `D` (column-major, `n_k x n_k`).
    D(usize),
}

/// A Schur-complement solver for one fixed pattern and one split of its unknowns.
pub struct CondensedSolver {
    parts: Vec<Part>,
    /// Global index of each eliminated / kept unknown.
    eliminated: Vec<usize>,
    kept: Vec<usize>,
    a_solver: LinearSolver,
    a_values: Vec<f64>,
    a_fresh: Vec<f64>,
    /// `B` by kept column: entries `(eliminated row, index into b_values)`.
    b_cols: Vec<Vec<(usize, usize)>>,
    b_values: Vec<f64>,
    b_fresh: Vec<f64>,
    /// `C` entries `(kept row, eliminated col)`, values in `c_values`.
    c_pos: Vec<(usize, usize)>,
    c_values: Vec<f64>,
    c_fresh: Vec<f64>,
    /// `W = A^-1 B`, column-major `n_e x n_k`.
    w: Vec<f64>,
    /// `C W`, column-major `n_k x n_k`.
    cw: Vec<f64>,
    d: Vec<f64>,
    s_solver: LinearSolver,
    s_values: Vec<f64>,
    cached: bool,
    factored: bool,
    ye: Vec<f64>,
    yk: Vec<f64>,
}

impl CondensedSolver {
    /// Sets up the split of `pattern` with the unknowns `eliminate` (any order, no duplicates,
    /// all `< n`) eliminated and the others kept: the sparse analysis of `A`, the dense `S`.
    pub fn new(pattern: &SparsityPattern, eliminate: &[usize]) -> Result<Self, LinearError> {
        let n = pattern.dim();
        // Local index of every unknown in its part: (is eliminated, local).
        let mut local = vec![(false, usize::MAX); n];
        let mut eliminated = eliminate.to_vec();
        eliminated.sort_unstable();
        eliminated.dedup();
        if eliminated.iter().any(|&i| i >= n) {
            return Err(LinearError::Analysis(format!(
                "an eliminated unknown lies outside the {n} unknowns"
            )));
        }
        for (l, &i) in eliminated.iter().enumerate() {
            local[i] = (true, l);
        }
        let mut kept = Vec::with_capacity(n - eliminated.len());
        for (i, slot) in local.iter_mut().enumerate() {
            if !slot.0 {
                *slot = (false, kept.len());
                kept.push(i);
            }
        }
        let (ne, nk) = (eliminated.len(), kept.len());
        let mut a_pos = Vec::new();
        let mut b_cols = vec![Vec::new(); nk];
        let mut c_pos = Vec::new();
        let mut raw = Vec::with_capacity(pattern.nnz());
        let mut nb = 0;
        for (r, c) in pattern.positions() {
            let ((re, rl), (ce, cl)) = (local[r], local[c]);
            raw.push(match (re, ce) {
                (true, true) => {
                    a_pos.push((rl, cl));
                    Part::A(a_pos.len() - 1)
                }
                (true, false) => {
                    b_cols[cl].push((rl, nb));
                    nb += 1;
                    Part::B(nb - 1)
                }
                (false, true) => {
                    c_pos.push((rl, cl));
                    Part::C(c_pos.len() - 1)
                }
                (false, false) => Part::D(cl * nk + rl),
            });
        }
        // A's pattern sorts its positions: map each A entry to its slot there.
        let a_pattern = SparsityPattern::from_positions(ne, a_pos.clone());
        let parts = raw
            .into_iter()
            .map(|p| match p {
                Part::A(i) => {
                    let (r, c) = a_pos[i];
                    Part::A(a_pattern.slot(r, c).unwrap_or(usize::MAX))
                }
                other => other,
            })
            .collect();
        let s_pattern = SparsityPattern::dense(nk);
        Ok(Self {
            parts,
            a_solver: LinearSolver::new(&a_pattern, LinearSolverKind::Sparse)?,
            a_values: vec![0.0; a_pattern.nnz()],
            a_fresh: vec![0.0; a_pattern.nnz()],
            b_values: vec![0.0; nb],
            b_fresh: vec![0.0; nb],
            b_cols,
            c_values: vec![0.0; c_pos.len()],
            c_fresh: vec![0.0; c_pos.len()],
            c_pos,
            w: vec![0.0; ne * nk],
            cw: vec![0.0; nk * nk],
            d: vec![0.0; nk * nk],
            s_solver: LinearSolver::new(&s_pattern, LinearSolverKind::Dense)?,
            s_values: vec![0.0; nk * nk],
            cached: false,
            factored: false,
            ye: vec![0.0; ne],
            yk: vec![0.0; nk],
            eliminated,
            kept,
        })
    }

    /// The number of eliminated unknowns.
    pub fn eliminated(&self) -> usize {
        self.eliminated.len()
    }

    /// The number of kept unknowns (the size of the Schur complement).
    pub fn kept(&self) -> usize {
        self.kept.len()
    }

    /// Factors the matrix whose values, in the full pattern's order, are `values`: refactors
    /// `A` and recomputes `W` and `C W` only where their values changed since the last call.
    pub fn factor(&mut self, values: &[f64]) -> Result<(), LinearError> {
        self.factored = false;
        self.d.iter_mut().for_each(|v| *v = 0.0);
        for (part, &v) in self.parts.iter().zip(values) {
            match *part {
                Part::A(s) => self.a_fresh[s] = v,
                Part::B(i) => self.b_fresh[i] = v,
                Part::C(i) => self.c_fresh[i] = v,
                Part::D(i) => self.d[i] += v,
            }
        }
        let a_changed = !self.cached || self.a_fresh != self.a_values;
        if a_changed {
            self.a_values.copy_from_slice(&self.a_fresh);
            self.cached = false;
            self.a_solver.factor(&self.a_values)?;
        }
        let ne = self.eliminated.len();
        let mut w_changed = false;
        for (k, col) in self.b_cols.iter().enumerate() {
            let changed = a_changed
                || col
                    .iter()
                    .any(|&(_, i)| self.b_fresh[i] != self.b_values[i]);
            if !changed {
                continue;
            }
            w_changed = true;
            let w = &mut self.w[k * ne..(k + 1) * ne];
            w.iter_mut().for_each(|v| *v = 0.0);
            for &(r, i) in col {
                self.b_values[i] = self.b_fresh[i];
                w[r] += self.b_values[i];
            }
            if !col.is_empty() {
                self.a_solver.solve_in_place(w)?;
            }
        }
        let c_changed = !self.cached || self.c_fresh != self.c_values;
        if c_changed || w_changed {
            self.c_values.copy_from_slice(&self.c_fresh);
            let nk = self.kept.len();
            self.cw.iter_mut().for_each(|v| *v = 0.0);
            for (&(r, c), &v) in self.c_pos.iter().zip(&self.c_values) {
                for k in 0..nk {
                    self.cw[k * nk + r] += v * self.w[k * ne + c];
                }
            }
        }
        self.cached = true;
        for ((s, &d), &cw) in self.s_values.iter_mut().zip(&self.d).zip(&self.cw) {
            *s = d - cw;
        }
        self.s_solver.factor(&self.s_values)?;
        self.factored = true;
        Ok(())
    }

    /// Solves `A x = rhs` with the last factorisation, overwriting `rhs` with `x`.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearError> {
        if !self.factored {
            return Err(LinearError::Singular);
        }
        for (y, &i) in self.ye.iter_mut().zip(&self.eliminated) {
            *y = rhs[i];
        }
        for (y, &i) in self.yk.iter_mut().zip(&self.kept) {
            *y = rhs[i];
        }
        self.a_solver.solve_in_place(&mut self.ye)?;
        for (&(r, c), &v) in self.c_pos.iter().zip(&self.c_values) {
            self.yk[r] -= v * self.ye[c];
        }
        self.s_solver.solve_in_place(&mut self.yk)?;
        let ne = self.eliminated.len();
        for (k, &xk) in self.yk.iter().enumerate() {
            if xk != 0.0 {
                for (y, &w) in self.ye.iter_mut().zip(&self.w[k * ne..(k + 1) * ne]) {
                    *y -= w * xk;
                }
            }
        }
        for (&y, &i) in self.ye.iter().zip(&self.eliminated) {
            rhs[i] = y;
        }
        for (&y, &i) in self.yk.iter().zip(&self.kept) {
            rhs[i] = y;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_condenses_large_systems_that_keep_few_unknowns() {
        assert!(Condense::Auto.applies(440, 429));
        assert!(!Condense::Auto.applies(300, 290)); // small
        assert!(!Condense::Auto.applies(1000, 800)); // keeps a fifth
        assert!(!Condense::Auto.applies(100_000, 99_000)); // keeps 1,000
        assert!(Condense::Always.applies(10, 1) && !Condense::Always.applies(10, 10));
        assert!(!Condense::Never.applies(22_000, 21_989));
    }

    /// A 5 x 5 system with a known solution, eliminating unknowns 0, 2 and 3.
    #[test]
    fn the_schur_solve_is_the_full_solve() {
        let dense = [
            [4.0, 1.0, 0.0, 0.5, 0.0],
            [1.0, 5.0, 1.0, 0.0, 2.0],
            [0.0, 1.0, 6.0, 1.0, 0.0],
            [0.5, 0.0, 1.0, 7.0, 1.0],
            [0.0, 2.0, 0.0, 1.0, 3.0],
        ];
        let positions: Vec<(usize, usize)> = (0..5)
            .flat_map(|r| (0..5).map(move |c| (r, c)))
            .filter(|&(r, c)| dense[r][c] != 0.0)
            .collect();
        let pattern = SparsityPattern::from_positions(5, positions);
        let x = [1.0, -2.0, 0.5, 3.0, -1.0];
        let mut solver = CondensedSolver::new(&pattern, &[3, 0, 2]).unwrap();
        assert_eq!((solver.eliminated(), solver.kept()), (3, 2));
        for scale in [1.0, 2.0, 2.0] {
            // Changing D only (the kept diagonal), then nothing: reuse must stay exact.
            let entry = |r: usize, c: usize| {
                dense[r][c]
                    * if r == c && (r == 1 || r == 4) {
                        scale
                    } else {
                        1.0
                    }
            };
            let values: Vec<f64> = pattern.positions().map(|(r, c)| entry(r, c)).collect();
            let mut b: Vec<f64> = (0..5)
                .map(|r| (0..5).map(|c| entry(r, c) * x[c]).sum())
                .collect();
            solver.factor(&values).unwrap();
            solver.solve_in_place(&mut b).unwrap();
            for (bi, xi) in b.iter().zip(x) {
                assert!((bi - xi).abs() < 1e-13, "{bi} vs {xi}");
            }
        }
    }
}
