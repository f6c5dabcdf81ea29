//! Shared by the headless Bevy tests.

use std::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_aerotail::AeroTailPlugins;
use bevy_rapier3d::prelude::*;

/// A headless app with the physics at a fixed `dt` (s), gravity `gravity` (m/s², world).
// Each test file compiles this module on its own; the time-step test uses only `app_in`.
#[allow(dead_code)]
pub fn app(dt: f32, gravity: Vec3) -> App {
    app_in(
        TimestepMode::Fixed { dt, substeps: 1 },
        Duration::from_secs_f32(dt),
        gravity,
    )
}

/// A headless app stepping bevy_rapier in `mode`, each frame `frame` long (a manual
/// `TimeUpdateStrategy`, which a test may change between frames), gravity `gravity` (m/s², world).
pub fn app_in(mode: TimestepMode, frame: Duration, gravity: Vec3) -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, TransformPlugin))
        .add_plugins(RapierPhysicsPlugin::<NoUserData>::default())
        .add_plugins(AeroTailPlugins)
        .insert_resource(mode)
        .insert_resource(TimeUpdateStrategy::ManualDuration(frame));
    app.finish();
    app.cleanup();
    // PreStartup spawns the rapier context.
    app.update();
    let mut config = app
        .world_mut()
        .query::<&mut RapierConfiguration>()
        .single_mut(app.world_mut())
        .unwrap();
    config.gravity = gravity;
    app
}

/// `f` of the rapier body of `entity` (after an update has created it).
// Each test file compiles this module on its own; not every file reads bodies.
#[allow(dead_code)]
pub fn rapier_body<T>(
    app: &mut App,
    entity: Entity,
    f: impl FnOnce(&bevy_rapier3d::rapier::prelude::RigidBody) -> T,
) -> T {
    use bevy_rapier3d::plugin::context::RapierRigidBodySet;
    let handle = app.world().get::<RapierRigidBodyHandle>(entity).unwrap().0;
    let set = app
        .world_mut()
        .query::<&RapierRigidBodySet>()
        .single(app.world())
        .unwrap();
    f(&set.bodies[handle])
}
