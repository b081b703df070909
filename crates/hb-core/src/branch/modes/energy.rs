//! The mechanical energy of a periodic motion at `t = 0`: `T + U` with `T = v^T M v / 2` and
//! `U(q) = q^T K q / 2 + integral_0^1 f_nl(s q, 0) . q ds`, the potential of the linear and
//! the nonlinear elastic forces along the straight path from rest (velocity-dependent forces
//! evaluated at zero velocity, so that a velocity-only force contributes nothing). The integral
//! is an 8-point Gauss-Legendre rule, exact for polynomial forces up to degree 15 (a cubic
//! spring exactly) and accurate for smooth ones. For a conservative structure `T + U` is the
//! constant energy of the orbit. Hysteretic structures have no potential: `None`.

use crate::branch::modes::linear::matrix_values;
use crate::model::mechanical::Mechanical;
use crate::spectral::orbit::Orbit;

/// Nodes on `[0, 1]` and weights of the 8-point Gauss-Legendre rule.
const GAUSS: [(f64, f64); 8] = [
    (0.019_855_071_751_231_856, 0.050_614_268_145_188_13),
    (0.101_666_761_293_186_63, 0.111_190_517_226_687_24),
    (0.237_233_795_041_835_5, 0.156_853_322_938_943_64),
    (0.408_282_678_752_175, 0.181_341_891_689_181),
    (0.591_717_321_247_825, 0.181_341_891_689_181),
    (0.762_766_204_958_164_5, 0.156_853_322_938_943_64),
    (0.898_333_238_706_813_4, 0.111_190_517_226_687_24),
    (0.980_144_928_248_768_1, 0.050_614_268_145_188_13),
];

/// The energy of `orbit` (the dofs' harmonics) of `structure` at parameters `p` (see the
/// module); `None` for a hysteretic structure.
pub fn energy(structure: &dyn Mechanical, p: &[f64], orbit: &Orbit) -> Option<f64> {
    if structure.hysteretic() {
        return None;
    }
    let n = structure.info().dim();
    let pats = structure.matrix_patterns();
    let [mv, _, kv] = matrix_values(structure, p);
    let q: Vec<f64> = (0..n).map(|i| orbit.eval(i, 0.0, 0)).collect();
    let v: Vec<f64> = (0..n).map(|i| orbit.eval(i, 0.0, 1)).collect();
    let quad = |pos: &[(usize, usize)], vals: &[f64], x: &[f64]| -> f64 {
        pos.iter()
            .zip(vals)
            .map(|(&(r, c), &a)| x[r] * a * x[c])
            .sum::<f64>()
    };
    let kinetic = 0.5 * quad(&pats.mass, &mv, &v);
    let mut potential = 0.5 * quad(&pats.stiffness, &kv, &q);
    let zero = vec![0.0; n];
    let mut sq = vec![0.0; n];
    let mut f = vec![0.0; n];
    for (s, w) in GAUSS {
        sq.iter_mut().zip(&q).for_each(|(a, &b)| *a = s * b);
        structure.force(0.0, &sq, &zero, p, &mut f);
        potential += w * f.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>();
    }
    let e = kinetic + potential;
    e.is_finite().then_some(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gauss_rule_integrates_degree_fifteen_exactly() {
        for d in 0..=15 {
            let sum: f64 = GAUSS.iter().map(|(s, w)| w * s.powi(d)).sum();
            assert!((sum - 1.0 / (d as f64 + 1.0)).abs() < 1e-15, "degree {d}");
        }
    }
}
