//! The benches' shared scene: a fixed seed, so every run and every bench builds the same bodies.

use aerotail::aero::{DragCoefficients, Inducer};
use aerotail::drag::DragInducerSet;
use rapier3d::prelude::*;

/// splitmix64 in [−1, 1): a fixed-seed, dependency-free generator.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }
    fn vec(&mut self, scale: f32) -> Vector {
        Vector::new(self.next(), self.next(), self.next()) * scale
    }
}

/// `n` free plates on a grid 1 m apart (no contacts), random velocities and poses, no gravity,
/// each with one lumped face (or a lumped face and a strip, for the Newton path).
pub fn scene(n: usize, strip: bool) -> (PhysicsWorld, DragInducerSet) {
    let mut rng = Rng(0xAE20_7A11);
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    let mut drag = DragInducerSet::new();
    let side = (n as f64).cbrt().ceil() as usize;
    for i in 0..n {
        let p = Vector::new(
            (i % side) as f32,
            ((i / side) % side) as f32,
            (i / side / side) as f32,
        );
        let body = RigidBodyBuilder::dynamic()
            .translation(p)
            .rotation(rng.vec(3.0))
            .linvel(rng.vec(10.0))
            .angvel(rng.vec(20.0))
            .can_sleep(false);
        let (h, _) = world.insert(
            body,
            ColliderBuilder::cuboid(0.1, 0.005, 0.1).density(100.0),
        );
        world.bodies[h].recompute_mass_properties_from_colliders(&world.colliders);
        let face = Inducer {
            area_m2: 0.04,
            ..Inducer::paper_face()
        };
        drag.add(
            h,
            Pose::rotation(Vector::X * -std::f32::consts::FRAC_PI_2),
            face,
        )
        .unwrap();
        if strip {
            let strip = Inducer {
                area_m2: 0.01,
                cd: DragCoefficients {
                    front: 2.3,
                    back: 1.2,
                },
                span_m: Some(0.2),
                span_samples: 4,
            };
            drag.add(h, Pose::translation(0.0, 0.0, 0.1), strip)
                .unwrap();
        }
    }
    (world, drag)
}
