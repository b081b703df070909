//! Time integration with located switches against exact piecewise solutions: a single dof
//! whose phases are linear oscillators (a unilateral contact open or closed, a Jenkins slider
//! sticking or slipping) has a closed-form motion in each phase, and its switching instants
//! are found here by bisection on that closed form, independently of the integrator.

use hb_core::time::validation::{compare, run_simulation, SimulationSetup};
use hb_core::{
    simulate, Dynamics, FirstOrder, HbProblem, JacobianEntry, SimulationOptions, SystemInfo,
};

use super::*;

/// One linear phase `x'' + c x' + k x = F cos(w t) + b` (underdamped).
#[derive(Clone, Copy)]
struct Phase {
    c: f64,
    k: f64,
    b: f64,
    force: f64,
    w: f64,
}

impl Phase {
    /// `(x, v)` at `t` from `(x0, v0)` at `t0`: the steady response plus the damped free one.
    fn at(&self, (t0, x0, v0): (f64, f64, f64), t: f64) -> (f64, f64) {
        let Phase { c, k, b, force, w } = *self;
        let det = (k - w * w).powi(2) + (c * w).powi(2);
        let (a, bs) = (force * (k - w * w) / det, force * c * w / det);
        let xp = |t: f64| a * (w * t).cos() + bs * (w * t).sin() + b / k;
        let vp = |t: f64| w * (-a * (w * t).sin() + bs * (w * t).cos());
        let s = 0.5 * c;
        let wd = (k - s * s).sqrt();
        let c1 = x0 - xp(t0);
        let c2 = (v0 - vp(t0) + s * c1) / wd;
        let tau = t - t0;
        let (e, cs, sn) = ((-s * tau).exp(), (wd * tau).cos(), (wd * tau).sin());
        let xh = e * (c1 * cs + c2 * sn);
        let vh = e * (-s * (c1 * cs + c2 * sn) + wd * (-c1 * sn + c2 * cs));
        (xp(t) + xh, vp(t) + vh)
    }
}

/// The exact motion of a piecewise-linear single dof sampled at `times` (ascending, from
/// `start.0`): `phase(mode, z)` gives the linear phase of a mode, `g(mode, x, v, z)` its
/// switching function (positive while it holds), `next(mode, x, z)` the next mode and slider.
/// Each switch is bracketed on a 1e-3 grid and bisected to 1e-15 on the closed form.
fn exact(
    start: (f64, f64, f64),
    mut mode: i8,
    mut z: f64,
    times: &[f64],
    phase: impl Fn(i8, f64) -> Phase,
    g: impl Fn(i8, f64, f64, f64) -> f64,
    next: impl Fn(i8, f64, f64) -> (i8, f64),
) -> Vec<(f64, f64)> {
    let mut from = start;
    let mut out = Vec::new();
    let mut i = 0;
    while i < times.len() {
        let ph = phase(mode, z);
        let holds = |t: f64| {
            let (x, v) = ph.at(from, t);
            g(mode, x, v, z) > 0.0
        };
        // The next switch after `from.0` (or past the last sample).
        let mut a = from.0;
        let end = times[times.len() - 1];
        while a < end && holds((a + 1e-3).min(end)) {
            a = (a + 1e-3).min(end);
        }
        let switch = if a >= end {
            f64::INFINITY
        } else {
            let mut b = a + 1e-3;
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if b - a < 1e-15 {
                    break;
                }
                if holds(m) {
                    a = m;
                } else {
                    b = m;
                }
            }
            b
        };
        while i < times.len() && times[i] <= switch {
            out.push(ph.at(from, times[i]));
            i += 1;
        }
        if switch.is_finite() {
            let (x, v) = ph.at(from, switch);
            (mode, z) = next(mode, x, z);
            from = (switch, x, v);
        }
    }
    out
}

/// The largest difference of `(x, v)` between a trajectory and the exact samples.
fn worst(traj: &hb_core::Trajectory, exact: &[(f64, f64)]) -> f64 {
    traj.values
        .iter()
        .zip(exact)
        .map(|(s, e)| (s[0] - e.0).abs().max((s[1] - e.1).abs()))
        .fold(0.0, f64::max)
}

/// The same system without its switches: integrated straight over the kinks.
struct Unlocated<'a>(&'a dyn Dynamics);

impl Dynamics for Unlocated<'_> {
    fn info(&self) -> &SystemInfo {
        self.0.info()
    }
    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.0.rhs(t, x, p, out)
    }
    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], values: &mut [f64]) {
        self.0.jacobian(t, x, p, values)
    }
    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        self.0.jacobian_pattern()
    }
}

#[test]
fn a_contact_oscillator_follows_its_exact_piecewise_motion() {
    // x'' + 0.05 x' + x + 4 max(x - 0.5, 0) = 0 from x = 1.2 (in contact): it bounces off
    // the contact a dozen times while the amplitude decays.
    let (c, kc, gap) = (0.05, 4.0, 0.5);
    let structure = MechanicalSystem::builder("contact")
        .dofs(["x"])
        .mass(Matrix::identity(1))
        .damping(Matrix::dense(vec![vec![c.into()]]))
        .stiffness(Matrix::identity(1))
        .element(Element::unilateral_spring(["x"], gap, kc))
        .autonomous()
        .build()
        .unwrap();
    let view = FirstOrder::new(structure);
    assert!(view.switched().is_some());
    let (t_end, dt) = (60.0, 0.05);
    let opts = SimulationOptions::default();
    let located = simulate(&view, &[], &[1.2, 0.0], &[], 0.0, t_end, dt, &opts).unwrap();
    let reference = exact(
        (0.0, 1.2, 0.0),
        1,
        0.0,
        &located.times,
        |mode, _| Phase {
            c,
            k: 1.0 + kc * f64::from(mode),
            b: kc * gap * f64::from(mode),
            force: 0.0,
            w: 1.0,
        },
        |mode, x, _, _| if mode == 1 { x - gap } else { gap - x },
        |mode, _, _| (1 - mode, 0.0),
    );
    assert_eq!(reference.len(), located.times.len());
    // It does switch many times.
    let contacts = located
        .values
        .windows(2)
        .filter(|w| (w[0][0] - gap).signum() != (w[1][0] - gap).signum())
        .count();
    assert!(contacts >= 10, "{contacts} crossings");
    let e_located = worst(&located, &reference);
    assert!(e_located < 1e-9, "located: {e_located:e}");
    // Straight over the kinks, the same tolerances leave a larger error.
    let plain = Unlocated(&view);
    let unlocated = simulate(&plain, &[], &[1.2, 0.0], &[], 0.0, t_end, dt, &opts).unwrap();
    let e_unlocated = worst(&unlocated, &reference);
    println!("contact: {contacts} crossings, located {e_located:e}, unlocated {e_unlocated:e}");
    assert!(
        e_unlocated > 10.0 * e_located,
        "{e_unlocated:e} vs {e_located:e}"
    );
}

/// `x'' + 0.02 x' + x + f_J = 0.3 cos(1.1 t)`, `f_J` a Jenkins element (stiffness 2, slip
/// force `mu` = 0.2) to ground: examples/jenkins-damper.toml.
fn damper() -> MechanicalSystem {
    MechanicalSystem::builder("jenkins")
        .dofs(["x"])
        .parameter("Omega", 1.1)
        .parameter("mu", 0.2)
        .mass(Matrix::identity(1))
        .damping(Matrix::dense(vec![vec![0.02.into()]]))
        .stiffness(Matrix::identity(1))
        .element(Element::jenkins(["x"], 2.0, "mu"))
        .forcing("x", "0.3*cos(Omega*t)")
        .forced_by("Omega")
        .build()
        .unwrap()
}

#[test]
fn a_jenkins_damper_follows_its_exact_stick_slip_motion() {
    let (c, kt, mu, force, w) = (0.02, 2.0, 0.2, 0.3, 1.1);
    let view = FirstOrder::new(damper());
    let names = hb_core::model::simulation::auxiliary_names(&view);
    assert_eq!(names, ["slider_0"]);
    let period = 2.0 * std::f64::consts::PI / w;
    let opts = SimulationOptions::default();
    let p = [w, mu];
    let traj = simulate(
        &view,
        &p,
        &[0.0, 0.0],
        &[0.0],
        0.0,
        12.0 * period,
        period / 64.0,
        &opts,
    )
    .unwrap();
    let reference = exact(
        (0.0, 0.0, 0.0),
        0,
        0.0,
        &traj.times,
        |mode, z| match mode {
            0 => Phase {
                c,
                k: 1.0 + kt,
                b: kt * z,
                force,
                w,
            },
            s => Phase {
                c,
                k: 1.0,
                b: -f64::from(s) * mu,
                force,
                w,
            },
        },
        |mode, x, v, z| match mode {
            0 => mu - (kt * (x - z)).abs(),
            s => f64::from(s) * v,
        },
        |mode, x, z| match mode {
            0 => {
                let s = (x - z).signum();
                (s as i8, x - s * mu / kt)
            }
            _ => (0, z),
        },
    );
    // It slips both ways, twice a period once settled.
    let slipping = traj
        .values
        .windows(2)
        .filter(|v| (v[1][2] - v[0][2]).abs() > 1e-12)
        .count();
    assert!(
        slipping > traj.values.len() / 4,
        "{slipping} slipping samples"
    );
    let e = worst(&traj, &reference);
    println!("jenkins: located {e:e}");
    assert!(e < 1e-9, "located: {e:e}");
    // The slider stays within its limit: |kt (x - z)| <= mu.
    for v in &traj.values {
        assert!((kt * (v[0] - v[2])).abs() <= mu * (1.0 + 1e-12), "{v:?}");
    }
}

#[test]
fn a_jenkins_damper_agrees_with_time_integration() {
    // HB against the located integration (exact above to 1e-9) at steady state. The kink
    // slows the convergence in H: the error (14) falls only like 1/H (4.9e-5, 2.3e-5,
    // 1.2e-5 at H = 10, 25, 50), the pointwise one faster (1.6e-4, 3.0e-5, 1.2e-5).
    let view = FirstOrder::new(damper());
    let setup = SimulationSetup {
        periods: 300,
        ..SimulationSetup::default()
    };
    let p = [1.1, 0.2];
    let run = run_simulation(&view, &p, &setup).unwrap();
    let mut errors = Vec::new();
    for h in [10, 25, 50] {
        let sol = HbProblem::new(&view, h).unwrap().solve(None).unwrap();
        assert!(sol.converged(), "{:?}", sol.report);
        let v = compare(&view, &sol.orbit, &sol.outputs, &run);
        println!(
            "H = {h}: e = {:e}, pointwise {:e}",
            v.error, v.max_pointwise
        );
        errors.push((v.error, v.max_pointwise));
    }
    let amplitude = run.last_period[0].amplitude;
    // It slips: the amplitude exceeds the stick limit mu / kt of the slider's spring.
    assert!(amplitude > 0.2 / 2.0);
    assert!(errors[1].0 < 5e-5 && errors[1].1 < 6e-5, "{errors:?}");
    assert!(
        errors[2].0 < errors[1].0 && errors[1].0 < errors[0].0,
        "{errors:?}"
    );
    assert!(errors[2].1 < errors[0].1, "{errors:?}");
}

#[test]
fn a_relative_jenkins_element_agrees_between_hb_and_time_integration() {
    // Two masses, K = [[2, -1], [-1, 2]], D = 0.02 K, a Jenkins element (stiffness 2, slip
    // force 0.05) between them (the
    // slider on d = x - y), x forced near the second (out-of-phase) mode, where the slider
    // slips: HB at H = 25 against the located integration.
    let structure = MechanicalSystem::builder("relative_jenkins")
        .dofs(["x", "y"])
        .parameter("Omega", 1.6)
        .mass(Matrix::identity(2))
        .stiffness(Matrix::dense(vec![
            vec![2.0.into(), (-1.0).into()],
            vec![(-1.0).into(), 2.0.into()],
        ]))
        .rayleigh(0.0, 0.02)
        .element(Element::jenkins(["x", "y"], 2.0, 0.05))
        .forcing("x", "0.3*cos(Omega*t)")
        .forced_by("Omega")
        .build()
        .unwrap();
    let view = FirstOrder::new(structure);
    let run = run_simulation(&view, &[1.6], &SimulationSetup::default()).unwrap();
    // The slider stays within its limit over the last period, and slips there.
    let (_, values) = run.last_period_samples();
    let peak = values
        .iter()
        .map(|v| (2.0 * (v[0] - v[1] - v[4])).abs())
        .fold(0.0, f64::max);
    println!("relative: peak stress {peak}");
    let stress = |v: &Vec<f64>| 2.0 * (v[0] - v[1] - v[4]);
    assert!(values
        .iter()
        .all(|v| stress(v).abs() <= 0.05 * (1.0 + 1e-12)));
    assert!(values.iter().any(|v| stress(v).abs() > 0.05 * (1.0 - 1e-9)));
    let sol = HbProblem::new(&view, 25).unwrap().solve(None).unwrap();
    assert!(sol.converged(), "{:?}", sol.report);
    let v = compare(&view, &sol.orbit, &sol.outputs, &run);
    println!(
        "relative: e = {:e}, pointwise {:e}",
        v.error, v.max_pointwise
    );
    // Measured: e = 6.4e-6, pointwise 5.8e-6.
    assert!(v.error < 3e-5 && v.max_pointwise < 3e-5, "{v:?}");
}
