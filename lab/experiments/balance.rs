//! `aerotail balance`: any robot with tails on its support ([`aerotail::robots::balance`]), from
//! a tilt and under pushes, against each axis's planar twin (`crate::report` writes
//! `summary.json`, `trajectory.csv` and `balance.png`).

use std::path::PathBuf;

use serde::Serialize;

use aerotail::planar::TailKind;
use aerotail::robots::balance::{
    BalanceModel, BalanceOptions, BalanceRun, BalanceSample, BalanceSim, HeldJoints, Support,
};
use aerotail::robots::monopod::RobotError;

use super::two_axis::{planar_twin_run, random_pushes};
use super::{interpolate, SETTLE_BAND_DEG};

/// The longest twin comparison, s (the twins are runs from the tilt without pushes).
pub const TWIN_DURATION_S: f64 = 5.0;

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct BalanceRequest {
    /// The URDF (its folder holds its meshes).
    pub urdf: PathBuf,
    /// The support.
    pub support: Support,
    /// The run's options (its pushes are added from [`Self::pushes_s`]).
    pub options: BalanceOptions,
    /// The run's length, s.
    pub duration_s: f64,
    /// Random pushes every 2 s from 1 s to this time less 1 s (the run lasts at least this
    /// long); `None`: none.
    pub pushes_s: Option<f64>,
    /// Each push's impulse, N·s; `None`: the robot's mass times 0.05 m/s.
    pub push_n_s: Option<f64>,
}

/// The earliest `pushes_s` that gives a push: the first is at 1 s, the last at least 1 s before
/// `pushes_s`. Pushes come every 2 s, and a run has at most
/// [`aerotail::blowup::MAX_RECORDED_STEPS`] steps of at most 0.1 s, so a run has at most 5e5
/// pushes (and at most one per step).
pub const MIN_PUSHES_S: f64 = 2.0;

/// What `aerotail balance` is: the label of an error about its flags.
const COMMAND: &str = "aerotail balance";

impl BalanceRequest {
    /// The request's step and pushes, as `aerotail balance`'s flags name them (`--dt-s`,
    /// `--duration-s`, `--pushes-s`, `--push-n-s`): checked before anything is loaded,
    /// allocated or run. The run lasts `max(--duration-s, --pushes-s)` at `--dt-s`: 1 to
    /// [`aerotail::blowup::MAX_RECORDED_STEPS`] steps.
    pub fn check(&self) -> Result<(), String> {
        use aerotail::files::short;
        let dt = self.options.dt_s;
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(format!(
                "--dt-s = {}: expected a time step in (0, 0.1] s",
                short(dt)
            ));
        }
        let d = self.duration_s;
        if !(d.is_finite() && d > 0.0) {
            return Err(format!(
                "--duration-s = {}: expected a finite duration > 0 s",
                short(d)
            ));
        }
        if let Some(p) = self.pushes_s {
            if !(p.is_finite() && p > MIN_PUSHES_S) {
                return Err(format!(
                    "--pushes-s = {}: expected a finite time > {MIN_PUSHES_S} s (pushes every 2 s \
                     from 1 s to --pushes-s less 1 s: none before it)",
                    short(p)
                ));
            }
        }
        if let Some(j) = self.push_n_s {
            if self.pushes_s.is_none() {
                return Err("--push-n-s applies only with --pushes-s".into());
            }
            if !(j.is_finite() && j >= 0.0) {
                return Err(format!(
                    "--push-n-s = {}: expected a finite impulse >= 0 N s",
                    short(j)
                ));
            }
        }
        let (flag, length) = match self.pushes_s {
            Some(p) if p > d => ("--pushes-s", p),
            _ => ("--duration-s", d),
        };
        let steps = (length / dt).round();
        let max = aerotail::blowup::MAX_RECORDED_STEPS as f64;
        if !(1.0..=max).contains(&steps) {
            return Err(format!(
                "{flag} / --dt-s = {} / {} = {:.3e} steps: expected 1 to {max:.0e} steps (the \
                 run records every step): at most {} s at this --dt-s",
                short(length),
                short(dt),
                length / dt,
                short(format!("{:.4e}", max * dt).parse().unwrap_or(max * dt))
            ));
        }
        Ok(())
    }
}

fn flag_error(message: String) -> RobotError {
    RobotError::Structure {
        file: COMMAND.into(),
        message,
    }
}

/// One axis against its planar twin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TwinRow {
    /// The tail's joint.
    pub tail_joint: String,
    /// The 3D run's start: tilt on this axis alone, degrees.
    pub tilt_deg: f64,
    /// RMS of the 3D error on the axis less the twin's `θ1 − π`, degrees.
    pub rms_deg: f64,
    /// Peak |torque| of the tail's motor (3D, twin), N·m: the twin's in the tail's units, its
    /// torque on the axis over the tail's share of it
    /// ([`aerotail::robots::balance::TailShare::to_tail`]).
    pub peak_torque_nm: [f64; 2],
    /// Motor energy (3D, twin), J.
    pub energy_j: [f64; 2],
    /// The comparison's length, s.
    pub duration_s: f64,
    /// Why the comparison could not be made (its 3D run blew up, or no twin has this axis's
    /// `J` and `G`), or `None`.
    pub error: Option<String>,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BalanceSummary {
    /// The URDF.
    pub urdf: String,
    /// `point` or `line`.
    pub support_kind: &'static str,
    /// The support's links.
    pub support: Vec<String>,
    /// Did not fall, no error, and ended within ±[`SETTLE_BAND_DEG`].
    pub balanced: bool,
    /// When it fell, s.
    pub fell_at_s: Option<f64>,
    /// The first time after which the tilt stayed within ±[`SETTLE_BAND_DEG`], s (`None`: never).
    pub settle_time_s: Option<f64>,
    /// Tilt at the end, degrees.
    pub final_tilt_deg: f64,
    /// Largest |tilt|, degrees.
    pub max_tilt_deg: f64,
    /// Peak |torque| per tail, N·m.
    pub peak_torque_nm: Vec<f64>,
    /// Peak |spin| per tail, rad/s.
    pub peak_tail_speed_rad_s: Vec<f64>,
    /// Motor energy `∫|τ ω2| dt` per tail, J (the paper's mechanical work).
    pub energy_j: Vec<f64>,
    /// The supply's draw per tail through a driver without regeneration,
    /// `∫ max(0, τ ω2 + i² R) dt`, J (`R` of `--motor`; without one, an ideal torque source).
    pub electrical_j: Vec<f64>,
    /// The draw per tail through a regenerating driver, `∫ (τ ω2 + i² R) dt`, J.
    pub electrical_regen_j: Vec<f64>,
    /// Largest sliding of a support's material point at its contact, mm (0: rolling).
    pub max_slip_mm: f64,
    /// Each support foot's least normal force over the run, N (after the contact formed), and
    /// when it lifted off, s (`None`: it never did): the support's order, one foot on a point.
    pub min_foot_normal_force_n: Vec<f64>,
    /// See [`BalanceSummary::min_foot_normal_force_n`].
    pub lift_off_s: Vec<Option<f64>>,
    /// The law's model.
    pub model: BalanceModel,
    /// How the other joints were held.
    pub held: String,
    /// Initial tilt, degrees.
    pub tilt_deg: f64,
    /// Its azimuth, degrees (point).
    pub azimuth_deg: f64,
    /// The run's length asked for, s.
    pub duration_s: f64,
    /// The last sample's time, s.
    pub end_s: f64,
    /// How many pushes, and each one's impulse, N·s.
    pub pushes: usize,
    /// Each push's impulse, N·s.
    pub push_n_s: f64,
    /// Each axis against its planar twin.
    pub twin: Vec<TwinRow>,
    /// What the load and the placement noticed.
    pub warnings: Vec<String>,
    /// Why the run stopped early (a blow-up), or `None`.
    pub error: Option<String>,
}

/// A balance run's outcome: the summary and the run.
pub struct BalanceOutcome {
    /// `summary.json`.
    pub summary: BalanceSummary,
    /// The run.
    pub run: BalanceRun,
}

fn sim(r: &BalanceRequest, o: BalanceOptions) -> Result<BalanceSim, RobotError> {
    BalanceSim::from_urdf_file(&r.urdf, r.support.clone(), o)
}

/// Runs the request: the main run (tilt and pushes), then each axis's twin.
pub fn run(r: &BalanceRequest) -> Result<BalanceOutcome, RobotError> {
    r.check().map_err(flag_error)?;
    let first = sim(r, r.options.clone())?;
    let mass = first.model().mass_kg;
    let push = r.push_n_s.unwrap_or(0.05 * mass);
    if r.pushes_s.is_some() {
        let why = aerotail::robots::balance::push_bound_error(push, mass, r.options.dt_s);
        if let Some(why) = why {
            return Err(flag_error(format!("--push-n-s = {why}")));
        }
    }
    let duration = r.pushes_s.map_or(r.duration_s, |p| r.duration_s.max(p));
    let mut o = r.options.clone();
    if let Some(p) = r.pushes_s {
        o.pushes.extend(random_pushes(p, push, 7));
        o.pushes.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    }
    let pushes = o.pushes.len();
    let main = if pushes > 0 {
        sim(r, o.clone())?
    } else {
        first
    };
    let model = main.model().clone();
    let warnings = main.warnings().to_vec();
    let tails = main.tail_count();
    let (run, error) = main.run_to_failure(duration);
    let mut twin = Vec::new();
    for i in 0..tails {
        twin.push(twin_of(r, i).unwrap_or_else(|e| TwinRow {
            tail_joint: model.tail_joints[i].clone(),
            tilt_deg: f64::NAN,
            rms_deg: f64::NAN,
            peak_torque_nm: [f64::NAN; 2],
            energy_j: [f64::NAN; 2],
            duration_s: 0.0,
            error: Some(e.to_string()),
        }));
    }
    let summary = summarise(r, &o, &run, error, model, warnings, twin, duration, push);
    Ok(BalanceOutcome { summary, run })
}

#[allow(clippy::too_many_arguments)]
fn summarise(
    r: &BalanceRequest,
    o: &BalanceOptions,
    run: &BalanceRun,
    error: Option<RobotError>,
    model: BalanceModel,
    warnings: Vec<String>,
    twin: Vec<TwinRow>,
    duration_s: f64,
    push_n_s: f64,
) -> BalanceSummary {
    let s = &run.samples;
    let n = model.tail_joints.len();
    let last = s.last().copied().unwrap_or_default();
    let peak = |f: &dyn Fn(&BalanceSample) -> f64| s.iter().map(f).fold(0.0, f64::max);
    let outside = s.iter().rposition(|x| x.tilt_deg.abs() > SETTLE_BAND_DEG);
    let settle = match outside {
        None if s.is_empty() => None,
        None => Some(0.0),
        Some(i) if i + 1 < s.len() => Some(s[i + 1].t),
        Some(_) => None,
    };
    let balanced =
        error.is_none() && run.fell_at_s.is_none() && last.tilt_deg.abs() <= SETTLE_BAND_DEG;
    BalanceSummary {
        urdf: r.urdf.display().to_string(),
        support_kind: match r.support {
            Support::Point(_) => "point",
            Support::Line(..) => "line",
        },
        support: model.support.clone(),
        balanced,
        fell_at_s: run.fell_at_s,
        settle_time_s: if balanced { settle } else { None },
        final_tilt_deg: last.tilt_deg,
        max_tilt_deg: peak(&|x| x.tilt_deg.abs()),
        peak_torque_nm: (0..n).map(|i| peak(&|x| x.torque_nm[i].abs())).collect(),
        peak_tail_speed_rad_s: (0..n)
            .map(|i| peak(&|x| x.tail_speed_rad_s[i].abs()))
            .collect(),
        energy_j: last.energy_abs_j[..n].to_vec(),
        electrical_j: last.energy_drawn_j[..n].to_vec(),
        electrical_regen_j: last.energy_regen_j[..n].to_vec(),
        max_slip_mm: 1e3 * last.contact_slip_m,
        min_foot_normal_force_n: (0..model.support.len())
            .map(|k| {
                // From the first step that carried weight (the contact forms in the first).
                let from = s.iter().position(|x| x.foot_normal_force_n[k] > 0.0);
                from.map_or(0.0, |i| {
                    s[i..]
                        .iter()
                        .map(|x| x.foot_normal_force_n[k])
                        .fold(f64::INFINITY, f64::min)
                })
            })
            .collect(),
        lift_off_s: run.lift_off_s()[..model.support.len()].to_vec(),
        model,
        held: match o.held {
            HeldJoints::Pd {
                frequency_hz,
                damping_ratio,
            } => format!(
                "motors to the start pose, {frequency_hz} Hz, damping ratio {damping_ratio}"
            ),
            HeldJoints::Fused => "fused (fixed)".into(),
        },
        tilt_deg: o.tilt_deg,
        azimuth_deg: o.azimuth_deg,
        duration_s,
        end_s: last.t,
        pushes: o.pushes.len(),
        push_n_s,
        twin,
        warnings,
        error: error.map(|e| e.to_string()),
    }
}

/// Tail `i`'s axis alone against its planar twin: a 3D run tilted on that axis only (a point's
/// azimuth turned to it; a line's run as asked), without pushes, for at most
/// [`TWIN_DURATION_S`].
pub fn twin_of(r: &BalanceRequest, i: usize) -> Result<TwinRow, RobotError> {
    let mut o = r.options.clone();
    o.pushes.clear();
    if let Support::Point(_) = r.support {
        // The axes at upright: the start pose at no tilt.
        let upright = sim(
            r,
            BalanceOptions {
                tilt_deg: 0.0,
                ..o.clone()
            },
        )?;
        let rot = upright.start_root_link_pose().rotation
            * upright.robot().links[&upright.robot().root_link]
                .pose_in_body
                .rotation
                .inverse();
        let a = rot * upright.law().axes_local[i];
        // A turn about `a` by the tilt tips the top towards `a × z`.
        o.azimuth_deg = (-a.x).atan2(a.y).to_degrees();
    }
    let s = sim(r, o.clone())?;
    let gains = s.gains();
    let params = s.planar_twin(i, TailKind::MassDrag)?;
    let share = s.twin_share(i);
    let joint = s.model().tail_joints[i].clone();
    let duration = r.duration_s.min(TWIN_DURATION_S);
    let run = s.run(duration)?;
    let e0 = run.samples[0].error_deg[i].to_radians();
    // The twin's motor is the 3D motor through the share (its limits on the line's torque).
    let limits = share.limits(o.limits);
    let planar: Vec<_> = planar_twin_run(params, gains, limits, e0, duration)?
        .iter()
        .map(|x| share.to_tail(x))
        .collect();
    let n = run.samples.len().max(1) as f64;
    let rms = (run
        .samples
        .iter()
        .map(|x| {
            let p = interpolate(&planar, x.t, |s| s.theta1 - std::f64::consts::PI).to_degrees();
            (x.error_deg[i] - p).powi(2)
        })
        .sum::<f64>()
        / n)
        .sqrt();
    let peak3 = run
        .samples
        .iter()
        .map(|x| x.torque_nm[i].abs())
        .fold(0.0, f64::max);
    let peakp = planar.iter().map(|s| s.tau_motor.abs()).fold(0.0, f64::max);
    Ok(TwinRow {
        tail_joint: joint,
        tilt_deg: e0.to_degrees(),
        rms_deg: rms,
        peak_torque_nm: [peak3, peakp],
        energy_j: [
            run.samples.last().map_or(0.0, |x| x.energy_abs_j[i]),
            planar.last().map_or(0.0, |s| s.energy_abs),
        ],
        duration_s: duration,
        error: None,
    })
}

/// The error on each tail's axis at the sim's start, rad (what its first step's law reads;
/// a line's second is 0).
pub fn start_errors_rad(sim: &BalanceSim) -> [f64; 2] {
    sim.law().command(&sim.reading()).error_rad
}

/// The tail whose axis a run seen in the planar columns follows ([`as_planar`]): a line's one
/// tail; on a point, the tail whose axis the start tilts about most (the first on a tie).
pub fn twin_axis(sim: &BalanceSim) -> usize {
    match sim.support() {
        Support::Line(..) => 0,
        Support::Point(_) => {
            let e = start_errors_rad(sim);
            usize::from(e[1].abs() > e[0].abs())
        }
    }
}

/// A balance run in the planar model's columns, seen from the tail on `axis` (as
/// [`aerotail::robots::two_axis::TwoAxisRun::as_planar`] sees the two-tail robot), for comparing
/// with that axis's planar twin ([`BalanceSim::planar_twin`]) and for the metrics every engine
/// shares:
/// - `θ1 − π` is the tilt: a line's signed turn about it (its one error); on a point the whole
///   tilt, signed as the error on `axis` at the start while the errors stay on the start's side
///   (their projection on the start's errors), and the other sign past it (with no start
///   error, the sign of the error on `axis`): on an axis it is the error on that axis;
/// - `ω1` its rate and `ω2` the motor's (the rate of its angle), central differences,
///   one-sided at the ends;
/// - `θ2` (the motor's angle), the tail speed, `τ_motor` and `τ_aero` are `axis`'s tail's;
/// - the energies are every motor's (the robot's): `∫|τ ω2| dt` as the run sums it, and the
///   signed work `Σ τ Δθ2` over the steps.
///
/// The foot columns hold the support's normal force and friction ratio, and (point) the error
/// on the other axis as the roll; slips, lift and yaw are zero (the support's sliding is in
/// the run's samples, `trajectory.csv`).
pub fn as_planar(
    run: &BalanceRun,
    support: &Support,
    axis: usize,
) -> aerotail::robots::monopod::MonopodRun {
    use aerotail::robots::monopod::{FootSample, MonopodRun};
    let i = axis.min(1);
    let s = &run.samples;
    let n = s.len();
    let start = s.first().map_or([0.0; 2], |x| x.error_deg);
    let sign = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
    let theta1: Vec<f64> = s
        .iter()
        .map(|x| {
            let lean = match support {
                Support::Line(..) => x.tilt_deg,
                Support::Point(_) => {
                    let along = x.error_deg[0] * start[0] + x.error_deg[1] * start[1];
                    let side = if start == [0.0; 2] {
                        sign(x.error_deg[i])
                    } else {
                        sign(start[i]) * sign(along)
                    };
                    side * x.tilt_deg.abs()
                }
            };
            std::f64::consts::PI + lean.to_radians()
        })
        .collect();
    let rate = |v: &dyn Fn(usize) -> f64, k: usize| -> f64 {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n.saturating_sub(1)));
        if b > a {
            (v(b) - v(a)) / (s[b].t - s[a].t)
        } else {
            0.0
        }
    };
    let tails = if matches!(support, Support::Line(..)) {
        1
    } else {
        2
    };
    let mut signed = 0.0;
    let mut samples = Vec::with_capacity(n);
    let mut foot = Vec::with_capacity(n);
    for (k, x) in s.iter().enumerate() {
        samples.push(aerotail::planar::Sample {
            t: x.t,
            theta1: theta1[k],
            omega1: rate(&|j| theta1[j], k),
            theta2: x.motor_angle_rad[i],
            omega2: rate(&|j| s[j].motor_angle_rad[i], k),
            tail_speed: x.tail_speed_rad_s[i],
            tau_motor: x.torque_nm[i],
            tau_aero: x.aero_torque_nm[i],
            energy_abs: x.energy_abs_j[..tails].iter().sum(),
            energy_signed: signed,
        });
        if let Some(next) = s.get(k + 1) {
            signed += (0..tails)
                .map(|j| x.torque_nm[j] * (next.motor_angle_rad[j] - x.motor_angle_rad[j]))
                .sum::<f64>();
        }
        foot.push(FootSample {
            normal_force_n: x.normal_force_n,
            friction_ratio: x.friction_ratio,
            slip_x_m: 0.0,
            slip_y_m: 0.0,
            lift_m: 0.0,
            roll_deg: if tails == 2 { x.error_deg[1 - i] } else { 0.0 },
            yaw_deg: 0.0,
        });
    }
    MonopodRun {
        samples,
        foot,
        fell_at_s: run.fell_at_s,
    }
}

/// A `[balance]` case's 3D run: what the law's model was, what the load noticed, the samples
/// (up to the step before a blow-up) and the blow-up.
pub struct CaseRun {
    /// The law's model.
    pub model: BalanceModel,
    /// What the load and the placement noticed.
    pub warnings: Vec<String>,
    /// The run.
    pub run: BalanceRun,
    /// Why it stopped early, or `None`.
    pub error: Option<RobotError>,
}

/// Runs a `[balance]` case's robot for the case's duration; `None` for any other case. A run
/// that blows up keeps its samples up to the step before, and the error comes back beside them.
pub fn run_case(case: &crate::scene::Case) -> Option<Result<CaseRun, RobotError>> {
    let crate::scene::RapierSetup::Balance(b) = case.rapier.as_ref()? else {
        return None;
    };
    Some(
        BalanceSim::from_urdf_str(
            &b.urdf_xml,
            &b.urdf_file,
            b.support.clone(),
            b.options.clone(),
        )
        .map(|sim| {
            let model = sim.model().clone();
            let warnings = sim.warnings().to_vec();
            let (run, error) = sim.run_to_failure(case.duration_s);
            CaseRun {
                model,
                warnings,
                run,
                error,
            }
        }),
    )
}

/// A `[balance]` case's run as `aerotail balance` reports it (`summary.json`,
/// `trajectory.csv`, `balance.png` through [`crate::report::write_balance`]), without its twin
/// rows: the scene's comparison with the twin of the case's axis is `compare.json`. The run's
/// error is the summary's `error`, and comes back beside it.
pub fn case_outcome(
    b: &crate::scene::BalanceCase,
    duration_s: f64,
    r: CaseRun,
) -> (BalanceOutcome, Option<RobotError>) {
    let request = BalanceRequest {
        urdf: PathBuf::from(&b.urdf_file),
        support: b.support.clone(),
        options: b.options.clone(),
        duration_s,
        pushes_s: b.pushes_s,
        push_n_s: Some(b.push_n_s),
    };
    let mut summary = summarise(
        &request,
        &b.options,
        &r.run,
        None,
        r.model,
        r.warnings,
        Vec::new(),
        duration_s,
        b.push_n_s,
    );
    if let Some(e) = &r.error {
        summary.balanced = false;
        summary.settle_time_s = None;
        summary.error = Some(e.to_string());
    }
    (
        BalanceOutcome {
            summary,
            run: r.run,
        },
        r.error,
    )
}
