//! The AeroTail monopods balancing in 3D, with drag arrows and a HUD.
//!
//! `cargo viewer` opens a window. Keys: `P` push, `R` reset, `T` the next robot (the pinned
//! monopod with an AeroTail, the same with a reaction wheel, and two AeroTails balancing pitch
//! and roll on a 1 mm ball foot, free on the ground), `Space` pause, `G` drag arrows on/off.
//!
//! `cargo viewer -- --screenshot docs/viewer.png --frames 15` renders without a window (to an
//! image, software Vulkan from Debian's mesa-vulkan-drivers is enough) and saves frame N as a
//! PNG. `--robot aerotail|rw|two-tails` picks the first robot (`--rw` is `--robot rw`),
//! `--tilt DEG` the robots' initial tilt in [0, 90) (default: 90° for the pinned monopods, 30°
//! towards azimuth 45° for the two tails).
//!
//! The physics runs in `FixedUpdate` at 1 kHz (the control law's rate), drawn at the frame rate.

use std::path::PathBuf;
use std::time::Duration;

use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisSim};
use aerotail::urdf::{Geometry, MonopodSpec, UrdfDocument};
use bevy::app::ScheduleRunnerPlugin;
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::render_resource::TextureFormat;
use bevy::render::view::screenshot::{save_to_disk, Screenshot, ScreenshotCaptured};
use bevy::time::TimeUpdateStrategy;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_aerotail::{
    spawn_urdf, DragGizmos, DragGizmosPlugin, DragPlugin, MonopodEntities, MonopodTail,
    PinnedMonopod, TailBalancerPlugin, TailBalancerTelemetry, TwoAxisBalancer,
    TwoAxisBalancerTelemetry, UrdfBase, UrdfSpawnOptions,
};
use bevy_rapier3d::prelude::*;
use clap::{Parser, ValueEnum};

/// Command-line options.
#[derive(Parser, Resource, Clone, Debug)]
#[command(
    name = "viewer",
    about = "The AeroTail monopods balancing in 3D, with drag arrows and a HUD"
)]
struct Options {
    /// Render without a window and save frame `--frames` as a PNG to FILE.
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// The frame a screenshot is taken of.
    #[arg(long, value_name = "N", default_value_t = 40)]
    frames: u32,
    /// The first robot.
    #[arg(long, value_enum, default_value_t = RobotKind::Aerotail, overrides_with = "rw")]
    robot: RobotKind,
    /// Start with the reaction-wheel robot (`--robot rw`; the later of the two wins).
    #[arg(long, overrides_with = "robot")]
    rw: bool,
    /// The robots' initial tilt in [0, 90) degrees (default: 90° for the pinned monopods, 30°
    /// towards azimuth 45° for the two tails).
    #[arg(long = "tilt", value_name = "DEG", value_parser = parse_tilt)]
    tilt_deg: Option<f64>,
}

/// `--tilt`: a tilt in [0, 90) degrees.
fn parse_tilt(v: &str) -> Result<f64, String> {
    let t: f64 = v.parse().map_err(|e| format!("{e}"))?;
    if (0.0..90.0).contains(&t) {
        Ok(t)
    } else {
        Err("expected a tilt in [0, 90) degrees".into())
    }
}

/// The robots, in the order `T` goes through them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum RobotKind {
    /// The pinned monopod with an AeroTail.
    Aerotail,
    /// The pinned monopod with a reaction wheel.
    Rw,
    /// Two AeroTails, pitch and roll, on a ball foot (`urdf/monopod_aerotail_2tails.urdf`).
    TwoTails,
}

impl RobotKind {
    fn next(self) -> Self {
        match self {
            Self::Aerotail => Self::Rw,
            Self::Rw => Self::TwoTails,
            Self::TwoTails => Self::Aerotail,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Aerotail => "AeroTail",
            Self::Rw => "reaction wheel",
            Self::TwoTails => "two AeroTails, pitch and roll, ball foot",
        }
    }

    fn default_tilt_deg(self) -> f64 {
        match self {
            Self::TwoTails => 30.0,
            _ => 90.0,
        }
    }
}

/// The robot in the scene.
#[derive(Resource)]
struct Robot {
    kind: RobotKind,
    spawned: Option<Spawned>,
}

/// A spawned robot's entities.
enum Spawned {
    /// A pinned monopod.
    Pinned(Box<MonopodEntities>),
    /// The two-tail robot: its root (leg and body) and its rigid bodies.
    TwoTails { root: Entity, bodies: Vec<Entity> },
}

impl Spawned {
    /// The entity pushes act on, and the rigid bodies to despawn.
    fn root_and_bodies(&self) -> (Entity, Vec<Entity>) {
        match self {
            Self::Pinned(e) => (e.leg, vec![e.tail, e.leg, e.foot]),
            Self::TwoTails { root, bodies } => (*root, bodies.clone()),
        }
    }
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
    let mut options = Options::parse();
    if options.rw {
        options.robot = RobotKind::Rw;
    }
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
            kind: options.robot,
            spawned: None,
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
        // Frames the pinned monopods and the two-tail robot's roll tail, 19 cm up.
        Transform::from_xyz(0.07, -0.56, 0.15).looking_at(Vec3::new(0.0, 0.0, 0.085), Vec3::Z),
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
    // The floor: drawn, and a collider (friction 1) for the robot that stands on its foot.
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::new(Vec3::Z, Vec2::splat(0.4)))),
        MeshMaterial3d(materials.add(Color::srgb(0.75, 0.78, 0.8))),
    ));
    commands.spawn((
        RigidBody::Fixed,
        Collider::cuboid(0.4, 0.4, 0.05),
        Friction::coefficient(1.0),
        Transform::from_xyz(0.0, 0.0, -0.05),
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
    let kind = robot.kind;
    robot.spawned = Some(spawn_robot(
        &mut commands,
        &mut meshes,
        &mut materials,
        kind,
        &options,
    ));
}

fn spawn_robot(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    kind: RobotKind,
    options: &Options,
) -> Spawned {
    let tilt_deg = options.tilt_deg.unwrap_or(kind.default_tilt_deg());
    match kind {
        RobotKind::Aerotail => Spawned::Pinned(Box::new(spawn_pinned(
            commands,
            meshes,
            materials,
            MonopodTail::Aerotail,
            tilt_deg,
        ))),
        RobotKind::Rw => Spawned::Pinned(Box::new(spawn_pinned(
            commands,
            meshes,
            materials,
            MonopodTail::Rw,
            tilt_deg,
        ))),
        RobotKind::TwoTails => spawn_two_tails(commands, meshes, materials, tilt_deg),
    }
}

/// The azimuth the two-tail robot starts tilted towards, degrees: both tails work.
const TWO_TAILS_AZIMUTH_DEG: f64 = 45.0;

/// `urdf/monopod_aerotail_2tails.urdf` through `spawn_urdf`, free on the floor, tilted
/// `tilt_deg` towards azimuth 45°, with a `TwoAxisBalancer` whose model the rapier runner
/// computes from the same file.
fn spawn_two_tails(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    tilt_deg: f64,
) -> Spawned {
    let file = "monopod_aerotail_2tails.urdf";
    let xml = MonopodSpec::reference_two_tails(None)
        .to_urdf_string()
        .expect("the reference two-tail robot generates");
    let doc = UrdfDocument::parse(&xml, file).expect("the generated two-tail URDF parses");
    let sim = TwoAxisSim::from_urdf_str(
        &xml,
        file,
        TwoAxisOptions {
            tilt_deg,
            azimuth_deg: TWO_TAILS_AZIMUTH_DEG,
            ..default()
        },
    )
    .expect("the built-in two-tail URDF loads into rapier");
    // R = Ry(pitch) Rx(roll) carrying the leg onto u = (sin α cos ψ, sin α sin ψ, cos α), as the
    // rapier runner tilts it; lifted so that the ball foot touches the floor.
    let (a, psi) = (
        (tilt_deg as f32).to_radians(),
        (TWO_TAILS_AZIMUTH_DEG as f32).to_radians(),
    );
    let u = Vec3::new(a.sin() * psi.cos(), a.sin() * psi.sin(), a.cos());
    let rotation = Quat::from_rotation_y(u.x.atan2(u.z)) * Quat::from_rotation_x((-u.y).asin());
    let radius = doc
        .links
        .iter()
        .find(|l| l.name == "foot")
        .and_then(|l| l.collisions.first())
        .and_then(|c| match c.geometry {
            Some(Geometry::Sphere { radius }) => Some(radius as f32),
            _ => None,
        })
        .expect("the two-tail URDF's foot is a ball");
    let options = UrdfSpawnOptions {
        root: Transform::from_xyz(0.0, 0.0, radius * (1.0 - a.cos())).with_rotation(rotation),
        base: UrdfBase::Free,
        ..default()
    };
    let spawned = spawn_urdf(commands, &doc, &options).expect("the two-tail URDF spawns");
    let root = spawned.root.expect("a root link");
    let (pitch, roll) = (spawned.links["tail"], spawned.links["roll_tail"]);
    commands
        .entity(root)
        .insert(TwoAxisBalancer::new(root, [pitch, roll], *sim.controller()));
    for &e in spawned.links.values().chain(spawned.inducers.values()) {
        commands.entity(e).insert(Visibility::default());
    }
    let steel = materials.add(Color::srgb(0.25, 0.27, 0.32));
    let body = materials.add(Color::srgb(0.2, 0.45, 0.8));
    let tail_color = materials.add(Color::srgb(0.85, 0.35, 0.15));
    let plate = materials.add(Color::srgba(0.95, 0.6, 0.2, 0.9));
    // The visuals' sizes from the file: the body's and the roll tail's joints up the leg, the
    // tips' distance from the axle, each inducer's area.
    let joint_z = |name: &str| {
        doc.joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| j.origin.xyz[2] as f32)
            .expect("the two-tail URDF's joints")
    };
    let inducer = |name: &str| {
        doc.inducers
            .iter()
            .find(|i| i.name == name)
            .expect("the two-tail URDF's inducers")
    };
    let leg_top = joint_z("leg_to_body");
    let mast_top = joint_z("roll_tail_joint");
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(radius.max(0.002)))),
        MeshMaterial3d(steel.clone()),
        Transform::from_xyz(0.0, 0.0, radius),
        ChildOf(spawned.links["foot"]),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Cylinder::new(0.0015, leg_top))),
        MeshMaterial3d(steel.clone()),
        Transform::from_xyz(0.0, 0.0, leg_top / 2.0)
            .with_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ChildOf(spawned.links["leg"]),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(0.008))),
        MeshMaterial3d(body),
        ChildOf(spawned.links["body"]),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Cylinder::new(0.001, mast_top))),
        MeshMaterial3d(steel),
        Transform::from_xyz(0.0, 0.0, mast_top / 2.0)
            .with_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ChildOf(spawned.links["body"]),
    ));
    let tip = inducer("tail_tip_pos_x").origin.xyz;
    let l2 = tip[0].hypot(tip[1]).hypot(tip[2]) as f32;
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(2.0 * l2, 0.003, 0.003))),
        MeshMaterial3d(tail_color.clone()),
        Transform::from_xyz(0.0, -0.006, 0.0),
        ChildOf(pitch),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(0.003, 2.0 * l2, 0.003))),
        MeshMaterial3d(tail_color),
        Transform::from_xyz(-0.006, 0.0, 0.0),
        ChildOf(roll),
    ));
    for (name, &entity) in &spawned.inducers {
        if name.starts_with("body_face") {
            continue;
        }
        let side = (inducer(name).inducer.area_m2 as f32).sqrt();
        commands.spawn((
            Mesh3d(meshes.add(Cuboid::new(side, side, 0.0008))),
            MeshMaterial3d(plate.clone()),
            ChildOf(entity),
        ));
    }
    Spawned::TwoTails {
        root,
        bodies: vec![root, pitch, roll],
    }
}

fn spawn_pinned(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    tail: MonopodTail,
    tilt_deg: f64,
) -> MonopodEntities {
    let robot = PinnedMonopod {
        correction_deg: tilt_deg,
        ..PinnedMonopod::reference(tail)
    };
    let e = robot
        .spawn(commands)
        .expect("the reference monopod's URDF spawns");
    for &entity in e.by_name.values() {
        commands.entity(entity).insert(Visibility::default());
    }
    // The visuals' lengths and plates from the robot's spec; their thicknesses are drawn.
    let spec = &robot.spec;
    let l1 = spec.leg_half_length() as f32;
    let l2 = spec.tail_half_length_m as f32;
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
        ChildOf(e.by_name["foot"]),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(0.008))),
        MeshMaterial3d(body),
        ChildOf(e.by_name["body"]),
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
    let side = (spec.inducer_area_m2 as f32).sqrt();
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
        if let Some(s) = &robot.spawned {
            // About y for the pinned monopods; about a diagonal for the two tails.
            let axis = match s {
                Spawned::Pinned(_) => Vec3::Y,
                Spawned::TwoTails { .. } => Vec3::new(1.0, 1.0, 0.0).normalize(),
            };
            commands
                .entity(s.root_and_bodies().0)
                .insert(ExternalImpulse {
                    impulse: Vec3::ZERO,
                    torque_impulse: axis * 1.5e-4,
                });
        }
    }
    let switch = input.just_pressed(KeyCode::KeyT);
    if switch {
        robot.kind = robot.kind.next();
    }
    if switch || input.just_pressed(KeyCode::KeyR) {
        if let Some(s) = robot.spawned.take() {
            for entity in s.root_and_bodies().1 {
                commands.entity(entity).despawn();
            }
        }
        let kind = robot.kind;
        robot.spawned = Some(spawn_robot(
            &mut commands,
            &mut meshes,
            &mut materials,
            kind,
            &options,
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
    one: Query<&TailBalancerTelemetry>,
    two: Query<&TwoAxisBalancerTelemetry>,
    configs: Query<&RapierConfiguration>,
    mut text: Query<&mut Text, With<Hud>>,
) {
    let Some(s) = &robot.spawned else { return };
    let root = s.root_and_bodies().0;
    let paused = if configs.iter().any(|c| !c.physics_pipeline_active) {
        " (paused)"
    } else {
        ""
    };
    let name = robot.kind.name();
    let keys = "[P] push  [R] reset  [T] next robot  [Space] pause  [G] arrows";
    let body = if let Ok(t) = one.get(root) {
        format!(
            "{name}{paused}   t = {:.2} s\ntilt {:7.2} deg\ntail speed {:7.1} rad/s\n\
             motor torque {:7.2} mN m\nenergy {:6.3} J (|tau w2|)",
            t.time_s,
            t.tilt_rad.to_degrees(),
            t.tail_speed_rad_s,
            1e3 * t.motor_torque_nm,
            t.energy_abs_j,
        )
    } else if let Ok(t) = two.get(root) {
        format!(
            "{name}{paused}   t = {:.2} s\ntilt {:7.2} deg\ntail speeds {:7.1} / {:7.1} rad/s \
             (pitch / roll)\nmotor torques {:7.2} / {:7.2} mN m\nenergy {:6.3} / {:6.3} J (|tau w2|)",
            t.time_s,
            t.tilt_rad.to_degrees(),
            t.tail_speed_rad_s[0],
            t.tail_speed_rad_s[1],
            1e3 * t.motor_torque_nm[0],
            1e3 * t.motor_torque_nm[1],
            t.energy_abs_j[0],
            t.energy_abs_j[1],
        )
    } else {
        return;
    };
    for mut text in &mut text {
        text.0 = format!("{body}\n{keys}");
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
