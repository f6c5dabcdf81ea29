//! Physics tests of the drag plugin: closed forms, invariants, bookkeeping.

use proptest::prelude::*;
use rapier3d::glamx::DVec3;
use rapier3d::prelude::*;

use super::*;
use crate::aero::{DragCoefficients, Inducer, UniformWind, WindField};

/// A free body carrying a lumped face, a strip and an off-centre face with lift.
fn free_body(
    world: &mut PhysicsWorld,
    drag: &mut DragInducerSet,
    v: Vector,
    w: Vector,
) -> RigidBodyHandle {
    let body = world
        .insert(
            RigidBodyBuilder::dynamic()
                .linvel(v)
                .angvel(w)
                .rotation(Vector::new(0.3, -0.2, 0.5))
                .can_sleep(false),
            ColliderBuilder::cuboid(0.05, 0.02, 0.01).density(50.0),
        )
        .0;
    let faces = [
        (Pose::IDENTITY, Inducer::default()),
        (
            Pose::new(Vector::new(0.03, 0.01, 0.0), Vector::new(0.0, 1.2, 0.0)),
            Inducer {
                area_m2: 2e-3,
                cd: DragCoefficients {
                    front: 2.3,
                    back: 1.2,
                },
                span_m: Some(0.05),
                span_samples: 4,
            },
        ),
        (
            Pose::new(Vector::new(-0.04, 0.0, 0.02), Vector::new(1.0, 0.0, 0.3)),
            Inducer {
                area_m2: 1e-3,
                ..Default::default()
            },
        ),
    ];
    let mut last = None;
    for (frame, face) in faces {
        last = Some(drag.add(body, frame, face).unwrap());
    }
    // The off-centre face also has flat-plate lift.
    let lift = crate::aero::FlatPlateLift { cl_max: 1.2 };
    drag.set_lift(last.unwrap(), Some(lift)).unwrap();
    body
}

#[test]
fn drag_never_adds_energy_up_to_a_thirtieth_of_a_second() {
    for dt in [1.0 / 30.0, 1.0 / 60.0, 1.0 / 240.0, 1e-3] {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = dt;
        let mut drag = DragInducerSet::new();
        let b = free_body(
            &mut world,
            &mut drag,
            Vector::new(8.0, -3.0, 5.0),
            Vector::new(40.0, -25.0, 60.0),
        );
        let mut e = world.bodies[b].kinetic_energy();
        for step in 0..400 {
            drag.step_world(&mut world).unwrap();
            let e1 = world.bodies[b].kinetic_energy();
            assert!(
                e1 <= e * (1.0 + 2e-6) + 1e-12,
                "dt {dt}, step {step}: E {e} -> {e1}"
            );
            for (_, _, t) in drag.iter() {
                assert!(t.power_w <= 1e-12, "power {}", t.power_w);
            }
            e = e1;
        }
        assert!(e < 0.5 * world.bodies[b].kinetic_energy().max(1e-9) + 1.0);
    }
}

#[test]
fn falling_plate_reaches_terminal_speed_at_game_step() {
    let mut world = PhysicsWorld::new();
    world.integration_parameters.dt = 1.0 / 60.0;
    let (plate, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 500.0, 0.0)),
        ColliderBuilder::cuboid(0.1, 0.002, 0.1).density(200.0),
    );
    let mut drag = DragInducerSet::new();
    let area = 0.04;
    let frame = Pose::rotation(Vector::new(-std::f32::consts::FRAC_PI_2, 0.0, 0.0));
    let h = drag
        .add(
            plate,
            frame,
            Inducer {
                area_m2: area,
                ..Default::default()
            },
        )
        .unwrap();
    for _ in 0..600 {
        drag.step_world(&mut world).unwrap();
    }
    let m = world.bodies[plate].mass() as f64;
    let terminal = (2.0 * m * 9.81 / (1.225 * 2.0 * area)).sqrt();
    let v = world.bodies[plate].linvel().y as f64;
    assert!(
        (v + terminal).abs() < 1e-3 * terminal,
        "v {v}, terminal {terminal}"
    );
    let t = drag.telemetry(h).unwrap();
    assert!((t.force_world.y - m * 9.81).abs() < 1e-3 * m * 9.81);
    assert!((t.normal_airspeed_m_s + terminal).abs() < 1e-3 * terminal);
}

#[test]
fn user_force_survives_every_drag_step() {
    let mut world = PhysicsWorld::new();
    let mut drag = DragInducerSet::new();
    let b = free_body(
        &mut world,
        &mut drag,
        Vector::new(3.0, 1.0, -2.0),
        Vector::new(5.0, 9.0, 1.0),
    );
    let (f, t) = (Vector::new(0.3, -1.7, 0.01), Vector::new(1e-3, 0.2, -0.07));
    world.bodies[b].add_force(f, true);
    world.bodies[b].add_torque(t, true);
    for _ in 0..50 {
        drag.step_world(&mut world).unwrap();
        assert_eq!(world.bodies[b].user_force(), f);
        assert_eq!(world.bodies[b].user_torque(), t);
    }
    // A controller that resets and sets its torque each step is not disturbed either.
    for i in 0..50 {
        let tau = Vector::Y * (0.01 * i as f32);
        world.bodies[b].reset_torques(true);
        world.bodies[b].add_torque(tau, true);
        drag.step_world(&mut world).unwrap();
        assert_eq!(world.bodies[b].user_torque(), tau);
    }
    // Between apply and step the drag is on the body; after finish it is gone again.
    let before = world.bodies[b].user_force();
    drag.apply(&mut world.bodies, 1.0 / 60.0, world.gravity, 0.0)
        .unwrap();
    assert_ne!(world.bodies[b].user_force(), before);
    drag.finish(&mut world.bodies);
    drag.finish(&mut world.bodies);
    assert_eq!(world.bodies[b].user_force(), before);
    // A force and torque added while the step is in flight stay; only the drag leaves.
    let (before_f, before_t) = (world.bodies[b].user_force(), world.bodies[b].user_torque());
    drag.apply(&mut world.bodies, 1.0 / 60.0, world.gravity, 0.0)
        .unwrap();
    let (extra_f, extra_t) = (Vector::new(0.0, 2.5, 0.0), Vector::new(0.0, 0.0, -0.3));
    world.bodies[b].add_force(extra_f, true);
    world.bodies[b].add_torque(extra_t, true);
    drag.finish(&mut world.bodies);
    let ulp = 4.0 * f32::EPSILON * 10.0;
    assert!(
        (world.bodies[b].user_force() - (before_f + extra_f))
            .abs()
            .max_element()
            < ulp
    );
    assert!(
        (world.bodies[b].user_torque() - (before_t + extra_t))
            .abs()
            .max_element()
            < ulp
    );
}

fn gusty_run() -> Vec<(Vector, Vector, Pose)> {
    let mut world = PhysicsWorld::new();
    world.integration_parameters.dt = 1.0 / 60.0;
    let mut drag = DragInducerSet::new();
    drag.set_wind(Box::new(crate::aero::GustWind::new(
        DVec3::new(4.0, 0.0, 1.0),
        0.3,
        16,
        0.5,
        20.0,
        42,
    )));
    let bodies: Vec<_> = (0..5)
        .map(|i| {
            let v = Vector::new(i as f32, 2.0, -1.0);
            free_body(
                &mut world,
                &mut drag,
                v,
                Vector::new(3.0, -1.0, i as f32 * 7.0),
            )
        })
        .collect();
    for _ in 0..200 {
        drag.step_world(&mut world).unwrap();
    }
    bodies
        .iter()
        .map(|&b| {
            let rb = &world.bodies[b];
            (rb.linvel(), rb.angvel(), *rb.position())
        })
        .collect()
}

#[test]
fn identical_runs_are_bit_identical() {
    let (a, b) = (gusty_run(), gusty_run());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(
            x.0.to_array().map(f32::to_bits),
            y.0.to_array().map(f32::to_bits)
        );
        assert_eq!(
            x.1.to_array().map(f32::to_bits),
            y.1.to_array().map(f32::to_bits)
        );
        assert_eq!(x.2, y.2);
    }
}

/// One apply from the same state: the implicit drag tends to the explicit force, error ∝ dt.
#[test]
fn implicit_drag_equals_explicit_force_as_dt_goes_to_zero() {
    let mut last_err = f64::INFINITY;
    for dt in [1e-2f32, 1e-3, 1e-4, 1e-5] {
        let mut forces = Vec::new();
        for integration in [Integration::BackwardEuler, Integration::Explicit] {
            let mut world = PhysicsWorld::new();
            let mut drag = DragInducerSet::new();
            drag.options.integration = integration;
            free_body(
                &mut world,
                &mut drag,
                Vector::new(5.0, -2.0, 3.0),
                Vector::new(20.0, 10.0, -30.0),
            );
            drag.apply(&mut world.bodies, dt, world.gravity, 0.0)
                .unwrap();
            let f: Vec<f64> = drag
                .iter()
                .flat_map(|(_, _, t)| {
                    (t.force_world.to_array().into_iter())
                        .chain(t.torque_com_world.to_array())
                        .collect::<Vec<_>>()
                })
                .collect();
            forces.push(f);
        }
        let scale = forces[1].iter().map(|x| x.abs()).fold(0.0, f64::max);
        let err = forces[0]
            .iter()
            .zip(&forces[1])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale;
        assert!(
            err < last_err / 5.0 || err < 1e-6,
            "dt {dt}: rel. error {err}, before {last_err}"
        );
        last_err = err;
    }
    assert!(last_err < 1e-3, "rel. error {last_err} at dt = 1e-5 s");
}

#[test]
fn newton_and_closed_form_agree_on_a_lumped_face() {
    // One face (closed form) vs the same face split in two coincident halves (Newton).
    let mut wrenches = Vec::new();
    for halves in [1, 2] {
        let mut world = PhysicsWorld::new();
        let (b, _) = world.insert(
            RigidBodyBuilder::dynamic()
                .linvel(Vector::new(1.0, -20.0, 3.0))
                .angvel(Vector::new(2.0, 5.0, -1.0)),
            ColliderBuilder::ball(0.01).density(100.0),
        );
        let mut drag = DragInducerSet::new();
        let frame = Pose::new(Vector::new(0.02, 0.0, 0.01), Vector::new(1.4, 0.2, 0.0));
        for _ in 0..halves {
            let face = Inducer {
                area_m2: 0.02 / halves as f64,
                ..Default::default()
            };
            drag.add(b, frame, face).unwrap();
        }
        let report = drag
            .apply(&mut world.bodies, 1.0 / 30.0, world.gravity, 0.0)
            .unwrap();
        assert_eq!(report.unconverged, 0);
        let sum = drag
            .iter()
            .fold(DVec3::ZERO, |acc, (_, _, t)| acc + t.force_world);
        wrenches.push(sum);
    }
    assert!(
        (wrenches[0] - wrenches[1]).length() < 1e-8 * wrenches[0].length(),
        "{wrenches:?}"
    );
}

#[test]
fn removed_body_is_skipped_and_reported_once() {
    let mut world = PhysicsWorld::new();
    let mut drag = DragInducerSet::new();
    let a = free_body(&mut world, &mut drag, Vector::X, Vector::Y);
    let b = free_body(&mut world, &mut drag, Vector::X, Vector::Y);
    drag.step_world(&mut world).unwrap();
    world.remove_body_with_colliders(a, true);
    let r1 = drag.step_world(&mut world).unwrap();
    let r2 = drag.step_world(&mut world).unwrap();
    assert_eq!(r1.newly_missing, vec![a]);
    assert!(r2.newly_missing.is_empty());
    assert_eq!(drag.missing_bodies(), &[a]);
    assert_eq!(r2.bodies, 1);
    assert!(drag
        .iter()
        .filter(|(_, i, _)| i.body == a)
        .all(|(_, _, t)| !t.active));
    assert!(world.bodies[b].linvel().is_finite());
}

#[test]
fn removing_an_inducer_takes_its_drag_out() {
    let mut world = PhysicsWorld::new();
    let mut drag = DragInducerSet::new();
    let (b, _) = world.insert(
        RigidBodyBuilder::dynamic().linvel(Vector::Z * 10.0),
        ColliderBuilder::ball(0.1),
    );
    let h = drag.add(b, Pose::IDENTITY, Inducer::default()).unwrap();
    drag.apply(&mut world.bodies, 1.0 / 60.0, world.gravity, 0.0)
        .unwrap();
    assert!(world.bodies[b].user_force().z < 0.0);
    assert!(drag.remove(h).is_some());
    assert!(drag.remove(h).is_none() && drag.get(h).is_none());
    world.step();
    drag.finish(&mut world.bodies);
    assert_eq!(world.bodies[b].user_force(), Vector::ZERO);
    drag.step_world(&mut world).unwrap();
    assert_eq!(world.bodies[b].user_force(), Vector::ZERO);
    assert!(drag.is_empty());
}

#[test]
fn bad_input_is_an_error_never_a_panic() {
    let mut drag = DragInducerSet::new();
    let body = RigidBodyHandle::from_raw_parts(0, 0);
    let cases = [
        (
            Inducer {
                area_m2: -1.0,
                ..Default::default()
            },
            "area_m2",
        ),
        (
            Inducer {
                area_m2: f64::INFINITY,
                ..Default::default()
            },
            "area_m2",
        ),
        (
            Inducer {
                cd: DragCoefficients {
                    front: f64::NAN,
                    back: 1.0,
                },
                ..Default::default()
            },
            "cd_front",
        ),
        (
            Inducer {
                cd: DragCoefficients {
                    front: 1.0,
                    back: -2.0,
                },
                ..Default::default()
            },
            "cd_back",
        ),
        (
            Inducer {
                span_m: Some(0.0),
                ..Default::default()
            },
            "span_m",
        ),
    ];
    for (face, field) in cases {
        let e = drag.add(body, Pose::IDENTITY, face).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
    let mut bad_frame = Pose::IDENTITY;
    bad_frame.translation.x = f32::NAN;
    assert_eq!(
        drag.add(body, bad_frame, Inducer::default()),
        Err(DragError::Frame)
    );
    assert!(drag
        .set_density(-1.0)
        .unwrap_err()
        .to_string()
        .contains("density"));
    assert!(drag.set_density(f64::NAN).is_err());
    assert!(drag.is_empty());
    let mut bodies = RigidBodySet::new();
    for dt in [0.0, -1.0, f32::NAN] {
        let e = drag.apply(&mut bodies, dt, Vector::ZERO, 0.0).unwrap_err();
        assert!(e.to_string().contains("dt_s"));
    }
}

struct NanWind;
impl WindField for NanWind {
    fn wind_at(&self, _: DVec3, _: f64) -> DVec3 {
        DVec3::new(f64::NAN, 0.0, 0.0)
    }
}

#[test]
fn a_non_finite_wind_puts_no_nan_in_the_world() {
    let mut world = PhysicsWorld::new();
    let mut drag = DragInducerSet::new();
    drag.set_wind(Box::new(NanWind));
    let b = free_body(&mut world, &mut drag, Vector::X, Vector::Y);
    let r = drag.step_world(&mut world).unwrap();
    assert_eq!(r.non_finite, 1);
    assert!(world.bodies[b].linvel().is_finite() && world.bodies[b].user_force() == Vector::ZERO);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]
    /// Power ≤ 0 for every inducer at every step, for random velocities, poses and wind.
    #[test]
    fn power_is_never_positive(
        v in prop::array::uniform3(-30.0f32..30.0),
        w in prop::array::uniform3(-200.0f32..200.0),
        rot in prop::array::uniform3(-3.0f32..3.0),
        wind in prop::array::uniform3(-20.0f64..20.0),
        user in prop::array::uniform3(-1.0f32..1.0),
        dt in 1e-4f32..(1.0 / 30.0),
    ) {
        let mut world = PhysicsWorld::new();
        world.integration_parameters.dt = dt;
        let mut drag = DragInducerSet::new();
        drag.set_wind(Box::new(UniformWind(DVec3::from_array(wind))));
        let b = free_body(&mut world, &mut drag, Vector::from_array(v), Vector::from_array(w));
        world.bodies[b].set_rotation(Rotation::from_scaled_axis(Vector::from_array(rot)), true);
        world.bodies[b].add_force(Vector::from_array(user), true);
        world.bodies[b].add_torque(Vector::from_array(user) * 0.01, true);
        for _ in 0..5 {
            drag.step_world(&mut world).unwrap();
            for (_, _, t) in drag.iter() {
                let scale = t.force_world.length() * t.airspeed_world.length()
                    + t.torque_com_world.length() * 300.0;
                prop_assert!(t.power_w <= 1e-9 * scale, "power {} W", t.power_w);
            }
            prop_assert_eq!(world.bodies[b].user_force(), Vector::from_array(user));
            prop_assert!(world.bodies[b].linvel().is_finite());
        }
    }
}

/// A plate sliding edge-first at 20° to its plane, rotations locked, no gravity: lift turns the
/// flow (more sideways velocity than drag alone gives), and still never adds energy.
#[test]
fn flat_plate_lift_turns_the_flow_and_never_adds_energy() {
    let mut sideways = Vec::new();
    let mut first_force = Vec::new();
    for lift in [None, Some(crate::aero::FlatPlateLift::default())] {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = 1.0 / 30.0;
        let (b, _) = world.insert(
            RigidBodyBuilder::dynamic()
                .linvel(Vector::X * 10.0)
                .lock_rotations()
                .can_sleep(false),
            ColliderBuilder::cuboid(0.05, 0.05, 0.001).density(200.0),
        );
        let mut drag = DragInducerSet::new();
        let frame = Pose::rotation(Vector::Y * 20f32.to_radians());
        let h = drag
            .add(
                b,
                frame,
                Inducer {
                    area_m2: 0.01,
                    ..Default::default()
                },
            )
            .unwrap();
        drag.set_lift(h, lift).unwrap();
        world.bodies[b].recompute_mass_properties_from_colliders(&world.colliders);
        // At a tiny step the implicit force is the explicit one: the lift is ½ρA sin 2α |v|².
        drag.apply(&mut world.bodies, 1e-6, Vector::ZERO, 0.0)
            .unwrap();
        drag.finish(&mut world.bodies);
        first_force.push(drag.telemetry(h).unwrap().force_world);
        let mut e = 50.0 * world.bodies[b].mass();
        for _ in 0..60 {
            let r = drag.step_world(&mut world).unwrap();
            assert_eq!(r.unconverged, 0);
            let e1 = world.bodies[b].kinetic_energy();
            assert!(e1 <= e * (1.0 + 1e-6), "E {e} -> {e1}");
            let t = drag.telemetry(h).unwrap();
            assert!(t.power_w <= 1e-9 * t.force_world.length() * t.airspeed_world.length());
            e = e1;
        }
        sideways.push(-world.bodies[b].linvel().z);
    }
    assert!(
        sideways[0] > 0.0 && sideways[1] > 1.05 * sideways[0],
        "{sideways:?}"
    );
    let lift_force = (first_force[1] - first_force[0]).length();
    let expected = 0.5 * 1.225 * 0.01 * 40f64.to_radians().sin() * 100.0;
    assert!(
        (lift_force / expected - 1.0).abs() < 1e-3,
        "{lift_force} vs {expected} N"
    );
    let mut drag = DragInducerSet::new();
    let h = drag
        .add(
            RigidBodyHandle::from_raw_parts(0, 0),
            Pose::IDENTITY,
            Inducer::default(),
        )
        .unwrap();
    let bad = crate::aero::FlatPlateLift { cl_max: f64::NAN };
    assert!(drag
        .set_lift(h, Some(bad))
        .unwrap_err()
        .to_string()
        .contains("cl_max"));
    drag.remove(h);
    assert_eq!(drag.set_lift(h, None), Err(DragError::UnknownInducer));
}

/// Large scenes solve their Newton-path bodies on rayon's threads: the result is the same bit
/// for bit. Two thirds of the bodies carry a strip (Newton path, more than
/// `PARALLEL_MIN_BODIES` of them), one third a lumped face (closed form, serial either way).
#[test]
fn parallel_and_serial_solves_are_bit_identical() {
    let run = |parallel: bool| {
        let mut world = PhysicsWorld::new();
        let mut drag = DragInducerSet::new();
        drag.options.parallel = parallel;
        let n = 2 * PARALLEL_MIN_BODIES;
        let bodies: Vec<_> = (0..n)
            .map(|i| {
                let body = RigidBodyBuilder::dynamic()
                    .translation(Vector::new(i as f32 * 2.0, 0.0, 0.0))
                    .linvel(Vector::new(1.0, (i % 7) as f32, -3.0))
                    .angvel(Vector::new(0.5, 2.0, (i % 5) as f32));
                let (h, _) = world.insert(body, ColliderBuilder::ball(0.05));
                let face = Inducer {
                    area_m2: 1e-3,
                    span_m: (i % 3 != 0).then_some(0.05),
                    ..Default::default()
                };
                drag.add(
                    h,
                    Pose::rotation(Vector::new(0.1 * i as f32, 0.0, 0.3)),
                    face,
                )
                .unwrap();
                h
            })
            .collect();
        for _ in 0..5 {
            drag.step_world(&mut world).unwrap();
        }
        bodies
            .iter()
            .map(|&h| {
                (
                    world.bodies[h].linvel().to_array().map(f32::to_bits),
                    world.bodies[h].angvel().to_array().map(f32::to_bits),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(true), run(false));
}

/// A body at rest in still air gets no drag and is left alone: rapier can put it to sleep.
/// Wind then wakes it: the face (normal `+z`) is pushed along the wind.
#[test]
fn a_resting_body_with_an_inducer_falls_asleep_and_wind_wakes_it() {
    let mut world = PhysicsWorld::new();
    world.insert_collider(ColliderBuilder::cuboid(10.0, 0.1, 10.0), None);
    let (b, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 0.3, 0.0)),
        ColliderBuilder::cuboid(0.1, 0.1, 0.1),
    );
    let mut drag = DragInducerSet::new();
    drag.add(b, Pose::IDENTITY, Inducer::default()).unwrap();
    for _ in 0..600 {
        drag.step_world(&mut world).unwrap();
    }
    assert!(world.bodies[b].is_sleeping());
    assert_eq!(world.bodies[b].user_force(), Vector::ZERO);
    let z0 = world.bodies[b].translation().z;
    drag.set_wind(Box::new(UniformWind(DVec3::new(0.0, 0.0, 20.0))));
    for _ in 0..30 {
        drag.step_world(&mut world).unwrap();
    }
    assert!(!world.bodies[b].is_sleeping());
    assert!(world.bodies[b].translation().z > z0, "the wind moved it");
    assert_eq!(world.bodies[b].user_force(), Vector::ZERO);
}

/// A wheel on a multibody revolute joint to a fixed base, spun by a constant torque, one
/// sub-step per step: ω after `n` steps is exactly `n dt τ/I` in rapier's joint velocity.
fn spun_multibody_wheel() -> (PhysicsWorld, RigidBodyHandle, f32) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = 1e-3;
    world.integration_parameters.num_solver_iterations = 1;
    let base = world.bodies.insert(RigidBodyBuilder::fixed());
    let wheel = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                0.01,
                Vector::new(1e-5, 1e-5, 1e-5),
            ))
            .allow_fast_rotation(true),
    );
    let joint = world
        .multibody_joints
        .insert(base, wheel, RevoluteJointBuilder::new(Vector::Y), true)
        .unwrap();
    // rapier's default joint damping (0.1 N·m·s/rad) off: a free wheel.
    let (mb, _) = world.multibody_joints.get_mut(joint).unwrap();
    mb.damping_mut().fill(0.0);
    world.bodies[wheel].recompute_mass_properties_from_colliders(&world.colliders);
    world.bodies[wheel].add_torque(Vector::Y * 1e-3, true);
    (world, wheel, 1e-3 * 1e-3 / 1e-5)
}

#[test]
fn multibody_link_velocities_are_end_of_step_after_step_world() {
    // rapier alone leaves the link's velocity one (sub-)step behind its joint velocity ...
    let (mut world, wheel, per_step) = spun_multibody_wheel();
    for _ in 0..10 {
        world.step();
    }
    let w = world.bodies[wheel].angvel().y;
    assert!(
        (w - 9.0 * per_step).abs() < 1e-4 * per_step,
        "raw rapier: ω = {w}"
    );
    // ... `step_world` (through `sync_multibody_link_velocities`) reads the end-of-step value.
    let (mut world, wheel, per_step) = spun_multibody_wheel();
    let mut drag = DragInducerSet::new();
    for n in 1..=10 {
        drag.step_world(&mut world).unwrap();
        let w = world.bodies[wheel].angvel().y;
        assert!(
            (w - n as f32 * per_step).abs() < 1e-4 * per_step,
            "step {n}: ω = {w}, expected {}",
            n as f32 * per_step
        );
    }
}

/// A body's first drag step is already implicit, whether it got its inducer before the first
/// step or later: a light plate thrown at 40 m/s is braked below its start speed, not by an
/// explicit force of the start speed (which would reverse it).
#[test]
fn a_new_body_is_braked_implicitly_from_its_first_step() {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    let mut drag = DragInducerSet::new();
    let plate = |world: &mut PhysicsWorld, drag: &mut DragInducerSet| {
        // Inserted into the sets directly (not through `PhysicsWorld::insert`).
        let b = world
            .bodies
            .insert(RigidBodyBuilder::dynamic().linvel(Vector::new(0.0, 0.0, 40.0)));
        let collider = ColliderBuilder::cuboid(0.1, 0.1, 0.0005).density(10.0);
        world
            .colliders
            .insert_with_parent(collider, b, &mut world.bodies);
        let face = Inducer {
            area_m2: 0.04,
            ..Default::default()
        };
        let h = drag.add(b, Pose::IDENTITY, face).unwrap();
        (b, h)
    };
    let (first, h1) = plate(&mut world, &mut drag);
    drag.step_world(&mut world).unwrap();
    // Added after some steps: it is still visited once.
    for _ in 0..3 {
        drag.step_world(&mut world).unwrap();
    }
    let (second, h2) = plate(&mut world, &mut drag);
    drag.step_world(&mut world).unwrap();
    for (b, h) in [(first, h1), (second, h2)] {
        let v = world.bodies[b].linvel().z;
        assert!(v > 0.0 && v < 40.0, "speed {v}");
        assert!(drag.telemetry(h).unwrap().power_w < 0.0);
    }
    // An explicit first step would have thrown the second plate backwards: c v² dt / m.
    let m = world.bodies[second].mass() as f64;
    let explicit_dv = 0.5 * 1.225 * 2.0 * 0.04 * 40.0 * 40.0 / m / 60.0;
    assert!(
        explicit_dv > 40.0,
        "the test needs a stiff plate: Δv {explicit_dv}"
    );
}

/// Wind that grows along `x`: `w = (0, 0, x)` m/s.
struct ShearWind;

impl WindField for ShearWind {
    fn wind_at(&self, p: DVec3, _: f64) -> DVec3 {
        DVec3::new(0.0, 0.0, p.x)
    }
}

/// On the closed-form path, a varying wind is sampled at each face's own origin (world): two
/// resting plates at x = 2 m and x = −3 m, each with its face 1 m further along x, feel 3 m/s
/// and −2 m/s of wind along their normals (a little less after the step: the face moves with
/// the wind).
#[test]
fn a_varying_wind_is_sampled_at_each_face() {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    let mut drag = DragInducerSet::new();
    drag.set_wind(Box::new(ShearWind));
    let mut faces = Vec::new();
    for x in [2.0f32, -3.0] {
        let (b, _) = world.insert(
            RigidBodyBuilder::dynamic().translation(Vector::new(x, 0.0, 0.0)),
            ColliderBuilder::cuboid(0.1, 0.1, 0.005).density(2000.0),
        );
        // The face 1 m further along x than the body: the wind there is x + 1.
        let face = Pose::translation(1.0, 0.0, 0.0);
        faces.push((
            x as f64 + 1.0,
            drag.add(b, face, Inducer::default()).unwrap(),
        ));
    }
    drag.step_world(&mut world).unwrap();
    for (wind, h) in faces {
        let t = drag.telemetry(h).unwrap();
        // Relative to the air the face moves against the wind, slightly less after the step.
        let rel = -t.normal_airspeed_m_s / wind;
        assert!(
            rel > 0.98 && rel <= 1.0,
            "wind {wind}: normal airspeed {}",
            t.normal_airspeed_m_s
        );
        assert!(t.force_world.z * wind > 0.0, "pushed along the wind");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]
    /// Drag never adds energy, at any step from 1 µs to 1 s, on bodies from 10 mg to 100 kg at
    /// up to 300 m/s and 1000 rad/s: a ball (isotropic inertia, so rapier adds no gyroscopic
    /// change) with two faces, no gravity, still air. Its kinetic energy never rises, and the
    /// drag's telemetry power is never positive.
    #[test]
    fn drag_dissipates_at_any_step(
        v in prop::array::uniform3(-300.0f32..300.0),
        w in prop::array::uniform3(-1000.0f32..1000.0),
        dt_log in -6.0f32..0.0,
        density_log in -1.0f32..5.0,
        area_log in -6.0f64..0.0,
    ) {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = 10f32.powf(dt_log);
        let (b, _) = world.insert(
            RigidBodyBuilder::dynamic()
                .linvel(Vector::from_array(v))
                .angvel(Vector::from_array(w))
                .can_sleep(false),
            ColliderBuilder::ball(0.05).density(10f32.powf(density_log)),
        );
        world.bodies[b].recompute_mass_properties_from_colliders(&world.colliders);
        let mut drag = DragInducerSet::new();
        let area = 10f64.powf(area_log);
        for (frame, k) in [
            (Pose::new(Vector::new(0.05, 0.0, 0.0), Vector::new(0.0, 1.2, 0.0)), 1.0),
            (Pose::new(Vector::new(0.0, -0.03, 0.02), Vector::new(0.7, 0.0, 0.4)), 0.3),
        ] {
            drag.add(b, frame, Inducer { area_m2: area * k, ..Default::default() }).unwrap();
        }
        let mut e = world.bodies[b].kinetic_energy() as f64;
        for _ in 0..4 {
            let r = drag.step_world(&mut world).unwrap();
            prop_assert_eq!(r.non_finite, 0);
            let e1 = world.bodies[b].kinetic_energy() as f64;
            // f32 state: rounding of the velocities is the only slack.
            prop_assert!(e1 <= e * (1.0 + 1e-5) + 1e-12, "energy {} -> {} J", e, e1);
            for (_, _, t) in drag.iter() {
                let scale = t.force_world.length() * t.airspeed_world.length()
                    + t.torque_com_world.length() * 1000.0;
                prop_assert!(t.power_w <= 1e-9 * scale + 1e-12, "power {} W", t.power_w);
            }
            e = e1;
        }
    }

    /// The closed form of one lumped face and the Newton solve (the same face split into two
    /// coincident halves) give the same drag, for any state, pose, area and step.
    #[test]
    fn closed_form_and_newton_agree(
        v in prop::array::uniform3(-100.0f32..100.0),
        w in prop::array::uniform3(-300.0f32..300.0),
        at in prop::array::uniform3(-0.05f32..0.05),
        rot in prop::array::uniform3(-3.0f32..3.0),
        area_log in -5.0f64..-1.0,
        dt_log in -5.0f32..-0.5,
        density_log in 0.0f32..4.0,
    ) {
        let mut wrenches = Vec::new();
        for halves in [1, 2] {
            let mut world = PhysicsWorld::new();
            let (b, _) = world.insert(
                RigidBodyBuilder::dynamic()
                    .linvel(Vector::from_array(v))
                    .angvel(Vector::from_array(w)),
                ColliderBuilder::cuboid(0.03, 0.01, 0.02).density(10f32.powf(density_log)),
            );
            world.bodies[b].recompute_mass_properties_from_colliders(&world.colliders);
            let mut drag = DragInducerSet::new();
            let frame = Pose::new(Vector::from_array(at), Vector::from_array(rot));
            for _ in 0..halves {
                let face = Inducer { area_m2: 10f64.powf(area_log) / halves as f64, ..Default::default() };
                drag.add(b, frame, face).unwrap();
            }
            let report = drag
                .apply(&mut world.bodies, 10f32.powf(dt_log), world.gravity, 0.0)
                .unwrap();
            prop_assert_eq!(report.unconverged, 0);
            let (f, t) = drag.iter().fold((DVec3::ZERO, DVec3::ZERO), |acc, (_, _, t)| {
                (acc.0 + t.force_world, acc.1 + t.torque_com_world)
            });
            wrenches.push((f, t));
        }
        let (f0, t0) = wrenches[0];
        let (f1, t1) = wrenches[1];
        // Newton stops at a velocity residual of 1e-11 (1 + |u|): a force floor of ten times
        // that, m · 1e-10 / dt, covers nearly-still bodies whose drag is ~1e-12 N.
        let mass = 10f64.powf(density_log as f64) * 0.06 * 0.02 * 0.04;
        let floor = mass * 1e-10 * (1.0 + 100.0) / 10f64.powf(dt_log as f64);
        let scale = f0.length();
        prop_assert!((f0 - f1).length() <= 1e-7 * scale + floor, "{:?} vs {:?}", f0, f1);
        prop_assert!(
            (t0 - t1).length() <= 1e-7 * (t0.length() + 0.05 * scale) + 0.05 * floor,
            "{:?} vs {:?}", t0, t1
        );
    }
}
