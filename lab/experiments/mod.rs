//! The experiments: the paper's on the planar model ([`paper`]), the same in 3D against it
//! ([`three_d`]), the two-tail robot ([`two_axis`]), sweeps of any scene ([`sweep`]) and their
//! rows ([`row`]), and the runners and metrics they share.
//!
//! The paper's experiments are the scene files of `scenes/paper/` (built into the binary, so
//! the reproduction needs no files at run time); [`paper::run`] runs them all for one parameter
//! set, every case in parallel, and gathers the `summary.json` numbers.

pub mod balance;
mod compare;
pub mod design;
mod metrics;
pub mod paper;
pub mod row;
mod run;
pub mod sweep;
pub mod three_d;
pub mod two_axis;

pub use crate::scene::ParamSet;
pub use compare::{interpolate, Comparison, RelativeDifference};
pub use metrics::{saturation, saturation_shared, Metrics, Saturation, SETTLE_BAND_DEG};
pub use run::{massless_twin, run_monopod_to_failure, run_planar, run_rapier, run_two_axis};
