//! Two engines on one scene: θ1 differences and both runs' metrics (compare.json).

use super::Metrics;
use aerotail::planar::Sample;
use serde::Serialize;

/// `compare.json`: how far the second run's body angle strays from the first's, and both metrics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// RMS of `θ1,rapier − θ1,planar` over the rapier run's samples, degrees.
    pub rms_theta1_deg: f64,
    /// Largest `|θ1,rapier − θ1,planar|`, degrees.
    pub max_abs_theta1_deg: f64,
    /// The planar run's metrics.
    pub planar: Metrics,
    /// The rapier run's metrics.
    pub rapier: Metrics,
    /// Relative differences `(rapier − planar)/planar` of the peak torque, peak speeds and energies.
    pub relative_difference: RelativeDifference,
}

/// Relative differences of the headline metrics, `(rapier − planar) / |planar|` (dimensionless).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RelativeDifference {
    /// Peak motor torque.
    pub peak_torque: f64,
    /// Peak motor shaft speed.
    pub peak_speed: f64,
    /// Peak tail speed.
    pub peak_tail_speed: f64,
    /// `∫|τω2|dt`.
    pub energy_abs: f64,
    /// `∫τω2 dt`.
    pub energy_signed: f64,
}

/// Linear interpolation of a sampled quantity at time `t` (samples sorted by time; clamped at the ends).
pub fn interpolate(samples: &[Sample], t: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    match samples.binary_search_by(|s| s.t.total_cmp(&t)) {
        Ok(i) => f(&samples[i]),
        Err(0) => samples.first().map(&f).unwrap_or(f64::NAN),
        Err(i) if i >= samples.len() => samples.last().map(&f).unwrap_or(f64::NAN),
        Err(i) => {
            let (a, b) = (&samples[i - 1], &samples[i]);
            let w = (t - a.t) / (b.t - a.t);
            f(a) + w * (f(b) - f(a))
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        if a == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        (a - b) / b.abs()
    }
}

impl Comparison {
    /// Compares `rapier` against `planar` (either may have any step; planar is interpolated).
    /// `None` if either run is empty.
    pub fn of(planar: &[Sample], rapier: &[Sample]) -> Option<Self> {
        let p = Metrics::of(planar)?;
        let r = Metrics::of(rapier)?;
        let mut sq = 0.0;
        let mut worst: f64 = 0.0;
        for s in rapier {
            let d = (s.theta1 - interpolate(planar, s.t, |x| x.theta1)).to_degrees();
            sq += d * d;
            worst = worst.max(d.abs());
        }
        Some(Self {
            rms_theta1_deg: (sq / rapier.len() as f64).sqrt(),
            max_abs_theta1_deg: worst,
            relative_difference: RelativeDifference {
                peak_torque: rel(r.peak_torque_nm, p.peak_torque_nm),
                peak_speed: rel(r.peak_speed_rad_s, p.peak_speed_rad_s),
                peak_tail_speed: rel(r.peak_tail_speed_rad_s, p.peak_tail_speed_rad_s),
                energy_abs: rel(r.energy_abs_j, p.energy_abs_j),
                energy_signed: rel(r.energy_signed_j, p.energy_signed_j),
            },
            planar: p,
            rapier: r,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(t: f64, theta1: f64) -> Sample {
        Sample {
            t,
            theta1,
            ..Default::default()
        }
    }

    #[test]
    fn interpolation_and_rms_of_a_constant_offset() {
        let planar: Vec<_> = (0..=10)
            .map(|i| s(i as f64 * 0.1, i as f64 * 0.01))
            .collect();
        let off = 0.5f64.to_radians();
        let rapier: Vec<_> = (0..=20)
            .map(|i| s(i as f64 * 0.05, i as f64 * 0.005 + off))
            .collect();
        assert!((interpolate(&planar, 0.05, |x| x.theta1) - 0.005).abs() < 1e-12);
        let c = Comparison::of(&planar, &rapier).unwrap();
        assert!((c.rms_theta1_deg - 0.5).abs() < 1e-9 && (c.max_abs_theta1_deg - 0.5).abs() < 1e-9);
    }
}
