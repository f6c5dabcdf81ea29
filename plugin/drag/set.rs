//! [`DragInducerSet`]: drag inducers attached to rapier bodies, applied once per step.

use std::collections::HashMap;

use rapier3d::data::{Arena, Index};
use rapier3d::dynamics::{RigidBodyHandle, RigidBodySet};
use rapier3d::glamx::DVec3;
use rapier3d::math::{Pose, Vector};
use rapier3d::pipeline::PhysicsWorld;

pub use super::attached::AttachedInducer;
use super::attached::Slot;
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
    missing: bool,
    /// The last step's twist and force acceleration, for the constraint estimate.
    history: Option<History>,
}

/// Drag inducers attached to rapier rigid bodies, with the air they move through.
///
/// Call [`apply`](Self::apply) right before `PhysicsPipeline::step` and
/// [`finish`](Self::finish) right after it (or [`step_world`](Self::step_world) for a
/// `PhysicsWorld`). `apply` adds each body's drag to its user force and torque; `finish` puts the
/// user's own force and torque back exactly as they were (bit for bit), so forces you add or reset
/// between steps are never disturbed. See the [module docs](super) for the integration scheme.
#[derive(Debug, Default)]
pub struct DragInducerSet {
    /// The air and the wind.
    pub atmosphere: Atmosphere,
    /// Integration scheme and Newton options. Default [`SolveOptions::default`].
    pub options: SolveOptions,
    /// Simulation time used by [`step_world`](Self::step_world), s; advanced by each call.
    pub time_s: f64,
    slots: Arena<Slot>,
    groups: Vec<BodyGroup>,
    group_of: HashMap<RigidBodyHandle, u32>,
    missing: Vec<RigidBodyHandle>,
    scratch: Scratch,
    outputs: Vec<GroupOutput>,
    /// The bodies carrying drag from an `apply` that `finish` has not taken out yet.
    pending: Vec<(RigidBodyHandle, Pending)>,
    /// Bodies that got their first inducer since the last `step_world` (whose mass properties
    /// rapier may not have computed yet).
    new_bodies: Vec<RigidBodyHandle>,
    /// An inducer was removed since the last compaction of `groups`.
    removed_since_compaction: bool,
}

fn pose_is_valid(p: &Pose) -> bool {
    p.translation.is_finite() && p.rotation.is_finite() && p.rotation.length_squared() > 0.5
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

    /// Sets the air density, kg/m³, checked to be finite and non-negative.
    pub fn set_density(&mut self, density_kg_m3: f64) -> Result<(), DragError> {
        self.atmosphere.air = Air::new(density_kg_m3)?;
        Ok(())
    }

    /// Sets the wind field (m/s, world frame).
    pub fn set_wind(&mut self, wind: Box<dyn WindField>) {
        self.atmosphere.wind = wind;
    }

    /// Attaches `inducer` to `body`, its frame at `frame_local` relative to the body's pose (not
    /// its centre of mass; the frame's `+z` is the face normal). Checks the inducer.
    pub fn add(
        &mut self,
        body: RigidBodyHandle,
        frame_local: Pose,
        inducer: Inducer,
    ) -> Result<InducerHandle, DragError> {
        inducer.validate()?;
        if !pose_is_valid(&frame_local) {
            return Err(DragError::Frame);
        }
        let mut frame_local = frame_local;
        frame_local.rotation = frame_local.rotation.normalize();
        let handle = self.slots.insert(Slot {
            attached: AttachedInducer {
                body,
                frame_local,
                inducer,
                lift: None,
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
            if !l.cl_max.is_finite() || l.cl_max < 0.0 {
                return Err(DragError::Inducer(InducerError::Invalid {
                    field: "cl_max",
                    value: l.cl_max,
                    expected: "a finite lift coefficient >= 0",
                }));
            }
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

    /// Bodies that carried inducers and were found removed from the `RigidBodySet`, each listed
    /// once, in the order they were found. Their inducers are skipped.
    pub fn missing_bodies(&self) -> &[RigidBodyHandle] {
        &self.missing
    }

    /// Applies the drag of the coming step to every body carrying inducers: call right before
    /// `PhysicsPipeline::step` with that step's `dt_s` (s), `gravity` (m/s², the one passed to
    /// the step) and the simulation time `time_s` (s, at which the wind is sampled).
    ///
    /// The user forces and torques already on each body (set them before this call), and its
    /// gravity (times its gravity scale), enter the implicit solve as the known forces of the
    /// step. Call [`finish`](Self::finish) after the step.
    ///
    /// The solve reads the body's mass properties as rapier holds them (rapier 0.36 updates
    /// them when a collider is attached). A dynamic body whose mass still reads zero gets an
    /// explicit drag step; [`step_world`](Self::step_world) recomputes the mass properties of
    /// such a body when it gets its first inducer.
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
        let (slots, groups, missing) = (&mut self.slots, &mut self.groups, &mut self.missing);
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
                    mark_missing(group, missing, &mut report);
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
            commit(group, out, slots, missing, bodies, pending, &mut report);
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

    /// One step of a `PhysicsWorld` with drag: [`apply`](Self::apply) at
    /// [`time_s`](Self::time_s), `world.step()`, [`finish`](Self::finish),
    /// [`sync_multibody_link_velocities`](crate::rapier::sync_multibody_link_velocities) (so that the next
    /// step's drag on a multibody link sees its end-of-step velocity), then advances `time_s`.
    ///
    /// Bodies that got their first inducer since the last call get their mass properties
    /// recomputed first if they read zero (see [`apply`](Self::apply)); the others are not
    /// visited.
    pub fn step_world(&mut self, world: &mut PhysicsWorld) -> Result<ApplyReport, DragError> {
        let dt = world.integration_parameters.dt;
        for body in self.new_bodies.drain(..) {
            if let Some(rb) = world.bodies.get_mut(body) {
                if rb.is_dynamic() && rb.mass() == 0.0 {
                    rb.recompute_mass_properties_from_colliders(&world.colliders);
                }
            }
        }
        let report = self.apply(&mut world.bodies, dt, world.gravity, self.time_s)?;
        world.step();
        self.finish(&mut world.bodies);
        crate::rapier::sync_multibody_link_velocities(&mut world.bodies, &world.multibody_joints);
        self.time_s += dt as f64;
        Ok(report)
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

/// Records a body found missing from the set (once).
fn mark_missing(
    group: &mut BodyGroup,
    missing: &mut Vec<RigidBodyHandle>,
    report: &mut ApplyReport,
) {
    group.history = None;
    if !group.missing {
        group.missing = true;
        missing.push(group.body);
        report.newly_missing.push(group.body);
    }
}

/// Writes one body's result: its inducers' telemetry, the missing-body record, and the drag
/// (see [`write_drag`]).
fn commit(
    group: &mut BodyGroup,
    out: GroupOutput,
    slots: &mut Arena<Slot>,
    missing: &mut Vec<RigidBodyHandle>,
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
        Outcome::Missing => return mark_missing(group, missing, report),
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
