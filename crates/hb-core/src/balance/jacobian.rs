//! The exact harmonic-balance Jacobian `dR/dX = omega D - P J(t) E`, assembled block by block.
//!
//! Block `(i, j)` exists only where the system's pattern says `f_i` depends on `x_j` (plus the
//! diagonal blocks, which carry `omega D`). For an entry `g(tau) = df_i/dx_j` that varies over
//! the orbit, the block is `-P_i diag(g) E_j`, filled from the normalised DFT `C_m` of the samples
//! of `g` by product-to-sum rules (see docs/method.md): for rows `l` and columns `k`,
//!
//! | row \ column | mean | cos k | sin k |
//! | --- | --- | --- | --- |
//! | mean | `Re C_0` | `Re C_k` | `-Im C_k` |
//! | cos l | `2 Re C_l` | `Re(C_{l-k} + C_{l+k})` | `Im(C_{l-k} - C_{l+k})` |
//! | sin l | `-2 Im C_l` | `-Im(C_{l-k} + C_{l+k})` | `Re(C_{l-k} - C_{l+k})` |
//!
//! with the sign flipped. `C` is periodic in its index with period `N`, so the formulas give the
//! exact derivative of the discrete (collocation) residual, aliasing included. An entry that is
//! constant over the orbit gives `-g` on the diagonal of matching harmonics, with no transform.
//! `omega D` puts `+omega k` at (cos k, sin k) and `-omega k` at (sin k, cos k).

use num_complex::Complex64;

use crate::model::dynamics::JacobianEntry;
use crate::solver::pattern::SparsityPattern;
use crate::spectral::basis::{Coefficient, SpectralBasis};
use crate::spectral::collocation::{spectrum_at, Collocation};

/// A block of `dR/dX` coming from one entry of `df/dx`.
#[derive(Clone, Debug)]
enum Block {
    /// A varying entry: a full `n_i x n_j` block, slots row-major.
    Full {
        entry: usize,
        row: usize,
        col: usize,
        slots: Vec<usize>,
    },
    /// A constant entry: `(slot)` for each pair of matching coefficients.
    Constant { entry: usize, slots: Vec<usize> },
}

/// The precomputed structure of the harmonic-balance Jacobian: its sparsity pattern and where
/// each block writes. Built once per problem.
#[derive(Clone, Debug)]
pub struct JacobianLayout {
    pattern: SparsityPattern,
    blocks: Vec<Block>,
    /// `(slot, k)` for `+omega k` entries and `(slot, k)` for `-omega k` entries.
    derivative: Vec<(usize, f64)>,
    /// The kind of every local coefficient of every state.
    kinds: Vec<Vec<Coefficient>>,
}

impl JacobianLayout {
    /// The layout for a basis and the system's `df/dx` pattern.
    pub fn new(basis: &SpectralBasis, entries: &[JacobianEntry]) -> Self {
        let mut positions = Vec::new();
        let states = basis.states();
        // omega D on diagonal blocks.
        let mut d_pairs = Vec::new();
        for sb in states {
            for (m, &k) in sb.harmonics.iter().enumerate() {
                let a = sb.offset + sb.cos_index(m);
                positions.push((a, a + 1));
                positions.push((a + 1, a));
                d_pairs.push(((a, a + 1), k as f64));
                d_pairs.push(((a + 1, a), -(k as f64)));
            }
        }
        // Blocks of df/dx.
        let mut raw_blocks = Vec::new();
        for (e, entry) in entries.iter().enumerate() {
            let (si, sj) = (&states[entry.row], &states[entry.col]);
            if entry.varies {
                let mut pos = Vec::with_capacity(si.len() * sj.len());
                for a in 0..si.len() {
                    for b in 0..sj.len() {
                        pos.push((si.offset + a, sj.offset + b));
                    }
                }
                positions.extend_from_slice(&pos);
                raw_blocks.push((true, e, entry.row, entry.col, pos));
            } else {
                let mut pos = Vec::new();
                for a in 0..si.len() {
                    let kind = si.describe(a);
                    if let Some(b) = (0..sj.len()).find(|&b| sj.describe(b) == kind) {
                        pos.push((si.offset + a, sj.offset + b));
                    }
                }
                positions.extend_from_slice(&pos);
                raw_blocks.push((false, e, entry.row, entry.col, pos));
            }
        }
        let pattern = SparsityPattern::from_positions(basis.len(), positions);
        let slot = |p: &(usize, usize)| pattern.slot(p.0, p.1).unwrap_or(usize::MAX);
        let blocks = raw_blocks
            .into_iter()
            .map(|(varies, entry, row, col, pos)| {
                let slots = pos.iter().map(slot).collect();
                if varies {
                    Block::Full {
                        entry,
                        row,
                        col,
                        slots,
                    }
                } else {
                    Block::Constant { entry, slots }
                }
            })
            .collect();
        let derivative = d_pairs.iter().map(|(p, k)| (slot(p), *k)).collect();
        let kinds = states
            .iter()
            .map(|sb| (0..sb.len()).map(|a| sb.describe(a)).collect())
            .collect();
        Self {
            pattern,
            blocks,
            derivative,
            kinds,
        }
    }

    /// The length of the scratch [`JacobianLayout::assemble`] needs for `basis`: `4H + 1`.
    pub fn scratch_len(basis: &SpectralBasis) -> usize {
        4 * basis.harmonics() + 1
    }

    /// The sparsity pattern of `dR/dX`.
    pub fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    /// Fills `values` (pattern order) with `omega D - P J E`.
    ///
    /// `jac_samples[e * N + s]` is entry `e` of `df/dx` at sample `s`; `col` transforms them;
    /// `two_sided` is scratch of length `4H + 1` (see [`JacobianLayout::scratch_len`]).
    /// Does not allocate.
    pub fn assemble(
        &self,
        basis: &SpectralBasis,
        omega: f64,
        jac_samples: &[f64],
        col: &mut Collocation,
        two_sided: &mut [Complex64],
        values: &mut [f64],
    ) {
        let n = col.samples();
        values.iter_mut().for_each(|v| *v = 0.0);
        for &(slot, k) in &self.derivative {
            values[slot] += omega * k;
        }
        for block in &self.blocks {
            match block {
                Block::Constant { entry, slots, .. } => {
                    let g = jac_samples[entry * n];
                    for &s in slots {
                        values[s] -= g;
                    }
                }
                Block::Full {
                    entry,
                    row,
                    col: cj,
                    slots,
                } => {
                    let h2 = two_sided_spectrum(
                        col,
                        &jac_samples[entry * n..(entry + 1) * n],
                        basis.harmonics(),
                        two_sided,
                    );
                    let (ki, kj) = (&self.kinds[*row], &self.kinds[*cj]);
                    let nj = kj.len();
                    for (a, &ra) in ki.iter().enumerate() {
                        let out = &slots[a * nj..(a + 1) * nj];
                        for (&s, &cb) in out.iter().zip(kj) {
                            values[s] -= entry_from_two_sided(two_sided, h2, ra, cb);
                        }
                    }
                }
            }
        }
    }
}

/// Fills `two_sided` (length `4H + 1`) with the two-sided normalised spectrum `C_m`,
/// `m = -2H ..= 2H`, of `samples`, and returns `2H` (the offset of `m = 0`).
pub(crate) fn two_sided_spectrum(
    col: &mut Collocation,
    samples: &[f64],
    harmonics: usize,
    two_sided: &mut [Complex64],
) -> i64 {
    let n = col.samples();
    let c = col.spectrum(samples);
    let h2 = 2 * harmonics as i64;
    for (q, z) in two_sided.iter_mut().enumerate() {
        *z = spectrum_at(c, n, q as i64 - h2);
    }
    h2
}

/// [`galerkin_entry`] from the two-sided spectrum `cs[m + h2]`, `m = -h2 ..= h2`, `h2 = 2H`.
#[inline]
pub(crate) fn entry_from_two_sided(
    cs: &[Complex64],
    h2: i64,
    row: Coefficient,
    col: Coefficient,
) -> f64 {
    entry_with(|m| cs[(m + h2) as usize], row, col)
}

/// The entry of `P diag(g) E` at row coefficient `row` and column coefficient `col`, from the
/// normalised half spectrum `c` of `g` sampled at `n` points (table in the module docs).
#[inline]
pub fn galerkin_entry(c: &[Complex64], n: usize, row: Coefficient, col: Coefficient) -> f64 {
    entry_with(|m| spectrum_at(c, n, m), row, col)
}

/// The product-to-sum table of the module docs, with `at(m)` giving `C_m` for any `m`.
/// Always inlined: it runs once per Jacobian entry, and a call per entry (LLVM's choice in
/// one build) cost 6 % of a continuation point.
#[inline(always)]
fn entry_with(at: impl Fn(i64) -> Complex64, row: Coefficient, col: Coefficient) -> f64 {
    match (row, col) {
        (Coefficient::Mean, Coefficient::Mean) => at(0).re,
        (Coefficient::Cos(l), Coefficient::Mean) => 2.0 * at(l as i64).re,
        (Coefficient::Sin(l), Coefficient::Mean) => -2.0 * at(l as i64).im,
        (Coefficient::Mean, Coefficient::Cos(k)) => at(k as i64).re,
        (Coefficient::Mean, Coefficient::Sin(k)) => -at(k as i64).im,
        (Coefficient::Cos(l), Coefficient::Cos(k)) => {
            (at(l as i64 - k as i64) + at((l + k) as i64)).re
        }
        (Coefficient::Sin(l), Coefficient::Cos(k)) => {
            -(at(l as i64 - k as i64) + at((l + k) as i64)).im
        }
        (Coefficient::Cos(l), Coefficient::Sin(k)) => {
            (at(l as i64 - k as i64) - at((l + k) as i64)).im
        }
        (Coefficient::Sin(l), Coefficient::Sin(k)) => {
            (at(l as i64 - k as i64) - at((l + k) as i64)).re
        }
    }
}
