//! Any robot with tails on its support from a scene file (`[balance]`): the A1 scene reads,
//! bad keys are refused on their key, `run` writes `BalanceSim`'s own run seen from its tail,
//! and a sweep of it shards and merges byte for byte.

use std::path::{Path, PathBuf};

use aerotail::robots::balance::{BalanceOptions, BalanceSim, Support};
use aerotail_lab::experiments::sweep::{self, Engines, Outcome, SweepOptions};
use aerotail_lab::scene::{self, RapierSetup};

mod common;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const A1_SCENE: &str = "scenes/rapier/balance_a1_diagonal.toml";

/// The A1 scene's text with its URDF path absolute (for a scene file written elsewhere), its
/// run `duration_s` long and its `[grid]` replaced by `grid` (empty: none).
fn a1_text(duration_s: f64, grid: &str) -> String {
    let text = std::fs::read_to_string(repo().join(A1_SCENE)).unwrap();
    let (head, _) = text.split_once("\n[grid]\n").unwrap();
    let urdf = repo().join("scenes/rapier/robots/a1_tail.urdf");
    head.replace(
        "urdf = \"robots/a1_tail.urdf\"",
        &format!("urdf = {:?}", urdf.display().to_string()),
    )
    .replace("duration_s = 5.0", &format!("duration_s = {duration_s}"))
        + "\n"
        + grid
}

/// The A1 pose of the scene: FL and RR (the support) under the hips, FR and RL folded up.
fn a1_joints() -> Vec<(String, f64)> {
    let mut joints = Vec::new();
    for (legs, thigh, calf) in [(["FL", "RR"], 0.5, -1.0), (["FR", "RL"], 1.2, -2.6)] {
        for l in legs {
            joints.push((format!("{l}_thigh_joint"), thigh));
            joints.push((format!("{l}_calf_joint"), calf));
        }
    }
    joints.sort_by(|a, b| a.0.cmp(&b.0));
    joints
}

fn line() -> Support {
    Support::Line("FL_foot".into(), "RR_foot".into())
}

/// The scene file reads: three grid points, each one case of A1 on its FL-RR line at that
/// tilt, with the scene's step and pose, the tail's planar twin starting from the tilt.
#[test]
fn the_a1_scene_reads_into_one_line_case_per_tilt() {
    let points = scene::load_grid(&repo().join(A1_SCENE)).unwrap();
    assert_eq!(points.len(), 3);
    for (p, tilt) in points.iter().zip([5.0, 10.0, 15.0]) {
        assert_eq!(p.values, vec![("balance.tilt_deg".to_string(), tilt)]);
        let cases = p.scene.as_ref().unwrap().cases(None).unwrap();
        assert_eq!(cases.len(), 1);
        let c = &cases[0];
        let Some(RapierSetup::Balance(b)) = &c.rapier else {
            panic!("not a balance case: {:?}", c.rapier)
        };
        assert_eq!(b.support, line());
        assert_eq!(b.twin_axis, 0);
        assert_eq!(c.tail_name, "aerotail_pitch_joint");
        assert!(
            b.urdf_file.ends_with("robots/a1_tail.urdf"),
            "{}",
            b.urdf_file
        );
        let want = BalanceOptions {
            tilt_deg: tilt,
            dt_s: 1e-3,
            joint_positions: a1_joints(),
            ..Default::default()
        };
        assert_eq!(b.options, want);
        assert_eq!(c.duration_s, 5.0);
        assert!((b.push_n_s - 0.05 * 13.941).abs() < 1e-9, "{}", b.push_n_s);
        // The twin starts from the line's tilt (the error on its one axis).
        let start = (c.initial.theta1 - std::f64::consts::PI).to_degrees();
        assert!((start - tilt).abs() < 1e-3, "{start} against {tilt}");
    }
}

fn scene_error(text: &str) -> String {
    let file = repo().join("scenes/rapier/bad_balance.toml");
    match scene::parse(&file, text).and_then(|s| s.cases(None)) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Unknown keys are refused at parse, with the file, the key and the keys expected; values and
/// what the runner refuses on the key they came from; the sections a balance scene replaces,
/// and a grid key it does not have, before anything runs.
#[test]
fn bad_balance_keys_are_refused_naming_file_and_key() {
    let good = a1_text(2.0, "");
    let e = scene_error(&good.replace("tilt_deg = 10", "tilt_dge = 10"));
    assert!(
        e.contains("bad_balance.toml:")
            && e.contains("key `balance.tilt_dge`")
            && e.contains("expected one of `urdf`")
            && e.contains("`tilt_deg`"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    for (edit, key, says) in [
        (
            ("tilt_deg = 10", "tilt_deg = 95"),
            "balance.tilt_deg",
            "(-90, 90)",
        ),
        (
            ("tilt_deg = 10", "tilt_deg = 10\nheld = \"loose\""),
            "balance.held",
            "fused",
        ),
        (("dt_s = 1e-3", "dt_s = 0"), "balance.dt_s", "> 0"),
        (
            ("tilt_deg = 10", "tilt_deg = 10\nazimuth_deg = 30"),
            "balance.azimuth_deg",
            "0",
        ),
        (
            ("tilt_deg = 10", "tilt_deg = 10\nmax_torque_nm = -1"),
            "balance.max_torque_nm",
            "> 0",
        ),
        (
            ("FL_foot,RR_foot", "FL_foot,RR_fot"),
            "balance.support",
            "RR_fot",
        ),
        (("FL_foot,RR_foot", "FL_foot"), "balance.tails", "two tails"),
        (
            ("FL_thigh_joint = 0.5", "FL_thigh_joint = 9.0"),
            "balance.joints",
            "limits",
        ),
        (
            ("FL_thigh_joint = 0.5", "FL_thigh_jont = 0.5"),
            "balance.joints",
            "FL_thigh_jont",
        ),
        (
            ("[balance]", "[run]\nduration_s = 1\ndt_s = 1e-3\n[balance]"),
            "run",
            "balance.duration_s",
        ),
    ] {
        let text = good.replace(edit.0, edit.1);
        assert_ne!(text, good, "{edit:?}");
        let e = scene_error(&text);
        assert!(
            e.contains("bad_balance.toml")
                && e.contains(&format!("key `{key}`"))
                && e.contains(says),
            "{edit:?}: {e}"
        );
    }
    let e = scene::parse_grid(
        &repo().join("scenes/rapier/bad_balance.toml"),
        &a1_text(2.0, "[grid]\n\"balance.tilt_dge\" = [5]\n"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("balance.tilt_dge"), "{e}");
}

fn csv_column(path: &Path, column: &str) -> Vec<f64> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let i = r
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == column)
        .unwrap();
    r.records()
        .map(|x| x.unwrap()[i].parse::<f64>().unwrap())
        .collect()
}

/// `aerotail run` of a 2 s A1 case: `rapier.csv` is `BalanceSim`'s run with the same options
/// seen from its tail, step for step (its θ1 − π the tilt, its torque the tail's: the same
/// numbers), beside the planar twin, the comparison and `aerotail balance`'s files.
#[test]
fn run_writes_the_balance_sims_own_run_seen_from_its_tail() {
    let dir = common::scratch("aerotail-balance-scene", "run");
    let file = dir.join("a1.toml");
    std::fs::write(&file, a1_text(2.0, "")).unwrap();
    let out = dir.join("out");
    let mut said = Vec::new();
    aerotail_lab::cli::run_scene(&file, Engines::Both, &out, None, None, &mut |l| {
        said.push(l.to_string())
    })
    .unwrap();
    for f in [
        "planar.csv",
        "rapier.csv",
        "compare.json",
        "compare.png",
        "summary.json",
        "trajectory.csv",
        "balance.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing; said {said:?}");
    }
    let direct = BalanceSim::from_urdf_file(
        &repo().join("scenes/rapier/robots/a1_tail.urdf"),
        line(),
        BalanceOptions {
            tilt_deg: 10.0,
            dt_s: 1e-3,
            joint_positions: a1_joints(),
            ..Default::default()
        },
    )
    .unwrap()
    .run(2.0)
    .unwrap();
    let last = direct.samples.last().unwrap();
    let theta1 = csv_column(&out.join("rapier.csv"), "theta1");
    let torque = csv_column(&out.join("rapier.csv"), "tau_motor");
    assert_eq!(theta1.len(), direct.samples.len());
    for (k, x) in direct.samples.iter().enumerate() {
        assert_eq!(
            theta1[k],
            std::f64::consts::PI + x.tilt_deg.to_radians(),
            "step {k}"
        );
        assert_eq!(torque[k], x.torque_nm[0], "step {k}");
    }
    let end = (theta1.last().unwrap() - std::f64::consts::PI).to_degrees();
    assert!(
        (end - last.tilt_deg).abs() < 1e-9,
        "{end} against {}",
        last.tilt_deg
    );
    assert_eq!(
        *csv_column(&out.join("trajectory.csv"), "tilt_deg")
            .last()
            .unwrap(),
        last.tilt_deg
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["final_tilt_deg"].as_f64().unwrap(), last.tilt_deg);
    assert_eq!(summary["support_kind"], "line");
    let cmp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    let rms = cmp["rms_theta1_deg"].as_f64().unwrap();
    eprintln!(
        "A1 from 10 deg, 2 s: end tilt {:.4} deg, rms against the twin {rms:.4} deg",
        last.tilt_deg
    );
    assert!(
        last.tilt_deg.abs() < 1.0 && rms < 1.0,
        "{} {rms}",
        last.tilt_deg
    );
}

const FILES: [&str; 5] = [
    "cases.csv",
    "cases.json",
    "summary.json",
    "journal.jsonl",
    "sweep.json",
];

fn read(dir: &Path, f: &str) -> Vec<u8> {
    std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", dir.display()))
}

/// A three-case sweep of the A1 scene (1 s runs): one row per tilt with both engines'
/// columns, and shards 0/2 and 1/2 merged are the unsharded sweep byte for byte.
#[test]
fn a_sharded_balance_sweep_merges_to_the_unsharded_bytes() {
    let dir = common::scratch("aerotail-balance-scene", "sweep");
    let file = dir.join("a1_sweep.toml");
    std::fs::write(
        &file,
        a1_text(1.0, "[grid]\n\"balance.tilt_deg\" = [5, 10, 15]\n"),
    )
    .unwrap();
    let opts = |jobs, shard| SweepOptions {
        engines: Engines::Both,
        set: None,
        jobs,
        shard,
    };
    let whole = dir.join("whole");
    let r = sweep::run(&file, &whole, &opts(2, (0, 1)), &|_, _, _| {}).unwrap();
    assert_eq!((r.total, r.ran), (3, 3));
    for (row, tilt) in r.rows.iter().zip([5.0, 10.0, 15.0]) {
        assert_eq!(row.params["balance.tilt_deg"], tilt);
        assert_eq!(row.tail, "aerotail_pitch_joint");
        assert!(
            matches!(row.outcome, Outcome::Balanced | Outcome::Unsettled),
            "{row:?}"
        );
        let (p, q) = (row.planar.as_ref().unwrap(), row.rapier.as_ref().unwrap());
        assert!(p.energy_abs_j > 0.0 && q.energy_abs_j > 0.0 && q.peak_torque_nm > 0.0);
        assert!(row.rms_theta1_deg.is_some() && row.diff_energy_abs_j.is_some());
    }
    let shards: Vec<PathBuf> = (0..2).map(|i| dir.join(format!("shard{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let r = sweep::run(&file, d, &opts(1, (i, 2)), &|_, _, _| {}).unwrap();
        assert!(r.rows.iter().all(|x| x.index % 2 == i));
    }
    let merged = dir.join("merged");
    sweep::merge(&shards, &merged).unwrap();
    for f in FILES {
        assert!(
            read(&whole, f) == read(&merged, f),
            "{f}: merged shards differ"
        );
    }
}

/// Issue 32 (items 2, 3, 7, 10, 17, 22): the run's steps, its pushes and its fall tilt are
/// refused on their keys before the robot runs, with short numbers: a step count past 1e7 from
/// a tiny `dt_s` or a long `pushes_s`, a `pushes_s` that gives no push, a push beyond the robot's
/// mass × 100 m/s (single precision's 1e38 was dropped without a word), a push impulse without
/// pushes, a fall tilt at or below the start (which "fell at t = 0"), and a joint given twice
/// (TOML refuses the second key).
#[test]
fn steps_pushes_and_fall_tilt_are_refused_on_their_keys() {
    let good = a1_text(2.0, "");
    let at = "tilt_deg = 10";
    for (edit, key, says) in [
        (
            (at, "tilt_deg = 10\nfall_tilt_deg = 5"),
            "balance.fall_tilt_deg",
            "balance.tilt_deg = 10",
        ),
        (
            (at, "tilt_deg = 10\nfall_tilt_deg = 10"),
            "balance.fall_tilt_deg",
            "above the start",
        ),
        (
            ("dt_s = 1e-3", "dt_s = 1e-300"),
            "balance.duration_s",
            "1e-300",
        ),
        (
            ("dt_s = 1e-3", "dt_s = 1e-9"),
            "balance.duration_s",
            "2.000e9",
        ),
        (
            (at, "tilt_deg = 10\npushes_s = 1e300"),
            "balance.pushes_s",
            "recorded steps",
        ),
        (
            (at, "tilt_deg = 10\npushes_s = 1e39"),
            "balance.pushes_s",
            "recorded steps",
        ),
        (
            (at, "tilt_deg = 10\npushes_s = 2"),
            "balance.pushes_s",
            "> 2",
        ),
        (
            (at, "tilt_deg = 10\npushes_s = 4\npush_n_s = 1e38"),
            "balance.push_n_s",
            "100 m/s",
        ),
        (
            (at, "tilt_deg = 10\npushes_s = 4\npush_n_s = 1e300"),
            "balance.push_n_s",
            "100 m/s",
        ),
        (
            (at, "tilt_deg = 10\npush_n_s = 1"),
            "balance.push_n_s",
            "balance.pushes_s",
        ),
        (
            (
                at,
                "tilt_deg = 10\npushes = [{ time_s = 1.0, impulse_n_s = [1e38, 1e38, 0.0] }]",
            ),
            "balance.pushes[0].impulse_n_s",
            "100 m/s",
        ),
    ] {
        let text = good.replace(edit.0, edit.1);
        assert_ne!(text, good, "{edit:?}");
        let e = scene_error(&text);
        assert!(
            e.contains("bad_balance.toml")
                && e.contains(&format!("key `{key}`"))
                && e.contains(says)
                && !e.contains("0000000000"),
            "{edit:?}: {e}"
        );
    }
    // A joint given twice: the second key is TOML's error, naming it.
    let e = scene_error(&good.replace(
        "FL_thigh_joint = 0.5",
        "FL_thigh_joint = 0.45\nFL_thigh_joint = 0.45",
    ));
    assert!(
        e.contains("FL_thigh_joint") && e.contains("duplicate"),
        "{e}"
    );
}
