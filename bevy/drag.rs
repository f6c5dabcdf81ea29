//! [`DragPlugin`]: [`DragInducer`] components applied through the rapier module's
//! [`DragInducerSet`] on bevy_rapier's own rapier bodies.

use std::collections::HashMap;
use std::sync::Arc;

use aerotail::aero::AIR_DENSITY_SEA_LEVEL;
use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::math::DVec3;
use bevy::prelude::*;
use bevy_rapier3d::plugin::context::{
    RapierContextColliders, RapierContextJoints, RapierRigidBodySet,
};
use bevy_rapier3d::plugin::{
    PhysicsSet, RapierConfiguration, RapierContextEntityLink, SimulationToRenderTime, TimestepMode,
};
use bevy_rapier3d::prelude::RapierRigidBodyHandle;
use bevy_rapier3d::rapier::dynamics::{MultibodyJointSet, RigidBodyHandle};
use bevy_rapier3d::rapier::math::Pose;

use super::step::frame_dt;
/// The air the inducers move through, as a resource: its density, kg/m³. Default sea level
/// ([`AIR_DENSITY_SEA_LEVEL`], 1.225). It is the plugin's [`aerotail::aero::Air`]
/// ([`Air::aero`]) made a Bevy resource, which the plugin crate, knowing no Bevy, cannot be.
#[derive(Resource, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Resource, Default)]
pub struct Air {
    /// Density, kg/m³.
    pub density_kg_m3: f64,
}

impl Default for Air {
    fn default() -> Self {
        Self {
            density_kg_m3: AIR_DENSITY_SEA_LEVEL,
        }
    }
}

impl Air {
    /// The plugin's air, checked to be finite and non-negative.
    pub fn aero(self) -> Result<aerotail::aero::Air, aerotail::aero::InducerError> {
        aerotail::aero::Air::new(self.density_kg_m3)
    }
}

impl From<aerotail::aero::Air> for Air {
    fn from(air: aerotail::aero::Air) -> Self {
        Self {
            density_kg_m3: air.density_kg_m3,
        }
    }
}
use aerotail::aero::{DragCoefficients, Inducer, WindField};
use aerotail::drag::{DragInducerSet, InducerHandle, InducerTelemetry};

/// The drag plugin's systems, in the physics schedule, in this order:
/// `Sync` and `Apply` after [`PhysicsSet::SyncBackend`] (which has written users'
/// `ExternalForce` into rapier) and before [`PhysicsSet::StepSimulation`]; `Finish` and
/// `Telemetry` after the step and before [`PhysicsSet::Writeback`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DragSystems {
    /// Maps added, changed and removed [`DragInducer`]s into each context's [`DragInducerSet`].
    Sync,
    /// Solves each body's drag for the coming step and adds it to the rapier user force.
    Apply,
    /// Takes the drag back out of the user force (users' `ExternalForce` is left as it was).
    Finish,
    /// Writes [`DragTelemetry`] and [`DragStats`].
    Telemetry,
}

/// A drag inducer: a flat face fixed to a rigid body, its normal along `+z` of its frame.
///
/// Put it on a rigid-body entity (the frame is [`offset`](Self::offset) from the body's origin)
/// or on a descendant entity of one without its own `RigidBody` (the frame is the entity's
/// transform relative to the body, then `offset`): a child entity placed at a wing tip is the
/// inducer there. Scale is applied to the offset's translation only. The fields mirror
/// [`aerotail::aero::Inducer`]; the drag law is [`aerotail::aero::Inducer::wrench`], nothing here restates it.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default)]
#[require(DragTelemetry, Transform)]
pub struct DragInducer {
    /// Face area, m². Default 5 cm² (Table I of the paper).
    pub area_m2: f64,
    /// Drag coefficient with the face's `+z` side leading. Default 2.0.
    pub cd_front: f64,
    /// Drag coefficient with the `−z` side leading. Default 2.0.
    pub cd_back: f64,
    /// Length along the frame's `x` for strip integration, m; `None` (default) lumps the face.
    pub span_m: Option<f64>,
    /// Gauss–Legendre strips when `span_m` is set (1..=8). Default 4.
    pub span_samples: usize,
    /// The inducer frame relative to this entity (its `+z` is the face normal). Default identity.
    pub offset: Transform,
}

impl Default for DragInducer {
    /// The paper's face, [`Inducer::paper_face`] (5 cm², `C_D` = 2 both sides, lumped), so that
    /// `DragInducer::default()` and Bevy's reflection make a face that has drag; set the area
    /// with [`DragInducer::new`] for any other.
    fn default() -> Self {
        Self::from_inducer(Inducer::paper_face())
    }
}

impl DragInducer {
    /// A lumped face of `area_m2` (m²) with `C_D` = 2 on both sides, normal along local `+z`.
    pub fn new(area_m2: f64) -> Self {
        Self {
            area_m2,
            ..Self::default()
        }
    }

    /// The component for an [`aerotail::aero::Inducer`].
    pub fn from_inducer(inducer: Inducer) -> Self {
        Self {
            area_m2: inducer.area_m2,
            cd_front: inducer.cd.front,
            cd_back: inducer.cd.back,
            span_m: inducer.span_m,
            span_samples: inducer.span_samples,
            offset: Transform::IDENTITY,
        }
    }

    /// The same drag coefficient on both sides.
    #[must_use]
    pub fn with_cd(mut self, cd: f64) -> Self {
        self.cd_front = cd;
        self.cd_back = cd;
        self
    }

    /// Different coefficients for the `+z` side leading (`front`) and the `−z` side (`back`).
    #[must_use]
    pub fn with_cd_sides(mut self, front: f64, back: f64) -> Self {
        self.cd_front = front;
        self.cd_back = back;
        self
    }

    /// Strip-integrates the face over `span_m` (m) along its frame's `x`, with `samples` strips.
    #[must_use]
    pub fn with_span(mut self, span_m: f64, samples: usize) -> Self {
        self.span_m = Some(span_m);
        self.span_samples = samples;
        self
    }

    /// Sets the frame relative to the entity.
    #[must_use]
    pub fn with_offset(mut self, offset: Transform) -> Self {
        self.offset = offset;
        self
    }

    /// Turns the frame so that the face normal is `normal_local` (in the entity's frame).
    #[must_use]
    pub fn facing(mut self, normal_local: Vec3) -> Self {
        self.offset.rotation = Quat::from_rotation_arc(Vec3::Z, normal_local.normalize_or(Vec3::Z));
        self
    }

    /// The face as the drag law sees it.
    pub fn inducer(&self) -> Inducer {
        Inducer {
            area_m2: self.area_m2,
            cd: DragCoefficients {
                front: self.cd_front,
                back: self.cd_back,
            },
            span_m: self.span_m,
            span_samples: self.span_samples,
        }
    }
}

/// What an inducer did in the last physics step (written by [`DragSystems::Telemetry`]).
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Component, Default)]
pub struct DragTelemetry {
    /// `true` when the inducer was applied in the last step.
    pub active: bool,
    /// The rigid-body entity carrying the face (`None` until it is found).
    pub body: Option<Entity>,
    /// Why the inducer is not applied, if it is not (invalid values, no rigid body found).
    pub problem: Option<String>,
    /// The inducer frame's origin after the step, m, world.
    pub origin_world: Vec3,
    /// The face normal after the step, world.
    pub normal_world: Vec3,
    /// Velocity of the origin relative to the air, m/s, world (at the solved end-of-step state).
    pub airspeed_world: Vec3,
    /// Its component along the face normal, m/s.
    pub normal_airspeed_m_s: f64,
    /// Aerodynamic force, N, world.
    pub force_world: Vec3,
    /// Aerodynamic torque about the body's centre of mass, N·m, world.
    pub torque_com_world: Vec3,
    /// Power of the force on the motion relative to the air, W; never positive.
    pub power_w: f64,
}

/// A wind field shared with the [`Wind`] resource (any [`WindField`], e.g. [`aerotail::aero::GustWind`]).
#[derive(Clone, Default)]
pub struct SharedWind(pub Option<Arc<dyn WindField>>);

impl std::fmt::Debug for SharedWind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "SharedWind(Some(..))"
        } else {
            "SharedWind(None)"
        })
    }
}

/// The wind every inducer feels: a uniform wind plus an optional field. The air's density is
/// the [`Air`] resource (the plugin's [`aerotail::aero::Air`] as a resource).
#[derive(Resource, Reflect, Clone, Debug, Default)]
#[reflect(Resource, Default)]
pub struct Wind {
    /// Uniform wind, m/s, world. Default zero.
    pub uniform_world: Vec3,
    /// A wind field added to `uniform_world`, sampled at each inducer's origin and the physics
    /// time. Default none.
    #[reflect(ignore)]
    pub field: SharedWind,
}

impl Wind {
    /// A uniform wind, m/s, world.
    pub fn uniform(velocity_world: Vec3) -> Self {
        Self {
            uniform_world: velocity_world,
            field: SharedWind(None),
        }
    }

    /// Adds a wind field (for example [`aerotail::aero::GustWind`]).
    #[must_use]
    pub fn with_field(mut self, field: impl WindField + 'static) -> Self {
        self.field = SharedWind(Some(Arc::new(field)));
        self
    }
}

/// What the last step's drag did over all contexts (written by [`DragSystems::Telemetry`]).
#[derive(Resource, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Resource, Default)]
pub struct DragStats {
    /// Physics steps with drag so far (one per frame that stepped).
    pub steps: u64,
    /// Simulated time with drag, s (the time the wind field is sampled at).
    pub time_s: f64,
    /// Bodies that received drag in the last step.
    pub bodies: usize,
    /// Inducers applied in the last step.
    pub inducers: usize,
    /// Most Newton iterations any body needed in the last step.
    pub max_newton_iterations: u32,
    /// Bodies whose solve stopped before its tolerance in the last step.
    pub unconverged: usize,
    /// Bodies skipped in the last step for a non-finite state or wind.
    pub non_finite: usize,
    /// The last error of a step (for example an invalid [`Air::density_kg_m3`]), if any.
    pub error: Option<String>,
}

/// The wind a context's [`DragInducerSet`] samples: [`Wind`]'s uniform wind plus its field.
struct AirWind {
    uniform: DVec3,
    field: Option<Arc<dyn WindField>>,
}

impl WindField for AirWind {
    fn wind_at(&self, position_world: DVec3, t_s: f64) -> DVec3 {
        let field = self
            .field
            .as_ref()
            .map_or(DVec3::ZERO, |f| f.wind_at(position_world, t_s));
        self.uniform + field
    }

    fn uniform(&self, t_s: f64) -> Option<DVec3> {
        match &self.field {
            None => Some(self.uniform),
            Some(f) => f.uniform(t_s).map(|w| self.uniform + w),
        }
    }
}

/// One inducer entity as entered in a context's set.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Entry {
    context: Entity,
    body: Entity,
    rigid_body: RigidBodyHandle,
    frame_local: Pose,
    inducer: Inducer,
    handle: InducerHandle,
}

/// The drag set of one rapier context (which also holds the step in flight).
#[derive(Default)]
struct ContextDrag {
    set: DragInducerSet,
}

/// The per-context drag sets and the inducer entities entered in them.
#[derive(Resource, Default)]
pub(crate) struct DragBackend {
    contexts: HashMap<Entity, ContextDrag>,
    entries: HashMap<Entity, Entry>,
}

impl DragBackend {
    /// The drag set of a context (for telemetry and tests), if it carries inducers.
    pub(crate) fn set(&self, context: Entity) -> Option<&DragInducerSet> {
        self.contexts.get(&context).map(|c| &c.set)
    }

    fn remove_entry(&mut self, entity: Entity) {
        if let Some(e) = self.entries.remove(&entity) {
            if let Some(c) = self.contexts.get_mut(&e.context) {
                c.set.remove(e.handle);
            }
        }
    }
}

/// Drag inducers on bevy_rapier rigid bodies.
///
/// Add it after `RapierPhysicsPlugin`, in the same schedule (`PostUpdate` by default; use
/// [`in_schedule`](Self::in_schedule) when the physics runs in `FixedUpdate`).
pub struct DragPlugin {
    schedule: Interned<dyn ScheduleLabel>,
}

impl Default for DragPlugin {
    fn default() -> Self {
        Self {
            schedule: PostUpdate.intern(),
        }
    }
}

impl DragPlugin {
    /// Runs the drag systems in `schedule`: the one `RapierPhysicsPlugin` runs in.
    #[must_use]
    pub fn in_schedule(mut self, schedule: impl ScheduleLabel) -> Self {
        self.schedule = schedule.intern();
        self
    }
}

impl Plugin for DragPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<DragInducer>()
            .register_type::<DragTelemetry>()
            .register_type::<Air>()
            .register_type::<Wind>()
            .register_type::<DragStats>()
            .init_resource::<Air>()
            .init_resource::<Wind>()
            .init_resource::<DragStats>()
            .init_resource::<DragBackend>()
            .configure_sets(
                self.schedule,
                (DragSystems::Sync, DragSystems::Apply)
                    .chain()
                    .after(PhysicsSet::SyncBackend)
                    .before(PhysicsSet::StepSimulation),
            )
            .configure_sets(
                self.schedule,
                (DragSystems::Finish, DragSystems::Telemetry)
                    .chain()
                    .after(PhysicsSet::StepSimulation)
                    .before(PhysicsSet::Writeback),
            )
            .add_systems(
                self.schedule,
                (
                    sync_inducers.in_set(DragSystems::Sync),
                    apply_drag.in_set(DragSystems::Apply),
                    finish_drag.in_set(DragSystems::Finish),
                    write_telemetry.in_set(DragSystems::Telemetry),
                ),
            );
    }
}

fn pose_of(t: &Transform) -> Pose {
    Pose::from_parts(t.translation, t.rotation)
}

/// The rigid body carrying an inducer entity and the inducer frame relative to it.
type BodyOf = Result<(Entity, RigidBodyHandle, Entity, Pose), String>;

#[allow(clippy::type_complexity)]
fn find_body(
    entity: Entity,
    offset: &Transform,
    nodes: &Query<(
        Option<&Transform>,
        Option<&ChildOf>,
        Option<&RapierRigidBodyHandle>,
        Option<&RapierContextEntityLink>,
    )>,
) -> BodyOf {
    let mut frame = *offset;
    let mut current = entity;
    for _ in 0..64 {
        let Ok((transform, parent, handle, link)) = nodes.get(current) else {
            break;
        };
        if let (Some(h), Some(link)) = (handle, link) {
            return Ok((current, h.0, link.0, pose_of(&frame)));
        }
        if let Some(transform) = transform {
            frame = *transform * frame;
        }
        let Some(parent) = parent else { break };
        current = parent.parent();
    }
    Err("no rapier rigid body on this entity or its ancestors (yet)".into())
}

#[allow(clippy::type_complexity)]
fn sync_inducers(
    mut backend: ResMut<DragBackend>,
    (air, wind): (Res<Air>, Res<Wind>),
    mut stats: ResMut<DragStats>,
    mut removed: RemovedComponents<DragInducer>,
    mut inducers: Query<(Entity, &DragInducer, &mut DragTelemetry)>,
    nodes: Query<(
        Option<&Transform>,
        Option<&ChildOf>,
        Option<&RapierRigidBodyHandle>,
        Option<&RapierContextEntityLink>,
    )>,
    contexts: Query<(), With<RapierRigidBodySet>>,
) {
    let backend = &mut *backend;
    for entity in removed.read() {
        if inducers.get(entity).is_err() {
            backend.remove_entry(entity);
        }
    }
    backend.contexts.retain(|c, _| contexts.contains(*c));
    for (entity, component, mut telemetry) in &mut inducers {
        let inducer = component.inducer();
        if let Err(e) = inducer.validate() {
            backend.remove_entry(entity);
            set_problem(&mut telemetry, format!("{e}"));
            continue;
        }
        let (body, rigid_body, context, frame_local) =
            match find_body(entity, &component.offset, &nodes) {
                Ok(found) => found,
                Err(e) => {
                    backend.remove_entry(entity);
                    set_problem(&mut telemetry, e);
                    continue;
                }
            };
        if let Some(e) = backend.entries.get(&entity) {
            let same = e.context == context
                && e.rigid_body == rigid_body
                && e.frame_local == frame_local
                && e.inducer == inducer;
            if same {
                continue;
            }
        }
        backend.remove_entry(entity);
        let drag = backend.contexts.entry(context).or_insert_with(|| {
            let mut c = ContextDrag::default();
            configure_air(&mut c.set, &air, &wind, &mut stats);
            c
        });
        match drag.set.add(rigid_body, frame_local, inducer) {
            Ok(handle) => {
                backend.entries.insert(
                    entity,
                    Entry {
                        context,
                        body,
                        rigid_body,
                        frame_local,
                        inducer,
                        handle,
                    },
                );
                if telemetry.problem.is_some() || telemetry.body != Some(body) {
                    telemetry.problem = None;
                    telemetry.body = Some(body);
                }
            }
            Err(e) => set_problem(&mut telemetry, format!("{e}")),
        }
    }
    if air.is_changed() || wind.is_changed() {
        for c in backend.contexts.values_mut() {
            configure_air(&mut c.set, &air, &wind, &mut stats);
        }
    }
}

fn set_problem(telemetry: &mut Mut<DragTelemetry>, problem: String) {
    if telemetry.problem.as_deref() != Some(problem.as_str()) {
        **telemetry = DragTelemetry {
            problem: Some(problem),
            ..default()
        };
    }
}

fn configure_air(set: &mut DragInducerSet, air: &Air, wind: &Wind, stats: &mut DragStats) {
    if let Err(e) = set.set_density(air.density_kg_m3) {
        stats.error = Some(format!("Air: {e}"));
    }
    set.set_wind(Box::new(AirWind {
        uniform: wind.uniform_world.as_dvec3(),
        field: wind.field.0.clone(),
    }));
}

#[allow(clippy::type_complexity)]
fn apply_drag(
    mut backend: ResMut<DragBackend>,
    mut stats: ResMut<DragStats>,
    mode: Res<TimestepMode>,
    time: Res<Time>,
    mut contexts: Query<(
        &mut RapierRigidBodySet,
        &RapierContextColliders,
        &RapierConfiguration,
        Option<&SimulationToRenderTime>,
    )>,
) {
    let backend = &mut *backend;
    let (mut bodies_n, mut inducers_n, mut newton, mut unconverged, mut non_finite) =
        (0, 0, 0, 0, 0);
    for (&context, drag) in backend.contexts.iter_mut() {
        let Ok((mut bodies, colliders, config, sim_to_render)) = contexts.get_mut(context) else {
            continue;
        };
        let Some(dt) = frame_dt(&mode, &time, config, sim_to_render) else {
            continue;
        };
        // The set's step contract, first half: the mass properties of new bodies that still
        // read zero (rapier may update them only at its step), then the drag of the step at the
        // set's time.
        let bodies = &mut bodies.bodies;
        match (drag.set).begin_step(bodies, &colliders.colliders, dt, config.gravity) {
            Ok(report) => {
                bodies_n += report.bodies;
                inducers_n += report.inducers;
                newton = newton.max(report.max_newton_iterations);
                unconverged += report.unconverged;
                non_finite += report.non_finite;
            }
            Err(e) => stats.error = Some(format!("drag step: {e}")),
        }
    }
    stats.bodies = bodies_n;
    stats.inducers = inducers_n;
    stats.max_newton_iterations = newton;
    stats.unconverged = unconverged;
    stats.non_finite = non_finite;
}

fn finish_drag(
    mut backend: ResMut<DragBackend>,
    mut stats: ResMut<DragStats>,
    mut contexts: Query<(&mut RapierRigidBodySet, Option<&RapierContextJoints>)>,
) {
    let mut stepped = false;
    let no_joints = MultibodyJointSet::new();
    for (&context, drag) in backend.contexts.iter_mut() {
        let Ok((mut bodies, joints)) = contexts.get_mut(context) else {
            continue;
        };
        // The second half: the drag out of the user forces, multibody links' velocities to the
        // end of the step (the next step's drag, and the balancer, read them), the time on.
        let joints = joints.map_or(&no_joints, |j| &j.multibody_joints);
        if drag.set.end_step(&mut bodies.bodies, joints).is_some() {
            stats.time_s = stats.time_s.max(drag.set.time_s);
            stepped = true;
        }
    }
    stats.steps += u64::from(stepped);
}

fn write_telemetry(
    backend: Res<DragBackend>,
    contexts: Query<&RapierRigidBodySet>,
    mut inducers: Query<&mut DragTelemetry, With<DragInducer>>,
) {
    for (&entity, e) in &backend.entries {
        let Ok(mut out) = inducers.get_mut(entity) else {
            continue;
        };
        let Some(t) = backend.set(e.context).and_then(|s| s.telemetry(e.handle)) else {
            continue;
        };
        let frame = contexts
            .get(e.context)
            .ok()
            .and_then(|b| b.bodies.get(e.rigid_body))
            .map(|rb| *rb.position() * e.frame_local);
        let InducerTelemetry {
            active,
            airspeed_world,
            normal_airspeed_m_s,
            force_world,
            torque_com_world,
            power_w,
        } = *t;
        *out = DragTelemetry {
            active,
            body: Some(e.body),
            problem: None,
            origin_world: frame.map_or(Vec3::ZERO, |f| f.translation),
            normal_world: frame.map_or(Vec3::Z, |f| f.rotation * Vec3::Z),
            airspeed_world: airspeed_world.as_vec3(),
            normal_airspeed_m_s,
            force_world: force_world.as_vec3(),
            torque_com_world: torque_com_world.as_vec3(),
            power_w,
        };
    }
}
