//! A body's kinetic energy in f64 from its principal inertia, not from rapier's.
//!
//! rapier 0.36's `RigidBody::kinetic_energy` inverts the f32 world *inverse* inertia. For a long
//! thin rod (an AeroTail: principal moments `2.25e-7` and `6e-3` kg·m², a ratio of 2.7e4) that
//! inversion loses every digit: spinning at 92 rad/s about its axis, rapier reports −45 J where
//! the energy is `½ I ω² = +25 J` (test `rapier_kinetic_energy_of_a_thin_rod_can_be_negative`).
//! Here the world inertia is built from the principal moments and their frame, `R diag(I) Rᵀ`,
//! in f64: no inversion.

use rapier3d::prelude::{PhysicsWorld, RigidBody};

/// `½ m |v|² + ½ ωᵀ I ω` of a body, J, in f64 from its principal inertia and frame.
pub fn kinetic_energy_j(rb: &RigidBody) -> f64 {
    let mp = &rb.mass_properties().local_mprops;
    let v = rb.linvel();
    let w = rb.angvel();
    let m = rb.mass() as f64;
    let lin = 0.5 * m * (v.x as f64).powi(2)
        + 0.5 * m * (v.y as f64).powi(2)
        + 0.5 * m * (v.z as f64).powi(2);
    // ω in the principal frame: (R_body R_frame)ᵀ ω.
    let frame = rb.position().rotation * mp.principal_inertia_local_frame;
    let wl = frame.inverse() * w;
    let i = mp.principal_inertia();
    let rot = 0.5
        * ((i.x as f64) * (wl.x as f64).powi(2)
            + (i.y as f64) * (wl.y as f64).powi(2)
            + (i.z as f64) * (wl.z as f64).powi(2));
    lin + rot
}

/// Kinetic plus gravitational energy of every dynamic body of `world`, J (height from `z = 0`).
pub fn mechanical_energy_j(world: &PhysicsWorld) -> f64 {
    let g = world.gravity;
    world
        .bodies
        .iter()
        .filter(|(_, b)| b.is_dynamic())
        .map(|(_, b)| {
            let c = b.center_of_mass();
            let pe = -(b.mass() as f64)
                * ((g.x as f64) * (c.x as f64)
                    + (g.y as f64) * (c.y as f64)
                    + (g.z as f64) * (c.z as f64));
            kinetic_energy_j(b) + pe
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::prelude::*;

    /// A rod of the tail's shape (along its body `y`) spinning about its body `x` at 92 rad/s,
    /// turned `k` ways: the spin axis tilted out of the ground plane and the rod at angle
    /// `0.37 k` about it, as a tail turns on a tilted robot.
    fn spinning_rod(k: usize) -> RigidBody {
        let a = k as f32 * 0.37;
        let tilt = Rotation::from_scaled_axis(Vector::new(0.1, 0.17, 0.6));
        let rotation = tilt * Rotation::from_scaled_axis(Vector::X * a);
        let mut rb = RigidBodyBuilder::dynamic()
            .rotation(rotation.to_scaled_axis())
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                0.2,
                Vector::new(6e-3, 2.25e-7, 6e-3),
            ))
            .build();
        rb.recompute_mass_properties_from_colliders(&ColliderSet::new());
        rb.set_angvel(rotation * Vector::X * 92.0, true);
        rb
    }

    #[test]
    fn kinetic_energy_of_a_thin_rod_is_half_i_omega_squared() {
        for k in 0..36 {
            let rb = spinning_rod(k);
            let want = 0.5 * 6e-3 * 92.0f64.powi(2);
            let got = kinetic_energy_j(&rb);
            assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
        }
    }

    /// Upstream: rapier 0.36's own `kinetic_energy` of the same rod is wrong by more than the
    /// energy itself at some headings (negative, or twice it). When this fails, rapier is fixed:
    /// use its `kinetic_energy` again.
    #[test]
    fn rapier_kinetic_energy_of_a_thin_rod_can_be_wrong() {
        let want = 0.5 * 6e-3 * 92.0f64.powi(2);
        let worst = (0..36)
            .map(|k| (spinning_rod(k).kinetic_energy() as f64 - want).abs())
            .fold(0.0, f64::max);
        eprintln!("rapier 0.36 kinetic_energy: worst error {worst:.3} J of {want:.3} J");
        assert!(
            worst > 0.5 * want,
            "rapier's worst error {worst} J of {want} J"
        );
    }
}
