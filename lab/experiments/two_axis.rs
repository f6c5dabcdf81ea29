//! Two AeroTails balancing pitch and roll on a point foot, in 3D contact
//! ([`aerotail::robots::two_axis`]): the azimuth sweep with and without each of the law's
//! compensations, each axis against its planar twin, random pushes and a side gust.

use rayon::prelude::*;
use serde::Serialize;

use aerotail::control::{BalanceController, BodyReading, Compensation, ControlModel};
use aerotail::planar::{Integrator, PlanarModel, PlanarState, Sample, TailKind};
use aerotail::robots::monopod::RobotError;
use aerotail::robots::two_axis::{Gust, Push3, TwoAxisOptions, TwoAxisRun, TwoAxisSim};
use aerotail::urdf::MonopodSpec;

use super::{interpolate, SETTLE_BAND_DEG};

/// The two-tail robot's URDF as checked in (`urdf/monopod_aerotail_2tails.urdf`).
pub const TWO_TAIL_URDF: &str = include_str!("../../urdf/monopod_aerotail_2tails.urdf");

/// The law's variants the sweep compares: every compensation, each one left out, and none.
pub const VARIANTS: [(&str, Compensation); 6] = [
    ("all", Compensation::ALL),
    (
        "no-euler",
        Compensation {
            euler: false,
            ..Compensation::ALL
        },
    ),
    (
        "no-gyroscopic",
        Compensation {
            gyroscopic: false,
            ..Compensation::ALL
        },
    ),
    (
        "no-cross-inertia",
        Compensation {
            cross_inertia: false,
            ..Compensation::ALL
        },
    ),
    (
        "no-yaw",
        Compensation {
            yaw: false,
            ..Compensation::ALL
        },
    ),
    ("none", Compensation::NONE),
];

/// The random pushes' impulses, N·s (0.024 and 0.047 m/s on the 21 g robot).
pub const PUSH_IMPULSES_N_S: [f64; 2] = [5e-4, 1e-3];
/// The side gusts' peak winds along `+y`, m/s (one-minus-cosine gusts of 1 s from t = 1 s).
pub const GUST_PEAKS_M_S: [f64; 4] = [1.0, 2.0, 3.0, 4.0];

/// What one run did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunRow {
    /// The law's variant ([`VARIANTS`]).
    pub variant: String,
    /// The scenario: `tilt`, `pushes` or `gust`.
    pub scenario: String,
    /// Initial tilt, degrees.
    pub tilt_deg: f64,
    /// Initial tilt's azimuth, degrees from `+x` towards `+y`.
    pub azimuth_deg: f64,
    /// Did not fall, and ended within ±1°.
    pub balanced: bool,
    /// When it fell, s.
    pub fell_at_s: Option<f64>,
    /// Last time the tilt was outside ±1°, s (`None`: it never settled).
    pub settle_time_s: Option<f64>,
    /// Tilt at the end, degrees.
    pub final_tilt_deg: f64,
    /// Largest tilt after the start, degrees.
    pub max_tilt_deg: f64,
    /// Peak |torque| per tail (pitch, roll), N·m.
    pub peak_torque_nm: [f64; 2],
    /// Peak |tail speed| per tail, rad/s.
    pub peak_tail_speed_rad_s: [f64; 2],
    /// Motor energy `∫|τ ω2| dt` per tail, J (the paper's mechanical work).
    pub energy_abs_j: [f64; 2],
    /// The draw per tail through a driver without regeneration, `∫ max(0, τ ω2 + i² R) dt`,
    /// J (an ideal torque source without a DC motor: `R` = 0).
    pub energy_drawn_j: [f64; 2],
    /// The draw per tail through a regenerating driver, `∫ (τ ω2 + i² R) dt`, J.
    pub energy_regen_j: [f64; 2],
    /// Largest foot displacement from its start, mm: the foot link's origin, the ball's bottom
    /// when upright (pure rolling from a tilt `θ` moves it `r (θ − sin θ)`).
    pub max_slip_mm: f64,
    /// Largest sliding of the ball's material point at the contact, mm (`∫ v_contact dt`; 0 for
    /// rolling without slipping).
    pub max_contact_slip_mm: f64,
    /// Angular momentum gained about the vertical through the contact over the run, kg·m²/s.
    pub yaw_momentum_gain: f64,
    /// The external torque (drag) about it, integrated over the run, N·m·s: the budget closes
    /// when this equals [`Self::yaw_momentum_gain`].
    pub yaw_torque_impulse: f64,
    /// Yaw at the end, degrees from the start.
    pub final_yaw_deg: f64,
    /// Largest |yaw|, degrees.
    pub max_yaw_deg: f64,
    /// The run stopped with an error (a solver blow-up after the law lost the robot): the
    /// metrics cover the run up to it. `None` for a finished run.
    pub error: Option<String>,
    /// The time of the last sample, s: the run's end, its fall or the step before a blow-up.
    pub end_s: f64,
}

/// The row of a finished run (what [`run`] records for each).
pub fn row_of(variant: &str, scenario: &str, o: &TwoAxisOptions, run: &TwoAxisRun) -> RunRow {
    RunRow::of(variant, scenario, o, run)
}

impl RunRow {
    fn of(variant: &str, scenario: &str, o: &TwoAxisOptions, run: &TwoAxisRun) -> Self {
        let s = &run.samples;
        let last = s.last().copied().unwrap_or_default();
        let peak = |f: &dyn Fn(&aerotail::robots::two_axis::TwoAxisSample) -> f64| {
            s.iter().map(f).fold(0.0, f64::max)
        };
        let outside = s.iter().rposition(|x| x.tilt_deg > SETTLE_BAND_DEG);
        let settle_time_s = match outside {
            None if s.is_empty() => None,
            None => Some(0.0),
            Some(i) if i + 1 < s.len() => Some(s[i + 1].t),
            Some(_) => None,
        };
        let balanced = run.fell_at_s.is_none() && last.tilt_deg <= SETTLE_BAND_DEG;
        Self {
            variant: variant.into(),
            scenario: scenario.into(),
            tilt_deg: o.tilt_deg,
            azimuth_deg: o.azimuth_deg,
            balanced,
            fell_at_s: run.fell_at_s,
            settle_time_s: if balanced { settle_time_s } else { None },
            final_tilt_deg: last.tilt_deg,
            max_tilt_deg: peak(&|x| x.tilt_deg),
            peak_torque_nm: [0, 1].map(|i| peak(&|x| x.torque_nm[i].abs())),
            peak_tail_speed_rad_s: [0, 1].map(|i| peak(&|x| x.tail_speed_rad_s[i].abs())),
            energy_abs_j: last.energy_abs_j,
            energy_drawn_j: last.energy_drawn_j,
            energy_regen_j: last.energy_regen_j,
            max_slip_mm: 1e3 * peak(&|x| x.slip_m[0].hypot(x.slip_m[1])),
            max_contact_slip_mm: 1e3 * peak(&|x| x.contact_slip_m[0].hypot(x.contact_slip_m[1])),
            yaw_momentum_gain: last.yaw_momentum_gain,
            yaw_torque_impulse: last.yaw_torque_impulse,
            final_yaw_deg: last.yaw_deg,
            max_yaw_deg: peak(&|x| x.yaw_deg.abs()),
            error: None,
            end_s: last.t,
        }
    }
}

/// One axis tilted alone (the other tail idle) against its planar twin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TwinRow {
    /// `pitch` or `roll`.
    pub axis: String,
    /// The roll tail's axle above the body, m.
    pub roll_tail_height_m: f64,
    /// Initial tilt, degrees.
    pub tilt_deg: f64,
    /// RMS of (3D error on the axis − planar `θ1 − π`) over the run, degrees.
    pub rms_diff_deg: f64,
    /// Peak |torque| of the axis's tail, 3D and planar, N·m.
    pub peak_torque_nm: [f64; 2],
    /// Peak |tail speed|, 3D and planar, rad/s.
    pub peak_tail_speed_rad_s: [f64; 2],
    /// Motor energy, 3D and planar, J.
    pub energy_abs_j: [f64; 2],
    /// Largest |error| on the other axis in 3D, degrees (0 in the plane).
    pub other_axis_max_deg: f64,
    /// Largest |yaw| in 3D, degrees.
    pub max_yaw_deg: f64,
}

/// Everything the two-axis report shows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TwoAxisSummary {
    /// The law's model from the robot: `J` on (pitch, roll) about the foot, kg·m².
    pub inertia_kg_m2: [[f64; 2]; 2],
    /// `G = g Σ m h`, N·m.
    pub gravity_coefficient_nm: f64,
    /// Each tail's `It`, kg·m².
    pub spin_inertia_kg_m2: [f64; 2],
    /// Every run: the azimuth sweep per variant, the pushes and the gust.
    pub runs: Vec<RunRow>,
    /// Each axis against its planar twin.
    pub twins: Vec<TwinRow>,
}

/// The runs a report plots: the full law's azimuth sweep and the two disturbance runs.
pub struct TwoAxisRuns {
    /// `(row, run)` for every run, in [`TwoAxisSummary::runs`] order.
    pub runs: Vec<(RunRow, TwoAxisRun)>,
}

fn sim(o: TwoAxisOptions) -> Result<TwoAxisSim, RobotError> {
    TwoAxisSim::from_urdf_str(TWO_TAIL_URDF, "urdf/monopod_aerotail_2tails.urdf", o)
}

/// One axis of the robot in `xml` (a two-tail URDF) tilted alone by `tilt_deg`, against its
/// planar twin ([`TwoAxisSim::planar_twin`]).
pub fn twin_of(
    spec: &MonopodSpec,
    axis: usize,
    tilt_deg: f64,
    duration_s: f64,
) -> Result<TwinRow, RobotError> {
    let xml = spec.to_urdf_string()?;
    let mut row = twin_in(&xml, axis, tilt_deg, duration_s)?;
    row.roll_tail_height_m = spec.roll_tail_height();
    Ok(row)
}

/// The two-tail reference robot with its roll tail `height_m` above the body.
pub fn two_tail_spec(height_m: Option<f64>) -> MonopodSpec {
    MonopodSpec::reference_two_tails(height_m)
}

/// Random pushes every 2 s from `t = 1 s`, each of `impulse_n_s` from a direction drawn from
/// `seed` (a fixed generator: the same pushes on every machine).
pub fn random_pushes(duration_s: f64, impulse_n_s: f64, seed: u64) -> Vec<Push3> {
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut pushes = Vec::new();
    let mut t = 1.0;
    while t < duration_s - 1.0 {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let az = (x >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU;
        pushes.push(Push3 {
            time_s: t,
            impulse_n_s: [impulse_n_s * az.cos(), impulse_n_s * az.sin(), 0.0],
        });
        t += 2.0;
    }
    pushes
}

/// A planar twin's run from rest at `θ1 = π + e0_rad` for `duration_s`, under the paper's law
/// with `gains` and the twin's motor `limits` (RK4 at 1e-4 s), as every 3D robot's twin is run.
pub fn planar_twin_run(
    params: aerotail::planar::RobotParams,
    gains: aerotail::control::PdGains,
    limits: aerotail::control::MotorLimits,
    e0_rad: f64,
    duration_s: f64,
) -> Result<Vec<Sample>, RobotError> {
    let twin_error = |e: String| RobotError::Structure {
        file: "planar twin".into(),
        message: e,
    };
    let model = PlanarModel::new(params).map_err(|e| twin_error(e.to_string()))?;
    let mut ctl = BalanceController::new(gains, ControlModel::of(model.params()));
    ctl.limits = limits;
    model
        .simulate(
            PlanarState::at_rest(std::f64::consts::PI + e0_rad),
            duration_s,
            1e-4,
            Integrator::Rk4,
            |st, sin| {
                ctl.motor_torque_with_sin(
                    &BodyReading {
                        theta1: st.theta1,
                        omega1: st.omega1,
                        motor_speed: st.motor_speed(),
                    },
                    sin,
                )
            },
        )
        .map_err(|e| twin_error(e.to_string()))
}

fn twin_in(xml: &str, axis: usize, tilt_deg: f64, duration_s: f64) -> Result<TwinRow, RobotError> {
    // Azimuth 0 tips the top towards +x: a pitch about +y. Azimuth 90 towards +y: a roll about −x.
    let o = TwoAxisOptions {
        tilt_deg,
        azimuth_deg: if axis == 0 { 0.0 } else { 90.0 },
        ..Default::default()
    };
    let s = TwoAxisSim::from_urdf_str(xml, "two-axis robot", o)?;
    let gains = s.controller().gains;
    let params = s.planar_twin(axis, TailKind::MassDrag)?;
    let run = s.run(duration_s)?;
    let e0 = run.samples[0].error_deg[axis].to_radians();
    let planar = planar_twin_run(params, gains, Default::default(), e0, duration_s)?;
    let n = run.samples.len() as f64;
    let rms = (run
        .samples
        .iter()
        .map(|x| {
            let p = interpolate(&planar, x.t, |s| s.theta1 - std::f64::consts::PI).to_degrees();
            (x.error_deg[axis] - p).powi(2)
        })
        .sum::<f64>()
        / n)
        .sqrt();
    let peak3 = |f: &dyn Fn(&aerotail::robots::two_axis::TwoAxisSample) -> f64| {
        run.samples.iter().map(f).fold(0.0, f64::max)
    };
    let peakp = |f: &dyn Fn(&Sample) -> f64| planar.iter().map(f).fold(0.0, f64::max);
    let last = run.samples.last().copied().unwrap_or_default();
    Ok(TwinRow {
        axis: ["pitch", "roll"][axis].into(),
        roll_tail_height_m: f64::NAN,
        tilt_deg,
        rms_diff_deg: rms,
        peak_torque_nm: [
            peak3(&|x| x.torque_nm[axis].abs()),
            peakp(&|s| s.tau_motor.abs()),
        ],
        peak_tail_speed_rad_s: [
            peak3(&|x| x.tail_speed_rad_s[axis].abs()),
            peakp(&|s| s.tail_speed.abs()),
        ],
        energy_abs_j: [
            last.energy_abs_j[axis],
            planar.last().map_or(0.0, |s| s.energy_abs),
        ],
        other_axis_max_deg: peak3(&|x| x.error_deg[1 - axis].abs()),
        max_yaw_deg: peak3(&|x| x.yaw_deg.abs()),
    })
}

/// What the study sweeps.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyOptions {
    /// Initial tilts of the azimuth sweep, degrees, each in `[0, 90)`. Default `[30]`; the
    /// planar twins use the first.
    pub tilts_deg: Vec<f64>,
    /// Azimuths of the sweep, degrees. Default 0–330° in 30° steps.
    pub azimuths_deg: Vec<f64>,
    /// Duration of each tilt run, s. Default 4.
    pub duration_s: f64,
    /// Duration of the random-push runs, s. Default 60.
    pub pushes_s: f64,
}

impl Default for StudyOptions {
    fn default() -> Self {
        Self {
            tilts_deg: vec![30.0],
            azimuths_deg: (0..12).map(|k| 30.0 * k as f64).collect(),
            duration_s: 4.0,
            pushes_s: 60.0,
        }
    }
}

impl StudyOptions {
    /// Each value in range, refused with the `aerotail two-axis` flag it comes from.
    fn check(&self) -> Result<(), RobotError> {
        let empty = |flag: &str| RobotError::Structure {
            file: "two-axis study".into(),
            message: format!("`{flag}` is empty: give at least one value"),
        };
        if self.tilts_deg.is_empty() {
            return Err(empty("--tilts"));
        }
        if self.azimuths_deg.is_empty() {
            return Err(empty("--azimuths"));
        }
        for &t in &self.tilts_deg {
            let ok = (0.0..90.0).contains(&t);
            aerotail::check::require("--tilts (--tilt-deg)", t, ok, "a tilt in [0, 90) degrees")?;
        }
        for &a in &self.azimuths_deg {
            aerotail::check::require("--azimuths", a, true, "a finite azimuth, degrees")?;
        }
        let d = self.duration_s;
        aerotail::check::require("--duration-s", d, d > 0.0, "a duration > 0 s")?;
        let p = self.pushes_s;
        aerotail::check::require("--pushes-s", p, p > 0.0, "a duration > 0 s")?;
        Ok(())
    }
}

/// Runs the whole study: the azimuth sweep (every azimuth at every tilt of `study`) for every
/// variant, larger tilts, `pushes_s` of random pushes and a side gust (full law, upright
/// start), and both planar twins. Runs go in parallel; the result does not depend on the
/// thread count.
pub fn run(study: &StudyOptions) -> Result<(TwoAxisSummary, TwoAxisRuns), RobotError> {
    study.check()?;
    let (duration_s, pushes_s) = (study.duration_s, study.pushes_s);
    let tilt_deg = study.tilts_deg[0];
    let mut jobs: Vec<(String, String, TwoAxisOptions, f64)> = Vec::new();
    for (name, c) in VARIANTS {
        for &tilt in &study.tilts_deg {
            for &azimuth in &study.azimuths_deg {
                jobs.push((
                    name.into(),
                    "tilt".into(),
                    TwoAxisOptions {
                        tilt_deg: tilt,
                        azimuth_deg: azimuth,
                        compensation: c,
                        ..Default::default()
                    },
                    duration_s,
                ));
            }
        }
    }
    // Further than 30°, as far as the torque allows, full law: along an axis and diagonally.
    for tilt in [45.0, 60.0, 75.0] {
        for az in [0.0, 45.0] {
            jobs.push((
                "all".into(),
                "large-tilt".into(),
                TwoAxisOptions {
                    tilt_deg: tilt,
                    azimuth_deg: az,
                    ..Default::default()
                },
                duration_s,
            ));
        }
    }
    for impulse in PUSH_IMPULSES_N_S {
        jobs.push((
            "all".into(),
            format!("pushes-{:.1}mNs", impulse * 1e3),
            TwoAxisOptions {
                tilt_deg: 0.0,
                pushes: random_pushes(pushes_s, impulse, 7),
                ..Default::default()
            },
            pushes_s,
        ));
    }
    for peak in GUST_PEAKS_M_S {
        jobs.push((
            "all".into(),
            format!("gust-{peak}m/s"),
            TwoAxisOptions {
                tilt_deg: 0.0,
                gust: Some(Gust {
                    start_s: 1.0,
                    duration_s: 1.0,
                    peak_m_s: [0.0, peak, 0.0],
                }),
                ..Default::default()
            },
            duration_s.max(4.0),
        ));
    }
    let runs: Vec<(RunRow, TwoAxisRun)> = jobs
        .par_iter()
        .map(|(variant, scenario, o, d)| {
            let (r, error) = sim(o.clone())?.run_to_failure(*d);
            let mut row = RunRow::of(variant, scenario, o, &r);
            if let Some(e) = error {
                row.balanced = false;
                row.settle_time_s = None;
                row.error = Some(e.to_string());
            }
            Ok((row, r))
        })
        .collect::<Result<_, RobotError>>()?;
    // Each axis against its planar twin; the roll axis also with its tail lower and higher,
    // which shows where the roll axis's difference comes from.
    let twin_jobs = [
        (0, None),
        (1, None),
        (1, Some(0.1)),
        (1, Some(0.2)),
        (1, Some(0.3)),
    ];
    let twins = twin_jobs
        .par_iter()
        .map(|&(a, h)| twin_of(&two_tail_spec(h), a, tilt_deg, duration_s))
        .collect::<Result<Vec<_>, _>>()?;
    let m = sim(TwoAxisOptions::default())?.controller().model;
    let j = m.inertia_kg_m2;
    Ok((
        TwoAxisSummary {
            inertia_kg_m2: [[j.x_axis.x, j.y_axis.x], [j.x_axis.y, j.y_axis.y]],
            gravity_coefficient_nm: m.gravity_coefficient_nm,
            spin_inertia_kg_m2: m.spin_inertia_kg_m2,
            runs: runs.iter().map(|(r, _)| r.clone()).collect(),
            twins,
        },
        TwoAxisRuns { runs },
    ))
}
