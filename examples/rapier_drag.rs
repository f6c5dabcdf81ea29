//! Drag in a plain rapier scene: a falling plate reaches its terminal speed √(2mg/(ρ C_D A)),
//! and a paddle driven by a motor torque settles where drag balances it, √(τ/k).
//! Run with `cargo run --release --example rapier_drag`.

use aerotail::drag::{DragInducerSet, InducerBuilder};
use rapier3d::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut world = PhysicsWorld::new(); // gravity −y, 1/60 s steps
    let mut drag = DragInducerSet::new(); // still sea-level air

    // A 20 cm square plate, 2 mm thick, falling from 200 m.
    let body = RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 200.0, 0.0));
    let shape = ColliderBuilder::cuboid(0.1, 0.001, 0.1).density(500.0);
    let (plate, _) = world.insert(body, shape);
    // A 0.04 m² face, C_D = 2 whichever side leads, its normal along the plate's y.
    let face = InducerBuilder::new(0.04).cd(2.0, 2.0).normal(Vector::Y);
    drag.insert_with_parent(face, plate)?;

    // A paddle on a vertical axle fixed to the world: a 5 cm² blade at each end of a 10 cm arm,
    // driven by 0.01 N·m. Fast rotation lets rapier spin it beyond π/4 rad per step.
    let hub = world.insert_body(RigidBodyBuilder::fixed());
    let body = RigidBodyBuilder::dynamic().allow_fast_rotation(true);
    let shape = ColliderBuilder::cuboid(0.1, 0.005, 0.005).sensor(true);
    let (paddle, _) = world.insert(body, shape);
    world.insert_impulse_joint(hub, paddle, RevoluteJointBuilder::new(Vector::Y));
    world.bodies[paddle].add_torque(Vector::Y * 0.01, true); // the motor: a user torque
    for x in [0.1, -0.1] {
        let blade = InducerBuilder::paper_face().origin(Vector::new(x, 0.0, 0.0));
        drag.insert_with_parent(blade, paddle)?;
    }

    for _ in 0..600 {
        drag.step_world(&mut world)?; // apply drag, step, take the drag out again
    }

    let m = world.bodies[plate].mass() as f64;
    let terminal = (2.0 * m * 9.81 / (1.225 * 2.0 * 0.04)).sqrt();
    let v = -world.bodies[plate].linvel().y;
    println!("plate: {v:.3} m/s; √(2mg/(ρ C_D A)) = {terminal:.3} m/s");
    let k = 1.225 * 2.0 * 5e-4 * 0.1f64.powi(3); // two blades: k = ρ C_D A l³
    let w = world.bodies[paddle].angvel().y;
    println!(
        "paddle: {w:.2} rad/s; √(τ/k) = {:.2} rad/s",
        (0.01 / k).sqrt()
    );
    Ok(())
}
