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
use bevy_rapier3d::rapier::glamx::DPose3;
use bevy_rapier3d::rapier::math::Pose;

use super::DragInducer;
use aerotail::rapier::BodyMassProperties;
use aerotail::urdf::collision_shapes;
use aerotail::urdf::{JointKind, KinematicTree, UrdfDocument, UrdfError};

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
    /// What an `<inertial>` no rigid body can have does (as the rapier loader's
    /// [`LoadOptions::inertia_check`](aerotail::urdf::LoadOptions::inertia_check)). Default
    /// strict: an error naming the link.
    pub inertia_check: aerotail::urdf::InertiaCheck,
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
            inertia_check: aerotail::urdf::InertiaCheck::Strict,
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
    /// For each link name, the entity of the rigid body the link is on: its own entity, or that
    /// of the link it is welded to by fixed joints.
    pub bodies: HashMap<String, Entity>,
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

pub(crate) fn transform_of(pose: &DPose3) -> Transform {
    Transform::from_translation(pose.translation.as_vec3())
        .with_rotation(pose.rotation.as_quat().normalize())
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// Spawns `doc` (a checked [`UrdfDocument`]) as bevy_rapier entities; see the [module docs](crate).
///
/// In stages over one kinematic tree, computed once: the checks, the welds (which rigid body
/// each link belongs to), the bodies' summed mass properties, then the entities: bodies and
/// welded links, joints, colliders, the base, the inducers.
// The error carries file, line and element by design (as in `aerotail::urdf`); not a hot path.
#[allow(clippy::result_large_err)]
pub fn spawn_urdf(
    commands: &mut Commands,
    doc: &UrdfDocument,
    options: &UrdfSpawnOptions,
) -> Result<SpawnedUrdf, UrdfError> {
    let root = check_spawnable(doc, options)?;
    if options.exact_contacts {
        commands.queue(|world: &mut World| {
            let mut contexts = world.query::<&mut RapierContextSimulation>();
            for mut context in contexts.iter_mut(world) {
                aerotail::rapier::exact_contacts(&mut context.integration_parameters);
            }
        });
    }
    let welds = Welds::of(doc);
    let masses = welds.masses(doc, options.inertia_check)?;
    let mut out = SpawnedUrdf::default();
    spawn_links(commands, doc, &welds, &masses, options, &mut out);
    spawn_joints(commands, doc, &welds, &mut out)?;
    if options.colliders {
        spawn_colliders(commands, doc, options, &mut out)?;
    }
    let root_entity = out.links[&root];
    out.root = Some(root_entity);
    out.anchor = hold_base(commands, root_entity, options);
    spawn_inducers(commands, doc, &mut out)?;
    Ok(out)
}

/// The error for a file the spawner cannot build.
fn tree_error(doc: &UrdfDocument, message: String) -> UrdfError {
    UrdfError::Tree {
        file: doc.file.clone(),
        message,
    }
}

/// The root link's name, once the file is one the spawner can build: a movable root unless it
/// is fixed, and no planar joint.
#[allow(clippy::result_large_err)]
fn check_spawnable(doc: &UrdfDocument, options: &UrdfSpawnOptions) -> Result<String, UrdfError> {
    let root = doc
        .root_link()
        .ok_or_else(|| tree_error(doc, "no root link".into()))?;
    if options.base != UrdfBase::Fixed {
        doc.check_movable_root()?;
    }
    if let Some(j) = doc.joints.iter().find(|j| j.kind == JointKind::Planar) {
        return Err(tree_error(
            doc,
            format!(
                "joint `{}`: planar joints are not supported in Bevy",
                j.name
            ),
        ));
    }
    Ok(root.name.clone())
}

/// Which rigid body each link belongs to (the nearest ancestor-or-self not welded to its parent
/// by a fixed joint), over the document's kinematic tree.
struct Welds<'a> {
    tree: KinematicTree<'a>,
    welded_to: HashMap<&'a str, &'a str>,
}

impl<'a> Welds<'a> {
    fn of(doc: &'a UrdfDocument) -> Self {
        let tree = doc.tree();
        // Each walk up the welds stops at a link already placed: linear in the links in all.
        let mut welded_to: HashMap<&'a str, &'a str> = HashMap::with_capacity(doc.links.len());
        for link in &doc.links {
            let mut path = vec![];
            let mut cur = link.name.as_str();
            let body = loop {
                if let Some(&b) = welded_to.get(cur) {
                    break b;
                }
                match tree.parent_joint(cur) {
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
        Self { tree, welded_to }
    }

    /// The link whose rigid body `name` is on.
    fn body_of<'n>(&self, name: &'n str) -> &'n str
    where
        'a: 'n,
    {
        self.welded_to.get(name).copied().unwrap_or(name)
    }

    /// Whether `name` has a rigid body of its own.
    fn is_body(&self, name: &str) -> bool {
        self.body_of(name) == name
    }

    /// The pose of link `name` in its rigid body's frame.
    fn in_body(&self, name: &str) -> DPose3 {
        self.tree.pose_in_root(self.body_of(name)).inverse() * self.tree.pose_in_root(name)
    }

    /// Each rigid body's mass properties, by its link: its links' `<inertial>`s summed and
    /// diagonalised in f64 (rapier's own `with_inertia_matrix` permutes gram-scale principal
    /// axes: see `aerotail::rapier::inertia`). The spawner makes no massive colliders, so rapier
    /// adds nothing to these and keeps them as given.
    #[allow(clippy::result_large_err)]
    fn masses(
        &self,
        doc: &UrdfDocument,
        check: aerotail::urdf::InertiaCheck,
    ) -> Result<HashMap<String, BodyMassProperties>, UrdfError> {
        let mut masses: HashMap<String, BodyMassProperties> = HashMap::new();
        for link in &doc.links {
            if let Some(i) = &link.inertial {
                // As the rapier loader: no impossible tensors unless told (`Warn`: as given).
                if check == aerotail::urdf::InertiaCheck::Strict {
                    i.check_plausible(&link.at.file, &link.name)?;
                }
                let placed = i.mass_properties().transformed(&self.in_body(&link.name));
                let sum = masses
                    .entry(self.body_of(&link.name).to_owned())
                    .or_default();
                *sum = sum.add(&placed);
            }
        }
        Ok(masses)
    }
}

/// A rigid body for each link with one of its own, posed with every joint at zero; a child
/// entity of its body for each welded link.
fn spawn_links(
    commands: &mut Commands,
    doc: &UrdfDocument,
    welds: &Welds,
    masses: &HashMap<String, BodyMassProperties>,
    options: &UrdfSpawnOptions,
    out: &mut SpawnedUrdf,
) {
    for link in doc.links.iter().filter(|l| welds.is_body(&l.name)) {
        let pose = options.root * transform_of(&welds.tree.pose_in_root(&link.name));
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
        out.bodies.insert(link.name.clone(), e.id());
    }
    for link in doc.links.iter().filter(|l| !welds.is_body(&l.name)) {
        let body = out.links[welds.body_of(&link.name)];
        let e = commands
            .spawn((
                Name::new(link.name.clone()),
                transform_of(&welds.in_body(&link.name)),
                ChildOf(body),
            ))
            .id();
        out.links.insert(link.name.clone(), e);
        out.bodies.insert(link.name.clone(), body);
    }
}

/// An `ImpulseJoint` on the child link's entity for each moving joint (frame 1 the joint's
/// origin in the parent's rigid body); fixed joints are named by their child link.
#[allow(clippy::result_large_err)]
fn spawn_joints(
    commands: &mut Commands,
    doc: &UrdfDocument,
    welds: &Welds,
    out: &mut SpawnedUrdf,
) -> Result<(), UrdfError> {
    for j in &doc.joints {
        let axis = vec3(j.axis);
        let mut joint: GenericJoint = match j.kind {
            JointKind::Fixed | JointKind::Floating => continue,
            JointKind::Revolute | JointKind::Continuous => {
                RevoluteJointBuilder::new(axis).build().into()
            }
            JointKind::Prismatic => PrismaticJointBuilder::new(axis).build().into(),
            JointKind::Spherical => SphericalJointBuilder::new().build().into(),
            JointKind::Planar => unreachable!("refused by check_spawnable"),
        };
        let (Some(&parent), Some(&child)) = (
            out.links.get(welds.body_of(&j.parent)),
            out.links.get(&j.child),
        ) else {
            return Err(tree_error(
                doc,
                format!("joint `{}` names an unknown link", j.name),
            ));
        };
        // The joint origin in the parent link's rigid body.
        let origin = transform_of(&(welds.in_body(&j.parent) * j.origin.pose()));
        let frame1 = Pose::from_parts(origin.translation, origin.rotation) * joint.local_frame1();
        joint.set_local_frame1(frame1);
        joint.set_contacts_enabled(false);
        commands
            .entity(child)
            .insert(ImpulseJoint::new(parent, joint));
        out.joints.insert(j.name.clone(), child);
    }
    for j in doc.joints.iter().filter(|j| j.kind == JointKind::Fixed) {
        if let Some(&child) = out.links.get(&j.child) {
            out.joints.insert(j.name.clone(), child);
        }
    }
    Ok(())
}

/// A massless collider entity, child of its link, for each shape of each `<collision>`.
#[allow(clippy::result_large_err)]
fn spawn_colliders(
    commands: &mut Commands,
    doc: &UrdfDocument,
    options: &UrdfSpawnOptions,
    out: &mut SpawnedUrdf,
) -> Result<(), UrdfError> {
    let dir = std::path::Path::new(&doc.file)
        .parent()
        .unwrap_or(std::path::Path::new("."));
    for link in &doc.links {
        let entity = out.links[&link.name];
        for c in &link.collisions {
            let shapes = collision_shapes(c, &link.name, dir, &mut out.warnings)?;
            let origin = transform_of(&c.origin.pose());
            let name = format!("{}/{}", link.name, c.name.as_deref().unwrap_or("collision"));
            for (shape, local) in shapes {
                let local =
                    Transform::from_translation(local.translation).with_rotation(local.rotation);
                let e = commands
                    .spawn((
                        Name::new(name.clone()),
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
    Ok(())
}

/// Holds the root as [`UrdfSpawnOptions::base`] says; returns the pin's fixed anchor.
fn hold_base(commands: &mut Commands, root: Entity, options: &UrdfSpawnOptions) -> Option<Entity> {
    match options.base {
        UrdfBase::Free => None,
        UrdfBase::Fixed => {
            commands.entity(root).insert(RigidBody::Fixed);
            None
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
                .entity(root)
                .insert(ImpulseJoint::new(anchor, joint));
            Some(anchor)
        }
    }
}

/// A [`DragInducer`] entity, child of its link, for each `<aerotail:inducer>`.
#[allow(clippy::result_large_err)]
fn spawn_inducers(
    commands: &mut Commands,
    doc: &UrdfDocument,
    out: &mut SpawnedUrdf,
) -> Result<(), UrdfError> {
    for inducer in &doc.inducers {
        let Some(&link) = out.links.get(&inducer.link) else {
            return Err(tree_error(
                doc,
                format!(
                    "inducer `{}` names an unknown link `{}`",
                    inducer.name, inducer.link
                ),
            ));
        };
        let e = commands
            .spawn((
                Name::new(inducer.name.clone()),
                DragInducer::from_inducer(inducer.inducer),
                transform_of(&inducer.origin.pose()),
                ChildOf(link),
            ))
            .id();
        out.inducers.insert(inducer.name.clone(), e);
    }
    Ok(())
}
