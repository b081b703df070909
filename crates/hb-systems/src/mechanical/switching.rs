//! The modes of the piecewise elements in a time integration that locates their switches
//! (see `hb_core::Switched`): each law's force in a fixed mode (smooth past the switch), its
//! switching function (positive while the mode holds) and its next mode.
//!
//! | element | modes | force | switching function | switch |
//! | --- | --- | --- | --- | --- |
//! | unilateral spring | `1` in contact, `0` open | `k (d - gap)` / `0` | `d - gap` / `gap - d` | the other mode |
//! | Jenkins | `0` sticking, `+1` / `-1` slipping | `k (d - z)` / `+- slip` | `slip - \|k (d - z)\|` / `+- dv` | stick -> slip with the force's sign (the slider put on its limit), slip -> stick |
//!
//! `z` is the Jenkins slider's position, an internal state: constant while sticking, moving
//! with `d` while slipping (`z' = dv`, so `k (d - z)` stays at `+- slip`). A slider sticks
//! again where the relative velocity `dv` changes sign.

use super::element::Law;

/// The mode that holds at `(d, dv)` (and slider `z`, moved onto its limit when stressed past
/// it).
pub(super) fn initial(law: &Law, d: f64, dv: f64, z: Option<&mut f64>, p: &[f64]) -> i8 {
    match (law, z) {
        (Law::Unilateral { gap, .. }, _) => {
            let g = gap.at(p);
            i8::from(d > g || (d == g && dv > 0.0))
        }
        (Law::Jenkins { stiffness, slip }, Some(z)) => {
            let (k, s) = (stiffness.at(p), slip.at(p));
            let trial = k * (d - *z);
            if trial.abs() < s {
                return 0;
            }
            let sign = trial.signum();
            *z = d - sign * s / k;
            if sign * dv > 0.0 {
                sign as i8
            } else {
                0
            }
        }
        _ => 0,
    }
}

/// `(force, z')` in `mode`.
pub(super) fn force(law: &Law, mode: i8, d: f64, dv: f64, z: f64, p: &[f64]) -> (f64, f64) {
    match law {
        Law::Unilateral { gap, stiffness } if mode == 1 => (stiffness.at(p) * (d - gap.at(p)), 0.0),
        Law::Jenkins { stiffness, .. } if mode == 0 => (stiffness.at(p) * (d - z), 0.0),
        Law::Jenkins { slip, .. } => (f64::from(mode) * slip.at(p), dv),
        _ => (0.0, 0.0),
    }
}

/// The switching function in `mode`: positive while it holds.
pub(super) fn function(law: &Law, mode: i8, d: f64, dv: f64, z: f64, p: &[f64]) -> f64 {
    match law {
        Law::Unilateral { gap, .. } if mode == 1 => d - gap.at(p),
        Law::Unilateral { gap, .. } => gap.at(p) - d,
        Law::Jenkins { stiffness, slip } if mode == 0 => {
            slip.at(p) - (stiffness.at(p) * (d - z)).abs()
        }
        Law::Jenkins { .. } => f64::from(mode) * dv,
        _ => 1.0,
    }
}

/// The mode after `mode`'s switching function reached zero at `d` (a sticking slider is put
/// exactly on its limit as it starts to slip).
pub(super) fn next(law: &Law, mode: i8, d: f64, z: Option<&mut f64>, p: &[f64]) -> i8 {
    match (law, z) {
        (Law::Unilateral { .. }, _) => 1 - mode,
        (Law::Jenkins { stiffness, slip }, Some(z)) if mode == 0 => {
            let k = stiffness.at(p);
            let sign = (d - *z).signum();
            *z = d - sign * slip.at(p) / k;
            sign as i8
        }
        _ => 0,
    }
}
