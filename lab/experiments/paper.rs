//! The stand-alone tests (Fig. 4, 5), the example test (Fig. 6) and Tests 1–4 (Fig. 7a–d).

use super::{Metrics, ParamSet};
use crate::scene::{self, Case, Scene, SceneError};
use aerotail::planar::{Sample, TailKind};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// The paper's scenes, built in: (file name, text).
pub const PAPER_SCENES: [(&str, &str); 7] = [
    (
        "fig4_standalone_dragged_tail.toml",
        include_str!("../../scenes/paper/fig4_standalone_dragged_tail.toml"),
    ),
    (
        "fig5_standalone_comparison.toml",
        include_str!("../../scenes/paper/fig5_standalone_comparison.toml"),
    ),
    (
        "fig6_example.toml",
        include_str!("../../scenes/paper/fig6_example.toml"),
    ),
    (
        "fig7a_test1_body_mass.toml",
        include_str!("../../scenes/paper/fig7a_test1_body_mass.toml"),
    ),
    (
        "fig7b_test2_peak_speed.toml",
        include_str!("../../scenes/paper/fig7b_test2_peak_speed.toml"),
    ),
    (
        "fig7c_test3_rw_mass.toml",
        include_str!("../../scenes/paper/fig7c_test3_rw_mass.toml"),
    ),
    (
        "fig7d_test4_energy.toml",
        include_str!("../../scenes/paper/fig7d_test4_energy.toml"),
    ),
];

/// Parses the built-in paper scenes.
pub fn paper_scenes() -> Result<Vec<Scene>, SceneError> {
    PAPER_SCENES
        .iter()
        .map(|(name, text)| scene::parse(&Path::new("scenes/paper").join(name), text))
        .collect()
}

/// The stand-alone tests' numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Standalone {
    /// Speed of the 10 g dragged tail at the end of Fig. 4's run, rad/s (closed form √(τ/k)).
    pub terminal_speed_rad_s: f64,
    /// First time it reaches 95% of √(τ/k), s.
    pub t95_s: Option<f64>,
    /// Duration of the Fig. 5 comparison, s.
    pub duration_s: f64,
    /// Massless AeroTail's `∫|τω|dt` over that duration, J.
    pub aerotail_energy_abs_j: f64,
    /// RW tail's `∫|τω|dt` over that duration, J.
    pub rw_energy_abs_j: f64,
}

/// The example test's metrics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Example {
    /// RW tail.
    pub rw: Metrics,
    /// Massless AeroTail.
    pub aerotail: Metrics,
}

/// Test 1: peak torque against body mass.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Test1 {
    /// Body masses, kg.
    pub body_mass_kg: Vec<f64>,
    /// RW peak torque, N·m.
    pub rw_peak_torque_nm: Vec<f64>,
    /// AeroTail peak torque, N·m.
    pub aerotail_peak_torque_nm: Vec<f64>,
    /// Mean of `1 − aerotail/rw`, %.
    pub mean_reduction_pct: f64,
}

/// Test 2: peak motor speed against correction angle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Test2 {
    /// Correction angles, degrees.
    pub correction_deg: Vec<f64>,
    /// RW peak `|ω2|`, rad/s.
    pub rw_peak_speed_rad_s: Vec<f64>,
    /// AeroTail peak `|ω2|`, rad/s.
    pub aerotail_peak_speed_rad_s: Vec<f64>,
    /// `1 − aerotail/rw` at 120°, % (`null` if 120° is not swept).
    pub reduction_at_120_pct: Option<f64>,
}

/// Test 3: energy against RW tail mass.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Test3 {
    /// RW tail mass, % of the body.
    pub rw_mass_pct: Vec<f64>,
    /// RW `∫|τω2|dt`, J.
    pub rw_energy_abs_j: Vec<f64>,
    /// RW `∫τω2 dt`, J.
    pub rw_energy_signed_j: Vec<f64>,
    /// AeroTail `∫|τω2|dt`, J (massless: one value).
    pub aerotail_energy_abs_j: f64,
    /// AeroTail `∫τω2 dt`, J.
    pub aerotail_energy_signed_j: f64,
    /// Where the RW's absolute energy crosses the AeroTail's, % (`null`: no crossing).
    pub crossing_pct_abs: Option<f64>,
    /// Where the RW's signed energy crosses the AeroTail's, % (`null`: no crossing).
    pub crossing_pct_signed: Option<f64>,
}

/// Test 4: energy against correction angle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Test4 {
    /// Correction angles, degrees.
    pub correction_deg: Vec<f64>,
    /// RW `∫|τω2|dt`, J.
    pub rw_energy_abs_j: Vec<f64>,
    /// RW `∫τω2 dt`, J.
    pub rw_energy_signed_j: Vec<f64>,
    /// AeroTail `∫|τω2|dt`, J.
    pub aerotail_energy_abs_j: Vec<f64>,
    /// AeroTail `∫τω2 dt`, J.
    pub aerotail_energy_signed_j: Vec<f64>,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The parameter set.
    pub set: ParamSet,
    /// Fig. 4–5.
    pub standalone: Standalone,
    /// Fig. 6.
    pub example: Example,
    /// Fig. 7a.
    pub test1: Test1,
    /// Fig. 7b.
    pub test2: Test2,
    /// Fig. 7c.
    pub test3: Test3,
    /// Fig. 7d.
    pub test4: Test4,
}

/// One finished case: its description, metrics, and its samples where a figure needs them.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// Scene name (`fig4`, `example`, `test1`, ...).
    pub scene: String,
    /// The case.
    pub case: Case,
    /// Its metrics.
    pub metrics: Metrics,
    /// Every step, for the figures of single runs; empty for sweep points.
    pub samples: Vec<Sample>,
}

/// Everything one parameter set's reproduction produced.
#[derive(Clone, Debug)]
pub struct PaperRun {
    /// The summary.
    pub summary: Summary,
    /// Every case, in scene order.
    pub cases: Vec<CaseResult>,
}

impl PaperRun {
    /// The cases of one scene.
    pub fn scene<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a CaseResult> + 'a {
        self.cases.iter().filter(move |c| c.scene == name)
    }
}

/// Error of the paper reproduction.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    /// A built-in scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A planar run blew up or was refused.
    #[error("{case}: {source}")]
    Run {
        /// The case (tail and parameter set).
        case: String,
        /// The cause.
        source: aerotail::planar::RunError,
    },
}

/// Runs every paper experiment for `set`.
pub fn run(set: ParamSet) -> Result<PaperRun, PaperError> {
    let mut jobs = Vec::new();
    for sc in paper_scenes()? {
        let keep = sc.content.sweep.is_none();
        for case in sc.cases(Some(set))? {
            jobs.push((sc.name(), case, keep));
        }
    }
    // Scenes share runs (Tests 2 and 4 sweep the same angles; Test 3's AeroTail does not depend
    // on the RW's mass): run each distinct physics once.
    let physics = |c: &Case| Case {
        tail_name: String::new(),
        sweep_value: None,
        ..c.clone()
    };
    let mut unique: Vec<(Case, bool)> = Vec::new();
    let index: Vec<usize> = jobs
        .iter()
        .map(|(_, case, keep)| {
            let p = physics(case);
            match unique.iter().position(|(u, _)| *u == p) {
                Some(i) => {
                    unique[i].1 |= *keep;
                    i
                }
                None => {
                    unique.push((p, *keep));
                    unique.len() - 1
                }
            }
        })
        .collect();
    let runs: Vec<(Metrics, Vec<Sample>)> = unique
        .into_par_iter()
        .map(|(case, keep)| {
            let samples =
                crate::experiments::run_planar(&case).map_err(|source| PaperError::Run {
                    case: format!("{} ({})", case.tail_name, set.name()),
                    source,
                })?;
            let metrics = Metrics::of(&samples).expect("a planar run records its initial state");
            Ok((metrics, if keep { samples } else { Vec::new() }))
        })
        .collect::<Result<_, PaperError>>()?;
    let cases: Vec<CaseResult> = jobs
        .into_iter()
        .zip(index)
        .map(|((scene, case, keep), i)| CaseResult {
            scene,
            case,
            metrics: runs[i].0.clone(),
            samples: if keep { runs[i].1.clone() } else { Vec::new() },
        })
        .collect();
    let summary = summarise(set, &cases);
    Ok(PaperRun { summary, cases })
}

fn by_kind<'a>(
    cases: &'a [CaseResult],
    scene: &'a str,
    kind: TailKind,
) -> impl Iterator<Item = &'a CaseResult> + 'a {
    cases
        .iter()
        .filter(move |c| c.scene == scene && c.case.tail_kind == kind)
}

/// Linear interpolation of where `y(x)` first crosses `level`.
fn crossing(x: &[f64], y: &[f64], level: f64) -> Option<f64> {
    x.windows(2).zip(y.windows(2)).find_map(|(xs, ys)| {
        let (a, b) = (ys[0] - level, ys[1] - level);
        if a == 0.0 {
            Some(xs[0])
        } else if a * b < 0.0 || b == 0.0 {
            Some(xs[0] + (xs[1] - xs[0]) * a / (a - b))
        } else {
            None
        }
    })
}

fn summarise(set: ParamSet, cases: &[CaseResult]) -> Summary {
    use TailKind::*;
    let first = |scene: &'static str, kind: TailKind| by_kind(cases, scene, kind).next();

    let fig4 = first("fig4", MassDrag);
    let (terminal, t95) = fig4
        .map(|c| {
            let w_inf = match c.case.drive {
                crate::scene::Drive::Constant(t) => {
                    c.case.model.params().tail.drag.speed_for_torque(t)
                }
                _ => f64::NAN,
            };
            let t95 = c
                .samples
                .iter()
                .find(|s| s.tail_speed >= 0.95 * w_inf)
                .map(|s| s.t);
            (
                c.samples.last().map(|s| s.tail_speed).unwrap_or(f64::NAN),
                t95,
            )
        })
        .unwrap_or((f64::NAN, None));
    let fig5_rw = first("fig5", Rw);
    let standalone = Standalone {
        terminal_speed_rad_s: terminal,
        t95_s: t95,
        duration_s: fig5_rw.map(|c| c.case.duration_s).unwrap_or(f64::NAN),
        aerotail_energy_abs_j: first("fig5", Aerotail)
            .map(|c| c.metrics.energy_abs_j)
            .unwrap_or(f64::NAN),
        rw_energy_abs_j: fig5_rw.map(|c| c.metrics.energy_abs_j).unwrap_or(f64::NAN),
    };
    let metrics = |scene: &'static str, kind| first(scene, kind).map(|c| c.metrics.clone());
    let example = Example {
        rw: metrics("example", Rw).expect("the example scene has an rw tail"),
        aerotail: metrics("example", Aerotail).expect("the example scene has an aerotail"),
    };

    let (test1, test2, test3, test4) = summarise_tests(cases);
    Summary {
        set,
        standalone,
        example,
        test1,
        test2,
        test3,
        test4,
    }
}

/// Tests 1–4 from the cases of scenes named `test1` … `test4` (any engine's metrics).
pub fn summarise_tests(cases: &[CaseResult]) -> (Test1, Test2, Test3, Test4) {
    use TailKind::*;
    let sweep_x = |scene: &str| -> Vec<f64> {
        by_kind(cases, scene, Rw)
            .filter_map(|c| c.case.sweep_value)
            .collect()
    };
    let pick = |scene: &str, kind: TailKind, f: fn(&Metrics) -> f64| -> Vec<f64> {
        by_kind(cases, scene, kind).map(|c| f(&c.metrics)).collect()
    };
    let t1_rw = pick("test1", Rw, |m| m.peak_torque_nm);
    let t1_at = pick("test1", Aerotail, |m| m.peak_torque_nm);
    let reductions: Vec<f64> = t1_rw
        .iter()
        .zip(&t1_at)
        .map(|(r, a)| 100.0 * (1.0 - a / r))
        .collect();
    let test1 = Test1 {
        body_mass_kg: sweep_x("test1"),
        mean_reduction_pct: reductions.iter().sum::<f64>() / reductions.len().max(1) as f64,
        rw_peak_torque_nm: t1_rw,
        aerotail_peak_torque_nm: t1_at,
    };

    let t2_x = sweep_x("test2");
    let t2_rw = pick("test2", Rw, |m| m.peak_speed_rad_s);
    let t2_at = pick("test2", Aerotail, |m| m.peak_speed_rad_s);
    let at120 = t2_x.iter().position(|&x| (x - 120.0).abs() < 1e-9);
    let test2 = Test2 {
        reduction_at_120_pct: at120.map(|i| 100.0 * (1.0 - t2_at[i] / t2_rw[i])),
        correction_deg: t2_x,
        rw_peak_speed_rad_s: t2_rw,
        aerotail_peak_speed_rad_s: t2_at,
    };

    let t3_x = sweep_x("test3");
    let t3_abs = pick("test3", Rw, |m| m.energy_abs_j);
    let t3_signed = pick("test3", Rw, |m| m.energy_signed_j);
    let at_abs = pick("test3", Aerotail, |m| m.energy_abs_j)
        .first()
        .copied()
        .unwrap_or(f64::NAN);
    let at_signed = pick("test3", Aerotail, |m| m.energy_signed_j)
        .first()
        .copied()
        .unwrap_or(f64::NAN);
    let test3 = Test3 {
        crossing_pct_abs: crossing(&t3_x, &t3_abs, at_abs),
        crossing_pct_signed: crossing(&t3_x, &t3_signed, at_signed),
        rw_mass_pct: t3_x,
        rw_energy_abs_j: t3_abs,
        rw_energy_signed_j: t3_signed,
        aerotail_energy_abs_j: at_abs,
        aerotail_energy_signed_j: at_signed,
    };

    let test4 = Test4 {
        correction_deg: sweep_x("test4"),
        rw_energy_abs_j: pick("test4", Rw, |m| m.energy_abs_j),
        rw_energy_signed_j: pick("test4", Rw, |m| m.energy_signed_j),
        aerotail_energy_abs_j: pick("test4", Aerotail, |m| m.energy_abs_j),
        aerotail_energy_signed_j: pick("test4", Aerotail, |m| m.energy_signed_j),
    };
    (test1, test2, test3, test4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_interpolates_and_reports_none() {
        assert_eq!(crossing(&[0.0, 10.0], &[5.0, 1.0], 3.0), Some(5.0));
        assert_eq!(crossing(&[0.0, 10.0], &[5.0, 4.0], 3.0), None);
    }
}
