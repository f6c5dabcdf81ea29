//! Scene files (TOML): one experiment, or a sweep of it, on named tails.
//!
//! The schema is documented in `scenes/README.md`; [`SceneFile`] is its exact form. Parsing names
//! the file, the key path and what was expected in a one-line error; values are then checked
//! (finite, in range) with the key they came from. A scene resolves into [`Case`]s, one per
//! (sweep value, tail), each a ready-to-run planar model with its drive.

mod balance;
mod case;
mod check;
mod design;
mod error;
mod grid;
mod monopod;
mod read;
mod resolve;
mod robot;
mod schema;
mod sets;
mod standalone;
mod tails;
mod two_axis;

pub use case::{BalanceCase, Case, DesignCase, Drive, RapierCase, RapierSetup, TwoAxisCase};
pub use error::SceneError;
pub use grid::{load_grid, parse_grid, Grid, GridPoint, MAX_GRID_KEY_PARTS, MAX_GRID_POINTS};
pub use read::{load, parse, read_text, Scene};
pub use schema::*;
pub use sets::ParamSet;

#[cfg(test)]
mod tests;
