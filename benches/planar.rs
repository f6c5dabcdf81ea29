//! Speed of the planar model: one example test, and the whole paper reproduction (both sets).

use aerotail_lab::experiments::{paper, ParamSet};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn example_test(c: &mut Criterion) {
    let scene = paper::paper_scenes()
        .unwrap()
        .into_iter()
        .find(|s| s.name() == "example")
        .unwrap();
    for case in scene.cases(Some(ParamSet::Reference)).unwrap() {
        c.bench_function(&format!("example_3s_dt1e-4_rk4_{}", case.tail_name), |b| {
            b.iter(|| black_box(aerotail_lab::experiments::run_planar(&case).unwrap()).len())
        });
    }
}

fn whole_paper(c: &mut Criterion) {
    let mut g = c.benchmark_group("paper");
    g.sample_size(10);
    g.bench_function("both_sets_compute", |b| {
        b.iter(|| {
            let (a, r) = rayon::join(
                || paper::run(ParamSet::Reference).unwrap(),
                || paper::run(ParamSet::AsPrinted).unwrap(),
            );
            black_box((a.cases.len(), r.cases.len()))
        })
    });
    g.bench_function("both_sets_with_files", |b| {
        let dir_scratch = tempfile::tempdir().unwrap();
        let dir = dir_scratch.path().to_path_buf();
        b.iter(|| {
            let (a, r) = rayon::join(
                || paper::run(ParamSet::Reference).unwrap(),
                || paper::run(ParamSet::AsPrinted).unwrap(),
            );
            aerotail_lab::report::write_paper(&dir.join("reference"), &a, &r).unwrap();
            aerotail_lab::report::write_paper(&dir.join("as-printed"), &r, &a).unwrap();
        })
    });
    g.finish();
}

criterion_group!(benches, example_test, whole_paper);
criterion_main!(benches);
