//! The fuzz targets' bodies, shared by the cargo-fuzz binaries (fuzz/fuzz_targets/*.rs) and by
//! the regression test that replays the kept corpus on stable (tests/fuzz_regressions.rs).
//! Each one must never panic; the drag target also checks that finite input gives finite output.

use std::path::Path;

/// The scene parser and resolver: any text parses or gives an error naming the file; a parsed
/// scene resolves into cases or gives an error.
pub fn scene(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Relative URDF paths resolve against the repository's scenes/ folder (run from the root).
    let file = Path::new("scenes/fuzz.toml");
    if let Ok(scene) = aerotail_lab::scene::parse(file, text) {
        let _ = scene.name();
        if let Ok(cases) = scene.cases(None) {
            for c in &cases {
                assert!(c.dt_s.is_finite() && c.dt_s > 0.0, "{}", c.dt_s);
                assert!(c.duration_s.is_finite() && c.duration_s > 0.0);
            }
        }
    }
}

/// The URDF document (with the drag-inducer extension) and the rapier loader.
pub fn urdf(data: &[u8]) {
    let Ok(xml) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(doc) = aerotail::urdf::UrdfDocument::parse(xml, "fuzz.urdf") {
        let _ = doc.check_movable_root();
    }
    for base in [
        aerotail::urdf::BaseMode::Pinned,
        aerotail::urdf::BaseMode::Fixed,
    ] {
        let options = aerotail::urdf::LoadOptions {
            base,
            ..Default::default()
        };
        if let Ok(robot) = aerotail::urdf::load_str(xml, "fuzz.urdf", &options) {
            for b in robot.world.bodies.iter() {
                assert!(b.1.mass().is_finite());
            }
        }
    }
}

/// Reads little-endian f32s from the input, any bit pattern (NaN, infinities, subnormals).
struct Floats<'a>(&'a [u8]);

impl Floats<'_> {
    fn next(&mut self) -> f32 {
        if self.0.len() < 4 {
            return 0.0;
        }
        let (head, rest) = self.0.split_at(4);
        self.0 = rest;
        f32::from_le_bytes([head[0], head[1], head[2], head[3]])
    }

    fn vector(&mut self) -> rapier3d::math::Vector {
        rapier3d::math::Vector::new(self.next(), self.next(), self.next())
    }
}

/// The drag solve on a random body state, pose, inducers, step and gravity: an error or a
/// finite force for a finite state, never a panic.
pub fn drag(data: &[u8]) {
    use aerotail::aero::{DragCoefficients, Inducer};
    use aerotail::drag::DragInducerSet;
    use rapier3d::prelude::*;
    let mut f = Floats(data);
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let (v, w, rot) = (f.vector(), f.vector(), f.vector());
    let density = f.next().abs().min(1e6);
    let half = f
        .vector()
        .abs()
        .clamp(Vector::splat(1e-4), Vector::splat(10.0));
    let body = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
    let finite_density = density.is_finite();
    colliders.insert_with_parent(
        ColliderBuilder::cuboid(half.x, half.y, half.z).density(if finite_density {
            density
        } else {
            1.0
        }),
        body,
        &mut bodies,
    );
    bodies[body].recompute_mass_properties_from_colliders(&colliders);
    bodies[body].set_linvel(v, false);
    bodies[body].set_angvel(w, false);
    if rot.is_finite() {
        bodies[body].set_rotation(Rotation::from_scaled_axis(rot), false);
    }
    let mut drag = DragInducerSet::new();
    let faces = (f.next().abs() as usize % 4) + 1;
    for _ in 0..faces {
        let at = f.vector();
        let frame_rot = f.vector();
        let inducer = Inducer {
            area_m2: f.next() as f64,
            cd: DragCoefficients {
                front: f.next() as f64,
                back: f.next() as f64,
            },
            span_m: if f.next() > 0.0 {
                Some(f.next() as f64)
            } else {
                None
            },
            span_samples: (f.next().abs() as usize) % 12,
        };
        let frame = if frame_rot.is_finite() {
            Pose::new(at, frame_rot)
        } else {
            Pose::from_translation(at)
        };
        let _ = drag.add(body, frame, inducer);
    }
    let dt = f.next();
    let gravity = f.vector();
    let time = f.next() as f64;
    let finite_in = v.is_finite() && w.is_finite() && gravity.is_finite() && dt.is_finite();
    if let Ok(report) = drag.apply(&mut bodies, dt, gravity, time) {
        let force = bodies[body].user_force();
        let torque = bodies[body].user_torque();
        if finite_in && report.non_finite == 0 {
            assert!(
                force.is_finite() && torque.is_finite(),
                "{force:?} {torque:?}"
            );
        }
        drag.finish(&mut bodies);
    }
}
