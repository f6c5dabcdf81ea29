//! Sweeps at scale: every case of a scene (its `[grid]` × its `[sweep]` × its tails), on all
//! cores, sharded across machines, resumable, with outputs that merge byte for byte.
//!
//! Cases are numbered in one order that does not depend on the machine: grid points (the first
//! key slowest), then the `[sweep]` values, then the tails in name order. Shard `i/n` runs the
//! cases whose number is `i` modulo `n`. Each finished case is appended to `DIR/journal.jsonl` at
//! once, so a sweep killed part-way resumes where it stopped; when every case of the shard is
//! done, `cases.csv`, `cases.json` and `summary.json` are written from the rows sorted by number.
//! [`merge`] writes the same files from several shards' journals, so the merged output equals
//! the unsharded one byte for byte, whatever `--jobs` and `--shard` were.

use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{run_planar, run_rapier, Comparison, Metrics};
use crate::files::{header, num, write_atomic, CsvTable, Num};
use crate::scene::{Case, ParamSet, SceneError};

// A sweep's rows, here where the sweep's users look for them ([`super::row`] holds them).
pub use super::row::{CaseRow, EngineResult, Outcome};

/// Which engines a sweep (or `aerotail run`) runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Engines {
    /// The planar model only.
    Planar,
    /// rapier only (cases without a 3D robot are errors).
    Rapier,
    /// Both, and their differences (cases without a 3D robot run planar only).
    Both,
}

/// Error of a sweep as a whole (a failing case is a row, not an error).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// `--shard I/N` is not `0 <= I < N`.
    #[error("invalid shard {index}/{count}: expected I/N with 0 <= I < N")]
    Shard {
        /// I.
        index: usize,
        /// N.
        count: usize,
    },
    /// The output directory holds another sweep.
    #[error("{dir}: holds a sweep of {found}, not of {expected}: use another --out, or remove it")]
    OtherSweep {
        /// The directory.
        dir: PathBuf,
        /// What its `sweep.json` says.
        found: String,
        /// What this sweep is.
        expected: String,
    },
    /// Merging found cases missing or in conflict.
    #[error("merge: {0}")]
    Merge(String),
    /// A file cannot be read or written.
    #[error("{path}: cannot {operation}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// What was being done.
        operation: &'static str,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is not what a sweep writes.
    #[error("{path}: {message}")]
    Format {
        /// The path.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

fn io(path: &Path, operation: &'static str) -> impl FnOnce(std::io::Error) -> SweepError {
    let path = path.to_path_buf();
    move |source| SweepError::Io {
        path,
        operation,
        source,
    }
}

/// What a sweep is, written to `DIR/sweep.json`: a directory holds one sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The scene file, as given.
    pub scene: String,
    /// FNV-1a hash of the scene's text, hex.
    pub scene_hash: String,
    /// FNV-1a hash of everything a case's result depends on, hex: the scene's text, the
    /// crate's version, and the FNV-1a hash of every URDF its cases load (each once, whatever
    /// the grid: a sweep does not hold a generated robot's text per point) and of its meshes.
    /// A resumed sweep or a merge whose inputs changed is refused.
    pub inputs_hash: String,
    /// Each case's identity, by number: its tail and parameters ([`case_key`]). A journal row
    /// is taken only when its number is a case's and its key is that case's.
    pub case_keys: Vec<String>,
    /// The parameter set.
    pub set: ParamSet,
    /// The engines.
    pub engines: Engines,
    /// Cases in the whole sweep.
    pub cases: usize,
}

/// The best case of each engine: the balanced case with the least energy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Cases in all, and how many balanced, fell, did not settle, failed.
    pub counts: BTreeMap<String, usize>,
    /// The planar optimum.
    pub planar_optimum: Option<Optimum>,
    /// The 3D optimum.
    pub rapier_optimum: Option<Optimum>,
}

/// The case with the least energy among the balanced ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Optimum {
    /// Its number.
    pub index: usize,
    /// Its tail.
    pub tail: String,
    /// Its parameters.
    pub params: BTreeMap<String, f64>,
    /// Its energy `∫|τω2|dt`, J.
    pub energy_abs_j: f64,
    /// Its peak torque, N·m.
    pub peak_torque_nm: f64,
}

/// A sweep's options.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Engines to run.
    pub engines: Engines,
    /// Parameter set override.
    pub set: Option<ParamSet>,
    /// Threads (0: all cores).
    pub jobs: usize,
    /// `(i, n)`: run the cases numbered `i` modulo `n`.
    pub shard: (usize, usize),
}

/// One case to run: its number, its tail, its parameters, and what runs ([`JobKind`]).
struct Job {
    index: usize,
    tail: String,
    params: BTreeMap<String, f64>,
    kind: JobKind,
}

/// What a sweep's job runs.
enum JobKind {
    /// A case of the scene, on the sweep's engines.
    Case(Box<Case>),
    /// A `[design]` row: the design study of one kind ([`super::design::sweep_row`]).
    Design(crate::scene::DesignCase),
    /// A grid point that is not a valid scene: nothing runs, its row holds this error.
    Invalid(String),
}

fn fnv1a(text: &str) -> String {
    fnv1a_parts(&[text])
}

/// FNV-1a over several texts, each followed by a 0 byte (so `["ab", "c"]` ≠ `["a", "bc"]`).
fn fnv1a_bytes(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn fnv1a_parts(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for b in part.bytes().chain([0u8]) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// A case's identity: its tail and its parameters, as JSON.
pub fn case_key(tail: &str, params: &BTreeMap<String, f64>) -> String {
    serde_json::to_string(&(tail, params)).expect("keys serialise")
}

/// The longest error message a journal row may hold, bytes.
pub const MAX_ROW_ERROR_BYTES: usize = 64 * 1024;

/// Why a journal row cannot be one of this sweep's results, or `None` when it can.
fn row_problem(row: &CaseRow, m: &Manifest) -> Option<String> {
    let Some(key) = m.case_keys.get(row.index) else {
        return Some(format!(
            "case {} is not one of the sweep's {} cases",
            row.index, m.cases
        ));
    };
    if &case_key(&row.tail, &row.params) != key {
        return Some(format!(
            "case {} is {key} in the sweep, but the row is {}",
            row.index,
            case_key(&row.tail, &row.params)
        ));
    }
    if let Some(e) = &row.error {
        if e.len() > MAX_ROW_ERROR_BYTES {
            return Some(format!(
                "case {}: an error message of {} bytes (at most {MAX_ROW_ERROR_BYTES})",
                row.index,
                e.len()
            ));
        }
        if row.outcome != Outcome::Error && row.outcome != Outcome::Unfeasible {
            return Some(format!(
                "case {}: outcome `{}` with an error message",
                row.index,
                row.outcome.name()
            ));
        }
    }
    None
}

/// The journal's rows checked against the manifest, one per case: a row that is not the
/// case's, or two different rows for one case, is an error naming the line.
fn checked_rows(
    path: &Path,
    rows: Vec<CaseRow>,
    m: &Manifest,
) -> Result<BTreeMap<usize, CaseRow>, SweepError> {
    let mut out: BTreeMap<usize, CaseRow> = BTreeMap::new();
    for (line, r) in rows.into_iter().enumerate() {
        let bad = |message: String| SweepError::Format {
            path: path.to_path_buf(),
            message: format!("line {}: {message}", line + 1),
        };
        if let Some(p) = row_problem(&r, m) {
            return Err(bad(p));
        }
        match out.get(&r.index) {
            Some(old) if old != &r => {
                return Err(bad(format!(
                    "case {} has two different rows: the journal is not one sweep's",
                    r.index
                )))
            }
            _ => {
                out.insert(r.index, r);
            }
        }
    }
    Ok(out)
}

/// The files a sweep writes in its directory (and `merge` reads from a shard's).
const SWEEP_FILES: [&str; 5] = [
    "sweep.json",
    "journal.jsonl",
    "cases.csv",
    "cases.json",
    "summary.json",
];

/// Refuses a path that exists and is not a regular file (a symbolic link, a directory, a
/// FIFO, a device, a socket), before anything opens it: a sweep reads and writes only regular
/// files in its directory, and a FIFO with no writer would hang the read.
fn refuse_special(path: &Path) -> Result<(), SweepError> {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return Ok(());
    };
    let Some(what) = aerotail::files::special_kind(&meta.file_type()) else {
        return Ok(());
    };
    Err(SweepError::Format {
        path: path.to_path_buf(),
        message: format!(
            "is {what}, not a regular file: a sweep reads and writes only regular files in its \
             directory"
        ),
    })
}

/// [`refuse_special`] on each file a sweep keeps in `dir` (before it reads or writes them).
fn refuse_special_files(dir: &Path) -> Result<(), SweepError> {
    SWEEP_FILES
        .iter()
        .try_for_each(|f| refuse_special(&dir.join(f)))
}

/// A sweep before it runs: its grid, where each point's cases start in the sweep's numbering,
/// and its manifest. Planning makes every point once (a case's number and key depend on the
/// points before it: an invalid point is one error row) but keeps only the keys; the cases are
/// made again, one point at a time, when they run ([`Plan::cases`]).
struct Plan {
    grid: crate::scene::Grid,
    /// `starts[p]`: the number of point `p`'s first case; `starts[points]` is the sweep's cases.
    starts: Vec<usize>,
    manifest: Manifest,
    /// A case has no 3D robot (or is a `[design]` row).
    no_3d: bool,
    /// Every case is an invalid grid point: the first one's error.
    all_invalid: Option<String>,
    set_override: Option<ParamSet>,
}

/// Plans the sweep of the scene at `path` ([`Plan`]): the manifest's case keys and inputs.
fn plan(path: &Path, opts: &SweepOptions) -> Result<Plan, SweepError> {
    let text = crate::scene::read_text(path)?;
    let grid = crate::scene::Grid::parse(path, &text)?;
    let mut set = opts.set;
    let mut starts = Vec::with_capacity(grid.len() + 1);
    let mut case_keys = Vec::new();
    let mut no_3d = false;
    let (mut first_error, mut all_invalid) = (None, true);
    // Each URDF (its text's hash and its file) once, with the hashes of the meshes it names.
    let mut urdfs: BTreeMap<(String, String), Vec<String>> = BTreeMap::new();
    for p in 0..grid.len() {
        starts.push(case_keys.len());
        for job in point_jobs(grid.point(p), case_keys.len(), opts.set, &mut set) {
            if job.index == 0 {
                first_error = match &job.kind {
                    JobKind::Invalid(e) => Some(e.clone()),
                    JobKind::Case(_) | JobKind::Design(_) => None,
                };
            }
            all_invalid &= matches!(job.kind, JobKind::Invalid(_));
            no_3d |= match &job.kind {
                JobKind::Case(c) => c.rapier.is_none(),
                JobKind::Design(_) => true,
                JobKind::Invalid(_) => false,
            };
            let case = match &job.kind {
                JobKind::Case(c) => Some(c),
                JobKind::Design(_) | JobKind::Invalid(_) => None,
            };
            if let Some((xml, file)) = case.and_then(|c| c.rapier.as_ref()?.urdf()) {
                let key = (fnv1a(xml), file.to_string());
                if let std::collections::btree_map::Entry::Vacant(e) = urdfs.entry(key) {
                    e.insert(mesh_hashes(xml, file)?);
                }
            }
            case_keys.push(case_key(&job.tail, &job.params));
        }
    }
    starts.push(case_keys.len());
    // The inputs: the scene, the crate, and each URDF and its meshes (a changed mesh is
    // another sweep), in one order whatever the grid's.
    let mut parts = vec![text.as_str(), env!("CARGO_PKG_VERSION")];
    parts.extend(urdfs.keys().map(|(hash, _)| hash.as_str()));
    parts.extend(urdfs.values().flatten().map(String::as_str));
    let manifest = Manifest {
        scene: path.display().to_string(),
        scene_hash: fnv1a(&text),
        inputs_hash: fnv1a_parts(&parts),
        set: set.unwrap_or_default(),
        engines: opts.engines,
        cases: case_keys.len(),
        case_keys,
    };
    Ok(Plan {
        grid,
        starts,
        manifest,
        no_3d,
        all_invalid: first_error.filter(|_| all_invalid),
        set_override: opts.set,
    })
}

/// `path\0hash` of each mesh a URDF names (a URDF that does not parse names none: its cases
/// record the error).
fn mesh_hashes(xml: &str, file: &str) -> Result<Vec<String>, SweepError> {
    let Ok(doc) = aerotail::urdf::UrdfDocument::parse(xml, file) else {
        return Ok(vec![]);
    };
    let mut out = Vec::new();
    for m in aerotail::urdf::mesh_files(&doc, &aerotail::urdf::mesh_dir(file)) {
        let bytes = aerotail::files::read_bounded(&m, aerotail::urdf::MAX_MESH_BYTES)
            .map_err(io(&m, "read"))?;
        out.push(format!("{}\0{}", m.display(), fnv1a_bytes(&bytes)));
    }
    Ok(out)
}

impl Plan {
    /// The cases `wanted` picks, made point by point as the iterator is drawn: only the
    /// points that hold one are made, and a point's other cases are dropped at once.
    fn cases<'a>(
        &'a self,
        wanted: &'a (dyn Fn(usize) -> bool + Sync),
    ) -> impl Iterator<Item = Job> + Send + 'a {
        (0..self.grid.len())
            .filter(move |&p| (self.starts[p]..self.starts[p + 1]).any(wanted))
            .flat_map(move |p| {
                let mut set = None;
                point_jobs(
                    self.grid.point(p),
                    self.starts[p],
                    self.set_override,
                    &mut set,
                )
            })
            .filter(move |j| wanted(j.index))
    }
}

/// A grid point's cases, numbered from `first`: one per sweep value and tail, one per
/// `[design]` kind, or the point's error as one row. `set` takes the first valid point's
/// parameter set.
fn point_jobs(
    point: crate::scene::GridPoint,
    first: usize,
    set_override: Option<ParamSet>,
    set: &mut Option<ParamSet>,
) -> Vec<Job> {
    let mut jobs = Vec::new();
    let params: BTreeMap<String, f64> = point.values.iter().cloned().collect();
    if let Some(designs) = point.scene.as_ref().ok().and_then(|s| s.design_cases()) {
        push_designs(
            &mut jobs,
            first,
            designs.map_err(|e| e.to_string()),
            &params,
        );
        return jobs;
    }
    let cases = point.scene.and_then(|s| {
        set.get_or_insert(s.param_set(set_override));
        let sweep = s
            .content
            .sweep
            .as_ref()
            .map(|w| format!("sweep.{}", w.parameter.name()));
        s.cases(set_override)
            .map(|cs| (cs, sweep))
            .map_err(|e| e.to_string())
    });
    match cases {
        Ok((cases, sweep)) => {
            for case in cases {
                let mut params = params.clone();
                if let (Some(k), Some(v)) = (&sweep, case.sweep_value) {
                    params.insert(k.clone(), v);
                }
                jobs.push(Job {
                    index: first + jobs.len(),
                    tail: case.tail_name.clone(),
                    params,
                    kind: JobKind::Case(Box::new(case)),
                });
            }
        }
        Err(e) => jobs.push(Job {
            index: first,
            tail: String::new(),
            params,
            kind: JobKind::Invalid(e),
        }),
    }
    jobs
}

/// A `[design]` grid point's rows (one per kind), or its error as one row.
fn push_designs(
    jobs: &mut Vec<Job>,
    first: usize,
    designs: Result<Vec<crate::scene::DesignCase>, String>,
    params: &BTreeMap<String, f64>,
) {
    match designs {
        Ok(ds) => {
            for d in ds {
                jobs.push(Job {
                    index: first + jobs.len(),
                    tail: d.kind.clone(),
                    params: params.clone(),
                    kind: JobKind::Design(d),
                });
            }
        }
        Err(e) => jobs.push(Job {
            index: first,
            tail: String::new(),
            params: params.clone(),
            kind: JobKind::Invalid(e),
        }),
    }
}

/// Runs one case on the chosen engines.
fn run_job(job: &Job, engines: Engines) -> CaseRow {
    let mut row = CaseRow::new(job.index, &job.tail, &job.params);
    let case = match &job.kind {
        JobKind::Design(d) => return super::design::sweep_row(job.index, &job.params, d),
        JobKind::Invalid(e) => {
            row.error = Some(e.clone());
            return row;
        }
        JobKind::Case(c) => c,
    };
    let planar = match engines {
        Engines::Rapier => None,
        _ => match run_planar(case) {
            Ok(p) => Some(p),
            Err(e) => {
                row.error = Some(format!("planar: {e}"));
                return row;
            }
        },
    };
    let rapier = match (engines, run_rapier_if(case, engines)) {
        (_, None) if engines == Engines::Rapier => {
            row.error = Some("no 3D robot: add a [rapier] section (or a tail `urdf`)".into());
            return row;
        }
        (_, None) => None,
        (_, Some(Ok(r))) => Some(r),
        (_, Some(Err(e))) => {
            row.error = Some(format!("rapier: {e}"));
            return row;
        }
    };
    if let Some(p) = &planar {
        row.planar = Metrics::of(p).map(|m| EngineResult::of(&m, None));
    }
    if let Some(r) = &rapier {
        row.rapier = Metrics::of(&r.samples).map(|m| EngineResult::of(&m, r.fell_at_s));
    }
    if let (Some(p), Some(r)) = (&planar, &rapier) {
        if let Some(c) = Comparison::of(p, &r.samples) {
            row.rms_theta1_deg = Some(c.rms_theta1_deg);
            row.diff_energy_abs_j = Some(c.rapier.energy_abs_j - c.planar.energy_abs_j);
            row.diff_peak_torque_nm = Some(c.rapier.peak_torque_nm - c.planar.peak_torque_nm);
        }
    }
    let runs: Vec<&EngineResult> = row.planar.iter().chain(row.rapier.iter()).collect();
    row.outcome = if runs.is_empty() {
        row.error = Some("no samples".into());
        Outcome::Error
    } else if runs.iter().any(|r| r.fell_at_s.is_some()) {
        Outcome::Fell
    } else if runs.iter().all(|r| r.balanced()) {
        Outcome::Balanced
    } else {
        Outcome::Unsettled
    };
    row
}

fn run_rapier_if(
    case: &Case,
    engines: Engines,
) -> Option<Result<aerotail::robots::monopod::MonopodRun, aerotail::robots::monopod::RobotError>> {
    match engines {
        Engines::Planar => None,
        _ => run_rapier(case),
    }
}

/// Progress of a sweep: cases done (this shard), cases in the shard, seconds since the start.
pub type Progress<'a> = &'a (dyn Fn(usize, usize, f64) + Sync);

/// What [`run`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRun {
    /// Cases in the whole sweep.
    pub total: usize,
    /// Cases of this shard.
    pub shard_cases: usize,
    /// Of them, already in the journal (resumed).
    pub resumed: usize,
    /// Of them, run now.
    pub ran: usize,
    /// Seconds spent running.
    pub seconds: f64,
    /// This shard's rows, by number.
    pub rows: Vec<CaseRow>,
    /// Their summary.
    pub summary: Summary,
}

/// Runs shard `opts.shard` of the sweep of the scene at `scene` into `dir` (see the module
/// docs): resumes from `dir/journal.jsonl`, then writes `cases.csv`, `cases.json` and
/// `summary.json` for the shard's cases.
pub fn run(
    scene: &Path,
    dir: &Path,
    opts: &SweepOptions,
    progress: Progress,
) -> Result<SweepRun, SweepError> {
    let (index, count) = opts.shard;
    if count == 0 || index >= count {
        return Err(SweepError::Shard { index, count });
    }
    let plan = plan(scene, opts)?;
    let manifest = &plan.manifest;
    // What can only give error rows is refused before anything runs, as `run` refuses it.
    if opts.engines == Engines::Rapier && plan.no_3d {
        return Err(SweepError::Format {
            path: scene.to_path_buf(),
            message: "--engine rapier, but a case has no 3D robot: add a [rapier] section \
                      (or a tail `urdf`), or use --engine planar|both"
                .into(),
        });
    }
    if let Some(e) = &plan.all_invalid {
        return Err(SweepError::Format {
            path: scene.to_path_buf(),
            message: format!("no case of the grid is a valid scene; the first: {e}"),
        });
    }
    crate::files::create_dir(dir).map_err(io(dir, "create"))?;
    let manifest_path = dir.join("sweep.json");
    let journal_path = dir.join("journal.jsonl");
    if !holds_this_sweep(dir, manifest)? {
        write_json(&manifest_path, manifest)?;
    }
    let mut done = checked_rows(
        &journal_path,
        read_journal(&journal_path, manifest)?,
        manifest,
    )?;
    let total = manifest.cases;
    let mine = |i: usize| i % count == index;
    let shard_cases = total.saturating_sub(index).div_ceil(count);
    let resumed = done.keys().filter(|&&i| mine(i)).count();
    let pending = shard_cases - resumed;
    let journal = Mutex::new(
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&journal_path)
            .map_err(io(&journal_path, "open"))?,
    );
    let finished = AtomicUsize::new(resumed);
    let start = std::time::Instant::now();
    // More threads than cases only costs: at most one per pending case.
    let threads = match opts.jobs {
        0 => 0,
        n => n.min(pending.max(1)),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::Format {
            path: dir.to_path_buf(),
            message: format!("cannot start {} threads: {e}", opts.jobs),
        })?;
    progress(resumed, shard_cases, 0.0);
    // The shard's pending cases are made as the threads take them: a case is held while it
    // runs, not before.
    let wanted = |i: usize| mine(i) && !done.contains_key(&i);
    let cases = plan.cases(&wanted);
    let rows: Vec<Result<CaseRow, SweepError>> = pool.install(|| {
        cases
            .par_bridge()
            .map(|job| {
                let row = run_job(&job, opts.engines);
                let mut line = serde_json::to_string(&row).expect("rows serialise");
                line.push('\n');
                journal
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .write_all(line.as_bytes())
                    .map_err(io(&journal_path, "append to"))?;
                let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                progress(n, shard_cases, start.elapsed().as_secs_f64());
                Ok(row)
            })
            .collect()
    });
    for r in rows {
        let r = r?;
        done.insert(r.index, r);
    }
    let rows: Vec<CaseRow> = done.values().filter(|r| mine(r.index)).cloned().collect();
    let summary = write_outputs(dir, &rows, done.values())?;
    Ok(SweepRun {
        total,
        shard_cases,
        resumed,
        ran: pending,
        seconds: start.elapsed().as_secs_f64(),
        rows,
        summary,
    })
}

/// Whether `dir` already holds this sweep (`true`) or no sweep at all (`false`); another
/// sweep's manifest, a journal without its manifest (rows whose sweep is unknown) and a
/// journal symlink are errors. `sweep` and `merge` write into a directory only after this.
fn holds_this_sweep(dir: &Path, manifest: &Manifest) -> Result<bool, SweepError> {
    let manifest_path = dir.join("sweep.json");
    let journal_path = dir.join("journal.jsonl");
    refuse_special_files(dir)?;
    if manifest_path.exists() {
        let found = read_manifest(&manifest_path)?;
        if !same_sweep(&found, manifest) {
            return Err(SweepError::OtherSweep {
                dir: dir.to_path_buf(),
                found: describe(&found),
                expected: describe(manifest),
            });
        }
        Ok(true)
    } else if journal_path.exists() {
        Err(SweepError::Format {
            path: journal_path,
            message: "a journal without its sweep.json: these rows may be another sweep's; \
                      remove the journal or use another --out"
                .into(),
        })
    } else {
        Ok(false)
    }
}

/// Whether two manifests describe one sweep (the scene path may differ: a shard ran elsewhere).
fn same_sweep(a: &Manifest, b: &Manifest) -> bool {
    (&a.inputs_hash, a.set, a.engines, a.cases, &a.case_keys)
        == (&b.inputs_hash, b.set, b.engines, b.cases, &b.case_keys)
}

fn describe(m: &Manifest) -> String {
    format!(
        "{} (inputs hash {}, set {}, engines {:?}, {} cases)",
        m.scene,
        m.inputs_hash,
        m.set.name(),
        m.engines,
        m.cases
    )
}

fn read_manifest(path: &Path) -> Result<Manifest, SweepError> {
    let text = aerotail::files::read_text_bounded(path, crate::files::MAX_MANIFEST_BYTES)
        .map_err(io(path, "read"))?;
    serde_json::from_str(&text).map_err(|e| SweepError::Format {
        path: path.to_path_buf(),
        message: format!("not a sweep manifest: {e}"),
    })
}

/// The most bytes a journal row may take: its error (at most [`MAX_ROW_ERROR_BYTES`]) and
/// 64 KiB for the rest. A journal is read only up to this times the sweep's cases.
pub const MAX_ROW_BYTES: u64 = MAX_ROW_ERROR_BYTES as u64 + (64 << 10);

/// The journal's complete rows (a line cut short by a kill is dropped: its case runs again),
/// read no further than [`MAX_ROW_BYTES`] per case of `m` (a `/dev/zero` there is refused,
/// not read to the end).
fn read_journal(path: &Path, m: &Manifest) -> Result<Vec<CaseRow>, SweepError> {
    let limit = (m.cases as u64)
        .saturating_mul(MAX_ROW_BYTES)
        .saturating_add(1 << 20);
    let text = match aerotail::files::read_text_bounded(path, limit) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(vec![]),
        Err(e) => return Err(io(path, "read")(e)),
    };
    let complete = if text.ends_with('\n') {
        &text[..]
    } else {
        &text[..text.rfind('\n').map_or(0, |i| i + 1)]
    };
    complete
        .lines()
        .enumerate()
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| SweepError::Format {
                path: path.to_path_buf(),
                message: format!("line {}: not a sweep row: {e}", i + 1),
            })
        })
        .collect()
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), SweepError> {
    let mut text = serde_json::to_string_pretty(value).expect("sweep files serialise");
    text.push('\n');
    write_atomic(path, text.as_bytes()).map_err(io(path, "write"))
}

/// Writes `cases.csv`, `cases.json` and `summary.json` for `rows` (sorted by number), and the
/// journal sorted (every row the directory holds), and returns the summary.
fn write_outputs<'a>(
    dir: &Path,
    rows: &[CaseRow],
    journal_rows: impl Iterator<Item = &'a CaseRow>,
) -> Result<Summary, SweepError> {
    let summary = summarise(rows);
    write_json(&dir.join("cases.json"), &rows)?;
    write_json(&dir.join("summary.json"), &summary)?;
    let csv = dir.join("cases.csv");
    let table = cases_csv(rows).map_err(io(&csv, "write"))?;
    write_atomic(&csv, &table).map_err(io(&csv, "write"))?;
    let mut journal = String::new();
    for r in journal_rows {
        journal.push_str(&serde_json::to_string(r).expect("rows serialise"));
        journal.push('\n');
    }
    let j = dir.join("journal.jsonl");
    write_atomic(&j, journal.as_bytes()).map_err(io(&j, "write"))?;
    Ok(summary)
}

fn summarise(rows: &[CaseRow]) -> Summary {
    let mut counts = BTreeMap::new();
    counts.insert("cases".to_string(), rows.len());
    for r in rows {
        let k = serde_json::to_value(r.outcome).expect("outcome serialises");
        *counts
            .entry(k.as_str().unwrap_or("?").to_string())
            .or_insert(0) += 1;
    }
    let best = |pick: fn(&CaseRow) -> Option<&EngineResult>| {
        rows.iter()
            .filter_map(|r| pick(r).filter(|e| e.balanced()).map(|e| (r, e)))
            .min_by(|a, b| a.1.energy_abs_j.total_cmp(&b.1.energy_abs_j))
            .map(|(r, e)| Optimum {
                index: r.index,
                tail: r.tail.clone(),
                params: r.params.clone(),
                energy_abs_j: e.energy_abs_j,
                peak_torque_nm: e.peak_torque_nm,
            })
    };
    Summary {
        counts,
        planar_optimum: best(|r| r.planar.as_ref()),
        rapier_optimum: best(|r| r.rapier.as_ref()),
    }
}

/// The leading columns of a `cases.csv` row, before the parameters.
#[derive(Clone, Copy, Debug, Default, Serialize)]
struct CaseCsvHead<'a> {
    index: usize,
    tail: &'a str,
}

/// The columns of a `cases.csv` row after the parameters: each engine's results (empty when it
/// did not run), their differences and the error.
#[derive(Clone, Copy, Debug, Default, Serialize)]
struct CaseCsvTail<'a> {
    outcome: &'a str,
    planar_peak_torque_nm: Option<Num>,
    planar_peak_speed_rad_s: Option<Num>,
    planar_peak_tail_speed_rad_s: Option<Num>,
    planar_energy_abs_j: Option<Num>,
    planar_settle_time_s: Option<Num>,
    planar_final_error_deg: Option<Num>,
    planar_fell_at_s: Option<Num>,
    rapier_peak_torque_nm: Option<Num>,
    rapier_peak_speed_rad_s: Option<Num>,
    rapier_peak_tail_speed_rad_s: Option<Num>,
    rapier_energy_abs_j: Option<Num>,
    rapier_settle_time_s: Option<Num>,
    rapier_final_error_deg: Option<Num>,
    rapier_fell_at_s: Option<Num>,
    rms_theta1_deg: Option<Num>,
    diff_energy_abs_j: Option<Num>,
    diff_peak_torque_nm: Option<Num>,
    error: &'a str,
}

impl<'a> From<&'a CaseRow> for CaseCsvTail<'a> {
    fn from(r: &'a CaseRow) -> Self {
        let (p, q) = (r.planar.as_ref(), r.rapier.as_ref());
        Self {
            outcome: r.outcome.name(),
            planar_peak_torque_nm: p.map(|e| Num(e.peak_torque_nm)),
            planar_peak_speed_rad_s: p.map(|e| Num(e.peak_speed_rad_s)),
            planar_peak_tail_speed_rad_s: p.map(|e| Num(e.peak_tail_speed_rad_s)),
            planar_energy_abs_j: p.map(|e| Num(e.energy_abs_j)),
            planar_settle_time_s: p.and_then(|e| num(e.settle_time_s)),
            planar_final_error_deg: p.map(|e| Num(e.final_error_deg)),
            planar_fell_at_s: p.and_then(|e| num(e.fell_at_s)),
            rapier_peak_torque_nm: q.map(|e| Num(e.peak_torque_nm)),
            rapier_peak_speed_rad_s: q.map(|e| Num(e.peak_speed_rad_s)),
            rapier_peak_tail_speed_rad_s: q.map(|e| Num(e.peak_tail_speed_rad_s)),
            rapier_energy_abs_j: q.map(|e| Num(e.energy_abs_j)),
            rapier_settle_time_s: q.and_then(|e| num(e.settle_time_s)),
            rapier_final_error_deg: q.map(|e| Num(e.final_error_deg)),
            rapier_fell_at_s: q.and_then(|e| num(e.fell_at_s)),
            rms_theta1_deg: num(r.rms_theta1_deg),
            diff_energy_abs_j: num(r.diff_energy_abs_j),
            diff_peak_torque_nm: num(r.diff_peak_torque_nm),
            error: r.error.as_deref().unwrap_or_default(),
        }
    }
}

/// `cases.csv`: one row per case; the parameter columns are the union of every row's keys.
/// The columns before and after them are rows' fields ([`CaseCsvHead`], [`CaseCsvTail`]); the
/// parameters, named by the scene, are the one part of the header built at run time.
fn cases_csv(rows: &[CaseRow]) -> std::io::Result<Vec<u8>> {
    let keys: std::collections::BTreeSet<&String> =
        rows.iter().flat_map(|r| r.params.keys()).collect();
    let mut head = header::<CaseCsvHead>();
    head.extend(keys.iter().map(|k| k.to_string()));
    head.extend(header::<CaseCsvTail>());
    let mut table = CsvTable::new(&head);
    for r in rows {
        let params: Vec<Option<Num>> = keys
            .iter()
            .map(|k| num(r.params.get(*k).copied()))
            .collect();
        let head = CaseCsvHead {
            index: r.index,
            tail: &r.tail,
        };
        table.serialize(&(head, params, CaseCsvTail::from(r)))?;
    }
    Ok(table.into_bytes())
}

/// Merges the journals of sweep directories (shards of one sweep) into `out`: the same files,
/// byte for byte, as the unsharded sweep writes. Every case must be present exactly once (the
/// same row twice is allowed: a shard run twice).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Vec<CaseRow>, SweepError> {
    let mut manifest: Option<(Manifest, &PathBuf)> = None;
    let mut rows: BTreeMap<usize, (CaseRow, &PathBuf)> = BTreeMap::new();
    for d in dirs {
        // What a merge reads from each shard; the output's files are checked before writing.
        refuse_special(&d.join("sweep.json"))?;
        refuse_special(&d.join("journal.jsonl"))?;
        let m = read_manifest(&d.join("sweep.json"))?;
        if let Some((first, first_dir)) = &manifest {
            if !same_sweep(first, &m) {
                return Err(SweepError::Merge(format!(
                    "{} holds {}, but {} holds {}",
                    d.display(),
                    describe(&m),
                    first_dir.display(),
                    describe(first)
                )));
            }
        } else {
            manifest = Some((m.clone(), d));
        }
        let journal = d.join("journal.jsonl");
        // Each journal checked as resume checks it; then across the directories.
        for r in checked_rows(&journal, read_journal(&journal, &m)?, &m)?.into_values() {
            match rows.get(&r.index) {
                Some((old, other)) if old != &r => {
                    return Err(SweepError::Merge(format!(
                        "case {} differs between {} and {}",
                        r.index,
                        other.display(),
                        d.display()
                    )))
                }
                _ => {
                    rows.insert(r.index, (r, d));
                }
            }
        }
    }
    let (manifest, _) = manifest.ok_or_else(|| SweepError::Merge("no directories given".into()))?;
    let missing: Vec<usize> = (0..manifest.cases)
        .filter(|i| !rows.contains_key(i))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Merge(format!(
            "{} of {} cases missing (the first: {:?}): run the remaining shards",
            missing.len(),
            manifest.cases,
            &missing[..missing.len().min(5)]
        )));
    }
    // The output may be a fresh directory or this sweep's own; never another sweep's.
    let out_manifest = out.join("sweep.json");
    holds_this_sweep(out, &manifest)?;
    crate::files::create_dir(out).map_err(io(out, "create"))?;
    let rows: Vec<CaseRow> = rows.into_values().map(|(r, _)| r).collect();
    write_outputs(out, &rows, rows.iter())?;
    // The manifest last: a merge that failed part way leaves no sweep.json claiming its rows.
    write_json(&out_manifest, &manifest)?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tail name from a TOML key and an error message can hold commas, quotes and line
    /// breaks: `cases.csv` quotes them, and a CSV reader gets them back whole.
    #[test]
    fn cases_csv_quotes_names_and_messages() {
        let row = CaseRow {
            index: 3,
            tail: "long, \"light\" tail".into(),
            params: BTreeMap::from([("tails.a,b.mass_kg".into(), 0.25)]),
            outcome: Outcome::Error,
            planar: None,
            rapier: None,
            rms_theta1_deg: None,
            diff_energy_abs_j: Some(-1.5e-3),
            diff_peak_torque_nm: None,
            error: Some("line 1,\nline \"2\"".into()),
            design: None,
        };
        let bytes = cases_csv(std::slice::from_ref(&row)).unwrap();
        let mut reader = csv::Reader::from_reader(bytes.as_slice());
        let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
        let records: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
        assert_eq!(records.len(), 1);
        let get = |name: &str| {
            let i = header.iter().position(|h| h == name).unwrap();
            records[0][i].to_string()
        };
        assert_eq!(get("tail"), row.tail);
        assert_eq!(get("tails.a,b.mass_kg"), "0.25");
        assert_eq!(get("error"), "line 1,\nline \"2\"");
        assert_eq!(get("outcome"), "error");
        assert_eq!(get("diff_energy_abs_j").parse::<f64>().unwrap(), -1.5e-3);
        assert_eq!(get("planar_peak_torque_nm"), "");
        assert_eq!(records[0].len(), header.len());
        for o in [
            Outcome::Balanced,
            Outcome::Unsettled,
            Outcome::Fell,
            Outcome::Error,
        ] {
            assert_eq!(
                serde_json::to_value(o).unwrap(),
                o.name(),
                "cases.json and cases.csv agree"
            );
        }
    }
}
