use rapier3d::prelude::*;
use std::time::Instant;

fn build(substeps: usize, with_tail: bool, multibody: bool) -> (PhysicsWorld, RigidBodyHandle) {
    let mut w = PhysicsWorld::new();
    w.gravity = if std::env::var("NOGROUND").is_ok() {
        Vector::new(0.0, 9.81, 0.0)
    } else {
        Vector::new(0.0, 0.0, -9.81)
    };
    w.integration_parameters.dt = 1e-3;
    w.integration_parameters.num_solver_iterations = substeps;
    let g = w.bodies.insert(RigidBodyBuilder::fixed());
    w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(1.0, 1.0, 0.05)
            .translation(Vector::new(0.0, 0.0, -0.05))
            .friction(1.0),
        g,
        &mut w.bodies,
    );
    let tilt = 30f32.to_radians();
    let pose = Pose::new(Vector::new(0.0, 0.0, 0.001), Vector::Y * tilt);
    let zc = (0.001 * 0.0406 + 0.02 * 0.0812) / 0.021;
    let iyy = 5.4945e-7 + 0.001 * (0.0406f32 - zc).powi(2) + 0.02 * (0.0812f32 - zc).powi(2);
    let stance = w.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(pose)
            .additional_mass_properties(MassProperties::new(
                Vector::new(0.0, 0.0, zc),
                0.021,
                Vector::new(iyy, iyy, 2e-9),
            ))
            .can_sleep(false),
    );
    w.colliders.insert_with_parent(
        ColliderBuilder::cylinder(0.015, 0.001)
            .density(0.0)
            .friction(1.0),
        stance,
        &mut w.bodies,
    );
    if with_tail {
        let tp = pose * Pose::translation(0.0, 0.0, 0.0812);
        let tail = w.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(tp)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    1e-4,
                    Vector::new(8.3e-8, 8.3e-8, 1.1e-10),
                ))
                .can_sleep(false)
                .allow_fast_rotation(true),
        );
        let joint = RevoluteJointBuilder::new(Vector::Y)
            .local_anchor1(Vector::new(0.0, 0.0, 0.0812))
            .local_anchor2(Vector::ZERO);
        if multibody {
            w.multibody_joints.insert(stance, tail, joint, true);
        } else {
            w.impulse_joints.insert(stance, tail, joint, true);
        }
    }
    (w, stance)
}

fn main() {
    let only: Option<usize> = std::env::args().nth(1).map(|a| a.parse().unwrap());
    for (k, (sub, tail, mb)) in [
        (1, false, false),
        (4, false, false),
        (1, true, false),
        (2, true, false),
        (4, true, false),
        (1, true, true),
        (4, true, true),
    ]
    .into_iter()
    .enumerate()
    {
        if only.is_some_and(|o| o != k) {
            continue;
        }
        let (mut w, stance) = build(sub, tail, mb);
        for _ in 0..50 {
            w.step();
        }
        let n = 20000;
        let t = Instant::now();
        for _ in 0..n {
            w.step();
        }
        let us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
        let p = w.bodies[stance].translation();
        println!(
            "substeps {sub} tail {tail} multibody {mb}: {us:.2} us/step; foot {:.4} {:.4} {:.4}",
            p.x, p.y, p.z
        );
    }
}
