//! # aerotail
//!
//! Aerodynamic drag on [rapier](https://rapier.rs) rigid bodies, applied per *drag inducer* (a
//! flat face fixed to a body) and stable at game time steps; rapier made exact for small robots
//! (true inertias, contacts that roll); URDF robots with the drag-inducer extension; and the
//! AeroTail balancing robot of Sun & Zhou (ICAC 2023), with its balance laws and an exact planar
//! model.
//!
//! The crate is layered like rapier's own family (`parry` below `rapier` below `bevy_rapier`), and
//! like MuJoCo keeps its pure formulas apart from the engine. Each layer uses only those below it:
//!
//! | layer | modules | knows |
//! | --- | --- | --- |
//! | formulas | [`aero`] (the drag law, air, wind), [`planar`] (the double-rod model), [`control`] (the laws) | no engine |
//! | engine | [`rapier`] (true inertias, exact contacts, multibody velocities), [`drag`] (the drag plugin: [`drag::DragInducerSet`]) | rapier |
//! | robots | [`urdf`] (loading with the inducer extension, generating variants, planar parameters), [`reference`](mod@reference) (the paper's robot, once), [`robots`] (the monopod, two tails, the stand-alone tails in 3D) | rapier, URDF |
//!
//! [`files`], [`check`] and [`blowup`] are the small shared helpers (bounded reads, of regular
//! files only; input checks; the energy envelope of a run). The Bevy plugin is the crate
//! `bevy_aerotail`; the paper's experiments, scene files, sweeps and reports are the lab
//! (`aerotail-lab`, with the `aerotail` command), beside this crate in its repository.
//!
//! - [`model`]: the model the crate implements, its derivation, the paper's errata and the
//!   parameters the paper leaves out.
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
//! let area = 0.04;
//! // C_D = 2 with either side leading; the face normal in the body's frame (here: world up).
//! let face = InducerBuilder::new(area).cd(2.0, 2.0).normal(Vector::Y);
//! drag.insert_with_parent(face, plate)?;
//! for _ in 0..300 {
//!     drag.step_world(&mut world)?; // apply drag, world.step(), take the drag out again
//! }
//! let m = world.bodies[plate].mass() as f64;
//! let terminal = (2.0 * m * 9.81 / (1.225 * 2.0 * area)).sqrt(); // √(2mg / (ρ C_D A))
//! assert!((world.bodies[plate].linvel().y as f64 + terminal).abs() < 0.01 * terminal);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Dependencies
//!
//! rapier3d and glamx (rapier's glam: the public API's vectors, matrices and poses, `f32` for
//! rapier's state and `f64` — `DVec3`, `DMat3`, `DPose3` — for mass properties, URDF poses and
//! the laws), nalgebra (inside only: the per-body drag solves, the inertia sums and
//! eigen-decompositions, the URDF kinematics, the two-axis law and the planar model), serde
//! (derives only), thiserror, roxmltree, mesh-loader, rayon and smallvec: no command line,
//! plots, fonts or Bevy.
#![warn(missing_docs)]

pub mod aero;
pub mod blowup;
pub mod check;
pub mod control;
pub mod design;
pub mod drag;
pub mod files;
#[doc = include_str!("docs/model.md")]
pub mod model {}
pub mod planar;
pub mod rapier;
pub mod reference;
pub mod robots;
pub mod rotor;
pub mod urdf;

/// The crate README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("README.md")]
pub struct ReadmeDoctest;

/// The types most programs need: `use aerotail::prelude::*;`: the drag plugin and its law.
/// The robots, the planar model and the URDF loader are used by their module paths.
pub mod prelude {
    pub use crate::aero::{
        Air, DragCoefficients, FlatPlateLift, GustWind, Inducer, NoWind, RotaryDrag, UniformWind,
        WindField,
    };
    pub use crate::drag::{
        ApplyReport, DragError, DragInducerSet, InducerBuilder, InducerHandle, InducerTelemetry,
    };
    pub use crate::rapier::{exact_contacts, ContactSettings};
}
