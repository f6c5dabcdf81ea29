//! Stand-alone tails (to be written).
