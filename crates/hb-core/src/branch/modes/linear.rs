//! The linear modes of a structure: the generalised eigenproblem `K phi = w^2 M phi`.
//!
//! `M = L L^T` (Cholesky), then the symmetric `A = L^-1 K L^-T` is diagonalised by faer's
//! self-adjoint eigensolver and `phi = L^-T u`, so that the shapes are mass-normalised
//! (`phi^T M phi = 1`). The modes are in ascending frequency; each shape's largest entry is
//! positive. Dense: it runs once per branch.

use faer::{Mat, Side};

use crate::error::{HbError, Stage};
use crate::model::first_order::cholesky_in_place;
use crate::model::mechanical::Mechanical;

/// One linear mode.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearMode {
    /// The angular frequency `w` (`w^2` the eigenvalue; 0 for a rigid-body mode).
    pub frequency: f64,
    /// The mass-normalised shape `phi`, one entry per dof.
    pub shape: Vec<f64>,
}

/// The values of `M`, `D` and `K` of `structure` at `p`, in the orders of its patterns.
pub(crate) fn matrix_values(structure: &dyn Mechanical, p: &[f64]) -> [Vec<f64>; 3] {
    let pats = structure.matrix_patterns();
    let mut v = [
        vec![0.0; pats.mass.len()],
        vec![0.0; pats.damping.len()],
        vec![0.0; pats.stiffness.len()],
    ];
    let [m, d, k] = &mut v;
    structure.matrix_values(p, m, d, k);
    v
}

/// The dense row-major `n x n` matrix of `positions` with `values` (repeats add).
pub(crate) fn dense(n: usize, positions: &[(usize, usize)], values: &[f64]) -> Vec<f64> {
    let mut a = vec![0.0; n * n];
    for (&(r, c), &v) in positions.iter().zip(values) {
        a[r * n + c] += v;
    }
    a
}

/// Solves `L y = b` in place for the lower factor `L` (row-major `n x n`).
fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let s: f64 = (0..i).map(|k| l[i * n + k] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// Solves `L^T y = b` in place.
fn backward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| l[k * n + i] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// The linear modes of `structure` at parameters `p`, ascending in frequency. Refuses a mass
/// matrix that is not positive definite and a stiffness matrix that is not symmetric (to
/// `1e-10` of its largest entry) or has a negative eigenvalue.
pub fn linear_modes(structure: &dyn Mechanical, p: &[f64]) -> Result<Vec<LinearMode>, HbError> {
    let n = structure.info().dim();
    let pats = structure.matrix_patterns();
    let [mv, _, kv] = matrix_values(structure, p);
    let mut l = dense(n, &pats.mass, &mv);
    let k = dense(n, &pats.stiffness, &kv);
    cholesky_in_place(&mut l, n).map_err(|e| {
        HbError::InvalidInput(format!(
            "the mass matrix is not positive definite (pivot {} of dof {}), so the structure \
             has no linear modes",
            e.value,
            structure.info().state_names()[e.pivot]
        ))
    })?;
    let largest = k.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for i in 0..n {
        for j in 0..i {
            if (k[i * n + j] - k[j * n + i]).abs() > 1e-10 * largest {
                return Err(HbError::InvalidInput(format!(
                    "the stiffness matrix is not symmetric (entries ({i}, {j}) and ({j}, {i})): \
                     nonlinear modes need a symmetric K"
                )));
            }
        }
    }
    // B = L^-1 K by columns, then A = L^-1 B^T (= L^-1 K L^-T as K is symmetric).
    let mut b = vec![0.0; n * n];
    let mut col = vec![0.0; n];
    for c in 0..n {
        col.iter_mut()
            .enumerate()
            .for_each(|(r, v)| *v = k[r * n + c]);
        forward(&l, n, &mut col);
        for r in 0..n {
            b[r * n + c] = col[r];
        }
    }
    let mut a = vec![0.0; n * n];
    for c in 0..n {
        // Column c of A = L^-1 (row c of B).
        col.copy_from_slice(&b[c * n..(c + 1) * n]);
        forward(&l, n, &mut col);
        for r in 0..n {
            a[r * n + c] = col[r];
        }
    }
    let sym = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[i * n + j] + a[j * n + i]));
    let eig = sym.self_adjoint_eigen(Side::Lower).map_err(|e| {
        HbError::numerical(
            Stage::new("the linear modes"),
            format!("the eigensolver failed: {e:?}"),
        )
    })?;
    let values = eig.S().column_vector();
    let vectors = eig.U();
    let mut modes = Vec::with_capacity(n);
    for j in 0..n {
        let lambda = values[j];
        if lambda < -1e-10 * largest.max(1.0) {
            return Err(HbError::InvalidInput(format!(
                "the stiffness matrix has a negative eigenvalue ({lambda}): the structure has an \
                 unstable equilibrium at rest, no linear modes to start from"
            )));
        }
        let mut shape: Vec<f64> = (0..n).map(|i| vectors[(i, j)]).collect();
        backward(&l, n, &mut shape);
        let big = shape
            .iter()
            .copied()
            .fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
        if big < 0.0 {
            shape.iter_mut().for_each(|v| *v = -*v);
        }
        modes.push(LinearMode {
            frequency: lambda.max(0.0).sqrt(),
            shape,
        });
    }
    Ok(modes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_models::CubicPair;

    #[test]
    fn two_masses_have_the_modes_of_the_closed_form() {
        // M = diag(1, 1), K = [[2, -1], [-1, 2]]: w = 1 with (1, 1)/sqrt 2, w = sqrt 3 with
        // (1, -1)/sqrt 2.
        let sys = CubicPair::new();
        let modes = linear_modes(&sys, &sys.info().defaults()).unwrap();
        let s = 0.5f64.sqrt();
        assert!((modes[0].frequency - 1.0).abs() < 1e-14);
        assert!((modes[1].frequency - 3.0f64.sqrt()).abs() < 1e-14);
        assert!((modes[0].shape[0] - s).abs() < 1e-14 && (modes[0].shape[1] - s).abs() < 1e-14);
        assert!((modes[1].shape[0].abs() - s).abs() < 1e-14);
        assert!((modes[1].shape[0] + modes[1].shape[1]).abs() < 1e-14);
        // A heavier second mass: K phi = w^2 M phi, phi^T M phi = 1, checked directly.
        let mut p = sys.info().defaults();
        p[1] = 3.0;
        for m in linear_modes(&sys, &p).unwrap() {
            let (a, b) = (m.shape[0], m.shape[1]);
            let w2 = m.frequency * m.frequency;
            assert!((2.0 * a - b - w2 * a).abs() < 1e-13);
            assert!((-a + 2.0 * b - w2 * 3.0 * b).abs() < 1e-13);
            assert!((a * a + 3.0 * b * b - 1.0).abs() < 1e-13);
        }
    }
}
