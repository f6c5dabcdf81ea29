//! `aerotail run`: one case of a scene on one engine or both, its CSVs and the comparison.

use std::path::Path;

use anyhow::{Context, Result};

use crate::experiments::sweep::Engines;
use crate::report;
use crate::scene::ParamSet;

/// The one case of a scene (or the named tail's); a scene of several cases is refused with
/// the command that runs them all.
pub fn pick_case(
    path: &Path,
    set: Option<ParamSet>,
    tail: Option<&str>,
) -> Result<crate::scene::Case> {
    let scene = crate::scene::load(path)?;
    if let Some(grid) = &scene.content.grid {
        let points: usize = grid.values().map(Vec::len).product();
        anyhow::bail!(
            "{}: the scene has a [grid] of {points} points: run them with `aerotail sweep {} --out DIR`",
            path.display(),
            path.display()
        );
    }
    let mut cases = scene.cases(set)?;
    let mut names: Vec<String> = cases.iter().map(|c| c.tail_name.clone()).collect();
    names.sort();
    names.dedup();
    let sweep_hint = |n: usize| {
        format!(
            "{}: the scene has {n} cases ({} tails: {}, × {} [sweep] values): run them all with \
             `aerotail sweep {} --out DIR`",
            path.display(),
            names.len(),
            names.join(", "),
            cases.len() / names.len().max(1),
            path.display()
        )
    };
    let i = match tail {
        Some(t) => {
            let of_tail = cases.iter().filter(|c| c.tail_name == t).count();
            if of_tail > 1 {
                anyhow::bail!(
                    "{} (tail `{t}` alone has {of_tail})",
                    sweep_hint(cases.len())
                );
            }
            cases
                .iter()
                .position(|c| c.tail_name == t)
                .with_context(|| {
                    format!(
                        "{}: no tail `{t}` (the scene has: {})",
                        path.display(),
                        names.join(", ")
                    )
                })?
        }
        None if cases.len() == 1 => 0,
        None if cases.len() == names.len() => anyhow::bail!(
            "{}; or pick one tail with --tail NAME",
            sweep_hint(cases.len())
        ),
        None => anyhow::bail!("{}", sweep_hint(cases.len())),
    };
    Ok(cases.swap_remove(i))
}

/// Runs the one case of the scene at `path` on `engine` into `out`: `planar.csv`, `rapier.csv`
/// (and `two_axis.csv` for the two-tail robot; `summary.json`, `trajectory.csv` and
/// `balance.png` for a `[balance]` robot, as `aerotail balance` writes them), and with both
/// engines `compare.json` and `compare.png`. Files an earlier run left that this one does not
/// write are removed (a `[balance]` scene's files only by a `[balance]` scene's run: another
/// directory's `summary.json` is not this command's). `say` gets one line per file written or
/// removed. Returns whether the robot kept its balance: `false` when the 3D robot fell, or a
/// `[balance]` robot ended not balanced (the command then exits 3, as `aerotail balance` does).
pub fn run_scene(
    path: &Path,
    engine: Engines,
    out: &Path,
    set: Option<ParamSet>,
    tail: Option<&str>,
    say: &mut dyn FnMut(&str),
) -> Result<bool> {
    let case = pick_case(path, set, tail)?;
    let name = crate::scene::load(path)?.name();
    crate::files::create_dir(out).with_context(|| format!("creating {}", out.display()))?;
    let runs = Runs::of(path, &case, engine)?;
    remove_stale(out, engine, runs.two_axis.is_some(), &case, say)?;
    runs.write(out, say)?;
    runs.refuse_failures(path, out)?;
    if let (Some(p), Some(r)) = (&runs.planar, &runs.rapier) {
        compare(path, out, &name, &case, p, r, say)?;
    }
    let fell = runs.rapier.as_ref().is_some_and(|r| r.fell_at_s.is_some());
    let unbalanced = runs.balance.as_ref().is_some_and(|b| !b.summary.balanced);
    Ok(!(fell || unbalanced))
}

/// Where each engine's motor fell short of the one-tail law's torque, for a case whose law is
/// limited (the monopod, planar or 3D; the two-tail and `[balance]` robots have laws of their
/// own, and their motors' limits are checked by their runners).
fn saturations(
    case: &crate::scene::Case,
    planar: Option<&[aerotail::planar::Sample]>,
    rapier: Option<&aerotail::robots::monopod::MonopodRun>,
) -> Vec<(&'static str, crate::experiments::Saturation)> {
    let crate::scene::Drive::Balance(law) = case.drive else {
        return Vec::new();
    };
    if law.limits == aerotail::control::MotorLimits::default() {
        return Vec::new();
    }
    let free = aerotail::control::BalanceController {
        limits: Default::default(),
        ..law
    };
    let one_tail = matches!(
        case.rapier,
        None | Some(crate::scene::RapierSetup::Monopod(_))
    );
    let mut out = Vec::new();
    // The planar run is in the tail's units: the law asks the tail its torque over the share.
    let share = case.share.0;
    if let Some(x) = planar.and_then(|p| crate::experiments::saturation_shared(p, &free, share)) {
        out.push(("planar", x));
    }
    if let Some(x) = rapier
        .filter(|_| one_tail)
        .and_then(|r| crate::experiments::saturation(&r.samples, &free))
    {
        out.push(("rapier", x));
    }
    out
}

/// Each engine's energies ([`aerotail::design::run_energy`]: the mechanical work `∫|τ ω2| dt`,
/// the draw without regeneration `∫ max(0, τ ω2 + (τ/k)² R) dt` and with it
/// `∫ (τ ω2 + (τ/k)² R) dt`, trapezoids over the recorded steps), J, when the case's law drives
/// a DC motor of the table.
fn electrical(
    case: &crate::scene::Case,
    planar: Option<&[aerotail::planar::Sample]>,
    rapier: Option<&aerotail::robots::monopod::MonopodRun>,
) -> Vec<(&'static str, aerotail::design::RunEnergy)> {
    let crate::scene::Drive::Balance(law) = case.drive else {
        return Vec::new();
    };
    // Both runs are in the tail's units, so the motor is the tail's: a `[balance]` robot's own
    // (its planar drive's is the motor through the tail's share of the line).
    let dc = match case.rapier.as_ref() {
        Some(crate::scene::RapierSetup::Balance(b)) => b.options.limits.dc,
        _ => law.limits.dc,
    };
    let Some(dc) = dc else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (engine, run) in [
        ("planar", planar),
        ("rapier", rapier.map(|r| r.samples.as_slice())),
    ] {
        if let Some(run) = run {
            out.push((engine, aerotail::design::run_energy(Some(&dc), run)));
        }
    }
    out
}

/// The files `run` may write; any of them it does not write this time is removed.
const OUTPUTS: [&str; 5] = [
    "planar.csv",
    "rapier.csv",
    "two_axis.csv",
    "compare.json",
    "compare.png",
];

/// What the engines of one case ran.
struct Runs<'a> {
    /// The planar model's samples (up to a blow-up).
    planar: Option<Vec<aerotail::planar::Sample>>,
    /// The 3D run as the planar model's columns (the two-tail robot's twin axis).
    rapier: Option<aerotail::robots::monopod::MonopodRun>,
    /// The two-tail robot's own run and its scene setup.
    two_axis: Option<(
        aerotail::robots::two_axis::TwoAxisRun,
        &'a crate::scene::TwoAxisCase,
    )>,
    /// The two-tail robot's failure, its rows kept.
    two_axis_failed: Option<aerotail::robots::monopod::RobotError>,
    /// A `[balance]` robot's run as `aerotail balance` reports it.
    balance: Option<crate::experiments::balance::BalanceOutcome>,
    /// Its failure, its rows kept.
    balance_failed: Option<aerotail::robots::monopod::RobotError>,
    /// Blow-ups, by the file that keeps the rows before them.
    blow_ups: Vec<(&'static str, aerotail::blowup::BlowUp)>,
    /// Where each engine's motor fell short of the law's torque (a limited motor).
    saturation: Vec<(&'static str, crate::experiments::Saturation)>,
    /// Each engine's energies, J (a DC motor of the table).
    electrical: Vec<(&'static str, aerotail::design::RunEnergy)>,
}

impl<'a> Runs<'a> {
    /// Runs `case` on `engine`; a blow-up keeps the rows before it (written, then the run
    /// fails).
    fn of(path: &Path, case: &'a crate::scene::Case, engine: Engines) -> Result<Self> {
        let context = |engine: &str| format!("{}: {engine} run", path.display());
        let mut blow_ups = Vec::new();
        let planar = match engine {
            Engines::Rapier => None,
            Engines::Planar | Engines::Both => Some(match crate::experiments::run_planar(case) {
                Ok(p) => p,
                Err(aerotail::planar::RunError::Diverged(d)) => {
                    blow_ups.push(("planar.csv", d.blow_up));
                    d.partial
                }
                Err(e) => return Err(e).with_context(|| context("planar")),
            }),
        };
        // The two-tail robot also writes its own columns (both tails, the foot, the yaw budget).
        let two_axis_case = match case.rapier.as_ref() {
            Some(crate::scene::RapierSetup::TwoAxis(t)) => Some(t),
            _ => None,
        };
        let (mut two_axis, mut two_axis_failed) = (None, None);
        if engine != Engines::Planar {
            if let Some(r) = crate::experiments::run_two_axis(case) {
                let (run, error) = r.with_context(|| context("3D"))?;
                two_axis_failed = error;
                two_axis = two_axis_case.map(|t| (run, t));
            }
        }
        // A `[balance]` robot also writes `aerotail balance`'s files.
        let (mut balance, mut balance_view, mut balance_failed) = (None, None, None);
        if let (true, Some(crate::scene::RapierSetup::Balance(b))) =
            (engine != Engines::Planar, case.rapier.as_ref())
        {
            if let Some(r) = crate::experiments::balance::run_case(case) {
                let r = r.with_context(|| context("3D"))?;
                balance_view = Some(crate::experiments::balance::as_planar(
                    &r.run,
                    &b.support,
                    b.twin_axis,
                ));
                let (outcome, error) =
                    crate::experiments::balance::case_outcome(b, case.duration_s, r);
                balance = Some(outcome);
                balance_failed = error;
            }
        }
        let rapier = match (engine, &two_axis, balance_view) {
            (Engines::Planar, _, _) => None,
            (_, _, Some(view)) => Some(view),
            (_, Some((run, t)), _) => Some(run.as_planar(t.twin_axis, t.options.azimuth_deg)),
            _ => Some({
                let ran = match crate::experiments::run_monopod_to_failure(case) {
                    Some(ran) => ran,
                    None => crate::experiments::run_rapier(case)
                        .with_context(|| {
                            format!(
                                "{}: no 3D robot: add a [rapier] section (or a tail `urdf`)",
                                path.display()
                            )
                        })?
                        .map(|r| (r, None)),
                };
                match ran {
                    Ok((r, None)) => r,
                    Ok((r, Some(aerotail::robots::monopod::RobotError::BlowUp(b)))) => {
                        blow_ups.push(("rapier.csv", *b));
                        r
                    }
                    Ok((_, Some(e))) | Err(e) => return Err(e).with_context(|| context("3D")),
                }
            }),
        };
        let saturation = saturations(case, planar.as_deref(), rapier.as_ref());
        let electrical = electrical(case, planar.as_deref(), rapier.as_ref());
        Ok(Self {
            planar,
            rapier,
            two_axis,
            two_axis_failed,
            balance,
            balance_failed,
            blow_ups,
            saturation,
            electrical,
        })
    }

    /// Writes each run's CSV.
    fn write(&self, out: &Path, say: &mut dyn FnMut(&str)) -> Result<()> {
        if let Some(p) = &self.planar {
            let file = out.join("planar.csv");
            report::write_trajectory_csv(&file, p, 1)
                .with_context(|| format!("writing {}", file.display()))?;
            say(&format!("wrote {}", file.display()));
        }
        if let Some(r) = &self.rapier {
            let file = out.join("rapier.csv");
            report::write_rapier_csv(&file, r)?;
            say(&format!("wrote {}", file.display()));
            if let Some(t) = r.fell_at_s {
                say(&format!("the robot fell at t = {t:.3} s"));
            }
        }
        for (engine, e) in &self.electrical {
            say(&format!(
                "{engine}: electrical energy {:.6} J without regeneration, {:.6} J with a \
                 regenerating driver; mechanical {:.6} J, copper loss {:.6} J",
                e.electrical_j, e.electrical_regen_j, e.mechanical_j, e.copper_j
            ));
        }
        for (engine, x) in &self.saturation {
            say(&format!(
                "{engine}: the motor fell short of the law's torque from t = {:.3} s for {:.3} s \
                 in all, by up to {:.4} N m (at {:.3} s)",
                x.first_s, x.duration_s, x.max_shortfall_nm, x.max_shortfall_at_s
            ));
        }
        if let Some((run, t)) = &self.two_axis {
            let file = out.join("two_axis.csv");
            report::write_two_axis_csv(&file, run, t.options.azimuth_deg, t.options.tilt_deg)?;
            say(&format!("wrote {}", file.display()));
        }
        if let Some(b) = &self.balance {
            for w in &b.summary.warnings {
                say(&format!("warning: {w}"));
            }
            for file in report::write_balance(b, out)? {
                say(&format!("wrote {}", file.display()));
            }
        }
        Ok(())
    }

    /// Fails the run if the two-tail or `[balance]` robot failed or a run blew up, after
    /// removing the comparison an earlier run left (its rows are written).
    fn refuse_failures(&self, path: &Path, out: &Path) -> Result<()> {
        let failed = self.two_axis_failed.is_some() || self.balance_failed.is_some();
        if !failed && self.blow_ups.is_empty() {
            return Ok(());
        }
        for stale in ["compare.json", "compare.png"].map(|f| out.join(f)) {
            if std::fs::symlink_metadata(&stale).is_ok() {
                std::fs::remove_file(&stale)
                    .with_context(|| format!("removing the stale {}", stale.display()))?;
            }
        }
        if let Some(e) = &self.two_axis_failed {
            anyhow::bail!(
                "{}: 3D run: {e} (the rows before it are in {})",
                path.display(),
                out.join("two_axis.csv").display()
            );
        }
        if let Some(e) = &self.balance_failed {
            anyhow::bail!(
                "{}: 3D run: {e} (the rows before it are in {} and {})",
                path.display(),
                out.join("rapier.csv").display(),
                out.join("trajectory.csv").display()
            );
        }
        let lines: Vec<String> = self
            .blow_ups
            .iter()
            .map(|(file, b)| {
                format!(
                    "{b} (the rows before it are in {})",
                    out.join(file).display()
                )
            })
            .collect();
        anyhow::bail!("{}: {}", path.display(), lines.join("; "));
    }
}

/// The files a `[balance]` case's 3D run writes besides [`OUTPUTS`] (`aerotail balance`'s).
const BALANCE_OUTPUTS: [&str; 3] = ["summary.json", "trajectory.csv", "balance.png"];

/// Removes the files of [`OUTPUTS`] that this run on `engine` does not write: an earlier run's
/// would be read as this one's. A `[balance]` case's run also removes the files of
/// [`BALANCE_OUTPUTS`] when it does not write them (the planar engine alone).
fn remove_stale(
    out: &Path,
    engine: Engines,
    two_axis: bool,
    case: &crate::scene::Case,
    say: &mut dyn FnMut(&str),
) -> Result<()> {
    let balance = matches!(case.rapier, Some(crate::scene::RapierSetup::Balance(_)));
    if balance && engine == Engines::Planar {
        for stale in BALANCE_OUTPUTS {
            let file = out.join(stale);
            if std::fs::symlink_metadata(&file).is_ok() {
                std::fs::remove_file(&file)
                    .with_context(|| format!("removing the stale {}", file.display()))?;
                say(&format!("removed {} (from an earlier run)", file.display()));
            }
        }
    }
    let written: &[&str] = match engine {
        Engines::Planar => &["planar.csv"],
        Engines::Rapier => &["rapier.csv", "two_axis.csv"],
        Engines::Both => &OUTPUTS,
    };
    for stale in OUTPUTS {
        let file = out.join(stale);
        let two_axis_stale = stale == "two_axis.csv" && !two_axis;
        if (!written.contains(&stale) || two_axis_stale) && std::fs::symlink_metadata(&file).is_ok()
        {
            std::fs::remove_file(&file)
                .with_context(|| format!("removing the stale {}", file.display()))?;
            say(&format!("removed {} (from an earlier run)", file.display()));
        }
    }
    Ok(())
}

/// Compares the 3D run with the planar model (and the massless twin, for a tail with mass):
/// `compare.json`, `compare.png`.
fn compare(
    path: &Path,
    out: &Path,
    name: &str,
    case: &crate::scene::Case,
    planar: &[aerotail::planar::Sample],
    rapier: &aerotail::robots::monopod::MonopodRun,
    say: &mut dyn FnMut(&str),
) -> Result<()> {
    let ideal = crate::experiments::massless_twin(case)
        .map(|c| crate::experiments::run_planar(&c))
        .transpose()
        .with_context(|| format!("{}: massless twin planar run", path.display()))?;
    let cmp = crate::experiments::Comparison::of(planar, &rapier.samples).with_context(|| {
        format!(
            "{}: a run recorded no samples: nothing to compare",
            path.display()
        )
    })?;
    let ideal_cmp = ideal
        .as_deref()
        .and_then(|m| crate::experiments::Comparison::of(m, &rapier.samples));
    report::write_compare(out, name, planar, rapier, ideal.as_deref(), &cmp, ideal_cmp)?;
    say(&format!(
        "theta1: rms {:.4} deg, max {:.4} deg (rapier against planar); wrote {}",
        cmp.rms_theta1_deg,
        cmp.max_abs_theta1_deg,
        out.join("compare.json").display()
    ));
    Ok(())
}
