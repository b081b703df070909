//! `--plot FILE`: turning command results into figures of [`hb_cli::plot`] and rendering them.
//!
//! The file's extension is checked before any computation ([`crate::output::PlotFormat::of`],
//! exit 2); drawing happens after the numeric output has been printed; a failure to write is
//! [`CliError::Write`] (exit 2, as for `--out`) naming the file that failed, a failure to draw
//! [`CliError::Plot`] (exit 1) naming the path.

use std::path::Path;

use hb_cli::plot::{self, Figure, PlotError};
use hb_core::{HbSolution, Orbit};

use hb_cli::error::CliError;

/// Samples per period when an HB orbit is drawn.
pub const ORBIT_SAMPLES: usize = 400;

/// Renders `figures` on a `layout = (rows, cols)` grid into `path`, `size` pixels, and says
/// on stderr what was written.
pub fn render(
    figures: &[Figure],
    layout: (usize, usize),
    path: &Path,
    size: (u32, u32),
) -> Result<(), CliError> {
    plot::render(figures, layout, path, size).map_err(|e| plot_error(e, path))?;
    let titles: Vec<&str> = figures.iter().map(|f| f.title.as_str()).collect();
    wrote(path, &titles.join("; "));
    Ok(())
}

/// Says on stderr (not to pollute stdout's table or JSON) that the plot `path` was written
/// and what it shows.
pub fn wrote(path: &Path, what: &str) {
    crate::stderr::line(&format!("plot written to {}: {what}", path.display()));
}

/// A failure to draw into `path`: an unknown format is a usage error, a file that cannot be
/// written [`CliError::Write`] naming the file that failed (exit 2, as for `--out`),
/// anything else [`CliError::Plot`] naming the path.
pub fn plot_error(e: PlotError, path: &Path) -> CliError {
    match e {
        PlotError::UnknownFormat { .. } => CliError::Usage(format!("--plot: {e}")),
        PlotError::Io {
            path: target,
            file,
            source,
        } => CliError::Write {
            path: file.display().to_string(),
            target: (file != target).then(|| target.display().to_string()),
            source,
        },
        other => CliError::Plot(format!("--plot {}: {other}", path.display())),
    }
}

/// The orbit over one period at [`ORBIT_SAMPLES`] instants: the times and, per state, the
/// values (`t` in `[0, T)`).
pub fn sample_orbit(orbit: &Orbit) -> (Vec<f64>, Vec<Vec<f64>>) {
    sample_orbit_from(orbit, 0.0, ORBIT_SAMPLES)
}

/// The orbit at `m` instants from `t0` over one period (`[t0, t0 + T)`).
pub fn sample_orbit_from(orbit: &Orbit, t0: f64, m: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let m = m.max(2);
    let dt = orbit.period() / m as f64;
    let times: Vec<f64> = (0..m).map(|j| t0 + j as f64 * dt).collect();
    let values = (0..orbit.dim())
        .map(|i| times.iter().map(|&t| orbit.eval(i, t, 0)).collect())
        .collect();
    (times, values)
}

/// `hb solve --plot`: every state of `system` over one period, and the phase plane of the
/// first two.
pub fn solve_figures(system: &str, orbit: &Orbit, names: &[String]) -> Vec<Figure> {
    let (times, values) = sample_orbit(orbit);
    let states: Vec<(String, Vec<f64>)> = names.iter().cloned().zip(values).collect();
    plot::orbit_figures(system, &times, &states)
}

/// Renders [`solve_figures`] of `solution` of `system` into `path` (`hb solve --plot`,
/// `hb target --plot`).
pub fn render_solution(system: &str, solution: &HbSolution, path: &Path) -> Result<(), CliError> {
    let figures = solve_figures(system, &solution.orbit, &solution.state_names);
    render(&figures, (1, 2), path, (1400, 600))
}
