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

/// A run's [`RunEnergy`] accumulated step by step, for a runner that holds each torque over
/// its step: trapezoids on the powers at the step's two ends (`|τ ω2|`, the copper loss, the
/// supply power `p` and `max(0, p)`, each clipped at the ends). The 3D runners and
/// [`run_energy`] share it, so every run counts the three figures one way.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyMeter {
    dc: Option<DcLimit>,
    energy: RunEnergy,
    signed_j: f64,
}

impl EnergyMeter {
    /// A meter at zero for a motor with envelope `dc` (`None`: an ideal torque source, no
    /// copper loss).
    pub fn new(dc: Option<DcLimit>) -> Self {
        Self {
            dc,
            ..Default::default()
        }
    }

    /// Adds a step of `dt` s from torque `tau_a` at speed `omega2_a` to `tau_b` at `omega2_b`
    /// (N·m, rad/s).
    #[inline]
    pub fn add(&mut self, (tau_a, omega2_a): (f64, f64), (tau_b, omega2_b): (f64, f64), dt: f64) {
        let dc = self.dc.as_ref();
        let h = 0.5 * dt;
        let copper = |tau: f64| dc.map_or(0.0, |m| m.copper_loss_w(tau));
        let (pa, pb) = (
            supply_power_w(dc, tau_a, omega2_a),
            supply_power_w(dc, tau_b, omega2_b),
        );
        let e = &mut self.energy;
        e.mechanical_j += h * ((tau_a * omega2_a).abs() + (tau_b * omega2_b).abs());
        e.copper_j += h * (copper(tau_a) + copper(tau_b));
        e.electrical_regen_j += h * (pa + pb);
        e.electrical_j += h * (pa.max(0.0) + pb.max(0.0));
        self.signed_j += h * (tau_a * omega2_a + tau_b * omega2_b);
    }

    /// The three figures so far.
    pub fn energy(&self) -> RunEnergy {
        self.energy
    }

    /// The mechanical work `∫ |τ ω2| dt` of several motors so far, J (what a runner's energy
    /// check counts as supplied).
    pub fn mechanical_sum(meters: &[EnergyMeter]) -> f64 {
        meters.iter().map(|m| m.energy.mechanical_j).sum()
    }

    /// The signed work `∫ τ ω2 dt` so far, J.
    pub fn signed_j(&self) -> f64 {
        self.signed_j
    }
}

/// A run's [`RunEnergy`] from its samples: [`EnergyMeter`] over the recorded steps, at each
/// sample's torque and speed; the mechanical work is the last sample's `energy_abs` (the run's
/// own accumulation). `dc: None`: an ideal torque source (no copper loss).
pub fn run_energy(dc: Option<&DcLimit>, run: &[Sample]) -> RunEnergy {
    let mut meter = EnergyMeter::new(dc.copied());
    for w in run.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        meter.add((a.tau_motor, a.omega2), (b.tau_motor, b.omega2), b.t - a.t);
    }
    RunEnergy {
        mechanical_j: run.last().map_or(0.0, |s| s.energy_abs),
        ..meter.energy()
    }
}
