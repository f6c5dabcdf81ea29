//! µs per step of the 3D monopod (rapier + drag + controller) at dt = 1 ms, pinned and in contact,
//! and of the two-tail robot in contact.

use aerotail::robots::monopod::{MonopodOptions, MonopodSim};
use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisSim};
use aerotail::urdf::BaseMode;
use aerotail_lab::experiments::two_axis::TWO_TAIL_URDF;
use criterion::{criterion_group, criterion_main, Criterion};
use rapier3d::prelude::*;
use std::hint::black_box;

const URDF: &str = include_str!("../urdf/monopod_aerotail.urdf");

fn monopod(c: &mut Criterion) {
    // The defaults (one sub-step), and contact with rapier's default of four for comparison.
    // Fixed links fused (the default: foot, leg+body, tail) and kept apart (foot, leg, body, tail).
    for (name, base, iterations, correction, fuse) in [
        ("pinned_aerotail_dt1ms", BaseMode::Pinned, 1, 90.0, true),
        (
            "pinned_aerotail_dt1ms_unfused",
            BaseMode::Pinned,
            1,
            90.0,
            false,
        ),
        ("contact_aerotail_dt1ms", BaseMode::Contact, 1, 30.0, true),
        (
            "contact_aerotail_dt1ms_unfused",
            BaseMode::Contact,
            1,
            30.0,
            false,
        ),
        (
            "contact_aerotail_dt1ms_4substeps",
            BaseMode::Contact,
            4,
            30.0,
            true,
        ),
    ] {
        let options = MonopodOptions {
            base,
            solver_iterations: iterations,
            correction_deg: correction,
            dt_s: 1e-3,
            fuse_fixed_links: fuse,
            ..Default::default()
        };
        // Warm the world into balancing (the first 0.5 s), then time single steps.
        let mut sim =
            MonopodSim::from_urdf_str(URDF, "urdf/monopod_aerotail.urdf", options).unwrap();
        for _ in 0..500 {
            sim.step().unwrap();
        }
        c.bench_function(name, |b| b.iter(|| black_box(sim.step().unwrap())));
    }
    // The two-tail robot on its ball foot (contact, exact contacts), from 30° towards azimuth
    // 45°, both tails working: warmed for 0.5 s, then single steps. The default four sub-steps
    // (what the yaw's angular-momentum budget needs), and one.
    for (name, iterations) in [
        ("two_axis_contact_dt1ms", 4),
        ("two_axis_contact_dt1ms_1substep", 1),
    ] {
        let mut sim = TwoAxisSim::from_urdf_str(
            TWO_TAIL_URDF,
            "urdf/monopod_aerotail_2tails.urdf",
            TwoAxisOptions {
                azimuth_deg: 45.0,
                solver_iterations: iterations,
                ..Default::default()
            },
        )
        .unwrap();
        for _ in 0..500 {
            sim.step().unwrap();
        }
        c.bench_function(name, |b| b.iter(|| black_box(sim.step().unwrap())));
    }
}

/// rapier alone on the simplest worlds, at dt = 1 ms and one sub-step: the floor under any
/// monopod built on it (no drag, no controller, no telemetry).
fn rapier_floor(c: &mut Criterion) {
    let mut g = c.benchmark_group("rapier_floor_dt1ms");
    for (name, ground, wheel) in [
        ("one_free_body", false, None),
        ("one_box_resting_on_ground", true, None),
        ("box_on_ground_with_multibody_wheel", true, Some(true)),
        ("box_on_ground_with_impulse_joint_wheel", true, Some(false)),
    ] {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        world.integration_parameters.dt = 1e-3;
        world.integration_parameters.num_solver_iterations = 1;
        if ground {
            let fixed = world.bodies.insert(RigidBodyBuilder::fixed());
            world.colliders.insert_with_parent(
                ColliderBuilder::cuboid(1.0, 1.0, 0.05).translation(Vector::new(0.0, 0.0, -0.05)),
                fixed,
                &mut world.bodies,
            );
        } else {
            world.gravity = Vector::ZERO;
        }
        let (body, _) = world.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, 0.0, 0.01))
                .can_sleep(false),
            ColliderBuilder::cuboid(0.01, 0.01, 0.01).density(1000.0),
        );
        if let Some(multibody) = wheel {
            let w = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(Vector::new(0.0, 0.0, 0.05))
                    .additional_mass_properties(MassProperties::new(
                        Vector::ZERO,
                        1e-3,
                        Vector::new(1e-7, 1e-7, 1e-7),
                    ))
                    .can_sleep(false),
            );
            let joint =
                RevoluteJointBuilder::new(Vector::Y).local_anchor1(Vector::new(0.0, 0.0, 0.04));
            if multibody {
                world.multibody_joints.insert(body, w, joint, true);
            } else {
                world.impulse_joints.insert(body, w, joint, true);
            }
        }
        for _ in 0..200 {
            world.step();
        }
        g.bench_function(name, |b| b.iter(|| world.step()));
    }
    g.finish();
}

criterion_group!(benches, monopod, rapier_floor);
criterion_main!(benches);
