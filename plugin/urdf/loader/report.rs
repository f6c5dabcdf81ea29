//! What the load reports: each link's body and pose, the bodies with their links, and the
//! world ready to step.

use std::collections::BTreeMap;

use rapier3d::math::{Real, Vector};
use rapier3d::prelude::{ColliderSet, MultibodyJointSet, PhysicsWorld, RigidBodySet};

use super::bodies::Bodies;
use super::options::{LoadOptions, GRAVITY_M_S2};
use super::plan::Plan;
use super::robot::{LoadedBody, LoadedLink};
use crate::urdf::document::UrdfDocument;

/// Every link by name: its body, its pose in it, its colliders.
pub(super) fn links(
    document: &UrdfDocument,
    plan: &Plan,
    sets: &Bodies,
) -> BTreeMap<String, LoadedLink> {
    (0..document.links.len())
        .map(|l| {
            (
                document.links[l].name.clone(),
                LoadedLink {
                    body: sets.body_of_group[plan.group_of[l]],
                    pose_in_body: crate::rapier::inertia::dpose_of(&plan.in_group[l]),
                    colliders: sets.link_colliders[l].clone(),
                },
            )
        })
        .collect()
}

/// The bodies, parents first, each with its links.
pub(super) fn bodies(document: &UrdfDocument, plan: &Plan, sets: &Bodies) -> Vec<LoadedBody> {
    let name = |l: usize| document.links[l].name.clone();
    plan.groups
        .iter()
        .zip(&sets.body_of_group)
        .map(|(g, &body)| LoadedBody {
            name: name(g.root),
            links: g.links.iter().map(|&l| name(l)).collect(),
            body,
        })
        .collect()
}

/// The world of the robot's bodies, colliders and joints, gravity along −z, contacts set up as `options` asks.
pub(super) fn world(
    bodies: RigidBodySet,
    colliders: ColliderSet,
    multibody_joints: MultibodyJointSet,
    options: &LoadOptions,
) -> PhysicsWorld {
    let mut world = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -GRAVITY_M_S2 as Real),
        bodies,
        colliders,
        multibody_joints,
        ..Default::default()
    };
    // A robot on a small foot needs its contact lever arms exact: see `crate::rapier::contacts`.
    options.contact.apply(&mut world.integration_parameters);
    world
}
