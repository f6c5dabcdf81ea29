//! A run that left physics: its state went non-finite, or its energy grew well past anything its
//! inputs could supply. Both engines stop with a [`BlowUp`] and keep what they recorded before it
//! ([`Diverged`]), so that a failed run is never mistaken for a fall or for a success.
//!
//! The energy envelope: the motor supplies at most `∫|τ ω2| dt`, pushes at most `∫|F·v| dt`,
//! and drag in still air and friction only take energy out. A run whose mechanical energy rises
//! above its start by more than twice what the inputs supplied, plus a slack of the robot's
//! weight lifted over its own height, has diverged numerically.

use std::fmt;

/// Where and why a run blew up.
#[derive(Clone, Debug, PartialEq)]
pub struct BlowUp {
    /// `planar` or `rapier`.
    pub engine: &'static str,
    /// The step at which the state left the envelope (0-based).
    pub step: usize,
    /// Its time, s.
    pub t_s: f64,
    /// What left the envelope, with its value (`theta1 = NaN`, `energy gain 3.2e4 J ...`).
    pub what: String,
    /// The likely cause and what to change (`dt 8.3 ms is too coarse for this tail: ...`).
    pub cause: String,
}

impl fmt::Display for BlowUp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} engine: the run blew up at step {} (t = {:.6} s): {}; likely cause: {}",
            self.engine, self.step, self.t_s, self.what, self.cause
        )
    }
}

impl std::error::Error for BlowUp {}

/// A blown-up run and what it recorded before the blow-up (every recorded value finite).
#[derive(Clone, Debug, PartialEq)]
pub struct Diverged<T> {
    /// Where and why.
    pub blow_up: BlowUp,
    /// The run up to the last plausible step.
    pub partial: T,
}

impl<T> fmt::Display for Diverged<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.blow_up.fmt(f)
    }
}

impl<T: fmt::Debug> std::error::Error for Diverged<T> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.blow_up)
    }
}

/// The energy envelope of [the module docs](self): `gain > 2 · supplied + slack`, or a
/// non-finite gain, is a blow-up.
#[inline]
pub fn energy_out_of_envelope(gain_j: f64, supplied_j: f64, slack_j: f64) -> bool {
    // NaN anywhere is out of the envelope.
    gain_j.is_nan() || supplied_j.is_nan() || gain_j > 2.0 * supplied_j + slack_j
}

/// The most samples a run records in memory (each engine's sample is 80 to 140 bytes, so about
/// 1.4 GB at most): a run of more steps is refused before anything is allocated, naming the
/// step, the duration and the product.
pub const MAX_RECORDED_STEPS: usize = 10_000_000;

/// Capacity to reserve for `steps` samples: never more than a few MB up front (the vector grows
/// with the run, so memory follows what was recorded, not the horizon asked for).
#[inline]
pub fn initial_capacity(steps: usize) -> usize {
    steps.saturating_add(1).min(1 << 16)
}
