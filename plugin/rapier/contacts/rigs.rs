//! Closed-form contact rigs: small rapier scenes whose exact answer is known, to measure a
//! [`ContactSettings`] against (the crate's tests, and `cargo run --release --example
//! contact_table`).
//!
//! | rig | closed form |
//! | --- | --- |
//! | [`rolling`]: a ball or a cylinder on its side, torque `T` about its axis | rolls without slipping while `m r T/(I + m r²) ≤ μ m g`: contact-point slip `x − x₀ − r φ = 0` |
//! | [`roly_poly_rest_deg`]: a ball weighted `d` below its centre, torque `T` | rests at `T = m g d sin ψ` |

use rapier3d::prelude::*;

use super::ContactSettings;

/// What rolls in [`rolling`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Roller {
    /// A solid ball, `I = 2/5 m r²`.
    Ball,
    /// A solid cylinder on its side (its axis along `y`, as long as its diameter), `I = 1/2 m r²`.
    Cylinder,
}

/// What a [`rolling`] run measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rolling {
    /// Distance the centre travelled along `x`, m.
    pub rolled_m: f64,
    /// The contact point's slip `x − x₀ − r φ` (`φ` the angle turned about `y`), m.
    pub slip_m: f64,
    /// Deepest penetration of the roller into the ground after the first 0.1 s, m.
    pub sink_max_m: f64,
    /// The friction the closed form needs, as a fraction of `μ N`.
    pub friction_ratio: f64,
}

impl Rolling {
    /// `|slip| / rolled`.
    pub fn slip_fraction(&self) -> f64 {
        self.slip_m.abs() / self.rolled_m.abs()
    }
}

/// Rolls a 0.1 kg `roller` of `radius_m` on a ground box (friction `mu` on both) for `duration_s`
/// at `dt_s` with `iterations` solver iterations, driven by the torque about `y` whose rolling
/// needs a friction of `0.1 μ N`: `T = 0.1 μ g (I + m r²)/r`. The body may turn fast
/// (`allow_fast_rotation`), so rapier's cap on a step's turn does not cut the spin.
pub fn rolling(
    roller: Roller,
    radius_m: f32,
    mu: f32,
    dt_s: f32,
    iterations: usize,
    settings: &ContactSettings,
    duration_s: f32,
) -> Rolling {
    let (m, r, g) = (0.1f32, radius_m, 9.81f32);
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -g);
    world.integration_parameters.dt = dt_s;
    world.integration_parameters.num_solver_iterations = iterations;
    settings.apply(&mut world.integration_parameters);
    world.colliders.insert(
        ColliderBuilder::cuboid(2.0, 2.0, 0.05)
            .translation(Vector::new(0.0, 0.0, -0.05))
            .friction(mu),
    );
    let (shape, inertia) = match roller {
        Roller::Ball => (ColliderBuilder::ball(r), Vector::splat(0.4 * m * r * r)),
        // rapier's cylinder runs along its local y: on its side, rolling along x.
        Roller::Cylinder => {
            let axial = 0.5 * m * r * r;
            let across = m * (3.0 * r * r + (2.0 * r) * (2.0 * r)) / 12.0;
            (
                ColliderBuilder::cylinder(r, r),
                Vector::new(across, axial, across),
            )
        }
    };
    let i_roll = inertia.y;
    let x0 = -1.0f32;
    let body = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(x0, 0.0, r))
            .can_sleep(false)
            // rapier caps a step's turn at π/4 unless told otherwise: at 1/60 s a 1 cm ball
            // would stop spinning up at 47 rad/s.
            .allow_fast_rotation(true)
            .additional_mass_properties(MassProperties::new(Vector::ZERO, m, inertia)),
    );
    world
        .colliders
        .insert_with_parent(shape.density(0.0).friction(mu), body, &mut world.bodies);
    let torque = 0.1 * mu * g * (i_roll + m * r * r) / r;
    world.bodies[body].add_torque(Vector::new(0.0, torque, 0.0), true);
    let steps = (duration_s / dt_s).round() as usize;
    let (mut phi, mut sink_max) = (0.0f64, 0.0f64);
    let heading = |rot: Rotation| {
        let x = rot * Vector::X;
        // Turning about +y carries x towards −z.
        (-(x.z as f64)).atan2(x.x as f64)
    };
    let mut last = heading(world.bodies[body].position().rotation);
    for k in 0..steps {
        world.step();
        let p = world.bodies[body].position();
        let h = heading(p.rotation);
        phi += (h - last + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        last = h;
        if (k + 1) as f32 * dt_s > 0.1 {
            sink_max = sink_max.max((r - p.translation.z) as f64);
        }
    }
    let x = world.bodies[body].position().translation.x as f64;
    let rolled = x - x0 as f64;
    Rolling {
        rolled_m: rolled,
        slip_m: rolled - r as f64 * phi,
        sink_max_m: sink_max,
        friction_ratio: (m * r * torque / (i_roll + m * r * r) / (mu * m * g)) as f64,
    }
}

/// A 1 kg ball of radius 5 cm whose centre of mass is 2 cm below its centre, on a ground with
/// friction 1, pushed by a constant torque `T = m g d sin ψ` about `y` and damped, for 6 s at
/// 1 ms: it rolls to the tilt `ψ = target_deg` and stays there. Returns the final tilt, degrees.
pub fn roly_poly_rest_deg(settings: &ContactSettings, iterations: usize, target_deg: f64) -> f64 {
    let (m, r, d, g) = (1.0f32, 0.05f32, 0.02f32, 9.81f32);
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -g);
    world.integration_parameters.dt = 1e-3;
    world.integration_parameters.num_solver_iterations = iterations;
    settings.apply(&mut world.integration_parameters);
    world.colliders.insert(
        ColliderBuilder::cuboid(1.0, 1.0, 0.05)
            .translation(Vector::new(0.0, 0.0, -0.05))
            .friction(1.0),
    );
    let inertia = 0.4 * m * r * r;
    let ball = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, 0.0, r))
            .angular_damping(20.0)
            .can_sleep(false)
            .additional_mass_properties(MassProperties::new(
                Vector::new(0.0, 0.0, -d),
                m,
                Vector::splat(inertia),
            )),
    );
    world.colliders.insert_with_parent(
        ColliderBuilder::ball(r).density(0.0).friction(1.0),
        ball,
        &mut world.bodies,
    );
    let torque = m * g * d * (target_deg.to_radians() as f32).sin();
    world.bodies[ball].add_torque(Vector::new(0.0, torque, 0.0), true);
    for _ in 0..6000 {
        world.step();
    }
    let up = world.bodies[ball].position().rotation * Vector::Z;
    (up.x.hypot(up.y) as f64).atan2(up.z as f64).to_degrees()
}
