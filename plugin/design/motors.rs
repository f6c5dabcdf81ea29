//! DC motors: the figures of a datasheet, the torque-speed envelope they give, and the table.

use super::DesignError;
use crate::check::require;
use crate::control::DcLimit;
use crate::planar::GearedRotor;
use std::borrow::Cow;

/// A brushed or brushless DC motor by its datasheet figures at one winding and supply voltage,
/// with an optional gear: `τ = k_t i`, `V = R i + k_e ω` (`k_e = k_t` in SI units).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DcMotor {
    /// Table name (scene key `motor`, flag `--motor`).
    pub name: Cow<'static, str>,
    /// Maker and part.
    pub part: Cow<'static, str>,
    /// Supply voltage `V`, V.
    pub voltage_v: f64,
    /// Terminal resistance `R`, Ω.
    pub resistance_ohm: f64,
    /// Torque constant `k_t` at the motor's shaft, N·m/A.
    pub torque_constant_nm_a: f64,
    /// Current limit `i_max`, A: the datasheet's peak (or the driver's).
    pub max_current_a: f64,
    /// Mass, kg (with the gear, if any).
    pub mass_kg: f64,
    /// Rotor inertia at the motor's shaft, kg·m².
    pub rotor_inertia_kg_m2: f64,
    /// Gear ratio `N` (1: direct drive). Figures above are the motor's; the output has
    /// `k = N k_t` and the rotor's `N² I`.
    pub gear_ratio: f64,
    /// Where the figures come from.
    pub source: Cow<'static, str>,
}

impl DcMotor {
    /// The envelope at the output shaft, for the balance law's limits.
    pub fn limit(&self) -> DcLimit {
        DcLimit {
            torque_constant_nm_a: self.gear_ratio * self.torque_constant_nm_a,
            resistance_ohm: self.resistance_ohm,
            voltage_v: self.voltage_v,
            max_current_a: self.max_current_a,
        }
    }

    /// The rotor's inertia seen at the output with the body held, kg·m²: `N² I`. What the
    /// tail's spin feels; the body feels the rotor through [`Self::geared_rotor`].
    pub fn rotor_inertia_out_kg_m2(&self) -> f64 {
        self.geared_rotor().spin_inertia_kg_m2()
    }

    /// The rotor behind its gear, for the planar model: momentum `I (ω1 + N ω2)`.
    pub fn geared_rotor(&self) -> GearedRotor {
        GearedRotor {
            inertia_kg_m2: self.rotor_inertia_kg_m2,
            ratio: self.gear_ratio,
        }
    }

    /// Stall torque at the output, N·m: `min(k V/R, k i_max)`.
    pub fn stall_torque_nm(&self) -> f64 {
        self.limit().stall_torque_nm()
    }

    /// No-load speed at the output, rad/s: `V/k`.
    pub fn no_load_speed_rad_s(&self) -> f64 {
        self.limit().no_load_speed_rad_s()
    }

    /// Checks the figures; the error names the field.
    pub fn validate(&self) -> Result<(), DesignError> {
        for (field, v) in [
            ("motor.voltage_v", self.voltage_v),
            ("motor.resistance_ohm", self.resistance_ohm),
            ("motor.torque_constant_nm_a", self.torque_constant_nm_a),
            ("motor.max_current_a", self.max_current_a),
            ("motor.gear_ratio", self.gear_ratio),
        ] {
            require(field, v, v > 0.0, "a finite value > 0")?;
        }
        for (field, v) in [
            ("motor.mass_kg", self.mass_kg),
            ("motor.rotor_inertia_kg_m2", self.rotor_inertia_kg_m2),
        ] {
            require(field, v, v >= 0.0, "a finite value >= 0")?;
        }
        Ok(())
    }
}

/// The table entry `name`; the error lists the table.
pub fn motor(name: &str) -> Result<&'static DcMotor, DesignError> {
    MOTORS
        .iter()
        .find(|m| m.name == name)
        .ok_or_else(|| DesignError::Unknown {
            table: "motor",
            name: name.to_string(),
            known: MOTORS
                .iter()
                .map(|m| m.name.as_ref())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

const fn entry(
    name: &'static str,
    part: &'static str,
    figures: [f64; 7],
    source: &'static str,
) -> DcMotor {
    let [voltage_v, resistance_ohm, torque_constant_nm_a, max_current_a, mass_kg, rotor_inertia_kg_m2, gear_ratio] =
        figures;
    DcMotor {
        name: Cow::Borrowed(name),
        part: Cow::Borrowed(part),
        voltage_v,
        resistance_ohm,
        torque_constant_nm_a,
        max_current_a,
        mass_kg,
        rotor_inertia_kg_m2,
        gear_ratio,
        source: Cow::Borrowed(source),
    }
}

/// Real motors from a coreless micro motor to a robot-joint actuator: `[V, R Ω, k_t N·m/A,
/// i_max A, mass kg, rotor kg·m², gear]` from each maker's datasheet (the source names it).
pub static MOTORS: &[DcMotor] = &[
    // Kv 13 000 rpm/V: k_t = 60/(2π·13 000); no rotor inertia given (0).
    entry(
        "bitcraze-7x20",
        "Bitcraze 7×20 mm coreless DC motor (Crazyflie 2.X), 3.6 g",
        [3.4, 0.75, 7.346e-4, 2.6, 0.0036, 0.0, 1.0],
        "Bitcraze datasheet: 3.4 V rated, 0.75 Ω, Kv 13000 rpm/V, 2.6 A max, 3.6 g; \
         github.com/bitcraze/hardware src/products/motor-4x-7x20mm/datasheet/index.md",
    ),
    // No peak current given: the stall current V/R.
    entry(
        "faulhaber-0816-003sr",
        "Faulhaber 0816 K 003 SR coreless DC motor, 4.5 g",
        [3.0, 5.4, 2.11e-3, 3.0 / 5.4, 0.0045, 0.051e-7, 1.0],
        "Faulhaber series 0816 ... SR datasheet, 003 SR column: 3 V, 5.4 Ω, 2.11 mNm/A, stall \
         1.15 mNm, no-load 13 250 rpm, 0.051 g cm², 4.5 g",
    ),
    entry(
        "faulhaber-1524-006sr",
        "Faulhaber 1524 T 006 SR coreless DC motor, 18 g",
        [6.0, 5.1, 6.0e-3, 6.0 / 5.1, 0.018, 0.58e-7, 1.0],
        "Faulhaber series 1524 ... SR datasheet (EN_1524_SR_DFF), 006 SR column: 6 V, 5.1 Ω, \
         6 mNm/A, stall 6.98 mNm, no-load 9 500 rpm, 0.58 g cm², 18 g",
    ),
    // No peak current given: the stall current V/R (2.93 A).
    entry(
        "faulhaber-2232-012sr",
        "Faulhaber 2232 U 012 SR coreless DC motor, 62 g",
        [12.0, 4.09, 16e-3, 12.0 / 4.09, 0.062, 3.8e-7, 1.0],
        "Faulhaber series 2232 ... SR datasheet (https://www.faulhaber.com/fileadmin/Import/Media/\
         EN_2232_SR_DFF.pdf), 012 SR column: 12 V, 4.09 Ω, 16 mNm/A, stall 46.7 mNm, 597 rpm/V, \
         3.8 g cm², 62 g",
    ),
    // The datasheet's stall current as the limit.
    entry(
        "maxon-dcx22l-9v",
        "maxon DCX 22 L graphite-brush DC motor, 9 V winding, 95 g",
        [9.0, 0.168, 6.95e-3, 53.4, 0.095, 9.37e-7, 1.0],
        "maxon DCX 22 L datasheet figures (9 V: 0.168 Ω, 6.95 mNm/A, stall 371 mNm and 53.4 A, \
         no-load 12 300 rpm, 9.37 g cm², 95 g) as in github.com/mattchg/ELEC441 MotorSpecs.m",
    ),
    // Stall torque 371 mNm listed: i_max = 371 / 20.12 mA.
    entry(
        "faulhaber-3564k024b",
        "Faulhaber 3564 K 024 B brushless DC servomotor, 310 g",
        [24.0, 1.2, 20.12e-3, 0.371 / 20.12e-3, 0.31, 34e-7, 1.0],
        "Faulhaber series 3564 ... B datasheet, 024 B column: 24 V, 1.2 Ω, 20.12 mNm/A, stall \
         371 mNm, no-load 11 300 rpm, 34 g cm², 310 g",
    ),
    // A robot-joint actuator: BLDC, 9:1 planetary gear and driver; figures at the motor side.
    entry(
        "cubemars-ak80-9",
        "CubeMars AK80-9 V3.0 KV100 robot-joint actuator (9:1), 490 g",
        [48.0, 0.160, 0.095, 28.0, 0.49, 579e-7, 9.0],
        "CubeMars AK80-9 V3.0 KV100 specification (https://www.cubemars.com/goods-982-AK80-9.html): \
         48 V, 160 mΩ, 0.095 N m/A, 28 A peak (22 N m peak at the output), 9:1, 579 g cm², 490 g",
    ),
    // k_t as the maker lists it (1.24 × 1/Kv); 9 × 0.198 × 29.8 = 53 N·m against the 48 listed
    // (the gear's losses are not modelled).
    entry(
        "cubemars-ak10-9-v2",
        "CubeMars AK10-9 V2.0 KV60 robot-joint actuator (9:1), 960 g",
        [48.0, 0.195, 0.198, 29.8, 0.96, 1002e-7, 9.0],
        "CubeMars AK10-9 V2.0 KV60 specification (https://www.cubemars.com/goods-1141-AK10-9+V20+KV60.html): \
         24/48 V, 195 mΩ, 0.198 N m/A, 29.8 A peak (48 N m peak at the output), 9:1, 1002 g cm², 960 g",
    ),
];
