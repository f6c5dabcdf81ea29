//! The README's "Using the drag in a rapier project", as a user's program: a plate falls to its
//! terminal speed √(2mg/(ρ C_D A)), and the program exits with an error if it does not.

use aerotail::{aero::Inducer, drag::DragInducerSet};
use rapier3d::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut world = PhysicsWorld::new();
    let (plate, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 100.0, 0.0)),
        ColliderBuilder::cuboid(0.1, 0.001, 0.1).density(500.0),
    );
    // Still sea-level air (1.225 kg/m³).
    let mut drag = DragInducerSet::new();
    // The inducer frame is relative to the body's pose; its +z is the face normal.
    let face_up = Pose::rotation(Vector::new(-std::f32::consts::FRAC_PI_2, 0.0, 0.0));
    let face = Inducer {
        area_m2: 0.04,
        ..Default::default() // C_D = 2
    };
    drag.add(plate, face_up, face)?;
    for _ in 0..600 {
        drag.step_world(&mut world)?; // apply drag, world.step(), take the drag out again
    }

    let mass = world.bodies[plate].mass() as f64;
    let terminal = (2.0 * mass * 9.81 / (1.225 * 2.0 * 0.04)).sqrt();
    let speed = -world.bodies[plate].linvel().y as f64;
    println!("plate after 10 s: {speed:.4} m/s; √(2mg/(ρ C_D A)) = {terminal:.4} m/s");
    if (speed - terminal).abs() > 1e-3 * terminal {
        return Err(format!("expected the terminal speed {terminal} m/s, got {speed} m/s").into());
    }
    Ok(())
}
