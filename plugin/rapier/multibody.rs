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
/// `PhysicsPipeline::step`; [`DragInducerSet::step_world`](crate::drag::DragInducerSet::step_world)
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

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::prelude::*;

    /// A free multibody in zero gravity: a leg (20 g, 8 cm) and, on a hinge about `x` 8 cm above
    /// it, a 0.1 g tail spinning up under an internal motor torque, the two-axis robot's pitch
    /// pair, with (`massless_root`) or without a massless root link fixed 8 cm below the leg
    /// (the loader's foot). A pulse of external torque about `y` tips the leg, so the tail's spin
    /// axis turns and the gyroscopic coupling works. After the pulse no external torque acts:
    /// the angular momentum about the centre of mass must stay what the pulse gave. Returns its
    /// largest drift over 1 s at `dt` = 1 ms, relative to the tail's own spin momentum.
    fn momentum_drift(massless_root: bool, substeps: usize) -> f64 {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = 1e-3;
        world.integration_parameters.num_solver_iterations = substeps;
        let body = |world: &mut PhysicsWorld, z: f32, mass: f32, inertia: Vector| {
            world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(Vector::new(0.0, 0.0, z))
                    .additional_mass_properties(MassProperties::new(Vector::ZERO, mass, inertia))
                    .can_sleep(false),
            )
        };
        let leg = body(&mut world, 0.08, 0.02, Vector::new(1.3e-4, 1.3e-4, 2e-6));
        let tail = body(&mut world, 0.16, 1e-4, Vector::new(8.3e-8, 1e-10, 8.3e-8));
        if massless_root {
            let foot = world
                .bodies
                .insert(RigidBodyBuilder::dynamic().can_sleep(false));
            let fixed = FixedJointBuilder::new()
                .local_anchor1(Vector::new(0.0, 0.0, 0.08))
                .local_anchor2(Vector::ZERO);
            world.multibody_joints.insert(foot, leg, fixed, true);
        }
        let hinge = RevoluteJointBuilder::new(Vector::X)
            .local_anchor1(Vector::new(0.0, 0.0, 0.08))
            .local_anchor2(Vector::ZERO);
        world.multibody_joints.insert(leg, tail, hinge, true);
        // rapier gives every angular degree of freedom 0.1 N·m·s/rad of damping: none here.
        let index = world
            .multibody_joints
            .rigid_body_link(tail)
            .map(|l| l.multibody);
        if let Some(mb) = index.and_then(|i| world.multibody_joints.get_multibody_mut(i)) {
            mb.damping_mut().fill(0.0);
        }
        let momentum = |world: &PhysicsWorld| -> nalgebra::Vector3<f64> {
            let v = |x: Vector| nalgebra::Vector3::new(x.x as f64, x.y as f64, x.z as f64);
            let (mut m, mut mc) = (0.0, nalgebra::Vector3::zeros());
            for (_, b) in world.bodies.iter() {
                m += b.mass() as f64;
                mc += v(b.center_of_mass()) * b.mass() as f64;
            }
            let c = mc / m;
            let mut l = nalgebra::Vector3::zeros();
            for (h, i) in [
                (leg, [1.3e-4, 1.3e-4, 2e-6]),
                (tail, [8.3e-8, 1e-10, 8.3e-8]),
            ] {
                let b = &world.bodies[h];
                let r = *crate::rapier::inertia::isometry_of(b.position())
                    .rotation
                    .to_rotation_matrix()
                    .matrix();
                let inertia = r
                    * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(i))
                    * r.transpose();
                l += (v(b.center_of_mass()) - c).cross(&(v(b.linvel()) * b.mass() as f64))
                    + inertia * v(b.angvel());
            }
            l
        };
        let (mut reference, mut drift) = (None, 0.0f64);
        for step in 0..1000 {
            let a = world.bodies[leg].position().rotation * Vector::X;
            // The motor, for the first 50 ms: +τ a on the tail, −τ a on the leg (to ~600 rad/s).
            let torque = if step < 50 { 1e-3 * a } else { Vector::ZERO };
            world.bodies[tail].reset_torques(true);
            world.bodies[tail].add_torque(torque, true);
            world.bodies[leg].reset_torques(true);
            world.bodies[leg].add_torque(-torque, true);
            if step < 20 {
                world.bodies[leg].add_torque(Vector::new(0.0, 2e-3, 0.0), true);
            }
            world.step();
            sync_multibody_link_velocities(&mut world.bodies, &world.multibody_joints);
            if step >= 20 {
                let l = momentum(&world);
                let l0 = *reference.get_or_insert(l);
                let spin = 8.3e-8 * (world.bodies[tail].angvel().length() as f64);
                drift = drift.max((l - l0).norm() / spin.max(1e-12));
            }
        }
        drift
    }

    /// Upstream: rapier 0.36's multibody step does not keep the angular momentum of a free
    /// multibody with a fast link. The tipped leg and its 0.1 g tail spun to about 600 rad/s
    /// drift by 3.7 % of the tail's spin momentum over a second at one sub-step and 0.86 % at
    /// four (first order in the sub-step), whether or not a massless root link (the loader's
    /// foot) is below the leg. No external torque acts after the pulse, so the drift is the
    /// integrator's. This is the class of error behind the two-axis robot's yaw budget residual
    /// (`tests/two_axis.rs`, `the_yaw_budget_closes_as_the_substeps_refine`). When this fails,
    /// upstream keeps the momentum and the budget should close.
    #[test]
    fn upstream_rapier_multibody_loses_the_angular_momentum_of_a_spinning_link() {
        let one = momentum_drift(true, 1);
        let four = momentum_drift(true, 4);
        let leg_root = momentum_drift(false, 4);
        println!(
            "largest angular-momentum drift over the tail's spin momentum in 1 s: {one:.3e} at 1 \
             sub-step, {four:.3e} at 4; leg as root at 4: {leg_root:.3e}"
        );
        assert!(one > 0.01, "{one}");
        assert!(
            one / four > 3.0,
            "first order in the sub-step: {one} vs {four}"
        );
        assert!((four / leg_root - 1.0).abs() < 0.05, "{four} vs {leg_root}");
    }
}
