//! # aerotail
//!
//! Aerodynamic drag on [rapier](https://rapier.rs) rigid bodies, applied per *drag inducer* (a
//! flat face fixed to a body) and stable at game time steps; and the AeroTail balancing robot of
//! Sun & Zhou (ICAC 2023), on an exact planar model and in full 3D contact simulation.
//!
//! - [`aero`]: the drag law, engine-agnostic (one formula for every engine), and wind fields.
//! - [`rapier`]: [`rapier::DragInducerSet`] (implicit per-body drag, user forces kept) and the
//!   3D monopod ([`rapier::monopod`]).
//! - [`urdf`]: the monopod URDF with drag inducers: rapier loading, planar parameters, variants.
//! - [`planar`]: the analytic double-rod model (RW tail, massless AeroTail, tail with mass and drag).
//! - [`control`]: the computed-torque balance controller shared by both engines.
//! - [`scene`]: scene files (TOML) with errors that name the file and the key.
//! - [`experiments`]: the paper's experiments, the 3D-vs-planar comparison, metrics.
//! - `report` (feature `report`): CSV, JSON, PNG figures (bundled font) and markdown reports.
//! - [`model`]: the model the crate implements, its derivation, the paper's errata and the
//!   parameters the paper leaves out (`docs/model.md`).
//! - `bevy` (feature `bevy`): the Bevy plugin over bevy_rapier3d: `DragInducer` and
//!   `TailBalancer` components, URDF spawning, telemetry, gizmo arrows.
//!
//! # Example: drag on a rapier body
//!
//! ```
//! use aerotail::prelude::*;
//! use rapier3d::prelude::*;
//!
//! let mut world = PhysicsWorld::new();
//! let (plate, _) = world.insert(
//!     RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 100.0, 0.0)),
//!     ColliderBuilder::cuboid(0.1, 0.001, 0.1).density(500.0),
//! );
//! let mut drag = DragInducerSet::new(); // sea-level air, no wind
//! // The inducer frame is relative to the body; its +z is the face normal (here: world up).
//! let face_up = Pose::rotation(Vector::new(-std::f32::consts::FRAC_PI_2, 0.0, 0.0));
//! let area = 0.04;
//! drag.add(plate, face_up, Inducer { area_m2: area, ..Default::default() })?; // C_D = 2
//! for _ in 0..300 {
//!     drag.step_world(&mut world)?; // apply drag, world.step(), take the drag out again
//! }
//! let m = world.bodies[plate].mass() as f64;
//! let terminal = (2.0 * m * 9.81 / (1.225 * 2.0 * area)).sqrt(); // √(2mg / (ρ C_D A))
//! assert!((world.bodies[plate].linvel().y as f64 + terminal).abs() < 0.01 * terminal);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Feature flags
//!
//! - `cli` (default): the `aerotail` binary (clap, a progress bar) and `report`.
//! - `report` (default, through `cli`): `aerotail::report`: CSV, JSON, PNG figures (plotters, a bundled
//!   font) and report.md.
//!
//! With `default-features = false` the library keeps the drag plugin, the URDF loader, both
//! engines, the controller, scenes, sweeps and the experiments, and depends on rapier, nalgebra,
//! serde, toml, roxmltree, rayon and mesh-loader only: no clap, plotters, fonts or Bevy.
//!
//! - `bevy`: the headless Bevy plugin (`aerotail::bevy`) over bevy_rapier3d; no system libraries.
//! - `gizmos`: drag arrows with Bevy gizmos.
//! - `viewer`: the 3D viewer example (renderer, window, UI); needs Debian's udev, ALSA, X11,
//!   xkbcommon and Wayland development packages.
//!
//! bevy 0.20 declares Rust 1.97.1 but builds on 1.95: use the cargo aliases of
//! `.cargo/config.toml` (`cargo test-bevy`, `cargo viewer`), which pass `--ignore-rust-version`.
#![warn(missing_docs)]

// The README's Rust snippets, compiled and run as doc tests so that they cannot rot. Its Bevy
// snippet needs the `bevy` feature (`cargo test-bevy`, which CI runs).
#[cfg(all(doctest, feature = "bevy"))]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

pub mod aero;
#[cfg(feature = "bevy")]
pub mod bevy;
pub mod blowup;
mod check;
pub mod control;
pub mod experiments;
pub mod files;
#[doc = include_str!("../docs/model.md")]
pub mod model {}
pub mod planar;
pub mod rapier;
pub mod reference;
#[cfg(feature = "report")]
pub mod report;
pub mod scene;
pub mod urdf;

/// The types most programs need: `use aerotail::prelude::*;`.
pub mod prelude {
    pub use crate::aero::{
        Air, DragCoefficients, FlatPlateLift, GustWind, Inducer, NoWind, RotaryDrag, UniformWind,
        WindField,
    };
    pub use crate::control::{BalanceController, BodyReading, ControlModel, MotorLimits, PdGains};
    pub use crate::planar::{
        EquationSet, Integrator, PlanarModel, PlanarState, RobotParams, TailKind, TailParams,
    };
    pub use crate::rapier::monopod::{MonopodOptions, MonopodRun, MonopodSim};
    pub use crate::rapier::{DragError, DragInducerSet, InducerHandle, InducerTelemetry};
    pub use crate::urdf::{BaseMode, LoadOptions, MonopodSpec, MonopodTail};
}
