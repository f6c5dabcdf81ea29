//! `aerotail balance`'s files: `summary.json`, `trajectory.csv` and `balance.png`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use aerotail::robots::balance::BalanceSample;

use super::plot::{write_png, Figure, Panel, Series, SeriesStyle};
use crate::experiments::balance::BalanceOutcome;
use crate::files::{CsvFile, Num};

/// One row of `trajectory.csv`.
#[derive(Clone, Debug, Default, Serialize)]
struct TrajectoryRow {
    t_s: Num,
    tilt_deg: Num,
    error_0_deg: Num,
    error_1_deg: Num,
    torque_0_nm: Num,
    torque_1_nm: Num,
    tail_speed_0_rad_s: Num,
    tail_speed_1_rad_s: Num,
    energy_0_j: Num,
    energy_1_j: Num,
    aero_torque_0_nm: Num,
    aero_torque_1_nm: Num,
    contact_slip_mm: Num,
    normal_force_n: Num,
    friction_ratio: Num,
    normal_force_0_n: Num,
    normal_force_1_n: Num,
    electrical_0_j: Num,
    electrical_1_j: Num,
    electrical_regen_0_j: Num,
    electrical_regen_1_j: Num,
}

impl From<&BalanceSample> for TrajectoryRow {
    fn from(s: &BalanceSample) -> Self {
        Self {
            t_s: Num(s.t),
            tilt_deg: Num(s.tilt_deg),
            error_0_deg: Num(s.error_deg[0]),
            error_1_deg: Num(s.error_deg[1]),
            torque_0_nm: Num(s.torque_nm[0]),
            torque_1_nm: Num(s.torque_nm[1]),
            tail_speed_0_rad_s: Num(s.tail_speed_rad_s[0]),
            tail_speed_1_rad_s: Num(s.tail_speed_rad_s[1]),
            energy_0_j: Num(s.energy_abs_j[0]),
            energy_1_j: Num(s.energy_abs_j[1]),
            aero_torque_0_nm: Num(s.aero_torque_nm[0]),
            aero_torque_1_nm: Num(s.aero_torque_nm[1]),
            contact_slip_mm: Num(1e3 * s.contact_slip_m),
            normal_force_n: Num(s.normal_force_n),
            friction_ratio: Num(s.friction_ratio),
            normal_force_0_n: Num(s.foot_normal_force_n[0]),
            normal_force_1_n: Num(s.foot_normal_force_n[1]),
            electrical_0_j: Num(s.energy_drawn_j[0]),
            electrical_1_j: Num(s.energy_drawn_j[1]),
            electrical_regen_0_j: Num(s.energy_regen_j[0]),
            electrical_regen_1_j: Num(s.energy_regen_j[1]),
        }
    }
}

/// Writes `dir/summary.json`, `dir/trajectory.csv` and `dir/balance.png`; returns their paths.
pub fn write_balance(out: &BalanceOutcome, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    use anyhow::Context;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let summary = dir.join("summary.json");
    let json = serde_json::to_string_pretty(&out.summary)? + "\n";
    crate::files::write_atomic(&summary, json.as_bytes())
        .with_context(|| format!("writing {}", summary.display()))?;
    let csv = dir.join("trajectory.csv");
    let mut f = CsvFile::of_rows::<TrajectoryRow>(&csv)
        .with_context(|| format!("writing {}", csv.display()))?;
    for s in &out.run.samples {
        f.serialize(&TrajectoryRow::from(s))?;
    }
    f.finish()
        .with_context(|| format!("writing {}", csv.display()))?;
    let png = dir.join("balance.png");
    write_png(&figure(out), &png)?;
    Ok(vec![summary, csv, png])
}

fn figure(out: &BalanceOutcome) -> Figure {
    let s = &out.run.samples;
    let m = &out.summary.model;
    let line = |name: String, f: &dyn Fn(&BalanceSample) -> f64| Series {
        name,
        points: s.iter().map(|x| (x.t, f(x))).collect(),
        style: SeriesStyle::Line,
    };
    let per_tail = |f: &dyn Fn(&BalanceSample, usize) -> f64| -> Vec<Series> {
        (0..m.tail_joints.len())
            .map(|i| line(m.tail_joints[i].clone(), &|x| f(x, i)))
            .collect()
    };
    let panel = |title: &str, y: &str, series: Vec<Series>| Panel {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: y.into(),
        series,
    };
    Figure {
        title: format!(
            "{} on {} ({}): {}",
            Path::new(&out.summary.urdf)
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            out.summary.support.join(" + "),
            out.summary.support_kind,
            if out.summary.balanced {
                "balanced"
            } else {
                "not balanced"
            }
        ),
        panels: vec![
            panel(
                "tilt from upright",
                "tilt (deg)",
                vec![line("tilt".into(), &|x| x.tilt_deg)],
            ),
            panel(
                "motor torque",
                "torque (N m)",
                per_tail(&|x, i| x.torque_nm[i]),
            ),
            panel(
                "tail speed",
                "speed (rad/s)",
                per_tail(&|x, i| x.tail_speed_rad_s[i]),
            ),
            panel(
                "motor energy",
                "energy (J)",
                per_tail(&|x, i| x.energy_abs_j[i]),
            ),
        ],
        columns: 2,
        width_px: 1200,
        height_px: 900,
    }
}
