//! The monopod URDF with drag inducers: loading into rapier, deriving the planar model, writing variants.
//!
//! Why: one robot description must drive both engines. A URDF file (standard, so any URDF tool
//! can read it) declares the links, joints and inertials; a namespaced extension element
//! declares the drag inducers (see [`INDUCER_NAMESPACE`] and `urdf/README.md`). This module
//! reads any URDF valid per the spec (elements in any order, unknown elements ignored), builds
//! it into rapier with multibody joints and *true* mass properties, resolves the inducers to
//! rapier bodies, and derives the planar model's [`RobotParams`](crate::planar::RobotParams)
//! from the same file, so the 3D run and the planar reference simulate one robot.
//!
//! | step | function | result |
//! | --- | --- | --- |
//! | check (roxmltree; line/column errors) | [`UrdfDocument::parse`] | links, joints, inertials (f64), collisions, inducers |
//! | load into rapier | [`load_str`], [`load_file`] | [`LoadedRobot`]: a [`PhysicsWorld`](rapier3d::prelude::PhysicsWorld), handles by name, [`LoadedInducer`]s |
//! | read back what rapier holds | [`LoadedRobot::inspect`] (`aerotail inspect`) | [`Inspection`] |
//! | planar parameters | [`planar_from_urdf`], [`LoadedRobot::planar`] | [`PlanarFromUrdf`] |
//! | write a variant | [`MonopodSpec::to_urdf_string`] (the `aerotail urdf` command of the lab) | URDF text |
//! | put a designed tail and its motor on a tail joint | [`refit_tail`] | the document's tail link, inducers and parent inertial rewritten |
//!
//! Conventions (REP 103): x forward, y left, z up, gravity `(0, 0, −9.81)` m/s². The root link's
//! frame is the foot; the tail turns about `y`. The root's pitch `β` about `+y` (positive tips
//! the top towards `+x`) is the planar model's `θ1 − π` ([`LoadedRobot::root_pitch_rad`],
//! [`LoadedRobot::planar_theta1`]); the tail's absolute speed `φ̇` is its body's angular
//! velocity about `+y`, and `cd_front` of the reference inducers applies for `φ̇ > 0`.
//!
//! What the loader does:
//! - one tree of links with exactly one root; in the pinned and contact bases it, or a link
//!   fixed to it, has mass ([`BaseMode::Fixed`] bolts a massless root down);
//! - every link moved by a non-fixed joint has an `<inertial>` with mass > 0;
//! - links joined by fixed joints are fused into one rigid body ([`LoadOptions::fuse_fixed_links`],
//!   default on), except that in contact mode a massless root link (the foot) stays a body of
//!   its own (rapier 0.36 loses the foot of a free multibody root whose frame is away from the
//!   contact); each link keeps its name, its body and its pose in it ([`LoadedLink`]);
//! - a body's frame is at its centre of mass with its first link's axes; its mass properties
//!   are the f64 composite of its links' `<inertial>`s (any `<origin rpy>`), kept exactly by
//!   [`crate::rapier::inertia`] (rapier's own diagonalisation permutes gram-scale axes);
//!   a physically impossible tensor (indefinite, breaking the triangle inequality) is an error
//!   naming the link and the line ([`UrdfError::ImplausibleInertia`]), or, with
//!   [`InertiaCheck::Warn`] for real files typed by hand, loaded with a warning in
//!   [`LoadedRobot::warnings`] giving the tensor as given and what rapier is given (negative
//!   principal moments raised to 0);
//! - `<robot version>` absent or 1.0, as urdfdom (anything else is an error naming the
//!   attribute); an attribute not read on an element that is read is a warning naming it;
//! - bounded: a mesh of at most [`MAX_MESH_BYTES`], a hull of at most [`MAX_HULL_POINTS`]
//!   points (after merging repeated vertices and dropping inner points), a multibody of at
//!   most [`MAX_MULTIBODY_DOFS`] degrees of freedom and [`MAX_MULTIBODY_BYTES`] of dense
//!   matrices; a path that is a FIFO, device or directory is refused before it is opened;
//! - colliders: box, cylinder, sphere, capsule, and STL/OBJ meshes as convex hulls
//!   (`package://PKG/...`, `file://` and relative paths; a missing file is an error naming it;
//!   COLLADA is skipped with a warning); massless, friction [`LoadOptions::friction`];
//! - joints: revolute (with its limits), continuous, prismatic (limits), fixed (when not
//!   fused), floating, planar and spherical as rapier multibody joints; `<dynamics damping
//!   friction>` written into the multibody's degrees of freedom after clearing the 0.1 N·m·s/rad
//!   damping rapier gives every new angular joint;
//! - a body carrying inducers may spin fast, so it gets `allow_fast_rotation`;
//! - in [`BaseMode::Pinned`], the pin is at the root frame's origin, about world `y`; in
//!   [`BaseMode::Contact`], the ground's top is at the lowest point of the robot's colliders.
//!
//! What it ignores: `<limit effort/velocity>` (reported in [`LoadedJoint`]: rapier has no
//! effort-limited passive joint, the motor actuator clamps to them), `<mimic>`,
//! `<safety_controller>`, `<calibration>`, `<transmission>`, `<gazebo>`, materials and visuals.
//!
//! # Example
//! ```
//! use aerotail::urdf::{load_str, BaseMode, LoadOptions, MonopodSpec, MonopodTail};
//!
//! let xml = MonopodSpec::reference(MonopodTail::Aerotail).to_urdf_string()?;
//! let options = LoadOptions { base: BaseMode::Pinned, initial_pitch_rad: -0.1, ..Default::default() };
//! let mut robot = load_str(&xml, "monopod_aerotail.urdf", &options)?;
//! assert_eq!(robot.inducers.len(), 2); // register each with the drag plugin: (body, frame_local, inducer)
//! let planar = robot.planar(Default::default())?.params; // the same robot for the planar engine
//! assert!((robot.planar_theta1() - (std::f64::consts::PI - 0.1)).abs() < 1e-6);
//! robot.world.integration_parameters.dt = 1e-3;
//! robot.world.step();
//! # let _ = planar;
//! # Ok::<(), aerotail::urdf::UrdfError>(())
//! ```

// The errors carry file, line, column, element, attribute and value by design; loading is not a
// hot path, so their size does not matter.
#![allow(clippy::result_large_err)]

mod attributes;
mod document;
mod error;
mod extension;
mod generate;
mod inspect;
mod joints;
mod links;
mod loader;
mod mesh;
pub use mesh::{MAX_HULL_POINTS, MAX_MESH_BYTES};
pub mod graft;
mod planar;
mod refit;
mod tree;
mod xml;

pub use document::UrdfDocument;
pub use error::{Location, UrdfError};
pub use extension::InducerDesc;
pub use generate::{MonopodSpec, MonopodTail};
pub use graft::{graft, size_auto, AutoSize, Graft, GraftSpec, GraftTails, GraftedTail, Sizing};
pub use inspect::{InspectedBody, InspectedInducer, InspectedJoint, Inspection};
pub use joints::{JointDesc, JointKind};
pub use links::{CollisionDesc, Geometry, Inertial, LinkDesc};
#[cfg(test)]
use loader::mass_properties;
pub use loader::{
    collision_shapes, load_document_in, load_file, load_str, load_str_in, mesh_dir, mesh_files,
    multibody_bytes, BaseMode, InertiaCheck, LoadOptions, LoadedBody, LoadedInducer, LoadedJoint,
    LoadedLink, LoadedRobot, GRAVITY_M_S2, MAX_MULTIBODY_BYTES, MAX_MULTIBODY_DOFS,
};
pub use planar::{planar_from_urdf, PlanarFromUrdf};
pub use refit::{refit_tail, TailRefit};
pub use tree::KinematicTree;
pub use xml::{Origin, INDUCER_NAMESPACE};

#[cfg(test)]
mod tests;
