//! The steps that the monopod and the two-axis robot share when they are built from a URDF:
//! load it into rapier with the run's step, find the leg (the root link's body) and its foot,
//! and attach every drag inducer of the file. Its errors are the lower layers' ([`UrdfError`],
//! [`DragError`]) and [`Missing`], which the robots turn into their own.

use rapier3d::prelude::*;

use crate::aero::{Air, WindField};
use crate::drag::{DragError, DragInducerSet, InducerHandle};
use crate::urdf::{self, LoadOptions, LoadedRobot, UrdfError};

/// A joint or link the robot needs that the URDF lacks (it becomes
/// [`RobotError::Structure`](crate::robots::monopod::RobotError::Structure)).
#[derive(Debug)]
pub(crate) struct Missing {
    /// The URDF file.
    pub file: String,
    /// What is missing.
    pub message: String,
}

/// The error for a URDF that lacks a joint or link the robot needs.
pub(crate) fn structure(file: &str, message: String) -> Missing {
    Missing {
        file: file.to_string(),
        message,
    }
}

/// Loads the URDF text (`file` names it in errors, and its folder holds the meshes) and sets
/// the world's time step and solver iterations (sub-steps).
// The error carries file, line and element by design (as everywhere in `urdf`); not a hot path.
#[allow(clippy::result_large_err)]
pub(crate) fn load_robot(
    xml: &str,
    file: &str,
    load: &LoadOptions,
    dt_s: f64,
    solver_iterations: usize,
) -> Result<LoadedRobot, UrdfError> {
    let mut robot = urdf::load_str_in(xml, file, &urdf::mesh_dir(file), load)?;
    robot.world.integration_parameters.dt = dt_s as Real;
    robot.world.integration_parameters.num_solver_iterations = solver_iterations;
    Ok(robot)
}

/// The leg: the body of the root link.
pub(crate) fn root_body(robot: &LoadedRobot, file: &str) -> Result<RigidBodyHandle, Missing> {
    robot.body(&robot.root_link).ok_or_else(|| {
        structure(
            file,
            format!("no body for the root link `{}`", robot.root_link),
        )
    })
}

/// The foot (the root link's origin) in the leg's body frame.
pub(crate) fn foot_in_body(robot: &LoadedRobot) -> Vector {
    let v = robot.links[&robot.root_link].pose_in_body.translation;
    Vector::new(v.x as Real, v.y as Real, v.z as Real)
}

/// The foot's collider: the root link's first.
pub(crate) fn foot_collider(robot: &LoadedRobot) -> Option<ColliderHandle> {
    robot
        .links
        .get(&robot.root_link)
        .and_then(|l| l.colliders.first().copied())
}

/// The drag plugin in `air` and `wind`, with every inducer of the robot attached; the handles
/// are in the order of [`LoadedRobot::inducers`].
pub(crate) fn drag_on(
    robot: &LoadedRobot,
    air: Air,
    wind: Box<dyn WindField>,
) -> Result<(DragInducerSet, Vec<InducerHandle>), DragError> {
    let mut drag = DragInducerSet::with_atmosphere(air, wind)?;
    let mut handles = Vec::with_capacity(robot.inducers.len());
    for ind in &robot.inducers {
        handles.push(drag.add(ind.body, ind.frame_local, ind.inducer)?);
    }
    Ok((drag, handles))
}
