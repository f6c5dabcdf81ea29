//! The drawing types the panel renderer and the legend share: the chart of a panel, the
//! outcome of a drawing step, and a series ready to draw.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::SeriesStyle;

/// A drawing error of backend `DB`.
pub(super) type DrawError<DB> = DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>;

/// The outcome of a drawing step on backend `DB`.
pub(super) type DrawResult<DB> = Result<(), DrawError<DB>>;

/// A panel's chart: `f64` data coordinates on both axes.
pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A series ready to draw: finite runs (decimated), colour and style.
pub(super) struct Prepared<'a> {
    pub(super) name: &'a str,
    pub(super) style: SeriesStyle,
    pub(super) color: RGBColor,
    pub(super) runs: Vec<Vec<(f64, f64)>>,
}
