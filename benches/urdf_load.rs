//! Loading a URDF into rapier as the link count grows: a chain of fixed links (fused into one
//! body) and a chain of hinges, each link with an inertial and a box collider. Linear in the
//! link count (the bar: 20,000 fixed links under 1 s). And the planar model derived from the
//! AeroTail monopod with a chain of fixed links on its body (`planar_from_urdf`, which `run`
//! does for every URDF scene): linear through one kinematic tree (1,000 links took 2.85 s
//! when each link searched the joints). And the start of a 3D run on that file
//! (`start_run`: load into rapier, derive the planar model and the law, take the first step),
//! the bar of 20,000 fixed links under 1 s. And a collision mesh of a million triangles (a box
//! tessellated into 1,000,000 triangles, a 50 MB binary STL, written by the bench): read as a
//! stream, its repeated vertices merged and the points inside its extreme points' polytope
//! dropped, its hull is the box's 8 corners (a 200 MB STL took 204 s and 6.9 GB before; now
//! about 3.3 s and 110 MB through `aerotail inspect --json`). And the worst case the hull is
//! allowed, `MAX_HULL_POINTS` points on a sphere.

use aerotail::robots::monopod::{MonopodOptions, MonopodSim};
use aerotail::urdf::{
    load_file, load_str, planar_from_urdf, BaseMode, LoadOptions, MonopodSpec, MonopodTail,
    UrdfDocument,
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

/// A binary STL of a box of side 0.2 m, each face an `n` x `n` grid of squares (two
/// triangles each: `12 n²` triangles).
fn tessellated_box_stl(n: usize) -> Vec<u8> {
    let h = 0.1f32;
    let tris = 12 * n * n;
    let mut b = Vec::with_capacity(84 + 50 * tris);
    b.extend_from_slice(&[0u8; 80]);
    b.extend_from_slice(&(tris as u32).to_le_bytes());
    for axis in 0..3 {
        for side in [-h, h] {
            for i in 0..n {
                for j in 0..n {
                    let p = |a: usize, c: usize| {
                        let mut q = [0.0f32; 3];
                        q[axis] = side;
                        q[(axis + 1) % 3] = -h + 2.0 * h * a as f32 / n as f32;
                        q[(axis + 2) % 3] = -h + 2.0 * h * c as f32 / n as f32;
                        q
                    };
                    let quad = [p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)];
                    for t in [[0, 1, 2], [0, 2, 3]] {
                        b.extend_from_slice(&[0u8; 12]);
                        for k in t {
                            for x in quad[k] {
                                b.extend_from_slice(&x.to_le_bytes());
                            }
                        }
                        b.extend_from_slice(&[0u8; 2]);
                    }
                }
            }
        }
    }
    b
}

/// A binary STL of `n` triangles of distinct points on a sphere of radius 0.1 m (fixed seed).
fn sphere_points_stl(n: usize) -> Vec<u8> {
    let mut s = 12345u64;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(n as u32).to_le_bytes());
    for _ in 0..n {
        b.extend_from_slice(&[0u8; 12]);
        for _ in 0..3 {
            let z = 2.0 * next() - 1.0;
            let t = std::f64::consts::TAU * next();
            let r = (1.0 - z * z).sqrt();
            for x in [0.1 * r * t.cos(), 0.1 * r * t.sin(), 0.1 * z] {
                b.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

fn mesh_hull(c: &mut Criterion) {
    let mut g = c.benchmark_group("mesh_hull");
    g.sample_size(10);
    let dir = tempfile::tempdir().unwrap();
    let options = LoadOptions {
        base: BaseMode::Fixed,
        ..Default::default()
    };
    let cases = [
        ("box_1e6_triangles", tessellated_box_stl(289)),
        (
            "sphere_max_hull_points",
            sphere_points_stl(aerotail::urdf::MAX_HULL_POINTS / 3),
        ),
    ];
    for (name, stl) in cases {
        let mesh = dir.path().join(format!("{name}.stl"));
        std::fs::write(&mesh, stl).unwrap();
        let urdf = dir.path().join(format!("{name}.urdf"));
        std::fs::write(
            &urdf,
            format!(
                r#"<robot name="m"><link name="a"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial><collision><geometry><mesh filename="{name}.stl"/></geometry></collision></link></robot>"#
            ),
        )
        .unwrap();
        g.bench_function(name, |b| {
            b.iter(|| black_box(load_file(&urdf, &options).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, urdf_load, planar_derivation, start_run, mesh_hull);
criterion_main!(benches);
