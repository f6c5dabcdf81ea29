//! The monopod URDF with drag inducers: loading into rapier, deriving the planar model, writing variants.
//!
//! (module docs: see below)

// The errors carry file, line, column, element, attribute and value by design; loading is not a
// hot path, so their size does not matter.
#![allow(clippy::result_large_err)]

mod cli;
mod document;
mod error;
mod extension;
mod generate;
mod loader;
mod planar;

pub use cli::{run, UrdfArgs};
pub use document::{Inertial, JointDesc, JointKind, LinkDesc, Origin, UrdfDocument};
pub use error::{Location, UrdfError};
pub use extension::{InducerDesc, INDUCER_NAMESPACE};
pub use generate::{
    MonopodSpec, MonopodTail, REFERENCE_AEROTAIL_MASS_KG, REFERENCE_LEG_MASS_KG,
    REFERENCE_RW_MASS_KG,
};
pub use loader::{
    load_file, load_str, to_pose, BaseMode, LoadOptions, LoadedInducer, LoadedJoint, LoadedLink,
    LoadedRobot, GRAVITY_M_S2,
};
pub use planar::{planar_from_urdf, PlanarFromUrdf};

#[cfg(test)]
mod tests;
