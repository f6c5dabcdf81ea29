//! The reference robot, once: the paper's Table I and the values this project fits where the
//! paper is silent (`docs/model.md` §4). Every other place takes its numbers from here: the URDF
//! generator ([`MonopodSpec::reference`](crate::urdf::MonopodSpec::reference)), the `aerotail urdf`
//! defaults, the Bevy `PinnedMonopod`, the stand-alone tails and the scene defaults.

use crate::aero::Inducer;
use crate::control::PdGains;

/// Body mass `m3`, kg (Table I).
pub const BODY_MASS_KG: f64 = 0.020;
/// Radius of the body, a uniform solid sphere, m: a 20 g sphere of 1.5 cm radius has a mean
/// density of 1.4 g/cm³ (plastic and electronics) and a moment `2/5 m r² = 1.8e-6` kg·m² (1.4 % of
/// the reference `Jb`).
pub const BODY_RADIUS_M: f64 = 0.015;
/// Leg length `2 l1`, foot to body, m (the reference set's `l1` = 4.06 cm).
pub const LEG_LENGTH_M: f64 = 0.0812;
/// Half leg length `l1` of the as-printed set (the paper's printed equations), m.
pub const AS_PRINTED_LEG_HALF_LENGTH_M: f64 = 0.0552;
/// Leg mass `m1`, kg. The paper's leg is massless and its Test 1 needs `m1 ≲ 1 g`; 1 g is also
/// the lightest leg with which rapier keeps the robot standing in contact mode (1e-4 kg and below
/// blow up at 1/60, 1/240 and 1/1000 s). The planar parameters derived from the URDF include it,
/// so both engines simulate the same robot (see `urdf/README.md`).
pub const LEG_MASS_KG: f64 = 1e-3;
/// Tail half length `l2` (axle to tip), m (Table I).
pub const TAIL_HALF_LENGTH_M: f64 = 0.05;
/// AeroTail rod mass, kg: 0.1 g, within 1 % of the massless AeroTail in torque and energy, and
/// stable at 1 ms to 1/60 s steps with the implicit drag (see `urdf/README.md`).
pub const AEROTAIL_MASS_KG: f64 = 1e-4;
/// Reaction-wheel tail mass of the paper's scenario tests, kg.
pub const RW_MASS_KG: f64 = 0.010;
/// Each of the two drag inducers (Table I): 5 cm², a semi-circle prism with `C_D = 2` on both
/// faces, lumped at the tail's tip. It is also [`Inducer::paper_face`].
pub const INDUCER: Inducer = Inducer::TABLE_I;
/// Foot radius, m: the knife edge's (one tail) or the ball's (two tails).
pub const FOOT_RADIUS_M: f64 = 0.001;
/// Knife-edge foot width along `y`, m.
pub const FOOT_WIDTH_M: f64 = 0.03;
/// Leg rod radius (visual, and its axial inertia), m.
pub const LEG_RADIUS_M: f64 = 0.002;
/// Tail rod radius (visual, and its axial inertia), m.
pub const TAIL_RADIUS_M: f64 = 0.0015;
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
