//! Metrics of a balancing run (the METRICS object of summary.json).

use aerotail::planar::Sample;
use std::f64::consts::PI;

/// The settle band, degrees: the paper's ±1° around upright. A run has settled when its tilt
/// from upright (`θ1 − π` on the planar model, the 3D body's tilt in the two-axis study and
/// `aerotail balance`) stays within ±this band to the end; its settle time is its last exit
/// from the band, and it counts as balanced when it ends inside it (and did not fall). Every
/// lab judgement of "settled" or "balanced" uses this one band: [`Metrics`], the sweep's rows,
/// the design search, the two-axis study and the balance runs.
pub const SETTLE_BAND_DEG: f64 = 1.0;

/// What a run is judged by. SI units; degrees only where the name says so.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Largest `|τ_motor|`, N·m.
    pub peak_torque_nm: f64,
    /// Largest motor shaft speed `|ω2|`, rad/s.
    pub peak_speed_rad_s: f64,
    /// Largest tail speed `|φ̇|`, rad/s.
    pub peak_tail_speed_rad_s: f64,
    /// `∫ |τ ω2| dt` (a motor without regeneration), J.
    pub energy_abs_j: f64,
    /// `∫ τ ω2 dt`, J.
    pub energy_signed_j: f64,
    /// Time of the last exit from ±1° around upright, s; `null` if still outside at the end.
    pub settle_time_s: Option<f64>,
    /// Signed extremes (degrees from upright) of each swing past upright that leaves ±1°.
    pub overshoots_deg: Vec<f64>,
    /// `θ1 − π` at the end, degrees.
    pub final_error_deg: f64,
}

impl Metrics {
    /// The metrics of a recorded run (every step recorded). `None` for an empty run.
    pub fn of(run: &[Sample]) -> Option<Self> {
        let last = run.last()?;
        let err_deg = |s: &Sample| (s.theta1 - PI).to_degrees();
        let mut m = Metrics {
            peak_torque_nm: 0.0,
            peak_speed_rad_s: 0.0,
            peak_tail_speed_rad_s: 0.0,
            energy_abs_j: last.energy_abs,
            energy_signed_j: last.energy_signed,
            settle_time_s: Some(0.0),
            overshoots_deg: Vec::new(),
            final_error_deg: err_deg(last),
        };
        let mut side = err_deg(&run[0]).signum();
        let mut lobe: Option<f64> = None;
        for (i, s) in run.iter().enumerate() {
            m.peak_torque_nm = m.peak_torque_nm.max(s.tau_motor.abs());
            m.peak_speed_rad_s = m.peak_speed_rad_s.max(s.omega2.abs());
            m.peak_tail_speed_rad_s = m.peak_tail_speed_rad_s.max(s.tail_speed.abs());
            let e = err_deg(s);
            if e.abs() > SETTLE_BAND_DEG {
                m.settle_time_s = run.get(i + 1).map(|n| n.t);
            }
            // Overshoots: the extreme of each lobe after the first crossing of upright.
            if e != 0.0 && e.signum() != side {
                if let Some(x) = lobe.take() {
                    if x.abs() > SETTLE_BAND_DEG {
                        m.overshoots_deg.push(x);
                    }
                }
                side = e.signum();
                lobe = Some(e);
            } else if let Some(x) = lobe.as_mut() {
                if e.abs() > x.abs() {
                    *x = e;
                }
            }
        }
        if let Some(x) = lobe {
            if x.abs() > SETTLE_BAND_DEG {
                m.overshoots_deg.push(x);
            }
        }
        Some(m)
    }
}

/// Where a motor could not give what the balance law asked.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Saturation {
    /// The first step it fell short, s.
    pub first_s: f64,
    /// How long it fell short in all, s.
    pub duration_s: f64,
    /// The largest shortfall `|τ_law − τ_motor|`, N·m.
    pub max_shortfall_nm: f64,
    /// When the largest shortfall was, s.
    pub max_shortfall_at_s: f64,
}

/// The saturation of a run (every step recorded) against `free`, the law without limits: the
/// steps whose torque differs from what `free` asks at their state; `None` when there are none.
pub fn saturation(
    run: &[Sample],
    free: &aerotail::control::BalanceController,
) -> Option<Saturation> {
    saturation_shared(run, free, 1.0)
}

/// [`saturation`] of a run in the units of a tail whose torque on the law's axis is `share`
/// times its own (a tail off a line of feet, [`aerotail::robots::balance::TailShare`]): the
/// tail is asked `free`'s torque over the share.
pub fn saturation_shared(
    run: &[Sample],
    free: &aerotail::control::BalanceController,
    share: f64,
) -> Option<Saturation> {
    let mut sat = None;
    for w in run.windows(2) {
        let (s, next) = (&w[0], &w[1]);
        // The law reads the twin's motor speed (the tail's over the share): a geared rotor's
        // law uses it for the tail's drag.
        let asked = free.motor_torque(&aerotail::control::BodyReading {
            theta1: s.theta1,
            omega1: s.omega1,
            motor_speed: s.omega2 / share,
        }) / share;
        Saturation::note(&mut sat, s.t, next.t - s.t, asked, s.tau_motor);
    }
    sat
}

impl Saturation {
    /// Adds a step at `t` of length `dt` whose motor gave `given` where the law asked `asked`
    /// (N·m) to `sat`, when it fell short (beyond rounding: 1e-9 N·m and 1e-6 of the ask).
    pub fn note(sat: &mut Option<Saturation>, t: f64, dt: f64, asked: f64, given: f64) {
        let short = (asked - given).abs();
        if short <= 1e-9 + 1e-6 * asked.abs() {
            return;
        }
        let x = sat.get_or_insert(Saturation {
            first_s: t,
            duration_s: 0.0,
            max_shortfall_nm: 0.0,
            max_shortfall_at_s: t,
        });
        x.duration_s += dt;
        if short > x.max_shortfall_nm {
            x.max_shortfall_nm = short;
            x.max_shortfall_at_s = t;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, err_deg: f64) -> Sample {
        Sample {
            t,
            theta1: PI + err_deg.to_radians(),
            ..Default::default()
        }
    }

    #[test]
    fn overshoots_and_settling_of_a_damped_swing() {
        // −90° → +15° → −2.5° → +0.4°: two overshoots beyond ±1°, settled after the third lobe starts.
        let errs = [-90.0, -30.0, 0.5, 15.0, 3.0, -2.5, -0.8, 0.4, 0.2];
        let run: Vec<_> = errs
            .iter()
            .enumerate()
            .map(|(i, &e)| sample(i as f64, e))
            .collect();
        let m = Metrics::of(&run).unwrap();
        assert_eq!(m.overshoots_deg.len(), 2);
        assert!(
            (m.overshoots_deg[0] - 15.0).abs() < 1e-9 && (m.overshoots_deg[1] + 2.5).abs() < 1e-9
        );
        assert_eq!(m.settle_time_s, Some(6.0));
        assert!((m.final_error_deg - 0.2).abs() < 1e-9);
    }

    #[test]
    fn unsettled_run_has_no_settle_time() {
        let run = [sample(0.0, -90.0), sample(1.0, -45.0)];
        assert_eq!(Metrics::of(&run).unwrap().settle_time_s, None);
    }
}
