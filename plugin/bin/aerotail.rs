//! The `aerotail` command line: the paper's reproduction, scene runs, URDF variants.

use aerotail::experiments::{paper, ParamSet};
use aerotail::report;
use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// AeroTail: aerodynamic tails on rapier and on the exact planar model.
///
/// With no command, runs the main job: the paper's experiments for both parameter sets,
/// written under out/, with a short table on stdout.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Reproduce the paper's experiments: report.md, summary.json, CSVs and PNG figures.
    Paper {
        /// Output directory.
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        /// Parameter set.
        #[arg(long, value_enum, default_value_t = ParamSet::Reference)]
        set: ParamSet,
    },
    /// Two AeroTails balancing pitch and roll on a point foot in 3D contact: the azimuth sweep
    /// with and without each compensation, pushes, side gusts, each axis against its planar twin.
    TwoAxis {
        /// Output directory.
        #[arg(long, default_value = "out/two_axis")]
        out: PathBuf,
        /// Initial tilt of the azimuth sweep, degrees (the same as `--tilts D`).
        #[arg(long, conflicts_with = "tilts")]
        tilt_deg: Option<f64>,
        /// Initial tilts of the azimuth sweep, degrees, comma-separated (the planar twins use
        /// the first). Default 30.
        #[arg(long, value_delimiter = ',', num_args = 1..)]
        tilts: Vec<f64>,
        /// Azimuths of the sweep, degrees from `+x` towards `+y`, comma-separated. Default
        /// 0,30,…,330.
        #[arg(long, value_delimiter = ',', num_args = 1..)]
        azimuths: Vec<f64>,
        /// Duration of each tilt run, s.
        #[arg(long, default_value_t = 4.0)]
        duration_s: f64,
        /// Duration of the random-push runs, s.
        #[arg(long, default_value_t = 60.0)]
        pushes_s: f64,
        /// Also write every run's per-step samples: `OUT/trajectories/*.csv`.
        #[arg(long)]
        trajectories: bool,
    },
    /// Run one scene file and write its trajectory CSV.
    Run {
        /// The scene (TOML).
        scene: PathBuf,
        /// Which engine runs it.
        #[arg(long, value_enum, default_value_t = Engine::Planar)]
        engine: Engine,
        /// Output directory.
        #[arg(long, default_value = "out/run")]
        out: PathBuf,
        /// Parameter set overriding the scene's.
        #[arg(long, value_enum)]
        set: Option<ParamSet>,
        /// Which tail of the scene to run, when it names several.
        #[arg(long)]
        tail: Option<String>,
    },
    /// Run every case of a scene (its [grid], [sweep] and tails) into DIR/cases.csv, cases.json
    /// and summary.json: in parallel, resumable, one shard of several machines' work.
    Sweep {
        /// The scene (TOML).
        scene: PathBuf,
        /// Output directory (a sweep killed part-way resumes from its journal there).
        #[arg(long)]
        out: PathBuf,
        /// Threads (default: all cores).
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// Run the cases numbered I modulo N (0-based), e.g. `--shard $SLURM_ARRAY_TASK_ID/8`.
        #[arg(long, value_parser = parse_shard, default_value = "0/1")]
        shard: (usize, usize),
        /// Engines (default: both, planar alone for cases without a 3D robot).
        #[arg(long, value_enum, default_value_t = Engine::Both)]
        engine: Engine,
        /// Parameter set overriding the scene's.
        #[arg(long, value_enum)]
        set: Option<ParamSet>,
    },
    /// Merge sweep shards' directories into one, byte for byte the unsharded output.
    Merge {
        /// The shards' output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Time the 3D engine on a scene: prints `us_per_step=<median>` as the last line.
    Bench {
        /// The scene (TOML) with a [rapier] section.
        scene: PathBuf,
        /// Which tail of the scene, when it names several.
        #[arg(long)]
        tail: Option<String>,
        /// Timed runs (the median is reported), at least 1.
        #[arg(long, default_value_t = 7, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        runs: u64,
        /// Steps per run, at least 1 (default: the scene's duration).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
        steps: Option<u64>,
    },
    /// Write a URDF variant of the monopod from parameters (stdout without -o).
    Urdf(aerotail::urdf::UrdfArgs),
    /// Load a URDF into rapier (fixed base, zero configuration) and print what rapier holds:
    /// bodies (fused links), masses, centres of mass, inertias, joints, inducers.
    Inspect {
        /// The URDF file.
        urdf: PathBuf,
        /// JSON instead of a table (the schema is in urdf/README.md).
        #[arg(long)]
        json: bool,
        /// Keep links joined by fixed joints as bodies of their own.
        #[arg(long)]
        no_fuse: bool,
        /// Load physically impossible <inertial> tensors (indefinite, triangle inequality
        /// broken) with a warning instead of refusing the file.
        #[arg(long)]
        lenient_inertia: bool,
    },
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Engine {
    Planar,
    Rapier,
    Both,
}

fn main() {
    if let Err(e) = real_main() {
        // The chain of causes, each once: an error that already shows its cause in its own
        // message is not followed by the cause again.
        let mut msg = String::new();
        for cause in e.chain() {
            let s = cause.to_string();
            if !msg.contains(&s) {
                if !msg.is_empty() {
                    msg.push_str(": ");
                }
                msg.push_str(&s);
            }
        }
        eprintln!("error: {msg}");
        std::process::exit(1);
    }
}

/// `I/N` with `0 <= I < N`.
fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{s}`: expected I/N, e.g. 0/4"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|e| format!("`{s}`: shard index: {e}"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|e| format!("`{s}`: shard count: {e}"))?;
    if n == 0 || i >= n {
        return Err(format!("`{s}`: expected 0 <= I < N"));
    }
    Ok((i, n))
}

fn sweep(
    scene: &std::path::Path,
    out: &std::path::Path,
    jobs: usize,
    shard: (usize, usize),
    engine: Engine,
    set: Option<ParamSet>,
) -> Result<()> {
    use aerotail::experiments::sweep::{self, Engines, SweepOptions};
    use std::io::IsTerminal;
    let opts = SweepOptions {
        engines: match engine {
            Engine::Planar => Engines::Planar,
            Engine::Rapier => Engines::Rapier,
            Engine::Both => Engines::Both,
        },
        set,
        jobs,
        shard,
    };
    // A bar with rate and ETA on a terminal; plain lines every 5 s otherwise (CI, Slurm logs).
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} cases  {per_sec}  ETA {eta}",
            )
            .expect("a valid template"),
        );
        b
    });
    let last_line = std::sync::Mutex::new(-5.0f64);
    let progress = |done: usize, total: usize, secs: f64| {
        if let Some(b) = &bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
            return;
        }
        let mut last = last_line.lock().unwrap_or_else(|e| e.into_inner());
        if secs - *last >= 5.0 || done == total {
            *last = secs;
            let rate = if secs > 0.0 { done as f64 / secs } else { 0.0 };
            eprintln!("sweep: {done}/{total} cases, {rate:.1} cases/s");
        }
    };
    let r = sweep::run(scene, out, &opts, &progress)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let failed = r
        .rows
        .iter()
        .filter(|x| x.outcome == sweep::Outcome::Error)
        .count();
    println!(
        "shard {}/{}: {} of {} cases ({} resumed, {} run in {:.2} s, {:.1} cases/s), {} failed",
        shard.0,
        shard.1,
        r.shard_cases,
        r.total,
        r.resumed,
        r.ran,
        r.seconds,
        r.ran as f64 / r.seconds.max(1e-9),
        failed
    );
    for (label, o) in [
        ("planar", &r.summary.planar_optimum),
        ("rapier", &r.summary.rapier_optimum),
    ] {
        if let Some(o) = o {
            println!(
                "{label} optimum: case {} ({}{}): {:.4} J, peak torque {:.4} N m",
                o.index,
                o.tail,
                o.params
                    .iter()
                    .map(|(k, v)| format!(", {k} = {v}"))
                    .collect::<String>(),
                o.energy_abs_j,
                o.peak_torque_nm
            );
        }
    }
    println!("wrote {}", out.join("cases.csv").display());
    for f in report::write_sweep_plots(out, &r.rows)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        None => main_job(),
        Some(Command::Sweep {
            scene,
            out,
            jobs,
            shard,
            engine,
            set,
        }) => sweep(&scene, &out, jobs, shard, engine, set),
        Some(Command::Merge { dirs, out }) => {
            let rows = aerotail::experiments::sweep::merge(&dirs, &out)?;
            println!("merged {} cases into {}", rows.len(), out.display());
            for f in report::write_sweep_plots(&out, &rows)? {
                println!("wrote {}", f.display());
            }
            Ok(())
        }
        Some(Command::TwoAxis {
            out,
            tilt_deg,
            tilts,
            azimuths,
            duration_s,
            pushes_s,
            trajectories,
        }) => {
            let defaults = aerotail::experiments::two_axis::StudyOptions::default();
            let study = aerotail::experiments::two_axis::StudyOptions {
                tilts_deg: match (tilt_deg, tilts.is_empty()) {
                    (Some(t), _) => vec![t],
                    (None, false) => tilts,
                    (None, true) => defaults.tilts_deg,
                },
                azimuths_deg: if azimuths.is_empty() {
                    defaults.azimuths_deg
                } else {
                    azimuths
                },
                duration_s,
                pushes_s,
            };
            two_axis(&out, &study, trajectories)
        }
        Some(Command::Paper { out, set }) => {
            let (primary, other) = run_sets(set)?;
            report::write_paper(&out, &primary, &other)
                .with_context(|| format!("writing {}", out.display()))?;
            print!("{}", report::paper_table(&primary.summary));
            println!("wrote {}", out.display());
            Ok(())
        }
        Some(Command::Run {
            scene,
            engine,
            out,
            set,
            tail,
        }) => run_scene(&scene, engine, &out, set, tail.as_deref()),
        Some(Command::Bench {
            scene,
            tail,
            runs,
            steps,
        }) => bench(
            &scene,
            tail.as_deref(),
            runs as usize,
            steps.map(|s| s as usize),
        ),
        Some(Command::Urdf(args)) => {
            let text = aerotail::urdf::run(&args)?;
            if args.output.is_none() {
                emit(&text)?;
            }
            Ok(())
        }
        Some(Command::Inspect {
            urdf,
            json,
            no_fuse,
            lenient_inertia,
        }) => {
            let options = aerotail::urdf::LoadOptions {
                base: aerotail::urdf::BaseMode::Fixed,
                fuse_fixed_links: !no_fuse,
                inertia_check: if lenient_inertia {
                    aerotail::urdf::InertiaCheck::Warn
                } else {
                    aerotail::urdf::InertiaCheck::Strict
                },
                ..Default::default()
            };
            let robot = aerotail::urdf::load_file(&urdf, &options)?;
            let inspection = robot.inspect();
            if json {
                emit(&(serde_json::to_string_pretty(&inspection)? + "\n"))?;
            } else {
                emit(&inspection.to_string())?;
            }
            Ok(())
        }
    }
}

/// Runs `set` and the other set (the report shows both).
fn run_sets(set: ParamSet) -> Result<(paper::PaperRun, paper::PaperRun)> {
    let other = ParamSet::ALL.into_iter().find(|s| *s != set).unwrap_or(set);
    let (a, b) = rayon::join(|| paper::run(set), || paper::run(other));
    Ok((a?, b?))
}

/// Writes a command's output to stdout. A reader that stops early (`aerotail inspect X | head`)
/// closes the pipe: that ends the output quietly, as for any Unix filter, instead of a panic.
fn emit(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

fn main_job() -> Result<()> {
    let start = std::time::Instant::now();
    let (reference, printed) = run_sets(ParamSet::Reference)?;
    let out = PathBuf::from("out");
    report::write_paper(&out.join("paper"), &reference, &printed)?;
    report::write_paper(&out.join("paper-as-printed"), &printed, &reference)?;
    println!("The paper's experiments on the planar model (out/paper: reference set; out/paper-as-printed)");
    print!("{}", report::paper_table(&reference.summary));
    print!("{}", report::paper_table(&printed.summary));
    let dir = aerotail::experiments::three_d::scenes_dir()?;
    let three_d = aerotail::experiments::three_d::run(&dir, true)?;
    report::write_three_d(&out.join("rapier"), &three_d)?;
    println!("\nThe example test in 3D (rapier) against the planar model (out/rapier)");
    print!("{}", report::three_d_table(&three_d.summary));
    let study = aerotail::experiments::two_axis::StudyOptions::default();
    two_axis(&out.join("two_axis"), &study, false)?;
    println!("done in {:.2} s", start.elapsed().as_secs_f64());
    Ok(())
}

fn two_axis(
    out: &std::path::Path,
    study: &aerotail::experiments::two_axis::StudyOptions,
    trajectories: bool,
) -> Result<()> {
    let (summary, runs) = aerotail::experiments::two_axis::run(study)?;
    report::write_two_axis(out, &summary, &runs)?;
    if trajectories {
        report::write_two_axis_trajectories(out, &runs)?;
    }
    let tilts: Vec<String> = study.tilts_deg.iter().map(|t| format!("{t}°")).collect();
    println!(
        "\nTwo AeroTails on a point foot, 3D contact, from {} at {} azimuths ({})",
        tilts.join(", "),
        study.azimuths_deg.len(),
        out.display()
    );
    print!("{}", report::two_axis_table(&summary));
    Ok(())
}

/// The one case of a scene (or the named tail's).
fn pick_case(
    path: &std::path::Path,
    set: Option<ParamSet>,
    tail: Option<&str>,
) -> Result<aerotail::scene::Case> {
    let scene = aerotail::scene::load(path)?;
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

/// The median microseconds per step over `runs` timed runs of `steps` steps, after one
/// warm-up run (not timed), each run stepping a fresh world that `fresh` makes.
fn median_us_per_step(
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

fn bench(
    path: &std::path::Path,
    tail: Option<&str>,
    runs: usize,
    steps: Option<usize>,
) -> Result<()> {
    use aerotail::rapier::monopod::MonopodSim;
    use aerotail::rapier::two_axis::TwoAxisSim;
    use aerotail::scene::RapierSetup;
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
        _ => anyhow::bail!(
            "{}: no 3D robot: add a [rapier] or [two_axis] section",
            path.display()
        ),
    };
    println!(
        "scene={} steps={steps} runs={runs} dt_s={dt} solver_iterations={iterations}",
        path.display()
    );
    println!("us_per_step={median:.3}");
    Ok(())
}

fn run_scene(
    path: &std::path::Path,
    engine: Engine,
    out: &std::path::Path,
    set: Option<ParamSet>,
    tail: Option<&str>,
) -> Result<()> {
    let case = pick_case(path, set, tail)?;
    let name = aerotail::scene::load(path)?.name();
    aerotail::files::create_dir(out).with_context(|| format!("creating {}", out.display()))?;
    let context = |engine: &str| format!("{}: {engine} run", path.display());
    // A blow-up keeps the rows before it: they are written, then the run fails.
    let mut blow_ups = Vec::new();
    let planar = match engine {
        Engine::Rapier => None,
        Engine::Planar | Engine::Both => Some(match aerotail::experiments::run_planar(&case) {
            Ok(p) => p,
            Err(aerotail::planar::RunError::Diverged(d)) => {
                blow_ups.push(("planar.csv", d.blow_up));
                d.partial
            }
            Err(e) => return Err(e).with_context(|| context("planar")),
        }),
    };
    // The two-tail robot also writes its own columns (both tails, the foot, the yaw budget).
    let mut two_axis_failed = None;
    let two_axis_case = match case.rapier.as_ref() {
        Some(aerotail::scene::RapierSetup::TwoAxis(t)) => Some(t),
        _ => None,
    };
    let two_axis = match engine {
        Engine::Planar => None,
        Engine::Rapier | Engine::Both => aerotail::experiments::run_two_axis(&case),
    };
    let two_axis_run = match two_axis {
        None => None,
        Some(r) => {
            let (run, error) = r.with_context(|| context("3D"))?;
            two_axis_failed = error;
            Some(run)
        }
    };
    let rapier = match engine {
        Engine::Planar => None,
        Engine::Rapier | Engine::Both if two_axis_run.is_some() => two_axis_run
            .as_ref()
            .zip(two_axis_case)
            .map(|(run, t)| run.as_planar(t.twin_axis, t.options.azimuth_deg)),
        Engine::Rapier | Engine::Both => Some(
            match aerotail::experiments::run_rapier(&case).with_context(|| {
                format!(
                    "{}: no 3D robot: add a [rapier] section (or a tail `urdf`)",
                    path.display()
                )
            })? {
                Ok(r) => r,
                Err(aerotail::rapier::monopod::MonopodError::BlowUp(d)) => {
                    blow_ups.push(("rapier.csv", d.blow_up));
                    d.partial
                }
                Err(e) => return Err(e).with_context(|| context("3D")),
            },
        ),
    };
    // Files an earlier run of the other engines left here would be read as this run's.
    let written: &[&str] = match engine {
        Engine::Planar => &["planar.csv"],
        Engine::Rapier => &["rapier.csv", "two_axis.csv"],
        Engine::Both => &[
            "planar.csv",
            "rapier.csv",
            "two_axis.csv",
            "compare.json",
            "compare.png",
        ],
    };
    let outputs = [
        "planar.csv",
        "rapier.csv",
        "two_axis.csv",
        "compare.json",
        "compare.png",
    ];
    for stale in outputs {
        let file = out.join(stale);
        let two_axis_stale = stale == "two_axis.csv" && two_axis_run.is_none();
        if (!written.contains(&stale) || two_axis_stale) && std::fs::symlink_metadata(&file).is_ok()
        {
            std::fs::remove_file(&file)
                .with_context(|| format!("removing the stale {}", file.display()))?;
            println!("removed {} (from an earlier run)", file.display());
        }
    }
    if let Some(p) = &planar {
        let file = out.join("planar.csv");
        report::write_trajectory_csv(&file, p, 1)
            .with_context(|| format!("writing {}", file.display()))?;
        println!("wrote {}", file.display());
    }
    if let Some(r) = &rapier {
        let file = out.join("rapier.csv");
        report::write_rapier_csv(&file, r)?;
        println!("wrote {}", file.display());
        if let Some(t) = r.fell_at_s {
            println!("the robot fell at t = {t:.3} s");
        }
    }
    if let Some((run, t)) = two_axis_run.as_ref().zip(two_axis_case) {
        let file = out.join("two_axis.csv");
        report::write_two_axis_csv(&file, run, t.options.azimuth_deg, t.options.tilt_deg)?;
        println!("wrote {}", file.display());
    }
    if let Some(e) = two_axis_failed {
        for stale in ["compare.json", "compare.png"].map(|f| out.join(f)) {
            if std::fs::symlink_metadata(&stale).is_ok() {
                std::fs::remove_file(&stale)
                    .with_context(|| format!("removing the stale {}", stale.display()))?;
            }
        }
        anyhow::bail!(
            "{}: 3D run: {e} (the rows before it are in {})",
            path.display(),
            out.join("two_axis.csv").display()
        );
    }
    if !blow_ups.is_empty() {
        for stale in ["compare.json", "compare.png"].map(|f| out.join(f)) {
            if std::fs::symlink_metadata(&stale).is_ok() {
                std::fs::remove_file(&stale)
                    .with_context(|| format!("removing the stale {}", stale.display()))?;
            }
        }
        let lines: Vec<String> = blow_ups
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
    if let (Some(p), Some(r)) = (&planar, &rapier) {
        let ideal = aerotail::experiments::massless_twin(&case)
            .map(|c| aerotail::experiments::run_planar(&c))
            .transpose()
            .with_context(|| context("massless twin planar"))?;
        let cmp = aerotail::experiments::Comparison::of(p, &r.samples).with_context(|| {
            format!(
                "{}: a run recorded no samples: nothing to compare",
                path.display()
            )
        })?;
        let ideal_cmp = ideal
            .as_deref()
            .and_then(|m| aerotail::experiments::Comparison::of(m, &r.samples));
        report::write_compare(out, &name, p, r, ideal.as_deref(), &cmp, ideal_cmp)?;
        println!(
            "theta1: rms {:.4} deg, max {:.4} deg (rapier against planar); wrote {}",
            cmp.rms_theta1_deg,
            cmp.max_abs_theta1_deg,
            out.join("compare.json").display()
        );
    }
    Ok(())
}
