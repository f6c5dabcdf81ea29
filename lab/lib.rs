//! # aerotail-lab
//!
//! The lab beside the [`aerotail`] plugin: the paper's experiments reproduced on the exact planar
//! model, the same experiments and the two-tail robot in full 3D contact simulation against it,
//! scene files, sweeps that shard and merge, and the reports (CSV, JSON, PNG figures, markdown).
//! The `aerotail` command is a thin front to it.
//!
//! - [`scene`]: scene files (TOML) with errors that name the file and the key.
//! - [`experiments`]: the paper's experiments, the 3D-vs-planar comparison, sweeps, metrics.
//! - [`report`]: CSV, JSON, PNG figures (bundled font) and markdown reports.
//! - [`files`]: output files written atomically, CSV tables.
//! - [`cli`]: the commands behind the `aerotail` binary.
//!
//! The lab depends on the plugin; the plugin never on the lab.
#![warn(missing_docs)]
// The lab passes the plugin's errors on as they are: `UrdfError` carries file, line and element
// by design (128 bytes), and nothing here returns it on a hot path.
#![allow(clippy::result_large_err)]

// The README's Rust snippets, compiled and run as doc tests so that they cannot rot.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

pub mod cli;
pub mod experiments;
pub mod files;
pub mod report;
pub mod scene;
