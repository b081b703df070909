//! The dissipative Chaplygin sleigh driven by a rotor torque (Fedonyuk, Tallapragada and Wang,
//! "Limit cycle analysis and control of the dissipative Chaplygin sleigh"), eqs. (6)-(9):
//!
//! ```text
//! u' = b w^2 - (c / m) u
//! w' = (-m b u w - c_rot w + A sin(Omega t)) / alpha,   alpha = I + I_r + m b^2
//! ```
//!
//! with the kinematics (4), (5), (8) as auxiliary quantities:
//! `theta' = w`, `x' = u cos(theta) - b w sin(theta)`, `y' = u sin(theta) + b w cos(theta)`.
//!
//! `c_rot` is a rotational damping that the paper's equation (7) does not have but its
//! printed harmonic balance (13) does (with `c_rot = b^2 c`); it defaults to 0, which is what
//! the paper's numbers satisfy. The half-period shift `t -> t + T/2` maps `(u, w)` to `(u, -w)`,
//! so `u` carries the even harmonics and `w` the odd ones.

use std::f64::consts::PI;

use hb_core::spectral::basis::next_fast_size;
use hb_core::spectral::collocation::Collocation;
use std::cell::RefCell;
use std::sync::LazyLock;

use hb_core::{
    Coefficient, Dynamics, FrequencyKind, HarmonicSelection, JacobianEntry, Orbit, Outputs,
    Parameter, SimulationExtras, SystemInfo,
};

/// Parameter indices, in the order of the sleigh's [`SystemInfo::parameters`].
pub mod param {
    /// Mass `m`.
    pub const M: usize = 0;
    /// Distance `b` from the knife edge to the centre of mass.
    pub const B: usize = 1;
    /// Viscous damping `c` at the wheel.
    pub const C: usize = 2;
    /// Moment of inertia `I` of the sleigh.
    pub const I: usize = 3;
    /// Moment of inertia `I_r` of the rotor.
    pub const I_R: usize = 4;
    /// Torque amplitude `A`.
    pub const A: usize = 5;
    /// Forcing frequency `Omega`.
    pub const OMEGA: usize = 6;
    /// Rotational damping `c_rot`.
    pub const C_ROT: usize = 7;
}

/// The paper's numbers, for tests and docs.
pub mod paper {
    /// Section 4: one-harmonic balance at `A = 2`, `Omega = 1`:
    /// `(u_c, A_u, B_u, A_w, B_w)` = (mean u, sin_u2, cos_u2, sin_w1, cos_w1).
    pub const HB_A2: [f64; 5] = [0.6341, 0.1103, 0.1071, 0.2069, -0.7689];
    /// Section 4: the paper's error (14) of that prediction against its simulation.
    pub const ERROR_A2: f64 = 8.6e-3;
    /// Section 5.2: `v_net = 0.2` gives these `(u_c, A_u, B_u, A_w, B_w, A)`.
    pub const TARGET_V02: [f64; 6] = [0.2106, 0.0466, 0.0208, -0.0400, 0.4571, -1.1403];
    /// Section 5.2: the simulated `v_net` at `A = -1.1403` in the paper.
    pub const SIMULATED_V_NET: f64 = 0.20049;
}

/// The dissipative Chaplygin sleigh with a rotor (states `u`, `w`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Sleigh;

impl Sleigh {
    /// `alpha = I + I_r + m b^2`.
    pub fn alpha(p: &[f64]) -> f64 {
        p[param::I] + p[param::I_R] + p[param::M] * p[param::B] * p[param::B]
    }

    /// The net velocity (eq. 10) of a periodic orbit: the distance the centre travels over one
    /// period divided by the period, from the heading `theta = integral of w` (mean heading 0,
    /// which does not change the distance) and the kinematics (4)-(5), integrated spectrally
    /// (trapezoidal rule, exponentially accurate for periodic integrands).
    ///
    /// The grid starts at `8 (H + 1)` samples (at least 64) and doubles until the rule on it
    /// and on its even samples (half the grid, for free) agree to `1e-14` relative, up to
    /// `64 (H + 1)` samples; `u`, `w` and `theta` are synthesised by inverse FFTs whose plans
    /// and buffers are kept per thread for the last grid size, so repeated calls (a branch, a
    /// target search) neither plan nor allocate.
    pub fn v_net(orbit: &Orbit, p: &[f64]) -> f64 {
        let harmonics = orbit.basis().harmonics();
        let cap = next_fast_size((64 * (harmonics + 1)).max(512));
        let mut m = 2 * next_fast_size((4 * (harmonics + 1)).max(32));
        loop {
            let (full, half) = KINEMATICS.with(|cell| {
                let mut grids = cell.borrow_mut();
                let at = match grids.iter().position(|g| g.col.samples() == m) {
                    Some(at) => at,
                    None => {
                        // A few sizes serve one basis; older ones (another H) make room.
                        if grids.len() == KINEMATICS_KEPT {
                            grids.remove(0);
                        }
                        grids.push(Kinematics::new(m));
                        grids.len() - 1
                    }
                };
                grids[at].displacement(orbit, p)
            });
            let (dx, dy) = (full[0] - half[0], full[1] - half[1]);
            let size = full[0].hypot(full[1]);
            if dx.hypot(dy) <= 1e-14 * size.max(1e-300) || m >= cap || !size.is_finite() {
                return size;
            }
            m *= 2;
        }
    }
}

/// [`Sleigh::v_net`]'s grid: FFT plans and the samples of `u`, `w`, `theta` for one size.
struct Kinematics {
    col: Collocation,
    u: Vec<f64>,
    w: Vec<f64>,
    theta: Vec<f64>,
    theta_coeffs: Vec<f64>,
}

impl Kinematics {
    fn new(m: usize) -> Self {
        Self {
            col: Collocation::new(m),
            u: vec![0.0; m],
            w: vec![0.0; m],
            theta: vec![0.0; m],
            theta_coeffs: Vec::new(),
        }
    }

    /// The mean velocity of the centre `(x, y)` over a period by the trapezoidal rule on this
    /// grid and on its even samples.
    fn displacement(&mut self, orbit: &Orbit, p: &[f64]) -> ([f64; 2], [f64; 2]) {
        let b = p[param::B];
        let omega = orbit.omega();
        let basis = orbit.basis();
        let x = orbit.coefficients();
        let (su, sw) = (basis.state(0), basis.state(1));
        let w_mean = orbit.mean(1);
        let m = self.col.samples();
        self.col
            .to_time(su, &x[su.offset..su.offset + su.len()], &mut self.u);
        self.col
            .to_time(sw, &x[sw.offset..sw.offset + sw.len()], &mut self.w);
        // theta = integral of w: cos_k <- -sin_k / (k omega), sin_k <- cos_k / (k omega).
        self.theta_coeffs.clear();
        self.theta_coeffs.resize(sw.len(), 0.0);
        for (q, &k) in sw.harmonics.iter().enumerate() {
            let a = sw.cos_index(q);
            let kw = k as f64 * omega;
            self.theta_coeffs[a] = -x[sw.offset + a + 1] / kw;
            self.theta_coeffs[a + 1] = x[sw.offset + a] / kw;
        }
        self.col.to_time(sw, &self.theta_coeffs, &mut self.theta);
        let (mut full, mut half) = ([0.0; 2], [0.0; 2]);
        for j in 0..m {
            let tau = 2.0 * PI * j as f64 / m as f64;
            let (st, ct) = (self.theta[j] + w_mean * tau / omega).sin_cos();
            let vx = self.u[j] * ct - b * self.w[j] * st;
            let vy = self.u[j] * st + b * self.w[j] * ct;
            full[0] += vx;
            full[1] += vy;
            if j % 2 == 0 {
                half[0] += vx;
                half[1] += vy;
            }
        }
        // With a drifting heading (a mean in w, possible only when w is not odd) the sums
        // are a trapezoidal estimate of the displacement over [0, T], no longer spectral.
        let scale = |s: [f64; 2], n: usize| [s[0] / n as f64, s[1] / n as f64];
        (scale(full, m), scale(half, m / 2))
    }
}

/// The most grids [`KINEMATICS`] keeps.
const KINEMATICS_KEPT: usize = 8;

thread_local! {
    /// [`Sleigh::v_net`]'s grids on this thread, one per size used (the sizes double from
    /// the first to a cap, so there are a few): a call that doubles its grid until the sums
    /// agree reuses every grid it needs, and a solve's evaluations allocate nothing.
    static KINEMATICS: RefCell<Vec<Kinematics>> = const { RefCell::new(Vec::new()) };
}

static INFO: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "sleigh",
        ["u", "w"],
        vec![
            Parameter::new("m", 1.0, "mass of the sleigh"),
            Parameter::new(
                "b",
                1.0,
                "distance from the knife edge to the centre of mass",
            ),
            Parameter::new("c", 0.5, "viscous damping at the wheel"),
            Parameter::new("I", 1.0, "moment of inertia of the sleigh"),
            Parameter::new("I_r", 0.5, "moment of inertia of the rotor"),
            Parameter::new("A", 2.0, "rotor torque amplitude: torque = A sin(Omega t)"),
            Parameter::new("Omega", 1.0, "forcing angular frequency"),
            Parameter::new(
                "c_rot",
                0.0,
                "rotational damping (b^2 c reproduces the paper's printed eq. 13)",
            ),
        ],
        FrequencyKind::Parameter(param::OMEGA),
    )
    // The half-period shift maps (u, w) to (u, -w); f is quadratic in the states.
    .with_harmonics(vec![HarmonicSelection::Even, HarmonicSelection::Odd])
    .with_polynomial_degree(Some(2))
    // The paper's ansatz (11)-(12): u = u_c + A_u sin(2 Omega t) + B_u cos(2 Omega t),
    // w = A_w sin(Omega t) + B_w cos(Omega t).
    .with_coefficient_names(vec![
        (0, Coefficient::Mean, "u_c".into()),
        (0, Coefficient::Cos(2), "B_u".into()),
        (0, Coefficient::Sin(2), "A_u".into()),
        (1, Coefficient::Cos(1), "B_w".into()),
        (1, Coefficient::Sin(1), "A_w".into()),
    ])
});

/// The names of the sleigh's outputs: `v_net` of a periodic solution; `v_net` and `heading`
/// of a simulated period; the auxiliary quantities `theta`, `x`, `y`.
static NAMES: LazyLock<[Vec<String>; 3]> = LazyLock::new(|| {
    let names = |list: &[&str]| list.iter().map(|s| s.to_string()).collect();
    [
        names(&["v_net"]),
        names(&["v_net", "heading"]),
        names(&["theta", "x", "y"]),
    ]
});

impl Dynamics for Sleigh {
    fn info(&self) -> &SystemInfo {
        &INFO
    }

    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        let (u, w) = (x[0], x[1]);
        let (m, b, c) = (p[param::M], p[param::B], p[param::C]);
        out[0] = b * w * w - (c / m) * u;
        out[1] = (-m * b * u * w - p[param::C_ROT] * w + p[param::A] * (p[param::OMEGA] * t).sin())
            / Self::alpha(p);
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        vec![
            JacobianEntry::constant(0, 0),
            JacobianEntry::varying(0, 1),
            JacobianEntry::varying(1, 0),
            JacobianEntry::varying(1, 1),
        ]
    }

    fn jacobian(&self, _t: f64, x: &[f64], p: &[f64], v: &mut [f64]) {
        let (u, w) = (x[0], x[1]);
        let (m, b, c) = (p[param::M], p[param::B], p[param::C]);
        let alpha = Self::alpha(p);
        v[0] = -c / m;
        v[1] = 2.0 * b * w;
        v[2] = -m * b * w / alpha;
        v[3] = (-m * b * u - p[param::C_ROT]) / alpha;
    }

    fn outputs(&self) -> Option<&dyn Outputs> {
        Some(self)
    }

    fn simulation(&self) -> Option<&dyn SimulationExtras> {
        Some(self)
    }
}

impl Outputs for Sleigh {
    fn output_names(&self) -> &[String] {
        &NAMES[0]
    }

    fn output(&self, index: usize, orbit: &Orbit, p: &[f64]) -> f64 {
        match index {
            0 => Self::v_net(orbit, p),
            _ => f64::NAN,
        }
    }
}

impl SimulationExtras for Sleigh {
    fn simulation_output_names(&self) -> &[String] {
        &NAMES[1]
    }

    /// `v_net`: eq. (10), the distance between the centre's positions one period apart over the
    /// period; `heading`: the mean of theta over the period (the settled heading theta_c,
    /// which only a simulation gives).
    fn simulation_output(
        &self,
        index: usize,
        times: &[f64],
        values: &[Vec<f64>],
        _p: &[f64],
    ) -> f64 {
        let (Some(first), Some(last)) = (values.first(), values.last()) else {
            return f64::NAN;
        };
        let period = times[times.len() - 1] - times[0];
        match index {
            // Auxiliary values follow the two states: theta, x, y.
            0 => (last[3] - first[3]).hypot(last[4] - first[4]) / period,
            1 => {
                // Trapezoidal mean over the period (endpoint included once).
                let s: f64 = values[..values.len() - 1].iter().map(|v| v[2]).sum();
                s / (values.len() - 1) as f64
            }
            _ => f64::NAN,
        }
    }

    fn auxiliary_names(&self) -> &[String] {
        &NAMES[2]
    }

    fn auxiliary_rhs(&self, _t: f64, x: &[f64], z: &[f64], p: &[f64], out: &mut [f64]) {
        let (u, w) = (x[0], x[1]);
        let b = p[param::B];
        let (st, ct) = z[0].sin_cos();
        out[0] = w;
        out[1] = u * ct - b * w * st;
        out[2] = u * st + b * w * ct;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hb_core::HbProblem;

    /// `v_net` by direct sums: `u`, `w` and `theta` evaluated harmonic by harmonic at each of
    /// `n` points (no FFT, no adaptive grid), the trapezoidal rule on them.
    fn v_net_direct(orbit: &Orbit, p: &[f64], n: usize) -> f64 {
        let omega = orbit.omega();
        let b = p[param::B];
        let (mut sx, mut sy) = (0.0, 0.0);
        for j in 0..n {
            let tau = 2.0 * PI * j as f64 / n as f64;
            let (u, w) = (orbit.eval_tau(0, tau, 0), orbit.eval_tau(1, tau, 0));
            let theta: f64 = orbit
                .harmonics(1)
                .map(|(k, c, s)| {
                    let kt = k as f64 * tau;
                    (c * kt.sin() - s * kt.cos()) / (k as f64 * omega)
                })
                .sum();
            let (st, ct) = theta.sin_cos();
            sx += u * ct - b * w * st;
            sy += u * st + b * w * ct;
        }
        (sx / n as f64).hypot(sy / n as f64)
    }

    #[test]
    fn v_net_matches_a_dense_direct_quadrature_for_mild_and_large_headings() {
        for (a, harmonics) in [(2.0, 10), (12.0, 40)] {
            let problem = HbProblem::new(&Sleigh, harmonics)
                .unwrap()
                .with_parameter("A", a)
                .unwrap();
            let sol = problem.solve(None).unwrap();
            assert!(sol.converged());
            let p = problem.parameters().to_vec();
            let direct = v_net_direct(&sol.orbit, &p, 20_000);
            let fast = Sleigh::v_net(&sol.orbit, &p);
            assert!(
                (fast - direct).abs() <= 1e-13 * direct,
                "A = {a}: {fast} vs direct {direct}"
            );
        }
    }
}
