//! The design study (`aerotail design`): which AeroTail, and which reaction wheel of the same
//! mass budget, recovers a robot from a tilt on a given motor for the least electrical energy:
//! the supply's draw through a driver without regeneration (or, [`DesignRequest::regenerative`],
//! through one that regenerates; [`aerotail::design::RunEnergy`]).
//!
//! Every candidate is a physical tail ([`aerotail::design`]): its mass comes from its geometry
//! and materials and loads the robot (`J` and `G` grow with it, so the law asks more torque of
//! a heavier tail), and the motor's mass and rotor come with it. Each runs on the exact planar
//! model with the computed-torque law clamped to the motor's torque-speed envelope (on a URDF
//! robot's line, the line's twin: the tail through its share of the line, its figures read back
//! in the tail's units, [`DesignRobot::share`]); the best of each kind is run again in 3D.
//!
//! | searched | AeroTail | reaction wheel |
//! | --- | --- | --- |
//! | size | half length `l` (8, up to 0.9 × the axle's height: it clears the ground upright) | radius `r` (12, up to the same) |
//! | face / mass | plate area `A` (10; square plates while `√A ≤ l`, then wider along the axle, up to twice their span) | mass (16, up to the budget; thickness ≥ 0.1 mm × size, ≤ `r`) |
//! | material | plates of PET film 100 µm, balsa 1 mm or aluminium 0.2 mm (× size) on a carbon tube `d = 2l/40`, wall `d/8` | aluminium (a disc's moment at a mass and radius does not depend on its metal; a denser one only meets the least thickness sooner) |
//! | motor | the request's, through each gear of [`DEFAULT_GEARS`] when it is direct drive | the same |
//!
//! A second pass runs the neighbours (sizes × 0.8 … 1.25) of each gear's best design and of its
//! best recovery on a saturated motor. A candidate is a design when it settles within ±1° by the
//! end, within the budget, and (unless [`DesignRequest::allow_saturation`]) never short of the
//! law's torque.
//!
//! "Size" is the axle's height over the reference robot's (8.12 cm): thicknesses, the run's
//! duration (`3 s × √size`) and its step follow it, as do the reference gains
//! (`Kp ∝ 1/size`, `Kd ∝ 1/√size`: the same closed loop in the robot's own time `√(h/g)`).

use aerotail::aero::{Air, DragCoefficients};
use aerotail::control::{BalanceController, BodyReading, ControlModel, MotorLimits, PdGains};
use aerotail::design::{material, AeroTailDesign, DcMotor, Rod, Sheet, WheelDesign};
use aerotail::planar::{
    GearedRotor, Integrator, PlanarModel, PlanarState, RobotParams, Sample, TailParams,
};
use aerotail::robots::balance::{BalanceOptions, BalanceSim, Support, TailShare};
use aerotail::robots::monopod::{MonopodOptions, MonopodSim};
use aerotail::urdf::{refit_tail, MonopodSpec, MonopodTail, TailRefit, UrdfDocument};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

use super::row::{CaseRow, EngineResult, Outcome};
use super::{Metrics, SETTLE_BAND_DEG};

// A `[design]` row's design, here beside the study that makes it ([`super::row`] holds it).
pub use super::row::DesignRow;

/// The reference robot's axle height (its leg), m: the unit of "size".
pub const REFERENCE_HEIGHT_M: f64 = aerotail::reference::LEG_LENGTH_M;

/// The motor a design runs on.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Motor {
    /// A DC motor of the table (or given): its envelope, copper loss, mass and rotor.
    Dc(DcMotor),
    /// An ideal torque source limited to `max_torque_nm` (no mass, no loss, no speed limit): its
    /// supply sees `τ ω2` (the draws are `∫ max(0, τ ω2) dt` and `∫ τ ω2 dt`).
    Ideal {
        /// Peak torque, N·m.
        max_torque_nm: f64,
    },
}

impl Motor {
    /// Its name in reports.
    pub fn name(&self) -> String {
        match self {
            Motor::Dc(m) => m.name.to_string(),
            Motor::Ideal { max_torque_nm } => format!("ideal {max_torque_nm} N m"),
        }
    }

    /// The law's limits.
    pub fn limits(&self) -> MotorLimits {
        match self {
            Motor::Dc(m) => MotorLimits {
                dc: Some(m.limit()),
                ..Default::default()
            },
            Motor::Ideal { max_torque_nm } => MotorLimits {
                max_torque_nm: Some(*max_torque_nm),
                ..Default::default()
            },
        }
    }

    /// Its mass, kg.
    pub fn mass_kg(&self) -> f64 {
        match self {
            Motor::Dc(m) => m.mass_kg,
            Motor::Ideal { .. } => 0.0,
        }
    }

    /// The same motor through an ideal gear of ratio `n` (replacing its own): `k = n k_t`,
    /// the rotor `n² I` at the output; the ideal motor is unchanged.
    pub fn geared(&self, n: f64) -> Motor {
        match self {
            Motor::Dc(m) => Motor::Dc(DcMotor {
                gear_ratio: n,
                ..m.clone()
            }),
            ideal => ideal.clone(),
        }
    }

    /// Its gear ratio (1 for the ideal motor).
    pub fn gear_ratio(&self) -> f64 {
        self.dc().map_or(1.0, |m| m.gear_ratio)
    }

    fn dc(&self) -> Option<&DcMotor> {
        match self {
            Motor::Dc(m) => Some(m),
            Motor::Ideal { .. } => None,
        }
    }

    /// Its envelope at the output (none for the ideal motor: no copper loss).
    fn dc_limit(&self) -> Option<aerotail::control::DcLimit> {
        self.dc().map(|m| m.limit())
    }
}

/// The robot a tail is designed for.
pub enum DesignRobot {
    /// A monopod of the generator (the reference robot, or a scaled one): `spec`'s tail is
    /// replaced by each design, the motor's mass goes into the body.
    Monopod(Box<MonopodSpec>),
    /// A robot loaded on its support with one tail ([`BalanceSim`]): each design replaces that
    /// tail at its axle, the motor's mass sits at the axle.
    Loaded(Box<LoadedRobot>),
}

/// A URDF robot on its support, as `aerotail balance` loads it, and what reloads it.
pub struct LoadedRobot {
    /// The loaded robot (its model: `J`, `G`, the tail's axle).
    pub sim: BalanceSim,
    /// The document it was loaded from.
    pub document: UrdfDocument,
    /// Its support.
    pub support: Support,
    /// Its options.
    pub options: BalanceOptions,
}

impl LoadedRobot {
    /// Loads `document` on `support` with `options`; one tail, on a line of feet.
    pub fn new(
        document: UrdfDocument,
        support: Support,
        options: BalanceOptions,
    ) -> Result<Self, String> {
        if let Support::Point(_) = support {
            return Err(format!(
                "{}: --support {support}: a design on a point foot (two tails) is not supported; \
                 give a line of two feet (--support A,B) with one tail",
                document.file
            ));
        }
        let sim = BalanceSim::from_document(document.clone(), support.clone(), options.clone())
            .map_err(|e| e.to_string())?;
        Ok(Self {
            sim,
            document,
            support,
            options,
        })
    }
}

impl DesignRobot {
    /// The reference robot's family at `body_mass_kg` with its axle `height_m` above the foot:
    /// the leg's mass and the body's radius follow the reference's density and proportions
    /// (leg mass `∝ m`, body radius `∝ (m/ρ)^⅓`), the foot's radius and width `∝ height`.
    pub fn monopod(body_mass_kg: f64, height_m: f64) -> Self {
        let r = MonopodSpec::reference(MonopodTail::Aerotail);
        let z = height_m / r.leg_length_m;
        let mass = body_mass_kg / r.body_mass_kg;
        Self::Monopod(Box::new(MonopodSpec {
            body_mass_kg,
            leg_length_m: height_m,
            leg_mass_kg: r.leg_mass_kg * mass,
            body_radius_m: r.body_radius_m * mass.cbrt(),
            foot_radius_m: r.foot_radius_m * z,
            foot_width_m: r.foot_width_m * z,
            leg_radius_m: r.leg_radius_m * z,
            tail_radius_m: r.tail_radius_m * z,
            ..r
        }))
    }

    /// The axle's height above the support, m.
    pub fn axle_height_m(&self) -> f64 {
        match self {
            DesignRobot::Monopod(s) => s.leg_length_m,
            DesignRobot::Loaded(r) => r.sim.model().tail_height_m[0],
        }
    }

    /// Its size: the axle's height over the reference robot's.
    pub fn size(&self) -> f64 {
        self.axle_height_m() / REFERENCE_HEIGHT_M
    }

    /// Its mass without a tail or motor, kg.
    pub fn bare_mass_kg(&self) -> f64 {
        match self {
            DesignRobot::Monopod(s) => s.body_mass_kg + s.leg_mass_kg,
            DesignRobot::Loaded(r) => r.sim.model().mass_kg - r.sim.model().tail_mass_kg[0],
        }
    }

    /// The reference gains at this size (`Kp ∝ 1/size`, `Kd ∝ 1/√size`), or the loaded robot's.
    pub fn gains(&self) -> PdGains {
        match self {
            DesignRobot::Monopod(_) => {
                let g = aerotail::reference::REFERENCE_GAINS;
                let z = self.size();
                PdGains {
                    kp: g.kp / z,
                    kd: g.kd / z.sqrt(),
                }
            }
            DesignRobot::Loaded(r) => r.sim.gains(),
        }
    }

    /// The tail's share of its torque on the axis the planar robot balances
    /// ([`TailShare`]): 1 for the monopod; a loaded robot's on its line (`a·d`), whose planar
    /// robot ([`Self::with_tail`]) is the tail through a gear of that ratio.
    pub fn share(&self) -> TailShare {
        match self {
            DesignRobot::Monopod(_) => TailShare::ONE,
            DesignRobot::Loaded(r) => r.sim.twin_share(0),
        }
    }

    /// The planar robot with `tail` on it and `motor_mass_kg` at its axle: a loaded robot's
    /// twin on its line, `tail` seen through [`Self::share`] (run it on the share's limits of
    /// the motor's, [`TailShare::limits`], and read it in the tail's units,
    /// [`TailShare::to_tail`]).
    pub fn with_tail(&self, tail: TailParams, motor_mass_kg: f64) -> Result<RobotParams, String> {
        match self {
            DesignRobot::Monopod(s) => {
                let spec = MonopodSpec {
                    body_mass_kg: s.body_mass_kg + motor_mass_kg,
                    ..**s
                };
                let mut p = spec.robot_params();
                p.tail = tail;
                Ok(p)
            }
            DesignRobot::Loaded(r) => r
                .sim
                .retailed_twin(0, tail, motor_mass_kg)
                .map_err(|e| e.to_string()),
        }
    }
}

/// What to design.
#[derive(Clone)]
pub struct DesignRequest {
    /// The robot (shared: a study designs many tails for one robot).
    pub robot: std::sync::Arc<DesignRobot>,
    /// The tilt to recover from, degrees.
    pub tilt_deg: f64,
    /// The motor.
    pub motor: Motor,
    /// The most mass a design may add (tail and motor), kg.
    pub budget_kg: f64,
    /// Air.
    pub air: Air,
    /// The tail's mass loads the robot (default). `false`: the old study's decoupled tail
    /// (0.1 g × size³ whatever its geometry, massless plates), to compare.
    pub couple_mass: bool,
    /// The run's length, s. `None`: `3 s × √size`.
    pub duration_s: Option<f64>,
    /// The gear ratios tried on the motor (its own replaced). Empty: its own only.
    pub gears: Vec<f64>,
    /// The longest tail half length and wheel radius searched, m. `None`: 0.9 × the axle's
    /// height (the tail clears the ground upright).
    pub max_half_length_m: Option<f64>,
    /// The monopod's 3D check stands on its knife-edge foot in contact (the foot sized with the
    /// robot) instead of pinned at it.
    pub contact_3d: bool,
    /// Count a run whose motor falls short of the law's torque as a design when it still
    /// recovers. Default (`false`): a design gets every torque the law asks, so the body follows
    /// the law's trajectory (the same for every tail, as the paper compares them) with the
    /// motor's whole margin left; a saturating design recovers on no margin, and in 3D (the
    /// contact, the full airspeed) is often seen not to.
    pub allow_saturation: bool,
    /// Rank by the draw of a regenerating driver, `∫ (τ ω2 + i² R) dt` (braking returns its
    /// power to the supply). Default (`false`): by the draw of a driver without regeneration,
    /// `∫ max(0, τ ω2 + i² R) dt`.
    pub regenerative: bool,
}

impl DesignRequest {
    /// `tilt_deg` on `motor` within `budget_kg`, with the defaults: sea-level air, the tail's
    /// mass coupled, `3 s × √size` runs, the motor's own gear, the ground's bound on the length,
    /// a pinned 3D check and no saturated designs.
    pub fn new(robot: DesignRobot, tilt_deg: f64, motor: Motor, budget_kg: f64) -> Self {
        Self {
            robot: robot.into(),
            tilt_deg,
            motor,
            budget_kg,
            air: Air::default(),
            couple_mass: true,
            duration_s: None,
            gears: Vec::new(),
            max_half_length_m: None,
            contact_3d: false,
            allow_saturation: false,
            regenerative: false,
        }
    }
}

/// The gear ratios a design tries on a direct-drive motor by default.
pub const DEFAULT_GEARS: [f64; 6] = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0];

/// A tail's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// A rod with drag plates.
    Aerotail,
    /// A reaction wheel.
    Rw,
}

impl Kind {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Aerotail => "aerotail",
            Kind::Rw => "rw",
        }
    }
}

/// A candidate's geometry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Geometry {
    /// An AeroTail.
    Aerotail(AeroTailDesign),
    /// A reaction wheel.
    Wheel(WheelDesign),
}

impl Geometry {
    /// Its kind.
    pub fn kind(&self) -> Kind {
        match self {
            Geometry::Aerotail(_) => Kind::Aerotail,
            Geometry::Wheel(_) => Kind::Rw,
        }
    }

    /// Its mass, kg.
    pub fn mass_kg(&self) -> f64 {
        match self {
            Geometry::Aerotail(a) => a.mass_kg(),
            Geometry::Wheel(w) => w.mass_kg(),
        }
    }

    /// One line saying what it is.
    pub fn describe(&self) -> String {
        match self {
            Geometry::Aerotail(a) => format!(
                "AeroTail: half length {:.1} mm, two {:.2} cm² plates of {} {:.0} µm on {}",
                a.half_length_m * 1e3,
                a.inducer_area_m2 * 1e4,
                a.sheet.material.name,
                a.sheet.thickness_m * 1e6,
                match a.rod {
                    Rod::Tube {
                        outer_diameter_m,
                        material,
                        ..
                    } => format!("a {:.2} mm {} rod", outer_diameter_m * 1e3, material.name),
                    Rod::Linear { kg_per_m } => format!("a {:.2} g/m rod", kg_per_m * 1e3),
                },
            ),
            Geometry::Wheel(w) => format!(
                "wheel: radius {:.1} mm, {:.2} mm of {}",
                w.radius_m * 1e3,
                w.thickness_m * 1e3,
                w.material.name
            ),
        }
    }
}

pub use super::Saturation;

impl Evaluation {
    /// The draw of a regenerating driver (`regenerative`) or of one without regeneration, J.
    pub fn energy_j(&self, regenerative: bool) -> f64 {
        if regenerative {
            self.electrical_regen_j
        } else {
            self.electrical_j
        }
    }
}

/// One candidate's run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Settled within ±1° by the end and stayed.
    pub balanced: bool,
    /// Last exit from ±1°, s.
    pub settle_time_s: Option<f64>,
    /// `θ1 − π` at the end, degrees.
    pub final_error_deg: f64,
    /// Largest `|τ|`, N·m.
    pub peak_torque_nm: f64,
    /// Largest motor speed `|ω2|`, rad/s.
    pub peak_speed_rad_s: f64,
    /// `∫ |τ ω2| dt` (the paper's mechanical figure), J.
    pub mechanical_j: f64,
    /// `∫ (τ/k)² R dt`, J.
    pub copper_j: f64,
    /// The supply's draw through a driver without regeneration, `∫ max(0, τ ω2 + (τ/k)² R) dt`,
    /// J (the ideal motor: `∫ max(0, τ ω2) dt`).
    pub electrical_j: f64,
    /// The supply's draw through a regenerating driver, `∫ (τ ω2 + (τ/k)² R) dt`, J.
    pub electrical_regen_j: f64,
    /// Where the motor fell short, if it did.
    pub saturation: Option<Saturation>,
}

/// A candidate: its geometry, what it adds, and how it did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// `aerotail` or `rw`.
    pub kind: Kind,
    /// The geometry.
    pub geometry: Geometry,
    /// The tail's mass, kg.
    pub tail_mass_kg: f64,
    /// Tail and motor, kg.
    pub added_mass_kg: f64,
    /// The motor's gear ratio.
    pub gear_ratio: f64,
    /// A run that saturates counts as feasible when it recovers ([`DesignRequest`]).
    pub saturation_allowed: bool,
    /// Ranked by the regenerating driver's draw ([`DesignRequest::regenerative`]).
    pub regenerative: bool,
    /// Its run, or why it could not run.
    pub result: Result<Evaluation, String>,
}

impl Candidate {
    /// Balanced, within the budget, and (unless the search allows it) never short of the
    /// law's torque.
    pub fn feasible(&self, budget_kg: f64) -> bool {
        self.added_mass_kg <= budget_kg
            && self
                .result
                .as_ref()
                .is_ok_and(|e| e.balanced && (self.saturation_allowed || e.saturation.is_none()))
    }

    /// The electrical energy it is ranked by (∞ when it did not run): the draw without
    /// regeneration, or with it when [`Candidate::regenerative`].
    pub fn energy_j(&self) -> f64 {
        self.result
            .as_ref()
            .map_or(f64::INFINITY, |e| e.energy_j(self.regenerative))
    }
}

/// The run's length and step at this size, s.
fn timing(request: &DesignRequest) -> (f64, f64) {
    let z = request.robot.size();
    let duration = request.duration_s.unwrap_or(3.0 * z.sqrt());
    (duration, 1e-4 * z.sqrt())
}

/// The most steps a candidate's planar run may take.
pub const MAX_PLANAR_STEPS: f64 = 2e6;

/// The steps of `request`'s runs, s: the planar model's (its largest: a light tail's drag may
/// ask a smaller one) and the 3D check's.
pub fn steps(request: &DesignRequest) -> (f64, f64) {
    let planar = timing(request).1;
    let three_d = match &*request.robot {
        DesignRobot::Monopod(_) => 1e-3 * request.robot.size().sqrt(),
        DesignRobot::Loaded(r) => r.options.dt_s,
    };
    (planar, three_d)
}

/// The step for a tail: at most half its drag time constant `It / (2 √(τ K))` at the robot's
/// gravity torque (RK4 is stable to 2.8), so that a light tail does not blow the explicit
/// scheme up.
fn step_for(params: &RobotParams, dt: f64) -> f64 {
    let k = params.tail.drag.k_positive.max(params.tail.drag.k_negative);
    if k <= 0.0 {
        return dt;
    }
    let tau = params.gravity_coefficient_nm().abs().max(1e-12);
    let tc = params.tail.inertia_kg_m2() / (2.0 * (tau * k).sqrt());
    dt.min(0.5 * tc)
}

/// Runs `tail` on the robot from the tilt and judges it.
pub fn evaluate(
    request: &DesignRequest,
    motor: &Motor,
    tail: TailParams,
) -> Result<Evaluation, String> {
    let (run, free) = planar_run(request, motor, tail)?;
    judge_shared(&run, &free, request.robot.share(), motor)
}

/// The planar run of `tail` on `motor`, in the tail's units, and the law without the motor's
/// limits. On a loaded robot's line the planar robot is the twin of the tail through its share
/// ([`DesignRobot::share`]): it runs on the share's limits of the motor's (the DC envelope on
/// the twin's torque and speed is the motor's on the tail's), and its samples are turned back
/// into the tail's torque and speeds ([`TailShare::to_tail`]); the law's torque is the line's,
/// the tail's times the share.
fn planar_run(
    request: &DesignRequest,
    motor: &Motor,
    tail: TailParams,
) -> Result<(Vec<Sample>, BalanceController), String> {
    let params = request.robot.with_tail(tail, motor.mass_kg())?;
    let share = request.robot.share();
    let model = PlanarModel::new(params).map_err(|e| e.to_string())?;
    let mut law = BalanceController::new(request.robot.gains(), ControlModel::of(&params));
    let free = law;
    law.limits = share.limits(motor.limits());
    let (duration, dt) = timing(request);
    let dt = step_for(&params, dt);
    if duration / dt > MAX_PLANAR_STEPS {
        return Err(format!(
            "a step of {dt:.3e} s (the tail's drag time constant) over {duration} s: too stiff"
        ));
    }
    let start = PlanarState::at_rest(PI - request.tilt_deg.to_radians());
    let torque = |s: &PlanarState, sin: f64| law.motor_torque_with_sin(&reading(s), sin);
    let mut run = model
        .simulate(start, duration, dt, Integrator::Rk4, torque)
        .map_err(|e| e.to_string())?;
    if share != TailShare::ONE {
        for s in &mut run {
            *s = share.to_tail(s);
        }
    }
    Ok((run, free))
}

fn reading(s: &PlanarState) -> BodyReading {
    BodyReading {
        theta1: s.theta1,
        omega1: s.omega1,
        motor_speed: s.motor_speed(),
    }
}

/// The metrics, the energies ([`aerotail::design::run_energy`]) and the saturation of a run;
/// `free` is the law without limits.
pub fn judge(
    run: &[Sample],
    free: &BalanceController,
    motor: &Motor,
) -> Result<Evaluation, String> {
    judge_shared(run, free, TailShare::ONE, motor)
}

/// [`judge`] of a run in the units of a tail whose torque on the law's axis is `share` times
/// its own ([`DesignRobot::share`]): the law's torque is the tail's times the share, so the
/// tail was short of it where its torque differs from `free`'s over the share.
pub fn judge_shared(
    run: &[Sample],
    free: &BalanceController,
    share: TailShare,
    motor: &Motor,
) -> Result<Evaluation, String> {
    if let Some(s) = run.iter().find(|s| !s.is_finite()) {
        return Err(format!("the run went non-finite at t = {:.4} s", s.t));
    }
    let m = Metrics::of(run).ok_or("an empty run")?;
    let energy = aerotail::design::run_energy(motor.dc_limit().as_ref(), run);
    let sat = super::saturation_shared(run, free, share.0);
    let e = Evaluation {
        balanced: m.settle_time_s.is_some() && m.final_error_deg.abs() <= SETTLE_BAND_DEG,
        settle_time_s: m.settle_time_s,
        final_error_deg: m.final_error_deg,
        peak_torque_nm: m.peak_torque_nm,
        peak_speed_rad_s: m.peak_speed_rad_s,
        mechanical_j: m.energy_abs_j,
        copper_j: energy.copper_j,
        electrical_j: energy.electrical_j,
        electrical_regen_j: energy.electrical_regen_j,
        saturation: sat,
    };
    let figures = [
        e.final_error_deg,
        e.peak_torque_nm,
        e.peak_speed_rad_s,
        e.mechanical_j,
        e.copper_j,
        e.electrical_j,
        e.electrical_regen_j,
    ];
    if figures
        .iter()
        .chain(&e.settle_time_s)
        .any(|x| !x.is_finite())
    {
        return Err("the run's figures are not finite (it diverged)".into());
    }
    Ok(e)
}

fn geometric(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
}

/// The AeroTails searched (see the module docs).
pub fn aerotail_grid(request: &DesignRequest) -> Vec<AeroTailDesign> {
    let robot = &*request.robot;
    let (h, z) = (robot.axle_height_m(), robot.size());
    let l_max = request.max_half_length_m.unwrap_or(0.9 * h);
    let sheets = [("pet-film", 100e-6), ("balsa", 1e-3), ("aluminium", 0.2e-3)];
    let mut out = Vec::new();
    for l in geometric(l_max / 6.0, l_max, 8) {
        let d = 2.0 * l / 40.0;
        let rod = Rod::Tube {
            outer_diameter_m: d,
            wall_m: d / 8.0,
            material: material("carbon-tube").expect("in the table"),
        };
        for a in geometric((0.03 * h).powi(2), (1.8 * h).powi(2), 10) {
            // Square plates while they fit on the half length; wider ones (along the axle)
            // beyond, up to twice as wide as long.
            let span = a.sqrt().min(l);
            if a / span > 2.0 * span {
                continue;
            }
            for (name, t) in sheets {
                out.push(AeroTailDesign {
                    half_length_m: l,
                    rod,
                    inducer_area_m2: a,
                    inducer_span_m: Some(span),
                    sheet: Sheet {
                        thickness_m: t * z,
                        material: material(name).expect("in the table"),
                    },
                    cd: DragCoefficients {
                        front: 2.0,
                        back: 2.0,
                    },
                });
            }
        }
    }
    out
}

/// The reaction wheels searched, each at most `tail_budget_kg` (see the module docs).
pub fn wheel_grid(request: &DesignRequest, tail_budget_kg: f64) -> Vec<WheelDesign> {
    let robot = &*request.robot;
    let (h, z) = (robot.axle_height_m(), robot.size());
    let r_max = request.max_half_length_m.unwrap_or(0.9 * h);
    let mut out = Vec::new();
    if tail_budget_kg <= 0.0 {
        return out;
    }
    // A disc's moment at a mass and radius does not depend on its material: a denser one is
    // only thinner, and meets the least thickness at a smaller radius. So the lightest of the
    // table's wheel metals, aluminium, is never beaten by steel or brass, and is the one searched.
    let material = material("aluminium").expect("in the table");
    for r in geometric(r_max / 8.0, r_max, 12) {
        for m in geometric(tail_budget_kg / 100.0, tail_budget_kg, 16) {
            if let Some(w) = wheel(r, m, material, z) {
                out.push(w);
            }
        }
    }
    out
}

/// A disc of radius `r` and mass `m`, if its thickness is at least 0.1 mm × size and at most `r`.
fn wheel(
    r: f64,
    m: f64,
    material: &'static aerotail::design::Material,
    z: f64,
) -> Option<WheelDesign> {
    let t = m / (material.density_kg_m3 * PI * r * r);
    (t >= 0.1e-3 * z && t <= r).then_some(WheelDesign {
        radius_m: r,
        thickness_m: t,
        material,
    })
}

/// The neighbours of a candidate between the coarse grid's points: its two sizes (length and
/// plate area, or radius and mass) times `±` half a grid step each, the rest kept. The search's
/// second pass, so that an optimum between grid points (or a wheel's narrow feasible band) is
/// not missed by a step.
fn neighbours(request: &DesignRequest, g: &Geometry) -> Vec<Geometry> {
    let z = request.robot.size();
    let steps = [0.8f64, 0.9, 1.0, 1.1, 1.25];
    let mut out = Vec::new();
    for &a in &steps {
        for &b in &steps {
            if a == 1.0 && b == 1.0 {
                continue;
            }
            match *g {
                Geometry::Aerotail(t) => {
                    let mut n = AeroTailDesign {
                        half_length_m: t.half_length_m * a,
                        inducer_area_m2: t.inducer_area_m2 * b,
                        ..t
                    };
                    let l_max = request
                        .max_half_length_m
                        .unwrap_or(0.9 * request.robot.axle_height_m());
                    if n.half_length_m > l_max * (1.0 + 1e-12) {
                        continue;
                    }
                    if let Rod::Tube { material, .. } = t.rod {
                        let d = 2.0 * n.half_length_m / 40.0;
                        n.rod = Rod::Tube {
                            outer_diameter_m: d,
                            wall_m: d / 8.0,
                            material,
                        };
                    }
                    let span = n.inducer_area_m2.sqrt().min(n.half_length_m);
                    n.inducer_span_m = Some(span);
                    if n.inducer_area_m2 / span <= 2.0 * span {
                        out.push(Geometry::Aerotail(n));
                    }
                }
                Geometry::Wheel(w) => {
                    let r = w.radius_m * a;
                    let r_max = request
                        .max_half_length_m
                        .unwrap_or(0.9 * request.robot.axle_height_m());
                    if r > r_max * (1.0 + 1e-12) {
                        continue;
                    }
                    if let Some(n) = wheel(r, w.mass_kg() * b, w.material, z) {
                        out.push(Geometry::Wheel(n));
                    }
                }
            }
        }
    }
    out
}

/// The planar tail of a geometry for this request (decoupled: see [`DesignRequest`]).
fn tail_of(request: &DesignRequest, motor: &Motor, g: &Geometry) -> Result<TailParams, String> {
    let motor = motor.dc();
    let mut tail = match g {
        Geometry::Aerotail(a) => a.tail_params(motor, request.air),
        Geometry::Wheel(w) => w.tail_params(motor),
    }
    .map_err(|e| e.to_string())?;
    if !request.couple_mass {
        if let Geometry::Aerotail(a) = g {
            tail.mass_kg = aerotail::reference::AEROTAIL_MASS_KG * request.robot.size().powi(3);
            tail.rotor_mass_kg = 0.0;
            tail.rotor_inertia_kg_m2 = 0.0;
            tail.geared_rotor = motor.map_or(GearedRotor::NONE, DcMotor::geared_rotor);
            tail.half_length_m = a.half_length_m;
        }
    }
    Ok(tail)
}

/// Every candidate of both kinds, run (in parallel).
pub fn search(request: &DesignRequest) -> Vec<Candidate> {
    let mut all = search_kind(request, Kind::Aerotail);
    all.extend(search_kind(request, Kind::Rw));
    all
}

/// Every candidate of one kind, run (in parallel).
pub fn search_kind(request: &DesignRequest, kind: Kind) -> Vec<Candidate> {
    let tail_budget = request.budget_kg - request.motor.mass_kg();
    let geometries: Vec<Geometry> = match kind {
        Kind::Aerotail => aerotail_grid(request)
            .into_iter()
            .map(Geometry::Aerotail)
            .collect(),
        Kind::Rw => wheel_grid(request, tail_budget)
            .into_iter()
            .map(Geometry::Wheel)
            .collect(),
    };
    let motors: Vec<Motor> = if request.gears.is_empty() {
        vec![request.motor.clone()]
    } else {
        request
            .gears
            .iter()
            .map(|&n| request.motor.geared(n))
            .collect()
    };
    let jobs: Vec<(&Geometry, &Motor)> = geometries
        .iter()
        .flat_map(|g| motors.iter().map(move |m| (g, m)))
        .collect();
    let run = |&(g, motor): &(&Geometry, &Motor)| {
        let tail_mass = g.mass_kg();
        Candidate {
            kind: g.kind(),
            geometry: *g,
            tail_mass_kg: tail_mass,
            added_mass_kg: tail_mass + motor.mass_kg(),
            gear_ratio: motor.gear_ratio(),
            saturation_allowed: request.allow_saturation,
            regenerative: request.regenerative,
            result: tail_of(request, motor, g).and_then(|t| evaluate(request, motor, t)),
        }
    };
    let mut all: Vec<Candidate> = jobs.par_iter().map(run).collect();
    // The second pass: around each gear's best design, and its best recovery within the budget
    // saturated or not (an unsaturated design may lie between a saturated one and the grid's
    // next point).
    let recovers = |c: &Candidate| {
        c.added_mass_kg <= request.budget_kg && c.result.as_ref().is_ok_and(|e| e.balanced)
    };
    let least = |m: &Motor, keep: &dyn Fn(&Candidate) -> bool| {
        all.iter()
            .filter(|c| c.gear_ratio == m.gear_ratio() && keep(c))
            .min_by(|a, b| a.energy_j().total_cmp(&b.energy_j()))
            .map(|c| c.geometry)
    };
    let mut seeds: Vec<(Geometry, &Motor)> = Vec::new();
    for m in &motors {
        for g in [
            least(m, &|c| c.feasible(request.budget_kg)),
            least(m, &recovers),
        ]
        .into_iter()
        .flatten()
        {
            if !seeds
                .iter()
                .any(|(s, n)| *s == g && n.gear_ratio() == m.gear_ratio())
            {
                seeds.push((g, m));
            }
        }
    }
    let refined: Vec<(Geometry, &Motor)> = seeds
        .iter()
        .flat_map(|(g, m)| neighbours(request, g).into_iter().map(move |n| (n, *m)))
        .collect();
    let refined: Vec<(&Geometry, &Motor)> = refined.iter().map(|(g, m)| (g, *m)).collect();
    all.extend(refined.par_iter().map(run).collect::<Vec<_>>());
    all
}

/// The feasible candidate of `kind` with the least electrical energy.
pub fn best(candidates: &[Candidate], kind: Kind, budget_kg: f64) -> Option<&Candidate> {
    candidates
        .iter()
        .filter(|c| c.kind == kind && c.feasible(budget_kg))
        .min_by(|a, b| a.energy_j().total_cmp(&b.energy_j()))
}

/// The feasible candidates of `kind` that no lighter one beats on electrical energy, by mass.
pub fn pareto(candidates: &[Candidate], kind: Kind, budget_kg: f64) -> Vec<&Candidate> {
    let mut c: Vec<&Candidate> = candidates
        .iter()
        .filter(|c| c.kind == kind && c.feasible(budget_kg))
        .collect();
    c.sort_by(|a, b| a.added_mass_kg.total_cmp(&b.added_mass_kg));
    let mut front = Vec::new();
    let mut least = f64::INFINITY;
    for x in c {
        if x.energy_j() < least {
            least = x.energy_j();
            front.push(x);
        }
    }
    front
}

/// Why no candidate of `kind` is feasible: one sentence with the closest miss.
pub fn why_none(request: &DesignRequest, candidates: &[Candidate], kind: Kind) -> String {
    let what = match kind {
        Kind::Aerotail => "AeroTail",
        Kind::Rw => "reaction wheel",
    };
    let head = format!(
        "no {what} under {:.1} g recovers this robot from {} degrees with {}",
        request.budget_kg * 1e3,
        request.tilt_deg,
        request.motor.name()
    );
    if request.motor.mass_kg() >= request.budget_kg {
        return format!(
            "{head}: the motor alone weighs {:.1} g",
            request.motor.mass_kg() * 1e3
        );
    }
    let ran: Vec<&Candidate> = candidates
        .iter()
        .filter(|c| c.kind == kind && c.added_mass_kg <= request.budget_kg)
        .collect();
    // A recovery on a saturated motor first (the least energy), else the least final error.
    let runs = || {
        ran.iter()
            .filter_map(|c| Some((c, c.result.as_ref().ok()?)))
    };
    let closest = runs()
        .filter(|(_, e)| e.balanced)
        .min_by(|a, b| a.0.energy_j().total_cmp(&b.0.energy_j()))
        .or_else(|| {
            runs().min_by(|a, b| {
                a.1.final_error_deg
                    .abs()
                    .total_cmp(&b.1.final_error_deg.abs())
            })
        });
    match closest {
        None => format!("{head} ({} candidates within the budget)", ran.len()),
        Some((c, e)) => {
            let sat = e.saturation.as_ref().map_or(String::new(), |s| {
                format!(
                    "; its motor fell short by up to {:.3} N m for {:.2} s from {:.2} s",
                    s.max_shortfall_nm, s.duration_s, s.first_s
                )
            });
            if e.balanced {
                format!(
                    "{head} with every torque the law asks: the closest ({}) recovers only on a \
                     saturated motor{sat} (counted as a design with --allow-saturation)",
                    c.geometry.describe()
                )
            } else {
                format!(
                    "{head}: the closest ({}) ends {:.1} degrees from upright{sat}",
                    c.geometry.describe(),
                    e.final_error_deg
                )
            }
        }
    }
}

#[cfg(test)]
mod tests;

/// A design run again in 3D, beside its planar run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Check3d {
    /// What ran: the monopod pinned at its foot, or the URDF robot in contact on its support.
    pub engine: String,
    /// The 3D run's judgement (its torques, speeds, energies, saturation).
    pub result: Result<Evaluation, String>,
    /// RMS of the tilt's difference from the planar run, degrees.
    pub rms_tilt_deg: Option<f64>,
    /// The same RMS when the inducers see only the tail's spin, the planar model's assumption
    /// (pinned monopod only): the model's check. The run with the body's own motion in the
    /// airspeed (above) is the physics; the two differ by the drag of the body's swing.
    pub spin_only_rms_tilt_deg: Option<f64>,
}

/// Runs the candidate `c` of `request` in 3D.
pub fn confirm_3d(request: &DesignRequest, c: &Candidate) -> Check3d {
    // The candidate's gear (searched, or the motor's own).
    let motor = if request.gears.is_empty() {
        request.motor.clone()
    } else {
        request.motor.geared(c.gear_ratio)
    };
    let planar = tail_of(request, &motor, &c.geometry).and_then(|t| planar_run(request, &motor, t));
    let (duration, _) = timing(request);
    // A URDF robot's law reads its own bodies: its motor's shortfall is its own record (the
    // planar columns it is seen in are reconstructed, to within a law's reading).
    let mut own_saturation: Option<Option<Saturation>> = None;
    let (engine, run, spin_only) = match &*request.robot {
        DesignRobot::Monopod(spec) => (
            if request.contact_3d {
                "rapier, on its foot in contact".to_string()
            } else {
                "rapier, pinned at the foot".to_string()
            },
            monopod_3d(request, spec, &motor, &c.geometry, duration, false),
            Some(monopod_3d(
                request,
                spec,
                &motor,
                &c.geometry,
                duration,
                true,
            )),
        ),
        DesignRobot::Loaded(r) => (
            format!("rapier, in contact on {}", r.support),
            loaded_3d(request, r, &motor, &c.geometry, duration).map(|(samples, sat)| {
                own_saturation = Some(sat);
                samples
            }),
            None,
        ),
    };
    let rms = |p: &[Sample], r: &[Sample]| {
        super::Comparison::of(p, r)
            .map(|x| x.rms_theta1_deg)
            .filter(|x| x.is_finite())
    };
    match (planar, run) {
        (Ok((p, free)), Ok(samples)) => Check3d {
            engine,
            rms_tilt_deg: rms(&p, &samples),
            spin_only_rms_tilt_deg: spin_only.and_then(|r| r.ok()).and_then(|r| rms(&p, &r)),
            result: judge_shared(&samples, &free, request.robot.share(), &motor).map(|mut e| {
                if let Some(sat) = own_saturation {
                    e.saturation = sat;
                }
                e
            }),
        },
        (Err(e), _) | (_, Err(e)) => Check3d {
            engine,
            result: Err(e),
            rms_tilt_deg: None,
            spin_only_rms_tilt_deg: None,
        },
    }
}

/// The generator's monopod with the design on it, pinned, from the tilt.
fn monopod_3d(
    request: &DesignRequest,
    spec: &MonopodSpec,
    motor: &Motor,
    g: &Geometry,
    duration: f64,
    spin_only: bool,
) -> Result<Vec<Sample>, String> {
    let rotor = motor.dc().map_or(0.0, DcMotor::rotor_inertia_out_kg_m2);
    let mut spec = MonopodSpec {
        body_mass_kg: spec.body_mass_kg + motor.mass_kg(),
        ..*spec
    };
    match g {
        Geometry::Aerotail(a) => {
            let ind = a.inducer();
            spec.tail = MonopodTail::Aerotail;
            spec.tail_mass_kg = Some(a.mass_kg());
            spec.tail_inertia_kg_m2 = Some(a.inertia_kg_m2() + rotor);
            spec.tail_half_length_m = a.half_length_m;
            spec.inducer_area_m2 = ind.area_m2;
            spec.inducer_span_m = ind.span_m;
            spec.inducer_span_samples = ind.span_samples;
            spec.cd_front = a.cd.front;
            spec.cd_back = a.cd.back;
        }
        Geometry::Wheel(w) => {
            spec.tail = MonopodTail::Rw;
            spec.tail_mass_kg = Some(w.mass_kg());
            spec.tail_inertia_kg_m2 = Some(w.inertia_kg_m2() + rotor);
            spec.tail_half_length_m = w.radius_m;
        }
    }
    let xml = spec.to_urdf_string().map_err(|e| e.to_string())?;
    let z = request.robot.size();
    let options = MonopodOptions {
        base: if request.contact_3d {
            aerotail::urdf::BaseMode::Contact
        } else {
            aerotail::urdf::BaseMode::Pinned
        },
        pillar_half_width_m: 0.02 * z,
        correction_deg: request.tilt_deg,
        dt_s: 1e-3 * z.sqrt(),
        gains: request.robot.gains(),
        limits: motor.limits(),
        air: request.air,
        spin_only_airspeed: spin_only,
        ..Default::default()
    };
    MonopodSim::from_urdf_str(&xml, "<designed monopod>", options)
        .and_then(|sim| sim.run(duration))
        .map(|r| r.samples)
        .map_err(|e| e.to_string())
}

/// The URDF robot with the design on its tail joint (a wheel: the inducers taken off), in
/// contact on its support, seen from the tail as the planar model is.
fn loaded_3d(
    request: &DesignRequest,
    r: &LoadedRobot,
    motor: &Motor,
    g: &Geometry,
    duration: f64,
) -> Result<(Vec<Sample>, Option<Saturation>), String> {
    let joint = r.sim.model().tail_joints[0].clone();
    let rotor = motor.dc().map_or(0.0, DcMotor::rotor_inertia_out_kg_m2);
    let mut doc = r.document.clone();
    let (mass, spin, inducer, lever) = match g {
        Geometry::Aerotail(a) => (
            a.mass_kg(),
            a.inertia_kg_m2() + rotor,
            a.inducer(),
            a.lever_m(),
        ),
        Geometry::Wheel(w) => (
            w.mass_kg(),
            w.inertia_kg_m2() + rotor,
            aerotail::aero::Inducer::paper_face(),
            w.radius_m,
        ),
    };
    let refit = TailRefit {
        joint: joint.clone(),
        mass_kg: mass,
        spin_inertia_kg_m2: spin,
        axial_inertia_kg_m2: 0.01 * spin,
        inducer,
        lever_m: lever,
        motor_mass_kg: motor.mass_kg(),
    };
    refit_tail(&mut doc, &refit).map_err(|e| e.to_string())?;
    if let Geometry::Wheel(_) = g {
        let link = doc
            .joints
            .iter()
            .find(|j| j.name == joint)
            .map(|j| j.child.clone())
            .unwrap_or_default();
        doc.inducers.retain(|i| i.link != link);
    }
    let options = BalanceOptions {
        tilt_deg: request.tilt_deg,
        limits: motor.limits(),
        tail_joints: Some(vec![joint]),
        pushes: Vec::new(),
        ..r.options.clone()
    };
    let sim =
        BalanceSim::from_document(doc, r.support.clone(), options).map_err(|e| e.to_string())?;
    let run = sim.run(duration).map_err(|e| e.to_string())?;
    let mut sat = None;
    for w in run.samples.windows(2) {
        let s = &w[0];
        Saturation::note(
            &mut sat,
            s.t,
            w[1].t - s.t,
            s.asked_torque_nm[0],
            s.torque_nm[0],
        );
    }
    let mut samples = super::balance::as_planar(&run, &r.support, 0).samples;
    // A line's tilt is signed by the line's direction: seen from the other side, the run is
    // the planar run's mirror image (the law is odd), so mirror it back.
    if samples.first().is_some_and(|s| s.theta1 > PI) {
        for s in &mut samples {
            *s = Sample {
                theta1: 2.0 * PI - s.theta1,
                omega1: -s.omega1,
                theta2: -s.theta2,
                omega2: -s.omega2,
                tail_speed: -s.tail_speed,
                tau_motor: -s.tau_motor,
                tau_aero: -s.tau_aero,
                ..*s
            };
        }
    }
    Ok((samples, sat))
}

/// One kind's answer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KindOutcome {
    /// `aerotail` or `rw`.
    pub kind: Kind,
    /// The feasible candidate with the least electrical energy.
    pub best: Option<Candidate>,
    /// The best run again in 3D.
    pub check_3d: Option<Check3d>,
    /// Candidates of this kind tried, and how many were feasible.
    pub candidates: usize,
    /// Of them, balanced within the budget.
    pub feasible: usize,
    /// One sentence: the best design, or why there is none.
    pub answer: String,
    /// The kind has a design that passed: its best balanced on the planar model and, when
    /// checked in 3D, balanced there too with finite figures. Only such kinds are compared.
    pub passed: bool,
    /// Why its best design failed its 3D check (not balanced in 3D, or the run failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed_3d: Option<String>,
}

impl KindOutcome {
    /// Why the best design fails its own 3D check, if it does.
    fn failure_3d(&self) -> Option<String> {
        let c = self.check_3d.as_ref()?;
        match &c.result {
            Err(e) => Some(format!("its 3D check ({}) failed: {e}", c.engine)),
            Ok(e) if !e.balanced => Some(format!(
                "its 3D check ({}) is NOT balanced: it ends {:.1} degrees from upright",
                c.engine, e.final_error_deg
            )),
            Ok(_) => None,
        }
    }

    /// Why the kind has no design in the verdict: none, or its best failed in 3D.
    fn why_out(&self) -> String {
        let (name, own) = match self.kind {
            Kind::Aerotail => ("AeroTail", "the AeroTail's"),
            Kind::Rw => ("reaction wheel", "the reaction wheel's"),
        };
        match &self.failed_3d {
            Some(_) => format!("{own} best design fails its 3D check"),
            None => format!("no {name} works"),
        }
    }
}

/// The robot a design was for.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotSummary {
    /// Its mass without tail or motor, kg.
    pub bare_mass_kg: f64,
    /// The tail's axle above the support, m.
    pub axle_height_m: f64,
    /// The axle's height over the reference robot's.
    pub size: f64,
    /// The gains of the law.
    pub gains: PdGains,
}

/// `DIR/summary.json` of `aerotail design`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignSummary {
    /// The robot.
    pub robot: RobotSummary,
    /// The tilt recovered from, degrees.
    pub tilt_deg: f64,
    /// The motor (its gear the search's).
    pub motor: Motor,
    /// The gears tried.
    pub gears: Vec<f64>,
    /// The most mass a design may add, kg.
    pub budget_kg: f64,
    /// Whether the tail's mass loads the robot.
    pub couple_mass: bool,
    /// Each run's length, s.
    pub duration_s: f64,
    /// The AeroTail's answer, then the reaction wheel's.
    pub kinds: Vec<KindOutcome>,
    /// Ranked by the regenerating driver's draw ([`DesignRequest::regenerative`]).
    pub regenerative: bool,
    /// Which kind needs less electrical energy, or that neither works.
    pub verdict: String,
}

/// Searches, picks the best of each kind and (when `confirm`) runs it in 3D.
pub fn design(request: &DesignRequest, confirm: bool) -> (DesignSummary, Vec<Candidate>) {
    let candidates = search(request);
    let kinds: Vec<KindOutcome> = [Kind::Aerotail, Kind::Rw]
        .into_iter()
        .map(|kind| {
            let b = best(&candidates, kind, request.budget_kg).cloned();
            let answer = match &b {
                None => why_none(request, &candidates, kind),
                Some(c) => answer_line(c),
            };
            let mut k = KindOutcome {
                kind,
                check_3d: b
                    .as_ref()
                    .filter(|_| confirm)
                    .map(|c| confirm_3d(request, c)),
                candidates: candidates.iter().filter(|c| c.kind == kind).count(),
                feasible: candidates
                    .iter()
                    .filter(|c| c.kind == kind && c.feasible(request.budget_kg))
                    .count(),
                passed: b.is_some(),
                best: b,
                answer,
                failed_3d: None,
            };
            if let Some(why) = k.failure_3d() {
                k.answer = format!("{}; FAILED: {why}", k.answer);
                k.failed_3d = Some(why);
                k.passed = false;
            }
            k
        })
        .collect();
    fn passed(k: &KindOutcome) -> Option<&Candidate> {
        k.best.as_ref().filter(|_| k.passed)
    }
    let (a, w) = (&kinds[0], &kinds[1]);
    let verdict = match (passed(a), passed(w)) {
        (Some(a), Some(w)) => {
            let (ea, ew) = (a.energy_j(), w.energy_j());
            let driver = if request.regenerative {
                "drawn through a regenerating driver"
            } else {
                "drawn through a driver without regeneration"
            };
            let ratio = |x: f64, y: f64| {
                let r = x / y;
                if r.is_finite() {
                    format!(" ({r:.2}x)")
                } else {
                    String::new()
                }
            };
            if ea <= ew {
                format!(
                    "the AeroTail: {:.3} J against the wheel's {:.3} J{}, {driver}",
                    ea,
                    ew,
                    ratio(ew, ea)
                )
            } else {
                format!(
                    "the reaction wheel: {:.3} J against the AeroTail's {:.3} J{}, {driver}",
                    ew,
                    ea,
                    ratio(ea, ew)
                )
            }
        }
        (Some(_), None) => format!("the AeroTail: {}", w.why_out()),
        (None, Some(_)) => format!("the reaction wheel: {}", a.why_out()),
        (None, None) if a.best.is_none() && w.best.is_none() => {
            "neither: no design within the budget recovers this robot".into()
        }
        (None, None) => format!("neither: {}, and {}", a.why_out(), w.why_out()),
    };
    let summary = DesignSummary {
        robot: RobotSummary {
            bare_mass_kg: request.robot.bare_mass_kg(),
            axle_height_m: request.robot.axle_height_m(),
            size: request.robot.size(),
            gains: request.robot.gains(),
        },
        tilt_deg: request.tilt_deg,
        motor: request.motor.clone(),
        gears: request.gears.clone(),
        budget_kg: request.budget_kg,
        couple_mass: request.couple_mass,
        regenerative: request.regenerative,
        duration_s: timing(request).0,
        kinds,
        verdict,
    };
    (summary, candidates)
}

fn answer_line(c: &Candidate) -> String {
    let Ok(e) = &c.result else {
        return String::new();
    };
    format!(
        "{} (gear {}): {:.3} J electrical without regeneration ({:.3} J regenerating, {:.3} J \
         mechanical), peak {:.4} N m and {:.0} rad/s, settled in {:.2} s, adds {:.2} g{}",
        c.geometry.describe(),
        c.gear_ratio,
        e.electrical_j,
        e.electrical_regen_j,
        e.mechanical_j,
        e.peak_torque_nm,
        e.peak_speed_rad_s,
        e.settle_time_s.unwrap_or(0.0),
        c.added_mass_kg * 1e3,
        match &e.saturation {
            None => String::new(),
            Some(s) => format!(
                "; saturates for {:.3} s from {:.3} s, short by up to {:.4} N m",
                s.duration_s, s.first_s, s.max_shortfall_nm
            ),
        }
    )
}

/// The best design of `kind` over every motor of `motors` that fits the budget (a direct-drive
/// motor through each of [`DEFAULT_GEARS`], a geared one as it is): `request`'s own motor is
/// replaced. The motor it ran on, and the candidate; `None` when no motor gives one.
pub fn best_over_motors(
    request: &DesignRequest,
    motors: &[DcMotor],
    kind: Kind,
) -> Option<(DcMotor, Candidate)> {
    let mut found: Option<(DcMotor, Candidate)> = None;
    for m in motors.iter().filter(|m| m.mass_kg < request.budget_kg) {
        let r = DesignRequest {
            motor: Motor::Dc(m.clone()),
            gears: if m.gear_ratio == 1.0 {
                DEFAULT_GEARS.to_vec()
            } else {
                Vec::new()
            },
            ..request.clone()
        };
        let candidates = search_kind(&r, kind);
        if let Some(c) = best(&candidates, kind, r.budget_kg) {
            if found
                .as_ref()
                .is_none_or(|(_, f)| c.energy_j() < f.energy_j())
            {
                found = Some((m.clone(), c.clone()));
            }
        }
    }
    found
}

/// The request of a `[design]` row.
pub fn request_of(d: &crate::scene::DesignCase) -> DesignRequest {
    let motor = match (&d.motor, d.max_torque_nm) {
        (Some(m), _) => Motor::Dc(m.clone()),
        (None, Some(t)) => Motor::Ideal { max_torque_nm: t },
        (None, None) => Motor::Ideal {
            max_torque_nm: f64::MAX,
        },
    };
    let gears = match &motor {
        Motor::Dc(m) if m.gear_ratio == 1.0 => DEFAULT_GEARS.to_vec(),
        _ => Vec::new(),
    };
    let robot = DesignRobot::monopod(d.body_mass_kg, d.height_m);
    DesignRequest {
        air: d.air,
        gears,
        max_half_length_m: Some(d.max_half_length_m),
        contact_3d: d.contact_3d,
        allow_saturation: d.allow_saturation,
        regenerative: d.regenerative,
        ..DesignRequest::new(robot, d.tilt_deg, motor, d.budget_kg)
    }
}

/// Runs a `[design]` row: the best design of its kind (on the best motor of the table when it
/// names none), its planar metrics and, when asked, its 3D run's.
pub fn sweep_row(
    index: usize,
    params: &std::collections::BTreeMap<String, f64>,
    d: &crate::scene::DesignCase,
) -> CaseRow {
    let kind = if d.kind == "rw" {
        Kind::Rw
    } else {
        Kind::Aerotail
    };
    let mut request = request_of(d);
    let found = match (&d.motor, d.max_torque_nm) {
        (None, None) => best_over_motors(&request, aerotail::design::MOTORS, kind).map(|(m, c)| {
            request.gears = if m.gear_ratio == 1.0 {
                vec![c.gear_ratio]
            } else {
                Vec::new()
            };
            request.motor = Motor::Dc(m);
            c
        }),
        _ => best(&search_kind(&request, kind), kind, request.budget_kg).cloned(),
    };
    let mut row = CaseRow::new(index, &d.kind, params);
    let Some(c) = found else {
        row.outcome = Outcome::Unfeasible;
        row.error = Some(match (&d.motor, d.max_torque_nm) {
            (None, None) => format!(
                "no {} under {:.4} kg recovers this robot from {} degrees with any motor of the table",
                if kind == Kind::Rw { "reaction wheel" } else { "AeroTail" },
                d.budget_kg,
                d.tilt_deg
            ),
            _ => why_none(&request, &search_kind(&request, kind), kind),
        });
        return row;
    };
    let engine = |e: &Evaluation| EngineResult {
        peak_torque_nm: e.peak_torque_nm,
        peak_speed_rad_s: e.peak_speed_rad_s,
        peak_tail_speed_rad_s: e.peak_speed_rad_s,
        energy_abs_j: e.mechanical_j,
        settle_time_s: e.settle_time_s,
        final_error_deg: e.final_error_deg,
        fell_at_s: None,
    };
    let Ok(e) = &c.result else { return row };
    row.planar = Some(engine(e));
    row.outcome = Outcome::Balanced;
    let mut spin_only = None;
    let mut check_3d_energy = None;
    if d.check_3d {
        let check = confirm_3d(&request, &c);
        spin_only = check.spin_only_rms_tilt_deg;
        match &check.result {
            Ok(e3) => {
                row.rapier = Some(engine(e3));
                check_3d_energy = Some((e3.electrical_j, e3.electrical_regen_j));
                row.rms_theta1_deg = check.rms_tilt_deg;
                row.diff_energy_abs_j = Some(e3.mechanical_j - e.mechanical_j);
                row.diff_peak_torque_nm = Some(e3.peak_torque_nm - e.peak_torque_nm);
                if !e3.balanced {
                    row.outcome = Outcome::Unsettled;
                }
            }
            Err(err) => {
                row.outcome = Outcome::Error;
                row.error = Some(format!("rapier: {err}"));
            }
        }
    }
    row.design = Some(DesignRow {
        body_mass_kg: d.body_mass_kg,
        robot_mass_kg: request.robot.bare_mass_kg(),
        motor: request.motor.name(),
        gear_ratio: c.gear_ratio,
        design: c.geometry.describe(),
        tail_mass_kg: c.tail_mass_kg,
        added_mass_kg: c.added_mass_kg,
        electrical_j: e.electrical_j,
        electrical_regen_j: e.electrical_regen_j,
        mechanical_j: e.mechanical_j,
        copper_j: e.copper_j,
        regenerative: request.regenerative,
        check_3d_electrical_j: check_3d_energy.map(|x| x.0),
        check_3d_electrical_regen_j: check_3d_energy.map(|x| x.1),
        saturated_s: e.saturation.as_ref().map_or(0.0, |s| s.duration_s),
        spin_only_rms_tilt_deg: spin_only,
    });
    row
}
