//! # bevy_aerotail
//!
//! AeroTail in Bevy: drag inducers and the tail balancers over bevy_rapier3d, on the `aerotail`
//! plugin crate.
//!
//! Why a crate of its own: a game or a robot scene in Bevy simulates with bevy_rapier, which
//! owns the rapier bodies, and Bevy 0.20 needs Rust 1.97.1 (this crate's `rust-version`) while
//! the plugin crate builds on 1.90. This crate adds no physics of its own: it maps [`DragInducer`]
//! components into the plugin's [`DragInducerSet`](aerotail::drag::DragInducerSet) and
//! runs its implicit per-body drag solve directly on bevy_rapier's `RigidBodySet` (one formula,
//! [`aero::Inducer::wrench`](aerotail::aero::Inducer::wrench)); [`TailBalancer`] calls the
//! [`control`](aerotail::control) law. A user's `ExternalForce` on the same body is kept: drag and
//! motor torques are added after bevy_rapier has written it and taken out after the step.
//!
//! | plugin | set | runs (physics schedule, `PostUpdate` by default) |
//! | --- | --- | --- |
//! | [`DragPlugin`] | [`DragSystems`] `Sync`, `Apply` | after `PhysicsSet::SyncBackend`, before `StepSimulation` |
//! | | [`DragSystems`] `Finish`, `Telemetry` | after `StepSimulation`, before `Writeback` |
//! | [`TailBalancerPlugin`] | [`TailBalancerSystems::Actuate`] | after `SyncBackend`, before `DragSystems::Apply` |
//! | | [`TailBalancerSystems::Release`] | after `DragSystems::Finish`, before `Writeback` |
//! | `DragGizmosPlugin` (feature `gizmos`) | `DragGizmoSystems` | `Update` |
//!
//! Robots: [`spawn_urdf`] spawns a URDF (with the aerotail inducer extension) as entities, names
//! → entities; [`PinnedMonopod`] spawns a monopod (default the project's reference robot) from its
//! generated URDF through [`spawn_urdf`], pinned at the foot, with its [`TailBalancer`];
//! [`spawn_balancing_robot`] puts any robot of [`aerotail::robots::balance`] (a
//! [`BalanceSim`](aerotail::robots::balance::BalanceSim): one or two tails, on a point foot or a
//! line of two feet) on its ground with its [`Balancer`].
//!
//! | component / resource | what | units |
//! | --- | --- | --- |
//! | [`DragInducer`] | a face on a rigid body or on a child entity (the child's transform is the frame, `+z` the normal) | m², — |
//! | [`DragTelemetry`] (required by it) | airspeed, force, torque about the COM, power of the last step | m/s, N, N·m, W |
//! | [`Air`] | the air's density (the same type as [`aerotail::aero::Air`]) | kg/m³ |
//! | [`Wind`] | uniform wind, optional [`WindField`](aerotail::aero::WindField) | m/s |
//! | [`DragStats`] | bodies, inducers, Newton iterations, errors of the last step | |
//! | [`TailBalancer`] | body and tail entities, gains, the law's model | 1/s², 1/s, kg·m², N·m |
//! | [`TailBalancerTelemetry`] (required by it) | tilt, tail speed, motor torque, energy | rad, rad/s, N·m, J |
//! | [`TwoAxisBalancer`] | body, two tails, the two-axis law | |
//! | [`Balancer`] | root, tails and their mounts, [`BalanceLaw`](aerotail::robots::balance::BalanceLaw) | |
//! | [`BalancerTelemetry`] (required by it) | tilt, errors, torques, tail and motor speeds, energy per tail | rad, N·m, rad/s, J |
//!
//! # Time steps
//!
//! Each frame's drag is solved once for the time bevy_rapier will advance in that frame (the
//! sum of its substeps) and held over its substeps. Use `TimestepMode::Fixed` for reproducible
//! runs; `Variable` and `Interpolated` work too (the drag solve is stable at any step).
//!
//! # Example
//!
//! ```
//! use bevy_aerotail::{AeroTailPlugins, DragInducer, DragTelemetry};
//! use bevy::prelude::*;
//! use bevy::time::TimeUpdateStrategy;
//! use bevy_rapier3d::prelude::*;
//!
//! let mut app = App::new();
//! app.add_plugins((MinimalPlugins, TransformPlugin))
//!     .add_plugins(RapierPhysicsPlugin::<NoUserData>::default())
//!     .add_plugins(AeroTailPlugins)
//!     .insert_resource(TimestepMode::Fixed { dt: 1.0 / 60.0, substeps: 1 })
//!     .insert_resource(TimeUpdateStrategy::ManualDuration(std::time::Duration::from_secs_f64(1.0 / 60.0)));
//! // A 10 cm square plate of 100 g falling face first (bevy_rapier's gravity is -y): one line.
//! let plate = app
//!     .world_mut()
//!     .spawn((
//!         RigidBody::Dynamic,
//!         Collider::cuboid(0.05, 0.005, 0.05),
//!         ColliderMassProperties::Mass(0.1),
//!         Transform::from_xyz(0.0, 1000.0, 0.0),
//!         DragInducer::new(0.01).facing(Vec3::Y),
//!     ))
//!     .id();
//! for _ in 0..600 {
//!     app.update();
//! }
//! // Terminal speed sqrt(2 m g / (rho C_D A)) = 8.95 m/s.
//! let v = app.world().get::<DragTelemetry>(plate).unwrap().airspeed_world.y;
//! assert!((v + 8.95).abs() < 0.01, "{v}");
//! ```

pub mod any_robot;
mod balance;
mod drag;
#[cfg(feature = "gizmos")]
mod gizmos;
pub mod monopod;
mod step;
mod urdf;

pub use any_robot::{
    spawn_balancing_robot, BalancingRobot, BalancingSpawnOptions, FOOT_GROUPS, GROUND_GROUPS,
    OTHER_GROUPS,
};
pub use balance::{
    Balancer, BalancerTelemetry, TailBalancer, TailBalancerPlugin, TailBalancerSystems,
    TailBalancerTelemetry, TwoAxisBalancer, TwoAxisBalancerTelemetry,
};
pub use drag::{
    Air, DragInducer, DragPlugin, DragStats, DragSystems, DragTelemetry, SharedWind, Wind,
};
#[cfg(feature = "gizmos")]
pub use gizmos::{DragGizmoSystems, DragGizmos, DragGizmosPlugin};
pub use monopod::{MonopodEntities, MonopodSpec, MonopodTail, PinnedMonopod};
pub use urdf::{spawn_urdf, SpawnedUrdf, UrdfBase, UrdfSpawnOptions};

use bevy::app::PluginGroupBuilder;
use bevy::prelude::*;

/// [`DragPlugin`] and [`TailBalancerPlugin`] in bevy_rapier's default schedule (`PostUpdate`),
/// plus `DragGizmosPlugin` with the `gizmos` feature. For physics in `FixedUpdate`, add the
/// plugins one by one with `.in_schedule(FixedUpdate)`.
pub struct AeroTailPlugins;

impl PluginGroup for AeroTailPlugins {
    fn build(self) -> PluginGroupBuilder {
        let group = PluginGroupBuilder::start::<Self>()
            .add(DragPlugin::default())
            .add(TailBalancerPlugin::default());
        #[cfg(feature = "gizmos")]
        let group = group.add(DragGizmosPlugin);
        group
    }
}
