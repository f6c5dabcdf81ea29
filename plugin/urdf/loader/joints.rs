//! The URDF joints between bodies as rapier multibody joints, parents first (a fixed joint
//! whose links were fused into one body gets none).

use std::collections::BTreeMap;

use nalgebra::Isometry3;
use rapier3d::math::{Pose, Real, Vector};
use rapier3d::prelude::{
    GenericJoint, GenericJointBuilder, JointAxesMask, JointAxis, MultibodyJointSet, RigidBodyHandle,
};

use super::convert::to_pose;
use super::plan::Plan;
use super::robot::LoadedJoint;
use crate::urdf::error::UrdfError;
use crate::urdf::joints::{JointDesc, JointKind};
use crate::urdf::tree::KinematicTree;

/// Inserts the joints between the bodies of `plan` (`body_of_group`) into `multibody_joints`;
/// returns every joint by name, fused ones included. Errors name the joint's element.
pub(super) fn insert(
    tree: &KinematicTree,
    plan: &Plan,
    body_of_group: &[RigidBodyHandle],
    multibody_joints: &mut MultibodyJointSet,
) -> Result<BTreeMap<String, LoadedJoint>, UrdfError> {
    let mut joints = BTreeMap::new();
    for &l in &plan.order {
        let Some((jd, p)) = tree.parent_of(l) else {
            continue;
        };
        let (parent, child) = (
            body_of_group[plan.group_of[p]],
            body_of_group[plan.group_of[l]],
        );
        let fused = plan.group_of[p] == plan.group_of[l];
        let handle = if fused {
            None
        } else {
            let joint = urdf_joint(jd, &plan.in_group[p], &plan.in_group[l]);
            multibody_joints.insert(parent, child, joint, true)
        };
        if !fused && handle.is_none() {
            return Err(UrdfError::TreeAt {
                at: jd.at.clone(),
                message: format!("rapier refused the multibody joint `{}`", jd.name),
            });
        }
        joints.insert(
            jd.name.clone(),
            LoadedJoint {
                handle,
                kind: jd.kind,
                parent,
                child,
                damping: jd.damping,
                friction: jd.friction,
                effort_limit: jd.effort_limit,
                velocity_limit: jd.velocity_limit,
            },
        );
    }
    Ok(joints)
}

/// The rapier multibody joint of a URDF joint whose parent and child links sit at
/// `parent_in_body` and `child_in_body` in their bodies. Both joint frames share one basis whose `x`
/// is the URDF axis, so the joint is satisfied at zero displacement.
fn urdf_joint(
    j: &JointDesc,
    parent_in_body: &Isometry3<f64>,
    child_in_body: &Isometry3<f64>,
) -> GenericJoint {
    let mask = match j.kind {
        JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
        JointKind::Revolute | JointKind::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
        JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
        JointKind::Floating => JointAxesMask::empty(),
        // Motion in the plane normal to the axis: two translations and the turn about the axis.
        JointKind::Planar => JointAxesMask::LIN_X | JointAxesMask::ANG_Y | JointAxesMask::ANG_Z,
        JointKind::Spherical => JointAxesMask::LOCKED_SPHERICAL_AXES,
    };
    let axis =
        Vector::new(j.axis[0] as Real, j.axis[1] as Real, j.axis[2] as Real).normalize_or_zero();
    let basis = if axis == Vector::ZERO {
        Pose::IDENTITY
    } else {
        Pose::from_rotation(GenericJoint::complete_ang_frame(axis))
    };
    let mut b = GenericJointBuilder::new(mask)
        .local_frame1(to_pose(&(parent_in_body * j.origin.isometry())) * basis)
        .local_frame2(to_pose(child_in_body) * basis)
        .contacts_enabled(false);
    if let Some([lo, hi]) = j.position_limits {
        let axis = if j.kind == JointKind::Prismatic {
            JointAxis::LinX
        } else {
            JointAxis::AngX
        };
        b = b.limits(axis, [lo as Real, hi as Real]);
    }
    b.build()
}
