//! Value checks that name the scene key they read.

use super::SceneError;
use aerotail::control::{ControlModel, PdGains};
use aerotail::planar::PlanarModel;
use std::path::Path;

/// Value checks that name the scene key.
pub(super) struct Checker<'a> {
    pub(super) file: &'a Path,
}

impl Checker<'_> {
    /// A step `dt` (key `key`) that records at most [`aerotail::blowup::MAX_RECORDED_STEPS`]
    /// samples over `duration_s`: refused here, before a run allocates anything.
    pub(super) fn recorded_steps(
        &self,
        key: &str,
        dt: f64,
        duration_s: f64,
    ) -> Result<f64, SceneError> {
        let max = aerotail::blowup::MAX_RECORDED_STEPS as f64;
        if duration_s / dt > max {
            let expected = format!(
                "at most {max:.0e} recorded steps: run.duration_s / {key} = {:.3e} (each step \
                 is 80 bytes in memory and about 220 bytes of planar.csv, 360 of rapier.csv)",
                duration_s / dt
            );
            return Err(self.invalid(key, dt, &expected));
        }
        if duration_s / dt < 0.5 {
            let expected = format!(
                "at least one step: a duration at least half {key} = {} s",
                aerotail::files::short(dt)
            );
            return Err(self.invalid("run.duration_s", duration_s, &expected));
        }
        Ok(dt)
    }

    /// A planar step `dt` (key `key`) that the integrator resolves: the balance problem's
    /// fastest rate is the pendulum's `√(G/Jb)` or the closed loop's (`s² + Kd s + Kp`: at most
    /// `√Kp` or `Kd`), and `dt` times it must stay within 1 (RK4 is stable to about 2.8; a
    /// larger step gives a trajectory that is not the model's, with no blow-up to see).
    pub(super) fn resolvable_step(
        &self,
        key: &str,
        dt: f64,
        model: &PlanarModel,
        gains: Option<PdGains>,
    ) -> Result<(), SceneError> {
        let m = ControlModel::of(model.params());
        let pendulum = (m.gravity_coefficient_nm / m.body_inertia_kg_m2)
            .abs()
            .sqrt();
        let (kp, kd) = gains.map_or((0.0, 0.0), |g| (g.kp.sqrt(), g.kd));
        let rate = pendulum.max(kp).max(kd);
        if rate.is_finite() && dt * rate > 1.0 {
            let expected = format!(
                "a step the integrator resolves: {key} × max(√(G/Jb), √kp, kd) ≤ 1, here \
                 at most {} s (√(G/Jb) = {}/s, √kp = {}/s, kd = {}/s)",
                aerotail::files::short(1.0 / rate),
                aerotail::files::short(pendulum),
                aerotail::files::short(kp),
                aerotail::files::short(kd)
            );
            return Err(self.invalid(key, dt, &expected));
        }
        Ok(())
    }

    pub(super) fn invalid(&self, key: &str, value: impl ToString, expected: &str) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            value: crate::files::shown(value.to_string()),
            expected: expected.to_string(),
        }
    }

    /// A fall tilt at `key`: a finite number of degrees above the start's tilt (`start_key` =
    /// `start_deg`); at or below it the run would begin as a fall.
    pub(super) fn fall_tilt(
        &self,
        key: &str,
        v: Option<f64>,
        start_key: &str,
        start_deg: f64,
    ) -> Result<Option<f64>, SceneError> {
        let Some(v) = v else {
            return Ok(None);
        };
        let v = self.num(key, Some(v), 0.0, 0.0, true)?;
        if v <= start_deg.abs() {
            return Err(self.invalid(
                key,
                v,
                &format!(
                    "a fall tilt above the start's {start_key} = {} degrees",
                    aerotail::files::short(start_deg)
                ),
            ));
        }
        Ok(Some(v))
    }

    pub(super) fn num(
        &self,
        key: &str,
        v: Option<f64>,
        default: f64,
        min: f64,
        strict: bool,
    ) -> Result<f64, SceneError> {
        let x = v.unwrap_or(default);
        let ok = x.is_finite() && if strict { x > min } else { x >= min };
        if ok {
            Ok(x)
        } else {
            let expected = format!("a finite number {} {min}", if strict { ">" } else { ">=" });
            Err(self.invalid(key, x, &expected))
        }
    }
}
