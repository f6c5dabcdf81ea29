//! Headless Bevy: any robot of `aerotail::robots::balance`, spawned on its support with
//! `spawn_balancing_robot` and balanced by `Balancer` (the engine-free `BalanceLaw`), follows the
//! rapier runner (`BalanceSim::run`) on the same file with the same options.

use aerotail::robots::balance::{BalanceOptions, BalanceRun, BalanceSim, HeldJoints, Support};
use bevy::prelude::*;
use bevy_aerotail::{
    spawn_balancing_robot, BalancerTelemetry, BalancingRobot, BalancingSpawnOptions,
};

mod support;

/// Spawns `sim`'s robot into `app` now (the commands applied).
fn spawn(app: &mut App, sim: &BalanceSim) -> BalancingRobot {
    let world = app.world_mut();
    let mut queue = bevy::ecs::world::CommandQueue::default();
    let mut commands = Commands::new(&mut queue, world);
    let spawned =
        spawn_balancing_robot(&mut commands, sim, &BalancingSpawnOptions::default()).unwrap();
    queue.apply(world);
    spawned
}

/// A Bevy run of `sim`'s robot for `steps` steps of the sim's `dt`: the tilt after each step,
/// degrees, and the last telemetry.
fn bevy_run(sim: &BalanceSim, steps: usize) -> (BalancingRobot, Vec<f64>, BalancerTelemetry) {
    let g = sim.robot().world.gravity;
    let mut app = support::app(sim.options().dt_s as f32, Vec3::new(g.x, g.y, g.z));
    let robot = spawn(&mut app, sim);
    let mut tilt = Vec::with_capacity(steps);
    let mut last = BalancerTelemetry::default();
    for _ in 0..steps {
        app.update();
        last = app
            .world()
            .get::<BalancerTelemetry>(robot.root)
            .unwrap()
            .clone();
        assert!(last.problem.is_none(), "{:?}", last.problem);
        tilt.push(last.tilt_rad.to_degrees());
    }
    (robot, tilt, last)
}

/// Tilt RMS of Bevy (after step `k`) against the runner's sample `k + 1` (the state at the start
/// of its step `k + 1`), degrees.
fn rms_vs_runner(bevy: &[f64], run: &BalanceRun) -> f64 {
    let n = bevy.len().min(run.samples.len() - 1);
    ((0..n)
        .map(|k| (bevy[k] - run.samples[k + 1].tilt_deg).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt()
}

/// The tilt RMS the two-tail monopod keeps between Bevy (impulse joints) and the rapier runner
/// (multibody) over 3 s from 10° at azimuth 30°, degrees: measured 0.0088° (both end near
/// 0.012°), bound a little above.
const POINT_RMS_DEG: f64 = 0.015;

#[test]
fn two_tail_monopod_on_its_ball_balances_in_bevy_like_the_rapier_runner() {
    let file = "monopod_aerotail_2tails.urdf";
    let xml = include_str!("../../urdf/monopod_aerotail_2tails.urdf");
    let options = BalanceOptions {
        tilt_deg: 10.0,
        azimuth_deg: 30.0,
        ..Default::default()
    };
    let sim = BalanceSim::from_urdf_str(xml, file, Support::Point("foot".into()), options).unwrap();
    let steps = (3.0 / sim.options().dt_s).round() as usize;
    let (robot, tilt, last) = bevy_run(&sim, steps);
    assert_eq!(robot.feet.len(), 1);
    assert!(robot.tails.iter().all(Option::is_some));
    assert!(robot.held.is_empty());
    let run = sim.run(3.0).unwrap();
    assert!(run.fell_at_s.is_none());
    let rms = rms_vs_runner(&tilt, &run);
    let end = tilt[tilt.len() - 1];
    let want = run.samples.last().unwrap();
    println!(
        "point: tilt RMS Bevy vs rapier {rms:.4} deg over {} steps; ends at {end:.4} deg (rapier \
         {:.4}); energy Bevy {:?} J, rapier {:?} J",
        tilt.len(),
        want.tilt_deg,
        last.energy_abs_j,
        want.energy_abs_j
    );
    assert!(end.abs() < 1.0, "ends at {end} deg");
    assert!(rms < POINT_RMS_DEG, "tilt RMS {rms} deg");
    let (e, w) = (last.energy_abs_j, want.energy_abs_j);
    assert!(
        ((e[0] + e[1]) / (w[0] + w[1]) - 1.0).abs() < ENERGY_REL,
        "energy {e:?} J vs {w:?} J"
    );
}

/// A small box on two ball feet 10 cm apart along `x`, with a head on a revolute neck (about
/// `x`, held by the runner's motors, started at 0.2 rad so the centre of mass is off the
/// feet's plane), and one tail grafted at the body about `x`, along the line of the feet.
const BOX_ON_TWO_FEET: &str = r#"<robot name="box_on_two_feet">
  <link name="body">
    <inertial><origin xyz="0 0 0.1"/><mass value="0.02"/>
      <inertia ixx="3e-6" ixy="0" ixz="0" iyy="4.17e-6" iyz="0" izz="4.17e-6"/></inertial>
    <collision name="box"><origin xyz="0 0 0.1"/><geometry><box size="0.04 0.03 0.03"/></geometry></collision>
  </link>
  <joint name="left_ankle" type="fixed"><origin xyz="-0.05 0 0"/>
    <parent link="body"/><child link="left_foot"/></joint>
  <link name="left_foot">
    <collision name="ball"><geometry><sphere radius="0.005"/></geometry></collision>
  </link>
  <joint name="right_ankle" type="fixed"><origin xyz="0.05 0 0"/>
    <parent link="body"/><child link="right_foot"/></joint>
  <link name="right_foot">
    <collision name="ball"><geometry><sphere radius="0.005"/></geometry></collision>
  </link>
  <joint name="neck" type="revolute"><origin xyz="0 0 0.12"/>
    <parent link="body"/><child link="head"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="10"/></joint>
  <link name="head">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.002"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
    <collision name="ball"><origin xyz="0 0 0.02"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
</robot>"#;

/// The line robot's tilt RMS between Bevy and the rapier runner over 3 s from 10°, degrees:
/// measured 0.0004° (the neck held by the runner's spring as an absolute one; with the impulse
/// joint's own acceleration-based scaling it was 0.24°), bound a little above.
const LINE_RMS_DEG: f64 = 0.002;

/// The motors' work, Bevy against the runner, relative: measured 0.09 % (point, both tails) and
/// 2e-7 (line).
const ENERGY_REL: f64 = 0.005;

#[test]
fn box_on_a_line_of_two_feet_balances_in_bevy_like_the_rapier_runner() {
    use aerotail::urdf::{graft, GraftSpec, GraftTails, UrdfDocument};
    let file = "box_on_two_feet.urdf";
    let doc = UrdfDocument::parse(BOX_ON_TWO_FEET, file).unwrap();
    let grafted = graft(
        &doc,
        &GraftSpec {
            link: "body".into(),
            tails: GraftTails::Pitch,
            axes: vec![Some([1.0, 0.0, 0.0])],
            mast_m: 0.1,
            ..Default::default()
        },
    )
    .unwrap();
    let options = BalanceOptions {
        tilt_deg: 10.0,
        joint_positions: vec![("neck".into(), 0.2)],
        held: HeldJoints::STIFF_PD,
        ..Default::default()
    };
    let support = Support::Line("left_foot".into(), "right_foot".into());
    let sim = BalanceSim::from_urdf_str(&grafted.urdf, file, support, options).unwrap();
    println!(
        "line: model {:?}, warnings {:?}",
        sim.model(),
        sim.warnings()
    );
    let steps = (3.0 / sim.options().dt_s).round() as usize;
    let (robot, tilt, last) = bevy_run(&sim, steps);
    assert_eq!(robot.feet.len(), 2);
    assert!(robot.tails[0].is_some() && robot.tails[1].is_none());
    assert_eq!(robot.held, vec!["neck".to_string()]);
    let run = sim.run(3.0).unwrap();
    assert!(run.fell_at_s.is_none());
    let rms = rms_vs_runner(&tilt, &run);
    let end = tilt[tilt.len() - 1];
    let want = run.samples.last().unwrap();
    println!(
        "line: tilt RMS Bevy vs rapier {rms:.4} deg over {} steps; starts {:.4} deg (rapier \
         {:.4}), ends at {end:.4} deg (rapier {:.4}); energy Bevy {:?} J, rapier {:?} J",
        tilt.len(),
        tilt[0],
        run.samples[1].tilt_deg,
        want.tilt_deg,
        last.energy_abs_j,
        want.energy_abs_j
    );
    assert!(end.abs() < 1.0, "ends at {end} deg");
    assert!(rms < LINE_RMS_DEG, "tilt RMS {rms} deg");
    let (e, w) = (last.energy_abs_j[0], want.energy_abs_j[0]);
    assert!((e / w - 1.0).abs() < ENERGY_REL, "energy {e} J vs {w} J");
}

/// Unitree A1 (tests/fixtures/real_robots/a1, MPL-2.0, 13.7 kg) on its front-left foot alone,
/// the other legs folded, two grafted tails (0.2 kg, 0.3 m half length, 0.02 m² faces) on axes
/// level at upright: Bevy balances it from 10° as the rapier runner does.
#[test]
fn a1_on_one_foot_balances_in_bevy_like_the_rapier_runner() {
    use aerotail::urdf::{graft, GraftSpec, GraftTails, UrdfDocument};
    let file = "../tests/fixtures/real_robots/a1/a1.urdf";
    let xml = std::fs::read_to_string(file).unwrap();
    let doc = UrdfDocument::parse(&xml, file).unwrap();
    let grafted = graft(
        &doc,
        &GraftSpec {
            link: "trunk".into(),
            tails: GraftTails::Both,
            axes: vec![Some(A1_PITCH_AXIS), Some(A1_ROLL_AXIS)],
            tail_mass_kg: 0.2,
            half_length_m: 0.3,
            inducer_area_m2: 0.02,
            mast_m: 0.1,
            clearance_m: None,
        },
    )
    .unwrap();
    let mut joints = vec![
        ("FL_thigh_joint".to_string(), 0.5),
        ("FL_calf_joint".to_string(), -1.0),
    ];
    for l in ["FR", "RL", "RR"] {
        joints.push((format!("{l}_thigh_joint"), 1.2));
        joints.push((format!("{l}_calf_joint"), -2.6));
    }
    let options = BalanceOptions {
        tilt_deg: 10.0,
        dt_s: 2e-3,
        joint_positions: joints,
        ..Default::default()
    };
    let support = Support::Point("FL_foot".into());
    let sim = BalanceSim::from_urdf_str(&grafted.urdf, file, support, options).unwrap();
    let steps = (3.0 / sim.options().dt_s).round() as usize;
    let (_, tilt, last) = bevy_run(&sim, steps);
    let run = sim.run(3.0).unwrap();
    let rms = rms_vs_runner(&tilt, &run);
    let end = tilt[tilt.len() - 1];
    let want = run.samples.last().unwrap();
    println!(
        "A1 on one foot: tilt RMS Bevy vs rapier {rms:.4} deg; ends at {end:.4} deg (rapier {:.4}); \
         energy Bevy {:?} J, rapier {:?} J",
        want.tilt_deg, last.energy_abs_j, want.energy_abs_j
    );
    assert!(run.fell_at_s.is_none());
    assert!(end.abs() < 1.0, "ends at {end} deg");
    assert!(rms < A1_RMS_DEG, "tilt RMS {rms} deg");
}

/// A1's tails' axes in its trunk's frame, level at upright on `FL_foot` (found by placing the
/// grafted robot upright and turning the world's level axes back into the trunk).
const A1_PITCH_AXIS: [f64; 3] = [-0.14714, 0.95140, 0.27055];
/// See [`A1_PITCH_AXIS`].
const A1_ROLL_AXIS: [f64; 3] = [-0.87849, 0.0, -0.47777];

/// A1's tilt RMS between Bevy and the runner over 3 s at 2 ms, degrees: measured 0.0015° on one
/// foot (both end at 0.0155°, the motors' work within 0.07 %) and 0.0009° on the diagonal
/// (within 0.01 %), bound a little above.
const A1_RMS_DEG: f64 = 0.005;

/// Unitree A1 on its FL-RR diagonal, the other legs folded, one grafted tail along the
/// diagonal: Bevy balances it from 10° as the rapier runner does.
#[test]
fn a1_on_a_diagonal_balances_in_bevy_like_the_rapier_runner() {
    use aerotail::urdf::{graft, GraftSpec, GraftTails, UrdfDocument};
    let file = "../tests/fixtures/real_robots/a1/a1.urdf";
    let xml = std::fs::read_to_string(file).unwrap();
    let doc = UrdfDocument::parse(&xml, file).unwrap();
    let grafted = graft(
        &doc,
        &GraftSpec {
            link: "trunk".into(),
            tails: GraftTails::Pitch,
            axes: vec![Some([0.81, 0.586, 0.0])],
            tail_mass_kg: 0.2,
            half_length_m: 0.3,
            inducer_area_m2: 0.02,
            mast_m: 0.1,
            clearance_m: None,
        },
    )
    .unwrap();
    let mut joints = Vec::new();
    for (legs, thigh, calf) in [(["FL", "RR"], 0.5, -1.0), (["FR", "RL"], 1.2, -2.6)] {
        for l in legs {
            joints.push((format!("{l}_thigh_joint"), thigh));
            joints.push((format!("{l}_calf_joint"), calf));
        }
    }
    let options = BalanceOptions {
        tilt_deg: 10.0,
        dt_s: 2e-3,
        joint_positions: joints,
        ..Default::default()
    };
    let support = Support::Line("FL_foot".into(), "RR_foot".into());
    let sim = BalanceSim::from_urdf_str(&grafted.urdf, file, support, options).unwrap();
    let steps = (3.0 / sim.options().dt_s).round() as usize;
    let (robot, tilt, last) = bevy_run(&sim, steps);
    assert_eq!(robot.feet.len(), 2);
    let run = sim.run(3.0).unwrap();
    let rms = rms_vs_runner(&tilt, &run);
    let end = tilt[tilt.len() - 1];
    let want = run.samples.last().unwrap();
    println!(
        "A1 on a diagonal: tilt RMS Bevy vs rapier {rms:.4} deg; ends at {end:.4} deg (rapier \
         {:.4}); energy Bevy {:?} J, rapier {:?} J",
        want.tilt_deg, last.energy_abs_j, want.energy_abs_j
    );
    assert!(run.fell_at_s.is_none());
    assert!(end.abs() < 1.0, "ends at {end} deg");
    assert!(rms < A1_RMS_DEG, "tilt RMS {rms} deg");
}
