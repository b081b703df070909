//! The augmented harmonic-balance system of a nonlinear mode, as a [`NewtonSystem`].
//!
//! Unknowns `z = (Q, omega, xi, a)`: the harmonics of the dofs, the frequency, the artificial
//! damping of the extended periodic motion ([`FreeStructure`]) and the amplitude. Equations:
//!
//! - `R(Q, omega, xi) = 0`, the second-order balance of the free structure
//!   ([`MechanicalBalance`]);
//! - the phase condition `q_j'(0) = 0` for the chosen dof `j`: `sum_k k s_k = 0`;
//! - the amplitude condition `q_j(0) = a`: `c_0 + sum_k c_k = a` (with the phase condition,
//!   `t = 0` is a turning point of `q_j`);
//! - the closing equation: `a` fixed, or the arclength condition of continuation
//!   ([`Closure`]).
//!
//! Every Jacobian entry is exact: `dR/dQ` is the balance's, `dR/domega` its
//! [`MechanicalBalance::frequency_derivative`], and `dR/dxi = -omega E_D M Q` per harmonic
//! (the damping term of `-xi M`: `-k omega (M S_k)` in the cosine rows, `+k omega (M C_k)`
//! in the sine rows). Residual and Jacobian do not allocate.

use crate::balance::mechanical::MechanicalBalance;
use crate::branch::modes::free::FreeStructure;
use crate::branch::modes::linear::matrix_values;
use crate::error::{HbError, Stage};
use crate::model::mechanical::Mechanical;
use crate::problem::extended::Closure;
use crate::solver::newton::NewtonSystem;
use crate::solver::pattern::SparsityPattern;
use crate::spectral::basis::{Coefficient, SpectralBasis};

/// The stage named by the numerical failures of the mode system.
const MODE: &str = "the nonlinear mode system";

/// One product of `dR/dxi`: `factor * k * omega * M[e] * Q[col]` adds to row `row`.
#[derive(Clone, Copy, Debug)]
struct XiTerm {
    row: usize,
    col: usize,
    /// `-k` (cosine row) or `+k` (sine row).
    k: f64,
    mass: f64,
}

/// The augmented system of a nonlinear mode (see the module).
pub struct ModeSystem<'a> {
    balance: MechanicalBalance<'a>,
    p: Vec<f64>,
    xi_index: usize,
    m: usize,
    pattern: SparsityPattern,
    inner_slots: Vec<usize>,
    inner_values: Vec<f64>,
    dw: Vec<f64>,
    dxi: Vec<f64>,
    xi_terms: Vec<XiTerm>,
    phase: Vec<(usize, f64)>,
    amplitude: Vec<usize>,
    /// Slots of column `omega`, `xi`, `a` for rows `0..m`.
    cols: [Vec<usize>; 2],
    /// Slots of the three last rows over every column.
    rows: [Vec<usize>; 3],
    /// The closing equation.
    pub closure: Closure,
}

impl<'a> ModeSystem<'a> {
    /// The system of `free` on `basis` at the structure's parameters `p`, the amplitude
    /// measured on dof `dof` (which must keep harmonic 1).
    pub fn new(
        free: &'a FreeStructure<'a>,
        basis: SpectralBasis,
        p: &[f64],
        dof: usize,
    ) -> Result<Self, HbError> {
        let sb = basis.states().get(dof).cloned().ok_or_else(|| {
            HbError::InvalidInput(format!(
                "the structure has no dof with index {dof} (it has {})",
                basis.states().len()
            ))
        })?;
        if sb.index(Coefficient::Cos(1)).is_none() {
            return Err(HbError::InvalidInput(format!(
                "dof `{}` does not keep harmonic 1: a nonlinear mode is measured on its \
                 fundamental",
                free.info().state_names()[dof]
            )));
        }
        let phase = sb
            .harmonics
            .iter()
            .filter_map(|&k| {
                sb.index(Coefficient::Sin(k))
                    .map(|a| (sb.offset + a, k as f64))
            })
            .collect();
        let mut amplitude: Vec<usize> = sb
            .harmonics
            .iter()
            .filter_map(|&k| sb.index(Coefficient::Cos(k)).map(|a| sb.offset + a))
            .collect();
        if let Some(a) = sb.index(Coefficient::Mean) {
            amplitude.push(sb.offset + a);
        }
        // dR/dxi from the mass entries.
        let structure = free.structure();
        let pats = structure.matrix_patterns();
        let [mv, _, _] = matrix_values(structure, p);
        let states = basis.states();
        let mut xi_terms = Vec::new();
        for (&(i, j), &mass) in pats.mass.iter().zip(&mv) {
            let (si, sj) = (&states[i], &states[j]);
            for &k in &si.harmonics {
                let idx =
                    |s: &crate::spectral::basis::StateBasis, c| s.index(c).map(|a| s.offset + a);
                let (ci, sn_i) = (idx(si, Coefficient::Cos(k)), idx(si, Coefficient::Sin(k)));
                let (cj, sn_j) = (idx(sj, Coefficient::Cos(k)), idx(sj, Coefficient::Sin(k)));
                if let (Some(row), Some(col)) = (ci, sn_j) {
                    xi_terms.push(XiTerm {
                        row,
                        col,
                        k: -(k as f64),
                        mass,
                    });
                }
                if let (Some(row), Some(col)) = (sn_i, cj) {
                    xi_terms.push(XiTerm {
                        row,
                        col,
                        k: k as f64,
                        mass,
                    });
                }
            }
        }
        let balance = MechanicalBalance::new(free, basis)?;
        let m = balance.len();
        let pattern = balance.pattern().bordered(3);
        let slot = |r: usize, c: usize| pattern.slot(r, c).unwrap_or(usize::MAX);
        let inner_slots = balance
            .pattern()
            .positions()
            .map(|(r, c)| slot(r, c))
            .collect();
        let cols = [
            (0..m).map(|r| slot(r, m)).collect(),
            (0..m).map(|r| slot(r, m + 1)).collect(),
        ];
        let rows = [
            (0..m + 3).map(|c| slot(m, c)).collect(),
            (0..m + 3).map(|c| slot(m + 1, c)).collect(),
            (0..m + 3).map(|c| slot(m + 2, c)).collect(),
        ];
        Ok(Self {
            inner_values: vec![0.0; balance.pattern().nnz()],
            balance,
            p: free.parameters(p, 0.0),
            xi_index: free.xi_index(),
            m,
            pattern,
            inner_slots,
            dw: vec![0.0; m],
            dxi: vec![0.0; m],
            xi_terms,
            phase,
            amplitude,
            cols,
            rows,
            closure: Closure::Fixed(0.0),
        })
    }

    /// The number of harmonic coefficients `M` (`z` has `M + 3` entries).
    pub fn coefficients(&self) -> usize {
        self.m
    }

    /// The free structure's parameters at `z` (the structure's, then `xi`).
    pub fn parameters_at(&self, z: &[f64]) -> Vec<f64> {
        let mut p = self.p.clone();
        p[self.xi_index] = z[self.m + 1];
        p
    }

    /// Takes `xi` from `z`; returns `omega`, checked positive and finite.
    fn set(&mut self, z: &[f64]) -> Result<f64, HbError> {
        let (omega, xi) = (z[self.m], z[self.m + 1]);
        if !xi.is_finite() {
            return Err(HbError::numerical(Stage::new(MODE), "xi became non-finite"));
        }
        self.p[self.xi_index] = xi;
        if omega > 0.0 && omega.is_finite() {
            Ok(omega)
        } else {
            Err(HbError::numerical(
                Stage::new(MODE),
                format!("the frequency left the positive axis ({omega})"),
            ))
        }
    }
}

impl NewtonSystem for ModeSystem<'_> {
    fn len(&self) -> usize {
        self.m + 3
    }

    fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    fn residual(&mut self, z: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        let omega = self.set(z)?;
        let m = self.m;
        let x = &z[..m];
        self.balance.residual(x, omega, &self.p, &mut r[..m])?;
        r[m] = self.phase.iter().map(|&(c, k)| k * x[c]).sum();
        r[m + 1] = self.amplitude.iter().map(|&c| x[c]).sum::<f64>() - z[m + 2];
        r[m + 2] = match &self.closure {
            Closure::Arclength { tangent, predicted } => tangent
                .iter()
                .zip(z.iter().zip(predicted))
                .map(|(t, (a, b))| t * (a - b))
                .sum(),
            Closure::Fixed(v) => z[m + 2] - v,
        };
        Ok(())
    }

    fn jacobian(&mut self, z: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        let omega = self.set(z)?;
        let m = self.m;
        let x = &z[..m];
        self.balance
            .jacobian(x, omega, &self.p, &mut self.inner_values)?;
        values.iter_mut().for_each(|v| *v = 0.0);
        for (&s, &v) in self.inner_slots.iter().zip(&self.inner_values) {
            values[s] = v;
        }
        self.balance
            .frequency_derivative(x, omega, &self.p, &mut self.dw)?;
        self.dxi.iter_mut().for_each(|v| *v = 0.0);
        for t in &self.xi_terms {
            self.dxi[t.row] += t.k * omega * t.mass * x[t.col];
        }
        for r in 0..m {
            values[self.cols[0][r]] = self.dw[r];
            values[self.cols[1][r]] = self.dxi[r];
        }
        for &(c, k) in &self.phase {
            values[self.rows[0][c]] = k;
        }
        for &c in &self.amplitude {
            values[self.rows[1][c]] = 1.0;
        }
        values[self.rows[1][m + 2]] = -1.0;
        match &self.closure {
            Closure::Arclength { tangent, .. } => {
                for (&s, &t) in self.rows[2].iter().zip(tangent) {
                    values[s] = t;
                }
            }
            Closure::Fixed(_) => values[self.rows[2][m + 2]] = 1.0,
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_models::CubicPair;
    use crate::spectral::selection::HarmonicSelection;

    #[test]
    fn the_jacobian_is_the_derivative_of_the_residual() {
        let sys = CubicPair::new();
        let free = FreeStructure::new(&sys);
        let basis = SpectralBasis::new(3, &vec![HarmonicSelection::All; 2], Some(3), None).unwrap();
        let mut s = ModeSystem::new(&free, basis, &sys.info().defaults(), 0).unwrap();
        let n = s.len();
        let mut z: Vec<f64> = (0..n).map(|i| 0.3 * ((i as f64) * 1.3).cos()).collect();
        z[n - 3] = 1.2;
        z[n - 2] = 0.07;
        s.closure = Closure::Arclength {
            tangent: (0..n).map(|i| (i as f64 * 0.7).sin()).collect(),
            predicted: vec![0.1; n],
        };
        let mut values = vec![0.0; s.pattern().nnz()];
        s.jacobian(&z, &mut values).unwrap();
        let dense = s.pattern().to_dense(&values);
        let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
        let mut worst: f64 = 0.0;
        for c in 0..n {
            let h = 1e-6;
            let mut zp = z.clone();
            zp[c] += h;
            s.residual(&zp, &mut rp).unwrap();
            zp[c] -= 2.0 * h;
            s.residual(&zp, &mut rm).unwrap();
            for r in 0..n {
                worst = worst.max(((rp[r] - rm[r]) / (2.0 * h) - dense[r * n + c]).abs());
            }
        }
        assert!(worst < 1e-7, "worst Jacobian error {worst}");
    }
}
