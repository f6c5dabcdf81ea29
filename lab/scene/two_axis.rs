//! The `[two_axis]` kind: the two-tail robot on its ball foot in 3D contact.

use super::check::Checker;
use super::{
    Case, ControllerKind, Drive, GustSection, ParamSet, RapierSetup, RunMode, Scene, SceneError,
    SweepParameter, TailSection, TwoAxisCase, TwoAxisSection,
};
use aerotail::control::{BalanceController, ControlModel, MotorLimits, PdGains};
use aerotail::planar::{PlanarModel, PlanarState, TailKind};
use aerotail::robots::two_axis::{Gust, Push3, TwoAxisOptions, TwoAxisRun, TwoAxisSim};

impl Scene {
    /// A case of a `[two_axis]` scene: the two-tail robot (the tail's `urdf`, or generated from
    /// the tail's and `[robot]`'s keys), its options, and the planar twin of the axis the start
    /// tilts most about as the case's planar model.
    pub(super) fn two_axis_case(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
        two: &TwoAxisSection,
    ) -> Result<Case, SceneError> {
        self.two_axis_exclusions(c)?;
        self.two_axis_supported(c, name, t)?;
        let (urdf_xml, urdf_file) = self.two_axis_urdf(c, set, name, t, value, two)?;
        let gains = self.gains(c, set)?;
        let limits = self.motor_limits(c)?;
        let (duration_s, dt_s) = self.run_steps(c)?;
        let options = self.two_axis_options(c, two, gains, limits, duration_s)?;
        let robot = TwoAxisCase {
            urdf_xml,
            urdf_file,
            twin_axis: TwoAxisRun::twin_axis(options.azimuth_deg),
            options,
        };
        let model = self.two_axis_twin(c, name, t, &robot, dt_s)?;
        let mut b = BalanceController::new(gains, ControlModel::of(model.params()));
        b.limits = limits;
        let (tilt_deg, azimuth_deg) = (robot.options.tilt_deg, robot.options.azimuth_deg);
        Ok(Case {
            tail_name: name.to_string(),
            tail_kind: t.kind,
            sweep_value: value,
            model,
            drive: Drive::Balance(b),
            initial: PlanarState::at_rest(
                std::f64::consts::PI + TwoAxisRun::twin_sign(azimuth_deg) * tilt_deg.to_radians(),
            ),
            duration_s,
            dt_s,
            integrator: self.run_section().integrator.unwrap_or_default(),
            rapier: Some(RapierSetup::TwoAxis(robot)),
            share: aerotail::robots::balance::TailShare::ONE,
        })
    }

    /// What `[two_axis]` replaces: `[rapier]` (the one-tail monopod), the stand-alone mode and
    /// the correction angle (the tilt is `two_axis.tilt_deg`).
    fn two_axis_exclusions(&self, c: &Checker) -> Result<(), SceneError> {
        let s = &self.content;
        if s.rapier.is_some() {
            return Err(c.invalid(
                "rapier",
                "set",
                "either [rapier] (the one-tail monopod) or [two_axis] (the two-tail robot), not both",
            ));
        }
        if self.run_section().mode == Some(RunMode::Standalone) {
            return Err(c.invalid("run.mode", "standalone", "balance with [two_axis]"));
        }
        if let Some(v) = self.run_section().correction_deg {
            return Err(c.invalid(
                "run.correction_deg",
                v,
                "nothing with [two_axis]: two_axis.tilt_deg is the starting tilt",
            ));
        }
        Ok(())
    }

    /// The sweep, tail kind and controller the two-tail robot runs: a body-mass sweep of a
    /// generated robot at most, tails with inducers, the computed-torque law.
    fn two_axis_supported(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
    ) -> Result<(), SceneError> {
        let s = &self.content;
        match (s.sweep.as_ref().map(|w| w.parameter), &t.urdf) {
            (None, _) | (Some(SweepParameter::BodyMassKg), None) => {}
            (Some(p), _) => {
                return Err(c.invalid(
                    "sweep.parameter",
                    p.name(),
                    "body_mass_kg (of a generated robot) with [two_axis]; sweep the tilt and \
                     azimuth with a [grid] on two_axis.tilt_deg and two_axis.azimuth_deg",
                ))
            }
        }
        if t.kind == TailKind::Rw {
            return Err(c.invalid(
                &format!("tails.{name}.kind"),
                "rw",
                "mass-drag or aerotail: the two-tail robot's tails have inducers",
            ));
        }
        if s.controller.kind == Some(ControllerKind::ConstantTorque) {
            return Err(c.invalid(
                "controller.kind",
                "constant-torque",
                "computed-torque for the two-axis robot",
            ));
        }
        Ok(())
    }

    /// The two-tail robot's URDF text and label: the tail's `urdf` file (no roll-tail height
    /// then), or the generator's robot from the scene's keys.
    fn two_axis_urdf(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
        two: &TwoAxisSection,
    ) -> Result<(String, String), SceneError> {
        match &t.urdf {
            Some(path) => {
                if let Some(h) = two.roll_tail_height_m {
                    return Err(c.invalid(
                        "two_axis.roll_tail_height_m",
                        h,
                        "nothing: the tail comes from the URDF file",
                    ));
                }
                self.urdf_file(c, name, t, path)
            }
            None => {
                let height = two
                    .roll_tail_height_m
                    .map(|h| c.num("two_axis.roll_tail_height_m", Some(h), 0.0, 0.0, true))
                    .transpose()?;
                self.generated_urdf(c, set, name, t, value, 2, height)
            }
        }
    }

    /// The two-axis run's options: the start, the 3D step, the pushes, the gust, the ground,
    /// the controller and the air.
    fn two_axis_options(
        &self,
        c: &Checker,
        two: &TwoAxisSection,
        gains: PdGains,
        limits: MotorLimits,
        duration_s: f64,
    ) -> Result<TwoAxisOptions, SceneError> {
        let (tilt_deg, azimuth_deg) = start(c, two)?;
        let defaults = TwoAxisOptions::default();
        let (three_d_dt, solver_iterations) = step(c, two, &defaults)?;
        let pushes = pushes(c, two)?;
        let gust = two.gust.map(|g| gust(c, g)).transpose()?;
        Ok(TwoAxisOptions {
            tilt_deg,
            azimuth_deg,
            dt_s: c.recorded_steps("two_axis.dt_s", three_d_dt, duration_s)?,
            solver_iterations,
            friction: c.num(
                "two_axis.friction",
                two.friction,
                defaults.friction,
                0.0,
                false,
            )?,
            gains,
            limits,
            compensation: two.compensation.unwrap_or_default().compensation(),
            air: self.air(c)?,
            gust,
            pushes,
            fall_tilt_deg: c.fall_tilt(
                "two_axis.fall_tilt_deg",
                two.fall_tilt_deg,
                "two_axis.tilt_deg",
                tilt_deg,
            )?,
            ..defaults
        })
    }

    /// The planar twin of the two-tail robot about `robot.twin_axis`, with a step the
    /// integrator resolves. The robot is loaded once here: its loader's errors are the
    /// scene's, before a run, and the planar twin needs its true J, G, It and drag.
    fn two_axis_twin(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
        robot: &TwoAxisCase,
        dt_s: f64,
    ) -> Result<PlanarModel, SceneError> {
        let robot_key = if t.urdf.is_some() {
            format!("tails.{name}.urdf")
        } else {
            format!("tails.{name}")
        };
        let robot_error = |e| self.robot_error(&robot_key, e);
        let sim =
            TwoAxisSim::from_urdf_str(&robot.urdf_xml, &robot.urdf_file, robot.options.clone())
                .map_err(robot_error)?;
        let params = sim
            .planar_twin(robot.twin_axis, t.kind)
            .map_err(robot_error)?;
        let model = PlanarModel::new(params).map_err(|e| self.model_error(name, true, e))?;
        c.resolvable_step("run.dt_s", dt_s, &model, Some(robot.options.gains))?;
        Ok(model)
    }
}

/// The starting tilt and its azimuth, degrees: a tilt in [0, 90), a finite azimuth.
fn start(c: &Checker, two: &TwoAxisSection) -> Result<(f64, f64), SceneError> {
    let tilt_deg = c.num("two_axis.tilt_deg", two.tilt_deg, 30.0, 0.0, false)?;
    if tilt_deg >= 90.0 {
        return Err(c.invalid("two_axis.tilt_deg", tilt_deg, "a tilt in [0, 90) degrees"));
    }
    let azimuth_deg = two.azimuth_deg.unwrap_or(0.0);
    if !azimuth_deg.is_finite() {
        return Err(c.invalid(
            "two_axis.azimuth_deg",
            azimuth_deg,
            "a finite angle, degrees",
        ));
    }
    Ok((tilt_deg, azimuth_deg))
}

/// The 3D step, s (in (0, 0.1]), and the solver's sub-steps per step.
fn step(
    c: &Checker,
    two: &TwoAxisSection,
    defaults: &TwoAxisOptions,
) -> Result<(f64, usize), SceneError> {
    let three_d_dt = c.num("two_axis.dt_s", two.dt_s, defaults.dt_s, 0.0, true)?;
    if three_d_dt > 0.1 {
        return Err(c.invalid("two_axis.dt_s", three_d_dt, "a time step in (0, 0.1] s"));
    }
    let solver_iterations = two.solver_iterations.unwrap_or(defaults.solver_iterations);
    if !(1..=aerotail::robots::monopod::MAX_SOLVER_ITERATIONS).contains(&solver_iterations) {
        return Err(c.invalid(
            "two_axis.solver_iterations",
            solver_iterations,
            &format!(
                "1 to {} sub-steps",
                aerotail::robots::monopod::MAX_SOLVER_ITERATIONS
            ),
        ));
    }
    Ok((three_d_dt, solver_iterations))
}

/// `two_axis.pushes`, checked, in time order.
fn pushes(c: &Checker, two: &TwoAxisSection) -> Result<Vec<Push3>, SceneError> {
    let mut pushes = Vec::with_capacity(two.pushes.len());
    for (k, p) in two.pushes.iter().enumerate() {
        let at = format!("two_axis.pushes[{k}]");
        let time_s = c.num(&format!("{at}.time_s"), Some(p.time_s), 0.0, 0.0, false)?;
        if let Some(x) = p.impulse_n_s.iter().find(|x| !x.is_finite()) {
            return Err(c.invalid(&format!("{at}.impulse_n_s"), x, "a finite impulse, N s"));
        }
        pushes.push(Push3 {
            time_s,
            impulse_n_s: p.impulse_n_s,
        });
    }
    pushes.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    Ok(pushes)
}

/// `two_axis.gust`, checked: a finite start, a positive duration, a finite peak wind.
fn gust(c: &Checker, g: GustSection) -> Result<Gust, SceneError> {
    if !g.start_s.is_finite() {
        return Err(c.invalid("two_axis.gust.start_s", g.start_s, "a finite time, s"));
    }
    let duration_s = c.num(
        "two_axis.gust.duration_s",
        Some(g.duration_s),
        0.0,
        0.0,
        true,
    )?;
    if let Some(x) = g.peak_m_s.iter().find(|x| !x.is_finite()) {
        return Err(c.invalid("two_axis.gust.peak_m_s", x, "a finite wind, m/s"));
    }
    Ok(Gust {
        start_s: g.start_s,
        duration_s,
        peak_m_s: g.peak_m_s,
    })
}
