//! The `[balance]` kind: any robot with tails on its support in contact (`aerotail balance`'s
//! runner), from a scene, so that its start, step, pose and pushes can be swept and sharded.

use super::check::Checker;
use super::{
    BalanceCase, BalanceSection, Case, ControllerKind, Drive, HeldSection, ParamSet, RapierSetup,
    RobotSection, Scene, SceneError,
};
use aerotail::control::{BalanceController, ControlModel, MotorLimits};
use aerotail::planar::{Integrator, PlanarModel, PlanarState, TailKind};
use aerotail::robots::balance::{BalanceOptions, BalanceSim, HeldJoints, Support};
use aerotail::robots::two_axis::Push3;
use aerotail::urdf::InertiaCheck;
use std::path::{Path, PathBuf};

/// The planar twin's step, s (RK4), as `aerotail balance`'s twin comparison.
pub const BALANCE_PLANAR_DT_S: f64 = 1e-4;

/// The run's length when `balance.duration_s` is not given, s (as `aerotail balance`).
pub const BALANCE_DURATION_S: f64 = 5.0;

impl Scene {
    /// The one case of a `[balance]` scene: the robot, its support and options, and the planar
    /// twin of the tail whose axis the start tilts about most as the case's planar model. The
    /// robot is loaded here, so that what the runner refuses is the scene's error, on its key.
    pub(super) fn balance_case(
        &self,
        c: &Checker,
        set: ParamSet,
        b: &BalanceSection,
    ) -> Result<Case, SceneError> {
        self.balance_exclusions(c)?;
        let support = Support::parse(&b.support).map_err(|e| {
            c.invalid(
                "balance.support",
                &b.support,
                &format!("a support `LINK` or `LINK,LINK` ({e})"),
            )
        })?;
        let (urdf_xml, urdf_file) = self.balance_urdf(c, &b.urdf)?;
        let gains = self.gains(c, set)?;
        let mut options = balance_options(c, b, &support)?;
        options.gains = gains;
        options.air = self.air(c)?;
        let duration = c.num(
            "balance.duration_s",
            b.duration_s,
            BALANCE_DURATION_S,
            0.0,
            true,
        )?;
        let min_pushes = crate::experiments::balance::MIN_PUSHES_S;
        let pushes_s = b
            .pushes_s
            .map(|p| c.num("balance.pushes_s", Some(p), 0.0, min_pushes, true))
            .transpose()?;
        let push = b
            .push_n_s
            .map(|p| c.num("balance.push_n_s", Some(p), 0.0, 0.0, false))
            .transpose()?;
        let duration_s = pushes_s.map_or(duration, |p| duration.max(p));
        let key = match pushes_s {
            Some(p) if p > duration => "balance.pushes_s",
            _ => "balance.duration_s",
        };
        steps(c, key, options.dt_s, duration_s)?;
        let load = |o: BalanceOptions| {
            BalanceSim::from_urdf_str(&urdf_xml, &urdf_file, support.clone(), o)
                .map_err(|e| self.robot_error(balance_key(&e.to_string()), e))
        };
        // The explicit pushes are checked against the robot's mass below, on their keys.
        let sim = load(BalanceOptions {
            pushes: Vec::new(),
            ..options.clone()
        })?;
        let mass = sim.model().mass_kg;
        let push_n_s = push.unwrap_or(0.05 * mass);
        let bound = |key: &str, j: f64| match aerotail::robots::balance::push_bound_error(
            j,
            mass,
            options.dt_s,
        ) {
            Some(why) => Err(c.invalid(key, j, &why)),
            None => Ok(()),
        };
        match (pushes_s, push) {
            (Some(_), _) => bound("balance.push_n_s", push_n_s)?,
            (None, Some(j)) => {
                return Err(c.invalid(
                    "balance.push_n_s",
                    j,
                    "nothing without balance.pushes_s (the random pushes' impulse)",
                ))
            }
            (None, None) => {}
        }
        for (k, p) in b.pushes.iter().enumerate() {
            let norm = aerotail::robots::balance::impulse_norm(p.impulse_n_s);
            bound(&format!("balance.pushes[{k}].impulse_n_s"), norm)?;
        }
        if let Some(p) = pushes_s {
            options
                .pushes
                .extend(crate::experiments::two_axis::random_pushes(p, push_n_s, 7));
            options.pushes.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        }
        let twin_axis = crate::experiments::balance::twin_axis(&sim);
        let e0 = crate::experiments::balance::start_errors_rad(&sim)[twin_axis];
        let tail_name = sim.model().tail_joints[twin_axis].clone();
        let params = sim
            .planar_twin(twin_axis, TailKind::MassDrag)
            .map_err(|e| self.robot_error("balance.urdf", e))?;
        let model = PlanarModel::new(params).map_err(|e| self.robot_error("balance.urdf", e))?;
        c.resolvable_step("controller", BALANCE_PLANAR_DT_S, &model, Some(gains))?;
        // The twin's tail is the tail through its share of the line, and so is its motor.
        let share = sim.twin_share(twin_axis);
        let mut law = BalanceController::new(gains, ControlModel::of(model.params()));
        law.limits = share.limits(options.limits);
        Ok(Case {
            tail_name,
            tail_kind: TailKind::MassDrag,
            sweep_value: None,
            model,
            drive: Drive::Balance(law),
            initial: PlanarState::at_rest(std::f64::consts::PI + e0),
            duration_s,
            dt_s: BALANCE_PLANAR_DT_S,
            integrator: Integrator::Rk4,
            rapier: Some(RapierSetup::Balance(BalanceCase {
                urdf_xml,
                urdf_file,
                support,
                options,
                twin_axis,
                pushes_s,
                push_n_s,
            })),
            share,
        })
    }

    /// What `[balance]` replaces: the tails of `[tails]`, `[run]`, `[robot]`, the 3D sections of
    /// the monopod and the two-tail robot, the `[sweep]` (use a `[grid]`), and the
    /// controller's other drives and limits (the motors' limits are `balance.max_*`).
    fn balance_exclusions(&self, c: &Checker) -> Result<(), SceneError> {
        let s = &self.content;
        let ctl = &s.controller;
        let given = [
            (
                "tails",
                !s.tails.is_empty(),
                ": its tails' joints are balance.tails",
            ),
            (
                "run",
                s.run.is_some(),
                ": its length and step are balance.duration_s, dt_s",
            ),
            (
                "robot",
                s.robot != RobotSection::default(),
                ": the robot is balance.urdf",
            ),
            ("rapier", s.rapier.is_some(), ""),
            ("two_axis", s.two_axis.is_some(), ""),
            ("sweep", s.sweep.is_some(), ": vary its keys with a [grid]"),
            ("controller.torque_nm", ctl.torque_nm.is_some(), ""),
            (
                "controller.max_torque_nm",
                ctl.max_torque_nm.is_some(),
                ": the motors' limit is balance.max_torque_nm",
            ),
            (
                "controller.max_speed_rad_s",
                ctl.max_speed_rad_s.is_some(),
                ": the motors' limit is balance.max_speed_rad_s",
            ),
        ];
        if let Some((key, _, why)) = given.iter().find(|(_, g, _)| *g) {
            return Err(c.invalid(key, "set", &format!("nothing with [balance]{why}")));
        }
        if s.controller.kind == Some(ControllerKind::ConstantTorque) {
            return Err(c.invalid(
                "controller.kind",
                "constant-torque",
                "computed-torque with [balance]",
            ));
        }
        Ok(())
    }

    /// `balance.urdf`: its text and resolved path (relative to the scene's folder, else to the
    /// working directory).
    fn balance_urdf(&self, c: &Checker, path: &str) -> Result<(String, String), SceneError> {
        let key = "balance.urdf";
        let base = self.file.parent().unwrap_or(Path::new("."));
        let resolved = [base.join(path), PathBuf::from(path)]
            .into_iter()
            .find(|p| !path.is_empty() && p.is_file());
        let Some(resolved) = resolved else {
            return Err(c.invalid(
                key,
                path,
                "an existing URDF file (relative to the scene or the working directory)",
            ));
        };
        let xml = aerotail::files::read_text_bounded(&resolved, aerotail::files::MAX_URDF_BYTES)
            .map_err(|e| c.invalid(key, resolved.display(), &e.to_string()))?;
        Ok((xml, resolved.display().to_string()))
    }
}

/// The key a balance runner's error is about: its `--flag` (the command line's names), else
/// the robot.
fn balance_key(message: &str) -> &'static str {
    let keys = [
        ("--support", "balance.support"),
        ("--joint", "balance.joints"),
        ("--tail", "balance.tails"),
        ("tilt_deg", "balance.tilt_deg"),
        ("azimuth_deg", "balance.azimuth_deg"),
    ];
    keys.iter()
        .find(|(flag, _)| message.contains(flag))
        .map_or("balance.urdf", |(_, key)| key)
}

/// The runner's options from `[balance]`, each checked on its key (the gains and the air are
/// the scene's, set by the caller).
fn balance_options(
    c: &Checker,
    b: &BalanceSection,
    support: &Support,
) -> Result<BalanceOptions, SceneError> {
    let d = BalanceOptions::default();
    let line = matches!(support, Support::Line(..));
    let tilt_deg = b.tilt_deg.unwrap_or(d.tilt_deg);
    let tilt_ok = if line {
        tilt_deg.abs() < 90.0
    } else {
        (0.0..90.0).contains(&tilt_deg)
    };
    if !tilt_ok {
        let expected = if line {
            "a signed tilt in (-90, 90) degrees (a line of feet)"
        } else {
            "a tilt in [0, 90) degrees (a point foot)"
        };
        return Err(c.invalid("balance.tilt_deg", tilt_deg, expected));
    }
    let azimuth_deg = b.azimuth_deg.unwrap_or(0.0);
    if !azimuth_deg.is_finite() || (line && azimuth_deg != 0.0) {
        let expected = if line {
            "0 (a line of feet tilts about the line: give a signed balance.tilt_deg)"
        } else {
            "a finite angle, degrees"
        };
        return Err(c.invalid("balance.azimuth_deg", azimuth_deg, expected));
    }
    let dt_s = c.num("balance.dt_s", b.dt_s, d.dt_s, 0.0, true)?;
    if dt_s > 0.1 {
        return Err(c.invalid("balance.dt_s", dt_s, "a time step in (0, 0.1] s"));
    }
    let solver_iterations = b.solver_iterations.unwrap_or(d.solver_iterations);
    let max = aerotail::robots::monopod::MAX_SOLVER_ITERATIONS;
    if !(1..=max).contains(&solver_iterations) {
        return Err(c.invalid(
            "balance.solver_iterations",
            solver_iterations,
            &format!("1 to {max} sub-steps"),
        ));
    }
    let limit =
        |key: &str, v: Option<f64>| v.map(|v| c.num(key, Some(v), 0.0, 0.0, true)).transpose();
    let mut joint_positions = Vec::with_capacity(b.joints.len());
    for (name, &q) in &b.joints {
        if !q.is_finite() {
            return Err(c.invalid(
                &format!("balance.joints.{name}"),
                q,
                "a finite position, rad (m for a slider)",
            ));
        }
        joint_positions.push((name.clone(), q));
    }
    if let Some(tails) = &b.tails {
        if let Some(t) = tails.iter().find(|t| t.trim().is_empty()) {
            return Err(c.invalid("balance.tails", format!("{t:?}"), "joint names"));
        }
    }
    if line && b.compensation.is_some() {
        return Err(c.invalid(
            "balance.compensation",
            "set",
            "nothing on a line of feet (the two-axis law's variants are a point foot's)",
        ));
    }
    Ok(BalanceOptions {
        tilt_deg,
        azimuth_deg,
        dt_s,
        solver_iterations,
        friction: c.num("balance.friction", b.friction, d.friction, 0.0, false)?,
        limits: MotorLimits {
            max_torque_nm: limit("balance.max_torque_nm", b.max_torque_nm)?,
            max_speed_rad_s: limit("balance.max_speed_rad_s", b.max_speed_rad_s)?,
            dc: None,
        },
        compensation: b.compensation.unwrap_or_default().compensation(),
        pushes: pushes(c, b)?,
        fall_tilt_deg: c.fall_tilt(
            "balance.fall_tilt_deg",
            b.fall_tilt_deg,
            "balance.tilt_deg",
            tilt_deg,
        )?,
        held: match b.held.unwrap_or_default() {
            HeldSection::Fused => HeldJoints::Fused,
            HeldSection::Pd => HeldJoints::STIFF_PD,
        },
        tail_joints: b.tails.clone(),
        inertia_check: if b.lenient_inertia.unwrap_or(false) {
            InertiaCheck::Warn
        } else {
            InertiaCheck::Strict
        },
        joint_positions,
        ..d
    })
}

/// `balance.pushes`, checked, in time order.
fn pushes(c: &Checker, b: &BalanceSection) -> Result<Vec<Push3>, SceneError> {
    let mut pushes = Vec::with_capacity(b.pushes.len());
    for (k, p) in b.pushes.iter().enumerate() {
        let at = format!("balance.pushes[{k}]");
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

/// The run's steps: at least one, and at most what a run records, in 3D (`balance.dt_s`) and
/// for the planar twin ([`BALANCE_PLANAR_DT_S`]); `key` is the run's length's
/// (`balance.duration_s`, or `balance.pushes_s` when it is longer).
fn steps(c: &Checker, key: &str, dt_s: f64, duration_s: f64) -> Result<(), SceneError> {
    use aerotail::files::short;
    let max = aerotail::blowup::MAX_RECORDED_STEPS as f64;
    if duration_s / dt_s < 0.5 {
        return Err(c.invalid(
            key,
            duration_s,
            &format!("at least one step of balance.dt_s = {} s", short(dt_s)),
        ));
    }
    let planar = duration_s / BALANCE_PLANAR_DT_S;
    if duration_s / dt_s > max || planar > max {
        return Err(c.invalid(
            key,
            duration_s,
            &format!(
                "at most {max:.0e} recorded steps, in 3D (balance.dt_s = {} s: {:.3e} steps) and \
                 for the planar twin ({BALANCE_PLANAR_DT_S} s): at most {} s",
                short(dt_s),
                duration_s / dt_s,
                short(max * dt_s.min(BALANCE_PLANAR_DT_S))
            ),
        ));
    }
    Ok(())
}
