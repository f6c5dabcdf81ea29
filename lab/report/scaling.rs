//! The scaling study's files, from a `[design]` sweep's rows: `designs.csv` (each row's
//! design), `scaling.json` (where the AeroTail stops paying) and `scaling.png`.

use super::plot::{write_png, Figure, Panel, Series, SeriesStyle};
use crate::experiments::design::DesignRow;
use crate::experiments::sweep::CaseRow;
use crate::files::{CsvFile, Num};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One row of `designs.csv`.
#[derive(Default, Serialize)]
struct Row<'a> {
    index: usize,
    kind: &'a str,
    body_mass_kg: Num,
    robot_mass_kg: Num,
    motor: &'a str,
    gear_ratio: Num,
    design: &'a str,
    tail_mass_kg: Num,
    added_mass_kg: Num,
    added_mass_fraction: Num,
    electrical_j: Num,
    electrical_regen_j: Num,
    mechanical_j: Num,
    copper_j: Num,
    regenerative: bool,
    peak_torque_nm: Option<Num>,
    peak_speed_rad_s: Option<Num>,
    settle_time_s: Option<Num>,
    saturated_s: Num,
    rapier_electrical_check_j: Option<Num>,
    rapier_electrical_regen_check_j: Option<Num>,
    rapier_rms_tilt_deg: Option<Num>,
    rapier_spin_only_rms_tilt_deg: Option<Num>,
}

/// Where the AeroTail's figure stops beating the wheel's: the body mass at which their ratio
/// crosses 1 (log-log interpolation between the sizes on both sides), per figure of merit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossover {
    /// `aerotail / rw` at each body mass where both have a design: electrical energy (the
    /// figure the designs were ranked by: the draw without regeneration unless
    /// `design.regenerative`), peak torque, added mass.
    pub ratios: Vec<[f64; 4]>,
    /// Body mass, kg, where the electrical-energy ratio crosses 1, if it does.
    pub electrical_energy_kg: Option<f64>,
    /// ... the peak torque ratio.
    pub peak_torque_kg: Option<f64>,
    /// ... the added-mass ratio.
    pub added_mass_kg: Option<f64>,
}

type Design<'a> = (&'a CaseRow, &'a DesignRow);

fn designs(rows: &[CaseRow]) -> Vec<Design<'_>> {
    rows.iter()
        .filter_map(|r| Some((r, r.design.as_ref()?)))
        .collect()
}

/// The crossover of `rows` (a `[design]` sweep's), `None` without design rows.
pub fn crossover(rows: &[CaseRow]) -> Option<Crossover> {
    let d = designs(rows);
    if d.is_empty() {
        return None;
    }
    let of = |kind: &str, m: f64| {
        d.iter()
            .find(|(r, x)| r.tail == kind && x.body_mass_kg == m)
            .copied()
    };
    let mut masses: Vec<f64> = d.iter().map(|(_, x)| x.body_mass_kg).collect();
    masses.sort_by(f64::total_cmp);
    masses.dedup();
    let ratios: Vec<[f64; 4]> = masses
        .iter()
        .filter_map(|&m| {
            let (a, w) = (of("aerotail", m)?, of("rw", m)?);
            let peak = |r: &CaseRow| r.planar.as_ref().map_or(f64::NAN, |p| p.peak_torque_nm);
            Some([
                m,
                a.1.energy_j() / w.1.energy_j(),
                peak(a.0) / peak(w.0),
                a.1.added_mass_kg / w.1.added_mass_kg,
            ])
        })
        .collect();
    let cross = |i: usize| {
        ratios.windows(2).find_map(|w| {
            let (y0, y1) = (w[0][i].ln(), w[1][i].ln());
            (y0.signum() != y1.signum() && y0.is_finite() && y1.is_finite()).then(|| {
                let (x0, x1) = (w[0][0].ln(), w[1][0].ln());
                (x0 + (x1 - x0) * y0 / (y0 - y1)).exp()
            })
        })
    };
    Some(Crossover {
        electrical_energy_kg: cross(1),
        peak_torque_kg: cross(2),
        added_mass_kg: cross(3),
        ratios,
    })
}

/// Writes `designs.csv`, `scaling.json` and `scaling.png` into `dir` when `rows` hold designs;
/// returns their paths (none otherwise).
pub fn write_scaling(dir: &Path, rows: &[CaseRow]) -> anyhow::Result<Vec<PathBuf>> {
    use anyhow::Context;
    let Some(cross) = crossover(rows) else {
        return Ok(Vec::new());
    };
    let d = designs(rows);
    let csv = dir.join("designs.csv");
    let mut f =
        CsvFile::of_rows::<Row>(&csv).with_context(|| format!("writing {}", csv.display()))?;
    for (r, x) in &d {
        let p = r.planar.as_ref();
        f.serialize(&Row {
            index: r.index,
            kind: &r.tail,
            body_mass_kg: Num(x.body_mass_kg),
            robot_mass_kg: Num(x.robot_mass_kg),
            motor: &x.motor,
            gear_ratio: Num(x.gear_ratio),
            design: &x.design,
            tail_mass_kg: Num(x.tail_mass_kg),
            added_mass_kg: Num(x.added_mass_kg),
            added_mass_fraction: Num(x.added_mass_kg / x.robot_mass_kg),
            electrical_j: Num(x.electrical_j),
            electrical_regen_j: Num(x.electrical_regen_j),
            mechanical_j: Num(x.mechanical_j),
            copper_j: Num(x.copper_j),
            regenerative: x.regenerative,
            peak_torque_nm: p.map(|p| Num(p.peak_torque_nm)),
            peak_speed_rad_s: p.map(|p| Num(p.peak_speed_rad_s)),
            settle_time_s: p.and_then(|p| p.settle_time_s).map(Num),
            saturated_s: Num(x.saturated_s),
            rapier_electrical_check_j: x.check_3d_electrical_j.map(Num),
            rapier_electrical_regen_check_j: x.check_3d_electrical_regen_j.map(Num),
            rapier_rms_tilt_deg: r.rms_theta1_deg.map(Num),
            rapier_spin_only_rms_tilt_deg: x.spin_only_rms_tilt_deg.map(Num),
        })?;
    }
    f.finish()
        .with_context(|| format!("writing {}", csv.display()))?;
    let json = dir.join("scaling.json");
    let text = serde_json::to_string_pretty(&cross)? + "\n";
    crate::files::write_atomic(&json, text.as_bytes())
        .with_context(|| format!("writing {}", json.display()))?;
    let png = dir.join("scaling.png");
    write_png(&figure(rows, &cross), &png)?;
    Ok(vec![csv, json, png])
}

/// The body mass of a `[design]` row, with a design or not.
fn body_mass(r: &CaseRow) -> Option<f64> {
    r.design
        .as_ref()
        .map(|d| d.body_mass_kg)
        .or_else(|| r.params.get("design.body_mass_kg").copied())
}

fn figure(rows: &[CaseRow], cross: &Crossover) -> Figure {
    // Every size of each kind, a gap (a non-finite point: the line breaks) where it has none.
    let series = |f: &dyn Fn(&Design) -> f64| -> Vec<Series> {
        ["aerotail", "rw"]
            .iter()
            .map(|kind| {
                let mut points: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.tail == *kind)
                    .filter_map(|r| {
                        let y = r.design.as_ref().map_or(f64::NAN, |x| f(&(r, x)));
                        Some((body_mass(r)?.log10(), y.log10()))
                    })
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    name: format!("{kind} (a gap: no design within the budget)"),
                    points,
                    style: SeriesStyle::LinePoints,
                }
            })
            .collect()
    };
    let panel = |title: &str, y: &str, s: Vec<Series>| Panel {
        title: title.into(),
        x_label: "log10 body mass (kg)".into(),
        y_label: y.into(),
        series: s,
    };
    let peak = |x: &Design| x.0.planar.as_ref().map_or(f64::NAN, |p| p.peak_torque_nm);
    let mut masses: Vec<f64> = rows.iter().filter_map(body_mass).collect();
    masses.sort_by(f64::total_cmp);
    masses.dedup();
    let ratio = vec![Series {
        name: "electrical energy (a gap: not both kinds)".into(),
        points: masses
            .iter()
            .map(|&m| {
                let r = cross
                    .ratios
                    .iter()
                    .find(|r| r[0] == m)
                    .map_or(f64::NAN, |r| r[1]);
                (m.log10(), r.log10())
            })
            .collect(),
        style: SeriesStyle::LinePoints,
    }];
    let at = |x: Option<f64>| x.map_or("none".to_string(), |m| format!("{m:.3} kg"));
    Figure {
        title: format!(
            "AeroTail against reaction wheel, 10 g to 10 kg: electrical-energy crossover {}",
            at(cross.electrical_energy_kg)
        ),
        panels: vec![
            panel(
                "electrical energy per recovery (the draw ranked by)",
                "log10 energy (J)",
                series(&|x| x.1.energy_j()),
            ),
            panel("peak motor torque", "log10 torque (N m)", series(&peak)),
            panel(
                "added mass (tail and motor) / robot",
                "log10 fraction",
                series(&|x| x.1.added_mass_kg / x.1.robot_mass_kg),
            ),
            panel("AeroTail / wheel, electrical energy", "log10 ratio", ratio),
        ],
        columns: 2,
        width_px: 1400,
        height_px: 1000,
    }
}
