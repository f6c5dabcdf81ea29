//! Headless Bevy tests of the drag and balancer plugins: MinimalPlugins, bevy_rapier in a fixed
//! time step, stepped by hand. Each checks physics against a closed form or the plain rapier run.

use std::f64::consts::PI;

use aerotail::aero::{DragCoefficients, Inducer};
use aerotail::drag::DragInducerSet;
use bevy::prelude::*;
use bevy_aerotail::{
    DragInducer, DragStats, DragTelemetry, MonopodTail, PinnedMonopod, TailBalancerTelemetry,
};
use bevy_rapier3d::plugin::context::{RapierContextJoints, RapierRigidBodySet};
use bevy_rapier3d::prelude::*;
use bevy_rapier3d::rapier::prelude as rp;

mod support;
use support::app;

fn rapier_body<T>(app: &mut App, entity: Entity, f: impl FnOnce(&rp::RigidBody) -> T) -> T {
    let handle = app.world().get::<RapierRigidBodyHandle>(entity).unwrap().0;
    let set = app
        .world_mut()
        .query::<&RapierRigidBodySet>()
        .single(app.world())
        .unwrap();
    f(&set.bodies[handle])
}

/// Table I: the 10 g tail (`l2` = 5 cm, `IR` = 2.5e-7 kg·m²) on an axle about `y`, 0.01 N·m as
/// the user's own `ExternalForce` torque, a 5 cm² `C_D` = 2 face at each tip as child entities.
fn spawn_standalone_tail(app: &mut App) -> Entity {
    let (m, l, ir) = (0.010f32, 0.05f32, 2.5e-7f32);
    let rod = m * l * l / 3.0;
    let anchor = app.world_mut().spawn(RigidBody::Fixed).id();
    let tail = app
        .world_mut()
        .spawn((
            RigidBody::Dynamic,
            AdditionalMassProperties::MassProperties(MassProperties {
                local_center_of_mass: Vec3::ZERO,
                mass: m,
                principal_inertia_local_frame: Quat::IDENTITY,
                principal_inertia: Vec3::new(0.5 * m * 0.002f32.powi(2), rod + ir, rod),
            }),
            Sleeping::disabled(),
            AllowFastRotation,
            ImpulseJoint::new(anchor, RevoluteJointBuilder::new(Vec3::Y)),
            ExternalForce {
                force: Vec3::ZERO,
                torque: Vec3::Y * 0.01,
            },
        ))
        .id();
    // At +l x the tip moves along -z for a positive spin: the face's +z leads after pi about x.
    app.world_mut().spawn((
        DragInducer::default(),
        Transform::from_xyz(l, 0.0, 0.0).with_rotation(Quat::from_rotation_x(std::f32::consts::PI)),
        ChildOf(tail),
    ));
    app.world_mut().spawn((
        DragInducer::default(),
        Transform::from_xyz(-l, 0.0, 0.0),
        ChildOf(tail),
    ));
    tail
}

/// `ω∞ = √(τ/k)`, `k = ρ C_D A l2³` = 1.53125e-7 N·m·s²: 255.55 rad/s.
fn terminal_speed() -> f64 {
    let k = 1.225 * 2.0 * 5e-4 * 0.05f64.powi(3);
    (0.01 / k).sqrt()
}

#[test]
fn standalone_tail_reaches_terminal_speed_at_game_step() {
    let mut app = app(1.0 / 60.0, Vec3::new(0.0, 0.0, -9.81));
    let tail = spawn_standalone_tail(&mut app);
    for _ in 0..240 {
        app.update();
    }
    let omega = rapier_body(&mut app, tail, |rb| rb.angvel().y as f64);
    let target = terminal_speed();
    assert!((target - 255.55).abs() < 0.01);
    let err = (omega - target).abs() / target;
    println!(
        "1/60 s: omega = {omega:.3} rad/s, terminal {target:.3}, error {:.4} %",
        100.0 * err
    );
    assert!(err < 0.005, "omega {omega} vs {target}");
    // The drag torque telemetry balances the motor at the steady state.
    let aero: f32 = app
        .world_mut()
        .query::<&DragTelemetry>()
        .iter(app.world())
        .map(|t| t.torque_com_world.y)
        .sum();
    assert!((aero as f64 + 0.01).abs() < 1e-4, "drag torque {aero}");
}

#[test]
fn standalone_tail_follows_tanh_spin_up_at_1ms() {
    let dt = 1e-3;
    let mut app = app(dt, Vec3::new(0.0, 0.0, -9.81));
    let tail = spawn_standalone_tail(&mut app);
    let target = terminal_speed();
    let inertia = 0.010 * 0.05f64.powi(2) / 3.0 + 2.5e-7;
    let k = 0.01 / (target * target);
    let tc = inertia / (0.01 * k).sqrt();
    let mut worst = 0.0f64;
    for i in 1..=1500 {
        app.update();
        let omega = rapier_body(&mut app, tail, |rb| rb.angvel().y as f64);
        let t = i as f64 * dt as f64;
        let exact = target * (t / tc).tanh();
        worst = worst.max((omega - exact).abs() / target);
    }
    println!(
        "1 ms: max |omega - tanh law| = {:.4} % of omega_inf",
        100.0 * worst
    );
    assert!(worst < 0.005, "worst {worst}");
}

#[test]
fn user_external_force_survives_and_drag_tracks_removal() {
    // Zero gravity; a 100 g body pushed by the user's 0.5 N along +x against a 0.01 m^2 face:
    // v_inf = sqrt(2 F / (rho C_D A)) = 6.389 m/s.
    let mut app = app(1.0 / 60.0, Vec3::ZERO);
    let force = Vec3::new(0.5, 0.0, 0.0);
    let body = app
        .world_mut()
        .spawn((
            RigidBody::Dynamic,
            Collider::ball(0.05),
            ColliderMassProperties::Mass(0.1),
            Sleeping::disabled(),
            ExternalForce {
                force,
                torque: Vec3::ZERO,
            },
            DragInducer::new(0.01).facing(Vec3::X),
        ))
        .id();
    for _ in 0..600 {
        app.update();
        // Between frames, rapier holds exactly the user's force: drag left nothing behind.
        let user = rapier_body(&mut app, body, |rb| rb.user_force());
        assert_eq!(user, force);
    }
    let v_inf = (2.0 * 0.5 / (1.225 * 2.0 * 0.01f64)).sqrt();
    let v = rapier_body(&mut app, body, |rb| rb.linvel().x as f64);
    println!("terminal {v:.4} m/s vs {v_inf:.4}");
    assert!((v - v_inf).abs() / v_inf < 0.005, "{v} vs {v_inf}");
    assert_eq!(app.world().get::<ExternalForce>(body).unwrap().force, force);
    let stats = app.world().resource::<DragStats>().clone();
    assert_eq!((stats.bodies, stats.inducers), (1, 1));
    assert!(stats.error.is_none());

    // Removing the inducer removes the drag: the body accelerates at F/m = 5 m/s^2.
    app.world_mut().entity_mut(body).remove::<DragInducer>();
    app.update();
    let v0 = rapier_body(&mut app, body, |rb| rb.linvel().x as f64);
    for _ in 0..60 {
        app.update();
    }
    let v1 = rapier_body(&mut app, body, |rb| rb.linvel().x as f64);
    assert!((v1 - v0 - 5.0).abs() < 1e-3, "dv {}", v1 - v0);

    // The user's force changed to zero: nothing pushes the body any more.
    app.world_mut()
        .get_mut::<ExternalForce>(body)
        .unwrap()
        .force = Vec3::ZERO;
    app.update();
    let v2 = rapier_body(&mut app, body, |rb| rb.linvel().x as f64);
    app.update();
    let v3 = rapier_body(&mut app, body, |rb| rb.linvel().x as f64);
    assert!((v3 - v2).abs() < 1e-6);
}

/// Tilt `ψ` from upright about `y` of a body whose up axis is its `+z`, rad.
fn tilt(rotation: Quat) -> f64 {
    let u = rotation * Vec3::Z;
    (u.x as f64).atan2(u.z as f64)
}

/// The same pinned monopod in plain rapier, stepped with `DragInducerSet` and the same law:
/// the tilt after each step.
fn plain_rapier_monopod(robot: &PinnedMonopod, dt: f32, steps: usize) -> Vec<f64> {
    let mut world = rp::PhysicsWorld::new();
    world.gravity = Vec3::new(0.0, 0.0, -robot.gravity_m_s2 as f32);
    world.integration_parameters.dt = dt;
    let mass = |b: bevy_aerotail::monopod::BodyMass| {
        rp::MassProperties::with_principal_inertia_frame(
            b.com_local,
            b.mass_kg,
            b.inertia,
            Quat::IDENTITY,
        )
    };
    let rot = robot.initial_rotation();
    let foot = world.insert_body(rp::RigidBodyBuilder::fixed());
    let leg = world.insert_body(
        rp::RigidBodyBuilder::dynamic()
            .pose(rp::Pose::from_parts(Vec3::ZERO, rot))
            .additional_mass_properties(mass(robot.leg_mass()))
            .can_sleep(false),
    );
    let tail = world.insert_body(
        rp::RigidBodyBuilder::dynamic()
            .pose(rp::Pose::from_parts(rot * robot.hip_local(), rot))
            .additional_mass_properties(mass(robot.tail_mass()))
            .can_sleep(false)
            .allow_fast_rotation(true),
    );
    world.insert_impulse_joint(foot, leg, rp::RevoluteJointBuilder::new(Vec3::Y));
    world.insert_impulse_joint(
        leg,
        tail,
        rp::RevoluteJointBuilder::new(Vec3::Y).local_anchor1(robot.hip_local()),
    );
    let mut drag = DragInducerSet::new();
    let face = Inducer {
        area_m2: robot.inducer_area_m2,
        cd: DragCoefficients::symmetric(robot.inducer_cd),
        ..Inducer::default()
    };
    if robot.tail == MonopodTail::Aerotail {
        for frame in robot.inducer_frames() {
            drag.add(tail, frame, face).unwrap();
        }
    }
    let law = aerotail::control::BalanceController::new(robot.gains, robot.control_model());
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let (psi, w1) = {
            let rb = &world.bodies[leg];
            (tilt(*rb.rotation()), rb.angvel().y as f64)
        };
        let reading = aerotail::control::BodyReading {
            theta1: PI + psi,
            omega1: w1,
            motor_speed: 0.0,
        };
        let tau = law.motor_torque(&reading) as f32;
        world.bodies[tail].add_torque(Vec3::Y * tau, true);
        world.bodies[leg].add_torque(-Vec3::Y * tau, true);
        drag.step_world(&mut world).unwrap();
        world.bodies[tail].reset_torques(false);
        world.bodies[leg].reset_torques(false);
        out.push(tilt(*world.bodies[leg].rotation()));
    }
    out
}

/// The computed-torque law makes the tilt a damped oscillator `ë + Kd ė + Kp e = 0`.
fn closed_form_tilt(robot: &PinnedMonopod, t: f64) -> f64 {
    let (kp, kd) = (robot.gains.kp, robot.gains.kd);
    let wn = kp.sqrt();
    let zeta = kd / (2.0 * wn);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let e0 = -robot.correction_deg.to_radians();
    e0 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
}

fn rms_deg(a: &[f64], b: impl Fn(usize) -> f64) -> f64 {
    (a.iter()
        .enumerate()
        .map(|(i, x)| (x - b(i)).powi(2))
        .sum::<f64>()
        / a.len() as f64)
        .sqrt()
        .to_degrees()
}

/// A Bevy monopod run.
struct BevyRun {
    /// Tilt after each step, rad.
    tilt: Vec<f64>,
    /// The balancer's telemetry after the last step.
    last: TailBalancerTelemetry,
    /// Peak `|φ̇|`, rad/s.
    peak_tail_rad_s: f64,
    /// Peak torque about the foot of the inducers' net force at the hip, N·m: what the planar
    /// model leaves out (the hip's own motion through the air).
    peak_hip_drag_torque_nm: f64,
}

/// Runs the monopod in Bevy.
fn bevy_monopod(robot: &PinnedMonopod, dt: f32, steps: usize) -> BevyRun {
    let mut app = app(dt, Vec3::new(0.0, 0.0, -robot.gravity_m_s2 as f32));
    let spawned = {
        let world = app.world_mut();
        let mut queue = bevy::ecs::world::CommandQueue::default();
        let mut commands = Commands::new(&mut queue, world);
        let spawned = robot.spawn(&mut commands);
        queue.apply(world);
        spawned
    };
    assert_eq!(spawned.by_name["tail"], spawned.tail);
    let expected_inducers = if robot.tail == MonopodTail::Aerotail {
        2
    } else {
        0
    };
    assert_eq!(spawned.inducers.len(), expected_inducers);
    let mut tilt = Vec::with_capacity(steps);
    let (mut peak_tail, mut peak_hip) = (0.0f64, 0.0f64);
    let mut last = TailBalancerTelemetry::default();
    for _ in 0..steps {
        app.update();
        last = app
            .world()
            .get::<TailBalancerTelemetry>(spawned.leg)
            .unwrap()
            .clone();
        assert!(last.problem.is_none(), "{:?}", last.problem);
        tilt.push(last.tilt_rad);
        peak_tail = peak_tail.max(last.tail_speed_rad_s.abs());
        let (mut force, mut hip) = (Vec3::ZERO, Vec3::ZERO);
        for &e in &spawned.inducers {
            let t = app.world().get::<DragTelemetry>(e).unwrap();
            force += t.force_world;
            hip += t.origin_world / spawned.inducers.len() as f32;
        }
        peak_hip = peak_hip.max(hip.cross(force).y.abs() as f64);
    }
    BevyRun {
        tilt,
        last,
        peak_tail_rad_s: peak_tail,
        peak_hip_drag_torque_nm: peak_hip,
    }
}

#[test]
fn pinned_aerotail_monopod_balances_and_matches_plain_rapier() {
    let (dt, steps) = (1e-3f32, 3000);
    let robot = PinnedMonopod::default();
    let run = bevy_monopod(&robot, dt, steps);
    let (tilt, telemetry, peak_tail) = (run.tilt, run.last, run.peak_tail_rad_s);
    let plain = plain_rapier_monopod(&robot, dt, steps);
    let rms_plain = rms_deg(&tilt, |i| plain[i]);
    // Not asserted: the inducers also feel the hip's own motion (docs/model.md §6), a net
    // force on the tail that the planar law does not model, so 3D lags the ideal response.
    let rms_closed = rms_deg(&tilt, |i| {
        closed_form_tilt(&robot, (i + 1) as f64 * dt as f64)
    });
    let final_deg = tilt[steps - 1].to_degrees();
    let max_late = tilt[2000..]
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .to_degrees();
    println!(
        "aerotail monopod: RMS vs plain rapier {rms_plain:.5} deg, vs closed form {rms_closed:.3} deg, \
         final tilt {final_deg:.4} deg, max |tilt| after 2 s {max_late:.3} deg, \
         peak tail speed {peak_tail:.1} rad/s, energy |.| {:.3} J, signed {:.3} J, \
         peak hip-drag torque {:.2} mN m (gravity coefficient G = {:.2} mN m)",
        telemetry.energy_abs_j,
        telemetry.energy_signed_j,
        1e3 * run.peak_hip_drag_torque_nm,
        1e3 * robot.control_model().gravity_coefficient_nm
    );
    assert!(rms_plain < 0.5, "RMS vs plain rapier {rms_plain} deg");
    assert!(max_late < 2.0, "max |tilt| after 2 s {max_late} deg");
    assert!(final_deg.abs() < 1.0, "final tilt {final_deg} deg");
    // The tail spins up to a few hundred rad/s (the paper's massless tail peaks at 355 rad/s).
    assert!((200.0..450.0).contains(&peak_tail), "peak tail {peak_tail}");
    assert!(
        telemetry.energy_abs_j > 0.0 && telemetry.energy_abs_j >= telemetry.energy_signed_j.abs()
    );
}

#[test]
fn pinned_rw_monopod_follows_the_computed_torque_closed_form() {
    // No drag: the body only feels the motor's reaction, so the law makes the tilt exactly
    // the damped oscillator (docs/model.md §2), whatever the tail.
    let (dt, steps) = (1e-3f32, 3000);
    let robot = PinnedMonopod {
        tail: MonopodTail::Rw,
        ..PinnedMonopod::default()
    };
    let run = bevy_monopod(&robot, dt, steps);
    let (tilt, telemetry) = (run.tilt, run.last);
    let rms_closed = rms_deg(&tilt, |i| {
        closed_form_tilt(&robot, (i + 1) as f64 * dt as f64)
    });
    let plain = plain_rapier_monopod(&robot, dt, steps);
    let rms_plain = rms_deg(&tilt, |i| plain[i]);
    println!(
        "rw monopod: RMS vs closed form {rms_closed:.4} deg, vs plain rapier {rms_plain:.5} deg, \
         final tail speed {:.1} rad/s, energy |.| {:.3} J",
        telemetry.tail_speed_rad_s, telemetry.energy_abs_j
    );
    assert!(rms_closed < 0.3, "RMS vs closed form {rms_closed} deg");
    assert!(rms_plain < 0.5, "RMS vs plain rapier {rms_plain} deg");
}

#[test]
fn multibody_link_velocities_are_end_of_step_between_frames() {
    // A wheel on a multibody revolute joint to a fixed base, spun by a torque, with a small face
    // (so the drag plugin steps this context). rapier alone leaves the link's velocity a step
    // behind its joint velocity; the drag plugin brings it to the end of the step.
    let mut app = app(1e-3, Vec3::ZERO);
    let base = app.world_mut().spawn(RigidBody::Fixed).id();
    let wheel = app
        .world_mut()
        .spawn((
            RigidBody::Dynamic,
            Collider::ball(0.01),
            ColliderMassProperties::Mass(0.01),
            Sleeping::disabled(),
            ExternalForce {
                force: Vec3::ZERO,
                torque: Vec3::new(0.0, 1e-4, 0.0),
            },
            MultibodyJoint::new(base, RevoluteJointBuilder::new(Vec3::Y)),
        ))
        .id();
    app.world_mut().spawn((
        DragInducer::new(1e-6),
        Transform::from_xyz(0.01, 0.0, 0.0),
        ChildOf(wheel),
    ));
    app.update();
    // rapier's default joint damping (0.1 N·m·s/rad) off: a free wheel, ω rising 0.25 rad/s a step.
    {
        let world = app.world_mut();
        let handle = world.get::<RapierRigidBodyHandle>(wheel).unwrap().0;
        let mut joints = world
            .query::<&mut RapierContextJoints>()
            .single_mut(world)
            .unwrap();
        let index = joints
            .multibody_joints
            .rigid_body_link(handle)
            .unwrap()
            .multibody;
        let mb = joints.multibody_joints.get_multibody_mut(index).unwrap();
        mb.damping_mut().fill(0.0);
    }
    let mut spun = false;
    for _ in 0..50 {
        app.update();
        let handle = app.world().get::<RapierRigidBodyHandle>(wheel).unwrap().0;
        let (link_w, joint_w) = {
            let world = app.world_mut();
            let (bodies, joints) = world
                .query::<(&RapierRigidBodySet, &RapierContextJoints)>()
                .single(world)
                .unwrap();
            let link = joints.multibody_joints.rigid_body_link(handle).unwrap();
            let mb = joints
                .multibody_joints
                .get_multibody(link.multibody)
                .unwrap();
            let id = mb.link(link.id).unwrap().assembly_id();
            (
                bodies.bodies[handle].angvel().y,
                mb.generalized_velocity()[id],
            )
        };
        assert!(
            (link_w - joint_w).abs() <= 1e-5 * joint_w.abs().max(1e-3),
            "link ω {link_w} vs joint ω {joint_w}"
        );
        spun |= joint_w > 10.0;
    }
    assert!(spun, "the wheel did not spin up");
}
