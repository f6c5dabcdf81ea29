//! A panel's legend: one entry per named series, in the corner with the least data.

use plotters::prelude::*;

use super::chart::{Chart, DrawResult, Prepared};
use super::font::font;
use super::SeriesStyle;

/// Adds `p`'s legend entry (its name and a glyph of its style, lines `line_w` px wide and
/// markers of radius `marker` px) to the chart.
///
/// The entry hangs off an empty series so it does not depend on the data.
pub(super) fn add_entry<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p: &Prepared,
    line_w: u32,
    marker: i32,
    base: f64,
) -> DrawResult<DB> {
    let line = p.color.stroke_width(line_w);
    let fill = p.color.filled();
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
    Ok(())
}

/// Draws the legend box of the chart's entries, placed by [`corner`].
pub(super) fn draw<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    series: &[Prepared],
    (x, y): ((f64, f64), (f64, f64)),
    base: f64,
    tick_size: f64,
) -> DrawResult<DB> {
    chart
        .configure_series_labels()
        .position(corner(series, x, y))
        .margin((base * 0.6) as u32)
        .legend_area_size((base * 2.4) as u32)
        .label_font(font(tick_size))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
}

/// The corner of the plot with the least data under the legend's likely footprint.
fn corner(series: &[Prepared], (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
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
