//! The 3D report: out/rapier/report.md, summary.json, each single run's CSVs, compare.json and
//! overlay plot, and Tests 1–4 (3D against planar) as PNGs.

use super::compare::{write_compare, write_rapier_csv};
use super::csv::write_trajectory_csv;
use super::paper::ReportError;
use super::plot::{write_png, Figure, Panel, PlotError, Series, SeriesStyle};
use crate::experiments::three_d::{RunComparison, Tests, ThreeDRun, ThreeDSummary};
use std::fmt::Write as _;
use std::path::Path;

fn io(file: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        file: file.to_path_buf(),
        source,
    }
}

/// Writes the 3D report into `dir`.
pub fn write_three_d(dir: &Path, run: &ThreeDRun) -> Result<(), ReportError> {
    crate::files::create_dir(dir).map_err(io(dir))?;
    for p in &run.examples {
        let sub = dir.join(&p.scene);
        std::fs::create_dir_all(&sub).map_err(io(&sub))?;
        write_trajectory_csv(&sub.join("planar.csv"), &p.planar, 10).map_err(io(&sub))?;
        write_rapier_csv(&sub.join("rapier.csv"), &p.rapier)?;
        if let Some((cmp, ideal)) = p.comparisons() {
            write_compare(
                &sub,
                &p.scene,
                &p.planar,
                &p.rapier,
                p.massless.as_deref(),
                &cmp,
                ideal,
            )?;
        }
    }
    let s = &run.summary;
    super::paper::write_json(&dir.join("summary.json"), s)?;
    if !s.tests_rapier.test1.body_mass_kg.is_empty() {
        write_test_figures(dir, s)?;
    }
    let md = dir.join("report.md");
    crate::files::write_atomic(&md, (markdown(s)).as_bytes()).map_err(io(&md))?;
    Ok(())
}

/// One of Tests 1–4 as a figure: RW and AeroTail, planar (lines) against 3D (points), over the
/// test's sweep `x` (shown times `x_scale`).
struct TestFigure<'a> {
    file: &'a str,
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    x: &'a [f64],
    x_scale: f64,
    /// RW planar, RW 3D, AeroTail planar, AeroTail 3D.
    ys: [&'a [f64]; 4],
}

impl TestFigure<'_> {
    /// Writes the figure into `dir`.
    fn write(&self, dir: &Path) -> Result<(), PlotError> {
        let names = [
            "RW planar",
            "RW 3D",
            "AeroTail planar (massless)",
            "AeroTail 3D (0.1 g)",
        ];
        let styles = [
            SeriesStyle::Line,
            SeriesStyle::Points,
            SeriesStyle::Line,
            SeriesStyle::Points,
        ];
        let series = (0..4)
            .map(|i| Series {
                name: names[i].into(),
                points: self
                    .x
                    .iter()
                    .zip(self.ys[i])
                    .map(|(a, b)| (a * self.x_scale, *b))
                    .collect(),
                style: styles[i],
            })
            .collect();
        write_png(
            &Figure {
                title: self.title.into(),
                panels: vec![Panel {
                    title: String::new(),
                    x_label: self.x_label.into(),
                    y_label: self.y_label.into(),
                    series,
                }],
                columns: 1,
                width_px: 1200,
                height_px: 800,
            },
            &dir.join(self.file),
        )
    }
}

fn write_test_figures(dir: &Path, s: &ThreeDSummary) -> Result<(), ReportError> {
    let (p, r) = (&s.tests_planar, &s.tests_rapier);
    let n = r.test3.rw_mass_pct.len();
    let (pa, ra) = (
        vec![p.test3.aerotail_energy_abs_j; n],
        vec![r.test3.aerotail_energy_abs_j; n],
    );
    let figures = [
        TestFigure {
            file: "test1.png",
            title: "Test 1 in 3D (pinned): peak motor torque",
            x_label: "body mass (g)",
            y_label: "peak torque (N m)",
            x: &r.test1.body_mass_kg,
            x_scale: 1e3,
            ys: [
                &p.test1.rw_peak_torque_nm,
                &r.test1.rw_peak_torque_nm,
                &p.test1.aerotail_peak_torque_nm,
                &r.test1.aerotail_peak_torque_nm,
            ],
        },
        TestFigure {
            file: "test2.png",
            title: "Test 2 in 3D (pinned): peak motor speed",
            x_label: "correction angle (°)",
            y_label: "peak |ω2| (rad/s)",
            x: &r.test2.correction_deg,
            x_scale: 1.0,
            ys: [
                &p.test2.rw_peak_speed_rad_s,
                &r.test2.rw_peak_speed_rad_s,
                &p.test2.aerotail_peak_speed_rad_s,
                &r.test2.aerotail_peak_speed_rad_s,
            ],
        },
        TestFigure {
            file: "test3.png",
            title: "Test 3 in 3D (pinned): energy ∫|τω2|dt",
            x_label: "RW tail mass (% of body)",
            y_label: "energy (J)",
            x: &r.test3.rw_mass_pct,
            x_scale: 1.0,
            ys: [&p.test3.rw_energy_abs_j, &r.test3.rw_energy_abs_j, &pa, &ra],
        },
        TestFigure {
            file: "test4.png",
            title: "Test 4 in 3D (pinned): energy ∫|τω2|dt",
            x_label: "correction angle (°)",
            y_label: "energy (J)",
            x: &r.test4.correction_deg,
            x_scale: 1.0,
            ys: [
                &p.test4.rw_energy_abs_j,
                &r.test4.rw_energy_abs_j,
                &p.test4.aerotail_energy_abs_j,
                &r.test4.aerotail_energy_abs_j,
            ],
        },
    ];
    for f in &figures {
        f.write(dir)?;
    }
    Ok(())
}

fn pct(x: f64) -> String {
    format!("{:+.2} %", 100.0 * x)
}

fn row(md: &mut String, r: &RunComparison) {
    let c = &r.comparison;
    let d = &c.relative_difference;
    let ideal = r
        .massless_ideal
        .as_ref()
        .map(|m| {
            format!(
                "{:.3}° / {}",
                m.rms_theta1_deg,
                pct(m.relative_difference.peak_torque)
            )
        })
        .unwrap_or_else(|| "—".into());
    if r.pushes > 0 {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.0}° | {} ms × {} | {} pushes: worst tilt after 1 s {:.2}° (planar twin not pushed) | | | | | | {:.2} mm, N ≥ {:.3} N, μ ≤ {:.2}, roll ≤ {:.2}° | {} |",
            r.scene, r.base, if r.spin_only_airspeed { "spin only" } else { "full" }, r.correction_deg, r.dt_s * 1e3, r.solver_iterations,
            r.pushes, r.max_tilt_after_1s_deg, r.max_slip_mm, r.min_normal_force_n, r.max_friction_ratio, r.max_roll_deg,
            if r.balanced { "yes" } else { "no" }
        );
        return;
    }
    let _ = writeln!(
        md,
        "| {} | {} | {} | {:.0}° | {} ms × {} | {:.3}° | {:.3}° | {} | {} | {} | {} | {} | {} |",
        r.scene,
        r.base,
        if r.spin_only_airspeed {
            "spin only"
        } else {
            "full"
        },
        r.correction_deg,
        r.dt_s * 1e3,
        r.solver_iterations,
        c.rms_theta1_deg,
        c.max_abs_theta1_deg,
        pct(d.peak_torque),
        pct(d.peak_speed),
        pct(d.energy_abs),
        ideal,
        if r.base == "contact" {
            format!(
                "{:.2} mm, N ≥ {:.3} N, μ ≤ {:.2}, roll ≤ {:.2}°",
                r.max_slip_mm, r.min_normal_force_n, r.max_friction_ratio, r.max_roll_deg
            )
        } else {
            "—".into()
        },
        match (r.balanced, r.fell_at_s) {
            (_, Some(t)) => format!("fell at {t:.2} s"),
            (true, None) => "yes".into(),
            (false, None) => "no".into(),
        }
    );
}

const HEADER: &str = "| scene | base | airspeed | tilt | step | θ1 RMS | θ1 max | peak τ | peak ω2 | energy | vs massless (RMS / peak τ) | foot | balanced |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |";

fn markdown(s: &ThreeDSummary) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# AeroTail in 3D (rapier) against the planar model\n");
    let _ = writeln!(md, "Each 3D run is held against its planar twin: the planar parameters derived from the same URDF (`aerotail::urdf::planar_from_urdf`), the same controller law and gains. Relative differences are `(3D − planar)/planar`. Each single run has a folder here with `planar.csv`, `rapier.csv` (with the foot's columns), `compare.json` and `compare.png`.\n");
    let _ = writeln!(md, "## Single runs\n\n{HEADER}");
    for r in &s.examples {
        row(&mut md, r);
    }
    let _ = writeln!(
        md,
        "\n## Contact: the example test over tilt (pillar, friction 1.0)\n\n{HEADER}"
    );
    for r in &s.contact_sweep {
        row(&mut md, r);
    }
    let _ = writeln!(
        md,
        "\nLargest tilt balanced in contact: {}.\n",
        s.largest_balanced_contact_tilt_deg
            .map(|t| format!("{t:.0}°"))
            .unwrap_or_else(|| "none".into())
    );
    let _ = writeln!(md, "## Disturbances\n\n{HEADER}");
    row(&mut md, &s.pushes_60s);
    row(&mut md, &s.saturation);
    let (p, r) = (&s.tests_planar, &s.tests_rapier);
    if !r.test1.body_mass_kg.is_empty() {
        tests_markdown(&mut md, p, r);
    }
    let _ = writeln!(md, "\n## Where and why 3D departs from the planar model\n");
    let _ = writeln!(md, "- **Time step.** rapier holds the controller's torque over a step and integrates with symplectic Euler: θ1 departs at first order in `dt` (RW pinned: 0.03° RMS at 0.5 ms, 0.06° at 1 ms). The pinned scenes use 0.5 ms, the contact scenes 1 ms, both one sub-step: rapier's multibody link velocities are read synced to the end of each step (`aerotail::rapier::sync_multibody_link_velocities`), without which one sub-step lagged the IMU and the tail's drag by a step.");
    let _ = writeln!(md, "- **The body's own motion in the airspeed** (docs/model.md §6). With the full airspeed, the spinning tail's two faces see `ω l2 ± v`: a net force `≈ ρ C_D A ω l2 v` against the body's motion, a damping the planar model lacks (smaller overshoot, see the `full` rows). With the air moving with the tail's axle (`spin only`, the planar assumption) the 3D run matches the planar twin.");
    let _ = writeln!(md, "- **Tail mass.** The 3D AeroTail needs mass: with 0.1 g the peak torque and energy exceed the massless ideal's by ≈0.5–0.7 %.");
    let _ = writeln!(md, "- **Contact.** The foot is a 1 mm-radius knife edge on a pillar, held only by friction: it rolls on its edge (the pivot moves by the edge radius times the tilt) and slides where the friction the controller's torque demands approaches μ·N; a large tilt demands more than the contact can give. Columns `foot_normal_force_n`, `friction_ratio`, `slip_x_m`, `slip_y_m`, `lift_m`, `roll_deg`, `yaw_deg` in each `rapier.csv`.");
    let _ = writeln!(md, "- **Roll and gyroscopic coupling.** The tail's spin (up to 355 rad/s about `y`) couples any roll into yaw; on the knife edge the roll stays below the values in the `foot` column.");
    md
}

/// The section on Tests 1–4, foot pinned: planar `p` against 3D `r`.
fn tests_markdown(md: &mut String, p: &Tests, r: &Tests) {
    let _ = writeln!(
        md,
        "\n## The paper's Tests 1–4, foot pinned (full airspeed), against the planar model\n"
    );
    let _ = writeln!(md, "Robots generated from the scene parameters (1 g leg; the 3D AeroTail has 0.1 g, its planar twin is the massless ideal). Figures `test1.png`–`test4.png`.\n");
    let _ = writeln!(md, "| quantity | planar | 3D |\n| --- | --- | --- |");
    let opt = |v: Option<f64>| {
        v.map(|x| format!("{x:.1} %"))
            .unwrap_or_else(|| "no crossing".into())
    };
    let _ = writeln!(
        md,
        "| Test 1: mean peak-torque reduction | {:.1} % | {:.1} % |",
        p.test1.mean_reduction_pct, r.test1.mean_reduction_pct
    );
    let _ = writeln!(
        md,
        "| Test 2: peak-speed reduction at 120° | {} | {} |",
        opt(p.test2.reduction_at_120_pct),
        opt(r.test2.reduction_at_120_pct)
    );
    let range = |v: &[f64]| {
        format!(
            "{:.0}–{:.0} rad/s",
            v.iter().cloned().fold(f64::INFINITY, f64::min),
            v.iter().cloned().fold(0.0, f64::max)
        )
    };
    let _ = writeln!(
        md,
        "| Test 2: AeroTail peak speed range | {} | {} |",
        range(&p.test2.aerotail_peak_speed_rad_s),
        range(&r.test2.aerotail_peak_speed_rad_s)
    );
    let _ = writeln!(
        md,
        "| Test 3: AeroTail energy ∫\\|τω2\\|dt | {:.3} J | {:.3} J |",
        p.test3.aerotail_energy_abs_j, r.test3.aerotail_energy_abs_j
    );
    let _ = writeln!(
        md,
        "| Test 3: RW crosses AeroTail (abs / signed) | {} / {} | {} / {} |",
        opt(p.test3.crossing_pct_abs),
        opt(p.test3.crossing_pct_signed),
        opt(r.test3.crossing_pct_abs),
        opt(r.test3.crossing_pct_signed)
    );
    let at120 = |x: &[f64], y: &[f64]| {
        x.iter()
            .position(|&v| (v - 120.0).abs() < 1e-9)
            .map(|i| format!("{:.3} J", y[i]))
            .unwrap_or_default()
    };
    let _ = writeln!(
        md,
        "| Test 4: RW / AeroTail energy at 120° | {} / {} | {} / {} |",
        at120(&p.test4.correction_deg, &p.test4.rw_energy_abs_j),
        at120(&p.test4.correction_deg, &p.test4.aerotail_energy_abs_j),
        at120(&r.test4.correction_deg, &r.test4.rw_energy_abs_j),
        at120(&r.test4.correction_deg, &r.test4.aerotail_energy_abs_j)
    );
}

/// A short plain-text table of the 3D single runs, for the terminal.
pub fn three_d_table(s: &ThreeDSummary) -> String {
    let mut out = format!(
        "  {:<40} {:>8} {:>10} {:>9} {:>9} {:>9}  {}\n",
        "scene", "base", "θ1 RMS", "peak τ", "peak ω2", "energy", "balanced"
    );
    for r in s.examples.iter().chain([&s.pushes_60s, &s.saturation]) {
        let d = &r.comparison.relative_difference;
        if r.pushes > 0 {
            let _ = writeln!(
                out,
                "  {:<40} {:>8}  {} pushes, worst tilt after 1 s {:.2}°, foot moved {:.2} mm  {}",
                r.scene,
                r.base,
                r.pushes,
                r.max_tilt_after_1s_deg,
                r.max_slip_mm,
                if r.balanced { "yes" } else { "no" }
            );
            continue;
        }
        let _ = writeln!(
            out,
            "  {:<40} {:>8} {:>9.3}° {:>9} {:>9} {:>9}  {}",
            r.scene,
            r.base,
            r.comparison.rms_theta1_deg,
            pct(d.peak_torque),
            pct(d.peak_speed),
            pct(d.energy_abs),
            match r.fell_at_s {
                Some(t) => format!("fell at {t:.2} s"),
                None if r.balanced => "yes".into(),
                None => "no".into(),
            }
        );
    }
    let _ = writeln!(
        out,
        "  contact: largest balanced tilt {}",
        s.largest_balanced_contact_tilt_deg
            .map(|t| format!("{t:.0}°"))
            .unwrap_or_else(|| "none".into())
    );
    out
}
