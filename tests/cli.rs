//! The command line: files written, schema kept, bad input reported on one line without a panic.

use std::path::Path;
use std::process::Command;

fn aerotail() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aerotail"))
}

mod common;
use common::Scratch;

fn temp(name: &str) -> Scratch {
    common::scratch("aerotail-cli", name)
}

/// Runs the command, asserts that it succeeded (its stderr in the message, labelled `what`)
/// and returns its output.
fn succeeds(cmd: &mut Command, what: &str) -> std::process::Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn fails_with(args: &[&str], needles: &[&str]) {
    let out = aerotail().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` not in: {err}");
    }
}

#[test]
fn paper_writes_the_summary_schema_csvs_and_figures() {
    let dir = temp("paper");
    succeeds(
        aerotail()
            .args(["paper", "--out"])
            .arg(&dir)
            .args(["--set", "as-printed"]),
        "paper",
    );
    let summary = read_json(&dir.join("summary.json"));
    assert_eq!(summary["set"], "as-printed");
    for key in [
        "terminal_speed_rad_s",
        "t95_s",
        "duration_s",
        "aerotail_energy_abs_j",
        "rw_energy_abs_j",
    ] {
        assert!(summary["standalone"][key].is_number(), "standalone.{key}");
    }
    for tail in ["rw", "aerotail"] {
        for key in [
            "peak_torque_nm",
            "peak_speed_rad_s",
            "peak_tail_speed_rad_s",
            "energy_abs_j",
            "energy_signed_j",
            "settle_time_s",
            "final_error_deg",
        ] {
            assert!(
                summary["example"][tail][key].is_number(),
                "example.{tail}.{key}"
            );
        }
        assert!(summary["example"][tail]["overshoots_deg"].is_array());
    }
    for (test, keys) in [
        (
            "test1",
            &[
                "body_mass_kg",
                "rw_peak_torque_nm",
                "aerotail_peak_torque_nm",
                "mean_reduction_pct",
            ][..],
        ),
        (
            "test2",
            &[
                "correction_deg",
                "rw_peak_speed_rad_s",
                "aerotail_peak_speed_rad_s",
                "reduction_at_120_pct",
            ][..],
        ),
        (
            "test3",
            &[
                "rw_mass_pct",
                "rw_energy_abs_j",
                "rw_energy_signed_j",
                "aerotail_energy_abs_j",
                "aerotail_energy_signed_j",
                "crossing_pct_abs",
                "crossing_pct_signed",
            ][..],
        ),
        (
            "test4",
            &[
                "correction_deg",
                "rw_energy_abs_j",
                "rw_energy_signed_j",
                "aerotail_energy_abs_j",
                "aerotail_energy_signed_j",
            ][..],
        ),
    ] {
        for key in keys {
            assert!(summary[test].get(*key).is_some(), "{test}.{key}");
        }
    }
    for f in [
        "report.md",
        "fig4.csv",
        "fig5.csv",
        "example.csv",
        "test1.csv",
        "test2.csv",
        "test3.csv",
        "test4.csv",
    ] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 100, "{f}");
    }
    for f in ["fig4", "fig5", "fig6", "fig7a", "fig7b", "fig7c", "fig7d"] {
        let png = std::fs::read(dir.join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}.png");
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        report.contains("4.05 J")
            && report.contains("inconsistencies")
            && report.contains("`reference`")
    );
}

#[test]
fn run_writes_the_trajectory_columns() {
    let dir = temp("run");
    let scene = dir.join("one.toml");
    std::fs::write(
        &scene,
        "[tails.aerotail]\nkind = \"aerotail\"\n[run]\nduration_s = 0.5\ndt_s = 1e-3\n",
    )
    .unwrap();
    succeeds(
        aerotail().arg("run").arg(&scene).arg("--out").arg(&dir),
        "run",
    );
    let csv = std::fs::read_to_string(dir.join("planar.csv")).unwrap();
    assert!(csv.starts_with(
        "t,theta1,omega1,theta2,omega2,tail_speed,tau_motor,tau_aero,energy_abs,energy_signed\n"
    ));
    assert_eq!(csv.lines().count(), 502);
}

#[test]
fn bad_scenes_fail_on_one_line_naming_file_and_key() {
    let dir = temp("bad");
    let cases = [
        ("negative.toml", "[tails.rw]\nkind = \"rw\"\nmass_kg = -1\n[run]\nduration_s = 1\ndt_s = 1e-3\n", "tails.rw.mass_kg"),
        ("missing.toml", "[tails.rw]\nkind = \"rw\"\nmass_kg = 0.01\n[run]\nduration_s = 1\n", "dt_s"),
        ("unknown.toml", "[tails.rw]\nkind = \"rw\"\nmass_kg = 0.01\ncolour = 3\n[run]\nduration_s = 1\ndt_s = 1e-3\n", "colour"),
        ("type.toml", "[tails.rw]\nkind = \"rw\"\nmass_kg = \"heavy\"\n[run]\nduration_s = 1\ndt_s = 1e-3\n", "tails.rw.mass_kg"),
    ];
    for (name, text, key) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let p = path.to_str().unwrap();
        fails_with(&["run", p, "--out", dir.to_str().unwrap()], &[name, key]);
        let out = aerotail().args(["run", p]).output().unwrap();
        assert_eq!(
            String::from_utf8_lossy(&out.stderr).trim().lines().count(),
            1,
            "{name}"
        );
    }
    fails_with(
        &["run", "does/not/exist.toml"],
        &["does/not/exist.toml", "cannot read"],
    );
}

#[test]
fn bad_arguments_are_refused() {
    fails_with(
        &["paper", "--set", "best"],
        &["--set", "reference", "as-printed"],
    );
    fails_with(&["run"], &["SCENE"]);
    fails_with(&["frobnicate"], &["frobnicate"]);
    // A count of 0 is refused, not silently made 1; a negative flag value is a value.
    fails_with(
        &[
            "bench",
            "scenes/rapier/example_contact_aerotail.toml",
            "--runs",
            "0",
        ],
        &["--runs", "0"],
    );
    fails_with(&["urdf", "--tail-mass", "-0.01"], &["--tail-mass", "-0.01"]);
    // A fall limit that would turn fall detection off is refused, naming the key.
    let dir = temp("fall-tilt");
    for bad in ["nan", "-10.0"] {
        let text = std::fs::read_to_string("scenes/rapier/example_contact_aerotail.toml")
            .unwrap()
            .replace("../../urdf/", concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/"))
            .replace("[rapier]\n", &format!("[rapier]\nfall_tilt_deg = {bad}\n"));
        let path = dir.join(format!("fall_tilt_{}.toml", bad.replace('-', "m")));
        std::fs::write(&path, text).unwrap();
        let p = path.to_str().unwrap().to_string();
        fails_with(
            &[
                "run",
                &p,
                "--engine",
                "rapier",
                "--out",
                dir.to_str().unwrap(),
            ],
            &["rapier.fall_tilt_deg"],
        );
        std::fs::remove_file(&path).ok();
    }
    assert!(Path::new(env!("CARGO_BIN_EXE_aerotail")).exists());
}

#[test]
fn run_both_engines_writes_compare_json_and_the_overlay() {
    for scene in ["standalone_dragged_tail.toml", "example_pinned_rw.toml"] {
        let dir = temp(scene);
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes/rapier")
            .join(scene);
        succeeds(
            aerotail()
                .arg("run")
                .arg(&path)
                .args(["--engine", "both", "--out"])
                .arg(&dir),
            scene,
        );
        let cmp = read_json(&dir.join("compare.json"));
        for key in ["rms_theta1_deg", "max_abs_theta1_deg"] {
            assert!(
                cmp[key].as_f64().unwrap() < 0.2,
                "{scene}: {key} = {}",
                cmp[key]
            );
        }
        for engine in ["planar", "rapier"] {
            assert!(
                cmp[engine]["peak_tail_speed_rad_s"].as_f64().unwrap() > 100.0,
                "{scene}: {engine}"
            );
        }
        let rel = cmp["relative_difference"]["peak_tail_speed"]
            .as_f64()
            .unwrap();
        assert!(
            rel.abs() < 0.01,
            "{scene}: peak tail speed differs by {rel}"
        );
        let csv = std::fs::read_to_string(dir.join("rapier.csv")).unwrap();
        assert!(csv.starts_with("t,theta1,omega1,theta2,omega2,tail_speed,tau_motor,tau_aero,energy_abs,energy_signed,foot_normal_force_n"));
        assert_eq!(
            &std::fs::read(dir.join("compare.png")).unwrap()[..4],
            b"\x89PNG"
        );
    }
}

#[test]
fn bench_prints_us_per_step_last() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/rapier/example_pinned_rw.toml");
    let out = succeeds(
        aerotail()
            .arg("bench")
            .arg(&path)
            .args(["--runs", "2", "--steps", "200"]),
        "bench",
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let last = text.trim().lines().last().unwrap();
    let us: f64 = last.strip_prefix("us_per_step=").unwrap().parse().unwrap();
    assert!(us > 0.0 && us.is_finite());
    fails_with(
        &[
            "bench",
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenes/paper/fig6_example.toml")
                .to_str()
                .unwrap(),
        ],
        &["fig6_example.toml", "tail"],
    );
}

/// `inspect --json` reads back what rapier holds: the reference AeroTail is two bodies when
/// bolted down (foot + leg + body, tail), 21.1 g in all; the tail's axle moment is `m2 l2²/3`.
#[test]
fn inspect_reads_back_rapier_bodies_as_json() {
    let out = succeeds(
        aerotail().args(["inspect", "urdf/monopod_aerotail.urdf", "--json"]),
        "inspect",
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["robot"], "monopod_aerotail");
    assert!((v["total_mass_kg"].as_f64().unwrap() - 0.0211).abs() < 1e-8);
    let bodies = v["bodies"].as_array().unwrap();
    assert_eq!(bodies.len(), 2);
    assert_eq!(
        bodies[0]["links"],
        serde_json::json!(["foot", "leg", "body"])
    );
    let tail = &bodies[1];
    let iyy = tail["inertia_world_kg_m2"][1][1].as_f64().unwrap();
    assert!(
        (iyy / (1e-4 * 0.05 * 0.05 / 3.0) - 1.0).abs() < 1e-6,
        "{iyy}"
    );
    assert_eq!(v["inducers"].as_array().unwrap().len(), 2);
    let apart = succeeds(
        aerotail().args([
            "inspect",
            "urdf/monopod_aerotail.urdf",
            "--json",
            "--no-fuse",
        ]),
        "inspect --no-fuse",
    );
    let apart: serde_json::Value = serde_json::from_slice(&apart.stdout).unwrap();
    assert_eq!(apart["bodies"].as_array().unwrap().len(), 4);
    let table = succeeds(
        aerotail().args(["inspect", "urdf/monopod_rw.urdf"]),
        "table",
    );
    assert!(String::from_utf8_lossy(&table.stdout).contains("tail_joint"));
    let bad = temp("inspect-bad");
    std::fs::create_dir_all(&bad).unwrap();
    let file = bad.join("bad.urdf");
    std::fs::write(&file, "<robot name=\"r\"><link name=\"a\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>").unwrap();
    fails_with(&["inspect", file.to_str().unwrap()], &["bad.urdf", "`b`"]);
}

/// A run writes only its own files: a planar-only run after a two-engine run removes the older
/// `rapier.csv` and `compare.*`; an output path that is a symlink is replaced, and what it
/// pointed to is left untouched; an output that cannot be written names its path.
#[test]
fn runs_write_only_their_own_files_atomically() {
    let dir = temp("own-files");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = "scenes/rapier/example_pinned_rw.toml";
    let d = dir.to_str().unwrap();
    succeeds(
        aerotail().args(["run", scene, "--engine", "both", "--out", d]),
        "both",
    );
    for f in ["planar.csv", "rapier.csv", "compare.json", "compare.png"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // Other inputs into the same directory are refused (issue 32); a directory of an earlier
    // version, without its record, is taken, and the run removes what it does not write.
    fails_with(
        &["run", scene, "--engine", "planar", "--out", d],
        &["other inputs", "engine: Both"],
    );
    std::fs::remove_file(dir.join(".aerotail-output.json")).unwrap();
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "keep me").unwrap();
    std::fs::remove_file(dir.join("planar.csv")).unwrap();
    std::os::unix::fs::symlink(&victim, dir.join("planar.csv")).unwrap();
    let out = succeeds(
        aerotail().args(["run", scene, "--engine", "planar", "--out", d]),
        "planar",
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("removed"));
    for f in ["rapier.csv", "compare.json", "compare.png"] {
        assert!(!dir.join(f).exists(), "{f} left from the earlier run");
    }
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
    let meta = std::fs::symlink_metadata(dir.join("planar.csv")).unwrap();
    assert!(
        meta.file_type().is_file(),
        "planar.csv is a file of its own now"
    );
    // A path below a regular file cannot be a directory: the error names it.
    let blocked = victim.join("sub");
    fails_with(
        &["run", scene, "--out", blocked.to_str().unwrap()],
        &[blocked.to_str().unwrap()],
    );
}

/// The planar engine at a game step with a 0.1 g dragged tail (drag time constant 0.76 ms at
/// 356 rad/s): the explicit step blows up; the run stops with exit 1 naming the step and the
/// likely cause, and keeps only the finite rows (no NaN in an output).
#[test]
fn a_planar_blow_up_is_an_error_with_the_finite_rows_kept() {
    let dir = temp("coarse");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("coarse.toml");
    std::fs::write(
        &scene,
        "name = \"coarse\"\n[tails.dragged]\nkind = \"mass-drag\"\nmass_kg = 0.0001\n[run]\ncorrection_deg = 90\nduration_s = 3.0\ndt_s = 0.0083\nintegrator = \"rk4\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    fails_with(
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[
            "blew up at step",
            "t = ",
            "too coarse for this tail",
            "time constant",
        ],
    );
    let csv = std::fs::read_to_string(out.join("planar.csv")).unwrap();
    assert!(csv.lines().count() > 1);
    assert!(!csv.contains("NaN") && !csv.contains("inf"), "{csv}");
}

#[test]
fn a_rapier_solver_blow_up_is_an_error_not_a_fall() {
    let dir = temp("rapier-coarse");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("coarse.toml");
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/monopod_aerotail.urdf");
    std::fs::write(
        &scene,
        format!(
            "name = \"coarse\"\n[tails.aerotail]\nkind = \"mass-drag\"\nurdf = {:?}\n[run]\ncorrection_deg = 30\nduration_s = 1.0\ndt_s = 1e-4\n[rapier]\nbase = \"contact\"\ndt_s = 0.05\nfriction = 1.0\npillar_half_width_m = 0.02\n",
            urdf.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let args = [
        "run",
        scene.to_str().unwrap(),
        "--engine",
        "both",
        "--out",
        out.to_str().unwrap(),
    ];
    fails_with(
        &args,
        &[
            "rapier engine: the run blew up at step",
            "mechanical energy rose",
            "rapier.dt_s",
        ],
    );
    let stdout =
        String::from_utf8_lossy(&aerotail().args(args).output().unwrap().stdout).to_string();
    assert!(!stdout.contains("fell"), "{stdout}");
    // The planar run completed; the rapier rows before the blow-up are kept, all finite; no
    // comparison of a blown-up run is written.
    for f in ["planar.csv", "rapier.csv"] {
        let csv = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(csv.lines().count() >= 2, "{f}: {csv}");
        assert!(!csv.contains("NaN") && !csv.contains("inf"), "{f}: {csv}");
    }
    assert!(!out.join("compare.json").exists());
}

#[test]
fn run_on_a_sweep_scene_points_to_sweep_and_sweep_refuses_bad_shards() {
    let test1 =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/rapier/test1_body_mass_pinned.toml");
    let t = test1.to_str().unwrap();
    fails_with(
        &["run", t, "--engine", "both"],
        &["22 cases", "aerotail sweep"],
    );
    fails_with(
        &["run", t, "--tail", "aerotail"],
        &["aerotail sweep", "tail `aerotail` alone has 11"],
    );
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/design/tail_length_area.toml");
    fails_with(
        &["run", design.to_str().unwrap()],
        &["[grid] of 100 points", "aerotail sweep"],
    );
    for bad in ["3/3", "1/0", "x/2", "1"] {
        fails_with(
            &["sweep", t, "--out", "/tmp/x", "--shard", bad],
            &["--shard"],
        );
    }
}

/// A reader that stops early (`aerotail inspect X | head -1`) ends the output quietly: exit 0,
/// no panic about a broken pipe.
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::io::{BufRead, BufReader};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // 3,000 unfused links: some 300 kB of output, far beyond a pipe's buffer, so the writer
    // meets the closed pipe.
    let mut xml = String::from(
        r#"<robot name="chain"><link name="l0"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    );
    for i in 1..3000 {
        xml += &format!(
            r#"<link name="l{i}"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><joint name="j{i}" type="revolute"><parent link="l{p}"/><child link="l{i}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
            p = i - 1
        );
    }
    xml += "</robot>";
    let big = temp("pipe").join("chain.urdf");
    std::fs::create_dir_all(big.parent().unwrap()).unwrap();
    std::fs::write(&big, xml).unwrap();
    let big = big.to_str().unwrap();
    for args in [vec!["inspect", big], vec!["inspect", big, "--json"]] {
        let mut child = aerotail()
            .args(&args)
            .current_dir(root)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut first)
            .unwrap();
        assert!(!first.is_empty(), "{args:?}");
        // The reader is gone: the rest of the output meets a closed pipe.
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// A negative number after a generator flag is its (refused) value, also in exponent form: the
/// range check answers, naming the flag, instead of `unexpected argument '-5'`.
#[test]
fn negative_flag_values_reach_the_range_check() {
    for (flag, value) in [
        ("--inducer-area", "-5e-4"),
        ("--tail-mass", "-1e-3"),
        ("--leg-length", "-0.08"),
    ] {
        fails_with(
            &["urdf", "--tail-kind", "aerotail", flag, value],
            &[&format!("invalid {flag}"), "expected"],
        );
    }
}

/// A generator flag that the variant does not use is refused, naming it, instead of ignored:
/// `--tail-kind rw --inducer-area 1e-3` wrote a reaction wheel with no sign of the area.
#[test]
fn generator_flags_that_do_not_apply_are_refused() {
    for args in [
        &["urdf", "--tail-kind", "rw", "--inducer-area", "1e-3"][..],
        &["urdf", "--tail-kind", "rw", "--cd-back", "1.5"],
        &[
            "urdf",
            "--tail-kind",
            "aerotail",
            "--inducer-span-samples",
            "6",
        ],
        &[
            "urdf",
            "--tail-kind",
            "aerotail",
            "--roll-tail-height",
            "0.2",
        ],
    ] {
        let flag = args[3];
        fails_with(args, &[&format!("invalid {flag}"), "expected no"]);
    }
}

/// `two-axis --azimuths --tilts --trajectories`: only the asked azimuths and tilts run, and each
/// run's per-step CSV has the documented columns; the on-axis run stands on one contact point
/// that rolls (its contact slip stays under 0.05 mm) and never yaws.
#[test]
fn two_axis_sweeps_the_asked_azimuths_and_writes_trajectories() {
    let dir = temp("two-axis");
    let out = dir.join("out");
    succeeds(
        aerotail().args([
            "two-axis",
            "--azimuths",
            "0,45",
            "--tilts",
            "20",
            "--duration-s",
            "1",
            "--pushes-s",
            "3",
            "--trajectories",
            "--out",
            out.to_str().unwrap(),
        ]),
        "two-axis",
    );
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let tilt_runs: Vec<&str> = runs
        .lines()
        .filter(|l| l.starts_with("all,tilt,"))
        .collect();
    assert_eq!(tilt_runs.len(), 2, "{runs}");
    let csv = std::fs::read_to_string(out.join("trajectories/all_tilt_tilt20_az0.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, aerotail_lab::report::TWO_AXIS_TRAJECTORY_COLUMNS);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 1000);
    for r in &rows[5..] {
        assert_eq!(r[col("contact_points")], 1.0);
        assert!(r[col("contact_slip_x_m")].hypot(r[col("contact_slip_y_m")]) < 5e-5);
        assert!(r[col("yaw_deg")].abs() < 0.02);
        assert!(r[col("normal_force_n")] > 0.0);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An `--out` that is a file is refused as one (it was `File exists (os error 17)`), by every
/// command that writes a directory, and the file is left as it was.
#[test]
fn an_out_that_is_a_file_is_refused_as_one() {
    let dir = temp("out-file");
    let file = dir.join("taken");
    std::fs::write(&file, "keep").unwrap();
    let f = file.to_str().unwrap();
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/paper/fig6_example.toml"
    );
    for args in [
        &["run", scene, "--tail", "rw", "--out", f][..],
        &["sweep", scene, "--out", f],
        &["paper", "--out", f],
    ] {
        fails_with(args, &["is a file: expected a directory"]);
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
    std::fs::remove_dir_all(&dir).ok();
}

/// `run` on a `[two_axis]` scene writes the two-tail robot's own columns beside the planar
/// view and the comparison, and a planar-only run after it removes them; `bench` times the
/// two-axis step.
#[test]
fn run_and_bench_take_a_two_axis_scene() {
    let dir = temp("two-axis-run");
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/rapier/two_axis_contact.toml"
    );
    succeeds(
        aerotail()
            .args(["run", scene, "--engine", "both", "--out"])
            .arg(&dir),
        "run two-axis",
    );
    let text = std::fs::read_to_string(dir.join("two_axis.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header, aerotail_lab::report::TWO_AXIS_TRAJECTORY_COLUMNS);
    assert_eq!(
        text.lines().count(),
        4001,
        "a row per 1 ms step over 4 s, and the header"
    );
    for f in ["rapier.csv", "planar.csv", "compare.json"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let cmp = read_json(&dir.join("compare.json"));
    // Off the axes the twin is a reference: 0.67° RMS at azimuth 45 (pitch twin).
    assert!(cmp["rms_theta1_deg"].as_f64().unwrap() < 1.0, "{cmp}");
    // A directory without its record (an earlier version's) is taken by other inputs.
    std::fs::remove_file(dir.join(".aerotail-output.json")).unwrap();
    succeeds(
        aerotail()
            .args(["run", scene, "--engine", "planar", "--out"])
            .arg(&dir),
        "run planar",
    );
    assert!(!dir.join("two_axis.csv").exists());
    let out = succeeds(
        aerotail().args(["bench", scene, "--runs", "1", "--steps", "20"]),
        "bench two-axis",
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("solver_iterations=4") && stdout.contains("us_per_step="),
        "{stdout}"
    );
}

/// `aerotail graft` puts two tails on the RW monopod's body: the file reads back with the
/// original's bodies and two tail bodies of the given mass, `inspect` totals the added mass,
/// and bad flags are refused naming the flag.
#[test]
fn graft_adds_tails_that_inspect_reads_back() {
    let dir = temp("graft");
    let out = dir.join("grafted.urdf");
    let out_s = out.to_str().unwrap();
    let both = [
        "graft",
        "urdf/monopod_rw.urdf",
        "--link",
        "body",
        "--tails",
        "both",
        "--tail-mass",
        "0.002",
    ];
    let o = succeeds(aerotail().args(both).args(["-o", out_s]), "graft");
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(said.contains("pitch tail `aerotail_pitch`") && said.contains("roll tail"));
    let before = succeeds(
        aerotail().args(["inspect", "urdf/monopod_rw.urdf", "--json"]),
        "inspect before",
    );
    let after = succeeds(
        aerotail().args(["inspect", out_s, "--json"]),
        "inspect after",
    );
    let (b, a): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&before.stdout).unwrap(),
        serde_json::from_slice(&after.stdout).unwrap(),
    );
    let mass = |v: &serde_json::Value| v["total_mass_kg"].as_f64().unwrap();
    assert!((mass(&a) - mass(&b) - 0.004).abs() < 1e-9);
    assert_eq!(
        a["bodies"].as_array().unwrap().len(),
        b["bodies"].as_array().unwrap().len() + 2
    );
    assert_eq!(a["inducers"].as_array().unwrap().len(), 4);
    // Standard output without -o; the file is the same.
    let o = succeeds(aerotail().args(both), "graft to stdout");
    assert_eq!(o.stdout, std::fs::read(&out).unwrap());
    fails_with(
        &["graft", "urdf/monopod_rw.urdf", "--link", "head"],
        &["--link", "no link `head`"],
    );
    fails_with(
        &[
            "graft",
            "urdf/monopod_rw.urdf",
            "--link",
            "body",
            "--axis",
            "0,0,0",
        ],
        &["--axis", "nonzero length"],
    );
    fails_with(
        &[
            "graft",
            "urdf/monopod_rw.urdf",
            "--link",
            "body",
            "--axis",
            "1,2",
        ],
        &["--axis", "expected X,Y,Z"],
    );
    fails_with(
        &[
            "graft",
            "urdf/monopod_rw.urdf",
            "--link",
            "body",
            "--tail-mass",
            "-1",
        ],
        &["--tail-mass", "expected a finite value > 0"],
    );
    // --size auto: sized from the robot (G of the RW monopod and its new tail), its numbers said.
    let o = succeeds(
        aerotail().args([
            "graft",
            "urdf/monopod_rw.urdf",
            "--link",
            "body",
            "--size",
            "auto",
            "--tilt-deg",
            "10",
            "--max-torque",
            "0.01",
            "--max-speed",
            "400",
        ]),
        "graft --size auto",
    );
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(
        said.contains("sized: G = ") && said.contains("inducers of"),
        "{said}"
    );
    fails_with(
        &[
            "graft",
            "urdf/monopod_rw.urdf",
            "--link",
            "body",
            "--size",
            "auto",
            "--tilt-deg",
            "10",
        ],
        &["--size auto needs --max-torque"],
    );
    fails_with(
        &[
            "graft",
            "urdf/monopod_rw.urdf",
            "--link",
            "body",
            "--max-speed",
            "10",
        ],
        &["--max-speed applies only with --size auto"],
    );
    fails_with(
        &[
            "graft",
            "urdf/monopod_rw.urdf",
            "--link",
            "body",
            "--size",
            "auto",
            "--tilt-deg",
            "30",
            "--max-torque",
            "1e-4",
            "--max-speed",
            "400",
        ],
        &["--max-torque", "cannot hold"],
    );
}

/// A graft keeps the robot's mesh paths, so it is written beside the robot: `-o` into a folder
/// from which the meshes would not resolve is refused naming `-o`, and nothing is written.
#[test]
fn graft_refuses_an_output_folder_its_meshes_do_not_resolve_from() {
    let dir = temp("graft-meshes");
    let pkg = dir.join("my_robot");
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::write(
        pkg.join("meshes/tet.obj"),
        "v 0 0 0\nv 0.03 0 0\nv 0 0.03 0\nv 0 0 0.03\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let robot = pkg.join("urdf/r.urdf");
    std::fs::write(
        &robot,
        r#"<robot name="r">
  <link name="a">
    <inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
    <collision><geometry><mesh filename="../meshes/tet.obj"/></geometry></collision>
  </link>
</robot>
"#,
    )
    .unwrap();
    let robot_s = robot.to_str().unwrap();
    let beside = pkg.join("urdf/r_tailed.urdf");
    succeeds(
        aerotail().args([
            "graft",
            robot_s,
            "--link",
            "a",
            "-o",
            beside.to_str().unwrap(),
        ]),
        "graft beside",
    );
    succeeds(
        aerotail().args(["inspect", beside.to_str().unwrap()]),
        "inspect the graft",
    );
    let elsewhere = dir.join("elsewhere.urdf");
    fails_with(
        &[
            "graft",
            robot_s,
            "--link",
            "a",
            "-o",
            elsewhere.to_str().unwrap(),
        ],
        &["-o ", "mesh file(s)", "none would be", "beside the robot"],
    );
    assert!(!elsewhere.exists());
}

/// `aerotail balance` on the two-tail monopod's ball foot: the summary's fields, the trajectory
/// and the figure; it exits 3 when the robot falls; bad flags are refused, naming them.
#[test]
fn balance_writes_its_summary_trajectory_and_figure() {
    let dir = temp("balance");
    let out = dir.join("ok");
    let o = succeeds(
        aerotail()
            .args([
                "balance",
                "urdf/monopod_aerotail_2tails.urdf",
                "--support",
                "foot",
                "--duration-s",
                "2",
                "--out",
            ])
            .arg(&out),
        "balance",
    );
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("balanced:"), "{said}");
    let s = read_json(&out.join("summary.json"));
    for key in [
        "balanced",
        "settle_time_s",
        "final_tilt_deg",
        "max_tilt_deg",
        "peak_torque_nm",
        "energy_j",
        "max_slip_mm",
        "support",
        "model",
        "twin",
        "error",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(s["balanced"], true);
    assert_eq!(s["support"][0], "foot");
    assert_eq!(s["peak_torque_nm"].as_array().unwrap().len(), 2);
    assert!(s["model"]["gravity_coefficient_nm"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(csv.starts_with("t_s,tilt_deg,"));
    assert_eq!(csv.lines().count(), 2001);
    assert!(std::fs::metadata(out.join("balance.png")).unwrap().len() > 1000);
    // A motor too weak to hold 30°: the robot falls, the files are written, and it exits 3.
    let weak = aerotail()
        .args([
            "balance",
            "urdf/monopod_aerotail_2tails.urdf",
            "--support",
            "foot",
            "--tilt-deg",
            "30",
            "--max-torque",
            "1e-4",
            "--out",
        ])
        .arg(dir.join("weak"))
        .output()
        .unwrap();
    assert_eq!(weak.status.code(), Some(3));
    assert_eq!(
        read_json(&dir.join("weak").join("summary.json"))["balanced"],
        false
    );
    let base = [
        "balance",
        "urdf/monopod_aerotail_2tails.urdf",
        "--out",
        "/tmp/x",
    ];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    fails_with(&with(&["--support", "knee"]), &["--support", "knee"]);
    fails_with(&with(&["--support", "a,b,c"]), &["--support"]);
    fails_with(&with(&["--support", "foot,foot"]), &["--support"]);
    fails_with(&with(&["--support", "body"]), &["--support", "body"]);
    fails_with(
        &with(&["--support", "foot", "--joint", "elbow=1"]),
        &["--joint", "elbow"],
    );
    fails_with(&with(&["--support", "foot", "--joint", "x"]), &["--joint"]);
    fails_with(
        &with(&["--support", "foot", "--tail", "tail_joint"]),
        &["needs two tails", "--tail"],
    );
    fails_with(
        &with(&["--support", "foot", "--tilt-deg", "nan"]),
        &["--tilt-deg"],
    );
    fails_with(
        &with(&["--support", "foot", "--duration-s", "0"]),
        &["--duration-s"],
    );
}

// Issue 32: every command tells the truth about its output.

/// A quick `design` (the reference robot from 30° on an ideal 0.02 N·m motor, planar only),
/// its `--out` to follow.
const QUICK_DESIGN: [&str; 10] = [
    "design",
    "--body-mass",
    "0.02",
    "--height",
    "0.0812",
    "--tilt-deg",
    "30",
    "--max-torque",
    "0.02",
    "--no-3d",
];

/// A quick `run` (the planar example, one tail) into `out`.
fn quick_run(out: &Path, engine: &str) -> std::process::Output {
    aerotail()
        .args([
            "run",
            "scenes/paper/fig6_example.toml",
            "--tail",
            "aerotail",
            "--engine",
            engine,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap()
}

/// `-o /dev/full` is a write error with exit 1 that names the device, and the device is still
/// a device (it was replaced by a regular file, with exit 0).
#[cfg(unix)]
#[test]
fn an_output_device_is_written_never_replaced() {
    use std::os::unix::fs::FileTypeExt as _;
    if !std::fs::metadata("/dev/full").is_ok_and(|m| m.file_type().is_char_device()) {
        eprintln!("no /dev/full here: nothing to check");
        return;
    }
    for args in [
        &["urdf", "-o", "/dev/full"][..],
        &[
            "graft",
            "tests/fixtures/real_robots/a1/a1.urdf",
            "--link",
            "trunk",
            "-o",
            "/dev/full",
        ][..],
    ] {
        let out = aerotail().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("/dev/full") && err.contains("No space left"),
            "{err}"
        );
        let m = std::fs::symlink_metadata("/dev/full").unwrap();
        assert!(
            m.file_type().is_char_device(),
            "{args:?} replaced /dev/full"
        );
    }
}

/// `-o FIFO` streams into the FIFO (its reader gets the URDF) and leaves a FIFO; `-o -` is
/// standard output.
#[cfg(unix)]
#[test]
fn an_output_fifo_is_streamed_and_dash_is_stdout() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = temp("fifo");
    let fifo = dir.join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("no mkfifo here: nothing to check");
        return;
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    succeeds(aerotail().args(["urdf", "-o"]).arg(&fifo), "urdf -o FIFO");
    let got = reader.join().unwrap();
    assert!(
        got.contains("<robot") && got.trim_end().ends_with("</robot>"),
        "{got}"
    );
    let m = std::fs::symlink_metadata(&fifo).unwrap();
    assert!(m.file_type().is_fifo(), "the FIFO was replaced");
    let out = succeeds(aerotail().args(["urdf", "-o", "-"]), "urdf -o -");
    assert_eq!(String::from_utf8_lossy(&out.stdout), got);
    assert!(!Path::new("-").exists(), "`-o -` wrote a file named `-`");
}

/// A directory written by one command refuses another command, and the same command from
/// other inputs, naming both; the same command from the same inputs writes over it.
#[test]
fn an_output_directory_belongs_to_one_command_and_one_set_of_inputs() {
    let dir = temp("owned");
    let out = dir.join("out");
    assert!(quick_run(&out, "planar").status.success());
    let record = read_json(&out.join(".aerotail-output.json"));
    assert_eq!(record["command"], "run");
    assert_eq!(record["complete"], true);
    // Another command: refused before it writes anything.
    let o = aerotail()
        .args(QUICK_DESIGN)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("`aerotail run`") && err.contains("`aerotail design`"),
        "{err}"
    );
    assert!(!out.join("summary.json").exists() && !out.join("report.md").exists());
    // The same command from other inputs: refused, naming what differs.
    let o = quick_run(&out, "both");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("other inputs") && err.contains("Both"),
        "{err}"
    );
    assert!(!out.join("compare.json").exists());
    // The same inputs again: its own output, written over.
    assert!(quick_run(&out, "planar").status.success());
}

/// A command whose run fails leaves no verdict of an earlier run: `summary.json` of a
/// balanced run is gone after the same command from the same inputs fails.
#[test]
fn a_failed_run_leaves_no_earlier_verdict() {
    let dir = temp("stale-verdict");
    let robot = dir.join("robot.urdf");
    std::fs::copy("urdf/monopod_aerotail_2tails.urdf", &robot).unwrap();
    let out = dir.join("out");
    let balance = || {
        aerotail()
            .arg("balance")
            .arg(&robot)
            .args([
                "--support",
                "foot",
                "--duration-s",
                "0.3",
                "--tilt-deg",
                "0.5",
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = balance();
    assert!(
        o.status.code() == Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.join("summary.json").exists());
    // The robot's file breaks: the same inputs now fail.
    std::fs::write(&robot, "<robot name=\"broken\">").unwrap();
    let o = balance();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        !out.join("summary.json").exists(),
        "a failed run left the earlier summary"
    );
    // And a failed run does not lock the directory: the same command from other inputs takes
    // it (a complete run's directory refuses them: the test above).
    std::fs::copy("urdf/monopod_aerotail_2tails.urdf", &robot).unwrap();
    let o = aerotail()
        .arg("balance")
        .arg(&robot)
        .args([
            "--support",
            "foot",
            "--duration-s",
            "0.2",
            "--tilt-deg",
            "0.5",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        read_json(&out.join(".aerotail-output.json"))["complete"],
        true
    );
}

/// Every command that prints ends quietly when its reader closes the pipe (no panic, exit 0),
/// and a standard output that cannot be written (`/dev/full`) is exit 1, named.
#[test]
fn a_closed_or_full_stdout_is_no_panic() {
    use std::process::Stdio;
    let dir = temp("pipes");
    let commands: Vec<Vec<String>> = [
        &["inspect", "urdf/monopod_aerotail.urdf"][..],
        &["urdf"][..],
        &[
            "graft",
            "tests/fixtures/real_robots/a1/a1.urdf",
            "--link",
            "trunk",
        ][..],
        &[
            "run",
            "scenes/paper/fig6_example.toml",
            "--tail",
            "aerotail",
            "--out",
            "OUT",
        ][..],
        &[
            "balance",
            "urdf/monopod_aerotail_2tails.urdf",
            "--support",
            "foot",
            "--duration-s",
            "0.2",
            "--tilt-deg",
            "0.5",
            "--out",
            "OUT",
        ][..],
        &[QUICK_DESIGN.as_slice(), &["--out", "OUT"]].concat()[..],
        &[
            "bench",
            "scenes/rapier/example_pinned_aerotail.toml",
            "--runs",
            "1",
            "--steps",
            "10",
        ][..],
        &[
            "sweep",
            "scenes/paper/fig6_example.toml",
            "--jobs",
            "1",
            "--out",
            "OUT",
        ][..],
        &["paper", "--out", "OUT"][..],
    ]
    .iter()
    .map(|a| a.iter().map(|s| s.to_string()).collect())
    .collect();
    for (i, args) in commands.iter().enumerate() {
        let args: Vec<String> = args
            .iter()
            .map(|a| {
                if a == "OUT" {
                    dir.join(format!("out-{i}")).display().to_string()
                } else {
                    a.clone()
                }
            })
            .collect();
        // A reader that has gone before the first line.
        let mut child = aerotail()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?} | head: {err}");
        assert_eq!(o.status.code(), Some(0), "{args:?} | head: {err}");
        // A full device: exit 1, named.
        if std::path::Path::new("/dev/full").exists() {
            let full = std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap();
            let o = aerotail()
                .args(&args)
                .stdout(full)
                .stderr(Stdio::piped())
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!err.contains("panicked"), "{args:?} > /dev/full: {err}");
            assert_eq!(o.status.code(), Some(1), "{args:?} > /dev/full: {err}");
            assert!(err.contains("standard output"), "{err}");
        }
    }
}

/// Exit codes (README): `run` of a `[balance]` scene whose robot falls exits 3, as `balance`
/// does; `bench` takes a `[balance]` scene.
#[test]
fn run_of_a_falling_balance_scene_exits_3_and_bench_takes_it() {
    let dir = temp("balance-fall");
    let robot = std::fs::canonicalize("urdf/monopod_aerotail_2tails.urdf").unwrap();
    let scene = dir.join("fall.toml");
    std::fs::write(
        &scene,
        format!(
            "name = \"fall\"\n\n[balance]\nurdf = {:?}\nsupport = \"foot\"\ntilt_deg = 30\nduration_s = 1.0\nmax_torque_nm = 1e-5\n",
            robot.display().to_string()
        ),
    )
    .unwrap();
    let o = aerotail()
        .arg("run")
        .arg(&scene)
        .args(["--engine", "rapier", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    let summary = read_json(&dir.join("out/summary.json"));
    assert_eq!(summary["balanced"], false);
    let o = aerotail()
        .arg("bench")
        .arg(&scene)
        .args(["--runs", "1", "--steps", "20"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        said.lines().last().unwrap().starts_with("us_per_step="),
        "{said}"
    );
}

/// A fall tilt at or below the start's tilt is refused on its key, for the monopod and the
/// two-tail robot as for `[balance]` (tests/balance_scene.rs): the run would begin as a fall.
#[test]
fn a_fall_tilt_below_the_start_is_refused_for_every_robot() {
    let dir = temp("fall-tilt");
    for (scene, key, start) in [
        (
            "scenes/rapier/example_contact_aerotail.toml",
            "rapier.fall_tilt_deg",
            "run.correction_deg",
        ),
        (
            "scenes/rapier/two_axis_contact.toml",
            "two_axis.fall_tilt_deg",
            "two_axis.tilt_deg",
        ),
    ] {
        let text = std::fs::read_to_string(scene).unwrap();
        let table = key.split('.').next().unwrap();
        let text = text.replacen(
            &format!("[{table}]\n"),
            &format!("[{table}]\nfall_tilt_deg = 1e-300\n"),
            1,
        );
        let file = dir.join(format!("{table}.toml"));
        std::fs::write(&file, text.replace("\"../../urdf/", "\"urdf/")).unwrap();
        let out = aerotail()
            .arg("run")
            .arg(&file)
            .args(["--engine", "rapier", "--out"])
            .arg(dir.join(table))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{scene}: {err}");
        assert!(err.contains(key) && err.contains(start), "{scene}: {err}");
    }
}

/// A blow-up is an error, not a fall (README: exit codes): `balance` of a robot whose two
/// 1 mg tails carry 1 m² faces, at a 0.1 s step, exits 1 naming the blow-up, its rows kept.
#[test]
fn a_balance_blow_up_exits_1_not_3() {
    let dir = temp("balance-blow-up");
    let robot = dir.join("tiny.urdf");
    succeeds(
        aerotail()
            .args([
                "graft",
                "urdf/monopod_rw.urdf",
                "--link",
                "body",
                "--tails",
                "both",
                "--tail-mass",
                "1e-6",
                "--half-length",
                "0.3",
                "--inducer-area",
                "1",
                "-o",
            ])
            .arg(&robot),
        "graft",
    );
    let out = aerotail()
        .arg("balance")
        .arg(&robot)
        .args([
            "--support",
            "foot",
            "--dt-s",
            "0.1",
            "--duration-s",
            "2",
            "--out",
        ])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("blew up"), "{err}");
    assert!(dir.join("out/trajectory.csv").exists());
    assert_eq!(read_json(&dir.join("out/summary.json"))["balanced"], false);
}
