//! The reference robot's constants, in one place: the paper's Table I and the values this project
//! fits where the paper is silent (docs/ and the scene defaults use these).

use crate::control::PdGains;

/// Area of each drag inducer, m² (Table I: 5 cm²).
pub const INDUCER_AREA_M2: f64 = 5e-4;
/// Drag coefficient of an inducer (a semi-circle prism), both faces.
pub const INDUCER_CD: f64 = 2.0;
/// Tail half length `l2` (axle to tip), m.
pub const TAIL_HALF_LENGTH_M: f64 = 0.05;
/// Body mass `m3`, kg.
pub const BODY_MASS_KG: f64 = 0.020;
/// Motor rotor inertia `IR` (a 2 cm uniform disc), kg·m².
pub const ROTOR_INERTIA_KG_M2: f64 = 2.5e-7;
/// The stand-alone tests' constant motor torque, N·m.
pub const STANDALONE_TORQUE_NM: f64 = 0.01;
/// PD gains of the reference set (corrected equations, `l1` = 4.06 cm), 1/s² and 1/s.
pub const REFERENCE_GAINS: PdGains = PdGains {
    kp: 16.34,
    kd: 3.99,
};
/// PD gains of the as-printed set (the paper's printed equations, `l1` = 5.52 cm).
pub const AS_PRINTED_GAINS: PdGains = PdGains { kp: 9.44, kd: 2.98 };
