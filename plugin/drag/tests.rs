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
        (Pose::IDENTITY, Inducer::paper_face()),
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
                ..Inducer::paper_face()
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

/// A 20 cm square plate of 32 g (4 mm of density 200) at rest 500 m up, with its collider.
fn falling_plate(world: &mut PhysicsWorld) -> (RigidBodyHandle, ColliderHandle) {
    world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 500.0, 0.0)),
        ColliderBuilder::cuboid(0.1, 0.002, 0.1).density(200.0),
    )
}

#[test]
fn falling_plate_reaches_terminal_speed_at_game_step() {
    let mut world = PhysicsWorld::new();
    world.integration_parameters.dt = 1.0 / 60.0;
    let (plate, _) = falling_plate(&mut world);
    let mut drag = DragInducerSet::new();
    let area = 0.04;
    let frame = Pose::rotation(Vector::new(-std::f32::consts::FRAC_PI_2, 0.0, 0.0));
    let h = drag
        .add(
            plate,
            frame,
            Inducer {
                area_m2: area,
                ..Inducer::paper_face()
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
                ..Inducer::paper_face()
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

/// A body removed from rapier's own set (`bodies.remove(..)`, as a rapier user removes one)
/// takes its inducers with it: the next step drops them from the drag set and reports the body
/// and the inducers once; the other bodies' drag goes on (a plate still reaches its terminal
/// speed).
#[test]
fn a_body_removed_from_rapier_drops_its_inducers_on_the_next_step() {
    let mut world = PhysicsWorld::new();
    world.integration_parameters.dt = 1.0 / 60.0;
    let mut drag = DragInducerSet::new();
    let a = free_body(&mut world, &mut drag, Vector::X, Vector::Y);
    let on_a: Vec<InducerHandle> = drag.inducers_on(a).collect();
    assert_eq!(on_a.len(), 3);
    let (plate, _) = falling_plate(&mut world);
    let area = 0.04;
    let face = InducerBuilder::new(area).cd(2.0, 2.0).normal(Vector::Y);
    let on_plate = drag.insert_with_parent(face, plate).unwrap();
    drag.step_world(&mut world).unwrap();
    let w = &mut world;
    let removed = w.bodies.remove(
        a,
        &mut w.islands,
        &mut w.colliders,
        &mut w.impulse_joints,
        &mut w.multibody_joints,
        &mut w.soft_bodies,
        true,
    );
    assert!(removed.is_some());
    let r1 = drag.step_world(&mut world).unwrap();
    assert_eq!(r1.newly_missing, vec![a]);
    assert_eq!(r1.dropped_inducers, on_a);
    assert_eq!((r1.bodies, r1.inducers), (1, 1));
    assert_eq!(drag.len(), 1);
    assert!(on_a.iter().all(|&h| drag.get(h).is_none()));
    assert!(on_a.iter().all(|&h| drag.remove(h).is_none()));
    assert_eq!(drag.inducers_on(a).count(), 0);
    for _ in 0..600 {
        let r = drag.step_world(&mut world).unwrap();
        assert!(r.newly_missing.is_empty() && r.dropped_inducers.is_empty());
    }
    let m = world.bodies[plate].mass() as f64;
    let terminal = (2.0 * m * 9.81 / (1.225 * 2.0 * area)).sqrt();
    let v = world.bodies[plate].linvel().y as f64;
    assert!(
        (v + terminal).abs() < 1e-3 * terminal,
        "v {v}, terminal {terminal}"
    );
    assert!(drag.telemetry(on_plate).unwrap().active);
}

#[test]
fn removing_an_inducer_takes_its_drag_out() {
    let mut world = PhysicsWorld::new();
    let mut drag = DragInducerSet::new();
    let (b, _) = world.insert(
        RigidBodyBuilder::dynamic().linvel(Vector::Z * 10.0),
        ColliderBuilder::ball(0.1),
    );
    let h = drag.add(b, Pose::IDENTITY, Inducer::paper_face()).unwrap();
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
                ..Inducer::paper_face()
            },
            "area_m2",
        ),
        (
            Inducer {
                area_m2: f64::INFINITY,
                ..Inducer::paper_face()
            },
            "area_m2",
        ),
        (
            Inducer {
                cd: DragCoefficients {
                    front: f64::NAN,
                    back: 1.0,
                },
                ..Inducer::paper_face()
            },
            "cd_front",
        ),
        (
            Inducer {
                cd: DragCoefficients {
                    front: 1.0,
                    back: -2.0,
                },
                ..Inducer::paper_face()
            },
            "cd_back",
        ),
        (
            Inducer {
                span_m: Some(0.0),
                ..Inducer::paper_face()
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
        drag.add(body, bad_frame, Inducer::paper_face()),
        Err(DragError::Frame)
    );
    // A refused density leaves the air as it was.
    assert!(drag
        .set_density(-1.0)
        .unwrap_err()
        .to_string()
        .contains("density"));
    assert!(drag.set_density(f64::NAN).is_err());
    assert_eq!(drag.density_kg_m3(), crate::aero::AIR_DENSITY_SEA_LEVEL);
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
                    ..Inducer::paper_face()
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
            Inducer::paper_face(),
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
                    ..Inducer::paper_face()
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
    drag.add(b, Pose::IDENTITY, Inducer::paper_face()).unwrap();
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
            ..Inducer::paper_face()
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
            drag.add(b, face, Inducer::paper_face()).unwrap(),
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
            drag.add(b, frame, Inducer { area_m2: area * k, ..Inducer::paper_face() }).unwrap();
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
                let face = Inducer { area_m2: 10f64.powf(area_log) / halves as f64, ..Inducer::paper_face() };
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

/// Inserting returns a handle that reads the inducer back; removing by that handle returns it
/// and takes its drag off the body (the body then falls exactly as one that never had drag);
/// a removed handle stays dead, also after its slot is reused.
#[test]
fn inducer_handles_round_trip_through_insert_and_remove() {
    let mut world = PhysicsWorld::new();
    world.integration_parameters.dt = 1.0 / 60.0;
    let ball = |world: &mut PhysicsWorld, x: f32| {
        let body = RigidBodyBuilder::dynamic().translation(Vector::new(x, 100.0, 0.0));
        world
            .insert(body, ColliderBuilder::ball(0.05).density(100.0))
            .0
    };
    let (b, bare) = (ball(&mut world, 0.0), ball(&mut world, 1.0));
    let mut drag = DragInducerSet::new();
    let lift = crate::aero::FlatPlateLift { cl_max: 0.8 };
    let strip = InducerBuilder::new(2e-3)
        .cd(2.3, 1.2)
        .span(0.05)
        .span_samples(3)
        .lift(lift)
        .origin(Vector::new(0.03, 0.0, 0.0))
        .normal(Vector::new(0.0, 2.0, 0.0));
    let h1 = drag.insert_with_parent(strip, b).unwrap();
    let h2 = (drag.insert_with_parent(InducerBuilder::paper_face(), b)).unwrap();
    assert_ne!(h1, h2);
    assert_eq!(
        (drag.len(), drag.inducers_on(b).collect::<Vec<_>>()),
        (2, vec![h1, h2])
    );
    let got = *drag.get(h1).unwrap();
    assert_eq!(got.body, b);
    assert_eq!(got.lift, Some(lift));
    assert_eq!(got.inducer.area_m2, 2e-3);
    assert_eq!((got.inducer.cd.front, got.inducer.cd.back), (2.3, 1.2));
    assert_eq!(
        (got.inducer.span_m, got.inducer.span_samples),
        (Some(0.05), 3)
    );
    assert_eq!(got.frame_local.translation, Vector::new(0.03, 0.0, 0.0));
    // The normal, given as a non-unit vector, is the frame's +z.
    assert!((got.frame_local.rotation * Vector::Z - Vector::Y).length() < 1e-6);
    assert_eq!(drag.get(h2).unwrap().inducer, Inducer::paper_face());
    // Drag acts while they are on (the body falls slower than the bare one)...
    for _ in 0..60 {
        drag.step_world(&mut world).unwrap();
    }
    assert!(world.bodies[b].linvel().y > world.bodies[bare].linvel().y + 0.01);
    // ...and not at all once both are removed by their handles.
    assert_eq!(drag.remove(h1), Some(got));
    assert!(drag.remove(h2).is_some());
    assert!(drag.remove(h1).is_none() && drag.get(h2).is_none());
    assert!(drag.telemetry(h1).is_none() && drag.is_empty());
    assert_eq!(drag.inducers_on(b).count(), 0);
    let v0 = world.bodies[b].linvel().y;
    let bare0 = world.bodies[bare].linvel().y;
    for _ in 0..60 {
        drag.step_world(&mut world).unwrap();
    }
    assert_eq!(world.bodies[b].user_force(), Vector::ZERO);
    let (dv, dv_bare) = (
        world.bodies[b].linvel().y - v0,
        world.bodies[bare].linvel().y - bare0,
    );
    assert!(
        (dv - dv_bare).abs() < 1e-5,
        "Δv {dv} vs free fall {dv_bare}"
    );
    assert!((dv as f64 + 9.81).abs() < 1e-4, "Δv over 1 s {dv}");
    // A new inducer may reuse the slot, never the handle.
    let h3 = drag
        .insert_with_parent(InducerBuilder::paper_face(), b)
        .unwrap();
    assert!(h3 != h1 && h3 != h2);
    assert!(drag.get(h1).is_none() && drag.get(h2).is_none() && drag.get(h3).is_some());
}

/// Every bad field of the builder is an error naming it and what was expected, and nothing is
/// inserted.
#[test]
fn builder_errors_name_the_field_and_what_was_expected() {
    let mut world = PhysicsWorld::new();
    let (body, _) = world.insert(RigidBodyBuilder::dynamic(), ColliderBuilder::ball(0.1));
    let mut drag = DragInducerSet::new();
    let plate = InducerBuilder::new(0.01).cd(2.0, 2.0);
    let mut nan_frame = Pose::IDENTITY;
    nan_frame.translation.y = f32::NAN;
    let cases = [
        (
            InducerBuilder::new(0.01),
            "inducer cd is not set: expected the drag coefficients, .cd(front, back)",
        ),
        (
            InducerBuilder::new(-1.0).cd(2.0, 2.0),
            "invalid area_m2 = -1: expected a finite area >= 0 m^2",
        ),
        (
            InducerBuilder::new(f64::NAN).cd(2.0, 2.0),
            "invalid area_m2 = NaN: expected a finite area >= 0 m^2",
        ),
        (
            InducerBuilder::new(0.01).cd(f64::INFINITY, 2.0),
            "invalid cd_front = inf: expected a finite drag coefficient >= 0",
        ),
        (
            InducerBuilder::new(0.01).cd(2.0, -0.5),
            "invalid cd_back = -0.5: expected a finite drag coefficient >= 0",
        ),
        (
            plate.span(0.0),
            "invalid span_m = 0: expected a finite span > 0 m",
        ),
        (
            plate.span(0.1).span_samples(9),
            "invalid span_samples = 9: expected between 1 and 8 strips",
        ),
        (
            plate.span_samples(3),
            "inducer span_m is not set: expected a span, .span(m), for span_samples to divide",
        ),
        (
            plate.lift(crate::aero::FlatPlateLift { cl_max: -1.0 }),
            "invalid cl_max = -1: expected a finite lift coefficient >= 0",
        ),
        (
            plate.normal(Vector::ZERO),
            "invalid normal = 0: expected a finite, non-zero face normal in the body's frame",
        ),
        (
            plate.normal(Vector::new(f32::NAN, 1.0, 0.0)),
            "expected a finite, non-zero face normal",
        ),
        (
            plate.frame(nan_frame),
            "invalid frame_local: expected a finite pose",
        ),
    ];
    for (builder, message) in cases {
        let e = drag.insert_with_parent(builder, body).unwrap_err();
        assert!(
            e.to_string().contains(message),
            "{e:?}: {e}, not {message:?}"
        );
        assert_eq!(builder.build(body).unwrap_err().to_string(), e.to_string());
    }
    assert!(drag.is_empty());
    // The same builder with the field set right goes in; `frame` after `normal` wins.
    let frame = Pose::translation(0.0, 0.1, 0.0);
    let h = drag
        .insert_with_parent(plate.normal(Vector::X).frame(frame), body)
        .unwrap();
    assert_eq!(drag.get(h).unwrap().frame_local, frame);
}

/// A plate on a falling body, put there with the builder, reaches the terminal speed
/// `√(2mg/(ρ C_D A))` with the coefficient of the side that leads and the density set on the
/// set: face up (moving against its normal, `back` leads) and face down (`front` leads).
#[test]
fn a_built_plate_falls_at_its_terminal_speed_with_its_leading_sides_cd() {
    let (front, back, density) = (1.2, 2.3, 1.0);
    for (normal, cd) in [(Vector::Y, back), (-Vector::Y, front)] {
        let mut world = PhysicsWorld::new();
        world.integration_parameters.dt = 1.0 / 60.0;
        let (plate, _) = falling_plate(&mut world);
        let mut drag = DragInducerSet::new();
        drag.set_density(density).unwrap();
        assert_eq!(drag.air().density_kg_m3, density);
        let area = 0.04;
        let face = InducerBuilder::new(area).cd(front, back).normal(normal);
        let h = drag.insert_with_parent(face, plate).unwrap();
        for _ in 0..900 {
            drag.step_world(&mut world).unwrap();
        }
        let m = world.bodies[plate].mass() as f64;
        let terminal = (2.0 * m * 9.81 / (density * cd * area)).sqrt();
        let v = world.bodies[plate].linvel().y as f64;
        assert!(
            (v + terminal).abs() < 1e-3 * terminal,
            "normal {normal:?}: v {v}, terminal {terminal}"
        );
        let t = drag.telemetry(h).unwrap();
        assert!((t.force_world.y - m * 9.81).abs() < 1e-3 * m * 9.81);
        let dt = world.integration_parameters.dt as f64;
        assert!(
            (drag.time_s - 900.0 * dt).abs() < 1e-9,
            "time {}",
            drag.time_s
        );
    }
}

/// The step contract by hand: `begin_step`, the physics step, `end_step` is `step_world` bit
/// for bit, on a body whose mass rapier has not computed yet (inserted into the sets
/// directly); `end_step` without a step begun does nothing.
#[test]
fn begin_and_end_step_are_step_world() {
    let run = |by_hand: bool, steps: usize| {
        let mut world = PhysicsWorld::new();
        let b = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .linvel(Vector::new(1.0, 2.0, 30.0))
                .angvel(Vector::new(0.0, 5.0, 0.0)),
        );
        // A collider that gets its density after it is attached: rapier updates the body's
        // mass only at its next step.
        let collider = ColliderBuilder::cuboid(0.1, 0.1, 0.0005).density(0.0);
        let c = (world.colliders).insert_with_parent(collider, b, &mut world.bodies);
        world.colliders[c].set_density(10.0);
        assert_eq!(
            world.bodies[b].mass(),
            0.0,
            "rapier computes the mass at its step"
        );
        let mut drag = DragInducerSet::new();
        let face = InducerBuilder::new(0.04).cd(2.0, 2.0).span(0.2);
        drag.insert_with_parent(face, b).unwrap();
        for _ in 0..steps {
            if by_hand {
                let (dt, g) = (world.integration_parameters.dt, world.gravity);
                drag.begin_step(&mut world.bodies, &world.colliders, dt, g)
                    .unwrap();
                world.step();
                assert_eq!(
                    drag.end_step(&mut world.bodies, &world.multibody_joints),
                    Some(dt)
                );
                assert_eq!(
                    drag.end_step(&mut world.bodies, &world.multibody_joints),
                    None
                );
            } else {
                drag.step_world(&mut world).unwrap();
            }
        }
        let rb = &world.bodies[b];
        (rb.linvel(), rb.angvel(), *rb.position(), drag.time_s)
    };
    assert_eq!(run(true, 30), run(false, 30));
    // The first step's drag was implicit (the mass was there): the plate is braked, not thrown
    // back by an explicit force of its start speed (Δv = c v² dt / m, some 1,800 m/s here).
    let first = run(true, 1).0.z;
    assert!(first > 0.0 && first < 30.0, "{first}");
}
