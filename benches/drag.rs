//! Drag cost: per inducer per step, and its share of a rapier step on 10,000 free bodies.
//!
//! `cargo bench --bench drag` (add `-- --quick` for a short run). Fixed seed: every run builds
//! the same scenes.

use std::hint::black_box;
use std::time::Duration;

use aerotail::aero::{DragCoefficients, Inducer};
use aerotail::rapier::DragInducerSet;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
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
fn scene(n: usize, strip: bool) -> (PhysicsWorld, DragInducerSet) {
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
            ..Default::default()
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

fn per_inducer(c: &mut Criterion) {
    let mut g = c.benchmark_group("drag_per_inducer");
    for (name, strip) in [
        ("lumped_closed_form", false),
        ("lumped_plus_strip_newton", true),
    ] {
        let (mut world, mut drag) = scene(1000, strip);
        g.throughput(Throughput::Elements(drag.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = drag.apply(&mut world.bodies, 1.0 / 60.0, world.gravity, 0.0);
                drag.finish(&mut world.bodies);
                black_box(r.unwrap());
            })
        });
    }
    g.finish();
}

fn ten_thousand_bodies(c: &mut Criterion) {
    let mut g = c.benchmark_group("scene_10k_free_bodies");
    g.sample_size(20).measurement_time(Duration::from_secs(8));
    // Persistent worlds, one step per iteration (warmed up by criterion's warm-up steps).
    let mut plain = scene(10_000, false).0;
    g.bench_function("rapier_step", |b| b.iter(|| plain.step()));
    // rapier's own cost of a user force: every body touched through `get_mut` each step (what
    // any external force, drag or not, costs rapier: the body enters its modified set).
    let mut touched = scene(10_000, false).0;
    let handles: Vec<_> = touched.bodies.iter().map(|(h, _)| h).collect();
    g.bench_function("rapier_step_with_user_forces", |b| {
        b.iter(|| {
            for &h in &handles {
                let rb = &mut touched.bodies[h];
                rb.reset_forces(false);
                rb.add_force(Vector::new(0.0, 1e-3, 0.0), true);
            }
            touched.step()
        })
    });
    let (mut world, mut drag) = scene(10_000, false);
    g.bench_function("drag_and_rapier_step", |b| {
        b.iter(|| black_box(drag.step_world(&mut world).unwrap()))
    });
    let (mut world, mut drag) = scene(10_000, false);
    g.bench_function("drag_alone", |b| {
        b.iter(|| {
            let r = drag.apply(&mut world.bodies, 1.0 / 60.0, world.gravity, 0.0);
            drag.finish(&mut world.bodies);
            black_box(r.unwrap());
        })
    });
    g.finish();
}

criterion_group!(benches, per_inducer, ten_thousand_bodies);
criterion_main!(benches);
