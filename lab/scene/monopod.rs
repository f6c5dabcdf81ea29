//! The `[rapier]` section: the one-tail monopod's options and pushes.

use super::check::Checker;
use super::{AirspeedSection, BaseSection, Drive, RapierCase, RapierSection, Scene, SceneError};
use aerotail::robots::monopod::{MonopodOptions, Push};
use aerotail::urdf::BaseMode;

impl Scene {
    /// The monopod options of the `[rapier]` section.
    pub(super) fn rapier_options(
        &self,
        c: &Checker,
        urdf: (String, String),
        drive: &Drive,
        correction_deg: f64,
        duration_s: f64,
    ) -> Result<RapierCase, SceneError> {
        let d = RapierSection::default();
        let r = self.content.rapier.as_ref().unwrap_or(&d);
        let Drive::Balance(ctl) = drive else {
            return Err(c.invalid(
                "controller.kind",
                "constant-torque",
                "computed-torque for a 3D monopod",
            ));
        };
        let defaults = MonopodOptions::default();
        let pushes = self.pushes(c, r)?;
        Ok(RapierCase {
            urdf_xml: urdf.0,
            urdf_file: urdf.1,
            options: MonopodOptions {
                base: match r.base.unwrap_or_default() {
                    BaseSection::Pinned => BaseMode::Pinned,
                    BaseSection::Contact => BaseMode::Contact,
                },
                correction_deg,
                dt_s: c.recorded_steps(
                    "rapier.dt_s",
                    c.num("rapier.dt_s", r.dt_s, defaults.dt_s, 0.0, true)?,
                    duration_s,
                )?,
                solver_iterations: r.solver_iterations.unwrap_or(defaults.solver_iterations),
                friction: c.num("rapier.friction", r.friction, defaults.friction, 0.0, false)?,
                pillar_half_width_m: c.num(
                    "rapier.pillar_half_width_m",
                    r.pillar_half_width_m,
                    defaults.pillar_half_width_m,
                    0.0,
                    true,
                )?,
                gains: ctl.gains,
                limits: ctl.limits,
                air: defaults.air,
                pushes,
                fall_tilt_deg: c.fall_tilt(
                    "rapier.fall_tilt_deg",
                    r.fall_tilt_deg,
                    "run.correction_deg",
                    correction_deg,
                )?,
                spin_only_airspeed: r.airspeed == Some(AirspeedSection::SpinOnly),
                ..defaults
            },
        })
    }

    /// `rapier.pushes`, then every `push_every_s` an impulse of `push_impulse_n_s` N s with
    /// alternating sign over the run, all in time order.
    fn pushes(&self, c: &Checker, r: &RapierSection) -> Result<Vec<Push>, SceneError> {
        let mut pushes: Vec<Push> = r
            .pushes
            .iter()
            .map(|p| Push {
                time_s: p.time_s,
                impulse_n_s: p.impulse_n_s,
            })
            .collect();
        let Some(every) = r.push_every_s else {
            return Ok(pushes);
        };
        let every = c.num("rapier.push_every_s", Some(every), 0.0, 0.0, true)?;
        let impulse = r.push_impulse_n_s.ok_or_else(|| {
            c.invalid(
                "rapier.push_impulse_n_s",
                "missing",
                "an impulse in N s with push_every_s",
            )
        })?;
        let n = (self.run_section().duration_s / every).floor() as usize;
        if n > 100_000 {
            return Err(c.invalid(
                "rapier.push_every_s",
                every,
                "at most 100000 pushes in the run",
            ));
        }
        for i in 1..=n {
            let sign = if i % 2 == 0 { -1.0 } else { 1.0 };
            pushes.push(Push {
                time_s: i as f64 * every,
                impulse_n_s: sign * impulse,
            });
        }
        pushes.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        Ok(pushes)
    }
}
