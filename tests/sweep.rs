//! `aerotail sweep`: the same rows whatever the threads and shards, merged shards equal to the
//! unsharded output byte for byte, a killed sweep resumed with nothing lost or duplicated, and a
//! failing case recorded while the sweep goes on.

use aerotail_lab::experiments::sweep::{self, Engines, Outcome, SweepOptions};
use std::path::{Path, PathBuf};

const FILES: [&str; 5] = [
    "cases.csv",
    "cases.json",
    "summary.json",
    "journal.jsonl",
    "sweep.json",
];

mod common;
use common::Scratch;

fn temp(name: &str) -> Scratch {
    common::scratch("aerotail-sweep", name)
}

/// A 3 × 4 grid over the tail and the tilt, two tails, with a 3D robot generated from the
/// parameters: 24 cases, a few seconds in all.
fn grid_scene(dir: &Path, extra: &str) -> PathBuf {
    let f = dir.join("grid.toml");
    std::fs::write(
        &f,
        format!(
            r#"name = "grid"
[tails.aerotail]
kind = "mass-drag"
mass_kg = 0.0001
[tails.light]
kind = "mass-drag"
mass_kg = 0.0002
inducer_area_m2 = 3e-4
[run]
correction_deg = 30
duration_s = 3.0
dt_s = 2e-4
[rapier]
base = "pinned"
dt_s = 2e-3
[grid]
"tails.aerotail.half_length_m" = [0.03, 0.05, {extra}0.07]
"run.correction_deg" = [10, 20, 40, 60]
"#
        ),
    )
    .unwrap();
    f
}

fn opts(jobs: usize, shard: (usize, usize)) -> SweepOptions {
    SweepOptions {
        engines: Engines::Both,
        set: None,
        jobs,
        shard,
    }
}

fn read(dir: &Path, f: &str) -> Vec<u8> {
    std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", dir.display()))
}

#[test]
fn shards_and_threads_give_the_unsharded_output_byte_for_byte() {
    let root = temp("shards");
    let scene = grid_scene(&root, "");
    let whole = root.join("whole");
    let r = sweep::run(&scene, &whole, &opts(2, (0, 1)), &|_, _, _| {}).unwrap();
    assert_eq!((r.total, r.shard_cases, r.ran), (24, 24, 24));
    assert!(
        r.rows.iter().all(|x| x.outcome == Outcome::Balanced),
        "{:?}",
        r.rows
    );
    assert!(r
        .rows
        .iter()
        .all(|x| x.rms_theta1_deg.is_some() && x.rapier.is_some()));
    // One thread, and three shards merged: the same bytes.
    let single = root.join("single");
    sweep::run(&scene, &single, &opts(1, (0, 1)), &|_, _, _| {}).unwrap();
    let shards: Vec<PathBuf> = (0..3).map(|i| root.join(format!("shard{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let r = sweep::run(&scene, d, &opts(1, (i, 3)), &|_, _, _| {}).unwrap();
        assert_eq!(r.shard_cases, 8);
        assert!(r.rows.iter().all(|x| x.index % 3 == i));
    }
    let merged = root.join("merged");
    sweep::merge(&shards, &merged).unwrap();
    for f in FILES {
        assert!(
            read(&whole, f) == read(&single, f),
            "{f}: 1 thread differs from 2"
        );
        assert!(
            read(&whole, f) == read(&merged, f),
            "{f}: merged shards differ"
        );
    }
    // A shard missing is refused, naming the count.
    let e = sweep::merge(&shards[..2], &root.join("partial")).unwrap_err();
    assert!(e.to_string().contains("8 of 24 cases missing"), "{e}");
}

#[test]
fn a_killed_sweep_resumes_with_nothing_lost_or_duplicated() {
    let root = temp("resume");
    let scene = grid_scene(&root, "");
    let whole = root.join("whole");
    sweep::run(&scene, &whole, &opts(2, (0, 1)), &|_, _, _| {}).unwrap();
    // A sweep killed after 9 cases, in the middle of writing the 10th line.
    let killed = root.join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    std::fs::copy(whole.join("sweep.json"), killed.join("sweep.json")).unwrap();
    let journal = String::from_utf8(read(&whole, "journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    // Finished cases come in any order: take every other one.
    let mut cut: String = lines
        .iter()
        .step_by(2)
        .take(9)
        .map(|l| format!("{l}\n"))
        .collect();
    cut.push_str(&lines[1][..lines[1].len() / 2]);
    std::fs::write(killed.join("journal.jsonl"), cut).unwrap();
    let r = sweep::run(&scene, &killed, &opts(2, (0, 1)), &|_, _, _| {}).unwrap();
    assert_eq!((r.resumed, r.ran), (9, 15));
    for f in FILES {
        assert!(
            read(&whole, f) == read(&killed, f),
            "{f}: the resumed sweep differs"
        );
    }
    // Run again: everything is resumed, nothing runs.
    let again = sweep::run(&scene, &killed, &opts(2, (0, 1)), &|_, _, _| {}).unwrap();
    assert_eq!((again.resumed, again.ran), (24, 0));
    // Another scene into the same directory is refused.
    let other = grid_scene(&root.join("other").tap_mkdir(), "0.09, ");
    let e = sweep::run(&other, &killed, &opts(2, (0, 1)), &|_, _, _| {}).unwrap_err();
    assert!(e.to_string().contains("holds a sweep of"), "{e}");
}

trait TapMkdir {
    fn tap_mkdir(self) -> Self;
}

impl TapMkdir for PathBuf {
    fn tap_mkdir(self) -> Self {
        std::fs::create_dir_all(&self).unwrap();
        self
    }
}

#[test]
fn a_failing_case_is_recorded_and_the_sweep_goes_on() {
    let root = temp("failing");
    // A negative length at one grid point: that point's cases fail, the others run.
    let scene = grid_scene(&root, "-0.05, ");
    let out = root.join("out");
    let r = sweep::run(&scene, &out, &opts(2, (0, 1)), &|_, _, _| {}).unwrap();
    let failed: Vec<_> = r
        .rows
        .iter()
        .filter(|x| x.outcome == Outcome::Error)
        .collect();
    assert_eq!(failed.len(), 4, "one grid value × 4 tilts");
    assert!(failed
        .iter()
        .all(|x| x.error.as_deref().unwrap().contains("half_length_m")));
    assert_eq!(
        r.rows
            .iter()
            .filter(|x| x.outcome == Outcome::Balanced)
            .count(),
        24
    );
    let csv = String::from_utf8(read(&out, "cases.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 28);
    assert!(csv.lines().nth(1).unwrap().starts_with("0,"));
}

/// A change to a journal row's JSON.
type Edit = Box<dyn Fn(&mut serde_json::Value)>;

/// Rewrites line `n` of `dir/journal.jsonl` with `edit` applied to its JSON.
fn edit_row(dir: &Path, n: usize, edit: impl Fn(&mut serde_json::Value)) {
    let text = String::from_utf8(read(dir, "journal.jsonl")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut v: serde_json::Value = serde_json::from_str(&lines[n]).unwrap();
    edit(&mut v);
    lines[n] = v.to_string();
    std::fs::write(dir.join("journal.jsonl"), lines.join("\n") + "\n").unwrap();
}

fn copy_sweep(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for f in FILES {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
}

/// A sweep never takes a row that is not its own: resume and merge refuse, with the line and
/// the case, a row whose tail or parameters are another case's, a row numbered past the sweep,
/// two different rows for one case, an oversized error message, an error on a balanced row,
/// and rows whose manifest is gone. Neither follows a journal symlink; merge never writes over
/// another sweep and leaves no manifest when it fails.
#[test]
fn forged_or_foreign_journal_rows_are_refused() {
    let root = temp("forged");
    let scene = grid_scene(&root, "");
    let whole = root.join("whole");
    sweep::run(&scene, &whole, &opts(2, (0, 1)), &|_, _, _| {}).unwrap();
    let resume = |dir: &Path| sweep::run(&scene, dir, &opts(2, (0, 1)), &|_, _, _| {});
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "tail",
            Box::new(|v| v["tail"] = "rw".into()),
            "but the row is",
        ),
        (
            "params",
            Box::new(|v| v["params"]["run.correction_deg"] = 77.0.into()),
            "but the row is",
        ),
        (
            "index",
            Box::new(|v| v["index"] = 57.into()),
            "not one of the sweep's 24 cases",
        ),
        (
            "error",
            Box::new(|v| v["error"] = "x".repeat(100_000).into()),
            "an error message of 100000 bytes",
        ),
        (
            "balanced-error",
            Box::new(|v| v["error"] = "made up".into()),
            "with an error message",
        ),
    ];
    for (name, edit, expect) in &cases {
        let d = root.join(format!("bad-{name}"));
        copy_sweep(&whole, &d);
        edit_row(&d, 3, edit);
        let e = resume(&d).unwrap_err().to_string();
        assert!(
            e.contains("journal.jsonl: line 4") && e.contains(expect),
            "{name}: {e}"
        );
        let e = sweep::merge(
            std::slice::from_ref(&d),
            &root.join(format!("merged-{name}")),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("line 4") && e.contains(expect),
            "{name}: merge: {e}"
        );
        assert!(!root.join(format!("merged-{name}/sweep.json")).exists());
    }
    // Two different rows for one case: resume refuses, as merge does.
    let d = root.join("twice");
    copy_sweep(&whole, &d);
    let mut text = String::from_utf8(read(&d, "journal.jsonl")).unwrap();
    let first = text.lines().next().unwrap().to_string();
    let mut v: serde_json::Value = serde_json::from_str(&first).unwrap();
    v["planar"]["energy_abs_j"] = 123.0.into();
    text.push_str(&format!("{v}\n"));
    std::fs::write(d.join("journal.jsonl"), text).unwrap();
    let e = resume(&d).unwrap_err().to_string();
    assert!(e.contains("has two different rows"), "{e}");
    // Rows without their manifest are not taken for this sweep.
    let d = root.join("no-manifest");
    copy_sweep(&whole, &d);
    std::fs::remove_file(d.join("sweep.json")).unwrap();
    let e = resume(&d).unwrap_err().to_string();
    assert!(e.contains("without its sweep.json"), "{e}");
    // A journal that is a symlink is not followed.
    let d = root.join("link");
    std::fs::create_dir_all(&d).unwrap();
    let outside = root.join("outside.txt");
    std::fs::write(&outside, "keep\n").unwrap();
    std::os::unix::fs::symlink(&outside, d.join("journal.jsonl")).unwrap();
    let e = resume(&d).unwrap_err().to_string();
    assert!(e.contains("symbolic link"), "{e}");
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep\n");
    // Merge does not read through one either (it read the link's target as the journal).
    let d = root.join("link-merge");
    copy_sweep(&whole, &d);
    std::fs::remove_file(d.join("journal.jsonl")).unwrap();
    std::os::unix::fs::symlink(whole.join("journal.jsonl"), d.join("journal.jsonl")).unwrap();
    let e = sweep::merge(std::slice::from_ref(&d), &root.join("link-merged"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("symbolic link"), "{e}");
    // Merge into another sweep's directory is refused, and leaves it as it was.
    let other_scene = grid_scene(&root.join("other").tap_mkdir(), "0.09, ");
    let other = root.join("other-sweep");
    sweep::run(&other_scene, &other, &opts(2, (0, 1)), &|_, _, _| {}).unwrap();
    let before = read(&other, "journal.jsonl");
    let e = sweep::merge(std::slice::from_ref(&whole), &other)
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds a sweep of"), "{e}");
    assert_eq!(read(&other, "journal.jsonl"), before);
    // Merging into a fresh directory, or into the sweep's own, works.
    sweep::merge(std::slice::from_ref(&whole), &root.join("fresh")).unwrap();
    assert_eq!(
        read(&root.join("fresh"), "cases.csv"),
        read(&whole, "cases.csv")
    );
}

/// The manifest covers what a case's result depends on: a URDF the scene names, changed after
/// the sweep, makes the resumed sweep refuse the directory instead of keeping the old robot's
/// rows.
#[test]
fn a_changed_urdf_is_another_sweep() {
    let root = temp("urdf-changed");
    let urdf = root.join("robot.urdf");
    let original = include_str!("../urdf/monopod_aerotail.urdf");
    std::fs::write(&urdf, original).unwrap();
    let scene = root.join("s.toml");
    std::fs::write(
        &scene,
        "name = \"u\"\n[tails.aerotail]\nkind = \"mass-drag\"\nurdf = \"robot.urdf\"\n\
         [run]\ncorrection_deg = 20\nduration_s = 0.5\ndt_s = 1e-3\n\
         [rapier]\nbase = \"pinned\"\ndt_s = 1e-3\n[grid]\n\"run.correction_deg\" = [10, 20]\n",
    )
    .unwrap();
    let out = root.join("out");
    sweep::run(&scene, &out, &opts(1, (0, 1)), &|_, _, _| {}).unwrap();
    std::fs::write(
        &urdf,
        original.replace("<mass value=\"0.02\"/>", "<mass value=\"0.03\"/>"),
    )
    .unwrap();
    let e = sweep::run(&scene, &out, &opts(1, (0, 1)), &|_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds a sweep of"), "{e}");
    // A mesh the URDF names is an input too: the same files resume, a changed mesh is another
    // sweep's.
    let tet = |s: f32| {
        let v = [[0.0, 0.0, 0.0], [s, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, s]];
        let mut t = String::from("solid t\n");
        for f in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
            t += "facet normal 0 0 0\nouter loop\n";
            for k in f {
                t += &format!("vertex {} {} {}\n", v[k][0], v[k][1], v[k][2]);
            }
            t += "endloop\nendfacet\n";
        }
        t + "endsolid t\n"
    };
    std::fs::write(root.join("m.stl"), tet(0.01)).unwrap();
    let with_mesh = original.replacen(
        "<link name=\"body\">",
        "<link name=\"body\"><collision><geometry><mesh filename=\"m.stl\"/></geometry></collision>",
        1,
    );
    assert_ne!(with_mesh, original);
    std::fs::write(&urdf, &with_mesh).unwrap();
    let out = root.join("out-mesh");
    sweep::run(&scene, &out, &opts(1, (0, 1)), &|_, _, _| {}).unwrap();
    let again = sweep::run(&scene, &out, &opts(1, (0, 1)), &|_, _, _| {}).unwrap();
    assert_eq!(again.resumed, 2);
    std::fs::write(root.join("m.stl"), tet(0.02)).unwrap();
    let e = sweep::run(&scene, &out, &opts(1, (0, 1)), &|_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds a sweep of"), "{e}");
}

/// `--jobs` far beyond the cases is capped at the cases: it neither fails to start the threads
/// nor spends seconds starting them.
#[test]
fn more_jobs_than_cases_are_capped() {
    let root = temp("jobs");
    let scene = grid_scene(&root, "");
    let t = std::time::Instant::now();
    let r = sweep::run(
        &scene,
        &root.join("out"),
        &opts(100_000, (0, 1)),
        &|_, _, _| {},
    )
    .unwrap();
    assert_eq!(r.ran, 24);
    eprintln!(
        "100000 jobs on 24 cases: {:.2} s",
        t.elapsed().as_secs_f64()
    );
}

/// Grids that could only give error rows are refused before the sweep starts, naming the key:
/// a key the scene does not have (a typo), a key naming a table, a key the `[sweep]` also sets,
/// a key of 100,000 parts, and `--engine rapier` on a scene without a 3D robot.
#[test]
fn grids_that_cannot_run_are_refused_before_they_start() {
    let root = temp("bad-grid");
    let base = "name = \"g\"\n[tails.aerotail]\nkind = \"mass-drag\"\nmass_kg = 0.0001\n[run]\ncorrection_deg = 30\nduration_s = 0.5\ndt_s = 1e-3\n";
    let cases = [
        (
            "\"tails.aerotail.half_lenght_m\" = [0.03, 0.05]",
            "",
            "grid.\"tails.aerotail.half_lenght_m\"",
        ),
        ("\"tails.aerotail\" = [1, 2]", "", "grid.\"tails.aerotail\""),
        (
            "\"run.correction_deg\" = [10, 20]",
            "[sweep]\nparameter = \"correction_deg\"\nvalues = [30, 40]\n",
            "the [sweep] does not set",
        ),
    ];
    for (i, (grid, sweep_table, expect)) in cases.iter().enumerate() {
        let f = root.join(format!("s{i}.toml"));
        std::fs::write(&f, format!("{base}{sweep_table}[grid]\n{grid}\n")).unwrap();
        let e = sweep::run(
            &f,
            &root.join(format!("out{i}")),
            &opts(1, (0, 1)),
            &|_, _, _| {},
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(expect), "{grid}: {e}");
        assert!(!root.join(format!("out{i}/journal.jsonl")).exists());
    }
    // rw_mass_pct sets every rw tail's mass: a grid on it would be silently overridden.
    let rw = "[tails.rw]\nkind = \"rw\"\nmass_kg = 0.01\n[run]\ncorrection_deg = 30\n\
              duration_s = 0.5\ndt_s = 1e-3\n[sweep]\nparameter = \"rw_mass_pct\"\n\
              values = [10, 50]\n[grid]\n\"tails.rw.mass_kg\" = [0.01, 0.02]\n";
    let e = aerotail_lab::scene::parse_grid(std::path::Path::new("rw.toml"), rw)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("grid.\"tails.rw.mass_kg\"") && e.contains("rw_mass_pct"),
        "{e}"
    );
    let deep = vec!["a"; 100_000].join(".");
    let f = root.join("deep.toml");
    std::fs::write(&f, format!("{base}[grid]\n\"{deep}\" = [1]\n")).unwrap();
    let e = sweep::run(&f, &root.join("deep"), &opts(1, (0, 1)), &|_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 8 parts"), "{e}");
    let f = root.join("planar-only.toml");
    std::fs::write(
        &f,
        format!("{base}[grid]\n\"run.correction_deg\" = [10, 20]\n"),
    )
    .unwrap();
    let rapier_only = SweepOptions {
        engines: Engines::Rapier,
        ..opts(1, (0, 1))
    };
    let e = sweep::run(&f, &root.join("r"), &rapier_only, &|_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("no 3D robot"), "{e}");
}

/// Two tails whose file-safe names collide (`a b` and `a_b`) each get their own figure.
#[test]
fn tails_with_colliding_file_names_keep_both_figures() {
    let root = temp("collide");
    let mut rows = vec![];
    for tail in ["a b", "a_b"] {
        for x in [1.0, 2.0, 3.0] {
            let mut params = std::collections::BTreeMap::new();
            params.insert("run.correction_deg".to_string(), x);
            rows.push(sweep::CaseRow {
                index: rows.len(),
                tail: tail.into(),
                params,
                outcome: Outcome::Error,
                planar: None,
                rapier: None,
                rms_theta1_deg: None,
                diff_energy_abs_j: None,
                diff_peak_torque_nm: None,
                error: Some("none".into()),
                design: None,
            });
        }
    }
    let files = aerotail_lab::report::write_sweep_plots(&root, &rows).unwrap();
    assert_eq!(files.len(), 2, "{files:?}");
    assert_ne!(files[0], files[1]);
    assert!(files.iter().all(|f| f.exists()), "{files:?}");
}

/// A small planar sweep: two grid points of one tail, half a second each.
fn small_scene(dir: &Path) -> PathBuf {
    let f = dir.join("small.toml");
    std::fs::write(
        &f,
        "name = \"small\"\n[tails.aerotail]\nkind = \"mass-drag\"\nmass_kg = 0.0001\n\
         [run]\ncorrection_deg = 30\nduration_s = 0.5\ndt_s = 1e-3\n\
         [grid]\n\"run.correction_deg\" = [10, 20]\n",
    )
    .unwrap();
    f
}

/// `f` on a thread, given `seconds` to return: a read that hangs fails the test instead.
fn within<T: Send + 'static>(seconds: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(std::time::Duration::from_secs(seconds))
        .unwrap_or_else(|_| panic!("still running after {seconds} s: it hangs"))
}

/// Puts a special file at a path.
type MakeSpecial = fn(&Path);

fn mkfifo(path: &Path) {
    let ok = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .unwrap()
        .success();
    assert!(ok, "mkfifo {}", path.display());
}

/// A FIFO or a directory where a sweep keeps a file (`journal.jsonl`, `sweep.json`,
/// `cases.csv`) is refused at once, naming the path and what it is: a resumed sweep, a merge
/// reading a shard, and a merge writing into a directory. (A FIFO with no writer made the
/// resume's read wait for ever.)
#[test]
fn special_files_in_a_sweep_directory_are_refused_at_once() {
    let root = temp("special");
    let scene = small_scene(&root);
    let whole = root.join("whole");
    sweep::run(&scene, &whole, &opts(1, (0, 1)), &|_, _, _| {}).unwrap();
    let specials: [(&str, &str, MakeSpecial); 5] = [
        ("journal.jsonl", "a FIFO", mkfifo),
        ("journal.jsonl", "a directory", |p| {
            std::fs::create_dir(p).unwrap()
        }),
        ("sweep.json", "a FIFO", mkfifo),
        ("sweep.json", "a directory", |p| {
            std::fs::create_dir(p).unwrap()
        }),
        ("cases.csv", "a FIFO", mkfifo),
    ];
    for (i, (file, what, make)) in specials.into_iter().enumerate() {
        let d = root.join(format!("d{i}"));
        copy_sweep(&whole, &d);
        std::fs::remove_file(d.join(file)).unwrap();
        make(&d.join(file));
        let expect = |e: String| {
            assert!(
                e.contains(&d.join(file).display().to_string()) && e.contains(what),
                "{file} as {what}: {e}"
            );
        };
        // Resumed.
        let (s, dd) = (scene.clone(), d.clone());
        let e = within(30, move || {
            sweep::run(&s, &dd, &opts(1, (0, 1)), &|_, _, _| {}).map(|_| ())
        });
        expect(e.unwrap_err().to_string());
        // Merged from (what a merge reads: the manifest and the journal), and merged into.
        if file != "cases.csv" {
            let dd = d.clone();
            let out = root.join(format!("merged{i}"));
            let e = within(30, move || sweep::merge(&[dd], &out).map(|_| ()));
            expect(e.unwrap_err().to_string());
        }
        let (w, dd) = (whole.clone(), d.clone());
        let e = within(30, move || sweep::merge(&[w], &dd).map(|_| ()));
        expect(e.unwrap_err().to_string());
        // Nothing replaced it.
        let kind = std::fs::symlink_metadata(d.join(file)).unwrap().file_type();
        assert!(!kind.is_file(), "{file} as {what} was replaced");
    }
}

/// A sweep holds the cases it runs, not the grid: a grid of 200,000 points that are all
/// invalid is refused, naming the first point's error, within a 1 GB address space (every
/// case resolved at once took 6.4 kB a point: 1.3 GB here, 6.4 GB for a million).
#[test]
fn a_large_invalid_grid_is_refused_without_holding_it() {
    let root = temp("large");
    let masses: Vec<String> = (1..=200).map(|i| format!("-{i}e-4")).collect();
    let tilts: Vec<String> = (0..1000)
        .map(|i| format!("{}", 10.0 + 0.01 * i as f64))
        .collect();
    let f = root.join("large.toml");
    std::fs::write(
        &f,
        format!(
            "name = \"large\"\n[tails.aerotail]\nkind = \"mass-drag\"\nmass_kg = 0.0001\n\
             [run]\ncorrection_deg = 30\nduration_s = 0.05\ndt_s = 1e-3\n[grid]\n\
             \"tails.aerotail.mass_kg\" = [{}]\n\"run.correction_deg\" = [{}]\n",
            masses.join(", "),
            tilts.join(", ")
        ),
    )
    .unwrap();
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 1048576 && exec \"$0\" sweep \"$1\" --out \"$2\" --jobs 1")
        .arg(env!("CARGO_BIN_EXE_aerotail"))
        .arg(&f)
        .arg(root.join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no case of the grid is a valid scene")
            && stderr.contains("tails.aerotail.mass_kg"),
        "{stderr}"
    );
    assert!(!root.join("out/journal.jsonl").exists());
}
