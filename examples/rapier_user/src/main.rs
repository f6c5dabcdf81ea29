//! The README's "Using the drag in a rapier project", as a user's program: a plate falls to its
//! terminal speed √(2mg/(ρ C_D A)), and the program exits with an error if it does not.

use aerotail::drag::{DragInducerSet, InducerBuilder};
use rapier3d::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut world = PhysicsWorld::new();
    let (plate, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 100.0, 0.0)),
        ColliderBuilder::cuboid(0.1, 0.001, 0.1).density(500.0),
    );
    // Still sea-level air (1.225 kg/m³).
    let mut drag = DragInducerSet::new();
    // A 0.04 m² face with C_D = 2 whichever side leads; its normal, in the body's frame, is y
    // (the builder's frame is relative to the body's pose, and its +z is the face normal).
    let (area, cd) = (0.04, 2.0);
    let face = InducerBuilder::new(area).cd(cd, cd).normal(Vector::Y);
    // Like rapier's `ColliderSet::insert_with_parent`: the set owns the inducer, by handle.
    let handle = drag.insert_with_parent(face, plate)?;
    for _ in 0..600 {
        drag.step_world(&mut world)?; // apply drag, world.step(), take the drag out again
    }

    let mass = world.bodies[plate].mass() as f64;
    let terminal = (2.0 * mass * 9.81 / (drag.density_kg_m3() * cd * area)).sqrt();
    let speed = -world.bodies[plate].linvel().y as f64;
    let drag_force = drag.telemetry(handle).map_or(0.0, |t| t.force_world.y);
    println!(
        "plate after 10 s: {speed:.4} m/s; √(2mg/(ρ C_D A)) = {terminal:.4} m/s; \
         drag {drag_force:.4} N against the weight {:.4} N",
        mass * 9.81
    );
    if (speed - terminal).abs() > 1e-3 * terminal {
        return Err(format!("expected the terminal speed {terminal} m/s, got {speed} m/s").into());
    }
    Ok(())
}
