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

use std::error::Error as StdError;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;

/// Font family name under which the bundled DejaVu Sans is registered (used for all text).
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// A series with more points than this is decimated before drawing (see the module docs).
pub const MAX_DRAWN_POINTS: usize = 4000;

/// Largest accepted width or height of a figure, in pixels.
pub const MAX_SIDE_PX: u32 = 16384;

/// Coordinates beyond this magnitude are treated like non-finite ones (skipped).
const MAX_ABS_COORD: f64 = 1e300;

/// Colours of series 0, 1, 2, ... (cycled): blue, red, green, purple, orange, brown, pink, grey,
/// olive, cyan.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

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
        draw_figure(root, figure).map_err(|e| e.into())
    })
}

/// Draws with `draw` onto a `size` bitmap and writes it as a PNG at `path` atomically (a
/// temporary file beside it, renamed over it; removed on failure), with the bundled font
/// registered. Errors name the path: [`PlotError::Font`], `Draw` (from `draw`) or `Write`.
pub(crate) fn render_png_atomic(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), Box<dyn StdError + Send + Sync>>,
) -> Result<(), PlotError> {
    if !fonts_registered() {
        return Err(PlotError::Font {
            path: path.to_path_buf(),
        });
    }
    let tmp = temp_path(path).ok_or_else(|| PlotError::Write {
        path: path.to_path_buf(),
        source: "the path has no file name".into(),
    })?;
    render_png_via(path, &tmp, size, draw)
}

/// [`render_png_atomic`] through the temporary file `tmp`.
fn render_png_via(
    path: &Path,
    tmp: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), Box<dyn StdError + Send + Sync>>,
) -> Result<(), PlotError> {
    // The temporary file is created here, exclusively (`create_new`): a file or symlink already
    // at that name is an error, never written through. plotters then writes into it.
    if let Err(e) = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)
    {
        return Err(PlotError::Write {
            path: path.to_path_buf(),
            source: Box::new(e),
        });
    }
    let result = (|| {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        draw(&root).map_err(Fail::Draw)?;
        root.present().map_err(|e| Fail::Write(Box::new(e)))
    })();
    // On disk before it takes the name: a crash after the rename never leaves a torn figure.
    let result = result.and_then(|()| {
        std::fs::File::open(tmp)
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(tmp, path))
            .map_err(|e| Fail::Write(Box::new(e)))
    });
    match result {
        Ok(()) => Ok(()),
        Err(fail) => {
            // The temporary file may or may not exist (drawing error, failed rename).
            let _ = std::fs::remove_file(tmp);
            let path = path.to_path_buf();
            Err(match fail {
                Fail::Draw(source) => PlotError::Draw { path, source },
                Fail::Write(source) => PlotError::Write { path, source },
            })
        }
    }
}

/// Internal failure, before the output path is attached.
enum Fail {
    Draw(Box<dyn StdError + Send + Sync>),
    Write(Box<dyn StdError + Send + Sync>),
}

/// A unique sibling of `path` ending in `.png` (the encoder picks the format by extension).
fn temp_path(path: &Path) -> Option<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name()?.to_string_lossy();
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp_name = format!(".{name}.{}-{n}.tmp.png", std::process::id());
    Some(path.with_file_name(tmp_name))
}

/// Register DejaVu Sans (regular and bold) once per process; `false` if that failed.
///
/// It is also registered as `sans-serif`, plotters' default family, so no text can fall back to
/// an unregistered font.
fn fonts_registered() -> bool {
    static OK: OnceLock<bool> = OnceLock::new();
    *OK.get_or_init(|| {
        [FONT_FAMILY, "sans-serif"].iter().all(|family| {
            register_font(family, FontStyle::Normal, dejavu::sans::regular()).is_ok()
                && register_font(family, FontStyle::Bold, dejavu::sans::bold()).is_ok()
        })
    })
}

pub(crate) fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&BLACK)
}

pub(crate) fn bold_font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size, FontStyle::Bold)
        .into_font()
        .color(&BLACK)
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (w, h) = root.dim_in_pixel();
    let n = figure.panels.len();
    let cols = figure.columns.clamp(1, n.max(1));
    let rows = n.div_ceil(cols).max(1);

    // Text scales with the panel cell (and the figure title with the figure).
    let title_size = (f64::from(w.min(h)) / 30.0).clamp(12.0, 28.0);
    let area = if figure.title.is_empty() {
        root.clone()
    } else {
        root.titled(&figure.title, bold_font(title_size))?
    };
    if n == 0 {
        return Ok(());
    }
    let (aw, ah) = area.dim_in_pixel();
    let cell_w = f64::from(aw) / cols as f64;
    let cell_h = f64::from(ah) / rows as f64;
    // ~15 px for a 600x380 cell (1200x800, 2x2), ~12 px for 300x300, at most 20 px.
    let (cw, ch) = (cell_w.min(2.0 * cell_h), cell_h.min(2.0 * cell_w));
    let base = (6.0 + (cw * ch).sqrt() / 50.0).clamp(9.0, 20.0);

    let cells = area.split_evenly((rows, cols));
    for (panel, cell) in figure.panels.iter().zip(cells.iter()) {
        draw_panel(cell, panel, base)?;
    }
    Ok(())
}

/// A series ready to draw: finite runs (decimated), colour and style.
struct Prepared<'a> {
    name: &'a str,
    style: SeriesStyle,
    color: RGBColor,
    runs: Vec<Vec<(f64, f64)>>,
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    base: f64,
) -> DrawResult<DB> {
    let prepared: Vec<Prepared> = panel
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| Prepared {
            name: &s.name,
            style: s.style,
            color: PALETTE[i % PALETTE.len()],
            runs: decimate(finite_runs(&s.points), MAX_DRAWN_POINTS),
        })
        .collect();

    let mut x_bounds = None;
    let mut y_bounds = None;
    for &(x, y) in prepared.iter().flat_map(|p| p.runs.iter().flatten()) {
        x_bounds = Some(extend(x_bounds, x));
        y_bounds = Some(extend(y_bounds, y));
    }
    let (x0, x1) = axis_range(x_bounds);
    let (y0, y1) = axis_range(y_bounds);

    let tick_size = base * 0.9;
    let tick_font = font(tick_size);
    let desc_font = font(base);
    let (cw, ch) = area.dim_in_pixel();
    let x_hint = (cw as usize / 110).clamp(3, 10);
    let y_hint = (ch as usize / 55).clamp(3, 10);
    let x_fmt = TickFormat::new(x0, x1, x_hint);
    let y_fmt = TickFormat::new(y0, y1, y_hint);

    // Left label area: rotated y label + widest tick label + tick marks and gaps.
    let widest_y_tick = y_fmt
        .labels
        .iter()
        .map(|s| text_width(&tick_font, s, tick_size))
        .max()
        .unwrap_or(0);
    let y_desc_h = if panel.y_label.is_empty() {
        0.0
    } else {
        base * 1.5
    };
    let y_area = (f64::from(widest_y_tick) + y_desc_h + 16.0).ceil() as u32;
    let x_desc_h = if panel.x_label.is_empty() {
        0.0
    } else {
        base * 1.5
    };
    let x_area = (tick_size * 1.4 + x_desc_h + 12.0).ceil() as u32;
    // Room on the right for the last x tick label, which is centred on the plot edge.
    let right_margin = (f64::from(
        x_fmt
            .labels
            .last()
            .map(|s| text_width(&tick_font, s, tick_size))
            .unwrap_or(0),
    ) / 2.0
        + 6.0)
        .max(base) as u32;

    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top((base * 0.6) as u32)
        .margin_bottom((base * 0.4) as u32)
        .margin_left((base * 0.4) as u32)
        .margin_right(right_margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, bold_font(base * 1.15));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;

    let x_label_fmt = |v: &f64| x_fmt.format(*v);
    let y_label_fmt = |v: &f64| y_fmt.format(*v);
    chart
        .configure_mesh()
        .x_labels(x_hint)
        .y_labels(y_hint)
        .x_label_formatter(&x_label_fmt)
        .y_label_formatter(&y_label_fmt)
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(tick_font.clone())
        .axis_desc_style(desc_font.clone())
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .axis_style(BLACK.mix(0.8))
        .draw()?;

    let line_w: u32 = if base >= 15.0 {
        3
    } else if base >= 11.0 {
        2
    } else {
        1
    };
    let marker = line_w as i32 + 1;
    // Lines are drawn 1 px wide, once per pixel offset: a 2 px line is three passes (shifted right
    // and down by one pixel), a 3 px line five (a plus sign). plotters rasterises wider lines as
    // one polygon per path, which is slow for long noisy paths and spikes at sharp reversals.
    let (dx_per_px, dy_per_px) = {
        let (a, b) = (
            chart.backend_coord(&(x0, y0)),
            chart.backend_coord(&(x1, y1)),
        );
        let (w_px, h_px) = (f64::from((b.0 - a.0).max(1)), f64::from((a.1 - b.1).max(1)));
        ((x1 - x0) / w_px, (y1 - y0) / h_px)
    };
    let offsets: &[(f64, f64)] = match line_w {
        1 => &[(0.0, 0.0)],
        2 => &[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)],
        _ => &[(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)],
    };
    let mut any_named = false;
    for p in &prepared {
        let line = p.color.stroke_width(line_w);
        let thin = p.color.stroke_width(1);
        let fill = p.color.filled();
        if p.style != SeriesStyle::Points {
            let dash = (base * 0.6).max(4.0) as u32;
            for run in &p.runs {
                let run = thin_to_pixels(run, |c| chart.backend_coord(c));
                for &(ox, oy) in offsets {
                    let shifted = run
                        .iter()
                        .map(move |&(x, y)| (x + ox * dx_per_px, y - oy * dy_per_px));
                    if p.style == SeriesStyle::Dashed {
                        chart.draw_series(DashedLineSeries::new(
                            shifted,
                            dash,
                            dash * 2 / 3,
                            thin,
                        ))?;
                    } else {
                        chart.draw_series(LineSeries::new(shifted, thin))?;
                    }
                }
            }
        }
        if matches!(p.style, SeriesStyle::LinePoints | SeriesStyle::Points) {
            chart.draw_series(
                p.runs
                    .iter()
                    .flatten()
                    .map(|&c| Circle::new(c, marker, fill)),
            )?;
        }
        if p.name.is_empty() {
            continue;
        }
        any_named = true;
        // The legend entry hangs off an empty series so it does not depend on the data.
        let g = (base * 1.7) as i32; // glyph length, px
        let entry = chart.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?;
        entry.label(p.name);
        match p.style {
            SeriesStyle::Line => {
                entry.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + g, y)], line))
            }
            SeriesStyle::LinePoints => entry.legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (g, 0)], line)
                    + Circle::new((g / 2, 0), marker, fill)
            }),
            SeriesStyle::Dashed => entry.legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (g / 4, 0)], line)
                    + PathElement::new(vec![(g * 3 / 8, 0), (g * 5 / 8, 0)], line)
                    + PathElement::new(vec![(g * 3 / 4, 0), (g, 0)], line)
            }),
            SeriesStyle::Points => {
                entry.legend(move |(x, y)| Circle::new((x + g / 2, y), marker, fill))
            }
        };
    }

    if any_named {
        chart
            .configure_series_labels()
            .position(legend_corner(&prepared, (x0, x1), (y0, y1)))
            .margin((base * 0.6) as u32)
            .legend_area_size((base * 2.4) as u32)
            .label_font(font(tick_size))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
    }
    Ok(())
}

/// Per group of consecutive points in the same pixel column (as mapped by `to_px`), keep only the
/// first, highest, lowest and last, dropping repeats of a pixel: M4 decimation at screen
/// resolution. A 1 px line through the result looks the same as through all points.
fn thin_to_pixels(
    run: &[(f64, f64)],
    to_px: impl Fn(&(f64, f64)) -> (i32, i32),
) -> Vec<(f64, f64)> {
    type Px = ((f64, f64), (i32, i32));
    fn flush(group: &mut Vec<Px>, kept: &mut Vec<Px>) {
        if group.is_empty() {
            return;
        }
        let (mut lo, mut hi) = (0, 0);
        for (i, g) in group.iter().enumerate() {
            if g.1 .1 < group[lo].1 .1 {
                lo = i;
            }
            if g.1 .1 > group[hi].1 .1 {
                hi = i;
            }
        }
        let mut idx = [0, lo, hi, group.len() - 1];
        idx.sort_unstable();
        for i in idx {
            let g = group[i];
            if kept.last().is_none_or(|k| k.1 != g.1) {
                kept.push(g);
            }
        }
        group.clear();
    }
    let mut kept: Vec<Px> = Vec::with_capacity(run.len().min(8192));
    let mut group: Vec<Px> = Vec::new();
    for c in run {
        let p = to_px(c);
        if group.last().is_some_and(|g| g.1 .0 != p.0) {
            flush(&mut group, &mut kept);
        }
        group.push((*c, p));
    }
    flush(&mut group, &mut kept);
    kept.into_iter().map(|k| k.0).collect()
}

/// Width in pixels of `text`, measured with the font, or estimated if that fails.
fn text_width(style: &TextStyle, text: &str, size: f64) -> u32 {
    style
        .font
        .box_size(text)
        .map(|(w, _)| w)
        .unwrap_or((text.chars().count() as f64 * size * 0.62) as u32)
}

/// Split `points` into maximal runs of usable (finite, not huge) points.
fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let usable = |v: f64| v.is_finite() && v.abs() <= MAX_ABS_COORD;
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for &(x, y) in points {
        if usable(x) && usable(y) {
            run.push((x, y));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// Keep at most about `max` points: per bucket of consecutive points, the first, lowest, highest
/// and last (in their original order). Buckets do not cross runs.
fn decimate(runs: Vec<Vec<(f64, f64)>>, max: usize) -> Vec<Vec<(f64, f64)>> {
    let total: usize = runs.iter().map(Vec::len).sum();
    if total <= max {
        return runs;
    }
    let bucket = total.div_ceil((max / 4).max(1)).max(2);
    runs.into_iter()
        .map(|run| {
            let mut out = Vec::with_capacity(run.len() / bucket * 4 + 4);
            for chunk in run.chunks(bucket) {
                let (mut lo, mut hi) = (0, 0);
                for (i, p) in chunk.iter().enumerate() {
                    if p.1 < chunk[lo].1 {
                        lo = i;
                    }
                    if p.1 > chunk[hi].1 {
                        hi = i;
                    }
                }
                let mut idx = [0, lo, hi, chunk.len() - 1];
                idx.sort_unstable();
                let mut last = usize::MAX;
                for i in idx {
                    if i != last {
                        out.push(chunk[i]);
                        last = i;
                    }
                }
            }
            out
        })
        .collect()
}

fn extend(bounds: Option<(f64, f64)>, v: f64) -> (f64, f64) {
    match bounds {
        None => (v, v),
        Some((lo, hi)) => (lo.min(v), hi.max(v)),
    }
}

/// Axis range from data bounds: 5 % margin; never empty or degenerate.
fn axis_range(bounds: Option<(f64, f64)>) -> (f64, f64) {
    let Some((lo, hi)) = bounds else {
        return (0.0, 1.0);
    };
    let span = hi - lo;
    let magnitude = lo.abs().max(hi.abs());
    if span <= magnitude * 1e-12 {
        // Constant (to within rounding): a band of ±10 % of the value, or ±1 around zero.
        let mid = 0.5 * (lo + hi);
        let half = if mid.abs() > 0.0 {
            0.1 * mid.abs()
        } else {
            1.0
        };
        return (mid - half, mid + half);
    }
    let margin = 0.05 * span;
    (lo - margin, hi + margin)
}

/// Tick labels with as few decimals as the ticks need (scientific for very large/small values).
struct TickFormat {
    scientific: bool,
    precision: usize,
    /// Values below this magnitude print as 0 (avoids "-0.00" and "1e-17").
    zero: f64,
    /// The labels of the key points plotters will use (for measuring).
    labels: Vec<String>,
}

impl TickFormat {
    fn new(lo: f64, hi: f64, hint: usize) -> Self {
        let coord: RangedCoordf64 = (lo..hi).into();
        let ticks = coord.key_points(hint);
        let step = match ticks.as_slice() {
            [a, b, ..] => (b - a).abs(),
            _ => (hi - lo).abs() / hint.max(1) as f64,
        };
        let magnitude = lo.abs().max(hi.abs());
        let scientific = !(1e-3..1e5).contains(&magnitude);
        let mut fmt = TickFormat {
            scientific,
            precision: 0,
            zero: step * 1e-6,
            labels: Vec::new(),
        };
        // Smallest precision at which every tick reads back within a thousandth of a step.
        fmt.precision = (0..=12)
            .find(|&p| {
                fmt.precision = p;
                ticks.iter().all(|&t| {
                    fmt.format(t)
                        .parse::<f64>()
                        .is_ok_and(|r| (r - t).abs() <= step * 1e-3)
                })
            })
            .unwrap_or(12);
        fmt.labels = ticks.iter().map(|&t| fmt.format(t)).collect();
        fmt
    }

    fn format(&self, v: f64) -> String {
        let v = if v.abs() < self.zero { 0.0 } else { v };
        if self.scientific && v != 0.0 {
            format!("{:.*e}", self.precision, v)
        } else {
            format!("{:.*}", self.precision, v)
        }
    }
}

/// The corner of the plot with the least data under the legend's likely footprint.
fn legend_corner(
    series: &[Prepared],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    use SeriesLabelPosition::{LowerLeft, LowerRight, UpperLeft, UpperRight};
    // Counts for UpperRight, UpperLeft, LowerRight, LowerLeft.
    let mut counts = [0usize; 4];
    let mut tally = |x: f64, y: f64| {
        let u = (x - x0) / (x1 - x0);
        let v = (y - y0) / (y1 - y0);
        let right = u > 0.55;
        let left = u < 0.45;
        let top = v > 0.6;
        let bottom = v < 0.4;
        for (i, hit) in [right && top, left && top, right && bottom, left && bottom]
            .into_iter()
            .enumerate()
        {
            counts[i] += usize::from(hit);
        }
    };
    for s in series {
        let is_line = s.style != SeriesStyle::Points;
        for run in &s.runs {
            for (k, &(x, y)) in run.iter().enumerate() {
                tally(x, y);
                // Sample along segments so sparse lines count where they pass.
                if is_line && k + 1 < run.len() {
                    let (nx, ny) = run[k + 1];
                    for j in 1..8 {
                        let t = f64::from(j) / 8.0;
                        tally(x + (nx - x) * t, y + (ny - y) * t);
                    }
                }
            }
        }
    }
    let corners = [UpperRight, UpperLeft, LowerRight, LowerLeft];
    let best = (0..4).min_by_key(|&i| (counts[i], i)).unwrap_or(0);
    corners[best].clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file or symlink already at the temporary name is an error, never written through: the
    /// symlink's target keeps its bytes and the figure is not written.
    #[test]
    fn a_planted_temporary_file_is_not_followed() {
        let scratch = temp_dir("planted");
        let dir = scratch.path();
        let outside = dir.join("outside.txt");
        std::fs::write(&outside, "keep").unwrap();
        let tmp = dir.join(".fig.png.tmp.png");
        std::os::unix::fs::symlink(&outside, &tmp).unwrap();
        let path = dir.join("fig.png");
        let e = render_png_via(&path, &tmp, (10, 10), |root| {
            root.fill(&WHITE)?;
            Ok(())
        })
        .unwrap_err();
        assert!(matches!(e, PlotError::Write { .. }), "{e}");
        assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep");
        assert!(!path.exists());
    }

    /// A fresh, empty scratch directory, removed when the test ends (passed or failed).
    fn temp_dir(tag: &str) -> tempfile::TempDir {
        tempfile::Builder::new()
            .prefix(&format!("aerotail-plot-{tag}-"))
            .tempdir()
            .unwrap()
    }

    /// Check the PNG signature and return the IHDR width and height.
    fn png_size(bytes: &[u8]) -> (u32, u32) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        assert_eq!(&bytes[12..16], b"IHDR", "first chunk is IHDR");
        let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        (be(&bytes[16..20]), be(&bytes[20..24]))
    }

    fn sine(n: usize, f: f64, phase: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let t = i as f64 * 0.01;
                (t, (f * t + phase).sin())
            })
            .collect()
    }

    fn two_panel_figure() -> Figure {
        Figure {
            title: "AeroTail balance test".into(),
            columns: 2,
            width_px: 1200,
            height_px: 800,
            panels: vec![
                Panel {
                    title: "Body pitch".into(),
                    x_label: "time (s)".into(),
                    y_label: "pitch (rad)".into(),
                    series: vec![
                        Series {
                            name: "RW tail".into(),
                            points: sine(1000, 2.0, 0.0),
                            style: SeriesStyle::Line,
                        },
                        Series {
                            name: "AeroTail".into(),
                            points: sine(1000, 2.0, 1.0),
                            style: SeriesStyle::Dashed,
                        },
                        Series {
                            name: "reference".into(),
                            points: vec![(0.0, 0.25), (10.0, 0.25)],
                            style: SeriesStyle::Line,
                        },
                        Series {
                            name: "samples".into(),
                            points: (0..20).map(|i| (i as f64 * 0.5, -0.5)).collect(),
                            style: SeriesStyle::Points,
                        },
                    ],
                },
                Panel {
                    title: "Tail torque".into(),
                    x_label: "time (s)".into(),
                    y_label: "torque (N·m)".into(),
                    series: vec![Series {
                        name: "τ tail".into(),
                        points: (0..30)
                            .map(|i| (i as f64 * 0.1, 1e-4 * (i as f64).sqrt()))
                            .collect(),
                        style: SeriesStyle::LinePoints,
                    }],
                },
            ],
        }
    }

    #[test]
    fn two_panel_png_has_signature_and_requested_size() {
        let scratch = temp_dir("two");
        let dir = scratch.path();
        let path = dir.join("two_panels.png");
        write_png(&two_panel_figure(), &path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(png_size(&bytes), (1200, 800));
        // No temporary file left behind.
        assert_eq!(std::fs::read_dir(dir).unwrap().count(), 1);

        let mut odd = two_panel_figure();
        odd.width_px = 333;
        odd.height_px = 217;
        odd.columns = 1;
        let path = dir.join("odd_size.plot"); // any extension: content is PNG
        write_png(&odd, &path).unwrap();
        assert_eq!(png_size(&std::fs::read(&path).unwrap()), (333, 217));
    }

    fn nan_figure() -> Figure {
        let nan_panel = Panel {
            title: "NaN and empty".into(),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            series: vec![
                Series {
                    name: "with gaps".into(),
                    points: vec![
                        (0.0, 1.0),
                        (1.0, f64::NAN),
                        (2.0, 2.0),
                        (f64::INFINITY, 3.0),
                        (3.0, 1.5),
                        (4.0, f64::NEG_INFINITY),
                    ],
                    style: SeriesStyle::LinePoints,
                },
                Series {
                    name: "empty".into(),
                    points: vec![],
                    style: SeriesStyle::Line,
                },
            ],
        };
        let only_bad = Panel {
            title: "only non-finite".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series {
                name: "nan".into(),
                points: vec![(f64::NAN, f64::NAN); 10],
                style: SeriesStyle::Dashed,
            }],
        };
        let constant = Panel {
            title: "constant".into(),
            x_label: "t (s)".into(),
            y_label: "v (m/s)".into(),
            series: vec![
                Series {
                    name: "zero".into(),
                    points: (0..50).map(|i| (i as f64, 0.0)).collect(),
                    style: SeriesStyle::Line,
                },
                Series {
                    name: "single point".into(),
                    points: vec![(3.0, 0.0)],
                    style: SeriesStyle::Points,
                },
            ],
        };
        Figure {
            title: String::new(),
            panels: vec![nan_panel, only_bad, constant, Panel::default()],
            columns: 3,
            width_px: 900,
            height_px: 600,
        }
    }

    #[test]
    fn nan_empty_and_constant_data_do_not_panic() {
        let scratch = temp_dir("nan");
        let dir = scratch.path();
        let path = dir.join("nan.png");
        write_png(&nan_figure(), &path).unwrap();
        assert_eq!(png_size(&std::fs::read(&path).unwrap()), (900, 600));

        // No panels at all, and zero columns.
        let empty = Figure {
            title: "nothing".into(),
            panels: vec![],
            columns: 0,
            width_px: 200,
            height_px: 100,
        };
        let path = dir.join("empty.png");
        write_png(&empty, &path).unwrap();
        assert_eq!(png_size(&std::fs::read(&path).unwrap()), (200, 100));
    }

    #[test]
    fn unwritable_path_names_the_file() {
        let scratch = temp_dir("missing");
        let dir = scratch.path();
        let path = dir.join("no_such_dir").join("plot.png");
        let err = write_png(&two_panel_figure(), &path).unwrap_err();
        assert!(matches!(err, PlotError::Write { .. }), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains(&path.display().to_string()), "{msg}");

        let mut zero = two_panel_figure();
        zero.width_px = 0;
        let err = write_png(&zero, &dir.join("zero.png")).unwrap_err();
        assert!(matches!(err, PlotError::InvalidFigure { .. }), "{err:?}");
        assert!(err.to_string().contains("zero.png"), "{err}");

        // A directory in the way of the output file.
        let err = write_png(&two_panel_figure(), dir).unwrap_err();
        assert!(
            err.to_string().contains(&dir.display().to_string()),
            "{err}"
        );
    }

    #[test]
    fn long_series_are_decimated_keeping_extremes_and_ends() {
        let points: Vec<(f64, f64)> = (0..100_000)
            .map(|i| (i as f64, if i == 54_321 { 9.0 } else { (i % 7) as f64 }))
            .collect();
        let runs = decimate(finite_runs(&points), MAX_DRAWN_POINTS);
        let kept: Vec<_> = runs.into_iter().flatten().collect();
        assert!(kept.len() <= MAX_DRAWN_POINTS, "{}", kept.len());
        assert_eq!(kept.first(), Some(&(0.0, 0.0)));
        assert_eq!(kept.last(), points.last());
        assert!(kept.contains(&(54_321.0, 9.0)));
        assert!(kept.windows(2).all(|w| w[0].0 < w[1].0), "order kept");
    }

    #[test]
    fn lines_are_thinned_per_pixel_column() {
        let px = |c: &(f64, f64)| ((c.0 * 10.0) as i32, (c.1 * 10.0) as i32);
        // Distinct columns are kept; a repeated pixel collapses.
        let run = [
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, 1.0),
            (2.0, 1.0),
            (0.5, 1.2),
            (0.0, 3.0),
        ];
        let mut expected = run.to_vec();
        expected.remove(3);
        assert_eq!(thin_to_pixels(&run, px), expected);
        assert_eq!(thin_to_pixels(&run[..1], px), run[..1].to_vec());
        assert!(thin_to_pixels(&[], px).is_empty());
        // 1000 points in one pixel column keep first, extremes and last.
        let dense: Vec<(f64, f64)> = (0..1000)
            .map(|i| (0.01 + i as f64 * 1e-5, ((i * 37) % 101) as f64))
            .collect();
        let kept = thin_to_pixels(&dense, px);
        assert!(kept.len() <= 4, "{}", kept.len());
        assert!(kept.contains(&dense[0]) && kept.contains(&dense[999]));
        assert!(kept.iter().any(|p| p.1 == 0.0) && kept.iter().any(|p| p.1 == 100.0));
    }

    #[test]
    fn ranges_are_padded_and_never_degenerate() {
        assert_eq!(axis_range(None), (0.0, 1.0));
        let (lo, hi) = axis_range(Some((0.0, 0.0)));
        assert!(lo < 0.0 && hi > 0.0);
        let (lo, hi) = axis_range(Some((5.0, 5.0)));
        assert!(lo < 5.0 && hi > 5.0);
        let (lo, hi) = axis_range(Some((0.0, 10.0)));
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
    }

    #[test]
    fn tick_labels_are_short() {
        let f = TickFormat::new(-0.05, 1.05, 6);
        assert!(f.labels.iter().all(|s| s.len() <= 4), "{:?}", f.labels);
        let f = TickFormat::new(0.0, 2.5e-4, 6);
        assert!(f.labels.iter().all(|s| s.len() <= 7), "{:?}", f.labels);
        assert!(
            !f.labels.iter().any(|s| s.starts_with('-')),
            "{:?}",
            f.labels
        );
    }

    /// Writes sample figures to `<temp>/aerotail-plot-preview/` for a visual check (run with
    /// `--ignored`).
    #[test]
    #[ignore]
    fn preview() {
        let dir = std::env::temp_dir().join("aerotail-plot-preview");
        std::fs::create_dir_all(&dir).unwrap();
        write_png(&two_panel_figure(), &dir.join("two_panels.png")).unwrap();
        let mut four = two_panel_figure();
        four.panels.extend(four.panels.clone());
        four.panels[2].series[0].points = sine(200_000, 3.0, 0.0);
        four.panels[3].series[0].points =
            vec![(0.0, 2.0e6), (1.0, 2.5e6), (f64::NAN, 0.0), (2.0, 2.2e6)];
        four.panels[3].y_label = "force (N)".into();
        write_png(&four, &dir.join("four_panels.png")).unwrap();
        write_png(&nan_figure(), &dir.join("nan.png")).unwrap();
        eprintln!("wrote {}", dir.display());
    }

    /// Writes a large figure and reports the time (run with `--ignored --nocapture`).
    #[test]
    #[ignore]
    fn timing_1200x800() {
        let mut fig = two_panel_figure();
        fig.panels.extend(fig.panels.clone());
        fig.panels[0].series[0].points = sine(200_000, 3.0, 0.0);
        let scratch = temp_dir("timing");
        let dir = scratch.path();
        let path = dir.join("timing.png");
        write_png(&fig, &path).unwrap();
        let t = std::time::Instant::now();
        for _ in 0..10 {
            write_png(&fig, &path).unwrap();
        }
        eprintln!(
            "write_png 1200x800, 4 panels, one of 200k points: {:?} each",
            t.elapsed() / 10
        );
        let blank = Figure {
            panels: vec![],
            ..fig.clone()
        };
        let t = std::time::Instant::now();
        for _ in 0..10 {
            write_png(&blank, &path).unwrap();
        }
        eprintln!("write_png 1200x800, blank: {:?} each", t.elapsed() / 10);
        let small = two_panel_figure();
        let t = std::time::Instant::now();
        for _ in 0..10 {
            write_png(&small, &path).unwrap();
        }
        eprintln!("write_png 1200x800, 2 panels: {:?} each", t.elapsed() / 10);
        // Realistic: 4 panels x 3 series x 20k points of a smooth signal with noise.
        let mut noisy = two_panel_figure();
        noisy.panels.extend(noisy.panels.clone());
        let mut seed = 1u64;
        for panel in &mut noisy.panels {
            panel.series.truncate(3);
            for (k, s) in panel.series.iter_mut().enumerate() {
                s.style = SeriesStyle::Line;
                s.points = (0..20_000)
                    .map(|i| {
                        seed = seed
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        let r = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                        let t = i as f64 * 1e-3;
                        (t, (t + k as f64).sin() + 0.05 * r)
                    })
                    .collect();
            }
        }
        write_png(&noisy, &dir.join("noisy.png")).unwrap();
        let t = std::time::Instant::now();
        for _ in 0..10 {
            write_png(&noisy, &path).unwrap();
        }
        eprintln!(
            "write_png 1200x800, 4x3 noisy 20k series: {:?} each",
            t.elapsed() / 10
        );
    }
}
