//! Balance control for the tail motor, shared by the planar model and the 3D simulation.
//!
//! The law is the paper's PD on the body with gravity and mass compensation (a computed-torque
//! law): it makes `θ̈1 = α_in` exactly, for any tail, because the body only feels the motor's
//! reaction (`Jb θ̈1 = τg,1 − τ_motor`).
//!
//! | quantity | formula | unit |
//! | --- | --- | --- |
//! | commanded acceleration | `α_in = Kp (θd − θ1) + Kd (ωd − ω1)` | rad/s² |
//! | motor torque | `τ_motor = τg,1(θ1) − Jb α_in` | N·m |
//! | torque limit (optional) | `\|τ\| ≤ τ_max` | N·m |
//! | speed limit (optional) | no torque that speeds the shaft up once `\|ω2\| ≥ ω_max` | rad/s |
//!
//! Nothing here knows an engine: the caller passes the body's angle and rate (from the planar
//! state, or from an IMU-like reading of a rapier body) and the model constants.

pub mod two_axis;
use crate::planar::{EquationSet, RobotParams};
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
    /// Motor shaft speed `ω2`, rad/s (used by the speed limit only).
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
}

impl ControlModel {
    /// The constants of a robot (built from the masses of the tail being used).
    pub fn of(params: &RobotParams) -> Self {
        Self {
            body_inertia_kg_m2: params.body_inertia_kg_m2(),
            gravity_coefficient_nm: params.gravity_coefficient_nm(),
            equations: params.equations,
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
        let tau = self.model.gravity_torque_nm(sin_theta1)
            - self.model.body_inertia_kg_m2 * self.commanded_acceleration(r);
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
        };
        assert_eq!(l.apply(0.05, 0.0), 0.01);
        assert_eq!(l.apply(-0.05, 0.0), -0.01);
        assert_eq!(l.apply(0.005, 150.0), 0.0);
        assert_eq!(l.apply(-0.005, 150.0), -0.005);
    }
}
