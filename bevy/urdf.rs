//! Spawning a URDF robot with its drag inducers into a Bevy world, names → entities.
//!
//! The file is read by [`urdf::UrdfDocument`](aerotail::urdf::UrdfDocument) (the same checks and
//! the same inducer extension as the rapier loader); this module turns it into bevy_rapier
//! entities instead of a `PhysicsWorld`:
//!
//! | URDF | entity |
//! | --- | --- |
//! | `<link>` moved by a joint (or the root) | a `RigidBody::Dynamic` with `Name`, posed with every joint at zero |
//! | `<link>` on a `fixed` joint | a child entity (`Name`, `Transform`) of the rigid body it is welded to: links joined by fixed joints are one rigid body, whose `AdditionalMassProperties` sum their `<inertial>`s |
//! | `<joint>` revolute / continuous / prismatic / spherical | an `ImpulseJoint` on the child link's entity, frame 1 = the joint origin |
//! | `<joint>` floating | no joint (the child is free) |
//! | `<aerotail:inducer>` | a child entity of its link with `Name`, the inducer's origin as `Transform`, and a [`DragInducer`] |
//! | `<collision>` | a child entity of its link with `Name` (`link/collision name`), a massless `Collider` at its origin and `Friction` ([`UrdfSpawnOptions::colliders`]) |
//! | the root link | [`UrdfBase`]: pinned about world `y` at its origin (default), fixed, or free |
//!
//! What it changes: [`UrdfSpawnOptions::min_inertia_ratio`] raises a body's smallest principal
//! inertia to a share of its largest (a rod's inertia about its own axis), see there; and
//! [`UrdfSpawnOptions::exact_contacts`] makes the contacts exact, see there.
//!
//! What it ignores: `<limit>` (joint limits; a revolute's zero angle is not aligned with the
//! URDF's), `<dynamics>`, `<mimic>` and visuals (add your own meshes to the link entities);
//! `planar` joints are refused. Links that no joint joins can touch each other (the rapier
//! loader turns all of a robot's self-contacts off). Impulse joints are used, not rapier's
//! multibody joints (the rapier loader's choice), so that a [`TailBalancer`](super::TailBalancer)
//! and users' forces act on ordinary bodies.

use std::collections::HashMap;

use bevy::prelude::*;
use bevy_rapier3d::plugin::context::RapierContextSimulation;
use bevy_rapier3d::prelude::{
    AdditionalMassProperties, AllowFastRotation, Collider, ColliderMassProperties, Friction,
    GenericJoint, ImpulseJoint, MassProperties, PrismaticJointBuilder, RevoluteJointBuilder,
    RigidBody, Sleeping, SphericalJointBuilder,
};
use bevy_rapier3d::rapier::math::Pose;
use nalgebra::Isometry3;

use super::DragInducer;
use aerotail::rapier::BodyMassProperties;
use aerotail::urdf::collision_shapes;
use aerotail::urdf::{JointKind, UrdfDocument, UrdfError};

/// How the root link is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UrdfBase {
    /// A revolute joint about world `y` at the root frame's origin, to a fixed anchor (default:
    /// the monopod's pinned foot).
    #[default]
    Pinned,
    /// The root is a fixed body.
    Fixed,
    /// The root is free.
    Free,
}

/// Options of [`spawn_urdf`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UrdfSpawnOptions {
    /// Where the root link's frame is. Default identity.
    pub root: Transform,
    /// How the root is held. Default [`UrdfBase::Pinned`].
    pub base: UrdfBase,
    /// Floor on each rigid body's smallest principal inertia, as a share of its largest.
    /// Default 0.25. rapier's impulse-joint solver diverges when a thin rod (the reference tail's
    /// axial inertia is 1/740 of its transverse one) spins at hundreds of rad/s on a moving
    /// body; raising the rod's inertia about its own axis does not change planar motion.
    /// 0 keeps the file's inertia exactly.
    pub min_inertia_ratio: f32,
    /// Make every rapier context's contacts exact (default `true`): recycling off, so the lever
    /// arms are the contact's each step, and stiff contacts with four Gauss–Seidel sweeps, so
    /// that a small foot rolls instead of pivoting ([`aerotail::rapier::ContactSettings::EXACT`],
    /// see [`aerotail::rapier::contacts`]). A world setting: every body of the context gets it.
    /// `false` leaves the contexts as they are.
    pub exact_contacts: bool,
    /// Spawn each `<collision>` as a collider (default `true`): a child entity of its link
    /// with the shape at its origin, massless (the `<inertial>`s carry the mass) and with
    /// [`friction`](Self::friction); primitives as they are, meshes as the rapier loader's convex
    /// hulls. The joints of the file do not make contacts between the two links they join.
    pub colliders: bool,
    /// Friction coefficient of the colliders. Default 1.0 (the rapier loader's).
    pub friction: f32,
}

impl Default for UrdfSpawnOptions {
    fn default() -> Self {
        Self {
            root: Transform::IDENTITY,
            base: UrdfBase::Pinned,
            min_inertia_ratio: 0.25,
            exact_contacts: true,
            colliders: true,
            friction: 1.0,
        }
    }
}

/// The spawned robot: every link, joint and inducer by its URDF name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpawnedUrdf {
    /// The fixed anchor of a pinned root.
    pub anchor: Option<Entity>,
    /// The root link's entity.
    pub root: Option<Entity>,
    /// Link entities by link name.
    pub links: HashMap<String, Entity>,
    /// For each joint name, the child link's entity (which carries the `ImpulseJoint`, unless
    /// the joint is fixed).
    pub joints: HashMap<String, Entity>,
    /// Inducer entities by inducer name.
    pub inducers: HashMap<String, Entity>,
    /// Collider entities by link name, in the order of the link's `<collision>`s.
    pub colliders: HashMap<String, Vec<Entity>>,
    /// What was left out, each naming the file, line and link (a `<collision>` without a
    /// geometry, a zero-size box, a mesh with nothing to hull).
    pub warnings: Vec<String>,
}

fn transform_of(iso: &Isometry3<f64>) -> Transform {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Transform::from_xyz(t.x as f32, t.y as f32, t.z as f32)
        .with_rotation(Quat::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize())
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// Spawns `doc` (a checked [`UrdfDocument`]) as bevy_rapier entities; see the [module docs](crate).
// The error carries file, line and element by design (as in `aerotail::urdf`); not a hot path.
#[allow(clippy::result_large_err)]
pub fn spawn_urdf(
    commands: &mut Commands,
    doc: &UrdfDocument,
    options: &UrdfSpawnOptions,
) -> Result<SpawnedUrdf, UrdfError> {
    let tree = |message: String| UrdfError::Tree {
        file: doc.file.clone(),
        message,
    };
    let root = doc.root_link().ok_or_else(|| tree("no root link".into()))?;
    if options.base != UrdfBase::Fixed {
        doc.check_movable_root()?;
    }
    if let Some(j) = doc.joints.iter().find(|j| j.kind == JointKind::Planar) {
        return Err(tree(format!(
            "joint `{}`: planar joints are not supported in Bevy",
            j.name
        )));
    }
    if options.exact_contacts {
        commands.queue(|world: &mut World| {
            let mut contexts = world.query::<&mut RapierContextSimulation>();
            for mut context in contexts.iter_mut(world) {
                aerotail::rapier::exact_contacts(&mut context.integration_parameters);
            }
        });
    }
    let mut out = SpawnedUrdf::default();
    // Each link's rigid body: the nearest ancestor-or-self not welded to its parent. One tree,
    // computed once: the lookups below are constant time.
    let kinematic = doc.tree();
    // Each walk up the welds stops at a link already placed: linear in the links in all.
    let mut welded_to: HashMap<&str, &str> = HashMap::with_capacity(doc.links.len());
    for link in &doc.links {
        let mut path = vec![];
        let mut cur = link.name.as_str();
        let body = loop {
            if let Some(&b) = welded_to.get(cur) {
                break b;
            }
            match kinematic.parent_joint(cur) {
                Some(j) if j.kind == JointKind::Fixed && path.len() <= doc.links.len() => {
                    path.push(cur);
                    cur = &j.parent;
                }
                _ => break cur,
            }
        };
        welded_to.insert(cur, body);
        for l in path {
            welded_to.insert(l, body);
        }
    }
    let body_of =
        |name: &str| -> String { welded_to.get(name).copied().unwrap_or(name).to_owned() };
    let in_body = |name: &str| -> Isometry3<f64> {
        kinematic.pose_in_root(&body_of(name)).inverse() * kinematic.pose_in_root(name)
    };
    // Summed in f64 and diagonalised in f64 (rapier's own `with_inertia_matrix` permutes
    // gram-scale principal axes: see `aerotail::rapier::inertia`). The spawner makes no colliders,
    // so rapier adds nothing to these and keeps them as given.
    let mut masses: HashMap<String, BodyMassProperties> = HashMap::new();
    for link in &doc.links {
        let body = body_of(&link.name);
        if let Some(i) = &link.inertial {
            // As the rapier loader's default (`InertiaCheck::Strict`): no impossible tensors.
            i.check_plausible(&link.at.file, &link.name)?;
            let placed = i.mass_properties().transformed(&in_body(&link.name));
            let sum = masses.entry(body).or_default();
            *sum = sum.add(&placed);
        }
    }
    for link in doc.links.iter().filter(|l| body_of(&l.name) == l.name) {
        let pose = options.root * transform_of(&kinematic.pose_in_root(&link.name));
        let mut e = commands.spawn((
            Name::new(link.name.clone()),
            RigidBody::Dynamic,
            pose,
            Sleeping::disabled(),
            // A spinning tail turns more than rapier's default cap of π/4 rad per step.
            AllowFastRotation,
        ));
        if let Some(props) = masses.get(&link.name) {
            let mut props = MassProperties::from_rapier(props.to_rapier());
            let floor = options.min_inertia_ratio * props.principal_inertia.max_element();
            props.principal_inertia = props.principal_inertia.max(Vec3::splat(floor));
            e.insert(AdditionalMassProperties::MassProperties(props));
        }
        out.links.insert(link.name.clone(), e.id());
    }
    for link in doc.links.iter().filter(|l| body_of(&l.name) != l.name) {
        let body = out.links[&body_of(&link.name)];
        let e = commands
            .spawn((
                Name::new(link.name.clone()),
                transform_of(&in_body(&link.name)),
                ChildOf(body),
            ))
            .id();
        out.links.insert(link.name.clone(), e);
    }
    for j in &doc.joints {
        if j.kind == JointKind::Fixed {
            continue;
        }
        let (Some(&parent), Some(&child)) =
            (out.links.get(&body_of(&j.parent)), out.links.get(&j.child))
        else {
            return Err(tree(format!("joint `{}` names an unknown link", j.name)));
        };
        let axis = vec3(j.axis);
        let mut joint: GenericJoint = match j.kind {
            JointKind::Fixed => continue,
            JointKind::Revolute | JointKind::Continuous => {
                RevoluteJointBuilder::new(axis).build().into()
            }
            JointKind::Prismatic => PrismaticJointBuilder::new(axis).build().into(),
            JointKind::Spherical => SphericalJointBuilder::new().build().into(),
            JointKind::Floating => continue,
            JointKind::Planar => unreachable!("refused above"),
        };
        // The joint origin in the parent link's rigid body.
        let origin = transform_of(&(in_body(&j.parent) * j.origin.isometry()));
        let frame1 = Pose::from_parts(origin.translation, origin.rotation) * joint.local_frame1();
        joint.set_local_frame1(frame1);
        joint.set_contacts_enabled(false);
        commands
            .entity(child)
            .insert(ImpulseJoint::new(parent, joint));
        out.joints.insert(j.name.clone(), child);
    }
    if options.colliders {
        let dir = std::path::Path::new(&doc.file)
            .parent()
            .unwrap_or(std::path::Path::new("."));
        for link in &doc.links {
            let entity = out.links[&link.name];
            for c in &link.collisions {
                let shapes = collision_shapes(c, &link.name, dir, &mut out.warnings)?;
                for (shape, local) in shapes {
                    let origin = transform_of(&c.origin.isometry());
                    let local = Transform::from_translation(local.translation)
                        .with_rotation(local.rotation);
                    let e = commands
                        .spawn((
                            Name::new(format!(
                                "{}/{}",
                                link.name,
                                c.name.as_deref().unwrap_or("collision")
                            )),
                            Collider::from(shape),
                            ColliderMassProperties::Density(0.0),
                            Friction::coefficient(options.friction),
                            origin * local,
                            ChildOf(entity),
                        ))
                        .id();
                    out.colliders.entry(link.name.clone()).or_default().push(e);
                }
            }
        }
    }
    for j in doc.joints.iter().filter(|j| j.kind == JointKind::Fixed) {
        if let Some(&child) = out.links.get(&j.child) {
            out.joints.insert(j.name.clone(), child);
        }
    }
    let root_entity = out.links[&root.name];
    out.root = Some(root_entity);
    match options.base {
        UrdfBase::Free => {}
        UrdfBase::Fixed => {
            commands.entity(root_entity).insert(RigidBody::Fixed);
        }
        UrdfBase::Pinned => {
            let anchor = commands
                .spawn((
                    Name::new("world_pin"),
                    RigidBody::Fixed,
                    Transform::from_translation(options.root.translation),
                ))
                .id();
            // The pin's axis is world y: in the root's frame, the root's inverse rotation of it.
            let axis_root = options.root.rotation.inverse() * Vec3::Y;
            let mut joint: GenericJoint = RevoluteJointBuilder::new(axis_root).build().into();
            let frame1 = Pose::from_rotation(options.root.rotation) * joint.local_frame1();
            joint.set_local_frame1(frame1);
            commands
                .entity(root_entity)
                .insert(ImpulseJoint::new(anchor, joint));
            out.anchor = Some(anchor);
        }
    }
    for inducer in &doc.inducers {
        let Some(&link) = out.links.get(&inducer.link) else {
            return Err(tree(format!(
                "inducer `{}` names an unknown link `{}`",
                inducer.name, inducer.link
            )));
        };
        let e = commands
            .spawn((
                Name::new(inducer.name.clone()),
                DragInducer::from_inducer(inducer.inducer),
                transform_of(&inducer.origin.isometry()),
                ChildOf(link),
            ))
            .id();
        out.inducers.insert(inducer.name.clone(), e);
    }
    Ok(out)
}
