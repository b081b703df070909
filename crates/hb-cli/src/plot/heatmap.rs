//! Heat maps: values on a grid of two parameters drawn as coloured cells (plotters
//! [`Rectangle`]s) with a colour-scale legend beside them. Cells whose value is not finite
//! (a point that did not converge, a row another shard computed) are grey.
//!
//! Written through the same path as [`super::render`]: format by extension, size checks, the
//! embedded font, a temporary file renamed into place.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{axes, axis_range, backend_err, drawable, tick_label, Metrics, FAMILY};
use super::{write_image, Drawing, PlotError};

/// A grid of values over two parameters.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HeatMap {
    /// Caption above the map (may be empty).
    pub title: String,
    /// Description of the horizontal axis (the parameter of `x`).
    pub x_label: String,
    /// Description of the vertical axis (the parameter of `y`).
    pub y_label: String,
    /// Description of the colour scale (the value drawn).
    pub value_label: String,
    /// The cell centres along the horizontal axis (ascending or descending).
    pub x: Vec<f64>,
    /// The cell centres along the vertical axis (ascending or descending).
    pub y: Vec<f64>,
    /// `values[j][i]` at `(x[i], y[j])`; missing entries and non-finite values are grey.
    pub values: Vec<Vec<f64>>,
}

/// Renders `map` into `path` (`.svg` or `.png`), an image of `size = (width, height)` pixels,
/// with the rules of [`super::render`].
pub fn render_heatmap(map: &HeatMap, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    write_image(map, path, size)
}

impl Drawing for HeatMap {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        draw_heatmap(root, self)
    }
}

/// The grey of cells without a value.
const MISSING: RGBColor = RGBColor(190, 190, 190);

/// Viridis at nine evenly spaced stops.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The colour of `t` in `[0, 1]` (clamped) on the viridis scale.
pub(super) fn colour(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (VIRIDIS.len() - 1) as f64;
    let i = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + f * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The cell edges around centres `c`: midpoints between neighbours, half a spacing beyond
/// the ends (a single centre gets a cell of width 1, or 20% of its magnitude).
pub(super) fn edges(c: &[f64]) -> Vec<f64> {
    match c {
        [] => Vec::new(),
        [v] => {
            let half = if v.abs() > 1e-12 { 0.1 * v.abs() } else { 0.5 };
            vec![v - half, v + half]
        }
        _ => {
            let n = c.len();
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

fn draw_heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &HeatMap,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(backend_err)?;
    let (w, h) = root.dim_in_pixel();
    let bar_w = (w / 6).max(90);
    if w <= bar_w + 80 || h < 80 {
        return Ok(());
    }
    let (main, bar) = root.split_horizontally(w - bar_w);
    let m = Metrics::for_cell(w - bar_w, h);

    let (xe, ye) = (edges(&map.x), edges(&map.y));
    let (x0, x1) = axis_range(xe.iter().copied(), 0.0);
    let (y0, y1) = axis_range(ye.iter().copied(), 0.0);
    let finite = map
        .values
        .iter()
        .flatten()
        .copied()
        .filter(|&v| drawable(v));
    let (v0, v1) = axis_range(finite, 0.0);
    let any_missing = map.y.len() > map.values.len()
        || map
            .values
            .iter()
            .take(map.y.len())
            .any(|row| row.len() < map.x.len() || row.iter().any(|&v| !drawable(v)));

    let mut chart = axes(
        &main,
        &m,
        &map.title,
        (&map.x_label, &map.y_label),
        ((x0, x1), (y0, y1)),
        false,
    )?;

    let span = v1 - v0;
    let mut cells = Vec::with_capacity(map.x.len() * map.y.len());
    for (j, yw) in ye.windows(2).enumerate() {
        for (i, xw) in xe.windows(2).enumerate() {
            if !xw.iter().chain(yw).all(|&e| drawable(e)) {
                continue;
            }
            let v = map
                .values
                .get(j)
                .and_then(|row| row.get(i))
                .copied()
                .unwrap_or(f64::NAN);
            let c = if drawable(v) {
                colour((v - v0) / span)
            } else {
                MISSING
            };
            cells.push(Rectangle::new([(xw[0], yw[0]), (xw[1], yw[1])], c.filled()));
        }
    }
    chart.draw_series(cells).map_err(backend_err)?;

    draw_scale(&bar, &m, !map.title.is_empty(), (v0, v1), map, any_missing)
}

/// The colour scale: a vertical bar from `v0` (bottom) to `v1` (top) with ticks on its
/// right, and a grey swatch when some cells have no value.
fn draw_scale<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    m: &Metrics,
    captioned: bool,
    (v0, v1): (f64, f64),
    map: &HeatMap,
    any_missing: bool,
) -> Result<(), PlotError> {
    // Line the bar up with the plotting area of the map: below the caption, above the x
    // labels.
    let top = m.margin + if captioned { (m.title * 1.6) as u32 } else { 0 };
    let swatch = if any_missing {
        (m.tick * 2.5) as u32
    } else {
        0
    };
    let (bw, _) = bar.dim_in_pixel();
    // The bar itself is about 30 pixels wide; the rest holds its ticks and label.
    let labels = bw.saturating_sub(2 * m.margin + 30).max(20);
    let mut builder = ChartBuilder::on(bar);
    builder
        .margin_top(top)
        .margin_bottom(m.margin + m.x_area + swatch)
        .margin_left(m.margin)
        .margin_right(m.margin)
        .right_y_label_area_size(labels);
    let mut chart = builder
        .build_cartesian_2d(0.0..1.0, v0..v1)
        .map_err(backend_err)?;
    let (_, bh) = bar.dim_in_pixel();
    let n_ticks = (bh / 60).clamp(2, 10) as usize;
    let (step, mag) = ((v1 - v0) / n_ticks as f64, v0.abs().max(v1.abs()));
    let fmt = |v: &f64| tick_label(*v, step, mag);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(n_ticks)
        .y_desc(&map.value_label)
        .label_style((FAMILY, m.tick))
        .axis_desc_style((FAMILY, m.desc))
        .y_label_formatter(&fmt)
        .draw()
        .map_err(backend_err)?;
    const STEPS: usize = 128;
    let dv = (v1 - v0) / STEPS as f64;
    chart
        .draw_series((0..STEPS).map(|k| {
            let lo = v0 + k as f64 * dv;
            let c = colour((k as f64 + 0.5) / STEPS as f64);
            Rectangle::new([(0.0, lo), (1.0, lo + dv)], c.filled())
        }))
        .map_err(backend_err)?;
    if any_missing {
        let (_, h) = bar.dim_in_pixel();
        let size = m.tick as i32;
        let (x, y) = (
            m.margin as i32,
            h as i32 - (m.margin + swatch) as i32 + size / 2,
        );
        bar.draw(&Rectangle::new(
            [(x, y), (x + size, y + size)],
            MISSING.filled(),
        ))
        .map_err(backend_err)?;
        bar.draw(&Text::new(
            "not converged",
            (x + size + 4, y),
            (FAMILY, m.tick).into_font(),
        ))
        .map_err(backend_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_surround_the_centres() {
        assert_eq!(edges(&[]), Vec::<f64>::new());
        assert_eq!(edges(&[1.0, 2.0, 3.0]), vec![0.5, 1.5, 2.5, 3.5]);
        assert_eq!(edges(&[2.0]), vec![1.8, 2.2]);
        assert_eq!(edges(&[0.0]), vec![-0.5, 0.5]);
    }

    #[test]
    fn the_scale_runs_from_purple_to_yellow() {
        assert_eq!(colour(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour(2.0), colour(1.0));
        assert_eq!(colour(f64::NAN), colour(0.0));
    }

    #[test]
    fn heat_maps_render_with_missing_cells() {
        let dir = std::env::temp_dir().join(format!("hb-heatmap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let map = HeatMap {
            title: "v_net".into(),
            x_label: "Omega".into(),
            y_label: "A".into(),
            value_label: "v_net".into(),
            x: vec![0.5, 1.0, 1.5],
            y: vec![1.0, 2.0],
            values: vec![vec![0.1, f64::NAN, 0.3], vec![0.4, 0.5]],
        };
        for name in ["map.svg", "map.png"] {
            let path = dir.join(name);
            render_heatmap(&map, &path, (600, 400)).unwrap();
            assert!(std::fs::metadata(&path).unwrap().len() > 100);
        }
        let svg = std::fs::read_to_string(dir.join("map.svg")).unwrap();
        assert!(svg.contains("not converged") && svg.contains("Omega"));
        // Degenerate inputs draw without panicking.
        for m in [
            HeatMap::default(),
            HeatMap {
                x: vec![1.0],
                y: vec![f64::NAN],
                values: vec![vec![f64::INFINITY]],
                ..HeatMap::default()
            },
        ] {
            render_heatmap(&m, &dir.join("empty.svg"), (300, 200)).unwrap();
        }
        assert!(render_heatmap(&map, &dir.join("map.pdf"), (600, 400)).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
