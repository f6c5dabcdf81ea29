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
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Engine {
    Planar,
    Rapier,
    Both,
}

fn main() {
    if let Err(e) = real_main() {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        None => main_job(),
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
    }
}

/// Runs `set` and the other set (the report shows both).
fn run_sets(set: ParamSet) -> Result<(paper::PaperRun, paper::PaperRun)> {
    let other = ParamSet::ALL.into_iter().find(|s| *s != set).unwrap_or(set);
    let (a, b) = rayon::join(|| paper::run(set), || paper::run(other));
    Ok((a?, b?))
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
    println!("done in {:.2} s", start.elapsed().as_secs_f64());
    Ok(())
}

fn run_scene(
    path: &std::path::Path,
    engine: Engine,
    out: &std::path::Path,
    set: Option<ParamSet>,
    tail: Option<&str>,
) -> Result<()> {
    let scene = aerotail::scene::load(path)?;
    let cases = scene.cases(set)?;
    let names: Vec<&str> = cases.iter().map(|c| c.tail_name.as_str()).collect();
    let case = match tail {
        Some(t) => cases.iter().find(|c| c.tail_name == t).with_context(|| {
            format!(
                "{}: no tail `{t}` (the scene has: {})",
                path.display(),
                names.join(", ")
            )
        })?,
        None if cases.len() == 1 => &cases[0],
        None => anyhow::bail!(
            "{}: the scene has {} cases (tails: {}); pick one with --tail NAME",
            path.display(),
            cases.len(),
            names.join(", ")
        ),
    };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    match engine {
        Engine::Planar => {
            let samples = case.run_planar();
            let file = out.join("planar.csv");
            report::write_trajectory_csv(&file, &samples, 1)?;
            println!("wrote {}", file.display());
            Ok(())
        }
        Engine::Rapier | Engine::Both => anyhow::bail!(
            "{}: the rapier engine is not wired into `run` yet",
            path.display()
        ),
    }
}
