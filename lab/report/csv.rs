//! CSV files: trajectories (the columns other tools read) and sweep tables.

use crate::files::{number, optional, CsvTable};
use aerotail::planar::Sample;
use std::path::Path;

/// The trajectory columns, in order (README.md, "The command line").
pub const TRAJECTORY_COLUMNS: &str =
    "t,theta1,omega1,theta2,omega2,tail_speed,tau_motor,tau_aero,energy_abs,energy_signed";

/// The trajectory column names, in order.
pub(crate) fn trajectory_header() -> impl Iterator<Item = &'static str> {
    TRAJECTORY_COLUMNS.split(',')
}

/// One trajectory row, in [`TRAJECTORY_COLUMNS`] order.
pub(crate) fn row(s: &Sample) -> [String; 10] {
    [
        s.t,
        s.theta1,
        s.omega1,
        s.theta2,
        s.omega2,
        s.tail_speed,
        s.tau_motor,
        s.tau_aero,
        s.energy_abs,
        s.energy_signed,
    ]
    .map(number)
}

/// Writes a trajectory, every `stride`-th sample (and always the last).
pub fn write_trajectory_csv(path: &Path, samples: &[Sample], stride: usize) -> std::io::Result<()> {
    write_labelled_trajectories_csv(path, &[("", samples)], stride)
}

/// Writes several trajectories into one file with a leading `tail` column (or none when the
/// single label is empty).
pub fn write_labelled_trajectories_csv(
    path: &Path,
    runs: &[(&str, &[Sample])],
    stride: usize,
) -> std::io::Result<()> {
    let labelled = !(runs.len() == 1 && runs[0].0.is_empty());
    let label_column = labelled.then_some("tail");
    let mut table =
        crate::files::CsvFile::create(path, label_column.into_iter().chain(trajectory_header()))?;
    let stride = stride.max(1);
    for (label, samples) in runs {
        for (i, s) in samples.iter().enumerate() {
            if i % stride == 0 || i + 1 == samples.len() {
                let label = labelled.then(|| label.to_string());
                table.push(label.into_iter().chain(row(s)))?;
            }
        }
    }
    table.finish()
}

/// Writes a table: a header and rows of numbers (`None` is written empty).
pub fn write_table_csv(
    path: &Path,
    header: &[&str],
    rows: &[Vec<Option<f64>>],
) -> std::io::Result<()> {
    let mut table = CsvTable::new(header);
    for r in rows {
        table.push(r.iter().map(|c| optional(*c)))?;
    }
    table.write(path)
}
