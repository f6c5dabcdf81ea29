//! `aerotail design` and the `[design]` scenes: the command's files and answers for the
//! reference robot and a grafted robot, its refusals, and a design sweep that shards and merges
//! to the same bytes; tails whose mass follows their materials.

mod common;

use std::path::Path;
use std::process::Command;

fn aerotail() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aerotail"))
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn run(args: &[&str], out: &Path) -> std::process::Output {
    aerotail()
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// [`run`], which must succeed; its standard output is printed (`--nocapture` shows it).
fn run_ok(args: &[&str], out: &Path) {
    let o = run(args, out);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    println!("{said}");
}

const A1_POSE: [&str; 16] = [
    "--joint",
    "FL_thigh_joint=0.5",
    "--joint",
    "FL_calf_joint=-1.0",
    "--joint",
    "RR_thigh_joint=0.5",
    "--joint",
    "RR_calf_joint=-1.0",
    "--joint",
    "FR_thigh_joint=1.2",
    "--joint",
    "FR_calf_joint=-2.6",
    "--joint",
    "RL_thigh_joint=1.2",
    "--joint",
    "RL_calf_joint=-2.6",
];

/// The reference robot from 90° on an ideal 0.025 N·m motor: both kinds answer, the AeroTail
/// for far less energy (mechanical, and drawn), and each best design balances again in 3D, within 0.1° RMS of its
/// planar run with the planar airspeed (measured: 0.03° for the AeroTail, 0.06° for the wheel).
#[test]
fn design_answers_for_the_reference_robot() {
    let dir = common::scratch("aerotail-design", "reference");
    let o = run(
        &[
            "design",
            "--body-mass",
            "0.02",
            "--height",
            "0.0812",
            "--tilt-deg",
            "90",
            "--max-torque",
            "0.025",
        ],
        &dir,
    );
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in ["summary.json", "report.md", "candidates.csv", "pareto.png"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let s = read_json(&dir.join("summary.json"));
    let kinds = s["kinds"].as_array().unwrap();
    assert_eq!(kinds.len(), 2);
    let energy = |k: &serde_json::Value, f: &str| k["best"]["result"]["Ok"][f].as_f64().unwrap();
    // The paper's mechanical work (what `electrical_j` was on an ideal motor until issue 33):
    // the wheel spends more than five times the AeroTail's.
    let (a, w) = (
        energy(&kinds[0], "mechanical_j"),
        energy(&kinds[1], "mechanical_j"),
    );
    println!("{said}");
    assert!(a * 5.0 < w, "AeroTail {a} J, wheel {w} J");
    // The draw of a lossless motor without regeneration, `∫ max(0, τ ω2) dt`: the wheel's
    // braking is no longer a cost, and it still draws more than three times the AeroTail's
    // (measured 3.44).
    let (a, w) = (
        energy(&kinds[0], "electrical_j"),
        energy(&kinds[1], "electrical_j"),
    );
    assert!(a * 3.0 < w, "AeroTail {a} J, wheel {w} J");
    for k in kinds {
        let c = &k["check_3d"];
        assert_eq!(c["result"]["Ok"]["balanced"], true, "{c}");
        assert!(c["spin_only_rms_tilt_deg"].as_f64().unwrap() < 0.1, "{c}");
        let added = k["best"]["added_mass_kg"].as_f64().unwrap();
        assert!(added <= 0.5 * 0.021 + 1e-12);
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("| aerotail |") && report.contains("Verdict: the AeroTail"));
}

/// A1 with one grafted tail on its diagonal feet: the design replaces the tail, and the best of
/// each kind balances the whole robot on its feet in 3D, within a fraction of a degree of the
/// planar model.
#[test]
fn design_answers_for_a_grafted_robot() {
    let dir = common::scratch("aerotail-design", "a1");
    let mut args = vec![
        "design",
        "--robot",
        "scenes/rapier/robots/a1_tail.urdf",
        "--support",
        "FL_foot,RR_foot",
        "--tilt-deg",
        "10",
        "--motor",
        "cubemars-ak80-9",
    ];
    args.extend(A1_POSE);
    run_ok(&args, &dir);
    let s = read_json(&dir.join("summary.json"));
    assert!((s["robot"]["bare_mass_kg"].as_f64().unwrap() - 13.741).abs() < 1e-3);
    for k in s["kinds"].as_array().unwrap() {
        let c = &k["check_3d"];
        assert_eq!(c["result"]["Ok"]["balanced"], true, "{c}");
        assert!(c["rms_tilt_deg"].as_f64().unwrap() < 0.3, "{c}");
        // The balancer's own record: the motor gave every torque its law asked.
        assert!(c["result"]["Ok"]["saturation"].is_null(), "{c}");
    }
}

/// A bar on two feet 0.2 m apart, 0.3 m under its 2 kg body, and one grafted tail 20° off
/// the line between them (0.05 kg, half length 0.2 m, 0.015 m² faces), written in `dir`.
fn bar_20_degrees_off_its_line(dir: &Path) -> std::path::PathBuf {
    let base = r#"<robot name="bar">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0133333" iyy="0.0133333" izz="0.0133333" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="foot_0"><collision><geometry><sphere radius="0.001"/></geometry></collision></link>
  <link name="foot_1"><collision><geometry><sphere radius="0.001"/></geometry></collision></link>
  <joint name="body_to_foot_0" type="fixed">
    <parent link="body"/><child link="foot_0"/><origin xyz="-0.1 0 -0.3" rpy="0 0 0"/>
  </joint>
  <joint name="body_to_foot_1" type="fixed">
    <parent link="body"/><child link="foot_1"/><origin xyz="0.1 0 -0.3" rpy="0 0 0"/>
  </joint>
</robot>
"#;
    let doc = aerotail::urdf::UrdfDocument::parse(base, "bar.urdf").unwrap();
    let (s, c) = 20f64.to_radians().sin_cos();
    let spec = aerotail::urdf::GraftSpec {
        link: "body".into(),
        tails: aerotail::urdf::GraftTails::Pitch,
        axes: vec![Some([c, s, 0.0])],
        tail_mass_kg: 0.05,
        half_length_m: 0.2,
        inducer_area_m2: 0.015,
        mast_m: 0.0,
        clearance_m: None,
    };
    let path = dir.join("bar.urdf");
    std::fs::write(&path, aerotail::urdf::graft(&doc, &spec).unwrap().urdf).unwrap();
    path
}

/// The design search on a line whose tail is 20° off it: the planar twin is the tail through
/// its share `cos 20°` (issue 33, item 3), on the motor through the same gear, and reported in
/// the tail's units, so each kind's best design and its 3D check agree on the tail's peak
/// torque and speed and on the energies. The twin that gave its tail the line's torque had its
/// torque and speeds 6 % under the 3D tail's. Measured on the maxon DCX 22 L through gear 16 or
/// 32 before the planar model carried the geared rotor as its own term: peak torque to 4e-8
/// (the start's `G sin 5° / cos 20°`), peak speed within 0.4 %, the mechanical energy 0.5 %,
/// the draw 1.3 % (AeroTail) and 0.4 % (wheel). On an ideal torque source (no rotor) that
/// agreement is the share's alone, and it is what this test holds; a geared motor's rotor is
/// the 3D robot's lumped `N² I` against the planar model's rotor, which
/// `design_on_a_line_with_a_geared_rotor_asks_more_in_the_plane` measures.
#[test]
fn design_on_a_line_sees_a_tail_off_it_through_its_share() {
    design_on_the_bar("bar", &["--max-torque", "2"], |k, planar, c| {
        assert_eq!(c["balanced"], true, "{k}");
        assert!(c["saturation"].is_null(), "{c}");
        let near = |field: &str, tol: f64| {
            let (p, r) = (planar[field].as_f64().unwrap(), c[field].as_f64().unwrap());
            assert!(
                (r / p - 1.0).abs() < tol,
                "{}: {field} planar {p}, 3D {r}",
                k["kind"]
            );
        };
        near("peak_torque_nm", 1e-4);
        near("peak_speed_rad_s", 0.01);
        near("mechanical_j", 0.01);
        near("electrical_j", 0.03);
    });
}

/// The same bar on the maxon DCX 22 L through gear 16 or 32: the planar model's rotor turns at
/// `ω1 + N ω2` and its reaction on the body is less than the motor's torque, so the law asks
/// more torque than the 3D check, whose robot lumps the rotor into the tail as `N² I` and feels
/// all of it (plugin/docs/model.md §7). Measured: the AeroTail's peak 1.193 N m in the plane
/// against 1.118 N m in 3D (+6.7 %), the wheel's 1.291 against 1.254 N m (+2.9 %). Both still
/// balance in 3D without saturating.
#[test]
fn design_on_a_line_with_a_geared_rotor_asks_more_in_the_plane() {
    design_on_the_bar(
        "bar-geared",
        &["--motor", "maxon-dcx22l-9v", "--gears", "16,32"],
        |k, planar, c| {
            assert_eq!(c["balanced"], true, "{k}");
            assert!(c["saturation"].is_null(), "{c}");
            let (p, r) = (
                planar["peak_torque_nm"].as_f64().unwrap(),
                c["peak_torque_nm"].as_f64().unwrap(),
            );
            assert!(p > r * 1.001, "{}: planar {p}, 3D {r}", k["kind"]);
        },
    );
}

/// Designs a tail for the bar 20° off its line from 5° with `motor` (flags), and checks each
/// kind's planar best and 3D check with `check(kind, planar, 3D)`.
fn design_on_the_bar(
    name: &str,
    motor: &[&str],
    check: impl Fn(&serde_json::Value, &serde_json::Value, &serde_json::Value),
) {
    let (robot, dir) = (
        common::scratch("aerotail-design", &format!("{name}-robot")),
        common::scratch("aerotail-design", name),
    );
    let urdf = bar_20_degrees_off_its_line(&robot);
    let urdf = urdf.to_str().unwrap();
    let mut args = vec![
        "design",
        "--robot",
        urdf,
        "--support",
        "foot_0,foot_1",
        "--tilt-deg",
        "5",
    ];
    args.extend(motor);
    run_ok(&args, &dir);
    let s = read_json(&dir.join("summary.json"));
    for k in s["kinds"].as_array().unwrap() {
        check(
            k,
            &k["best"]["result"]["Ok"],
            &k["check_3d"]["result"]["Ok"],
        );
    }
}

/// An unfeasible request: a sentence that says why, exit status 3; bad flags name themselves.
#[test]
fn design_refuses_clearly() {
    let dir = common::scratch("aerotail-design", "none");
    // Gravity alone needs 0.016 N·m at 80°: a 0.005 N·m motor cannot.
    let o = run(
        &[
            "design",
            "--body-mass",
            "0.02",
            "--height",
            "0.0812",
            "--tilt-deg",
            "80",
            "--max-torque",
            "0.005",
            "--budget-kg",
            "0.01",
            "--no-3d",
        ],
        &dir,
    );
    let said = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{said}");
    assert!(
        said.contains(
            "no AeroTail under 10.0 g recovers this robot from 80 degrees with ideal 0.005 N m"
        ),
        "{said}"
    );
    assert!(std::fs::read_to_string(dir.join("report.md"))
        .unwrap()
        .contains("none: no reaction wheel under 10.0 g"));
    for (args, needle) in [
        (
            vec!["--tilt-deg", "200", "--max-torque", "0.02"],
            "--tilt-deg = 200",
        ),
        (
            vec!["--tilt-deg", "30", "--motor", "nema17"],
            "unknown motor `nema17`",
        ),
        (
            vec!["--tilt-deg", "30", "--max-torque", "-1"],
            "--max-torque = -1",
        ),
        (
            vec!["--tilt-deg", "30", "--max-torque", "1", "--gears", "0"],
            "--gears = 0",
        ),
        (vec!["--tilt-deg", "30"], "give the motor"),
    ] {
        let mut a = vec!["design", "--body-mass", "0.02", "--height", "0.08"];
        a.extend(args);
        // Each refusal into a directory of its own: the answer's directory above refuses other
        // inputs (issue 32's ownership rule, tests/cli.rs).
        let o = run(&a, &dir.join(a.join("_")));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && !err.contains("panicked"),
            "{a:?}: {err}"
        );
        assert!(err.contains(needle), "{a:?}: `{needle}` not in {err}");
    }
    let o = run(
        &[
            "design",
            "--robot",
            "x.urdf",
            "--tilt-deg",
            "10",
            "--max-torque",
            "1",
        ],
        &dir,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--support"), "{err}");
}

const SWEEP: &str = r#"
name = "small_scaling"
[design]
body_mass_kg = 0.02
tilt_deg = 30
budget_fraction = 0.5
max_torque_nm = 0.2

[grid]
"design.body_mass_kg" = [0.02, 0.16]
"#;

/// A `[design]` sweep: one row per size and kind, sharded and merged to the unsharded bytes,
/// and (an ideal motor: the family is similar) the AeroTail-to-wheel energy ratio the same at
/// both sizes once the motor's limit scales as `s⁴`... here it does not (a fixed 0.05 N·m), so
/// only the bytes are compared; the exponents are the lab's unit test.
#[test]
fn a_design_sweep_shards_and_merges_to_the_same_files() {
    let dir = common::scratch("aerotail-design", "sweep");
    let scene = dir.join("small.toml");
    std::fs::write(&scene, SWEEP).unwrap();
    let sweep = |out: &str, shard: Option<&str>| {
        let mut c = aerotail();
        c.arg("sweep").arg(&scene).arg("--out").arg(dir.join(out));
        if let Some(s) = shard {
            c.args(["--shard", s]);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    sweep("whole", None);
    sweep("s0", Some("0/2"));
    sweep("s1", Some("1/2"));
    let o = aerotail()
        .arg("merge")
        .arg(dir.join("s0"))
        .arg(dir.join("s1"))
        .arg("--out")
        .arg(dir.join("merged"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["cases.csv", "cases.json", "designs.csv", "scaling.json"] {
        let a = std::fs::read(dir.join("whole").join(f)).unwrap();
        let b = std::fs::read(dir.join("merged").join(f)).unwrap();
        assert_eq!(a, b, "{f}");
    }
    let rows: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("whole/cases.json")).unwrap())
            .unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        assert_eq!(r["outcome"], "balanced", "{r}");
        assert!(
            r["design"]["added_mass_kg"].as_f64().unwrap()
                <= 0.5 * r["design"]["robot_mass_kg"].as_f64().unwrap()
        );
    }
}

const MATERIALS: &str = r#"
name = "materials"
[tails.aerotail]
kind = "mass-drag"
half_length_m = 0.05
inducer_area_m2 = 5e-4
rod_material = "carbon-tube"
rod_outer_diameter_m = 0.002
rod_wall_m = 0.0005
sheet_material = "pet-film"
sheet_thickness_m = 1e-4

[run]
correction_deg = 30
duration_s = 2.0
dt_s = 1e-4

[rapier]
base = "pinned"
dt_s = 1e-3
airspeed = "spin-only"
"#;

/// A tail whose mass follows its rod and plates, in the planar model and in the generated URDF:
/// the planar model carries the closed-form mass and moment, a longer tail weighs more, and the
/// two engines agree (with the planar model's airspeed).
#[test]
fn a_tail_of_materials_has_their_mass_in_both_engines() {
    let dir = common::scratch("aerotail-design", "materials");
    let scene = dir.join("materials.toml");
    std::fs::write(&scene, MATERIALS).unwrap();
    let out = dir.join("out");
    let o = aerotail()
        .arg("run")
        .arg(&scene)
        .args(["--engine", "both", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = read_json(&out.join("compare.json"));
    assert!(c["rms_theta1_deg"].as_f64().unwrap() < 0.05, "{c}");
    // The planar tail: a 2 × 0.5 mm carbon tube 0.1 m long and two 5 cm² plates of 0.1 mm PET
    // at the tip.
    let tail = |text: &str| {
        let s = aerotail_lab::scene::parse(&scene, text).unwrap();
        s.cases(None).unwrap()[0].model.params().tail
    };
    let t = tail(MATERIALS);
    let rod = 0.1 * 1550.0 * std::f64::consts::PI * (4e-6 - 1e-6) / 4.0;
    let plates = 2.0 * 1390.0 * 1e-4 * 5e-4;
    assert!((t.carried_mass_kg() - rod - plates).abs() < 1e-15);
    let it = rod * 0.05f64.powi(2) / 3.0 + plates * 0.05f64.powi(2);
    assert!(
        (t.inertia_kg_m2() - it).abs() < 1e-18,
        "{} vs {it}",
        t.inertia_kg_m2()
    );
    let longer = tail(&MATERIALS.replace("half_length_m = 0.05", "half_length_m = 0.1"));
    assert!(
        (longer.carried_mass_kg() - 2.0 * rod - plates).abs() < 1e-15,
        "the rod's mass follows its length: {} vs {}",
        longer.carried_mass_kg(),
        2.0 * rod + plates
    );
    // A motor of the table: its envelope limits the law, its mass joins the body.
    let motor = MATERIALS.replace(
        "[run]",
        "[controller]\nmotor = \"bitcraze-7x20\"\ngear_ratio = 8\n\n[run]",
    );
    let s = aerotail_lab::scene::parse(&scene, &motor).unwrap();
    let case = &s.cases(None).unwrap()[0];
    let base = aerotail_lab::scene::parse(&scene, MATERIALS)
        .unwrap()
        .cases(None)
        .unwrap()[0]
        .model
        .params()
        .body_mass_kg;
    assert!((case.model.params().body_mass_kg - base - 0.0036).abs() < 1e-15);
    match &case.drive {
        aerotail_lab::scene::Drive::Balance(b) => {
            let dc = b.limits.dc.unwrap();
            assert!((dc.torque_constant_nm_a - 8.0 * 7.346e-4).abs() < 1e-15);
        }
        d => panic!("{d:?}"),
    }
    // Keys that cannot go together are refused by name.
    for (text, needle) in [
        (
            MATERIALS.replace("rod_wall_m", "mass_kg = 0.001\nrod_wall_m"),
            "tails.aerotail.mass_kg",
        ),
        (
            MATERIALS.replace("\"pet-film\"", "\"oak\""),
            "unknown material `oak`",
        ),
        (
            MATERIALS.replace("rod_outer_diameter_m = 0.002\n", ""),
            "tails.aerotail.rod_outer_diameter_m",
        ),
        (motor.replace("bitcraze-7x20", "nema17"), "controller.motor"),
    ] {
        let e = aerotail_lab::scene::parse(&scene, &text)
            .and_then(|s| s.cases(None))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "`{needle}` not in {e}");
    }
}

/// The design study as a sweep scene: with the tail's mass following its rod and plates
/// (`scenes/design/tail_length_area_coupled.toml`) the least-energy tail is inside the grid;
/// the same grid with the old study's fixed 0.1 g tail has it in the corner (the largest and
/// longest: energy ∝ (A l³)^−½).
#[test]
fn the_coupled_design_scene_has_an_interior_optimum_and_the_fixed_mass_one_a_corner() {
    let dir = common::scratch("aerotail-design", "study");
    let coupled = std::fs::read_to_string("scenes/design/tail_length_area_coupled.toml").unwrap();
    let fixed = coupled
        .replace("rod_material = \"carbon-tube\"\n", "mass_kg = 0.0001\n")
        .replace("rod_outer_diameter_m = 0.004\n", "")
        .replace("rod_wall_m = 0.0005\n", "")
        .replace("sheet_material = \"pet-film\"\n", "")
        .replace("sheet_thickness_m = 1e-4\n", "");
    let optimum = |name: &str, text: &str| {
        let scene = dir.join(format!("{name}.toml"));
        std::fs::write(&scene, text).unwrap();
        let o = aerotail()
            .arg("sweep")
            .arg(&scene)
            .args(["--engine", "planar", "--out"])
            .arg(dir.join(name))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s = read_json(&dir.join(name).join("summary.json"));
        let p = &s["planar_optimum"]["params"];
        (
            p["tails.aerotail.half_length_m"].as_f64().unwrap(),
            p["tails.aerotail.inducer_area_m2"].as_f64().unwrap(),
        )
    };
    let (l, a) = optimum("coupled", &coupled);
    println!("coupled: l = {l} m, A = {a} m²");
    assert!(l > 0.04 && l < 0.22 && a > 5e-4 && a < 50e-4, "{l} {a}");
    assert_eq!(optimum("fixed", &fixed), (0.22, 50e-4));
}

/// The design solver along the geometric family, on ideal motors that follow the robot
/// (`torque_to_gravity`): the family is dynamically similar (plugin/docs/model.md §7), so the best
/// AeroTail's and the best wheel's energies scale as `s⁴` (mass `s³`: `m^(4/3)`) and their ratio
/// is the same at every size, to rounding.
#[test]
fn the_best_designs_scale_with_the_closed_form_exponents() {
    let dir = common::scratch("aerotail-design", "similar");
    let scene = dir.join("similar.toml");
    std::fs::write(
        &scene,
        "[design]\nbody_mass_kg = 0.02\ntilt_deg = 30\ntorque_to_gravity = 1.5\n\
         [grid]\n\"design.body_mass_kg\" = [0.02, 2.0]\n",
    )
    .unwrap();
    let o = aerotail()
        .arg("sweep")
        .arg(&scene)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/cases.json")).unwrap())
            .unwrap();
    let e = |i: usize| rows[i]["design"]["electrical_j"].as_f64().unwrap();
    let peak = |i: usize| rows[i]["planar"]["peak_torque_nm"].as_f64().unwrap();
    let speed = |i: usize| rows[i]["planar"]["peak_speed_rad_s"].as_f64().unwrap();
    // Rows: (20 g, aerotail), (20 g, rw), (2 kg, aerotail), (2 kg, rw); s = 100^(1/3).
    let s = 100f64.cbrt();
    for (small, large) in [(0, 2), (1, 3)] {
        assert!((e(large) / e(small) / s.powi(4) - 1.0).abs() < 1e-9);
        assert!((peak(large) / peak(small) / s.powi(4) - 1.0).abs() < 1e-9);
        assert!((speed(large) / speed(small) * s.sqrt() - 1.0).abs() < 1e-9);
    }
    assert!((e(0) / e(1) - e(2) / e(3)).abs() < 1e-9 * e(0) / e(1));
}

/// `aerotail run` says when, for how long and by how much a limited motor fell short of the
/// law's torque (the saturated-fall scene: its 0.002 N·m motor is short from the first step),
/// and says nothing of the kind for a motor without limits.
#[test]
fn a_run_reports_its_motor_saturation() {
    let dir = common::scratch("aerotail-design", "saturation");
    let run = |scene: &str| {
        let o = aerotail()
            .args([
                "run", scene, "--engine", "planar", "--tail", "aerotail", "--out",
            ])
            .arg(dir.join(scene.replace('/', "_")))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let said = run("scenes/rapier/saturation_fall_pinned_aerotail.toml");
    assert!(
        said.contains("planar: the motor fell short of the law's torque from t = 0.000 s"),
        "{said}"
    );
    let said = run("scenes/paper/fig6_example.toml");
    assert!(!said.contains("fell short"), "{said}");
}

/// `aerotail run` with a DC motor of the table gives three energies: the draw without
/// regeneration, the draw with a regenerating driver and the mechanical work (with the copper
/// loss). As the algebra of `p = τ ω2 + i² R` says: `regen ≤ draw ≤ mechanical + copper` and
/// `draw ≥ 0`; `regen = ∫ τ ω2 dt + copper` (the run's own `energy_signed`); and this run brakes
/// its tail, so the old figure (mechanical plus copper, braking counted as a cost) is more
/// than the draw.
#[test]
fn a_run_on_a_table_motor_gives_its_electrical_energy() {
    let dir = common::scratch("aerotail-design", "electrical");
    let scene = dir.join("motor.toml");
    let text = MATERIALS.replace(
        "[run]",
        "[controller]\nmotor = \"bitcraze-7x20\"\ngear_ratio = 8\n\n[run]",
    );
    std::fs::write(&scene, text).unwrap();
    let o = aerotail()
        .arg("run")
        .arg(&scene)
        .args(["--engine", "planar", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let line = said
        .lines()
        .find(|l| l.starts_with("planar: electrical energy"))
        .unwrap_or_else(|| panic!("{said}"));
    assert!(
        line.contains("without regeneration") && line.contains("regenerating driver"),
        "{line}"
    );
    let nums: Vec<f64> = line
        .split(' ')
        .filter_map(|w| w.parse::<f64>().ok())
        .collect();
    let [draw, regen, mech, copper] = nums[..] else {
        panic!("{line}")
    };
    // Printed to 1e-6 J.
    let tol = 2e-6;
    assert!(copper > 0.0 && draw >= 0.0, "{line}");
    assert!(regen <= draw + tol && draw <= mech + copper + tol, "{line}");
    assert!(draw < mech + copper - 1e-4, "no braking seen: {line}");
    // The regenerating draw from the trajectory's own columns.
    let csv = std::fs::read_to_string(dir.join("out/planar.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let signed = col("energy_signed");
    let last: Vec<f64> = lines
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let e_signed = last[signed];
    assert!(
        (regen - (e_signed + copper)).abs() < 1e-3 * mech,
        "{line}: ∫τω2 = {e_signed}"
    );
}

/// A DC motor's supply power `p = τ ω2 + (τ/k)² R` on a synthetic run, integrated by
/// [`aerotail::design::run_energy`].
mod supply_energy {
    use aerotail::control::DcLimit;
    use aerotail::design::{run_energy, DcMotor};
    use aerotail::planar::Sample;

    fn dc(k: f64, r: f64) -> DcLimit {
        DcLimit {
            torque_constant_nm_a: k,
            resistance_ohm: r,
            voltage_v: 12.0,
            max_current_a: 10.0,
        }
    }

    /// Samples every `h` s on `[0, t_end]` of a torque and a speed; `energy_abs` is the run's
    /// `∫ |τ ω2| dt` in closed form (`mech`).
    fn series(
        h: f64,
        t_end: f64,
        tau: impl Fn(f64) -> f64,
        omega2: impl Fn(f64) -> f64,
        mech: impl Fn(f64) -> f64,
    ) -> Vec<Sample> {
        let n = (t_end / h).round() as usize;
        (0..=n)
            .map(|i| {
                let t = i as f64 * h;
                Sample {
                    t,
                    tau_motor: tau(t),
                    omega2: omega2(t),
                    energy_abs: mech(t),
                    ..Default::default()
                }
            })
            .collect()
    }

    /// Braking at constant speed: ω2 = 500 rad/s, k = 0.01 N·m/A, R = 2 Ω, τ = −0.01 N·m for
    /// 1 s. `τ ω2 = −5 W`, `i² R = 2 W`: the supply sees −3 W. A driver without regeneration
    /// draws 0 J, a regenerating one −3 J (the old figure, `∫|τ ω2| + ∫ i² R`, was 7 J). Through
    /// a 10:1 gear (`k_t` = 0.001 N·m/A at the motor, the output's figures as the table gives
    /// them, `k = N k_t`) the motor side's `(τ/N)(N ω2)` and `i = (τ/N)/k_t` give the same.
    #[test]
    fn braking_at_constant_speed_draws_nothing_without_regeneration() {
        let run = series(1e-3, 1.0, |_| -0.01, |_| 500.0, |t| 5.0 * t);
        let geared = DcMotor {
            torque_constant_nm_a: 0.001,
            resistance_ohm: 2.0,
            gear_ratio: 10.0,
            ..aerotail::design::motor("bitcraze-7x20").unwrap().clone()
        }
        .limit();
        for limit in [dc(0.01, 2.0), geared] {
            let e = run_energy(Some(&limit), &run);
            assert!(e.electrical_j.abs() < 1e-12, "{e:?}");
            assert!((e.electrical_regen_j + 3.0).abs() < 1e-12, "{e:?}");
            assert!((e.copper_j - 2.0).abs() < 1e-12, "{e:?}");
            assert!((e.mechanical_j - 5.0).abs() < 1e-12, "{e:?}");
        }
    }

    /// A free inertia `I` spun up from rest by `+τ` for `T` and stopped by `−τ` for `T`
    /// (`ω2 = τ t/I`, then `τ (2T − t)/I`, back to rest at `2T`). With `a = τ²/I` and the copper
    /// loss `c = (τ/k)² R`: the regenerating draw is `2 c T` (the kinetic energy comes back);
    /// without regeneration the spin-up draws `a T²/2 + c T` and the stop `c²/(2a)` (the power
    /// `c − a (2T − t)` is positive only for the last `c/a` s, here `c/a < T`); the mechanical
    /// work is `a T²`.
    #[test]
    fn spin_up_and_stop_at_rest_in_closed_form() {
        let (tau0, inertia, t1, k, r): (f64, f64, f64, f64, f64) = (0.01, 1e-5, 0.5, 0.01, 2.0);
        let (a, c) = (tau0 * tau0 / inertia, (tau0 / k).powi(2) * r);
        assert!(c / a < t1);
        let h = 1e-4;
        let up = series(h, t1, |_| tau0, |t| tau0 * t / inertia, |t| 0.5 * a * t * t);
        let down = series(
            h,
            t1,
            |_| -tau0,
            |s| tau0 * (t1 - s) / inertia,
            |s| a * t1 * t1 - 0.5 * a * (t1 - s).powi(2),
        );
        // The torque reverses at T: two samples there, the second with −τ.
        let run: Vec<Sample> = up
            .into_iter()
            .chain(down.into_iter().map(|s| Sample { t: s.t + t1, ..s }))
            .collect();
        let e = run_energy(Some(&dc(k, r)), &run);
        let draw = 0.5 * a * t1 * t1 + c * t1 + c * c / (2.0 * a);
        let regen = 2.0 * c * t1;
        // The trapezoids are exact on the linear pieces; the kink of max(0, p) costs O(a h²).
        assert!(
            (e.electrical_j - draw).abs() < a * h * h,
            "{e:?} against {draw}"
        );
        assert!(
            (e.electrical_regen_j - regen).abs() < 1e-9,
            "{e:?} against {regen}"
        );
        assert!((e.copper_j - 2.0 * c * t1).abs() < 1e-9, "{e:?}");
        assert!((e.mechanical_j - a * t1 * t1).abs() < 1e-12, "{e:?}");
        // Numbers: 2.45 J without regeneration, 2 J with it, 2.5 J mechanical (the old
        // figure: 4.5 J).
        assert!((draw - 2.45).abs() < 1e-12 && (regen - 2.0).abs() < 1e-12);
        // Without a motor model (an ideal torque source): no copper loss, the draw
        // `∫ max(0, τ ω2) dt` is the spin-up's `a T²/2` and the regenerating draw 0.
        let e = run_energy(None, &run);
        assert_eq!(e.copper_j, 0.0);
        assert!((e.electrical_j - 0.5 * a * t1 * t1).abs() < 1e-9, "{e:?}");
        assert!(e.electrical_regen_j.abs() < 1e-9, "{e:?}");
    }
}

/// `design --regenerative` ranks by the regenerating driver's draw and says so: the best of
/// each kind has the least `electrical_regen_j` of the feasible candidates; without the flag
/// the least `electrical_j`.
#[test]
fn design_ranks_by_the_draw_it_is_asked_for() {
    let base = common::scratch("aerotail-design", "regenerative");
    for regenerative in [false, true] {
        let dir = base.join(if regenerative { "regen" } else { "plain" });
        let mut args = vec![
            "design",
            "--body-mass",
            "0.02",
            "--height",
            "0.0812",
            "--tilt-deg",
            "30",
            "--motor",
            "bitcraze-7x20",
            "--gears",
            "16,32",
            "--no-3d",
        ];
        if regenerative {
            args.push("--regenerative");
        }
        let o = run(&args, &dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s = read_json(&dir.join("summary.json"));
        assert_eq!(s["regenerative"], regenerative);
        let verdict = s["verdict"].as_str().unwrap();
        let driver = if regenerative {
            "drawn through a regenerating driver"
        } else {
            "drawn through a driver without regeneration"
        };
        assert!(verdict.ends_with(driver), "{verdict}");
        let field = if regenerative {
            "electrical_regen_j"
        } else {
            "electrical_j"
        };
        let budget = s["budget_kg"].as_f64().unwrap();
        let csv = std::fs::read_to_string(dir.join("candidates.csv")).unwrap();
        let mut lines = csv.lines();
        let head = lines.next().unwrap().to_string();
        let cols: Vec<&str> = head.split(',').collect();
        let at = |name: &str| cols.iter().position(|h| *h == name).unwrap();
        for k in s["kinds"].as_array().unwrap() {
            let kind = k["kind"].as_str().unwrap();
            let best = &k["best"]["result"]["Ok"];
            let (e, r) = (
                best["electrical_j"].as_f64().unwrap(),
                best["electrical_regen_j"].as_f64().unwrap(),
            );
            assert!(r <= e, "{kind}: {r} > {e}");
            let least = csv_feasible(&csv, &at, kind, budget, field);
            assert_eq!(best[field].as_f64().unwrap(), least, "{kind} by {field}");
        }
    }
}

/// The least `field` of the feasible (balanced, within `budget`, unsaturated) rows of `kind` in
/// `candidates.csv` (the design's quoted column read as one field).
fn csv_feasible(
    csv: &str,
    at: &dyn Fn(&str) -> usize,
    kind: &str,
    budget: f64,
    field: &str,
) -> f64 {
    let mut least = f64::INFINITY;
    for l in csv.lines().skip(1) {
        // The design column is quoted and holds commas: split around it.
        let (pre, rest) = l.split_once(",\"").unwrap();
        let (_, post) = rest.split_once("\",").unwrap();
        let mut row: Vec<&str> = vec![pre, ""];
        row.extend(post.split(','));
        let f = |name: &str| row[at(name)];
        if f("kind") == kind
            && f("balanced") == "true"
            && f("added_mass_kg").parse::<f64>().unwrap() <= budget
            && f("saturated_s").parse::<f64>().unwrap() == 0.0
        {
            least = least.min(f(field).parse::<f64>().unwrap());
        }
    }
    least
}

/// No `NaN` or `inf` token in a text: a number that is not one never reaches a file.
fn assert_finite_text(what: &str, text: &str) {
    for token in text.split(|c: char| !c.is_ascii_alphanumeric()) {
        let t = token.to_ascii_lowercase();
        assert!(
            t != "nan" && t != "inf" && t != "infinity",
            "`{token}` in {what}:\n{text}"
        );
    }
}

/// The files and lines of a design run, all finite.
fn assert_finite_outputs(o: &std::process::Output, dir: &Path) {
    assert_finite_text("stdout", &String::from_utf8_lossy(&o.stdout));
    assert_finite_text("stderr", &String::from_utf8_lossy(&o.stderr));
    for f in ["summary.json", "report.md", "candidates.csv"] {
        assert_finite_text(f, &std::fs::read_to_string(dir.join(f)).unwrap());
    }
}

/// Issue 32, item 4: the reference robot from 60° in contact on its knife-edge foot. The best
/// wheel balances on the planar model but not in 3D: it is reported as failed, with why, and
/// the verdict does not compare it (it used to: "the AeroTail: 0.518 J against the wheel's
/// 1.753 J (3.38x)"). The AeroTail passes, so the answer is still a design (exit 0).
#[test]
fn design_judges_only_what_passed_its_3d_check() {
    let dir = common::scratch("aerotail-design", "failed-3d");
    let t = std::time::Instant::now();
    let o = run(
        &[
            "design",
            "--body-mass",
            "0.02",
            "--height",
            "0.0812",
            "--max-torque",
            "0.025",
            "--tilt-deg",
            "60",
            "--contact",
        ],
        &dir,
    );
    let said = String::from_utf8_lossy(&o.stdout);
    println!("{said}({:.1} s)", t.elapsed().as_secs_f64());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{said}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = read_json(&dir.join("summary.json"));
    let (a, w) = (&s["kinds"][0], &s["kinds"][1]);
    assert_eq!(a["passed"], true, "{a}");
    assert_eq!(a["check_3d"]["result"]["Ok"]["balanced"], true, "{a}");
    assert_eq!(w["passed"], false, "{w}");
    assert_eq!(w["check_3d"]["result"]["Ok"]["balanced"], false, "{w}");
    let why = w["failed_3d"].as_str().unwrap();
    assert!(
        why.contains("NOT balanced") && why.contains("degrees from upright"),
        "{why}"
    );
    let verdict = s["verdict"].as_str().unwrap();
    assert_eq!(
        verdict,
        "the AeroTail: the reaction wheel's best design fails its 3D check"
    );
    assert!(said.contains(&format!("verdict: {verdict}")), "{said}");
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("| rw (failed) |"), "{report}");
    assert!(report.contains(&format!("Verdict: {verdict}.")), "{report}");
    assert_finite_outputs(&o, &dir);
}

/// Issue 32, item 4: a robot too small for the physics (a milligram on a millimetre leg: both 3D
/// checks used to blow up at their first step and write NaN into summary.json and report.md)
/// is refused at input with the flag and its range named; so are a leg out of proportion to
/// its body and a robot larger than the range.
#[test]
fn design_refuses_a_robot_outside_its_physical_range() {
    let dir = common::scratch("aerotail-design", "range");
    for (mass, height, needle) in [
        (
            "1e-6",
            "0.001",
            "--body-mass = 1e-6: expected a body mass in kg from 0.001 to 10000",
        ),
        (
            "0.02",
            "0.001",
            "--height = 0.001: expected a leg in m from 0.01 to 100",
        ),
        ("1e5", "1", "--body-mass = 100000"),
        ("0.02", "2", "--height = 2 with --body-mass = 0.02"),
        ("100", "0.02", "--height = 0.02 with --body-mass = 100"),
    ] {
        let o = run(
            &[
                "design",
                "--body-mass",
                mass,
                "--height",
                height,
                "--max-torque",
                "1e-6",
                "--tilt-deg",
                "30",
            ],
            &dir,
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{mass} {height}: {err}");
        assert!(err.contains(needle), "`{needle}` not in {err}");
        assert!(!dir.join("summary.json").exists());
    }
}

/// Issue 32, item 12: `--gears` tries each ratio once, at most 16 of them, each from 0.1 to
/// 1000, and only on a direct-drive motor (an ideal motor or a geared one ignored them).
#[test]
fn design_gears_are_distinct_bounded_and_apply_only_to_a_direct_drive_motor() {
    let dir = common::scratch("aerotail-design", "gears");
    let base = [
        "design",
        "--body-mass",
        "0.02",
        "--height",
        "0.0812",
        "--tilt-deg",
        "30",
        "--no-3d",
    ];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend(extra);
        run(&a, &dir)
    };
    let o = with(&["--motor", "bitcraze-7x20", "--gears", "8,8,8.0,32,8"]);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(3),
        "{o:?}"
    );
    let s = read_json(&dir.join("summary.json"));
    assert_eq!(s["gears"], serde_json::json!([8.0, 32.0]));
    let csv = std::fs::read_to_string(dir.join("candidates.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "gear_ratio").unwrap();
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let mut gears: Vec<String> = rows
        .records()
        .map(|r| r.unwrap()[col].to_string())
        .collect();
    gears.sort();
    gears.dedup();
    assert_eq!(gears, ["32", "8"]);
    let seventeen: Vec<String> = (1..=17).map(|i| i.to_string()).collect();
    let seventeen = seventeen.join(",");
    for (extra, needle) in [
        (
            vec!["--motor", "bitcraze-7x20", "--gears", seventeen.as_str()],
            "--gears: 17 distinct ratios; expected at most 16",
        ),
        (
            vec!["--motor", "bitcraze-7x20", "--gears", "1,2,1e4"],
            "--gears = 10000: expected a gear ratio from 0.1 to 1000",
        ),
        (
            vec!["--motor", "bitcraze-7x20", "--gears", "0.01"],
            "--gears = 0.01",
        ),
        (
            vec!["--max-torque", "0.02", "--gears", "2"],
            "--gears with --max-torque",
        ),
        (
            vec!["--motor", "cubemars-ak80-9", "--gears", "2"],
            "--gears with --motor cubemars-ak80-9",
        ),
    ] {
        // Into a directory of its own: the answer's above refuses other inputs (issue 32).
        let mut a = base.to_vec();
        a.extend(&extra);
        let o = run(&a, &dir.join("refused"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {err}");
        assert!(err.contains(needle), "`{needle}` not in {err}");
    }
    // The bound is in the flag's help.
    let o = aerotail().args(["design", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("at most 16"), "{help}");
}

/// Issue 32, item 13: `design --help` promises `--list-motors`; it and `--list-materials` print
/// the tables with their figures and sources and need no other flag; with a run's flag they
/// are a usage error.
#[test]
fn design_lists_its_motors_and_materials() {
    let o = aerotail()
        .args(["design", "--list-motors"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for m in aerotail::design::MOTORS {
        assert!(
            said.contains(&format!("{}: {}", m.name, m.part)),
            "{}: {said}",
            m.name
        );
        assert!(said.contains(m.source.as_ref()), "{}: {said}", m.name);
        assert!(
            said.contains(&format!("stall {:.4} N m", m.stall_torque_nm())),
            "{}: {said}",
            m.name
        );
    }
    let o = aerotail()
        .args(["design", "--list-materials"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0));
    for m in aerotail::design::MATERIALS {
        assert!(
            said.contains(&format!(
                "{}: {}, {} kg/m^3",
                m.name, m.description, m.density_kg_m3
            )),
            "{}: {said}",
            m.name
        );
        assert!(said.contains(m.source), "{}: {said}", m.name);
    }
    let o = aerotail()
        .args(["design", "--list-motors", "--list-materials"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && said.contains("bitcraze-7x20") && said.contains("balsa"));
    let o = aerotail()
        .args(["design", "--list-motors", "--tilt-deg", "30"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--list-motors") && err.contains("--tilt-deg"),
        "{err}"
    );
    // A run still needs its flags.
    let o = aerotail()
        .args(["design", "--max-torque", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--tilt-deg") && err.contains("--out"), "{err}");
}

/// Issue 32, item 19: the flags of a URDF robot (`--support`, `--joint`, `--lenient-inertia`)
/// are refused for the reference family, by name (they were ignored, exit 0).
#[test]
fn design_refuses_robot_only_flags_without_a_robot() {
    let dir = common::scratch("aerotail-design", "robot-only");
    for (extra, flag) in [
        (vec!["--joint", "foo=1"], "--joint"),
        (vec!["--support", "a,b"], "--support"),
        (vec!["--lenient-inertia"], "--lenient-inertia"),
    ] {
        let mut a = vec![
            "design",
            "--body-mass",
            "0.02",
            "--height",
            "0.0812",
            "--max-torque",
            "0.025",
            "--tilt-deg",
            "30",
            "--no-3d",
        ];
        a.extend(extra);
        let o = run(&a, &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{a:?}: {err}");
        assert!(
            err.contains(&format!("{flag} applies only with --robot")),
            "{a:?}: {err}"
        );
        assert!(!dir.join("summary.json").exists());
    }
}

/// A run's length is checked against the planar model's steps before anything runs: a day
/// (8.6e8 steps) used to run every candidate into "too stiff", and a nanosecond into "an empty
/// run"; both are refused at input with the flag and the bound named.
#[test]
fn design_refuses_a_duration_beyond_its_steps() {
    let dir = common::scratch("aerotail-design", "steps");
    for (d, needle) in [
        (
            "86400",
            "--duration-s = 86400: 8.640e8 steps of the planar model",
        ),
        (
            "1e-9",
            "--duration-s = 1e-9: shorter than one step of the 3D check",
        ),
        (
            "1e300",
            "--duration-s = 1e300: expected a finite number > 0",
        ),
    ] {
        let o = run(
            &[
                "design",
                "--body-mass",
                "0.02",
                "--height",
                "0.0812",
                "--max-torque",
                "0.025",
                "--tilt-deg",
                "30",
                "--duration-s",
                d,
            ],
            &dir,
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{d}: {err}");
        assert!(err.contains(needle), "`{needle}` not in {err}");
    }
}

/// Issue 32, item 4: when no kind passes, the answer says so and the command exits 3. A gram on
/// a centimetre leg, on its knife-edge foot in contact: the best AeroTail and the best wheel
/// both balance on the planar model and both fall in 3D (the command used to exit 0 whenever a
/// kind had a planar design, and compare them).
#[test]
fn design_exits_3_when_no_kind_passes_its_3d_check() {
    let dir = common::scratch("aerotail-design", "none-passed");
    let t = std::time::Instant::now();
    let o = run(
        &[
            "design",
            "--body-mass",
            "0.001",
            "--height",
            "0.01",
            "--max-torque",
            "1e-4",
            "--tilt-deg",
            "30",
            "--contact",
        ],
        &dir,
    );
    let (said, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    println!("{said}{err}({:.1} s)", t.elapsed().as_secs_f64());
    assert_eq!(o.status.code(), Some(3), "{said}{err}");
    let s = read_json(&dir.join("summary.json"));
    for k in s["kinds"].as_array().unwrap() {
        assert!(k["best"].is_object(), "{k}");
        assert_eq!(k["passed"], false, "{k}");
        assert!(
            k["failed_3d"].as_str().unwrap().contains("NOT balanced"),
            "{k}"
        );
    }
    let verdict = "neither: the AeroTail's best design fails its 3D check, and the reaction \
                   wheel's best design fails its 3D check";
    assert_eq!(s["verdict"], verdict);
    assert!(
        err.contains(&format!("aerotail design: {verdict}")),
        "{err}"
    );
    assert_finite_outputs(&o, &dir);
}

/// Issue 32, item 4: a 3D check that blows up fails its kind, with the blow-up's message: a
/// gram on a 30 cm leg (ten times the family's) in contact, whose best AeroTail's 3D run gains
/// energy no input supplied. With no wheel under the budget, no kind passes: exit 3.
#[test]
fn design_fails_a_kind_whose_3d_check_blows_up() {
    let dir = common::scratch("aerotail-design", "blow-up");
    let o = run(
        &[
            "design",
            "--body-mass",
            "0.001",
            "--height",
            "0.299",
            "--max-torque",
            "0.01",
            "--tilt-deg",
            "30",
            "--contact",
        ],
        &dir,
    );
    let (said, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert_eq!(o.status.code(), Some(3), "{said}{err}");
    let s = read_json(&dir.join("summary.json"));
    let a = &s["kinds"][0];
    assert!(
        a["best"].is_object() && a["check_3d"]["result"]["Err"].is_string(),
        "{a}"
    );
    assert_eq!(a["passed"], false);
    assert!(a["failed_3d"].as_str().unwrap().contains("blew up"), "{a}");
    assert_eq!(
        s["verdict"],
        "neither: the AeroTail's best design fails its 3D check, and no reaction wheel works"
    );
    assert_finite_outputs(&o, &dir);
}

/// Issue 32, item 4: a run whose state went non-finite is judged an error, never a design with
/// NaN figures (the milligram robot's 3D checks wrote NaN into summary.json and report.md).
#[test]
fn a_run_that_went_non_finite_is_an_error_not_a_judgement() {
    use aerotail::control::{BalanceController, ControlModel};
    use aerotail::planar::Sample;
    use aerotail::urdf::{MonopodSpec, MonopodTail};
    use aerotail_lab::experiments::design::{judge, Motor};
    let params = MonopodSpec::reference(MonopodTail::Aerotail).robot_params();
    let law = BalanceController::new(
        aerotail::reference::REFERENCE_GAINS,
        ControlModel::of(&params),
    );
    let motor = Motor::Ideal {
        max_torque_nm: 0.025,
    };
    let mut run: Vec<Sample> = (0..10)
        .map(|i| Sample {
            t: i as f64 * 1e-3,
            theta1: std::f64::consts::PI,
            ..Default::default()
        })
        .collect();
    assert!(judge(&run, &law, &motor).is_ok_and(|e| e.balanced));
    run[3].theta1 = f64::NAN;
    let e = judge(&run, &law, &motor).unwrap_err();
    assert!(e.contains("non-finite at t = 0.0030 s"), "{e}");
    run[3].theta1 = std::f64::consts::PI;
    run[7].energy_abs = f64::INFINITY;
    assert!(judge(&run, &law, &motor).is_err());
}

/// `design.regenerative` in a `[design]` scene ranks the row's design by the regenerating draw:
/// the row and `designs.csv` carry both draws and the ranking, and the row's regenerating draw
/// is at most its draw without regeneration.
#[test]
fn a_design_scene_ranks_by_the_regenerating_draw_when_asked() {
    let dir = common::scratch("aerotail-design", "regenerative-scene");
    let mut said = Vec::new();
    for regenerative in [false, true] {
        let scene = dir.join(format!("regen_{regenerative}.toml"));
        std::fs::write(
            &scene,
            format!(
                "[design]\nbody_mass_kg = 0.02\ntilt_deg = 30\nmotor = \"bitcraze-7x20\"\n\
                 kinds = [\"rw\"]\nregenerative = {regenerative}\n\
                 [grid]\n\"design.tilt_deg\" = [30]\n"
            ),
        )
        .unwrap();
        let out = dir.join(format!("out_{regenerative}"));
        let o = aerotail()
            .arg("sweep")
            .arg(&scene)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rows: Vec<serde_json::Value> =
            serde_json::from_str(&std::fs::read_to_string(out.join("cases.json")).unwrap())
                .unwrap();
        let d = &rows[0]["design"];
        assert_eq!(d["regenerative"], regenerative, "{d}");
        let (e, r) = (
            d["electrical_j"].as_f64().unwrap(),
            d["electrical_regen_j"].as_f64().unwrap(),
        );
        assert!(r <= e, "{d}");
        let csv = std::fs::read_to_string(out.join("designs.csv")).unwrap();
        let head = csv.lines().next().unwrap();
        assert!(
            head.contains(",electrical_j,electrical_regen_j,mechanical_j,copper_j,regenerative,"),
            "{head}"
        );
        said.push((e, r));
    }
    // Ranked by the regenerating draw, the best wheel draws no more with regeneration than
    // the one ranked without it, and no less without regeneration (measured: the same wheel
    // both ways here, 0.739 J and 0.497 J; `design_ranks_by_the_draw_it_is_asked_for` checks
    // each ranking against every candidate).
    println!("{said:?}");
    let ((e0, r0), (e1, r1)) = (said[0], said[1]);
    assert!(r1 <= r0 && e1 >= e0, "{said:?}");
}
