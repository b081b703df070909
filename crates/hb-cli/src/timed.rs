//! [`Timed`]: a system that reports how far a time integration has got, for the progress bar
//! of `hb simulate` and `hb validate`. It is the system itself (every call is forwarded) and
//! notes the largest time `t` its right-hand side has been evaluated at, so the integrator in
//! hb-core needs no callback.

use std::sync::atomic::{AtomicU64, Ordering};

use hb_core::{Dynamics, JacobianEntry, Outputs, SimulationExtras, Switched, SystemInfo};

use crate::progress::Progress;

/// `inner`, with the progress of an integration from 0 to `t_end` drawn on `progress`.
pub struct Timed<'a> {
    inner: &'a dyn Dynamics,
    progress: &'a Progress,
    t_end: f64,
    /// The next time (as f64 bits; times are non-negative, so their bits order as they do)
    /// at which the bar is moved: every 1/1000 of the span, so the hot path is one atomic load.
    next: AtomicU64,
}

impl<'a> Timed<'a> {
    /// `inner` integrated from 0 to `t_end`, drawn on `progress` (a [`Progress::fraction`]).
    pub fn new(inner: &'a dyn Dynamics, progress: &'a Progress, t_end: f64) -> Self {
        Self {
            inner,
            progress,
            t_end,
            next: AtomicU64::new(0f64.to_bits()),
        }
    }

    fn note(&self, t: f64) {
        // Not yet due (or `t` is NaN: nothing to show).
        let due = f64::from_bits(self.next.load(Ordering::Relaxed));
        if t.partial_cmp(&due).is_none_or(|o| o.is_lt()) {
            return;
        }
        let step = self.t_end / 1000.0;
        self.next.store((t + step).to_bits(), Ordering::Relaxed);
        self.progress
            .set_fraction(t / self.t_end, format!("t = {t:.1} of {:.1}", self.t_end));
    }
}

impl Dynamics for Timed<'_> {
    fn info(&self) -> &SystemInfo {
        self.inner.info()
    }

    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.note(t);
        self.inner.rhs(t, x, p, out);
    }

    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], values: &mut [f64]) {
        self.inner.jacobian(t, x, p, values);
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        self.inner.jacobian_pattern()
    }

    fn outputs(&self) -> Option<&dyn Outputs> {
        self.inner.outputs()
    }

    fn simulation(&self) -> Option<&dyn SimulationExtras> {
        self.inner.simulation()
    }

    fn switched(&self) -> Option<&dyn Switched> {
        self.inner.switched().map(|_| self as &dyn Switched)
    }
}

/// The inner system's switches, with the progress noted as for [`Dynamics::rhs`]. Only
/// reached through [`Dynamics::switched`], which offers it when the inner system has them.
impl Switched for Timed<'_> {
    fn switch_count(&self) -> usize {
        self.inner.switched().map_or(0, |s| s.switch_count())
    }

    fn internal_count(&self) -> usize {
        self.inner.switched().map_or(0, |s| s.internal_count())
    }

    fn initial_modes(&self, t: f64, x: &[f64], z: &mut [f64], p: &[f64], modes: &mut [i8]) {
        if let Some(s) = self.inner.switched() {
            s.initial_modes(t, x, z, p, modes);
        }
    }

    fn rhs(
        &self,
        t: f64,
        x: &[f64],
        z: &[f64],
        modes: &[i8],
        p: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        self.note(t);
        if let Some(s) = self.inner.switched() {
            s.rhs(t, x, z, modes, p, dx, dz);
        }
    }

    fn switching(&self, t: f64, x: &[f64], z: &[f64], modes: &[i8], p: &[f64], out: &mut [f64]) {
        if let Some(s) = self.inner.switched() {
            s.switching(t, x, z, modes, p, out);
        }
    }

    fn switch(&self, k: usize, t: f64, x: &[f64], z: &mut [f64], modes: &mut [i8], p: &[f64]) {
        if let Some(s) = self.inner.switched() {
            s.switch(k, t, x, z, modes, p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hb_core::test_models::LinearOscillator;

    #[test]
    fn forwards_every_call() {
        let inner = LinearOscillator;
        let progress = Progress::fraction("the test");
        let timed = Timed::new(&inner, &progress, 10.0);
        let p = inner.info().defaults();
        let (mut a, mut b) = (vec![0.0; 2], vec![0.0; 2]);
        inner.rhs(0.3, &[1.0, 2.0], &p, &mut a);
        Dynamics::rhs(&timed, 0.3, &[1.0, 2.0], &p, &mut b);
        assert_eq!(a, b);
        assert_eq!(timed.info().name(), inner.info().name());
        assert_eq!(timed.jacobian_pattern(), inner.jacobian_pattern());
        // The next update is due 1/1000 of the span later.
        assert_eq!(
            f64::from_bits(timed.next.load(Ordering::Relaxed)),
            0.3 + 0.01
        );
        // A system without switches offers none through the wrapper either.
        assert!(timed.switched().is_none());
    }

    #[test]
    fn forwards_the_switches_of_a_structure() {
        use hb_systems::mechanical::{Element, Matrix, MechanicalSystem};
        let structure = MechanicalSystem::builder("contact")
            .dofs(["x"])
            .mass(Matrix::identity(1))
            .stiffness(Matrix::identity(1))
            .element(Element::jenkins(["x"], 2.0, 0.2))
            .autonomous()
            .build()
            .unwrap();
        let inner = hb_core::FirstOrder::new(structure);
        let progress = Progress::fraction("the test");
        let timed = Timed::new(&inner, &progress, 10.0);
        let (Some(a), Some(b)) = (inner.switched(), timed.switched()) else {
            panic!("the structure's switches are not offered");
        };
        assert_eq!((b.switch_count(), b.internal_count()), (1, 1));
        let (x, z, modes) = ([0.3, 0.1], [0.05], [0i8]);
        let (mut da, mut db) = ([0.0; 2], [0.0; 2]);
        let (mut wa, mut wb) = ([0.0; 1], [0.0; 1]);
        a.rhs(0.7, &x, &z, &modes, &[], &mut da, &mut wa);
        b.rhs(0.7, &x, &z, &modes, &[], &mut db, &mut wb);
        assert_eq!((da, wa), (db, wb));
        let (mut ga, mut gb) = ([0.0; 1], [0.0; 1]);
        a.switching(0.7, &x, &z, &modes, &[], &mut ga);
        b.switching(0.7, &x, &z, &modes, &[], &mut gb);
        assert_eq!(ga, gb);
        // Sticking at stress 2 (0.3 - 0.05) = 0.5 past the slip force 0.2: the mode holds no more.
        assert!((ga[0] - (0.2 - 0.5)).abs() < 1e-15);
        // The progress moved with the switched right-hand side.
        assert_eq!(
            f64::from_bits(timed.next.load(Ordering::Relaxed)),
            0.7 + 0.01
        );
    }
}
