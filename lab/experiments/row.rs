//! A sweep's row: one case's result ([`CaseRow`]), each engine's headline metrics
//! ([`EngineResult`]), how it ended ([`Outcome`]) and, for a `[design]` row, its best design
//! ([`DesignRow`]). The sweep ([`super::sweep`]) writes and reads these rows, and the design
//! study ([`super::design`]) makes a `[design]` row's; they sit here, below both, so that
//! neither imports the other for them.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::metrics::{Metrics, SETTLE_BAND_DEG};

/// The headline metrics of one engine's run of a case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EngineResult {
    /// Largest `|τ_motor|`, N·m.
    pub peak_torque_nm: f64,
    /// Largest motor shaft speed, rad/s.
    pub peak_speed_rad_s: f64,
    /// Largest tail speed, rad/s.
    pub peak_tail_speed_rad_s: f64,
    /// `∫|τ ω2| dt`, J.
    pub energy_abs_j: f64,
    /// Last exit from ±1° around upright, s; `None` if outside at the end.
    pub settle_time_s: Option<f64>,
    /// `θ1 − π` at the end, degrees.
    pub final_error_deg: f64,
    /// When the 3D robot fell, s.
    pub fell_at_s: Option<f64>,
}

impl EngineResult {
    pub(super) fn of(m: &Metrics, fell_at_s: Option<f64>) -> Self {
        Self {
            peak_torque_nm: m.peak_torque_nm,
            peak_speed_rad_s: m.peak_speed_rad_s,
            peak_tail_speed_rad_s: m.peak_tail_speed_rad_s,
            energy_abs_j: m.energy_abs_j,
            settle_time_s: m.settle_time_s,
            final_error_deg: m.final_error_deg,
            fell_at_s,
        }
    }

    /// Settled within ±1° and did not fall.
    pub fn balanced(&self) -> bool {
        self.fell_at_s.is_none()
            && self.settle_time_s.is_some()
            && self.final_error_deg.abs() <= SETTLE_BAND_DEG
    }
}

/// How a case ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// Every engine run settled within ±1° of upright.
    Balanced,
    /// It did not settle by the end (and did not fall).
    Unsettled,
    /// The 3D robot fell.
    Fell,
    /// A run failed (blew up, or the case is invalid): see `error`.
    Error,
    /// A `[design]` row with no design within its budget: `error` says why.
    Unfeasible,
}

impl Outcome {
    /// Its name in `cases.csv` and `cases.json`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Balanced => "balanced",
            Outcome::Unsettled => "unsettled",
            Outcome::Fell => "fell",
            Outcome::Error => "error",
            Outcome::Unfeasible => "unfeasible",
        }
    }
}

/// One case of a sweep: its parameters, each engine's metrics, and their differences.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseRow {
    /// The case's number in the scene's order.
    pub index: usize,
    /// The tail's name.
    pub tail: String,
    /// The varied parameters: grid keys, and `sweep.PARAMETER` for a `[sweep]`.
    pub params: BTreeMap<String, f64>,
    /// How it ended.
    pub outcome: Outcome,
    /// The planar run.
    pub planar: Option<EngineResult>,
    /// The 3D run.
    pub rapier: Option<EngineResult>,
    /// RMS of `θ1,3D − θ1,planar`, degrees.
    pub rms_theta1_deg: Option<f64>,
    /// 3D − planar energy `∫|τω2|dt`, J.
    pub diff_energy_abs_j: Option<f64>,
    /// 3D − planar peak torque, N·m.
    pub diff_peak_torque_nm: Option<f64>,
    /// Why the case failed.
    pub error: Option<String>,
    /// A `[design]` row's best design (absent in every other sweep's rows).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<DesignRow>,
}

impl CaseRow {
    /// A row of case `index` that has not run yet: no results, an `error` outcome.
    pub fn new(index: usize, tail: &str, params: &BTreeMap<String, f64>) -> Self {
        Self {
            index,
            tail: tail.to_string(),
            params: params.clone(),
            outcome: Outcome::Error,
            planar: None,
            rapier: None,
            rms_theta1_deg: None,
            diff_energy_abs_j: None,
            diff_peak_torque_nm: None,
            error: None,
            design: None,
        }
    }
}

/// A `[design]` sweep row's design, beside the row's planar (and 3D) metrics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignRow {
    /// The body's mass, kg.
    pub body_mass_kg: f64,
    /// The robot's bare mass (body and leg), kg.
    pub robot_mass_kg: f64,
    /// The motor (table name, or the ideal motor's).
    pub motor: String,
    /// Its gear.
    pub gear_ratio: f64,
    /// The design, in words.
    pub design: String,
    /// The tail's mass, kg.
    pub tail_mass_kg: f64,
    /// Tail and motor, kg.
    pub added_mass_kg: f64,
    /// Electrical energy per recovery through a driver without regeneration,
    /// `∫ max(0, τ ω2 + i² R) dt`, J.
    pub electrical_j: f64,
    /// ... through a regenerating driver, `∫ (τ ω2 + i² R) dt`, J.
    pub electrical_regen_j: f64,
    /// Mechanical, `∫ |τ ω2| dt`, J.
    pub mechanical_j: f64,
    /// Copper loss, J.
    pub copper_j: f64,
    /// The design was ranked by the regenerating draw (`design.regenerative`).
    pub regenerative: bool,
    /// The 3D check's draw without regeneration, J (when it ran).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check_3d_electrical_j: Option<f64>,
    /// The 3D check's draw through a regenerating driver, J (when it ran).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check_3d_electrical_regen_j: Option<f64>,
    /// How long the motor fell short, s.
    pub saturated_s: f64,
    /// The 3D check's tilt RMS from the planar run with the planar model's airspeed, degrees
    /// (the row's `rms_theta1_deg` is the full airspeed's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_only_rms_tilt_deg: Option<f64>,
}

impl DesignRow {
    /// The electrical energy the row was ranked by, J.
    pub fn energy_j(&self) -> f64 {
        if self.regenerative {
            self.electrical_regen_j
        } else {
            self.electrical_j
        }
    }
}
