//! rapier, made exact for small robots: true mass properties, contacts that roll, and multibody
//! link velocities at the end of the step.
//!
//! Each item works around a measured behaviour of rapier 0.36 and keeps a test that shows the
//! upstream behaviour, so that it can be reported and the workaround dropped:
//! - [`inertia`]: a body's mass, centre and inertia as the URDF states them
//!   ([`set_body_mass_properties`]), not rapier's sum of collider densities;
//! - [`contacts`]: contact settings under which a 1 mm foot rolls instead of pivoting
//!   ([`ContactSettings::EXACT`], [`exact_contacts`]);
//! - [`sync_multibody_link_velocities`]: multibody links read their end-of-step velocities;
//! - [`multibody_rod`]: a floor on thin multibody links' inertia (rapier blows up without it);
//! - [`energy`]: a body's kinetic energy from its principal inertia (rapier's inverts the
//!   world inverse inertia in f32, and gets a thin rod's wrong, even negative).
//!
//! Nothing here knows the drag law, URDF or the robots; the drag plugin ([`crate::drag`]) and the
//! URDF loader ([`crate::urdf`]) build on it.

pub mod contacts;
pub mod energy;
pub mod inertia;
mod multibody;
pub mod multibody_rod;

pub use contacts::{exact_contacts, ContactSettings};
pub use inertia::{set_body_mass_properties, BodyMassProperties, InertiaError, TrueMassProperties};
pub use multibody::sync_multibody_link_velocities;
