//! Two AeroTails balancing pitch and roll on a point foot, in contact: the robot of
//! `aerotail urdf --tails 2` (a pitch tail `tail_joint` about `y`, a roll tail
//! `roll_tail_joint` about `x`, a spherical foot) standing free on a ground with friction,
//! driven by the two-axis law of [`crate::control::two_axis`].
//!
//! Each step reads the leg's orientation and angular velocity (an IMU) and the tails' spins
//! (encoders), asks the law for both torques, applies each as an ideal actuator (`+τ a` on the
//! tail, `−τ a` on the body), applies a due push, and steps the world through
//! [`DragInducerSet::step_world`] (drag on the four inducers solved implicitly). The law's model
//! (`J`, `G`, each tail's `It`) is computed from the loaded bodies' true mass properties.

use nalgebra::{Matrix2, Matrix3, Vector3};
use rapier3d::glamx::DVec3;
use rapier3d::prelude::*;

use crate::aero::{Air, RotaryDrag, TipInducer, WindField};
use crate::check::require;
use crate::control::{
    Compensation, MotorLimits, PdGains, TwoAxisController, TwoAxisModel, TwoAxisReading,
};
use crate::drag::{DragInducerSet, InducerHandle};
use crate::planar::{RobotParams, Sample, TailKind, TailParams};
use crate::rapier::contacts::{lowest_point, pair_forces, PairForces};
use crate::rapier::inertia::isometry_of;
use crate::robots::balance::TailShare;
use crate::robots::monopod::{
    check_solver_iterations, mechanical_energy_j, FootSample, MonopodRun, RobotError,
};
use crate::robots::runner::{self, EnergyCheck, MotorMeters, PushAt, Pushes, Rig, RunCore};
use crate::robots::setup;
use crate::urdf::{self, BaseMode, LoadOptions, LoadedRobot};

/// The joints the two-axis robot must have: (pitch tail, roll tail).
pub const TAIL_JOINTS: [&str; 2] = ["tail_joint", "roll_tail_joint"];

/// A push on the body: an impulse delivered as a force over one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push3 {
    /// When, s.
    pub time_s: f64,
    /// Impulse, N·s, world.
    pub impulse_n_s: [f64; 3],
}

/// A gust: the wind rises and falls as `V (1 − cos(2π (t − t0)/T)) / 2` over `T` from `t0`
/// (the standard one-minus-cosine gust), still air otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gust {
    /// Start `t0`, s.
    pub start_s: f64,
    /// Duration `T`, s.
    pub duration_s: f64,
    /// Peak wind `V`, m/s, world.
    pub peak_m_s: [f64; 3],
}

impl WindField for Gust {
    fn wind_at(&self, _: DVec3, t_s: f64) -> DVec3 {
        self.uniform(t_s).unwrap_or(DVec3::ZERO)
    }

    fn uniform(&self, t_s: f64) -> Option<DVec3> {
        let x = (t_s - self.start_s) / self.duration_s;
        let k = if (0.0..=1.0).contains(&x) {
            0.5 * (1.0 - (2.0 * std::f64::consts::PI * x).cos())
        } else {
            0.0
        };
        Some(DVec3::from_array(self.peak_m_s) * k)
    }
}

/// Options of a two-axis run, with `..Default::default()`.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoAxisOptions {
    /// Initial tilt from upright, degrees. Default 30.
    pub tilt_deg: f64,
    /// Direction the top starts tipped towards, degrees from `+x` towards `+y`. Default 0.
    pub azimuth_deg: f64,
    /// Time step, s. Default 1e-3.
    pub dt_s: f64,
    /// rapier solver iterations (sub-steps). Default 4: rapier's multibody step does not keep
    /// the angular momentum of the fast tails exactly, and the free yaw shows it. Measured from
    /// 30° at azimuth 30°: the yaw budget's residual `ΔL_z − ∫τ_z dt` is 2.3e-5, 3.0e-6, 1.3e-6
    /// and 5.9e-7 kg·m²/s at 1, 4, 8 and 16 sub-steps, and without the Euler term the law
    /// balances 8 of 12 azimuths at 1 sub-step, 12 of 12 at 4.
    pub solver_iterations: usize,
    /// Friction of the foot and the ground. Default 1.0.
    pub friction: f64,
    /// PD gains, both axes. Default the reference set.
    pub gains: PdGains,
    /// Motor limits, both tails. Default none.
    pub limits: MotorLimits,
    /// What the law compensates. Default all.
    pub compensation: Compensation,
    /// Air. Default sea level.
    pub air: Air,
    /// A gust. Default none.
    pub gust: Option<Gust>,
    /// Pushes, in time order. Default none.
    pub pushes: Vec<Push3>,
    /// Tilt beyond which the robot has fallen, degrees. Default 80, or 10° past the start.
    pub fall_tilt_deg: Option<f64>,
    /// How the contacts are set up ([`LoadOptions::contact`]). Default exact.
    pub contact: crate::rapier::ContactSettings,
    /// Keep the massless foot a body of its own ([`LoadOptions::foot_apart`]). Default `true`.
    pub foot_apart: bool,
    /// A floor on each multibody link's smallest principal moment handed to rapier, as a
    /// fraction of its largest ([`crate::rapier::multibody_rod`]: rapier 0.36 gets a thin rod's
    /// world inertia wrong). Default `None` (the file's inertias, as the published runs).
    pub inertia_floor: Option<f64>,
}

impl Default for TwoAxisOptions {
    fn default() -> Self {
        Self {
            tilt_deg: 30.0,
            azimuth_deg: 0.0,
            dt_s: 1e-3,
            solver_iterations: 4,
            friction: 1.0,
            gains: crate::reference::REFERENCE_GAINS,
            limits: MotorLimits::default(),
            compensation: Compensation::ALL,
            air: Air::default(),
            gust: None,
            pushes: Vec::new(),
            fall_tilt_deg: None,
            contact: crate::rapier::ContactSettings::EXACT,
            foot_apart: true,
            inertia_floor: None,
        }
    }
}

/// One step's state (at its start) and what the step did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TwoAxisSample {
    /// Time, s.
    pub t: f64,
    /// Tilt from upright `α`, degrees.
    pub tilt_deg: f64,
    /// The tilt on the pitch and roll tails' axes (`r·a`), degrees.
    pub error_deg: [f64; 2],
    /// Where the top leans, seen from above: the tilt times the horizontal direction from the
    /// foot to the top (world `x`, `y`), degrees.
    pub lean_deg: [f64; 2],
    /// Yaw of the leg about the world `z` from its start, degrees, unwrapped (720 = two turns;
    /// its `x` axis's heading).
    pub yaw_deg: f64,
    /// Motor torques (pitch, roll), N·m.
    pub torque_nm: [f64; 2],
    /// Tails' absolute spins about their axes, rad/s.
    pub tail_speed_rad_s: [f64; 2],
    /// Motor energy so far `∫|τ ω2| dt` per tail, J.
    pub energy_abs_j: [f64; 2],
    /// Signed motor work so far `∫ τ ω2 dt` per tail, J.
    pub energy_signed_j: [f64; 2],
    /// The supply's draw so far through a driver without regeneration per tail,
    /// `∫ max(0, τ ω2 + i² R) dt`, J (`R` of [`MotorLimits::dc`]; without one, an ideal
    /// torque source's `∫ max(0, τ ω2) dt`).
    pub energy_drawn_j: [f64; 2],
    /// The draw so far through a regenerating driver per tail, `∫ (τ ω2 + i² R) dt`, J.
    pub energy_regen_j: [f64; 2],
    /// Each motor's angle so far (the tail relative to the body, `∫ ω2 dt` from 0), rad.
    pub motor_angle_rad: [f64; 2],
    /// The drag torque on each tail about its axle in the step, N·m (the inducers' torques
    /// about the tail's centre, on its axis).
    pub aero_torque_nm: [f64; 2],
    /// Foot displacement from its start, m (x, y): the foot link's origin (the ball's bottom
    /// when upright), so pure rolling from a tilt `θ` moves it `r (θ − sin θ)`.
    pub slip_m: [f64; 2],
    /// The foot's lowest point after the step (where it touches the ground), m, world.
    pub foot_m: [f64; 3],
    /// The ground's normal force on the foot in the step, N.
    pub normal_force_n: f64,
    /// The ground's friction force over its normal force in the step (0 without contact).
    pub friction_ratio: f64,
    /// Contact points between the foot and the ground that carried load in the step.
    pub contact_points: usize,
    /// Sliding of the foot's material point at the contact so far, `∫ (v + ω × (p − c)) dt`
    /// (horizontal), m: zero for rolling without slipping, whatever the foot's path.
    pub contact_slip_m: [f64; 2],
    /// Angular momentum about the vertical through the contact gained so far: each step's
    /// change `ΔL_z` about the contact point at its start, summed, kg·m²/s.
    pub yaw_momentum_gain: f64,
    /// The external torque about the same verticals, integrated over each step and summed, N·m·s:
    /// drag on every face (gravity and a point contact's force have no moment about it).
    /// Equals [`Self::yaw_momentum_gain`] when the angular-momentum budget closes.
    pub yaw_torque_impulse: f64,
}

/// A finished two-axis run.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoAxisRun {
    /// One sample per step.
    pub samples: Vec<TwoAxisSample>,
    /// When the robot fell, s.
    pub fell_at_s: Option<f64>,
}

impl TwoAxisRun {
    /// The axis (0 pitch, 1 roll) a start towards `azimuth_deg` tilts most about: pitch when
    /// the top leans nearer `±x`, roll nearer `±y`. Its planar twin is exact on the axes.
    pub fn twin_axis(azimuth_deg: f64) -> usize {
        let (s, c) = sin_cos_deg(azimuth_deg);
        usize::from(s.abs() > c.abs())
    }

    /// The sign of the error on [`Self::twin_axis`] at a start towards `azimuth_deg`: the law
    /// measures the pitch error along `+y` (a lean towards `+x` is positive) and the roll error
    /// along `+x` (a lean towards `+y` is negative).
    pub fn twin_sign(azimuth_deg: f64) -> f64 {
        let (s, c) = sin_cos_deg(azimuth_deg);
        let e = if Self::twin_axis(azimuth_deg) == 0 {
            c
        } else {
            -s
        };
        if e < 0.0 {
            -1.0
        } else {
            1.0
        }
    }

    /// The run in the planar model's columns, seen from the tail on `axis`, for comparing with
    /// that axis's planar twin ([`TwoAxisSim::planar_twin`]) and for the metrics every engine
    /// shares:
    /// - `θ1 − π` is the whole tilt, signed as the error on `axis` at the start
    ///   ([`Self::twin_sign`]) while the lean stays on the start's side (its component along
    ///   the azimuth `azimuth_deg`), and the other sign past it: on an axis it is the error on
    ///   that axis, so the torque's sign is the twin's;
    /// - `ω1` its rate (central differences, one-sided at the ends);
    /// - `θ2`, `ω2`, the tail speed, `τ_motor` and `τ_aero` are `axis`'s tail's (`θ2` from 0:
    ///   the motor's angle), so peak torques and speeds are that tail's;
    /// - the energies are both motors' (the robot's), so a sweep's energy is the whole cost.
    ///
    /// On an axis the other tail is idle and everything is the twin axis's. Each tail's own
    /// figures stay in [`Self::samples`].
    pub fn as_planar(&self, axis: usize, azimuth_deg: f64) -> MonopodRun {
        let i = axis.min(1);
        let (s, c) = sin_cos_deg(azimuth_deg);
        let start = Self::twin_sign(azimuth_deg);
        let theta1: Vec<f64> = self
            .samples
            .iter()
            .map(|x| {
                let along = x.lean_deg[0] * c + x.lean_deg[1] * s;
                let sign = if along < 0.0 { -1.0 } else { 1.0 };
                std::f64::consts::PI + start * sign * x.tilt_deg.to_radians()
            })
            .collect();
        let n = theta1.len();
        let rate = |k: usize| -> f64 {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            if b > a {
                (theta1[b] - theta1[a]) / (self.samples[b].t - self.samples[a].t)
            } else {
                0.0
            }
        };
        let first = self.samples.first().map_or(0.0, |x| x.foot_m[2]);
        let mut samples = Vec::with_capacity(n);
        let mut foot = Vec::with_capacity(n);
        for (k, x) in self.samples.iter().enumerate() {
            let omega1 = rate(k);
            let omega2 = x.tail_speed_rad_s[i] - omega1;
            samples.push(Sample {
                t: x.t,
                theta1: theta1[k],
                omega1,
                theta2: x.motor_angle_rad[i],
                omega2,
                tail_speed: x.tail_speed_rad_s[i],
                tau_motor: x.torque_nm[i],
                tau_aero: x.aero_torque_nm[i],
                energy_abs: x.energy_abs_j[0] + x.energy_abs_j[1],
                energy_signed: x.energy_signed_j[0] + x.energy_signed_j[1],
            });
            foot.push(FootSample {
                normal_force_n: x.normal_force_n,
                friction_ratio: x.friction_ratio,
                slip_x_m: x.slip_m[0],
                slip_y_m: x.slip_m[1],
                lift_m: x.foot_m[2] - first,
                roll_deg: x.error_deg[1],
                yaw_deg: x.yaw_deg,
            });
        }
        MonopodRun {
            samples,
            foot,
            fell_at_s: self.fell_at_s,
        }
    }
}

/// The two-tail robot in contact, ready to step.
pub struct TwoAxisSim {
    robot: LoadedRobot,
    drag: DragInducerSet,
    controller: TwoAxisController,
    leg: RigidBodyHandle,
    body: RigidBodyHandle,
    tails: [RigidBodyHandle; 2],
    axes_local: [Vector; 2],
    foot_in_body: Vector,
    foot_start: Vector,
    heading_last: f64,
    yaw_rad: f64,
    options: TwoAxisOptions,
    /// The runner's state: step, pushes, motor meter, energy check, fall limit.
    core: RunCore,
    inducers: Vec<InducerHandle>,
    foot: Option<ColliderHandle>,
    /// The foot's lowest point now (after the last step), world.
    foot_point: Option<Vector3<f64>>,
    /// Each body's centre of mass at the step's start (a buffer reused every step).
    coms: Vec<(RigidBodyHandle, Vector3<f64>)>,
    contact_slip: Vector3<f64>,
    yaw_momentum_gain: f64,
    yaw_torque_impulse: f64,
    /// The yaw budget's anchor and momentum at the current step's start.
    budget_start: (Option<Vector3<f64>>, Option<f64>),
}

pub(crate) fn v64(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

impl TwoAxisSim {
    /// Loads the URDF text (`file` names it in errors) standing on its foot, tilted as the
    /// options say.
    pub fn from_urdf_str(
        xml: &str,
        file: &str,
        options: TwoAxisOptions,
    ) -> Result<Self, RobotError> {
        check_options(&options)?;
        let o = &options;
        let robot = setup::load_robot(xml, file, &load_options(o), o.dt_s, o.solver_iterations)?;
        let (body, tails) = tail_joints(&robot, file)?;
        let leg = setup::root_body(&robot, file)?;
        let wind: Box<dyn WindField> = match o.gust {
            Some(g) => Box::new(g),
            None => Box::new(crate::aero::NoWind),
        };
        let (drag, inducers) = setup::drag_on(&robot, o.air, wind)?;
        let foot_in_body = setup::foot_in_body(&robot);
        let leg_pose = *robot.world.bodies[leg].position();
        let foot_start = leg_pose * foot_in_body;
        let foot = setup::foot_collider(&robot);
        let foot_point = foot.map(|f| v64(lowest_point(&robot.world, f)));
        let axes_local = axes_in_leg(&robot, &tails, &leg_pose);
        let model = model_of(&robot, &tails, foot_start, &leg_pose, &axes_local);
        let fall = o.fall_tilt_deg.unwrap_or(80.0f64.max(o.tilt_deg + 10.0));
        let x = leg_pose.rotation * Vector::X;
        let pushes = o.pushes.iter().map(|p| PushAt {
            time_s: p.time_s,
            impulse_n_s: p.impulse_n_s.into(),
        });
        let core = RunCore {
            dt_s: o.dt_s,
            solver_iterations: o.solver_iterations,
            steps: 0,
            pushes: Pushes::new(pushes.collect()),
            meters: MotorMeters::new(2, o.limits.dc),
            check: EnergyCheck::new(&robot.world, v64(foot_start), o.gust.is_none()),
            fall_tilt_rad: fall.to_radians(),
        };
        Ok(Self {
            controller: TwoAxisController {
                gains: o.gains,
                model,
                limits: o.limits,
                compensation: o.compensation,
            },
            robot,
            drag,
            leg,
            body,
            tails,
            axes_local,
            foot_in_body,
            foot_start,
            heading_last: (x.y as f64).atan2(x.x as f64),
            yaw_rad: 0.0,
            core,
            inducers,
            foot_point,
            coms: Vec::new(),
            foot,
            contact_slip: Vector3::zeros(),
            yaw_momentum_gain: 0.0,
            yaw_torque_impulse: 0.0,
            budget_start: (None, None),
            options,
        })
    }

    /// Reads the file and loads it (see [`Self::from_urdf_str`]).
    pub fn from_urdf_file(
        path: &std::path::Path,
        options: TwoAxisOptions,
    ) -> Result<Self, RobotError> {
        let xml = crate::files::read_text_bounded(path, crate::files::MAX_URDF_BYTES).map_err(
            |source| urdf::UrdfError::Io {
                path: path.display().to_string(),
                operation: "read",
                source,
            },
        )?;
        Self::from_urdf_str(&xml, &path.display().to_string(), options)
    }

    /// The law (its model and compensations).
    pub fn controller(&self) -> &TwoAxisController {
        &self.controller
    }

    /// The loaded robot.
    pub fn robot(&self) -> &LoadedRobot {
        &self.robot
    }

    /// The foot's collider and the ground's, when the robot has both.
    pub fn foot_and_ground(&self) -> Option<(ColliderHandle, ColliderHandle)> {
        Some((self.foot?, self.robot.ground_collider?))
    }

    /// The drag on the robot's faces (each inducer's telemetry of the last step).
    pub fn drag(&self) -> &DragInducerSet {
        &self.drag
    }

    /// The drag of tail `i`'s inducers (0 pitch, 1 roll) about its axle, as the planar model's
    /// `τ = −k ω|ω|`: each face's lever is its distance from the axle, and the side it leads
    /// with when the tail turns positively picks `C_D` front or back. With the tail's mass
    /// and `It`, this is what the planar twin of that axis needs.
    ///
    /// An inducer whose normal is not along its travel is an error naming it: its drag is not a
    /// rotary `k ω|ω|`.
    pub fn tail_drag(&self, i: usize) -> Result<RotaryDrag, RobotError> {
        let i = i.min(1);
        rotary_drag(&self.robot, TAIL_JOINTS[i], self.tails[i], self.options.air)
    }

    /// The planar twin of axis `i` (0 pitch, 1 roll): the one-tail reference robot's leg, with
    /// the body's mass and pitch inertia set so that the twin's `J` about the foot and `G`
    /// are this robot's on that axis ([`Self::controller`]'s model), and this robot's tail on
    /// that axis (its mass, `It` and [`Self::tail_drag`]). `kind` `aerotail` gives the massless
    /// ideal of the same faces (the tail's mass goes to the body, so `J` and `G` stay).
    ///
    /// The planar model needs only `J`, `G`, `It` and the drag, so the leg's split is free:
    /// on an axis, one tail alone obeys the twin's equations.
    pub fn planar_twin(&self, i: usize, kind: TailKind) -> Result<RobotParams, RobotError> {
        let i = i.min(1);
        let m = self.controller.model;
        let twin = TwinAxis {
            joint: TAIL_JOINTS[i],
            inertia_kg_m2: m.inertia_kg_m2.col(i)[i],
            gravity_coefficient_nm: m.gravity_coefficient_nm,
            spin_inertia_kg_m2: m.spin_inertia_kg_m2[i],
            tail_mass_kg: self.tail_mass_kg(i),
            share: TailShare::ONE,
        };
        twin.params(&self.robot.document.file, kind, self.tail_drag(i)?)
    }

    /// Tail `i`'s mass, kg.
    pub fn tail_mass_kg(&self, i: usize) -> f64 {
        self.robot
            .masses
            .get(self.tails[i.min(1)])
            .map_or(0.0, |m| m.mass_kg)
    }

    /// Kinetic plus gravitational energy of every dynamic body, J.
    pub fn mechanical_energy_j(&self) -> f64 {
        mechanical_energy_j(&self.robot.world)
    }

    /// Angular momentum of the robot about the vertical through `a`, kg·m²/s: each body's
    /// `m (c − a) × v + I ω`, from its true mass properties.
    fn yaw_momentum_about(&self, a: Vector3<f64>) -> f64 {
        let mut l = 0.0;
        for b in &self.robot.bodies {
            let rb = &self.robot.world.bodies[b.body];
            let Some(mp) = self.robot.masses.get(b.body) else {
                continue;
            };
            let (com, inertia) = mp.world_na(&isometry_of(rb.position()));
            let lin = (com - a).cross(&(v64(rb.linvel()) * mp.mass_kg));
            l += lin.z + (inertia * v64(rb.angvel())).z;
        }
        l
    }

    fn reading(&self) -> TwoAxisReading {
        let b = &self.robot.world.bodies;
        let leg = &b[self.leg];
        let rot = leg.position().rotation;
        let axes = self.axes_local.map(|a| v64(rot * a));
        TwoAxisReading {
            up: v64(rot * Vector::Z).into(),
            axes: axes.map(Into::into),
            omega: v64(leg.angvel()).into(),
            tail_spin: [0, 1].map(|i| v64(b[self.tails[i]].angvel()).dot(&axes[i])),
            leg_to_world: (*isometry_of(leg.position())
                .rotation
                .to_rotation_matrix()
                .matrix())
            .into(),
        }
    }

    /// One step; returns the sample of the state at its start.
    pub fn step(&mut self) -> Result<TwoAxisSample, RobotError> {
        runner::step(self)
    }

    /// Runs for `duration_s`, stopping at a fall. A non-finite state, or (in still air) an energy
    /// gain beyond what the motors and pushes supplied, is [`RobotError::BlowUp`].
    pub fn run(self, duration_s: f64) -> Result<TwoAxisRun, RobotError> {
        let (run, error) = self.run_to_failure(duration_s);
        match error {
            Some(e) => Err(e),
            None => Ok(run),
        }
    }

    /// As [`Self::run`], but a run that blows up keeps its samples up to the step before: the
    /// error comes back beside them (a study's row can show how the robot got there).
    pub fn run_to_failure(mut self, duration_s: f64) -> (TwoAxisRun, Option<RobotError>) {
        let (run, error) = runner::run_to_failure(&mut self, duration_s);
        let run = TwoAxisRun {
            samples: run.samples,
            fell_at_s: run.fell_at_s,
        };
        (run, error)
    }

    /// Records each body's centre of mass at the step's start, and returns the angular momentum
    /// about the vertical through `anchor` (none without an anchor).
    fn start_yaw_budget(&mut self, anchor: Option<Vector3<f64>>) -> Option<f64> {
        self.coms.clear();
        for b in &self.robot.bodies {
            let c = v64(self.robot.world.bodies[b.body].center_of_mass());
            self.coms.push((b.body, c));
        }
        anchor.map(|a| self.yaw_momentum_about(a))
    }

    /// One pass over the faces' telemetry: each tail's drag torque about its axle (world
    /// `axes`), and the drag's torque about the vertical through `anchor` (the budget's
    /// external torque; 0 without an anchor).
    fn drag_torques(
        &self,
        axes: &[Vector3<f64>; 2],
        anchor: Option<Vector3<f64>>,
    ) -> ([f64; 2], f64) {
        let mut aero = [0.0; 2];
        let mut torque_z = 0.0;
        for &h in &self.inducers {
            let (Some(ind), Some(tel)) = (self.drag.get(h), self.drag.telemetry(h)) else {
                continue;
            };
            if let Some(i) = self.tails.iter().position(|&t| t == ind.body) {
                aero[i] += Vector3::from(tel.torque_com_world).dot(&axes[i]);
            }
            if let Some(a) = anchor {
                if let Some(&(_, c)) = self.coms.iter().find(|(b, _)| *b == ind.body) {
                    let torque = Vector3::from(tel.torque_com_world);
                    torque_z += (torque + (c - a).cross(&tel.force_world.into())).z;
                }
            }
        }
        (aero, torque_z)
    }

    /// The foot's displacement from its start (the foot link's origin), world.
    fn foot_slip(&self) -> Vector {
        let leg = &self.robot.world.bodies[self.leg];
        leg.position() * self.foot_in_body - self.foot_start
    }

    /// Follows the leg's heading since the last step and returns the unwrapped yaw, rad.
    fn advance_yaw(&mut self) -> f64 {
        let leg = &self.robot.world.bodies[self.leg];
        let heading = r_heading(leg.position().rotation);
        let turn = (heading - self.heading_last + std::f64::consts::PI)
            .rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        self.heading_last = heading;
        self.yaw_rad += turn;
        self.yaw_rad
    }

    /// The foot's lowest point now (kept as the next step's anchor), the sliding of its material
    /// point over the step, and the ground's forces on it; zeros without a foot or a ground.
    fn foot_contact(&mut self, dt: f64) -> (Vector3<f64>, PairForces) {
        self.foot_point = self.foot.map(|f| v64(lowest_point(&self.robot.world, f)));
        match (self.foot, self.foot_point, self.robot.ground_collider) {
            (Some(f), Some(p), Some(g)) => {
                let leg = &self.robot.world.bodies[self.leg];
                let c = v64(leg.center_of_mass());
                let v = v64(leg.linvel()) + v64(leg.angvel()).cross(&(p - c));
                self.contact_slip += Vector3::new(v.x, v.y, 0.0) * dt;
                (p, pair_forces(&self.robot.world, f, g, dt))
            }
            _ => (Vector3::zeros(), PairForces::default()),
        }
    }
}

/// The two-axis law's command at a step's start, with the reading it came from.
pub struct TwoAxisCommand {
    reading: TwoAxisReading,
    tau: [f64; 2],
    errors: [f64; 2],
}

impl runner::Command for TwoAxisCommand {
    fn torque_nm(&self) -> [f64; 2] {
        self.tau
    }

    fn motor_speed_rad_s(&self) -> [f64; 2] {
        self.reading.motor_speed()
    }
}

impl Rig for TwoAxisSim {
    type Command = TwoAxisCommand;
    type Sample = TwoAxisSample;

    fn core(&self) -> &RunCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut RunCore {
        &mut self.core
    }

    fn world_and_drag(&mut self) -> (&mut rapier3d::pipeline::PhysicsWorld, &mut DragInducerSet) {
        (&mut self.robot.world, &mut self.drag)
    }

    fn command(&mut self) -> TwoAxisCommand {
        let reading = self.reading();
        let tau = self.controller.torques(&reading);
        let (e, _) = self.controller.errors(&reading);
        let errors = [e[0], e[1]];
        TwoAxisCommand {
            reading,
            tau,
            errors,
        }
    }

    /// The ideal actuators: `+τ a` on each tail and `−τ a` on the body, about the world axes,
    /// and the push on the body.
    fn actuate(&mut self, c: &TwoAxisCommand, push: Vector3<f64>) {
        let bodies = &mut self.robot.world.bodies;
        let mut on_body = Vector::ZERO;
        for i in 0..2 {
            let a: Vector3<f64> = c.reading.axes[i].into();
            let torque = Vector::new(a.x as Real, a.y as Real, a.z as Real) * c.tau[i] as Real;
            let tail = &mut bodies[self.tails[i]];
            tail.reset_torques(true);
            tail.add_torque(torque, true);
            on_body -= torque;
        }
        let body = &mut bodies[self.body];
        body.reset_torques(true);
        body.add_torque(on_body, true);
        body.reset_forces(true);
        body.add_force(
            Vector::new(push.x as Real, push.y as Real, push.z as Real),
            true,
        );
    }

    fn pushed_body(&self) -> RigidBodyHandle {
        self.body
    }

    fn before_physics(&mut self, _: &TwoAxisCommand) {
        // The budget's reference: the vertical through the contact point at the step's start
        // (the foot's lowest point after the last step: nothing has moved since).
        let anchor = self.foot_point;
        self.budget_start = (anchor, self.start_yaw_budget(anchor));
    }

    fn sample(&mut self, c: &TwoAxisCommand, t: f64) -> TwoAxisSample {
        let dt = self.core.dt_s;
        let r = &c.reading;
        let axes: [Vector3<f64>; 2] = r.axes.map(Into::into);
        let (anchor, momentum_before) = self.budget_start;
        let (aero, torque_z) = self.drag_torques(&axes, anchor);
        if let (Some(a), Some(before)) = (anchor, momentum_before) {
            self.yaw_momentum_gain += self.yaw_momentum_about(a) - before;
            self.yaw_torque_impulse += torque_z * dt;
        }
        let foot = self.foot_slip();
        let yaw = self.advance_yaw();
        let tilt_deg = r.tilt_rad().to_degrees();
        let lean_deg = lean_deg(r, tilt_deg);
        let (foot_m, forces) = self.foot_contact(dt);
        let m = self.core.meters.meters();
        TwoAxisSample {
            t,
            tilt_deg,
            lean_deg,
            error_deg: [c.errors[0].to_degrees(), c.errors[1].to_degrees()],
            yaw_deg: yaw.to_degrees(),
            torque_nm: c.tau,
            tail_speed_rad_s: r.tail_spin,
            energy_abs_j: m.map(|m| m.energy().mechanical_j),
            energy_signed_j: m.map(|m| m.signed_j()),
            energy_drawn_j: m.map(|m| m.energy().electrical_j),
            energy_regen_j: m.map(|m| m.energy().electrical_regen_j),
            motor_angle_rad: self.core.meters.angle_rad(),
            aero_torque_nm: aero,
            slip_m: [foot.x as f64, foot.y as f64],
            foot_m: foot_m.into(),
            normal_force_n: forces.normal_force_n,
            friction_ratio: forces.friction_ratio(),
            contact_points: forces.points,
            contact_slip_m: [self.contact_slip.x, self.contact_slip.y],
            yaw_momentum_gain: self.yaw_momentum_gain,
            yaw_torque_impulse: self.yaw_torque_impulse,
        }
    }

    fn motor_speeds(&self) -> [f64; 2] {
        self.reading().motor_speed()
    }

    fn blow_up_text(
        &self,
        _: &TwoAxisSample,
        gain: Option<f64>,
        supplied: f64,
    ) -> (String, String) {
        runner::solver_blow_up_text(
            &self.core,
            gain,
            supplied,
            "use a smaller rapier.dt_s or more rapier.solver_iterations",
        )
    }
}

impl runner::RunSample for TwoAxisSample {
    fn time_s(&self) -> f64 {
        self.t
    }

    fn tilt_rad(&self) -> f64 {
        self.tilt_deg.to_radians()
    }

    fn finite(&self) -> bool {
        runner::finite_state(self.tilt_deg, &self.torque_nm, &self.tail_speed_rad_s)
    }
}

/// Checks the options of a two-axis run.
fn check_options(o: &TwoAxisOptions) -> Result<(), RobotError> {
    let dt_ok = o.dt_s > 0.0 && o.dt_s <= 0.1;
    require("rapier.dt_s", o.dt_s, dt_ok, "a time step in (0, 0.1] s")?;
    let tilt_ok = (0.0..90.0).contains(&o.tilt_deg);
    require("tilt_deg", o.tilt_deg, tilt_ok, "a tilt in [0, 90) degrees")?;
    require(
        "azimuth_deg",
        o.azimuth_deg,
        true,
        "a finite angle, degrees",
    )?;
    let f = o.friction;
    require(
        "rapier.friction",
        f,
        f >= 0.0,
        "a friction coefficient >= 0",
    )?;
    check_solver_iterations(o.solver_iterations)?;
    for p in &o.pushes {
        require("pushes.time_s", p.time_s, p.time_s >= 0.0, "a time >= 0 s")?;
        for c in p.impulse_n_s {
            require("pushes.impulse_n_s", c, true, "a finite impulse, N s")?;
        }
    }
    if let Some(g) = &o.gust {
        require("gust.start_s", g.start_s, true, "a finite time, s")?;
        let d = g.duration_s;
        require("gust.duration_s", d, d > 0.0, "a duration > 0 s")?;
        for c in g.peak_m_s {
            require("gust.peak_m_s", c, true, "a finite wind, m/s")?;
        }
    }
    if let Some(v) = o.fall_tilt_deg {
        require("fall_tilt_deg", v, v > 0.0, "a tilt > 0 degrees")?;
    }
    if let Some(r) = o.inertia_floor {
        let ok = (0.0..=1.0).contains(&r);
        require("inertia_floor", r, ok, "a fraction in [0, 1]")?;
    }
    Ok(())
}

/// How the URDF is loaded: standing on its foot in contact, tilted as the options say.
pub(crate) fn load_options(o: &TwoAxisOptions) -> LoadOptions {
    // Tilt the leg's axis towards the azimuth: u = (sin α cos ψ, sin α sin ψ, cos α), as
    // R = Ry(pitch) Rx(roll) with roll = asin(−u_y), pitch = atan2(u_x, u_z).
    // Exact on the axes: at azimuth 90° the pitch must be 0, not cos(π/2) = 6e-17 (a seed
    // that breaks the mirror symmetry, which the free yaw then amplifies).
    let (sa, ca) = sin_cos_deg(o.tilt_deg);
    let (sp, cp) = sin_cos_deg(o.azimuth_deg);
    let u = Vector3::new(sa * cp, sa * sp, ca);
    LoadOptions {
        base: BaseMode::Contact,
        initial_pitch_rad: u.x.atan2(u.z),
        initial_roll_rad: (-u.y).asin(),
        friction: o.friction,
        ground_half_extent_m: 1.0,
        contact: o.contact,
        foot_apart: o.foot_apart,
        inertia_floor: o.inertia_floor,
        ..Default::default()
    }
}

/// The body (the tails' parent) and the two tails (pitch, roll) of [`TAIL_JOINTS`].
fn tail_joints(
    robot: &LoadedRobot,
    file: &str,
) -> Result<(RigidBodyHandle, [RigidBodyHandle; 2]), RobotError> {
    let mut tails = [RigidBodyHandle::invalid(); 2];
    let mut body = RigidBodyHandle::invalid();
    for (i, name) in TAIL_JOINTS.iter().enumerate() {
        let j = robot.joints.get(*name).ok_or_else(|| {
            setup::structure(
                file,
                format!(
                    "no joint `{name}`: a two-axis robot has `tail_joint` (pitch) and \
                     `roll_tail_joint` (roll); generate one with `aerotail urdf --tails 2`"
                ),
            )
        })?;
        tails[i] = j.child;
        body = j.parent;
    }
    Ok((body, tails))
}

/// The tails' axes in the leg's frame: the joints' world axes at load, turned back.
fn axes_in_leg(robot: &LoadedRobot, tails: &[RigidBodyHandle; 2], leg_pose: &Pose) -> [Vector; 2] {
    let mut axes_local = [Vector::ZERO; 2];
    for (i, &t) in tails.iter().enumerate() {
        let joint_axis = robot
            .document
            .joints
            .iter()
            .find(|j| j.name == TAIL_JOINTS[i]);
        let axis_in_tail = joint_axis.map_or(Vector3::y(), |j| Vector3::from(j.axis).normalize());
        let tail_rot = robot.world.bodies[t].position().rotation;
        let world = tail_rot * v64_to(axis_in_tail);
        axes_local[i] = leg_pose.rotation.inverse() * world;
    }
    axes_local
}

/// Where the top leans, seen from above: the tilt `tilt_deg` along the horizontal direction
/// of the leg's axis (zero when upright), degrees.
fn lean_deg(r: &TwoAxisReading, tilt_deg: f64) -> [f64; 2] {
    let h = r.up.x.hypot(r.up.y);
    if h > 0.0 {
        [tilt_deg * r.up.x / h, tilt_deg * r.up.y / h]
    } else {
        [0.0; 2]
    }
}

/// `(sin, cos)` of an angle in degrees, exact at multiples of 90°.
pub(crate) fn sin_cos_deg(deg: f64) -> (f64, f64) {
    let d = deg.rem_euclid(360.0);
    match d {
        0.0 => (0.0, 1.0),
        90.0 => (1.0, 0.0),
        180.0 => (0.0, -1.0),
        270.0 => (-1.0, 0.0),
        _ => d.to_radians().sin_cos(),
    }
}

pub(crate) fn v64_to(v: Vector3<f64>) -> Vector {
    Vector::new(v.x as Real, v.y as Real, v.z as Real)
}

/// The heading of a rotation's `x` axis in the world's x–y plane, rad.
fn r_heading(rot: Rotation) -> f64 {
    let x = rot * Vector::X;
    (x.y as f64).atan2(x.x as f64)
}

/// `J` on the two tail axes about the foot, `G = g Σ m h` and each tail's `It`, from the bodies'
/// true mass properties: the non-tail bodies whole, the tails as point masses at their centres
/// (their own inertia is their spin, `It`).
fn model_of(
    robot: &LoadedRobot,
    tails: &[RigidBodyHandle; 2],
    foot: Vector,
    leg_pose: &Pose,
    axes_local: &[Vector; 2],
) -> TwoAxisModel {
    let up = v64(leg_pose.rotation * Vector::Z);
    let axes = axes_local.map(|a| v64(leg_pose.rotation * a));
    let s = mass_sums(
        robot,
        &[(tails[0], axes[0]), (tails[1], axes[1])],
        v64(foot),
        up,
    );
    let j = s.inertia_kg_m2;
    let block = Matrix2::from_fn(|r, c| axes[r].dot(&(j * axes[c])));
    let rot = *isometry_of(leg_pose).rotation.to_rotation_matrix().matrix();
    TwoAxisModel {
        inertia_kg_m2: block.into(),
        inertia_foot_leg_frame_kg_m2: (rot.transpose() * j * rot).into(),
        gravity_coefficient_nm: s.gravity_coefficient_nm,
        spin_inertia_kg_m2: s.spin_inertia_kg_m2,
    }
}

/// A robot's mass sums about a pivot, from its bodies' true mass properties.
pub(crate) struct MassSums {
    /// `J` about the pivot, world axes: the non-tail bodies whole, the tails as point masses at
    /// their centres.
    pub inertia_kg_m2: Matrix3<f64>,
    /// `G = g Σ m (c − pivot)·up`, N·m.
    pub gravity_coefficient_nm: f64,
    /// Each tail's `It` about its axis (0 for a tail not given).
    pub spin_inertia_kg_m2: [f64; 2],
    /// The mass, kg.
    pub mass_kg: f64,
    /// The centre of mass's height along `up` above the pivot, m.
    pub com_height_m: f64,
}

/// [`MassSums`] about `pivot` with `up`, each tail given as its body and its world axis.
pub(crate) fn mass_sums(
    robot: &LoadedRobot,
    tails: &[(RigidBodyHandle, Vector3<f64>)],
    pivot: Vector3<f64>,
    up: Vector3<f64>,
) -> MassSums {
    let mut j = Matrix3::zeros();
    let (mut g, mut mass, mut h) = (0.0, 0.0, 0.0);
    let mut spin = [0.0; 2];
    let gravity = robot.world.gravity.length() as f64;
    for b in &robot.bodies {
        let rb = &robot.world.bodies[b.body];
        let Some(mp) = robot.masses.get(b.body) else {
            continue;
        };
        let (com, inertia) = mp.world_na(&isometry_of(rb.position()));
        let d = com - pivot;
        let m = mp.mass_kg;
        j += Matrix3::identity() * (m * d.norm_squared()) - d * d.transpose() * m;
        if let Some(i) = tails.iter().position(|&(t, _)| t == b.body) {
            let a = tails[i].1;
            spin[i] = a.dot(&(inertia * a));
        } else {
            j += inertia;
        }
        g += gravity * m * d.dot(&up);
        mass += m;
        h += m * d.dot(&up);
    }
    MassSums {
        inertia_kg_m2: j,
        gravity_coefficient_nm: g,
        spin_inertia_kg_m2: spin,
        mass_kg: mass,
        com_height_m: if mass > 0.0 { h / mass } else { 0.0 },
    }
}

/// The drag of a tail's inducers (the child body `tail` of the joint `joint`) about its axle,
/// as the planar model's `τ = −k ω|ω|`: each face's lever is its distance from the axle, and
/// the side it leads with when the tail turns positively picks `C_D` front or back. An inducer
/// whose normal is not along its travel is an error naming it.
pub(crate) fn rotary_drag(
    robot: &LoadedRobot,
    joint: &str,
    tail: RigidBodyHandle,
    air: Air,
) -> Result<RotaryDrag, RobotError> {
    let name = joint;
    let structure = |message: String| RobotError::Structure {
        file: robot.document.file.clone(),
        message,
    };
    let joint = robot
        .document
        .joints
        .iter()
        .find(|j| j.name == name)
        .ok_or_else(|| structure(format!("no joint `{name}`")))?;
    let link = robot
        .links
        .get(&joint.child)
        .ok_or_else(|| structure(format!("no body for the link `{}`", joint.child)))?;
    let in_body = crate::rapier::inertia::na_isometry(&link.pose_in_body);
    let axle = in_body.translation.vector;
    let axis = (in_body.rotation * Vector3::from(joint.axis)).normalize();
    let mut tips = Vec::new();
    for ind in robot.inducers.iter().filter(|d| d.body == tail) {
        let r = v64(ind.frame_local.translation) - axle;
        let r = r - axis * axis.dot(&r);
        let lever = r.norm();
        let travel = axis.cross(&r) / lever.max(f64::MIN_POSITIVE);
        let cos = v64(ind.frame_local.rotation * Vector::Z).dot(&travel);
        if lever <= 0.0 || (cos.abs() - 1.0).abs() > 1e-4 {
            return Err(structure(format!(
                "inducer `{}` on the `{name}` tail: its normal is not along its travel \
                 (|cos| = {:.6}), so its drag is not a rotary k w|w|",
                ind.name,
                cos.abs()
            )));
        }
        tips.push(TipInducer::facing(ind.inducer, lever, cos));
    }
    Ok(RotaryDrag::from_inducers(&tips, air))
}

/// One axis of a 3D robot, as its planar twin needs it: `J` about the support on the axis,
/// `G`, the tail's `It` and mass, and the tail's share of its torque on the axis
/// ([`TailShare`]: the twin's tail is the 3D tail through an ideal gear of that ratio).
pub(crate) struct TwinAxis<'a> {
    /// The tail's joint (named in errors).
    pub joint: &'a str,
    /// `J`, kg·m².
    pub inertia_kg_m2: f64,
    /// `G`, N·m.
    pub gravity_coefficient_nm: f64,
    /// `It`, kg·m².
    pub spin_inertia_kg_m2: f64,
    /// The tail's mass, kg.
    pub tail_mass_kg: f64,
    /// The tail's share `a·d` of its torque on the axis (1: the tail turns about it).
    pub share: TailShare,
}

impl TwinAxis<'_> {
    /// The one-tail reference robot's leg, with the body's mass and pitch inertia set so that
    /// the twin's `J` about the foot and `G` are these, and this tail (its mass, `It` and
    /// `drag`, through the share as [`Self::params_of`] takes it). `kind` `aerotail` gives the
    /// massless ideal of the same faces (the tail's mass goes to the body, so `J` and `G`
    /// stay). The planar model needs only `J`, `G`, `It` and the drag, so the leg's split is
    /// free.
    pub fn params(
        &self,
        file: &str,
        kind: TailKind,
        drag: RotaryDrag,
    ) -> Result<RobotParams, RobotError> {
        let (it, m2) = (self.spin_inertia_kg_m2, self.tail_mass_kg);
        if m2 <= 0.0 || it <= 0.0 {
            return Err(RobotError::Structure {
                file: file.to_string(),
                message: format!(
                "the `{}` tail has mass {m2} kg and It = {it} kg m^2: a planar twin needs both > 0",
                self.joint
            ),
            });
        }
        let tail = TailParams {
            kind,
            mass_kg: if kind == TailKind::Aerotail { 0.0 } else { m2 },
            half_length_m: (3.0 * it / m2).sqrt(),
            rotor_mass_kg: 0.0,
            rotor_inertia_kg_m2: 0.0,
            drag,
            geared_rotor: crate::planar::GearedRotor::NONE,
        };
        self.params_of(file, tail)
    }

    /// The twin of `J` and `G` with `tail` (any tail: its carried mass is in `J` and `G`), the
    /// tail seen through the share ([`TailShare::tail`]: `It' = s² It`, `K' = |s|³ K`), so that
    /// the twin's tail takes the axis's torque and turns at the 3D tail's speed over `s`.
    pub fn params_of(&self, file: &str, tail: TailParams) -> Result<RobotParams, RobotError> {
        let tail = self.share.tail(tail);
        let (j, g) = (self.inertia_kg_m2, self.gravity_coefficient_nm);
        let twin_error = |message: String| RobotError::Structure {
            file: file.to_string(),
            message,
        };
        let mut p = urdf::MonopodSpec::reference(urdf::MonopodTail::Aerotail).robot_params();
        let (m1, gravity) = (p.leg_mass_kg, p.gravity_m_s2);
        let mc = tail.carried_mass_kg();
        // The twin has `G = g l1 (m1 + 2 (m3 + mc))` and
        // `J = 4/3 m1 l1² + 4 (mc + m3) l1² + Ib`: the reference leg's `l1` when that leaves a
        // body of positive mass and inertia, else a shorter leg that does (a robot much larger
        // than the reference: `Ib ≥ 0` needs `l1 ≤ J g / 2G` about, `m3 > 0` needs
        // `l1 < G / g (m1 + 2 mc)`).
        let split = |l1: f64| {
            let m3 = (g / (gravity * l1) - m1) / 2.0 - mc;
            let ib = j - 4.0 / 3.0 * m1 * l1 * l1 - 4.0 * (mc + m3) * l1 * l1;
            (m3, ib)
        };
        let ok = |(m3, ib): (f64, f64)| m3 > 0.0 && ib >= 0.0;
        let mut l1 = p.leg_half_length_m;
        if !ok(split(l1)) {
            l1 = (0.5 * j * gravity / g).min(0.5 * g / (gravity * (m1 + 2.0 * mc)));
        }
        let (m3, ib) = split(l1);
        if !ok((m3, ib)) {
            return Err(twin_error(format!(
                "no planar twin has J = {j} kg m^2 and G = {g} N m on the `{}` axis (body mass \
                 {m3} kg, inertia {ib} kg m^2 with a leg of half length {l1} m)",
                self.joint
            )));
        }
        p.leg_half_length_m = l1;
        p.body_mass_kg = m3;
        p.body_pitch_inertia_kg_m2 = ib;
        p.tail = tail;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-minus-cosine gust: still before and after, `V` at its middle, `V/2` at a quarter.
    #[test]
    fn gust_is_one_minus_cosine() {
        let g = Gust {
            start_s: 1.0,
            duration_s: 2.0,
            peak_m_s: [0.0, 4.0, 0.0],
        };
        let at = |t: f64| g.wind_at(DVec3::ZERO, t).y;
        assert_eq!(at(0.5), 0.0);
        assert_eq!(at(3.5), 0.0);
        assert!((at(2.0) - 4.0).abs() < 1e-12);
        assert!((at(1.5) - 2.0).abs() < 1e-12);
        assert_eq!(g.uniform(2.0).unwrap().y, at(2.0));
    }
}
