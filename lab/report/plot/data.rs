//! Data handling before drawing: finite runs, decimation (per bucket and per pixel column) and
//! axis ranges.

/// Coordinates beyond this magnitude are treated like non-finite ones (skipped).
const MAX_ABS_COORD: f64 = 1e300;

/// Per group of consecutive points in the same pixel column (as mapped by `to_px`), keep only the
/// first, highest, lowest and last, dropping repeats of a pixel: M4 decimation at screen
/// resolution. A 1 px line through the result looks the same as through all points.
pub(super) fn thin_to_pixels(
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

/// Split `points` into maximal runs of usable (finite, not huge) points.
pub(super) fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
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
pub(super) fn decimate(runs: Vec<Vec<(f64, f64)>>, max: usize) -> Vec<Vec<(f64, f64)>> {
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

/// `bounds` grown to include `v`.
pub(super) fn extend(bounds: Option<(f64, f64)>, v: f64) -> (f64, f64) {
    match bounds {
        None => (v, v),
        Some((lo, hi)) => (lo.min(v), hi.max(v)),
    }
}

/// Axis range from data bounds: 5 % margin; never empty or degenerate.
pub(super) fn axis_range(bounds: Option<(f64, f64)>) -> (f64, f64) {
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

#[cfg(test)]
mod tests {
    use super::super::MAX_DRAWN_POINTS;
    use super::*;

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
}
