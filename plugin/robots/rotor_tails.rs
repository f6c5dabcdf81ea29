//! Tails as rotors: a URDF robot's tail joints taken out of its kinematic tree and put back as
//! [rotors](crate::rotor) on the bodies they were mounted on, so the robot is as few rigid bodies
//! as its other joints allow (the two-tail robot and the monopod: one).
//!
//! A tail link (the child of a revolute or continuous tail joint, a leaf of the tree) becomes a
//! [`RotorSpec`] in its parent's body frame:
//!
//! - the axle: the joint's axis through the joint's origin; the centre: the link's centre of
//!   mass, which must be on the axle (a rotor is a balanced wheel: a tail off its axle would
//!   feel gravity about it, which a rotor cannot);
//! - `J_s = a·I·a` (the link's inertia about its centre of mass), the transverse moment the
//!   angle average `I_t = (tr I − J_s)/2` (a rod's `It/2`);
//! - each `<aerotail:inducer>` of the link a [`RotorFace`] at its pose in the rotor's frame at
//!   joint angle 0.
//!
//! The link, its joint and its inducers leave the document; the rest loads as before.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::RigidBodyHandle;

use crate::aero::Inducer;
use crate::rapier::inertia::na_isometry;
use crate::robots::monopod::RobotError;
use crate::rotor::{RotorFace, RotorSpec};
use crate::urdf::{JointKind, LoadedRobot, UrdfDocument};

/// A tail taken out of a document, in its parent link's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TakenTail {
    /// The tail joint's name.
    pub joint: String,
    /// The link it was mounted on.
    pub parent_link: String,
    /// The joint's frame in the parent link's frame (the child link's frame at angle 0).
    pub joint_pose: Isometry3<f64>,
    /// The axle's direction in the joint's frame.
    pub axis: Vector3<f64>,
    /// Mass, kg.
    pub mass_kg: f64,
    /// The centre of mass in the joint's frame, m.
    pub com: Vector3<f64>,
    /// The inertia about the centre of mass in the joint's axes, kg·m².
    pub inertia: Matrix3<f64>,
    /// The faces: each inducer's pose in the joint's frame.
    pub faces: Vec<(Isometry3<f64>, Inducer)>,
    /// The joint's `effort` and `velocity` limits.
    pub limits: (Option<f64>, Option<f64>),
}

fn structure(file: &str, message: String) -> RobotError {
    RobotError::Structure {
        file: file.to_string(),
        message,
    }
}

/// Takes the tail joints `joints` (and their child links and inducers) out of `document`.
pub fn take_tails(
    document: &mut UrdfDocument,
    joints: &[String],
) -> Result<Vec<TakenTail>, RobotError> {
    let file = document.file.clone();
    let mut taken = Vec::with_capacity(joints.len());
    for name in joints {
        let j = document
            .joints
            .iter()
            .position(|j| &j.name == name)
            .ok_or_else(|| structure(&file, format!("no tail joint `{name}`")))?;
        let joint = document.joints[j].clone();
        if !matches!(joint.kind, JointKind::Revolute | JointKind::Continuous) {
            return Err(structure(
                &file,
                format!("the tail joint `{name}` is not revolute or continuous: a rotor spins"),
            ));
        }
        if document.joints.iter().any(|k| k.parent == joint.child) {
            return Err(structure(
                &file,
                format!(
                    "the tail link `{}` carries other links: a rotor is a leaf of the tree",
                    joint.child
                ),
            ));
        }
        let l = document
            .links
            .iter()
            .position(|l| l.name == joint.child)
            .ok_or_else(|| structure(&file, format!("no tail link `{}`", joint.child)))?;
        let link = document.links.remove(l);
        document.joints.remove(j);
        let inertial = link.inertial.ok_or_else(|| {
            structure(
                &file,
                format!(
                    "the tail link `{}` has no <inertial>: a rotor needs its mass",
                    link.name
                ),
            )
        })?;
        let pose = na_isometry(&inertial.origin.pose());
        let [ixx, ixy, ixz, iyy, iyz, izz] = inertial.inertia_kg_m2;
        let local = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let r = pose.rotation.to_rotation_matrix();
        let inertia = r.matrix() * local * r.matrix().transpose();
        let axis = Vector3::from(joint.axis);
        if !axis.iter().all(|x| x.is_finite()) || axis.norm() == 0.0 {
            return Err(structure(
                &file,
                format!("the tail joint `{name}` has no axis"),
            ));
        }
        let axis = axis.normalize();
        let com = pose.translation.vector;
        let off = (com - axis * axis.dot(&com)).norm();
        if off > 1e-6 {
            return Err(structure(
                &file,
                format!(
                    "the tail link `{}` has its centre of mass {off:.3e} m off its axle: a rotor \
                     must be balanced (within 1e-6 m)",
                    link.name
                ),
            ));
        }
        let mut faces = Vec::new();
        document.inducers.retain(|ind| {
            if ind.link == link.name {
                faces.push((na_isometry(&ind.origin.pose()), ind.inducer));
                false
            } else {
                true
            }
        });
        taken.push(TakenTail {
            joint: joint.name.clone(),
            parent_link: joint.parent.clone(),
            joint_pose: na_isometry(&joint.origin.pose()),
            axis,
            mass_kg: inertial.mass_kg,
            com,
            inertia,
            faces,
            limits: (joint.effort_limit, joint.velocity_limit),
        });
    }
    Ok(taken)
}

impl TakenTail {
    /// The rotor on the loaded `robot`: its carrier (the parent link's body) and its spec in the
    /// carrier's frame.
    pub fn rotor_on(
        &self,
        robot: &LoadedRobot,
    ) -> Result<(RigidBodyHandle, RotorSpec), RobotError> {
        let link = robot.links.get(&self.parent_link).ok_or_else(|| {
            structure(
                &robot.document.file,
                format!("no body for the tail's parent link `{}`", self.parent_link),
            )
        })?;
        // The joint's frame in the carrier's body frame.
        let joint = na_isometry(&link.pose_in_body) * self.joint_pose;
        let axis = joint.rotation * self.axis;
        let centre = joint * nalgebra::Point3::from(self.com);
        let inertia = {
            let r = joint.rotation.to_rotation_matrix();
            r.matrix() * self.inertia * r.matrix().transpose()
        };
        let js = axis.dot(&(inertia * axis));
        // The rotor's frame as the rotor set builds it: z along the axle, at the centre.
        let turn = UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        let frame = Isometry3::from_parts(Translation3::from(centre.coords), turn);
        let faces = self
            .faces
            .iter()
            .map(|(pose, inducer)| RotorFace {
                inducer: *inducer,
                pose: frame.inverse() * joint * pose,
            })
            .collect();
        Ok((
            link.body,
            RotorSpec {
                axis,
                centre_m: centre.coords,
                mass_kg: self.mass_kg,
                spin_inertia_kg_m2: js,
                transverse_inertia_kg_m2: 0.5 * (inertia.trace() - js),
                faces,
            },
        ))
    }
}
