//! Drag cost: per inducer per step, and its share of a rapier step on 10,000 free bodies.
//!
//! `cargo bench --bench drag` (add `-- --quick` for a short run). Fixed seed: every run builds
//! the same scenes.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rapier3d::prelude::*;

mod support;
use support::scene;

fn per_inducer(c: &mut Criterion) {
    let mut g = c.benchmark_group("drag_per_inducer");
    // (name, bodies, strip, parallel): the Newton path on rayon's threads needs at least
    // `PARALLEL_MIN_BODIES` Newton bodies, hence 2,048 in its two cases.
    for (name, n, strip, parallel) in [
        ("lumped_closed_form", 1000, false, false),
        ("lumped_plus_strip_newton", 1000, true, false),
        ("lumped_plus_strip_newton_2048_serial", 2048, true, false),
        ("lumped_plus_strip_newton_2048_parallel", 2048, true, true),
    ] {
        let (mut world, mut drag) = scene(n, strip);
        drag.options.parallel = parallel;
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
