//! [`TailBalancerPlugin`]: the [`control`](aerotail::control) balance law driving a tail's motor
//! ([`TailBalancer`]), two tails balancing pitch and roll ([`TwoAxisBalancer`]), or the general
//! law of [`aerotail::robots::balance`] on any robot with one or two tails ([`Balancer`]).

use std::collections::HashMap;

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_rapier3d::plugin::context::RapierRigidBodySet;
use bevy_rapier3d::plugin::{
    PhysicsSet, RapierConfiguration, RapierContextEntityLink, SimulationToRenderTime, TimestepMode,
};
use bevy_rapier3d::prelude::RapierRigidBodyHandle;
use bevy_rapier3d::rapier::dynamics::{RigidBody, RigidBodyHandle, RigidBodySet};
use bevy_rapier3d::rapier::math::Vector;

use super::drag::DragSystems;
use super::step::frame_dt;
use aerotail::control::{
    BalanceController, BodyReading, ControlModel, MotorLimits, PdGains, TwoAxisController,
    TwoAxisReading,
};
use aerotail::planar::EquationSet;
use aerotail::robots::balance::{BalanceLaw, BalanceReading};

/// The balancer's systems: `Actuate` after [`PhysicsSet::SyncBackend`] and before
/// [`DragSystems::Apply`] (so the drag solve knows the motor torque of the step), `Release`
/// after [`DragSystems::Finish`] and before [`PhysicsSet::Writeback`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TailBalancerSystems {
    /// Reads the body like an IMU and adds `+τ` on the tail and `−τ` on the body.
    Actuate,
    /// Takes the motor torque back out and writes [`TailBalancerTelemetry`].
    Release,
}

/// Balances a body on a tail's motor with the paper's computed-torque PD law
/// ([`BalanceController::motor_torque`]).
///
/// Each physics step it reads the body's pitch `ψ` and pitch rate about the joint axis, as an
/// IMU would: `ψ` is the angle from the world's up (`−gravity`) to the body's
/// [`up_local`](Self::up_local) axis about the joint axis `a` (the body's
/// [`axis_local`](Self::axis_local) in world), so the law's leg angle is `θ1 = π + ψ` and
/// `ω1 = ω_body · a`. It then applies the motor torque `τ` as `+τ a` on the tail and `−τ a` on the
/// body for that step only (the revolute joint between them is the user's, about `a`). Put the
/// component on any entity, for example the robot's root.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component)]
#[require(TailBalancerTelemetry)]
pub struct TailBalancer {
    /// The balanced rigid body (the leg with the body on it).
    pub body: Entity,
    /// The tail's rigid body, on a revolute joint about `axis_local` to the body.
    pub tail: Entity,
    /// The joint axis in the body's frame. Default `+y` (pitch, URDF convention).
    pub axis_local: Vec3,
    /// The body's up axis in its own frame (foot to body). Default `+z`.
    pub up_local: Vec3,
    /// Proportional gain `Kp`, 1/s².
    pub kp: f64,
    /// Derivative gain `Kd`, 1/s.
    pub kd: f64,
    /// Target leg angle `θd`, rad. Default π (upright).
    pub target_rad: f64,
    /// `Jb` of the law, kg·m² ([`ControlModel::body_inertia_kg_m2`]).
    pub body_inertia_kg_m2: f64,
    /// `G` of the law, N·m ([`ControlModel::gravity_coefficient_nm`]).
    pub gravity_coefficient_nm: f64,
    /// The equations of the law: corrected (default) or the paper's printed gravity sign (not
    /// reflected: the plugin crate knows no Bevy).
    #[reflect(ignore)]
    pub equations: EquationSet,
    /// Peak motor torque, N·m. Default `None` (ideal motor).
    pub max_torque_nm: Option<f64>,
    /// Peak motor shaft speed, rad/s. Default `None`.
    pub max_speed_rad_s: Option<f64>,
    /// Drive the motor. Default `true`; `false` leaves the joint free.
    pub enabled: bool,
}

impl TailBalancer {
    /// A balancer of `body` on `tail` with `gains` and `model`, upright target, pitch about `+y`.
    pub fn new(body: Entity, tail: Entity, gains: PdGains, model: ControlModel) -> Self {
        Self {
            body,
            tail,
            axis_local: Vec3::Y,
            up_local: Vec3::Z,
            kp: gains.kp,
            kd: gains.kd,
            target_rad: std::f64::consts::PI,
            body_inertia_kg_m2: model.body_inertia_kg_m2,
            gravity_coefficient_nm: model.gravity_coefficient_nm,
            equations: model.equations,
            max_torque_nm: None,
            max_speed_rad_s: None,
            enabled: true,
        }
    }

    /// The law as [`control`](aerotail::control) defines it.
    pub fn controller(&self) -> BalanceController {
        let mut c = BalanceController::new(
            PdGains {
                kp: self.kp,
                kd: self.kd,
            },
            ControlModel {
                body_inertia_kg_m2: self.body_inertia_kg_m2,
                gravity_coefficient_nm: self.gravity_coefficient_nm,
                equations: self.equations,
                geared_rotor: None,
            },
        );
        c.target_rad = self.target_rad;
        c.limits = MotorLimits {
            max_torque_nm: self.max_torque_nm,
            max_speed_rad_s: self.max_speed_rad_s,
            dc: None,
        };
        c
    }
}

/// What a [`TailBalancer`] measured and did in the last physics step.
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Component, Default)]
pub struct TailBalancerTelemetry {
    /// Simulated time of the balancer, s (sum of the steps it drove).
    pub time_s: f64,
    /// The law's leg angle `θ1 = π + ψ` at the start of the step, rad (upright = π).
    pub theta1_rad: f64,
    /// Tilt from upright after the step, `ψ`, rad.
    pub tilt_rad: f64,
    /// Body pitch rate after the step, rad/s.
    pub body_rate_rad_s: f64,
    /// Tail speed about the joint axis after the step (absolute, `φ̇`), rad/s.
    pub tail_speed_rad_s: f64,
    /// Motor shaft speed `ω2 = φ̇ − ω1` after the step, rad/s.
    pub motor_speed_rad_s: f64,
    /// Motor torque on the tail in the step, N·m.
    pub motor_torque_nm: f64,
    /// Motor energy `∫|τ ω2| dt`, J.
    pub energy_abs_j: f64,
    /// Signed motor energy `∫τ ω2 dt`, J.
    pub energy_signed_j: f64,
    /// Why the balancer did not act, if it did not.
    pub problem: Option<String>,
}

/// A torque written for the step in flight, to be taken out after it.
#[derive(Clone, Copy, Debug)]
struct Written {
    handle: RigidBodyHandle,
    saved: Vector,
    written: Vector,
    torque: Vector,
}

#[derive(Clone, Copy, Debug)]
struct InFlight {
    context: Entity,
    body: Written,
    tail: Written,
    axis_world: Vec3,
    axis_local: Vec3,
    up_world: Vec3,
    up_local: Vec3,
    torque_nm: f64,
    theta1: f64,
    dt: f32,
}

#[derive(Resource, Default)]
struct BalancerBackend {
    in_flight: HashMap<Entity, InFlight>,
    in_flight_two_axis: HashMap<Entity, InFlightTwoAxis>,
    in_flight_any: HashMap<Entity, InFlightAny>,
}

/// Balances a body on two tails, pitch and roll, with the two-axis law of
/// [`aerotail::control::two_axis`] (a point foot: the robot of `aerotail urdf --tails 2`).
///
/// Each physics step it reads the body's orientation and angular velocity (an IMU) and each
/// tail's spin about its axis (encoders), asks [`TwoAxisController::torques`] for both motor
/// torques, and applies each as `+τ a` on its tail and `−τ a` on the body for that step only.
/// The world's up is `−gravity`. Build the controller with the robot's model, for example the
/// one [`aerotail::robots::two_axis::TwoAxisSim`] computes from the same URDF.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(TwoAxisBalancerTelemetry)]
pub struct TwoAxisBalancer {
    /// The balanced rigid body (leg and body).
    pub body: Entity,
    /// The tails' rigid bodies: (pitch, roll).
    pub tails: [Entity; 2],
    /// Each tail's joint axis in the body's frame. Default `+y` (pitch) and `+x` (roll).
    pub axes_local: [Vec3; 2],
    /// The body's up axis (foot to body) in its frame. Default `+z`.
    pub up_local: Vec3,
    /// The law, with the robot's model and the compensations.
    pub controller: TwoAxisController,
    /// Drive the motors. Default `true`.
    pub enabled: bool,
}

impl TwoAxisBalancer {
    /// A balancer of `body` on the pitch and roll `tails` with `controller`, axes `+y`, `+x`.
    pub fn new(body: Entity, tails: [Entity; 2], controller: TwoAxisController) -> Self {
        Self {
            body,
            tails,
            axes_local: [Vec3::Y, Vec3::X],
            up_local: Vec3::Z,
            controller,
            enabled: true,
        }
    }
}

/// What a [`TwoAxisBalancer`] did in the last step.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct TwoAxisBalancerTelemetry {
    /// Simulated time of the balancer, s.
    pub time_s: f64,
    /// Tilt from upright after the step, rad.
    pub tilt_rad: f64,
    /// Motor torques in the step (pitch, roll), N·m.
    pub motor_torque_nm: [f64; 2],
    /// Tails' spins about their axes after the step, rad/s.
    pub tail_speed_rad_s: [f64; 2],
    /// Motor energy `∫|τ ω2| dt` per tail (trapezoid over each step, as the rapier runner), J.
    pub energy_abs_j: [f64; 2],
    /// Why the balancer did not act, if it did not.
    pub problem: Option<&'static str>,
}

#[derive(Clone, Copy, Debug)]
struct InFlightTwoAxis {
    context: Entity,
    body: Written,
    tails: [Written; 2],
    torque_nm: [f64; 2],
    motor_speed_start: [f64; 2],
    axes_local: [Vec3; 2],
    up_local: Vec3,
    up_world: Vec3,
    dt: f32,
}

/// What both balancers' `Actuate` systems read: the step mode and time, each entity's rapier
/// body and context, and each context's bodies and configuration.
#[derive(SystemParam)]
struct Physics<'w, 's> {
    mode: Res<'w, TimestepMode>,
    time: Res<'w, Time>,
    handles: Query<
        'w,
        's,
        (
            &'static RapierRigidBodyHandle,
            &'static RapierContextEntityLink,
        ),
    >,
    contexts: Query<
        'w,
        's,
        (
            &'static mut RapierRigidBodySet,
            &'static RapierConfiguration,
            Option<&'static SimulationToRenderTime>,
        ),
    >,
}

/// The bodies of a balancer's entities in their one rapier context, for the coming step.
struct Step<'a, const N: usize> {
    context: Entity,
    bodies: &'a mut RigidBodySet,
    handles: [RigidBodyHandle; N],
    dt: f32,
    up_world: Vec3,
}

impl Physics<'_, '_> {
    /// `entities`' rapier bodies, which must share one context. `Err` says what is missing;
    /// `Ok(None)`: no step runs in this frame (or the context is gone).
    fn step_of<const N: usize>(
        &mut self,
        entities: [Entity; N],
    ) -> Result<Option<Step<'_, N>>, &'static str> {
        let mut links = [(RigidBodyHandle::invalid(), Entity::PLACEHOLDER); N];
        for (link, &e) in links.iter_mut().zip(&entities) {
            let (h, l) = self
                .handles
                .get(e)
                .map_err(|_| "the body or a tail has no rapier rigid body (yet)")?;
            *link = (h.0, l.0);
        }
        let context = links[0].1;
        if links.iter().any(|l| l.1 != context) {
            return Err("the body and its tail(s) are in different rapier contexts");
        }
        let Ok((set, config, sim_to_render)) = self.contexts.get_mut(context) else {
            return Ok(None);
        };
        let Some(dt) = frame_dt(&self.mode, &self.time, config, sim_to_render) else {
            return Ok(None);
        };
        let up_world = (-config.gravity).normalize_or(Vec3::Z);
        let bodies = &mut set.into_inner().bodies;
        if links.iter().any(|l| bodies.get(l.0).is_none()) {
            return Ok(None);
        }
        Ok(Some(Step {
            context,
            bodies,
            handles: links.map(|l| l.0),
            dt,
            up_world,
        }))
    }
}

/// The two-axis law's reading of a body and its tails in a world whose up is `up_world` (the
/// law's `ẑ`: the reading is rotated so that `up_world` becomes `+z`).
fn two_axis_reading(
    body: &RigidBody,
    tails: [&RigidBody; 2],
    axes_local: [Vec3; 2],
    up_local: Vec3,
    up_world: Vec3,
) -> TwoAxisReading {
    let to_z = Quat::from_rotation_arc(up_world, Vec3::Z);
    let rot = body.position().rotation;
    let axes = axes_local.map(|a| (rot * a).normalize_or(Vec3::X));
    let leg_to_world = to_z * rot;
    let m = Mat3::from_quat(leg_to_world);
    TwoAxisReading {
        up: (to_z * (rot * up_local).normalize_or(Vec3::Z)).as_dvec3(),
        axes: axes.map(|a| (to_z * a).as_dvec3()),
        omega: (to_z * body.angvel()).as_dvec3(),
        tail_spin: [0, 1].map(|i| tails[i].angvel().dot(axes[i]) as f64),
        leg_to_world: m.as_dmat3(),
    }
}

fn actuate_two_axis(
    mut backend: ResMut<BalancerBackend>,
    mut physics: Physics,
    mut balancers: Query<(Entity, &TwoAxisBalancer, &mut TwoAxisBalancerTelemetry)>,
) {
    backend.in_flight_two_axis.clear();
    for (entity, b, mut telemetry) in &mut balancers {
        if !b.enabled {
            continue;
        }
        let step = match physics.step_of([b.body, b.tails[0], b.tails[1]]) {
            Ok(Some(step)) => step,
            Ok(None) => continue,
            Err(problem) => {
                telemetry.problem = Some(problem);
                continue;
            }
        };
        let [body_h, p_h, r_h] = step.handles;
        let bodies = step.bodies;
        let (body, pitch_tail, roll_tail) = (&bodies[body_h], &bodies[p_h], &bodies[r_h]);
        let reading = two_axis_reading(
            body,
            [pitch_tail, roll_tail],
            b.axes_local,
            b.up_local,
            step.up_world,
        );
        let tau = b.controller.torques(&reading);
        if !tau.iter().all(|t| t.is_finite()) {
            telemetry.problem = Some("motor torque is not finite");
            continue;
        }
        let rot = body.position().rotation;
        let torques = [0, 1].map(|i| (rot * b.axes_local[i]).normalize_or(Vec3::X) * tau[i] as f32);
        let tails = [
            write(&mut bodies[p_h], p_h, torques[0]),
            write(&mut bodies[r_h], r_h, torques[1]),
        ];
        let body_w = write(&mut bodies[body_h], body_h, -(torques[0] + torques[1]));
        telemetry.problem = None;
        backend.in_flight_two_axis.insert(
            entity,
            InFlightTwoAxis {
                context: step.context,
                body: body_w,
                tails,
                torque_nm: tau,
                motor_speed_start: reading.motor_speed(),
                axes_local: b.axes_local,
                up_local: b.up_local,
                up_world: step.up_world,
                dt: step.dt,
            },
        );
    }
}

fn release_two_axis(
    mut backend: ResMut<BalancerBackend>,
    mut contexts: Query<&mut RapierRigidBodySet>,
    mut balancers: Query<&mut TwoAxisBalancerTelemetry>,
) {
    for (entity, f) in backend.in_flight_two_axis.drain() {
        let Ok(mut set) = contexts.get_mut(f.context) else {
            continue;
        };
        let bodies = &mut set.bodies;
        for w in f.tails.iter().chain([&f.body]) {
            if let Some(rb) = bodies.get_mut(w.handle) {
                take_back(rb, w);
            }
        }
        let (Some(body), Some(p), Some(r)) = (
            bodies.get(f.body.handle),
            bodies.get(f.tails[0].handle),
            bodies.get(f.tails[1].handle),
        ) else {
            continue;
        };
        let Ok(mut t) = balancers.get_mut(entity) else {
            continue;
        };
        let reading = two_axis_reading(body, [p, r], f.axes_local, f.up_local, f.up_world);
        let w2 = reading.motor_speed();
        let dt = f.dt as f64;
        t.time_s += dt;
        t.tilt_rad = reading.tilt_rad();
        t.motor_torque_nm = f.torque_nm;
        t.tail_speed_rad_s = reading.tail_spin;
        // The trapezoid over the step, as the rapier runner's.
        let steps = f.torque_nm.iter().zip(f.motor_speed_start).zip(w2);
        for (e, ((tau, start), end)) in t.energy_abs_j.iter_mut().zip(steps) {
            *e += 0.5 * ((tau * start).abs() + (tau * end).abs()) * dt;
        }
    }
}

/// The [`TailBalancer`] component's systems. Add it after `RapierPhysicsPlugin`, in its schedule.
pub struct TailBalancerPlugin {
    schedule: Interned<dyn ScheduleLabel>,
}

impl Default for TailBalancerPlugin {
    fn default() -> Self {
        Self {
            schedule: PostUpdate.intern(),
        }
    }
}

impl TailBalancerPlugin {
    /// Runs the systems in `schedule`: the one `RapierPhysicsPlugin` runs in.
    #[must_use]
    pub fn in_schedule(mut self, schedule: impl ScheduleLabel) -> Self {
        self.schedule = schedule.intern();
        self
    }
}

impl Plugin for TailBalancerPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<TailBalancer>()
            .register_type::<TailBalancerTelemetry>()
            .init_resource::<BalancerBackend>()
            .configure_sets(
                self.schedule,
                TailBalancerSystems::Actuate
                    .after(PhysicsSet::SyncBackend)
                    .after(DragSystems::Sync)
                    .before(DragSystems::Apply)
                    .before(PhysicsSet::StepSimulation),
            )
            .configure_sets(
                self.schedule,
                TailBalancerSystems::Release
                    .after(PhysicsSet::StepSimulation)
                    .after(DragSystems::Finish)
                    .before(PhysicsSet::Writeback),
            )
            .add_systems(
                self.schedule,
                (
                    (actuate, actuate_two_axis, actuate_any).in_set(TailBalancerSystems::Actuate),
                    (release, release_two_axis, release_any).in_set(TailBalancerSystems::Release),
                ),
            );
    }
}

/// `ψ`: the angle from `up_world` to the body's up axis about `axis_world`, rad.
fn pitch(up_body_world: Vec3, axis_world: Vec3, up_world: Vec3) -> f64 {
    let side = axis_world.cross(up_world);
    (up_body_world.dot(side) as f64).atan2(up_body_world.dot(up_world) as f64)
}

fn write(rb: &mut RigidBody, handle: RigidBodyHandle, torque: Vector) -> Written {
    let saved = rb.user_torque();
    rb.add_torque(torque, true);
    Written {
        handle,
        saved,
        written: rb.user_torque(),
        torque,
    }
}

fn take_back(rb: &mut RigidBody, w: &Written) {
    if rb.user_torque() == w.written {
        rb.reset_torques(false);
        rb.add_torque(w.saved, false);
    } else {
        rb.add_torque(-w.torque, false);
    }
}

fn actuate(
    mut backend: ResMut<BalancerBackend>,
    mut physics: Physics,
    mut balancers: Query<(Entity, &TailBalancer, &mut TailBalancerTelemetry)>,
) {
    backend.in_flight.clear();
    for (entity, balancer, mut telemetry) in &mut balancers {
        if !balancer.enabled {
            continue;
        }
        let step = match physics.step_of([balancer.body, balancer.tail]) {
            Ok(Some(step)) => step,
            Ok(None) => continue,
            Err(problem) => {
                telemetry.problem = Some(problem.into());
                continue;
            }
        };
        let [body_h, tail_h] = step.handles;
        let bodies = step.bodies;
        let (body, tail) = (&bodies[body_h], &bodies[tail_h]);
        let (up_world, dt) = (step.up_world, step.dt);
        let rot = body.position().rotation;
        let axis_world = (rot * balancer.axis_local).normalize_or(Vec3::Y);
        let psi = pitch(rot * balancer.up_local, axis_world, up_world);
        let omega1 = body.angvel().dot(axis_world) as f64;
        let reading = BodyReading {
            theta1: std::f64::consts::PI + psi,
            omega1,
            motor_speed: (tail.angvel() - body.angvel()).dot(axis_world) as f64,
        };
        let tau = balancer.controller().motor_torque(&reading);
        if !tau.is_finite() {
            telemetry.problem = Some(format!("motor torque is not finite ({tau})"));
            continue;
        }
        let torque = axis_world * tau as f32;
        let tail_w = write(&mut bodies[tail_h], tail_h, torque);
        let body_w = write(&mut bodies[body_h], body_h, -torque);
        telemetry.problem = None;
        backend.in_flight.insert(
            entity,
            InFlight {
                context: step.context,
                body: body_w,
                tail: tail_w,
                axis_world,
                axis_local: balancer.axis_local,
                up_world,
                up_local: balancer.up_local,
                torque_nm: tau,
                theta1: reading.theta1,
                dt,
            },
        );
    }
}

fn release(
    mut backend: ResMut<BalancerBackend>,
    mut contexts: Query<&mut RapierRigidBodySet>,
    mut balancers: Query<&mut TailBalancerTelemetry>,
) {
    for (entity, f) in backend.in_flight.drain() {
        let Ok(mut set) = contexts.get_mut(f.context) else {
            continue;
        };
        let bodies = &mut set.bodies;
        if let Some(rb) = bodies.get_mut(f.tail.handle) {
            take_back(rb, &f.tail);
        }
        if let Some(rb) = bodies.get_mut(f.body.handle) {
            take_back(rb, &f.body);
        }
        let (Some(body), Some(tail)) = (bodies.get(f.body.handle), bodies.get(f.tail.handle))
        else {
            continue;
        };
        let Ok(mut t) = balancers.get_mut(entity) else {
            continue;
        };
        // The axis is fixed in the body: take it from the body's pose after the step.
        let axis = (body.position().rotation * f.axis_local).normalize_or(f.axis_world);
        let omega1 = body.angvel().dot(axis) as f64;
        let tail_speed = tail.angvel().dot(axis) as f64;
        let motor_speed = tail_speed - omega1;
        let dt = f.dt as f64;
        t.time_s += dt;
        t.theta1_rad = f.theta1;
        t.tilt_rad = pitch(body.position().rotation * f.up_local, axis, f.up_world);
        t.body_rate_rad_s = omega1;
        t.tail_speed_rad_s = tail_speed;
        t.motor_speed_rad_s = motor_speed;
        t.motor_torque_nm = f.torque_nm;
        t.energy_abs_j += (f.torque_nm * motor_speed).abs() * dt;
        t.energy_signed_j += f.torque_nm * motor_speed * dt;
    }
}

/// Balances any robot on its support with the engine-free law of
/// [`aerotail::robots::balance`] ([`BalanceLaw`]): two tails on a point foot, or one tail on a
/// line of two feet. [`spawn_balancing_robot`](crate::spawn_balancing_robot) spawns a
/// [`BalanceSim`](aerotail::robots::balance::BalanceSim)'s robot with one; or build the law with
/// that runner from the same URDF and put it on your own entities.
///
/// Each physics step it reads the root body's orientation and angular velocity (an IMU) and each
/// tail's angular velocity (encoders), asks [`BalanceLaw::command`] for the motor torques, and
/// applies each as `+τ a` on its tail and `−τ a` on the body the tail is mounted on, for that
/// step only (as [`TwoAxisBalancer`] does). The world's up is `−gravity`: the reading is turned
/// so that it is the law's `+z`.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(BalancerTelemetry)]
pub struct Balancer {
    /// The robot's root rigid body (the one whose frame the law's vectors are in).
    pub root: Entity,
    /// The tails' rigid bodies, in the law's order: both on a point support, the first on a
    /// line (the second `None`).
    pub tails: [Option<Entity>; 2],
    /// The rigid body each tail is mounted on (its joint's parent), which takes the motor's
    /// reaction `−τ a`. `None`: the root.
    pub mounts: [Option<Entity>; 2],
    /// The law's root frame in the root body's frame (identity when the root body's frame is the
    /// root link's, as [`spawn_urdf`](crate::spawn_urdf) makes it).
    pub root_frame: Quat,
    /// The law, with the robot's model, the gains and the limits.
    pub law: BalanceLaw,
    /// Drive the motors. Default `true`.
    pub enabled: bool,
}

impl Balancer {
    /// A balancer of `root` on `tails` (mounted on the root) with `law`.
    pub fn new(root: Entity, tails: [Option<Entity>; 2], law: BalanceLaw) -> Self {
        Self {
            root,
            tails,
            mounts: [None; 2],
            root_frame: Quat::IDENTITY,
            law,
            enabled: true,
        }
    }

    /// With the bodies the tails are mounted on.
    #[must_use]
    pub fn with_mounts(mut self, mounts: [Option<Entity>; 2]) -> Self {
        self.mounts = mounts;
        self
    }

    /// The entities a step reads: root, the two tails, the two mounts (an absent tail or mount
    /// is the root); `None` when a tail the law drives has no entity.
    fn entities(&self) -> Option<[Entity; 5]> {
        let n = self.law.tails();
        if self.tails[..n].iter().any(Option::is_none) {
            return None;
        }
        let or_root = |e: Option<Entity>| e.unwrap_or(self.root);
        Some([
            self.root,
            or_root(self.tails[0]),
            or_root(self.tails[1]),
            or_root(self.mounts[0]),
            or_root(self.mounts[1]),
        ])
    }
}

/// What a [`Balancer`] measured and did in the last physics step. Per-tail arrays hold zeros for
/// a tail the law does not drive.
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct BalancerTelemetry {
    /// Simulated time of the balancer, s (sum of the steps it drove).
    pub time_s: f64,
    /// Tilt from upright after the step, rad ([`BalanceLaw::tilt_rad`]: from the vertical on a
    /// point, signed about the line on a line).
    pub tilt_rad: f64,
    /// The error on each tail's axis after the step, rad.
    pub error_rad: [f64; 2],
    /// Motor torques in the step, N·m.
    pub motor_torque_nm: [f64; 2],
    /// Tails' spins about their axes after the step, rad/s.
    pub tail_speed_rad_s: [f64; 2],
    /// Motor speeds (tail relative to the root) after the step, rad/s.
    pub motor_speed_rad_s: [f64; 2],
    /// Motor energy `∫|τ ω2| dt` per tail (trapezoid over each step, as the rapier runner), J.
    pub energy_abs_j: [f64; 2],
    /// Why the balancer did not act, if it did not.
    pub problem: Option<String>,
}

#[derive(Clone, Debug)]
struct InFlightAny {
    context: Entity,
    written: Vec<Written>,
    /// Root and the two tails (an absent tail is the root).
    handles: [RigidBodyHandle; 3],
    law: BalanceLaw,
    root_frame: Quat,
    torque_nm: [f64; 2],
    motor_speed_start: [f64; 2],
    up_world: Vec3,
    dt: f32,
}

/// What [`BalanceLaw`] reads of the root and the tails in a world whose up is `up_world`, turned
/// so that `up_world` is `+z`; and the turn back to the world.
fn balance_reading(
    bodies: &RigidBodySet,
    [root, tail0, tail1]: [RigidBodyHandle; 3],
    root_frame: Quat,
    up_world: Vec3,
) -> (BalanceReading, Quat) {
    let to_z = Quat::from_rotation_arc(up_world, Vec3::Z);
    let rb = &bodies[root];
    let reading = BalanceReading {
        root_rotation: (to_z * rb.position().rotation * root_frame)
            .normalize()
            .as_dquat(),
        root_angvel: (to_z * rb.angvel()).as_dvec3(),
        tail_angvel: [tail0, tail1].map(|h| (to_z * bodies[h].angvel()).as_dvec3()),
    };
    (reading, to_z.inverse())
}

/// Writes each `(body, torque)` for the step, once per body (a body named twice gets the sum).
fn write_all(bodies: &mut RigidBodySet, torques: &[(RigidBodyHandle, Vector)]) -> Vec<Written> {
    let mut merged: Vec<(RigidBodyHandle, Vector)> = Vec::with_capacity(torques.len());
    for &(h, t) in torques {
        match merged.iter_mut().find(|m| m.0 == h) {
            Some(m) => m.1 += t,
            None => merged.push((h, t)),
        }
    }
    merged
        .into_iter()
        .map(|(h, t)| write(&mut bodies[h], h, t))
        .collect()
}

fn actuate_any(
    mut backend: ResMut<BalancerBackend>,
    mut physics: Physics,
    mut balancers: Query<(Entity, &Balancer, &mut BalancerTelemetry)>,
) {
    backend.in_flight_any.clear();
    for (entity, b, mut telemetry) in &mut balancers {
        if !b.enabled {
            continue;
        }
        let n = b.law.tails();
        let Some(entities) = b.entities() else {
            telemetry.problem = Some(format!(
                "the law drives {n} tail(s): `tails` must name each one's entity"
            ));
            continue;
        };
        let step = match physics.step_of(entities) {
            Ok(Some(step)) => step,
            Ok(None) => continue,
            Err(problem) => {
                telemetry.problem = Some(problem.into());
                continue;
            }
        };
        let [root_h, t0, t1, m0, m1] = step.handles;
        let handles = [root_h, t0, t1];
        let bodies = step.bodies;
        let (reading, to_world) = balance_reading(bodies, handles, b.root_frame, step.up_world);
        let c = b.law.command(&reading);
        if !c.torque_nm.iter().all(|t| t.is_finite()) {
            telemetry.problem = Some(format!("motor torque is not finite ({:?})", c.torque_nm));
            continue;
        }
        let (tails, mounts) = ([t0, t1], [m0, m1]);
        let mut torques = Vec::with_capacity(2 * n);
        for i in 0..n {
            let t = (to_world * c.axes[i].as_vec3()).normalize_or(Vec3::X) * c.torque_nm[i] as f32;
            torques.push((tails[i], t));
            torques.push((mounts[i], -t));
        }
        let written = write_all(bodies, &torques);
        telemetry.problem = None;
        backend.in_flight_any.insert(
            entity,
            InFlightAny {
                context: step.context,
                written,
                handles,
                law: b.law,
                root_frame: b.root_frame,
                torque_nm: c.torque_nm,
                motor_speed_start: c.motor_speed_rad_s,
                up_world: step.up_world,
                dt: step.dt,
            },
        );
    }
}

fn release_any(
    mut backend: ResMut<BalancerBackend>,
    mut contexts: Query<&mut RapierRigidBodySet>,
    mut balancers: Query<&mut BalancerTelemetry>,
) {
    for (entity, f) in backend.in_flight_any.drain() {
        let Ok(mut set) = contexts.get_mut(f.context) else {
            continue;
        };
        let bodies = &mut set.bodies;
        for w in &f.written {
            if let Some(rb) = bodies.get_mut(w.handle) {
                take_back(rb, w);
            }
        }
        if f.handles.iter().any(|&h| bodies.get(h).is_none()) {
            continue;
        }
        let Ok(mut t) = balancers.get_mut(entity) else {
            continue;
        };
        let (reading, _) = balance_reading(bodies, f.handles, f.root_frame, f.up_world);
        let c = f.law.command(&reading);
        let dt = f.dt as f64;
        t.time_s += dt;
        t.tilt_rad = c.tilt_rad;
        t.error_rad = c.error_rad;
        t.motor_torque_nm = f.torque_nm;
        t.tail_speed_rad_s = c.tail_spin_rad_s;
        t.motor_speed_rad_s = c.motor_speed_rad_s;
        // The trapezoid over the step, as the rapier runner's.
        for i in 0..f.law.tails() {
            let tau = f.torque_nm[i];
            t.energy_abs_j[i] += 0.5
                * ((tau * f.motor_speed_start[i]).abs() + (tau * c.motor_speed_rad_s[i]).abs())
                * dt;
        }
    }
}
