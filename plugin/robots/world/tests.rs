//! A robot built by hand in a rapier world, no URDF: a capsule character on a ball foot with two
//! AeroTails added as rotors, and a box on two ball feet with one.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::pipeline::PhysicsWorld;
use rapier3d::prelude::*;

use super::*;
use crate::aero::Inducer;
use crate::rotor::RotorFace;

const FOOT_R: f64 = 0.005;
const TAIL_HEIGHT: f64 = 0.08;

/// The paper's AeroTail as a rotor about `axis` (body frame) at `centre`: a 0.1 g rod of
/// half-length 5 cm with a Table I face at each end, its normal along its travel.
fn aerotail(axis: Vector3<f64>, centre: Vector3<f64>) -> RotorSpec {
    let (m, l) = (
        crate::reference::AEROTAIL_MASS_KG,
        crate::reference::TAIL_HALF_LENGTH_M,
    );
    let js = m * (2.0 * l) * (2.0 * l) / 12.0;
    let face = |x: f64, turn: f64| RotorFace {
        inducer: Inducer::TABLE_I,
        pose: Isometry3::from_parts(
            Translation3::new(x, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2),
        ),
    };
    RotorSpec {
        axis,
        centre_m: centre,
        mass_kg: m,
        spin_inertia_kg_m2: js,
        transverse_inertia_kg_m2: 0.5 * js,
        faces: vec![face(l, 0.0), face(-l, std::f64::consts::PI)],
    }
}

/// A world at 1 ms with a ground (top at z = 0, friction 1), and its ground collider.
fn world_with_ground() -> (PhysicsWorld, ColliderHandle) {
    let mut w = PhysicsWorld::new();
    w.integration_parameters.dt = 1e-3;
    w.gravity = Vector::new(0.0, 0.0, -9.81);
    let ground = w.insert_body(RigidBodyBuilder::fixed());
    let g = w.insert_collider(
        ColliderBuilder::cuboid(5.0, 5.0, 0.1)
            .translation(Vector::new(0.0, 0.0, -0.1))
            .friction(1.0)
            .build(),
        Some(ground),
    );
    (w, g)
}

/// A 21 g capsule standing on a 5 mm ball foot, tilted `tilt_deg` about `x` through the foot's
/// A dynamic body of `w` whose frame sits at a 5 mm ball's centre, tilted `tilt_deg` about `x`
/// through the ball's contact with the ground (`z = 0`).
fn body_tilted_on_its_foot(w: &mut PhysicsWorld, tilt_deg: f64) -> RigidBodyHandle {
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), tilt_deg.to_radians());
    let q = tilt.quaternion();
    let centre = tilt * Vector3::new(0.0, 0.0, FOOT_R);
    w.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(
                centre.x as Real,
                centre.y as Real,
                FOOT_R as Real,
            ))
            .rotation(
                rapier3d::glamx::Quat::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32)
                    .to_scaled_axis(),
            ),
    )
}

/// The largest tilt of a run, degrees.
fn peak_tilt_deg(run: &BalanceRun) -> f64 {
    run.samples
        .iter()
        .fold(0.0f64, |m, s| m.max(s.tilt_deg.abs()))
}

/// contact point; returns the world, the body, the foot and the ground.
fn character(
    tilt_deg: f64,
) -> (
    PhysicsWorld,
    RigidBodyHandle,
    ColliderHandle,
    ColliderHandle,
) {
    let (mut w, ground) = world_with_ground();
    let body = body_tilted_on_its_foot(&mut w, tilt_deg);
    let foot = w.insert_collider(
        ColliderBuilder::ball(FOOT_R as Real)
            .mass(1e-3)
            .friction(1.0)
            .build(),
        Some(body),
    );
    w.insert_collider(
        ColliderBuilder::capsule_z(0.035, 0.008)
            .translation(Vector::new(0.0, 0.0, 0.045))
            .mass(0.020)
            .build(),
        Some(body),
    );
    (w, body, foot, ground)
}

fn character_rig(tilt_deg: f64, pushes: Vec<PushAt>) -> WorldRig {
    character_rig_with(tilt_deg, pushes, Some(ContactSettings::EXACT))
}

fn character_rig_with(
    tilt_deg: f64,
    pushes: Vec<PushAt>,
    contact: Option<ContactSettings>,
) -> WorldRig {
    let (w, body, foot, ground) = character(tilt_deg);
    let top = Vector3::new(0.0, 0.0, TAIL_HEIGHT);
    WorldRig::new(
        w,
        DragInducerSet::new(),
        body,
        WorldSupport::Point(foot),
        vec![aerotail(Vector3::y(), top), aerotail(Vector3::x(), top)],
        WorldRigOptions {
            pushes,
            ground: Some(ground),
            contact,
            ..Default::default()
        },
    )
    .unwrap()
}

#[test]
fn a_capsule_character_on_a_ball_foot_balances_from_10_degrees() {
    let rig = character_rig(10.0, Vec::new());
    assert!((rig.tilt_deg() - 10.0).abs() < 1e-3, "{}", rig.tilt_deg());
    let run = rig.run(3.0).unwrap();
    assert!(run.fell_at_s.is_none());
    let last = run.samples.last().unwrap();
    let peak = peak_tilt_deg(&run);
    let settle = run
        .samples
        .iter()
        .rposition(|s| s.tilt_deg.abs() > 1.0)
        .map_or(0.0, |k| run.samples[k].t);
    let speed = run.samples.iter().fold(0.0f64, |m, s| {
        m.max(s.tail_speed_rad_s[0].abs().max(s.tail_speed_rad_s[1].abs()))
    });
    eprintln!(
        "character from 10 deg: peak {peak:.4} deg, settled in 1 deg at {settle:.3} s, end {:.4} \
         deg, peak tail speed {speed:.1} rad/s, slip {:.2e} m, normal {:.4} N",
        last.tilt_deg, last.contact_slip_m, last.normal_force_n
    );
    assert!(peak < 10.0 + 1e-3, "{peak}");
    assert!(settle < 2.0, "{settle}");
    assert!(last.tilt_deg.abs() < 0.2, "{}", last.tilt_deg);
    // The ground carries the robot's weight (21 g and two 0.1 g tails).
    let weight = (0.021 + 2e-4) * 9.81;
    assert!(
        (last.normal_force_n / weight - 1.0).abs() < 0.02,
        "{}",
        last.normal_force_n
    );
}

#[test]
fn the_character_recovers_from_pushes() {
    // Two 0.5 mN s pushes, sideways and forwards: each tips the 21 g character by a few degrees.
    let pushes = vec![
        PushAt {
            time_s: 1.0,
            impulse_n_s: Vector3::new(0.0, 5e-4, 0.0),
        },
        PushAt {
            time_s: 2.5,
            impulse_n_s: Vector3::new(5e-4, 0.0, 0.0),
        },
    ];
    let run = character_rig(0.0, pushes).run(5.0).unwrap();
    assert!(run.fell_at_s.is_none());
    let after = |t0: f64| {
        run.samples
            .iter()
            .filter(|s| s.t >= t0 && s.t < t0 + 1.5)
            .fold(0.0f64, |m, s| m.max(s.tilt_deg.abs()))
    };
    let last = run.samples.last().unwrap();
    eprintln!(
        "pushed character: peak {:.3} deg after the first, {:.3} after the second, end {:.4}",
        after(1.0),
        after(2.5),
        last.tilt_deg
    );
    assert!(after(1.0) > 1.0 && after(2.5) > 1.0, "the pushes tipped it");
    assert!(last.tilt_deg.abs() < 0.3, "{}", last.tilt_deg);
}

#[test]
fn a_box_on_two_ball_feet_balances_on_its_line_with_one_tail() {
    let (mut w, ground) = world_with_ground();
    // Two 5 mm balls 6 cm apart along x; a 20 g box above them, tilted 10° about the line.
    let body = body_tilted_on_its_foot(&mut w, 10.0);
    let foot = |w: &mut PhysicsWorld, x: f64| {
        w.insert_collider(
            ColliderBuilder::ball(FOOT_R as Real)
                .translation(Vector::new(x as Real, 0.0, 0.0))
                .mass(1e-3)
                .friction(1.0)
                .build(),
            Some(body),
        )
    };
    let (a, b) = (foot(&mut w, -0.03), foot(&mut w, 0.03));
    w.insert_collider(
        ColliderBuilder::cuboid(0.03, 0.01, 0.02)
            .translation(Vector::new(0.0, 0.0, 0.04))
            .mass(0.020)
            .build(),
        Some(body),
    );
    let rig = WorldRig::new(
        w,
        DragInducerSet::new(),
        body,
        WorldSupport::Line(a, b),
        vec![aerotail(Vector3::x(), Vector3::new(0.0, 0.0, TAIL_HEIGHT))],
        WorldRigOptions {
            ground: Some(ground),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        (rig.tilt_deg().abs() - 10.0).abs() < 1e-3,
        "{}",
        rig.tilt_deg()
    );
    let run = rig.run(3.0).unwrap();
    assert!(run.fell_at_s.is_none());
    let last = run.samples.last().unwrap();
    let peak = peak_tilt_deg(&run);
    eprintln!(
        "box on a line from 10 deg: peak {peak:.4}, end {:.4} deg, feet {:?} N",
        last.tilt_deg, last.foot_normal_force_n
    );
    assert!(peak < 10.0 + 1e-3, "{peak}");
    assert!(last.tilt_deg.abs() < 0.2, "{}", last.tilt_deg);
    // Each foot carries half the weight: the centre of mass is midway.
    let weight = (0.022 + 1e-4) * 9.81;
    for n in last.foot_normal_force_n {
        assert!((n / (0.5 * weight) - 1.0).abs() < 0.05, "{n}");
    }
}

#[test]
fn bad_rigs_are_refused_naming_what_is_wrong() {
    let top = Vector3::new(0.0, 0.0, TAIL_HEIGHT);
    let two = || vec![aerotail(Vector3::y(), top), aerotail(Vector3::x(), top)];
    let err = |w: PhysicsWorld, body, support, tails: Vec<RotorSpec>| {
        WorldRig::new(
            w,
            DragInducerSet::new(),
            body,
            support,
            tails,
            Default::default(),
        )
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default()
    };
    let (w, body, foot, _) = character(10.0);
    let one = vec![aerotail(Vector3::y(), top)];
    assert!(err(w, body, WorldSupport::Point(foot), one).contains("tails: 1 given: expected 2"));
    let (mut w, body, foot, _) = character(10.0);
    w.gravity = Vector::new(0.0, -9.81, 0.0);
    assert!(err(w, body, WorldSupport::Point(foot), two()).contains("world.gravity"));
    let (w, body, _, ground) = character(10.0);
    let e = err(w, body, WorldSupport::Point(ground), two());
    assert!(e.contains("is not attached to the body"), "{e}");
    let (w, body, foot, _) = character(10.0);
    let parallel = vec![aerotail(Vector3::y(), top), aerotail(Vector3::y(), top)];
    let e = err(w, body, WorldSupport::Point(foot), parallel);
    assert!(e.contains("degrees apart"), "{e}");
    let (w, body, foot, _) = character(10.0);
    let upright_axis = vec![aerotail(Vector3::z(), top), aerotail(Vector3::x(), top)];
    let e = err(w, body, WorldSupport::Point(foot), upright_axis);
    assert!(e.contains("tails[0]") && e.contains("from level"), "{e}");
    let (w, body, foot, _) = character(10.0);
    let mut bad = two();
    bad[0].mass_kg = -1.0;
    let e = err(w, body, WorldSupport::Point(foot), bad);
    assert!(e.contains("tails:") && e.contains("mass"), "{e}");
}

/// Upstream: rapier 0.36's default contacts recycle the contact point, so a ball foot acts as
/// a point fixed on the ball: gravity's lever is `h + r`, and the character, on the law of the
/// true lever `h`, stands still off upright. With [`ContactSettings::EXACT`] (the rig's
/// default) it returns to upright. Drop the default once rapier's contacts roll.
#[test]
fn upstream_rapier_recycled_contacts_leave_a_ball_foot_off_upright() {
    let end = |contact| {
        let run = character_rig_with(10.0, Vec::new(), contact)
            .run(3.0)
            .unwrap();
        run.samples.last().unwrap().tilt_deg.abs()
    };
    let (rapier, exact) = (
        end(Some(ContactSettings::RAPIER)),
        end(None::<ContactSettings>),
    );
    let defaulted = end(Some(ContactSettings::EXACT));
    eprintln!("after 3 s from 10 deg: {rapier:.4} deg on rapier's contacts, {defaulted:.4} exact");
    assert!(rapier > 0.5, "{rapier}");
    assert_eq!(rapier, exact, "None keeps the world's (rapier's) settings");
    assert!(defaulted < 0.1, "{defaulted}");
}

/// The yaw at the end of `seconds` s of `step`s, degrees, unwrapped from the body's heading.
fn yaw_after(mut step: impl FnMut() -> rapier3d::glamx::Quat, steps: usize) -> f64 {
    let heading = |q: rapier3d::glamx::Quat| {
        let x = q * Vector::X;
        (x.y as f64).atan2(x.x as f64)
    };
    let (mut last, mut yaw) = (None::<f64>, 0.0);
    for _ in 0..steps {
        let h = heading(step());
        if let Some(l) = last {
            yaw += (h - l + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
        }
        last = Some(h);
    }
    yaw.to_degrees()
}

/// The two-tail robot with its tails as rotors is one rigid body and follows the multibody
/// runner's tilt (the same law on the same model). Its yaw, the small residual of the tails'
/// opposing drag, depends on the step less than the multibody's but still at 1 ms. Measured
/// (`cargo test --release -p aerotail --lib as_rotors -- --nocapture`), final yaw from 30°
/// after 4 s at 1 / 0.25 / 0.1 ms × 4 sub-steps: azimuth 30°, rotors 194.9 / 185.0 / 182.5°,
/// multibody 221.8 / 187.9 / 176.2°; azimuth 60°, rotors 321.8 / 199.8 / 174.5°, multibody
/// 120.4 / 150.4 / 154.5° (the rotors at 0.5 ms: 242.7°). Holding the law's torque over 1 ms
/// while the physics steps at 0.1 ms gives 180.9° and 177.1°: the step dependence is the
/// physics step's, not the law's sampling; nor rapier's sub-steps' (azimuth 60° at 1 ms: 326.8°
/// with 1, 322.3° with 16). Applying the motor's reaction along the mid-step axle moved the
/// 1 ms figures (165°, 352°) without bringing them closer; averaging the faces' drag over the
/// angle swept in a step changed nothing (321.7°).
#[test]
fn the_two_tail_robot_as_rotors_is_one_body_and_follows_the_multibody_tilt() {
    use crate::robots::two_axis::{TwoAxisOptions, TwoAxisSim};
    let xml = crate::urdf::MonopodSpec::reference_two_tails(None)
        .to_urdf_string()
        .unwrap();
    for azimuth_deg in [30.0, 60.0] {
        let mut line = format!("azimuth {azimuth_deg}:");
        for (dt_s, solver_iterations) in [(1e-3, 4), (2.5e-4, 4), (1e-4, 4)] {
            let o = TwoAxisOptions {
                azimuth_deg,
                dt_s,
                solver_iterations,
                ..Default::default()
            };
            let steps = (4.0 / dt_s).round() as usize;
            let mut rig = WorldRig::two_tails_as_rotors(&xml, "two_tails.urdf", &o).unwrap();
            let dynamic = rig
                .world()
                .bodies
                .iter()
                .filter(|(_, b)| b.is_dynamic())
                .count();
            assert_eq!(dynamic, 1, "one rigid body");
            let body = rig.body();
            let mut tilts = Vec::with_capacity(steps);
            let rotor = yaw_after(
                || {
                    tilts.push(rig.step().unwrap().tilt_deg);
                    rig.world().bodies[body].position().rotation
                },
                steps,
            );
            let mut sim = TwoAxisSim::from_urdf_str(&xml, "two_tails.urdf", o.clone()).unwrap();
            let (mut multibody, mut sq) = (0.0, 0.0);
            for t in &tilts {
                let s = sim.step().unwrap();
                multibody = s.yaw_deg;
                sq += (s.tilt_deg - t).powi(2);
            }
            let rms = (sq / steps as f64).sqrt();
            line += &format!(
                "  [{:.2} ms: rotors {rotor:.1} deg, multibody {multibody:.1} deg, tilt {rms:.3} \
                 deg RMS apart]",
                dt_s * 1e3
            );
            // At 1 ms the two yaw differently (the multibody 120° at azimuth 60°, the rotors
            // 236°), and the yaw bends the tilt's path: 0.6° RMS apart; below, 0.06–0.19°.
            assert!(rms < if dt_s < 1e-3 { 0.25 } else { 1.0 }, "{rms}");
            assert!(rotor > 90.0 && multibody > 90.0, "both yaw the same way");
        }
        eprintln!("{line}");
    }
}
