//! µs per step of the two-tail robot from 30° (azimuth 30°) in contact, at the default step
//! (1 ms, 4 sub-steps): its tails as rotors on one rigid body
//! (`aerotail::robots::world::WorldRig::two_tails_as_rotors`), against the multibody runner
//! (`aerotail::robots::two_axis::TwoAxisSim`, each tail a link), both with the law, the drag
//! and the contact; the first 200 steps of a run (the fall back to upright, the tails at speed).
//!
//! `cargo bench --bench two_tails_rotors`.

use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisSim};
use aerotail::robots::world::WorldRig;
use aerotail::urdf::MonopodSpec;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

const STEPS: usize = 200;

fn options() -> TwoAxisOptions {
    TwoAxisOptions {
        azimuth_deg: 30.0,
        ..Default::default()
    }
}

fn bench(c: &mut Criterion) {
    let xml = MonopodSpec::reference_two_tails(None)
        .to_urdf_string()
        .unwrap();
    let mut g = c.benchmark_group("two_tails_200_steps");
    g.sample_size(20);
    g.bench_function("rotors", |b| {
        b.iter_batched(
            || WorldRig::two_tails_as_rotors(&xml, "two_tails.urdf", &options()).unwrap(),
            |mut rig| {
                for _ in 0..STEPS {
                    rig.step().unwrap();
                }
                rig
            },
            BatchSize::LargeInput,
        )
    });
    g.bench_function("multibody", |b| {
        b.iter_batched(
            || TwoAxisSim::from_urdf_str(&xml, "two_tails.urdf", options()).unwrap(),
            |mut sim| {
                for _ in 0..STEPS {
                    sim.step().unwrap();
                }
                sim
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
