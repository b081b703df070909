//! [`Switched`]: a piecewise-smooth system whose time integration stops at its switches (a
//! capability found through [`Dynamics::switched`](crate::model::dynamics::Dynamics::switched)).
//!
//! The system has a discrete mode per switching element (a contact open or closed, a
//! friction slider sticking or slipping). In fixed modes its right-hand side is smooth and
//! defined on the whole state space (a closed contact keeps its spring past the gap): that
//! smooth extension is what the integrator steps and interpolates. Each element has one
//! switching function, positive while its mode holds; where it reaches zero the integrator
//! locates the instant, lets the element change its mode ([`Switched::switch`]) and restarts
//! from there, so that no step straddles a kink (see [`crate::time::switched`]).
//!
//! Elements with memory (a Jenkins slider's position) keep it in internal states integrated
//! alongside the state: they are the first [`Switched::internal_count`] auxiliary quantities
//! of the system's [`SimulationExtras`](crate::model::simulation::SimulationExtras), so a
//! simulation shows them, carries them across restarts, and harmonic balance never sees them.
//!
//! Modes are small integers whose meaning each element defines (e.g. `0` sticking, `+1` / `-1`
//! slipping forwards / backwards). All methods write into caller-provided buffers and must not
//! allocate.

/// A piecewise-smooth system (see the module documentation). `x` is the state, `z` every
/// auxiliary quantity (the internal states first), `modes` one entry per switching element.
pub trait Switched: Send + Sync {
    /// The number of switching elements (of modes and of switching functions).
    fn switch_count(&self) -> usize;

    /// The number of internal states: the first auxiliary quantities. Default: none.
    fn internal_count(&self) -> usize {
        0
    }

    /// Sets `modes` to the ones that hold at `(t, x, z)`, and moves internal states that are
    /// not admissible there onto their limit (a slider stressed past its slip force slips).
    fn initial_modes(&self, t: f64, x: &[f64], z: &mut [f64], p: &[f64], modes: &mut [i8]);

    /// Writes the derivatives of the state (`dx`) and of every auxiliary quantity (`dz`) in
    /// the fixed `modes`.
    #[allow(clippy::too_many_arguments)]
    fn rhs(
        &self,
        t: f64,
        x: &[f64],
        z: &[f64],
        modes: &[i8],
        p: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    );

    /// Writes the switching functions in `modes` (length [`Switched::switch_count`]): each is
    /// positive while its element's mode holds and reaches zero where it switches.
    fn switching(&self, t: f64, x: &[f64], z: &[f64], modes: &[i8], p: &[f64], out: &mut [f64]);

    /// Changes the mode of element `k`, whose switching function has just reached zero at
    /// `(t, x, z)`; may reset the internal states.
    #[allow(clippy::too_many_arguments)]
    fn switch(&self, k: usize, t: f64, x: &[f64], z: &mut [f64], modes: &mut [i8], p: &[f64]);
}
