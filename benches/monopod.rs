//! µs per step of the 3D monopod (rapier + drag + controller) at dt = 1 ms, pinned and in contact.

use aerotail::rapier::monopod::{MonopodOptions, MonopodSim};
use aerotail::urdf::BaseMode;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

const URDF: &str = include_str!("../urdf/monopod_aerotail.urdf");

fn monopod(c: &mut Criterion) {
    // The defaults (one sub-step), and contact with rapier's default of four for comparison.
    for (name, base, iterations, correction) in [
        ("pinned_aerotail_dt1ms", BaseMode::Pinned, 1, 90.0),
        ("contact_aerotail_dt1ms", BaseMode::Contact, 1, 30.0),
        (
            "contact_aerotail_dt1ms_4substeps",
            BaseMode::Contact,
            4,
            30.0,
        ),
    ] {
        let options = MonopodOptions {
            base,
            solver_iterations: iterations,
            correction_deg: correction,
            dt_s: 1e-3,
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
}

criterion_group!(benches, monopod);
criterion_main!(benches);
