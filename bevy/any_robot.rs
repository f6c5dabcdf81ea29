//! Any robot of [`aerotail::robots::balance`] in a Bevy scene: [`spawn_balancing_robot`] puts a
//! [`BalanceSim`]'s robot on its support in a Bevy world, as the rapier runner stands it, with a
//! [`Balancer`] driving its tails.
//!
//! What it spawns, from the runner's robot:
//!
//! | runner | Bevy |
//! | --- | --- |
//! | the document it loaded (its joints re-zeroed at [`BalanceOptions::joint_positions`], fused if [`HeldJoints::Fused`]) | [`spawn_urdf`] of that document, the root free, every `<collision>` a collider with the runner's friction |
//! | the root link at [`BalanceSim::start_root_link_pose`] (upright, then tilted) | the root link's entity there |
//! | a ground whose top is at [`BalanceSim::ground_height_m`], touched only by the support | a fixed cuboid with that top; collision groups: the ground is in group 1 and meets group 2 only, each support link's lowest collider is in group 2, every other collider of the robot in group 3 and meets anything but group 1 |
//! | [`HeldJoints::Pd`] `{ frequency_hz, damping_ratio }`: the multibody's motor to 0, `(2π f)²` and `2 ζ (2π f)` per unit of the joint's effective inertia `I = 1 / (M⁻¹)_qq` | each other revolute, continuous or prismatic joint's rapier motor to position 0, force-based, stiffness `I (2π f)²`, damping `I 2 ζ (2π f)`, with the runner's `I` at the start (see below) |
//! | the law [`BalanceSim::law`] | a [`Balancer`] on the root entity, each tail's reaction on the body its joint hangs from |
//!
//! The runner's world is `z` up with gravity `(0, 0, −9.81)` m/s²; [`BalancingSpawnOptions::frame`]
//! places it in the Bevy world (for a `y`-up scene, a turn carrying `+z` onto `+y`), and
//! [`BalancingRobot::gravity`] is the runner's gravity through it: set bevy_rapier's
//! `RapierConfiguration::gravity` to it. The time step is bevy_rapier's (`TimestepMode`); the
//! runner's default solver iterations (4) are rapier's. The runner's pushes are not replayed
//! (apply your own `ExternalImpulse`s).
//!
//! What differs from the runner: bevy_rapier's impulse joints instead of rapier's multibody, and
//! [`BalancingSpawnOptions::min_inertia_ratio`] (see [`UrdfSpawnOptions::min_inertia_ratio`]).
//! The held joints' springs are the runner's as absolute springs: an impulse joint's
//! acceleration-based motor scales by the two bodies' own inertias about the axis (its row
//! alone, `1 / (a·I₁⁻¹a + a·I₂⁻¹a)`), not by the articulated inertia the multibody's does, so
//! with the same `(2π f)²` a light head on a neck is held several times softer (measured: the
//! line test's tilt RMS against the runner 0.24° that way).

use std::collections::HashMap;

use bevy::prelude::*;
use bevy_rapier3d::prelude::{
    Collider, CollisionGroups, Friction, Group, ImpulseJoint, JointAxis, MotorModel, RigidBody,
};
use bevy_rapier3d::rapier::glamx::DPose3;
use bevy_rapier3d::rapier::math::Pose;

use super::urdf::transform_of;
use super::{spawn_urdf, Balancer, SpawnedUrdf, UrdfBase, UrdfSpawnOptions};
#[cfg(doc)]
use aerotail::robots::balance::BalanceOptions;
use aerotail::robots::balance::{BalanceSim, HeldJoints};
use aerotail::urdf::{collision_shapes, JointKind, LoadedRobot, UrdfDocument, UrdfError};

/// The ground's collision groups: in group 1, meeting group 2 (the support's feet) only.
pub const GROUND_GROUPS: CollisionGroups = CollisionGroups::new(Group::GROUP_1, Group::GROUP_2);
/// A support foot's collision groups: in group 2, meeting everything.
pub const FOOT_GROUPS: CollisionGroups = CollisionGroups::new(Group::GROUP_2, Group::ALL);
/// The robot's other colliders' groups: in group 3, meeting everything but the ground.
pub const OTHER_GROUPS: CollisionGroups =
    CollisionGroups::new(Group::GROUP_3, Group::ALL.difference(Group::GROUP_1));

/// Options of [`spawn_balancing_robot`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BalancingSpawnOptions {
    /// Where the runner's world (`z` up) is in the Bevy world. Default identity.
    pub frame: Transform,
    /// See [`UrdfSpawnOptions::min_inertia_ratio`]. Default 0.25.
    pub min_inertia_ratio: f32,
    /// See [`UrdfSpawnOptions::exact_contacts`]. Default `true` (the runner's contacts).
    pub exact_contacts: bool,
    /// Spawn the ground (default `true`). Without it, give your ground [`GROUND_GROUPS`] so that
    /// only the support touches it.
    pub ground: bool,
    /// Half the ground's side, m. Default 5 (the runner's).
    pub ground_half_extent_m: f32,
}

impl Default for BalancingSpawnOptions {
    fn default() -> Self {
        Self {
            frame: Transform::IDENTITY,
            min_inertia_ratio: UrdfSpawnOptions::default().min_inertia_ratio,
            exact_contacts: true,
            ground: true,
            ground_half_extent_m: 5.0,
        }
    }
}

/// What [`spawn_balancing_robot`] spawned.
#[derive(Clone, Debug, PartialEq)]
pub struct BalancingRobot {
    /// The robot, names → entities ([`spawn_urdf`]'s).
    pub urdf: SpawnedUrdf,
    /// The root link's rigid body; it carries the [`Balancer`].
    pub root: Entity,
    /// The tails' rigid bodies, in the law's order (the second `None` on a line).
    pub tails: [Option<Entity>; 2],
    /// The rigid bodies the tails are mounted on.
    pub mounts: [Option<Entity>; 2],
    /// The support's colliders that touch the ground, one per support link.
    pub feet: Vec<Entity>,
    /// The ground, if spawned.
    pub ground: Option<Entity>,
    /// The joints held by motors, by name.
    pub held: Vec<String>,
    /// The runner's gravity in the Bevy world (through [`BalancingSpawnOptions::frame`]), m/s².
    pub gravity: Vec3,
}

fn pose_f32(p: &DPose3) -> Pose {
    Pose::from_parts(p.translation.as_vec3(), p.rotation.as_quat().normalize())
}

fn tree_error(doc: &UrdfDocument, message: String) -> UrdfError {
    UrdfError::Tree {
        file: doc.file.clone(),
        message,
    }
}

/// Spawns `sim`'s robot on its support into a Bevy world, with its ground, its held joints and a
/// [`Balancer`] with `sim`'s law on the root (see the [module docs](crate::any_robot)). Run the
/// [`TailBalancerPlugin`](crate::TailBalancerPlugin) and the drag plugin (both in
/// [`AeroTailPlugins`](crate::AeroTailPlugins)).
// The error carries file, line and element by design (as in `aerotail::urdf`).
#[allow(clippy::result_large_err)]
pub fn spawn_balancing_robot(
    commands: &mut Commands,
    sim: &BalanceSim,
    options: &BalancingSpawnOptions,
) -> Result<BalancingRobot, UrdfError> {
    let robot = sim.robot();
    let doc = &robot.document;
    let start = sim.start_root_link_pose();
    let spawn = UrdfSpawnOptions {
        root: options.frame * transform_of(&start),
        base: UrdfBase::Free,
        min_inertia_ratio: options.min_inertia_ratio,
        exact_contacts: options.exact_contacts,
        colliders: true,
        friction: sim.options().friction as f32,
        inertia_check: sim.options().inertia_check,
    };
    let feet_at = lowest_colliders(doc, &start, &sim.support().links())?;
    let urdf = spawn_urdf(commands, doc, &spawn)?;
    let root = urdf
        .root
        .ok_or_else(|| tree_error(doc, "no root link spawned".into()))?;

    // The tails and the bodies they hang from.
    let tail_joints = &sim.model().tail_joints;
    let (mut tails, mut mounts) = ([None; 2], [None; 2]);
    for (i, name) in tail_joints.iter().enumerate().take(2) {
        let j = doc
            .joints
            .iter()
            .find(|j| &j.name == name)
            .ok_or_else(|| tree_error(doc, format!("no tail joint `{name}`")))?;
        tails[i] = urdf.joints.get(name).copied();
        mounts[i] = urdf.bodies.get(&j.parent).copied();
        if tails[i].is_none() || mounts[i].is_none() {
            return Err(tree_error(
                doc,
                format!("the tail `{name}` was not spawned"),
            ));
        }
    }

    // The support's feet and the ground.
    let mut feet = Vec::new();
    for (link, colliders) in &urdf.colliders {
        for (k, &c) in colliders.iter().enumerate() {
            let foot = feet_at.get(link.as_str()) == Some(&k);
            if foot {
                feet.push(c);
            }
            commands
                .entity(c)
                .insert(if foot { FOOT_GROUPS } else { OTHER_GROUPS });
        }
    }
    if feet.len() != feet_at.len() {
        return Err(tree_error(
            doc,
            "a support link's collider was not spawned".into(),
        ));
    }
    let ground = options.ground.then(|| {
        let h = options.ground_half_extent_m;
        let at = Vec3::new(
            start.translation.x as f32,
            start.translation.y as f32,
            sim.ground_height_m() as f32 - 0.05,
        );
        commands
            .spawn((
                Name::new("ground"),
                RigidBody::Fixed,
                Collider::cuboid(h, h, 0.05),
                Friction::coefficient(sim.options().friction as f32),
                GROUND_GROUPS,
                options.frame * Transform::from_translation(at),
            ))
            .id()
    });

    // The other joints, held at zero.
    let mut held = Vec::new();
    if let HeldJoints::Pd {
        frequency_hz,
        damping_ratio,
    } = sim.options().held
    {
        let w = std::f64::consts::TAU * frequency_hz;
        let (k, c) = (w * w, 2.0 * damping_ratio * w);
        for j in doc.joints.iter().filter(|j| !tail_joints.contains(&j.name)) {
            let axis = match j.kind {
                JointKind::Revolute | JointKind::Continuous => JointAxis::AngX,
                JointKind::Prismatic => JointAxis::LinX,
                _ => continue,
            };
            let Some(&e) = urdf.joints.get(&j.name) else {
                continue;
            };
            // The runner's spring, per unit of the multibody's effective inertia, as an absolute
            // one (an impulse joint's acceleration-based motor would scale by another inertia).
            let (model, scale) = match effective_inertia(robot, &j.name) {
                Some(i) => (MotorModel::ForceBased, i),
                None => (MotorModel::AccelerationBased, 1.0),
            };
            let (k, c) = ((k * scale) as f32, (c * scale) as f32);
            commands.queue(move |world: &mut World| {
                if let Some(mut joint) = world.get_mut::<ImpulseJoint>(e) {
                    joint
                        .data
                        .as_mut()
                        .set_motor_model(axis, model)
                        .set_motor_position(axis, 0.0, k, c);
                }
            });
            held.push(j.name.clone());
        }
    }

    // The law's root frame is the runner's root body's; ours is the root link's.
    let root_frame = robot
        .links
        .get(&robot.root_link)
        .map_or(Quat::IDENTITY, |l| {
            l.pose_in_body.rotation.as_quat().inverse()
        });
    let mut balancer = Balancer::new(root, tails, *sim.law()).with_mounts(mounts);
    balancer.root_frame = root_frame;
    commands.entity(root).insert(balancer);
    let g = robot.world.gravity;
    Ok(BalancingRobot {
        urdf,
        root,
        tails,
        mounts,
        feet,
        ground,
        held,
        gravity: options.frame.rotation * Vec3::new(g.x, g.y, g.z),
    })
}

/// The effective inertia of joint `name`'s degree of freedom in the runner's multibody at its
/// start, `1 / (M⁻¹)_qq` (kg·m² or kg), which the runner's acceleration-based motor scales its
/// spring by; `None` without a multibody joint or a positive finite value.
fn effective_inertia(robot: &LoadedRobot, name: &str) -> Option<f64> {
    let handle = robot.joints.get(name)?.handle?;
    let (mb, id) = robot.world.multibody_joints.get(handle)?;
    let dof = mb.link(id)?.assembly_id();
    let mut mb = mb.clone();
    let inv = mb.dof_inverse_inertia(&robot.world.bodies);
    let i = 1.0 / f64::from(*inv.get(dof)?);
    (i.is_finite() && i > 0.0).then_some(i)
}

/// For each support link, the index (in [`spawn_urdf`]'s order of its colliders: each
/// `<collision>`'s shapes in turn) of the shape lowest in the runner's world with the root link
/// at `start` and every joint at zero: the one that touches the ground, as the runner picks it.
#[allow(clippy::result_large_err)]
fn lowest_colliders<'a>(
    doc: &UrdfDocument,
    start: &DPose3,
    support: &[&'a str],
) -> Result<HashMap<&'a str, usize>, UrdfError> {
    let dir = std::path::Path::new(&doc.file)
        .parent()
        .unwrap_or(std::path::Path::new("."));
    let tree = doc.tree();
    let mut out = HashMap::new();
    for &name in support {
        let link = doc
            .link(name)
            .ok_or_else(|| tree_error(doc, format!("no support link `{name}`")))?;
        let at = *start * tree.pose_in_root(name);
        let mut lowest: Option<(usize, f32)> = None;
        let mut k = 0;
        for c in &link.collisions {
            let mut scratch = Vec::new();
            for (shape, local) in collision_shapes(c, name, dir, &mut scratch)? {
                let pose = pose_f32(&(at * c.origin.pose())) * local;
                let z = shape.compute_aabb(&pose).mins.z;
                if lowest.is_none_or(|(_, low)| z < low) {
                    lowest = Some((k, z));
                }
                k += 1;
            }
        }
        let (k, _) = lowest.ok_or_else(|| {
            tree_error(
                doc,
                format!("the support link `{name}` has no collider to stand on"),
            )
        })?;
        out.insert(name, k);
    }
    Ok(out)
}
