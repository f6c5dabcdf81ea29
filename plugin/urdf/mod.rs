//! The monopod URDF with drag inducers: loading into rapier, deriving the planar model, writing variants.
//!
//! Why: one robot description must drive both engines. A URDF file (standard, so any URDF tool
//! can read it) declares the links, joints and inertials; a namespaced extension element
//! declares the drag inducers (see [`INDUCER_NAMESPACE`] and `urdf/README.md`). This module
//! loads such a file into rapier through rapier3d-urdf with multibody joints, resolves the
//! inducers to rapier bodies, and derives the planar model's [`RobotParams`](crate::planar::RobotParams)
//! from the same file, so the 3D run and the planar reference simulate one robot.
//!
//! | step | function | result |
//! | --- | --- | --- |
//! | check (roxmltree; line/column errors) | [`UrdfDocument::parse`] | links, joints, inertials (f64), inducers |
//! | load into rapier | [`load_str`], [`load_file`] | [`LoadedRobot`]: a [`PhysicsWorld`](rapier3d::prelude::PhysicsWorld), handles by name, [`LoadedInducer`]s |
//! | planar parameters | [`planar_from_urdf`], [`LoadedRobot::planar`] | [`PlanarFromUrdf`] |
//! | write a variant | [`MonopodSpec::to_urdf_string`], [`run`] with [`UrdfArgs`] | URDF text |
//!
//! Conventions (REP 103): x forward, y left, z up, gravity `(0, 0, −9.81)` m/s². The root link's
//! frame is the foot; the tail turns about `y`. The root's pitch `β` about `+y` (positive tips
//! the top towards `+x`) is the planar model's `θ1 − π` ([`LoadedRobot::root_pitch_rad`],
//! [`LoadedRobot::planar_theta1`]); the tail's absolute speed `φ̇` is its body's angular
//! velocity about `+y`, and `cd_front` of the reference inducers applies for `φ̇ > 0`.
//!
//! What the loader assumes:
//! - one tree of links with exactly one root (the foot's link); it, or a link fixed to it, has mass;
//! - every link moved by a non-fixed joint has an `<inertial>` with mass > 0 (rapier cannot move
//!   a massless degree of freedom); links fixed to a parent may be massless;
//! - every link becomes one rigid body, whose frame is the URDF link frame (rapier3d-urdf's
//!   squeezing of empty links is off, so every link and inducer has a body);
//! - a body that carries inducers may spin fast, so it gets `allow_fast_rotation` (rapier otherwise
//!   caps a body's rotation at π/4 rad per step);
//! - in [`BaseMode::Pinned`], the pin is at the root frame's origin, about world `y`; in
//!   [`BaseMode::Contact`], the ground's top is at the lowest point of the robot's colliders.
//!
//! What it ignores, and what it does about it:
//! - rapier3d-urdf drops `<dynamics>`; the loader writes `damping` and `friction` into the
//!   multibody's per-degree-of-freedom damping and dry friction itself, after clearing the
//!   0.1 N·m·s/rad damping rapier gives every new angular multibody joint (the planar model has
//!   no joint friction: the reference files say `damping="0" friction="0"`);
//! - rapier3d-urdf drops `<limit effort/velocity>`; rapier has no effort-limited passive joint,
//!   so the loader reports them in [`LoadedJoint`] and the motor actuator must clamp to them;
//! - `<mimic>`, `<safety_controller>`, `<calibration>`, materials and meshes (no mesh feature is
//!   enabled); visual shapes make no colliders.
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

mod cli;
mod document;
mod error;
mod extension;
mod generate;
mod inspect;
mod loader;
mod mesh;
mod planar;

pub use cli::{run, UrdfArgs};
pub use document::{
    CollisionDesc, Geometry, Inertial, JointDesc, JointKind, LinkDesc, Origin, UrdfDocument,
};
pub use error::{Location, UrdfError};
pub use extension::{InducerDesc, INDUCER_NAMESPACE};
pub use generate::{
    MonopodSpec, MonopodTail, REFERENCE_AEROTAIL_MASS_KG, REFERENCE_BODY_RADIUS_M,
    REFERENCE_LEG_MASS_KG, REFERENCE_RW_MASS_KG,
};
pub use inspect::{InspectedBody, InspectedInducer, InspectedJoint, Inspection};
pub use loader::{
    load_file, load_str, load_str_in, mass_properties, to_pose, BaseMode, LoadOptions, LoadedBody,
    LoadedInducer, LoadedJoint, LoadedLink, LoadedRobot, GRAVITY_M_S2,
};
pub use planar::{planar_from_urdf, PlanarFromUrdf};

#[cfg(test)]
mod tests;
