//! Turning a scene into runnable cases: the sweep values, the tails, the drive and the run.

use super::check::Checker;
use super::{
    Case, ControllerKind, Drive, ParamSet, RapierSetup, RunMode, Scene, SceneError, SweepParameter,
    TailSection,
};
use crate::aero::Air;
use crate::control::{BalanceController, ControlModel, MotorLimits, PdGains};
use crate::planar::{PlanarModel, PlanarState};

impl Scene {
    /// Resolves the scene into cases: for each sweep value (or once), each tail in name order.
    pub fn cases(&self, set_override: Option<ParamSet>) -> Result<Vec<Case>, SceneError> {
        let c = Checker { file: &self.file };
        let s = &self.content;
        let set = self.param_set(set_override);
        if s.tails.is_empty() {
            return Err(c.invalid("tails", "{}", "at least one [tails.NAME] table"));
        }
        let values: Vec<Option<f64>> = match &s.sweep {
            Some(sw) if sw.values.is_empty() => {
                return Err(c.invalid("sweep.values", "[]", "at least one value"))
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
                sw.values.iter().map(|&v| Some(v)).collect()
            }
            None => vec![None],
        };
        let mut out = Vec::new();
        for value in values {
            for (name, tail) in &s.tails {
                out.push(self.case(&c, set, name, tail, value)?);
            }
        }
        Ok(out)
    }

    /// The scene's air.
    pub(super) fn air(&self, c: &Checker) -> Result<Air, SceneError> {
        Ok(Air {
            density_kg_m3: c.num(
                "air.density_kg_m3",
                self.content.air.density_kg_m3,
                crate::aero::AIR_DENSITY_SEA_LEVEL,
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
        })
    }

    /// `value` if the scene sweeps `parameter`, else `None`.
    pub(super) fn swept(&self, parameter: SweepParameter, value: Option<f64>) -> Option<f64> {
        let swept = self.content.sweep.as_ref().map(|sw| sw.parameter);
        (swept == Some(parameter)).then_some(value).flatten()
    }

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
        let run = &s.run;
        let mode = run.mode.unwrap_or_default();
        let standalone_3d = mode == RunMode::Standalone && s.rapier.is_some();
        let (params, robot3d) = if (t.urdf.is_some() || s.rapier.is_some()) && !standalone_3d {
            if mode == RunMode::Standalone {
                return Err(c.invalid(
                    &format!("tails.{name}.urdf"),
                    "set",
                    "no urdf in standalone mode (the tail alone is built from its keys)",
                ));
            }
            let (params, urdf) = self.urdf_params(c, set, name, t, value)?;
            (params, Some(urdf))
        } else {
            (self.scene_params(c, set, name, t, value)?, None)
        };
        let tail = params.tail;
        let sweep = |p: SweepParameter| self.swept(p, value);
        let model = match mode {
            RunMode::Balance => PlanarModel::new(params),
            RunMode::Standalone => PlanarModel::standalone(tail),
        }
        .map_err(|e| self.model_error(name, robot3d.is_some() && t.urdf.is_some(), e))?;
        let ctl = &s.controller;
        let limits = self.motor_limits(c)?;
        let drive = match ctl.kind.unwrap_or_default() {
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
                Drive::Balance(b)
            }
            ControllerKind::ConstantTorque => {
                let torque = ctl.torque_nm.ok_or_else(|| {
                    c.invalid(
                        "controller.torque_nm",
                        "missing",
                        "a torque in N m for constant-torque",
                    )
                })?;
                if !torque.is_finite() {
                    return Err(c.invalid(
                        "controller.torque_nm",
                        torque,
                        "a finite torque in N m",
                    ));
                }
                Drive::Constant(torque)
            }
        };
        let correction = match sweep(SweepParameter::CorrectionDeg) {
            Some(v) => v,
            None => c.num("run.correction_deg", run.correction_deg, 90.0, 0.0, false)?,
        };
        if correction > 360.0 {
            return Err(c.invalid(
                "run.correction_deg",
                correction,
                "a correction angle between 0 and 360 degrees",
            ));
        }
        let duration_s = c.num("run.duration_s", Some(run.duration_s), 0.0, 0.0, true)?;
        let dt_s = c.num("run.dt_s", Some(run.dt_s), 0.0, 0.0, true)?;
        c.recorded_steps("run.dt_s", dt_s, duration_s)?;
        if mode == RunMode::Balance {
            let gains = match drive {
                Drive::Balance(b) => Some(b.gains),
                Drive::Constant(_) => None,
            };
            c.resolvable_step("run.dt_s", dt_s, &model, gains)?;
        }
        let initial = match mode {
            RunMode::Balance => {
                PlanarState::at_rest(std::f64::consts::PI - correction.to_radians())
            }
            RunMode::Standalone => PlanarState::default(),
        };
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
            integrator: run.integrator.unwrap_or_default(),
            rapier,
        })
    }
}
