//! Hopf points: where a branch of limit cycles shrinks onto an equilibrium.
//!
//! Near a Hopf point the cycle's amplitude `A` behaves like `sqrt(|lambda - lambda_H|)`, so
//! in the continuation's `(lambda, X)` space the branch is a parabola whose vertex is the
//! equilibrium at `lambda_H` (past it the same cycles come back, shifted by half a period).
//! The continuation sees a turning point at vanishing amplitude. The vertex itself is
//! singular for the harmonic-balance equations (the phase condition degenerates at `A = 0`),
//! so the Hopf point is located on the equilibrium instead: Newton's method on
//!
//! ```text
//! f(x, lambda) = 0,    Re mu(x, lambda) = 0,
//! ```
//!
//! with `mu` the eigenvalue of `df/dx` whose imaginary part is nearest the cycles' angular
//! frequency (the pair that crosses the imaginary axis), by finite differences in `(x,
//! lambda)`. It converges quadratically from the small cycle's mean and parameter.

use num_complex::Complex64;

use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::time::shooting::{dense_jacobian, dense_solve};

/// The stage of the Hopf point's Newton iteration.
const HOPF: &str = "the Hopf point";

/// A Hopf point of an autonomous system in one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct HopfPoint {
    /// The parameter value `lambda_H`.
    pub parameter: f64,
    /// The equilibrium there.
    pub equilibrium: Vec<f64>,
    /// The crossing eigenvalue `i omega_H` (its real part is zero to the tolerance): the
    /// angular frequency of the cycles born there.
    pub eigenvalue: Complex64,
}

/// The largest system [`locate_hopf`] takes: its Newton iteration builds dense
/// `(n + 1) x (n + 1)` Jacobians by finite differences, each column an eigenproblem.
pub const MAX_HOPF_STATES: usize = 200;

/// Locates the Hopf point of the autonomous `system` in parameter `index`, from the state
/// `x0` and parameters `p0` near it (e.g. the mean and parameters of a small cycle) and the
/// cycles' angular frequency `omega0`.
///
/// Errors: [`HbError::InvalidInput`] for wrong lengths or more than [`MAX_HOPF_STATES`]
/// states; [`HbError::NoConvergence`] when Newton does not converge in 30 steps;
/// [`HbError::Numerical`] when no eigenvalue pair is complex or a value is not finite;
/// [`HbError::SingularJacobian`] when the finite-difference Jacobian is singular.
pub fn locate_hopf(
    system: &dyn Dynamics,
    p0: &[f64],
    index: usize,
    x0: &[f64],
    omega0: f64,
) -> Result<HopfPoint, HbError> {
    let n = system.info().dim();
    if x0.len() != n || index >= p0.len() || n > MAX_HOPF_STATES {
        return Err(HbError::InvalidInput(format!(
            "locate_hopf: {} states for a system of {n} (at most {MAX_HOPF_STATES}), parameter \
             index {index} of {}",
            x0.len(),
            p0.len()
        )));
    }
    let pattern = system.jacobian_pattern();
    let mut p = p0.to_vec();
    let mut target = omega0.abs();
    // F(z) for z = (x, lambda), and the crossing eigenvalue.
    let mut residual = |z: &[f64], target: f64| -> Result<(Vec<f64>, Complex64), HbError> {
        p[index] = z[n];
        let mut f = vec![0.0; n];
        system.rhs(0.0, &z[..n], &p, &mut f);
        let jac = dense_jacobian(system, &pattern, 0.0, &z[..n], &p);
        let a = faer::Mat::<f64>::from_fn(n, n, |i, j| jac[i * n + j]);
        let eig = a.eigenvalues().map_err(|e| {
            HbError::numerical(Stage::new(HOPF), format!("the eigenvalues failed: {e:?}"))
        })?;
        let mu = eig
            .into_iter()
            .filter(|m| m.im > 0.0)
            .min_by(|a, b| (a.im - target).abs().total_cmp(&(b.im - target).abs()))
            .ok_or_else(|| {
                HbError::numerical(
                    Stage::new(HOPF),
                    format!(
                        "the equilibrium at {} = {} has no complex eigenvalue pair",
                        index,
                        crate::error::number(z[n])
                    ),
                )
            })?;
        f.push(mu.re);
        if f.iter().any(|v| !v.is_finite()) {
            return Err(HbError::numerical(Stage::new(HOPF), "a non-finite value"));
        }
        Ok((f, mu))
    };
    let mut z: Vec<f64> = x0.iter().copied().chain([p0[index]]).collect();
    let m = n + 1;
    for iteration in 0..30 {
        let (f, mu) = residual(&z, target)?;
        target = mu.im;
        let norm = f.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut jac = vec![0.0; m * m];
        for j in 0..m {
            let h = 1e-7 * (1.0 + z[j].abs());
            let mut zp = z.clone();
            zp[j] += h;
            let mut zm = z.clone();
            zm[j] -= h;
            let (fp, _) = residual(&zp, target)?;
            let (fm, _) = residual(&zm, target)?;
            for i in 0..m {
                jac[i * m + j] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        let minus_f: Vec<f64> = f.iter().map(|v| -v).collect();
        let dz = dense_solve(m, &jac, &minus_f, iteration)?;
        z.iter_mut().zip(&dz).for_each(|(a, d)| *a += d);
        let step = dz.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let scale = 1.0 + z.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if norm <= 1e-12 * scale || step <= 1e-13 * scale {
            let (_, mu) = residual(&z, target)?;
            return Ok(HopfPoint {
                parameter: z[n],
                equilibrium: z[..n].to_vec(),
                eigenvalue: mu,
            });
        }
    }
    Err(HbError::no_convergence(
        Stage::newton(HOPF, 30),
        "the Hopf point's Newton iteration did not converge in 30 steps",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::JacobianEntry;
    use crate::model::info::{FrequencyKind, Parameter, SystemInfo};
    use std::sync::LazyLock;

    /// The Brusselator, whose Hopf point is at b = 1 + a^2 with the equilibrium (a, b / a)
    /// and eigenvalues +-i a there.
    struct Brusselator;

    static INFO: LazyLock<SystemInfo> = LazyLock::new(|| {
        SystemInfo::new(
            "brusselator",
            ["x", "y"],
            vec![Parameter::new("a", 1.5, ""), Parameter::new("b", 3.0, "")],
            FrequencyKind::Autonomous,
        )
    });

    impl Dynamics for Brusselator {
        fn info(&self) -> &SystemInfo {
            &INFO
        }
        fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
            out[0] = p[0] - (p[1] + 1.0) * x[0] + x[0] * x[0] * x[1];
            out[1] = p[1] * x[0] - x[0] * x[0] * x[1];
        }
        fn jacobian(&self, _t: f64, x: &[f64], p: &[f64], v: &mut [f64]) {
            v[0] = -(p[1] + 1.0) + 2.0 * x[0] * x[1];
            v[1] = x[0] * x[0];
            v[2] = p[1] - 2.0 * x[0] * x[1];
            v[3] = -x[0] * x[0];
        }
        fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
            JacobianEntry::dense(2)
        }
    }

    #[test]
    fn the_brusselator_hopf_point_is_exact() {
        let a = 1.5;
        let h = locate_hopf(&Brusselator, &[a, 3.5], 1, &[1.4, 2.2], 1.3).unwrap();
        let b_h = 1.0 + a * a;
        assert!(
            (h.parameter - b_h).abs() < 1e-12,
            "{} vs {b_h}",
            h.parameter
        );
        assert!((h.equilibrium[0] - a).abs() < 1e-12);
        assert!((h.equilibrium[1] - b_h / a).abs() < 1e-12);
        assert!(h.eigenvalue.re.abs() < 1e-12 && (h.eigenvalue.im - a).abs() < 1e-12);
    }
}
