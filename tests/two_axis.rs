//! Two AeroTails balancing pitch and roll on a point foot, in 3D contact
//! (`aerotail::robots::two_axis`, `aerotail_lab::experiments::two_axis`).

use aerotail::control::Compensation;
use aerotail::robots::monopod::RobotError;
use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisRun, TwoAxisSim};
use aerotail_lab::experiments::two_axis::{twin_of, two_tail_spec, RunRow, TWO_TAIL_URDF};

const FILE: &str = "urdf/monopod_aerotail_2tails.urdf";

fn run(options: TwoAxisOptions, duration_s: f64) -> (RunRow, TwoAxisRun) {
    let sim = TwoAxisSim::from_urdf_str(TWO_TAIL_URDF, FILE, options.clone()).unwrap();
    let r = sim.run(duration_s).unwrap();
    let row = aerotail_lab::experiments::two_axis::row_of("test", "tilt", &options, &r);
    (row, r)
}

/// From 30° in every direction the full law balances within ±1° in under 2 s, and neither tail
/// needs more torque than one tail does for the same tilt along its own axis.
#[test]
fn every_azimuth_balances_from_30_degrees() {
    let (on_axis, _) = run(TwoAxisOptions::default(), 4.0);
    for k in 0..12 {
        let az = 30.0 * k as f64;
        let (r, _) = run(
            TwoAxisOptions {
                azimuth_deg: az,
                ..Default::default()
            },
            4.0,
        );
        assert!(r.balanced, "azimuth {az}: {r:?}");
        assert!(r.settle_time_s.unwrap() < 2.0, "azimuth {az}: {r:?}");
        for tail in 0..2 {
            assert!(
                r.peak_torque_nm[tail] <= on_axis.peak_torque_nm[0] * 1.001,
                "azimuth {az}: {r:?}"
            );
        }
        assert!(
            r.max_slip_mm < 2.0,
            "the ball foot rolls, it does not slide: {r:?}"
        );
    }
}

/// A tilt along one tail's axis never moves the other axis (the law and the robot are
/// symmetric), and the pitch axis alone is its planar twin: same peak torque and tail speed
/// within 1 %, θ1 within 0.5° RMS.
#[test]
fn one_axis_alone_is_its_planar_twin() {
    let t = twin_of(&two_tail_spec(None), 0, 30.0, 4.0).unwrap();
    assert!(t.rms_diff_deg < 0.5, "{t:?}");
    assert!(
        (t.peak_torque_nm[0] / t.peak_torque_nm[1] - 1.0).abs() < 0.01,
        "{t:?}"
    );
    assert!(
        (t.peak_tail_speed_rad_s[0] / t.peak_tail_speed_rad_s[1] - 1.0).abs() < 0.01,
        "{t:?}"
    );
    assert!(t.other_axis_max_deg < 0.01, "{t:?}");
    let roll = twin_of(&two_tail_spec(None), 1, 30.0, 4.0).unwrap();
    assert!(roll.other_axis_max_deg < 0.05, "{roll:?}");
    assert!(
        (roll.peak_torque_nm[0] / roll.peak_torque_nm[1] - 1.0).abs() < 0.01,
        "{roll:?}"
    );
}

/// The roll axis departs from its twin because its tail rides on a mast, where the body's own
/// motion adds airspeed: the departure grows with the mast's height.
#[test]
fn the_roll_departure_grows_with_the_roll_tail_height() {
    let rms: Vec<f64> = [0.1, 0.2, 0.3]
        .map(|h| {
            twin_of(&two_tail_spec(Some(h)), 1, 30.0, 3.0)
                .unwrap()
                .rms_diff_deg
        })
        .to_vec();
    assert!(rms[0] < rms[1] && rms[1] < rms[2], "{rms:?}");
}

/// The yaw's angular-momentum budget about the vertical through the contact: the change of
/// `L_z` equals the drag's torque about it, integrated, up to rapier's multibody error, which
/// shrinks with the sub-steps (residual 2.3e-5 kg·m²/s at 1, 3.0e-6 at 4 from 30° at azimuth
/// 30°). With one sub-step that error alone fails the law without the Euler term on the
/// diagonal; with the default four it balances, as it does in an independent engine.
#[test]
fn the_yaw_budget_closes_as_the_substeps_refine() {
    let o = |c, iterations| TwoAxisOptions {
        azimuth_deg: 30.0,
        compensation: c,
        solver_iterations: iterations,
        ..Default::default()
    };
    let residual = |r: &RunRow| (r.yaw_momentum_gain - r.yaw_torque_impulse).abs();
    let (one, _) = run(o(Compensation::ALL, 1), 4.0);
    let (four, _) = run(o(Compensation::ALL, 4), 4.0);
    eprintln!(
        "yaw budget residual: {:e} (1 sub-step), {:e} (4)",
        residual(&one),
        residual(&four)
    );
    assert!(residual(&four) < residual(&one) / 5.0, "{one:?} {four:?}");
    let no_euler = Compensation {
        euler: false,
        ..Compensation::ALL
    };
    let (coarse, _) = run(o(no_euler, 1), 4.0);
    let (fine, _) = run(o(no_euler, 4), 4.0);
    assert!(!coarse.balanced, "{coarse:?}");
    assert!(fine.balanced, "{fine:?}");
}

/// The same budget with rapier handed a floor of 1 % on the tails' smallest principal moment
/// (`aerotail::rapier::multibody_rod`: rapier 0.36 computes a thin rod's world inertia wrongly
/// once it is oblique, as the tails are when the robot yaws). It is not what leaves the
/// residual: with the floor it is the same to 0.3 % (2.26e-5 at 1 sub-step, 2.95e-6 at 4), the
/// final yaw within 0.5°.
#[test]
fn the_yaw_budget_with_the_inertia_floor() {
    let o = |iterations, floor| TwoAxisOptions {
        azimuth_deg: 30.0,
        solver_iterations: iterations,
        inertia_floor: floor,
        ..Default::default()
    };
    let residual = |r: &RunRow| (r.yaw_momentum_gain - r.yaw_torque_impulse).abs();
    for n in [1, 4] {
        let (plain, _) = run(o(n, None), 4.0);
        let (floored, _) = run(o(n, Some(1e-2)), 4.0);
        eprintln!(
            "{n} sub-step(s): yaw budget residual {:e} (file's inertia), {:e} (floor 1e-2); final \
             yaw {:.3} and {:.3} deg",
            residual(&plain),
            residual(&floored),
            plain.final_yaw_deg,
            floored.final_yaw_deg
        );
        assert!(plain.balanced && floored.balanced);
        let (a, b) = (residual(&plain), residual(&floored));
        assert!((a - b).abs() < 0.01 * a, "{a:e} {b:e}");
        assert!((plain.final_yaw_deg - floored.final_yaw_deg).abs() < 1.0);
    }
}

/// In still air with the motors off, nothing adds energy: the robot falls, and its kinetic
/// plus potential energy never rises above the start.
#[test]
fn a_passive_robot_never_gains_energy() {
    let mut sim = TwoAxisSim::from_urdf_str(
        TWO_TAIL_URDF,
        FILE,
        TwoAxisOptions {
            tilt_deg: 10.0,
            azimuth_deg: 45.0,
            gains: aerotail::control::PdGains { kp: 0.0, kd: 0.0 },
            limits: aerotail::control::MotorLimits {
                max_torque_nm: Some(0.0),
                max_speed_rad_s: None,
                dc: None,
            },
            ..Default::default()
        },
    )
    .unwrap();
    let e0 = sim.mechanical_energy_j();
    for _ in 0..600 {
        sim.step().unwrap();
        assert!(
            sim.mechanical_energy_j() <= e0 + 1e-6,
            "{} > {e0}",
            sim.mechanical_energy_j()
        );
    }
}

#[test]
fn bad_input_names_the_key_or_the_joint() {
    let one_tail = include_str!("../urdf/monopod_aerotail.urdf");
    let err = TwoAxisSim::from_urdf_str(one_tail, "one.urdf", TwoAxisOptions::default())
        .err()
        .unwrap();
    let msg = err.to_string();
    assert!(
        msg.contains("one.urdf") && msg.contains("roll_tail_joint"),
        "{msg}"
    );
    for (field, o) in [
        (
            "tilt_deg",
            TwoAxisOptions {
                tilt_deg: 95.0,
                ..Default::default()
            },
        ),
        (
            "azimuth_deg",
            TwoAxisOptions {
                azimuth_deg: f64::NAN,
                ..Default::default()
            },
        ),
        (
            "rapier.dt_s",
            TwoAxisOptions {
                dt_s: 0.0,
                ..Default::default()
            },
        ),
    ] {
        match TwoAxisSim::from_urdf_str(TWO_TAIL_URDF, FILE, o) {
            Err(RobotError::Option { field: f, .. }) => assert_eq!(f, field),
            Err(e) => panic!("{field}: {e}"),
            Ok(_) => panic!("{field} accepted"),
        }
    }
}

/// Rolling without slipping: from 30° at every azimuth the ball's material point at the contact
/// never slides more than 0.05 mm (`∫ (v + ω × (p − c)) dt`, 0 for pure rolling), and on the
/// tails' axes, where nothing yaws, the foot link's origin (the ball's bottom when upright)
/// moves `r (θ − sin θ)` = 0.024 mm, as a rolling 1 mm ball's does; pivoting about the ball's
/// centre would move it `r sin θ` = 0.5 mm.
#[test]
fn the_ball_foot_rolls_without_slipping() {
    let r = 1e-3;
    let theta = 30f64.to_radians();
    let rolling_mm = 1e3 * r * (theta - theta.sin());
    for k in 0..12 {
        let az = 30.0 * k as f64;
        let (row, _) = run(
            TwoAxisOptions {
                azimuth_deg: az,
                ..Default::default()
            },
            4.0,
        );
        assert!(row.balanced, "azimuth {az}: {row:?}");
        assert!(row.max_contact_slip_mm <= 0.05, "azimuth {az}: {row:?}");
        if k % 3 == 0 {
            assert!(
                (row.max_slip_mm - rolling_mm).abs() < 0.01,
                "azimuth {az}: foot moved {} mm, rolling gives {rolling_mm} mm",
                row.max_slip_mm
            );
        }
    }
}

/// Mirror symmetry: a start on the roll tail's axis (azimuth 90° or 270°) stays in that axis's
/// plane. The robot is symmetric about it, so the yaw and the idle pitch tail's torque are zero;
/// measured 2e-7° and 1e-12 N·m (under 0.01° and 1e-8 N·m). On the pitch axis (0°, 180°) the
/// same bounds are not met: 0.014° and 2.8e-8 N·m, from f32 rounding inside rapier's
/// multibody step (1e-7 rad/s of roll and yaw rate after the first step, with the pitch tail
/// at 114 rad/s), which the free yaw then amplifies; that is asserted near its measured size,
/// so a change that makes it worse shows.
#[test]
fn on_axis_starts_keep_mirror_symmetry() {
    for (az, yaw_bound, torque_bound) in [
        (90.0, 0.01, 1e-8),
        (270.0, 0.01, 1e-8),
        (0.0, 0.02, 4e-8),
        (180.0, 0.02, 4e-8),
    ] {
        let (row, r) = run(
            TwoAxisOptions {
                azimuth_deg: az,
                ..Default::default()
            },
            4.0,
        );
        let idle = if az % 180.0 == 0.0 { 1 } else { 0 };
        let idle_torque = r
            .samples
            .iter()
            .map(|s| s.torque_nm[idle].abs())
            .fold(0.0, f64::max);
        eprintln!(
            "azimuth {az}: max yaw {}°, idle torque {idle_torque:e} N·m",
            row.max_yaw_deg
        );
        assert!(row.max_yaw_deg < yaw_bound, "azimuth {az}: {row:?}");
        assert!(
            idle_torque < torque_bound,
            "azimuth {az}: idle tail {idle_torque} N·m"
        );
    }
}

/// The upstream behaviour the crate's contact settings work around: with rapier 0.36's
/// friction solved only after positions move (`friction_in_bias_pass = false`) and its soft
/// contacts, the normal push-out impulse, 8 cm below the centre of mass, turns the robot about
/// its centre of mass and the ball pivots about its own centre instead of rolling: the foot
/// moves about `r sin θ` (0.5 mm from 30°). When this fails, upstream rolls the ball.
#[test]
fn upstream_rapier_friction_after_the_push_out_pivots_the_ball() {
    let (row, _) = run(
        TwoAxisOptions {
            contact: aerotail::rapier::ContactSettings {
                recycling: false,
                ..aerotail::rapier::ContactSettings::RAPIER
            },
            ..Default::default()
        },
        4.0,
    );
    eprintln!("rapier's friction: foot moved {} mm", row.max_slip_mm);
    assert!(row.max_slip_mm > 0.3, "{row:?}");
}

/// The console table's settling time, yaw and slip are those of a law's balanced runs: where
/// none balanced they read "—", not 0 (a run that fell from 45° had turned, and slid).
#[test]
fn the_table_shows_a_dash_where_no_run_balanced() {
    use aerotail_lab::experiments::two_axis::TwoAxisSummary;
    let (good, _) = run(
        TwoAxisOptions {
            azimuth_deg: 45.0,
            ..Default::default()
        },
        3.0,
    );
    assert!(good.balanced && good.max_yaw_deg > 0.5, "{good:?}");
    let summary = |row: RunRow| TwoAxisSummary {
        inertia_kg_m2: [[1.0, 0.0], [0.0, 1.0]],
        gravity_coefficient_nm: 1.0,
        spin_inertia_kg_m2: [1.0; 2],
        runs: vec![row],
        twins: vec![],
    };
    let line = |row: RunRow| {
        let table = aerotail_lab::report::two_axis_table(&summary(row));
        let line = table
            .lines()
            .find(|l| l.trim_start().starts_with("test"))
            .unwrap_or_else(|| panic!("no row for the law: {table}"))
            .to_string();
        (line, table)
    };
    // Balanced: its figures.
    let (l, table) = line(good.clone());
    assert!(l.contains("1/1"), "{table}");
    let settle = format!("{:.2}", good.settle_time_s.unwrap());
    let yaw = format!("{:.0}°", good.max_yaw_deg);
    assert!(l.contains(&settle) && l.contains(&yaw), "{table}");
    // The same run, fallen: no figure is shown as a zero.
    let fell = RunRow {
        balanced: false,
        fell_at_s: Some(1.0),
        settle_time_s: None,
        ..good
    };
    let (l, table) = line(fell);
    assert!(l.contains("0/1"), "{table}");
    assert_eq!(l.matches('—').count(), 3, "{table}");
    assert!(!l.contains("0.00") && !l.contains(" 0°"), "{table}");
    assert!(
        table.contains("balanced runs"),
        "the table says what its figures are: {table}"
    );
}

/// The study's options come from `aerotail two-axis`'s flags: a bad one is refused naming the
/// flag (`--duration-s`), not a field of the code (`duration_s`), before anything runs.
#[test]
fn a_bad_study_option_names_its_flag() {
    use aerotail_lab::experiments::two_axis::{run as study, StudyOptions};
    let bad = [
        (
            StudyOptions {
                duration_s: f64::NAN,
                ..Default::default()
            },
            "--duration-s",
        ),
        (
            StudyOptions {
                pushes_s: -1.0,
                ..Default::default()
            },
            "--pushes-s",
        ),
        (
            StudyOptions {
                tilts_deg: vec![95.0],
                ..Default::default()
            },
            "--tilts",
        ),
        (
            StudyOptions {
                azimuths_deg: vec![],
                ..Default::default()
            },
            "--azimuths",
        ),
    ];
    for (options, flag) in bad {
        let e = study(&options).err().expect("refused").to_string();
        assert!(e.contains(flag), "{flag}: {e}");
    }
}

/// The three energies of a run, per tail: the supply's draw through a regenerating driver is
/// the signed work plus the copper loss, so it equals the signed work on ideal motors; the draw
/// without regeneration lies between it and the mechanical work plus the loss, and never falls.
#[test]
fn the_runs_three_energies_bound_each_other() {
    use aerotail::control::MotorLimits;
    let motor = aerotail::design::motor("faulhaber-1524-006sr").unwrap();
    for dc in [None, Some(motor.limit())] {
        let (_, r) = run(
            TwoAxisOptions {
                limits: MotorLimits {
                    dc,
                    ..Default::default()
                },
                ..Default::default()
            },
            2.0,
        );
        let mut last_drawn = [0.0f64; 2];
        for s in &r.samples {
            for (i, last) in last_drawn.iter_mut().enumerate() {
                let (mech, signed) = (s.energy_abs_j[i], s.energy_signed_j[i]);
                let (drawn, regen) = (s.energy_drawn_j[i], s.energy_regen_j[i]);
                let copper = regen - signed;
                match dc {
                    None => assert!(copper.abs() <= 1e-12 * mech.max(1e-12), "{s:?}"),
                    Some(_) => assert!(copper >= -1e-12, "{s:?}"),
                }
                assert!(drawn + 1e-12 >= regen && drawn + 1e-12 >= 0.0, "{s:?}");
                assert!(drawn <= mech + copper + 1e-12, "{s:?}");
                assert!(drawn + 1e-15 >= *last, "{s:?}");
                *last = drawn;
            }
        }
        let last = r.samples.last().unwrap();
        assert!(
            last.energy_drawn_j[0] > 0.0,
            "the pitch tail worked: {last:?}"
        );
        if dc.is_some() {
            assert!(
                last.energy_regen_j[0] > last.energy_signed_j[0],
                "copper loss"
            );
        }
    }
}
