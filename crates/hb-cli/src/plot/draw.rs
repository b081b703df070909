//! Drawing [`Figure`]s onto any plotters backend.

use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::register_font;

use super::{Figure, LineStyle, PlotError, Series};

/// DejaVu Sans (Bitstream Vera licence, see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Font family used for every text element; registered in [`ensure_font`].
pub(super) const FAMILY: &str = "sans-serif";

/// Values beyond this magnitude are treated like non-finite ones (skipped),
/// so axis spans stay finite and pixel mapping cannot overflow in plotters.
const HUGE: f64 = 1e300;

/// Whether `v` can be drawn.
pub(super) fn drawable(v: f64) -> bool {
    v.is_finite() && v.abs() <= HUGE
}

/// The "tab10" palette.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Register the embedded font with plotters' `ab_glyph` font table (once per
/// process). Text layout needs it for SVG output as well as PNG.
pub(super) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        ["sans-serif", "serif", "monospace"]
            .iter()
            .all(|name| register_font(name, FontStyle::Normal, FONT).is_ok())
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Backend(
            "the embedded DejaVu Sans font could not be loaded".to_owned(),
        ))
    }
}

/// Convert any plotters drawing error into a [`PlotError::Backend`].
pub(super) fn backend_err<E: std::error::Error + Send + Sync>(
    e: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Backend(e.to_string())
}

/// Fill `root` white and draw `figures` row by row on a `layout` grid that
/// has at least `figures.len()` cells.
pub(super) fn draw_grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figures: &[Figure],
    layout: (usize, usize),
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(backend_err)?;
    let cells = root.split_evenly(layout);
    for (figure, cell) in figures.iter().zip(cells.iter()) {
        draw_figure(cell, figure)?;
    }
    Ok(())
}

/// Pixel sizes derived from the cell size, so small grid cells stay legible.
pub(super) struct Metrics {
    pub(super) title: f64,
    pub(super) desc: f64,
    pub(super) tick: f64,
    pub(super) margin: u32,
    pub(super) x_area: u32,
    pub(super) y_area: u32,
    pub(super) stroke: u32,
    pub(super) dot: u32,
}

impl Metrics {
    pub(super) fn for_cell(w: u32, h: u32) -> Self {
        // Geometric mean, so wide-but-short cells (stacked time histories)
        // do not get tiny text; bounded by the short side for tall or wide
        // extremes.
        let short = f64::from(w.min(h));
        let side = (f64::from(w) * f64::from(h)).sqrt().min(1.6 * short);
        let title = (side / 26.0).clamp(9.0, 24.0);
        let tick = (title * 0.68).max(8.0);
        let desc = (title * 0.8).max(8.0);
        Self {
            title,
            desc,
            tick,
            margin: (short / 40.0).clamp(3.0, 18.0) as u32,
            x_area: (tick * 2.2 + desc * 1.2) as u32,
            y_area: (tick * 3.8 + desc * 1.3) as u32,
            stroke: if short >= 300.0 { 2 } else { 1 },
            dot: if short >= 300.0 { 3 } else { 2 },
        }
    }
}

/// The maximal runs of consecutive points with both coordinates drawable.
pub(super) fn finite_runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut current = Vec::new();
    for (&px, &py) in x.iter().zip(y) {
        if drawable(px) && drawable(py) {
            current.push((px, py));
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// A range covering all drawable `values`, widened by `margin` (a fraction
/// of the span) on each side. No drawable values gives `0..1`; all values
/// (nearly) equal gives a range padded around that value.
pub(super) fn axis_range(values: impl Iterator<Item = f64>, margin: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values.filter(|&v| drawable(v)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span <= scale * 1e-9 || span < f64::MIN_POSITIVE * 1e6 {
        let mid = 0.5 * (lo + hi);
        let pad = if mid.abs() > 1e-200 {
            mid.abs() * 0.1
        } else {
            1.0
        };
        return (mid - pad, mid + pad);
    }
    (lo - span * margin, hi + span * margin)
}

/// A chart filling `area` over `x0..x1` by `y0..y1`, laid out by `m`, with `title` as its
/// caption (none if empty), its axes labelled `x_label` and `y_label`, and ticks spaced by the
/// area's size; `grid` draws the light grey mesh, otherwise there is none.
pub(super) fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    m: &Metrics,
    title: &str,
    (x_label, y_label): (&str, &str),
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
    grid: bool,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, PlotError> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(m.margin)
        .margin_right(m.margin + m.tick as u32)
        .x_label_area_size(m.x_area)
        .y_label_area_size(m.y_area);
    if !title.is_empty() {
        builder.caption(title, (FAMILY, m.title));
    }
    let mut chart = builder
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(backend_err)?;

    let (w, h) = area.dim_in_pixel();
    let n_ticks_x = (w / 90).clamp(2, 10) as usize;
    let n_ticks_y = (h / 60).clamp(2, 10) as usize;
    let (step_x, mag_x) = ((x1 - x0) / n_ticks_x as f64, x0.abs().max(x1.abs()));
    let (step_y, mag_y) = ((y1 - y0) / n_ticks_y as f64, y0.abs().max(y1.abs()));
    let fmt_x = |v: &f64| tick_label(*v, step_x, mag_x);
    let fmt_y = |v: &f64| tick_label(*v, step_y, mag_y);
    let mut mesh = chart.configure_mesh();
    if grid {
        mesh.bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(240, 240, 240));
    } else {
        mesh.disable_mesh();
    }
    mesh.x_labels(n_ticks_x)
        .y_labels(n_ticks_y)
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FAMILY, m.tick))
        .axis_desc_style((FAMILY, m.desc))
        .x_label_formatter(&fmt_x)
        .y_label_formatter(&fmt_y)
        .draw()
        .map_err(backend_err)?;
    Ok(chart)
}

fn draw_figure<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    figure: &Figure,
) -> Result<(), PlotError> {
    let (w, h) = cell.dim_in_pixel();
    let m = Metrics::for_cell(w, h);
    // Too small for axes and labels: leave the cell blank rather than let
    // the layout go negative.
    if w < m.y_area + 2 * m.margin + 20 || h < m.x_area + 2 * m.margin + m.title as u32 + 20 {
        return Ok(());
    }

    let xs = figure
        .series
        .iter()
        .flat_map(|s| {
            s.x.iter()
                .zip(&s.y)
                .filter(|p| drawable(*p.1))
                .map(|p| *p.0)
        })
        .chain(
            figure
                .markers
                .iter()
                .filter(|mk| drawable(mk.y))
                .map(|mk| mk.x),
        );
    let ys = figure
        .series
        .iter()
        .flat_map(|s| {
            s.x.iter()
                .zip(&s.y)
                .filter(|p| drawable(*p.0))
                .map(|p| *p.1)
        })
        .chain(
            figure
                .markers
                .iter()
                .filter(|mk| drawable(mk.x))
                .map(|mk| mk.y),
        );
    let (x0, x1) = axis_range(xs, 0.02);
    let (y0, y1) = axis_range(ys, 0.06);

    let mut chart = axes(
        cell,
        &m,
        &figure.title,
        (&figure.x_label, &figure.y_label),
        ((x0, x1), (y0, y1)),
        true,
    )?;

    let mut any_label = false;
    for series in &figure.series {
        any_label |= draw_series(&mut chart, series, &m)?;
    }

    let text_style = TextStyle::from((FAMILY, m.tick).into_font()).color(&BLACK);
    let x_mid = 0.5 * (x0 + x1);
    for mk in &figure.markers {
        if !(drawable(mk.x) && drawable(mk.y)) {
            continue;
        }
        let r = m.dot as i32 + 2;
        let text_w = cell
            .estimate_text_size(&mk.label, &text_style)
            .map_err(backend_err)?
            .0 as i32;
        // Put the label on the side of the point facing the plot centre so
        // it stays inside the axes.
        let dx = if mk.x > x_mid {
            -(text_w + r + 2)
        } else {
            r + 2
        };
        let dy = -(r + m.tick as i32);
        let element = EmptyElement::at((mk.x, mk.y))
            + TriangleMarker::new((0, 0), r, BLACK.filled())
            + Text::new(mk.label.clone(), (dx, dy), text_style.clone());
        chart
            .draw_series(std::iter::once(element))
            .map_err(backend_err)?;
    }

    if any_label {
        chart
            .configure_series_labels()
            .label_font((FAMILY, m.tick))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(backend_err)?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draw one series (all its finite runs); returns whether it added a legend
/// entry.
fn draw_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    series: &Series,
    m: &Metrics,
) -> Result<bool, PlotError> {
    let color = PALETTE[series.color % PALETTE.len()];
    let stroke = color.stroke_width(m.stroke);
    let dot = m.dot;
    let dash = (4 * m.stroke + 2) as i32;
    let gap = (2 * m.stroke + 2) as i32;
    let runs = finite_runs(&series.x, &series.y);

    // Every run is drawn on its own; the legend hangs off the first draw
    // call, which is an empty one when the series has no finite point.
    let mut first = true;
    let labelled = !series.label.is_empty();
    let draw_run = |chart: &mut Chart<'_, DB>, run: &[(f64, f64)], first: bool| {
        let anno = match series.style {
            LineStyle::Markers => chart.draw_series(
                run.iter()
                    .map(|&p| Circle::new(p, dot, color.filled()))
                    .collect::<Vec<_>>(),
            ),
            _ if run.len() == 1 => {
                chart.draw_series(std::iter::once(Circle::new(run[0], dot, color.filled())))
            }
            LineStyle::Solid => chart.draw_series(LineSeries::new(run.to_vec(), stroke)),
            LineStyle::Dashed => {
                chart.draw_series(DashedLineSeries::new(run.to_vec(), dash, gap, stroke))
            }
        }
        .map_err(backend_err)?;
        if first && labelled {
            anno.label(series.label.clone());
            match series.style {
                LineStyle::Solid => {
                    anno.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], stroke));
                }
                LineStyle::Dashed => {
                    anno.legend(move |(x, y)| {
                        DashedPathElement::new(vec![(x, y), (x + 20, y)], 5, 3, stroke)
                    });
                }
                LineStyle::Markers => {
                    anno.legend(move |(x, y)| Circle::new((x + 10, y), dot, color.filled()));
                }
            }
        }
        Ok::<(), PlotError>(())
    };
    if runs.is_empty() {
        draw_run(chart, &[], true)?;
    }
    for run in &runs {
        draw_run(chart, run, first)?;
        first = false;
    }
    Ok(labelled)
}

/// Tick text for value `v` on an axis whose ticks are about `step` apart
/// and whose values reach magnitude `mag`: just enough digits to tell
/// neighbouring ticks apart, scientific notation for very large or small
/// magnitudes, no trailing zeros.
pub(super) fn tick_label(v: f64, step: f64, mag: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let step = if step.is_finite() && step > 0.0 {
        step
    } else {
        1.0
    };
    // Snap values that are zero up to rounding noise.
    if v.abs() < step * 1e-6 {
        return "0".to_owned();
    }
    if !(1e-3..1e5).contains(&mag) {
        let decimals = ((v.abs() / step).log10().floor() as i64 + 1).clamp(0, 10) as usize;
        let s = format!("{v:.decimals$e}");
        return match s.split_once('e') {
            Some((mant, exp)) => format!("{}e{exp}", trim_zeros(mant)),
            None => s,
        };
    }
    let decimals = (-step.log10()).ceil().clamp(0.0, 12.0) as usize;
    match trim_zeros(&format!("{v:.decimals$}")) {
        "-0" => "0".to_owned(),
        t => t.to_owned(),
    }
}

/// `1.500` -> `1.5`, `2.000` -> `2`; strings without a point are untouched.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}
