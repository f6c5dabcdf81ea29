//! The base: the ground body, the pin (pinned mode) or the ground collider under the robot's
//! lowest point (contact mode); and the multibodies set to their initial pose and damping.

use std::collections::{BTreeMap, HashMap};

use rapier3d::math::{Pose, Real, Vector};
use rapier3d::prelude::{
    ColliderBuilder, ColliderHandle, Multibody, MultibodyJointHandle, MultibodyJointSet,
    RevoluteJointBuilder, RigidBodyBuilder, RigidBodyHandle, RigidBodySet,
};

use super::bodies::Bodies;
use super::colliders::lowest_z;
use super::convert::to_pose;
use super::options::{BaseMode, LoadOptions};
use super::plan::Plan;
use super::robot::LoadedJoint;
use crate::urdf::error::UrdfError;

/// How the robot meets the world.
pub(super) struct Base {
    /// The fixed ground body.
    pub ground: RigidBodyHandle,
    /// The ground collider (contact mode).
    pub ground_collider: Option<ColliderHandle>,
    /// The pin between ground and root (pinned mode).
    pub pin: Option<MultibodyJointHandle>,
}

/// Inserts the ground (and the pin), sets every multibody's pose and `<dynamics>` (and the
/// pin's angle), then puts the ground collider under the robot (contact mode). Errors name
/// `file`; `root_link` names the root in them.
pub(super) fn insert(
    file: &str,
    root_link: &str,
    plan: &Plan,
    options: &LoadOptions,
    sets: &mut Bodies,
    multibody_joints: &mut MultibodyJointSet,
    joints: &BTreeMap<String, LoadedJoint>,
) -> Result<Base, UrdfError> {
    let root_body = sets.body_of_group[0];
    let ground = sets.bodies.insert(RigidBodyBuilder::fixed());
    let mut base = Base {
        ground,
        ground_collider: None,
        pin: None,
    };
    if options.base == BaseMode::Pinned {
        // About world y through the root link's origin (the foot).
        let foot = to_pose(&plan.in_group[plan.root]).translation;
        let joint = RevoluteJointBuilder::new(Vector::Y)
            .local_anchor2(foot)
            .contacts_enabled(false);
        base.pin = multibody_joints.insert(ground, root_body, joint, true);
        if base.pin.is_none() {
            return Err(UrdfError::Base {
                file: file.to_string(),
                message: format!("rapier refused the pin joint on the root link `{root_link}`"),
            });
        }
    }
    // Forward kinematics reads the centres of mass: make them current (rapier would at its
    // first step; the values are the true ones either way, see `rapier::inertia`).
    for &b in &sets.body_of_group {
        if let Some(rb) = sets.bodies.get_mut(b) {
            rb.recompute_mass_properties_from_colliders(&sets.colliders);
        }
    }
    let mut multibodies: Vec<_> = sets
        .body_of_group
        .iter()
        .chain(std::iter::once(&ground))
        .filter_map(|&b| multibody_joints.rigid_body_link(b).map(|l| l.multibody))
        .collect();
    multibodies.sort_unstable_by_key(|m| m.0.into_raw_parts());
    multibodies.dedup();
    let pitch =
        (options.base == BaseMode::Pinned).then_some((root_body, options.initial_pitch_rad));
    for index in multibodies {
        if let Some(mb) = multibody_joints.get_multibody_mut(index) {
            settle(mb, &mut sets.bodies, joints, pitch);
        }
    }
    if options.base == BaseMode::Contact {
        base.ground_collider = Some(ground_collider(file, options, sets, ground)?);
    }
    Ok(base)
}

/// Sets a multibody's poses from its joints and root, its degrees of freedom's damping and
/// friction from the URDF's `<dynamics>`, then the pin's angle (`pitch`: the pinned root
/// body and its angle, rad).
fn settle(
    mb: &mut Multibody,
    bodies: &mut RigidBodySet,
    joints: &BTreeMap<String, LoadedJoint>,
    pitch: Option<(RigidBodyHandle, f64)>,
) {
    mb.set_self_contacts_enabled(false);
    // Poses from the joints and the root pose, then the <dynamics>, then the pin angle.
    mb.forward_kinematics(bodies, true);
    let ids: HashMap<RigidBodyHandle, usize> = mb
        .links()
        .enumerate()
        .map(|(i, l)| (l.rigid_body_handle(), i))
        .collect();
    let ndof_of_link: Vec<(usize, usize)> = mb
        .links()
        .map(|link| (link.assembly_id(), link.joint().ndofs()))
        .collect();
    // rapier gives every new angular degree of freedom a damping of 0.1 N·m·s/rad; the
    // URDF's <dynamics> (default 0) is the truth here, as in the planar model.
    mb.damping_mut().fill(0.0);
    for j in joints.values().filter(|j| j.handle.is_some()) {
        if let Some(&id) = ids.get(&j.child) {
            let (start, n) = ndof_of_link[id];
            for k in start..start + n {
                mb.damping_mut()[k] = j.damping as Real;
                mb.frictions_mut()[k] = j.friction as Real;
            }
        }
    }
    if let Some((root_body, angle)) = pitch {
        if let Some(&id) = ids.get(&root_body) {
            let mut disp = vec![0.0; mb.ndofs()];
            disp[ndof_of_link[id].0] = angle as Real;
            mb.apply_displacements(&disp);
        }
    }
    mb.forward_kinematics(bodies, false);
    mb.update_rigid_bodies(bodies, true);
}

/// The ground collider on `ground`, its top at the lowest point of the robot's colliders in
/// their bodies' current poses.
fn ground_collider(
    file: &str,
    options: &LoadOptions,
    sets: &mut Bodies,
    ground: RigidBodyHandle,
) -> Result<ColliderHandle, UrdfError> {
    let (bodies, colliders) = (&sets.bodies, &sets.colliders);
    let mut min_z = Real::INFINITY;
    for &b in &sets.body_of_group {
        for &c in bodies[b].colliders() {
            // The body's current pose (colliders' world poses update at the next step).
            let co = &colliders[c];
            let pose =
                bodies[b].position() * co.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
            min_z = min_z.min(lowest_z(co.shared_shape(), &pose));
        }
    }
    if !min_z.is_finite() {
        return Err(UrdfError::Base {
            file: file.to_string(),
            message: "contact mode needs a <collision> shape to stand on".into(),
        });
    }
    let h = options.ground_half_extent_m as Real;
    let ground_shape = ColliderBuilder::cuboid(h, h, 0.05)
        .translation(Vector::new(0.0, 0.0, min_z - 0.05))
        .friction(options.friction as Real);
    Ok(sets
        .colliders
        .insert_with_parent(ground_shape, ground, &mut sets.bodies))
}
