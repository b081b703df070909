//! [`FreeStructure`]: a structure's free vibration with the extended periodic motion
//! concept's artificial damping, `M q'' + (D - xi M) q' + K q + f_nl(q, q') = 0`.
//!
//! The excitation is dropped, the frequency is an unknown (the description is autonomous), and
//! `xi` is one more parameter, after the structure's own: the damping pattern is `D`'s followed
//! by `M`'s, with the values `D` and `-xi M`. Everything else is the structure's. Periodic
//! motions of this system exist where `xi` balances the energy the structure dissipates over a
//! period (Krack 2015); for a conservative structure `xi = 0`, and the unknown `xi` is what
//! makes the family of periodic orbits a regular solution set.

use crate::model::info::{FrequencyKind, Parameter, SystemInfo};
use crate::model::mechanical::{
    ForcePattern, MatrixPatterns, Mechanical, MemoryEntry, Motion, PointScratch,
};

/// The name of the artificial damping parameter `xi`.
pub const XI: &str = "xi";

/// The free vibration of `structure` with the artificial damping `-xi M q'` (see the module).
pub struct FreeStructure<'a> {
    structure: &'a dyn Mechanical,
    info: SystemInfo,
    patterns: MatrixPatterns,
    /// The number of the structure's own parameters (`xi` is the next one).
    own: usize,
}

impl<'a> FreeStructure<'a> {
    /// The free vibration of `structure`.
    pub fn new(structure: &'a dyn Mechanical) -> Self {
        let inner = structure.info();
        let mut parameters = inner.parameters().to_vec();
        let own = parameters.len();
        parameters.push(Parameter::new(
            XI,
            0.0,
            "the artificial damping -xi M q' of the extended periodic motion",
        ));
        let info = SystemInfo::new(
            inner.name(),
            inner.state_names().to_vec(),
            parameters,
            FrequencyKind::Autonomous,
        )
        .with_harmonics(inner.hints().selections(inner.dim()))
        .with_polynomial_degree(inner.hints().polynomial_degree);
        let mats = structure.matrix_patterns();
        let mut damping = mats.damping.clone();
        damping.extend_from_slice(&mats.mass);
        let patterns = MatrixPatterns {
            mass: mats.mass.clone(),
            damping,
            stiffness: mats.stiffness.clone(),
        };
        Self {
            structure,
            info,
            patterns,
            own,
        }
    }

    /// The structure.
    pub fn structure(&self) -> &'a dyn Mechanical {
        self.structure
    }

    /// The index of `xi` in this system's parameters (the structure's count).
    pub fn xi_index(&self) -> usize {
        self.own
    }

    /// The parameter vector of this system: the structure's `p`, then `xi`.
    pub fn parameters(&self, p: &[f64], xi: f64) -> Vec<f64> {
        let mut all = p.to_vec();
        all.push(xi);
        all
    }
}

impl Mechanical for FreeStructure<'_> {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

    fn matrix_patterns(&self) -> &MatrixPatterns {
        &self.patterns
    }

    fn matrix_values(
        &self,
        p: &[f64],
        mass: &mut [f64],
        damping: &mut [f64],
        stiffness: &mut [f64],
    ) {
        let own = self.structure.matrix_patterns().damping.len();
        let (d, extra) = damping.split_at_mut(own);
        self.structure
            .matrix_values(&p[..self.own], mass, d, stiffness);
        let xi = p[self.own];
        for (e, &m) in extra.iter_mut().zip(mass.iter()) {
            *e = -xi * m;
        }
    }

    fn excitation(&self, _t: f64, _p: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
    }

    fn excited_dofs(&self) -> Vec<usize> {
        Vec::new()
    }

    fn force_pattern(&self) -> ForcePattern {
        self.structure.force_pattern()
    }

    fn force(&self, t: f64, q: &[f64], v: &[f64], p: &[f64], out: &mut [f64]) {
        self.structure.force(t, q, v, &p[..self.own], out);
    }

    fn force_jacobian(
        &self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &[f64],
        by_q: &mut [f64],
        by_v: &mut [f64],
    ) {
        self.structure
            .force_jacobian(t, q, v, &p[..self.own], by_q, by_v);
    }

    fn hysteretic(&self) -> bool {
        self.structure.hysteretic()
    }

    fn periodic_forces(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut [f64],
    ) {
        self.structure
            .periodic_forces(motion, &p[..self.own], scratch, out);
    }

    fn periodic_force_jacobians(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        by_q: &mut [f64],
        by_v: &mut [f64],
    ) {
        self.structure
            .periodic_force_jacobians(motion, &p[..self.own], scratch, by_q, by_v);
    }

    fn periodic_memory_jacobian(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut Vec<MemoryEntry>,
    ) {
        self.structure
            .periodic_memory_jacobian(motion, &p[..self.own], scratch, out);
    }
}
