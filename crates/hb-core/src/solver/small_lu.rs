//! LU with partial pivoting of small dense matrices, column-major, in place: the factorisation
//! of the dense linear solves up to [`SMALL_LU_LIMIT`] unknowns and of the monodromy's
//! collocation steps.
//!
//! A right-looking elimination whose inner loop is an update of one contiguous column segment
//! (which the compiler vectorises), with no blocking or recursion. Row swaps touch only the
//! columns not yet eliminated (LINPACK's order: [`lu_solve`] applies each swap just before the
//! column of `L` it belongs to), and columns appended to the matrix are eliminated with it
//! ([`eliminate`]: a right-hand side appended is then forward-substituted for free, and only
//! [`upper_solve`] remains). One body serves every size: generic over a [`Dim`], it is
//! instantiated with the size as a constant ([`Fixed`]) for the monodromy's stage systems, so
//! that their loops unroll and lose their bounds checks.
//!
//! [`lu_in_place`] and [`lu_solve`] run under `pulp`'s runtime dispatch: on a CPU with AVX2 and
//! FMA (x86-64-v3) the same code is compiled 4-wide, otherwise it runs the baseline (SSE2)
//! build (no fused multiply-adds either way: the same operations, the same results). For small
//! matrices faer's blocked, recursive LU spends most of its time on its own machinery: this one
//! is 3.5x faster at 8 unknowns, 2.2x at 16, 1.3x at 40, even at 64 and slower above, where
//! faer's blocking wins (`cargo bench --bench solver_choices -- small_lu`, item 8;
//! docs/performance.md "Small dense LU and the monodromy's steps"). It also gives the sign of
//! the determinant, which the continuation's test functions read, for free.

/// The most unknowns the dense linear solver factors with [`lu_in_place`]; faer's LU above
/// (the crossover measured in `solver_choices` item 8).
pub const SMALL_LU_LIMIT: usize = 40;

/// A size known at compile time ([`Fixed`]) or only at run time (`usize`): code generic over it
/// is instantiated per constant size, whose loops then unroll.
pub trait Dim: Copy {
    /// Whether the elimination's loops run over whole columns, masked, rather than over the
    /// segments that shrink from step to step (and skip a column whose multiplier is zero):
    /// for the constant sizes, small and dense, whose whole columns are then a fixed number
    /// of vector operations.
    const WHOLE: bool;

    /// A column of the size ([`Dim::column`]).
    type Column: AsMut<[f64]>;

    /// The size.
    fn get(self) -> usize;

    /// A column of zeros of the size, on the stack, when [`Dim::WHOLE`] (empty otherwise).
    fn column(self) -> Self::Column;
}

/// A size known at compile time.
#[derive(Clone, Copy, Debug)]
pub struct Fixed<const N: usize>;

impl<const N: usize> Dim for Fixed<N> {
    const WHOLE: bool = true;
    type Column = [f64; N];

    #[inline(always)]
    fn get(self) -> usize {
        N
    }

    #[inline(always)]
    fn column(self) -> [f64; N] {
        [0.0; N]
    }
}

impl Dim for usize {
    const WHOLE: bool = false;
    type Column = [f64; 0];

    #[inline(always)]
    fn get(self) -> usize {
        self
    }

    #[inline(always)]
    fn column(self) -> [f64; 0] {
        []
    }
}

/// Factors the column-major `n x n` matrix `a` (`a[col * n + row]`) in place into `P A = L U`
/// (unit lower `L` below the diagonal, `U` on and above it), with `pivots[k]` the row swapped
/// with row `k` at step `k`. Returns the sign of `det A` (`+1` or `-1`), or `None` when a pivot
/// is zero or not finite (the factors are then incomplete).
pub fn lu_in_place(a: &mut [f64], pivots: &mut [usize], n: usize) -> Option<f64> {
    pulp::Arch::new().dispatch(Factor { a, pivots, n })
}

/// [`lu_in_place`]'s arguments, for `pulp`'s dispatch (a closure would be compiled outside the
/// function that enables the instruction set).
struct Factor<'a> {
    a: &'a mut [f64],
    pivots: &'a mut [usize],
    n: usize,
}

impl pulp::WithSimd for Factor<'_> {
    type Output = Option<f64>;

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) -> Option<f64> {
        eliminate(self.a, self.pivots, self.n, self.n)
    }
}

/// [`lu_in_place`] of the leading `n x n` block of the column-major `n x cols` matrix `a`
/// (`n = rows`), the same eliminations applied to its trailing `cols - n` columns, which then
/// hold `L^-1 P B` for the `B` they held (forward substitution done: [`upper_solve`] finishes
/// the solve). The sizes may be constants ([`Fixed`]).
#[inline(always)]
pub fn eliminate<D: Dim>(
    a: &mut [f64],
    pivots: &mut [usize],
    rows: D,
    cols: impl Dim,
) -> Option<f64> {
    let n = rows.get();
    let a = &mut a[..n * cols.get()];
    let pivots = &mut pivots[..n];
    // The multipliers of a step over the whole column, zero down to the pivot's row.
    let mut whole = rows.column();
    let whole = whole.as_mut();
    let mut sign = 1.0;
    for k in 0..n {
        let (done, rest) = a.split_at_mut((k + 1) * n);
        let pivot_col = &mut done[k * n..];
        let mut best = k;
        let mut largest = pivot_col[k].abs();
        for (r, v) in pivot_col.iter().enumerate().skip(k + 1) {
            if v.abs() > largest {
                best = r;
                largest = v.abs();
            }
        }
        pivots[k] = best;
        if best != k {
            sign = -sign;
            pivot_col.swap(k, best);
            for col in rest.chunks_exact_mut(n) {
                col.swap(k, best);
            }
        }
        let pivot = pivot_col[k];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        if pivot < 0.0 {
            sign = -sign;
        }
        let inverse = 1.0 / pivot;
        if D::WHOLE {
            // Whole-column stores only (a store that a wider load overlaps stalls it).
            for (r, (w, l)) in whole.iter_mut().zip(pivot_col.iter_mut()).enumerate() {
                let scaled = *l * inverse;
                *w = if r > k { scaled } else { 0.0 };
                *l = if r > k { scaled } else { *l };
            }
            for col in rest.chunks_exact_mut(n) {
                let u = col[k];
                for (x, &l) in col.iter_mut().zip(&*whole) {
                    *x -= l * u;
                }
            }
        } else {
            pivot_col[k + 1..].iter_mut().for_each(|l| *l *= inverse);
            let multipliers = &pivot_col[k + 1..];
            for col in rest.chunks_exact_mut(n) {
                let u = col[k];
                if u != 0.0 {
                    for (x, &l) in col[k + 1..].iter_mut().zip(multipliers) {
                        *x -= l * u;
                    }
                }
            }
        }
    }
    Some(sign)
}

/// Solves `A X = B` in place for the column-major `n x cols` right-hand sides `b`
/// (`b[col * n + row]`), with `a` and `pivots` from [`lu_in_place`].
pub fn lu_solve(a: &[f64], pivots: &[usize], n: usize, b: &mut [f64], cols: usize) {
    pulp::Arch::new().dispatch(Solve {
        a,
        pivots,
        n,
        b,
        cols,
    })
}

/// [`lu_solve`]'s arguments, for `pulp`'s dispatch.
struct Solve<'a> {
    a: &'a [f64],
    pivots: &'a [usize],
    n: usize,
    b: &'a mut [f64],
    cols: usize,
}

impl pulp::WithSimd for Solve<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) {
        let Self {
            a,
            pivots,
            n,
            b,
            cols,
        } = self;
        let a = &a[..n * n];
        for x in b.chunks_exact_mut(n).take(cols) {
            // L y = P b, column by column of L, each after its swap.
            for (k, &p) in pivots.iter().enumerate().take(n) {
                x.swap(k, p);
                let v = x[k];
                if v != 0.0 {
                    for (t, &l) in x[k + 1..].iter_mut().zip(&a[k * n + k + 1..(k + 1) * n]) {
                        *t -= l * v;
                    }
                }
            }
            upper_solve(a, n, x, 1);
        }
    }
}

/// Solves `U X = Y` in place for the column-major `n x cols` right-hand sides `x` (holding
/// `Y`), with `U` on and above the diagonal of the column-major `a` from [`eliminate`] (its
/// leading `n x n` block), column by column of `U` from the last.
#[inline(always)]
pub fn upper_solve<D: Dim>(a: &[f64], rows: D, x: &mut [f64], cols: impl Dim) {
    let n = rows.get();
    let a = &a[..n * n];
    let x = &mut x[..n * cols.get()];
    // The diagonal's reciprocals, computed side by side off the substitution's chain.
    let mut reciprocals = rows.column();
    let reciprocals = reciprocals.as_mut();
    if D::WHOLE {
        for (k, r) in reciprocals.iter_mut().enumerate() {
            *r = 1.0 / a[k * n + k];
        }
    }
    for y in x.chunks_exact_mut(n) {
        if D::WHOLE {
            // On a stack copy `work` (kept in registers at the constant sizes), each solved
            // entry into `solved`, and whole columns of `U` subtracted: the rows from `k` on
            // take garbage that is never read again (and no narrow store meets a wider load).
            let (mut solved, mut work) = (rows.column(), rows.column());
            let (solved, work) = (solved.as_mut(), work.as_mut());
            work.copy_from_slice(y);
            for k in (0..n).rev() {
                let v = work[k] * reciprocals[k];
                solved[k] = v;
                for (t, &u) in work.iter_mut().zip(&a[k * n..(k + 1) * n]) {
                    *t -= u * v;
                }
            }
            y.copy_from_slice(solved);
        } else {
            for k in (0..n).rev() {
                let v = y[k] / a[k * n + k];
                y[k] = v;
                if v != 0.0 {
                    for (t, &u) in y[..k].iter_mut().zip(&a[k * n..k * n + k]) {
                        *t -= u * v;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Uniform numbers in `[-0.5, 0.5)` from a fixed linear congruential sequence started at
    /// `seed`: test matrices independent of any crate's randomness.
    pub(crate) fn sequence(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// The column-major product `A x` of an `n x n` matrix.
    fn times(a: &[f64], x: &[f64], n: usize) -> Vec<f64> {
        (0..n)
            .map(|r| (0..n).map(|c| a[c * n + r] * x[c]).sum())
            .collect()
    }

    #[test]
    fn solves_a_system_that_needs_pivoting_and_signs_its_determinant() {
        // Column-major [[0, 2, 1], [1, 1, 0], [2, 0, 3]] (rows): det = 0*3 - 2*3 + 1*(-2) = -8.
        let rows = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 2.0, 0.0, 3.0];
        let a: Vec<f64> = (0..9).map(|i| rows[(i % 3) * 3 + i / 3]).collect();
        let x = [1.0, -2.0, 0.5];
        let mut b = times(&a, &x, 3);
        let mut f = a.clone();
        let mut piv = vec![0; 3];
        assert_eq!(lu_in_place(&mut f, &mut piv, 3), Some(-1.0));
        lu_solve(&f, &piv, 3, &mut b, 1);
        for (u, v) in b.iter().zip(x) {
            assert!((u - v).abs() < 1e-15, "{u} vs {v}");
        }
    }

    #[test]
    fn matches_faer_on_random_systems_with_several_right_hand_sides() {
        let mut next = sequence(0x2545_f491_4f6c_dd1d);
        for n in [1, 2, 5, 17, 40] {
            let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
            let cols = 3;
            let x: Vec<f64> = (0..n * cols).map(|_| next()).collect();
            let mut b: Vec<f64> = x.chunks(n).flat_map(|xc| times(&a, xc, n)).collect();
            let mut f = a.clone();
            let mut piv = vec![0; n];
            let sign = lu_in_place(&mut f, &mut piv, n).unwrap();
            lu_solve(&f, &piv, n, &mut b, cols);
            let err = b
                .iter()
                .zip(&x)
                .map(|(u, v)| (u - v).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-10, "n = {n}: {err}");
            let det = faer::Mat::<f64>::from_fn(n, n, |r, c| a[c * n + r]).determinant();
            assert_eq!(sign, det.signum(), "n = {n}");
        }
    }

    #[test]
    fn constant_sizes_with_appended_right_hand_sides_solve_and_sign_alike() {
        // The monodromy's form: `[A | B]` eliminated in one pass, then `U X = L^-1 P B`; the
        // same matrix at a run-time size through `lu_in_place` and `lu_solve`.
        let mut next = sequence(0x9e37_79b9_7f4a_7c15);
        let n = 8;
        let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
        let x: Vec<f64> = (0..2 * n).map(|_| next()).collect();
        let b: Vec<f64> = x.chunks(n).flat_map(|xc| times(&a, xc, n)).collect();
        let mut augmented = [a.clone(), b.clone()].concat();
        let mut piv = vec![0; n];
        let sign = eliminate(&mut augmented, &mut piv, Fixed::<8>, Fixed::<10>).unwrap();
        let (u, rhs) = augmented.split_at_mut(n * n);
        upper_solve(u, Fixed::<8>, rhs, Fixed::<2>);
        let (mut f, mut runtime) = (a.clone(), b.clone());
        assert_eq!(lu_in_place(&mut f, &mut piv, n), Some(sign));
        lu_solve(&f, &piv, n, &mut runtime, 2);
        for ((fixed, run), exact) in rhs.iter().zip(&runtime).zip(&x) {
            assert!((fixed - exact).abs() < 1e-12, "{fixed} vs {exact}");
            assert!((run - exact).abs() < 1e-12, "{run} vs {exact}");
        }
        let det = faer::Mat::<f64>::from_fn(n, n, |r, c| a[c * n + r]).determinant();
        assert_eq!(sign, det.signum());
        let mut singular = [1.0, 2.0, 2.0, 4.0, 1.0, 1.0];
        assert_eq!(
            eliminate(&mut singular, &mut [0, 0], Fixed::<2>, Fixed::<3>),
            None
        );
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        assert_eq!(lu_in_place(&mut a, &mut [0, 0], 2), None);
    }
}
