//! Loading a URDF into rapier as the link count grows: a chain of fixed links (fused into one
//! body) and a chain of hinges, each link with an inertial and a box collider. Linear in the
//! link count (the bar: 20,000 fixed links under 1 s). And the planar model derived from the
//! AeroTail monopod with a chain of fixed links on its body (`planar_from_urdf`, which `run`
//! does for every URDF scene): linear through one kinematic tree (1,000 links took 2.85 s
//! when each link searched the joints). And the start of a 3D run on that file
//! (`start_run`: load into rapier, derive the planar model and the law, take the first step),
//! the bar of 20,000 fixed links under 1 s.

use aerotail::robots::monopod::{MonopodOptions, MonopodSim};
use aerotail::urdf::{
    load_str, planar_from_urdf, BaseMode, LoadOptions, MonopodSpec, MonopodTail, UrdfDocument,
};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::fmt::Write as _;
use std::hint::black_box;

fn chain(n: usize, kind: &str) -> String {
    let link = |s: &mut String, i: usize| {
        let _ = write!(
            s,
            r#"<link name="l{i}"><inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial><collision><geometry><box size="0.01 0.01 0.01"/></geometry></collision></link>"#
        );
    };
    let mut s = String::from("<robot name=\"chain\">\n");
    link(&mut s, 0);
    for i in 1..n {
        link(&mut s, i);
        let _ = writeln!(
            s,
            r#"<joint name="j{i}" type="{kind}"><origin xyz="0 0 0.01"/><parent link="l{p}"/><child link="l{i}"/><axis xyz="0 1 0"/></joint>"#,
            p = i - 1
        );
    }
    s.push_str("</robot>\n");
    s
}

fn urdf_load(c: &mut Criterion) {
    let mut g = c.benchmark_group("urdf_load");
    g.sample_size(10);
    for (kind, sizes) in [("fixed", [1_000, 20_000]), ("continuous", [100, 1_000])] {
        for n in sizes {
            let xml = chain(n, kind);
            let options = LoadOptions {
                base: BaseMode::Contact,
                ..Default::default()
            };
            g.bench_with_input(BenchmarkId::new(kind, n), &xml, |b, xml| {
                b.iter(|| black_box(load_str(xml, "chain.urdf", &options).unwrap()))
            });
        }
    }
    g.finish();
}

fn planar_derivation(c: &mut Criterion) {
    let mut g = c.benchmark_group("planar_from_urdf");
    g.sample_size(10);
    for n in [1_000, 20_000] {
        let xml = monopod_with_fixed_links(n);
        g.bench_with_input(BenchmarkId::new("fixed_links", n), &xml, |b, xml| {
            b.iter(|| {
                let doc = UrdfDocument::parse(xml, "chain.urdf").unwrap();
                black_box(planar_from_urdf(&doc, Default::default()).unwrap())
            })
        });
    }
    g.finish();
}

/// The monopod with `n` fixed links on its body.
fn monopod_with_fixed_links(n: usize) -> String {
    let monopod = MonopodSpec::reference(MonopodTail::Aerotail)
        .to_urdf_string()
        .unwrap();
    let mut extra = String::new();
    let mut parent = "body".to_string();
    for i in 0..n {
        let _ = write!(
            extra,
            r#"<link name="x{i}"><inertial><mass value="1e-9"/><inertia ixx="1e-15" ixy="0" ixz="0" iyy="1e-15" iyz="0" izz="1e-15"/></inertial></link><joint name="xj{i}" type="fixed"><parent link="{parent}"/><child link="x{i}"/></joint>"#
        );
        parent = format!("x{i}");
    }
    monopod.replace("</robot>", &format!("{extra}</robot>"))
}

fn start_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("start_run");
    g.sample_size(10);
    for n in [1_000, 20_000] {
        let xml = monopod_with_fixed_links(n);
        g.bench_with_input(BenchmarkId::new("fixed_links", n), &xml, |b, xml| {
            b.iter(|| {
                let mut sim =
                    MonopodSim::from_urdf_str(xml, "chain.urdf", MonopodOptions::default())
                        .unwrap();
                black_box(sim.step().unwrap())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, urdf_load, planar_derivation, start_run);
criterion_main!(benches);
