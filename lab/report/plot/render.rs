//! Drawing a figure: the grid of panels, and in each panel the axes, the mesh, the lines and
//! the markers (the legend is in `legend`).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{Chart, DrawError, DrawResult, Prepared};
use super::data::{axis_range, decimate, extend, finite_runs, thin_to_pixels};
use super::font::{bold_font, font, text_width};
use super::legend;
use super::ticks::TickFormat;
use super::{Figure, Panel, SeriesStyle, MAX_DRAWN_POINTS};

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

/// Draws `figure` onto `root`: white background, the title band, then the panels row by row.
pub(super) fn draw_figure<DB: DrawingBackend>(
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

/// Draws one panel into its grid cell; `base` is the cell's text size in pixels.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    base: f64,
) -> DrawResult<DB> {
    let prepared = prepare(panel);
    let axes = Axes::new(&prepared, area.dim_in_pixel());
    let fonts = Fonts::new(base);
    let mut chart = build_chart(area, panel, &axes, &fonts)?;
    draw_mesh(&mut chart, panel, &axes, &fonts)?;
    let pen = Pen::new(&chart, &axes, base);
    let mut any_named = false;
    for p in &prepared {
        draw_lines(&mut chart, p, &pen)?;
        draw_markers(&mut chart, p, &pen)?;
        if !p.name.is_empty() {
            any_named = true;
            legend::add_entry(&mut chart, p, pen.line_w, pen.marker, base)?;
        }
    }
    if any_named {
        legend::draw(
            &mut chart,
            &prepared,
            (axes.x, axes.y),
            base,
            fonts.tick_size,
        )?;
    }
    Ok(())
}

/// The panel's series ready to draw: series `i` gets palette colour `i` (cycled).
fn prepare(panel: &Panel) -> Vec<Prepared<'_>> {
    panel
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| Prepared {
            name: &s.name,
            style: s.style,
            color: PALETTE[i % PALETTE.len()],
            runs: decimate(finite_runs(&s.points), MAX_DRAWN_POINTS),
        })
        .collect()
}

/// A panel's axes: ranges from the drawn data, tick counts and tick labels.
struct Axes {
    x: (f64, f64),
    y: (f64, f64),
    x_hint: usize,
    y_hint: usize,
    x_fmt: TickFormat,
    y_fmt: TickFormat,
}

impl Axes {
    /// The axes of `prepared` in a cell of `(cw, ch)` pixels (tick counts follow the size).
    fn new(prepared: &[Prepared], (cw, ch): (u32, u32)) -> Self {
        let mut x_bounds = None;
        let mut y_bounds = None;
        for &(x, y) in prepared.iter().flat_map(|p| p.runs.iter().flatten()) {
            x_bounds = Some(extend(x_bounds, x));
            y_bounds = Some(extend(y_bounds, y));
        }
        let (x0, x1) = axis_range(x_bounds);
        let (y0, y1) = axis_range(y_bounds);
        let x_hint = (cw as usize / 110).clamp(3, 10);
        let y_hint = (ch as usize / 55).clamp(3, 10);
        Axes {
            x: (x0, x1),
            y: (y0, y1),
            x_hint,
            y_hint,
            x_fmt: TickFormat::new(x0, x1, x_hint),
            y_fmt: TickFormat::new(y0, y1, y_hint),
        }
    }
}

/// A panel's text: the base size (axis labels), the tick size and their styles.
struct Fonts {
    base: f64,
    tick_size: f64,
    tick: TextStyle<'static>,
    desc: TextStyle<'static>,
}

impl Fonts {
    fn new(base: f64) -> Self {
        let tick_size = base * 0.9;
        Fonts {
            base,
            tick_size,
            tick: font(tick_size),
            desc: font(base),
        }
    }
}

/// Label areas and the right margin, in pixels: `(x_area, y_area, right_margin)`.
fn label_areas(panel: &Panel, axes: &Axes, fonts: &Fonts) -> (u32, u32, u32) {
    let (base, tick_size) = (fonts.base, fonts.tick_size);
    let width = |s: &String| text_width(&fonts.tick, s, tick_size);
    // Left label area: rotated y label + widest tick label + tick marks and gaps.
    let widest_y_tick = axes.y_fmt.labels.iter().map(width).max().unwrap_or(0);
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
    let last_x_tick = axes.x_fmt.labels.last().map(width).unwrap_or(0);
    let right_margin = (f64::from(last_x_tick) / 2.0 + 6.0).max(base) as u32;
    (x_area, y_area, right_margin)
}

/// The panel's chart in `area`: margins, label areas, the caption and the axes' ranges.
fn build_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    panel: &Panel,
    axes: &Axes,
    fonts: &Fonts,
) -> Result<Chart<'a, DB>, DrawError<DB>> {
    let base = fonts.base;
    let (x_area, y_area, right_margin) = label_areas(panel, axes, fonts);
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
    let ((x0, x1), (y0, y1)) = (axes.x, axes.y);
    builder.build_cartesian_2d(x0..x1, y0..y1)
}

/// The grid, the axes, the tick labels and the axis labels.
fn draw_mesh<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
    axes: &Axes,
    fonts: &Fonts,
) -> DrawResult<DB> {
    let x_label_fmt = |v: &f64| axes.x_fmt.format(*v);
    let y_label_fmt = |v: &f64| axes.y_fmt.format(*v);
    chart
        .configure_mesh()
        .x_labels(axes.x_hint)
        .y_labels(axes.y_hint)
        .x_label_formatter(&x_label_fmt)
        .y_label_formatter(&y_label_fmt)
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(fonts.tick.clone())
        .axis_desc_style(fonts.desc.clone())
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .axis_style(BLACK.mix(0.8))
        .draw()
}

/// How a panel's lines and markers are drawn, from its text size.
pub(super) struct Pen {
    /// Line width in pixels (1 to 3).
    pub(super) line_w: u32,
    /// Marker radius in pixels.
    pub(super) marker: i32,
    /// Pixel offsets of the 1 px passes that make up one line.
    offsets: &'static [(f64, f64)],
    /// Data units per pixel, horizontally and vertically.
    per_px: (f64, f64),
    /// Dash length in pixels.
    dash: u32,
}

impl Pen {
    fn new<DB: DrawingBackend>(chart: &Chart<DB>, axes: &Axes, base: f64) -> Self {
        let line_w: u32 = if base >= 15.0 {
            3
        } else if base >= 11.0 {
            2
        } else {
            1
        };
        // Lines are drawn 1 px wide, once per pixel offset: a 2 px line is three passes (shifted
        // right and down by one pixel), a 3 px line five (a plus sign). plotters rasterises wider
        // lines as one polygon per path, which is slow for long noisy paths and spikes at sharp
        // reversals.
        let ((x0, x1), (y0, y1)) = (axes.x, axes.y);
        let (a, b) = (
            chart.backend_coord(&(x0, y0)),
            chart.backend_coord(&(x1, y1)),
        );
        let (w_px, h_px) = (f64::from((b.0 - a.0).max(1)), f64::from((a.1 - b.1).max(1)));
        let offsets: &[(f64, f64)] = match line_w {
            1 => &[(0.0, 0.0)],
            2 => &[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)],
            _ => &[(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)],
        };
        Pen {
            line_w,
            marker: line_w as i32 + 1,
            offsets,
            per_px: ((x1 - x0) / w_px, (y1 - y0) / h_px),
            dash: (base * 0.6).max(4.0) as u32,
        }
    }
}

/// The series' line (solid or dashed), thinned per pixel column, one 1 px pass per offset.
fn draw_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p: &Prepared,
    pen: &Pen,
) -> DrawResult<DB> {
    if p.style == SeriesStyle::Points {
        return Ok(());
    }
    let thin = p.color.stroke_width(1);
    let (dx_per_px, dy_per_px) = pen.per_px;
    for run in &p.runs {
        let run = thin_to_pixels(run, |c| chart.backend_coord(c));
        for &(ox, oy) in pen.offsets {
            let shifted = run
                .iter()
                .map(move |&(x, y)| (x + ox * dx_per_px, y - oy * dy_per_px));
            if p.style == SeriesStyle::Dashed {
                chart.draw_series(DashedLineSeries::new(
                    shifted,
                    pen.dash,
                    pen.dash * 2 / 3,
                    thin,
                ))?;
            } else {
                chart.draw_series(LineSeries::new(shifted, thin))?;
            }
        }
    }
    Ok(())
}

/// A marker at every drawn point, for the styles with markers.
fn draw_markers<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p: &Prepared,
    pen: &Pen,
) -> DrawResult<DB> {
    if matches!(p.style, SeriesStyle::LinePoints | SeriesStyle::Points) {
        let fill = p.color.filled();
        chart.draw_series(
            p.runs
                .iter()
                .flatten()
                .map(|&c| Circle::new(c, pen.marker, fill)),
        )?;
    }
    Ok(())
}
