//! A small plotting layer for the `hb` commands.
//!
//! The types here are plain data (no hb-core types): a command builds one or
//! more [`Figure`]s — usually through the builders [`orbit_figures`],
//! [`branch_figure`], [`time_figures`] and [`phase_overlay`] — and hands them
//! to [`render`], which lays them out on a grid and writes an SVG or PNG file
//! chosen by the file extension.
//!
//! Robustness rules, applied on every path:
//! - non-finite points (NaN, ±inf, and magnitudes above 1e300) are never
//!   drawn; a line is broken at them;
//! - empty series and empty figures render as empty axes;
//! - an axis whose values are all equal is padded so it has a visible range;
//! - the output is written to a temporary file in the target directory and
//!   renamed into place, so a failure never leaves a torn plot behind.
//!
//! Text is rendered with DejaVu Sans, embedded in the binary and registered
//! with plotters' `ab_glyph` font table, so no system font is looked up at run
//! time (PNG and SVG layouts are identical on every machine).

mod builders;
mod draw;
pub mod heatmap;
#[cfg(test)]
mod tests;

pub use builders::{branch_figure, orbit_figures, phase_overlay, time_figures};

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, DrawingBackend, IntoDrawingArea, SVGBackend};

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// A continuous line through the points.
    #[default]
    Solid,
    /// A dashed line through the points.
    Dashed,
    /// A filled dot at every point, no connecting line.
    Markers,
}

/// One curve of a [`Figure`]: `y[i]` against `x[i]`.
///
/// If `x` and `y` differ in length the extra values of the longer one are
/// ignored. Points where either coordinate is not finite (or exceeds 1e300 in
/// magnitude) are skipped and the line is broken there.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; an empty label adds no legend entry.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Solid, dashed or markers.
    pub style: LineStyle,
    /// Index into a fixed 10-colour palette (wraps around).
    pub color: usize,
}

/// A labelled point drawn on top of the series, e.g. a fold or a bifurcation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Marker {
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
    /// Text drawn next to the point (may be empty).
    pub label: String,
}

/// One set of axes with its series and markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Caption above the axes (may be empty).
    pub title: String,
    /// Description of the horizontal axis.
    pub x_label: String,
    /// Description of the vertical axis.
    pub y_label: String,
    /// The curves, drawn in order.
    pub series: Vec<Series>,
    /// Labelled points drawn above the curves.
    pub markers: Vec<Marker>,
}

/// Errors from [`render`].
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output path's extension is not one that can be rendered.
    #[error("cannot plot to `{path}`: {} (accepted: .svg, .png)", describe_extension(.extension))]
    UnknownFormat {
        /// The offending path.
        path: PathBuf,
        /// The extension found (empty when there is none).
        extension: String,
    },
    /// The requested image size is outside the supported range.
    #[error(
        "invalid plot size {width}x{height}: each side must be between {MIN_SIDE} and {MAX_SIDE} pixels"
    )]
    InvalidSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
    },
    /// Writing the plot file (or its temporary file, or renaming it into place) failed.
    #[error("cannot write `{}` (for the plot `{}`): {source}", .file.display(), .path.display())]
    Io {
        /// The destination path that could not be written.
        path: PathBuf,
        /// The file that failed: the temporary file beside `path`, or `path` itself.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The drawing library reported an error.
    #[error("plot rendering failed: {0}")]
    Backend(String),
}

fn describe_extension(ext: &str) -> String {
    if ext.is_empty() {
        "the file name has no extension".to_owned()
    } else {
        format!("unknown image format `.{ext}`")
    }
}

/// Smallest accepted image side, in pixels.
pub const MIN_SIDE: u32 = 64;
/// Largest accepted image side, in pixels.
pub const MAX_SIDE: u32 = 8192;
/// Largest grid side used by [`render`]: at most this many rows and columns.
pub const MAX_GRID: usize = 256;

/// Output formats chosen by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Svg,
    Png,
}

fn format_of(path: &Path) -> Result<Format, PlotError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    match ext.to_ascii_lowercase().as_str() {
        "svg" => Ok(Format::Svg),
        "png" => Ok(Format::Png),
        _ => Err(PlotError::UnknownFormat {
            path: path.to_path_buf(),
            extension: ext,
        }),
    }
}

/// Render `figures` on a `layout = (rows, cols)` grid into `path`, an image
/// of `size = (width, height)` pixels.
///
/// The format follows the extension of `path` (case-insensitive): `.svg` or
/// `.png`; anything else is [`PlotError::UnknownFormat`]. Figures fill the
/// grid row by row. A zero in `layout` counts as 1, and when the grid has
/// fewer cells than there are figures, rows are added until all fit (up to
/// [`MAX_GRID`] rows and columns; figures beyond that are not drawn). A cell
/// too small for axes stays blank, and no figures gives a blank white image.
///
/// The image is written to a temporary file beside `path` and renamed into
/// place, so an existing file at `path` is replaced only by a complete plot.
pub fn render(
    figures: &[Figure],
    layout: (usize, usize),
    path: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    let layout = fit_layout(layout, figures.len());
    write_image(&Grid { figures, layout }, path, size)
}

/// Something drawn over a whole image: the figure grid of [`render`], or a heat map.
trait Drawing {
    /// Draws onto `root` (any backend).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

/// Figures on a grid, as [`render`] lays them out.
struct Grid<'a> {
    figures: &'a [Figure],
    layout: (usize, usize),
}

impl Drawing for Grid<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        draw::draw_grid(root, self.figures, self.layout)
    }
}

/// Checks the format and size, draws `drawing` into a temporary file beside `path` and
/// renames it into place (removing the temporary file on failure).
fn write_image(drawing: &impl Drawing, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let format = format_of(path)?;
    let (width, height) = size;
    if !(MIN_SIDE..=MAX_SIDE).contains(&width) || !(MIN_SIDE..=MAX_SIDE).contains(&height) {
        return Err(PlotError::InvalidSize { width, height });
    }
    draw::ensure_font()?;
    let tmp = temp_path(path, format);
    let result = match format {
        Format::Svg => render_svg(drawing, &tmp, path, size),
        Format::Png => render_png(drawing, &tmp, path, size),
    }
    .and_then(|()| {
        fs::rename(&tmp, path).map_err(|source| PlotError::Io {
            path: path.to_path_buf(),
            file: path.to_path_buf(),
            source,
        })
    });
    if result.is_err() {
        // Best effort: the temporary file may not exist at all.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Grid with at least one row and column and at least `n` cells, capped at
/// [`MAX_GRID`] on each side.
fn fit_layout((rows, cols): (usize, usize), n: usize) -> (usize, usize) {
    let cols = cols.clamp(1, MAX_GRID);
    let needed = n.div_ceil(cols);
    (rows.max(needed).clamp(1, MAX_GRID), cols)
}

/// A unique sibling of `path`, hidden, keeping the real extension last
/// (the PNG encoder picks its format from the extension).
fn temp_path(path: &Path, format: Format) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".to_owned());
    let ext = match format {
        Format::Svg => "svg",
        Format::Png => "png",
    };
    let tmp_name = format!(".{name}.{}.{n}.tmp.{ext}", std::process::id());
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp_name),
        _ => PathBuf::from(tmp_name),
    }
}

/// Errors name the destination the user asked for and the temporary file that failed.
fn io_err<'p>(tmp: &'p Path, path: &'p Path) -> impl FnOnce(std::io::Error) -> PlotError + 'p {
    move |source| PlotError::Io {
        path: path.to_path_buf(),
        file: tmp.to_path_buf(),
        source,
    }
}

fn render_svg(
    drawing: &impl Drawing,
    tmp: &Path,
    dest: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        drawing.draw(&root)?;
        root.present().map_err(draw::backend_err)?;
    }
    let mut file = File::create(tmp).map_err(io_err(tmp, dest))?;
    file.write_all(svg.as_bytes()).map_err(io_err(tmp, dest))?;
    file.sync_all().map_err(io_err(tmp, dest))
}

fn render_png(
    drawing: &impl Drawing,
    tmp: &Path,
    dest: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    // Create the file first so that an unwritable directory is reported as
    // an I/O error on the right path rather than as an encoder error.
    File::create(tmp).map_err(io_err(tmp, dest))?;
    {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        drawing.draw(&root)?;
        root.present().map_err(draw::backend_err)?;
    }
    File::open(tmp)
        .and_then(|f| f.sync_all())
        .map_err(io_err(tmp, dest))
}
