//! What a load returns: the world, and its links, bodies, joints and inducers by name.

use std::collections::BTreeMap;

use nalgebra::Isometry3;
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::{ColliderHandle, MultibodyJointHandle, PhysicsWorld, RigidBodyHandle};

use super::options::BaseMode;
use crate::aero::Inducer;
use crate::rapier::TrueMassProperties;
use crate::urdf::document::UrdfDocument;
use crate::urdf::joints::JointKind;

/// A link in rapier.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedLink {
    /// Its rigid body: its own, or the body of the group of links fixed together it belongs to.
    pub body: RigidBodyHandle,
    /// The link frame in the body frame. A body's frame is at its centre of mass, with the axes
    /// of its first link (so this is a translation for that link).
    pub pose_in_body: rapier3d::glamx::DPose3,
    /// Colliders built from its `<collision>` elements (on `body`, placed in the body frame).
    pub colliders: Vec<ColliderHandle>,
}

/// A rigid body of the robot: a link and, with [`LoadOptions::fuse_fixed_links`](crate::urdf::LoadOptions::fuse_fixed_links), every link
/// joined to it by fixed joints. Its frame is at its centre of mass, with its first link's axes.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedBody {
    /// The group's root link (the child of the moving joint, or the URDF root).
    pub name: String,
    /// Its links, parents first (the first is `name`).
    pub links: Vec<String>,
    /// The rigid body.
    pub body: RigidBodyHandle,
}

/// A joint in rapier, with the URDF data rapier has no place for.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedJoint {
    /// The multibody joint; `None` for a fixed joint whose links were fused into one body.
    pub handle: Option<MultibodyJointHandle>,
    /// URDF joint type.
    pub kind: JointKind,
    /// Parent link's body.
    pub parent: RigidBodyHandle,
    /// Child link's body.
    pub child: RigidBodyHandle,
    /// Viscous damping applied to the multibody degrees of freedom, N·m·s/rad or N·s/m.
    pub damping: f64,
    /// Dry friction applied to the multibody degrees of freedom, N·m or N.
    pub friction: f64,
    /// `<limit effort>`, N·m or N: not enforced by rapier; an actuator must clamp to it.
    pub effort_limit: Option<f64>,
    /// `<limit velocity>`, rad/s or m/s: not enforced.
    pub velocity_limit: Option<f64>,
}

/// A drag inducer of the URDF, resolved to the rapier body of its link.
///
/// Register it with the drag plugin as `set.add(body, frame_local, inducer)`.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedInducer {
    /// The inducer's name in the URDF.
    pub name: String,
    /// The link that carries it.
    pub link: String,
    /// The link's rigid body.
    pub body: RigidBodyHandle,
    /// The inducer frame relative to the body's pose (its origin, not its centre of mass);
    /// `z` is the face normal, `x` the span direction.
    pub frame_local: Pose,
    /// The face.
    pub inducer: Inducer,
}

/// A URDF loaded into rapier: a world ready to step, and handles by name.
pub struct LoadedRobot {
    /// The rapier world: `bodies` (the links and the ground), `colliders` (the robot's and, in
    /// contact mode, the ground's), `multibody_joints` (the robot and the pin, one multibody;
    /// `impulse_joints` stays empty), gravity `(0, 0, −9.81)` m/s², rapier's default integration
    /// parameters but for contact recycling, which is off so that the contact lever arms are
    /// exact ([`crate::rapier::contacts`]); set `world.integration_parameters.dt` and the solver
    /// iterations to taste.
    pub world: PhysicsWorld,
    /// Links by URDF name.
    pub links: BTreeMap<String, LoadedLink>,
    /// The rigid bodies, parents first (the root's first).
    pub bodies: Vec<LoadedBody>,
    /// Joints by URDF name.
    pub joints: BTreeMap<String, LoadedJoint>,
    /// The drag inducers, in file order.
    pub inducers: Vec<LoadedInducer>,
    /// The base.
    pub base: BaseMode,
    /// Name of the root link (the foot's link).
    pub root_link: String,
    /// The fixed ground body (pin anchor, or carrier of the ground collider).
    pub ground: RigidBodyHandle,
    /// The ground collider (contact mode).
    pub ground_collider: Option<ColliderHandle>,
    /// The pin between ground and root (pinned mode).
    pub pin: Option<MultibodyJointHandle>,
    /// The true mass properties of the robot's bodies (call `masses.sync` after attaching
    /// colliders to them; see [`crate::rapier::inertia`]).
    pub masses: TrueMassProperties,
    /// What was left out or taken as given, with file and line: COLLADA meshes, empty
    /// geometries, implausible inertias.
    pub warnings: Vec<String>,
    /// The checked description it was built from (f64 inertials, inducers, joint data).
    pub document: UrdfDocument,
}

impl LoadedRobot {
    /// The rigid body of a link.
    pub fn body(&self, link: &str) -> Option<RigidBodyHandle> {
        self.links.get(link).map(|l| l.body)
    }

    /// The root's pitch about the world `y` axis from upright, rad (`θ1 − π` of the planar
    /// model): the angle of the root link's `z` axis from the world `z` axis in the x–z plane.
    pub fn root_pitch_rad(&self) -> f64 {
        let rb = &self.world.bodies[self.links[&self.root_link].body];
        let z = rb.position().rotation * Vector::Z;
        (z.x as f64).atan2(z.z as f64)
    }

    /// The planar model's `θ1` (rad from hanging; upright is `π`) of the current pose.
    pub fn planar_theta1(&self) -> f64 {
        std::f64::consts::PI + self.root_pitch_rad()
    }

    /// World pose of a link's frame (f64 from rapier's f32 body pose).
    pub fn link_pose_world(&self, link: &str) -> Option<rapier3d::glamx::DPose3> {
        self.link_isometry_world(link)
            .map(|i| crate::rapier::inertia::dpose_of(&i))
    }

    /// [`Self::link_pose_world`] as the loader's nalgebra isometry.
    pub(crate) fn link_isometry_world(&self, link: &str) -> Option<Isometry3<f64>> {
        let l = self.links.get(link)?;
        let rb = self.world.bodies.get(l.body)?;
        let in_body = crate::rapier::inertia::na_isometry(&l.pose_in_body);
        Some(crate::rapier::inertia::isometry_of(rb.position()) * in_body)
    }

    /// World pose of an inducer's frame.
    pub fn inducer_pose_world(&self, inducer: &LoadedInducer) -> Pose {
        self.world.bodies[inducer.body].position() * inducer.frame_local
    }
}
