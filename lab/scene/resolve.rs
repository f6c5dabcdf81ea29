//! Turning a scene into runnable cases: the sweep values, the tails, the drive and the run.

use super::check::Checker;
use super::{
    Case, ControllerKind, Drive, ParamSet, RapierSetup, RunMode, RunSection, Scene, SceneError,
    SweepParameter, TailSection,
};
use aerotail::aero::Air;
use aerotail::control::{BalanceController, ControlModel, MotorLimits, PdGains};
use aerotail::planar::{PlanarModel, PlanarState, RobotParams};

impl Scene {
    /// Resolves the scene into cases: for each sweep value (or once), each tail in name order.
    pub fn cases(&self, set_override: Option<ParamSet>) -> Result<Vec<Case>, SceneError> {
        let c = Checker { file: &self.file };
        let s = &self.content;
        let set = self.param_set(set_override);
        if let Some(b) = &s.balance {
            return Ok(vec![self.balance_case(&c, set, b)?]);
        }
        if s.design.is_some() {
            return Err(c.invalid(
                "design",
                "given",
                "a scene `aerotail run` can run: a [design] scene is a sweep (`aerotail sweep \
                 SCENE --out DIR`, one row per kind), or `aerotail design` for one robot",
            ));
        }
        if s.run.is_none() {
            return Err(c.invalid(
                "run",
                "missing",
                "a [run] table with duration_s and dt_s (a [balance] scene has its own)",
            ));
        }
        if s.tails.is_empty() {
            return Err(c.invalid("tails", "{}", "at least one [tails.NAME] table"));
        }
        let values = self.sweep_values(&c)?;
        let mut out = Vec::new();
        for value in values {
            for (name, tail) in &s.tails {
                out.push(self.case(&c, set, name, tail, value)?);
            }
        }
        Ok(out)
    }

    /// `[run]`: checked present by [`Self::cases`] before any case reads it (a scene without
    /// one reads as a run of no length).
    pub(super) fn run_section(&self) -> &RunSection {
        self.content.run.as_ref().unwrap_or(&NO_RUN)
    }

    /// The `[sweep]`'s values (finite, at least 0), or one `None` without a sweep.
    fn sweep_values(&self, c: &Checker) -> Result<Vec<Option<f64>>, SceneError> {
        match &self.content.sweep {
            Some(sw) if sw.values.is_empty() => {
                Err(c.invalid("sweep.values", "[]", "at least one value"))
            }
            Some(sw) => {
                for (i, v) in sw.values.iter().enumerate() {
                    if !v.is_finite() || *v < 0.0 {
                        return Err(c.invalid(
                            &format!("sweep.values[{i}]"),
                            v,
                            "a finite number >= 0",
                        ));
                    }
                }
                Ok(sw.values.iter().map(|&v| Some(v)).collect())
            }
            None => Ok(vec![None]),
        }
    }

    /// The scene's air.
    pub(super) fn air(&self, c: &Checker) -> Result<Air, SceneError> {
        Ok(Air {
            density_kg_m3: c.num(
                "air.density_kg_m3",
                self.content.air.density_kg_m3,
                aerotail::aero::AIR_DENSITY_SEA_LEVEL,
                0.0,
                false,
            )?,
        })
    }

    /// `[controller]`'s PD gains, the set's where not given.
    pub(super) fn gains(&self, c: &Checker, set: ParamSet) -> Result<PdGains, SceneError> {
        let (ctl, g) = (&self.content.controller, set.gains());
        Ok(PdGains {
            kp: c.num("controller.kp", ctl.kp, g.kp, 0.0, false)?,
            kd: c.num("controller.kd", ctl.kd, g.kd, 0.0, false)?,
        })
    }

    /// `[controller]`'s motor limits (none where not given).
    pub(super) fn motor_limits(&self, c: &Checker) -> Result<MotorLimits, SceneError> {
        let ctl = &self.content.controller;
        let limit = |key: &str, v: Option<f64>| v.map(|v| c.num(key, Some(v), 0.0, 0.0, true));
        Ok(MotorLimits {
            max_torque_nm: limit("controller.max_torque_nm", ctl.max_torque_nm).transpose()?,
            max_speed_rad_s: limit("controller.max_speed_rad_s", ctl.max_speed_rad_s)
                .transpose()?,
            dc: self.motor(c)?.map(|m| m.limit()),
        })
    }

    /// `value` if the scene sweeps `parameter`, else `None`.
    pub(super) fn swept(&self, parameter: SweepParameter, value: Option<f64>) -> Option<f64> {
        let swept = self.content.sweep.as_ref().map(|sw| sw.parameter);
        (swept == Some(parameter)).then_some(value).flatten()
    }

    /// `[run]`'s duration and step, s: positive, with a step count that the run can record.
    pub(super) fn run_steps(&self, c: &Checker) -> Result<(f64, f64), SceneError> {
        let run = self.run_section();
        let duration_s = c.num("run.duration_s", Some(run.duration_s), 0.0, 0.0, true)?;
        let dt_s = c.num("run.dt_s", Some(run.dt_s), 0.0, 0.0, true)?;
        c.recorded_steps("run.dt_s", dt_s, duration_s)?;
        Ok((duration_s, dt_s))
    }

    /// One case: a tail at one sweep value. A `[two_axis]` scene runs the two-tail robot;
    /// otherwise the planar model (balance or stand-alone), with the one-tail monopod or the
    /// stand-alone tail in 3D when the scene has a URDF or a `[rapier]` section.
    pub(super) fn case(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
    ) -> Result<Case, SceneError> {
        let s = &self.content;
        if let Some(two) = &s.two_axis {
            return self.two_axis_case(c, set, name, t, value, two);
        }
        let mode = self.run_section().mode.unwrap_or_default();
        let standalone_3d = mode == RunMode::Standalone && s.rapier.is_some();
        let (params, robot3d) = self.case_robot(c, set, name, t, value, standalone_3d)?;
        let tail = params.tail;
        let model = match mode {
            RunMode::Balance => PlanarModel::new(params),
            RunMode::Standalone => PlanarModel::standalone(tail),
        }
        .map_err(|e| self.model_error(name, robot3d.is_some() && t.urdf.is_some(), e))?;
        let drive = self.drive(c, set, mode, &model)?;
        let correction = self.correction_deg(c, value)?;
        let (duration_s, dt_s) = self.run_steps(c)?;
        let initial = initial_state(c, mode, &model, &drive, correction, dt_s)?;
        let rapier = match robot3d {
            Some(urdf) => Some(RapierSetup::Monopod(
                self.rapier_options(c, urdf, &drive, correction, duration_s)?,
            )),
            None if standalone_3d => Some(RapierSetup::Standalone(
                self.standalone_3d(c, name, t, &tail, &drive, duration_s)?,
            )),
            None => None,
        };
        Ok(Case {
            tail_name: name.to_string(),
            tail_kind: t.kind,
            sweep_value: value,
            model,
            drive,
            initial,
            duration_s,
            dt_s,
            integrator: self.run_section().integrator.unwrap_or_default(),
            rapier,
            share: aerotail::robots::balance::TailShare::ONE,
        })
    }

    /// The planar robot of a case and, for a 3D robot, its URDF text and label: from the URDF
    /// (read or generated) with a URDF or a `[rapier]` section, else from the tail's keys (the
    /// 3D stand-alone tail too). A URDF in stand-alone mode without `[rapier]` is refused.
    fn case_robot(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
        standalone_3d: bool,
    ) -> Result<(RobotParams, Option<(String, String)>), SceneError> {
        let s = &self.content;
        if (t.urdf.is_none() && s.rapier.is_none()) || standalone_3d {
            return Ok((self.scene_params(c, set, name, t, value)?, None));
        }
        if self.run_section().mode.unwrap_or_default() == RunMode::Standalone {
            return Err(c.invalid(
                &format!("tails.{name}.urdf"),
                "set",
                "no urdf in standalone mode (the tail alone is built from its keys)",
            ));
        }
        let (params, urdf) = self.urdf_params(c, set, name, t, value)?;
        Ok((params, Some(urdf)))
    }

    /// The motor's drive: the balance law on `model` (not in stand-alone mode), or a constant
    /// torque; the motor limits are read first, for both.
    fn drive(
        &self,
        c: &Checker,
        set: ParamSet,
        mode: RunMode,
        model: &PlanarModel,
    ) -> Result<Drive, SceneError> {
        let limits = self.motor_limits(c)?;
        match self.content.controller.kind.unwrap_or_default() {
            ControllerKind::ComputedTorque => {
                if mode == RunMode::Standalone {
                    return Err(c.invalid(
                        "controller.kind",
                        "computed-torque",
                        "constant-torque in standalone mode (there is no body to balance)",
                    ));
                }
                let gains = self.gains(c, set)?;
                let mut b = BalanceController::new(gains, ControlModel::of(model.params()));
                b.limits = limits;
                Ok(Drive::Balance(b))
            }
            ControllerKind::ConstantTorque => self.constant_torque(c).map(Drive::Constant),
        }
    }

    /// `controller.torque_nm` of a constant-torque drive: given, and finite.
    fn constant_torque(&self, c: &Checker) -> Result<f64, SceneError> {
        let torque = self.content.controller.torque_nm.ok_or_else(|| {
            c.invalid(
                "controller.torque_nm",
                "missing",
                "a torque in N m for constant-torque",
            )
        })?;
        if !torque.is_finite() {
            return Err(c.invalid("controller.torque_nm", torque, "a finite torque in N m"));
        }
        Ok(torque)
    }

    /// The correction angle, degrees: the sweep's value when it sweeps it, else
    /// `run.correction_deg` (90 by default); between 0 and 360.
    fn correction_deg(&self, c: &Checker, value: Option<f64>) -> Result<f64, SceneError> {
        let correction = match self.swept(SweepParameter::CorrectionDeg, value) {
            Some(v) => v,
            None => c.num(
                "run.correction_deg",
                self.run_section().correction_deg,
                90.0,
                0.0,
                false,
            )?,
        };
        if correction > 360.0 {
            return Err(c.invalid(
                "run.correction_deg",
                correction,
                "a correction angle between 0 and 360 degrees",
            ));
        }
        Ok(correction)
    }
}

/// What a scene without `[run]` reads: no length, no step (refused by every check).
static NO_RUN: RunSection = RunSection {
    mode: None,
    correction_deg: None,
    duration_s: f64::NAN,
    dt_s: f64::NAN,
    integrator: None,
};

/// The planar start: in balance mode at rest `correction_deg` from upright, with a step `dt_s`
/// the integrator resolves; stand-alone, at rest at zero.
fn initial_state(
    c: &Checker,
    mode: RunMode,
    model: &PlanarModel,
    drive: &Drive,
    correction_deg: f64,
    dt_s: f64,
) -> Result<PlanarState, SceneError> {
    match mode {
        RunMode::Balance => {
            let gains = match drive {
                Drive::Balance(b) => Some(b.gains),
                Drive::Constant(_) => None,
            };
            c.resolvable_step("run.dt_s", dt_s, model, gains)?;
            Ok(PlanarState::at_rest(
                std::f64::consts::PI - correction_deg.to_radians(),
            ))
        }
        RunMode::Standalone => Ok(PlanarState::default()),
    }
}
