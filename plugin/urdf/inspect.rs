//! What rapier holds after loading a URDF, read back from rapier's bodies (not copied from the
//! file): `aerotail inspect URDF [--json]`.
//!
//! Everything is at the zero configuration with the root link at the origin and an identity
//! pose (load with [`BaseMode::Fixed`](super::BaseMode::Fixed) or a zero pitch). Masses and
//! inertias are rapier's f32 mass properties in f64 ([`BodyMassProperties::of_body`]).

use serde::Serialize;

use super::joints::{vector, JointKind};
use super::loader::LoadedRobot;
use crate::rapier::inertia::{isometry_of, BodyMassProperties};

/// The JSON of `aerotail inspect --json` (documented in `urdf/README.md`).
#[derive(Clone, Debug, Serialize)]
pub struct Inspection {
    /// `<robot name>`.
    pub robot: String,
    /// Sum of the bodies' masses, kg.
    pub total_mass_kg: f64,
    /// The rigid bodies.
    pub bodies: Vec<InspectedBody>,
    /// The joints, fused ones included.
    pub joints: Vec<InspectedJoint>,
    /// The drag inducers.
    pub inducers: Vec<InspectedInducer>,
    /// What the loader left out or took as given.
    pub warnings: Vec<String>,
}

/// A rigid body as rapier holds it.
#[derive(Clone, Debug, Serialize)]
pub struct InspectedBody {
    /// The group's root link.
    pub name: String,
    /// Its links.
    pub links: Vec<String>,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass, world, m.
    pub com_world_m: [f64; 3],
    /// Inertia about the centre of mass, world axes, kg·m².
    pub inertia_world_kg_m2: [[f64; 3]; 3],
}

/// A joint.
#[derive(Clone, Debug, Serialize)]
pub struct InspectedJoint {
    /// Its name.
    pub name: String,
    /// URDF type (`revolute`, `continuous`, `fixed`, ...).
    #[serde(rename = "type")]
    pub kind: String,
    /// Parent link.
    pub parent: String,
    /// Child link.
    pub child: String,
    /// Axis in world axes (unit; zero for a fixed or floating joint).
    pub axis_world: [f64; 3],
    /// Whether its links were fused into one body.
    pub fused: bool,
}

/// An inducer.
#[derive(Clone, Debug, Serialize)]
pub struct InspectedInducer {
    /// Its name.
    pub name: String,
    /// Its link.
    pub link: String,
    /// The body that carries it (its group's root link).
    pub body: String,
    /// Face origin, world, m.
    pub origin_world_m: [f64; 3],
    /// Face normal, world.
    pub normal_world: [f64; 3],
    /// Area, m².
    pub area_m2: f64,
    /// `C_D` of the `+z` side.
    pub cd_front: f64,
    /// `C_D` of the `−z` side.
    pub cd_back: f64,
}

fn arr(v: nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl LoadedRobot {
    /// Reads back what rapier holds (see the module docs).
    pub fn inspect(&self) -> Inspection {
        let mut total = 0.0;
        let mut bodies = vec![];
        let mut body_name = std::collections::HashMap::new();
        for b in &self.bodies {
            body_name.insert(b.body, b.name.clone());
            let rb = &self.world.bodies[b.body];
            let mp = BodyMassProperties::of_body(rb);
            let (c, i) = mp.world_na(&isometry_of(rb.position()));
            total += mp.mass_kg;
            bodies.push(InspectedBody {
                name: b.name.clone(),
                links: b.links.clone(),
                mass_kg: mp.mass_kg,
                com_world_m: arr(c),
                inertia_world_kg_m2: [0, 1, 2].map(|r| [0, 1, 2].map(|k| i[(r, k)])),
            });
        }
        let joints = self
            .document
            .joints
            .iter()
            .map(|j| {
                let axis = match (j.kind, self.link_isometry_world(&j.child)) {
                    (JointKind::Fixed | JointKind::Floating, _) | (_, None) => [0.0; 3],
                    (_, Some(pose)) => arr(pose.rotation * vector(j.axis)),
                };
                InspectedJoint {
                    name: j.name.clone(),
                    kind: format!("{:?}", j.kind).to_lowercase(),
                    parent: j.parent.clone(),
                    child: j.child.clone(),
                    axis_world: axis,
                    fused: self.joints.get(&j.name).is_some_and(|l| l.handle.is_none()),
                }
            })
            .collect();
        let inducers = self
            .inducers
            .iter()
            .map(|d| {
                let pose = isometry_of(&self.inducer_pose_world(d));
                InspectedInducer {
                    name: d.name.clone(),
                    link: d.link.clone(),
                    body: body_name.get(&d.body).cloned().unwrap_or_default(),
                    origin_world_m: arr(pose.translation.vector),
                    normal_world: arr(pose.rotation * nalgebra::Vector3::z()),
                    area_m2: d.inducer.area_m2,
                    cd_front: d.inducer.cd.front,
                    cd_back: d.inducer.cd.back,
                }
            })
            .collect();
        Inspection {
            robot: self.document.robot_name.clone(),
            total_mass_kg: total,
            bodies,
            joints,
            inducers,
            warnings: self.warnings.clone(),
        }
    }
}

impl std::fmt::Display for Inspection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "robot `{}`: {} bodies, {:.6e} kg",
            self.robot,
            self.bodies.len(),
            self.total_mass_kg
        )?;
        writeln!(
            f,
            "{:<24} {:>12} {:>30} {:>36}  links",
            "body", "mass kg", "com world m", "principal moments kg m^2"
        )?;
        for b in &self.bodies {
            let i = nalgebra::Matrix3::from_fn(|r, c| b.inertia_world_kg_m2[r][c]);
            let mut e: Vec<f64> = nalgebra::SymmetricEigen::new(i)
                .eigenvalues
                .iter()
                .copied()
                .collect();
            e.sort_by(f64::total_cmp);
            let c = b.com_world_m;
            writeln!(
                f,
                "{:<24} {:>12.5e} {:>9.4} {:>9.4} {:>9.4}   {:>11.4e} {:>11.4e} {:>11.4e}  {}",
                b.name,
                b.mass_kg,
                c[0],
                c[1],
                c[2],
                e[0],
                e[1],
                e[2],
                b.links.join(", ")
            )?;
        }
        writeln!(
            f,
            "{:<24} {:<11} {:<20} {:<20} axis world",
            "joint", "type", "parent", "child"
        )?;
        for j in &self.joints {
            let a = j.axis_world;
            writeln!(
                f,
                "{:<24} {:<11} {:<20} {:<20} {:>6.3} {:>6.3} {:>6.3}{}",
                j.name,
                j.kind,
                j.parent,
                j.child,
                a[0],
                a[1],
                a[2],
                if j.fused { "  (fused)" } else { "" }
            )?;
        }
        for d in &self.inducers {
            let (o, n) = (d.origin_world_m, d.normal_world);
            writeln!(
                f,
                "inducer {:<16} on {:<12} at {:>7.4} {:>7.4} {:>7.4}  normal {:>6.3} {:>6.3} {:>6.3}  A {:.3e} m^2  C_D {}/{}",
                d.name, d.link, o[0], o[1], o[2], n[0], n[1], n[2], d.area_m2, d.cd_front, d.cd_back
            )?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}
