//! Small systems with known answers, shared by the tests of every crate (hb-core's unit tests,
//! the root integration tests, benches and examples) so that none writes them again.
//!
//! They are not builtins (hb-systems holds those, with reference data): each exists to make a
//! property checkable in closed form.
//!
//! | system | equations | what is known |
//! | --- | --- | --- |
//! | [`LinearOscillator`] | `x'' + 2 zeta x' + w0^2 x = F cos(Omega t)` | the response and the Floquet multipliers in closed form |
//! | [`Drift`] | `x' = 1 + cos(Omega t)` | no periodic solution (the mean of `f` never balances) |
//! | [`Ring`] | `x_i' = -x_i + x_{i+1}^2 (1 + cos t)`, `n` states in a ring | a sparse pattern with a constant and a varying entry per state |
//! | [`SaddleNode`] | `x' = lambda - x^2` | equilibria `x = +- sqrt(lambda)` and a fold at `lambda = 0` with multiplier `exp(-2 x T)` |
//! | [`DenseDefault`] | `a' = b`, `b' = -a b` (autonomous) | every default of the trait: dense pattern, no hints |
//! | [`CubicPair`] | two masses, `M q'' + D q' + K q + f_nl = F cos(Omega t) e_1` ([`Mechanical`]) | linear response in closed form at `k3 = c2 = 0`; the same model in first-order form |
//!
//! ```
//! use hb_core::test_models::LinearOscillator;
//! use hb_core::HbProblem;
//!
//! // zeta = 0.1, w0 = F = Omega = 1: x = sin(t) / (2 zeta).
//! let sol = HbProblem::new(&LinearOscillator, 3)?.solve(None)?;
//! let (c, s) = sol.orbit.harmonic(0, 1).unwrap();
//! assert!(c.abs() < 1e-12 && (s - 5.0).abs() < 1e-12);
//! # Ok::<(), hb_core::HbError>(())
//! ```

use std::sync::LazyLock;

use crate::model::dynamics::{Dynamics, JacobianEntry};
use crate::model::info::{FrequencyKind, Parameter, SystemInfo};
use crate::model::mechanical::{ForcePattern, MatrixPatterns, Mechanical};

/// `x'' + 2 zeta x' + w0^2 x = F cos(Omega t)` as `x' = v`, `v' = -2 zeta v - w0^2 x + F cos(Omega t)`.
///
/// Parameters `zeta` (0.1), `w0` (1), `F` (1), `Omega` (1), in that order; polynomial degree 1.
/// The periodic response is `a cos(Omega t) + b sin(Omega t)` with
/// `(w0^2 - Omega^2) a + 2 zeta Omega b = F` and `(w0^2 - Omega^2) b - 2 zeta Omega a = 0`;
/// for `zeta < w0` the Floquet multipliers over a period `T` are `exp((-zeta +- i wd) T)`,
/// `wd = sqrt(w0^2 - zeta^2)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct LinearOscillator;

/// Parameter indices of [`LinearOscillator`].
pub mod linear {
    /// Damping ratio `zeta`.
    pub const ZETA: usize = 0;
    /// Natural frequency `w0`.
    pub const W0: usize = 1;
    /// Forcing amplitude `F`.
    pub const F: usize = 2;
    /// Forcing frequency `Omega`.
    pub const OMEGA: usize = 3;
}

static LINEAR: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "linear",
        ["x", "v"],
        vec![
            Parameter::new("zeta", 0.1, "damping ratio"),
            Parameter::new("w0", 1.0, "natural frequency"),
            Parameter::new("F", 1.0, "forcing amplitude"),
            Parameter::new("Omega", 1.0, "forcing frequency"),
        ],
        FrequencyKind::Parameter(linear::OMEGA),
    )
    .with_polynomial_degree(Some(1))
});

impl Dynamics for LinearOscillator {
    fn info(&self) -> &SystemInfo {
        &LINEAR
    }

    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = -2.0 * p[0] * x[1] - p[1] * p[1] * x[0] + p[2] * (p[3] * t).cos();
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        vec![
            JacobianEntry::constant(0, 1),
            JacobianEntry::constant(1, 0),
            JacobianEntry::constant(1, 1),
        ]
    }

    fn jacobian(&self, _t: f64, _x: &[f64], p: &[f64], v: &mut [f64]) {
        v[0] = 1.0;
        v[1] = -p[1] * p[1];
        v[2] = -2.0 * p[0];
    }
}

/// `x' = 1 + cos(Omega t)`: the mean of `f` never balances, so no periodic solution exists.
/// Parameter `Omega` (1); dense default pattern.
#[derive(Clone, Copy, Debug, Default)]
pub struct Drift;

static DRIFT: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "drift",
        ["x"],
        vec![Parameter::new("Omega", 1.0, "forcing frequency")],
        FrequencyKind::Parameter(0),
    )
});

impl Dynamics for Drift {
    fn info(&self) -> &SystemInfo {
        &DRIFT
    }

    fn rhs(&self, t: f64, _x: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = 1.0 + (p[0] * t).cos();
    }

    fn jacobian(&self, _t: f64, _x: &[f64], _p: &[f64], v: &mut [f64]) {
        v[0] = 0.0;
    }
}

/// `x' = lambda - x^2`, forced at `Omega` only formally: its periodic solutions are the
/// equilibria `x = +- sqrt(lambda)`, with a fold at `lambda = 0` where the multiplier
/// `exp(-2 x T)` passes +1, stable above and unstable below. Parameters `lambda` (1), `Omega`
/// (1); no polynomial degree.
#[derive(Clone, Copy, Debug, Default)]
pub struct SaddleNode;

static SADDLE_NODE: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "saddle-node",
        ["x"],
        vec![
            Parameter::new("lambda", 1.0, "the unfolding parameter"),
            Parameter::new("Omega", 1.0, "frequency"),
        ],
        FrequencyKind::Parameter(1),
    )
});

impl Dynamics for SaddleNode {
    fn info(&self) -> &SystemInfo {
        &SADDLE_NODE
    }

    fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = p[0] - x[0] * x[0];
    }

    fn jacobian(&self, _t: f64, x: &[f64], _p: &[f64], values: &mut [f64]) {
        values[0] = -2.0 * x[0];
    }
}

/// `n` states in a ring, `x_i' = -x_i + x_{i+1}^2 (1 + cos t)`: per state a constant diagonal
/// entry and a varying off-diagonal one, in that order. Parameter `Omega` (1, which the
/// equations do not use: the forcing is `cos t`); no polynomial degree.
#[derive(Clone, Debug)]
pub struct Ring {
    n: usize,
    info: SystemInfo,
}

impl Ring {
    /// A ring of `n` states (`x0`, `x1`, ...).
    pub fn new(n: usize) -> Self {
        let info = SystemInfo::new(
            "ring",
            (0..n).map(|i| format!("x{i}")),
            vec![Parameter::new("Omega", 1.0, "forcing frequency")],
            FrequencyKind::Parameter(0),
        );
        Self { n, info }
    }
}

impl Dynamics for Ring {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

    fn rhs(&self, t: f64, x: &[f64], _p: &[f64], out: &mut [f64]) {
        for i in 0..self.n {
            let y = x[(i + 1) % self.n];
            out[i] = -x[i] + y * y * (1.0 + t.cos());
        }
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        (0..self.n)
            .flat_map(|i| {
                [
                    JacobianEntry::constant(i, i),
                    JacobianEntry::varying(i, (i + 1) % self.n),
                ]
            })
            .collect()
    }

    fn jacobian(&self, t: f64, x: &[f64], _p: &[f64], v: &mut [f64]) {
        for i in 0..self.n {
            v[2 * i] = -1.0;
            v[2 * i + 1] = 2.0 * x[(i + 1) % self.n] * (1.0 + t.cos());
        }
    }
}

/// `a' = b`, `b' = -a b`, autonomous, no parameters: a system that keeps every default of
/// [`Dynamics`] (dense pattern, all harmonics, no polynomial degree, no capabilities).
#[derive(Clone, Copy, Debug, Default)]
pub struct DenseDefault;

static DENSE: LazyLock<SystemInfo> =
    LazyLock::new(|| SystemInfo::new("dense", ["a", "b"], Vec::new(), FrequencyKind::Autonomous));

impl Dynamics for DenseDefault {
    fn info(&self) -> &SystemInfo {
        &DENSE
    }

    fn rhs(&self, _t: f64, x: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = -x[0] * x[1];
    }

    fn jacobian(&self, _t: f64, x: &[f64], _p: &[f64], v: &mut [f64]) {
        v.copy_from_slice(&[0.0, 1.0, -x[1], -x[0]]);
    }
}

/// Every system of this module at its defaults, for conformance tests.
pub fn all() -> Vec<Box<dyn Dynamics>> {
    vec![
        Box::new(LinearOscillator),
        Box::new(Drift),
        Box::new(Ring::new(3)),
        Box::new(SaddleNode),
        Box::new(DenseDefault),
    ]
}

/// Two masses in second-order form: `M = diag(1, m2)`, `K = [[2, -1], [-1, 2]]`,
/// `D = [[2 c, -c], [-c, c + c]]` (`c` on each spring), and
/// `f_nl,1 = k3 q1^3 + c2 (q1 - q2)'^2`,
/// `f_nl,2 = -c2 (q1 - q2)'^2` (a relative velocity-squared force, to exercise the
/// velocity Jacobian), forced by `F cos(Omega t)` on `q1`.
///
/// Parameters `c` (0.05), `m2` (1), `k3` (0.5), `c2` (0.1), `F` (0.2), `Omega` (1.1).
/// At `k3 = c2 = 0` the response is linear: `(K - Omega^2 M + i Omega D) Q = F e_1`.
#[derive(Clone, Debug)]
pub struct CubicPair {
    info: SystemInfo,
    patterns: MatrixPatterns,
}

impl Default for CubicPair {
    fn default() -> Self {
        Self::new()
    }
}

impl CubicPair {
    /// The model with its default parameters.
    pub fn new() -> Self {
        let info = SystemInfo::new(
            "cubic_pair",
            ["q1", "q2"],
            vec![
                Parameter::new("c", 0.05, "viscous damping of each spring"),
                Parameter::new("m2", 1.0, "second mass"),
                Parameter::new("k3", 0.5, "cubic stiffness on q1"),
                Parameter::new("c2", 0.1, "relative quadratic damping"),
                Parameter::new("F", 0.2, "forcing amplitude on q1"),
                Parameter::new("Omega", 1.1, "forcing frequency"),
            ],
            FrequencyKind::Parameter(5),
        )
        .with_polynomial_degree(Some(3));
        let full = vec![(0, 0), (0, 1), (1, 0), (1, 1)];
        Self {
            info,
            patterns: MatrixPatterns {
                mass: vec![(0, 0), (1, 1)],
                damping: full.clone(),
                stiffness: full,
            },
        }
    }
}

impl Mechanical for CubicPair {
    fn info(&self) -> &SystemInfo {
        &self.info
    }
    fn matrix_patterns(&self) -> &MatrixPatterns {
        &self.patterns
    }
    fn matrix_values(&self, p: &[f64], m: &mut [f64], d: &mut [f64], k: &mut [f64]) {
        m.copy_from_slice(&[1.0, p[1]]);
        d.copy_from_slice(&[2.0 * p[0], -p[0], -p[0], 2.0 * p[0]]);
        k.copy_from_slice(&[2.0, -1.0, -1.0, 2.0]);
    }
    fn excitation(&self, t: f64, p: &[f64], out: &mut [f64]) {
        out[0] = p[4] * (p[5] * t).cos();
        out[1] = 0.0;
    }
    fn excited_dofs(&self) -> Vec<usize> {
        vec![0]
    }
    fn force_pattern(&self) -> ForcePattern {
        ForcePattern {
            by_q: vec![JacobianEntry::varying(0, 0)],
            by_v: vec![
                JacobianEntry::varying(0, 0),
                JacobianEntry::varying(0, 1),
                JacobianEntry::varying(1, 0),
                JacobianEntry::varying(1, 1),
            ],
        }
    }
    fn force(&self, _t: f64, q: &[f64], v: &[f64], p: &[f64], out: &mut [f64]) {
        let dv = v[0] - v[1];
        out[0] = p[2] * q[0].powi(3) + p[3] * dv * dv;
        out[1] = -p[3] * dv * dv;
    }
    fn force_jacobian(
        &self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        p: &[f64],
        by_q: &mut [f64],
        by_v: &mut [f64],
    ) {
        let g = 2.0 * p[3] * (v[0] - v[1]);
        by_q[0] = 3.0 * p[2] * q[0] * q[0];
        by_v.copy_from_slice(&[g, -g, -g, g]);
    }
}
