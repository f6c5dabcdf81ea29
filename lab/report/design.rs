//! `aerotail design`'s files: `summary.json`, `report.md`, `candidates.csv` and `pareto.png`.

use super::plot::{write_png, Figure, Panel, Series, SeriesStyle};
use crate::experiments::design::{pareto, Candidate, DesignSummary, Kind, KindOutcome};
use crate::files::{CsvFile, Num};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of `candidates.csv`.
#[derive(Default, Serialize)]
struct CandidateRow<'a> {
    kind: &'a str,
    design: String,
    gear_ratio: Num,
    tail_mass_kg: Num,
    added_mass_kg: Num,
    balanced: bool,
    electrical_j: Option<Num>,
    electrical_regen_j: Option<Num>,
    mechanical_j: Option<Num>,
    copper_j: Option<Num>,
    peak_torque_nm: Option<Num>,
    peak_speed_rad_s: Option<Num>,
    settle_time_s: Option<Num>,
    saturated_s: Option<Num>,
    error: String,
}

impl<'a> From<&'a Candidate> for CandidateRow<'a> {
    fn from(c: &'a Candidate) -> Self {
        let e = c.result.as_ref().ok();
        let num = |f: &dyn Fn(&crate::experiments::design::Evaluation) -> f64| e.map(|e| Num(f(e)));
        Self {
            kind: c.kind.name(),
            design: c.geometry.describe(),
            gear_ratio: Num(c.gear_ratio),
            tail_mass_kg: Num(c.tail_mass_kg),
            added_mass_kg: Num(c.added_mass_kg),
            balanced: e.is_some_and(|e| e.balanced),
            electrical_j: num(&|e| e.electrical_j),
            electrical_regen_j: num(&|e| e.electrical_regen_j),
            mechanical_j: num(&|e| e.mechanical_j),
            copper_j: num(&|e| e.copper_j),
            peak_torque_nm: num(&|e| e.peak_torque_nm),
            peak_speed_rad_s: num(&|e| e.peak_speed_rad_s),
            settle_time_s: e.and_then(|e| e.settle_time_s).map(Num),
            saturated_s: num(&|e| e.saturation.as_ref().map_or(0.0, |s| s.duration_s)),
            error: c.result.as_ref().err().cloned().unwrap_or_default(),
        }
    }
}

/// Writes the design's files into `dir`; returns their paths.
pub fn write_design(
    summary: &DesignSummary,
    candidates: &[Candidate],
    dir: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    use anyhow::Context;
    crate::files::create_dir(dir).with_context(|| format!("creating {}", dir.display()))?;
    let json = dir.join("summary.json");
    let text = serde_json::to_string_pretty(summary)? + "\n";
    crate::files::write_atomic(&json, text.as_bytes())
        .with_context(|| format!("writing {}", json.display()))?;
    let md = dir.join("report.md");
    crate::files::write_atomic(&md, report(summary).as_bytes())
        .with_context(|| format!("writing {}", md.display()))?;
    let csv = dir.join("candidates.csv");
    let mut f = CsvFile::of_rows::<CandidateRow>(&csv)
        .with_context(|| format!("writing {}", csv.display()))?;
    for c in candidates {
        f.serialize(&CandidateRow::from(c))?;
    }
    f.finish()
        .with_context(|| format!("writing {}", csv.display()))?;
    let png = dir.join("pareto.png");
    write_png(&figure(summary, candidates), &png)?;
    Ok(vec![json, md, csv, png])
}

/// `report.md`: the request, each kind's best (or why none), its 3D check and the verdict.
pub fn report(s: &DesignSummary) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# Tail design\n");
    let _ = writeln!(
        r,
        "Robot: {:.4} kg without tail or motor, tail axle {:.4} m above the support (size \
         {:.3}), gains Kp {:.3} 1/s², Kd {:.3} 1/s. Recovery from {} degrees on {} (gears {:?}), \
         at most {:.1} g added, {:.2} s runs; the tail's mass {} the robot.\n",
        s.robot.bare_mass_kg,
        s.robot.axle_height_m,
        s.robot.size,
        s.robot.gains.kp,
        s.robot.gains.kd,
        s.tilt_deg,
        match &s.motor {
            crate::experiments::design::Motor::Dc(m) => m.part.to_string(),
            m => m.name(),
        },
        s.gears,
        s.budget_kg * 1e3,
        s.duration_s,
        if s.couple_mass {
            "loads"
        } else {
            "does not load (decoupled)"
        },
    );
    let _ = writeln!(
        r,
        "Electrical energy: the supply's draw through a driver without regeneration, \
         `∫ max(0, τ ω2 + i² R) dt`, and through a regenerating one, `∫ (τ ω2 + i² R) dt`; \
         mechanical: `∫ |τ ω2| dt`. Ranked by the draw {}.\n",
        if s.regenerative {
            "with regeneration"
        } else {
            "without regeneration"
        }
    );
    let _ = writeln!(
        r,
        "| kind | best design | electrical J, no regeneration | electrical J, regenerating | mechanical J | peak N·m | peak rad/s | settle s | added g | saturates | 3D |"
    );
    let _ = writeln!(
        r,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for k in &s.kinds {
        row(&mut r, k);
    }
    let _ = writeln!(r, "\nVerdict: {}.\n", s.verdict);
    for k in &s.kinds {
        let _ = writeln!(r, "- {}: {}.", k.kind.name(), k.answer);
    }
    r
}

fn row(r: &mut String, k: &KindOutcome) {
    let Some(c) = &k.best else {
        let _ = writeln!(
            r,
            "| {} | none: {} | | | | | | | | | |",
            k.kind.name(),
            k.answer
        );
        return;
    };
    let Ok(e) = &c.result else { return };
    let three_d = match &k.check_3d {
        None => "not run".to_string(),
        Some(x) => match &x.result {
            Ok(e3) => format!(
                "{}: {}, {:.3} J ({:.3} J regenerating), {:.4} N·m{}{}",
                x.engine,
                if e3.balanced {
                    "balanced"
                } else {
                    "NOT balanced"
                },
                e3.electrical_j,
                e3.electrical_regen_j,
                e3.peak_torque_nm,
                x.rms_tilt_deg
                    .map_or(String::new(), |v| format!(", tilt RMS {v:.3}° from planar")),
                x.spin_only_rms_tilt_deg
                    .map_or(String::new(), |v| format!(" ({v:.3}° spin-only airspeed)"))
            ),
            Err(err) => format!("{}: FAILED: {err}", x.engine),
        },
    };
    let _ = writeln!(
        r,
        "| {}{} | {} (gear {}) | {:.4} | {:.4} | {:.4} | {:.4} | {:.0} | {} | {:.2} | {} | {} |",
        k.kind.name(),
        if k.passed { "" } else { " (failed)" },
        c.geometry.describe(),
        c.gear_ratio,
        e.electrical_j,
        e.electrical_regen_j,
        e.mechanical_j,
        e.peak_torque_nm,
        e.peak_speed_rad_s,
        e.settle_time_s
            .map_or("—".to_string(), |t| format!("{t:.2}")),
        c.added_mass_kg * 1e3,
        e.saturation.as_ref().map_or("no".to_string(), |x| format!(
            "{:.3} s, up to {:.4} N·m short",
            x.duration_s, x.max_shortfall_nm
        )),
        three_d
    );
}

fn figure(s: &DesignSummary, candidates: &[Candidate]) -> Figure {
    let mut series = Vec::new();
    for kind in [Kind::Aerotail, Kind::Rw] {
        let points = |cs: &mut dyn Iterator<Item = &Candidate>| -> Vec<(f64, f64)> {
            // (A regenerating draw at or below zero has no logarithm: left out.)
            cs.map(|c| (c.added_mass_kg * 1e3, c.energy_j().log10()))
                .filter(|p| p.1.is_finite())
                .collect()
        };
        series.push(Series {
            name: format!("{} (balanced)", kind.name()),
            points: points(
                &mut candidates
                    .iter()
                    .filter(|c| c.kind == kind && c.feasible(s.budget_kg)),
            ),
            style: SeriesStyle::Points,
        });
        series.push(Series {
            name: format!("{}: Pareto front", kind.name()),
            points: points(&mut pareto(candidates, kind, s.budget_kg).into_iter()),
            style: SeriesStyle::LinePoints,
        });
    }
    Figure {
        title: format!(
            "Electrical energy per recovery from {} degrees against added mass",
            s.tilt_deg
        ),
        panels: vec![Panel {
            title: s.verdict.clone(),
            x_label: "added mass, tail and motor (g)".into(),
            y_label: format!(
                "log10 electrical energy (J), {}",
                if s.regenerative {
                    "a regenerating driver"
                } else {
                    "a driver without regeneration"
                }
            ),
            series,
        }],
        columns: 1,
        width_px: 1000,
        height_px: 700,
    }
}
