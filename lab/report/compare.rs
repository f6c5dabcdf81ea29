//! Outputs of a two-engine run: rapier.csv (with the foot's columns), compare.json, compare.png.

use super::paper::ReportError;
use super::plot::{write_png, Figure, Panel, Series, SeriesStyle};
use crate::experiments::Comparison;
use crate::files::number;
use aerotail::planar::Sample;
use aerotail::robots::monopod::MonopodRun;
use serde::Serialize;
use std::path::Path;

/// The extra columns of a 3D run, after the planar ones.
pub const FOOT_COLUMNS: &str =
    "foot_normal_force_n,friction_ratio,slip_x_m,slip_y_m,lift_m,roll_deg,yaw_deg";

fn io(file: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        file: file.to_path_buf(),
        source,
    }
}

/// Writes a 3D run: the trajectory columns, then the foot's.
pub fn write_rapier_csv(path: &Path, run: &MonopodRun) -> Result<(), ReportError> {
    let mut table = crate::files::CsvFile::create(
        path,
        super::csv::trajectory_header().chain(FOOT_COLUMNS.split(',')),
    )
    .map_err(io(path))?;
    for (s, ft) in run.samples.iter().zip(&run.foot) {
        let foot = [
            ft.normal_force_n,
            ft.friction_ratio,
            ft.slip_x_m,
            ft.slip_y_m,
            ft.lift_m,
            ft.roll_deg,
            ft.yaw_deg,
        ];
        table
            .push(super::csv::row(s).into_iter().chain(foot.map(number)))
            .map_err(io(path))?;
    }
    table.finish().map_err(io(path))
}

/// `compare.json`.
#[derive(Serialize)]
struct CompareFile<'a> {
    #[serde(flatten)]
    cmp: &'a Comparison,
    /// When the 3D robot fell, s (`null`: it did not).
    fell_at_s: Option<f64>,
    /// The 3D run against the massless ideal AeroTail (mass+drag tails only).
    massless_ideal: Option<Comparison>,
}

/// Writes compare.json (the comparisons as computed by the caller,
/// [`crate::experiments::Comparison::of`]) and compare.png (θ1 and tail speed, planar against
/// 3D) into `dir`.
pub fn write_compare(
    dir: &Path,
    title: &str,
    planar: &[Sample],
    rapier: &MonopodRun,
    massless: Option<&[Sample]>,
    cmp: &Comparison,
    massless_ideal: Option<Comparison>,
) -> Result<(), ReportError> {
    let file = dir.join("compare.json");
    let body = CompareFile {
        cmp,
        fell_at_s: rapier.fell_at_s,
        massless_ideal,
    };
    super::paper::write_json(&file, &body)?;
    let theta = against(planar, rapier, massless, |s| s.theta1.to_degrees());
    let speed = against(planar, rapier, massless, |s| s.tail_speed);
    write_png(
        &Figure {
            title: format!("{title}: planar model against rapier 3D"),
            panels: vec![
                Panel {
                    title: "body angle".into(),
                    x_label: "time (s)".into(),
                    y_label: "θ1 (°)".into(),
                    series: theta,
                },
                Panel {
                    title: "tail speed".into(),
                    x_label: "time (s)".into(),
                    y_label: "φ̇ (rad/s)".into(),
                    series: speed,
                },
            ],
            columns: 1,
            width_px: 1200,
            height_px: 900,
        },
        &dir.join("compare.png"),
    )?;
    Ok(())
}

/// `f` against time for the planar run (solid), the 3D run (dashed) and, if given, the planar
/// run with the massless AeroTail (solid).
fn against(
    planar: &[Sample],
    rapier: &MonopodRun,
    massless: Option<&[Sample]>,
    f: fn(&Sample) -> f64,
) -> Vec<Series> {
    let line = |name: &str, s: &[Sample], style| Series {
        name: name.into(),
        points: s.iter().map(|x| (x.t, f(x))).collect(),
        style,
    };
    let mut lines = vec![
        line("planar", planar, SeriesStyle::Line),
        line("rapier 3D", &rapier.samples, SeriesStyle::Dashed),
    ];
    if let Some(m) = massless {
        lines.push(line("planar, massless AeroTail", m, SeriesStyle::Line));
    }
    lines
}
