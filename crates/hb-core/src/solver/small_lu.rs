//! LU with partial pivoting of small dense matrices, column-major, in place: the factorisation
//! of the dense linear solves up to [`SMALL_LU_LIMIT`] unknowns and of the monodromy's
//! collocation steps.
//!
//! A right-looking elimination whose inner loop is an update of one contiguous column segment
//! (which the compiler vectorises), with no blocking, recursion or dispatch. For small
//! matrices faer's blocked, recursive LU spends most of its time on its own machinery: this
//! one is 2.5x faster at 8 unknowns, 1.5x at 16 and 1.2x at 32, even at 40, and slower
//! above, where faer's wider vector kernels win (`cargo bench --bench solver_choices`, item 8;
//! docs/performance.md "Small dense LU"). It also gives the sign of the determinant, which the
//! continuation's test functions read, for free.

/// The most unknowns the dense linear solver factors with [`lu_in_place`]; faer's LU above
/// (the crossover measured in `solver_choices` item 8).
pub const SMALL_LU_LIMIT: usize = 40;

/// Factors the column-major `n x n` matrix `a` (`a[col * n + row]`) in place into `P A = L U`
/// (unit lower `L` below the diagonal, `U` on and above it), with `pivots[k]` the row swapped
/// with row `k` at step `k`. Returns the sign of `det A` (`+1` or `-1`), or `None` when a pivot
/// is zero or not finite (the factors are then incomplete).
#[inline(always)]
pub fn lu_in_place(a: &mut [f64], pivots: &mut [usize], n: usize) -> Option<f64> {
    let mut sign = 1.0;
    for k in 0..n {
        let column = &a[k * n..(k + 1) * n];
        let mut best = k;
        let mut largest = column[k].abs();
        for (r, v) in column.iter().enumerate().skip(k + 1) {
            if v.abs() > largest {
                best = r;
                largest = v.abs();
            }
        }
        pivots[k] = best;
        if best != k {
            sign = -sign;
            for col in a.chunks_exact_mut(n) {
                col.swap(k, best);
            }
        }
        let (done, rest) = a.split_at_mut((k + 1) * n);
        let pivot_col = &mut done[k * n..];
        let pivot = pivot_col[k];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        if pivot < 0.0 {
            sign = -sign;
        }
        let inverse = 1.0 / pivot;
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
    Some(sign)
}

/// Solves `A X = B` in place for the column-major `n x cols` right-hand sides `b`
/// (`b[col * n + row]`), with `a` and `pivots` from [`lu_in_place`].
#[inline(always)]
pub fn lu_solve(a: &[f64], pivots: &[usize], n: usize, b: &mut [f64], cols: usize) {
    for x in b.chunks_exact_mut(n).take(cols) {
        for (k, &p) in pivots.iter().enumerate().take(n) {
            x.swap(k, p);
        }
        // L y = P b, column by column of L.
        for k in 0..n {
            let v = x[k];
            if v != 0.0 {
                let (_, tail) = x.split_at_mut(k + 1);
                for (t, &l) in tail.iter_mut().zip(&a[k * n + k + 1..(k + 1) * n]) {
                    *t -= l * v;
                }
            }
        }
        // U x = y, column by column of U from the last.
        for k in (0..n).rev() {
            let v = x[k] / a[k * n + k];
            x[k] = v;
            if v != 0.0 {
                for (t, &u) in x[..k].iter_mut().zip(&a[k * n..k * n + k]) {
                    *t -= u * v;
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
    fn a_singular_matrix_is_refused() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        assert_eq!(lu_in_place(&mut a, &mut [0, 0], 2), None);
    }
}
