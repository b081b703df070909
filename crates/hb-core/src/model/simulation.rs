//! [`SimulationExtras`]: what a system adds to a time simulation, auxiliary quantities
//! integrated alongside the periodic state and scalar outputs measured on one simulated
//! period (a capability found through [`Dynamics::simulation`]).

use crate::model::dynamics::Dynamics;

/// Auxiliary quantities and simulation outputs of a system (e.g. the sleigh's heading and
/// position, and its net velocity measured from them).
///
/// The auxiliary quantities `z` are not part of the periodic state: they may drift (a
/// position) and harmonic balance never sees them. Their derivatives may depend on `z`, `x`,
/// `t` and `p`, but `x'` must not depend on `z`.
pub trait SimulationExtras: Send + Sync {
    /// Names of the auxiliary quantities, in the order of `z`. Default: none.
    fn auxiliary_names(&self) -> &[String] {
        &[]
    }

    /// Writes the derivatives of the auxiliary quantities `z` into `out` (length
    /// `auxiliary_names().len()`). Must not allocate. Default: zeros.
    fn auxiliary_rhs(&self, t: f64, x: &[f64], z: &[f64], p: &[f64], out: &mut [f64]) {
        let _ = (t, x, z, p);
        out.iter_mut().for_each(|o| *o = 0.0);
    }

    /// Names of scalar outputs measured on one period of a time simulation (e.g. the sleigh's
    /// `v_net` from the distance travelled and its settled `heading`). An output that shares a
    /// name with one of the system's [`Outputs::output_names`](crate::model::output::Outputs::output_names)
    /// is compared with it by `hb validate`. Default: none.
    fn simulation_output_names(&self) -> &[String] {
        &[]
    }

    /// Evaluates simulation output `index` on one period: `values[s]` holds the states then
    /// the auxiliary quantities at `times[s]`, uniformly spaced, the period's end included
    /// (`times.last() - times[0]` is the period). Default: `NaN`.
    fn simulation_output(
        &self,
        index: usize,
        times: &[f64],
        values: &[Vec<f64>],
        p: &[f64],
    ) -> f64 {
        let _ = (index, times, values, p);
        f64::NAN
    }
}

/// The names of `system`'s auxiliary quantities (none without [`SimulationExtras`]).
pub fn auxiliary_names(system: &dyn Dynamics) -> &[String] {
    system.simulation().map_or(&[], |s| s.auxiliary_names())
}

/// The names of `system`'s simulation outputs (none without [`SimulationExtras`]).
pub fn output_names(system: &dyn Dynamics) -> &[String] {
    system
        .simulation()
        .map_or(&[], |s| s.simulation_output_names())
}
