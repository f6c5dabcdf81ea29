//! [`DragInducerSet`]: drag inducers attached to rapier bodies, applied once per step.

use std::collections::HashMap;

use rapier3d::data::{Arena, Index};
use rapier3d::dynamics::{MultibodyJointSet, RigidBodyHandle, RigidBodySet};
use rapier3d::geometry::ColliderSet;
use rapier3d::glamx::DVec3;
use rapier3d::math::{Pose, Vector};
use rapier3d::pipeline::PhysicsWorld;

pub use super::attached::AttachedInducer;
use super::attached::Slot;
use super::builder::{check_lift, checked_frame, InducerBuilder};
use super::frame::LocalFrame;
use super::gather::{
    halves, solve_group, GroupOutput, History, Outcome, Scratch, StepInputs, Telemetry,
};
use super::lumped::{LumpedFace, LumpedOutcome};
use super::solve::{Integration, SolveOptions};
use super::telemetry::{ApplyReport, InducerTelemetry};
use crate::aero::{Air, FlatPlateLift, Inducer, InducerError, NoWind, WindField};
use rayon::prelude::*;
use smallvec::SmallVec;

/// With [`SolveOptions::parallel`] set, scenes with at least this many bodies on the Newton path
/// solve those on rayon's threads.
pub const PARALLEL_MIN_BODIES: usize = 1024;

/// Error when adding an inducer or stepping drag, naming the field and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DragError {
    /// The inducer's geometry or coefficients are invalid.
    #[error("invalid inducer: {0}")]
    Inducer(#[from] InducerError),
    /// No inducer behind the handle (removed, or from another set).
    #[error("no inducer behind this handle (removed, or from another set)")]
    UnknownInducer,
    /// The inducer frame is not finite.
    #[error("invalid frame_local: expected a finite pose (translation in m, unit rotation)")]
    Frame,
    /// An [`InducerBuilder`] field that has no default was not set.
    #[error("inducer {field} is not set: expected {expected}")]
    Unset {
        /// The field's name.
        field: &'static str,
        /// What was expected.
        expected: &'static str,
    },
    /// A step parameter is non-finite or out of range.
    #[error("invalid {field} = {}: expected {expected}", crate::files::short(*value))]
    Step {
        /// The parameter's name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
}

/// A handle to an inducer in a [`DragInducerSet`]: an index into the set's arena (rapier's
/// generational [`Arena`]), refused once its inducer is removed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct InducerHandle(Index);

/// The air the inducers move through: density and wind.
pub struct Atmosphere {
    /// Density. Default [`Air::default`] (1.225 kg/m³).
    pub air: Air,
    /// The wind, m/s, world frame, as a function of position and time. Default [`NoWind`].
    pub wind: Box<dyn WindField>,
}

impl Default for Atmosphere {
    fn default() -> Self {
        Self {
            air: Air::default(),
            wind: Box::new(NoWind),
        }
    }
}

impl std::fmt::Debug for Atmosphere {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Atmosphere")
            .field("air", &self.air)
            .finish_non_exhaustive()
    }
}

/// What drag found in and wrote into a body's user force and torque for the step in flight,
/// to be taken out after it (the drag itself is `written − user`).
#[derive(Clone, Copy, Debug, Default)]
struct Pending {
    user_force: Vector,
    user_torque: Vector,
    written_force: Vector,
    written_torque: Vector,
}

#[derive(Clone, Debug)]
struct BodyGroup {
    body: RigidBodyHandle,
    /// Arena indices (without generation: kept in step with the arena) of the body's inducers.
    members: SmallVec<[u32; 2]>,
    /// The only inducer, when it is a lumped drag face (the closed-form fast path).
    lumped: Option<LumpedFace>,
    /// Its body was found removed from the `RigidBodySet` in this `apply`: its inducers are
    /// dropped at the end of it.
    missing: bool,
    /// The last step's twist and force acceleration, for the constraint estimate.
    history: Option<History>,
}

/// Drag inducers attached to rapier rigid bodies, with the air they move through.
///
/// The set owns its inducers, as rapier's `ColliderSet` owns colliders:
/// [`insert_with_parent`](Self::insert_with_parent) puts one (an [`InducerBuilder`]) on a body
/// and returns its [`InducerHandle`]; [`remove`](Self::remove) takes it off by that handle. A
/// body removed from the `RigidBodySet` (`bodies.remove(..)`) takes its inducers with it: the
/// next step finds it gone, drops them and reports them
/// ([`ApplyReport::newly_missing`], [`ApplyReport::dropped_inducers`]).
///
/// # The step contract
///
/// Each physics step with drag is, in this order:
///
/// 1. your own forces and torques for the step (a motor, a controller), set on the bodies;
/// 2. [`begin_step`](Self::begin_step): bodies new to the set whose mass still reads zero get
///    their mass properties from their colliders (rapier folds a collider's mass in when it is
///    attached, but a change after that only at its next step), then
///    [`apply`](Self::apply) at [`time_s`](Self::time_s) adds each body's drag to its user force
///    and torque;
/// 3. the physics step (`PhysicsPipeline::step`, `PhysicsWorld::step`, bevy_rapier's
///    `StepSimulation`), with the same `dt` and gravity;
/// 4. [`end_step`](Self::end_step): [`finish`](Self::finish) puts the user's own force and
///    torque back exactly as they were (bit for bit), then
///    [`sync_multibody_link_velocities`](crate::rapier::sync_multibody_link_velocities) brings
///    multibody links' velocities to the end of the step, and `time_s` advances by `dt`.
///
/// [`step_world`](Self::step_world) is all of it for a `PhysicsWorld`; the Bevy plugin calls
/// `begin_step` and `end_step` around bevy_rapier's step. `apply` and `finish` stay public for a
/// caller that keeps its own time and mass properties. See the [module docs](super) for the
/// integration scheme.
///
/// The air goes in through checked setters only ([`set_density`](Self::set_density),
/// [`with_atmosphere`](Self::with_atmosphere)); [`atmosphere`](Self::atmosphere),
/// [`air`](Self::air) and [`wind`](Self::wind) read it.
#[derive(Debug, Default)]
pub struct DragInducerSet {
    /// The air and the wind (checked when set).
    atmosphere: Atmosphere,
    /// Integration scheme and Newton options. Default [`SolveOptions::default`].
    pub options: SolveOptions,
    /// Simulation time used by [`begin_step`](Self::begin_step) and
    /// [`step_world`](Self::step_world) (the wind's time), s; advanced by each
    /// [`end_step`](Self::end_step).
    pub time_s: f64,
    slots: Arena<Slot>,
    groups: Vec<BodyGroup>,
    group_of: HashMap<RigidBodyHandle, u32>,
    scratch: Scratch,
    outputs: Vec<GroupOutput>,
    /// The bodies carrying drag from an `apply` that `finish` has not taken out yet.
    pending: Vec<(RigidBodyHandle, Pending)>,
    /// Bodies that got their first inducer and whose mass properties have not been seen
    /// non-zero yet (rapier may update them only at its next step; `begin_step` does it first).
    new_bodies: Vec<RigidBodyHandle>,
    /// The `dt` of the step between `begin_step` and `end_step`, s.
    in_flight_dt: Option<f32>,
    /// An inducer was removed since the last compaction of `groups`.
    removed_since_compaction: bool,
}

impl DragInducerSet {
    /// An empty set in still sea-level air.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty set in the given air (density checked) and wind.
    pub fn with_atmosphere(air: Air, wind: Box<dyn WindField>) -> Result<Self, DragError> {
        let air = Air::new(air.density_kg_m3)?;
        Ok(Self {
            atmosphere: Atmosphere { air, wind },
            ..Self::default()
        })
    }

    /// The air and the wind the inducers move through.
    pub fn atmosphere(&self) -> &Atmosphere {
        &self.atmosphere
    }

    /// The air (its density, checked when set).
    pub fn air(&self) -> Air {
        self.atmosphere.air
    }

    /// The air density, kg/m³.
    pub fn density_kg_m3(&self) -> f64 {
        self.atmosphere.air.density_kg_m3
    }

    /// The wind field (m/s, world frame).
    pub fn wind(&self) -> &dyn WindField {
        self.atmosphere.wind.as_ref()
    }

    /// Sets the air density, kg/m³, checked to be finite and non-negative.
    pub fn set_density(&mut self, density_kg_m3: f64) -> Result<(), DragError> {
        self.atmosphere.air = Air::new(density_kg_m3)?;
        Ok(())
    }

    /// Sets the wind field (m/s, world frame).
    pub fn set_wind(&mut self, wind: Box<dyn WindField>) {
        self.atmosphere.wind = wind;
    }

    /// Builds `inducer` and puts it on the rigid body `parent`, as rapier's
    /// `ColliderSet::insert_with_parent` puts a collider: returns its handle, or the builder's
    /// first bad field ([`InducerBuilder::build`]). The set owns the inducer until
    /// [`remove`](Self::remove), or until `parent` is removed from the `RigidBodySet` (the next
    /// step drops it then; see [`ApplyReport::dropped_inducers`]).
    pub fn insert_with_parent(
        &mut self,
        inducer: InducerBuilder,
        parent: RigidBodyHandle,
    ) -> Result<InducerHandle, DragError> {
        self.insert(inducer.build(parent)?)
    }

    /// Puts an inducer on its body ([`AttachedInducer::body`]), checking its face, lift and
    /// frame (the frame's rotation is normalised). As
    /// [`insert_with_parent`](Self::insert_with_parent) otherwise.
    pub fn insert(&mut self, attached: AttachedInducer) -> Result<InducerHandle, DragError> {
        attached.inducer.validate()?;
        if let Some(lift) = attached.lift {
            check_lift(lift)?;
        }
        let frame_local = checked_frame(attached.frame_local)?;
        let body = attached.body;
        let handle = self.slots.insert(Slot {
            attached: AttachedInducer {
                frame_local,
                ..attached
            },
            telemetry: InducerTelemetry::default(),
            frame: LocalFrame::of(&frame_local),
        });
        let (index, _) = handle.into_raw_parts();
        let group = match self.group_of.get(&body) {
            Some(&g) => g,
            None => {
                self.groups.push(BodyGroup {
                    body,
                    members: SmallVec::new(),
                    lumped: None,
                    missing: false,
                    history: None,
                });
                let g = (self.groups.len() - 1) as u32;
                self.group_of.insert(body, g);
                self.new_bodies.push(body);
                g
            }
        };
        self.groups[group as usize].members.push(index);
        self.refresh_group(group);
        Ok(InducerHandle(handle))
    }

    /// Attaches `inducer` to `body`, its frame at `frame_local` relative to the body's pose (not
    /// its centre of mass; the frame's `+z` is the face normal), without lift. Checks the
    /// inducer. The same as [`insert_with_parent`](Self::insert_with_parent) with
    /// `InducerBuilder::from_inducer(inducer).frame(frame_local)`.
    pub fn add(
        &mut self,
        body: RigidBodyHandle,
        frame_local: Pose,
        inducer: Inducer,
    ) -> Result<InducerHandle, DragError> {
        self.insert(AttachedInducer {
            body,
            frame_local,
            inducer,
            lift: None,
        })
    }

    /// Detaches an inducer. Its drag leaves the body at the next [`finish`](Self::finish) (or
    /// the next [`apply`](Self::apply) if the step is not in flight).
    pub fn remove(&mut self, handle: InducerHandle) -> Option<AttachedInducer> {
        let attached = self.slots.remove(handle.0)?.attached;
        let (index, _) = handle.0.into_raw_parts();
        self.removed_since_compaction = true;
        if let Some(&g) = self.group_of.get(&attached.body) {
            self.groups[g as usize].members.retain(|m| *m != index);
            self.refresh_group(g);
        }
        Some(attached)
    }

    /// Turns flat-plate lift on (`Some`, `cl_max` checked finite and `>= 0`) or off for one
    /// inducer. A face with lift takes the Newton path of the solve.
    pub fn set_lift(
        &mut self,
        handle: InducerHandle,
        lift: Option<FlatPlateLift>,
    ) -> Result<(), DragError> {
        if let Some(l) = lift {
            check_lift(l)?;
        }
        let slot = (self.slots.get_mut(handle.0)).ok_or(DragError::UnknownInducer)?;
        slot.attached.lift = lift;
        let body = slot.attached.body;
        if let Some(&g) = self.group_of.get(&body) {
            self.refresh_group(g);
        }
        Ok(())
    }

    /// Re-derives a body's fast-path face after its inducers changed.
    fn refresh_group(&mut self, g: u32) {
        let group = &mut self.groups[g as usize];
        group.lumped = match group.members[..] {
            [only] => (self.slots.get_unknown_gen(only))
                .and_then(|(slot, _)| LumpedFace::of(only, &slot.attached, &slot.frame)),
            _ => None,
        };
    }

    /// The inducer behind `handle`, if it is still attached.
    pub fn get(&self, handle: InducerHandle) -> Option<&AttachedInducer> {
        self.slots.get(handle.0).map(|s| &s.attached)
    }

    /// What the inducer did in the last step.
    pub fn telemetry(&self, handle: InducerHandle) -> Option<&InducerTelemetry> {
        self.slots.get(handle.0).map(|s| &s.telemetry)
    }

    /// Every attached inducer with its last step's telemetry, in a deterministic order.
    pub fn iter(
        &self,
    ) -> impl Iterator<Item = (InducerHandle, &AttachedInducer, &InducerTelemetry)> + '_ {
        (self.slots.iter()).map(|(i, s)| (InducerHandle(i), &s.attached, &s.telemetry))
    }

    /// Number of attached inducers.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// `true` when no inducer is attached.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The handles of the inducers on `body`, in the order they were inserted.
    pub fn inducers_on(&self, body: RigidBodyHandle) -> impl Iterator<Item = InducerHandle> + '_ {
        let members = match self.group_of.get(&body) {
            Some(&g) => &self.groups[g as usize].members[..],
            None => &[],
        };
        (members.iter())
            .filter_map(|&m| self.slots.get_unknown_gen(m).map(|(_, i)| InducerHandle(i)))
    }

    /// Applies the drag of the coming step to every body carrying inducers: call right before
    /// `PhysicsPipeline::step` with that step's `dt_s` (s), `gravity` (m/s², the one passed to
    /// the step) and the simulation time `time_s` (s, at which the wind is sampled).
    ///
    /// The user forces and torques already on each body (set them before this call), and its
    /// gravity (times its gravity scale), enter the implicit solve as the known forces of the
    /// step. Call [`finish`](Self::finish) after the step.
    ///
    /// The solve reads the body's mass properties as rapier holds them (rapier 0.36 folds a
    /// collider in when it is attached, and later changes at its step). A dynamic body whose mass still reads zero gets an explicit drag
    /// step; [`begin_step`](Self::begin_step) computes the mass properties of such a body first.
    ///
    /// Bodies found removed from `bodies` lose their inducers here: they are dropped from the
    /// set and listed in [`ApplyReport::newly_missing`] and [`ApplyReport::dropped_inducers`].
    pub fn apply(
        &mut self,
        bodies: &mut RigidBodySet,
        dt_s: f32,
        gravity: Vector,
        time_s: f64,
    ) -> Result<ApplyReport, DragError> {
        if !dt_s.is_finite() || dt_s <= 0.0 {
            return Err(DragError::Step {
                field: "dt_s",
                value: dt_s as f64,
                expected: "a finite time step > 0 s",
            });
        }
        if !gravity.is_finite() {
            return Err(DragError::Step {
                field: "gravity",
                value: f64::NAN,
                expected: "a finite gravity vector (m/s^2)",
            });
        }
        if !time_s.is_finite() {
            return Err(DragError::Step {
                field: "time_s",
                value: time_s,
                expected: "a finite simulation time (s)",
            });
        }
        // A step still in flight (finish not called): take its drag out first.
        self.finish(bodies);
        // Bodies new to the set keep their place on the list only while their mass reads zero.
        (self.new_bodies)
            .retain(|&b| (bodies.get(b)).is_some_and(|rb| rb.is_dynamic() && rb.mass() == 0.0));
        if std::mem::take(&mut self.removed_since_compaction) {
            self.drop_empty_groups();
        }
        let mut report = ApplyReport::default();
        let wind = self.atmosphere.wind.as_ref();
        let inputs = StepInputs {
            air: self.atmosphere.air,
            wind,
            uniform_wind: wind.uniform(time_s),
            options: &self.options,
            gravity: gravity.as_dvec3(),
            dt: dt_s as f64,
            time_s,
        };
        let (slots, groups) = (&mut self.slots, &mut self.groups);
        let pending = &mut self.pending;
        let closed_form = self.options.integration == Integration::BackwardEuler;
        let fast = |g: &BodyGroup| closed_form && g.lumped.is_some();
        // The Newton path's bodies, solved ahead on rayon's threads when there are enough of
        // them (read-only; each body's solve is independent, so the result is the same bit for
        // bit); the closed-form bodies are cheaper to solve than to hand over, so they stay in
        // the serial pass.
        let outputs = &mut self.outputs;
        outputs.clear();
        let parallel = self.options.parallel
            && groups.iter().filter(|g| !fast(g)).count() >= PARALLEL_MIN_BODIES;
        if parallel {
            let (ro_slots, ro_bodies): (&Arena<Slot>, &RigidBodySet) = (slots, bodies);
            outputs.par_extend(groups.par_iter().filter(|g| !fast(g)).map_init(
                Scratch::default,
                |scratch, g| {
                    solve_group(
                        ro_bodies.get(g.body),
                        g.history.as_ref(),
                        &g.members,
                        ro_slots,
                        &inputs,
                        scratch,
                    )
                },
            ));
        }
        let mut solved_ahead = outputs.drain(..);
        // Solve and write each body while it is in cache, fetching bodies a few ahead.
        const AHEAD: usize = 2;
        for gi in 0..groups.len() {
            if let Some(next) = groups.get(gi + AHEAD) {
                prefetch(bodies.get(next.body));
            }
            let group = &mut groups[gi];
            if let (Some(face), true) = (group.lumped, closed_form) {
                // The fast path: no intermediate records.
                let mut spare = InducerTelemetry::default();
                let telemetry = match slots.get_unknown_gen_mut(face.slot) {
                    Some((slot, _)) => &mut slot.telemetry,
                    None => &mut spare,
                };
                let Some(rb) = bodies.get(group.body) else {
                    *telemetry = InducerTelemetry::default();
                    mark_missing(group, &mut report);
                    continue;
                };
                match super::lumped::solve(rb, &mut group.history, &face, &inputs, telemetry) {
                    LumpedOutcome::Solved(force, torque) => {
                        write_drag(group.body, force, torque, 1, bodies, pending, &mut report);
                    }
                    LumpedOutcome::NonFinite => report.non_finite += 1,
                    LumpedOutcome::Inactive => {}
                }
                continue;
            }
            let out = match solved_ahead.next() {
                Some(out) => out,
                None => solve_group(
                    bodies.get(group.body),
                    group.history.as_ref(),
                    &group.members,
                    slots,
                    &inputs,
                    &mut self.scratch,
                ),
            };
            commit(group, out, slots, bodies, pending, &mut report);
        }
        drop(solved_ahead);
        if !report.newly_missing.is_empty() {
            self.drop_missing(&mut report);
        }
        Ok(report)
    }

    /// Takes the drag of the last [`apply`](Self::apply) out of the bodies' user forces: call
    /// right after `PhysicsPipeline::step`. If the user force was not touched since `apply`, it
    /// is restored exactly; otherwise the drag is subtracted. Calling it twice is harmless.
    pub fn finish(&mut self, bodies: &mut RigidBodySet) {
        // No prefetch here: it fetches the whole body, and `finish` reads only its forces.
        for &(body, p) in &self.pending {
            let Some(rb) = bodies.get_mut(body) else {
                continue;
            };
            if rb.user_force() == p.written_force {
                rb.reset_forces(false);
                rb.add_force(p.user_force, false);
            } else {
                rb.add_force(p.user_force - p.written_force, false);
            }
            if rb.user_torque() == p.written_torque {
                rb.reset_torques(false);
                rb.add_torque(p.user_torque, false);
            } else {
                rb.add_torque(p.user_torque - p.written_torque, false);
            }
        }
        self.pending.clear();
    }

    /// Step 2 of the [step contract](Self#the-step-contract): call right before the physics
    /// step, with its `dt_s` (s) and `gravity` (m/s²), after setting your own forces for it.
    ///
    /// Bodies new to the set whose mass still reads zero (a collider whose density or mass was
    /// set after it was attached: rapier updates the body only at its next step, after this) get
    /// their mass properties from `colliders` first, so their first step's drag
    /// is implicit too (a body whose mass stays zero is retried each step); then
    /// [`apply`](Self::apply) at [`time_s`](Self::time_s). A step begun and not ended has its drag
    /// taken out first. Errors, for a bad `dt_s`, `gravity` or `time_s`, leave the bodies as
    /// they were.
    pub fn begin_step(
        &mut self,
        bodies: &mut RigidBodySet,
        colliders: &ColliderSet,
        dt_s: f32,
        gravity: Vector,
    ) -> Result<ApplyReport, DragError> {
        self.new_bodies.retain(|&body| match bodies.get_mut(body) {
            Some(rb) if rb.is_dynamic() && rb.mass() == 0.0 => {
                rb.recompute_mass_properties_from_colliders(colliders);
                rb.mass() == 0.0
            }
            _ => false,
        });
        self.in_flight_dt = None;
        let report = self.apply(bodies, dt_s, gravity, self.time_s)?;
        self.in_flight_dt = Some(dt_s);
        Ok(report)
    }

    /// Step 4 of the [step contract](Self#the-step-contract): call right after the physics
    /// step. [`finish`](Self::finish) takes the drag back out of the user forces,
    /// [`sync_multibody_link_velocities`](crate::rapier::sync_multibody_link_velocities) brings
    /// multibody links to their end-of-step velocities (so that the next step's drag, and
    /// anything else reading them, sees them), and [`time_s`](Self::time_s) advances by the
    /// step's `dt`. Returns that `dt` (s), or `None` (and does nothing) when no step was begun.
    pub fn end_step(
        &mut self,
        bodies: &mut RigidBodySet,
        multibody_joints: &MultibodyJointSet,
    ) -> Option<f32> {
        let dt = self.in_flight_dt.take()?;
        self.finish(bodies);
        crate::rapier::sync_multibody_link_velocities(bodies, multibody_joints);
        self.time_s += dt as f64;
        Some(dt)
    }

    /// One step of a `PhysicsWorld` with drag: the whole [step contract](Self#the-step-contract),
    /// [`begin_step`](Self::begin_step) with the world's `dt` and gravity, `world.step()`,
    /// [`end_step`](Self::end_step).
    pub fn step_world(&mut self, world: &mut PhysicsWorld) -> Result<ApplyReport, DragError> {
        let (dt, gravity) = (world.integration_parameters.dt, world.gravity);
        let report = self.begin_step(&mut world.bodies, &world.colliders, dt, gravity)?;
        world.step();
        self.end_step(&mut world.bodies, &world.multibody_joints);
        Ok(report)
    }

    /// Drops the inducers of the bodies this `apply` found removed from the `RigidBodySet`,
    /// listing their handles in the report, and forgets those bodies.
    fn drop_missing(&mut self, report: &mut ApplyReport) {
        for group in self.groups.iter_mut().filter(|g| g.missing) {
            for m in group.members.drain(..) {
                if let Some((_, index)) = self.slots.get_unknown_gen(m) {
                    self.slots.remove(index);
                    report.dropped_inducers.push(InducerHandle(index));
                }
            }
        }
        self.new_bodies
            .retain(|b| !report.newly_missing.contains(b));
        self.drop_empty_groups();
    }

    /// Forgets bodies whose inducers were all removed (after their drag was taken out).
    fn drop_empty_groups(&mut self) {
        let mut i = 0;
        while i < self.groups.len() {
            if self.groups[i].members.is_empty() {
                let gone = self.groups.swap_remove(i);
                self.group_of.remove(&gone.body);
                if let Some(moved) = self.groups.get(i) {
                    self.group_of.insert(moved.body, i as u32);
                }
            } else {
                i += 1;
            }
        }
    }
}

/// Records a body found missing from the `RigidBodySet` (its inducers are dropped after the
/// pass, [`DragInducerSet::drop_missing`]).
fn mark_missing(group: &mut BodyGroup, report: &mut ApplyReport) {
    group.history = None;
    if !group.missing {
        group.missing = true;
        report.newly_missing.push(group.body);
    }
}

/// Writes one body's result: its inducers' telemetry, the missing-body record, and the drag
/// (see [`write_drag`]).
fn commit(
    group: &mut BodyGroup,
    out: GroupOutput,
    slots: &mut Arena<Slot>,
    bodies: &mut RigidBodySet,
    pending: &mut Vec<(RigidBodyHandle, Pending)>,
    report: &mut ApplyReport,
) {
    group.history = out.history;
    let mut write = |i: usize, value: InducerTelemetry| {
        if let Some((slot, _)) = slots.get_unknown_gen_mut(group.members[i]) {
            slot.telemetry = value;
        }
    };
    match out.telemetry {
        Telemetry::Many(ts) => {
            for (i, t) in ts.into_iter().enumerate() {
                write(i, t);
            }
        }
        Telemetry::None => {
            for i in 0..group.members.len() {
                write(i, InducerTelemetry::default());
            }
        }
    }
    let solved = match out.outcome {
        Outcome::Missing => return mark_missing(group, report),
        Outcome::Inactive => return,
        Outcome::NonFinite => {
            report.non_finite += 1;
            return;
        }
        Outcome::Solved(solved) => solved,
    };
    report.max_newton_iterations = report.max_newton_iterations.max(solved.iterations);
    report.unconverged += usize::from(!solved.converged);
    let (force, torque) = halves(&solved.wrench);
    write_drag(
        group.body,
        force,
        torque,
        group.members.len(),
        bodies,
        pending,
        report,
    );
}

/// Adds a body's drag (f64, world, about the centre of mass) to its user force and torque,
/// remembering what was there for [`DragInducerSet::finish`], and counts it in the report.
#[inline(always)]
fn write_drag(
    body: RigidBodyHandle,
    force: DVec3,
    torque: DVec3,
    inducers: usize,
    bodies: &mut RigidBodySet,
    pending: &mut Vec<(RigidBodyHandle, Pending)>,
    report: &mut ApplyReport,
) {
    let (force, torque) = (force.as_vec3(), torque.as_vec3());
    if !(force.is_finite() && torque.is_finite()) {
        // Finite in f64 but beyond f32: never hand rapier an infinity.
        report.non_finite += 1;
        return;
    }
    report.bodies += 1;
    report.inducers += inducers;
    if force == Vector::ZERO && torque == Vector::ZERO {
        // Nothing to add (a body at rest in still air): leave it untouched, so it can sleep.
        return;
    }
    let Some(rb) = bodies.get_mut(body) else {
        return;
    };
    // Wake a sleeping body (wind on it), but do not reset an awake body's sleep timer: the
    // tiny drag of a body settling on the ground must not keep it awake for ever.
    let wake = rb.is_sleeping();
    // Written field by field into the vector (a record built on the stack and copied whole
    // stalls on store forwarding).
    let at = pending.len();
    pending.push((body, Pending::default()));
    let p = &mut pending[at].1;
    p.user_force = rb.user_force();
    p.user_torque = rb.user_torque();
    rb.add_force(force, wake);
    rb.add_torque(torque, wake);
    p.written_force = rb.user_force();
    p.written_torque = rb.user_torque();
}

/// Asks the CPU to fetch a body's memory ahead of its use (a hint: no effect on results).
#[inline]
fn prefetch(rb: Option<&rapier3d::dynamics::RigidBody>) {
    #[cfg(target_arch = "x86_64")]
    if let Some(rb) = rb {
        let base = (rb as *const rapier3d::dynamics::RigidBody).cast::<i8>();
        let size = std::mem::size_of::<rapier3d::dynamics::RigidBody>();
        for offset in (0..size).step_by(64) {
            #[allow(unsafe_code)]
            // SAFETY: prefetching is a hint and never faults; the address is inside `rb`.
            unsafe {
                std::arch::x86_64::_mm_prefetch(base.add(offset), std::arch::x86_64::_MM_HINT_T0)
            };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = rb;
}
