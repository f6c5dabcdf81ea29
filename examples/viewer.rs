//! The pinned AeroTail monopod balancing in 3D, with drag arrows and a HUD.
//!
//! `cargo viewer` opens a window. Keys: `P` push, `R` reset, `T` switch the tail (AeroTail /
//! reaction wheel), `Space` pause, `G` drag arrows on/off.
//!
//! `cargo viewer -- --screenshot docs/viewer.png --frames 15` renders without a window (to an
//! image, software Vulkan from Debian's mesa-vulkan-drivers is enough) and saves frame N as a
//! PNG. `--rw` starts with the reaction wheel, `--tilt DEG` sets the initial tilt (default 90).
//!
//! The physics runs in `FixedUpdate` at 1 kHz (the control law's rate), drawn at the frame rate.

use std::path::PathBuf;
use std::time::Duration;

use aerotail::bevy::{
    DragGizmos, DragGizmosPlugin, DragPlugin, MonopodEntities, MonopodTail, PinnedMonopod,
    TailBalancerPlugin, TailBalancerTelemetry,
};
use bevy::app::ScheduleRunnerPlugin;
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::render_resource::TextureFormat;
use bevy::render::view::screenshot::{save_to_disk, Screenshot, ScreenshotCaptured};
use bevy::time::TimeUpdateStrategy;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_rapier3d::prelude::*;

/// Command-line options.
#[derive(Resource, Clone, Debug)]
struct Options {
    screenshot: Option<PathBuf>,
    frames: u32,
    tail: MonopodTail,
    tilt_deg: f64,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        screenshot: None,
        frames: 40,
        tail: MonopodTail::Aerotail,
        tilt_deg: 90.0,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--screenshot" => o.screenshot = Some(PathBuf::from(value("--screenshot")?)),
            "--frames" => {
                o.frames = value("--frames")?
                    .parse()
                    .map_err(|e| format!("--frames: {e}"))?
            }
            "--tilt" => {
                o.tilt_deg = value("--tilt")?
                    .parse()
                    .map_err(|e| format!("--tilt: {e}"))?
            }
            "--rw" => o.tail = MonopodTail::Rw,
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(o)
}

/// The robot in the scene.
#[derive(Resource)]
struct Robot {
    tail: MonopodTail,
    entities: Option<MonopodEntities>,
}

/// The HUD text.
#[derive(Component)]
struct Hud;

/// The off-screen image of a screenshot run.
#[derive(Resource)]
struct Target(Handle<Image>);

/// Set when the screenshot has been written.
#[derive(Resource, Default)]
struct Saved(bool);

fn main() -> AppExit {
    let options = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("viewer: {e}");
            return AppExit::error();
        }
    };
    let mut app = App::new();
    if options.screenshot.is_some() {
        app.add_plugins(
            DefaultPlugins
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    ..default()
                })
                .disable::<WinitPlugin>(),
        )
        .add_plugins(ScheduleRunnerPlugin::run_loop(Duration::ZERO))
        // Each frame is 1/60 s of simulated time, however long software rendering takes.
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            1.0 / 60.0,
        )))
        .init_resource::<Saved>()
        .add_systems(Update, screenshot);
    } else {
        app.add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "aerotail: AeroTail monopod".into(),
                ..default()
            }),
            ..default()
        }))
        .add_systems(Update, keys);
    }
    app.add_plugins(RapierPhysicsPlugin::<NoUserData>::default().in_fixed_schedule())
        .add_plugins((
            DragPlugin::default().in_schedule(FixedUpdate),
            TailBalancerPlugin::default().in_schedule(FixedUpdate),
            DragGizmosPlugin,
        ))
        .insert_resource(Time::<Fixed>::from_seconds(1e-3))
        .insert_resource(TimestepMode::Fixed {
            dt: 1e-3,
            substeps: 1,
        })
        .insert_resource(DragGizmos {
            metres_per_newton: 0.4,
            ..default()
        })
        .insert_resource(ClearColor(Color::srgb(0.93, 0.94, 0.96)))
        .insert_resource(Robot {
            tail: options.tail,
            entities: None,
        })
        .insert_resource(options)
        .add_systems(Startup, (setup, set_gravity).chain())
        .add_systems(Update, hud);
    app.run()
}

fn set_gravity(mut configs: Query<&mut RapierConfiguration>) {
    for mut c in &mut configs {
        c.gravity = Vec3::new(0.0, 0.0, -9.81);
    }
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut images: ResMut<Assets<Image>>,
    mut robot: ResMut<Robot>,
    options: Res<Options>,
) {
    let camera = (
        Camera3d::default(),
        Transform::from_xyz(0.05, -0.42, 0.11).looking_at(Vec3::new(0.0, 0.0, 0.055), Vec3::Z),
    );
    let camera = if options.screenshot.is_some() {
        let image = images.add(Image::new_target_texture(
            1280,
            720,
            TextureFormat::Rgba8UnormSrgb,
            None,
        ));
        let cam = commands
            .spawn((camera, RenderTarget::Image(image.clone().into())))
            .id();
        commands.insert_resource(Target(image));
        cam
    } else {
        commands.spawn(camera).id()
    };
    commands.spawn((
        DirectionalLight {
            illuminance: 8000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(0.3, -0.5, 1.0).looking_at(Vec3::ZERO, Vec3::Z),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::new(Vec3::Z, Vec2::splat(0.4)))),
        MeshMaterial3d(materials.add(Color::srgb(0.75, 0.78, 0.8))),
    ));
    commands.spawn((
        Hud,
        Text::new(""),
        TextColor(Color::srgb(0.1, 0.1, 0.15)),
        Node {
            position_type: PositionType::Absolute,
            top: Val::Px(12.0),
            left: Val::Px(12.0),
            ..default()
        },
        UiTargetCamera(camera),
    ));
    let tail = robot.tail;
    robot.entities = Some(spawn_robot(
        &mut commands,
        &mut meshes,
        &mut materials,
        tail,
        options.tilt_deg,
    ));
}

fn spawn_robot(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    tail: MonopodTail,
    tilt_deg: f64,
) -> MonopodEntities {
    let robot = PinnedMonopod {
        tail,
        correction_deg: tilt_deg,
        ..default()
    };
    let e = robot.spawn(commands);
    for &entity in [e.foot, e.leg, e.tail].iter().chain(&e.inducers) {
        commands.entity(entity).insert(Visibility::default());
    }
    let l1 = robot.leg_half_length_m as f32;
    let l2 = robot.tail_half_length_m as f32;
    let steel = materials.add(Color::srgb(0.25, 0.27, 0.32));
    let body = materials.add(Color::srgb(0.2, 0.45, 0.8));
    let tail_color = materials.add(match tail {
        MonopodTail::Aerotail => Color::srgb(0.85, 0.35, 0.15),
        MonopodTail::Rw => Color::srgb(0.3, 0.6, 0.3),
    });
    let plate = materials.add(Color::srgba(0.95, 0.6, 0.2, 0.9));
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(0.004))),
        MeshMaterial3d(steel.clone()),
        ChildOf(e.foot),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Cylinder::new(0.0015, 2.0 * l1))),
        MeshMaterial3d(steel.clone()),
        Transform::from_xyz(0.0, 0.0, l1)
            .with_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ChildOf(e.leg),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(0.008))),
        MeshMaterial3d(body),
        Transform::from_xyz(0.0, 0.0, 2.0 * l1),
        ChildOf(e.leg),
    ));
    let thickness = if tail == MonopodTail::Rw {
        0.006
    } else {
        0.003
    };
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(2.0 * l2, thickness, thickness))),
        MeshMaterial3d(tail_color),
        Transform::from_xyz(0.0, -0.006, 0.0),
        ChildOf(e.tail),
    ));
    let side = (robot.inducer_area_m2 as f32).sqrt();
    for &inducer in &e.inducers {
        commands.spawn((
            Mesh3d(meshes.add(Cuboid::new(side, side, 0.0008))),
            MeshMaterial3d(plate.clone()),
            Transform::from_xyz(0.0, -0.006, 0.0),
            ChildOf(inducer),
        ));
    }
    e
}

#[allow(clippy::too_many_arguments)]
fn keys(
    input: Res<ButtonInput<KeyCode>>,
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut robot: ResMut<Robot>,
    mut configs: Query<&mut RapierConfiguration>,
    mut gizmos: ResMut<DragGizmos>,
    options: Res<Options>,
) {
    if input.just_pressed(KeyCode::KeyP) {
        if let Some(e) = &robot.entities {
            commands.entity(e.leg).insert(ExternalImpulse {
                impulse: Vec3::ZERO,
                torque_impulse: Vec3::Y * 1.5e-4,
            });
        }
    }
    let switch = input.just_pressed(KeyCode::KeyT);
    if switch {
        robot.tail = match robot.tail {
            MonopodTail::Aerotail => MonopodTail::Rw,
            MonopodTail::Rw => MonopodTail::Aerotail,
        };
    }
    if switch || input.just_pressed(KeyCode::KeyR) {
        if let Some(e) = robot.entities.take() {
            for entity in [e.tail, e.leg, e.foot] {
                commands.entity(entity).despawn();
            }
        }
        let tail = robot.tail;
        robot.entities = Some(spawn_robot(
            &mut commands,
            &mut meshes,
            &mut materials,
            tail,
            options.tilt_deg,
        ));
    }
    if input.just_pressed(KeyCode::Space) {
        for mut c in &mut configs {
            c.physics_pipeline_active = !c.physics_pipeline_active;
        }
    }
    if input.just_pressed(KeyCode::KeyG) {
        gizmos.enabled = !gizmos.enabled;
    }
}

fn hud(
    robot: Res<Robot>,
    telemetry: Query<&TailBalancerTelemetry>,
    configs: Query<&RapierConfiguration>,
    mut text: Query<&mut Text, With<Hud>>,
) {
    let Some(e) = &robot.entities else { return };
    let Ok(t) = telemetry.get(e.leg) else { return };
    let paused = configs.iter().any(|c| !c.physics_pipeline_active);
    let name = match robot.tail {
        MonopodTail::Aerotail => "AeroTail",
        MonopodTail::Rw => "reaction wheel",
    };
    for mut text in &mut text {
        text.0 = format!(
            "{name}{}   t = {:.2} s\ntilt {:7.2} deg\ntail speed {:7.1} rad/s\nmotor torque {:7.2} mN m\n\
             energy {:6.3} J (|tau w2|)\n[P] push  [R] reset  [T] tail  [Space] pause  [G] arrows",
            if paused { " (paused)" } else { "" },
            t.time_s,
            t.tilt_rad.to_degrees(),
            t.tail_speed_rad_s,
            1e3 * t.motor_torque_nm,
            t.energy_abs_j,
        );
    }
}

fn screenshot(
    mut commands: Commands,
    mut frame: Local<u32>,
    options: Res<Options>,
    target: Option<Res<Target>>,
    saved: Res<Saved>,
    mut exit: MessageWriter<AppExit>,
) {
    *frame += 1;
    let (Some(path), Some(target)) = (&options.screenshot, target) else {
        return;
    };
    if *frame == options.frames {
        commands
            .spawn(Screenshot::image(target.0.clone()))
            .observe(save_to_disk(path.clone()))
            .observe(|_: On<ScreenshotCaptured>, mut saved: ResMut<Saved>| saved.0 = true);
    }
    if saved.0 {
        println!(
            "viewer: wrote {} (frame {})",
            path.display(),
            options.frames
        );
        exit.write(AppExit::Success);
    } else if *frame > options.frames + 600 {
        eprintln!("viewer: no screenshot after 600 more frames");
        exit.write(AppExit::error());
    }
}
