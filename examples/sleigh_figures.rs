//! The Chaplygin sleigh paper's Figs. 2 and 5 (Fedonyuk, Tallapragada and Wang), and the
//! numbers of docs/sleigh.md: how fast the HB error falls with H, and the feedforward control
//! checked by simulation.
//!
//! ```text
//! cargo run --release --example sleigh_figures [-- OUTPUT_DIR]     # default docs/figures
//! ```
//!
//! Writes `fig2-sleigh-path.{png,svg}` (A = 2, Omega = 1 from rest: the path (x, y), and u,
//! w, theta against time) and `fig5-vnet-error.{png,svg}` (A = -1.1403: the error of v_net
//! measured over [t2 - T, t2] against t2, on a log10 scale), and prints the tables.
//! Figs. 3 and 4 come from the `hb` binary itself:
//! `hb validate examples/sleigh.toml --harmonics 2 --periods 40 --plot fig3.png`.

use std::path::{Path, PathBuf};

use hb::systems::sleigh::paper;
use hb::systems::Sleigh;
use hb::time::validation::{
    compare, period_outputs, run_simulation, SimulationRun, SimulationSetup,
};
use hb::{Dynamics, HbError, HbProblem, Output};
use hb_cli::plot::{self, Figure, LineStyle, Series};

/// Samples per forcing period of every simulation here.
const SAMPLES: usize = 128;

/// The sleigh's default parameters with `A` set.
fn parameters(a: f64) -> Vec<f64> {
    Sleigh
        .info()
        .parameters()
        .iter()
        .map(|p| if p.name == "A" { a } else { p.default })
        .collect()
}

fn simulation(a: f64, periods: usize) -> Result<SimulationRun, HbError> {
    let setup = SimulationSetup {
        periods,
        samples_per_period: SAMPLES,
        ..SimulationSetup::default()
    };
    run_simulation(&Sleigh, &parameters(a), &setup)
}

fn output(run: &SimulationRun, name: &str) -> f64 {
    run.outputs
        .iter()
        .find(|(n, _)| n == name)
        .map_or(f64::NAN, |(_, v)| *v)
}

fn hb_at(a: f64, h: usize) -> Result<hb::HbSolution, HbError> {
    HbProblem::new(&Sleigh, h)?
        .with_parameter("A", a)?
        .solve(None)
}

fn render(figures: &[Figure], layout: (usize, usize), dir: &Path, name: &str, size: (u32, u32)) {
    for ext in ["png", "svg"] {
        let path = dir.join(format!("{name}.{ext}"));
        match plot::render(figures, layout, &path, size) {
            Ok(()) => println!("wrote {}", path.display()),
            Err(e) => eprintln!("error: {e}"),
        }
    }
}

fn line(label: &str, x: Vec<f64>, y: Vec<f64>, style: LineStyle, color: usize) -> Series {
    Series {
        label: label.to_string(),
        x,
        y,
        style,
        color,
    }
}

/// Fig. 2: the path and the time histories at A = 2 from rest, over `periods` periods.
fn fig2(dir: &Path, periods: usize) -> Result<(), HbError> {
    let run = simulation(2.0, periods)?;
    let t = &run.trajectory.times;
    let c = |i: usize| run.trajectory.component(i);
    let path = Figure {
        title: "(a) path of the centre (x, y)".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        series: vec![line("", c(3), c(4), LineStyle::Solid, 0)],
        markers: Vec::new(),
    };
    let history = |title: &str, name: &str, i: usize, color: usize| Figure {
        title: title.into(),
        x_label: "t".into(),
        y_label: name.into(),
        series: vec![line("", t.clone(), c(i), LineStyle::Solid, color)],
        markers: Vec::new(),
    };
    let figures = [
        path,
        history("(b) u(t)", "u", 0, 1),
        history("(c) w(t)", "w", 1, 2),
        history("(d) theta(t)", "theta", 2, 3),
    ];
    render(&figures, (2, 2), dir, "fig2-sleigh-path", (1400, 1000));
    println!(
        "Fig. 2: A = 2, {periods} periods from rest: heading theta_c = {:.6} rad, v_net = {:.10}",
        output(&run, "heading"),
        output(&run, "v_net")
    );
    Ok(())
}

/// Fig. 5: |v_net over [t2 - T, t2] - HB v_net| against t2 at A = -1.1403.
fn fig5(dir: &Path, periods: usize) -> Result<(), HbError> {
    let a = paper::TARGET_V02[5];
    let run = simulation(a, periods)?;
    let p = parameters(a);
    let history = period_outputs(&Sleigh, &p, &run.trajectory, SAMPLES);
    let mut series = Vec::new();
    for (h, label, style, color) in [
        (
            2,
            "against HB at H = 2 (the paper's ansatz)",
            LineStyle::Solid,
            0,
        ),
        (12, "against HB at H = 12 (converged)", LineStyle::Solid, 3),
    ] {
        let v_hb = hb_at(a, h)?.output("v_net").unwrap_or(f64::NAN);
        let (x, y): (Vec<f64>, Vec<f64>) = history
            .iter()
            .map(|(t2, v)| (*t2, (v[0] - v_hb).abs().max(1e-16).log10()))
            .unzip();
        series.push(line(label, x, y, style, color));
        println!("Fig. 5: HB v_net at A = {a}, H = {h}: {v_hb:.10}");
    }
    let t_end = history.last().map_or(0.0, |(t, _)| *t);
    series.push(line(
        "the paper's e_v = 4.9e-4",
        vec![0.0, t_end],
        vec![(paper::SIMULATED_V_NET - 0.2f64).abs().log10(); 2],
        LineStyle::Dashed,
        7,
    ));
    let figure = Figure {
        title: "Error in v_net measured over [t2 - T, t2], A = -1.1403, from rest".into(),
        x_label: "t2".into(),
        y_label: "log10 |v_net(t2) - v_net HB|".into(),
        series,
        markers: Vec::new(),
    };
    render(&[figure], (1, 1), dir, "fig5-vnet-error", (1100, 700));
    for (t2, v) in history.iter().step_by(10) {
        println!("  t2 = {t2:9.3}  v_net = {:.12}", v[0]);
    }
    Ok(())
}

/// How fast the HB error falls with H, against one 400-period simulation at A = 2.
fn convergence_table() -> Result<(), HbError> {
    let run = simulation(2.0, 400)?;
    println!(
        "\nA = 2, against a 400-period simulation (v_net* = {:.12}, change {:.2e}):",
        output(&run, "v_net"),
        run.change()
    );
    println!("| H | e (eq. 14) | e_v (eq. 19) | max pointwise | v_net (HB) |");
    println!("| --- | --- | --- | --- | --- |");
    for h in [2, 4, 6, 8, 10, 12] {
        let sol = hb_at(2.0, h)?;
        let v = compare(&Sleigh, &sol.orbit, &sol.outputs, &run);
        let ev = v.outputs.first().map_or(f64::NAN, |o| o.3);
        println!(
            "| {h} | {:.3e} | {ev:.3e} | {:.3e} | {:.12} |",
            v.error,
            v.max_pointwise,
            sol.output("v_net").unwrap_or(f64::NAN)
        );
    }
    Ok(())
}

/// Section 5.2: the A that gives v_net = 0.2, at H = 2 and H = 12, checked by simulation.
fn feedforward_table() -> Result<(), HbError> {
    println!("\nv_net = 0.2 (start A = -1):");
    println!("| H | A | u_c | A_u | B_u | A_w | B_w | simulated v_net | e_v | heading theta_c |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for h in [2, 12] {
        let problem = HbProblem::new(&Sleigh, h)?.with_parameter("A", -1.0)?;
        let t = problem.solve_target(
            &[problem.parameter_index("A")?],
            &[(
                Output::named(&Sleigh, "v_net")
                    .ok_or_else(|| HbError::InvalidInput("the sleigh has no v_net".into()))?,
                0.2,
            )],
            None,
        )?;
        let a = t.free[0].1;
        let o = &t.solution.orbit;
        let (b_u, a_u) = o.harmonic(0, 2).unwrap_or_default();
        let (b_w, a_w) = o.harmonic(1, 1).unwrap_or_default();
        let run = simulation(a, 400)?;
        let v = output(&run, "v_net");
        println!(
            "| {h} | {a:.6} | {:.4} | {a_u:.4} | {b_u:.4} | {a_w:.4} | {b_w:.4} | {v:.10} | {:.2e} | {:.6} |",
            o.mean(0),
            (v - 0.2).abs(),
            output(&run, "heading")
        );
    }
    let a = paper::TARGET_V02[5];
    let run = simulation(a, 400)?;
    println!(
        "at the paper's A = {a}: simulated v_net = {:.10} (paper 0.20049), heading {:.6}",
        output(&run, "v_net"),
        output(&run, "heading")
    );
    Ok(())
}

fn main() -> Result<(), HbError> {
    let dir = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("docs/figures"), PathBuf::from);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("error: cannot create {}: {e}", dir.display());
        std::process::exit(1);
    }
    fig2(&dir, 30)?;
    fig5(&dir, 100)?;
    convergence_table()?;
    feedforward_table()?;
    Ok(())
}
