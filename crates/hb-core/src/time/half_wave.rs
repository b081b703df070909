//! The half-wave symmetry of an orbit's linearisation, which halves the integration of its
//! monodromy matrix ([`crate::time::orbit_monodromy`]).
//!
//! # The identity
//! Let `S` be diagonal with entries `+1` or `-1`. If the Jacobian along the orbit satisfies
//! `J(t + T/2) = S J(t) S` for all `t`, then the propagator of the second half-period is
//! `S Phi(T/2) S`, and
//!
//! ```text
//! Phi(T) = S Phi(T/2) S Phi(T/2) = (S Phi(T/2))^2.
//! ```
//!
//! (`S Psi(s) S`, with `Psi(s)` the propagator from `T/2` to `T/2 + s`, solves the first half's
//! equation from the identity.) The same holds for Gauss-Legendre collocation on a step grid
//! that the half-period shift maps onto itself: the steps of the second half are those of the
//! first conjugated by `S`, so the squared half is the whole integration up to the rounding
//! of one matrix product.
//!
//! This is the common case in nonlinear vibrations: an odd restoring force or damping under
//! harmonic forcing (Duffing, Van der Pol, cubic springs and friction in chains) has orbits
//! with odd harmonics only, `x(t + T/2) = -x(t)`, and `S = -I`. States with even harmonics
//! only keep their sign (`+1`), such as the Chaplygin sleigh's forward speed beside its
//! odd angular velocity.
//!
//! # What is checked, every orbit
//! 1. The signs come from the orbit's basis where it decides them (a state that keeps odd
//!    harmonics only is odd, `-1`; one that keeps the mean and even harmonics only is even,
//!    `+1`), else from its coefficients: a state whose mean and even harmonics are at most
//!    [`SYMMETRY_TOLERANCE`] times its largest coefficient is odd, one whose odd harmonics are
//!    is even; any other state means no symmetry.
//! 2. The Jacobian is evaluated at every node of the first half shifted by `T/2`, at the
//!    state `S x`, and must equal `S J S` there entry by entry, to [`JACOBIAN_TOLERANCE`]
//!    times the node's largest entry. Nothing is assumed about the system: a term that breaks
//!    the symmetry (a parametric excitation at `Omega`, an even force) fails the comparison,
//!    and the integration simply goes on over the second half.

use crate::model::dynamics::Dynamics;
use crate::spectral::basis::StateBasis;
use crate::spectral::orbit::Orbit;

/// How small, relative to a state's largest coefficient, the harmonics of the other parity
/// must be for the state to count as odd or even (the orbits of a symmetric branch carry
/// rounding there, about `1e-14` on the Duffing curve).
pub const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// How closely, relative to the largest entry at the node, the Jacobian at a shifted node
/// must equal `S J S` of the first half's.
pub const JACOBIAN_TOLERANCE: f64 = 1e-12;

/// The signs of a half-wave symmetry and the buffers of its check, made once per system.
pub struct HalfWave {
    /// `S` for each state of the system (a first-order view's velocity takes its position's).
    signs: Vec<f64>,
    /// `S_rr S_cc` for each entry of the system's Jacobian pattern.
    entry_signs: Vec<f64>,
    /// The row and column of each pattern entry.
    entries: Vec<(usize, usize)>,
    /// Whether the current orbit has the symmetry (step 1 of the module docs).
    active: bool,
    /// The shifted state and the Jacobian's values there.
    state: Vec<f64>,
    values: Vec<f64>,
}

impl HalfWave {
    /// The set-up for a system of `n` states with the Jacobian pattern `entries` (row,
    /// column).
    pub fn new(n: usize, entries: Vec<(usize, usize)>) -> Self {
        Self {
            signs: vec![1.0; n],
            entry_signs: vec![1.0; entries.len()],
            values: vec![0.0; entries.len()],
            entries,
            active: false,
            state: vec![0.0; n],
        }
    }

    /// Reads the signs from `orbit` (module docs, step 1) and says whether it has the
    /// symmetry. For a first-order view (`n` twice the orbit's states) the velocities take
    /// their positions' signs.
    pub fn detect(&mut self, orbit: &Orbit) -> bool {
        let dofs = orbit.dim();
        self.active = orbit.basis().harmonics() > 0;
        for i in 0..dofs {
            let sign = kept_parity(orbit.basis().state(i))
                .or_else(|| coefficient_parity(orbit, i))
                .unwrap_or_else(|| {
                    self.active = false;
                    1.0
                });
            self.signs[i] = sign;
            if let Some(velocity) = self.signs.get_mut(dofs + i) {
                *velocity = sign;
            }
        }
        for ((r, c), s) in self.entries.iter().zip(&mut self.entry_signs) {
            *s = self.signs[*r] * self.signs[*c];
        }
        self.active
    }

    /// Whether the current orbit has the symmetry and its check has not failed.
    pub fn active(&self) -> bool {
        self.active
    }

    /// Checks one node of the first half (module docs, step 2): `values` is the Jacobian at
    /// time `t` and state `x`, and the Jacobian at `t + half_period`, `S x` must be `S J S`.
    /// A failure turns the symmetry off for the rest of the orbit.
    pub fn check(
        &mut self,
        system: &dyn Dynamics,
        (t, x, p): (f64, &[f64], &[f64]),
        half_period: f64,
        values: &[f64],
    ) -> bool {
        for ((s, &v), &sign) in self.state.iter_mut().zip(x).zip(&self.signs) {
            *s = sign * v;
        }
        system.jacobian(t + half_period, &self.state, p, &mut self.values);
        let largest = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let bound = JACOBIAN_TOLERANCE * largest;
        let mut agree = true;
        for ((&shifted, &v), &s) in self.values.iter().zip(values).zip(&self.entry_signs) {
            agree &= (shifted - s * v).abs() <= bound;
        }
        self.active &= agree;
        self.active
    }

    /// Replaces the half-period propagator `phi` (column-major `n x n`) with the whole
    /// period's, `(S phi)^2`, and leaves the half-period map `S phi` in `map` (column-major).
    pub fn square(&self, phi: &mut [f64], map: &mut [f64]) {
        let n = self.signs.len();
        // map = S phi (row r scaled by S_rr), column-major.
        for (column, out) in phi.chunks_exact(n).zip(map.chunks_exact_mut(n)) {
            for ((o, &v), &s) in out.iter_mut().zip(column).zip(&self.signs) {
                *o = s * v;
            }
        }
        // phi = map map, column by column.
        for (q, out) in phi.chunks_exact_mut(n).enumerate() {
            out.fill(0.0);
            for (c, column) in map.chunks_exact(n).enumerate() {
                let f = map[q * n + c];
                for (o, &v) in out.iter_mut().zip(column) {
                    *o += v * f;
                }
            }
        }
    }
}

/// The sign that the coefficients of state `i` of `orbit` show: `-1` when its mean and even
/// harmonics are at most [`SYMMETRY_TOLERANCE`] times its largest coefficient, `+1` when its
/// odd harmonics are, `None` otherwise.
fn coefficient_parity(orbit: &Orbit, i: usize) -> Option<f64> {
    let (mut odd, mut even) = (0.0_f64, orbit.mean(i).abs());
    for (k, a, b) in orbit.harmonics(i) {
        let size = a.abs().max(b.abs());
        if k % 2 == 0 {
            even = even.max(size);
        } else {
            odd = odd.max(size);
        }
    }
    let bound = SYMMETRY_TOLERANCE * odd.max(even);
    if even <= bound {
        Some(-1.0)
    } else if odd <= bound {
        Some(1.0)
    } else {
        None
    }
}

/// The sign that the harmonics a state keeps impose on it: `-1` for odd harmonics only
/// (no mean), `+1` for the mean and even harmonics only, `None` for both parities.
pub fn kept_parity(state: &StateBasis) -> Option<f64> {
    let odd = state.harmonics.iter().all(|k| k % 2 == 1);
    let even = state.harmonics.iter().all(|k| k % 2 == 0);
    match (state.has_mean, odd, even) {
        (false, true, _) => Some(-1.0),
        (true, _, true) | (false, false, true) => Some(1.0),
        _ => None,
    }
}
