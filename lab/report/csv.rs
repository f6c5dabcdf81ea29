//! CSV files: trajectories (the columns other tools read) and sweep tables.

use crate::files::{optional, CsvFile, CsvTable, Num};
use aerotail::planar::Sample;
use serde::Serialize;
use std::path::Path;

/// The trajectory columns, in order (README.md, "The command line"): the fields of a
/// trajectory row, which the files' header comes from (a test holds the two equal).
pub const TRAJECTORY_COLUMNS: &str =
    "t,theta1,omega1,theta2,omega2,tail_speed,tau_motor,tau_aero,energy_abs,energy_signed";

/// One trajectory row ([`TRAJECTORY_COLUMNS`]): a [`Sample`] as its CSV columns.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub(crate) struct TrajectoryRow {
    t: Num,
    theta1: Num,
    omega1: Num,
    theta2: Num,
    omega2: Num,
    tail_speed: Num,
    tau_motor: Num,
    tau_aero: Num,
    energy_abs: Num,
    energy_signed: Num,
}

impl From<&Sample> for TrajectoryRow {
    fn from(s: &Sample) -> Self {
        Self {
            t: Num(s.t),
            theta1: Num(s.theta1),
            omega1: Num(s.omega1),
            theta2: Num(s.theta2),
            omega2: Num(s.omega2),
            tail_speed: Num(s.tail_speed),
            tau_motor: Num(s.tau_motor),
            tau_aero: Num(s.tau_aero),
            energy_abs: Num(s.energy_abs),
            energy_signed: Num(s.energy_signed),
        }
    }
}

/// The leading `tail` column of a file of several trajectories.
#[derive(Clone, Copy, Debug, Default, Serialize)]
struct Label<'a> {
    tail: &'a str,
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
    if runs.len() == 1 && runs[0].0.is_empty() {
        write_strided(path, runs, stride, |_, s| TrajectoryRow::from(s))
    } else {
        write_strided(path, runs, stride, |tail, s| {
            (Label { tail }, TrajectoryRow::from(s))
        })
    }
}

/// Writes every `stride`-th sample of each run (and always its last) as `row(label, sample)`.
fn write_strided<'a, R: Serialize + Default>(
    path: &Path,
    runs: &[(&'a str, &[Sample])],
    stride: usize,
    row: impl Fn(&'a str, &Sample) -> R,
) -> std::io::Result<()> {
    let mut table = CsvFile::of_rows::<R>(path)?;
    let stride = stride.max(1);
    for (label, samples) in runs {
        for (i, s) in samples.iter().enumerate() {
            if i % stride == 0 || i + 1 == samples.len() {
                table.serialize(&row(label, s))?;
            }
        }
    }
    table.finish()
}

/// Writes a table: a header and rows of numbers (`None` is written empty). Its rows are not a
/// struct: the paper's test tables are built column by column from the summary.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::header;

    /// The documented columns are the row's fields, in order, with and without the label.
    #[test]
    fn the_trajectory_columns_are_the_row_fields() {
        let columns: Vec<&str> = TRAJECTORY_COLUMNS.split(',').collect();
        assert_eq!(header::<TrajectoryRow>(), columns);
        let labelled = header::<(Label, TrajectoryRow)>();
        assert_eq!(labelled[0], "tail");
        assert_eq!(labelled[1..], columns);
    }

    /// A row is written as `number` writes each value: `5`, not `5.0`; `1e-7` in full.
    #[test]
    fn a_row_is_written_with_the_numbers_text() {
        let s = Sample {
            t: 5.0,
            theta1: 1e-7,
            omega1: -0.25,
            theta2: f64::NAN,
            omega2: 1e300,
            ..Sample::default()
        };
        let mut t = CsvTable::of_rows::<TrajectoryRow>();
        t.serialize(&TrajectoryRow::from(&s)).unwrap();
        let text = String::from_utf8(t.into_bytes()).unwrap();
        let row = text.lines().nth(1).unwrap();
        let expected: Vec<String> = [s.t, s.theta1, s.omega1, s.theta2, s.omega2, 0.0, 0.0, 0.0]
            .into_iter()
            .chain([0.0, 0.0])
            .map(crate::files::number)
            .collect();
        assert_eq!(row, expected.join(","));
    }
}
