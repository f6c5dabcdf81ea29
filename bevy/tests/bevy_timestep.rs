//! Headless Bevy, one test per bevy_rapier time-step mode (`Fixed`, `Variable`, `Interpolated`),
//! with frames of changing length: the drag solve of each frame uses the time bevy_rapier
//! advances in it, and a falling plate reaches its terminal speed `√(2 m g / (ρ C_D A))`.
//!
//! The time bevy_rapier advanced is measured twice, neither from this crate's stepping rules: by
//! a clock body (1 kg, no gravity, pushed by a constant 1 N: `Δv = Δt` m/s), and by rapier's own
//! count of the steps it ran with its integration parameters' step.

use std::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_aerotail::{DragInducer, DragStats};
use bevy_rapier3d::plugin::context::RapierContextSimulation;
use bevy_rapier3d::prelude::*;

mod support;

const G: f32 = 9.81;
/// The plate: 100 g, a 0.01 m² face with the default `C_D` = 2, falling face first.
const MASS_KG: f32 = 0.1;
const AREA_M2: f64 = 0.01;

/// `√(2 m g / (ρ C_D A))`, m/s.
fn terminal_speed() -> f64 {
    let inducer = aerotail::aero::Inducer::paper_face();
    let rho = aerotail::aero::AIR_DENSITY_SEA_LEVEL;
    (2.0 * MASS_KG as f64 * G as f64 / (rho * inducer.cd.front * AREA_M2)).sqrt()
}

/// What one mode's run measured.
struct ModeRun {
    /// The plate's speed at the end, m/s (downwards positive).
    speed: f64,
    /// Frames run, frames in which physics stepped.
    frames: usize,
    stepped: usize,
    /// Largest `|drag dt − clock Δt|` and `|drag dt − rapier's steps × step|` of a frame, s.
    worst_clock: f64,
    worst_steps: f64,
    /// The frames' drag time steps, s, smallest and largest that stepped.
    dt_range: (f64, f64),
    /// Every frame's drag time step, s (0: no step).
    dts: Vec<f64>,
}

/// The simulated time rapier ran in the last frame, s: the steps it counted, each its
/// integration parameters' step split in `substeps` (and scaled, for `Interpolated`, as
/// bevy_rapier does).
fn rapier_stepped(app: &mut App, mode: &TimestepMode) -> f64 {
    let sim = app
        .world_mut()
        .query::<&RapierContextSimulation>()
        .single(app.world())
        .unwrap();
    let steps = sim.step_stats().num_steps as f64;
    let dt = sim.integration_parameters.dt as f64;
    let per_step = match *mode {
        TimestepMode::Fixed { substeps, .. } | TimestepMode::Variable { substeps, .. } => {
            dt / substeps as f64
        }
        TimestepMode::Interpolated {
            time_scale,
            substeps,
            ..
        } => dt * time_scale as f64 / substeps as f64,
    };
    steps * per_step
}

/// Runs a plate and a clock in `mode`, the frames cycling through `frames_s`, until the drag has
/// simulated `duration_s`.
fn run(mode: TimestepMode, frames_s: &[f64], duration_s: f64) -> ModeRun {
    let frame = |i: usize| Duration::from_secs_f64(frames_s[i % frames_s.len()]);
    let mut app = support::app_in(mode, frame(0), Vec3::new(0.0, -G, 0.0));
    let plate = app
        .world_mut()
        .spawn((
            RigidBody::Dynamic,
            Collider::cuboid(0.05, 0.005, 0.05),
            ColliderMassProperties::Mass(MASS_KG),
            Sleeping::disabled(),
            Transform::from_xyz(0.0, 1000.0, 0.0),
            DragInducer::new(AREA_M2).facing(Vec3::Y),
        ))
        .id();
    let clock = app
        .world_mut()
        .spawn((
            RigidBody::Dynamic,
            Collider::ball(0.05),
            ColliderMassProperties::Mass(1.0),
            GravityScale(0.0),
            Sleeping::disabled(),
            Transform::from_xyz(10.0, 0.0, 0.0),
            ExternalForce {
                force: Vec3::X,
                torque: Vec3::ZERO,
            },
        ))
        .id();
    // One frame to create the rapier bodies.
    app.update();
    let mut out = ModeRun {
        speed: 0.0,
        frames: 0,
        stepped: 0,
        worst_clock: 0.0,
        worst_steps: 0.0,
        dt_range: (f64::INFINITY, 0.0),
        dts: Vec::new(),
    };
    let mut i = 1;
    while app.world().resource::<DragStats>().time_s < duration_s {
        assert!(out.frames < 100_000, "the drag time does not advance");
        app.insert_resource(TimeUpdateStrategy::ManualDuration(frame(i)));
        i += 1;
        let t0 = app.world().resource::<DragStats>().time_s;
        let v0 = support::rapier_body(&mut app, clock, |rb| rb.linvel().x as f64);
        app.update();
        out.frames += 1;
        let stats = app.world().resource::<DragStats>();
        assert!(stats.error.is_none(), "{:?}", stats.error);
        let drag_dt = stats.time_s - t0;
        let clock_dt = support::rapier_body(&mut app, clock, |rb| rb.linvel().x as f64) - v0;
        let rapier_dt = rapier_stepped(&mut app, &mode);
        out.worst_clock = out.worst_clock.max((drag_dt - clock_dt).abs());
        out.worst_steps = out.worst_steps.max((drag_dt - rapier_dt).abs());
        out.dts.push(drag_dt);
        if drag_dt > 0.0 {
            out.stepped += 1;
            out.dt_range = (out.dt_range.0.min(drag_dt), out.dt_range.1.max(drag_dt));
        }
    }
    out.speed = -support::rapier_body(&mut app, plate, |rb| rb.linvel().y as f64);
    out
}

/// Checks and prints one mode's run.
fn check(name: &str, run: &ModeRun) {
    let want = terminal_speed();
    let err = run.speed / want - 1.0;
    println!(
        "{name}: terminal speed {:.5} m/s vs {want:.5} (error {:+.2e}), {} frames ({} stepped), \
         drag dt {:.5}..{:.5} s, worst |drag dt - clock| {:.1e} s, |drag dt - rapier steps| \
         {:.1e} s",
        run.speed,
        err,
        run.frames,
        run.stepped,
        run.dt_range.0,
        run.dt_range.1,
        run.worst_clock,
        run.worst_steps
    );
    assert!((want - 8.9497).abs() < 1e-3, "terminal speed {want}");
    assert!(
        err.abs() < 1e-4,
        "{name}: terminal speed {} vs {want}",
        run.speed
    );
    // The clock's f32 speed (up to 6 m/s, one ulp 4.8e-7 m/s) is rounded at every substep and
    // in rapier's solver: a few ulp a frame (3.6e-6 s measured with four substeps). 1e-5 s is
    // still 170 times finer than the nearest mistaken step (the frames differ by ≥ 1.7 ms).
    assert!(run.worst_clock < 1e-5, "{name}: {} s", run.worst_clock);
    assert!(run.worst_steps < 1e-7, "{name}: {} s", run.worst_steps);
}

/// Frames of 1/30, 1/120 and 1/60 s: `Fixed` advances `dt` each frame whatever its length, in
/// four substeps.
#[test]
fn fixed_steps_advance_dt_and_the_plate_reaches_terminal_speed() {
    let dt = 1.0 / 60.0;
    let mode = TimestepMode::Fixed { dt, substeps: 4 };
    let run = run(mode, &[1.0 / 30.0, 1.0 / 120.0, 1.0 / 60.0], 6.0);
    check("Fixed", &run);
    assert_eq!(run.stepped, run.frames);
    assert!((run.dt_range.0 - dt as f64).abs() < 1e-7 && (run.dt_range.1 - dt as f64).abs() < 1e-7);
}

/// Frames of 1/120, 1/60 and 1/20 s at a time scale of 0.75, capped at 1/30 s: `Variable`
/// advances `min(0.75 Δt, 1/30)` in two substeps.
#[test]
fn variable_steps_advance_the_scaled_capped_frame_and_the_plate_reaches_terminal_speed() {
    let mode = TimestepMode::Variable {
        max_dt: 1.0 / 30.0,
        time_scale: 0.75,
        substeps: 2,
    };
    let run = run(mode, &[1.0 / 120.0, 1.0 / 60.0, 1.0 / 20.0], 6.0);
    check("Variable", &run);
    assert_eq!(run.stepped, run.frames);
    assert!(
        (run.dt_range.0 - 0.75 / 120.0).abs() < 1e-6,
        "{:?}",
        run.dt_range
    );
    assert!(
        (run.dt_range.1 - 1.0 / 30.0).abs() < 1e-6,
        "{:?}",
        run.dt_range
    );
}

/// Frames of 1/40, 1/500 and 1/70 s against a 1/100 s step at a time scale of 0.8:
/// `Interpolated` runs as many steps as the render time ran ahead (none in some frames, up to
/// three in others), each `0.8 dt` in two substeps; a frame without a step has no drag step.
#[test]
fn interpolated_steps_advance_whole_steps_and_the_plate_reaches_terminal_speed() {
    let dt = 1.0 / 100.0;
    let mode = TimestepMode::Interpolated {
        dt,
        time_scale: 0.8,
        substeps: 2,
    };
    let run = run(mode, &[1.0 / 40.0, 1.0 / 500.0, 1.0 / 70.0], 6.0);
    check("Interpolated", &run);
    let step = 0.8 * dt as f64;
    let mut per_frame = [0usize; 5];
    for &d in &run.dts {
        let k = (d / step).round();
        assert!(
            (d - k * step).abs() < 1e-6,
            "a frame's drag dt {d} s is not whole steps"
        );
        per_frame[(k as usize).min(4)] += 1;
    }
    println!("Interpolated: frames with 0, 1, 2, 3, 4+ steps: {per_frame:?}");
    assert!(
        per_frame[0] > 0 && per_frame[2] > 0 && per_frame[4] == 0,
        "{per_frame:?}"
    );
}
