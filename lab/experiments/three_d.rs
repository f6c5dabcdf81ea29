//! The 3D experiments: the monopod in rapier against its planar twin (pinned and in contact),
//! pushes, a saturated motor, and the paper's Tests 1–4 with the foot pinned.
//!
//! The scenes are the files of `scenes/rapier/` (read at run time: they name URDF files beside
//! them). Every case runs on both engines, all cases in parallel.

use super::paper::{summarise_tests, CaseResult, Test1, Test2, Test3, Test4};
use super::{Comparison, Metrics};
use crate::scene::{self, Case, RapierSetup, SceneError};
use aerotail::planar::Sample;
use aerotail::robots::monopod::{MonopodRun, RobotError};
use aerotail::urdf::BaseMode;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Error of the 3D experiments.
#[derive(Debug, thiserror::Error)]
pub enum ThreeDError {
    /// A scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A 3D run failed.
    #[error("{scene}: {source}")]
    Run {
        /// The scene file.
        scene: String,
        /// The cause.
        source: RobotError,
    },
    /// A planar run blew up or was refused.
    #[error("{scene}: {source}")]
    Planar {
        /// The scene file.
        scene: String,
        /// The cause.
        source: aerotail::planar::RunError,
    },
    /// A scene has no 3D robot.
    #[error("{0}: no [rapier] section")]
    NotThreeD(String),
    /// The scenes directory is missing: the places looked in.
    #[error("no 3D scenes: looked for {0} (run from the repository, or set {SCENES_ENV} to its scenes/ directory)")]
    NoScenes(String),
}

/// The single-run comparisons, in the order run.
pub const EXAMPLES: [&str; 5] = [
    "example_pinned_rw.toml",
    "example_pinned_aerotail.toml",
    "example_pinned_aerotail_full_airspeed.toml",
    "example_contact_aerotail.toml",
    "push_contact_aerotail.toml",
];

/// One 3D run against its planar twin.
#[derive(Clone, Debug, Serialize)]
pub struct RunComparison {
    /// Scene name.
    pub scene: String,
    /// Tail name.
    pub tail: String,
    /// `pinned` or `contact`.
    pub base: String,
    /// Air moving with the tail's axle (the planar assumption) instead of the full airspeed.
    pub spin_only_airspeed: bool,
    /// Correction angle, degrees.
    pub correction_deg: f64,
    /// rapier's step, s, and sub-steps.
    pub dt_s: f64,
    /// rapier's solver iterations (sub-steps).
    pub solver_iterations: usize,
    /// Against the planar twin.
    pub comparison: Comparison,
    /// Against the massless ideal AeroTail (mass+drag tails).
    pub massless_ideal: Option<Comparison>,
    /// When the 3D robot fell, s.
    pub fell_at_s: Option<f64>,
    /// Largest horizontal foot displacement, mm (contact).
    pub max_slip_mm: f64,
    /// Smallest foot normal force, N (contact).
    pub min_normal_force_n: f64,
    /// Largest friction force / normal force (contact).
    pub max_friction_ratio: f64,
    /// Largest |roll|, degrees.
    pub max_roll_deg: f64,
    /// Whether it ended within ±1° of upright without falling.
    pub balanced: bool,
    /// Pushes during the run (the planar twin is not pushed: its comparison is only a reference).
    pub pushes: usize,
    /// Largest |θ1 − π| after the first second, degrees.
    pub max_tilt_after_1s_deg: f64,
}

/// Tests 1–4 on one engine.
#[derive(Clone, Debug, Serialize)]
pub struct Tests {
    /// Test 1.
    pub test1: Test1,
    /// Test 2.
    pub test2: Test2,
    /// Test 3.
    pub test3: Test3,
    /// Test 4.
    pub test4: Test4,
}

/// `out/rapier/summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ThreeDSummary {
    /// The single runs.
    pub examples: Vec<RunComparison>,
    /// The contact runs over tilt.
    pub contact_sweep: Vec<RunComparison>,
    /// The largest swept tilt balanced in contact, degrees.
    pub largest_balanced_contact_tilt_deg: Option<f64>,
    /// The 60 s run with periodic pushes.
    pub pushes_60s: RunComparison,
    /// The saturated motor.
    pub saturation: RunComparison,
    /// Tests 1–4, planar twins (same robots as the 3D ones: 1 g leg; massless AeroTail).
    pub tests_planar: Tests,
    /// Tests 1–4 in 3D, foot pinned (0.1 g AeroTail, full airspeed).
    pub tests_rapier: Tests,
}

/// Both engines' runs of one case.
pub struct Pair {
    /// Scene name.
    pub scene: String,
    /// The case.
    pub case: Case,
    /// Planar samples.
    pub planar: Vec<Sample>,
    /// The massless ideal's samples (mass+drag tails).
    pub massless: Option<Vec<Sample>>,
    /// The 3D run.
    pub rapier: MonopodRun,
}

impl Pair {
    /// The 3D run against the planar one, and against the massless ideal when there is one
    /// (`None` if a run has no samples).
    pub fn comparisons(&self) -> Option<(Comparison, Option<Comparison>)> {
        let cmp = Comparison::of(&self.planar, &self.rapier.samples)?;
        let ideal = self
            .massless
            .as_deref()
            .and_then(|m| Comparison::of(m, &self.rapier.samples));
        Some((cmp, ideal))
    }

    /// The comparison row (`None` if a run has no samples).
    pub fn row(&self) -> Option<RunComparison> {
        let r = self
            .case
            .rapier
            .as_ref()
            .and_then(|r| r.monopod())
            .map(|r| r.options.clone())
            .unwrap_or_default();
        let foot = &self.rapier.foot;
        let max = |f: fn(&aerotail::robots::monopod::FootSample) -> f64| {
            foot.iter().map(f).fold(0.0, f64::max)
        };
        let contact = r.base == BaseMode::Contact;
        let comparison = Comparison::of(&self.planar, &self.rapier.samples)?;
        let balanced =
            self.rapier.fell_at_s.is_none() && comparison.rapier.final_error_deg.abs() < 1.0;
        Some(RunComparison {
            scene: self.scene.clone(),
            tail: self.case.tail_name.clone(),
            base: if contact { "contact" } else { "pinned" }.into(),
            spin_only_airspeed: r.spin_only_airspeed,
            correction_deg: r.correction_deg,
            dt_s: r.dt_s,
            solver_iterations: r.solver_iterations,
            massless_ideal: self
                .massless
                .as_ref()
                .and_then(|m| Comparison::of(m, &self.rapier.samples)),
            fell_at_s: self.rapier.fell_at_s,
            max_slip_mm: if contact {
                1e3 * max(|f| f.slip_x_m.hypot(f.slip_y_m))
            } else {
                0.0
            },
            min_normal_force_n: if contact {
                foot.iter()
                    .map(|f| f.normal_force_n)
                    .fold(f64::INFINITY, f64::min)
            } else {
                0.0
            },
            max_friction_ratio: if contact {
                max(|f| f.friction_ratio)
            } else {
                0.0
            },
            max_roll_deg: max(|f| f.roll_deg.abs()),
            balanced,
            pushes: r.pushes.len(),
            max_tilt_after_1s_deg: self
                .rapier
                .samples
                .iter()
                .filter(|s| s.t > 1.0)
                .map(|s| (s.theta1 - std::f64::consts::PI).to_degrees().abs())
                .fold(0.0, f64::max),
            comparison,
        })
    }
}

/// The environment variable that names the scenes directory (the repository's `scenes/`) for a
/// binary run elsewhere, an installed one for instance.
pub const SCENES_ENV: &str = "AEROTAIL_SCENES";

/// The 3D scenes: `$AEROTAIL_SCENES/rapier` when the variable is set, else `scenes/rapier` in the
/// working directory. Nothing depends on where the binary was built (its source tree may be gone).
pub fn scenes_dir() -> Result<PathBuf, ThreeDError> {
    scenes_dir_in(std::env::var_os(SCENES_ENV).map(PathBuf::from))
}

/// [`scenes_dir`] with the variable's value given.
pub fn scenes_dir_in(from_env: Option<PathBuf>) -> Result<PathBuf, ThreeDError> {
    let dir = match from_env {
        Some(root) => root.join("rapier"),
        None => PathBuf::from("scenes/rapier"),
    };
    if dir.is_dir() {
        Ok(dir)
    } else {
        Err(ThreeDError::NoScenes(dir.display().to_string()))
    }
}

fn cases_of(dir: &Path, file: &str) -> Result<(String, Vec<Case>), ThreeDError> {
    let sc = scene::load(&dir.join(file))?;
    Ok((sc.name(), sc.cases(None)?))
}

/// Runs every case of the named scene files on both engines, in parallel.
pub fn run_pairs(dir: &Path, files: &[&str]) -> Result<Vec<Pair>, ThreeDError> {
    let mut jobs = Vec::new();
    for f in files {
        let (name, cases) = cases_of(dir, f)?;
        for c in cases {
            if c.rapier.is_none() {
                return Err(ThreeDError::NotThreeD(f.to_string()));
            }
            jobs.push((name.clone(), f.to_string(), c));
        }
    }
    // Runs shared between scenes (Tests 2 and 4 sweep the same angles; Test 3's AeroTail does
    // not depend on the RW's mass) are run once.
    let physics = |c: &Case| {
        let mut p = Case {
            tail_name: String::new(),
            sweep_value: None,
            ..c.clone()
        };
        if let Some(RapierSetup::Monopod(m)) = p.rapier.as_mut() {
            m.urdf_file.clear();
        }
        p
    };
    let mut unique: Vec<(Case, String)> = Vec::new();
    let index: Vec<usize> = jobs
        .iter()
        .map(|(_, file, case)| {
            let p = physics(case);
            unique.iter().position(|(u, _)| *u == p).unwrap_or_else(|| {
                unique.push((p, file.clone()));
                unique.len() - 1
            })
        })
        .collect();
    let runs = unique
        .into_par_iter()
        .map(|(case, file)| {
            let rapier = crate::experiments::run_rapier(&case)
                .ok_or_else(|| ThreeDError::NotThreeD(file.clone()))?
                .map_err(|source| ThreeDError::Run {
                    scene: file.clone(),
                    source,
                })?;
            let planar_err = |source| ThreeDError::Planar {
                scene: file.clone(),
                source,
            };
            let planar = crate::experiments::run_planar(&case).map_err(planar_err)?;
            let massless = crate::experiments::massless_twin(&case)
                .map(|m| crate::experiments::run_planar(&m))
                .transpose()
                .map_err(planar_err)?;
            Ok((planar, massless, rapier))
        })
        .collect::<Result<Vec<_>, ThreeDError>>()?;
    Ok(jobs
        .into_iter()
        .zip(index)
        .map(|((scene, _, case), i)| {
            let (planar, massless, rapier) = runs[i].clone();
            Pair {
                scene,
                case,
                planar,
                massless,
                rapier,
            }
        })
        .collect())
}

fn tests_of(pairs: &[Pair], rapier: bool) -> Tests {
    let cases: Vec<CaseResult> = pairs
        .iter()
        .filter_map(|p| {
            let samples = if rapier { &p.rapier.samples } else { &p.planar };
            Some(CaseResult {
                scene: p.scene.clone(),
                case: p.case.clone(),
                metrics: Metrics::of(samples)?,
                samples: Vec::new(),
            })
        })
        .collect();
    let (test1, test2, test3, test4) = summarise_tests(&cases);
    Tests {
        test1,
        test2,
        test3,
        test4,
    }
}

/// Everything the 3D report needs.
pub struct ThreeDRun {
    /// The summary.
    pub summary: ThreeDSummary,
    /// The single runs, for their files.
    pub examples: Vec<Pair>,
}

/// Runs the 3D experiments from the scenes in `dir`; `with_tests` adds Tests 1–4 (about 120 runs).
pub fn run(dir: &Path, with_tests: bool) -> Result<ThreeDRun, ThreeDError> {
    let mut files: Vec<&str> = EXAMPLES.to_vec();
    files.extend([
        "contact_tilt_sweep_aerotail.toml",
        "pushes_60s_contact_aerotail.toml",
        "saturation_fall_pinned_aerotail.toml",
    ]);
    let tests = [
        "test1_body_mass_pinned.toml",
        "test2_peak_speed_pinned.toml",
        "test3_rw_mass_pinned.toml",
        "test4_energy_pinned.toml",
    ];
    if with_tests {
        files.extend(tests);
    }
    let pairs = run_pairs(dir, &files)?;
    let (mut examples, mut sweep, mut rest, mut test_pairs) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for p in pairs {
        match p.scene.as_str() {
            "contact_tilt_sweep_aerotail" => sweep.push(p),
            "pushes_60s_contact_aerotail" | "saturation_fall_pinned_aerotail" => rest.push(p),
            s if s.starts_with("test") => test_pairs.push(p),
            _ => examples.push(p),
        }
    }
    let contact_sweep: Vec<RunComparison> = sweep.iter().filter_map(Pair::row).collect();
    let largest = contact_sweep
        .iter()
        .filter(|r| r.balanced)
        .map(|r| r.correction_deg)
        .fold(None, |a: Option<f64>, x| Some(a.map_or(x, |a| a.max(x))));
    let row = |name: &str| rest.iter().find(|p| p.scene == name).and_then(Pair::row);
    let empty = || Tests {
        test1: Test1 {
            body_mass_kg: vec![],
            rw_peak_torque_nm: vec![],
            aerotail_peak_torque_nm: vec![],
            mean_reduction_pct: f64::NAN,
        },
        test2: Test2 {
            correction_deg: vec![],
            rw_peak_speed_rad_s: vec![],
            aerotail_peak_speed_rad_s: vec![],
            reduction_at_120_pct: None,
        },
        test3: Test3 {
            rw_mass_pct: vec![],
            rw_energy_abs_j: vec![],
            rw_energy_signed_j: vec![],
            aerotail_energy_abs_j: f64::NAN,
            aerotail_energy_signed_j: f64::NAN,
            crossing_pct_abs: None,
            crossing_pct_signed: None,
        },
        test4: Test4 {
            correction_deg: vec![],
            rw_energy_abs_j: vec![],
            rw_energy_signed_j: vec![],
            aerotail_energy_abs_j: vec![],
            aerotail_energy_signed_j: vec![],
        },
    };
    let summary = ThreeDSummary {
        examples: examples.iter().filter_map(Pair::row).collect(),
        largest_balanced_contact_tilt_deg: largest,
        contact_sweep,
        pushes_60s: row("pushes_60s_contact_aerotail")
            .ok_or_else(|| ThreeDError::NotThreeD("pushes_60s_contact_aerotail.toml".into()))?,
        saturation: row("saturation_fall_pinned_aerotail")
            .ok_or_else(|| ThreeDError::NotThreeD("saturation_fall_pinned_aerotail.toml".into()))?,
        tests_planar: if with_tests {
            tests_of(&test_pairs, false)
        } else {
            empty()
        },
        tests_rapier: if with_tests {
            tests_of(&test_pairs, true)
        } else {
            empty()
        },
    };
    Ok(ThreeDRun { summary, examples })
}

#[cfg(test)]
mod scene_lookup_tests {
    use super::*;

    /// The lookup takes the variable's directory, and names what it looked for when it is not
    /// there; it never falls back to the build's source tree.
    #[test]
    fn scenes_are_found_from_the_variable_or_refused_by_name() {
        let scratch = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(scratch.path().join("rapier")).unwrap();
        let dir = scenes_dir_in(Some(scratch.path().to_path_buf())).unwrap();
        assert_eq!(dir, scratch.path().join("rapier"));
        let gone = scratch.path().join("elsewhere");
        let e = scenes_dir_in(Some(gone.clone())).unwrap_err().to_string();
        assert!(
            e.contains(&gone.join("rapier").display().to_string()),
            "{e}"
        );
        assert!(e.contains(SCENES_ENV), "{e}");
    }
}
