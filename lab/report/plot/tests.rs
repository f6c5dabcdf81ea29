//! Whole figures: PNG signature and size, awkward data, unwritable paths; a preview and a timing
//! (both `--ignored`).

use super::*;

/// A fresh, empty scratch directory, removed when the test ends (passed or failed).
pub(super) fn temp_dir(tag: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("aerotail-plot-{tag}-"))
        .tempdir()
        .unwrap()
}

/// Check the PNG signature and return the IHDR width and height.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk is IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

fn sine(n: usize, f: f64, phase: f64) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.01;
            (t, (f * t + phase).sin())
        })
        .collect()
}

fn two_panel_figure() -> Figure {
    Figure {
        title: "AeroTail balance test".into(),
        columns: 2,
        width_px: 1200,
        height_px: 800,
        panels: vec![
            Panel {
                title: "Body pitch".into(),
                x_label: "time (s)".into(),
                y_label: "pitch (rad)".into(),
                series: vec![
                    Series {
                        name: "RW tail".into(),
                        points: sine(1000, 2.0, 0.0),
                        style: SeriesStyle::Line,
                    },
                    Series {
                        name: "AeroTail".into(),
                        points: sine(1000, 2.0, 1.0),
                        style: SeriesStyle::Dashed,
                    },
                    Series {
                        name: "reference".into(),
                        points: vec![(0.0, 0.25), (10.0, 0.25)],
                        style: SeriesStyle::Line,
                    },
                    Series {
                        name: "samples".into(),
                        points: (0..20).map(|i| (i as f64 * 0.5, -0.5)).collect(),
                        style: SeriesStyle::Points,
                    },
                ],
            },
            Panel {
                title: "Tail torque".into(),
                x_label: "time (s)".into(),
                y_label: "torque (N·m)".into(),
                series: vec![Series {
                    name: "τ tail".into(),
                    points: (0..30)
                        .map(|i| (i as f64 * 0.1, 1e-4 * (i as f64).sqrt()))
                        .collect(),
                    style: SeriesStyle::LinePoints,
                }],
            },
        ],
    }
}

#[test]
fn two_panel_png_has_signature_and_requested_size() {
    let scratch = temp_dir("two");
    let dir = scratch.path();
    let path = dir.join("two_panels.png");
    write_png(&two_panel_figure(), &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(png_size(&bytes), (1200, 800));
    // No temporary file left behind.
    assert_eq!(std::fs::read_dir(dir).unwrap().count(), 1);

    let mut odd = two_panel_figure();
    odd.width_px = 333;
    odd.height_px = 217;
    odd.columns = 1;
    let path = dir.join("odd_size.plot"); // any extension: content is PNG
    write_png(&odd, &path).unwrap();
    assert_eq!(png_size(&std::fs::read(&path).unwrap()), (333, 217));
}

fn nan_figure() -> Figure {
    let nan_panel = Panel {
        title: "NaN and empty".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        series: vec![
            Series {
                name: "with gaps".into(),
                points: vec![
                    (0.0, 1.0),
                    (1.0, f64::NAN),
                    (2.0, 2.0),
                    (f64::INFINITY, 3.0),
                    (3.0, 1.5),
                    (4.0, f64::NEG_INFINITY),
                ],
                style: SeriesStyle::LinePoints,
            },
            Series {
                name: "empty".into(),
                points: vec![],
                style: SeriesStyle::Line,
            },
        ],
    };
    let only_bad = Panel {
        title: "only non-finite".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        series: vec![Series {
            name: "nan".into(),
            points: vec![(f64::NAN, f64::NAN); 10],
            style: SeriesStyle::Dashed,
        }],
    };
    let constant = Panel {
        title: "constant".into(),
        x_label: "t (s)".into(),
        y_label: "v (m/s)".into(),
        series: vec![
            Series {
                name: "zero".into(),
                points: (0..50).map(|i| (i as f64, 0.0)).collect(),
                style: SeriesStyle::Line,
            },
            Series {
                name: "single point".into(),
                points: vec![(3.0, 0.0)],
                style: SeriesStyle::Points,
            },
        ],
    };
    Figure {
        title: String::new(),
        panels: vec![nan_panel, only_bad, constant, Panel::default()],
        columns: 3,
        width_px: 900,
        height_px: 600,
    }
}

#[test]
fn nan_empty_and_constant_data_do_not_panic() {
    let scratch = temp_dir("nan");
    let dir = scratch.path();
    let path = dir.join("nan.png");
    write_png(&nan_figure(), &path).unwrap();
    assert_eq!(png_size(&std::fs::read(&path).unwrap()), (900, 600));

    // No panels at all, and zero columns.
    let empty = Figure {
        title: "nothing".into(),
        panels: vec![],
        columns: 0,
        width_px: 200,
        height_px: 100,
    };
    let path = dir.join("empty.png");
    write_png(&empty, &path).unwrap();
    assert_eq!(png_size(&std::fs::read(&path).unwrap()), (200, 100));
}

#[test]
fn unwritable_path_names_the_file() {
    let scratch = temp_dir("missing");
    let dir = scratch.path();
    let path = dir.join("no_such_dir").join("plot.png");
    let err = write_png(&two_panel_figure(), &path).unwrap_err();
    assert!(matches!(err, PlotError::Write { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains(&path.display().to_string()), "{msg}");

    let mut zero = two_panel_figure();
    zero.width_px = 0;
    let err = write_png(&zero, &dir.join("zero.png")).unwrap_err();
    assert!(matches!(err, PlotError::InvalidFigure { .. }), "{err:?}");
    assert!(err.to_string().contains("zero.png"), "{err}");

    // A directory in the way of the output file.
    let err = write_png(&two_panel_figure(), dir).unwrap_err();
    assert!(
        err.to_string().contains(&dir.display().to_string()),
        "{err}"
    );
}

/// Writes sample figures to `<temp>/aerotail-plot-preview/` for a visual check (run with
/// `--ignored`).
#[test]
#[ignore]
fn preview() {
    let dir = std::env::temp_dir().join("aerotail-plot-preview");
    std::fs::create_dir_all(&dir).unwrap();
    write_png(&two_panel_figure(), &dir.join("two_panels.png")).unwrap();
    let mut four = two_panel_figure();
    four.panels.extend(four.panels.clone());
    four.panels[2].series[0].points = sine(200_000, 3.0, 0.0);
    four.panels[3].series[0].points =
        vec![(0.0, 2.0e6), (1.0, 2.5e6), (f64::NAN, 0.0), (2.0, 2.2e6)];
    four.panels[3].y_label = "force (N)".into();
    write_png(&four, &dir.join("four_panels.png")).unwrap();
    write_png(&nan_figure(), &dir.join("nan.png")).unwrap();
    eprintln!("wrote {}", dir.display());
}

/// Writes a large figure and reports the time (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn timing_1200x800() {
    let mut fig = two_panel_figure();
    fig.panels.extend(fig.panels.clone());
    fig.panels[0].series[0].points = sine(200_000, 3.0, 0.0);
    let scratch = temp_dir("timing");
    let dir = scratch.path();
    let path = dir.join("timing.png");
    write_png(&fig, &path).unwrap();
    let t = std::time::Instant::now();
    for _ in 0..10 {
        write_png(&fig, &path).unwrap();
    }
    eprintln!(
        "write_png 1200x800, 4 panels, one of 200k points: {:?} each",
        t.elapsed() / 10
    );
    let blank = Figure {
        panels: vec![],
        ..fig.clone()
    };
    let t = std::time::Instant::now();
    for _ in 0..10 {
        write_png(&blank, &path).unwrap();
    }
    eprintln!("write_png 1200x800, blank: {:?} each", t.elapsed() / 10);
    let small = two_panel_figure();
    let t = std::time::Instant::now();
    for _ in 0..10 {
        write_png(&small, &path).unwrap();
    }
    eprintln!("write_png 1200x800, 2 panels: {:?} each", t.elapsed() / 10);
    // Realistic: 4 panels x 3 series x 20k points of a smooth signal with noise.
    let mut noisy = two_panel_figure();
    noisy.panels.extend(noisy.panels.clone());
    let mut seed = 1u64;
    for panel in &mut noisy.panels {
        panel.series.truncate(3);
        for (k, s) in panel.series.iter_mut().enumerate() {
            s.style = SeriesStyle::Line;
            s.points = (0..20_000)
                .map(|i| {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let r = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                    let t = i as f64 * 1e-3;
                    (t, (t + k as f64).sin() + 0.05 * r)
                })
                .collect();
        }
    }
    write_png(&noisy, &dir.join("noisy.png")).unwrap();
    let t = std::time::Instant::now();
    for _ in 0..10 {
        write_png(&noisy, &path).unwrap();
    }
    eprintln!(
        "write_png 1200x800, 4x3 noisy 20k series: {:?} each",
        t.elapsed() / 10
    );
}
