//! The block structure of `dR/dX` from the system's Jacobian pattern and the basis, and the
//! estimated fill of its sparse LU (see the [module docs](super)).

use std::collections::BTreeMap;

use crate::error::HbError;
use crate::model::dynamics::Dynamics;
use crate::spectral::basis::{SpectralBasis, StateBasis};

/// Above this much work (pairs of blocks visited), the block fill estimate gives up and takes
/// the factors as dense.
const FILL_WORK_CAP: f64 = 2.0e7;

/// The sizes a problem's memory follows, gathered without building anything big.
pub(super) struct Sizes {
    /// Coefficients per state.
    pub(super) lens: Vec<usize>,
    /// The blocks of `dR/dX` from the pattern: `(row, col) -> varies`.
    pub(super) blocks: BTreeMap<(usize, usize), bool>,
    /// The structural non-zeros of `dR/dX`.
    pub(super) nnz: f64,
}

/// The coefficients kept by both states (the diagonal of a constant block): the mean if both
/// keep it and a `(cos k, sin k)` pair per harmonic both keep (the lists are ascending).
fn common(a: &StateBasis, b: &StateBasis) -> usize {
    let (mut i, mut j, mut both) = (0, 0, 0);
    while let (Some(&p), Some(&q)) = (a.harmonics.get(i), b.harmonics.get(j)) {
        match p.cmp(&q) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                both += 1;
                i += 1;
                j += 1;
            }
        }
    }
    usize::from(a.has_mean && b.has_mean) + 2 * both
}

/// The sizes of `dR/dX` of `system` on `basis`: coefficients per state, the blocks of the
/// Jacobian pattern and the structural non-zeros.
///
/// Errors: [`HbError::InvalidInput`] when the basis does not have one state per state of the
/// system or the Jacobian pattern leaves the states.
pub(super) fn sizes(system: &dyn Dynamics, basis: &SpectralBasis) -> Result<Sizes, HbError> {
    let pattern: Vec<(usize, usize, bool)> = system
        .jacobian_pattern()
        .iter()
        .map(|e| (e.row, e.col, e.varies))
        .collect();
    sizes_of(system.info().dim(), system.info().name(), &pattern, basis)
}

/// [`sizes`] of a structure balanced in second-order form, on `basis` (one state per dof):
/// the blocks of `M`, `D` and `K` couple each harmonic with itself only (constant blocks), the
/// nonlinear forces' couple every kept harmonic (varying blocks). Its first-order view's
/// pattern (the dense `M^-1 K` of a finite-element model) would overstate the second-order
/// Jacobian by orders of magnitude.
pub(super) fn second_order_sizes(
    structure: &dyn crate::model::mechanical::Mechanical,
    basis: &SpectralBasis,
) -> Result<Sizes, HbError> {
    let m = structure.matrix_patterns();
    let f = structure.force_pattern();
    let pattern: Vec<(usize, usize, bool)> = m
        .mass
        .iter()
        .chain(&m.damping)
        .chain(&m.stiffness)
        .map(|&(r, c)| (r, c, false))
        .chain(f.by_q.iter().chain(&f.by_v).map(|e| (e.row, e.col, true)))
        .collect();
    let mut s = sizes_of(
        structure.info().dim(),
        structure.info().name(),
        &pattern,
        basis,
    )?;
    // `k omega D` couples cos k with sin k: a second pair of entries per harmonic where `D`
    // has an entry outside a varying block.
    let states = basis.states();
    let mut damped: Vec<(usize, usize)> = m.damping.clone();
    damped.sort_unstable();
    damped.dedup();
    for (i, j) in damped {
        if s.blocks.get(&(i, j)) == Some(&false) {
            s.nnz += common(&states[i], &states[j]) as f64;
        }
    }
    Ok(s)
}

/// The sizes of the HB Jacobian on `basis` of `n` states coupled as `pattern` says
/// (`(row, col, varies)`).
fn sizes_of(
    n: usize,
    name: &str,
    pattern: &[(usize, usize, bool)],
    basis: &SpectralBasis,
) -> Result<Sizes, HbError> {
    let states = basis.states();
    if states.len() != n {
        return Err(HbError::InvalidInput(format!(
            "{} harmonic selections for the {n} states of `{name}`",
            states.len(),
        )));
    }
    let mut blocks: BTreeMap<(usize, usize), bool> = BTreeMap::new();
    for &(row, col, varies) in pattern {
        if row >= n || col >= n {
            return Err(HbError::InvalidInput(format!(
                "Jacobian pattern entry ({row}, {col}) is outside the {n} states"
            )));
        }
        *blocks.entry((row, col)).or_insert(false) |= varies;
    }
    let lens: Vec<usize> = states.iter().map(StateBasis::len).collect();
    let mut nnz = 0.0;
    for (&(i, j), &varies) in &blocks {
        nnz += if varies {
            lens[i] as f64 * lens[j] as f64
        } else {
            common(&states[i], &states[j]) as f64
        };
    }
    // omega D: a (cos k, sin k) pair of entries per kept harmonic, unless a full diagonal
    // block already holds them.
    for (i, s) in states.iter().enumerate() {
        if blocks.get(&(i, i)) != Some(&true) {
            nnz += 2.0 * s.harmonics.len() as f64;
        }
    }
    Ok(Sizes { lens, blocks, nnz })
}

/// The size of a block of the factors: full, or diagonal (a 2 x 2 block per harmonic).
fn block_size(li: usize, lj: usize, full: bool) -> f64 {
    if full {
        li as f64 * lj as f64
    } else {
        2.0 * li.max(lj) as f64
    }
}

/// The estimated entries of `L + U` of the sparse LU of the `M x M` HB Jacobian (see the
/// module docs), or `M^2` when the estimate would take too long (a nearly dense structure).
pub(super) fn sparse_fill(s: &Sizes) -> f64 {
    let n = s.lens.len();
    let m: f64 = s.lens.iter().map(|&l| l as f64).sum();
    let dense = m * m;
    // Rows of blocks, with the diagonal block always present (omega D or a constant).
    let mut rows: Vec<BTreeMap<usize, bool>> = vec![BTreeMap::new(); n];
    for (&(i, j), &varies) in &s.blocks {
        *rows[i].entry(j).or_insert(false) |= varies;
    }
    for (i, r) in rows.iter_mut().enumerate() {
        r.entry(i).or_insert(false);
    }
    // The block structure of A^T A.
    let mut adj: Vec<BTreeMap<usize, bool>> = vec![BTreeMap::new(); n];
    let mut self_full = vec![false; n];
    let mut work = 0.0;
    for r in &rows {
        work += (r.len() * r.len()) as f64;
        if work > FILL_WORK_CAP {
            return dense;
        }
        for (&j, &fj) in r {
            for (&k, &fk) in r {
                if j == k {
                    self_full[j] |= fj;
                } else {
                    *adj[j].entry(k).or_insert(false) |= fj || fk;
                }
            }
        }
    }
    // Symbolic elimination, minimum degree first (natural order for many states).
    let mut done = vec![false; n];
    let mut fill = 0.0;
    for step in 0..n {
        let k = if n <= 4000 {
            match (0..n)
                .filter(|&i| !done[i])
                .min_by_key(|&i| (adj[i].len(), i))
            {
                Some(k) => k,
                None => break,
            }
        } else {
            step
        };
        done[k] = true;
        let nbrs: Vec<(usize, bool)> = std::mem::take(&mut adj[k]).into_iter().collect();
        fill += block_size(s.lens[k], s.lens[k], self_full[k]);
        for &(j, f) in &nbrs {
            fill += 2.0 * block_size(s.lens[k], s.lens[j], f);
        }
        work += (nbrs.len() * nbrs.len()) as f64;
        if work > FILL_WORK_CAP {
            return dense;
        }
        for &(i, fi) in &nbrs {
            adj[i].remove(&k);
            self_full[i] |= fi || self_full[k];
            for &(j, fj) in &nbrs {
                if i != j {
                    *adj[i].entry(j).or_insert(false) |= fi || fj || self_full[k];
                }
            }
        }
    }
    fill.min(dense)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::balance::mechanical::MechanicalBalance;
    use crate::model::test_models::CubicPair;
    use crate::spectral::selection::HarmonicSelection;

    #[test]
    fn second_order_sizes_bound_the_mechanical_balance_pattern() {
        let structure = CubicPair::default();
        for h in [1, 3, 7] {
            let basis = SpectralBasis::new(
                h,
                &[HarmonicSelection::All, HarmonicSelection::All],
                Some(3),
                None,
            )
            .unwrap();
            let s = second_order_sizes(&structure, &basis).unwrap();
            let balance = MechanicalBalance::new(&structure, basis.clone()).unwrap();
            let nnz = balance.pattern().nnz() as f64;
            assert_eq!(s.lens.iter().sum::<usize>(), balance.len());
            // An upper bound, and not a loose one.
            assert!(
                s.nnz >= nnz && s.nnz <= 2.0 * nnz,
                "H = {h}: {} vs {nnz}",
                s.nnz
            );
        }
    }
}
