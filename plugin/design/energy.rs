//! The energy a run asks of its motor, as three drivers would count it.

use crate::control::DcLimit;
use crate::planar::Sample;

/// A run's energy on a DC motor, J: the paper's mechanical work and the supply's draw for
/// a driver that cannot regenerate and for one that can.
///
/// The supply delivers `V_t i = τ ω2 + i² R` (`i = τ/k`); with a gear every figure is at the
/// output, `τ` the output torque, `ω2` the output shaft's speed relative to the body and
/// `k = N k_t` ([`DcLimit`]), which is the motor side's `(τ/N)(N ω2)` and `(τ/N)/k_t` exactly
/// (an ideal gear). While the motor brakes (`τ ω2 < 0`) that power may be negative: a
/// driver that regenerates returns it to the supply, one that does not burns it.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RunEnergy {
    /// The paper's mechanical work `∫ |τ ω2| dt` (the run's own accumulation), J.
    pub mechanical_j: f64,
    /// The copper loss `∫ (τ/k)² R dt`, J.
    pub copper_j: f64,
    /// The draw without regeneration `∫ max(0, τ ω2 + (τ/k)² R) dt`, J (≥ 0).
    pub electrical_j: f64,
    /// The draw with a regenerating driver `∫ (τ ω2 + (τ/k)² R) dt`, J (negative when the run
    /// gives back more than it took).
    pub electrical_regen_j: f64,
}

/// The supply power at one sample, W: `τ ω2 + (τ/k)² R` (`τ ω2` alone without a motor model:
/// an ideal torque source, lossless).
#[inline]
pub fn supply_power_w(dc: Option<&DcLimit>, torque_nm: f64, omega2_rad_s: f64) -> f64 {
    torque_nm * omega2_rad_s + dc.map_or(0.0, |m| m.copper_loss_w(torque_nm))
}

/// A run's [`RunEnergy`] from its samples: trapezoids over the recorded steps of the copper
/// loss, of the supply power `p = τ ω2 + (τ/k)² R` and of `max(0, p)` (clipped at each sample);
/// the mechanical work is the last sample's `energy_abs`. `dc: None`: an ideal torque source
/// (no copper loss).
pub fn run_energy(dc: Option<&DcLimit>, run: &[Sample]) -> RunEnergy {
    let mut e = RunEnergy {
        mechanical_j: run.last().map_or(0.0, |s| s.energy_abs),
        ..Default::default()
    };
    let copper = |s: &Sample| dc.map_or(0.0, |m| m.copper_loss_w(s.tau_motor));
    let power = |s: &Sample| supply_power_w(dc, s.tau_motor, s.omega2);
    for w in run.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let h = 0.5 * (b.t - a.t);
        e.copper_j += h * (copper(a) + copper(b));
        e.electrical_regen_j += h * (power(a) + power(b));
        e.electrical_j += h * (power(a).max(0.0) + power(b).max(0.0));
    }
    e
}
