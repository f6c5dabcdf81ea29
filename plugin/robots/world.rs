//! A robot from a rapier world you built, no URDF: name the body, its support and the tails to
//! add, and the runner of [`super::runner`] balances it with the same law as every other robot.
//!
//! ```no_run
//! use aerotail::drag::DragInducerSet;
//! use aerotail::robots::world::{WorldRig, WorldRigOptions, WorldSupport};
//! # fn build() -> (rapier3d::prelude::PhysicsWorld, rapier3d::prelude::RigidBodyHandle,
//! #     rapier3d::prelude::ColliderHandle, [aerotail::rotor::RotorSpec; 2]) { unimplemented!() }
//! let (world, body, ball_foot, tails) = build(); // your bodies, colliders and ground
//! let rig = WorldRig::new(
//!     world,
//!     DragInducerSet::new(),
//!     body,
//!     WorldSupport::Point(ball_foot),
//!     tails.to_vec(),
//!     WorldRigOptions::default(),
//! )?;
//! let run = rig.run(3.0)?;
//! # Ok::<(), aerotail::robots::monopod::RobotError>(())
//! ```
//!
//! # The robot
//!
//! The robot is one rigid body of the world (the *body*; its other bodies, if any, are the
//! world's and are stepped with it). Its tails are [rotors](crate::rotor) the rig adds to it:
//! two for a point support (pitch and roll), one for a line. The support is a ball collider
//! of the body (a point: the ball's centre is the pivot) or two (a line through their
//! centres). *Upright* is the body with its centre of mass straight above the pivot (point),
//! or above the line (line); the rig measures the tilt from there, so build the world at the
//! pose the run starts from.
//!
//! # The law's model, from the live mass properties
//!
//! After the rotors are on (the body then carries their masses and transverse moments), with
//! `c` the centre of mass, `p` the pivot (the nearest point of the line to `c` on a line) and
//! `I` the body's inertia about `c`, all in the body's frame:
//!
//! - `up = (c − p)/|c − p|`; `J = I + m (|d|² 1 − d dᵀ)`, `d = c − p` (about the pivot);
//! - `G = m g |d|`, the gravity moment's coefficient;
//! - point: the two-axis law on the axes' level projections `a − up (a·up)`, its `J` block
//!   `level(aᵢ)·J·level(aⱼ)`, each tail's spin inertia its rotor's `J_s`;
//! - line (direction `e`): the planar law with `J_e = e·J·e`, the tail's torque divided by its
//!   share `a·e` ([`super::balance::TailShare`]).
//!
//! The world's gravity must point down `−z`: the tilt is measured from the world's vertical.

use nalgebra::{Matrix2, Matrix3, Vector3};
use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::pipeline::PhysicsWorld;
use rapier3d::prelude::*;

use crate::control::{
    BalanceController, Compensation, ControlModel, MotorLimits, PdGains, TwoAxisController,
    TwoAxisModel,
};
use crate::drag::DragInducerSet;
use crate::planar::EquationSet;
use crate::rapier::inertia::isometry_of;
use crate::rapier::ContactSettings;
use crate::robots::balance::{
    support_contact, BalanceCommand, BalanceLaw, BalanceReading, BalanceRun, BalanceSample, Foot,
    LawKind,
};
use crate::robots::monopod::RobotError;
use crate::robots::rotor_tails::take_tails;
use crate::robots::runner::{self, EnergyCheck, MotorMeters, PushAt, Pushes, Rig, RunCore};
use crate::robots::two_axis::v64;
use crate::robots::two_axis::{TwoAxisOptions, TAIL_JOINTS};
use crate::rotor::{RotorHandle, RotorSet, RotorSpec};
use crate::urdf::LoadOptions;

/// The support of a robot built in a rapier world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WorldSupport {
    /// A ball collider of the body: a point foot (two tails).
    Point(ColliderHandle),
    /// Two ball colliders of the body: a line of feet through their centres (one tail).
    Line(ColliderHandle, ColliderHandle),
}

/// How the rig runs, with `..Default::default()`.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldRigOptions {
    /// PD gains. Default: the reference set (16.34 1/s², 3.99 1/s).
    pub gains: PdGains,
    /// Each motor's limits. Default none.
    pub limits: MotorLimits,
    /// The two-axis law's compensations (point support). Default all.
    pub compensation: Compensation,
    /// Pushes on the body, in time order. Default none.
    pub pushes: Vec<PushAt>,
    /// Tilt beyond which the robot has fallen, degrees. Default 80, or 10° past the starting
    /// tilt if that is more.
    pub fall_tilt_deg: Option<f64>,
    /// The ground's collider, for the contact forces in the samples (none: zeros).
    pub ground: Option<ColliderHandle>,
    /// The contact settings written into the world's integration parameters. Default
    /// [`ContactSettings::EXACT`]: rapier's own recycle a contact point, so a ball foot acts
    /// as a point fixed on the ball, and gravity's lever is `h + r`, not `h` (a capsule on a
    /// 5 mm ball then stood still 0.88° off upright). `None` keeps the world's.
    pub contact: Option<ContactSettings>,
    /// The body-fixed point the law takes as its pivot, in the body's frame (a point support).
    /// Default `None`: the ball's centre, the fixed point of a rolling ball. A URDF robot's
    /// runner takes its foot link's origin (the ball's lowest point at upright).
    pub pivot_m: Option<Vector3<f64>>,
}

impl Default for WorldRigOptions {
    fn default() -> Self {
        Self {
            gains: crate::reference::REFERENCE_GAINS,
            limits: MotorLimits::default(),
            compensation: Compensation::ALL,
            pushes: Vec::new(),
            fall_tilt_deg: None,
            ground: None,
            contact: Some(ContactSettings::EXACT),
            pivot_m: None,
        }
    }
}

/// A robot of a rapier world with rotor tails, ready to step (module docs).
pub struct WorldRig {
    world: PhysicsWorld,
    drag: DragInducerSet,
    rotors: RotorSet,
    body: RigidBodyHandle,
    tails: Vec<RotorHandle>,
    feet: Vec<Foot>,
    ground: Option<ColliderHandle>,
    law: BalanceLaw,
    max_slip_m: f64,
    core: RunCore,
}

fn rig_error(message: String) -> RobotError {
    RobotError::Structure {
        file: "the rapier world".into(),
        message,
    }
}

/// A support collider's centre in the world, if it is a ball of `body`.
fn ball_centre(
    world: &PhysicsWorld,
    body: RigidBodyHandle,
    c: ColliderHandle,
    field: &str,
) -> Result<Vector3<f64>, RobotError> {
    let col = world
        .colliders
        .get(c)
        .ok_or_else(|| rig_error(format!("{field}: no collider {c:?} in the world")))?;
    if col.parent() != Some(body) {
        return Err(rig_error(format!(
            "{field}: the collider {c:?} is not attached to the body {body:?}: the support must \
             be the body's own"
        )));
    }
    // From the body's pose and the collider's place on it: a collider's world position is
    // only brought up to date by rapier's step (the loader moves fused links' colliders).
    let on_body = col.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
    let pose = *world.bodies[body].position() * on_body;
    let centre = match (col.shape().as_ball(), col.shape().as_compound()) {
        (Some(_), _) => Some(pose.translation),
        // A fused link's collider: a compound of one ball.
        (None, Some(compound)) => match compound.shapes() {
            [(sub, shape)] if shape.as_ball().is_some() => Some((pose * *sub).translation),
            _ => None,
        },
        _ => None,
    };
    centre.map(v64).ok_or_else(|| {
        rig_error(format!(
            "{field}: the collider {c:?} is not a ball: expected a ball foot (its centre is the \
             pivot)"
        ))
    })
}

impl WorldRig {
    /// Adds `tails` (rotors, in the body's frame: two for a point, one for a line) to `body`
    /// of `world` and derives the law's model about `support` from the live mass properties
    /// (module docs). `drag` holds any inducers of the world's bodies (the tails' faces are
    /// the rotors'). Errors name the argument and what was expected.
    pub fn new(
        mut world: PhysicsWorld,
        drag: DragInducerSet,
        body: RigidBodyHandle,
        support: WorldSupport,
        tails: Vec<RotorSpec>,
        options: WorldRigOptions,
    ) -> Result<Self, RobotError> {
        let g = -(world.gravity.z as f64);
        let (gx, gy) = (world.gravity.x as f64, world.gravity.y as f64);
        if !(g > 0.0 && gx == 0.0 && gy == 0.0) {
            return Err(rig_error(format!(
                "world.gravity = {:?}: expected gravity along -z",
                world.gravity
            )));
        }
        match world.bodies.get(body) {
            Some(rb) if rb.is_dynamic() => {}
            Some(_) => return Err(rig_error(format!("body {body:?}: expected a dynamic body"))),
            None => {
                return Err(rig_error(format!(
                    "body {body:?}: no such body in the world"
                )))
            }
        }
        let needed = match support {
            WorldSupport::Point(_) => 2,
            WorldSupport::Line(..) => 1,
        };
        if tails.len() != needed {
            return Err(rig_error(format!(
                "tails: {} given: expected {needed} ({})",
                tails.len(),
                match support {
                    WorldSupport::Point(_) => "pitch and roll on a point support",
                    WorldSupport::Line(..) => "one about the line on a line support",
                }
            )));
        }
        if let Some(c) = options.contact {
            c.apply(&mut world.integration_parameters);
        }
        let mut rotors = RotorSet::new();
        rotors.set_air(drag.air());
        let mut handles = Vec::with_capacity(tails.len());
        for spec in tails {
            let h = rotors
                .insert(
                    body,
                    spec,
                    &mut world.bodies,
                    &mut world.colliders,
                    &world.multibody_joints,
                )
                .map_err(|e| rig_error(format!("tails: {e}")))?;
            handles.push(h);
        }
        // A balanced robot is never still for long: it never sleeps.
        *world.bodies[body].activation_mut() = RigidBodyActivation::cannot_sleep();
        let rb = &world.bodies[body];
        let rb_pose = isometry_of(rb.position());
        let inv = rb_pose.rotation.inverse();
        let mass = rb.mass() as f64;
        if mass.is_nan() || mass <= 0.0 {
            return Err(rig_error(format!(
                "body {body:?}: its mass is {mass}: expected colliders or mass properties with \
                 a mass > 0"
            )));
        }
        let com = v64(rb.center_of_mass());
        let inertia = inv.to_rotation_matrix().matrix()
            * crate::rotor::world_inertia(rb, &rb_pose)
            * rb_pose.rotation.to_rotation_matrix().matrix();
        let centre = |c, field| -> Result<Vector3<f64>, RobotError> {
            Ok(inv * (ball_centre(&world, body, c, field)? - rb_pose.translation.vector))
        };
        let com_b = inv * (com - rb_pose.translation.vector);
        let (pivot_b, line_b, feet) = match support {
            WorldSupport::Point(c) => {
                let centre = centre(c, "support")?;
                (options.pivot_m.unwrap_or(centre), Vector3::zeros(), vec![c])
            }
            WorldSupport::Line(c0, c1) => {
                let (p0, p1) = (centre(c0, "support.0")?, centre(c1, "support.1")?);
                let e = p1 - p0;
                if e.norm() < 1e-6 {
                    return Err(rig_error(
                        "support: the two balls' centres coincide: expected two feet apart".into(),
                    ));
                }
                let e = e.normalize();
                (p0 + e * e.dot(&(com_b - p0)), e, vec![c0, c1])
            }
        };
        let d = com_b - pivot_b;
        if d.norm() < 1e-6 {
            return Err(rig_error(
                "support: the centre of mass is at the pivot: expected it above the support".into(),
            ));
        }
        let up = d.normalize();
        let j3 = inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass;
        let gravity_nm = mass * g * d.norm();
        let axes: Vec<Vector3<f64>> = handles
            .iter()
            .map(|&h| rotors.get(h).map_or(Vector3::z(), |r| r.axis()))
            .collect();
        let spins: Vec<f64> = handles
            .iter()
            .map(|&h| rotors.get(h).map_or(0.0, |r| r.spec().spin_inertia_kg_m2))
            .collect();
        let kind = match support {
            WorldSupport::Point(_) => {
                let level: Vec<Vector3<f64>> = axes.iter().map(|a| a - up * a.dot(&up)).collect();
                for (i, l) in level.iter().enumerate() {
                    if l.norm() < 0.7 {
                        return Err(rig_error(format!(
                            "tails[{i}]: its axis is {:.1} degrees from level at upright: \
                             expected an axis within 45 degrees of level",
                            axes[i].dot(&up).abs().min(1.0).asin().to_degrees()
                        )));
                    }
                }
                let angle = level[0].angle(&level[1]).to_degrees();
                if !(45.0..=135.0).contains(&angle) {
                    return Err(rig_error(format!(
                        "tails: their axes are {angle:.1} degrees apart seen from above: expected \
                         45 to 135 degrees"
                    )));
                }
                let block = Matrix2::from_fn(|r, c| level[r].dot(&(j3 * level[c])));
                LawKind::Point(TwoAxisController {
                    gains: options.gains,
                    model: TwoAxisModel {
                        inertia_kg_m2: block.into(),
                        inertia_foot_leg_frame_kg_m2: j3.into(),
                        gravity_coefficient_nm: gravity_nm,
                        spin_inertia_kg_m2: [spins[0], spins[1]],
                    },
                    limits: options.limits,
                    compensation: options.compensation,
                })
            }
            WorldSupport::Line(..) => {
                let share = axes[0].dot(&line_b);
                if share.abs() < 0.9 {
                    return Err(rig_error(format!(
                        "tails[0]: its axis is {:.1} degrees from the line: expected within 25 \
                         degrees",
                        share.abs().min(1.0).acos().to_degrees()
                    )));
                }
                LawKind::Line {
                    controller: BalanceController::new(
                        options.gains,
                        ControlModel {
                            body_inertia_kg_m2: line_b.dot(&(j3 * line_b)),
                            gravity_coefficient_nm: gravity_nm,
                            equations: EquationSet::Corrected,
                            geared_rotor: None,
                        },
                    ),
                    share,
                    limits: options.limits,
                }
            }
        };
        let d3 = |v: Vector3<f64>| DVec3::new(v.x, v.y, v.z);
        let law = BalanceLaw {
            up_local: d3(up),
            line_local: d3(line_b),
            axes_local: [d3(axes[0]), axes.get(1).map_or(DVec3::ZERO, |a| d3(*a))],
            kind,
        };
        let start_tilt = law.tilt_rad(rotation(&world.bodies[body])).to_degrees();
        let fall = options
            .fall_tilt_deg
            .unwrap_or(80.0f64.max(start_tilt.abs() + 10.0));
        let pivot_w = rb_pose * nalgebra::Point3::from(pivot_b);
        let core = RunCore {
            dt_s: world.integration_parameters.dt as f64,
            solver_iterations: world.integration_parameters.num_solver_iterations,
            steps: 0,
            pushes: Pushes::new(options.pushes.clone()),
            meters: MotorMeters::new(handles.len(), options.limits.dc),
            check: EnergyCheck::new(&world, pivot_w.coords, true),
            fall_tilt_rad: fall.to_radians(),
        };
        let feet = feet
            .into_iter()
            .map(|collider| Foot {
                collider,
                body,
                slip: Vector3::zeros(),
            })
            .collect();
        Ok(Self {
            world,
            drag,
            rotors,
            body,
            tails: handles,
            feet,
            ground: options.ground,
            law,
            max_slip_m: 0.0,
            core,
        })
    }

    /// The two-tail robot of a URDF (the joints [`TAIL_JOINTS`]) with its tails as rotors
    /// ([`super::rotor_tails`]): one rigid body on its ball foot, loaded at the options' tilt
    /// and azimuth, run by the two-axis law on the model of its live mass properties. The
    /// options' step, sub-steps, friction, contact, gains, limits, compensations, pushes and
    /// fall limit are used; a gust is refused (the rotors' faces see still air).
    pub fn two_tails_as_rotors(
        xml: &str,
        file: &str,
        options: &TwoAxisOptions,
    ) -> Result<Self, RobotError> {
        if options.gust.is_some() {
            return Err(rig_error(
                "gust: the rotors' faces see still air: expected no gust".into(),
            ));
        }
        let mut document = crate::urdf::UrdfDocument::parse(xml, file)?;
        let joints: Vec<String> = TAIL_JOINTS.iter().map(|s| s.to_string()).collect();
        let taken = take_tails(&mut document, &joints)?;
        let load = LoadOptions {
            foot_apart: false,
            fuse_fixed_links: true,
            ..crate::robots::two_axis::load_options(options)
        };
        let mut robot =
            crate::urdf::load_document_in(document, &crate::urdf::mesh_dir(file), &load)?;
        robot.world.integration_parameters.dt = options.dt_s as Real;
        robot.world.integration_parameters.num_solver_iterations = options.solver_iterations;
        let body = robot
            .body(&robot.root_link)
            .ok_or_else(|| rig_error(format!("no body for the root link `{}`", robot.root_link)))?;
        let mut specs = Vec::with_capacity(taken.len());
        for t in &taken {
            let (carrier, spec) = t.rotor_on(&robot)?;
            if carrier != body {
                return Err(rig_error(format!(
                    "the tail `{}` is mounted on `{}`, which a joint moves against the root: \
                     expected it fixed to the root",
                    t.joint, t.parent_link
                )));
            }
            specs.push(spec);
        }
        let foot = crate::robots::setup::foot_collider(&robot)
            .ok_or_else(|| rig_error("the root link has no collider to stand on".into()))?;
        let (drag, _) =
            crate::robots::setup::drag_on(&robot, options.air, Box::new(crate::aero::NoWind))?;
        let pushes = options.pushes.iter().map(|p| PushAt {
            time_s: p.time_s,
            impulse_n_s: p.impulse_n_s.into(),
        });
        let rig_options = WorldRigOptions {
            gains: options.gains,
            limits: options.limits,
            compensation: options.compensation,
            pushes: pushes.collect(),
            fall_tilt_deg: Some(
                options
                    .fall_tilt_deg
                    .unwrap_or(80.0f64.max(options.tilt_deg + 10.0)),
            ),
            ground: robot.ground_collider,
            contact: Some(options.contact),
            // As the multibody runner's model: about the foot link's origin.
            pivot_m: Some(v64(crate::robots::setup::foot_in_body(&robot))),
        };
        Self::new(
            robot.world,
            drag,
            body,
            WorldSupport::Point(foot),
            specs,
            rig_options,
        )
    }

    /// The robot's body (the rotors' carrier).
    pub fn body(&self) -> RigidBodyHandle {
        self.body
    }

    /// The world.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The tails.
    pub fn rotors(&self) -> &RotorSet {
        &self.rotors
    }

    /// The tails' handles, in the order given.
    pub fn tails(&self) -> &[RotorHandle] {
        &self.tails
    }

    /// The law, with its model.
    pub fn law(&self) -> &BalanceLaw {
        &self.law
    }

    /// The body's tilt from upright now, degrees.
    pub fn tilt_deg(&self) -> f64 {
        self.law
            .tilt_rad(rotation(&self.world.bodies[self.body]))
            .to_degrees()
    }

    /// What the law reads now: the body's orientation and rate, each rotor's angular velocity
    /// (the body's, with the rotor's own spin about its axle).
    pub fn reading(&self) -> BalanceReading {
        let rb = &self.world.bodies[self.body];
        let omega = v64(rb.angvel());
        let mut tail_angvel = [DVec3::ZERO; 2];
        for (i, &h) in self.tails.iter().enumerate() {
            if let Some(r) = self.rotors.get(h) {
                let a = isometry_of(rb.position()).rotation * r.axis();
                let w = omega + a * (r.spin_rad_s() - a.dot(&omega));
                tail_angvel[i] = DVec3::new(w.x, w.y, w.z);
            }
        }
        BalanceReading {
            root_rotation: rotation(rb),
            root_angvel: DVec3::new(omega.x, omega.y, omega.z),
            tail_angvel,
        }
    }

    /// One step; the sample of the state at its start.
    pub fn step(&mut self) -> Result<BalanceSample, RobotError> {
        runner::step(self)
    }

    /// Runs for `duration_s`, stopping at a fall; a blow-up is [`RobotError::BlowUp`].
    pub fn run(mut self, duration_s: f64) -> Result<BalanceRun, RobotError> {
        match runner::run_to_failure(&mut self, duration_s) {
            (_, Some(e)) => Err(e),
            (run, None) => Ok(BalanceRun {
                samples: run.samples,
                fell_at_s: run.fell_at_s,
            }),
        }
    }
}

fn rotation(rb: &RigidBody) -> DQuat {
    let q = isometry_of(rb.position()).rotation;
    DQuat::from_xyzw(q.i, q.j, q.k, q.w)
}

impl Rig for WorldRig {
    type Command = BalanceCommand;
    type Sample = BalanceSample;

    fn core(&self) -> &RunCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut RunCore {
        &mut self.core
    }

    fn world_and_drag(&mut self) -> (&mut PhysicsWorld, &mut DragInducerSet) {
        (&mut self.world, &mut self.drag)
    }

    fn command(&mut self) -> BalanceCommand {
        self.law.command(&self.reading())
    }

    fn actuate(&mut self, c: &BalanceCommand, push: Vector3<f64>) {
        for (i, &h) in self.tails.iter().enumerate() {
            // The handle is the rig's own: it is there.
            let _ = self.rotors.set_motor_torque(h, c.torque_nm[i]);
        }
        let rb = &mut self.world.bodies[self.body];
        rb.reset_forces(true);
        rb.add_force(
            Vector::new(push.x as Real, push.y as Real, push.z as Real),
            true,
        );
    }

    fn pushed_body(&self) -> RigidBodyHandle {
        self.body
    }

    fn physics(&mut self) -> Result<(), RobotError> {
        let w = &mut self.world;
        let (dt, gravity) = (w.integration_parameters.dt, w.gravity);
        self.drag
            .begin_step(&mut w.bodies, &w.colliders, dt, gravity)?;
        self.rotors.begin_step(&mut w.bodies, dt as f64);
        w.step();
        self.rotors.end_step(&mut w.bodies, dt as f64);
        self.drag.end_step(&mut w.bodies, &w.multibody_joints);
        Ok(())
    }

    fn energy_j(&mut self) -> f64 {
        let spins: f64 = self.rotors.iter().map(|(_, r)| r.spin_energy_j()).sum();
        crate::rapier::energy::mechanical_energy_j(&self.world) + spins
    }

    fn sample(&mut self, c: &BalanceCommand, t: f64) -> BalanceSample {
        let contact = support_contact(
            &self.world,
            &mut self.feet,
            self.ground,
            self.core.dt_s,
            &mut self.max_slip_m,
        );
        let mut aero = [0.0; 2];
        for (i, &h) in self.tails.iter().enumerate() {
            aero[i] = self
                .rotors
                .get(h)
                .map_or(0.0, |r| r.last_step().drag_torque_nm);
        }
        BalanceSample::of(c, t, &self.core.meters, aero, contact, self.max_slip_m)
    }

    fn motor_speeds(&self) -> [f64; 2] {
        self.law.motor_speeds(&self.reading())
    }

    fn blow_up_text(
        &self,
        _: &BalanceSample,
        gain: Option<f64>,
        supplied: f64,
    ) -> (String, String) {
        runner::solver_blow_up_text(
            &self.core,
            gain,
            supplied,
            "use a smaller world.integration_parameters.dt",
        )
    }
}

#[cfg(test)]
mod tests;
