//! # aerotail
//!
//! Aerodynamic drag on rapier rigid bodies, applied per *drag inducer* (a flat face fixed to a
//! body), and the AeroTail balancing robot of Sun & Zhou (ICAC 2023) on an exact planar model.
//!
//! - [`aero`]: the drag law, engine-agnostic (one formula for every engine).
//! - [`planar`]: the analytic double-rod model (RW tail, massless AeroTail, tail with mass and drag).
//! - [`control`]: the computed-torque balance controller shared by both engines.
//! - [`rapier`]: drag inducers on rapier rigid bodies, implicit and stable at game time steps.
//! - [`report`]: PNG figures (panels of labelled line/point series) with a bundled font.
//! - `bevy` (feature `bevy`): the Bevy plugin over bevy_rapier3d: `DragInducer` and `TailBalancer` components.
//! - [`urdf`]: the monopod URDF with drag inducers: rapier loading, planar parameters, variants.
#![warn(missing_docs)]

pub mod aero;
#[cfg(feature = "bevy")]
pub mod bevy;
pub mod control;
pub mod experiments;
pub mod planar;
pub mod rapier;
pub mod report;
pub mod scene;
pub mod urdf;
