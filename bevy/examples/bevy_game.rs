//! A small game scene with drag: a paper plane, leaves in gusty wind, and a flag.
//!
//! Run headless (prints what happens): `cargo bevy-game`. Adding drag to a body is one
//! component, [`DragInducer`], on the rigid-body entity or on a child entity placed where the face
//! is; the [`Wind`] resource holds the wind (and `Air` the density). Bevy's conventions are kept: `y` is
//! up and bevy_rapier's gravity is `−y`.

use std::time::Duration;

use aerotail::aero::GustWind;
use bevy::math::DVec3;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_aerotail::{AeroTailPlugins, DragInducer, DragStats, Wind};
use bevy_rapier3d::prelude::*;

/// Marks the things whose fate the example prints.
#[derive(Component)]
enum Prop {
    Plane,
    Leaf,
    FlagPanel,
}

fn setup(mut commands: Commands) {
    // The ground.
    commands.spawn((
        RigidBody::Fixed,
        Collider::cuboid(50.0, 0.1, 50.0),
        Transform::from_xyz(0.0, -0.1, 0.0),
    ));

    // A paper plane (5 g) thrown at 6 m/s along +x from 2 m, nose slightly up. Drag in two
    // components: the wing (a face whose normal is the plane's up axis, a little behind the
    // centre of mass, so the plane weathervanes into its flight path) and a fin for yaw.
    commands
        .spawn((
            Prop::Plane,
            RigidBody::Dynamic,
            Collider::cuboid(0.12, 0.005, 0.06),
            ColliderMassProperties::Mass(0.005),
            Transform::from_xyz(0.0, 2.0, 0.0).with_rotation(Quat::from_rotation_z(0.1)),
            Velocity::linear(Vec3::new(6.0, 0.0, 0.0)),
        ))
        .with_children(|plane| {
            plane.spawn((
                DragInducer::new(0.018).facing(Vec3::Y),
                Transform::from_xyz(-0.03, 0.0, 0.0),
            ));
            plane.spawn((
                DragInducer::new(0.002).facing(Vec3::Z),
                Transform::from_xyz(-0.10, 0.0, 0.0),
            ));
        });

    // Twenty leaves (0.5 g, 4 cm across) falling from 6-8 m in a 3 m/s gusty breeze. The face is
    // strip-integrated (a spanned face also damps tumbling); two small edge faces on child
    // entities give the leaf some drag edge-on, so that the wind carries it.
    for i in 0..20 {
        let f = i as f32;
        let tilt = Quat::from_euler(EulerRot::XYZ, 0.3 * f.sin(), f, 0.4 * f.cos());
        commands
            .spawn((
                Prop::Leaf,
                RigidBody::Dynamic,
                Velocity::zero(),
                Collider::cuboid(0.02, 0.001, 0.02),
                ColliderMassProperties::Mass(0.0005),
                Transform::from_xyz(-3.0 + 0.3 * f, 6.0 + 0.1 * f, 3.0).with_rotation(tilt),
                DragInducer::new(0.0016).facing(Vec3::Y).with_span(0.04, 4),
            ))
            .with_children(|leaf| {
                leaf.spawn(DragInducer::new(0.0003).facing(Vec3::X));
                leaf.spawn(DragInducer::new(0.0003).facing(Vec3::Z));
            });
    }

    // A flag: four 20 cm panels hinged about the vertical, one after the other, on a fixed pole.
    let pole = commands
        .spawn((RigidBody::Fixed, Transform::from_xyz(0.0, 1.5, -3.0)))
        .id();
    let mut parent = pole;
    for i in 0..4 {
        let panel = commands
            .spawn((
                Prop::FlagPanel,
                RigidBody::Dynamic,
                Velocity::zero(),
                Collider::cuboid(0.1, 0.15, 0.002),
                ColliderMassProperties::Mass(0.01),
                Transform::from_xyz(0.1 + 0.2 * i as f32, 1.5, -3.0),
                Damping {
                    linear_damping: 0.0,
                    angular_damping: 0.5,
                },
                ImpulseJoint::new(
                    parent,
                    RevoluteJointBuilder::new(Vec3::Y)
                        .local_anchor1(if i == 0 {
                            Vec3::ZERO
                        } else {
                            Vec3::new(0.1, 0.0, 0.0)
                        })
                        .local_anchor2(Vec3::new(-0.1, 0.0, 0.0)),
                ),
                DragInducer::new(0.06).facing(Vec3::Z),
            ))
            .id();
        parent = panel;
    }
}

fn main() {
    let dt = 1.0 / 60.0;
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, TransformPlugin))
        .add_plugins(RapierPhysicsPlugin::<NoUserData>::default())
        .add_plugins(AeroTailPlugins)
        .insert_resource(TimestepMode::Fixed { dt, substeps: 1 })
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f32(
            dt,
        )))
        // The wind: 3 m/s along +x with 30 % turbulence, the same wherever the frame rate.
        .insert_resource(Wind::default().with_field(GustWind::new(
            DVec3::new(3.0, 0.0, 0.0),
            0.3,
            16,
            0.5,
            20.0,
            7,
        )))
        .add_systems(Startup, setup);
    app.finish();
    app.cleanup();
    for frame in 0..=600 {
        app.update();
        if frame % 120 == 0 {
            report(&mut app, frame as f32 * dt);
        }
    }
}

fn report(app: &mut App, t: f32) {
    let mut plane = Vec3::ZERO;
    let (mut leaves, mut aloft, mut leaf_drift, mut leaf_speed) = (0, 0, 0.0, 0.0);
    let mut flag_tip = Vec3::ZERO;
    let mut query = app.world_mut().query::<(&Prop, &Transform, &Velocity)>();
    for (prop, transform, velocity) in query.iter(app.world()) {
        match prop {
            Prop::Plane => plane = transform.translation,
            Prop::Leaf => {
                leaves += 1;
                aloft += usize::from(transform.translation.y > 0.05);
                leaf_drift += transform.translation.x + 3.0;
                leaf_speed += -velocity.linear.y;
            }
            Prop::FlagPanel => {
                if transform.translation.x > flag_tip.x || flag_tip == Vec3::ZERO {
                    flag_tip = transform.translation;
                }
            }
        }
    }
    let n = leaves.max(1) as f32;
    let stats = app.world().resource::<DragStats>();
    println!(
        "t = {t:4.1} s | plane at x {:5.2} m, height {:4.2} m | leaves: mean drift {:5.2} m, \
         mean fall speed {:4.2} m/s, {aloft} aloft | flag tip at x {:4.2} m, z {:5.2} m | drag on {} bodies",
        plane.x,
        plane.y,
        leaf_drift / n - 0.15 * (n - 1.0),
        leaf_speed / n,
        flag_tip.x,
        flag_tip.z + 3.0,
        stats.bodies,
    );
}
