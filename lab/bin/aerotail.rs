//! The `aerotail` command line: it parses the arguments, calls the lab ([`aerotail_lab::cli`]) and
//! prints. The paper's reproduction, scene runs, sweeps, URDF variants and inspection.

use aerotail_lab::cli::{self, EnginesArg, ParamSetArg};
use aerotail_lab::experiments::sweep::SweepOptions;
use aerotail_lab::experiments::two_axis::StudyOptions;
use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

/// AeroTail: aerodynamic tails on rapier and on the exact planar model.
///
/// With no command, runs the main job: the paper's experiments for both parameter sets,
/// written under out/, with a short table on stdout.
#[derive(Parser, Debug, Clone)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug, Clone)]
enum Command {
    /// Reproduce the paper's experiments: report.md, summary.json, CSVs and PNG figures.
    Paper {
        /// Output directory.
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        /// Parameter set.
        #[arg(long, value_enum, default_value_t = ParamSetArg::Reference)]
        set: ParamSetArg,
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
        #[arg(long, value_enum, default_value_t = EnginesArg::Planar)]
        engine: EnginesArg,
        /// Output directory.
        #[arg(long, default_value = "out/run")]
        out: PathBuf,
        /// Parameter set overriding the scene's.
        #[arg(long, value_enum)]
        set: Option<ParamSetArg>,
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
        #[arg(long, value_enum, default_value_t = EnginesArg::Both)]
        engine: EnginesArg,
        /// Parameter set overriding the scene's.
        #[arg(long, value_enum)]
        set: Option<ParamSetArg>,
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
    let code = match real_main() {
        Ok(code) => code,
        Err(e) => {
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
            EXIT_ERROR
        }
    };
    // Standard output that could not take the lines (`> /dev/full`) is a write error; a reader
    // that closed it early (`| head -1`) is not.
    let code = match stdout_failure() {
        Some(e) => {
            eprintln!("error: writing standard output: {e}");
            EXIT_ERROR
        }
        None => code,
    };
    std::process::exit(code);
}

/// Done, and balanced where the command balances (README: exit codes).
const EXIT_OK: i32 = 0;
/// An error: bad input, a blow-up, a write error.
const EXIT_ERROR: i32 = 1;
/// Ran, and not balanced, or no feasible design.
const EXIT_NOT_BALANCED: i32 = 3;

/// Standard output's first write error other than a closed pipe.
static STDOUT_ERROR: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);
/// Set once standard output failed (closed or full): later lines are dropped, the work goes on
/// (its files are its output too), and the exit code says what happened.
static STDOUT_DONE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Prints `text` to standard output. A closed pipe (`aerotail design ... | head -1`) ends the
/// printing quietly, as for any Unix filter; any other failure (`> /dev/full`) is kept for the
/// exit code ([`stdout_failure`]). Never a panic.
fn print_out(text: &str) {
    use std::io::Write as _;
    use std::sync::atomic::Ordering;
    if STDOUT_DONE.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        STDOUT_DONE.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            let mut first = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
            first.get_or_insert(e.to_string());
        }
    }
}

/// One line to standard output ([`print_out`]).
fn say(line: &str) {
    print_out(&format!("{line}\n"));
}

/// Why standard output failed, if it did for a reason other than a closed pipe.
fn stdout_failure() -> Option<String> {
    use std::io::Write as _;
    // Whatever is still buffered is written now, so its failure is seen.
    if !STDOUT_DONE.load(std::sync::atomic::Ordering::Relaxed) {
        if let Err(e) = std::io::stdout().lock().flush() {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                return Some(e.to_string());
            }
        }
    }
    STDOUT_ERROR
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .clone()
}

impl Command {
    /// The directory this command writes, the command's name and its inputs (its arguments but
    /// that directory, and a sweep's thread count, which changes no result): the record
    /// [`aerotail_lab::files::claim_dir`] keeps, so that one directory holds one command's
    /// output from one set of inputs.
    fn output_dir(&self) -> Option<(PathBuf, &'static str, String)> {
        let mut blank = self.clone();
        let (dir, name) = match &mut blank {
            Command::Paper { out, .. } => (std::mem::take(out), "paper"),
            Command::TwoAxis { out, .. } => (std::mem::take(out), "two-axis"),
            Command::Run { out, .. } => (std::mem::take(out), "run"),
            Command::Sweep { out, jobs, .. } => {
                *jobs = 0;
                (std::mem::take(out), "sweep")
            }
            Command::Merge { out, .. } => (std::mem::take(out), "merge"),
            Command::Balance(a) => (std::mem::take(&mut a.out), "balance"),
            // Without `--out` (`--list-motors`, `--list-materials`): a table, no directory.
            Command::Design(a) => (a.out.take()?, "design"),
            Command::Bench { .. }
            | Command::Urdf(_)
            | Command::Graft(_)
            | Command::Inspect { .. } => return None,
        };
        Some((dir, name, format!("{blank:?}")))
    }
}

/// The directories the main job writes, each as the command that writes the same files would
/// claim it (`out/paper` is `aerotail paper`'s, `out/two_axis` is `aerotail two-axis`'s).
fn main_job_dirs() -> Result<Vec<(PathBuf, &'static str, String)>> {
    use anyhow::Context as _;
    let mut dirs = Vec::new();
    for args in [
        &["paper"][..],
        &[
            "paper",
            "--out",
            "out/paper-as-printed",
            "--set",
            "as-printed",
        ][..],
        &["two-axis"][..],
    ] {
        let cli = Cli::try_parse_from(std::iter::once("aerotail").chain(args.iter().copied()))
            .context("the main job's own command line")?;
        dirs.extend(cli.command.as_ref().and_then(Command::output_dir));
    }
    dirs.push((PathBuf::from("out/rapier"), "main job", String::new()));
    Ok(dirs)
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
        say(&l);
    }
    result.map(|_| ())
}

fn real_main() -> Result<i32> {
    let command = Cli::parse().command;
    let claimed = match command.as_ref().and_then(Command::output_dir) {
        Some(claim) => vec![claim],
        None if command.is_none() => main_job_dirs()?,
        None => Vec::new(),
    };
    for (dir, name, inputs) in &claimed {
        aerotail_lab::files::claim_dir(dir, name, inputs)?;
    }
    let result = run_command(command);
    // Whatever the command made is its output: complete when it ran to its end (balanced or
    // not), so that other inputs are refused there; not when it failed, so that a mistyped
    // flag does not lock the directory.
    for (dir, name, inputs) in &claimed {
        let recorded = aerotail_lab::files::finish_dir(dir, name, inputs, result.is_ok());
        if result.is_ok() {
            recorded?;
        }
    }
    result
}

/// Runs the parsed command: its exit code (0 or 3), or its error.
fn run_command(command: Option<Command>) -> Result<i32> {
    let say = &mut |line: &str| say(line);
    let done = |r: Result<()>| r.map(|()| EXIT_OK);
    match command {
        None => done(cli::main_job(say)),
        Some(Command::Sweep {
            scene,
            out,
            jobs,
            shard,
            engine,
            set,
        }) => done(sweep(
            &scene,
            &out,
            &SweepOptions {
                engines: engine.into(),
                set: set.map(Into::into),
                jobs,
                shard,
            },
        )),
        Some(Command::Merge { dirs, out }) => done(cli::merge(&dirs, &out, say)),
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
            done(cli::two_axis(&out, &study, trajectories, say))
        }
        Some(Command::Paper { out, set }) => done(cli::paper(&out, set.into(), say)),
        Some(Command::Run {
            scene,
            engine,
            out,
            set,
            tail,
        }) => Ok(
            match cli::run_scene(
                &scene,
                engine.into(),
                &out,
                set.map(Into::into),
                tail.as_deref(),
                say,
            )? {
                true => EXIT_OK,
                false => EXIT_NOT_BALANCED,
            },
        ),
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
            say(&format!(
                "scene={} steps={} runs={} dt_s={} solver_iterations={}",
                scene.display(),
                r.steps,
                r.runs,
                r.dt_s,
                r.solver_iterations
            ));
            say(&format!("us_per_step={:.3}", r.us_per_step));
            Ok(EXIT_OK)
        }
        Some(Command::Balance(args)) => {
            let s = cli::balance::run(&args, say)?;
            // A blow-up is an error (its rows are written, the summary names it), not a fall.
            if let Some(e) = &s.error {
                anyhow::bail!(
                    "3D run: {e} (the rows before it are in {})",
                    args.out.join("trajectory.csv").display()
                );
            }
            Ok(if s.balanced {
                EXIT_OK
            } else {
                EXIT_NOT_BALANCED
            })
        }
        Some(Command::Design(args)) => {
            let Some(s) = cli::design::run(&args, say)? else {
                return Ok(EXIT_OK);
            };
            if !s.kinds.iter().any(|k| k.passed) {
                eprintln!("aerotail design: {}", s.verdict);
                for k in &s.kinds {
                    eprintln!("  {}: {}", k.kind.name(), k.answer);
                }
                return Ok(EXIT_NOT_BALANCED);
            }
            Ok(EXIT_OK)
        }
        Some(Command::Graft(args)) => {
            let text = cli::graft::run(&args, &mut |line| eprintln!("{line}"))?;
            if args.output.is_none() {
                print_out(&text);
            }
            Ok(EXIT_OK)
        }
        Some(Command::Urdf(args)) => {
            let text = cli::urdf::run(&args)?;
            if args.output.is_none() {
                print_out(&text);
            }
            Ok(EXIT_OK)
        }
        Some(Command::Inspect {
            urdf,
            json,
            no_fuse,
            lenient_inertia,
        }) => {
            print_out(&cli::inspect(
                &urdf,
                cli::InspectOptions {
                    json,
                    no_fuse,
                    lenient_inertia,
                },
            )?);
            Ok(EXIT_OK)
        }
    }
}
