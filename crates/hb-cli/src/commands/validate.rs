//! `hb validate SPEC`: harmonic balance (as `hb solve`) against a simulation (as
//! `hb simulate`, the same flags): the paper's error (14) generalised to every state, each
//! output's error (eq. 19), the largest pointwise difference; `--plot` draws the simulated
//! transient converging onto the HB orbit in the plane of the first two states (Fig. 3).

use hb_cli::plot::{self, Figure, LineStyle, Series};
use hb_core::time::validation::{compare, SimulationRun};
use hb_core::Orbit;

use crate::cli::{GlobalArgs, SimulateArgs};
use crate::commands::simulate::{simulate_overrides, simulate_spec};
use crate::commands::solve::solve_problem;
use crate::commands::{check_files, not_converged, warn};
use crate::output::simulation::{validate_csv, validate_json, validate_table, ValidationReport};
use crate::output::{json, plots, print_stdout, table, write_file, OutFormat};
use hb_cli::error::CliError;
use hb_cli::load::{load, Purpose};

/// The most simulated points drawn in the phase plane (longer runs are thinned evenly).
const MAX_TRANSIENT_POINTS: usize = 40_000;

/// Runs `hb validate`. An HB solve that does not converge is still compared, printed and
/// written, then reported as [`CliError::NotConverged`] (exit 1); a simulation that fails
/// prints the HB solution (as `hb solve` would) before its error.
pub fn run(a: &SimulateArgs, g: &GlobalArgs) -> Result<(), CliError> {
    let out = check_files(g)?;
    let loaded = load(&a.spec, &simulate_overrides(a, g)?, Purpose::Validate)?;
    warn(&loaded.warnings);
    let problem = loaded.problem()?;
    let solved = solve_problem(&loaded, &problem)?;
    let (solution, hb) = (solved.solution, solved.report);
    let sim = match simulate_spec(&loaded) {
        Ok(sim) => sim,
        Err(e) => {
            // Nothing to compare with, but the HB solution was computed: show it (exit 1
            // prints what was computed).
            print_stdout(&if g.json {
                json::solve(&hb)?
            } else {
                table::solve(&hb)
            })?;
            return Err(e);
        }
    };
    let validation = compare(
        loaded.system.as_ref(),
        &solution.orbit,
        &solution.outputs,
        &sim.run,
    );
    let report = ValidationReport {
        hb: &hb,
        simulation: &sim.report,
        validation: &validation,
    };
    let text = if g.json {
        validate_json(&report)?
    } else {
        validate_table(&report)
    };
    print_stdout(&text)?;
    if let Some((path, format)) = out {
        let contents = match format {
            OutFormat::Json => validate_json(&report)?,
            OutFormat::Csv => validate_csv(&report),
        };
        write_file(path, &contents)?;
    }
    if let Some(path) = &g.plot {
        let figure = overlay(
            &sim.run,
            &solution.orbit,
            &solution.state_names,
            validation.shift,
        );
        plots::render(&[figure], (1, 1), path, (1000, 800))?;
    }
    if !hb.converged {
        return Err(not_converged(&hb));
    }
    Ok(())
}

/// The simulated trajectory (dashed) and the HB orbit (solid) in the plane of the first two
/// states; a one-state system gets the state against time, with the HB orbit over the last
/// simulated period.
fn overlay(run: &SimulationRun, orbit: &Orbit, names: &[String], shift: f64) -> Figure {
    let stride = run
        .trajectory
        .values
        .len()
        .div_ceil(MAX_TRANSIENT_POINTS)
        .max(1);
    let pick = |i: usize| -> Vec<f64> {
        run.trajectory
            .values
            .iter()
            .step_by(stride)
            .map(|v| v[i])
            .collect()
    };
    if let [x, y, ..] = names {
        let (_, values) = plots::sample_orbit_from(orbit, shift, plots::ORBIT_SAMPLES);
        let mut f = plot::phase_overlay(
            (pick(0), pick(1)),
            (values[0].clone(), values[1].clone()),
            (x, y),
        );
        f.title = format!("Simulation converging to the HB orbit ({x}, {y})");
        return f;
    }
    let name = names.first().map_or("x", String::as_str);
    let t0 = run.t_end - orbit.period();
    let (times, values) = plots::sample_orbit_from(orbit, t0 + shift, plots::ORBIT_SAMPLES);
    let t: Vec<f64> = run
        .trajectory
        .times
        .iter()
        .step_by(stride)
        .copied()
        .collect();
    Figure {
        title: "Simulation and the HB orbit".to_string(),
        x_label: "t".to_string(),
        y_label: name.to_string(),
        series: vec![
            Series {
                label: "simulation".to_string(),
                x: t,
                y: pick(0),
                style: LineStyle::Dashed,
                color: 7,
            },
            Series {
                label: "HB orbit".to_string(),
                x: times.iter().map(|t| t - shift).collect(),
                y: values.into_iter().next().unwrap_or_default(),
                style: LineStyle::Solid,
                color: 3,
            },
        ],
        markers: Vec::new(),
    }
}
