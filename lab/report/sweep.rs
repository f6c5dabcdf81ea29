//! A sweep's figures: heat maps over two-parameter grids, line plots over one parameter.
//!
//! For each tail, the parameters that take more than one value among its cases decide the plot:
//! two give `heat_TAIL.png` (planar and 3D energy and peak torque, the 3D − planar energy, and the
//! RMS of `θ1,3D − θ1,planar`, one panel each, every cell labelled with its value; grey cells did
//! not balance); one gives `lines_TAIL.png` (the same quantities against it, one line per engine,
//! the paper's Fig. 7 panels being the one-parameter case). The figures follow from the rows
//! alone, so merged shards plot the same as the unsharded sweep.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot::{
    bold_font, font, render_png_atomic, write_png, Figure, Panel, PlotError, Series, SeriesStyle,
};
use crate::experiments::sweep::{CaseRow, EngineResult, Outcome};

type Quantity = (&'static str, fn(&CaseRow) -> Option<f64>);

fn energy(e: &Option<EngineResult>) -> Option<f64> {
    e.as_ref().map(|e| e.energy_abs_j)
}

fn torque(e: &Option<EngineResult>) -> Option<f64> {
    e.as_ref().map(|e| e.peak_torque_nm)
}

const QUANTITIES: [Quantity; 6] = [
    ("planar energy ∫|τω2|dt, J", |r| energy(&r.planar)),
    ("3D energy ∫|τω2|dt, J", |r| energy(&r.rapier)),
    ("planar peak torque, N·m", |r| torque(&r.planar)),
    ("3D peak torque, N·m", |r| torque(&r.rapier)),
    ("3D − planar energy, J", |r| r.diff_energy_abs_j),
    ("RMS θ1,3D − θ1,planar, deg", |r| r.rms_theta1_deg),
];

/// Writes the sweep's figures into `dir`; returns the files written.
pub fn write_sweep_plots(dir: &Path, rows: &[CaseRow]) -> Result<Vec<PathBuf>, PlotError> {
    let mut by_tail: BTreeMap<&str, Vec<&CaseRow>> = BTreeMap::new();
    for r in rows.iter().filter(|r| !r.tail.is_empty()) {
        by_tail.entry(&r.tail).or_default().push(r);
    }
    let mut out = vec![];
    let mut used: BTreeSet<String> = BTreeSet::new();
    for (tail, rows) in by_tail {
        let mut values: BTreeMap<&str, BTreeSet<u64>> = BTreeMap::new();
        for r in &rows {
            for (k, v) in &r.params {
                values.entry(k).or_default().insert(v.to_bits());
            }
        }
        let varied: Vec<(&str, Vec<f64>)> = values
            .into_iter()
            .filter(|(_, v)| v.len() > 1)
            .map(|(k, v)| {
                let mut xs: Vec<f64> = v.into_iter().map(f64::from_bits).collect();
                xs.sort_by(f64::total_cmp);
                (k, xs)
            })
            .collect();
        let safe = crate::files::file_safe(tail, &['_', '-']);
        // Two tails whose names differ only outside [A-Za-z0-9_-] ("a b", "a_b") get a suffix
        // from the name's hash, so that neither figure is lost.
        let safe = if used.insert(safe.clone()) {
            safe
        } else {
            let h = tail.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
            });
            let s = format!("{safe}-{:08x}", h as u32);
            used.insert(s.clone());
            s
        };
        match varied.as_slice() {
            [(k, xs)] => {
                let path = dir.join(format!("lines_{safe}.png"));
                write_png(&lines(tail, k, xs, &rows), &path)?;
                out.push(path);
            }
            [(kx, xs), (ky, ys)] => {
                let path = dir.join(format!("heat_{safe}.png"));
                write_heat(&path, tail, (kx, xs), (ky, ys), &rows)?;
                out.push(path);
            }
            _ => {}
        }
    }
    Ok(out)
}

fn lines(tail: &str, key: &str, xs: &[f64], rows: &[&CaseRow]) -> Figure {
    // Each point's row by its value (the first row of a value, as a search would find it):
    // one pass over the rows, not one per point.
    let mut by_x: BTreeMap<u64, &CaseRow> = BTreeMap::new();
    for r in rows {
        if let Some(x) = r.params.get(key) {
            by_x.entry(x.to_bits()).or_insert(r);
        }
    }
    let panels = QUANTITIES
        .iter()
        .map(|(label, q)| {
            let points: Vec<(f64, f64)> = xs
                .iter()
                .map(|x| {
                    let y = by_x
                        .get(&x.to_bits())
                        .and_then(|r| q(r))
                        .unwrap_or(f64::NAN);
                    (*x, y)
                })
                .collect();
            Panel {
                title: label.to_string(),
                x_label: key.to_string(),
                y_label: label.to_string(),
                series: vec![Series {
                    name: tail.to_string(),
                    points,
                    style: SeriesStyle::LinePoints,
                }],
            }
        })
        .collect();
    Figure {
        title: format!("sweep of `{tail}` over {key}"),
        panels,
        columns: 3,
        width_px: 1500,
        height_px: 900,
    }
}

/// Viridis, by linear interpolation of five anchors; `t` in 0..=1.
fn viridis(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (A[i], A[i + 1]);
    let m = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-2 && v.abs() < 1e4 {
        format!("{v:.3}")
    } else {
        format!("{v:.2e}")
    }
}

fn write_heat(
    path: &Path,
    tail: &str,
    (kx, xs): (&str, &[f64]),
    (ky, ys): (&str, &[f64]),
    rows: &[&CaseRow],
) -> Result<(), PlotError> {
    let grid = Grid::new((kx, xs), (ky, ys), rows);
    render_png_atomic(path, (1800, 1100), |root| {
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!("sweep of `{tail}`: {kx} × {ky} (grey: not balanced)"),
            bold_font(22.0),
        )?;
        for (area, quantity) in root.split_evenly((2, 3)).iter().zip(QUANTITIES) {
            grid.draw_panel(area, quantity)?;
        }
        Ok(())
    })
}

/// A drawing step of a heat map.
type Drawn = Result<(), Box<dyn std::error::Error + Send + Sync>>;

/// A heat map's chart: cell `(ix, iy)` spans `ix..ix + 1` and `iy..iy + 1`.
type HeatChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A heat map's grid: the two parameters and their values, the rows, and each cell's row (the
/// first row with the cell's values).
struct Grid<'a> {
    kx: &'a str,
    xs: &'a [f64],
    ky: &'a str,
    ys: &'a [f64],
    rows: &'a [&'a CaseRow],
    cells: BTreeMap<(u64, u64), &'a CaseRow>,
}

impl<'a> Grid<'a> {
    fn new(
        (kx, xs): (&'a str, &'a [f64]),
        (ky, ys): (&'a str, &'a [f64]),
        rows: &'a [&'a CaseRow],
    ) -> Self {
        let mut cells: BTreeMap<(u64, u64), &CaseRow> = BTreeMap::new();
        for r in rows {
            if let (Some(x), Some(y)) = (r.params.get(kx), r.params.get(ky)) {
                cells.entry((x.to_bits(), y.to_bits())).or_insert(r);
            }
        }
        Grid {
            kx,
            xs,
            ky,
            ys,
            rows,
            cells,
        }
    }

    fn cell(&self, ix: usize, iy: usize) -> Option<&'a CaseRow> {
        self.cells
            .get(&(self.xs[ix].to_bits(), self.ys[iy].to_bits()))
            .copied()
    }

    /// One quantity's panel: the caption with the balanced cases' range, the axes, the cells.
    fn draw_panel(&self, area: &DrawingArea<BitMapBackend, Shift>, (label, q): Quantity) -> Drawn {
        let (xs, ys) = (self.xs, self.ys);
        let vals: Vec<f64> = self
            .rows
            .iter()
            .filter(|r| r.outcome == Outcome::Balanced)
            .filter_map(|r| q(r))
            .filter(|v| v.is_finite())
            .collect();
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("{label}: {} … {}", short(lo), short(hi)),
                font(15.0),
            )
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..xs.len() as f64, 0.0..ys.len() as f64)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(xs.len())
            .y_labels(ys.len())
            .x_label_formatter(&|v| {
                xs.get(v.floor() as usize)
                    .map(|x| short(*x))
                    .unwrap_or_default()
            })
            .y_label_formatter(&|v| {
                ys.get(v.floor() as usize)
                    .map(|y| short(*y))
                    .unwrap_or_default()
            })
            .x_desc(self.kx)
            .y_desc(self.ky)
            .label_style(font(11.0))
            .draw()?;
        self.draw_cells(&mut chart, q, (lo, hi))
    }

    /// Every cell coloured by `q` over `lo..=hi` (grey if not balanced), labelled with its value
    /// when the grid has at most 144 cells.
    fn draw_cells(
        &self,
        chart: &mut HeatChart,
        q: fn(&CaseRow) -> Option<f64>,
        (lo, hi): (f64, f64),
    ) -> Drawn {
        let (xs, ys) = (self.xs, self.ys);
        for ix in 0..xs.len() {
            for iy in 0..ys.len() {
                let r = self.cell(ix, iy);
                let v = r.and_then(&q).filter(|v| v.is_finite());
                let balanced = r.is_some_and(|r| r.outcome == Outcome::Balanced);
                let color = match v {
                    Some(v) if balanced => {
                        viridis(if hi > lo { (v - lo) / (hi - lo) } else { 0.5 })
                    }
                    _ => RGBColor(190, 190, 190),
                };
                let (x0, y0) = (ix as f64, iy as f64);
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x0 + 1.0, y0 + 1.0)],
                    color.filled(),
                )))?;
                if xs.len() * ys.len() <= 144 {
                    if let Some(v) = v {
                        chart.draw_series(std::iter::once(Text::new(
                            short(v),
                            (x0 + 0.08, y0 + 0.62),
                            font(9.0).color(&WHITE),
                        )))?;
                    }
                }
            }
        }
        Ok(())
    }
}
