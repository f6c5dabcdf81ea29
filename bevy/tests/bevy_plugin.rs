//! Headless Bevy tests of the drag and balancer plugins: MinimalPlugins, bevy_rapier in a fixed
//! time step, stepped by hand. Each checks physics against a closed form or the plain rapier run.

use std::f64::consts::PI;

use aerotail::aero::{Air, Inducer, AIR_DENSITY_SEA_LEVEL};
use aerotail::planar::Sample;
use aerotail::reference::{
    ROTOR_INERTIA_KG_M2, RW_MASS_KG, STANDALONE_TORQUE_NM, TAIL_HALF_LENGTH_M,
};
use aerotail::robots::monopod::{MonopodOptions, MonopodRun, MonopodSim};
use aerotail::urdf::BaseMode;
use bevy::prelude::*;
use bevy_aerotail::{
    DragInducer, DragStats, DragTelemetry, MonopodEntities, MonopodTail, PinnedMonopod,
    TailBalancer, TailBalancerTelemetry,
};
use bevy_rapier3d::plugin::context::{RapierContextJoints, RapierRigidBodySet};
use bevy_rapier3d::prelude::*;

mod support;
use support::{app, rapier_body};

/// Table I ([`aerotail::reference`]): the 10 g tail (`l2` = 5 cm, `IR` = 2.5e-7 kg·m²) on an
/// axle about `y`, 0.01 N·m as the user's own `ExternalForce` torque, a 5 cm² `C_D` = 2 face
/// ([`Inducer::TABLE_I`], `DragInducer::default()`) at each tip as child entities.
fn spawn_standalone_tail(app: &mut App) -> Entity {
    let (m, l, ir) = (
        RW_MASS_KG as f32,
        TAIL_HALF_LENGTH_M as f32,
        ROTOR_INERTIA_KG_M2 as f32,
    );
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
                torque: Vec3::Y * STANDALONE_TORQUE_NM as f32,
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
    let face = Inducer::TABLE_I;
    let k = AIR_DENSITY_SEA_LEVEL * face.cd.front * face.area_m2 * TAIL_HALF_LENGTH_M.powi(3);
    (STANDALONE_TORQUE_NM / k).sqrt()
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
    assert!(
        (aero as f64 + STANDALONE_TORQUE_NM).abs() < 1e-4,
        "drag torque {aero}"
    );
}

#[test]
fn standalone_tail_follows_tanh_spin_up_at_1ms() {
    let dt = 1e-3;
    let mut app = app(dt, Vec3::new(0.0, 0.0, -9.81));
    let tail = spawn_standalone_tail(&mut app);
    let target = terminal_speed();
    let inertia = RW_MASS_KG * TAIL_HALF_LENGTH_M.powi(2) / 3.0 + ROTOR_INERTIA_KG_M2;
    let k = STANDALONE_TORQUE_NM / (target * target);
    let tc = inertia / (STANDALONE_TORQUE_NM * k).sqrt();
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
    /// Tail speed `φ̇` after each step, rad/s.
    tail_speed: Vec<f64>,
    /// The balancer's telemetry after the last step.
    last: TailBalancerTelemetry,
    /// Peak torque about the foot of the inducers' net force at the hip, N·m: what the planar
    /// model leaves out (the hip's own motion through the air).
    peak_hip_drag_torque_nm: f64,
}

impl BevyRun {
    /// Peak `|φ̇|`, rad/s.
    fn peak_tail_rad_s(&self) -> f64 {
        self.tail_speed.iter().fold(0.0f64, |m, w| m.max(w.abs()))
    }
}

/// Spawns `robot` into `app` now (the commands applied).
fn spawn_monopod(app: &mut App, robot: &PinnedMonopod) -> MonopodEntities {
    let world = app.world_mut();
    let mut queue = bevy::ecs::world::CommandQueue::default();
    let mut commands = Commands::new(&mut queue, world);
    let spawned = robot.spawn(&mut commands).unwrap();
    queue.apply(world);
    spawned
}

/// Runs the monopod in Bevy.
fn bevy_monopod(robot: &PinnedMonopod, dt: f32, steps: usize) -> BevyRun {
    let g = robot.planar(Air::default()).unwrap().params.gravity_m_s2;
    let mut app = app(dt, Vec3::new(0.0, 0.0, -g as f32));
    let spawned = spawn_monopod(&mut app, robot);
    assert_eq!(spawned.by_name["tail"], spawned.tail);
    assert_eq!(spawned.by_name["foot"], spawned.leg);
    assert_eq!(spawned.by_name["world_pin"], spawned.foot);
    let expected_inducers = if robot.spec.tail == MonopodTail::Aerotail {
        2
    } else {
        0
    };
    assert_eq!(spawned.inducers.len(), expected_inducers);
    let mut tilt = Vec::with_capacity(steps);
    let mut tail_speed = Vec::with_capacity(steps);
    let mut peak_hip = 0.0f64;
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
        tail_speed.push(last.tail_speed_rad_s);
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
        tail_speed,
        last,
        peak_hip_drag_torque_nm: peak_hip,
    }
}

/// The rapier runner (multibody joints, pinned) on the same URDF, with the same gains and tilt.
fn runner(robot: &PinnedMonopod, dt: f32, steps: usize) -> MonopodRun {
    let sim = MonopodSim::from_urdf_str(
        &robot.urdf_string().unwrap(),
        "monopod.urdf",
        MonopodOptions {
            base: BaseMode::Pinned,
            dt_s: dt as f64,
            gains: robot.gains,
            correction_deg: robot.correction_deg,
            ..MonopodOptions::default()
        },
    )
    .unwrap();
    sim.run(steps as f64 * dt as f64).unwrap()
}

/// RMS of the Bevy tilt after step `i` against the runner's sample `i + 1` (the state at the
/// start of its step `i + 1`), degrees, and the steps compared.
fn rms_vs_runner(bevy: &[f64], run: &MonopodRun, of: impl Fn(&Sample) -> f64) -> (f64, usize) {
    let n = (run.samples.len() - 1).min(bevy.len());
    let rms = ((0..n)
        .map(|i| (bevy[i] - of(&run.samples[i + 1])).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    (rms, n)
}

#[test]
fn pinned_aerotail_monopod_balances_and_matches_the_rapier_runner() {
    let (dt, steps) = (1e-3f32, 3000);
    let robot = PinnedMonopod::default();
    assert_eq!(
        robot.spec,
        aerotail::urdf::MonopodSpec::reference(MonopodTail::Aerotail)
    );
    let run = bevy_monopod(&robot, dt, steps);
    let (tilt, telemetry, peak_tail) = (&run.tilt, &run.last, run.peak_tail_rad_s());
    let lead = runner(&robot, dt, steps);
    let (rms_runner, n) = rms_vs_runner(tilt, &lead, |s| s.theta1 - PI);
    let rms_runner = rms_runner.to_degrees();
    let (rms_tail, _) = rms_vs_runner(&run.tail_speed, &lead, |s| s.tail_speed);
    let lead_peak = lead
        .samples
        .iter()
        .fold(0.0f64, |m, s| m.max(s.tail_speed.abs()));
    // Not asserted: the inducers also feel the hip's own motion (docs/model.md §6), a net
    // force on the tail that the planar law does not model, so 3D lags the ideal response.
    let rms_closed = rms_deg(tilt, |i| {
        closed_form_tilt(&robot, (i + 1) as f64 * dt as f64)
    });
    let final_deg = tilt[steps - 1].to_degrees();
    let max_late = tilt[2000..]
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .to_degrees();
    println!(
        "aerotail monopod: tilt RMS vs rapier runner {rms_runner:.5} deg over {n} steps, tail \
         speed RMS {rms_tail:.3} rad/s, vs closed form {rms_closed:.3} deg, final tilt \
         {final_deg:.4} deg, max |tilt| after 2 s {max_late:.3} deg, peak tail speed \
         {peak_tail:.2} rad/s (runner {lead_peak:.2}), energy |.| {:.4} J (runner {:.4}), \
         signed {:.4} J, peak hip-drag torque {:.2} mN m (gravity coefficient G = {:.2} mN m)",
        telemetry.energy_abs_j,
        lead.samples.last().unwrap().energy_abs,
        telemetry.energy_signed_j,
        1e3 * run.peak_hip_drag_torque_nm,
        1e3 * robot.control_model().unwrap().gravity_coefficient_nm
    );
    // One robot, one law, one drag set: impulse joints (Bevy) and multibody joints (runner)
    // integrate the same motion.
    assert!(
        rms_runner < RMS_VS_RUNNER_DEG,
        "RMS vs the runner {rms_runner} deg"
    );
    assert!(
        (peak_tail - lead_peak).abs() < 0.01 * lead_peak,
        "peak tail {peak_tail} vs {lead_peak}"
    );
    assert!(max_late < 2.0, "max |tilt| after 2 s {max_late} deg");
    assert!(final_deg.abs() < 1.0, "final tilt {final_deg} deg");
    // The tail spins up to a few hundred rad/s (the paper's massless tail peaks at 355 rad/s).
    assert!((200.0..450.0).contains(&peak_tail), "peak tail {peak_tail}");
    assert!(
        telemetry.energy_abs_j > 0.0 && telemetry.energy_abs_j >= telemetry.energy_signed_j.abs()
    );
}

/// The tilt RMS the pinned Bevy monopod keeps against the rapier runner at 1 ms from 90°, deg.
/// The two differ in their joints: impulse joints (Bevy) against a reduced-coordinate
/// multibody (the runner). Without drag, Bevy is 0.177° RMS from the closed form and 0.167°
/// from the runner, so the runner is the closer of the two to the exact motion, and the gap is
/// Bevy's impulse-joint solve (not the step alignment: offsets of 0 to 3 steps give 0.167° to
/// 0.20°).
const RMS_VS_RUNNER_DEG: f64 = 0.25;

#[test]
fn pinned_rw_monopod_follows_the_computed_torque_closed_form() {
    // No drag: the body only feels the motor's reaction, so the law makes the tilt exactly
    // the damped oscillator (docs/model.md §2), whatever the tail.
    let (dt, steps) = (1e-3f32, 3000);
    let robot = PinnedMonopod::reference(MonopodTail::Rw);
    let run = bevy_monopod(&robot, dt, steps);
    let (tilt, telemetry) = (&run.tilt, &run.last);
    let rms_closed = rms_deg(tilt, |i| {
        closed_form_tilt(&robot, (i + 1) as f64 * dt as f64)
    });
    let lead = runner(&robot, dt, steps);
    let (rms_runner, _) = rms_vs_runner(tilt, &lead, |s| s.theta1 - PI);
    let rms_runner = rms_runner.to_degrees();
    println!(
        "rw monopod: RMS vs closed form {rms_closed:.4} deg, vs rapier runner {rms_runner:.5} deg, \
         final tail speed {:.1} rad/s, energy |.| {:.3} J",
        telemetry.tail_speed_rad_s, telemetry.energy_abs_j
    );
    assert!(rms_closed < 0.3, "RMS vs closed form {rms_closed} deg");
    assert!(
        rms_runner < RMS_VS_RUNNER_DEG,
        "RMS vs the rapier runner {rms_runner} deg"
    );
}

/// The balancer's `Jb` and `G` are the spawned robot's: computed here from the rapier bodies'
/// mass properties about the pin after a step (body group's pitch inertia about the foot plus the
/// tail's mass at the hip; gravity times the first moment about the foot), and equal to the rapier
/// runner's law on the same file.
#[test]
fn pinned_monopod_law_model_is_the_spawned_bodies_mass_about_the_pin() {
    for tail in [MonopodTail::Aerotail, MonopodTail::Rw] {
        let robot = PinnedMonopod {
            correction_deg: 30.0,
            origin: Vec3::new(0.1, -0.2, 0.3),
            ..PinnedMonopod::reference(tail)
        };
        let g = 9.81f64;
        let mut app = app(1e-3, Vec3::new(0.0, 0.0, -g as f32));
        let spawned = spawn_monopod(&mut app, &robot);
        app.update();
        let balancer = *app.world().get::<TailBalancer>(spawned.leg).unwrap();
        let pin = robot.origin.as_dvec3();
        let (jb, gc, hip) = rapier_body(&mut app, spawned.leg, |rb| {
            let props = aerotail::rapier::BodyMassProperties::of_body(rb);
            let m = props.mass_kg;
            let c = rb.center_of_mass().as_dvec3();
            // Pitch inertia about the centre of mass along world y (the pin's axis).
            let y = (rb.rotation().inverse() * Vec3::Y).as_dvec3();
            let i_y = y.dot(props.inertia_com_local_kg_m2 * y);
            let d = c - pin;
            // The hip (the tail's axle) is 2 l1 up the leg's +z from the foot.
            let up = (*rb.rotation() * Vec3::Z).as_dvec3();
            let hip_height = 2.0 * robot.spec.leg_half_length();
            (
                i_y + m * (d.x * d.x + d.z * d.z),
                g * m * d.length(),
                pin + up * hip_height,
            )
        });
        let (m2, hip_err) = rapier_body(&mut app, spawned.tail, |rb| {
            (
                rb.mass() as f64,
                (rb.center_of_mass().as_dvec3() - hip).length(),
            )
        });
        let jb = jb + m2 * (hip - pin).length_squared();
        let gc = gc + g * m2 * (hip - pin).length();
        let sim = MonopodSim::from_urdf_str(
            &robot.urdf_string().unwrap(),
            "monopod.urdf",
            MonopodOptions::default(),
        )
        .unwrap();
        let lead = sim.controller().model;
        println!(
            "{tail:?}: Jb {:.6e} (rapier bodies {jb:.6e}, runner {:.6e}) kg m², G {:.6e} \
             (bodies {gc:.6e}, runner {:.6e}) N m, tail COM off the hip {hip_err:.1e} m",
            balancer.body_inertia_kg_m2,
            lead.body_inertia_kg_m2,
            balancer.gravity_coefficient_nm,
            lead.gravity_coefficient_nm
        );
        assert!(hip_err < 1e-6, "tail COM {hip_err} m off the hip");
        // f32 bodies against the f64 sums of the file.
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(rel(balancer.body_inertia_kg_m2, jb) < 1e-4);
        assert!(rel(balancer.gravity_coefficient_nm, gc) < 1e-4);
        assert!(rel(balancer.body_inertia_kg_m2, lead.body_inertia_kg_m2) < 1e-12);
        assert!(rel(balancer.gravity_coefficient_nm, lead.gravity_coefficient_nm) < 1e-12);
        assert_eq!((balancer.kp, balancer.kd), (robot.gains.kp, robot.gains.kd));
    }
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
