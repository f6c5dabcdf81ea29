//! The two-axis report: `runs.csv`, `twins.csv`, `summary.json`, `report.md`,
//! `tilt_paths.png` (the azimuth sweep seen from above) and `torques.png`.

use std::fmt::Write as _;
use std::path::Path;

use super::paper::ReportError;
use super::plot::{write_png, Figure, Panel, Series, SeriesStyle};
use crate::experiments::two_axis::{RunRow, TwinRow, TwoAxisRuns, TwoAxisSummary};
use crate::experiments::SETTLE_BAND_DEG;
use crate::files::{file_safe, num, number, CsvTable, Num};
use aerotail::robots::two_axis::TwoAxisRun;
use serde::Serialize;

fn io(file: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        file: file.to_path_buf(),
        source,
    }
}

/// The columns of a trajectory CSV ([`write_two_axis_trajectories`]), one row per step: the
/// fields of its row, which the files' header comes from (a test holds the two equal).
pub const TWO_AXIS_TRAJECTORY_COLUMNS: [&str; 33] = [
    "t",
    "tilt_deg",
    "error_pitch_deg",
    "error_roll_deg",
    "lean_x_deg",
    "lean_y_deg",
    "yaw_deg",
    "torque_pitch_nm",
    "torque_roll_nm",
    "tail_speed_pitch_rad_s",
    "tail_speed_roll_rad_s",
    "energy_pitch_j",
    "energy_roll_j",
    "energy_signed_pitch_j",
    "energy_signed_roll_j",
    "motor_angle_pitch_rad",
    "motor_angle_roll_rad",
    "aero_torque_pitch_nm",
    "aero_torque_roll_nm",
    "slip_x_m",
    "slip_y_m",
    "foot_x_m",
    "foot_y_m",
    "foot_z_m",
    "normal_force_n",
    "friction_ratio",
    "contact_points",
    "contact_slip_x_m",
    "contact_slip_y_m",
    "yaw_momentum_gain_kg_m2_s",
    "yaw_torque_impulse_n_m_s",
    "azimuth_deg",
    "initial_tilt_deg",
];

/// The file name of a run's trajectory: `VARIANT_SCENARIO_tiltT_azA.csv`, every character
/// outside `[A-Za-z0-9.-]` replaced by `_`.
pub fn trajectory_file_name(r: &RunRow) -> String {
    let raw = format!(
        "{}_{}_tilt{}_az{}",
        r.variant,
        r.scenario,
        number(r.tilt_deg),
        number(r.azimuth_deg)
    );
    format!("{}.csv", file_safe(&raw, &['.', '-']))
}

/// Writes every run's per-step samples into `dir/trajectories/`, one CSV per run
/// ([`TWO_AXIS_TRAJECTORY_COLUMNS`], named by [`trajectory_file_name`]). Two runs that would share a
/// name are an error, never one file over the other.
pub fn write_two_axis_trajectories(dir: &Path, runs: &TwoAxisRuns) -> Result<(), ReportError> {
    let dir = dir.join("trajectories");
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let mut seen = std::collections::BTreeSet::new();
    for (row, run) in &runs.runs {
        let name = trajectory_file_name(row);
        let file = dir.join(&name);
        if !seen.insert(name) {
            return Err(ReportError::Io {
                file,
                source: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    "two runs share this trajectory file name",
                ),
            });
        }
        write_two_axis_csv(&file, run, row.azimuth_deg, row.tilt_deg)?;
    }
    Ok(())
}

/// Writes one run's per-step samples to `file` ([`TWO_AXIS_TRAJECTORY_COLUMNS`]; the run
/// started from `tilt_deg` towards `azimuth_deg`).
pub fn write_two_axis_csv(
    file: &Path,
    run: &TwoAxisRun,
    azimuth_deg: f64,
    tilt_deg: f64,
) -> Result<(), ReportError> {
    let mut t = crate::files::CsvFile::of_rows::<TrajectoryRow>(file).map_err(io(file))?;
    for x in &run.samples {
        let row = TrajectoryRow {
            t: Num(x.t),
            tilt_deg: Num(x.tilt_deg),
            error_pitch_deg: Num(x.error_deg[0]),
            error_roll_deg: Num(x.error_deg[1]),
            lean_x_deg: Num(x.lean_deg[0]),
            lean_y_deg: Num(x.lean_deg[1]),
            yaw_deg: Num(x.yaw_deg),
            torque_pitch_nm: Num(x.torque_nm[0]),
            torque_roll_nm: Num(x.torque_nm[1]),
            tail_speed_pitch_rad_s: Num(x.tail_speed_rad_s[0]),
            tail_speed_roll_rad_s: Num(x.tail_speed_rad_s[1]),
            energy_pitch_j: Num(x.energy_abs_j[0]),
            energy_roll_j: Num(x.energy_abs_j[1]),
            energy_signed_pitch_j: Num(x.energy_signed_j[0]),
            energy_signed_roll_j: Num(x.energy_signed_j[1]),
            motor_angle_pitch_rad: Num(x.motor_angle_rad[0]),
            motor_angle_roll_rad: Num(x.motor_angle_rad[1]),
            aero_torque_pitch_nm: Num(x.aero_torque_nm[0]),
            aero_torque_roll_nm: Num(x.aero_torque_nm[1]),
            slip_x_m: Num(x.slip_m[0]),
            slip_y_m: Num(x.slip_m[1]),
            foot_x_m: Num(x.foot_m[0]),
            foot_y_m: Num(x.foot_m[1]),
            foot_z_m: Num(x.foot_m[2]),
            normal_force_n: Num(x.normal_force_n),
            friction_ratio: Num(x.friction_ratio),
            contact_points: x.contact_points,
            contact_slip_x_m: Num(x.contact_slip_m[0]),
            contact_slip_y_m: Num(x.contact_slip_m[1]),
            yaw_momentum_gain_kg_m2_s: Num(x.yaw_momentum_gain),
            yaw_torque_impulse_n_m_s: Num(x.yaw_torque_impulse),
            azimuth_deg: Num(azimuth_deg),
            initial_tilt_deg: Num(tilt_deg),
        };
        t.serialize(&row).map_err(io(file))?;
    }
    t.finish().map_err(io(file))
}

/// One row of a trajectory CSV ([`TWO_AXIS_TRAJECTORY_COLUMNS`]): a step's sample, each pair
/// split into its pitch and roll (or `x`, `y`) columns.
#[derive(Clone, Copy, Debug, Default, Serialize)]
struct TrajectoryRow {
    t: Num,
    tilt_deg: Num,
    error_pitch_deg: Num,
    error_roll_deg: Num,
    lean_x_deg: Num,
    lean_y_deg: Num,
    yaw_deg: Num,
    torque_pitch_nm: Num,
    torque_roll_nm: Num,
    tail_speed_pitch_rad_s: Num,
    tail_speed_roll_rad_s: Num,
    energy_pitch_j: Num,
    energy_roll_j: Num,
    energy_signed_pitch_j: Num,
    energy_signed_roll_j: Num,
    motor_angle_pitch_rad: Num,
    motor_angle_roll_rad: Num,
    aero_torque_pitch_nm: Num,
    aero_torque_roll_nm: Num,
    slip_x_m: Num,
    slip_y_m: Num,
    foot_x_m: Num,
    foot_y_m: Num,
    foot_z_m: Num,
    normal_force_n: Num,
    friction_ratio: Num,
    contact_points: usize,
    contact_slip_x_m: Num,
    contact_slip_y_m: Num,
    yaw_momentum_gain_kg_m2_s: Num,
    yaw_torque_impulse_n_m_s: Num,
    azimuth_deg: Num,
    initial_tilt_deg: Num,
}

/// Writes the two-axis study into `dir`.
pub fn write_two_axis(
    dir: &Path,
    s: &TwoAxisSummary,
    runs: &TwoAxisRuns,
) -> Result<(), ReportError> {
    crate::files::create_dir(dir).map_err(io(dir))?;
    write_runs_csv(&dir.join("runs.csv"), s)?;
    write_twins_csv(&dir.join("twins.csv"), s)?;
    super::paper::write_json(&dir.join("summary.json"), s)?;
    write_tilt_paths(&dir.join("tilt_paths.png"), runs)?;
    write_torques(&dir.join("torques.png"), runs)?;
    let md = dir.join("report.md");
    crate::files::write_atomic(&md, markdown(s).as_bytes()).map_err(io(&md))?;
    Ok(())
}

/// A row of `runs.csv`: a [`RunRow`], each pair split into its pitch and roll columns.
#[derive(Clone, Copy, Debug, Default, Serialize)]
struct RunsCsvRow<'a> {
    variant: &'a str,
    scenario: &'a str,
    tilt_deg: Num,
    azimuth_deg: Num,
    balanced: bool,
    fell_at_s: Option<Num>,
    settle_time_s: Option<Num>,
    final_tilt_deg: Num,
    max_tilt_deg: Num,
    peak_torque_pitch_nm: Num,
    peak_torque_roll_nm: Num,
    peak_tail_speed_pitch_rad_s: Num,
    peak_tail_speed_roll_rad_s: Num,
    energy_pitch_j: Num,
    energy_roll_j: Num,
    max_slip_mm: Num,
    max_contact_slip_mm: Num,
    yaw_momentum_gain_kg_m2_s: Num,
    yaw_torque_impulse_n_m_s: Num,
    final_yaw_deg: Num,
    max_yaw_deg: Num,
    error: &'a str,
    end_s: Num,
    electrical_pitch_j: Num,
    electrical_roll_j: Num,
    electrical_regen_pitch_j: Num,
    electrical_regen_roll_j: Num,
}

impl<'a> From<&'a RunRow> for RunsCsvRow<'a> {
    fn from(r: &'a RunRow) -> Self {
        Self {
            variant: &r.variant,
            scenario: &r.scenario,
            tilt_deg: Num(r.tilt_deg),
            azimuth_deg: Num(r.azimuth_deg),
            balanced: r.balanced,
            fell_at_s: num(r.fell_at_s),
            settle_time_s: num(r.settle_time_s),
            final_tilt_deg: Num(r.final_tilt_deg),
            max_tilt_deg: Num(r.max_tilt_deg),
            peak_torque_pitch_nm: Num(r.peak_torque_nm[0]),
            peak_torque_roll_nm: Num(r.peak_torque_nm[1]),
            peak_tail_speed_pitch_rad_s: Num(r.peak_tail_speed_rad_s[0]),
            peak_tail_speed_roll_rad_s: Num(r.peak_tail_speed_rad_s[1]),
            energy_pitch_j: Num(r.energy_abs_j[0]),
            energy_roll_j: Num(r.energy_abs_j[1]),
            max_slip_mm: Num(r.max_slip_mm),
            max_contact_slip_mm: Num(r.max_contact_slip_mm),
            yaw_momentum_gain_kg_m2_s: Num(r.yaw_momentum_gain),
            yaw_torque_impulse_n_m_s: Num(r.yaw_torque_impulse),
            final_yaw_deg: Num(r.final_yaw_deg),
            max_yaw_deg: Num(r.max_yaw_deg),
            error: r.error.as_deref().unwrap_or_default(),
            end_s: Num(r.end_s),
            electrical_pitch_j: Num(r.energy_drawn_j[0]),
            electrical_roll_j: Num(r.energy_drawn_j[1]),
            electrical_regen_pitch_j: Num(r.energy_regen_j[0]),
            electrical_regen_roll_j: Num(r.energy_regen_j[1]),
        }
    }
}

/// `runs.csv`: one row per run.
fn write_runs_csv(file: &Path, s: &TwoAxisSummary) -> Result<(), ReportError> {
    let mut t = CsvTable::of_rows::<RunsCsvRow>();
    for r in &s.runs {
        t.serialize(&RunsCsvRow::from(r)).map_err(io(file))?;
    }
    t.write(file).map_err(io(file))?;
    Ok(())
}

/// A row of `twins.csv`: a [`TwinRow`], each pair split into its 3D and planar columns.
#[derive(Clone, Copy, Debug, Default, Serialize)]
struct TwinsCsvRow<'a> {
    axis: &'a str,
    roll_tail_height_m: Num,
    tilt_deg: Num,
    rms_diff_deg: Num,
    peak_torque_3d_nm: Num,
    peak_torque_planar_nm: Num,
    peak_tail_speed_3d_rad_s: Num,
    peak_tail_speed_planar_rad_s: Num,
    energy_3d_j: Num,
    energy_planar_j: Num,
    other_axis_max_deg: Num,
    max_yaw_deg: Num,
}

impl<'a> From<&'a TwinRow> for TwinsCsvRow<'a> {
    fn from(w: &'a TwinRow) -> Self {
        Self {
            axis: &w.axis,
            roll_tail_height_m: Num(w.roll_tail_height_m),
            tilt_deg: Num(w.tilt_deg),
            rms_diff_deg: Num(w.rms_diff_deg),
            peak_torque_3d_nm: Num(w.peak_torque_nm[0]),
            peak_torque_planar_nm: Num(w.peak_torque_nm[1]),
            peak_tail_speed_3d_rad_s: Num(w.peak_tail_speed_rad_s[0]),
            peak_tail_speed_planar_rad_s: Num(w.peak_tail_speed_rad_s[1]),
            energy_3d_j: Num(w.energy_abs_j[0]),
            energy_planar_j: Num(w.energy_abs_j[1]),
            other_axis_max_deg: Num(w.other_axis_max_deg),
            max_yaw_deg: Num(w.max_yaw_deg),
        }
    }
}

/// `twins.csv`: one row per axis against its planar twin.
fn write_twins_csv(file: &Path, s: &TwoAxisSummary) -> Result<(), ReportError> {
    let mut t = CsvTable::of_rows::<TwinsCsvRow>();
    for w in &s.twins {
        t.serialize(&TwinsCsvRow::from(w)).map_err(io(file))?;
    }
    t.write(file).map_err(io(file))?;
    Ok(())
}

/// `tilt_paths.png`: the top's path from 30° at every azimuth, seen from above, one panel per law.
fn write_tilt_paths(file: &Path, runs: &TwoAxisRuns) -> Result<(), ReportError> {
    let path_series = |variant: &str| -> Vec<Series> {
        runs.runs
            .iter()
            .filter(|(r, _)| r.variant == variant && r.scenario == "tilt")
            .map(|(r, run)| Series {
                name: format!("{:.0}°", r.azimuth_deg),
                points: run
                    .samples
                    .iter()
                    .step_by(5)
                    .map(|x| (x.lean_deg[0], x.lean_deg[1]))
                    .collect(),
                style: SeriesStyle::Line,
            })
            .collect()
    };
    let top = |title: &str, variant: &str| Panel {
        title: title.into(),
        x_label: "lean towards +x (deg)".into(),
        y_label: "lean towards +y (deg)".into(),
        series: path_series(variant),
    };
    write_png(
        &Figure {
            title:
                "Two AeroTails on a point foot: the top's path from 30° at every azimuth (top view)"
                    .into(),
            panels: vec![
                top("full law", "all"),
                top("without the body's Euler term", "no-euler"),
                top("without yaw compensation (world axes)", "no-yaw"),
                top("no compensation", "none"),
            ],
            columns: 2,
            width_px: 1400,
            height_px: 1300,
        },
        file,
    )?;
    Ok(())
}

/// `torques.png`: each tail's motor torque over time, full law, from 30° at four azimuths.
fn write_torques(file: &Path, runs: &TwoAxisRuns) -> Result<(), ReportError> {
    let tilt_runs: Vec<_> = runs
        .runs
        .iter()
        .filter(|(r, _)| r.variant == "all" && r.scenario == "tilt")
        .collect();
    let torque = |tail: usize| Panel {
        title: format!("{} tail", ["pitch", "roll"][tail]),
        x_label: "t (s)".into(),
        y_label: "motor torque (N m)".into(),
        series: tilt_runs
            .iter()
            .filter(|(r, _)| [0.0, 30.0, 60.0, 90.0].contains(&r.azimuth_deg))
            .map(|(r, run)| Series {
                name: format!("{:.0}°", r.azimuth_deg),
                points: run
                    .samples
                    .iter()
                    .step_by(5)
                    .map(|x| (x.t, x.torque_nm[tail]))
                    .collect(),
                style: SeriesStyle::Line,
            })
            .collect(),
    };
    write_png(
        &Figure {
            title: "Two AeroTails from 30°, full law: each tail's torque".into(),
            panels: vec![torque(0), torque(1)],
            columns: 1,
            width_px: 1200,
            height_px: 1000,
        },
        file,
    )?;
    Ok(())
}

fn opt(x: Option<f64>) -> String {
    x.map_or("—".into(), |v| format!("{v:.2}"))
}

fn row_md(r: &RunRow) -> String {
    format!(
        "| {} | {} | {:.0}° | {:.0}° | {} | {} | {:.2}° | {:.2}° | {:.4} / {:.4} | {:.0} / {:.0} | {:.3} / {:.3} | {:.2} | {:.1}° |",
        r.variant,
        r.scenario,
        r.tilt_deg,
        r.azimuth_deg,
        match (&r.error, r.fell_at_s, r.balanced) {
            (Some(_), _, _) => format!("blew up at {:.2} s", r.end_s),
            (_, Some(t), _) => format!("fell at {t:.2} s"),
            (_, _, true) => "yes".into(),
            _ => "no".into(),
        },
        opt(r.settle_time_s),
        r.max_tilt_deg,
        r.final_tilt_deg,
        r.peak_torque_nm[0],
        r.peak_torque_nm[1],
        r.peak_tail_speed_rad_s[0],
        r.peak_tail_speed_rad_s[1],
        r.energy_abs_j[0],
        r.energy_abs_j[1],
        r.max_slip_mm,
        r.max_yaw_deg,
    )
}

/// The console table: each variant's balanced count over the azimuth sweep, the largest
/// settling time, yaw and contact slip of its balanced runs ("—" where none balanced: a run
/// that fell or blew up has no settling time, and its yaw and slip are not the law's), and the
/// twins.
pub fn two_axis_table(s: &TwoAxisSummary) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "  {:22} {:>9} {:>12} {:>11} {:>11}",
        "law", "balanced", "settle (s)", "max yaw", "slip (mm)"
    );
    let mut variants: Vec<&str> = Vec::new();
    for r in &s.runs {
        if r.scenario == "tilt" && !variants.contains(&r.variant.as_str()) {
            variants.push(&r.variant);
        }
    }
    for v in variants {
        let rows: Vec<&RunRow> = s
            .runs
            .iter()
            .filter(|r| r.scenario == "tilt" && r.variant == v)
            .collect();
        let balanced: Vec<&RunRow> = rows.iter().copied().filter(|r| r.balanced).collect();
        // The largest over the balanced runs, right-aligned in `width`, or "—" when none
        // balanced.
        let most = |f: &dyn Fn(&RunRow) -> Option<f64>, width: usize, digits: usize, unit: &str| {
            match balanced.iter().filter_map(|r| f(r)).reduce(f64::max) {
                Some(x) => format!("{:>width$}{unit}", format!("{x:.digits$}")),
                None => format!("{:>width$}{}", "—", " ".repeat(unit.chars().count())),
            }
        };
        let settle = most(&|r| r.settle_time_s, 12, 2, "");
        let yaw = most(&|r| Some(r.max_yaw_deg), 10, 0, "°");
        let slip = most(&|r| Some(r.max_contact_slip_mm), 11, 4, "");
        let _ = writeln!(
            out,
            "  {v:22} {:>6}/{:<2} {settle} {yaw} {slip}",
            balanced.len(),
            rows.len()
        );
    }
    let _ = writeln!(
        out,
        "  (settle, max yaw and slip: the largest over a law's balanced runs; — where none did)"
    );
    for w in &s.twins {
        let _ = writeln!(
            out,
            "  {} axis alone (roll tail {:.2} m up) against its planar twin: {:.3}° RMS",
            w.axis, w.roll_tail_height_m, w.rms_diff_deg
        );
    }
    out
}

fn markdown(s: &TwoAxisSummary) -> String {
    let mut md = String::new();
    let j = s.inertia_kg_m2;
    let _ = writeln!(
        md,
        "# Two AeroTails balancing pitch and roll on a point foot (3D contact)\n"
    );
    let _ = writeln!(md, "The robot of `aerotail urdf --tail-kind aerotail --tails 2` (`urdf/monopod_aerotail_2tails.urdf`): the reference monopod with a pitch tail about `y` at the body and a roll tail about `x` on a massless mast 11 cm above it, 0.1 g each with two 5 cm² inducers, on a 1 mm ball foot standing free on a ground with friction 1; the body (a 1.5 cm, 20 g sphere) has drag faces of `C_D` 0.47. rapier at 1 ms with four sub-steps and the crate's exact contacts (`aerotail::rapier::ContactSettings::EXACT`); `max_contact_slip_mm` in `runs.csv` is the sliding of the ball's material point at the contact (0 for rolling), and `yaw_momentum_gain_kg_m2_s` beside `yaw_torque_impulse_n_m_s` is the yaw's angular-momentum budget about the vertical through the contact (equal when it closes). The law (`aerotail::control::two_axis`) runs the paper's computed-torque PD on each tail's axis with the reference gains; its model from the loaded bodies: `J` = [[{:.4e}, {:.1e}], [{:.1e}, {:.4e}]] kg·m² about the foot, `G` = {:.4} N·m, `It` = {:.3e} kg·m² per tail. Settled means within ±{SETTLE_BAND_DEG}° to the end.\n", j[0][0], j[0][1], j[1][0], j[1][1], s.gravity_coefficient_nm, s.spin_inertia_kg_m2[0]);
    let _ = writeln!(
        md,
        "![the azimuth sweep from above](tilt_paths.png)\n\n![each tail's torque](torques.png)\n"
    );
    let _ = writeln!(
        md,
        "## The azimuth sweep, with and without each compensation\n"
    );
    md.push_str("```text\n");
    md.push_str(&two_axis_table(s));
    md.push_str("```\n\n");
    let head = "| law | scenario | tilt | azimuth | balanced | settle (s) | max tilt | final tilt | peak τ pitch / roll (N·m) | peak ω pitch / roll (rad/s) | energy pitch / roll (J) | max slip (mm) | max yaw |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |";
    let _ = writeln!(md, "{head}");
    for r in s.runs.iter().filter(|r| r.scenario == "tilt") {
        let _ = writeln!(md, "{}", row_md(r));
    }
    let _ = writeln!(md, "\n## Larger tilts, pushes and side gusts (full law)\n");
    let _ = writeln!(md, "Pushes: every 2 s from 1 s, each from a direction drawn from a fixed seed, 60 s. Gusts: `V (1 − cos 2πt/T)/2` along `+y` over `T` = 1 s from 1 s, from upright.\n");
    let _ = writeln!(md, "{head}");
    for r in s.runs.iter().filter(|r| r.scenario != "tilt") {
        let _ = writeln!(md, "{}", row_md(r));
    }
    let _ = writeln!(md, "\n## Each axis against its planar twin\n");
    let _ = writeln!(md, "One axis tilted alone (azimuth 0° for pitch, 90° for roll), the other tail idle, against the planar model with the same `Jb`, `G` and tail (mass, drag), the same law and gains (RK4 at 0.1 ms).\n");
    let _ = writeln!(md, "| axis | roll tail height (m) | RMS 3D − planar | peak τ 3D / planar (N·m) | peak ω 3D / planar (rad/s) | energy 3D / planar (J) | other axis max | max yaw |\n| --- | --- | --- | --- | --- | --- | --- | --- |");
    for w in &s.twins {
        let _ = writeln!(md, "| {} | {:.2} | {:.3}° | {:.5} / {:.5} | {:.1} / {:.1} | {:.3} / {:.3} | {:.4}° | {:.2}° |", w.axis, w.roll_tail_height_m, w.rms_diff_deg, w.peak_torque_nm[0], w.peak_torque_nm[1], w.peak_tail_speed_rad_s[0], w.peak_tail_speed_rad_s[1], w.energy_abs_j[0], w.energy_abs_j[1], w.other_axis_max_deg, w.max_yaw_deg);
    }
    let balanced = |v: &str| {
        let rows: Vec<&RunRow> = s
            .runs
            .iter()
            .filter(|r| r.scenario == "tilt" && r.variant == v)
            .collect();
        format!(
            "{}/{}",
            rows.iter().filter(|r| r.balanced).count(),
            rows.len()
        )
    };
    let max_yaw = s
        .runs
        .iter()
        .filter(|r| r.scenario == "tilt" && r.variant == "all")
        .map(|r| r.max_yaw_deg)
        .fold(0.0, f64::max);
    let scenario = |name: &str| s.runs.iter().find(|r| r.scenario == name);
    let twin = |h: f64| {
        s.twins
            .iter()
            .find(|w| w.axis == "roll" && (w.roll_tail_height_m - h).abs() < 1e-9)
            .map_or(f64::NAN, |w| w.rms_diff_deg)
    };
    let pitch = s
        .twins
        .iter()
        .find(|w| w.axis == "pitch")
        .map_or(f64::NAN, |w| w.rms_diff_deg);
    let _ = writeln!(md, "\n## Where and why the two-axis run departs\n");
    let _ = writeln!(md, "Balanced over the 12 azimuths: full law {}, without the body's Euler term {}, without the tails' gyroscopic term {}, without the inertia's cross terms {}, without yaw compensation {}, with none {}.\n", balanced("all"), balanced("no-euler"), balanced("no-gyroscopic"), balanced("no-cross-inertia"), balanced("no-yaw"), balanced("none"));
    let _ = writeln!(md, "- **Yaw.** Nothing holds the robot's yaw: a point foot gives no torsional friction and neither tail acts about the leg. The tails' gyroscopic torque `−ω × h` and the body's own Euler term put yaw torque on a body whose yaw inertia is about 1/70 of its tilt inertia, so a tilt that is not along a tail's axis leaves the robot turning (up to {max_yaw:.0}° here, the `max yaw` column; a tilt along an axis stays within a few degrees). A law that measures its errors on the world's axes (`no-yaw`) then drives each tail about an axis that has turned away from where it acts. Measured on the tails' own axes, with the spin about the leg taken out of the rates, the turning costs little.");
    let _ = writeln!(md, "- **The body's Euler term** `ω × J ω` about the foot: when the robot yaws at `Ω` while tilting at `ω_h` it is `Ω (J_h − J_zz) u × ω_h`, of the order of gravity's moment here once the yaw rate reaches a few rad/s. Compare the `all` and `no-euler` rows.");
    let _ = writeln!(md, "- **The tails' gyroscopic torque**, `It s` up to {:.1e} N·m·s for these 0.1 g tails: compare `all` and `no-gyroscopic`.", s.spin_inertia_kg_m2[0] * 350.0);
    let _ = writeln!(md, "- **Cross terms of the inertia**: `J` above, in the leg's frame, has off-diagonal {:.1e} kg·m² for this symmetric robot; compare `all` and `no-cross-inertia`.", j[0][1]);
    let _ = writeln!(md, "- **One axis alone** against the planar model: pitch {pitch:.3}° RMS. The roll axis departs more, and the departure grows with the roll tail's height: {:.2}° at 0.10 m, {:.2}° at 0.11 m, {:.2}° at 0.20 m, {:.2}° at 0.30 m. Its inducers ride on the mast, so the body's own motion adds `ω × r` airspeed there, and the spinning faces see `ω l ± v` (docs/model.md §6): a net force `≈ 2 ρ C_D A ω l v` against the motion, a damping the planar model lacks, larger the higher the tail.", twin(0.1), twin(0.11), twin(0.2), twin(0.3));
    if let Some(g) = scenario("gust-2m/s") {
        let _ = writeln!(md, "- **Side gusts** along `y` act on the roll tail, whose faces turn in the `y–z` plane: spinning at `ω l` they meet the wind at `ω l ± v`, the same net force on the mast top; the pitch tail's faces stay parallel to a `y` wind. A 2 m/s gust tilts the robot {:.1}° at most (peak roll-tail torque {:.4} N·m); see the gust rows for 1–4 m/s.", g.max_tilt_deg, g.peak_torque_nm[1]);
    }
    let _ = writeln!(md, "- **Pushes** accumulate yaw: each recovery adds yaw momentum and nothing removes it but the body's small drag (the push rows' `max yaw`).");
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::header;

    /// The documented trajectory columns are the row's fields, in order.
    #[test]
    fn the_trajectory_columns_are_the_row_fields() {
        assert_eq!(header::<TrajectoryRow>(), TWO_AXIS_TRAJECTORY_COLUMNS);
    }
}
