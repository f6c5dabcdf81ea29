//! The main job and the long commands: the paper's reproduction, the two-tail study, sweeps and
//! merges, URDF inspection.

use std::path::Path;

use anyhow::{Context, Result};

use crate::experiments::sweep::{self, SweepOptions, SweepRun};
use crate::experiments::{paper, three_d, two_axis as study};
use crate::report;
use crate::scene::ParamSet;

/// `table` without its last newline: `say` takes lines.
fn lines(table: &str) -> &str {
    table.strip_suffix('\n').unwrap_or(table)
}

/// Runs `set` and the other set (the report shows both).
pub fn run_sets(set: ParamSet) -> Result<(paper::PaperRun, paper::PaperRun)> {
    let other = ParamSet::ALL.into_iter().find(|s| *s != set).unwrap_or(set);
    let (a, b) = rayon::join(|| paper::run(set), || paper::run(other));
    Ok((a?, b?))
}

/// The main job (`aerotail` with no command): the paper's experiments for both parameter sets,
/// the example test in 3D against the planar model and the two-tail study, under `out/`; `say`
/// gets the tables.
pub fn main_job(say: &mut dyn FnMut(&str)) -> Result<()> {
    let start = std::time::Instant::now();
    let (reference, printed) = run_sets(ParamSet::Reference)?;
    let out = Path::new("out");
    report::write_paper(&out.join("paper"), &reference, &printed)?;
    report::write_paper(&out.join("paper-as-printed"), &printed, &reference)?;
    say("The paper's experiments on the planar model (out/paper: reference set; out/paper-as-printed)");
    say(lines(&report::paper_table(&reference.summary)));
    say(lines(&report::paper_table(&printed.summary)));
    let dir = three_d::scenes_dir()?;
    let three_d = three_d::run(&dir, true)?;
    report::write_three_d(&out.join("rapier"), &three_d)?;
    say("\nThe example test in 3D (rapier) against the planar model (out/rapier)");
    say(lines(&report::three_d_table(&three_d.summary)));
    two_axis(
        &out.join("two_axis"),
        &study::StudyOptions::default(),
        false,
        say,
    )?;
    say(&format!("done in {:.2} s", start.elapsed().as_secs_f64()));
    Ok(())
}

/// `aerotail paper`: one parameter set's report (beside the other's numbers) into `out`.
pub fn paper(out: &Path, set: ParamSet, say: &mut dyn FnMut(&str)) -> Result<()> {
    let (primary, other) = run_sets(set)?;
    report::write_paper(out, &primary, &other)
        .with_context(|| format!("writing {}", out.display()))?;
    say(lines(&report::paper_table(&primary.summary)));
    say(&format!("wrote {}", out.display()));
    Ok(())
}

/// `aerotail two-axis`: the two-tail study into `out` (and every run's samples with
/// `trajectories`).
pub fn two_axis(
    out: &Path,
    options: &study::StudyOptions,
    trajectories: bool,
    say: &mut dyn FnMut(&str),
) -> Result<()> {
    let (summary, runs) = study::run(options)?;
    report::write_two_axis(out, &summary, &runs)?;
    if trajectories {
        report::write_two_axis_trajectories(out, &runs)?;
    }
    let tilts: Vec<String> = options.tilts_deg.iter().map(|t| format!("{t}°")).collect();
    say(&format!(
        "\nTwo AeroTails on a point foot, 3D contact, from {} at {} azimuths ({})",
        tilts.join(", "),
        options.azimuths_deg.len(),
        out.display()
    ));
    say(lines(&report::two_axis_table(&summary)));
    Ok(())
}

/// `aerotail sweep`: one shard of a scene's cases into `out`, with its plots; `progress` is
/// called as cases finish (done, total, seconds).
pub fn sweep(
    scene: &Path,
    out: &Path,
    options: &SweepOptions,
    progress: &(dyn Fn(usize, usize, f64) + Sync),
    say: &mut dyn FnMut(&str),
) -> Result<SweepRun> {
    let r = sweep::run(scene, out, options, progress)?;
    let failed = r
        .rows
        .iter()
        .filter(|x| x.outcome == sweep::Outcome::Error)
        .count();
    let (shard, shards) = options.shard;
    say(&format!(
        "shard {shard}/{shards}: {} of {} cases ({} resumed, {} run in {:.2} s, {:.1} cases/s), {failed} failed",
        r.shard_cases,
        r.total,
        r.resumed,
        r.ran,
        r.seconds,
        r.ran as f64 / r.seconds.max(1e-9),
    ));
    for (label, o) in [
        ("planar", &r.summary.planar_optimum),
        ("rapier", &r.summary.rapier_optimum),
    ] {
        if let Some(o) = o {
            let params: String = o
                .params
                .iter()
                .map(|(k, v)| format!(", {k} = {v}"))
                .collect();
            say(&format!(
                "{label} optimum: case {} ({}{params}): {:.4} J, peak torque {:.4} N m",
                o.index, o.tail, o.energy_abs_j, o.peak_torque_nm
            ));
        }
    }
    say(&format!("wrote {}", out.join("cases.csv").display()));
    for f in report::write_sweep_plots(out, &r.rows)? {
        say(&format!("wrote {}", f.display()));
    }
    for f in report::write_scaling(out, &r.rows)? {
        say(&format!("wrote {}", f.display()));
    }
    Ok(r)
}

/// `aerotail merge`: shards' directories into `out`, with its plots.
pub fn merge(dirs: &[std::path::PathBuf], out: &Path, say: &mut dyn FnMut(&str)) -> Result<()> {
    let rows = sweep::merge(dirs, out)?;
    say(&format!(
        "merged {} cases into {}",
        rows.len(),
        out.display()
    ));
    for f in report::write_sweep_plots(out, &rows)? {
        say(&format!("wrote {}", f.display()));
    }
    for f in report::write_scaling(out, &rows)? {
        say(&format!("wrote {}", f.display()));
    }
    Ok(())
}

/// How `aerotail inspect` loads a URDF.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InspectOptions {
    /// JSON instead of a table.
    pub json: bool,
    /// Keep links joined by fixed joints as bodies of their own.
    pub no_fuse: bool,
    /// Load impossible inertias with a warning instead of refusing the file.
    pub lenient_inertia: bool,
}

/// `aerotail inspect`: what rapier holds of the URDF at `urdf` (fixed base, zero configuration),
/// as a table or JSON.
pub fn inspect(urdf: &Path, o: InspectOptions) -> Result<String> {
    use aerotail::urdf::{BaseMode, InertiaCheck, LoadOptions};
    let options = LoadOptions {
        base: BaseMode::Fixed,
        fuse_fixed_links: !o.no_fuse,
        inertia_check: if o.lenient_inertia {
            InertiaCheck::Warn
        } else {
            InertiaCheck::Strict
        },
        ..Default::default()
    };
    let mut inspection = aerotail::urdf::load_file(urdf, &options)?.inspect();
    Ok(if o.json {
        serde_json::to_string_pretty(&inspection)? + "\n"
    } else {
        // The table is the output; its warnings are diagnostics, for stderr (the JSON keeps
        // them in its `warnings`).
        use std::io::Write as _;
        let mut err = std::io::stderr().lock();
        for w in std::mem::take(&mut inspection.warnings) {
            let _ = writeln!(err, "warning: {w}");
        }
        inspection.to_string()
    })
}
