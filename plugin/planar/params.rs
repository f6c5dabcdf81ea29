//! The robot's parameters, validated, and the constants of its equations of motion.

use crate::aero::RotaryDrag;
use crate::check::{require, Invalid};

/// Error in the planar model's parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanarError {
    /// A parameter is non-finite or out of range.
    #[error("invalid {field} = {}: expected {expected}", crate::files::short(*value))]
    Invalid {
        /// The parameter's name (the scene key).
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A combination of parameters that the chosen tail kind cannot represent.
    #[error("{0}")]
    Inconsistent(String),
}

/// Which equations of motion to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EquationSet {
    /// The corrected model of docs/model.md §1 (default).
    #[default]
    Corrected,
    /// The paper's printed eqs. (5), (7) and (10), errors included (docs/model.md §3).
    AsPrinted,
}

/// The kind of tail on joint 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TailKind {
    /// Reaction wheel: a rod with mass and no drag.
    Rw,
    /// The paper's massless AeroTail: the exact algebraic limit `τ_motor = τ_aero(φ̇)`.
    Aerotail,
    /// A tail with both mass and drag: `It φ̈ = τ_motor − τ_aero(φ̇)`.
    MassDrag,
}

impl TailKind {
    /// The name used in scenes, CSV and reports.
    pub fn name(self) -> &'static str {
        match self {
            TailKind::Rw => "rw",
            TailKind::Aerotail => "aerotail",
            TailKind::MassDrag => "mass-drag",
        }
    }
}

/// The tail: a uniform rod pinned at its midpoint, with an optional rotor and drag inducers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TailParams {
    /// The tail's kind.
    pub kind: TailKind,
    /// Rod mass `m2`, kg (ignored, and must be 0, for [`TailKind::Aerotail`]).
    pub mass_kg: f64,
    /// Half length `l2` (pin to tip), m.
    pub half_length_m: f64,
    /// Rotor mass `mR`, kg: sits at the body, turns with the tail.
    pub rotor_mass_kg: f64,
    /// Rotor inertia `IR` about the axle, kg·m² (must be 0 for [`TailKind::Aerotail`]).
    pub rotor_inertia_kg_m2: f64,
    /// The inducers' drag torque `τ_aero = K φ̇|φ̇|` (zero for [`TailKind::Rw`]).
    pub drag: RotaryDrag,
    /// A motor's rotor behind a gear ([`GearedRotor::NONE`]: none, or one already counted in
    /// `rotor_inertia_kg_m2` because it turns with the tail).
    pub geared_rotor: GearedRotor,
}

/// A motor's rotor geared to the tail: inertia `I` about its own shaft (parallel to the
/// tail's axle, in the body), turning at `ψ̇ = ω1 + N ω2` when the tail turns at `ω2`
/// relative to the body (`N` the gear ratio, motor to tail). Its angular momentum is
/// `I (ω1 + N ω2)`, not the `N² I (ω1 + ω2)` of a rotor lumped into the tail: through a
/// gear the body's own rate counts once, and the rotor's reaction on the body is its own
/// term (docs/model.md §7, "The DC motor"). Direct drive (`N = 1`) is exactly a rotor that turns with the
/// tail. The motor torque `τ` of the model is the one at the tail's side, `N k_t i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearedRotor {
    /// `I`, the rotor's inertia about its shaft, kg·m².
    pub inertia_kg_m2: f64,
    /// `N`, the gear ratio (motor turns per tail turn), > 0.
    pub ratio: f64,
}

impl GearedRotor {
    /// No geared rotor.
    pub const NONE: GearedRotor = GearedRotor {
        inertia_kg_m2: 0.0,
        ratio: 1.0,
    };

    /// `N² I`: what the rotor adds to the tail's spin while the body is held, kg·m².
    pub fn spin_inertia_kg_m2(&self) -> f64 {
        self.ratio * self.ratio * self.inertia_kg_m2
    }

    /// `(N − 1)² I`: what it adds to the body's inertia, kg·m².
    pub fn body_inertia_kg_m2(&self) -> f64 {
        (self.ratio - 1.0) * (self.ratio - 1.0) * self.inertia_kg_m2
    }

    /// `c = N (N − 1) I`: the coupling between the body's and the tail's accelerations,
    /// kg·m² (the mass matrix in `(θ1, φ)` is `[[Jb + (N−1)² I, −c], [−c, It + N² I]]`).
    pub fn coupling_kg_m2(&self) -> f64 {
        self.ratio * (self.ratio - 1.0) * self.inertia_kg_m2
    }

    /// The rotor's absolute rate `ψ̇ = N φ̇ − (N − 1) ω1 = ω1 + N ω2`, rad/s.
    pub fn rate_rad_s(&self, omega1: f64, tail_speed: f64) -> f64 {
        self.ratio * tail_speed - (self.ratio - 1.0) * omega1
    }

    /// Whether it changes anything beyond the tail's spin inertia (a gear other than 1).
    pub fn is_coupled(&self) -> bool {
        self.coupling_kg_m2() != 0.0
    }
}

impl Default for GearedRotor {
    fn default() -> Self {
        Self::NONE
    }
}

/// The double-rod robot of the paper (docs/model.md §1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotParams {
    /// Leg mass `m1`, kg (a uniform rod from the foot to the body).
    pub leg_mass_kg: f64,
    /// Half leg length `l1`, m (the leg is `2 l1` long).
    pub leg_half_length_m: f64,
    /// Body mass `m3`, kg, its centre at the top of the leg.
    pub body_mass_kg: f64,
    /// The body's own pitch moment about its centre, kg·m² (`2/5 m3 r²` for a solid sphere);
    /// 0 is the paper's point mass. It adds to `Jb` (corrected equations only; the printed ones
    /// have no such term).
    pub body_pitch_inertia_kg_m2: f64,
    /// Gravitational acceleration `g`, m/s². Default 9.81.
    pub gravity_m_s2: f64,
    /// The tail.
    pub tail: TailParams,
    /// Corrected or printed equations.
    pub equations: EquationSet,
}

impl From<Invalid> for PlanarError {
    fn from(e: Invalid) -> Self {
        PlanarError::Invalid {
            field: e.field,
            value: e.value,
            expected: e.expected,
        }
    }
}

impl TailParams {
    /// `It = m2 l2²/3 + IR`: the tail's inertia about its pin, kg·m² (0 for the massless AeroTail).
    pub fn inertia_kg_m2(&self) -> f64 {
        match self.kind {
            TailKind::Aerotail => 0.0,
            _ => {
                self.mass_kg * self.half_length_m * self.half_length_m / 3.0
                    + self.rotor_inertia_kg_m2
            }
        }
    }

    /// `It + N² I`: the tail's spin inertia with the body held, its geared rotor's included,
    /// kg·m² (0 for the massless AeroTail).
    pub fn spin_inertia_kg_m2(&self) -> f64 {
        match self.kind {
            TailKind::Aerotail => 0.0,
            _ => self.inertia_kg_m2() + self.geared_rotor.spin_inertia_kg_m2(),
        }
    }

    /// Mass carried at the body by the tail and rotor, kg.
    pub fn carried_mass_kg(&self) -> f64 {
        match self.kind {
            TailKind::Aerotail => self.rotor_mass_kg,
            _ => self.mass_kg + self.rotor_mass_kg,
        }
    }

    /// Checks the fields for this kind of tail.
    pub fn validate(&self) -> Result<(), PlanarError> {
        require(
            "tail.mass_kg",
            self.mass_kg,
            self.mass_kg >= 0.0,
            "a finite mass >= 0 kg",
        )?;
        require(
            "tail.half_length_m",
            self.half_length_m,
            self.half_length_m > 0.0,
            "a finite length > 0 m",
        )?;
        require(
            "tail.rotor_mass_kg",
            self.rotor_mass_kg,
            self.rotor_mass_kg >= 0.0,
            "a finite mass >= 0 kg",
        )?;
        require(
            "tail.rotor_inertia_kg_m2",
            self.rotor_inertia_kg_m2,
            self.rotor_inertia_kg_m2 >= 0.0,
            "a finite inertia >= 0 kg m^2",
        )?;
        require(
            "tail.geared_rotor.inertia_kg_m2",
            self.geared_rotor.inertia_kg_m2,
            self.geared_rotor.inertia_kg_m2 >= 0.0,
            "a finite inertia >= 0 kg m^2",
        )?;
        require(
            "tail.geared_rotor.ratio",
            self.geared_rotor.ratio,
            self.geared_rotor.ratio > 0.0,
            "a finite gear ratio > 0",
        )?;
        for (field, k) in [
            ("tail drag coefficient (front)", self.drag.k_positive),
            ("tail drag coefficient (back)", self.drag.k_negative),
        ] {
            require(field, k, k >= 0.0, "a finite coefficient >= 0 N m s^2")?;
        }
        match self.kind {
            TailKind::Rw if !self.drag.is_zero() => Err(PlanarError::Inconsistent(
                "an rw tail has no drag inducers: use kind = \"mass-drag\" for a tail with mass and drag".into(),
            )),
            TailKind::Rw if self.spin_inertia_kg_m2() <= 0.0 => Err(PlanarError::Inconsistent(
                "an rw tail needs mass or rotor inertia (tail.mass_kg > 0)".into(),
            )),
            TailKind::Aerotail
                if self.mass_kg != 0.0
                    || self.rotor_inertia_kg_m2 != 0.0
                    || self.geared_rotor.inertia_kg_m2 != 0.0 =>
            {
                Err(PlanarError::Inconsistent(
                    "the aerotail is the massless limit: tail.mass_kg and tail.rotor_inertia_kg_m2 (and a geared rotor's) must be 0 \
                     (use kind = \"mass-drag\" for a tail with mass and drag)"
                        .into(),
                ))
            }
            TailKind::Aerotail | TailKind::MassDrag
                if self.drag.k_positive <= 0.0 || self.drag.k_negative <= 0.0 =>
            {
                Err(PlanarError::Inconsistent(format!(
                    "a {} tail needs drag inducers with area > 0 and C_D > 0",
                    self.kind.name()
                )))
            }
            TailKind::MassDrag if self.spin_inertia_kg_m2() <= 0.0 => Err(PlanarError::Inconsistent(
                "a mass-drag tail needs mass or rotor inertia > 0 (the massless one is kind = \"aerotail\")".into(),
            )),
            _ => Ok(()),
        }
    }
}

impl RobotParams {
    /// Checks every field; the error names the scene key and what was expected.
    pub fn validate(&self) -> Result<(), PlanarError> {
        require(
            "robot.leg_mass_kg",
            self.leg_mass_kg,
            self.leg_mass_kg >= 0.0,
            "a finite mass >= 0 kg",
        )?;
        require(
            "robot.leg_half_length_m",
            self.leg_half_length_m,
            self.leg_half_length_m > 0.0,
            "a finite length > 0 m",
        )?;
        require(
            "robot.body_mass_kg",
            self.body_mass_kg,
            self.body_mass_kg >= 0.0,
            "a finite mass >= 0 kg",
        )?;
        require(
            "robot.body_pitch_inertia_kg_m2",
            self.body_pitch_inertia_kg_m2,
            self.body_pitch_inertia_kg_m2 >= 0.0,
            "a finite moment >= 0 kg m^2",
        )?;
        require(
            "robot.gravity_m_s2",
            self.gravity_m_s2,
            self.gravity_m_s2 >= 0.0,
            "a finite acceleration >= 0 m/s^2",
        )?;
        self.tail.validate()?;
        let jb = self.body_inertia_kg_m2();
        require(
            "body inertia Jb (from the masses)",
            jb,
            jb > 0.0,
            "a positive inertia: give the leg, body or tail some mass",
        )?;
        Ok(())
    }

    /// `Jb`: the body's (leg + body + carried tail mass) inertia about the foot, kg·m², such that
    /// `Jb θ̈1 = τg,1 − τ_motor`. Corrected: `(4/3) m1 l1² + 4 (m2 + m3 + mR) l1²`. As printed:
    /// `M11 − M21` of eq. (5) (`(4/3) m1 l2² + 4 (m2 + m3) l1² − m2 l2²/3`), eq. (10) for the AeroTail.
    pub fn body_inertia_kg_m2(&self) -> f64 {
        let (m1, l1, m3) = (self.leg_mass_kg, self.leg_half_length_m, self.body_mass_kg);
        let t = &self.tail;
        match self.equations {
            EquationSet::Corrected => {
                4.0 / 3.0 * m1 * l1 * l1
                    + 4.0 * (t.carried_mass_kg() + m3) * l1 * l1
                    + self.body_pitch_inertia_kg_m2
            }
            EquationSet::AsPrinted => {
                let l2 = t.half_length_m;
                match t.kind {
                    TailKind::Aerotail => 4.0 / 3.0 * m1 * l2 * l2 + 4.0 * m3 * l1 * l1,
                    _ => {
                        4.0 / 3.0 * m1 * l2 * l2 + 4.0 * (t.mass_kg + m3) * l1 * l1
                            - t.mass_kg * l2 * l2 / 3.0
                    }
                }
            }
        }
    }

    /// The tail's inertia about its pin as the equations use it, with the body held (a geared
    /// rotor's `N² I` included), kg·m² (eq. (5) has no rotor).
    pub fn tail_inertia_kg_m2(&self) -> f64 {
        match self.equations {
            EquationSet::Corrected => self.tail.spin_inertia_kg_m2(),
            EquationSet::AsPrinted => match self.tail.kind {
                TailKind::Aerotail => 0.0,
                _ => self.tail.mass_kg * self.tail.half_length_m * self.tail.half_length_m / 3.0,
            },
        }
    }

    /// `G` in the gravity torque `τg,1 = −G sin θ1` (corrected) or `+G sin θ1` (printed eq. 7), N·m.
    pub fn gravity_coefficient_nm(&self) -> f64 {
        let carried = match self.equations {
            EquationSet::Corrected => self.tail.carried_mass_kg(),
            EquationSet::AsPrinted => match self.tail.kind {
                TailKind::Aerotail => 0.0,
                _ => self.tail.mass_kg,
            },
        };
        self.gravity_m_s2
            * self.leg_half_length_m
            * (self.leg_mass_kg + 2.0 * (carried + self.body_mass_kg))
    }

    /// The gravity torque on joint 1 at leg angle `theta1` (rad from hanging), N·m.
    #[inline]
    pub fn gravity_torque_nm(&self, theta1: f64) -> f64 {
        let g = self.gravity_coefficient_nm() * theta1.sin();
        match self.equations {
            EquationSet::Corrected => -g,
            EquationSet::AsPrinted => g,
        }
    }

    /// Potential energy `U(θ1)` with `τg,1 = −dU/dθ1`, J (corrected equations).
    pub fn potential_energy_j(&self, theta1: f64) -> f64 {
        -self.gravity_coefficient_nm() * theta1.cos()
    }

    /// Total mass of the robot, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.leg_mass_kg + self.body_mass_kg + self.tail.carried_mass_kg()
    }
}
