//! Tick labels: as few decimals as the ticks need.

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;

/// Tick labels with as few decimals as the ticks need (scientific for very large/small values).
pub(super) struct TickFormat {
    scientific: bool,
    precision: usize,
    /// Values below this magnitude print as 0 (avoids "-0.00" and "1e-17").
    zero: f64,
    /// The labels of the key points plotters will use (for measuring).
    pub(super) labels: Vec<String>,
}

impl TickFormat {
    pub(super) fn new(lo: f64, hi: f64, hint: usize) -> Self {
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

    pub(super) fn format(&self, v: f64) -> String {
        let v = if v.abs() < self.zero { 0.0 } else { v };
        if self.scientific && v != 0.0 {
            format!("{:.*e}", self.precision, v)
        } else {
            format!("{:.*}", self.precision, v)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
