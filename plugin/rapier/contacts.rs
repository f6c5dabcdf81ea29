//! Exact contacts for small robots: what rapier 0.36's defaults get wrong, and the settings
//! that make a foot roll.
//!
//! # Why
//!
//! Two defaults of rapier 0.36 are wrong for a robot that balances on a small foot.
//!
//! - **Recycled contacts freeze the lever arms.** rapier *recycles* a contact pair
//!   (`IntegrationParameters::contact_recycling`, on by default): while the two colliders'
//!   relative pose has drifted less than `normalized_contact_recycle_distance · length_unit`
//!   (0.05 m) and neither body has turned more than `acos 0.98` (11.5°), it keeps the solver's
//!   lever arms (contact point minus centre of mass, world frame) *frozen*. The normal force then
//!   acts through a point that no longer is the contact: the two-tail monopod (an 8 cm robot on
//!   a 1 mm ball) stood still at 3.79° of tilt in Bevy instead of upright. Test
//!   `upstream_rapier_recycled_contacts_rest_off_equilibrium` shows it on a weighted ball (a
//!   roly-poly) held by a constant torque.
//! - **Soft contacts let a small foot pivot.** The default softness (30 Hz, 60 Hz against a fixed
//!   body, damping ratio 10) lets a 1 mm ball sink most of its radius, and the push-out impulse,
//!   8 cm below the centre of mass, turns the robot about its centre of mass: the ball pivots
//!   about its own centre instead of rolling (the foot moves `r sin θ` = 0.5 mm from 30°, where
//!   rolling gives `r (θ − sin θ)` = 0.024 mm). Test
//!   `upstream_rapier_friction_after_the_push_out_pivots_the_ball` (tests/two_axis.rs) shows it.
//!   Solving friction in the push-out pass as well (`friction_in_bias_pass`) also stops the
//!   pivot, but under pushes it pumps the knife edge's sideways roll until it falls (rapier's
//!   own warning about that flag); stiff contacts do not.
//!
//! # What
//!
//! [`ContactSettings::EXACT`] turns recycling off, makes both contact softness sets 1000 Hz at
//! damping ratio 10, and runs four Gauss–Seidel sweeps per solver iteration. The URDF loader's
//! worlds use it ([`crate::urdf::LoadOptions::contact`]), and so do the Bevy worlds a URDF robot
//! is spawned into (`bevy_aerotail::UrdfSpawnOptions::exact_contacts`), so a
//! crate that depends on this one gets it without asking. These are world settings: every body
//! of that world gets the stiffer contacts (for a game scene, still stable at 1/60 s: the rigs
//! below roll within 0.6 % there).
//!
//! Measured (`cargo run --release --example contact_table`): the two-tail robot's ball slides
//! 0.003 mm at its contact and its foot moves 0.032 mm from 30° (rolling: 0.024); the knife
//! edge travels 1.004 times pure rolling `r Δθ` with no steady sideways roll; a rolling ball and
//! cylinder keep `x = r φ` within 0.2 % at 1 ms and 0.6 % at 1/60 s; the roly-poly rests within
//! 0.001° of `T = m g d sin ψ`. The cost is a narrow-phase update per pair and step, and the
//! extra sweeps.
//!
//! Not a contact matter, but seen with these rigs: rapier turns a body in its solver by
//! `2 atan(|ω| dt / 2)` per sub-step, not `|ω| dt` (test
//! `upstream_rapier_turns_two_atan_half_omega_dt_per_step`), so a ball that turns near a
//! radian per step under-rolls; keep `ω dt` small.

use rapier3d::dynamics::{IntegrationParameters, SpringCoefficients};
use rapier3d::parry::shape::Shape;
use rapier3d::prelude::{ColliderHandle, PhysicsWorld, Pose, Vector};

pub mod rigs;

/// How rapier's contacts are set up for a world: what [`exact_contacts`] writes into its
/// [`IntegrationParameters`]. [`ContactSettings::EXACT`] is the default; [`ContactSettings::RAPIER`]
/// is rapier 0.36's own, kept so that the upstream behaviour can be measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSettings {
    /// rapier's contact recycling (`IntegrationParameters::contact_recycling`).
    pub recycling: bool,
    /// Friction solved in the biased pass too (`IntegrationParameters::friction_in_bias_pass`).
    pub friction_in_bias_pass: bool,
    /// Natural frequency of the contact's softness, Hz, for both the dynamic and the static set
    /// (`contact_softness`, `static_contact_softness`); `None` keeps rapier's (30 and 60 Hz).
    pub stiffness_hz: Option<f32>,
    /// Damping ratio of the contact's softness (with `stiffness_hz`).
    pub damping_ratio: f32,
    /// Gauss–Seidel sweeps over the constraints in each solver iteration
    /// (`IntegrationParameters::num_internal_pgs_iterations`; rapier's default is 1).
    pub pgs_iterations: usize,
}

impl ContactSettings {
    /// Exact lever arms, friction wherever the normal impulse acts, stiff contacts.
    pub const EXACT: Self = Self {
        recycling: false,
        friction_in_bias_pass: false,
        stiffness_hz: Some(1000.0),
        damping_ratio: 10.0,
        pgs_iterations: 4,
    };
    /// rapier 0.36's defaults.
    pub const RAPIER: Self = Self {
        recycling: true,
        friction_in_bias_pass: false,
        stiffness_hz: None,
        damping_ratio: 10.0,
        pgs_iterations: 1,
    };

    /// Writes these settings into `parameters`.
    pub fn apply(&self, parameters: &mut IntegrationParameters) {
        parameters.contact_recycling = self.recycling;
        parameters.friction_in_bias_pass = self.friction_in_bias_pass;
        parameters.num_internal_pgs_iterations = self.pgs_iterations;
        match self.stiffness_hz {
            Some(hz) => {
                let s = SpringCoefficients::new(hz, self.damping_ratio);
                parameters.contact_softness = s;
                parameters.static_contact_softness = s;
            }
            None => {
                parameters.contact_softness = SpringCoefficients::contact_defaults();
                parameters.static_contact_softness = SpringCoefficients::contact_static_defaults();
            }
        }
    }
}

impl Default for ContactSettings {
    fn default() -> Self {
        Self::EXACT
    }
}

/// Makes every contact exact (see the [module docs](self)): [`ContactSettings::EXACT`].
pub fn exact_contacts(parameters: &mut IntegrationParameters) {
    ContactSettings::EXACT.apply(parameters);
}

/// The forces of one contact pair in the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairForces {
    /// Total normal force, N (the normal impulses over `dt`).
    pub normal_force_n: f64,
    /// Friction force, N: the magnitude of each manifold's tangent impulse over `dt`, summed.
    pub friction_force_n: f64,
    /// Contact points that carried a normal impulse.
    pub points: usize,
}

impl PairForces {
    /// Friction over normal force (0 without contact).
    pub fn friction_ratio(&self) -> f64 {
        if self.normal_force_n > 0.0 {
            self.friction_force_n / self.normal_force_n
        } else {
            0.0
        }
    }
}

/// The forces between colliders `a` and `b` in the last step of length `dt_s` (zero when they
/// do not touch).
pub fn pair_forces(
    world: &PhysicsWorld,
    a: ColliderHandle,
    b: ColliderHandle,
    dt_s: f64,
) -> PairForces {
    let mut out = PairForces::default();
    let Some(pair) = world.narrow_phase.contact_pair(a, b) else {
        return out;
    };
    for m in pair.manifolds() {
        let mut t = [0.0f64; 2];
        for pt in &m.points {
            let n = pt.data.impulse as f64;
            out.normal_force_n += n / dt_s;
            out.points += usize::from(n > 0.0);
            t[0] += pt.data.tangent_impulse[0] as f64;
            t[1] += pt.data.tangent_impulse[1] as f64;
        }
        out.friction_force_n += t[0].hypot(t[1]) / dt_s;
    }
    out
}

/// The lowest point of a collider's shape (its support point along `−z`; for a compound, the
/// lowest of its parts'), world; the collider's origin for a shape without a support map.
pub fn lowest_point(world: &PhysicsWorld, collider: ColliderHandle) -> Vector {
    let c = &world.colliders[collider];
    support_point(c.shape(), c.position(), -Vector::Z)
}

/// The point of `shape` at `pose` furthest along `dir` (its support point; for a compound, the
/// furthest of its parts'), world; `pose`'s origin for a shape without a support map.
pub fn support_point(shape: &dyn Shape, pose: &Pose, dir: Vector) -> Vector {
    let further = |a: Vector, b: Vector| if b.dot(dir) > a.dot(dir) { b } else { a };
    match (shape.as_compound(), shape.as_support_map()) {
        (Some(compound), _) => compound
            .shapes()
            .iter()
            .filter_map(|(p, s)| {
                s.as_support_map()
                    .map(|m| m.support_point(&(*pose * *p), dir))
            })
            .reduce(further)
            .unwrap_or(pose.translation),
        (None, Some(m)) => m.support_point(pose, dir),
        (None, None) => pose.translation,
    }
}

#[cfg(test)]
mod tests {
    use super::rigs::{rolling, roly_poly_rest_deg, Roller};
    use super::*;
    use rapier3d::prelude::*;

    /// Rolling without slipping: a ball (`I = 2/5 m r²`) and a cylinder on its side
    /// (`I = 1/2 m r²`), driven by the torque whose rolling needs 10 % of `μ N`, keep the contact
    /// point still: `x − x₀ − r φ = 0`. Under 1 % of the distance rolled, for a 1 cm roller at
    /// 1 ms and a 10 cm one at 1/60 s (rapier's linearised rotation keeps `ω dt` small there).
    #[test]
    fn rolling_without_slipping_x_equals_r_phi() {
        for roller in [Roller::Ball, Roller::Cylinder] {
            for (radius, dt) in [(0.01, 1e-3), (0.1, 1.0 / 60.0)] {
                for iterations in [1, 4] {
                    let r = rolling(
                        roller,
                        radius,
                        1.0,
                        dt,
                        iterations,
                        &ContactSettings::EXACT,
                        1.0,
                    );
                    assert!((r.friction_ratio - 0.1).abs() < 1e-6);
                    assert!(r.rolled_m > 0.4, "{roller:?} {radius} m at {dt} s: {r:?}");
                    assert!(
                        r.slip_fraction() < 0.01,
                        "{roller:?} {radius} m at {dt} s, {iterations} it: {r:?}"
                    );
                }
            }
        }
    }

    /// The roly-poly (a ball weighted below its centre, a constant torque) rests where
    /// `T = m g d sin ψ`, within 0.05°.
    #[test]
    fn exact_contacts_rest_at_the_static_equilibrium() {
        for target in [5.0, 10.0, 20.0] {
            for iterations in [1, 4] {
                let rest = roly_poly_rest_deg(&ContactSettings::EXACT, iterations, target);
                assert!((rest - target).abs() < 0.05, "{rest}° for {target}°");
            }
        }
    }

    /// The upstream behaviour [`ContactSettings::EXACT`] works around: with rapier 0.36's
    /// default contact recycling the roly-poly rests away from its equilibrium, on a stale lever
    /// arm. When this test fails, upstream is fixed (or its thresholds became relative).
    #[test]
    fn upstream_rapier_recycled_contacts_rest_off_equilibrium() {
        let off: Vec<f64> = [5.0, 10.0, 20.0]
            .iter()
            .map(|&t| (roly_poly_rest_deg(&ContactSettings::RAPIER, 1, t) - t).abs())
            .collect();
        println!("recycled contacts rest off by {off:?} degrees");
        assert!(off.iter().any(|&e| e > 0.5), "{off:?}");
    }

    /// Upstream, and not a contact matter: a body in rapier 0.36's constraint solver (here, a
    /// ball spinning about the vertical on a frictionless ground) turns by
    /// `normalize((1, ω dt/2) q)` per sub-step, that is `2 atan(|ω| dt / 2)` per step of one
    /// sub-step instead of `|ω| dt`
    /// (3 % short at `ω dt = 0.6`, 16 % at 1.6). A ball rolling at `ω dt` near 1 rad per step
    /// slips by that much: keep `ω dt` small (the rigs do). When this fails, rapier integrates
    /// rotations exactly.
    #[test]
    fn upstream_rapier_turns_two_atan_half_omega_dt_per_step() {
        let mut world = PhysicsWorld::new();
        world.integration_parameters.dt = 1.0 / 60.0;
        // One sub-step: with n, each turns 2 atan(|ω| dt / 2n).
        world.integration_parameters.num_solver_iterations = 1;
        exact_contacts(&mut world.integration_parameters);
        world.colliders.insert(
            ColliderBuilder::cuboid(1.0, 1.0, 0.05)
                .translation(Vector::new(0.0, 0.0, -0.05))
                .friction(0.0),
        );
        let w = 60.0f32; // one radian per step
        let b = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, 0.0, 0.1))
                .angvel(Vector::new(0.0, 0.0, w))
                .allow_fast_rotation(true)
                .can_sleep(false),
        );
        world.colliders.insert_with_parent(
            ColliderBuilder::ball(0.1).friction(0.0),
            b,
            &mut world.bodies,
        );
        let heading = |world: &PhysicsWorld| {
            let x = world.bodies[b].position().rotation * Vector::X;
            (x.y as f64).atan2(x.x as f64)
        };
        world.step();
        let before = heading(&world);
        world.step();
        let turned = heading(&world) - before;
        let linearised = 2.0 * (0.5f64).atan();
        println!("turned {turned} rad per step at ω dt = 1; 2 atan(1/2) = {linearised}");
        assert!((turned - linearised).abs() < 1e-4, "{turned}");
    }

    /// The settings write what they say into rapier's parameters.
    #[test]
    fn settings_apply_to_integration_parameters() {
        let mut p = IntegrationParameters::default();
        exact_contacts(&mut p);
        assert!(!p.contact_recycling && !p.friction_in_bias_pass);
        assert_eq!(p.contact_softness.natural_frequency, 1000.0);
        assert_eq!(p.static_contact_softness.damping_ratio, 10.0);
        assert_eq!(p.num_internal_pgs_iterations, 4);
        ContactSettings::RAPIER.apply(&mut p);
        assert_eq!(p, IntegrationParameters::default());
    }
}
