//! Tests of the plotting layer: every builder rendered to SVG and PNG, plus
//! degenerate inputs and error paths.

use std::f64::consts::PI;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use super::draw::{axis_range, finite_runs, tick_label};
use super::*;

/// A fresh, empty directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        static N: AtomicU64 = AtomicU64::new(0);
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let dir = std::env::temp_dir().join(format!(
            "hb-plot-test-{name}-{}-{nanos}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        fs::create_dir_all(&dir).expect("create temp dir");
        Self(dir)
    }

    fn join(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }

    fn entries(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(&self.0)
            .expect("read temp dir")
            .map(|e| {
                e.expect("dir entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        names.sort();
        names
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// Width and height from the IHDR chunk of a PNG file.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 24, "PNG too short");
    assert_eq!(bytes[..8], PNG_SIGNATURE, "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// Render to `name.svg` and `name.png` in `dir`, check both files, and
/// return the SVG text.
fn render_both(
    dir: &TempDir,
    name: &str,
    figures: &[Figure],
    layout: (usize, usize),
    size: (u32, u32),
) -> String {
    let svg_path = dir.join(&format!("{name}.svg"));
    render(figures, layout, &svg_path, size).expect("render svg");
    let svg = fs::read_to_string(&svg_path).expect("read svg");
    assert!(svg.contains("<svg"), "no <svg in output");
    assert!(svg.contains(&format!("width=\"{}\"", size.0)));

    let png_path = dir.join(&format!("{name}.png"));
    render(figures, layout, &png_path, size).expect("render png");
    let png = fs::read(&png_path).expect("read png");
    assert_eq!(png_size(&png), size);
    svg
}

fn orbit_data(n: usize) -> (Vec<f64>, Vec<(String, Vec<f64>)>) {
    let period = 2.0 * PI;
    let t: Vec<f64> = (0..n).map(|i| period * i as f64 / n as f64).collect();
    let x: Vec<f64> = t
        .iter()
        .map(|t| 2.0 * t.cos() + 0.3 * (3.0 * t).cos())
        .collect();
    let v: Vec<f64> = t
        .iter()
        .map(|t| -2.0 * t.sin() - 0.9 * (3.0 * t).sin())
        .collect();
    (
        t,
        vec![("position".to_owned(), x), ("velocity".to_owned(), v)],
    )
}

/// An S-shaped response curve with two folds, at s ≈ 0.389 and s ≈ 0.611
/// (where dw/ds = 0): stable, unstable between the folds, stable again.
fn branch_data() -> Vec<(f64, f64, bool)> {
    let fold = |s: f64| 0.6 + 0.5 * PI * (2.0 * PI * s).cos();
    (0..120)
        .map(|i| {
            let s = i as f64 / 119.0;
            let w = 0.8 + 0.6 * s + 0.25 * (2.0 * PI * s).sin();
            (w, 0.2 + 2.0 * s, fold(s) > 0.0)
        })
        .collect()
}

#[test]
fn orbit_figures_render_svg_and_png() {
    let dir = TempDir::new("orbit");
    let (t, states) = orbit_data(200);
    let figs = orbit_figures("osc", &t, &states);
    assert_eq!(figs.len(), 2);
    assert_eq!(figs[1].x_label, "position");
    assert_eq!(figs[1].y_label, "velocity");
    // The phase-plane loop is closed.
    let s = &figs[1].series[0];
    assert_eq!(s.x.len(), 201);
    assert_eq!(s.x[0], s.x[200]);
    let svg = render_both(&dir, "orbit", &figs, (1, 2), (1000, 450));
    // The titles name the system.
    assert_eq!(figs[0].title, "osc: periodic orbit (one period)");
    for label in ["position", "velocity", "orbit", "osc: phase plane"] {
        assert!(svg.contains(label), "svg lacks {label}");
    }
    // Nothing but the two plots is left in the directory.
    assert_eq!(dir.entries(), vec!["orbit.png", "orbit.svg"]);
}

#[test]
fn branch_figure_splits_at_stability_changes() {
    let pts = [
        (0.0, 1.0, true),
        (1.0, 2.0, true),
        (2.0, 3.0, false),
        (3.0, 4.0, false),
        (4.0, 5.0, true),
        (5.0, 6.0, false),
    ];
    let fig = branch_figure("omega", &pts, &[("fold".to_owned(), 1.0, 2.0)]);
    let styles: Vec<LineStyle> = fig.series.iter().map(|s| s.style).collect();
    use LineStyle::{Dashed, Solid};
    assert_eq!(styles, vec![Solid, Dashed, Solid, Dashed]);
    let labels: Vec<&str> = fig.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, vec!["stable", "unstable", "", ""]);
    // Each new segment starts where the previous one ended.
    for pair in fig.series.windows(2) {
        assert_eq!(pair[0].x.last(), pair[1].x.first());
        assert_eq!(pair[0].y.last(), pair[1].y.first());
    }
    assert_eq!(fig.series[0].x, vec![0.0, 1.0]);
    assert_eq!(fig.series[1].x, vec![1.0, 2.0, 3.0]);
    assert_eq!(fig.series[3].x, vec![4.0, 5.0]);
    assert_eq!(fig.x_label, "omega");
    assert_eq!(fig.markers.len(), 1);
    assert_eq!(fig.markers[0].label, "fold");
}

#[test]
fn branch_figure_renders_svg_and_png() {
    let dir = TempDir::new("branch");
    let pts = branch_data();
    let fold1 = pts[46];
    let fold2 = pts[73];
    let events = vec![
        ("fold LP1".to_owned(), fold1.0, fold1.1),
        ("fold LP2".to_owned(), fold2.0, fold2.1),
    ];
    let fig = branch_figure("omega", &pts, &events);
    let svg = render_both(&dir, "branch", &[fig], (1, 1), (800, 600));
    for label in [
        "stable",
        "unstable",
        "fold LP1",
        "fold LP2",
        "omega",
        "amplitude",
    ] {
        assert!(svg.contains(label), "svg lacks {label}");
    }
}

#[test]
fn time_figures_render_svg_and_png() {
    let dir = TempDir::new("time");
    let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.05).collect();
    let x: Vec<f64> = t.iter().map(|t| (-0.1 * t).exp() * t.cos()).collect();
    let v: Vec<f64> = t.iter().map(|t| 1e4 * (-0.1 * t).exp() * t.sin()).collect();
    let states = vec![("x".to_owned(), x), ("xdot".to_owned(), v)];
    let figs = time_figures(&t, &states);
    assert_eq!(figs.len(), 2);
    assert_eq!(figs[1].series[0].color, 1);
    let svg = render_both(&dir, "time", &figs, (figs.len(), 1), (800, 700));
    assert!(svg.contains("xdot(t)"));
}

#[test]
fn phase_overlay_renders_svg_and_png() {
    let dir = TempDir::new("overlay");
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.02).collect();
    let r: Vec<f64> = t.iter().map(|t| 2.0 - 1.8 * (-0.15 * t).exp()).collect();
    let tx: Vec<f64> = t.iter().zip(&r).map(|(t, r)| r * t.cos()).collect();
    let ty: Vec<f64> = t.iter().zip(&r).map(|(t, r)| -r * t.sin()).collect();
    let th: Vec<f64> = (0..100).map(|i| 2.0 * PI * i as f64 / 100.0).collect();
    let ox: Vec<f64> = th.iter().map(|t| 2.0 * t.cos()).collect();
    let oy: Vec<f64> = th.iter().map(|t| -2.0 * t.sin()).collect();
    let fig = phase_overlay((tx, ty), (ox, oy), ("x", "y"));
    assert_eq!(fig.series[0].style, LineStyle::Dashed);
    assert_eq!(fig.series[1].style, LineStyle::Solid);
    assert_eq!(fig.markers.len(), 1);
    let svg = render_both(&dir, "overlay", &[fig], (1, 1), (640, 640));
    for label in ["simulation", "HB orbit", "start"] {
        assert!(svg.contains(label), "svg lacks {label}");
    }
}

#[test]
fn degenerate_inputs_do_not_panic() {
    let dir = TempDir::new("degenerate");
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let series = |label: &str, x: Vec<f64>, y: Vec<f64>, style| Series {
        label: label.to_owned(),
        x,
        y,
        style,
        color: 99,
    };
    let figures = vec![
        Figure::default(),
        Figure {
            title: "empty series".to_owned(),
            series: vec![series("none", vec![], vec![], LineStyle::Solid)],
            ..Figure::default()
        },
        Figure {
            title: "all nan".to_owned(),
            series: vec![series("nan", vec![nan; 3], vec![nan; 3], LineStyle::Dashed)],
            markers: vec![Marker {
                x: nan,
                y: 1.0,
                label: "lost".to_owned(),
            }],
            ..Figure::default()
        },
        Figure {
            title: "gaps".to_owned(),
            series: vec![series(
                "gappy",
                vec![0.0, 1.0, nan, 3.0, 4.0, inf, 6.0],
                vec![0.0, 1.0, 2.0, -inf, 4.0, 5.0, 6.0],
                LineStyle::Solid,
            )],
            ..Figure::default()
        },
        Figure {
            title: "constant".to_owned(),
            series: vec![series(
                "flat",
                vec![2.0; 5],
                vec![7.5; 5],
                LineStyle::Markers,
            )],
            ..Figure::default()
        },
        Figure {
            title: "zeros, one point, mismatched".to_owned(),
            series: vec![
                series("zero", vec![0.0; 4], vec![0.0; 4], LineStyle::Dashed),
                series("single", vec![0.0], vec![0.0], LineStyle::Solid),
                series("short", vec![0.0, 1.0, 2.0], vec![0.0], LineStyle::Solid),
            ],
            ..Figure::default()
        },
        Figure {
            title: "huge and tiny".to_owned(),
            series: vec![
                series(
                    "huge",
                    vec![-1e308, 1e308],
                    vec![1e308, -1e308],
                    LineStyle::Solid,
                ),
                series(
                    "big",
                    vec![-1e300, 1e300],
                    vec![1e300, -1e300],
                    LineStyle::Markers,
                ),
                series(
                    "tiny",
                    vec![1e-310, 2e-310],
                    vec![0.0, 1e-320],
                    LineStyle::Dashed,
                ),
            ],
            ..Figure::default()
        },
    ];
    render_both(&dir, "degenerate", &figures, (3, 3), (900, 900));
    for (i, fig) in figures.iter().enumerate() {
        render_both(
            &dir,
            &format!("single{i}"),
            std::slice::from_ref(fig),
            (1, 1),
            (300, 200),
        );
    }
    // No figures: a blank image.
    render_both(&dir, "nothing", &[], (0, 0), (64, 64));
    // More figures than cells, and cells far too small for axes.
    let many = vec![figures[3].clone(); 60];
    render_both(&dir, "many", &many, (1, 1), (64, 64));
    render_both(&dir, "wide", &many, (1, 60), (2000, 100));
    render_both(
        &dir,
        "huge-grid",
        &many,
        (usize::MAX, usize::MAX),
        (200, 100),
    );

    // Builders with empty or malformed inputs.
    let empty_states: Vec<(String, Vec<f64>)> = Vec::new();
    let mut figs = orbit_figures("empty", &[], &empty_states);
    assert_eq!(figs.len(), 1);
    figs.extend(orbit_figures(
        "malformed",
        &[0.0, 1.0],
        &[("a".to_owned(), vec![nan, nan]), ("b".to_owned(), vec![])],
    ));
    figs.push(branch_figure("p", &[], &[]));
    figs.push(branch_figure(
        "p",
        &[(nan, 1.0, true), (1.0, nan, false), (2.0, 2.0, true)],
        &[("fold".to_owned(), nan, inf)],
    ));
    figs.extend(time_figures(&[], &[("x".to_owned(), vec![1.0, 2.0])]));
    figs.push(phase_overlay(
        (vec![], vec![]),
        (vec![nan], vec![]),
        ("", ""),
    ));
    render_both(&dir, "builders", &figs, (2, 4), (1200, 600));
}

#[test]
fn unknown_extension_is_an_error() {
    let dir = TempDir::new("ext");
    let fig = branch_figure("p", &[(0.0, 1.0, true), (1.0, 2.0, true)], &[]);
    for (file, ext) in [("plot.jpg", "jpg"), ("plot", ""), ("plot.svg.txt", "txt")] {
        let err = render(
            std::slice::from_ref(&fig),
            (1, 1),
            &dir.join(file),
            (200, 200),
        )
        .expect_err("must fail");
        match &err {
            PlotError::UnknownFormat { extension, .. } => assert_eq!(extension, ext),
            other => panic!("wrong error {other:?}"),
        }
        let msg = err.to_string();
        assert!(msg.contains(".svg") && msg.contains(".png"), "{msg}");
        if !ext.is_empty() {
            assert!(msg.contains(&format!("`.{ext}`")), "{msg}");
        }
    }
    assert!(dir.entries().is_empty());
    // Extensions are case-insensitive.
    render(&[fig], (1, 1), &dir.join("UPPER.PNG"), (200, 100)).expect("upper-case png");
    let png = fs::read(dir.join("UPPER.PNG")).expect("read");
    assert_eq!(png_size(&png), (200, 100));
}

#[test]
fn bad_size_and_unwritable_paths_are_errors() {
    let dir = TempDir::new("errors");
    let err = render(&[], (1, 1), &dir.join("a.png"), (0, 100)).expect_err("zero width");
    assert!(matches!(err, PlotError::InvalidSize { width: 0, .. }));
    let err = render(&[], (1, 1), &dir.join("a.svg"), (100, MAX_SIDE + 1)).expect_err("huge");
    assert!(matches!(err, PlotError::InvalidSize { .. }));

    for file in ["missing/a.png", "missing/a.svg"] {
        let path = dir.join(file);
        match render(&[], (1, 1), &path, (100, 100)) {
            Err(PlotError::Io { path: p, file, .. }) => {
                // The destination, and the temporary file beside it that failed.
                assert_eq!(p, path);
                assert_eq!(file.parent(), path.parent());
                let name = file.file_name().unwrap().to_string_lossy().into_owned();
                assert!(name.starts_with(".a.") && name.contains(".tmp."), "{name}");
            }
            other => panic!("expected Io error, got {other:?}"),
        }
    }
    // A directory in the way of the rename: Io error, no temp file left.
    fs::create_dir(dir.join("taken.svg")).expect("mkdir");
    let err = render(&[], (1, 1), &dir.join("taken.svg"), (100, 100)).expect_err("dir");
    assert!(matches!(err, PlotError::Io { .. }), "{err:?}");
    assert_eq!(dir.entries(), vec!["taken.svg"]);
    assert!(err.to_string().contains("taken.svg"));
}

#[test]
fn existing_file_is_replaced_whole() {
    let dir = TempDir::new("replace");
    let path = dir.join("p.svg");
    fs::write(&path, "old contents").expect("write");
    let fig = branch_figure("mu", &[(0.0, 1.0, true), (1.0, 3.0, false)], &[]);
    render(&[fig], (1, 1), &path, (300, 300)).expect("render");
    let svg = fs::read_to_string(&path).expect("read");
    assert!(svg.starts_with("<svg") && !svg.contains("old contents"));
    assert_eq!(dir.entries(), vec!["p.svg"]);
}

#[test]
fn relative_path_without_directory_works() {
    // `Path::parent` of a bare file name is empty; the temp file then goes
    // to the current directory. Only check the temp-path helper here, so the
    // test does not write into the working directory.
    let tmp = temp_path(Path::new("plot.png"), Format::Png);
    assert!(tmp.parent().is_some_and(|p| p.as_os_str().is_empty()));
    let name = tmp.to_string_lossy().into_owned();
    assert!(
        name.starts_with(".plot.png.") && name.ends_with(".tmp.png"),
        "{name}"
    );
}

#[test]
fn helpers() {
    assert_eq!(fit_layout((0, 0), 0), (1, 1));
    assert_eq!(fit_layout((1, 2), 5), (3, 2));
    assert_eq!(fit_layout((4, 1), 2), (4, 1));
    assert_eq!(fit_layout((1, usize::MAX), 3), (1, MAX_GRID));
    assert_eq!(fit_layout((1, 1), usize::MAX), (MAX_GRID, 1));

    assert_eq!(axis_range([].into_iter(), 0.1), (0.0, 1.0));
    assert_eq!(axis_range([f64::NAN].into_iter(), 0.1), (0.0, 1.0));
    assert_eq!(axis_range([0.0, 0.0].into_iter(), 0.1), (-1.0, 1.0));
    let (lo, hi) = axis_range([5.0, 5.0].into_iter(), 0.1);
    assert!(lo < 5.0 && hi > 5.0);
    let (lo, hi) = axis_range([0.0, 10.0, f64::INFINITY].into_iter(), 0.1);
    assert_eq!((lo, hi), (-1.0, 11.0));
    let (lo, hi) = axis_range([-1e308, 1e308].into_iter(), 0.1);
    assert!(lo.is_finite() && hi.is_finite() && lo < hi);

    let runs = finite_runs(&[0.0, 1.0, f64::NAN, 3.0], &[0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(runs, vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(3.0, 3.0)]]);

    assert_eq!(tick_label(0.2, 0.2, 1.0), "0.2");
    assert_eq!(tick_label(1.0, 0.2, 1.0), "1");
    assert_eq!(tick_label(1.000012, 2e-6, 1.00002), "1.000012");
    assert_eq!(tick_label(1e-17, 0.5, 2.0), "0");
    assert_eq!(tick_label(-0.001, 0.5, 2.0), "0");
    assert_eq!(tick_label(1.5e6, 5e5, 2e6), "1.5e6");
    assert_eq!(tick_label(5e5, 5e5, 2e6), "5e5");
    assert_eq!(tick_label(2e-5, 1e-5, 5e-5), "2e-5");
    assert_eq!(tick_label(150.0, 50.0, 400.0), "150");
}
