//! [`TailBalancerPlugin`]: the [`control`](aerotail::control) balance law driving a tail's motor
//! ([`TailBalancer`]), or two tails balancing pitch and roll ([`TwoAxisBalancer`]).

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
            },
        );
        c.target_rad = self.target_rad;
        c.limits = MotorLimits {
            max_torque_nm: self.max_torque_nm,
            max_speed_rad_s: self.max_speed_rad_s,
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
                    (actuate, actuate_two_axis).in_set(TailBalancerSystems::Actuate),
                    (release, release_two_axis).in_set(TailBalancerSystems::Release),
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
