//! The commands behind the `aerotail` binary, as library calls: the binary parses its arguments
//! and prints; the work is here. Each command takes `say`, which gets the lines the command
//! prints, as they come (a failure part way leaves the lines before it said). The commands
//! report with `anyhow`, as the binary does; the lab's modules below them have typed errors.

pub mod balance;
mod bench;
pub mod design;
pub mod graft;
mod jobs;
mod scene_run;
pub mod urdf;
mod values;

pub use balance::BalanceArgs;
pub use bench::{bench, median_us_per_step, BenchResult};
pub use design::DesignArgs;
pub use graft::GraftArgs;
pub use jobs::{inspect, main_job, merge, paper, run_sets, sweep, two_axis, InspectOptions};
pub use scene_run::{pick_case, run_scene};
pub use urdf::UrdfArgs;
pub use values::{EnginesArg, ParamSetArg};
