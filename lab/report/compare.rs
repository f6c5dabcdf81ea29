//! Outputs of a two-engine run: rapier.csv (with the foot's columns), compare.json, compare.png.

use super::csv::TrajectoryRow;
use super::paper::ReportError;
use super::plot::{write_png, Figure, Panel, Series, SeriesStyle};
use crate::experiments::Comparison;
use crate::files::Num;
use aerotail::planar::Sample;
use aerotail::robots::monopod::MonopodRun;
use serde::Serialize;
use std::path::Path;

/// The extra columns of a 3D run, after the planar ones: the fields of its foot row, which the
/// file's header comes from (a test holds the two equal).
pub const FOOT_COLUMNS: &str =
    "foot_normal_force_n,friction_ratio,slip_x_m,slip_y_m,lift_m,roll_deg,yaw_deg";

fn io(file: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        file: file.to_path_buf(),
        source,
    }
}

/// The foot's columns of a 3D run's row ([`FOOT_COLUMNS`]).
#[derive(Clone, Copy, Debug, Default, Serialize)]
struct FootRow {
    foot_normal_force_n: Num,
    friction_ratio: Num,
    slip_x_m: Num,
    slip_y_m: Num,
    lift_m: Num,
    roll_deg: Num,
    yaw_deg: Num,
}

/// Writes a 3D run: the trajectory columns, then the foot's.
pub fn write_rapier_csv(path: &Path, run: &MonopodRun) -> Result<(), ReportError> {
    let mut table =
        crate::files::CsvFile::of_rows::<(TrajectoryRow, FootRow)>(path).map_err(io(path))?;
    for (s, ft) in run.samples.iter().zip(&run.foot) {
        let foot = FootRow {
            foot_normal_force_n: Num(ft.normal_force_n),
            friction_ratio: Num(ft.friction_ratio),
            slip_x_m: Num(ft.slip_x_m),
            slip_y_m: Num(ft.slip_y_m),
            lift_m: Num(ft.lift_m),
            roll_deg: Num(ft.roll_deg),
            yaw_deg: Num(ft.yaw_deg),
        };
        table
            .serialize(&(TrajectoryRow::from(s), foot))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The documented columns are the rows' fields, in order.
    #[test]
    fn the_foot_columns_are_the_row_fields() {
        let columns: Vec<String> = super::super::csv::TRAJECTORY_COLUMNS
            .split(',')
            .chain(FOOT_COLUMNS.split(','))
            .map(String::from)
            .collect();
        assert_eq!(crate::files::header::<(TrajectoryRow, FootRow)>(), columns);
    }
}
