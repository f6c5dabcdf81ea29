//! The AeroTail robots in 3D: a URDF robot loaded into rapier, its drag inducers, the balance law
//! and ideal torque actuators, stepped and sampled like the planar model.
//!
//! - [`monopod`]: the paper's monopod (one tail, pitch) on its knife-edge foot or pinned at it.
//! - [`two_axis`]: two tails balancing pitch and roll on a point foot, in contact.
//! - [`standalone`]: the paper's stand-alone tails (Fig. 4 and 5) on an axle fixed to the world.
//!
//! These sit above everything else in the crate: [`crate::urdf`] builds the bodies,
//! [`crate::drag`] applies the drag, [`crate::control`] gives the torques and
//! [`crate::reference`] the reference robot's numbers.

pub mod balance;
pub mod monopod;
pub mod rotor_tails;
pub mod runner;
mod setup;
pub mod standalone;
#[cfg(test)]
mod tests_runner;
#[cfg(test)]
mod tests_tail;
pub mod two_axis;
pub mod world;

pub use monopod::RobotError;
