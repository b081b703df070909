//! Pure functions turning command results (plain vectors) into [`Figure`]s.

use super::{Figure, LineStyle, Marker, Series};

/// Figures for one periodic orbit of the system named `system` (named in the titles).
///
/// `time` holds the sample instants over one period and `states` the
/// `(name, samples)` of each state at those instants. Returns
/// 1. every state against `t` in one figure, and
/// 2. when there are at least two states, the phase plane of the first
///    state (horizontal) against the second (vertical), closed into a loop.
pub fn orbit_figures(system: &str, time: &[f64], states: &[(String, Vec<f64>)]) -> Vec<Figure> {
    let mut figures = vec![Figure {
        title: format!("{system}: periodic orbit (one period)"),
        x_label: "t".to_owned(),
        y_label: "state".to_owned(),
        series: states_vs_time(time, states),
        markers: Vec::new(),
    }];
    if let [(x_name, x), (y_name, y), ..] = states {
        let (x, y) = closed_loop(x, y);
        figures.push(Figure {
            title: format!("{system}: phase plane ({x_name}, {y_name})"),
            x_label: x_name.clone(),
            y_label: y_name.clone(),
            series: vec![Series {
                label: "orbit".to_owned(),
                x,
                y,
                style: LineStyle::Solid,
                color: 0,
            }],
            markers: Vec::new(),
        });
    }
    figures
}

/// A continuation branch: amplitude against the parameter `param_name`.
///
/// `points` are `(parameter, amplitude, stable)` in branch order. Stable
/// stretches are solid, unstable ones dashed; a new series starts at every
/// change of stability and begins at the last point of the previous one, so
/// the curve stays connected. Only the first stable and first unstable
/// stretch carry a legend label. `events` are `(label, parameter,
/// amplitude)`, e.g. folds, drawn as labelled markers.
pub fn branch_figure(
    param_name: &str,
    points: &[(f64, f64, bool)],
    events: &[(String, f64, f64)],
) -> Figure {
    let mut series: Vec<Series> = Vec::new();
    let mut labelled_stable = false;
    let mut labelled_unstable = false;
    let mut prev: Option<(f64, f64, bool)> = None;
    for &(p, a, stable) in points {
        let continues = prev.is_some_and(|(_, _, s)| s == stable);
        match series.last_mut() {
            Some(current) if continues => {
                current.x.push(p);
                current.y.push(a);
            }
            _ => {
                let label = if stable && !labelled_stable {
                    labelled_stable = true;
                    "stable"
                } else if !stable && !labelled_unstable {
                    labelled_unstable = true;
                    "unstable"
                } else {
                    ""
                };
                let (mut x, mut y) = (Vec::new(), Vec::new());
                if let Some((pp, pa, _)) = prev {
                    x.push(pp);
                    y.push(pa);
                }
                x.push(p);
                y.push(a);
                series.push(Series {
                    label: label.to_owned(),
                    x,
                    y,
                    style: if stable {
                        LineStyle::Solid
                    } else {
                        LineStyle::Dashed
                    },
                    color: 0,
                });
            }
        }
        prev = Some((p, a, stable));
    }
    Figure {
        title: format!("Branch in {param_name}"),
        x_label: param_name.to_owned(),
        y_label: "amplitude".to_owned(),
        series,
        markers: events
            .iter()
            .map(|(label, x, y)| Marker {
                x: *x,
                y: *y,
                label: label.clone(),
            })
            .collect(),
    }
}

/// Time histories of a simulation: one figure per state (`name` against
/// `t`), meant to be stacked with layout `(figures.len(), 1)` since states
/// may have very different scales.
pub fn time_figures(t: &[f64], states: &[(String, Vec<f64>)]) -> Vec<Figure> {
    states
        .iter()
        .enumerate()
        .map(|(i, (name, values))| Figure {
            title: format!("{name}(t)"),
            x_label: "t".to_owned(),
            y_label: name.clone(),
            series: vec![Series {
                label: name.clone(),
                x: t.to_vec(),
                y: values.clone(),
                style: LineStyle::Solid,
                color: i,
            }],
            markers: Vec::new(),
        })
        .collect()
}

/// A simulated trajectory (dashed, grey) converging onto a harmonic-balance
/// orbit (solid), in the phase plane.
///
/// `transient` and `orbit` are `(horizontal, vertical)` coordinate vectors;
/// `labels` are the `(horizontal, vertical)` axis names. The orbit is closed
/// into a loop and the start of the transient is marked.
pub fn phase_overlay(
    transient: (Vec<f64>, Vec<f64>),
    orbit: (Vec<f64>, Vec<f64>),
    labels: (&str, &str),
) -> Figure {
    let (ox, oy) = closed_loop(&orbit.0, &orbit.1);
    let start = transient
        .0
        .iter()
        .zip(&transient.1)
        .find(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(&x, &y)| Marker {
            x,
            y,
            label: "start".to_owned(),
        });
    Figure {
        title: "Simulation converging to the HB orbit".to_owned(),
        x_label: labels.0.to_owned(),
        y_label: labels.1.to_owned(),
        series: vec![
            Series {
                label: "simulation".to_owned(),
                x: transient.0,
                y: transient.1,
                style: LineStyle::Dashed,
                color: 7,
            },
            Series {
                label: "HB orbit".to_owned(),
                x: ox,
                y: oy,
                style: LineStyle::Solid,
                color: 3,
            },
        ],
        markers: start.into_iter().collect(),
    }
}

/// One solid series per state, against `time`, in palette order.
fn states_vs_time(time: &[f64], states: &[(String, Vec<f64>)]) -> Vec<Series> {
    states
        .iter()
        .enumerate()
        .map(|(i, (name, values))| Series {
            label: name.clone(),
            x: time.to_vec(),
            y: values.clone(),
            style: LineStyle::Solid,
            color: i,
        })
        .collect()
}

/// `(x, y)` truncated to a common length with the first point appended, so
/// a periodic orbit sampled over `[0, T)` is drawn as a closed curve.
fn closed_loop(x: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(y.len());
    let mut xs = x[..n].to_vec();
    let mut ys = y[..n].to_vec();
    if n >= 2 {
        xs.push(x[0]);
        ys.push(y[0]);
    }
    (xs, ys)
}
