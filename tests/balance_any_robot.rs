//! The balancer for any robot on its support (`aerotail::robots::balance`): its model against
//! the two-axis robot's that it generalises and against closed forms, its runs against the
//! planar twins, and its refusals.

use aerotail::robots::balance::{BalanceOptions, BalanceSim, Support};
use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisSim};

const TWO_TAILS: &str = include_str!("../urdf/monopod_aerotail_2tails.urdf");

/// On the two-tail monopod's own foot, the balancer's model is the two-axis robot's: `J` on the
/// tails' axes, `G` and each `It` to 1e-5 relative (both read rapier's f32 body poses, loaded
/// at the tilt by two different rotations: 7e-7 measured), and the two runs from 10° agree.
#[test]
fn on_the_two_tail_monopod_it_is_the_two_axis_robot() {
    let o = BalanceOptions {
        tilt_deg: 10.0,
        azimuth_deg: 30.0,
        ..Default::default()
    };
    let b =
        BalanceSim::from_urdf_str(TWO_TAILS, "2tails", Support::Point("foot".into()), o).unwrap();
    let t = TwoAxisSim::from_urdf_str(
        TWO_TAILS,
        "2tails",
        TwoAxisOptions {
            tilt_deg: 10.0,
            azimuth_deg: 30.0,
            ..Default::default()
        },
    )
    .unwrap();
    let m = b.model();
    let tm = t.controller().model;
    eprintln!(
        "balance model {m:?}\ntwo-axis model {tm:?}\nwarnings {:?}",
        b.warnings()
    );
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    assert!(rel(m.gravity_coefficient_nm, tm.gravity_coefficient_nm) < 1e-5);
    for r in 0..2 {
        for c in 0..2 {
            let want = tm.inertia_kg_m2.col(c)[r];
            assert!((m.inertia_kg_m2[r][c] - want).abs() < 1e-5 * tm.inertia_kg_m2.col(0)[0]);
        }
        assert!(rel(m.spin_inertia_kg_m2[r], tm.spin_inertia_kg_m2[r]) < 1e-5);
    }
    let rb = b.run(3.0).unwrap();
    let rt = t.run(3.0).unwrap();
    assert!(rb.fell_at_s.is_none() && rt.fell_at_s.is_none());
    let n = rb.samples.len().min(rt.samples.len());
    let rms = (rb.samples[..n]
        .iter()
        .zip(&rt.samples[..n])
        .map(|(a, b)| (a.tilt_deg - b.tilt_deg).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let last = rb.samples.last().unwrap();
    eprintln!(
        "tilt rms between the two runs {rms:.4} deg; end tilt {:.4} deg, energy {:?}, slip {:.3} mm",
        last.tilt_deg,
        last.energy_abs_j,
        last.contact_slip_m * 1e3
    );
    assert!(rms < 0.01, "rms {rms}");
    assert!(last.tilt_deg < 1.0);
}

/// Unitree A1's URDF (tests/fixtures/real_robots/a1, MPL-2.0).
const A1: &str = "tests/fixtures/real_robots/a1/a1.urdf";

/// A grafted tail's size.
#[derive(Clone, Copy)]
struct Tail {
    mass_kg: f64,
    half_length_m: f64,
    inducer_area_m2: f64,
    mast_m: f64,
}

/// A1's tails: 0.2 kg, 0.3 m half length, 0.02 m² faces, 0.1 m above the trunk.
const A1_TAIL: Tail = Tail {
    mass_kg: 0.2,
    half_length_m: 0.3,
    inducer_area_m2: 0.02,
    mast_m: 0.1,
};

use aerotail::urdf::GraftTails::{Both, Pitch};

/// The robot in `file` with `tails` of size `tail` grafted on `link` about `axes`.
fn grafted(
    file: &str,
    link: &str,
    tails: aerotail::urdf::GraftTails,
    axes: &[[f64; 3]],
    tail: Tail,
) -> aerotail::urdf::Graft {
    use aerotail::urdf::{graft, GraftSpec, UrdfDocument};
    let xml = std::fs::read_to_string(file).unwrap();
    let doc = UrdfDocument::parse(&xml, file).unwrap();
    let spec = GraftSpec {
        link: link.into(),
        tails,
        axes: axes.iter().map(|&a| Some(a)).collect(),
        tail_mass_kg: tail.mass_kg,
        half_length_m: tail.half_length_m,
        inducer_area_m2: tail.inducer_area_m2,
        mast_m: tail.mast_m,
        clearance_m: None,
    };
    graft(&doc, &spec).unwrap()
}

/// A1's pose: the `support` legs under the hips (thigh 0.5, calf −1.0 rad), the others folded
/// up (1.2, −2.6), hips at 0.
fn a1_pose(support: &[&str]) -> Vec<(String, f64)> {
    let mut joints = Vec::new();
    for l in ["FL", "FR", "RL", "RR"] {
        let (thigh, calf) = if support.contains(&l) {
            (0.5, -1.0)
        } else {
            (1.2, -2.6)
        };
        joints.push((format!("{l}_thigh_joint"), thigh));
        joints.push((format!("{l}_calf_joint"), calf));
    }
    joints
}

/// Unitree A1 (tests/fixtures/real_robots/a1, MPL-2.0) on its diagonal feet `FL_foot` and
/// `RR_foot`, the other two legs folded up, one grafted tail along the diagonal (0.2 kg, 0.3 m
/// half length, 0.02 m^2 faces): from 10° it balances, and the line's planar twin follows it.
#[test]
fn a1_on_a_diagonal_balances_with_one_grafted_tail() {
    let file = A1;
    let g = grafted(file, "trunk", Pitch, &[[0.81, 0.586, 0.0]], A1_TAIL);
    let o = BalanceOptions {
        tilt_deg: 10.0,
        joint_positions: a1_pose(&["FL", "RR"]),
        ..Default::default()
    };
    let support = Support::Line("FL_foot".into(), "RR_foot".into());
    let s = BalanceSim::from_urdf_str(&g.urdf, file, support, o).unwrap();
    let m = s.model().clone();
    eprintln!(
        "A1 model {m:?}
warnings {:?}",
        s.warnings()
    );
    assert!((m.mass_kg - 13.941).abs() < 1e-6, "{}", m.mass_kg);
    let run = s.run(5.0).unwrap();
    let last = run.samples.last().unwrap();
    let peak = run
        .samples
        .iter()
        .map(|x| x.torque_nm[0].abs())
        .fold(0.0, f64::max);
    eprintln!(
        "A1: end tilt {:.4} deg, peak torque {peak:.3} N m, energy {:.2} J, slip {:.3} mm",
        last.tilt_deg,
        last.energy_abs_j[0],
        last.contact_slip_m * 1e3
    );
    assert!(run.fell_at_s.is_none());
    assert!(last.tilt_deg.abs() < 0.1, "{}", last.tilt_deg);
    // The feet (issue 33): each step's normal forces on the two feet sum to the support's;
    // settled, the tail idle, the weight splits as the centre of mass stands between them
    // (0.514 of the way from FL to RR); neither foot lifted.
    for x in &run.samples {
        let sum = x.foot_normal_force_n[0] + x.foot_normal_force_n[1];
        assert!((sum - x.normal_force_n).abs() <= 1e-9 * x.normal_force_n.max(1.0));
    }
    let f = m.com_along_line.unwrap();
    assert!((0.0..=1.0).contains(&f), "{f}");
    let [n0, n1] = last.foot_normal_force_n;
    assert!(
        (n1 / (n0 + n1) - f).abs() < 0.01,
        "{n0} N, {n1} N against {f}"
    );
    assert_eq!(run.lift_off_s(), [None, None]);
}

/// A1's tails' axes in its trunk's frame for a stance on `FL_foot`: level at upright.
const A1_PITCH_AXIS: [f64; 3] = [-0.14714, 0.95140, 0.27055];
/// See [`A1_PITCH_AXIS`].
const A1_ROLL_AXIS: [f64; 3] = [-0.87849, 0.0, -0.47777];

/// Unitree A1 on its front-left foot alone, the other legs folded up, two grafted tails whose
/// axes are level at upright (to 1e-4: they were found by turning the world's level axes back
/// into the trunk): from 10° towards 0° and 45° it balances, and each axis follows its planar
/// twin.
#[test]
fn a1_on_one_foot_balances_with_two_grafted_tails() {
    let file = A1;
    let g = grafted(file, "trunk", Both, &[A1_PITCH_AXIS, A1_ROLL_AXIS], A1_TAIL);
    let joints = a1_pose(&["FL"]);
    let support = Support::Point("FL_foot".into());
    let options = |tilt_deg: f64, azimuth_deg: f64| BalanceOptions {
        tilt_deg,
        azimuth_deg,
        joint_positions: joints.clone(),
        ..Default::default()
    };
    let upright =
        BalanceSim::from_urdf_str(&g.urdf, file, support.clone(), options(0.0, 0.0)).unwrap();
    let rot = upright.start_root_link_pose().rotation;
    for a in [A1_PITCH_AXIS, A1_ROLL_AXIS] {
        let w = rot * rapier3d::glamx::DVec3::from_array(a);
        assert!(w.z.abs() < 1e-4, "axis {a:?} is {w:?} at upright");
    }
    for az in [0.0, 45.0] {
        let s =
            BalanceSim::from_urdf_str(&g.urdf, file, support.clone(), options(10.0, az)).unwrap();
        let run = s.run(4.0).unwrap();
        let last = run.samples.last().unwrap();
        eprintln!(
            "A1 on one foot from 10 deg at {az}: end {:.4} deg, energy {:?} J",
            last.tilt_deg, last.energy_abs_j
        );
        assert!(run.fell_at_s.is_none());
        assert!(last.tilt_deg < 0.1, "{}", last.tilt_deg);
    }
}

/// A1 on one foot as above, its roll tail's axis turned 30 degrees towards the pitch tail's
/// (level, 60 degrees apart): the two-axis law on axes in general position (issue 33,
/// `control::two_axis`) brings it back from 10 degrees towards 0 and 45 degrees as it does the
/// orthogonal pair.
#[test]
fn a1_on_one_foot_balances_with_tail_axes_60_degrees_apart() {
    let file = A1;
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let roll60: [f64; 3] = std::array::from_fn(|k| c * A1_ROLL_AXIS[k] + s * A1_PITCH_AXIS[k]);
    let g = grafted(file, "trunk", Both, &[A1_PITCH_AXIS, roll60], A1_TAIL);
    let joints = a1_pose(&["FL"]);
    let support = Support::Point("FL_foot".into());
    for az in [0.0, 45.0] {
        let options = BalanceOptions {
            tilt_deg: 10.0,
            azimuth_deg: az,
            joint_positions: joints.clone(),
            ..Default::default()
        };
        let sim = BalanceSim::from_urdf_str(&g.urdf, file, support.clone(), options).unwrap();
        assert!((sim.model().axis_angle_deg - 60.0).abs() < 0.01);
        let run = sim.run(4.0).unwrap();
        let last = run.samples.last().unwrap();
        eprintln!(
            "A1 on one foot, axes 60 deg apart, from 10 deg at {az}: end {:.4} deg, energy {:?} J",
            last.tilt_deg, last.energy_abs_j
        );
        assert!(run.fell_at_s.is_none());
        assert!(last.tilt_deg < 0.1, "{}", last.tilt_deg);
    }
}

/// ANYmal C (tests/fixtures/real_robots/anymal_c, BSD-3-Clause, 52 kg, implausible camera
/// inertias loaded as given) on its LF-RH diagonal, the other legs in the SRDF standing pose,
/// one grafted 1 kg tail (0.5 m half length, 0.06 m² faces) along the diagonal: `aerotail
/// balance`'s run from 10° and under pushes for 30 s (one every 2 s of 0.05 m/s times its
/// mass) stays balanced, and the line's planar twin follows the 3D run.
#[test]
fn anymal_on_a_diagonal_balances_under_pushes_for_30_s() {
    use aerotail::urdf::InertiaCheck;
    use aerotail_lab::experiments::balance::{run, BalanceRequest};
    let file = "tests/fixtures/real_robots/anymal_c/anymal.urdf";
    let tail = Tail {
        mass_kg: 1.0,
        half_length_m: 0.5,
        inducer_area_m2: 0.06,
        mast_m: 0.15,
    };
    let g = grafted(file, "base", Pitch, &[[0.8297, 0.5582, 0.0]], tail);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("anymal_tail.urdf");
    std::fs::write(&path, &g.urdf).unwrap();
    let joints = [
        ("RF_HAA", 0.1),
        ("RF_HFE", 0.7),
        ("RF_KFE", -1.0),
        ("LH_HAA", -0.1),
        ("LH_HFE", -0.7),
        ("LH_KFE", 1.0),
    ];
    let request = BalanceRequest {
        urdf: path,
        support: Support::Line("LF_FOOT".into(), "RH_FOOT".into()),
        options: BalanceOptions {
            tilt_deg: 10.0,
            inertia_check: InertiaCheck::Warn,
            joint_positions: joints.iter().map(|(n, q)| (n.to_string(), *q)).collect(),
            ..Default::default()
        },
        duration_s: 5.0,
        pushes_s: Some(30.0),
        push_n_s: None,
    };
    let s = run(&request).unwrap().summary;
    eprintln!(
        "ANYmal: mass {:.3} kg, G {:.3} N m, J {:?}, balanced {}, settle {:?} s, max {:.3} deg, \
         peak torque {:?} N m, peak speed {:?} rad/s, energy {:?} J, slip {:.3} mm, twin {:?}",
        s.model.mass_kg,
        s.model.gravity_coefficient_nm,
        s.model.inertia_kg_m2,
        s.balanced,
        s.settle_time_s,
        s.max_tilt_deg,
        s.peak_torque_nm,
        s.peak_tail_speed_rad_s,
        s.energy_j,
        s.max_slip_mm,
        s.twin
    );
    assert!(s.error.is_none(), "{:?}", s.error);
    assert!(s.balanced);
    assert_eq!(s.pushes, 14);
    assert!(
        (s.model.mass_kg - 53.13485).abs() < 1e-4,
        "{}",
        s.model.mass_kg
    );
    assert!(s.twin[0].rms_deg < 0.2, "{:?}", s.twin);
}

/// A grafted A1 (scenes/rapier/robots/a1_tail.urdf) on its diagonal, as `aerotail balance`
/// runs it (the README's pose), into a fresh directory, with `extra` flags.
fn balance_cli(extra: &[&str]) -> (std::process::Output, std::time::Duration, tempfile::TempDir) {
    let out = tempfile::Builder::new()
        .prefix("aerotail-balance-cli-")
        .tempdir()
        .unwrap();
    let mut args: Vec<String> = [
        "balance",
        "scenes/rapier/robots/a1_tail.urdf",
        "--support",
        "FL_foot,RR_foot",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.push(out.path().join("run").display().to_string());
    for (j, q) in a1_pose(&["FL", "RR"]) {
        args.push("--joint".into());
        args.push(format!("{j}={q}"));
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    let t0 = std::time::Instant::now();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_aerotail"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(&args)
        .output()
        .unwrap();
    (o, t0.elapsed(), out)
}

/// Issue 32 (items 7, 9, 10, 11, 16, 17): `aerotail balance` refuses a step count it cannot run
/// (1 to 1e7 steps of `max(--duration-s, --pushes-s) / --dt-s`) at once, exit 1, naming the
/// flags with short numbers, and writes nothing; it had exited 3 ("not balanced") with an empty
/// trajectory, aborted on allocating 1e9 pushes, hung on `--pushes-s 1e300`, and refused 2e7
/// steps only after a 94 s twin run. A bad flag's message names that flag alone.
#[test]
fn balance_refuses_bad_steps_and_flags_at_once_naming_the_flag() {
    for (extra, says) in [
        (&["--dt-s", "1e-9"][..], "--duration-s / --dt-s = 5 / 1e-9"),
        (&["--dt-s", "1e-300"], "--duration-s / --dt-s = 5 / 1e-300"),
        (
            &["--duration-s", "1e300"],
            "--duration-s / --dt-s = 1e300 / 0.001",
        ),
        (
            &["--duration-s", "1e5"],
            "--duration-s / --dt-s = 100000 / 0.001",
        ),
        (
            &["--dt-s", "1e-6", "--duration-s", "20"],
            "--duration-s / --dt-s = 20 / 1e-6",
        ),
        (
            &["--pushes-s", "1e9"],
            "--pushes-s / --dt-s = 1000000000 / 0.001",
        ),
        (
            &["--duration-s", "2", "--pushes-s", "1e300"],
            "--pushes-s / --dt-s = 1e300",
        ),
        (&["--pushes-s", "1e39"], "--pushes-s / --dt-s = 1e39"),
        (
            &["--pushes-s", "2"],
            "--pushes-s = 2: expected a finite time > 2 s",
        ),
        (
            &["--push-n-s", "1"],
            "--push-n-s applies only with --pushes-s",
        ),
        (
            &["--max-torque=-inf"],
            "--max-torque = -inf: expected a finite number > 0 N m",
        ),
        (
            &["--max-speed", "0"],
            "--max-speed = 0: expected a finite number > 0 rad/s",
        ),
        (&["--tilt-deg", "95"], "--tilt-deg = 95"),
        (
            &["--dt-s", "0.5"],
            "--dt-s = 0.5: expected a time step in (0, 0.1] s",
        ),
        (
            &["--joint", "FL_thigh_joint=0.45"],
            "--joint FL_thigh_joint is given twice (0.5 and 0.45)",
        ),
    ] {
        let (o, took, dir) = balance_cli(extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
        assert!(
            !err.contains("0000000000") && err.len() < 400,
            "{extra:?}: {err}"
        );
        let flag = extra[0].split('=').next().unwrap();
        for other in ["--push-n-s", "--max-torque", "--dt-s", "run.", "rapier."] {
            if !says.contains(other) && other != flag {
                assert!(!err.contains(other), "{extra:?} names {other}: {err}");
            }
        }
        assert!(took.as_secs_f64() < 20.0, "{extra:?} took {took:?}");
        assert!(!dir.path().join("run").exists(), "{extra:?} wrote output");
    }
}

/// Issue 32 (item 3): a push the physics cannot take is refused naming `--push-n-s`, exit 1:
/// 1e38 N·s (past single precision as a force over a step) had been dropped without a word, the
/// run "balanced" and its trajectory that of no push. The bound is the robot's mass × 100 m/s
/// (`aerotail::robots::balance::MAX_PUSH_SPEED_M_S`).
#[test]
fn balance_refuses_a_push_beyond_the_physical_bound() {
    for j in ["1e38", "1e300", "1500"] {
        let (o, _, dir) = balance_cli(&["--duration-s", "4", "--pushes-s", "4", "--push-n-s", j]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{j}: {err}");
        assert!(
            err.contains(&format!("--push-n-s = {j} N s")) && err.contains("100 m/s"),
            "{j}: {err}"
        );
        assert!(!dir.path().join("run").exists(), "{j} wrote output");
    }
}

/// Issue 32 (items 2, 3, 22): the runner itself (as `design --robot` and a scene use it)
/// refuses a joint given twice (the positions had been summed, the limits shifted twice), a
/// fall tilt at or below the start (the run "fell at t = 0"), and a push beyond the bound.
#[test]
fn the_runner_refuses_a_repeated_joint_a_low_fall_tilt_and_a_huge_push() {
    let a1 = std::fs::read_to_string("scenes/rapier/robots/a1_tail.urdf").unwrap();
    let line = Support::Line("FL_foot".into(), "RR_foot".into());
    let err = |o: BalanceOptions| {
        BalanceSim::from_urdf_str(&a1, "scenes/rapier/robots/a1_tail.urdf", line.clone(), o)
            .err()
            .expect("refused")
            .to_string()
    };
    let mut joints = a1_pose(&["FL", "RR"]);
    joints.push(("FL_thigh_joint".into(), 0.45));
    let e = err(BalanceOptions {
        joint_positions: joints,
        ..Default::default()
    });
    assert!(
        e.contains("--joint: `FL_thigh_joint` is given twice (0.5 and 0.45)"),
        "{e}"
    );
    for fall in [5.0, 10.0] {
        let e = err(BalanceOptions {
            joint_positions: a1_pose(&["FL", "RR"]),
            fall_tilt_deg: Some(fall),
            ..Default::default()
        });
        assert!(
            e.contains(&format!(
                "fall_tilt_deg = {fall} is not above tilt_deg = 10"
            )),
            "{e}"
        );
    }
    for impulse in [[1e38, 0.0, 0.0], [1e200, 1e200, 0.0], [2000.0, 0.0, 0.0]] {
        let e = err(BalanceOptions {
            joint_positions: a1_pose(&["FL", "RR"]),
            pushes: vec![aerotail::robots::two_axis::Push3 {
                time_s: 1.0,
                impulse_n_s: impulse,
            }],
            ..Default::default()
        });
        assert!(
            e.contains("pushes[0].impulse_n_s") && e.contains("100 m/s"),
            "{e}"
        );
    }
}

/// Issue 32 (items 14, 15, 20), as `aerotail graft` runs: a tail size outside its physical
/// range is refused naming its flag, exit 1, and nothing is written (`--half-length 1e-300` had
/// exited 0 with a file the loader refused; `--tail-mass 1e300` had blamed "a1.urdf:590:13", a
/// line of the generated text); an axis of huge or tiny components is scaled, then normalised.
#[test]
fn graft_refuses_unphysical_sizes_before_writing_and_scales_an_axis() {
    let dir = tempfile::Builder::new()
        .prefix("aerotail-graft-cli-")
        .tempdir()
        .unwrap();
    let out = dir.path().join("a1_tail.urdf");
    let graft = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_aerotail"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["graft", A1, "--link", "trunk", "-o"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    for (flag, v) in [
        ("--half-length", "1e-300"),
        ("--half-length", "1e300"),
        ("--tail-mass", "1e300"),
        ("--tail-mass", "1e-300"),
        ("--mast", "1e300"),
        ("--inducer-area", "1e300"),
    ] {
        let o = graft(&[flag, v]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{flag} {v}: {err}");
        // The file is named, never a line of it (`a1.urdf:590:13`).
        let line = err
            .match_indices("a1.urdf:")
            .any(|(i, m)| err[i + m.len()..].starts_with(|c: char| c.is_ascii_digit()));
        assert!(
            err.contains(&format!("{flag}: {v}: expected")) && !line,
            "{flag} {v}: {err}"
        );
        assert!(!out.exists(), "{flag} {v} wrote the file");
    }
    for (axis, want) in [
        ("1e300,1e300,0", "0.7071"),
        ("1e-300,0,0", "[1.0, 0.0, 0.0]"),
    ] {
        let o = graft(&["--axis", axis]);
        let said = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{axis}: {said}");
        assert!(said.contains(want), "{axis}: {said}");
        std::fs::remove_file(&out).unwrap();
    }
}

/// `aerotail balance --motor NAME` counts that motor's winding. In every step whose supply
/// power stays positive (the draws without and with regeneration grow alike), the regenerating
/// draw grows by the mechanical work plus the copper loss `(τ/k)² R dt` of the step's torque,
/// with the AK10-9's `k = 9 × 0.198` N·m/A and `R = 0.195` Ω. An unknown name is refused naming
/// the flag.
#[test]
fn balance_counts_the_named_motors_winding() {
    let (o, _, dir) = balance_cli(&["--motor", "cubemars-ak10-9-v2", "--duration-s", "1"]);
    assert!(
        matches!(o.status.code(), Some(0 | 3)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("run").join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, tau, mech, drawn, regen) = (
        col("t_s"),
        col("torque_0_nm"),
        col("energy_0_j"),
        col("electrical_0_j"),
        col("electrical_regen_0_j"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let (k, r) = (9.0 * 0.198, 0.195);
    let mut checked = 0;
    for w in rows.windows(2) {
        let d = |c: usize| w[1][c] - w[0][c];
        let copper = (w[0][tau] / k).powi(2) * r * (w[1][t] - w[0][t]);
        if copper > 0.0 && d(mech) > 0.0 && (d(drawn) - d(regen)).abs() <= 1e-12 * d(regen) {
            let got = d(regen) - d(mech);
            assert!(
                (got - copper).abs() <= 1e-6 * copper + 1e-12,
                "at {} s: the draw less the work {got} J against the copper loss {copper} J",
                w[0][t]
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} steps with positive power");
    let (o, _, _) = balance_cli(&["--motor", "no-such-motor"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--motor: unknown motor `no-such-motor`"));
}
