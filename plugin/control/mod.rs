//! Balance control for the tail motor, shared by the planar model and the 3D simulation.
//!
//! The law is the paper's PD on the body with gravity and mass compensation (a computed-torque
//! law): it makes `θ̈1 = α_in` exactly, for any tail, because the body only feels the motor's
//! reaction (`Jb θ̈1 = τg,1 − τ_motor`). A geared motor rotor adds a reaction of its own,
//! which the law cancels too ([`GearedRotorLaw`]).
//!
//! | quantity | formula | unit |
//! | --- | --- | --- |
//! | commanded acceleration | `α_in = Kp (θd − θ1) + Kd (ωd − ω1)` | rad/s² |
//! | motor torque | `τ_motor = τg,1(θ1) − Jb α_in` | N·m |
//! | torque limit (optional) | `\|τ\| ≤ τ_max` | N·m |
//! | speed limit (optional) | no torque that speeds the shaft up once `\|ω2\| ≥ ω_max` | rad/s |
//! | DC motor (optional) | `k (−V − k ω2)/R ≤ τ ≤ k (V − k ω2)/R`, `\|τ\| ≤ k i_max` ([`DcLimit`]) | N·m |
//!
//! Nothing here knows an engine: the caller passes the body's angle and rate (from the planar
//! state, or from an IMU-like reading of a rapier body) and the model constants.

pub mod two_axis;
use crate::aero::RotaryDrag;
use crate::planar::{EquationSet, GearedRotor, RobotParams, TailKind};
pub use two_axis::{Compensation, TwoAxisController, TwoAxisModel, TwoAxisReading};

/// PD gains.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PdGains {
    /// Proportional gain `Kp`, 1/s².
    pub kp: f64,
    /// Derivative gain `Kd`, 1/s.
    pub kd: f64,
}

/// Optional motor limits (an extension: the paper's motors are ideal).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MotorLimits {
    /// Peak torque, N·m. `None`: unlimited (default).
    pub max_torque_nm: Option<f64>,
    /// Peak shaft speed `|ω2|`, rad/s. `None`: unlimited (default).
    pub max_speed_rad_s: Option<f64>,
    /// A DC motor's torque-speed envelope at its supply voltage and current limit. `None`
    /// (default): no envelope.
    pub dc: Option<DcLimit>,
}

/// The torque a DC motor can give at a shaft speed, seen at the output shaft (after any gear:
/// `k = N k_t`): with `V = R i + k ω2` and `τ = k i`, a supply of `±V` and a current limit `i_max`
/// bound the torque to `max(−k i_max, k (−V − k ω2)/R) ≤ τ ≤ min(k i_max, k (V − k ω2)/R)`.
/// The speed limit is the no-load speed `V/k`; the stall torque `k V / R` (or `k i_max`, the lower).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DcLimit {
    /// Torque constant at the output, `k = N k_t` (= the back-EMF constant in SI), N·m/A.
    pub torque_constant_nm_a: f64,
    /// Terminal resistance `R`, Ω.
    pub resistance_ohm: f64,
    /// Supply voltage `V`, V.
    pub voltage_v: f64,
    /// Current limit `i_max` (the driver's or the motor's peak), A.
    pub max_current_a: f64,
}

impl DcLimit {
    /// The torques the motor can give at output speed `omega` (rad/s), `(lowest, highest)`, N·m.
    #[inline]
    pub fn torque_range(&self, omega: f64) -> (f64, f64) {
        let k = self.torque_constant_nm_a;
        let cap = k * self.max_current_a;
        let back_emf = k * omega;
        let hi = (k * (self.voltage_v - back_emf) / self.resistance_ohm).min(cap);
        let lo = (k * (-self.voltage_v - back_emf) / self.resistance_ohm).max(-cap);
        (lo, hi)
    }

    /// The current for a torque, A: `i = τ / k`.
    #[inline]
    pub fn current_a(&self, torque_nm: f64) -> f64 {
        torque_nm / self.torque_constant_nm_a
    }

    /// The copper loss for a torque, W: `i² R`.
    #[inline]
    pub fn copper_loss_w(&self, torque_nm: f64) -> f64 {
        let i = self.current_a(torque_nm);
        i * i * self.resistance_ohm
    }

    /// Stall torque at the supply voltage, limited by the current, N·m.
    pub fn stall_torque_nm(&self) -> f64 {
        (self.torque_constant_nm_a * self.voltage_v / self.resistance_ohm)
            .min(self.torque_constant_nm_a * self.max_current_a)
    }

    /// No-load speed at the supply voltage, rad/s: `V / k`.
    pub fn no_load_speed_rad_s(&self) -> f64 {
        self.voltage_v / self.torque_constant_nm_a
    }
}

impl MotorLimits {
    /// Applies the limits to a commanded torque `tau` (N·m) at shaft speed `motor_speed` (rad/s).
    #[inline]
    pub fn apply(&self, tau: f64, motor_speed: f64) -> f64 {
        let mut tau = tau;
        if let Some(max) = self.max_torque_nm {
            tau = tau.clamp(-max, max);
        }
        if let Some(max) = self.max_speed_rad_s {
            if motor_speed.abs() >= max && tau * motor_speed > 0.0 {
                tau = 0.0;
            }
        }
        if let Some(dc) = &self.dc {
            let (lo, hi) = dc.torque_range(motor_speed);
            // So far past no-load that even the supply's voltage along the spin (`+V` turning
            // forwards, `−V` backwards) drives more than `i_max` against it (lo > hi), the
            // current is no longer the driver's to limit: the motor gives what that voltage
            // gives, the same both ways.
            tau = if lo <= hi {
                tau.clamp(lo, hi)
            } else if motor_speed > 0.0 {
                hi
            } else {
                lo
            };
        }
        tau
    }
}

/// What the controller measures: the body's pitch and rate and the motor shaft speed.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BodyReading {
    /// Leg angle from hanging, rad (upright = π).
    pub theta1: f64,
    /// Leg angular velocity, rad/s.
    pub omega1: f64,
    /// Motor shaft speed `ω2`, rad/s (used by the speed limit, and with `ω1` for the tail's
    /// drag by a geared rotor's law).
    pub motor_speed: f64,
}

/// The model constants the computed-torque law needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlModel {
    /// `Jb`, kg·m².
    pub body_inertia_kg_m2: f64,
    /// `G` of `τg,1 = ∓G sin θ1`, N·m.
    pub gravity_coefficient_nm: f64,
    /// Which sign convention of gravity the model uses.
    pub equations: EquationSet,
    /// A motor rotor behind a gear, whose own reaction on the body the law cancels (`None`:
    /// none, or direct drive, where the body feels `−τ` alone).
    pub geared_rotor: Option<GearedRotorLaw>,
}

/// What the law needs to know of a geared rotor (see [`GearedRotor`]): the body feels
/// `−τ + (N − 1) I ψ̈`, and `ψ̈` depends on the tail's acceleration, hence on its inertia
/// and drag. Solving the two rows of the mass matrix for `θ̈1 = α_in` gives
/// `τ = [D (τg − Jb' α_in) + c² α_in − c τ_aero(φ̇)] / (D − c)`, with `Jb' = Jb + (N−1)² I`,
/// `D = It + N² I`, `c = N (N−1) I` (`τ = τg − Jb α_in` when `N = 1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearedRotorLaw {
    /// The rotor.
    pub rotor: GearedRotor,
    /// `D = It + N² I`, the tail's spin inertia with the body held, kg·m².
    pub tail_spin_inertia_kg_m2: f64,
    /// The tail's drag `τ_aero(φ̇)`.
    pub drag: RotaryDrag,
}

impl GearedRotorLaw {
    /// The law's torque for the gravity torque `tau_g`, body inertia `jb`, commanded
    /// acceleration `alpha` and tail speed `tail_speed`, N·m.
    #[inline]
    pub fn motor_torque(&self, tau_g: f64, jb: f64, alpha: f64, tail_speed: f64) -> f64 {
        let (d, c) = (self.tail_spin_inertia_kg_m2, self.rotor.coupling_kg_m2());
        let jb = jb + self.rotor.body_inertia_kg_m2();
        (d * (tau_g - jb * alpha) + c * c * alpha - c * self.drag.torque(tail_speed)) / (d - c)
    }
}

impl ControlModel {
    /// The constants of a robot (built from the masses of the tail being used).
    pub fn of(params: &RobotParams) -> Self {
        let t = &params.tail;
        let geared = params.equations == EquationSet::Corrected
            && t.kind != TailKind::Aerotail
            && t.geared_rotor.is_coupled();
        Self {
            body_inertia_kg_m2: params.body_inertia_kg_m2(),
            gravity_coefficient_nm: params.gravity_coefficient_nm(),
            equations: params.equations,
            geared_rotor: geared.then(|| GearedRotorLaw {
                rotor: t.geared_rotor,
                tail_spin_inertia_kg_m2: params.tail_inertia_kg_m2(),
                drag: t.drag,
            }),
        }
    }

    /// The model's gravity torque for `sin θ1`, N·m.
    #[inline]
    pub fn gravity_torque_nm(&self, sin_theta1: f64) -> f64 {
        let g = self.gravity_coefficient_nm * sin_theta1;
        match self.equations {
            EquationSet::Corrected => -g,
            EquationSet::AsPrinted => g,
        }
    }
}

/// The computed-torque PD balance law of the paper (eq. 14 and Fig. 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BalanceController {
    /// Gains.
    pub gains: PdGains,
    /// Target angle `θd`, rad. Default π (upright).
    pub target_rad: f64,
    /// Target rate `ωd`, rad/s. Default 0.
    pub target_rate_rad_s: f64,
    /// Motor limits. Default none.
    pub limits: MotorLimits,
    /// Model constants.
    pub model: ControlModel,
}

impl BalanceController {
    /// Upright target, no limits.
    pub fn new(gains: PdGains, model: ControlModel) -> Self {
        Self {
            gains,
            target_rad: std::f64::consts::PI,
            target_rate_rad_s: 0.0,
            limits: MotorLimits::default(),
            model,
        }
    }

    /// `α_in = Kp (θd − θ1) + Kd (ωd − ω1)`, rad/s².
    #[inline]
    pub fn commanded_acceleration(&self, r: &BodyReading) -> f64 {
        self.gains.kp * (self.target_rad - r.theta1)
            + self.gains.kd * (self.target_rate_rad_s - r.omega1)
    }

    /// The motor torque on the tail, N·m (its reaction `−τ` acts on the body).
    #[inline]
    pub fn motor_torque(&self, r: &BodyReading) -> f64 {
        self.motor_torque_with_sin(r, r.theta1.sin())
    }

    /// [`Self::motor_torque`] with `sin θ1` already computed (the planar engine shares it with its dynamics).
    #[inline]
    pub fn motor_torque_with_sin(&self, r: &BodyReading, sin_theta1: f64) -> f64 {
        let (tau_g, alpha) = (
            self.model.gravity_torque_nm(sin_theta1),
            self.commanded_acceleration(r),
        );
        let tau = match &self.model.geared_rotor {
            None => tau_g - self.model.body_inertia_kg_m2 * alpha,
            Some(g) => g.motor_torque(
                tau_g,
                self.model.body_inertia_kg_m2,
                alpha,
                r.motor_speed + r.omega1,
            ),
        };
        self.limits.apply(tau, r.motor_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_limit_clamps_and_speed_limit_cuts_acceleration_only() {
        let l = MotorLimits {
            max_torque_nm: Some(0.01),
            max_speed_rad_s: Some(100.0),
            dc: None,
        };
        assert_eq!(l.apply(0.05, 0.0), 0.01);
        assert_eq!(l.apply(-0.05, 0.0), -0.01);
        assert_eq!(l.apply(0.005, 150.0), 0.0);
        assert_eq!(l.apply(-0.005, 150.0), -0.005);
    }

    #[test]
    fn a_dc_motor_gives_its_stall_torque_at_rest_and_none_at_no_load_speed() {
        // k = 0.01 N·m/A, R = 2 Ω, 10 V, 3 A: stall 0.05 N·m by voltage, capped at 0.03 by current.
        let dc = DcLimit {
            torque_constant_nm_a: 0.01,
            resistance_ohm: 2.0,
            voltage_v: 10.0,
            max_current_a: 3.0,
        };
        let l = MotorLimits {
            dc: Some(dc),
            ..Default::default()
        };
        assert_eq!(dc.no_load_speed_rad_s(), 1000.0);
        assert!((dc.stall_torque_nm() - 0.03).abs() < 1e-15);
        assert!((l.apply(1.0, 0.0) - 0.03).abs() < 1e-15);
        assert!((l.apply(-1.0, 0.0) + 0.03).abs() < 1e-15);
        // Half the no-load speed: the voltage line gives k (V − k ω)/R = 0.025 N·m forward,
        // and braking is current-capped.
        assert!((l.apply(1.0, 500.0) - 0.025).abs() < 1e-15);
        assert!((l.apply(-1.0, 500.0) + 0.03).abs() < 1e-15);
        // At no-load speed it cannot push the shaft faster, only brake.
        assert!(l.apply(1.0, 1000.0).abs() < 1e-15);
        assert!(l.apply(1.0, 1500.0) < 0.0);
        // Past no-load by 2.5 times, even `+V` drives 7.5 A backwards (beyond the 3 A cap): the
        // motor gives its −0.075 N·m whatever is asked, and turning backwards the same mirrored.
        for ask in [-1.0, 0.0, 1.0] {
            assert!((l.apply(ask, 2500.0) + 0.075).abs() < 1e-15);
            assert!((l.apply(ask, -2500.0) - 0.075).abs() < 1e-15);
        }
        for w in [-2500.0, -1500.0, -500.0, 0.0, 500.0, 1500.0, 2500.0] {
            for ask in [-1.0, -0.01, 0.0, 0.02, 1.0] {
                assert_eq!(l.apply(ask, w), -l.apply(-ask, -w), "{ask} at {w}");
            }
        }
        // i²R of 0.02 N·m: (2 A)² × 2 Ω.
        assert!((dc.copper_loss_w(0.02) - 8.0).abs() < 1e-12);
    }
}
