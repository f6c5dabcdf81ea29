//! Multibody link velocities brought up to date after a step.
//!
//! rapier 0.36 integrates a multibody's positions at the end of each sub-step and then, on every
//! sub-step but the last, writes the links' rigid-body velocities from the joint velocities. After
//! the last sub-step it does not: a link's `RigidBody::linvel`/`angvel` read after
//! `PhysicsPipeline::step` are the velocities at the start of the step's last sub-step, one
//! sub-step behind the joint velocities (with one sub-step, a whole step behind). Anything that
//! reads them between steps — drag on a link, a controller reading an IMU — acts on stale
//! velocities. [`sync_multibody_link_velocities`] rewrites them from the multibody's generalized
//! velocities and its body Jacobians (which rapier updates at the end of the step), so they are
//! the end-of-step velocities. rapier recomputes them from the joint velocities at the start of
//! the next step anyway, so the write changes nothing in its own integration.

use rapier3d::dynamics::{MultibodyJointSet, RigidBodySet};
use rapier3d::math::Vector;

/// Sets every multibody link's rigid-body velocity (centre-of-mass linear velocity and angular
/// velocity, world frame) to `J_link q̇`, the end-of-step velocity. Call after
/// `PhysicsPipeline::step`; [`DragInducerSet::step_world`](super::DragInducerSet::step_world)
/// does. Non-dynamic links are left alone. Does not wake sleeping bodies.
pub fn sync_multibody_link_velocities(
    bodies: &mut RigidBodySet,
    multibody_joints: &MultibodyJointSet,
) {
    for mb in multibody_joints.multibodies() {
        let qd = mb.generalized_velocity();
        for (i, link) in mb.links().enumerate() {
            let jac = mb.body_jacobian(i);
            if jac.ncols() != qd.nrows() {
                continue; // not yet through forward kinematics with this many DOFs
            }
            let twist = jac * qd;
            let lin = Vector::new(twist[0], twist[1], twist[2]);
            let ang = Vector::new(twist[3], twist[4], twist[5]);
            if !(lin.is_finite() && ang.is_finite()) {
                continue;
            }
            if let Some(rb) = bodies.get_mut(link.rigid_body_handle()) {
                if rb.is_dynamic() {
                    rb.set_linvel(lin, false);
                    rb.set_angvel(ang, false);
                }
            }
        }
    }
}
