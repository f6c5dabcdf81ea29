//! The paper reproduction's files: report.md, summary.json, one CSV per experiment, one PNG per figure.

use super::csv::{write_labelled_trajectories_csv, write_table_csv};
use super::plot::{write_png, Figure, Panel, Series, SeriesStyle};
use crate::experiments::paper::{CaseResult, PaperRun, Summary};
use crate::experiments::ParamSet;
use aerotail::planar::{Sample, TailKind};
use std::fmt::Write as _;
use std::path::Path;

/// Error writing the reproduction's files.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] super::plot::PlotError),
    /// JSON encoding failed.
    #[error("{file}: {source}")]
    Json {
        /// The file.
        file: std::path::PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
}

fn io(file: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        file: file.to_path_buf(),
        source,
    }
}

/// CSV rows are written every this many steps (1 ms at the scenes' 0.1 ms step).
const CSV_STRIDE: usize = 10;

/// Writes `value` as pretty JSON (and a final newline) to `file`, atomically: every report's
/// JSON goes through here.
pub(super) fn write_json(file: &Path, value: &impl serde::Serialize) -> Result<(), ReportError> {
    let json = serde_json::to_string_pretty(value).map_err(|source| ReportError::Json {
        file: file.to_path_buf(),
        source,
    })?;
    crate::files::write_atomic(file, (json + "\n").as_bytes()).map_err(io(file))
}

/// Writes everything for `run` into `dir`; `other` is the other parameter set, shown beside it in report.md.
pub fn write_paper(dir: &Path, run: &PaperRun, other: &PaperRun) -> Result<(), ReportError> {
    crate::files::create_dir(dir).map_err(io(dir))?;
    write_json(&dir.join("summary.json"), &run.summary)?;
    write_csvs(dir, run)?;
    write_figures(dir, run)?;
    let md_path = dir.join("report.md");
    crate::files::write_atomic(&md_path, (markdown(run, other)).as_bytes())
        .map_err(io(&md_path))?;
    Ok(())
}

fn single<'a>(run: &'a PaperRun, scene: &'a str) -> Vec<(&'a str, &'a [Sample])> {
    run.scene(scene)
        .map(|c| (c.case.tail_name.as_str(), c.samples.as_slice()))
        .collect()
}

fn write_csvs(dir: &Path, run: &PaperRun) -> Result<(), ReportError> {
    for scene in ["fig4", "fig5", "example"] {
        let file = dir.join(format!("{scene}.csv"));
        write_labelled_trajectories_csv(&file, &single(run, scene), CSV_STRIDE)
            .map_err(io(&file))?;
    }
    for csv in &TEST_CSVS {
        let file = dir.join(csv.file);
        let header: Vec<&str> = csv.columns.iter().map(|(name, _)| *name).collect();
        let columns: Vec<Column> = csv.columns.iter().map(|(_, c)| c(&run.summary)).collect();
        write_table_csv(&file, &header, &table(&columns)).map_err(io(&file))?;
    }
    Ok(())
}

/// A column of numbers from the summary: one value per point of a test's sweep, or one value
/// for all of them.
#[derive(Clone, Copy)]
enum Column<'a> {
    /// One value per sweep point.
    Values(&'a [f64]),
    /// The same value at every sweep point.
    Constant(f64),
}

impl Column<'_> {
    /// The value at sweep point `i`, if there is one.
    fn get(&self, i: usize) -> Option<f64> {
        match self {
            Column::Values(v) => v.get(i).copied(),
            Column::Constant(x) => Some(*x),
        }
    }
}

/// Rows of `columns` side by side, as many as the first column has values.
fn table(columns: &[Column]) -> Vec<Vec<Option<f64>>> {
    let n = match columns.first() {
        Some(Column::Values(v)) => v.len(),
        _ => 0,
    };
    (0..n)
        .map(|i| columns.iter().map(|c| c.get(i)).collect())
        .collect()
}

/// A column of the summary, read from it.
type ColumnFn = fn(&Summary) -> Column<'_>;

/// A test's CSV: its file name and, per column, the header and the values.
struct TestCsv {
    file: &'static str,
    columns: &'static [(&'static str, ColumnFn)],
}

/// The CSVs of Tests 1–4, one row per sweep point.
const TEST_CSVS: [TestCsv; 4] = [
    TestCsv {
        file: "test1.csv",
        columns: &[
            ("body_mass_kg", |s| Column::Values(&s.test1.body_mass_kg)),
            ("rw_peak_torque_nm", |s| {
                Column::Values(&s.test1.rw_peak_torque_nm)
            }),
            ("aerotail_peak_torque_nm", |s| {
                Column::Values(&s.test1.aerotail_peak_torque_nm)
            }),
        ],
    },
    TestCsv {
        file: "test2.csv",
        columns: &[
            ("correction_deg", |s| {
                Column::Values(&s.test2.correction_deg)
            }),
            ("rw_peak_speed_rad_s", |s| {
                Column::Values(&s.test2.rw_peak_speed_rad_s)
            }),
            ("aerotail_peak_speed_rad_s", |s| {
                Column::Values(&s.test2.aerotail_peak_speed_rad_s)
            }),
        ],
    },
    TestCsv {
        file: "test3.csv",
        columns: &[
            ("rw_mass_pct", |s| Column::Values(&s.test3.rw_mass_pct)),
            ("rw_energy_abs_j", |s| {
                Column::Values(&s.test3.rw_energy_abs_j)
            }),
            ("rw_energy_signed_j", |s| {
                Column::Values(&s.test3.rw_energy_signed_j)
            }),
            ("aerotail_energy_abs_j", |s| {
                Column::Constant(s.test3.aerotail_energy_abs_j)
            }),
            ("aerotail_energy_signed_j", |s| {
                Column::Constant(s.test3.aerotail_energy_signed_j)
            }),
        ],
    },
    TestCsv {
        file: "test4.csv",
        columns: &[
            ("correction_deg", |s| {
                Column::Values(&s.test4.correction_deg)
            }),
            ("rw_energy_abs_j", |s| {
                Column::Values(&s.test4.rw_energy_abs_j)
            }),
            ("rw_energy_signed_j", |s| {
                Column::Values(&s.test4.rw_energy_signed_j)
            }),
            ("aerotail_energy_abs_j", |s| {
                Column::Values(&s.test4.aerotail_energy_abs_j)
            }),
            ("aerotail_energy_signed_j", |s| {
                Column::Values(&s.test4.aerotail_energy_signed_j)
            }),
        ],
    },
];

fn series(name: &str, points: Vec<(f64, f64)>, style: SeriesStyle) -> Series {
    Series {
        name: name.to_string(),
        points,
        style,
    }
}

fn trace(c: &CaseResult, f: fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    c.samples.iter().map(|s| (s.t, f(s))).collect()
}

fn panel(title: &str, x: &str, y: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series,
    }
}

fn label(c: &CaseResult) -> String {
    match c.case.tail_kind {
        TailKind::Rw => "RW tail".into(),
        TailKind::Aerotail => "AeroTail (massless)".into(),
        TailKind::MassDrag => format!(
            "tail with mass and drag ({} g)",
            c.case.model.params().tail.mass_kg * 1e3
        ),
    }
}

fn per_tail(run: &PaperRun, scene: &str, f: fn(&Sample) -> f64) -> Vec<Series> {
    run.scene(scene)
        .map(|c| series(&label(c), trace(c, f), SeriesStyle::Line))
        .collect()
}

/// A figure of the paper: its file, its title (the parameter set's name is appended), its grid
/// columns and its panels.
struct FigureSpec {
    file: &'static str,
    title: &'static str,
    columns: usize,
    panels: &'static [PanelSpec],
}

/// One panel of a paper figure: title, axis labels and where its lines come from.
struct PanelSpec {
    title: &'static str,
    x_label: &'static str,
    y_label: &'static str,
    lines: Lines,
}

/// Where a panel's lines come from.
enum Lines {
    /// One line per tail of `scene`: `y` of each sample against time, named by the tail.
    PerTail {
        scene: &'static str,
        y: fn(&Sample) -> f64,
    },
    /// Named lines of the first case of `scene`, against time. Without such a case the figure is
    /// left out.
    FirstCase {
        scene: &'static str,
        lines: &'static [CaseLine],
    },
    /// Named lines over a test's sweep in the summary: `x` (shown times `x_scale`) against each
    /// line's column.
    Sweep {
        x: fn(&Summary) -> &[f64],
        x_scale: f64,
        lines: &'static [SweepLine],
    },
}

/// A named line of a case: `y` of the case at each sample.
struct CaseLine {
    name: &'static str,
    y: fn(&CaseResult, &Sample) -> f64,
    style: SeriesStyle,
}

/// A named line over a test's sweep.
struct SweepLine {
    name: &'static str,
    y: ColumnFn,
    style: SeriesStyle,
}

impl PanelSpec {
    /// The panel for `run`, or `None` if its case is missing.
    fn build(&self, run: &PaperRun) -> Option<Panel> {
        let series = match &self.lines {
            Lines::PerTail { scene, y } => per_tail(run, scene, *y),
            Lines::FirstCase { scene, lines } => {
                let c = run.scene(scene).next()?;
                lines
                    .iter()
                    .map(|l| {
                        let points = c.samples.iter().map(|s| (s.t, (l.y)(c, s))).collect();
                        series(l.name, points, l.style)
                    })
                    .collect()
            }
            Lines::Sweep { x, x_scale, lines } => {
                let xs = x(&run.summary);
                lines
                    .iter()
                    .map(|l| series(l.name, sweep(xs, *x_scale, (l.y)(&run.summary)), l.style))
                    .collect()
            }
        };
        Some(panel(self.title, self.x_label, self.y_label, series))
    }
}

/// Points `(x · scale, y)` over a sweep's `xs`.
fn sweep(xs: &[f64], scale: f64, y: Column) -> Vec<(f64, f64)> {
    match y {
        Column::Values(ys) => xs.iter().zip(ys).map(|(a, b)| (a * scale, *b)).collect(),
        Column::Constant(v) => xs.iter().map(|&x| (x * scale, v)).collect(),
    }
}

/// The motor torque at the first sample of `c` (0 without samples).
fn first_torque(c: &CaseResult) -> f64 {
    c.samples.first().map(|s| s.tau_motor).unwrap_or(0.0)
}

/// `x` values of a Test 1–4 sweep, shown unscaled.
const UNSCALED: f64 = 1.0;

/// RW tail against AeroTail, both with markers: Tests 1 and 2.
const fn rw_against_aerotail(rw: ColumnFn, aerotail: ColumnFn) -> [SweepLine; 2] {
    [
        SweepLine {
            name: "RW tail",
            y: rw,
            style: SeriesStyle::LinePoints,
        },
        SweepLine {
            name: "AeroTail",
            y: aerotail,
            style: SeriesStyle::LinePoints,
        },
    ]
}

/// Both energies of both tails: Tests 3 and 4 (the AeroTail's absolute energy drawn as `abs`).
const fn energies(
    [rw_abs, aerotail_abs, rw_signed, aerotail_signed]: [ColumnFn; 4],
    abs: SeriesStyle,
) -> [SweepLine; 4] {
    [
        SweepLine {
            name: "RW ∫|τω2|dt",
            y: rw_abs,
            style: SeriesStyle::LinePoints,
        },
        SweepLine {
            name: "AeroTail ∫|τω2|dt",
            y: aerotail_abs,
            style: abs,
        },
        SweepLine {
            name: "RW ∫τω2 dt",
            y: rw_signed,
            style: SeriesStyle::Dashed,
        },
        SweepLine {
            name: "AeroTail ∫τω2 dt",
            y: aerotail_signed,
            style: SeriesStyle::Dashed,
        },
    ]
}

/// A time panel of one line per tail of `scene`.
const fn per_tail_panel(
    title: &'static str,
    y_label: &'static str,
    scene: &'static str,
    y: fn(&Sample) -> f64,
) -> PanelSpec {
    PanelSpec {
        title,
        x_label: "time (s)",
        y_label,
        lines: Lines::PerTail { scene, y },
    }
}

/// The paper's figures, in the order they are written.
const FIGURES: [FigureSpec; 7] = [
    FigureSpec {
        file: "fig4.png",
        title: "Fig. 4: 10 g tail with drag under 0.01 N m",
        columns: 2,
        panels: &[
            PanelSpec {
                title: "(a) tail speed",
                x_label: "time (s)",
                y_label: "tail speed (rad/s)",
                lines: Lines::FirstCase {
                    scene: "fig4",
                    lines: &[
                        CaseLine {
                            name: "simulated",
                            y: |_, s| s.tail_speed,
                            style: SeriesStyle::Line,
                        },
                        CaseLine {
                            name: "ω∞ tanh(t/t_c)",
                            y: |c, s| {
                                let it = c.case.model.tail_inertia_kg_m2();
                                let drag = c.case.model.params().tail.drag;
                                drag.spin_up_speed(first_torque(c), it, s.t)
                            },
                            style: SeriesStyle::Dashed,
                        },
                    ],
                },
            },
            PanelSpec {
                title: "(b) tail acceleration",
                x_label: "time (s)",
                y_label: "acceleration (rad/s²)",
                lines: Lines::FirstCase {
                    scene: "fig4",
                    lines: &[CaseLine {
                        name: "simulated",
                        y: |c, s| (s.tau_motor - s.tau_aero) / c.case.model.tail_inertia_kg_m2(),
                        style: SeriesStyle::Line,
                    }],
                },
            },
        ],
    },
    FigureSpec {
        file: "fig5.png",
        title: "Fig. 5: stand-alone AeroTail against RW tail, same motor",
        columns: 2,
        panels: &[
            per_tail_panel("(a) motor torque", "torque (N m)", "fig5", |s| s.tau_motor),
            per_tail_panel("(b) aerodynamic torque", "torque (N m)", "fig5", |s| {
                s.tau_aero
            }),
            per_tail_panel("(c, d) tail speed", "speed (rad/s)", "fig5", |s| {
                s.tail_speed
            }),
            per_tail_panel("(e, f) tail angle", "angle (rad)", "fig5", |s| s.theta2),
        ],
    },
    FigureSpec {
        file: "fig6.png",
        title: "Fig. 6: example test, 90° to upright",
        columns: 2,
        panels: &[
            per_tail_panel("(a, d) tail speed", "tail speed (rad/s)", "example", |s| {
                s.tail_speed
            }),
            per_tail_panel(
                "(b, e) tail angle relative to the leg",
                "θ2 (rad)",
                "example",
                |s| s.theta2,
            ),
            per_tail_panel("(c, f) body angle", "θ1 (rad)", "example", |s| s.theta1),
            per_tail_panel("motor torque", "torque (N m)", "example", |s| s.tau_motor),
        ],
    },
    FigureSpec {
        file: "fig7a.png",
        title: "Fig. 7a / Test 1: peak motor torque",
        columns: 1,
        panels: &[PanelSpec {
            title: "",
            x_label: "body mass (g)",
            y_label: "peak torque (N m)",
            lines: Lines::Sweep {
                x: |s| &s.test1.body_mass_kg,
                x_scale: 1e3,
                lines: &rw_against_aerotail(
                    |s| Column::Values(&s.test1.rw_peak_torque_nm),
                    |s| Column::Values(&s.test1.aerotail_peak_torque_nm),
                ),
            },
        }],
    },
    FigureSpec {
        file: "fig7b.png",
        title: "Fig. 7b / Test 2: peak motor speed",
        columns: 1,
        panels: &[PanelSpec {
            title: "",
            x_label: "correction angle (°)",
            y_label: "peak |ω2| (rad/s)",
            lines: Lines::Sweep {
                x: |s| &s.test2.correction_deg,
                x_scale: UNSCALED,
                lines: &rw_against_aerotail(
                    |s| Column::Values(&s.test2.rw_peak_speed_rad_s),
                    |s| Column::Values(&s.test2.aerotail_peak_speed_rad_s),
                ),
            },
        }],
    },
    FigureSpec {
        file: "fig7c.png",
        title: "Fig. 7c / Test 3: energy against RW tail mass",
        columns: 1,
        panels: &[PanelSpec {
            title: "",
            x_label: "RW tail mass (% of body)",
            y_label: "energy (J)",
            lines: Lines::Sweep {
                x: |s| &s.test3.rw_mass_pct,
                x_scale: UNSCALED,
                lines: &energies(
                    [
                        |s| Column::Values(&s.test3.rw_energy_abs_j),
                        |s| Column::Constant(s.test3.aerotail_energy_abs_j),
                        |s| Column::Values(&s.test3.rw_energy_signed_j),
                        |s| Column::Constant(s.test3.aerotail_energy_signed_j),
                    ],
                    SeriesStyle::Line,
                ),
            },
        }],
    },
    FigureSpec {
        file: "fig7d.png",
        title: "Fig. 7d / Test 4: energy against correction angle",
        columns: 1,
        panels: &[PanelSpec {
            title: "",
            x_label: "correction angle (°)",
            y_label: "energy (J)",
            lines: Lines::Sweep {
                x: |s| &s.test4.correction_deg,
                x_scale: UNSCALED,
                lines: &energies(
                    [
                        |s| Column::Values(&s.test4.rw_energy_abs_j),
                        |s| Column::Values(&s.test4.aerotail_energy_abs_j),
                        |s| Column::Values(&s.test4.rw_energy_signed_j),
                        |s| Column::Values(&s.test4.aerotail_energy_signed_j),
                    ],
                    SeriesStyle::LinePoints,
                ),
            },
        }],
    },
];

/// Writes [`FIGURES`] for `run` into `dir`, 1200×800 px each.
fn write_figures(dir: &Path, run: &PaperRun) -> Result<(), ReportError> {
    let set = run.summary.set.name();
    for spec in &FIGURES {
        let panels: Option<Vec<Panel>> = spec.panels.iter().map(|p| p.build(run)).collect();
        let Some(panels) = panels else { continue };
        let figure = Figure {
            title: format!("{} ({set})", spec.title),
            panels,
            columns: spec.columns,
            width_px: 1200,
            height_px: 800,
        };
        write_png(&figure, &dir.join(spec.file))?;
    }
    Ok(())
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "none".into())
}

fn pct(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.1} %"))
        .unwrap_or_else(|| "no crossing".into())
}

fn at(x: &[f64], y: &[f64], want: f64) -> Option<f64> {
    x.iter()
        .position(|&v| (v - want).abs() < 1e-9)
        .map(|i| y[i])
}

/// One row per paper number: (what, paper's figure, reproduced value).
/// The correction angle at which the RW tail's energy exceeds the AeroTail's most.
fn largest_gap(x: &[f64], a: &[f64], b: &[f64]) -> Option<f64> {
    x.iter()
        .zip(a.iter().zip(b))
        .max_by(|p, q| {
            (p.1 .0 - p.1 .1)
                .partial_cmp(&(q.1 .0 - q.1 .1))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .map(|p| *p.0)
}

/// A row of the paper-against-reproduction table: what, the paper's figure, and the reproduced
/// value from the summary.
type Row = (&'static str, &'static str, fn(&Summary) -> String);

/// The table's rows, one per paper number.
const ROWS: [Row; 17] = [
    (
        "stand-alone 10 g dragged tail: terminal speed",
        "constant speed (Fig. 4)",
        |s| {
            format!(
                "{:.2} rad/s (t95 = {} s)",
                s.standalone.terminal_speed_rad_s,
                opt(s.standalone.t95_s, 3)
            )
        },
    ),
    ("stand-alone energy, AeroTail", "4.53 J", |s| {
        format!(
            "{:.2} J over {} s",
            s.standalone.aerotail_energy_abs_j, s.standalone.duration_s
        )
    }),
    ("stand-alone energy, RW", "11.99 J", |s| {
        format!(
            "{:.2} J over {} s",
            s.standalone.rw_energy_abs_j, s.standalone.duration_s
        )
    }),
    ("example: AeroTail peak tail speed", "355 rad/s", |s| {
        format!("{:.1} rad/s", s.example.aerotail.peak_tail_speed_rad_s)
    }),
    ("example: AeroTail energy", "4.05 J", |s| {
        let e = &s.example;
        format!(
            "{:.2} J (signed {:.2} J)",
            e.aerotail.energy_abs_j, e.aerotail.energy_signed_j
        )
    }),
    ("example: RW peak tail speed / energy", "not given", |s| {
        let e = &s.example;
        format!(
            "{:.1} rad/s, {:.3} J",
            e.rw.peak_tail_speed_rad_s, e.rw.energy_abs_j
        )
    }),
    (
        "example: overshoots beyond ±1°",
        "one positive, one negative",
        |s| {
            format!(
                "{:?}°",
                s.example
                    .aerotail
                    .overshoots_deg
                    .iter()
                    .map(|x| (x * 100.0).round() / 100.0)
                    .collect::<Vec<_>>()
            )
        },
    ),
    ("example: settling inside ±1°", "within 3 s", |s| {
        format!("{} s", opt(s.example.aerotail.settle_time_s, 3))
    }),
    ("Test 1: mean peak-torque reduction", "33.2 %", |s| {
        format!("{:.1} %", s.test1.mean_reduction_pct)
    }),
    (
        "Test 2: AeroTail peak speed range",
        "200–400 rad/s",
        |s| {
            let t2 = &s.test2;
            format!(
                "{:.0}–{:.0} rad/s",
                t2.aerotail_peak_speed_rad_s
                    .iter()
                    .cloned()
                    .fold(f64::INFINITY, f64::min),
                t2.aerotail_peak_speed_rad_s
                    .iter()
                    .cloned()
                    .fold(0.0, f64::max)
            )
        },
    ),
    (
        "Test 2: RW peak speed growth over the sweep",
        "triples",
        |s| {
            let t2 = &s.test2;
            format!(
                "×{:.1}",
                t2.rw_peak_speed_rad_s.last().unwrap_or(&f64::NAN)
                    / t2.rw_peak_speed_rad_s.first().unwrap_or(&f64::NAN)
            )
        },
    ),
    ("Test 2: reduction at 120°", "72.8 %", |s| {
        pct(s.test2.reduction_at_120_pct)
    }),
    ("Test 3: AeroTail energy", "7.42 J", |s| {
        format!(
            "{:.2} J (signed {:.2} J)",
            s.test3.aerotail_energy_abs_j, s.test3.aerotail_energy_signed_j
        )
    }),
    ("Test 3: RW crosses AeroTail at", "60 % of body mass", |s| {
        format!(
            "{} (abs), {} (signed)",
            pct(s.test3.crossing_pct_abs),
            pct(s.test3.crossing_pct_signed)
        )
    }),
    ("Test 4: AeroTail lower for", "most angles", |s| {
        let t4 = &s.test4;
        let lower = t4
            .rw_energy_abs_j
            .iter()
            .zip(&t4.aerotail_energy_abs_j)
            .filter(|(r, a)| a < r)
            .count();
        format!("{lower} of {} angles", t4.correction_deg.len())
    }),
    ("Test 4: largest gap at", "120°", |s| {
        let t4 = &s.test4;
        let gap = largest_gap(
            &t4.correction_deg,
            &t4.rw_energy_abs_j,
            &t4.aerotail_energy_abs_j,
        );
        format!("{}°", opt(gap, 0))
    }),
    (
        "Test 4: energies at 120° (RW / AeroTail)",
        "not given",
        |s| {
            let t4 = &s.test4;
            format!(
                "{} / {} J",
                opt(at(&t4.correction_deg, &t4.rw_energy_abs_j, 120.0), 3),
                opt(at(&t4.correction_deg, &t4.aerotail_energy_abs_j, 120.0), 3)
            )
        },
    ),
];

/// One row per paper number: (what, paper's figure, reproduced value).
fn rows(s: &Summary) -> Vec<(&'static str, &'static str, String)> {
    ROWS.iter()
        .map(|(what, paper, ours)| (*what, *paper, ours(s)))
        .collect()
}

/// A short plain-text table of the headline numbers, for the terminal.
pub fn paper_table(s: &Summary) -> String {
    let mut out = format!(
        "\n  set: {}\n  {:<48} {:<28} {}\n",
        s.set.name(),
        "quantity",
        "paper",
        "reproduced"
    );
    for (what, paper, ours) in rows(s) {
        let _ = writeln!(out, "  {what:<48} {paper:<28} {ours}");
    }
    out
}

fn markdown(run: &PaperRun, other: &PaperRun) -> String {
    let (a, b) = (&run.summary, &other.summary);
    let (ra, rb) = (rows(a), rows(b));
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# AeroTail: the paper's experiments on the exact planar model\n"
    );
    let _ = writeln!(md, "Files here are for the **{}** set: `summary.json`, one CSV per experiment (`fig4`, `fig5`, `example`, `test1`–`test4`) and `fig4.png`, `fig5.png`, `fig6.png`, `fig7a.png`–`fig7d.png`.\n", a.set.name());
    let _ = writeln!(md, "| set | equations | m1 | l1 | Kp (1/s²) | Kd (1/s) |\n| --- | --- | --- | --- | --- | --- |");
    for set in ParamSet::ALL {
        let g = set.gains();
        let _ = writeln!(
            md,
            "| `{}` | {:?} | {} kg | {} cm | {} | {} |",
            set.name(),
            set.equations(),
            set.leg_mass_kg(),
            set.leg_half_length_m() * 100.0,
            g.kp,
            g.kd
        );
    }
    let _ = writeln!(md, "\nIntegrator: RK4 at dt = 0.1 ms, the controller evaluated at every stage (continuous time). No rotor in the scenario tests (it would add 5 g at the body); the stand-alone tests include Table I's rotor (5 g, 2.5e-7 kg m²).\n");
    let _ = writeln!(md, "## Paper against reproduction\n\n| quantity | paper | `{}` | `{}` |\n| --- | --- | --- | --- |", a.set.name(), b.set.name());
    for ((what, paper, x), (_, _, y)) in ra.iter().zip(&rb) {
        let _ = writeln!(md, "| {what} | {paper} | {x} | {y} |");
    }
    let _ = writeln!(md, "\nEnergy is reported both as `∫|τ ω2| dt` (a motor that cannot regenerate) and `∫τ ω2 dt` (signed); the paper does not define it. Peak speed is the motor shaft speed `|ω2| = |φ̇ − ω1|`.\n");
    let _ = writeln!(md, "## The paper's inconsistencies\n");
    let _ = writeln!(md, "- **4.05 J vs 7.42 J.** The example test gives the AeroTail 4.05 J; Test 3, \"under identical conditions\", gives 7.42 J. Both cannot hold: here one run gives {:.2} J.", a.example.aerotail.energy_abs_j);
    // The RW tail of the Fig. 5 comparison, as the run modelled it.
    let it = run
        .scene("fig5")
        .find(|c| c.case.tail_kind == aerotail::planar::TailKind::Rw)
        .map_or(f64::NAN, |c| c.case.model.tail_inertia_kg_m2());
    let w = a.standalone.terminal_speed_rad_s;
    let _ = writeln!(md, "- **4.53 J vs 11.99 J.** A massless AeroTail at 0.01 N·m spends 0.01·√(τ/k) = {:.4} W, so 4.53 J takes {:.2} s; a 10 g RW tail (It = {:.3e} kg·m² with the rotor) spends τ²t²/(2 It), so 11.99 J takes {:.2} s. No single duration gives both; this reproduction states its duration ({} s).", 0.01 * w, 4.53 / (0.01 * w), it, (2.0 * it * 11.99).sqrt() / 0.01, a.standalone.duration_s);
    let _ = writeln!(
        md,
        "- **Energy** is not defined in the paper; both definitions are given above."
    );
    let _ = writeln!(md, "- **Missing parameters**: the leg's mass and length and the gains are not given; the two sets above are fits of the paper's own constraints (docs/model.md §4). Test 1's 33.2 % needs the RW tail's mass to scale as half the body's.");
    let _ = writeln!(md, "- **Errata**: the printed eqs. (2), (5), (7), (10) have sign and index errors; the `as-printed` set runs them as printed. With the computed-torque law the body trajectory is the same under either set's model, only the torques, speeds and energies change.");
    md
}
