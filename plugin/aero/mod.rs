//! The drag law, written once and shared by every engine.
//!
//! Why a module of its own: the planar model, the rapier integration and the Bevy plugin must
//! all apply the *same* formula, so that a difference between engines is a difference of
//! dynamics, never of aerodynamics. Nothing here knows rapier or Bevy: inputs are relative
//! velocities in an inducer's own frame, outputs are forces, torques and their derivatives.
//!
//! A *drag inducer* is a flat face fixed to a body. Its local frame has the face normal along
//! `+z`; a finite span (for strip integration) runs along local `x`, centred on the origin.
//!
//! | quantity | formula | unit |
//! | --- | --- | --- |
//! | normal airspeed | `v_n = n · (v + ω × r − w)` | m/s |
//! | face drag (flat-face model) | `F = −½ ρ C_D A v_n \|v_n\| n`, `C_D` = front if `v_n > 0`, else back | N |
//! | its derivative | `∂F/∂v_n = −ρ C_D A \|v_n\|` (never positive: drag only dissipates) | N·s/m |
//! | lumped tip torque (paper eq. 13) | `τ_D = ½ ρ C_D A l³ ω \|ω\|` | N·m |
//! | strip torque (paper eq. 12) | `τ_D = ½ ρ C_D a ω \|ω\| (L0⁴ − L1⁴)/4` | N·m |
//! | two tip inducers | `τ_aero = k ω \|ω\|`, `k = ρ C_D A l³` | N·m |
//! | flat-plate lift (optional) | `F_L = ρ A C_L,max v_n (v_n v − \|v\|² n)/\|v\|`, i.e. `C_L = C_L,max sin 2α` | N |
//!
//! The power of a face force is `F · v_rel = −½ ρ C_D A |v_n|³ ≤ 0`: drag never adds energy.

mod face;
mod lift;
mod rotary;
mod wind;

pub use face::{
    DragCoefficients, FaceForce, Inducer, InducerError, InducerWrench, SpanSample, MAX_SPAN_SAMPLES,
};
pub use lift::FlatPlateLift;
pub use rotary::{RotaryDrag, TipInducer};
pub use wind::{GustWind, NoWind, UniformWind, WindField};

/// Standard sea-level air density, kg/m³ (the paper does not give one).
pub const AIR_DENSITY_SEA_LEVEL: f64 = 1.225;

/// The air an inducer moves through (in Bevy, `bevy_aerotail::Air` wraps it as a resource).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Air {
    /// Density, kg/m³. Default [`AIR_DENSITY_SEA_LEVEL`] (1.225).
    pub density_kg_m3: f64,
}

impl Default for Air {
    fn default() -> Self {
        Self {
            density_kg_m3: AIR_DENSITY_SEA_LEVEL,
        }
    }
}

impl Air {
    /// Air of the given density, checked to be finite and non-negative.
    pub fn new(density_kg_m3: f64) -> Result<Self, InducerError> {
        if !density_kg_m3.is_finite() || density_kg_m3 < 0.0 {
            return Err(InducerError::Invalid {
                field: "density_kg_m3",
                value: density_kg_m3,
                expected: "a finite density >= 0 kg/m^3",
            });
        }
        Ok(Self { density_kg_m3 })
    }
}
