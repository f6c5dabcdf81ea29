//! Physical tails and motors: what a tail weighs and how it turns from its geometry and
//! materials, and what a DC motor can give and what it costs in electrical energy (the supply's
//! draw, without and with regeneration: [`run_energy`]).
//!
//! Everything here is a formula (no engine). A design becomes the planar model's
//! [`TailParams`](crate::planar::TailParams) ([`AeroTailDesign::tail_params`],
//! [`WheelDesign::tail_params`]) and the motor's torque-speed envelope
//! [`DcLimit`](crate::control::DcLimit) ([`DcMotor::limit`]), so the planar model, the balance law
//! and the 3D robots use them unchanged.
//!
//! | quantity | formula |
//! | --- | --- |
//! | tube rod, per metre | `λ = ρ π (d² − (d − 2w)²)/4` |
//! | rod of half length `l` | `m = 2 l λ`, `I = m l²/3` about its centre |
//! | inducer plate (span `s` along the rod to the tip, width `a = A/s`) | `m = σ A` (`σ = ρ t`), `I = σ a (l³ − (l − s)³)/3` |
//! | drag of both plates | `K = ρ_air C_D a (l⁴ − (l − s)⁴)/4` (eq. 12; `ρ_air C_D A l³` for `s ≪ l`) |
//! | wheel (disc of radius `r`, thickness `t`) | `m = ρ π r² t`, `I = m r²/2` |
//! | motor at the output (gear `N`) | `k = N k_t`, `I_rotor,out = N² I_rotor`, `ω_0 = V/k`, `τ_stall = min(k V/R, k i_max)` |
//! | mechanical work (the paper's) | `∫ \|τ ω2\| dt` |
//! | supply power (`i = τ/k`) | `p = V_t i = τ ω2 + (τ/k)² R`, negative while the motor brakes hard enough |
//! | electrical energy, a driver without regeneration | `∫ max(0, p) dt` (braking costs its copper loss, returns nothing) |
//! | electrical energy, a regenerating driver | `∫ p dt` (braking returns `−p` to the supply) |
//!
//! [`run_energy`] gives the three figures of a run; at the output of a gear the torque, the
//! speed and `k = N k_t` give the motor side's power exactly.
//!
//! The tables ([`MATERIALS`], [`MOTORS`]) give each figure's source.

mod energy;
mod geometry;
mod materials;
mod motors;

pub use energy::{run_energy, supply_power_w, EnergyMeter, RunEnergy};
pub use geometry::{AeroTailDesign, Rod, Sheet, WheelDesign};
pub use materials::{material, Material, MATERIALS};
pub use motors::{motor, DcMotor, MOTORS};

/// A design that is not physical, or a name not in a table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A number out of its range.
    #[error("invalid {field} = {}: expected {expected}", crate::files::short(*value))]
    Invalid {
        /// The field's name (the scene key or flag).
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A material or motor that is not in its table.
    #[error("unknown {table} `{name}`: expected one of {known}")]
    Unknown {
        /// `material` or `motor`.
        table: &'static str,
        /// The name given.
        name: String,
        /// The names in the table.
        known: String,
    },
}

impl From<crate::check::Invalid> for DesignError {
    fn from(e: crate::check::Invalid) -> Self {
        DesignError::Invalid {
            field: e.field,
            value: e.value,
            expected: e.expected,
        }
    }
}

#[cfg(test)]
mod tests;
