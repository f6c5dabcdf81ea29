//! Thin rods in rapier's multibody: a floor on a link's smallest principal moment.
//!
//! # The upstream behaviour
//!
//! rapier 0.36's multibody builds its joint-space mass matrix (`Multibody::update_mass_matrix`)
//! and gyroscopic forces (`update_acceleration`) from each link's world inertia
//! `RigidBodyMassProps::effective_angular_inertia()`. That is not `R diag(I) Rᵀ`: it is the f32
//! cofactor inverse of the world *inverse* inertia `R diag(1/I) Rᵀ`. For a thin rod (an
//! AeroTail: 0.2 kg, 0.3 m half length, principal moments `2.25e-7, 6e-3, 6e-3` kg·m², a ratio
//! of 3.75e-5) the inverse's entries are about 4.4e6 where its small eigenvalue is 167, and the
//! cofactor determinant cancels away every digit. Once the rod's axes are oblique to the world's
//! (any tail on a tilted or turned robot), rapier's inertia of the rod is garbage: over 36 000
//! headings about an oblique spin axis it is off by up to 7.4 kg·m² about that axis (1 200 times
//! the true 6e-3) and has an eigenvalue down to −7.4 kg·m² (test
//! `rapier_angular_inertia_of_a_thin_rod_is_indefinite`). With the rod's axes on the world's the
//! inverse is exact, which is why untilted tests pass.
//!
//! The smallest reproduction (test `rapier_multibody_with_a_spinning_thin_rod_blows_up`): a
//! free-floating 13.74 kg body (inertia `0.1, 0.3, 0.35` kg·m²) and the rod on a revolute
//! multibody joint whose axis is oblique, spun by `±14 N·m` (on the rod, the opposite on the
//! body) reversed at `±100 rad/s`, `dt` = 1 ms:
//! - on 5.8 to 7.5 % of the rod's angles the 7×7 mass matrix is indefinite (`inv_augmented_mass`
//!   has eigenvalues down to −800 where the true ones are positive, the largest 174). A step
//!   there accelerates the wrong way, and contacts, solved against that inverse, amplify it, more
//!   so with more solver iterations;
//! - standing on four 2 cm balls under gravity, 7 of 8 oblique axes blow up within 10 s at 4
//!   iterations (the first at 0.1 s); in the same scene 6 of 8 at 8 iterations, 2 of 8 at 1, and
//!   as often at dt 0.5 and 2 ms; in zero gravity without contact 2 of 8 in 10 s, 8 of 8 in 30 s;
//! - needed: a free root (a fixed root never blew up), a spinning rod, an oblique axis, and a
//!   moment ratio below about 8e-5 (axial `5e-7` kg·m²: 0 of 16 axes blew up; `4e-7`: 5 of 16).
//!   Not needed: contact, gravity, the body's mass (1 to 50 kg all blow up; a larger body inertia
//!   makes it rarer), the speed (30 to 200 rad/s), the torque pattern (reversing, or spin up and
//!   hold), `allow_fast_rotation` (no change);
//! - before it blows up the physics is already wrong: on a *fixed* base a constant torque spins
//!   the rod up off `τ t / I` by 5 to 97 % (worst over 43 ms, per axis; test
//!   `rapier_thin_rod_spins_up_wrong_on_a_fixed_base`), a free body's angular momentum drifts by
//!   0.7 to 2.8 times the tail's spin momentum in 2 s, and Unitree A1's run at 2 ms, which
//!   "works", has its tail's speed off by up to 7.9 rad/s of 92.
//!
//! A1 with its grafted tail (`tests/balance_any_robot.rs`) blows up at 1 ms after 3.67 s with 4
//! iterations and 0.10 s with 8, and at 0.5 ms after 0.39 s.
//!
//! # The workaround
//!
//! [`floor_multibody_inertias`] (or [`floor_body_inertia`] on one body) raises every principal
//! moment of a multibody link to at least `min_ratio` times its largest, in the same principal
//! frame, mass and centre kept ([`floored_inertia`]). rapier's inertia error scales as
//! `7e-9 / r²` of the largest moment for a moment ratio `r`: at the default
//! [`DEFAULT_MIN_INERTIA_RATIO`] (1e-2) it is 7e-5 (6.8e-5 measured over 36 000 headings;
//! 9e-3 at 1e-3), and the floored reproduction stays calm (0 of 32 axes in 10 s at 1, 2, 4, 8
//! and 16 iterations, dt 0.5 to 2 ms, with or without contact; A1 at 1 ms for 5 s at 1 to 16
//! iterations, 20 s at 8, and at 0.5 ms).
//!
//! What it changes: the rod gains `Δ = r I_max − I_min` (6e-5 kg·m² for the tail: the axial
//! moment of a 2.4 cm thick rod of the same mass) about its long axis only. Its moment about the
//! spin axis, and so the tail's own dynamics, are unchanged: the fixed-base spin-up matches
//! `τ t / I` to 1e-5. The body's rotational inertia gains at most `Δ` across the spin axis (6e-4
//! of a 0.1 kg·m² body); a free tumbling body's angular momentum moves by `Δ x xᵀ ω`, 2.5e-4 of
//! the tail's spin momentum (below its bound `Δ max|ω_body|`), beside the integrator's own
//! drift of 1.2 to 1.8e-3 in 2 s. On A1 the tilt trajectories at floors 1e-3 to 0.1 agree to
//! 4e-4° RMS over 5 s from 10°.
//!
//! The floor is a numerical device: models built from the true mass properties (the balance
//! law's, from [`LoadedRobot::masses`](crate::urdf::LoadedRobot)) should keep them. A
//! [`TrueMassProperties::sync`](crate::rapier::TrueMassProperties::sync) that finds a floored
//! body changed puts its unfloored values back: floor after any sync.

use rapier3d::glamx::{DMat3, DVec3};
use rapier3d::prelude::{ColliderSet, PhysicsWorld, RigidBodyHandle, RigidBodySet};

use crate::rapier::inertia::{set_body_mass_properties, BodyMassProperties, InertiaError};

/// The default floor on a multibody link's smallest principal moment, as a fraction of its
/// largest: rapier's world inertia then errs by at most 7e-5 of the largest moment (see the
/// [module docs](self)).
pub const DEFAULT_MIN_INERTIA_RATIO: f64 = 1e-2;

/// A moment this fraction or less below the floor counts as on it: rapier keeps the floored
/// moments in f32, so a floor read back is up to 1e-7 below itself.
const FLOOR_TOLERANCE: f64 = 1e-4;

/// What [`floor_body_inertia`] did to one body: its principal moments, ascending, kg·m².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertiaFloor {
    /// The body.
    pub body: RigidBodyHandle,
    /// Its principal moments before the floor.
    pub moments_before_kg_m2: [f64; 3],
    /// Its principal moments after, in the same principal frame.
    pub moments_after_kg_m2: [f64; 3],
}

impl InertiaFloor {
    /// The largest increase of a principal moment, kg·m² (`Δ` of the [module docs](self)).
    pub fn added_kg_m2(&self) -> f64 {
        (0..3)
            .map(|k| self.moments_after_kg_m2[k] - self.moments_before_kg_m2[k])
            .fold(0.0, f64::max)
    }
}

fn check_ratio(min_ratio: f64) {
    assert!(
        (0.0..=1.0).contains(&min_ratio),
        "min_ratio {min_ratio}: expected a fraction of the largest principal moment in [0, 1]"
    );
}

/// `props` with every principal moment raised to at least `min_ratio` times the largest, in
/// the same principal frame: `Q diag(max(λᵢ, r λ₃)) Qᵀ`, mass and centre unchanged. Returned
/// unchanged (bit for bit) when no moment is below the floor by more than 1e-4 of it. Raising
/// moments keeps the triangle inequality, so the result is a physical body (a thicker rod).
///
/// # Panics
/// If `min_ratio` is not in `[0, 1]`.
pub fn floored_inertia(props: &BodyMassProperties, min_ratio: f64) -> BodyMassProperties {
    check_ratio(min_ratio);
    let (moments, frame) = props.principal();
    let floor = min_ratio * moments[2];
    let on_or_above = |m: f64| m >= floor * (1.0 - FLOOR_TOLERANCE);
    if floor.is_nan() || floor <= 0.0 || moments.iter().all(|&m| on_or_above(m)) {
        return *props;
    }
    let raised = DVec3::from_array(moments.map(|m| m.max(floor)));
    let q = DMat3::from_quat(frame);
    BodyMassProperties {
        inertia_com_local_kg_m2: q * DMat3::from_diagonal(raised) * q.transpose(),
        ..*props
    }
}

/// Floors the principal moments of the mass properties rapier holds for `body` (its own and its
/// colliders', summed now as rapier would at the next step, [`BodyMassProperties::of_body`]) at
/// `min_ratio` times the largest ([`floored_inertia`]). The total is handed back through
/// [`set_body_mass_properties`], the body's colliders made massless first (their mass is in the
/// total already, so it is counted once). Returns `None`, changing nothing else, when no moment
/// is below the floor.
///
/// # Panics
/// If `min_ratio` is not in `[0, 1]`.
pub fn floor_body_inertia(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    body: RigidBodyHandle,
    min_ratio: f64,
) -> Result<Option<InertiaFloor>, InertiaError> {
    check_ratio(min_ratio);
    let rb = bodies.get_mut(body).ok_or(InertiaError::NoBody(body))?;
    // rapier sums a new body's mass properties at its first step: make them current.
    rb.recompute_mass_properties_from_colliders(colliders);
    let rb = &bodies[body];
    let total = BodyMassProperties::of_body(rb);
    let floored = floored_inertia(&total, min_ratio);
    if floored == total {
        return Ok(None);
    }
    for &c in rb.colliders() {
        if let Some(co) = colliders.get_mut(c) {
            co.set_mass_properties(nalgebra::zero());
        }
    }
    set_body_mass_properties(bodies, colliders, body, &floored)?;
    Ok(Some(InertiaFloor {
        body,
        moments_before_kg_m2: total.principal().0,
        moments_after_kg_m2: floored.principal().0,
    }))
}

/// [`floor_body_inertia`] on every dynamic link of every multibody of `world` (a loaded robot's
/// `robot.world`), the workaround of the [module docs](self). Call once after loading (and after
/// any [`TrueMassProperties::sync`](crate::rapier::TrueMassProperties::sync)); returns the
/// bodies it changed.
///
/// # Panics
/// If `min_ratio` is not in `[0, 1]`.
pub fn floor_multibody_inertias(
    world: &mut PhysicsWorld,
    min_ratio: f64,
) -> Result<Vec<InertiaFloor>, InertiaError> {
    check_ratio(min_ratio);
    let links: Vec<RigidBodyHandle> = world
        .multibody_joints
        .multibodies()
        .flat_map(|mb| mb.links().map(|l| l.rigid_body_handle()))
        .filter(|&h| world.bodies.get(h).is_some_and(|b| b.is_dynamic()))
        .collect();
    let mut changed = Vec::new();
    for h in links {
        if let Some(f) = floor_body_inertia(&mut world.bodies, &mut world.colliders, h, min_ratio)?
        {
            changed.push(f);
        }
    }
    Ok(changed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rapier::inertia::isometry_of;
    use crate::rapier::sync_multibody_link_velocities;
    use nalgebra::{Matrix3, Vector3};
    use rapier3d::prelude::*;

    /// The tail rod: 0.2 kg, long axis along its `x`, spun about its `y`.
    const ROD_MASS: f32 = 0.2;
    const ROD_AXIAL: f32 = 2.25e-7;
    const ROD_SPIN: f32 = 6e-3;
    /// The body: A1's mass, a quadruped's inertia.
    const BODY_MASS: f32 = 13.74;
    const BODY_INERTIA: [f32; 3] = [0.1, 0.3, 0.35];
    /// The motor: ±14 N·m, reversed at ±100 rad/s.
    const TAU: f32 = 14.0;
    const W_MAX: f32 = 100.0;

    /// The `k`-th oblique turn: the hinge axis (and the rod's axes) off the world's.
    fn oblique(k: usize) -> Rotation {
        Rotation::from_scaled_axis(Vector::new(0.1, 0.17, 0.6) * (1.0 + 0.37 * k as f32))
    }

    fn v64(x: Vector) -> Vector3<f64> {
        Vector3::new(x.x as f64, x.y as f64, x.z as f64)
    }

    #[derive(Clone, Copy)]
    struct Setup {
        /// Free-floating root (else fixed).
        free: bool,
        /// Gravity, a ground and four 2 cm ball feet under the body (else zero gravity).
        ground: bool,
        iterations: usize,
        /// Which oblique hinge axis ([`oblique`]).
        axis: usize,
        /// [`floor_multibody_inertias`] at this ratio after building.
        floor: Option<f64>,
    }

    impl Setup {
        fn new(axis: usize) -> Self {
            Self {
                free: true,
                ground: false,
                iterations: 4,
                axis,
                floor: None,
            }
        }
    }

    struct Scene {
        world: PhysicsWorld,
        body: RigidBodyHandle,
        rod: RigidBodyHandle,
        joint: MultibodyJointHandle,
        /// The hinge axis in the body's frame.
        axis_local: Vector,
    }

    impl Scene {
        /// The body (centre 0.32 m up) and the rod on a hinge along `oblique(axis) y`, 0.3 m
        /// behind and 0.08 m above the body's centre, through the rod's centre; no joint damping.
        fn new(s: Setup) -> Self {
            let turn = oblique(s.axis);
            let mut world = PhysicsWorld::new();
            world.gravity = if s.ground {
                Vector::new(0.0, 0.0, -9.81)
            } else {
                Vector::ZERO
            };
            world.integration_parameters.dt = 1e-3;
            world.integration_parameters.num_solver_iterations = s.iterations;
            let root = if s.free {
                RigidBodyBuilder::dynamic()
            } else {
                RigidBodyBuilder::fixed()
            };
            let body = world.bodies.insert(
                root.translation(Vector::new(0.0, 0.0, 0.32))
                    .additional_mass_properties(MassProperties::new(
                        Vector::ZERO,
                        BODY_MASS,
                        Vector::from(BODY_INERTIA),
                    ))
                    .can_sleep(false),
            );
            let rod = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .additional_mass_properties(MassProperties::new(
                        Vector::ZERO,
                        ROD_MASS,
                        Vector::new(ROD_AXIAL, ROD_SPIN, ROD_SPIN),
                    ))
                    .can_sleep(false)
                    .allow_fast_rotation(true),
            );
            if s.ground {
                let ground = world.bodies.insert(RigidBodyBuilder::fixed());
                world.colliders.insert_with_parent(
                    ColliderBuilder::cuboid(5.0, 5.0, 0.05)
                        .translation(Vector::new(0.0, 0.0, -0.05)),
                    ground,
                    &mut world.bodies,
                );
                for (x, y) in [(0.2, 0.13), (-0.2, -0.13), (0.2, -0.13), (-0.2, 0.13)] {
                    world.colliders.insert_with_parent(
                        ColliderBuilder::ball(0.02)
                            .density(0.0)
                            .translation(Vector::new(x, y, -0.3)),
                        body,
                        &mut world.bodies,
                    );
                }
            }
            let axis_local = turn * Vector::Y;
            let hinge = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_axis1(axis_local)
                .local_axis2(Vector::Y)
                .local_anchor1(Vector::new(-0.3, 0.0, 0.08))
                .local_anchor2(Vector::ZERO);
            let joint = world
                .multibody_joints
                .insert(body, rod, hinge, true)
                .expect("hinge");
            let (mb, _) = world.multibody_joints.get_mut(joint).expect("multibody");
            mb.damping_mut().fill(0.0);
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
            if let Some(r) = s.floor {
                let changed = floor_multibody_inertias(&mut world, r).expect("floor");
                assert_eq!(changed.len(), 1, "only the rod is below the floor");
                assert_eq!(changed[0].body, rod);
            }
            Self {
                world,
                body,
                rod,
                joint,
                axis_local,
            }
        }

        /// The hinge's speed, rad/s.
        fn hinge_speed(&self) -> f32 {
            let (mb, link) = self.world.multibody_joints.get(self.joint).expect("joint");
            mb.joint_velocity(mb.link(link).expect("link"))[0]
        }

        /// `+τ a` on the rod, `−τ a` on the body, then a step.
        fn step_with_torque(&mut self, tau: f32) {
            let a = self.world.bodies[self.body].position().rotation * self.axis_local;
            let rod = &mut self.world.bodies[self.rod];
            rod.reset_torques(true);
            rod.add_torque(tau * a, true);
            let body = &mut self.world.bodies[self.body];
            body.reset_torques(true);
            body.add_torque(-tau * a, true);
            self.world.step();
            sync_multibody_link_velocities(&mut self.world.bodies, &self.world.multibody_joints);
        }

        /// Left physics: a non-finite velocity, the body turning faster than 50 rad/s, the rod
        /// faster than 300 rad/s or a body faster than 20 m/s.
        fn blown(&self) -> bool {
            let (b, r) = (&self.world.bodies[self.body], &self.world.bodies[self.rod]);
            let finite = [b.angvel(), r.angvel(), b.linvel(), r.linvel()]
                .iter()
                .all(|x| x.is_finite());
            !finite
                || b.angvel().length() > 50.0
                || r.angvel().length() > 3.0 * W_MAX
                || b.linvel().length() > 20.0
                || r.linvel().length() > 20.0
        }

        /// The motor reversing between ±`W_MAX` for `steps` steps; the step that blew up.
        fn run_reversing(&mut self, steps: usize) -> Option<usize> {
            let mut sign = 1.0;
            for step in 0..steps {
                let w = self.hinge_speed();
                if w > W_MAX {
                    sign = -1.0;
                } else if w < -W_MAX {
                    sign = 1.0;
                }
                self.step_with_torque(sign * TAU);
                if self.blown() {
                    return Some(step);
                }
            }
            None
        }
    }

    /// Blow-ups of the reversing spin over `secs` for the oblique axes `0..8`.
    fn blow_ups(setup: impl Fn(usize) -> Setup, secs: f64) -> Vec<Option<usize>> {
        (0..8)
            .map(|k| Scene::new(setup(k)).run_reversing((secs * 1e3) as usize))
            .collect()
    }

    /// A rod's world inertia as rapier's multibody uses it, and the truth `R diag(I) Rᵀ`, at
    /// 36 000 headings about `oblique(0) y`: the worst `|aᵀ(I_rapier − I)a| / I_spin` and the
    /// smallest eigenvalue of rapier's.
    fn rapier_rod_inertia_error(axial: f32) -> (f64, f64) {
        let n = 36_000;
        let (mut worst, mut smallest) = (0.0f64, f64::INFINITY);
        for k in 0..n {
            let angle = k as f32 * std::f32::consts::TAU / n as f32;
            let rotation = oblique(0) * Rotation::from_scaled_axis(Vector::Y * angle);
            let mut rb = RigidBodyBuilder::dynamic()
                .rotation(rotation.to_scaled_axis())
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    ROD_MASS,
                    Vector::new(axial, ROD_SPIN, ROD_SPIN),
                ))
                .build();
            rb.recompute_mass_properties_from_colliders(&ColliderSet::new());
            let s = rb.mass_properties().effective_angular_inertia();
            #[rustfmt::skip]
            let got = Matrix3::new(
                s.m11 as f64, s.m12 as f64, s.m13 as f64,
                s.m12 as f64, s.m22 as f64, s.m23 as f64,
                s.m13 as f64, s.m23 as f64, s.m33 as f64,
            );
            let r = *isometry_of(rb.position())
                .rotation
                .to_rotation_matrix()
                .matrix();
            let truth =
                r * Matrix3::from_diagonal(&Vector3::new(
                    axial as f64,
                    ROD_SPIN as f64,
                    ROD_SPIN as f64,
                )) * r.transpose();
            let a = r.column(1).into_owned();
            worst = worst.max((a.dot(&((got - truth) * a))).abs() / ROD_SPIN as f64);
            smallest = smallest.min(got.symmetric_eigen().eigenvalues.min());
        }
        (worst, smallest)
    }

    /// Upstream, the mechanism: rapier 0.36's `effective_angular_inertia` of the tail rod (the
    /// f32 cofactor inverse of its world inverse inertia) at headings about an oblique spin axis
    /// is off about that axis by up to 1 200 times the true 6e-3 kg·m² and has negative
    /// eigenvalues (−7.4 kg·m²). When this fails, rapier is fixed: drop the floor.
    #[test]
    fn rapier_angular_inertia_of_a_thin_rod_is_indefinite() {
        let (worst, smallest) = rapier_rod_inertia_error(ROD_AXIAL);
        eprintln!(
            "rapier's world inertia of the rod: worst spin-axis error {worst:.3e} of the spin \
             moment, smallest eigenvalue {smallest:.3e} kg m^2"
        );
        assert!(worst > 100.0, "{worst}");
        assert!(smallest < 0.0, "{smallest}");
    }

    /// Upstream, the smallest reproduction: the free body and the oblique rod spun between ±100
    /// rad/s, at 1 ms and 4 iterations: standing on four balls, most of 8 axes blow up within
    /// 10 s (measured 7, the first at step 97); in zero gravity without contact some do
    /// (measured 2). When this fails, rapier is fixed: drop the floor.
    #[test]
    fn rapier_multibody_with_a_spinning_thin_rod_blows_up() {
        let standing = blow_ups(
            |k| Setup {
                ground: true,
                ..Setup::new(k)
            },
            10.0,
        );
        let floating = blow_ups(Setup::new, 10.0);
        eprintln!("blow-up steps, standing: {standing:?}; floating: {floating:?}");
        let count = |v: &[Option<usize>]| v.iter().filter(|s| s.is_some()).count();
        assert!(count(&standing) >= 4, "{standing:?}");
        assert!(count(&floating) >= 1, "{floating:?}");
    }

    /// The rod on a fixed base under a constant 14 N·m for 43 ms, at the six oblique axes: the
    /// worst relative error of the hinge speed against `τ t / I_spin` over the spin-up.
    fn fixed_base_spin_up_error(setup: impl Fn(usize) -> Setup) -> f64 {
        let mut worst = 0.0f64;
        for k in 0..6 {
            let mut scene = Scene::new(Setup {
                free: false,
                ..setup(k)
            });
            for step in 1..=43 {
                scene.step_with_torque(TAU);
                let want = TAU as f64 * step as f64 * 1e-3 / ROD_SPIN as f64;
                worst = worst.max((scene.hinge_speed() as f64 - want).abs() / want);
            }
        }
        worst
    }

    /// Upstream: on a fixed base (where it does not blow up) the thin rod spins up wrong, its
    /// speed off `τ t / I` by up to 97 % (measured). When this fails, rapier is fixed.
    #[test]
    fn rapier_thin_rod_spins_up_wrong_on_a_fixed_base() {
        let worst = fixed_base_spin_up_error(Setup::new);
        eprintln!("fixed-base spin-up of the thin rod: worst relative error {worst:.3e}");
        assert!(worst > 0.05, "{worst}");
    }

    fn rod_props(axial: f64) -> BodyMassProperties {
        BodyMassProperties::new(
            0.2,
            DVec3::new(0.01, -0.02, 0.03),
            DMat3::from_diagonal(DVec3::new(axial, 6e-3, 6e-3)),
        )
        .expect("plausible")
    }

    /// A turned rod: `Q diag(2.25e-7, 6e-3, 6e-3) Qᵀ` floored at 1e-2 is `Q diag(6e-5, 6e-3,
    /// 6e-3) Qᵀ`, mass and centre unchanged, still plausible.
    #[test]
    fn floored_inertia_raises_the_axial_moment_in_its_frame() {
        let q = rapier3d::glamx::DQuat::from_scaled_axis(DVec3::new(0.3, -0.7, 1.1));
        let m = DMat3::from_quat(q);
        let turned = |axial: f64| BodyMassProperties {
            inertia_com_local_kg_m2: m
                * DMat3::from_diagonal(DVec3::new(axial, 6e-3, 6e-3))
                * m.transpose(),
            ..rod_props(axial)
        };
        let got = floored_inertia(&turned(2.25e-7), 1e-2);
        let want = turned(6e-5);
        assert_eq!(got.mass_kg, want.mass_kg);
        assert_eq!(got.com_local_m, want.com_local_m);
        let err = (got.inertia_com_local_kg_m2 - want.inertia_com_local_kg_m2)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(err < 1e-15, "{err}");
        got.validate().expect("plausible");
        let (moments, _) = got.principal();
        assert!((moments[0] - 6e-5).abs() < 1e-15, "{moments:?}");
    }

    /// Above the floor, or at a zero ratio, nothing changes (bit for bit); at ratio 1 the
    /// inertia is the largest moment's sphere; a massless body stays massless.
    #[test]
    fn floored_inertia_leaves_bodies_above_the_floor_alone() {
        let thick = rod_props(1e-4);
        assert_eq!(floored_inertia(&thick, 1e-2), thick);
        let thin = rod_props(2.25e-7);
        assert_eq!(floored_inertia(&thin, 0.0), thin);
        assert_eq!(
            floored_inertia(&BodyMassProperties::ZERO, 1e-2),
            BodyMassProperties::ZERO
        );
        let sphere = floored_inertia(&thin, 1.0).inertia_com_local_kg_m2;
        let err = (sphere - DMat3::from_diagonal(DVec3::splat(6e-3)))
            .to_cols_array()
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(err < 1e-15, "{err}");
    }

    #[test]
    #[should_panic(expected = "min_ratio")]
    fn floored_inertia_refuses_a_ratio_above_one() {
        let _ = floored_inertia(&rod_props(2.25e-7), 1.5);
    }

    /// A thin rod made of a dense collider 10 cm off the body origin: the floor keeps rapier's
    /// mass and centre (counted once), raises its axial moment to 1e-2 of the largest, reports
    /// both, and a second call changes nothing.
    #[test]
    fn floor_body_inertia_keeps_mass_and_centre_and_counts_colliders_once() {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let h = bodies.insert(RigidBodyBuilder::dynamic());
        colliders.insert_with_parent(
            ColliderBuilder::cylinder(0.3, 0.0015)
                .rotation(Vector::new(0.0, 0.0, std::f32::consts::FRAC_PI_2))
                .density(47_157.0)
                .translation(Vector::new(0.0, 0.0, 0.1)),
            h,
            &mut bodies,
        );
        let before = BodyMassProperties::of_body(&bodies[h]);
        let (m0, _) = before.principal();
        assert!(m0[0] / m0[2] < 1e-4, "a thin rod: {m0:?}");
        let f = floor_body_inertia(&mut bodies, &mut colliders, h, 1e-2)
            .expect("floor")
            .expect("changed");
        let after = BodyMassProperties::of_body(&bodies[h]);
        let (m1, _) = after.principal();
        assert!((after.mass_kg / before.mass_kg - 1.0).abs() < 1e-6);
        assert!((after.com_local_m - before.com_local_m).length() < 1e-7);
        assert!((m1[0] / (1e-2 * m1[2]) - 1.0).abs() < 1e-5, "{m1:?}");
        assert!((m1[2] / m0[2] - 1.0).abs() < 1e-5, "{m1:?} {m0:?}");
        assert_eq!(f.moments_before_kg_m2, m0);
        assert!((f.added_kg_m2() - (1e-2 * m0[2] - m0[0])).abs() < 1e-9);
        assert_eq!(
            floor_body_inertia(&mut bodies, &mut colliders, h, 1e-2).expect("floor"),
            None
        );
    }

    /// The floor makes rapier's world inertia of the rod right: at 1e-2, within 2e-4 of the spin
    /// moment about the spin axis at every heading (measured 6.8e-5), positive definite.
    #[test]
    fn floored_rod_inertia_is_right_in_rapier() {
        let (worst, smallest) = rapier_rod_inertia_error(6e-5);
        eprintln!(
            "floored rod: worst spin-axis error {worst:.3e}, smallest eigenvalue {smallest:.3e}"
        );
        assert!(worst < 2e-4, "{worst}");
        assert!(smallest > 0.9 * 6e-5, "{smallest}");
    }

    /// On the free body and its rod, [`floor_multibody_inertias`] changes the rod only (the
    /// body's moments are 0.29 of its largest), to `6e-5` kg·m²; a second call changes nothing.
    #[test]
    fn floor_multibody_inertias_floors_the_rod_once() {
        let mut scene = Scene::new(Setup::new(0));
        let changed =
            floor_multibody_inertias(&mut scene.world, DEFAULT_MIN_INERTIA_RATIO).expect("floor");
        assert_eq!(changed.len(), 1);
        assert_eq!(changed[0].body, scene.rod);
        let after = changed[0].moments_after_kg_m2;
        assert!(
            (after[0] / (1e-2 * after[2]) - 1.0).abs() < 1e-6,
            "{after:?}"
        );
        assert!((changed[0].added_kg_m2() - (6e-5 - 2.25e-7)).abs() < 1e-9);
        let again =
            floor_multibody_inertias(&mut scene.world, DEFAULT_MIN_INERTIA_RATIO).expect("floor");
        assert!(again.is_empty(), "{again:?}");
    }

    /// Floored at the default, the rod on a fixed base spins up as `τ t / I_spin` to 3e-5
    /// (measured 1e-5; its axial moment does not enter).
    #[test]
    fn floored_rod_spins_up_as_the_closed_form_on_a_fixed_base() {
        let worst = fixed_base_spin_up_error(|k| Setup {
            floor: Some(DEFAULT_MIN_INERTIA_RATIO),
            ..Setup::new(k)
        });
        eprintln!("floored fixed-base spin-up: worst relative error {worst:.3e}");
        assert!(worst < 3e-5, "{worst}");
    }

    /// The free body in zero gravity, tumbling at (1, 0.5, 0.3) rad/s, the rod reversing between
    /// ±100 rad/s for 2 s: only internal torques act, so the angular momentum about the centre
    /// of mass keeps its start. Returns, relative to the tail's top spin momentum `I ω_max`, the
    /// largest drift of the momentum taken with the rod's true axial moment, the largest part of
    /// it that is the floor's own (`Δ x xᵀ ω_rod`), and that part's closed-form bound
    /// `Δ max|ω_body|` (`x·ω_rod = x·ω_body`: the rod's long axis `x` is square to the hinge).
    fn momentum_drift(axis: usize, floor: Option<f64>) -> (f64, f64, f64) {
        let mut scene = Scene::new(Setup {
            floor,
            ..Setup::new(axis)
        });
        let (body, rod) = (scene.body, scene.rod);
        let (mb, _) = scene
            .world
            .multibody_joints
            .get_mut(scene.joint)
            .expect("joint");
        let mut qd = mb.generalized_velocity_mut();
        qd[3] = 1.0;
        qd[4] = 0.5;
        qd[5] = 0.3;
        let simulated_axial = floor.map_or(ROD_AXIAL as f64, |r| r * ROD_SPIN as f64);
        let momentum = |world: &PhysicsWorld, rod_axial: f64| -> Vector3<f64> {
            let (mut m, mut mc) = (0.0, Vector3::zeros());
            for (_, b) in world.bodies.iter() {
                m += b.mass() as f64;
                mc += v64(b.center_of_mass()) * b.mass() as f64;
            }
            let c = mc / m;
            let body_i = BODY_INERTIA.map(|x| x as f64);
            let rod_i = [rod_axial, ROD_SPIN as f64, ROD_SPIN as f64];
            [(body, body_i), (rod, rod_i)]
                .iter()
                .map(|&(h, i)| {
                    let b = &world.bodies[h];
                    let r = *isometry_of(b.position())
                        .rotation
                        .to_rotation_matrix()
                        .matrix();
                    let inertia = r * Matrix3::from_diagonal(&Vector3::from(i)) * r.transpose();
                    (v64(b.center_of_mass()) - c).cross(&(v64(b.linvel()) * b.mass() as f64))
                        + inertia * v64(b.angvel())
                })
                .sum()
        };
        let spin = ROD_SPIN as f64 * W_MAX as f64;
        let (mut start, mut drift, mut share, mut turn) = (None, 0.0f64, 0.0f64, 0.0f64);
        let mut sign = 1.0;
        for _ in 0..2000 {
            let w = scene.hinge_speed();
            if w > W_MAX {
                sign = -1.0;
            } else if w < -W_MAX {
                sign = 1.0;
            }
            scene.step_with_torque(sign * TAU);
            assert!(!scene.blown(), "blew up");
            let truth = momentum(&scene.world, ROD_AXIAL as f64);
            let l0 = *start.get_or_insert(truth);
            drift = drift.max((truth - l0).norm() / spin);
            share = share.max((momentum(&scene.world, simulated_axial) - truth).norm() / spin);
            turn = turn.max(v64(scene.world.bodies[body].angvel()).norm());
        }
        (
            drift,
            share,
            (simulated_axial - ROD_AXIAL as f64) * turn / spin,
        )
    }

    /// Floored at the default, the tumbling free body keeps its angular momentum (taken with the
    /// rod's *true* axial moment) to 5e-3 of the tail's spin momentum over 2 s (measured 1.2 to
    /// 1.8e-3, the integrator's own drift on a thick rod), the floor's own part within its
    /// closed-form bound `Δ max|ω_body|` (measured 2.1 to 2.5e-4 against 4.3 to 6.1e-4);
    /// unfloored, the drift is 0.7 to 2.8 times the spin momentum.
    #[test]
    fn floored_rod_keeps_the_momentum_budget_of_a_free_body() {
        for axis in 0..4 {
            let (drift, share, bound) = momentum_drift(axis, Some(DEFAULT_MIN_INERTIA_RATIO));
            eprintln!(
                "axis {axis}: momentum drift {drift:.3e}, the floor's part {share:.3e} (bound \
                 {bound:.3e})"
            );
            assert!(drift < 5e-3, "{drift}");
            assert!(
                share <= bound * (1.0 + 1e-3) && share < 5e-4,
                "{share} {bound}"
            );
        }
    }

    /// The reproduction floored at the default: standing on its balls, none of the 8 axes blows
    /// up within 10 s, at 4 and at 8 iterations.
    #[test]
    fn floored_reproduction_stays_calm_at_4_and_8_iterations() {
        for iterations in [4, 8] {
            let runs = blow_ups(
                |k| Setup {
                    ground: true,
                    iterations,
                    floor: Some(DEFAULT_MIN_INERTIA_RATIO),
                    ..Setup::new(k)
                },
                10.0,
            );
            assert!(runs.iter().all(Option::is_none), "{iterations}: {runs:?}");
        }
    }
}
