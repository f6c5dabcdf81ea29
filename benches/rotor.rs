//! µs per step of a body carrying two spinning tails as rotors of the plugin
//! (`aerotail::rotor`: one rigid body, the tails' spins the plugin's states), at dt = 1 ms, in
//! free space without gravity, the tails at 500 rad/s under a motor torque with one paper face
//! each; and the same body's rapier step without them (what the rotors add).
//!
//! `cargo bench --bench rotor`.

use aerotail::aero::Inducer;
use aerotail::rotor::{RotorFace, RotorSet, RotorSpec};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use std::hint::black_box;

const LEVER_M: f64 = 0.05;
const SPIN_INERTIA: f64 = 2.5e-7;

fn world() -> PhysicsWorld {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::ZERO;
    w.integration_parameters.dt = 1e-3;
    w
}

fn body(w: &mut PhysicsWorld) -> RigidBodyHandle {
    let h = w.insert_body(RigidBodyBuilder::dynamic().can_sleep(false));
    w.insert_collider(ColliderBuilder::ball(0.02).mass(0.02).build(), Some(h));
    h
}

fn rotors() -> (PhysicsWorld, RotorSet) {
    let mut w = world();
    let b = body(&mut w);
    let mut set = RotorSet::new();
    for axis in [Vector3::x(), Vector3::y()] {
        let face = RotorFace {
            inducer: Inducer::TABLE_I,
            pose: Isometry3::from_parts(
                Translation3::new(LEVER_M, 0.0, 0.0),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2),
            ),
        };
        let spec = RotorSpec {
            axis,
            centre_m: Vector3::new(0.0, 0.0, 0.04),
            mass_kg: 1e-4,
            spin_inertia_kg_m2: SPIN_INERTIA,
            transverse_inertia_kg_m2: 0.5 * SPIN_INERTIA,
            faces: vec![face],
        };
        let h = set
            .insert(
                b,
                spec,
                &mut w.bodies,
                &mut w.colliders,
                &w.multibody_joints,
            )
            .unwrap();
        set.set_state(h, 500.0, 0.0).unwrap();
        set.set_motor_torque(h, 0.01).unwrap();
    }
    (w, set)
}

fn bench(c: &mut Criterion) {
    let (mut w, mut set) = rotors();
    c.bench_function("two_tails_as_rotors_dt1ms", |bch| {
        bch.iter(|| {
            set.step_world(black_box(&mut w));
        })
    });
    // The same body without its rotors: what rapier's step alone costs.
    let mut w = world();
    body(&mut w);
    c.bench_function("the_body_alone_dt1ms", |bch| {
        bch.iter(|| {
            black_box(&mut w).step();
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
