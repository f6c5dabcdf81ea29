//! The `aerotail` command line: it parses the arguments, calls the lab ([`aerotail_lab::cli`]) and
//! prints. The paper's reproduction, scene runs, sweeps, URDF variants and inspection.

use aerotail_lab::cli;
use aerotail_lab::experiments::sweep::{Engines, SweepOptions};
use aerotail_lab::experiments::two_axis::StudyOptions;
use aerotail_lab::experiments::ParamSet;
use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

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
        #[arg(long, value_enum, default_value_t = Engines::Planar)]
        engine: Engines,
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
        #[arg(long, value_enum, default_value_t = Engines::Both)]
        engine: Engines,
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
    Urdf(aerotail_lab::cli::UrdfArgs),
    /// Graft one or two AeroTails onto a link of any URDF (the rest of the file is kept).
    Graft(aerotail_lab::cli::GraftArgs),
    /// Balance a robot with tails on its support (a point foot and two tails, or a line of two
    /// feet and one): summary.json, trajectory.csv and balance.png in --out.
    Balance(aerotail_lab::cli::BalanceArgs),
    /// Design a tail for a robot, a tilt and a motor: the best AeroTail and the best reaction
    /// wheel of the budget by electrical energy, on the planar model and checked in 3D
    /// (summary.json, report.md, candidates.csv, pareto.png in --out).
    Design(aerotail_lab::cli::DesignArgs),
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

/// `aerotail sweep`, with a progress bar on a terminal and plain lines every 5 s otherwise (CI,
/// Slurm logs).
fn sweep(scene: &Path, out: &Path, opts: &SweepOptions) -> Result<()> {
    use std::io::IsTerminal;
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
    let mut lines = Vec::new();
    let result = cli::sweep(scene, out, opts, &progress, &mut |l| {
        lines.push(l.to_owned())
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    for l in lines {
        println!("{l}");
    }
    result.map(|_| ())
}

fn real_main() -> Result<()> {
    let say = &mut |line: &str| println!("{line}");
    match Cli::parse().command {
        None => cli::main_job(say),
        Some(Command::Sweep {
            scene,
            out,
            jobs,
            shard,
            engine,
            set,
        }) => sweep(
            &scene,
            &out,
            &SweepOptions {
                engines: engine,
                set,
                jobs,
                shard,
            },
        ),
        Some(Command::Merge { dirs, out }) => cli::merge(&dirs, &out, say),
        Some(Command::TwoAxis {
            out,
            tilt_deg,
            tilts,
            azimuths,
            duration_s,
            pushes_s,
            trajectories,
        }) => {
            let defaults = StudyOptions::default();
            let study = StudyOptions {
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
            cli::two_axis(&out, &study, trajectories, say)
        }
        Some(Command::Paper { out, set }) => cli::paper(&out, set, say),
        Some(Command::Run {
            scene,
            engine,
            out,
            set,
            tail,
        }) => cli::run_scene(&scene, engine, &out, set, tail.as_deref(), say),
        Some(Command::Bench {
            scene,
            tail,
            runs,
            steps,
        }) => {
            let r = cli::bench(
                &scene,
                tail.as_deref(),
                runs as usize,
                steps.map(|s| s as usize),
            )?;
            println!(
                "scene={} steps={} runs={} dt_s={} solver_iterations={}",
                scene.display(),
                r.steps,
                r.runs,
                r.dt_s,
                r.solver_iterations
            );
            println!("us_per_step={:.3}", r.us_per_step);
            Ok(())
        }
        Some(Command::Balance(args)) => {
            let s = cli::balance::run(&args, &mut |line| println!("{line}"))?;
            if !s.balanced {
                std::process::exit(3);
            }
            Ok(())
        }
        Some(Command::Design(args)) => {
            let Some(s) = cli::design::run(&args, &mut |line| println!("{line}"))? else {
                return Ok(());
            };
            if !s.kinds.iter().any(|k| k.passed) {
                eprintln!("aerotail design: {}", s.verdict);
                for k in &s.kinds {
                    eprintln!("  {}: {}", k.kind.name(), k.answer);
                }
                std::process::exit(3);
            }
            Ok(())
        }
        Some(Command::Graft(args)) => {
            let text = cli::graft::run(&args, &mut |line| eprintln!("{line}"))?;
            if args.output.is_none() {
                emit(&text)?;
            }
            Ok(())
        }
        Some(Command::Urdf(args)) => {
            let text = cli::urdf::run(&args)?;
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
        }) => emit(&cli::inspect(
            &urdf,
            cli::InspectOptions {
                json,
                no_fuse,
                lenient_inertia,
            },
        )?),
    }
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
