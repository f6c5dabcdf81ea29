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
    let s = &run.summary;
    let zip = |cols: Vec<&Vec<f64>>| -> Vec<Vec<Option<f64>>> {
        (0..cols[0].len())
            .map(|i| cols.iter().map(|c| c.get(i).copied()).collect())
            .collect()
    };
    let t = &s.test1;
    let file = dir.join("test1.csv");
    write_table_csv(
        &file,
        &[
            "body_mass_kg",
            "rw_peak_torque_nm",
            "aerotail_peak_torque_nm",
        ],
        &zip(vec![
            &t.body_mass_kg,
            &t.rw_peak_torque_nm,
            &t.aerotail_peak_torque_nm,
        ]),
    )
    .map_err(io(&file))?;
    let t = &s.test2;
    let file = dir.join("test2.csv");
    write_table_csv(
        &file,
        &[
            "correction_deg",
            "rw_peak_speed_rad_s",
            "aerotail_peak_speed_rad_s",
        ],
        &zip(vec![
            &t.correction_deg,
            &t.rw_peak_speed_rad_s,
            &t.aerotail_peak_speed_rad_s,
        ]),
    )
    .map_err(io(&file))?;
    let t = &s.test3;
    let file = dir.join("test3.csv");
    let at_abs = vec![t.aerotail_energy_abs_j; t.rw_mass_pct.len()];
    let at_signed = vec![t.aerotail_energy_signed_j; t.rw_mass_pct.len()];
    write_table_csv(
        &file,
        &[
            "rw_mass_pct",
            "rw_energy_abs_j",
            "rw_energy_signed_j",
            "aerotail_energy_abs_j",
            "aerotail_energy_signed_j",
        ],
        &zip(vec![
            &t.rw_mass_pct,
            &t.rw_energy_abs_j,
            &t.rw_energy_signed_j,
            &at_abs,
            &at_signed,
        ]),
    )
    .map_err(io(&file))?;
    let t = &s.test4;
    let file = dir.join("test4.csv");
    write_table_csv(
        &file,
        &[
            "correction_deg",
            "rw_energy_abs_j",
            "rw_energy_signed_j",
            "aerotail_energy_abs_j",
            "aerotail_energy_signed_j",
        ],
        &zip(vec![
            &t.correction_deg,
            &t.rw_energy_abs_j,
            &t.rw_energy_signed_j,
            &t.aerotail_energy_abs_j,
            &t.aerotail_energy_signed_j,
        ]),
    )
    .map_err(io(&file))?;
    Ok(())
}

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

fn write_figures(dir: &Path, run: &PaperRun) -> Result<(), ReportError> {
    let set = run.summary.set.name();
    let fig = |title: String, panels: Vec<Panel>, columns: usize| Figure {
        title,
        panels,
        columns,
        width_px: 1200,
        height_px: 800,
    };
    // Fig. 4: speed against the closed form, and acceleration.
    if let Some(c) = run.scene("fig4").next() {
        let it = c.case.model.tail_inertia_kg_m2();
        let tau = c.samples.first().map(|s| s.tau_motor).unwrap_or(0.0);
        let drag = c.case.model.params().tail.drag;
        let closed = c
            .samples
            .iter()
            .map(|s| (s.t, drag.spin_up_speed(tau, it, s.t)))
            .collect();
        let accel = c
            .samples
            .iter()
            .map(|s| (s.t, (s.tau_motor - s.tau_aero) / it))
            .collect();
        write_png(
            &fig(
                format!("Fig. 4: 10 g tail with drag under 0.01 N m ({set})"),
                vec![
                    panel(
                        "(a) tail speed",
                        "time (s)",
                        "tail speed (rad/s)",
                        vec![
                            series("simulated", trace(c, |s| s.tail_speed), SeriesStyle::Line),
                            series("ω∞ tanh(t/t_c)", closed, SeriesStyle::Dashed),
                        ],
                    ),
                    panel(
                        "(b) tail acceleration",
                        "time (s)",
                        "acceleration (rad/s²)",
                        vec![series("simulated", accel, SeriesStyle::Line)],
                    ),
                ],
                2,
            ),
            &dir.join("fig4.png"),
        )?;
    }
    write_png(
        &fig(
            format!("Fig. 5: stand-alone AeroTail against RW tail, same motor ({set})"),
            vec![
                panel(
                    "(a) motor torque",
                    "time (s)",
                    "torque (N m)",
                    per_tail(run, "fig5", |s| s.tau_motor),
                ),
                panel(
                    "(b) aerodynamic torque",
                    "time (s)",
                    "torque (N m)",
                    per_tail(run, "fig5", |s| s.tau_aero),
                ),
                panel(
                    "(c, d) tail speed",
                    "time (s)",
                    "speed (rad/s)",
                    per_tail(run, "fig5", |s| s.tail_speed),
                ),
                panel(
                    "(e, f) tail angle",
                    "time (s)",
                    "angle (rad)",
                    per_tail(run, "fig5", |s| s.theta2),
                ),
            ],
            2,
        ),
        &dir.join("fig5.png"),
    )?;
    write_png(
        &fig(
            format!("Fig. 6: example test, 90° to upright ({set})"),
            vec![
                panel(
                    "(a, d) tail speed",
                    "time (s)",
                    "tail speed (rad/s)",
                    per_tail(run, "example", |s| s.tail_speed),
                ),
                panel(
                    "(b, e) tail angle relative to the leg",
                    "time (s)",
                    "θ2 (rad)",
                    per_tail(run, "example", |s| s.theta2),
                ),
                panel(
                    "(c, f) body angle",
                    "time (s)",
                    "θ1 (rad)",
                    per_tail(run, "example", |s| s.theta1),
                ),
                panel(
                    "motor torque",
                    "time (s)",
                    "torque (N m)",
                    per_tail(run, "example", |s| s.tau_motor),
                ),
            ],
            2,
        ),
        &dir.join("fig6.png"),
    )?;
    let s = &run.summary;
    let xy = |x: &[f64], y: &[f64], scale: f64| -> Vec<(f64, f64)> {
        x.iter().zip(y).map(|(a, b)| (a * scale, *b)).collect()
    };
    let two = |name: &str,
               title: String,
               xl: &str,
               yl: &str,
               x: &[f64],
               rw: &[f64],
               at: &[f64],
               scale: f64|
     -> Result<(), ReportError> {
        write_png(
            &fig(
                title,
                vec![panel(
                    "",
                    xl,
                    yl,
                    vec![
                        series("RW tail", xy(x, rw, scale), SeriesStyle::LinePoints),
                        series("AeroTail", xy(x, at, scale), SeriesStyle::LinePoints),
                    ],
                )],
                1,
            ),
            &dir.join(name),
        )?;
        Ok(())
    };
    two(
        "fig7a.png",
        format!("Fig. 7a / Test 1: peak motor torque ({set})"),
        "body mass (g)",
        "peak torque (N m)",
        &s.test1.body_mass_kg,
        &s.test1.rw_peak_torque_nm,
        &s.test1.aerotail_peak_torque_nm,
        1e3,
    )?;
    two(
        "fig7b.png",
        format!("Fig. 7b / Test 2: peak motor speed ({set})"),
        "correction angle (°)",
        "peak |ω2| (rad/s)",
        &s.test2.correction_deg,
        &s.test2.rw_peak_speed_rad_s,
        &s.test2.aerotail_peak_speed_rad_s,
        1.0,
    )?;
    let t3 = &s.test3;
    let flat = |v: f64| t3.rw_mass_pct.iter().map(|&x| (x, v)).collect::<Vec<_>>();
    write_png(
        &fig(
            format!("Fig. 7c / Test 3: energy against RW tail mass ({set})"),
            vec![panel(
                "",
                "RW tail mass (% of body)",
                "energy (J)",
                vec![
                    series(
                        "RW ∫|τω2|dt",
                        xy(&t3.rw_mass_pct, &t3.rw_energy_abs_j, 1.0),
                        SeriesStyle::LinePoints,
                    ),
                    series(
                        "AeroTail ∫|τω2|dt",
                        flat(t3.aerotail_energy_abs_j),
                        SeriesStyle::Line,
                    ),
                    series(
                        "RW ∫τω2 dt",
                        xy(&t3.rw_mass_pct, &t3.rw_energy_signed_j, 1.0),
                        SeriesStyle::Dashed,
                    ),
                    series(
                        "AeroTail ∫τω2 dt",
                        flat(t3.aerotail_energy_signed_j),
                        SeriesStyle::Dashed,
                    ),
                ],
            )],
            1,
        ),
        &dir.join("fig7c.png"),
    )?;
    let t4 = &s.test4;
    write_png(
        &fig(
            format!("Fig. 7d / Test 4: energy against correction angle ({set})"),
            vec![panel(
                "",
                "correction angle (°)",
                "energy (J)",
                vec![
                    series(
                        "RW ∫|τω2|dt",
                        xy(&t4.correction_deg, &t4.rw_energy_abs_j, 1.0),
                        SeriesStyle::LinePoints,
                    ),
                    series(
                        "AeroTail ∫|τω2|dt",
                        xy(&t4.correction_deg, &t4.aerotail_energy_abs_j, 1.0),
                        SeriesStyle::LinePoints,
                    ),
                    series(
                        "RW ∫τω2 dt",
                        xy(&t4.correction_deg, &t4.rw_energy_signed_j, 1.0),
                        SeriesStyle::Dashed,
                    ),
                    series(
                        "AeroTail ∫τω2 dt",
                        xy(&t4.correction_deg, &t4.aerotail_energy_signed_j, 1.0),
                        SeriesStyle::Dashed,
                    ),
                ],
            )],
            1,
        ),
        &dir.join("fig7d.png"),
    )?;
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
fn rows(s: &Summary) -> Vec<(&'static str, &'static str, String)> {
    let e = &s.example;
    let t2 = &s.test2;
    let t4 = &s.test4;
    let gap = |x: &[f64], a: &[f64], b: &[f64]| {
        x.iter()
            .zip(a.iter().zip(b))
            .max_by(|p, q| {
                (p.1 .0 - p.1 .1)
                    .partial_cmp(&(q.1 .0 - q.1 .1))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .map(|p| *p.0)
    };
    let lower = t4
        .rw_energy_abs_j
        .iter()
        .zip(&t4.aerotail_energy_abs_j)
        .filter(|(r, a)| a < r)
        .count();
    vec![
        (
            "stand-alone 10 g dragged tail: terminal speed",
            "constant speed (Fig. 4)",
            format!(
                "{:.2} rad/s (t95 = {} s)",
                s.standalone.terminal_speed_rad_s,
                opt(s.standalone.t95_s, 3)
            ),
        ),
        (
            "stand-alone energy, AeroTail",
            "4.53 J",
            format!(
                "{:.2} J over {} s",
                s.standalone.aerotail_energy_abs_j, s.standalone.duration_s
            ),
        ),
        (
            "stand-alone energy, RW",
            "11.99 J",
            format!(
                "{:.2} J over {} s",
                s.standalone.rw_energy_abs_j, s.standalone.duration_s
            ),
        ),
        (
            "example: AeroTail peak tail speed",
            "355 rad/s",
            format!("{:.1} rad/s", e.aerotail.peak_tail_speed_rad_s),
        ),
        (
            "example: AeroTail energy",
            "4.05 J",
            format!(
                "{:.2} J (signed {:.2} J)",
                e.aerotail.energy_abs_j, e.aerotail.energy_signed_j
            ),
        ),
        (
            "example: RW peak tail speed / energy",
            "not given",
            format!(
                "{:.1} rad/s, {:.3} J",
                e.rw.peak_tail_speed_rad_s, e.rw.energy_abs_j
            ),
        ),
        (
            "example: overshoots beyond ±1°",
            "one positive, one negative",
            format!(
                "{:?}°",
                e.aerotail
                    .overshoots_deg
                    .iter()
                    .map(|x| (x * 100.0).round() / 100.0)
                    .collect::<Vec<_>>()
            ),
        ),
        (
            "example: settling inside ±1°",
            "within 3 s",
            format!("{} s", opt(e.aerotail.settle_time_s, 3)),
        ),
        (
            "Test 1: mean peak-torque reduction",
            "33.2 %",
            format!("{:.1} %", s.test1.mean_reduction_pct),
        ),
        (
            "Test 2: AeroTail peak speed range",
            "200–400 rad/s",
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
            ),
        ),
        (
            "Test 2: RW peak speed growth over the sweep",
            "triples",
            format!(
                "×{:.1}",
                t2.rw_peak_speed_rad_s.last().unwrap_or(&f64::NAN)
                    / t2.rw_peak_speed_rad_s.first().unwrap_or(&f64::NAN)
            ),
        ),
        (
            "Test 2: reduction at 120°",
            "72.8 %",
            pct(t2.reduction_at_120_pct),
        ),
        (
            "Test 3: AeroTail energy",
            "7.42 J",
            format!(
                "{:.2} J (signed {:.2} J)",
                s.test3.aerotail_energy_abs_j, s.test3.aerotail_energy_signed_j
            ),
        ),
        (
            "Test 3: RW crosses AeroTail at",
            "60 % of body mass",
            format!(
                "{} (abs), {} (signed)",
                pct(s.test3.crossing_pct_abs),
                pct(s.test3.crossing_pct_signed)
            ),
        ),
        (
            "Test 4: AeroTail lower for",
            "most angles",
            format!("{lower} of {} angles", t4.correction_deg.len()),
        ),
        (
            "Test 4: largest gap at",
            "120°",
            format!(
                "{}°",
                opt(
                    gap(
                        &t4.correction_deg,
                        &t4.rw_energy_abs_j,
                        &t4.aerotail_energy_abs_j
                    ),
                    0
                )
            ),
        ),
        (
            "Test 4: energies at 120° (RW / AeroTail)",
            "not given",
            format!(
                "{} / {} J",
                opt(at(&t4.correction_deg, &t4.rw_energy_abs_j, 120.0), 3),
                opt(at(&t4.correction_deg, &t4.aerotail_energy_abs_j, 120.0), 3)
            ),
        ),
    ]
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
