//! `hb simulate SPEC`: time integration from `[simulate] initial` (default: rest) for
//! `periods` forcing periods (`--periods`, default 400) or, for an autonomous system, the time
//! `[simulate] span`; the measures of the last period, the system's simulation outputs and the
//! period-to-period change, as a table or JSON; the samples as CSV; the time histories as a
//! plot. `--until-steady TOL` stops once the change falls below TOL. [`simulate_spec`] is
//! shared with `hb validate`.

use hb_cli::plot::{self, Figure, LineStyle, Series};
use hb_core::time::validation::{run_simulation, SimulationRun};
use hb_core::{Dynamics, FrequencyKind, HbError};

use crate::cli::{GlobalArgs, SimulateArgs};
use crate::commands::{check_files, overrides, warn};
use crate::output::simulation::{samples_csv, simulate_json, simulate_table, SimulationReport};
use crate::output::{plots, print_stdout, write_file, OutFormat};
use crate::progress::{self, Progress};
use crate::timed::Timed;
use hb_cli::error::CliError;
use hb_cli::load::{load, Loaded, Overrides, Purpose};

/// The most points drawn per curve of a time plot (longer runs are thinned evenly).
const MAX_PLOT_POINTS: usize = 20_000;

/// The overrides of `hb simulate` and `hb validate`: the global ones, `--periods` and
/// `--until-steady` (checked), and whether every sample must be kept (`--out FILE.csv` or
/// `--plot` of `hb simulate`; the transient of `hb validate --plot`).
pub fn simulate_overrides(a: &SimulateArgs, g: &GlobalArgs) -> Result<Overrides, CliError> {
    let csv = g
        .out
        .as_ref()
        .is_some_and(|p| OutFormat::of(p).ok() == Some(OutFormat::Csv));
    Ok(Overrides {
        periods: a.periods,
        until_steady: check_until_steady(a)?,
        keep_samples: csv || g.plot.is_some(),
        ..overrides(g)
    })
}

/// Checks `--until-steady`: a positive, finite tolerance.
pub fn check_until_steady(a: &SimulateArgs) -> Result<Option<f64>, CliError> {
    match a.until_steady {
        Some(t) if !(t.is_finite() && t > 0.0) => Err(CliError::Usage(format!(
            "--until-steady {t}: expected a positive tolerance such as 1e-10"
        ))),
        t => Ok(t),
    }
}

/// A simulation as the spec and flags say, with its report.
pub struct Simulated {
    /// hb-core's run, with every sample.
    pub run: SimulationRun,
    /// What is shown.
    pub report: SimulationReport,
}

/// Integrates the loaded spec's system as `[simulate]` and the flags say (the loader's
/// [`hb_core::time::validation::SimulationSetup`], checked and guarded there).
pub fn simulate_spec(loaded: &Loaded) -> Result<Simulated, CliError> {
    let system = loaded.system.as_ref();
    let file = loaded.source.name.as_str();
    let autonomous = matches!(system.info().frequency(), FrequencyKind::Autonomous);
    let setup = loaded.simulate.clone().unwrap_or_default();
    let initial = setup
        .initial
        .clone()
        .unwrap_or_else(|| vec![0.0; system.info().dim()]);
    let until_steady = setup.until_steady;
    let p: Vec<f64> = loaded.parameters.iter().map(|(_, v)| *v).collect();
    let from_rest = initial.iter().all(|&x| x == 0.0);
    // The progress bar (a terminal only) follows the integration time up to its end (the cap
    // with --until-steady).
    let periods = if until_steady.is_some() {
        setup.max_periods
    } else {
        setup.periods
    };
    let t_end = match system.info().frequency() {
        FrequencyKind::Parameter(i) => {
            periods as f64 * std::f64::consts::TAU / p.get(i).copied().unwrap_or(f64::NAN)
        }
        FrequencyKind::Autonomous => setup.span.unwrap_or(400.0),
    };
    let progress = Progress::fraction("the integration");
    let timed = Timed::new(system, &progress, t_end);
    let integrated: &dyn Dynamics = if progress::on_terminal() && t_end.is_finite() {
        &timed
    } else {
        system
    };
    let run = run_simulation(integrated, &p, &setup);
    progress.finish();
    let run = run.map_err(|e| match e {
        HbError::InvalidInput(_) => CliError::from_core(file, e),
        HbError::Integration { stage, message } if autonomous && from_rest => {
            CliError::Numerical(HbError::integration(
                stage,
                format!(
                    "{message}; a self-excited system started at rest may stay at its \
                     equilibrium: give `[simulate] initial` (e.g. initial = {{ {} = 0.1 }})",
                    system
                        .info()
                        .state_names()
                        .first()
                        .map_or("x", String::as_str)
                ),
            ))
        }
        other => CliError::Numerical(other),
    })?;
    let report = SimulationReport::new(
        system.info().name(),
        autonomous,
        &run,
        &initial,
        until_steady,
    );
    Ok(Simulated { run, report })
}

/// Runs `hb simulate`.
pub fn run(a: &SimulateArgs, g: &GlobalArgs) -> Result<(), CliError> {
    let out = check_files(g)?;
    let loaded = load(&a.spec, &simulate_overrides(a, g)?, Purpose::Simulate)?;
    let until_steady = loaded.simulate.as_ref().and_then(|s| s.until_steady);
    warn(&loaded.warnings);
    let mut warnings = loaded.warnings.clone();
    if g.harmonics.is_some() {
        let unused = "--harmonics: not used by `hb simulate` (the last period is measured up to \
                      k = 8)"
            .to_string();
        warn(std::slice::from_ref(&unused));
        warnings.push(unused);
    }
    let mut sim = simulate_spec(&loaded)?;
    sim.report.warnings = warnings;
    let text = if g.json {
        simulate_json(&sim.report)?
    } else {
        simulate_table(&sim.report)
    };
    print_stdout(&text)?;
    if let Some((path, format)) = out {
        let contents = match format {
            OutFormat::Json => simulate_json(&sim.report)?,
            OutFormat::Csv => samples_csv(&sim.run),
        };
        write_file(path, &contents)?;
    }
    if let Some(path) = &g.plot {
        let figures = time_plot(&sim.run);
        let rows = figures.len().div_ceil(2).max(1);
        let cols = if figures.len() > 1 { 2 } else { 1 };
        let height = (360 * rows as u32).clamp(400, 4000);
        plots::render(&figures, (rows, cols), path, (1400, height))?;
    }
    if sim.report.steady == Some(false) {
        return Err(CliError::Numerical(HbError::integration(
            hb_core::Stage::new("the simulation until steady"),
            format!(
                "not steady after {} periods: the period-to-period change {:.3e} is not below \
                 --until-steady {:e}",
                sim.report.periods,
                sim.report.change,
                until_steady.unwrap_or(f64::NAN)
            ),
        )));
    }
    Ok(())
}

/// Evenly thinned indices `0, s, 2s, ...` (and the last) so that at most
/// [`MAX_PLOT_POINTS`] remain.
fn thin<T: Copy>(v: &[T]) -> Vec<T> {
    let stride = v.len().div_ceil(MAX_PLOT_POINTS).max(1);
    let mut out: Vec<T> = v.iter().step_by(stride).copied().collect();
    if stride > 1 {
        if let Some(&last) = v.last() {
            out.push(last);
        }
    }
    out
}

/// The figures of `hb simulate --plot`: when the auxiliary quantities include `x` and `y`,
/// the path (x, y) first; then every state and every other auxiliary quantity against time.
pub fn time_plot(run: &SimulationRun) -> Vec<Figure> {
    let names = &run.names;
    let n = run.trajectory.dim;
    let aux = &names[n.min(names.len())..];
    let ix = aux.iter().position(|s| s == "x").map(|i| i + n);
    let iy = aux.iter().position(|s| s == "y").map(|i| i + n);
    let t = thin(&run.trajectory.times);
    let component = |i: usize| thin(&run.trajectory.component(i));
    let mut figures = Vec::new();
    if let (Some(ix), Some(iy)) = (ix, iy) {
        figures.push(Figure {
            title: "Path (x, y)".to_string(),
            x_label: "x".to_string(),
            y_label: "y".to_string(),
            series: vec![Series {
                label: String::new(),
                x: component(ix),
                y: component(iy),
                style: LineStyle::Solid,
                color: 0,
            }],
            markers: Vec::new(),
        });
    }
    let shown: Vec<(String, Vec<f64>)> = names
        .iter()
        .enumerate()
        .filter(|&(i, _)| Some(i) != ix && Some(i) != iy)
        .map(|(i, name)| (name.clone(), component(i)))
        .collect();
    figures.extend(plot::time_figures(&t, &shown));
    figures
}
