//! `aerotail bench`: the 3D step of a scene, timed.

use std::path::Path;

use anyhow::{Context, Result};

use super::scene_run::pick_case;

/// What `aerotail bench` measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchResult {
    /// Steps per timed run.
    pub steps: usize,
    /// Timed runs (after one warm-up run).
    pub runs: usize,
    /// The scene's step, s.
    pub dt_s: f64,
    /// The scene's solver iterations.
    pub solver_iterations: usize,
    /// The median over the runs, µs per step.
    pub us_per_step: f64,
}

/// The median microseconds per step over `runs` timed runs of `steps` steps, after one
/// warm-up run (not timed), each run stepping a fresh world that `fresh` makes.
pub fn median_us_per_step(
    runs: usize,
    steps: usize,
    mut fresh: impl FnMut() -> Result<Box<dyn FnMut() -> Result<()>>>,
) -> Result<f64> {
    let mut per_step = Vec::with_capacity(runs);
    for i in 0..=runs {
        let mut step = fresh()?;
        let start = std::time::Instant::now();
        for _ in 0..steps {
            step()?;
        }
        if i > 0 {
            per_step.push(start.elapsed().as_secs_f64() * 1e6 / steps as f64);
        }
    }
    per_step.sort_by(f64::total_cmp);
    per_step
        .get(per_step.len() / 2)
        .copied()
        .context("no timed run (--runs 0)")
}

/// Times the 3D robot of the one case of the scene at `path` (the named tail's; a monopod, the
/// two-tail robot or a `[balance]` robot): `runs` runs of
/// `steps` steps (default: the scene's duration), each on a fresh world.
pub fn bench(
    path: &Path,
    tail: Option<&str>,
    runs: usize,
    steps: Option<usize>,
) -> Result<BenchResult> {
    use crate::scene::RapierSetup;
    use aerotail::robots::balance::BalanceSim;
    use aerotail::robots::monopod::MonopodSim;
    use aerotail::robots::two_axis::TwoAxisSim;
    let case = pick_case(path, None, tail)?;
    let steps_of = |dt: f64| {
        steps
            .unwrap_or_else(|| (case.duration_s / dt).round() as usize)
            .max(1)
    };
    let (steps, dt, iterations, median) = match case.rapier.as_ref() {
        Some(RapierSetup::TwoAxis(t)) => {
            let o = &t.options;
            let steps = steps_of(o.dt_s);
            let median = median_us_per_step(runs, steps, || {
                let mut sim = TwoAxisSim::from_urdf_str(&t.urdf_xml, &t.urdf_file, o.clone())?;
                Ok(Box::new(move || {
                    std::hint::black_box(sim.step()?);
                    Ok(())
                }))
            })?;
            (steps, o.dt_s, o.solver_iterations, median)
        }
        Some(RapierSetup::Monopod(r)) => {
            let o = &r.options;
            let steps = steps_of(o.dt_s);
            let median = median_us_per_step(runs, steps, || {
                let mut sim = MonopodSim::from_urdf_str(&r.urdf_xml, &r.urdf_file, o.clone())?;
                Ok(Box::new(move || {
                    std::hint::black_box(sim.step()?);
                    Ok(())
                }))
            })?;
            (steps, o.dt_s, o.solver_iterations, median)
        }
        Some(RapierSetup::Balance(b)) => {
            let o = &b.options;
            let steps = steps_of(o.dt_s);
            let median = median_us_per_step(runs, steps, || {
                let mut sim = BalanceSim::from_urdf_str(
                    &b.urdf_xml,
                    &b.urdf_file,
                    b.support.clone(),
                    o.clone(),
                )?;
                Ok(Box::new(move || {
                    std::hint::black_box(sim.step()?);
                    Ok(())
                }))
            })?;
            (steps, o.dt_s, o.solver_iterations, median)
        }
        _ => anyhow::bail!(
            "{}: no 3D robot: add a [rapier], [two_axis] or [balance] section",
            path.display()
        ),
    };
    Ok(BenchResult {
        steps,
        runs,
        dt_s: dt,
        solver_iterations: iterations,
        us_per_step: median,
    })
}
