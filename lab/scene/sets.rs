//! The two parameter sets of docs/model.md §4: leg, gains and equations the paper leaves out.

use aerotail::control::PdGains;
use aerotail::planar::EquationSet;

/// A parameter set: the paper's missing leg length and gains, fitted to its own constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParamSet {
    /// Corrected equations, `l1` = 4.06 cm, `Kp` = 16.34 1/s², `Kd` = 3.99 1/s (default).
    #[default]
    Reference,
    /// The paper's printed eqs. (5), (7), (10), `l1` = 5.52 cm, `Kp` = 9.44 1/s², `Kd` = 2.98 1/s.
    AsPrinted,
}

impl ParamSet {
    /// Both sets, reference first.
    pub const ALL: [ParamSet; 2] = [ParamSet::Reference, ParamSet::AsPrinted];

    /// The name used in files and reports.
    pub fn name(self) -> &'static str {
        match self {
            ParamSet::Reference => "reference",
            ParamSet::AsPrinted => "as-printed",
        }
    }

    /// The equations of motion of this set.
    pub fn equations(self) -> EquationSet {
        match self {
            ParamSet::Reference => EquationSet::Corrected,
            ParamSet::AsPrinted => EquationSet::AsPrinted,
        }
    }

    /// Half leg length `l1`, m.
    pub fn leg_half_length_m(self) -> f64 {
        match self {
            ParamSet::Reference => 0.5 * aerotail::reference::LEG_LENGTH_M,
            ParamSet::AsPrinted => aerotail::reference::AS_PRINTED_LEG_HALF_LENGTH_M,
        }
    }

    /// Leg mass `m1`, kg (effectively massless in both sets).
    pub fn leg_mass_kg(self) -> f64 {
        0.0
    }

    /// PD gains.
    pub fn gains(self) -> PdGains {
        match self {
            ParamSet::Reference => aerotail::reference::REFERENCE_GAINS,
            ParamSet::AsPrinted => aerotail::reference::AS_PRINTED_GAINS,
        }
    }
}
