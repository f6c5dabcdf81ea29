//! PNG figures: a grid of panels, each a set of named line/point series with labelled axes and a
//! legend.
//!
//! Rendering uses `plotters`' bitmap backend and the DejaVu Sans font bundled in the `dejavu` crate
//! (registered once per process), so no system font or font library is needed.
//!
//! Data handling, so a caller can pass raw simulation output:
//! - non-finite points (NaN, ±∞, or any coordinate beyond ±1e300) are skipped; a line is broken
//!   where they were rather than joined across the gap;
//! - a series longer than [`MAX_DRAWN_POINTS`] is decimated per bucket of consecutive points,
//!   keeping the first, last, lowest and highest point of each bucket (the drawn envelope is
//!   unchanged at screen resolution);
//! - axis ranges come from the finite data with a 5 % margin; a constant series gets a non-zero
//!   range around its value, and a panel without any finite point gets `0..1` axes.
//!
//! The PNG is written to a temporary file beside `path` and renamed onto it, so a reader never sees
//! a half-written plot and a failed call leaves any previous file in place.

mod chart;
mod data;
mod file;
mod font;
mod legend;
mod render;
#[cfg(test)]
mod tests;
mod ticks;

use std::error::Error as StdError;
use std::path::{Path, PathBuf};

pub(crate) use file::render_png_atomic;
pub(crate) use font::{bold_font, font};

/// A series with more points than this is decimated before drawing (see the module docs).
pub const MAX_DRAWN_POINTS: usize = 4000;

/// Largest accepted width or height of a figure, in pixels.
pub const MAX_SIDE_PX: u32 = 16384;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// A solid line through the points.
    #[default]
    Line,
    /// A solid line with a marker at every (drawn) point.
    LinePoints,
    /// A dashed line through the points.
    Dashed,
    /// Markers only.
    Points,
}

/// One named data series of a [`Panel`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry; an empty name gives no legend entry.
    pub name: String,
    /// Points `(x, y)` in drawing order (lines join consecutive points).
    pub points: Vec<(f64, f64)>,
    /// Line, markers, or both.
    pub style: SeriesStyle,
}

/// One plot of a [`Figure`]: axes, a title, a legend and its series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the plot (may be empty).
    pub title: String,
    /// Horizontal axis label, with units, e.g. `"time (s)"`.
    pub x_label: String,
    /// Vertical axis label, with units, e.g. `"pitch (rad)"`.
    pub y_label: String,
    /// Series drawn in order; series `i` gets colour `i` (blue, red, green, purple, ...).
    pub series: Vec<Series>,
}

/// A PNG figure: panels laid out row by row in a grid of `columns` columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title across the top (may be empty: no title band).
    pub title: String,
    /// The panels, row-major.
    pub panels: Vec<Panel>,
    /// Grid columns; rows follow from the number of panels. 0 is treated as 1, and more columns
    /// than panels as one row of the panels at full width.
    pub columns: usize,
    /// Image width in pixels (1..=[`MAX_SIDE_PX`]).
    pub width_px: u32,
    /// Image height in pixels (1..=[`MAX_SIDE_PX`]).
    pub height_px: u32,
}

/// Why a figure could not be written. Every variant names the output file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure description itself is unusable (e.g. zero or huge size).
    #[error("cannot plot {}: {reason}", .path.display())]
    InvalidFigure {
        /// The requested output file.
        path: PathBuf,
        /// What is wrong with the figure.
        reason: String,
    },
    /// The bundled font could not be registered with plotters.
    #[error("cannot plot {}: the bundled DejaVu Sans font could not be loaded", .path.display())]
    Font {
        /// The requested output file.
        path: PathBuf,
    },
    /// Rendering failed.
    #[error("cannot plot {}: drawing failed: {source}", .path.display())]
    Draw {
        /// The requested output file.
        path: PathBuf,
        /// The plotters error.
        #[source]
        source: Box<dyn StdError + Send + Sync>,
    },
    /// Encoding or writing the PNG failed (missing directory, permissions, disk full, ...).
    #[error("cannot write plot {}: {source}", .path.display())]
    Write {
        /// The requested output file.
        path: PathBuf,
        /// The I/O or encoder error.
        #[source]
        source: Box<dyn StdError + Send + Sync>,
    },
}

/// Render `figure` and write it as a PNG to `path` (any extension; the content is PNG).
///
/// Never panics on data: empty panels or series and non-finite points are fine. Typical cost of a
/// 1200×800 figure (release build): about 5 ms of PNG encoding plus 2–20 ms of drawing for two
/// to four panels of up to some 10⁵ points each. It is safe to call from several threads at once.
pub fn write_png(figure: &Figure, path: &Path) -> Result<(), PlotError> {
    let (w, h) = (figure.width_px, figure.height_px);
    if w == 0 || h == 0 || w > MAX_SIDE_PX || h > MAX_SIDE_PX {
        return Err(PlotError::InvalidFigure {
            path: path.to_path_buf(),
            reason: format!("size {w}x{h} px is outside 1..={MAX_SIDE_PX} per side"),
        });
    }
    render_png_atomic(path, (w, h), |root| {
        render::draw_figure(root, figure).map_err(|e| e.into())
    })
}
