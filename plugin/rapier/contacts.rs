//! Exact contact lever arms: rapier's contact recycling turned off for small robots.
//!
//! # Why
//!
//! rapier 0.36 *recycles* a contact pair (`IntegrationParameters::contact_recycling`, on by
//! default): while the two colliders' relative pose has drifted less than
//! `normalized_contact_recycle_distance · length_unit` (0.05 m) since the pair's last full
//! narrow-phase update, and neither body has turned more than `acos 0.98` (11.5°), it skips
//! contact determination and keeps the solver's lever arms (contact point minus centre of mass,
//! world frame) *frozen*. That is a speed-up for resting stacks. For a robot that balances on a
//! small foot it is a wrong force: the contact's normal force acts through a point that no
//! longer is the contact, and the robot comes to rest where gravity, the motor and that stale
//! arm balance, not where the physics would. The two-tail monopod (an 8 cm robot on a 1 mm ball)
//! stood still at 3.79° of tilt in Bevy, its tail spinning at 90 rad/s against drag, instead of
//! upright; with recycling off it stands upright, as it does on rapier's multibody joints.
//! Test `upstream_rapier_recycled_contacts_rest_off_equilibrium` shows the upstream behaviour on
//! a weighted ball (a roly-poly toy) held by a constant torque, so it can be reported and this
//! workaround dropped.
//!
//! # What
//!
//! [`exact_contacts`] turns recycling off. The URDF loader's worlds have it off
//! ([`crate::urdf::load_str`]), and so do the Bevy worlds a URDF robot is spawned into
//! (`bevy::UrdfSpawnOptions::exact_contacts`, under the `bevy`
//! feature). The cost is one narrow-phase update per contact pair and step.

use rapier3d::dynamics::IntegrationParameters;

/// Makes every contact pair's lever arms exact in each step: turns rapier's contact recycling
/// off (see the [module docs](self)).
pub fn exact_contacts(parameters: &mut IntegrationParameters) {
    parameters.contact_recycling = false;
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::prelude::*;

    /// A 1 kg ball of radius 5 cm whose centre of mass is 2 cm below its centre, on a ground with
    /// friction, pushed by a constant torque `T` about `y` and damped: it rolls to the tilt where
    /// `T = m g d sin ψ` and stays there. Returns the final tilt, degrees.
    fn roly_poly_rest_deg(recycling: bool, target_deg: f64) -> f64 {
        let (m, r, d, g) = (1.0f32, 0.05f32, 0.02f32, 9.81f32);
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -g);
        world.integration_parameters.dt = 1e-3;
        if !recycling {
            exact_contacts(&mut world.integration_parameters);
        }
        world.colliders.insert(
            ColliderBuilder::cuboid(1.0, 1.0, 0.05)
                .translation(Vector::new(0.0, 0.0, -0.05))
                .friction(1.0),
        );
        let inertia = 0.4 * m * r * r;
        let ball = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, 0.0, r))
                .angular_damping(20.0)
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(
                    Vector::new(0.0, 0.0, -d),
                    m,
                    Vector::splat(inertia),
                )),
        );
        world.colliders.insert_with_parent(
            ColliderBuilder::ball(r).density(0.0).friction(1.0),
            ball,
            &mut world.bodies,
        );
        let torque = m * g * d * (target_deg.to_radians() as f32).sin();
        world.bodies[ball].add_torque(Vector::new(0.0, torque, 0.0), true);
        for _ in 0..6000 {
            world.step();
        }
        let bodies = &world.bodies;
        let up = bodies[ball].position().rotation * Vector::Z;
        (up.x.hypot(up.y) as f64).atan2(up.z as f64).to_degrees()
    }

    /// With recycling off, the ball rests where the torque and gravity balance.
    #[test]
    fn exact_contacts_rest_at_the_static_equilibrium() {
        for target in [5.0, 10.0, 20.0] {
            let rest = roly_poly_rest_deg(false, target);
            assert!((rest - target).abs() < 0.05, "{rest}° for {target}°");
        }
    }

    /// The upstream behaviour this module works around: with rapier 0.36's default contact
    /// recycling the ball rests away from its equilibrium, on a stale lever arm. When this test
    /// fails, upstream is fixed (or its thresholds became relative) and the workaround can go.
    #[test]
    fn upstream_rapier_recycled_contacts_rest_off_equilibrium() {
        let off: Vec<f64> = [5.0, 10.0, 20.0]
            .iter()
            .map(|&t| (roly_poly_rest_deg(true, t) - t).abs())
            .collect();
        println!("recycled contacts rest off by {off:?} degrees");
        assert!(off.iter().any(|&e| e > 0.5), "{off:?}");
    }
}
