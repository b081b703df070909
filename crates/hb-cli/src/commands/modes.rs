//! `hb modes SPEC`: the nonlinear mode of `[modes]` (hb-core's
//! [`nonlinear_modes`](hb_core::branch::modes::nonlinear_modes)): the backbone of a
//! conservative structure, frequency and modal damping of a damped one, against amplitude.
//!
//! Points are reported as they arrive on the progress line (a terminal's stderr); the table or
//! JSON and `--out` are written at the end, also when the branch stops early (exit 1) or is
//! interrupted (exit 130). `--plot` draws the backbone, over the frequency response of the
//! spec's `[continuation]` when that runs in the frequency parameter.

use hb_cli::plot::{self, Figure, LineStyle};
use hb_core::branch::modes::{nonlinear_modes, ModePoint};
use hb_core::{continuation, FrequencyKind, HbProblem};

use crate::cli::GlobalArgs;
use crate::commands::{check_files, overrides, warn};
use crate::interrupt::{self, Ended};
use crate::output::branch::EndReport;
use crate::output::modes::{self, ModePointReport, ModesReport};
use crate::output::{plots, print_stdout, write_file, OutFormat};
use crate::progress::Progress;
use hb_cli::error::CliError;
use hb_cli::load::{load, Loaded, Purpose};

/// Runs `hb modes`.
pub fn run(spec: &std::path::Path, g: &GlobalArgs) -> Result<(), Ended> {
    let out = check_files(g)?;
    let loaded = load(spec, &overrides(g), Purpose::Modes)?;
    warn(&loaded.warnings);
    let file = loaded.source.name.as_str();
    let Some(options) = loaded.modes.clone() else {
        return Err(CliError::Usage(format!(
            "{file}: the spec has no [modes] section, which `hb modes` needs"
        ))
        .into());
    };
    let problem = loaded.problem()?;
    let state_names = problem.balanced_info().state_names().to_vec();
    let dof = state_names
        .get(options.dof)
        .cloned()
        .unwrap_or_else(|| format!("dof {}", options.dof));
    interrupt::catch();
    let progress = Progress::fraction(&format!(
        "mode {} from {} to {}",
        options.mode, options.from, options.to
    ));
    let mut points: Vec<ModePointReport> = Vec::new();
    let mut on_point = |p: &ModePoint| -> bool {
        let r = ModePointReport::new(p);
        progress.set_fraction(
            (r.amplitude - options.from) / (options.to - options.from),
            format!(
                "point {}, amplitude = {:.6}, frequency = {:.6}",
                points.len(),
                r.amplitude,
                r.frequency
            ),
        );
        points.push(r);
        interrupt::finished_one();
        !interrupt::interrupted()
    };
    let result = nonlinear_modes(&problem, &options, &mut on_point);
    progress.finish();
    let interrupted = interrupt::interrupted();
    let (linear_frequency, conservative, end, failure) = match result {
        Ok(b) => {
            let end = match &b.end {
                hb_core::BranchEnd::Stopped if interrupted => EndReport::Interrupted,
                other => EndReport::new(other),
            };
            (b.linear.frequency, b.conservative, end, None)
        }
        Err(e) => (f64::NAN, false, EndReport::Failed(e.to_string()), Some(e)),
    };
    if let Some(e) = failure {
        if points.is_empty() {
            return Err(loaded.core_error(e).into());
        }
    }
    let report = ModesReport {
        system: problem.system().info().name().to_string(),
        mode: options.mode,
        dof,
        linear_frequency,
        conservative,
        harmonics: problem.basis().harmonics(),
        from: options.from,
        to: options.to,
        state_names,
        points,
        end,
    };
    let text = if g.json {
        modes::json(&report)?
    } else {
        modes::table(&report)
    };
    print_stdout(&text)?;
    match out {
        Some((path, OutFormat::Json)) => write_file(path, &modes::json(&report)?)?,
        Some((path, OutFormat::Csv)) => write_file(path, &modes::csv(&report))?,
        None => {}
    }
    if let Some(path) = &g.plot {
        let frc = frequency_response(&loaded, &problem, options.dof);
        plots::render(
            &[modes_plot(&report, options.dof, frc)],
            (1, 1),
            path,
            (1000, 700),
        )?;
    }
    let last = report.points.last().map_or(options.from, |p| p.amplitude);
    match report.end {
        EndReport::ReachedEnd => Ok(()),
        EndReport::Interrupted => Err(Ended::Interrupted(format!(
            "after {} points, at amplitude {last}",
            report.points.len()
        ))),
        ref other => Err(CliError::BranchStopped {
            parameter: "the amplitude".to_string(),
            value: last,
            reason: format!(
                "{} (before reaching {})",
                other.describe("the amplitude"),
                options.to
            ),
        }
        .into()),
    }
}

/// The frequency response of the spec's `[continuation]`, when it runs in the frequency
/// parameter: `(Omega, max of the dof, stable)` per point. Anything else (no section, another
/// parameter, a failure) is a warning and no curve.
fn frequency_response(
    loaded: &Loaded,
    problem: &HbProblem<'_>,
    dof: usize,
) -> Option<Vec<(f64, f64, bool)>> {
    let c = loaded.continuation.as_ref()?;
    let file = &loaded.source.name;
    if problem.system().info().frequency() != FrequencyKind::Parameter(c.parameter) {
        warn(&[format!(
            "{file}: the [continuation] parameter is not the forcing frequency: the plot shows \
             the backbone alone"
        )]);
        return None;
    }
    match continuation(problem, c, loaded.guess.as_deref(), &mut |_, _| {
        !interrupt::interrupted()
    }) {
        Ok(b) => Some(
            b.points
                .iter()
                .map(|p| {
                    let (_, max) = p.orbit.extremes(dof);
                    let stable = p.stability.as_ref().is_none_or(|s| s.stable);
                    (p.parameter, max, stable)
                })
                .collect(),
        ),
        Err(e) => {
            warn(&[format!(
                "{file}: the frequency response for the plot failed ({e}): the plot shows the \
                 backbone alone"
            )]);
            None
        }
    }
}

/// `hb modes --plot`: the backbone (frequency against the dof's maximum; unstable stretches
/// dashed), over the frequency response when there is one.
fn modes_plot(report: &ModesReport, dof: usize, frc: Option<Vec<(f64, f64, bool)>>) -> Figure {
    let backbone: Vec<(f64, f64, bool)> = report
        .points
        .iter()
        .map(|p| {
            let max = p.states.get(dof).map_or(f64::NAN, |s| s.max);
            (p.frequency, max, p.stable.unwrap_or(true))
        })
        .collect();
    let mut figure = match &frc {
        Some(points) => plot::branch_figure("frequency", points, &[]),
        None => Figure {
            x_label: "frequency".to_string(),
            ..Figure::default()
        },
    };
    for s in &mut figure.series {
        if !s.label.is_empty() {
            s.label = format!("frequency response, {}", s.label);
        }
    }
    let mut bb = plot::branch_figure("frequency", &backbone, &[]);
    let mut first = true;
    for mut s in bb.series.drain(..) {
        s.color = 1;
        s.label = if first {
            format!("backbone, mode {}", report.mode)
        } else {
            String::new()
        };
        if s.style == LineStyle::Dashed && !s.label.is_empty() {
            s.label.push_str(" (dashed: unstable)");
        }
        first = false;
        figure.series.push(s);
    }
    figure.y_label = format!("max {}", report.dof);
    figure.title = format!(
        "{}: nonlinear mode {} {}",
        report.system,
        report.mode,
        if frc.is_some() {
            "over the frequency response"
        } else {
            ""
        }
    );
    figure
}
