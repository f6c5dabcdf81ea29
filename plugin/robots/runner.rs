//! The one runner of the 3D robots: what every balancing robot does around rapier's step, written
//! once. A robot ([`Rig`]) says what the law reads and commands, how its motors act, and what a
//! step's sample holds; the runner ([`RunCore`], [`step`], [`run_to_failure`]) holds the rest:
//!
//! - the step and the time;
//! - the push schedule ([`Pushes`]): an impulse delivered as a force over the step it falls in,
//!   and the pushes' largest possible work `∫ |F| |v| dt`;
//! - the motor meter ([`MotorMeters`]): each motor's energies ([`EnergyMeter`]) and angle, as
//!   trapezoids between the motor speeds at a step's start and end under its torque;
//! - the energy check ([`EnergyCheck`]) with its one slack, and the blow-up check;
//! - the fall limit, and one run of samples ([`Run`]).
//!
//! The monopod ([`super::monopod::MonopodSim`]), the two-tail robot ([`super::two_axis::TwoAxisSim`])
//! and any robot on its support ([`super::balance::BalanceSim`]) are rigs of this runner.
//!
//! # The energy check's slack
//!
//! In still air, drag and friction only take energy out, the motors supply at most `∫ |τ ω2| dt`
//! and the pushes at most `∫ |F| |v| dt` ([`crate::blowup`]). What a correct step can still add
//! is the solver's error: contact and joint corrections that move bodies by a fraction of their
//! size. The slack is the largest change of potential energy a rigid motion about the support
//! can make, with a margin: the robot's weight lifted over twice its size, `m g (2 r + 5 cm)`,
//! where `r` is the largest distance from the support's contact point to a body's centre of mass
//! at the start. A diverging solver leaves it within a few steps by orders of magnitude; a
//! correct run at any step stays far inside it.

use nalgebra::Vector3;
use rapier3d::prelude::*;

use crate::blowup::{energy_out_of_envelope, initial_capacity, BlowUp};
use crate::control::DcLimit;
use crate::design::EnergyMeter;
use crate::drag::DragInducerSet;
use crate::robots::monopod::{recorded_steps, RobotError};

/// A push: an impulse `impulse_n_s` (N·s, world) at `time_s`, delivered as a force over the step
/// that starts within half a step of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushAt {
    /// When, s.
    pub time_s: f64,
    /// Impulse, N·s, world.
    pub impulse_n_s: Vector3<f64>,
}

/// The push schedule and the pushes' work so far.
#[derive(Clone, Debug, Default)]
pub struct Pushes {
    schedule: Vec<PushAt>,
    next: usize,
    work_j: f64,
}

impl Pushes {
    /// The schedule, in time order.
    pub fn new(schedule: Vec<PushAt>) -> Self {
        Self {
            schedule,
            next: 0,
            work_j: 0.0,
        }
    }

    /// The force of the push due in the step `[t, t + dt]` (the next one within half a step of
    /// `t`), N; zero when none is due. Each push is delivered once.
    pub fn due(&mut self, t: f64, dt: f64) -> Vector3<f64> {
        match self.schedule.get(self.next) {
            Some(p) if p.time_s <= t + 0.5 * dt => {
                self.next += 1;
                p.impulse_n_s / dt
            }
            _ => Vector3::zeros(),
        }
    }

    /// Adds the largest work a force `force` can do over a step of `dt` on a point whose
    /// velocity went from `v_before` to `v_after`: `|F| (|v0| + |v1|) dt / 2`.
    pub fn add_work(
        &mut self,
        force: Vector3<f64>,
        v_before: Vector3<f64>,
        v_after: Vector3<f64>,
        dt: f64,
    ) {
        if force != Vector3::zeros() {
            self.work_j += force.norm() * 0.5 * (v_before.norm() + v_after.norm()) * dt;
        }
    }

    /// `∫ |F| |v| dt` so far, J.
    pub fn work_j(&self) -> f64 {
        self.work_j
    }
}

/// Each motor's meter and angle: trapezoids between a step's start and end.
#[derive(Clone, Copy, Debug)]
pub struct MotorMeters {
    meters: [EnergyMeter; 2],
    angle_rad: [f64; 2],
    motors: usize,
}

impl MotorMeters {
    /// `motors` (1 or 2) meters at zero, each on the envelope `dc` (`None`: an ideal source).
    pub fn new(motors: usize, dc: Option<DcLimit>) -> Self {
        Self {
            meters: [EnergyMeter::new(dc); 2],
            angle_rad: [0.0; 2],
            motors: motors.min(2),
        }
    }

    /// Adds a step of `dt` under the torques `tau` from the motor speeds `start` to `end`.
    pub fn add(&mut self, tau: [f64; 2], start: [f64; 2], end: [f64; 2], dt: f64) {
        for i in 0..self.motors {
            self.meters[i].add((tau[i], start[i]), (tau[i], end[i]), dt);
            self.angle_rad[i] += 0.5 * (start[i] + end[i]) * dt;
        }
    }

    /// The meters (the unused second one stays at zero).
    pub fn meters(&self) -> &[EnergyMeter; 2] {
        &self.meters
    }

    /// Each motor's angle (the rotor against its mount) since the start, rad.
    pub fn angle_rad(&self) -> [f64; 2] {
        self.angle_rad
    }

    /// The motors' mechanical work `∫ |τ ω2| dt` so far, J.
    pub fn mechanical_j(&self) -> f64 {
        EnergyMeter::mechanical_sum(&self.meters[..self.motors])
    }
}

/// The energy envelope of a run (see the module docs for the slack).
#[derive(Clone, Copy, Debug)]
pub struct EnergyCheck {
    start_j: f64,
    slack_j: f64,
    /// Only in still air: a wind can supply energy that no meter counts.
    still_air: bool,
}

impl EnergyCheck {
    /// The check of a world at its start, supported at `support` (world): its mechanical energy
    /// now, and the slack `m g (2 r + 5 cm)` of its dynamic bodies.
    pub fn new(
        world: &rapier3d::pipeline::PhysicsWorld,
        support: Vector3<f64>,
        still_air: bool,
    ) -> Self {
        let (mut mass, mut size) = (0.0f64, 0.0f64);
        for (_, b) in world.bodies.iter().filter(|(_, b)| b.is_dynamic()) {
            mass += b.mass() as f64;
            let c = b.center_of_mass();
            let c = Vector3::new(c.x as f64, c.y as f64, c.z as f64);
            size = size.max((c - support).norm());
        }
        let g = world.gravity.length() as f64;
        Self {
            start_j: crate::rapier::energy::mechanical_energy_j(world),
            slack_j: mass * g * (2.0 * size + 0.05) + 1e-12,
            still_air,
        }
    }

    /// The same check with `energy_j` more at the start (a state the world's bodies do not
    /// hold, e.g. rotors' spins).
    pub fn plus_start_j(mut self, energy_j: f64) -> Self {
        self.start_j += energy_j;
        self
    }

    /// The slack, J.
    pub fn slack_j(&self) -> f64 {
        self.slack_j
    }

    /// The energy gained since the start when the world holds `energy_j`, if it is out of the
    /// envelope with `supplied_j` supplied.
    fn exceeded(&self, energy_j: f64, supplied_j: f64) -> Option<f64> {
        let gain = energy_j - self.start_j;
        (self.still_air && energy_out_of_envelope(gain, supplied_j, self.slack_j)).then_some(gain)
    }
}

/// What the runner keeps for any rig.
#[derive(Clone, Debug)]
pub struct RunCore {
    /// The step, s.
    pub dt_s: f64,
    /// rapier's solver iterations (sub-steps) per step, for a blow-up's advice.
    pub solver_iterations: usize,
    /// Steps taken.
    pub steps: u64,
    /// The pushes.
    pub pushes: Pushes,
    /// The motors.
    pub meters: MotorMeters,
    /// The energy check.
    pub check: EnergyCheck,
    /// Tilt from upright beyond which the robot has fallen, rad.
    pub fall_tilt_rad: f64,
}

impl RunCore {
    /// The time now, s.
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }
}

/// What a law asks for at a step's start.
pub trait Command {
    /// Each motor's torque, N·m (`+τ a` on the tail, `−τ a` on its mount).
    fn torque_nm(&self) -> [f64; 2];
    /// Each motor's speed (the tail against its mount), rad/s.
    fn motor_speed_rad_s(&self) -> [f64; 2];
}

/// What the runner reads of a step's sample.
pub trait RunSample {
    /// The time of the step's start, s.
    fn time_s(&self) -> f64;
    /// The tilt from upright, rad (against the fall limit).
    fn tilt_rad(&self) -> f64;
    /// Whether every recorded value is finite.
    fn finite(&self) -> bool;
}

/// A robot the runner can step: its world, its law and its sample.
pub trait Rig {
    /// What the law commands at a step's start.
    type Command: Command;
    /// One step's record.
    type Sample: Copy + RunSample;

    /// The runner's state.
    fn core(&self) -> &RunCore;
    /// The runner's state, to change.
    fn core_mut(&mut self) -> &mut RunCore;
    /// The world and its drag set.
    fn world_and_drag(&mut self) -> (&mut rapier3d::pipeline::PhysicsWorld, &mut DragInducerSet);
    /// The law's command from what it reads now.
    fn command(&mut self) -> Self::Command;
    /// Applies the command's torques and the push `force` (N, world) for the coming step.
    fn actuate(&mut self, command: &Self::Command, force: Vector3<f64>);
    /// The body a push acts on.
    fn pushed_body(&self) -> RigidBodyHandle;
    /// Anything the rig records or sets just before rapier's step (e.g. a momentum budget).
    fn before_physics(&mut self, _command: &Self::Command) {}
    /// rapier's step with the drag (and whatever else the rig steps with it).
    fn physics(&mut self) -> Result<(), RobotError> {
        let (world, drag) = self.world_and_drag();
        drag.step_world(world)?;
        Ok(())
    }
    /// The mechanical energy now, J: every dynamic body's kinetic and gravitational energy
    /// (and whatever else the rig's state holds).
    fn energy_j(&mut self) -> f64 {
        crate::rapier::energy::mechanical_energy_j(self.world_and_drag().0)
    }
    /// The step's sample, after rapier's step; `t` is the step's start. The meters still hold
    /// the energies at the step's start.
    fn sample(&mut self, command: &Self::Command, t: f64) -> Self::Sample;
    /// The motor speeds now, rad/s.
    fn motor_speeds(&self) -> [f64; 2];
    /// The blow-up's description: what left the envelope (`gain_j` is `None` for a non-finite
    /// state), and the likely cause with what to change.
    fn blow_up_text(
        &self,
        sample: &Self::Sample,
        gain_j: Option<f64>,
        supplied_j: f64,
    ) -> (String, String);
}

/// Whether a two-motor sample's tilt, torques and tail speeds are all finite.
pub fn finite_state(tilt_deg: f64, torque_nm: &[f64; 2], tail_speed_rad_s: &[f64; 2]) -> bool {
    tilt_deg.is_finite()
        && torque_nm
            .iter()
            .chain(tail_speed_rad_s)
            .all(|x| x.is_finite())
}

/// A solver blow-up's text: what left the envelope (`gain_j` `None`: a non-finite state)
/// against what the motors and pushes supplied, and the cause at `core`'s step with `advice`.
pub fn solver_blow_up_text(
    core: &RunCore,
    gain_j: Option<f64>,
    supplied_j: f64,
    advice: &str,
) -> (String, String) {
    let what = match gain_j {
        Some(g) => crate::robots::monopod::divergence(true, g, supplied_j, "the motors and pushes"),
        None => crate::robots::monopod::divergence(false, 0.0, supplied_j, ""),
    };
    let cause = format!(
        "rapier's contact and joint solver diverged at dt {:.3} ms with {} solver iterations: \
         {advice}",
        core.dt_s * 1e3,
        core.solver_iterations
    );
    (what, cause)
}

/// A finished run: its samples, and when it fell.
#[derive(Clone, Debug, PartialEq)]
pub struct Run<S> {
    /// One per step, the state at the step's start.
    pub samples: Vec<S>,
    /// When the robot fell (its tilt beyond the fall limit), s.
    pub fell_at_s: Option<f64>,
}

impl<S> Default for Run<S> {
    fn default() -> Self {
        Self {
            samples: Vec::new(),
            fell_at_s: None,
        }
    }
}

fn velocity<R: Rig>(rig: &mut R, body: RigidBodyHandle) -> Vector3<f64> {
    let v = rig.world_and_drag().0.bodies[body].linvel();
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// One step of `rig`: the law's command, the push, rapier's step with the drag, the sample of
/// the state at the step's start, the motor meters.
pub fn step<R: Rig>(rig: &mut R) -> Result<R::Sample, RobotError> {
    let (dt, t) = (rig.core().dt_s, rig.core().time_s());
    let command = rig.command();
    let force = rig.core_mut().pushes.due(t, dt);
    rig.actuate(&command, force);
    let pushed = rig.pushed_body();
    let v_before = velocity(rig, pushed);
    rig.before_physics(&command);
    rig.physics()?;
    let v_after = velocity(rig, pushed);
    rig.core_mut().pushes.add_work(force, v_before, v_after, dt);
    let sample = rig.sample(&command, t);
    let end = rig.motor_speeds();
    let tau = command.torque_nm();
    let start = command.motor_speed_rad_s();
    let core = rig.core_mut();
    core.meters.add(tau, start, end, dt);
    core.steps += 1;
    Ok(sample)
}

/// The blow-up at the step just taken, if its sample is non-finite or the world's energy left
/// the envelope.
pub fn blow_up<R: Rig>(rig: &mut R, sample: &R::Sample) -> Option<BlowUp> {
    let supplied = rig.core().meters.mechanical_j() + rig.core().pushes.work_j();
    let gain = if sample.finite() {
        let energy = rig.energy_j();
        Some(rig.core().check.exceeded(energy, supplied)?)
    } else {
        None
    };
    let (what, cause) = rig.blow_up_text(sample, gain, supplied);
    Some(BlowUp {
        engine: "rapier",
        step: rig.core().steps.saturating_sub(1) as usize,
        t_s: sample.time_s(),
        what,
        cause,
    })
}

/// Runs `rig` for `duration_s` into `run`, stopping at a fall; a blow-up stops it with the
/// samples before it kept.
pub fn run_into<R: Rig>(
    rig: &mut R,
    duration_s: f64,
    run: &mut Run<R::Sample>,
) -> Result<(), RobotError> {
    let steps = recorded_steps(duration_s, rig.core().dt_s)?;
    run.samples.reserve(initial_capacity(steps));
    for _ in 0..steps {
        let s = step(rig)?;
        if let Some(b) = blow_up(rig, &s) {
            return Err(RobotError::BlowUp(Box::new(b)));
        }
        let fell = s.tilt_rad() > rig.core().fall_tilt_rad;
        run.samples.push(s);
        if fell {
            run.fell_at_s = Some(s.time_s());
            break;
        }
    }
    Ok(())
}

/// Runs `rig` for `duration_s`, stopping at a fall; a run that blows up keeps its samples up to
/// the step before, and the error comes back beside them.
pub fn run_to_failure<R: Rig>(
    rig: &mut R,
    duration_s: f64,
) -> (Run<R::Sample>, Option<RobotError>) {
    let mut run = Run::default();
    let error = run_into(rig, duration_s, &mut run).err();
    (run, error)
}
