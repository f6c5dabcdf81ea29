//! The monopod in rapier: the URDF robot, its drag inducers, the balance law and an ideal
//! torque actuator, stepped and sampled like the planar model.
//!
//! Each step of [`MonopodSim::step`]:
//!
//! 1. reads the leg's pitch and pitch rate from rapier, as an IMU on the leg would
//!    (`θ1 = π + pitch`, pitch about world `y`, `ω1` = the leg's angular velocity about `y`),
//!    and the tail's speed `φ̇` (its angular velocity about `y`);
//! 2. asks the [`BalanceController`] of `plugin/control` for the motor torque `τ` (limited by the
//!    options' and the URDF joint's `effort`/`velocity` limits, the tighter of each) and applies it
//!    as an ideal actuator: `+τ` on the tail and `−τ` on the body link, about the joint axis;
//! 3. applies a push (a force `J/dt` on the body link for one step) when one is due;
//! 4. steps the world through [`DragInducerSet::step_world`] (drag solved implicitly per body,
//!    the user's — here the actuator's — torques kept);
//! 5. accumulates the motor energy `τ ω2` (trapezoid over the step) and records a [`Sample`] of
//!    the state at the step's start (the planar CSV columns) and, in contact mode, the foot's
//!    normal force, friction use, slip and roll.
//!
//! # Time step and solver
//!
//! `dt = 1 ms` by default (the drag is implicit, so the 0.1 g AeroTail's 0.8 ms drag time constant
//! does not limit it; the balancing motion lasts 0.1–1 s). The controller holds its torque over a
//! step and rapier integrates with symplectic Euler, so θ1 departs from the exact planar model at
//! first order in `dt`: in the pinned example test (RW) 0.03° RMS at 0.5 ms (the pinned scenes'
//! step) and 0.06° at 1 ms, both one sub-step.
//!
//! rapier 0.36 sub-steps each step `solver_iterations` times, recomputing the multibody's mass
//! matrix each time, so the cost grows linearly with it. Default: **one sub-step**, pinned and in
//! contact. rapier leaves a multibody link's rigid-body velocity one sub-step stale after a step
//! (see [`sync_multibody_link_velocities`](crate::rapier::sync_multibody_link_velocities), which
//! [`DragInducerSet::step_world`] calls): read stale, with one sub-step the IMU and the drag on the
//! tail lag a whole step, and the tail's peak speed overshot the planar model's by 5 % (pinned)
//! to 17 % (contact). With the velocities synced, one sub-step matches the planar model as well as
//! four did (example test, contact from 30°: peak tail speed −0.22 % with 1 sub-step, −0.21 %
//! with 4; pinned at 1 ms: θ1 within 0.06° RMS), at a quarter of the cost.

use crate::aero::Air;
use crate::blowup::{BlowUp, MAX_RECORDED_STEPS};
use crate::check::{require, Invalid};
use crate::control::{BalanceController, BodyReading, ControlModel, MotorLimits, PdGains};
use crate::drag::{DragError, DragInducerSet, InducerHandle};
use crate::planar::{RobotParams, Sample};
use crate::robots::runner::{self, EnergyCheck, MotorMeters, PushAt, Pushes, Rig, RunCore};
use crate::robots::setup;
use crate::urdf::{self, BaseMode, LoadOptions, LoadedRobot, UrdfError};
use rapier3d::prelude::*;

/// The former name of [`RobotError`] (every 3D robot's error, not the monopod's alone).
#[deprecated(since = "0.2.0", note = "renamed `RobotError`")]
pub type MonopodError = RobotError;

/// Error building or running a 3D robot: the monopod, the two-tail robot, a robot on its
/// support or one from a rapier world.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The URDF could not be loaded, or is not a monopod (boxed: errors carry file positions,
    /// and `step` returns this type on the hot path).
    #[error(transparent)]
    Urdf(Box<UrdfError>),
    /// The run blew up (non-finite, or out of the energy envelope of [`crate::blowup`]): the
    /// step, its time, what left the envelope and the likely cause. The runs' `run_to_failure`
    /// keep the samples before it.
    #[error(transparent)]
    BlowUp(Box<BlowUp>),
    /// More steps than a run may record in memory.
    #[error(
        "run.duration_s / rapier.dt_s = {duration_s} / {dt_s} = {steps:.3e} steps: expected at \
         most {max:.0e} recorded steps",
        max = MAX_RECORDED_STEPS as f64
    )]
    TooManySteps {
        /// The steps asked for.
        steps: f64,
        /// The duration, s.
        duration_s: f64,
        /// The step, s.
        dt_s: f64,
    },
    /// An inducer or a step was refused by the drag plugin.
    #[error("drag: {0}")]
    Drag(#[from] DragError),
    /// An option is out of range.
    #[error("invalid {field} = {}: expected {expected}", crate::files::short(*value))]
    Option {
        /// The option's name (the scene key).
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The stand-alone tail could not be built or run.
    #[error(transparent)]
    Standalone(#[from] crate::robots::standalone::StandaloneError),
    /// The URDF lacks a joint or link the monopod needs.
    #[error("{file}: {message}")]
    Structure {
        /// The URDF file.
        file: String,
        /// What is missing.
        message: String,
    },
}

/// Kinetic plus gravitational energy (height 0 at `z = 0`) of every dynamic body of `world`, J.
pub fn mechanical_energy_j(world: &PhysicsWorld) -> f64 {
    crate::rapier::energy::mechanical_energy_j(world)
}

/// The steps a 3D run of `duration_s` at `dt_s` records: a duration > 0 s, and at most
/// [`MAX_RECORDED_STEPS`] steps.
pub(crate) fn recorded_steps(duration_s: f64, dt_s: f64) -> Result<usize, RobotError> {
    let d = duration_s;
    require("run.duration_s", d, d > 0.0, "a duration > 0 s")?;
    let steps = (d / dt_s).round();
    if steps < 1.0 {
        return Err(RobotError::Option {
            field: "run.duration_s",
            value: d,
            expected: "at least one rapier step (duration_s >= rapier.dt_s / 2)",
        });
    }
    if steps > MAX_RECORDED_STEPS as f64 {
        return Err(RobotError::TooManySteps {
            steps,
            duration_s: d,
            dt_s,
        });
    }
    Ok(steps as usize)
}

/// What left physics at a step, for a blow-up's message: the state, or the energy against what
/// `inputs` (e.g. "the motors") supplied.
pub(crate) fn divergence(finite: bool, gain_j: f64, supplied_j: f64, inputs: &str) -> String {
    if finite {
        format!("energy rose {gain_j:.3e} J, {inputs} supplied {supplied_j:.3e} J")
    } else {
        "the state went non-finite".into()
    }
}

/// The most solver iterations (sub-steps per step) a 3D run takes.
pub const MAX_SOLVER_ITERATIONS: usize = 1000;

/// `rapier.solver_iterations`: 1 to [`MAX_SOLVER_ITERATIONS`] sub-steps.
pub(crate) fn check_solver_iterations(n: usize) -> Result<(), RobotError> {
    let ok = (1..=MAX_SOLVER_ITERATIONS).contains(&n);
    Ok(require(
        "rapier.solver_iterations",
        n as f64,
        ok,
        "1..=1000 iterations",
    )?)
}

impl From<setup::Missing> for RobotError {
    fn from(e: setup::Missing) -> Self {
        RobotError::Structure {
            file: e.file,
            message: e.message,
        }
    }
}

impl From<UrdfError> for RobotError {
    fn from(e: UrdfError) -> Self {
        RobotError::Urdf(Box::new(e))
    }
}

/// A push on the body during balancing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// When, s.
    pub time_s: f64,
    /// Impulse along world `x` at the body link, N·s (delivered as a force over one step).
    pub impulse_n_s: f64,
}

/// Options of the 3D monopod run, with `..Default::default()`.
#[derive(Clone, Debug, PartialEq)]
pub struct MonopodOptions {
    /// Pinned foot or contact. Default [`BaseMode::Pinned`].
    pub base: BaseMode,
    /// Correction angle `π − θ1(0)`, degrees. Default 90.
    pub correction_deg: f64,
    /// Time step, s. Default 1e-3.
    pub dt_s: f64,
    /// rapier solver iterations (sub-steps). Default 1 (see the module docs).
    pub solver_iterations: usize,
    /// Friction coefficient of the foot and the ground. Default 1.0.
    pub friction: f64,
    /// Half width of the pillar the foot stands on (contact mode), m. Default 0.02.
    pub pillar_half_width_m: f64,
    /// PD gains. Default: the reference set (16.34 1/s², 3.99 1/s).
    pub gains: PdGains,
    /// Motor limits. Default none.
    pub limits: MotorLimits,
    /// Air. Default sea level.
    pub air: Air,
    /// Pushes, in time order. Default none.
    pub pushes: Vec<Push>,
    /// Tilt from upright beyond which the robot has fallen, degrees. Default 150 (pinned), 100 (contact), or 10° past the starting tilt if that is more.
    pub fall_tilt_deg: Option<f64>,
    /// The air moves with the tail's axle (the tail's centre of mass, sampled at each step's
    /// start), so the inducers see only the tail's spin `ω × r`: the planar model's assumption.
    /// Default `false`: the full airspeed, including the body's own motion (the physics).
    pub spin_only_airspeed: bool,
    /// Fuse the links joined by fixed joints (foot, leg, body) into one rigid body
    /// ([`LoadOptions::fuse_fixed_links`]). Default `true`.
    pub fuse_fixed_links: bool,
    /// How the contacts are set up ([`LoadOptions::contact`]). Default exact.
    pub contact: crate::rapier::ContactSettings,
    /// Keep the massless foot a body of its own ([`LoadOptions::foot_apart`]). Default `true`.
    pub foot_apart: bool,
}

impl Default for MonopodOptions {
    fn default() -> Self {
        Self {
            base: BaseMode::Pinned,
            correction_deg: 90.0,
            dt_s: 1e-3,
            solver_iterations: 1,
            friction: 1.0,
            pillar_half_width_m: 0.02,
            gains: crate::reference::REFERENCE_GAINS,
            limits: MotorLimits::default(),
            air: Air::default(),
            pushes: Vec::new(),
            fall_tilt_deg: None,
            spin_only_airspeed: false,
            fuse_fixed_links: true,
            contact: crate::rapier::ContactSettings::EXACT,
            foot_apart: true,
        }
    }
}

/// What the foot does in a contact run.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FootSample {
    /// Normal force of the ground on the foot, N.
    pub normal_force_n: f64,
    /// Friction force magnitude over normal force (0 without contact).
    pub friction_ratio: f64,
    /// Horizontal displacement of the foot from its start, m (signed along `x`).
    pub slip_x_m: f64,
    /// Horizontal displacement along `y`, m.
    pub slip_y_m: f64,
    /// Height of the foot above its start, m.
    pub lift_m: f64,
    /// Roll of the leg (tilt about world `x`), degrees.
    pub roll_deg: f64,
    /// Yaw of the leg about world `z`, degrees.
    pub yaw_deg: f64,
}

/// A finished 3D run.
#[derive(Clone, Debug, PartialEq)]
pub struct MonopodRun {
    /// The planar columns, one per step.
    pub samples: Vec<Sample>,
    /// The foot, one per step (contact mode; zeros when pinned).
    pub foot: Vec<FootSample>,
    /// When the robot fell (tilt beyond the fall limit, or a non-finite state), s.
    pub fell_at_s: Option<f64>,
}

/// The 3D monopod, ready to step.
pub struct MonopodSim {
    robot: LoadedRobot,
    drag: DragInducerSet,
    tail_inducers: Vec<InducerHandle>,
    controller: BalanceController,
    planar: RobotParams,
    leg: RigidBodyHandle,
    body: RigidBodyHandle,
    tail: RigidBodyHandle,
    foot: Option<ColliderHandle>,
    foot_start: Vector,
    /// The foot (the root link's origin) in the leg's body frame.
    foot_in_body: Vector,
    options: MonopodOptions,
    /// The runner's state: step, pushes, motor meter, energy check, fall limit.
    core: RunCore,
}

impl From<Invalid> for RobotError {
    fn from(e: Invalid) -> Self {
        RobotError::Option {
            field: e.field,
            value: e.value,
            expected: e.expected,
        }
    }
}

/// Checks the options of a monopod run (`file` names the URDF in the error for a fixed base).
fn check_options(o: &MonopodOptions, file: &str) -> Result<(), RobotError> {
    require(
        "rapier.dt_s",
        o.dt_s,
        o.dt_s > 0.0 && o.dt_s <= 0.1,
        "a time step in (0, 0.1] s",
    )?;
    require(
        "run.correction_deg",
        o.correction_deg,
        (0.0..=180.0).contains(&o.correction_deg),
        "0..=180 degrees",
    )?;
    require(
        "rapier.friction",
        o.friction,
        o.friction >= 0.0,
        "a friction coefficient >= 0",
    )?;
    require(
        "rapier.pillar_half_width_m",
        o.pillar_half_width_m,
        o.pillar_half_width_m > 0.0,
        "a half width > 0 m",
    )?;
    check_solver_iterations(o.solver_iterations)?;
    for p in &o.pushes {
        require(
            "rapier.pushes.time_s",
            p.time_s,
            p.time_s >= 0.0,
            "a time >= 0 s",
        )?;
        require(
            "rapier.pushes.impulse_n_s",
            p.impulse_n_s,
            true,
            "a finite impulse in N s",
        )?;
    }
    if let Some(v) = o.fall_tilt_deg {
        require(
            "rapier.fall_tilt_deg",
            v,
            v > 0.0,
            "a finite tilt > 0 degrees",
        )?;
    }
    if o.base == BaseMode::Fixed {
        return Err(setup::structure(
            file,
            "a balancing monopod needs a pinned or contact base, not a fixed one".into(),
        )
        .into());
    }
    Ok(())
}

/// How the URDF is loaded: on the options' base, tilted back by the correction angle.
fn load_options(o: &MonopodOptions) -> LoadOptions {
    LoadOptions {
        base: o.base,
        initial_pitch_rad: -o.correction_deg.to_radians(),
        initial_roll_rad: 0.0,
        initial_yaw_rad: 0.0,
        friction: o.friction,
        ground_half_extent_m: o.pillar_half_width_m,
        fuse_fixed_links: o.fuse_fixed_links,
        inertia_check: urdf::InertiaCheck::Strict,
        contact: o.contact,
        foot_apart: o.foot_apart,
        inertia_floor: None,
    }
}

/// The tail hinge `name`: its parent (the body) and child (the tail) bodies, and its URDF
/// effort and velocity limits (rapier3d-urdf drops them), which bound the actuator.
fn tail_hinge(
    robot: &LoadedRobot,
    name: &str,
    file: &str,
) -> Result<(RigidBodyHandle, RigidBodyHandle, MotorLimits), RobotError> {
    let tail_joint = robot.joints.get(name).ok_or_else(|| {
        setup::structure(file, format!("no joint `{name}` among the loaded joints"))
    })?;
    let urdf_limits = MotorLimits {
        max_torque_nm: tail_joint.effort_limit,
        max_speed_rad_s: tail_joint.velocity_limit,
        dc: None,
    };
    Ok((tail_joint.parent, tail_joint.child, urdf_limits))
}

/// The balance law on the planar model of the URDF, its motor limited by the tighter of the
/// options' and the URDF's limits.
fn controller_of(
    o: &MonopodOptions,
    params: &RobotParams,
    urdf_limits: MotorLimits,
) -> BalanceController {
    let mut controller = BalanceController::new(o.gains, ControlModel::of(params));
    let tighter = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, y) => x.or(y),
    };
    controller.limits = MotorLimits {
        max_torque_nm: tighter(o.limits.max_torque_nm, urdf_limits.max_torque_nm),
        max_speed_rad_s: tighter(o.limits.max_speed_rad_s, urdf_limits.max_speed_rad_s),
        dc: o.limits.dc,
    };
    controller
}

/// The tilt from upright beyond which the robot has fallen, degrees: beyond both the default
/// limit and 10° past the starting tilt.
fn fall_tilt_deg(o: &MonopodOptions) -> f64 {
    o.fall_tilt_deg.unwrap_or(
        match o.base {
            BaseMode::Pinned => 150.0f64,
            BaseMode::Contact | BaseMode::Fixed => 100.0,
        }
        .max(o.correction_deg + 10.0),
    )
}

impl MonopodSim {
    /// Loads the URDF text (`file` names it in errors) with the options.
    pub fn from_urdf_str(
        xml: &str,
        file: &str,
        options: MonopodOptions,
    ) -> Result<Self, RobotError> {
        check_options(&options, file)?;
        let o = &options;
        let robot = setup::load_robot(xml, file, &load_options(o), o.dt_s, o.solver_iterations)?;
        let derived = robot.planar(o.air)?;
        let (body, tail, urdf_limits) = tail_hinge(&robot, &derived.tail_joint, file)?;
        let leg = setup::root_body(&robot, file)?;
        let (drag, handles) = setup::drag_on(&robot, o.air, Box::new(crate::aero::NoWind))?;
        let tail_inducers = handles
            .into_iter()
            .zip(&robot.inducers)
            .filter(|(_, ind)| ind.body == tail)
            .map(|(h, _)| h)
            .collect();
        let foot = setup::foot_collider(&robot);
        let foot_in_body = setup::foot_in_body(&robot);
        let foot_start = robot.world.bodies[leg].position() * foot_in_body;
        let controller = controller_of(o, &derived.params, urdf_limits);
        let pushes = o.pushes.iter().map(|p| PushAt {
            time_s: p.time_s,
            impulse_n_s: nalgebra::Vector3::new(p.impulse_n_s, 0.0, 0.0),
        });
        let f = crate::robots::two_axis::v64(foot_start);
        let core = RunCore {
            dt_s: o.dt_s,
            solver_iterations: o.solver_iterations,
            steps: 0,
            pushes: Pushes::new(pushes.collect()),
            meters: MotorMeters::new(1, controller.limits.dc),
            check: EnergyCheck::new(&robot.world, f, true),
            fall_tilt_rad: fall_tilt_deg(o).to_radians(),
        };
        Ok(Self {
            robot,
            drag,
            tail_inducers,
            controller,
            planar: derived.params,
            leg,
            body,
            tail,
            foot,
            foot_start,
            foot_in_body,
            options,
            core,
        })
    }

    /// Kinetic plus gravitational energy of every dynamic body, J.
    pub fn mechanical_energy_j(&self) -> f64 {
        mechanical_energy_j(&self.robot.world)
    }

    /// Reads and loads a URDF file.
    pub fn from_urdf_file(
        path: &std::path::Path,
        options: MonopodOptions,
    ) -> Result<Self, RobotError> {
        let xml = crate::files::read_text_bounded(path, crate::files::MAX_URDF_BYTES).map_err(
            |source| UrdfError::Io {
                path: path.display().to_string(),
                operation: "read",
                source,
            },
        )?;
        Self::from_urdf_str(&xml, &path.display().to_string(), options)
    }

    /// The planar parameters derived from the URDF (the planar twin of this robot).
    pub fn planar_params(&self) -> &RobotParams {
        &self.planar
    }

    /// The controller.
    pub fn controller(&self) -> &BalanceController {
        &self.controller
    }

    /// The loaded robot (world, handles by name).
    pub fn robot(&self) -> &LoadedRobot {
        &self.robot
    }

    /// The drag plugin (telemetry per inducer).
    pub fn drag(&self) -> &DragInducerSet {
        &self.drag
    }

    /// Simulation time, s.
    pub fn time_s(&self) -> f64 {
        self.core.time_s()
    }

    fn axis_world(&self) -> Vector {
        self.robot.world.bodies[self.body].position().rotation * Vector::Y
    }

    /// `(θ1, ω1, φ̇)` as the IMU and the motor encoder read them.
    fn reading(&self) -> (f64, f64, f64) {
        let b = &self.robot.world.bodies;
        let axis = self.axis_world();
        let omega1 = b[self.leg].angvel().dot(axis) as f64;
        let tail_speed = b[self.tail].angvel().dot(axis) as f64;
        (self.robot.planar_theta1(), omega1, tail_speed)
    }

    fn foot_sample(&self) -> FootSample {
        let b = &self.robot.world.bodies;
        let leg = &b[self.leg];
        let p = leg.position() * self.foot_in_body - self.foot_start;
        let z = leg.position().rotation * Vector::Z;
        let x = leg.position().rotation * Vector::X;
        let mut out = FootSample {
            slip_x_m: p.x as f64,
            slip_y_m: p.y as f64,
            lift_m: p.z as f64,
            roll_deg: (-(z.y as f64))
                .atan2((z.x as f64).hypot(z.z as f64))
                .to_degrees(),
            yaw_deg: (x.y as f64).atan2(x.x as f64).to_degrees(),
            ..Default::default()
        };
        let (Some(foot), Some(ground)) = (self.foot, self.robot.ground_collider) else {
            return out;
        };
        let f = crate::rapier::contacts::pair_forces(
            &self.robot.world,
            foot,
            ground,
            self.options.dt_s,
        );
        out.normal_force_n = f.normal_force_n;
        out.friction_ratio = f.friction_ratio();
        out
    }

    /// One step; returns the sample of the state at the step's start, and the foot after the step.
    pub fn step(&mut self) -> Result<(Sample, FootSample), RobotError> {
        runner::step(self)
    }

    /// Runs for `duration_s`, stopping early at a fall. A state gone non-finite or out of the
    /// energy envelope of [`crate::blowup`] is [`RobotError::BlowUp`]: a solver blow-up is never
    /// reported as a fall. More than [`crate::blowup::MAX_RECORDED_STEPS`] steps are refused
    /// before anything is allocated.
    pub fn run(self, duration_s: f64) -> Result<MonopodRun, RobotError> {
        match self.run_to_failure(duration_s) {
            (_, Some(e)) => Err(e),
            (run, None) => Ok(run),
        }
    }

    /// As [`Self::run`], but a run that blows up keeps its samples up to the step before: the
    /// error comes back beside them.
    pub fn run_to_failure(mut self, duration_s: f64) -> (MonopodRun, Option<RobotError>) {
        let (run, error) = runner::run_to_failure(&mut self, duration_s);
        let (samples, foot) = run.samples.into_iter().unzip();
        let run = MonopodRun {
            samples,
            foot,
            fell_at_s: run.fell_at_s,
        };
        (run, error)
    }
}

/// The monopod's command: the motor torque and the reading it came from.
pub struct MonopodCommand {
    theta1: f64,
    omega1: f64,
    tail_speed: f64,
    tau: f64,
    axis: Vector,
}

impl runner::Command for MonopodCommand {
    fn torque_nm(&self) -> [f64; 2] {
        [self.tau, 0.0]
    }

    fn motor_speed_rad_s(&self) -> [f64; 2] {
        [self.tail_speed - self.omega1, 0.0]
    }
}

impl Rig for MonopodSim {
    type Command = MonopodCommand;
    type Sample = (Sample, FootSample);

    fn core(&self) -> &RunCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut RunCore {
        &mut self.core
    }

    fn world_and_drag(&mut self) -> (&mut rapier3d::pipeline::PhysicsWorld, &mut DragInducerSet) {
        (&mut self.robot.world, &mut self.drag)
    }

    fn command(&mut self) -> MonopodCommand {
        let (theta1, omega1, tail_speed) = self.reading();
        let tau = self.controller.motor_torque(&BodyReading {
            theta1,
            omega1,
            motor_speed: tail_speed - omega1,
        });
        MonopodCommand {
            theta1,
            omega1,
            tail_speed,
            tau,
            axis: self.axis_world(),
        }
    }

    fn actuate(&mut self, c: &MonopodCommand, force: nalgebra::Vector3<f64>) {
        let (axis, tau) = (c.axis, c.tau);
        let bodies = &mut self.robot.world.bodies;
        let tail = &mut bodies[self.tail];
        tail.reset_torques(true);
        tail.add_torque(axis * tau as Real, true);
        let body = &mut bodies[self.body];
        body.reset_torques(true);
        body.add_torque(-axis * tau as Real, true);
        body.reset_forces(true);
        if force.x != 0.0 {
            body.add_force(Vector::X * force.x as Real, true);
        }
    }

    fn pushed_body(&self) -> RigidBodyHandle {
        self.body
    }

    fn before_physics(&mut self, _: &MonopodCommand) {
        if self.options.spin_only_airspeed {
            // The air moves with the tail's axle (its centre of mass) this step.
            let v = self.robot.world.bodies[self.tail].linvel();
            self.drag
                .set_wind(Box::new(crate::aero::UniformWind(v.as_dvec3())));
        }
    }

    fn sample(&mut self, c: &MonopodCommand, t: f64) -> (Sample, FootSample) {
        let axis = crate::robots::two_axis::v64(c.axis);
        let tau_aero: f64 = -self
            .tail_inducers
            .iter()
            .filter_map(|&h| self.drag.telemetry(h))
            .map(|tm| nalgebra::Vector3::from(tm.torque_com_world).dot(&axis))
            .sum::<f64>();
        let meter = &self.core.meters.meters()[0];
        let sample = Sample {
            t,
            theta1: c.theta1,
            omega1: c.omega1,
            theta2: self.core.meters.angle_rad()[0],
            omega2: c.tail_speed - c.omega1,
            tail_speed: c.tail_speed,
            tau_motor: c.tau,
            tau_aero,
            energy_abs: meter.energy().mechanical_j,
            energy_signed: meter.signed_j(),
        };
        (sample, self.foot_sample())
    }

    fn motor_speeds(&self) -> [f64; 2] {
        let (_, omega1, tail_speed) = self.reading();
        [tail_speed - omega1, 0.0]
    }

    fn blow_up_text(
        &self,
        (s, _): &(Sample, FootSample),
        gain: Option<f64>,
        supplied: f64,
    ) -> (String, String) {
        let what = match gain {
            Some(gain) => format!(
                "the mechanical energy rose {gain:.4e} J above its start, while the motor and the \
                 pushes supplied {supplied:.4e} J (theta1 rate {} rad/s, tail speed {} rad/s)",
                crate::files::short((s.omega1 * 10.0).round() / 10.0),
                crate::files::short((s.tail_speed * 10.0).round() / 10.0)
            ),
            None => format!(
                "the state went non-finite (theta1 = {}, omega1 = {}, tail speed = {}, motor \
                 torque = {})",
                crate::files::short(s.theta1),
                crate::files::short(s.omega1),
                crate::files::short(s.tail_speed),
                crate::files::short(s.tau_motor)
            ),
        };
        let cause = format!(
            "rapier's contact and joint solver diverged at dt {:.3} ms with {} solver \
             iterations: use a smaller rapier.dt_s or more rapier.solver_iterations (or \
             smaller motor torques, gains or pushes)",
            self.core.dt_s * 1e3,
            self.core.solver_iterations
        );
        (what, cause)
    }
}

impl runner::RunSample for (Sample, FootSample) {
    fn time_s(&self) -> f64 {
        self.0.t
    }

    fn tilt_rad(&self) -> f64 {
        (self.0.theta1 - std::f64::consts::PI).abs()
    }

    fn finite(&self) -> bool {
        self.0.is_finite()
    }
}
