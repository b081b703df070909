//! The null vector of a nearly singular factored matrix by inverse iteration: what branch
//! switching and two-parameter continuation start from at a bifurcation.

use crate::solver::linear::{LinearError, LinearSolver};

/// Why [`inverse_iteration`] found no null vector.
#[derive(Debug)]
pub enum NullVectorError {
    /// A solve with the factored matrix failed.
    Solve(LinearError),
    /// The iterate vanished or overflowed (the kept components carry no null direction).
    Vanished,
}

/// Three steps of inverse iteration with the factored `lu` of dimension `n`, from a
/// deterministic generic start, keeping only the components where `keep` is true (all when
/// `None`), each iterate normalised to unit length. A matrix that is nearly singular makes
/// the result its (restricted) null vector to working precision.
pub fn inverse_iteration(
    lu: &mut LinearSolver,
    n: usize,
    keep: Option<&[bool]>,
) -> Result<Vec<f64>, NullVectorError> {
    let kept = |i: usize| keep.is_none_or(|m| m[i]);
    let mut v: Vec<f64> = (0..n)
        .map(|i| {
            if kept(i) {
                1.0 + 0.1 * (i as f64).sin()
            } else {
                0.0
            }
        })
        .collect();
    for _ in 0..3 {
        lu.solve_in_place(&mut v).map_err(NullVectorError::Solve)?;
        for (i, vi) in v.iter_mut().enumerate() {
            if !kept(i) {
                *vi = 0.0;
            }
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(NullVectorError::Vanished);
        }
        v.iter_mut().for_each(|a| *a /= norm);
    }
    Ok(v)
}
