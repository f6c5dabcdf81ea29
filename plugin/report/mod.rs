//! Reports: PNG figures of time series and sweeps (see [`write_png`]).

mod plot;
pub use plot::*;
