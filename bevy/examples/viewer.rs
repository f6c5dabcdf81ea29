//! The AeroTail monopods, and any robot with grafted tails, balancing in 3D, with drag arrows
//! and a HUD.
//!
//! `cargo viewer` opens a window. Keys: `P` push, `R` reset, `T` the next robot (the pinned
//! monopod with an AeroTail, the same with a reaction wheel, two AeroTails balancing pitch
//! and roll on a 1 mm ball foot, free on the ground, and the `--urdf` robot if there is one),
//! `Space` pause, `G` drag arrows on/off.
//!
//! `cargo viewer -- --screenshot docs/viewer.png --frames 15` renders without a window (to an
//! image, software Vulkan from Debian's mesa-vulkan-drivers is enough) and saves frame N as a
//! PNG. `--robot aerotail|rw|two-tails` picks the first robot (`--rw` is `--robot rw`),
//! `--tilt DEG` the robots' initial tilt in [0, 90) (default: 90° for the pinned monopods, 30°
//! towards azimuth `--azimuth` (default 45°) for the two tails).
//!
//! # Any robot
//!
//! `--urdf FILE --support LINK[,LINK]` balances any URDF with tails grafted on
//! (`aerotail graft`) on its support, as `aerotail balance` does
//! ([`BalanceSim`]: a point foot and two tails, or a line of two feet and one tail), spawned by
//! [`spawn_balancing_robot`] with its [`Balancer`]; it is the first robot. `--joint NAME=RAD`
//! (repeated) is the pose it stands and is held in (the other joints fused at it), `--dt-s S`
//! the physics step (default 1 ms; the viewer's physics runs at it while that robot is shown),
//! `--tilt DEG` its start tilt (default 10°; signed on a line), `--azimuth DEG` the direction a
//! point-supported robot starts tipped towards (default 0°). For example, Unitree A1 on its
//! FL–RR diagonal with one tail:
//!
//! ```text
//! aerotail graft tests/fixtures/real_robots/a1/a1.urdf --link trunk --tails pitch \
//!     --axis 0.81,0.586,0 --tail-mass 0.2 --half-length 0.3 --inducer-area 0.02 --mast 0.1 \
//!     -o /tmp/a1_tail.urdf
//! cargo viewer -- --urdf /tmp/a1_tail.urdf --support FL_foot,RR_foot --dt-s 0.002 \
//!     --joint FL_thigh_joint=0.5 --joint FL_calf_joint=-1.0 ... --screenshot docs/viewer_a1_diagonal.png
//! ```
//!
//! Nobody drew that robot, so the viewer draws what the physics has: each collider of the
//! spawned robot as a mesh of its shape at its pose (cuboids, balls, cylinders, capsules; any
//! other shape as its bounding box), grey, the support links' in blue; each tail as thin boxes
//! from its axle to its inducers with a square plate of each inducer's area, orange, and a
//! thin mast from the link it is mounted on to its axle. The runner's world is shifted so that
//! the ground's top is at `z = 0` under the robot (the floor collider there touches only the
//! support, as the runner's ground does), and the camera frames the robot's bounding box at
//! the start. The HUD shows [`BalancerTelemetry`]: tilt, motor torques, tail speeds, energy.
//! `P` gives the root a torque impulse of 0.3 rad/s times the law's inertia about the
//! support, about the line (line) or a level diagonal (point).
//!
//! The physics runs in `FixedUpdate` at 1 kHz (the control law's rate; the `--urdf` robot's at
//! `--dt-s`), drawn at the frame rate.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::time::Duration;

use aerotail::robots::balance::{BalanceOptions, BalanceSim, Support};
use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisSim};
use aerotail::urdf::{collision_shapes, Geometry, MonopodSpec, UrdfDocument};
use bevy::app::ScheduleRunnerPlugin;
use bevy::camera::RenderTarget;
use bevy::ecs::system::SystemParam;
use bevy::ecs::world::CommandQueue;
use bevy::prelude::*;
use bevy::render::render_resource::TextureFormat;
use bevy::render::view::screenshot::{save_to_disk, Screenshot, ScreenshotCaptured};
use bevy::render::view::DebandDither;
use bevy::time::TimeUpdateStrategy;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_aerotail::{
    spawn_balancing_robot, spawn_urdf, Balancer, BalancerTelemetry, BalancingSpawnOptions,
    DragGizmos, DragGizmosPlugin, DragPlugin, MonopodEntities, MonopodTail, PinnedMonopod,
    TailBalancerPlugin, TailBalancerTelemetry, TwoAxisBalancer, TwoAxisBalancerTelemetry, UrdfBase,
    UrdfSpawnOptions, GROUND_GROUPS,
};
use bevy_rapier3d::prelude::*;
use bevy_rapier3d::rapier::glamx::DPose3;
use bevy_rapier3d::rapier::math::Pose;
use clap::{Parser, ValueEnum};

/// Command-line options.
#[derive(Parser, Resource, Clone, Debug)]
#[command(
    name = "viewer",
    about = "The AeroTail monopods, and any robot with grafted tails, balancing in 3D, with drag \
             arrows and a HUD"
)]
struct Options {
    /// Render without a window and save frame `--frames` as a PNG to FILE.
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// The frame a screenshot is taken of.
    #[arg(long, value_name = "N", default_value_t = 40)]
    frames: u32,
    /// The first robot (without `--urdf`).
    #[arg(long, value_enum, default_value_t = RobotKind::Aerotail, overrides_with = "rw")]
    robot: RobotKind,
    /// Start with the reaction-wheel robot (`--robot rw`; the later of the two wins).
    #[arg(long, overrides_with = "robot")]
    rw: bool,
    /// The robots' initial tilt, degrees: in [0, 90) (default: 90° for the pinned monopods, 30°
    /// for the two tails, 10° for `--urdf`); a `--urdf` robot on a line takes a signed tilt in
    /// (-90, 90) (the built-in robots then start at their default).
    #[arg(long = "tilt", value_name = "DEG", value_parser = parse_tilt, allow_hyphen_values = true)]
    tilt_deg: Option<f64>,
    /// The direction a robot on a point starts tipped towards, degrees from +x towards +y
    /// (default: 45° for the two tails, 0° for `--urdf`).
    #[arg(long = "azimuth", value_name = "DEG", allow_hyphen_values = true)]
    azimuth_deg: Option<f64>,
    /// A URDF with grafted tails (`aerotail graft`) to balance on `--support`: the first robot.
    #[arg(long, value_name = "FILE", requires = "support")]
    urdf: Option<PathBuf>,
    /// The `--urdf` robot's support: one link (a point foot, two tails) or two (a line of feet,
    /// one tail).
    #[arg(long, value_name = "LINK[,LINK]", value_parser = Support::parse, requires = "urdf")]
    support: Option<Support>,
    /// A joint's position in the pose the `--urdf` robot stands and is held in, rad (m for a
    /// slider); repeat for each joint. The others are at 0.
    #[arg(long = "joint", value_name = "NAME=RAD", value_parser = parse_joint, allow_hyphen_values = true)]
    joints: Vec<(String, f64)>,
    /// The `--urdf` robot's physics time step, s (default 0.001).
    #[arg(long = "dt-s", value_name = "S")]
    dt_s: Option<f64>,
    /// Load the `--urdf` robot's implausible `<inertial>` tensors as given (with a warning).
    #[arg(long)]
    lenient_inertia: bool,
}

/// `--tilt`: a tilt in (-90, 90) degrees (negative only for a line: checked in `main`).
fn parse_tilt(v: &str) -> Result<f64, String> {
    let t: f64 = v.parse().map_err(|e| format!("{e}"))?;
    if t.abs() < 90.0 {
        Ok(t)
    } else {
        Err("expected a tilt in [0, 90) degrees (in (-90, 90) on a line of feet)".into())
    }
}

/// `--joint`: `NAME=RAD`.
fn parse_joint(v: &str) -> Result<(String, f64), String> {
    let (name, value) = v
        .split_once('=')
        .ok_or_else(|| format!("`{v}`: expected NAME=RAD"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|e| format!("`{v}`: the position: {e}"))?;
    if name.trim().is_empty() || !value.is_finite() {
        return Err(format!("`{v}`: expected NAME=RAD"));
    }
    Ok((name.trim().to_string(), value))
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
    /// The `--urdf` robot on its support.
    #[value(skip)]
    Urdf,
}

impl RobotKind {
    /// The next robot; the `--urdf` one only if there is one.
    fn next(self, with_urdf: bool) -> Self {
        match self {
            Self::Aerotail => Self::Rw,
            Self::Rw => Self::TwoTails,
            Self::TwoTails if with_urdf => Self::Urdf,
            Self::TwoTails | Self::Urdf => Self::Aerotail,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Aerotail => "AeroTail",
            Self::Rw => "reaction wheel",
            Self::TwoTails => "two AeroTails, pitch and roll, ball foot",
            Self::Urdf => "URDF",
        }
    }

    fn default_tilt_deg(self) -> f64 {
        match self {
            Self::TwoTails => 30.0,
            Self::Urdf => BalanceOptions::default().tilt_deg,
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
    /// The two-tail robot, or the `--urdf` robot: its root and its rigid bodies.
    Free { root: Entity, bodies: Vec<Entity> },
}

impl Spawned {
    /// The entity pushes act on, and the rigid bodies to despawn.
    fn root_and_bodies(&self) -> (Entity, Vec<Entity>) {
        match self {
            Self::Pinned(e) => (e.leg, vec![e.tail, e.leg, e.foot]),
            Self::Free { root, bodies } => (*root, bodies.clone()),
        }
    }
}

/// The `--urdf` robot: its runner (which the viewer spawns from, and never steps), where its
/// world is in the viewer's, and how to look at it.
#[derive(Resource)]
struct AnyRobot {
    sim: BalanceSim,
    /// The file's name and the support, for the HUD.
    title: String,
    /// The runner's world in the viewer's: shifted so that the ground's top is at `z = 0`, the
    /// robot's bounding box centred over the origin.
    frame: Transform,
    /// The robot's bounding box at the start, viewer's world.
    bounds: (Vec3, Vec3),
}

impl AnyRobot {
    /// Loads `--urdf` on `--support` with the options' pose, step, tilt and azimuth, and checks
    /// that it spawns.
    fn load(options: &Options, file: &Path, support: &Support) -> Result<Self, String> {
        let defaults = BalanceOptions::default();
        let sim_options = BalanceOptions {
            tilt_deg: options.tilt_deg.unwrap_or(defaults.tilt_deg),
            azimuth_deg: options.azimuth_deg.unwrap_or(defaults.azimuth_deg),
            dt_s: options.dt_s.unwrap_or(defaults.dt_s),
            joint_positions: options.joints.clone(),
            inertia_check: if options.lenient_inertia {
                aerotail::urdf::InertiaCheck::Warn
            } else {
                aerotail::urdf::InertiaCheck::Strict
            },
            ..defaults
        };
        let sim = BalanceSim::from_urdf_file(file, support.clone(), sim_options)
            .map_err(|e| e.to_string())?;
        let (lo, hi) = start_bounds(&sim)?;
        let frame = Transform::from_xyz(
            -0.5 * (lo.x + hi.x),
            -0.5 * (lo.y + hi.y),
            -(sim.ground_height_m() as f32),
        );
        let bounds = (lo + frame.translation, hi + frame.translation);
        // A dry run of the spawn, so that a file it refuses is an error here, not a panic later.
        let world = World::new();
        let mut queue = CommandQueue::default();
        let mut commands = Commands::new(&mut queue, &world);
        spawn_balancing_robot(&mut commands, &sim, &spawn_options(frame))
            .map_err(|e| e.to_string())?;
        let name = file.file_name().map_or_else(
            || file.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        Ok(Self {
            title: format!("{name} on {support}"),
            sim,
            frame,
            bounds,
        })
    }

    /// The bounding box's diagonal, m.
    fn size(&self) -> f32 {
        (self.bounds.1 - self.bounds.0).length().max(0.05)
    }
}

/// How the viewer spawns the `--urdf` robot: in `frame`, on the viewer's floor (which has the
/// runner's ground's collision groups) instead of a ground of its own.
fn spawn_options(frame: Transform) -> BalancingSpawnOptions {
    BalancingSpawnOptions {
        frame,
        ground: false,
        ..default()
    }
}

/// `f64` pose to `f32`.
fn pose_f32(p: &DPose3) -> Pose {
    Pose::from_parts(p.translation.as_vec3(), p.rotation.as_quat().normalize())
}

/// The bounding box of the robot's colliders and its inducers' plates at the start, in the
/// runner's world.
fn start_bounds(sim: &BalanceSim) -> Result<(Vec3, Vec3), String> {
    let doc = &sim.robot().document;
    let start = sim.start_root_link_pose();
    let tree = doc.tree();
    let dir = Path::new(&doc.file).parent().unwrap_or(Path::new("."));
    let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    let mut scratch = Vec::new();
    for link in &doc.links {
        let at = start * tree.pose_in_root(&link.name);
        for c in &link.collisions {
            let shapes =
                collision_shapes(c, &link.name, dir, &mut scratch).map_err(|e| e.to_string())?;
            for (shape, local) in shapes {
                let aabb = shape.compute_aabb(&(pose_f32(&(at * c.origin.pose())) * local));
                lo = lo.min(aabb.mins);
                hi = hi.max(aabb.maxs);
            }
        }
    }
    for i in &doc.inducers {
        let at = start * tree.pose_in_root(&i.link) * i.origin.pose();
        let p = at.translation.as_vec3();
        let r = Vec3::splat(0.5 * (i.inducer.area_m2 as f32).sqrt());
        lo = lo.min(p - r);
        hi = hi.max(p + r);
    }
    if lo.cmple(hi).all() {
        Ok((lo, hi))
    } else {
        Err(format!("{}: the robot has no collider to draw", doc.file))
    }
}

/// Marks the viewer's camera.
#[derive(Component)]
struct MainCamera;

/// Marks the floor's mesh (a 1 m half-side square, scaled to the robot).
#[derive(Component)]
struct FloorMesh;

/// A collider of the `--urdf` robot still to be drawn, with its material.
#[derive(Component)]
struct Dress(Handle<StandardMaterial>);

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
    let negative = options.tilt_deg.is_some_and(|t| t < 0.0);
    if negative && !matches!(options.support, Some(Support::Line(..))) {
        eprintln!("viewer: --tilt: expected a tilt in [0, 90) degrees (signed only on a line)");
        return AppExit::from_code(2);
    }
    if options.urdf.is_none() && (!options.joints.is_empty() || options.dt_s.is_some()) {
        eprintln!("viewer: --joint and --dt-s are the --urdf robot's: give --urdf and --support");
        return AppExit::from_code(2);
    }
    let any = match (&options.urdf, &options.support) {
        (Some(file), Some(support)) => match AnyRobot::load(&options, file, support) {
            Ok(any) => {
                let m = any.sim.model();
                println!(
                    "viewer: {}: {:.2} kg, centre of mass {:.3} m from the support, tails {:?}",
                    any.title, m.mass_kg, m.com_height_m, m.tail_joints
                );
                for w in any.sim.warnings() {
                    eprintln!("viewer: warning: {w}");
                }
                options.robot = RobotKind::Urdf;
                Some(any)
            }
            Err(e) => {
                eprintln!("viewer: {e}");
                return AppExit::from_code(1);
            }
        },
        _ => None,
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
    if let Some(any) = any {
        app.insert_resource(any);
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
        .insert_resource(ClearColor(Color::srgb(0.93, 0.94, 0.96)))
        .insert_resource(Robot {
            kind: options.robot,
            spawned: None,
        })
        .insert_resource(options)
        .add_systems(Startup, (setup, set_gravity, first_robot).chain())
        .add_systems(Update, (hud, dress));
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
    options: Res<Options>,
) {
    // Placed by `Stage::spawn` for each robot.
    // Without the deband dither in screenshots: its noise doubles a PNG's size.
    let dither = if options.screenshot.is_some() {
        DebandDither::Disabled
    } else {
        DebandDither::Enabled
    };
    let camera = (
        Camera3d::default(),
        dither,
        MainCamera,
        Transform::default(),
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
    // The floor: drawn, and a collider (friction 1, the runner's) for the robots that stand on
    // their feet. In the runner's ground's collision groups: it touches every collider of the
    // built-in robots, and only the support of the `--urdf` one.
    commands.spawn((
        FloorMesh,
        Mesh3d(meshes.add(Plane3d::new(Vec3::Z, Vec2::splat(1.0)))),
        MeshMaterial3d(materials.add(Color::srgb(0.75, 0.78, 0.8))),
        Transform::from_scale(Vec3::new(0.4, 0.4, 1.0)),
    ));
    commands.spawn((
        RigidBody::Fixed,
        Collider::cuboid(5.0, 5.0, 0.05),
        Friction::coefficient(1.0),
        GROUND_GROUPS,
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
}

fn first_robot(mut stage: Stage, mut robot: ResMut<Robot>) {
    let kind = robot.kind;
    robot.spawned = Some(stage.spawn(kind));
}

/// What spawning a robot changes: its entities and meshes, the camera, the floor's size, the
/// drag arrows' scale and the physics step.
#[derive(SystemParam)]
struct Stage<'w, 's> {
    commands: Commands<'w, 's>,
    meshes: ResMut<'w, Assets<Mesh>>,
    materials: ResMut<'w, Assets<StandardMaterial>>,
    cameras: Query<'w, 's, &'static mut Transform, With<MainCamera>>,
    floors: Query<'w, 's, &'static mut Transform, (With<FloorMesh>, Without<MainCamera>)>,
    gizmos: ResMut<'w, DragGizmos>,
    fixed: ResMut<'w, Time<Fixed>>,
    mode: ResMut<'w, TimestepMode>,
    options: Res<'w, Options>,
    any: Option<Res<'w, AnyRobot>>,
}

impl Stage<'_, '_> {
    /// Spawns `kind` and sets the scene up for it.
    fn spawn(&mut self, kind: RobotKind) -> Spawned {
        // The built-in robots: framed on the pinned monopods and the two-tail robot's roll
        // tail, 19 cm up, at 1 kHz.
        let mut camera =
            Transform::from_xyz(0.07, -0.56, 0.15).looking_at(Vec3::new(0.0, 0.0, 0.085), Vec3::Z);
        let (mut floor, mut dt) = (0.4, 1e-3);
        let mut arrows = DragGizmos {
            metres_per_newton: 0.4,
            ..default()
        };
        let spawned = match (kind, self.any.as_deref()) {
            (RobotKind::Urdf, Some(any)) => {
                let (lo, hi) = any.bounds;
                let size = any.size();
                // The bounding box's sphere seen whole in the 45° vertical field of view, from
                // the front right, a little above.
                let centre = 0.5 * (lo + hi);
                let from = Vec3::new(0.55, -1.0, 0.45).normalize();
                let distance = 0.5 * size / (std::f32::consts::PI / 8.0).sin();
                camera = Transform::from_translation(centre + 0.9 * distance * from)
                    .looking_at(centre, Vec3::Z);
                floor = 4.0 * size;
                dt = any.sim.options().dt_s;
                arrows.metres_per_newton = 0.02 * size;
                arrows.max_length_m = 0.2 * size;
                spawn_any(
                    &mut self.commands,
                    &mut self.meshes,
                    &mut self.materials,
                    any,
                )
            }
            _ => spawn_builtin(
                &mut self.commands,
                &mut self.meshes,
                &mut self.materials,
                kind,
                &self.options,
            ),
        };
        for mut t in &mut self.cameras {
            *t = camera;
        }
        for mut t in &mut self.floors {
            t.scale = Vec3::new(floor, floor, 1.0);
        }
        arrows.enabled = self.gizmos.enabled;
        *self.gizmos = arrows;
        self.fixed.set_timestep_seconds(dt);
        *self.mode = TimestepMode::Fixed {
            dt: dt as f32,
            substeps: 1,
        };
        spawned
    }
}

fn spawn_builtin(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    kind: RobotKind,
    options: &Options,
) -> Spawned {
    // A negative tilt is a line's (`--urdf`): the built-in robots take their default then.
    let tilt_deg = options
        .tilt_deg
        .filter(|t| *t >= 0.0)
        .unwrap_or(kind.default_tilt_deg());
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
        RobotKind::TwoTails | RobotKind::Urdf => spawn_two_tails(
            commands,
            meshes,
            materials,
            tilt_deg,
            options.azimuth_deg.unwrap_or(TWO_TAILS_AZIMUTH_DEG),
        ),
    }
}

/// The azimuth the two-tail robot starts tilted towards by default, degrees: both tails work.
const TWO_TAILS_AZIMUTH_DEG: f64 = 45.0;

/// `urdf/monopod_aerotail_2tails.urdf` through `spawn_urdf`, free on the floor, tilted
/// `tilt_deg` towards `azimuth_deg`, with a `TwoAxisBalancer` whose model the rapier runner
/// computes from the same file.
fn spawn_two_tails(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    tilt_deg: f64,
    azimuth_deg: f64,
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
            azimuth_deg,
            ..default()
        },
    )
    .expect("the built-in two-tail URDF loads into rapier");
    // R = Ry(pitch) Rx(roll) carrying the leg onto u = (sin α cos ψ, sin α sin ψ, cos α), as the
    // rapier runner tilts it; lifted so that the ball foot touches the floor.
    let (a, psi) = (
        (tilt_deg as f32).to_radians(),
        (azimuth_deg as f32).to_radians(),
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
    Spawned::Free {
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

/// The `--urdf` robot through `spawn_balancing_robot`, in the viewer's world (`any.frame`): its
/// colliders marked to be drawn (by `dress`, once they exist), the support's in blue, and its
/// tails drawn from the file: a mast from the link each is mounted on to its axle, a rod from
/// the axle to each of its inducers, a square plate of each inducer's area.
fn spawn_any(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    any: &AnyRobot,
) -> Spawned {
    let sim = &any.sim;
    let robot = spawn_balancing_robot(commands, sim, &spawn_options(any.frame))
        .expect("the --urdf robot spawns (it did in the dry run)");
    let urdf = &robot.urdf;
    for &e in urdf.links.values().chain(urdf.inducers.values()) {
        commands.entity(e).insert(Visibility::default());
    }
    let body = materials.add(StandardMaterial {
        base_color: Color::srgb(0.62, 0.64, 0.68),
        perceptual_roughness: 0.8,
        ..default()
    });
    let foot = materials.add(Color::srgb(0.2, 0.45, 0.8));
    let support = sim.support().links();
    for (link, colliders) in &urdf.colliders {
        let material = if support.contains(&link.as_str()) {
            &foot
        } else {
            &body
        };
        for &c in colliders {
            commands
                .entity(c)
                .insert((Dress(material.clone()), Visibility::default()));
        }
    }
    // Thin, but a few pixels wide at the camera's distance.
    let rod = (0.006 * any.size()).clamp(0.002, 0.02);
    let steel = materials.add(Color::srgb(0.25, 0.27, 0.32));
    let tail_color = materials.add(Color::srgb(0.85, 0.35, 0.15));
    // Lit from either side: a plate turned away from the light stays orange.
    let plate = materials.add(StandardMaterial {
        base_color: Color::srgba(0.95, 0.6, 0.2, 0.9),
        emissive: LinearRgba::rgb(0.35, 0.12, 0.02),
        alpha_mode: AlphaMode::Blend,
        ..default()
    });
    let doc = &sim.robot().document;
    let v = |p: [f64; 3]| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
    for name in &sim.model().tail_joints {
        let Some(j) = doc.joints.iter().find(|j| &j.name == name) else {
            continue;
        };
        let (Some(&tail), Some(&mount)) = (urdf.links.get(&j.child), urdf.links.get(&j.parent))
        else {
            continue;
        };
        if let Some(mast) = bar(meshes, v(j.origin.xyz), 0.6 * rod, &steel) {
            commands.spawn((mast, ChildOf(mount)));
        }
        for i in doc.inducers.iter().filter(|i| i.link == j.child) {
            if let Some(arm) = bar(meshes, v(i.origin.xyz), rod, &tail_color) {
                commands.spawn((arm, ChildOf(tail)));
            }
            if let Some(&e) = urdf.inducers.get(&i.name) {
                let side = (i.inducer.area_m2 as f32).sqrt();
                commands.spawn((
                    Mesh3d(meshes.add(Cuboid::new(side, side, 0.25 * rod))),
                    MeshMaterial3d(plate.clone()),
                    ChildOf(e),
                ));
            }
        }
    }
    let mut seen = HashSet::new();
    let bodies = std::iter::once(robot.root)
        .chain(urdf.bodies.values().copied())
        .filter(|e| seen.insert(*e))
        .collect();
    Spawned::Free {
        root: robot.root,
        bodies,
    }
}

/// A box `thickness` square from the origin to `to` (in its parent's frame), `None` if `to` is
/// the origin.
fn bar(
    meshes: &mut Assets<Mesh>,
    to: Vec3,
    thickness: f32,
    material: &Handle<StandardMaterial>,
) -> Option<(Mesh3d, MeshMaterial3d<StandardMaterial>, Transform)> {
    let length = to.length();
    (length > 1e-6).then(|| {
        (
            Mesh3d(meshes.add(Cuboid::new(length, thickness, thickness))),
            MeshMaterial3d(material.clone()),
            Transform::from_translation(0.5 * to)
                .with_rotation(Quat::from_rotation_arc(Vec3::X, to / length)),
        )
    })
}

/// Draws each collider marked `Dress`: a mesh of its shape as a child (so at its pose).
fn dress(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    colliders: Query<(Entity, &Collider, &Dress)>,
) {
    for (entity, collider, Dress(material)) in &colliders {
        let (mesh, at) = collider_mesh(collider);
        commands.spawn((
            Mesh3d(meshes.add(mesh)),
            MeshMaterial3d(material.clone()),
            at,
            ChildOf(entity),
        ));
        commands.entity(entity).remove::<Dress>();
    }
}

/// A mesh of a collider's shape and where it is in the collider's frame: balls, cuboids,
/// cylinders (parry's and Bevy's both along `y`) and capsules as they are, any other shape its
/// bounding box.
fn collider_mesh(collider: &Collider) -> (Mesh, Transform) {
    let shape = &collider.raw;
    if let Some(b) = shape.as_ball() {
        return (Sphere::new(b.radius).into(), Transform::IDENTITY);
    }
    if let Some(c) = shape.as_cuboid() {
        return (
            Cuboid::from_size(2.0 * c.half_extents).into(),
            Transform::IDENTITY,
        );
    }
    if let Some(c) = shape.as_cylinder() {
        return (
            Cylinder::new(c.radius, 2.0 * c.half_height).into(),
            Transform::IDENTITY,
        );
    }
    if let Some(c) = shape.as_capsule() {
        let (a, b) = (c.segment.a, c.segment.b);
        let length = (b - a).length();
        let rotation = if length > 1e-9 {
            Quat::from_rotation_arc(Vec3::Y, (b - a) / length)
        } else {
            Quat::IDENTITY
        };
        return (
            Capsule3d::new(c.radius, length).into(),
            Transform::from_translation(0.5 * (a + b)).with_rotation(rotation),
        );
    }
    let aabb = shape.compute_local_aabb();
    (
        Cuboid::from_size((aabb.maxs - aabb.mins).max(Vec3::splat(1e-4))).into(),
        Transform::from_translation(0.5 * (aabb.mins + aabb.maxs)),
    )
}

fn keys(
    input: Res<ButtonInput<KeyCode>>,
    mut stage: Stage,
    mut robot: ResMut<Robot>,
    mut configs: Query<&mut RapierConfiguration>,
    balancers: Query<(&Balancer, &GlobalTransform)>,
) {
    if input.just_pressed(KeyCode::KeyP) {
        if let Some(s) = &robot.spawned {
            let root = s.root_and_bodies().0;
            let diagonal = Vec3::new(1.0, 1.0, 0.0).normalize();
            // About y for the pinned monopods; about a diagonal for the two tails; for the
            // `--urdf` robot, 0.3 rad/s times the law's inertia about the support, about the
            // line (line) or the diagonal (point).
            let torque_impulse = match (s, robot.kind, stage.any.as_deref()) {
                (Spawned::Pinned(_), ..) => Vec3::Y * 1.5e-4,
                (_, RobotKind::Urdf, Some(any)) => {
                    let j = any.sim.model().inertia_kg_m2[0][0] as f32;
                    let axis = match (any.sim.support(), balancers.get(root)) {
                        (Support::Line(..), Ok((b, at))) => {
                            at.rotation() * b.root_frame * b.law.line_local.as_vec3()
                        }
                        _ => diagonal,
                    };
                    axis.normalize_or(diagonal) * 0.3 * j
                }
                _ => diagonal * 1.5e-4,
            };
            stage.commands.entity(root).insert(ExternalImpulse {
                impulse: Vec3::ZERO,
                torque_impulse,
            });
        }
    }
    let switch = input.just_pressed(KeyCode::KeyT);
    if switch {
        robot.kind = robot.kind.next(stage.any.is_some());
    }
    if switch || input.just_pressed(KeyCode::KeyR) {
        if let Some(s) = robot.spawned.take() {
            for entity in s.root_and_bodies().1 {
                stage.commands.entity(entity).despawn();
            }
        }
        let kind = robot.kind;
        robot.spawned = Some(stage.spawn(kind));
    }
    if input.just_pressed(KeyCode::Space) {
        for mut c in &mut configs {
            c.physics_pipeline_active = !c.physics_pipeline_active;
        }
    }
    if input.just_pressed(KeyCode::KeyG) {
        stage.gizmos.enabled = !stage.gizmos.enabled;
    }
}

fn hud(
    robot: Res<Robot>,
    any: Option<Res<AnyRobot>>,
    one: Query<&TailBalancerTelemetry>,
    two: Query<&TwoAxisBalancerTelemetry>,
    general: Query<&BalancerTelemetry>,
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
    } else if let (Ok(t), Some(any)) = (general.get(root), any.as_deref()) {
        let m = any.sim.model();
        let head = format!(
            "{}{paused}   t = {:.2} s   {:.1} kg\ntilt {:7.2} deg",
            any.title,
            t.time_s,
            m.mass_kg,
            t.tilt_rad.to_degrees()
        );
        let mut body = if any.sim.tail_count() >= 2 {
            format!(
                "{head}\ntail speeds {:7.1} / {:7.1} rad/s\nmotor torques {:7.3} / {:7.3} N m\n\
                 energy {:7.3} / {:7.3} J (|tau w2|)",
                t.tail_speed_rad_s[0],
                t.tail_speed_rad_s[1],
                t.motor_torque_nm[0],
                t.motor_torque_nm[1],
                t.energy_abs_j[0],
                t.energy_abs_j[1],
            )
        } else {
            format!(
                "{head} (about the line)\ntail speed {:7.1} rad/s\nmotor torque {:7.3} N m\n\
                 energy {:7.3} J (|tau w2|)",
                t.tail_speed_rad_s[0], t.motor_torque_nm[0], t.energy_abs_j[0],
            )
        };
        if let Some(p) = &t.problem {
            body.push_str(&format!("\nbalancer: {p}"));
        }
        body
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
