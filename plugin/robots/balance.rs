//! AeroTail on any robot: a URDF with one or two tails (from `aerotail graft`, or written by
//! hand) standing on its support in contact, balanced by the computed-torque law with a model
//! derived from the loaded bodies' true mass properties about that support.
//!
//! ```
//! use aerotail::robots::balance::{BalanceOptions, BalanceSim, Support};
//! use aerotail::urdf::MonopodSpec;
//!
//! // Any URDF with tails will do (`aerotail graft` adds them); here the two-tail monopod.
//! let xml = MonopodSpec::reference_two_tails(None).to_urdf_string()?;
//! let options = BalanceOptions { tilt_deg: 10.0, azimuth_deg: 30.0, ..Default::default() };
//! let sim = BalanceSim::from_urdf_str(&xml, "two_tails.urdf", Support::Point("foot".into()), options)?;
//! let model = sim.model().clone(); // J, G and each It about the foot, from the loaded bodies
//! assert!(model.gravity_coefficient_nm > 0.0);
//! let run = sim.run(2.0)?;
//! assert!(run.fell_at_s.is_none());
//! assert!(run.samples.last().unwrap().tilt_deg < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The support
//!
//! [`Support::Point`] is one link whose collision touches the ground at one point (a ball
//! foot): the robot balances in two axes, with two tails (the law of
//! [`crate::control::two_axis`]). [`Support::Line`] is two links that touch at two points (two
//! feet, e.g. a quadruped's diagonal pair): the robot turns about the line through them, and one
//! tail balances it about that line (the planar law of [`crate::control::BalanceController`],
//! exact there while the joints hold). A tail's axis must lie within 25° of the line; the law
//! gives it the line's torque over its share `a·d` of it, the component across the line is
//! carried by the feet, and the line's planar twin sees the tail through that share
//! ([`TailShare`]: an ideal gear). On a point, the law takes
//! `J` and `G` about the point that touches at upright: a ball foot of radius `ρ` rolls, and the
//! law's over-compensation of `Mgρ sin α` stiffens the loop to `Kp + Mgρ/J` (docs/model.md §6,
//! "The approximations of the 3D balancer").
//!
//! **Upright** is where the centre of mass is straight above the support (above the contact
//! point, or above the line, the line level). The runner turns the whole robot (its zero joint
//! pose) about its root to make it so, then tilts it by [`BalanceOptions::tilt_deg`]: for a point,
//! towards [`BalanceOptions::azimuth_deg`]; for a line, about it (positive by the right-hand
//! rule about the direction from the first foot to the second). The contact points are the
//! support shapes' lowest points at that pose (found by a fixed-point iteration: for a ball,
//! its centre is under the centre of mass).
//!
//! Only the support touches the ground: the other links' colliders are filtered from it (the
//! other feet are taken as lifted clear). Links that start below the ground are listed in
//! [`BalanceSim::warnings`], with how deep.
//!
//! # The model
//!
//! About a support point `p` (for a line, its first contact point; the line's direction `d`):
//! - `J = Σ (I_c + m (|r|² 1 − r rᵀ))` over the non-tail bodies, the tails as point masses at
//!   their centres (their own spin inertia `It` is the tail's);
//! - `G = g Σ m r·u`, with `u` the unit vector from the support to the centre of mass at upright
//!   (for a line, square to it): gravity's moment at tilt `α` is `G sin α`;
//! - point: the 2 × 2 block of `J` on the tails' axes, and `J` in the root's frame (Euler's
//!   term); line: `J_d = d·J d`.
//!
//! # The robot's other joints
//!
//! They are held ([`HeldJoints`]): fused as fixed at load (the default: the robot the model
//! describes), or by rapier's joint motors, a stiff critically damped spring to their start
//! position solved implicitly. The model takes them rigid either way; the motors let a heavy
//! robot's support legs sag (Unitree A1 at 20 Hz settles 4.6° off upright, its tail spinning
//! at 70 rad/s to hold it there).
//!
//! # Thin rods in rapier's multibody
//!
//! A tail rod's axial inertia is tiny against its spin inertia (a 0.2 kg, 0.6 m rod of the
//! reference radius: 2.25e-7 against 6e-3 kg·m²), and rapier 0.36's multibody computes such a
//! link's world inertia wrongly (even indefinite): on Unitree A1 the run at 1 ms blew up after
//! 0.1 to 3.7 s. The runner hands rapier a floor of 1 % of the largest principal moment
//! ([`BalanceOptions::inertia_floor`], [`crate::rapier::multibody_rod`]); the model and the
//! energy keep the file's inertias.

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use rapier3d::glamx::{DMat3, DPose3, DQuat, DVec3};
use rapier3d::prelude::*;

use crate::aero::{Air, RotaryDrag};
use crate::check::require;
use crate::control::{
    BalanceController, BodyReading, Compensation, ControlModel, MotorLimits, PdGains,
    TwoAxisController, TwoAxisModel, TwoAxisReading,
};
use crate::drag::{DragInducerSet, InducerHandle};
use crate::planar::{EquationSet, RobotParams, Sample, TailKind, TailParams};
use crate::rapier::inertia::isometry_of;
use crate::robots::monopod::{check_solver_iterations, mechanical_energy_j, RobotError};
use crate::robots::runner::{self, EnergyCheck, MotorMeters, PushAt, Pushes, Rig, RunCore};
use crate::robots::setup;
use crate::robots::two_axis::{
    mass_sums, rotary_drag, sin_cos_deg, v64, v64_to as v32, Push3, TwinAxis,
};
use crate::urdf::{
    self, BaseMode, InertiaCheck, JointKind, LoadOptions, LoadedRobot, UrdfDocument,
};

/// Where the robot stands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Support {
    /// One link touching at one point (a ball foot): two tails balance it.
    Point(String),
    /// Two links touching at two points: one tail balances it about the line through them.
    Line(String, String),
}

impl Support {
    /// `LINK` or `LINK,LINK` (the command line's `--support`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        match parts.as_slice() {
            [a] if !a.is_empty() => Ok(Self::Point((*a).into())),
            [a, b] if !a.is_empty() && !b.is_empty() && a != b => {
                Ok(Self::Line((*a).into(), (*b).into()))
            }
            _ => Err(format!(
                "`{text}`: expected one link (a point foot) or two different links separated by \
                 a comma (a line of two feet)"
            )),
        }
    }

    /// The support's links.
    pub fn links(&self) -> Vec<&str> {
        match self {
            Self::Point(a) => vec![a],
            Self::Line(a, b) => vec![a, b],
        }
    }

    /// How many tails it needs: two for a point, one for a line.
    pub fn tails_needed(&self) -> usize {
        match self {
            Self::Point(_) => 2,
            Self::Line(..) => 1,
        }
    }
}

impl std::fmt::Display for Support {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.links().join(","))
    }
}

/// How the robot's joints other than the tails are held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HeldJoints {
    /// rapier's joint motor on each, to its zero position: a spring of natural frequency
    /// `frequency_hz` and damping ratio `damping_ratio` per unit of the joint's effective
    /// inertia (rapier's acceleration-based motor model), solved implicitly.
    Pd {
        /// Natural frequency, Hz.
        frequency_hz: f64,
        /// Damping ratio (1: critical).
        damping_ratio: f64,
    },
    /// Every such joint loaded as `fixed` (fused with its parent).
    Fused,
}

impl Default for HeldJoints {
    /// Fused: the robot the model describes. rapier's motors at 20 Hz let a 14 kg quadruped's
    /// support legs sag until the balance point moves by 4.6° (measured on Unitree A1).
    fn default() -> Self {
        Self::Fused
    }
}

impl HeldJoints {
    /// The motors of [`HeldJoints::Pd`] at 20 Hz, critically damped.
    pub const STIFF_PD: Self = Self::Pd {
        frequency_hz: 20.0,
        damping_ratio: 1.0,
    };
}

/// Options of a balance run, with `..Default::default()`.
#[derive(Clone, Debug, PartialEq)]
pub struct BalanceOptions {
    /// Initial tilt from upright, degrees. Default 10. A point's is in `[0, 90)`; a line's is
    /// signed, in `(−90, 90)`.
    pub tilt_deg: f64,
    /// Direction a point-supported robot's top starts tipped towards, degrees from `+x` towards
    /// `+y`. Default 0. A line support takes no azimuth (it must be 0).
    pub azimuth_deg: f64,
    /// Time step, s. Default 1e-3.
    pub dt_s: f64,
    /// rapier solver iterations. Default 4 (see the two-axis robot's).
    pub solver_iterations: usize,
    /// Friction of the support and the ground. Default 1.0.
    pub friction: f64,
    /// PD gains. Default the reference set.
    pub gains: PdGains,
    /// Motor limits, every tail. Default none.
    pub limits: MotorLimits,
    /// What the two-axis law compensates (point support). Default all.
    pub compensation: Compensation,
    /// Air. Default sea level.
    pub air: Air,
    /// Pushes on the root body, in time order. Default none.
    pub pushes: Vec<Push3>,
    /// Tilt beyond which the robot has fallen, degrees. Default 80, or 10° past the start.
    pub fall_tilt_deg: Option<f64>,
    /// How the other joints are held. Default [`HeldJoints::Fused`].
    pub held: HeldJoints,
    /// The tails' joints, in order (point: the first balances the axis nearer the robot's `y`).
    /// Default: every revolute or continuous joint whose child link carries inducers, in file
    /// order.
    pub tail_joints: Option<Vec<String>>,
    /// What an implausible `<inertial>` does. Default strict.
    pub inertia_check: InertiaCheck,
    /// The pose the robot stands and is held in: a position (rad, or m for a slider) per named
    /// joint, every other joint at 0. Default none (the zero pose). Each joint is re-zeroed
    /// there before the load (its origin turned by the position, its limits shifted), so the
    /// held joints' target is their start.
    pub joint_positions: Vec<(String, f64)>,
    /// How the contacts are set up ([`LoadOptions::contact`]). Default exact.
    pub contact: crate::rapier::ContactSettings,
    /// The floor on each multibody link's smallest principal moment handed to rapier, as a
    /// fraction of its largest ([`crate::rapier::multibody_rod`]): a thin tail rod otherwise
    /// makes rapier 0.36's multibody blow up. The law's model keeps the true inertias. Default
    /// `Some(1e-2)`; `None` hands rapier the file's.
    pub inertia_floor: Option<f64>,
}

impl Default for BalanceOptions {
    fn default() -> Self {
        Self {
            tilt_deg: 10.0,
            azimuth_deg: 0.0,
            dt_s: 1e-3,
            solver_iterations: 4,
            friction: 1.0,
            gains: crate::reference::REFERENCE_GAINS,
            limits: MotorLimits::default(),
            compensation: Compensation::ALL,
            air: Air::default(),
            pushes: Vec::new(),
            fall_tilt_deg: None,
            held: HeldJoints::default(),
            tail_joints: None,
            inertia_check: InertiaCheck::Strict,
            joint_positions: Vec::new(),
            contact: crate::rapier::ContactSettings::EXACT,
            inertia_floor: Some(crate::rapier::multibody_rod::DEFAULT_MIN_INERTIA_RATIO),
        }
    }
}

/// The law's model of a robot on its support, from its bodies' true mass properties.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BalanceModel {
    /// The support's links.
    pub support: Vec<String>,
    /// The tails' joints.
    pub tail_joints: Vec<String>,
    /// `J` on the tails' axes about the support, kg·m²: 2 × 2 (point) or 1 × 1 (line).
    pub inertia_kg_m2: Vec<Vec<f64>>,
    /// `G = g Σ m h`, N·m.
    pub gravity_coefficient_nm: f64,
    /// Each tail's `It` about its axle, kg·m².
    pub spin_inertia_kg_m2: Vec<f64>,
    /// Each tail's mass, kg.
    pub tail_mass_kg: Vec<f64>,
    /// The robot's mass, kg (tails included).
    pub mass_kg: f64,
    /// The centre of mass's distance from the support (point) or from the line, m.
    pub com_height_m: f64,
    /// The angle between the tail's axis and the line (line support), or between the two
    /// tails' axes (point), degrees.
    pub axis_angle_deg: f64,
    /// Each tail's centre of mass (its axle, for a tail pinned at its middle) above the pivot
    /// along upright, m: a mass `m` there adds `g m h` to `G`.
    pub tail_height_m: Vec<f64>,
    /// Each tail's centre's distance from the balanced axis through the pivot (the line, or
    /// the tail's own axis on a point), m: a mass `m` there adds `m r²` to `J`.
    pub tail_lever_m: Vec<f64>,
    /// On a line, where the centre of mass projects onto it at upright, as the fraction of the
    /// way from the first foot's contact to the second's: within [0, 1] the weight stands
    /// between the feet (0.5 midway, each foot carrying half); outside, one foot carries more
    /// than the weight and the other pulls, which a contact cannot (a warning says so).
    /// `None` on a point.
    pub com_along_line: Option<f64>,
}

/// One step's state (at its start) and what the step did. Per-tail arrays hold zeros for a
/// tail the robot does not have.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BalanceSample {
    /// Time, s.
    pub t: f64,
    /// Tilt from upright, degrees: the angle of the centre of mass's direction from the
    /// vertical (point), or the signed turn about the line (line).
    pub tilt_deg: f64,
    /// The error on each tail's axis, degrees (line: the tilt).
    pub error_deg: [f64; 2],
    /// Motor torques, N·m.
    pub torque_nm: [f64; 2],
    /// Tails' absolute spins about their axes, rad/s.
    pub tail_speed_rad_s: [f64; 2],
    /// Motor energy so far `∫|τ ω2| dt`, J (the paper's mechanical work).
    pub energy_abs_j: [f64; 2],
    /// The supply's draw so far through a driver without regeneration,
    /// `∫ max(0, τ ω2 + i² R) dt`, J (`R` of [`MotorLimits::dc`]; without one, an ideal
    /// torque source's `∫ max(0, τ ω2) dt`).
    pub energy_drawn_j: [f64; 2],
    /// The draw so far through a regenerating driver, `∫ (τ ω2 + i² R) dt`, J.
    pub energy_regen_j: [f64; 2],
    /// Each motor's angle so far, rad.
    pub motor_angle_rad: [f64; 2],
    /// The drag torque on each tail about its axle, N·m.
    pub aero_torque_nm: [f64; 2],
    /// What the law asked of each motor before its limits, N·m (equal to `torque_nm` while
    /// the motor can give it).
    pub asked_torque_nm: [f64; 2],
    /// The largest sliding so far of a support's material point at its contact,
    /// `|∫ (v + ω × (q − c)) dt|` (horizontal), m: zero for rolling without slipping.
    pub contact_slip_m: f64,
    /// The ground's normal force on the support in the step, N.
    pub normal_force_n: f64,
    /// The ground's normal force on each support foot in the step, N (a point: the first;
    /// a line: the feet in the support's order). A foot that carried weight and then none has
    /// lifted off ([`BalanceRun::lift_off_s`]).
    pub foot_normal_force_n: [f64; 2],
    /// The ground's friction force over its normal force in the step.
    pub friction_ratio: f64,
}

/// A finished balance run.
#[derive(Clone, Debug, PartialEq)]
pub struct BalanceRun {
    /// One sample per step.
    pub samples: Vec<BalanceSample>,
    /// When the robot fell, s.
    pub fell_at_s: Option<f64>,
}

impl BalanceRun {
    /// When each support foot first lifted off, s: the start of the first spell of at least
    /// [`LIFT_OFF_SPELL_S`] in which a foot that had carried weight carries none (the feet in
    /// [`BalanceSample::foot_normal_force_n`]'s order; `None` for a foot that never lifted,
    /// and for a point's absent second foot). On a line the tail's torque across the line,
    /// `τ sin β cos θ` at a tilt `θ`, is carried as the difference of the feet's normal
    /// forces, `N₀ − N₁ = 2 τ sin β cos θ / L`: a foot lifts when it passes half the weight's
    /// moment, `W L / 2` (docs/model.md §6). Each step's force is rapier's split of the load
    /// between the feet, which swings from step to step about the statics' (more the faster
    /// the tail spins): a foot left with a third of its share can read zero for a step, which
    /// is not a lift-off, hence the spell.
    pub fn lift_off_s(&self) -> [Option<f64>; 2] {
        let mut carried = [false; 2];
        let mut since: [Option<f64>; 2] = [None; 2];
        let mut lifted = [None; 2];
        let mut last_t = None;
        for s in &self.samples {
            let step = last_t.map_or(0.0, |t| s.t - t);
            last_t = Some(s.t);
            for k in 0..2 {
                if s.foot_normal_force_n[k] > 0.0 {
                    carried[k] = true;
                    since[k] = None;
                } else if carried[k] && lifted[k].is_none() {
                    let start = *since[k].get_or_insert(s.t);
                    // The spell covers the zero steps so far, each as long as the last.
                    if s.t - start + step >= LIFT_OFF_SPELL_S - 1e-12 {
                        lifted[k] = Some(start);
                    }
                }
            }
        }
        lifted
    }
}

/// How long a foot must carry nothing to have lifted off, s ([`BalanceRun::lift_off_s`]):
/// ten steps at the default 1 ms. rapier's split of a line's load between its feet can leave
/// a loaded foot weightless for a step (the two-foot bar held at 16°, its foot's mean 2.96 N
/// against the statics' 2.95 N, read zero in a single step); a foot in the air stays there
/// for the tail's time scale, tens of milliseconds at least.
pub const LIFT_OFF_SPELL_S: f64 = 0.01;

/// The law for a robot on its support, engine-free: what it reads (the root body's orientation
/// and angular velocity, the tails' angular velocities) and the torques it gives. The rapier
/// runner ([`BalanceSim`]) and Bevy's balancer both step it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BalanceLaw {
    /// The unit vector from the support to the centre of mass at upright, in the root body's
    /// frame.
    pub up_local: DVec3,
    /// The line's direction in the root body's frame (line support; unused on a point).
    pub line_local: DVec3,
    /// Each tail's axis in the root body's frame (the second unused on a line).
    pub axes_local: [DVec3; 2],
    /// Two axes (point) or one (line).
    pub kind: LawKind,
}

/// The two laws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LawKind {
    /// Two tails on a point foot: [`TwoAxisController`].
    Point(TwoAxisController),
    /// One tail on a line of feet: the planar law about the line, its torque divided by the
    /// tail's share `a·d` on the line, then limited.
    Line {
        /// The planar law (`J_d`, `G`; no limits: they act on the motor's torque).
        controller: BalanceController,
        /// `a·d`.
        share: f64,
        /// The motor's limits.
        limits: MotorLimits,
    },
}

/// A tail's share `s = a·d` of its torque on the line it balances (tail axis `a`, line
/// direction `d`), as the planar twin takes it: 1 on a point support and for a tail on its
/// own axis.
///
/// The 3D law gives the tail `τ_t = τ_line / s`, the line sees `s τ_t = τ_line`, and the tail's
/// spin `ω` turns the body about the line by `s ω`: the share is an ideal gear of ratio `s`
/// between the 3D tail and the line. So the twin's tail turns at `ω' = ω / s` and takes
/// `τ_line`; with the spin inertia `It' = s² It` and the drag `K' = |s|³ K` (each face's,
/// swapped when `s < 0`: `ω'` then turns the other way), multiplying the 3D tail's
/// `It ω̇ = τ_t − K ω|ω|` by `s` gives the twin's `It' ω̇' = τ_line − K' ω'|ω'|` exactly, and the
/// body's `J θ̈ = G sin θ − τ_line` is the same in both. The power is the same, `τ_line ω' =
/// τ_t ω`; the motor's speed is `ω₂' = ω₂ / s`; a DC motor of constant `k` is one of `|s| k`
/// with the same `R`, `V` and `i_max` (the same current, envelope and copper loss). A massless
/// twin ([`TailKind::Aerotail`]) needs only `K'`.
///
/// Back in the 3D tail's units ([`Self::to_tail`]): tail torque `τ_line / s`, tail and motor
/// speeds `s ω'`, `s ω₂'`; the energies are the twin's.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TailShare(pub f64);

impl TailShare {
    /// A tail on the axis it balances: the twin is the tail.
    pub const ONE: Self = Self(1.0);

    /// `It' = s² It`, kg·m².
    pub fn spin_inertia_kg_m2(self, it: f64) -> f64 {
        self.0 * self.0 * it
    }

    /// `K' = |s|³ K`, each face's (swapped when `s < 0`).
    pub fn drag(self, d: RotaryDrag) -> RotaryDrag {
        let c = self.0.abs().powi(3);
        let (front, back) = if self.0 < 0.0 {
            (d.k_negative, d.k_positive)
        } else {
            (d.k_positive, d.k_negative)
        };
        RotaryDrag {
            k_positive: c * front,
            k_negative: c * back,
        }
    }

    /// The twin's tail of a 3D tail: its mass kept (it is carried in `J` and `G`), its half
    /// length times `|s|` and its rotors' inertias times `s²` (`It' = s² It`), its drag `K'`.
    pub fn tail(self, t: TailParams) -> TailParams {
        TailParams {
            half_length_m: self.0.abs() * t.half_length_m,
            rotor_inertia_kg_m2: self.spin_inertia_kg_m2(t.rotor_inertia_kg_m2),
            drag: self.drag(t.drag),
            // The rotor turns at `s ω1 + N ω2 = s (ω1 + N ω2')`: the twin's of `s² I`.
            geared_rotor: crate::planar::GearedRotor {
                inertia_kg_m2: self.spin_inertia_kg_m2(t.geared_rotor.inertia_kg_m2),
                ..t.geared_rotor
            },
            ..t
        }
    }

    /// The twin's motor limits of the 3D motor's: peak torque times `|s|`, peak speed over
    /// `|s|`, a DC motor's `k` times `|s|` (its `R`, `V`, `i_max` kept).
    pub fn limits(self, l: MotorLimits) -> MotorLimits {
        let s = self.0.abs();
        MotorLimits {
            max_torque_nm: l.max_torque_nm.map(|t| s * t),
            max_speed_rad_s: l.max_speed_rad_s.map(|w| w / s),
            dc: l.dc.map(|dc| crate::control::DcLimit {
                torque_constant_nm_a: s * dc.torque_constant_nm_a,
                ..dc
            }),
        }
    }

    /// A twin's sample in the 3D tail's units: the motor's angle and speed and the tail's speed
    /// times `s`, the motor's and the drag's torques over `s`; the body's angle and rate and
    /// the energies as they are.
    pub fn to_tail(self, x: &Sample) -> Sample {
        let s = self.0;
        Sample {
            theta2: s * x.theta2,
            omega2: s * x.omega2,
            tail_speed: s * x.tail_speed,
            tau_motor: x.tau_motor / s,
            tau_aero: x.tau_aero / s,
            ..*x
        }
    }
}

/// What the law reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BalanceReading {
    /// The root body's orientation, world.
    pub root_rotation: DQuat,
    /// The root body's angular velocity, world, rad/s.
    pub root_angvel: DVec3,
    /// Each tail's angular velocity, world, rad/s (the second unused on a line).
    pub tail_angvel: [DVec3; 2],
}

/// What the law gives, and what it saw.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BalanceCommand {
    /// Motor torques, N·m: `+τ a` on each tail, `−τ a` on its mount.
    pub torque_nm: [f64; 2],
    /// The torques the law asked before the motors' limits, N·m.
    pub asked_nm: [f64; 2],
    /// The tails' axes, world.
    pub axes: [DVec3; 2],
    /// The tilt (see [`BalanceSample::tilt_deg`]), rad.
    pub tilt_rad: f64,
    /// The error on each tail's axis, rad.
    pub error_rad: [f64; 2],
    /// Each tail's spin about its axis, rad/s.
    pub tail_spin_rad_s: [f64; 2],
    /// Each motor's speed (tail relative to the root), rad/s.
    pub motor_speed_rad_s: [f64; 2],
}

impl BalanceLaw {
    /// How many tails it drives.
    pub fn tails(&self) -> usize {
        match self.kind {
            LawKind::Point(_) => 2,
            LawKind::Line { .. } => 1,
        }
    }

    /// The tilt at a root orientation, rad: the angle of the centre of mass's direction from the
    /// vertical (point), or the signed turn about the line (line).
    pub fn tilt_rad(&self, root_rotation: DQuat) -> f64 {
        let up = root_rotation * self.up_local;
        match self.kind {
            LawKind::Point(_) => up.x.hypot(up.y).atan2(up.z),
            LawKind::Line { .. } => {
                let d = root_rotation * self.line_local;
                d.dot(DVec3::Z.cross(up)).atan2(up.z)
            }
        }
    }

    /// Each motor's speed (tail relative to the root) for a reading, rad/s: what
    /// [`Self::command`] reads, without the law.
    pub fn motor_speeds(&self, r: &BalanceReading) -> [f64; 2] {
        self.spins(r, &self.axes_local.map(|a| r.root_rotation * a))
            .1
    }

    /// Each tail's spin about its world axis and its motor's speed.
    fn spins(&self, r: &BalanceReading, axes: &[DVec3; 2]) -> ([f64; 2], [f64; 2]) {
        let (mut spin, mut motor) = ([0.0; 2], [0.0; 2]);
        for (i, a) in axes.iter().enumerate().take(self.tails()) {
            spin[i] = r.tail_angvel[i].dot(*a);
            motor[i] = spin[i] - r.root_angvel.dot(*a);
        }
        (spin, motor)
    }

    /// The torques for a reading.
    pub fn command(&self, r: &BalanceReading) -> BalanceCommand {
        let rot = r.root_rotation;
        let omega = r.root_angvel;
        let axes = self.axes_local.map(|a| rot * a);
        let (tail_spin_rad_s, motor_speed_rad_s) = self.spins(r, &axes);
        let mut out = BalanceCommand {
            axes,
            tilt_rad: self.tilt_rad(rot),
            tail_spin_rad_s,
            motor_speed_rad_s,
            ..Default::default()
        };
        match self.kind {
            LawKind::Point(c) => {
                let reading = TwoAxisReading {
                    up: rot * self.up_local,
                    axes,
                    omega,
                    tail_spin: out.tail_spin_rad_s,
                    leg_to_world: DMat3::from_quat(rot),
                };
                let (e, _) = c.errors(&reading);
                out.error_rad = [e.x, e.y];
                (out.torque_nm, out.asked_nm) = c.torques_and_asked(&reading);
            }
            LawKind::Line {
                controller,
                share,
                limits,
            } => {
                let d = rot * self.line_local;
                let reading = BodyReading {
                    theta1: std::f64::consts::PI + out.tilt_rad,
                    omega1: omega.dot(d),
                    motor_speed: out.motor_speed_rad_s[0],
                };
                let on_line = controller.motor_torque(&reading);
                out.error_rad = [out.tilt_rad, 0.0];
                out.torque_nm = [limits.apply(on_line / share, out.motor_speed_rad_s[0]), 0.0];
                out.asked_nm = [on_line / share, 0.0];
            }
        }
        out
    }
}

/// A tail: its body, the body it is mounted on, its axis in the root's frame.
#[derive(Clone, Copy, Debug)]
struct Tail {
    body: RigidBodyHandle,
    parent: RigidBodyHandle,
    axis_local: Vector3<f64>,
}

impl crate::robots::runner::RunSample for BalanceSample {
    fn time_s(&self) -> f64 {
        self.t
    }

    fn tilt_rad(&self) -> f64 {
        self.tilt_deg.abs().to_radians()
    }

    fn finite(&self) -> bool {
        crate::robots::runner::finite_state(self.tilt_deg, &self.torque_nm, &self.tail_speed_rad_s)
    }
}

impl BalanceSample {
    /// The sample of a step that started at `t` under the command `c`, with the meters at the
    /// step's start, each tail's drag about its axle `aero`, the ground's forces `(normal,
    /// friction, each foot's normal)` and the feet's largest slip so far.
    pub(crate) fn of(
        c: &BalanceCommand,
        t: f64,
        meters: &crate::robots::runner::MotorMeters,
        aero: [f64; 2],
        (normal, friction, foot_normal_force_n): (f64, f64, [f64; 2]),
        max_slip_m: f64,
    ) -> Self {
        let m = meters.meters();
        Self {
            t,
            tilt_deg: c.tilt_rad.to_degrees(),
            error_deg: c.error_rad.map(f64::to_degrees),
            torque_nm: c.torque_nm,
            tail_speed_rad_s: c.tail_spin_rad_s,
            energy_abs_j: m.map(|m| m.energy().mechanical_j),
            energy_drawn_j: m.map(|m| m.energy().electrical_j),
            energy_regen_j: m.map(|m| m.energy().electrical_regen_j),
            motor_angle_rad: meters.angle_rad(),
            aero_torque_nm: aero,
            asked_torque_nm: c.asked_nm,
            contact_slip_m: max_slip_m,
            normal_force_n: normal,
            foot_normal_force_n,
            friction_ratio: if normal > 0.0 { friction / normal } else { 0.0 },
        }
    }
}

/// A support contact: the collider whose lowest point touches the ground.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Foot {
    pub(crate) collider: ColliderHandle,
    pub(crate) body: RigidBodyHandle,
    /// The sliding of its lowest material point so far, world.
    pub(crate) slip: Vector3<f64>,
}

/// The ground's forces on the feet in the step just taken (normal, friction, each foot's
/// normal; zeros without a `ground`), and each foot's sliding: its lowest point's horizontal
/// velocity over the step, accumulated, the largest in `max_slip_m`.
pub(crate) fn support_contact(
    world: &rapier3d::pipeline::PhysicsWorld,
    feet: &mut [Foot],
    ground: Option<ColliderHandle>,
    dt: f64,
    max_slip_m: &mut f64,
) -> (f64, f64, [f64; 2]) {
    let (mut normal, mut friction, mut each) = (0.0, 0.0, [0.0; 2]);
    for (k, f) in feet.iter_mut().enumerate() {
        let q = v64(crate::rapier::contacts::lowest_point(world, f.collider));
        let rb = &world.bodies[f.body];
        let v = v64(rb.linvel()) + v64(rb.angvel()).cross(&(q - v64(rb.center_of_mass())));
        f.slip += Vector3::new(v.x, v.y, 0.0) * dt;
        *max_slip_m = max_slip_m.max(f.slip.norm());
        if let Some(g) = ground {
            let p = crate::rapier::contacts::pair_forces(world, f.collider, g, dt);
            normal += p.normal_force_n;
            friction += p.friction_force_n;
            if let Some(n) = each.get_mut(k) {
                *n += p.normal_force_n;
            }
        }
    }
    (normal, friction, each)
}

/// Any robot with tails on its support, ready to step.
pub struct BalanceSim {
    robot: LoadedRobot,
    drag: DragInducerSet,
    law: BalanceLaw,
    start_root_link_pose: DPose3,
    ground_height_m: f64,
    model: BalanceModel,
    support: Support,
    root: RigidBodyHandle,
    tails: Vec<Tail>,
    feet: Vec<Foot>,
    options: BalanceOptions,
    /// The runner's state: step, pushes, motor meter, energy check, fall limit.
    core: RunCore,
    inducers: Vec<InducerHandle>,
    max_slip_m: f64,
    warnings: Vec<String>,
}

fn structure(file: &str, message: String) -> RobotError {
    RobotError::Structure {
        file: file.to_string(),
        message,
    }
}

impl BalanceSim {
    /// Loads the URDF text (`file` names it in errors; its folder holds the meshes) standing on
    /// `support`, upright and then tilted as the options say.
    pub fn from_urdf_str(
        xml: &str,
        file: &str,
        support: Support,
        options: BalanceOptions,
    ) -> Result<Self, RobotError> {
        Self::from_document(UrdfDocument::parse(xml, file)?, support, options)
    }

    /// [`Self::from_urdf_str`] of a document already read (and perhaps edited, e.g. by
    /// [`urdf::refit_tail`]); its `file` labels errors and its folder holds the meshes.
    pub fn from_document(
        mut document: UrdfDocument,
        support: Support,
        options: BalanceOptions,
    ) -> Result<Self, RobotError> {
        let file = document.file.clone();
        let file = file.as_str();
        check_options(&options, &support, file)?;
        let tail_joints = find_tails(&document, &support, &options)?;
        for link in support.links() {
            let l = document.links.iter().find(|l| l.name == link);
            match l {
                None => {
                    return Err(structure(
                        file,
                        format!("--support: no link `{link}` in the file"),
                    ))
                }
                Some(l) if l.collisions.is_empty() => {
                    return Err(structure(
                        file,
                        format!(
                            "--support: the link `{link}` has no <collision>: the support must \
                             touch the ground"
                        ),
                    ))
                }
                Some(_) => {}
            }
        }
        pose_joints(&mut document, &tail_joints, &options.joint_positions)?;
        if options.held == HeldJoints::Fused {
            for j in document.joints.iter_mut() {
                if j.kind != JointKind::Fixed && !tail_joints.contains(&j.name) {
                    j.kind = JointKind::Fixed;
                }
            }
        }
        let dir = urdf::mesh_dir(file);
        let load = |o: &LoadOptions| -> Result<LoadedRobot, RobotError> {
            let mut r = urdf::load_document_in(document.clone(), &dir, o)?;
            r.world.integration_parameters.dt = options.dt_s as Real;
            r.world.integration_parameters.num_solver_iterations = options.solver_iterations;
            Ok(r)
        };
        let mut lo = LoadOptions {
            base: BaseMode::Contact,
            friction: options.friction,
            ground_half_extent_m: 5.0,
            inertia_check: options.inertia_check,
            contact: options.contact,
            foot_apart: false,
            inertia_floor: options.inertia_floor,
            ..Default::default()
        };
        // At the zero pose, the root's frame is the world's: find upright there.
        let zero = load(&lo)?;
        let frame = upright_in_root(&zero, &support)?;
        let rotation = placement(&options, frame.up, frame.line, &support);
        let (roll, pitch, yaw) = rotation.euler_angles();
        lo.initial_roll_rad = roll;
        lo.initial_pitch_rad = pitch;
        lo.initial_yaw_rad = yaw;
        let robot = load(&lo)?;
        Self::assemble(robot, support, options, tail_joints, frame)
    }

    /// Reads the file and loads it (see [`Self::from_urdf_str`]).
    pub fn from_urdf_file(
        path: &std::path::Path,
        support: Support,
        options: BalanceOptions,
    ) -> Result<Self, RobotError> {
        let xml = crate::files::read_text_bounded(path, crate::files::MAX_URDF_BYTES).map_err(
            |source| urdf::UrdfError::Io {
                path: path.display().to_string(),
                operation: "read",
                source,
            },
        )?;
        Self::from_urdf_str(&xml, &path.display().to_string(), support, options)
    }

    fn assemble(
        mut robot: LoadedRobot,
        support: Support,
        options: BalanceOptions,
        tail_joints: Vec<String>,
        frame: Upright,
    ) -> Result<Self, RobotError> {
        let (up_local, line_local) = (frame.up, frame.line);
        let file = robot.document.file.clone();
        let root = setup::root_body(&robot, &file)?;
        let feet = support_feet(&robot, &support)?;
        let mut warnings = robot.warnings.clone();
        warnings.extend(ground_the_support(&mut robot, &feet, &support)?);
        if let HeldJoints::Pd {
            frequency_hz,
            damping_ratio,
        } = options.held
        {
            hold_joints(&mut robot, &tail_joints, frequency_hz, damping_ratio);
        }
        // rapier puts a still island to sleep, and a multibody woken again (by the next torque)
        // has been seen to jump: the balanced robot is never still for long, so it never sleeps.
        for b in &robot.bodies {
            if let Some(rb) = robot.world.bodies.get_mut(b.body) {
                *rb.activation_mut() = RigidBodyActivation::cannot_sleep();
            }
        }
        let root_rot = robot.world.bodies[root].position().rotation;
        let tails = tail_joints
            .iter()
            .map(|name| tail_of(&robot, name, root_rot))
            .collect::<Result<Vec<_>, _>>()?;
        let (drag, inducers) = setup::drag_on(&robot, options.air, Box::new(crate::aero::NoWind))?;
        let root_pose = isometry_of(robot.world.bodies[root].position());
        let rot = root_pose.rotation;
        // The pin of the planar model: the body-fixed point that touches at upright.
        let pivot = root_pose * nalgebra::Point3::from(frame.pivot);
        let pivot = pivot.coords;
        let up = rot * up_local;
        let axes: Vec<Vector3<f64>> = tails.iter().map(|t| rot * t.axis_local).collect();
        let with_axes: Vec<_> = tails.iter().zip(&axes).map(|(t, a)| (t.body, *a)).collect();
        let sums = mass_sums(&robot, &with_axes, pivot, up);
        let (j3, g, spin) = (
            sums.inertia_kg_m2,
            sums.gravity_coefficient_nm,
            sums.spin_inertia_kg_m2,
        );
        let (mass, com) = (sums.mass_kg, sums.com_height_m);
        for (k, p) in options.pushes.iter().enumerate() {
            check_push(&file, k, p.impulse_n_s, mass, options.dt_s)?;
        }
        let tail_mass: Vec<f64> = tails
            .iter()
            .map(|t| robot.masses.get(t.body).map_or(0.0, |m| m.mass_kg))
            .collect();
        let line_world = rot * line_local;
        let (tail_height, tail_lever): (Vec<f64>, Vec<f64>) = tails
            .iter()
            .zip(&axes)
            .map(|(t, a)| {
                let rb = &robot.world.bodies[t.body];
                let com = robot
                    .masses
                    .get(t.body)
                    .map_or(pivot, |mp| mp.world_na(&isometry_of(rb.position())).0);
                let r = com - pivot;
                let axis = match support {
                    Support::Line(..) => line_world,
                    Support::Point(_) => *a,
                };
                (r.dot(&up), (r - axis * axis.dot(&r)).norm())
            })
            .unzip();
        let (law, inertia, axis_angle_deg) = match &support {
            Support::Point(_) => {
                // The law acts on the axes' level projections (control::two_axis: axes in
                // general position); an axis more than 45 degrees from level, or two whose
                // projections are closer than 45 degrees, leave it too little to act with.
                let level: Vec<Vector3<f64>> = axes
                    .iter()
                    .map(|a| match a.dot(&up) {
                        c if c.abs() > 1e-12 => a - up * c,
                        _ => *a,
                    })
                    .collect();
                for (name, a) in tail_joints.iter().zip(&axes) {
                    let from_level = a.dot(&up).abs().min(1.0).asin().to_degrees();
                    if from_level > 45.0 {
                        return Err(structure(
                            &file,
                            format!(
                                "the tail `{name}` turns about an axis {from_level:.1} degrees \
                                 from level at upright: a tail balancing a point foot needs its \
                                 axis within 45 degrees of level (across the support's up axis)"
                            ),
                        ));
                    }
                }
                let block = nalgebra::Matrix2::from_fn(|r, c| level[r].dot(&(j3 * level[c])));
                let r = *rot.to_rotation_matrix().matrix();
                let model = TwoAxisModel {
                    inertia_kg_m2: block.into(),
                    inertia_foot_leg_frame_kg_m2: (r.transpose() * j3 * r).into(),
                    gravity_coefficient_nm: g,
                    spin_inertia_kg_m2: [spin[0], spin[1]],
                };
                let law = LawKind::Point(TwoAxisController {
                    gains: options.gains,
                    model,
                    limits: options.limits,
                    compensation: options.compensation,
                });
                let angle = level[0].angle(&level[1]).to_degrees();
                if !(45.0..=135.0).contains(&angle) {
                    return Err(structure(
                        &file,
                        format!(
                            "the tails `{}` and `{}` are {angle:.1} degrees apart (seen from \
                             above): two tails on a point foot need axes at least 45 degrees \
                             apart",
                            tail_joints[0], tail_joints[1]
                        ),
                    ));
                }
                let inertia = vec![
                    vec![block[(0, 0)], block[(0, 1)]],
                    vec![block[(1, 0)], block[(1, 1)]],
                ];
                (law, inertia, angle)
            }
            Support::Line(..) => {
                let d = rot * line_local;
                let jd = d.dot(&(j3 * d));
                let share = axes[0].dot(&d);
                let angle = share.abs().min(1.0).acos().to_degrees();
                if angle > 25.0 {
                    return Err(structure(
                        &file,
                        format!(
                            "the tail `{}` turns about an axis {angle:.1} degrees from the line \
                             {support}: a tail balancing a line of feet needs its axis within 25 \
                             degrees of the line (graft it with --axis along the feet)",
                            tail_joints[0]
                        ),
                    ));
                }
                let controller = BalanceController::new(
                    options.gains,
                    ControlModel {
                        body_inertia_kg_m2: jd,
                        gravity_coefficient_nm: g,
                        equations: EquationSet::Corrected,
                        geared_rotor: None,
                    },
                );
                let law = LawKind::Line {
                    controller,
                    share,
                    limits: options.limits,
                };
                (law, vec![vec![jd]], angle)
            }
        };
        let d3 = |v: Vector3<f64>| DVec3::new(v.x, v.y, v.z);
        let law = BalanceLaw {
            up_local: d3(up_local),
            line_local: d3(line_local),
            axes_local: [
                d3(tails[0].axis_local),
                tails.get(1).map_or(DVec3::ZERO, |t| d3(t.axis_local)),
            ],
            kind: law,
        };
        let link = robot.links[&robot.root_link].pose_in_body;
        let start_root_link_pose =
            crate::rapier::inertia::pose_f64(robot.world.bodies[root].position()) * link;
        let contacts = contact_points(&robot, &feet);
        let ground_height_m = contacts.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        let com_along_line = match (&support, contacts.as_slice()) {
            (Support::Line(..), [p0, p1]) => {
                let (_, c) = centre_of_mass(&robot);
                let d = p1 - p0;
                Some((c - p0).dot(&d) / d.norm_squared().max(f64::MIN_POSITIVE))
            }
            _ => None,
        };
        if let Some(f) = com_along_line.filter(|f| !(0.0..=1.0).contains(f)) {
            warnings.push(format!(
                "the centre of mass projects at {f:.3} of the way from `{}` to `{}` at upright: \
                 outside the feet, so one foot would carry more than the weight and the other \
                 pull, which a contact cannot; the robot tips over the nearer foot",
                support.links()[0],
                support.links()[1]
            ));
        }
        let model = BalanceModel {
            support: support.links().iter().map(|s| s.to_string()).collect(),
            tail_joints: tail_joints.clone(),
            inertia_kg_m2: inertia,
            gravity_coefficient_nm: g,
            spin_inertia_kg_m2: spin[..tails.len()].to_vec(),
            tail_mass_kg: tail_mass,
            mass_kg: mass,
            com_height_m: com,
            axis_angle_deg,
            tail_height_m: tail_height,
            tail_lever_m: tail_lever,
            com_along_line,
        };
        let fall = options
            .fall_tilt_deg
            .unwrap_or(80.0f64.max(options.tilt_deg.abs() + 10.0));
        let pushes = options.pushes.iter().map(|p| PushAt {
            time_s: p.time_s,
            impulse_n_s: p.impulse_n_s.into(),
        });
        let core = RunCore {
            dt_s: options.dt_s,
            solver_iterations: options.solver_iterations,
            steps: 0,
            pushes: Pushes::new(pushes.collect()),
            meters: MotorMeters::new(tails.len(), options.limits.dc),
            check: EnergyCheck::new(&robot.world, pivot, true),
            fall_tilt_rad: fall.to_radians(),
        };
        Ok(Self {
            drag,
            law,
            start_root_link_pose,
            ground_height_m,
            model,
            support,
            root,
            tails,
            feet,
            core,
            inducers,
            max_slip_m: 0.0,
            warnings,
            options,
            robot,
        })
    }

    /// The law's model.
    pub fn model(&self) -> &BalanceModel {
        &self.model
    }

    /// The support.
    pub fn support(&self) -> &Support {
        &self.support
    }

    /// The loaded robot.
    pub fn robot(&self) -> &LoadedRobot {
        &self.robot
    }

    /// The drag on the robot's faces.
    pub fn drag(&self) -> &DragInducerSet {
        &self.drag
    }

    /// What the loader and the placement noticed (links below the ground, lenient inertias).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// How many tails balance the robot (2 on a point, 1 on a line).
    pub fn tail_count(&self) -> usize {
        self.tails.len()
    }

    /// The options.
    pub fn options(&self) -> &BalanceOptions {
        &self.options
    }

    /// Kinetic plus gravitational energy of every dynamic body, J.
    pub fn mechanical_energy_j(&self) -> f64 {
        mechanical_energy_j(&self.robot.world)
    }

    /// Tail `i`'s drag about its axle, as the planar model's `k ω|ω|`.
    pub fn tail_drag(&self, i: usize) -> Result<RotaryDrag, RobotError> {
        let i = i.min(self.tails.len() - 1);
        rotary_drag(
            &self.robot,
            &self.model.tail_joints[i],
            self.tails[i].body,
            self.options.air,
        )
    }

    /// The planar twin of tail `i`'s axis: `J` on that axis about the support, `G`, the tail's
    /// `It`, mass and drag (see [`crate::robots::two_axis::TwoAxisSim::planar_twin`]), the tail
    /// seen through its share of the axis ([`Self::twin_share`]). On a line it is exact while
    /// the joints hold, in the share's sense ([`TailShare`]): its tail takes the line's torque
    /// `τ_line` and turns at `ω / s`, so the 3D tail's torque is the twin's over `s` and its
    /// speeds are the twin's times `s` ([`TailShare::to_tail`]; its motor's limits are
    /// [`TailShare::limits`] of the 3D motor's). On a point it is exact on an axis with the
    /// other tail idle.
    pub fn planar_twin(&self, i: usize, kind: TailKind) -> Result<RobotParams, RobotError> {
        let i = i.min(self.tails.len() - 1);
        let twin = TwinAxis {
            joint: &self.model.tail_joints[i],
            inertia_kg_m2: self.model.inertia_kg_m2[i][i],
            gravity_coefficient_nm: self.model.gravity_coefficient_nm,
            spin_inertia_kg_m2: self.model.spin_inertia_kg_m2[i],
            tail_mass_kg: self.model.tail_mass_kg[i],
            share: self.twin_share(i),
        };
        twin.params(&self.robot.document.file, kind, self.tail_drag(i)?)
    }

    /// Tail `i`'s share of its torque on the axis its twin balances: on a line the law's
    /// `a·d` (its axis on the line's direction), on a point 1 (each twin is a tail on its own
    /// axis).
    pub fn twin_share(&self, _i: usize) -> TailShare {
        match self.law.kind {
            LawKind::Line { share, .. } => TailShare(share),
            LawKind::Point(_) => TailShare::ONE,
        }
    }

    /// The planar robot of tail `i`'s axis with that tail replaced by `tail` (at the same
    /// axle) and `extra_mass_kg` more at the axle (a motor's): `J` and `G` lose the old tail's
    /// point mass and gain the new ones' ([`BalanceModel::tail_lever_m`],
    /// [`BalanceModel::tail_height_m`]), and the twin is fitted to them as in
    /// [`Self::planar_twin`], `tail` seen through the share ([`TailShare::tail`]: run it on
    /// [`TailShare::limits`] of the motor's, and read its samples in the 3D tail's units
    /// through [`TailShare::to_tail`]). What a design tool searches over.
    pub fn retailed_twin(
        &self,
        i: usize,
        tail: TailParams,
        extra_mass_kg: f64,
    ) -> Result<RobotParams, RobotError> {
        let i = i.min(self.tails.len() - 1);
        let m = &self.model;
        let gravity = self.robot.world.gravity.length() as f64;
        let (r, h) = (m.tail_lever_m[i], m.tail_height_m[i]);
        let dm = tail.carried_mass_kg() + extra_mass_kg - m.tail_mass_kg[i];
        let twin = TwinAxis {
            joint: &m.tail_joints[i],
            inertia_kg_m2: m.inertia_kg_m2[i][i] + dm * r * r,
            gravity_coefficient_nm: m.gravity_coefficient_nm + gravity * dm * h,
            spin_inertia_kg_m2: tail.spin_inertia_kg_m2(),
            tail_mass_kg: tail.carried_mass_kg(),
            share: self.twin_share(i),
        };
        twin.params_of(&self.robot.document.file, tail)
    }

    /// The gains the law uses.
    pub fn gains(&self) -> PdGains {
        self.options.gains
    }

    fn rotation(&self) -> UnitQuaternion<f64> {
        isometry_of(self.robot.world.bodies[self.root].position()).rotation
    }

    /// The law.
    pub fn law(&self) -> &BalanceLaw {
        &self.law
    }

    /// The root link's pose at the start (upright turned by the tilt), world: where to spawn
    /// the robot in another engine (then put the ground's top at [`Self::ground_height_m`]).
    pub fn start_root_link_pose(&self) -> DPose3 {
        self.start_root_link_pose
    }

    /// The ground's top, world `z`, m: the support's lowest contact at the start.
    pub fn ground_height_m(&self) -> f64 {
        self.ground_height_m
    }

    /// What the law reads now.
    pub fn reading(&self) -> BalanceReading {
        let b = &self.robot.world.bodies;
        let w = |h: RigidBodyHandle| DVec3::from(v64(b[h].angvel()));
        let mut tail_angvel = [DVec3::ZERO; 2];
        for (i, t) in self.tails.iter().enumerate() {
            tail_angvel[i] = w(t.body);
        }
        BalanceReading {
            root_rotation: self.rotation().into(),
            root_angvel: w(self.root),
            tail_angvel,
        }
    }

    /// One step; returns the sample of the state at its start.
    pub fn step(&mut self) -> Result<BalanceSample, RobotError> {
        runner::step(self)
    }

    /// The ground's forces on the support in the step (normal, friction, each foot's
    /// normal), and each foot's sliding.
    fn contact(&mut self, dt: f64) -> (f64, f64, [f64; 2]) {
        let ground = self.robot.ground_collider;
        support_contact(
            &self.robot.world,
            &mut self.feet,
            ground,
            dt,
            &mut self.max_slip_m,
        )
    }

    fn aero_torques(&self) -> [f64; 2] {
        let rot = self.rotation();
        let mut aero = [0.0; 2];
        for &h in &self.inducers {
            let (Some(ind), Some(tel)) = (self.drag.get(h), self.drag.telemetry(h)) else {
                continue;
            };
            if let Some(i) = self.tails.iter().position(|t| t.body == ind.body) {
                let axis = rot * self.tails[i].axis_local;
                aero[i] += Vector3::from(tel.torque_com_world).dot(&axis);
            }
        }
        aero
    }

    /// Runs for `duration_s`, stopping at a fall. A non-finite state, or an energy gain beyond
    /// what the motors and pushes supplied, is [`RobotError::BlowUp`].
    pub fn run(self, duration_s: f64) -> Result<BalanceRun, RobotError> {
        let (run, error) = self.run_to_failure(duration_s);
        match error {
            Some(e) => Err(e),
            None => Ok(run),
        }
    }

    /// As [`Self::run`], but a run that blows up keeps its samples up to the step before.
    pub fn run_to_failure(mut self, duration_s: f64) -> (BalanceRun, Option<RobotError>) {
        let (run, error) = runner::run_to_failure(&mut self, duration_s);
        let run = BalanceRun {
            samples: run.samples,
            fell_at_s: run.fell_at_s,
        };
        (run, error)
    }
}

impl runner::Command for BalanceCommand {
    fn torque_nm(&self) -> [f64; 2] {
        self.torque_nm
    }

    fn motor_speed_rad_s(&self) -> [f64; 2] {
        self.motor_speed_rad_s
    }
}

impl Rig for BalanceSim {
    type Command = BalanceCommand;
    type Sample = BalanceSample;

    fn core(&self) -> &RunCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut RunCore {
        &mut self.core
    }

    fn world_and_drag(&mut self) -> (&mut rapier3d::pipeline::PhysicsWorld, &mut DragInducerSet) {
        (&mut self.robot.world, &mut self.drag)
    }

    fn command(&mut self) -> BalanceCommand {
        self.law.command(&self.reading())
    }

    /// `+τ a` on each tail, `−τ a` on the body it is mounted on, the push on the root.
    fn actuate(&mut self, c: &BalanceCommand, push: Vector3<f64>) {
        let rot = self.rotation();
        let bodies = &mut self.robot.world.bodies;
        for t in &self.tails {
            bodies[t.body].reset_torques(true);
            bodies[t.parent].reset_torques(true);
        }
        bodies[self.root].reset_forces(true);
        for (i, t) in self.tails.iter().enumerate() {
            let torque = v32(rot * t.axis_local * c.torque_nm[i]);
            bodies[t.body].add_torque(torque, true);
            bodies[t.parent].add_torque(-torque, true);
        }
        bodies[self.root].add_force(v32(push), true);
    }

    fn pushed_body(&self) -> RigidBodyHandle {
        self.root
    }

    fn sample(&mut self, c: &BalanceCommand, t: f64) -> BalanceSample {
        let contact = self.contact(self.core.dt_s);
        let aero = self.aero_torques();
        BalanceSample::of(c, t, &self.core.meters, aero, contact, self.max_slip_m)
    }

    fn motor_speeds(&self) -> [f64; 2] {
        self.law.motor_speeds(&self.reading())
    }

    fn blow_up_text(
        &self,
        _: &BalanceSample,
        gain: Option<f64>,
        supplied: f64,
    ) -> (String, String) {
        runner::solver_blow_up_text(
            &self.core,
            gain,
            supplied,
            &format!("use a smaller dt_s (on {})", self.robot.document.file),
        )
    }
}

fn check_options(o: &BalanceOptions, support: &Support, file: &str) -> Result<(), RobotError> {
    let dt_ok = o.dt_s > 0.0 && o.dt_s <= 0.1;
    require("dt_s", o.dt_s, dt_ok, "a time step in (0, 0.1] s")?;
    match support {
        Support::Point(_) => {
            let ok = (0.0..90.0).contains(&o.tilt_deg);
            require("tilt_deg", o.tilt_deg, ok, "a tilt in [0, 90) degrees")?;
            require(
                "azimuth_deg",
                o.azimuth_deg,
                true,
                "a finite angle, degrees",
            )?;
        }
        Support::Line(..) => {
            let ok = o.tilt_deg.abs() < 90.0;
            require("tilt_deg", o.tilt_deg, ok, "a tilt in (-90, 90) degrees")?;
            require(
                "azimuth_deg",
                o.azimuth_deg,
                o.azimuth_deg == 0.0,
                "0 (a line of feet tilts about the line: give a signed tilt_deg)",
            )?;
        }
    }
    let f = o.friction;
    require("friction", f, f >= 0.0, "a friction coefficient >= 0")?;
    check_solver_iterations(o.solver_iterations)?;
    for p in &o.pushes {
        require("pushes.time_s", p.time_s, p.time_s >= 0.0, "a time >= 0 s")?;
        for c in p.impulse_n_s {
            require("pushes.impulse_n_s", c, true, "a finite impulse, N s")?;
        }
    }
    if let Some(v) = o.fall_tilt_deg {
        require("fall_tilt_deg", v, v > 0.0, "a tilt > 0 degrees")?;
        if v <= o.tilt_deg.abs() {
            // The run would count its start as a fall.
            return Err(structure(
                file,
                format!(
                    "fall_tilt_deg = {} is not above tilt_deg = {}: expected a fall tilt above \
                     the start's",
                    crate::files::short(v),
                    crate::files::short(o.tilt_deg)
                ),
            ));
        }
    }
    if let Some(r) = o.inertia_floor {
        let ok = (0.0..=1.0).contains(&r);
        require("inertia_floor", r, ok, "a fraction in [0, 1]")?;
    }
    if let HeldJoints::Pd {
        frequency_hz,
        damping_ratio,
    } = o.held
    {
        let f = frequency_hz;
        require("held.frequency_hz", f, f > 0.0, "a frequency > 0 Hz")?;
        let z = damping_ratio;
        require("held.damping_ratio", z, z >= 0.0, "a damping ratio >= 0")?;
    }
    Ok(())
}

/// The largest velocity a push may give the robot, `|J| / m`, m/s: Mach 0.3, below which the
/// air the inducers work in is incompressible, as their drag model assumes (a 1000 N·s push
/// moves Unitree A1's 13.9 kg at 72 m/s, and it falls). A push is also applied as the force
/// `J / dt` over one step, which rapier holds as `f32`: at most `f32::MAX`.
pub const MAX_PUSH_SPEED_M_S: f64 = 100.0;

/// A push's impulse on a robot of `mass_kg` at the step `dt_s`: finite, giving at most
/// [`MAX_PUSH_SPEED_M_S`], and a force `|J| / dt` within single precision.
pub fn push_bound_error(impulse_n_s: f64, mass_kg: f64, dt_s: f64) -> Option<String> {
    // Five significant digits, short.
    let sig = |x: f64| crate::files::short(format!("{x:.4e}").parse().unwrap_or(x));
    let j = impulse_n_s.abs();
    let most = mass_kg * MAX_PUSH_SPEED_M_S;
    if !j.is_finite() {
        return Some(format!(
            "{}: expected a finite impulse, N s",
            crate::files::short(impulse_n_s)
        ));
    }
    if j > most {
        return Some(format!(
            "{} N s would move the robot ({} kg) at {:.3e} m/s: expected at most its mass × \
             {MAX_PUSH_SPEED_M_S} m/s = {} N s (Mach 0.3: the drag model's incompressible air)",
            crate::files::short(impulse_n_s),
            sig(mass_kg),
            j / mass_kg,
            sig(most)
        ));
    }
    if j / dt_s > f32::MAX as f64 {
        return Some(format!(
            "{} N s over one step of {} s is a force of {:.3e} N: expected at most {:.3e} N \
             (rapier's f32)",
            crate::files::short(impulse_n_s),
            crate::files::short(dt_s),
            j / dt_s,
            f32::MAX
        ));
    }
    None
}

/// An impulse's length, N·s, without overflow (components beyond 1e154 square to infinity:
/// scaled by the largest first); a non-finite component is returned as it is, for the bound's
/// message to name.
pub fn impulse_norm(impulse: [f64; 3]) -> f64 {
    if let Some(&x) = impulse.iter().find(|x| !x.is_finite()) {
        return x;
    }
    let big = impulse.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if big > 0.0 {
        big * impulse
            .iter()
            .map(|x| (x / big).powi(2))
            .sum::<f64>()
            .sqrt()
    } else {
        0.0
    }
}

fn check_push(
    file: &str,
    k: usize,
    impulse: [f64; 3],
    mass_kg: f64,
    dt_s: f64,
) -> Result<(), RobotError> {
    match push_bound_error(impulse_norm(impulse), mass_kg, dt_s) {
        Some(why) => Err(structure(file, format!("pushes[{k}].impulse_n_s: {why}"))),
        None => Ok(()),
    }
}

/// The tails' joints: the options' (checked), or every revolute or continuous joint whose child
/// link carries inducers; as many as the support needs.
fn find_tails(
    doc: &UrdfDocument,
    support: &Support,
    o: &BalanceOptions,
) -> Result<Vec<String>, RobotError> {
    let turns = |k: JointKind| matches!(k, JointKind::Revolute | JointKind::Continuous);
    let names: Vec<String> = match &o.tail_joints {
        Some(names) => {
            for n in names {
                match doc.joints.iter().find(|j| &j.name == n) {
                    None => return Err(structure(&doc.file, format!("--tail: no joint `{n}`"))),
                    Some(j) if !turns(j.kind) => {
                        return Err(structure(
                            &doc.file,
                            format!("--tail: the joint `{n}` is not revolute or continuous"),
                        ))
                    }
                    Some(_) => {}
                }
            }
            names.clone()
        }
        None => doc
            .joints
            .iter()
            .filter(|j| turns(j.kind) && doc.inducers.iter().any(|i| i.link == j.child))
            .map(|j| j.name.clone())
            .collect(),
    };
    let need = support.tails_needed();
    if names.len() != need {
        let kind = match support {
            Support::Point(_) => "a point support needs two tails (graft them with `aerotail graft --tails both`)",
            Support::Line(..) => "a line support needs one tail, along the line (graft it with `aerotail graft --tails pitch --axis ...`)",
        };
        return Err(structure(
            &doc.file,
            format!(
                "{kind}; found {} tail joint(s){}: [{}]",
                names.len(),
                if o.tail_joints.is_some() {
                    " in --tail"
                } else {
                    " (revolute or continuous joints whose child carries <aerotail:inducer>)"
                },
                names.join(", ")
            ),
        ));
    }
    Ok(names)
}

/// The colliders of the support's links, each foot's lowest.
fn support_feet(robot: &LoadedRobot, support: &Support) -> Result<Vec<Foot>, RobotError> {
    let mut feet = Vec::new();
    for link in support.links() {
        let l = robot.links.get(link).ok_or_else(|| {
            structure(&robot.document.file, format!("--support: no link `{link}`"))
        })?;
        let lowest = l
            .colliders
            .iter()
            .copied()
            .min_by(|&a, &b| {
                let (za, zb) = (
                    collider_support(robot, a, Vector3::z()).z,
                    collider_support(robot, b, Vector3::z()).z,
                );
                za.total_cmp(&zb)
            })
            .ok_or_else(|| {
                structure(
                    &robot.document.file,
                    format!("--support: the link `{link}` has no collider"),
                )
            })?;
        feet.push(Foot {
            collider: lowest,
            body: l.body,
            slip: Vector3::zeros(),
        });
    }
    Ok(feet)
}

/// A collider's support point against `up` (its lowest point when `up` is the vertical), world,
/// from its body's pose now (the collider's own pose is updated at the next step).
fn collider_support(robot: &LoadedRobot, c: ColliderHandle, up: Vector3<f64>) -> Vector3<f64> {
    let co = &robot.world.colliders[c];
    let body = co.parent().map(|b| *robot.world.bodies[b].position());
    let pose = body.unwrap_or(Pose::IDENTITY)
        * co.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
    v64(crate::rapier::contacts::support_point(
        co.shape(),
        &pose,
        v32(-up),
    ))
}

fn contact_points(robot: &LoadedRobot, feet: &[Foot]) -> Vec<Vector3<f64>> {
    feet.iter()
        .map(|f| collider_support(robot, f.collider, Vector3::z()))
        .collect()
}

/// The robot's centre of mass, world.
fn centre_of_mass(robot: &LoadedRobot) -> (f64, Vector3<f64>) {
    let (mut m, mut c) = (0.0, Vector3::zeros());
    for b in &robot.bodies {
        let Some(mp) = robot.masses.get(b.body) else {
            continue;
        };
        let (com, _) = mp.world_na(&isometry_of(robot.world.bodies[b.body].position()));
        m += mp.mass_kg;
        c += com * mp.mass_kg;
    }
    (m, if m > 0.0 { c / m } else { c })
}

/// Upright in the root's frame, from the robot at its zero pose (root frame = world): the unit
/// vector from the support to the centre of mass when the support's contacts are the shapes'
/// support points along it (a fixed point, found by iteration), and for a line the direction
/// from the first contact to the second.
fn upright_in_root(robot: &LoadedRobot, support: &Support) -> Result<Upright, RobotError> {
    let file = &robot.document.file;
    let feet = support_feet(robot, support)?;
    let root = robot.bodies[0].body;
    let root_pose = isometry_of(robot.world.bodies[root].position());
    let (mass, com) = centre_of_mass(robot);
    if mass <= 0.0 {
        return Err(structure(file, "the robot has no mass".into()));
    }
    let mut up = Vector3::z();
    let mut line = Vector3::x();
    let mut pivot = Vector3::zeros();
    for _ in 0..200 {
        let p: Vec<Vector3<f64>> = feet
            .iter()
            .map(|f| collider_support(robot, f.collider, up))
            .collect();
        pivot = p[0];
        let r = com - p[0];
        let new_up = match support {
            Support::Point(_) => r,
            Support::Line(..) => {
                let d = p[1] - p[0];
                if d.norm() < 1e-6 {
                    return Err(structure(
                        file,
                        format!("--support {support}: the two feet touch at the same point"),
                    ));
                }
                line = d.normalize();
                r - line * line.dot(&r)
            }
        };
        if new_up.norm() < 1e-6 {
            return Err(structure(
                file,
                format!(
                    "--support {support}: the centre of mass is on the support ({:.3e} m away): \
                     nothing to balance",
                    new_up.norm()
                ),
            ));
        }
        let new_up = new_up.normalize();
        let done = (new_up - up).norm() < 1e-13;
        up = new_up;
        if done {
            break;
        }
    }
    // In the root's frame (the zero load puts it at the world's origin, unturned).
    let inv = root_pose.inverse();
    let pivot_local = (inv * nalgebra::Point3::from(pivot)).coords;
    Ok(Upright {
        up: inv.rotation * up,
        line: inv.rotation * line,
        pivot: pivot_local,
    })
}

/// Upright in the root's frame: the direction to the centre of mass, the line's direction and
/// the point that touches.
struct Upright {
    up: Vector3<f64>,
    line: Vector3<f64>,
    pivot: Vector3<f64>,
}

/// Re-zeroes each named joint at its position: its origin turned (or slid) along its axis by
/// it and its limits shifted, so that the file's zero pose is the pose asked for.
fn pose_joints(
    doc: &mut UrdfDocument,
    tails: &[String],
    positions: &[(String, f64)],
) -> Result<(), RobotError> {
    let file = doc.file.clone();
    for (k, (name, q)) in positions.iter().enumerate() {
        let q = *q;
        require("joint_positions", q, true, "a finite position, rad or m")?;
        if let Some((_, again)) = positions[..k].iter().find(|(n, _)| n == name) {
            // Re-zeroing twice would add the positions (and shift the limits twice).
            return Err(structure(
                &file,
                format!(
                    "--joint: `{name}` is given twice ({} and {}): expected each joint once",
                    crate::files::short(*again),
                    crate::files::short(q)
                ),
            ));
        }
        let j = doc
            .joints
            .iter_mut()
            .find(|j| &j.name == name)
            .ok_or_else(|| structure(&file, format!("--joint: no joint `{name}`")))?;
        if tails.contains(name) {
            return Err(structure(
                &file,
                format!("--joint: `{name}` is a tail: its start is its zero"),
            ));
        }
        let axis = Vector3::from(j.axis).normalize();
        let motion = match j.kind {
            JointKind::Revolute | JointKind::Continuous => nalgebra::Isometry3::from_parts(
                nalgebra::Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), q),
            ),
            JointKind::Prismatic => nalgebra::Isometry3::translation(
                axis.x * q,
                axis.y * q,
                axis.z * q,
            ),
            k => {
                return Err(structure(
                    &file,
                    format!("--joint: `{name}` is {k:?}: only revolute, continuous and prismatic joints take a position"),
                ))
            }
        };
        if let Some([lo, hi]) = j.position_limits {
            if !(lo <= q && q <= hi) {
                return Err(structure(
                    &file,
                    format!("--joint: `{name}` = {q} is outside its limits [{lo}, {hi}]"),
                ));
            }
            j.position_limits = Some([lo - q, hi - q]);
        }
        let pose = j.origin.pose();
        let iso = crate::rapier::inertia::na_isometry(&pose) * motion;
        let (r, p, y) = iso.rotation.euler_angles();
        j.origin = urdf::Origin {
            xyz: iso.translation.vector.into(),
            rpy: [r, p, y],
        };
    }
    Ok(())
}

/// The root's orientation in the world that puts `up` (root frame) at the tilt the options ask
/// (and a line level).
fn placement(
    o: &BalanceOptions,
    up: Vector3<f64>,
    line: Vector3<f64>,
    support: &Support,
) -> UnitQuaternion<f64> {
    let z = Vector3::z();
    match support {
        Support::Point(_) => {
            let upright = UnitQuaternion::rotation_between(&up, &z).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
            let (sp, cp) = sin_cos_deg(o.azimuth_deg);
            // Tip the top towards the azimuth: about the horizontal axis (−sin ψ, cos ψ, 0).
            let axis = Unit::new_normalize(Vector3::new(-sp, cp, 0.0));
            UnitQuaternion::from_axis_angle(&axis, o.tilt_deg.to_radians()) * upright
        }
        Support::Line(..) => {
            // The frame (line, up, line × up) onto (level line, z, level line × z).
            let level = {
                let h = Vector3::new(line.x, line.y, 0.0);
                if h.norm() > 1e-9 {
                    h.normalize()
                } else {
                    Vector3::x()
                }
            };
            let from = Matrix3::from_columns(&[line, up, line.cross(&up)]);
            let to = Matrix3::from_columns(&[level, z, level.cross(&z)]);
            let upright = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                to * from.transpose(),
            ));
            let axis = Unit::new_normalize(level);
            UnitQuaternion::from_axis_angle(&axis, o.tilt_deg.to_radians()) * upright
        }
    }
}

/// Puts the ground's top at the support's lowest contact, filters every other collider from
/// it, and returns what it noticed: links below the ground, feet of a line not level.
fn ground_the_support(
    robot: &mut LoadedRobot,
    feet: &[Foot],
    support: &Support,
) -> Result<Vec<String>, RobotError> {
    let file = robot.document.file.clone();
    let ground = robot
        .ground_collider
        .ok_or_else(|| structure(&file, "contact mode gave no ground".into()))?;
    let points = contact_points(robot, feet);
    let top = points.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let mut warnings = Vec::new();
    if let [a, b] = points.as_slice() {
        if (a.z - b.z).abs() > 1e-3 {
            warnings.push(format!(
                "--support {support}: the feet touch {:.1} mm apart in height: the higher one \
                 falls onto the ground",
                1e3 * (a.z - b.z).abs()
            ));
        }
    }
    let ground_groups =
        InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
    let foot_groups = InteractionGroups::new(Group::GROUP_2, Group::ALL, InteractionTestMode::And);
    let other_groups = InteractionGroups::new(
        Group::GROUP_3,
        Group::ALL.difference(Group::GROUP_1),
        InteractionTestMode::And,
    );
    let mut below: Vec<(String, f64)> = Vec::new();
    // Every collider but each foot's lowest (a support link's others too) stays off the ground.
    for (name, link) in &robot.links {
        for &c in &link.colliders {
            if feet.iter().any(|f| f.collider == c) {
                robot.world.colliders[c].set_collision_groups(foot_groups);
                continue;
            }
            let z = collider_support(robot, c, Vector3::z()).z;
            if z < top - 1e-6 {
                below.push((name.clone(), z - top));
            }
            robot.world.colliders[c].set_collision_groups(other_groups);
        }
    }
    let co = &mut robot.world.colliders[ground];
    co.set_collision_groups(ground_groups);
    let mut pose = co.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
    pose.translation.z = (top - 0.05) as Real;
    co.set_position_wrt_parent(pose);
    below.sort_by(|a, b| a.1.total_cmp(&b.1));
    below.dedup_by(|a, b| a.0 == b.0);
    if !below.is_empty() {
        let list: Vec<String> = below
            .iter()
            .take(8)
            .map(|(n, d)| format!("{n} ({:.1} mm)", 1e3 * d))
            .collect();
        warnings.push(format!(
            "{} link(s) start below the ground and pass through it (only the support touches \
             it): {}{}",
            below.len(),
            list.join(", "),
            if below.len() > 8 { ", ..." } else { "" }
        ));
    }
    Ok(warnings)
}

/// rapier's joint motor on every moving joint but the tails: to its zero position, as a spring of
/// `frequency_hz` and `damping_ratio` (acceleration-based: per unit of effective inertia).
fn hold_joints(robot: &mut LoadedRobot, tails: &[String], frequency_hz: f64, damping_ratio: f64) {
    let w = std::f64::consts::TAU * frequency_hz;
    let (k, c) = ((w * w) as Real, (2.0 * damping_ratio * w) as Real);
    for (name, j) in &robot.joints {
        if tails.contains(name) {
            continue;
        }
        let axis = match j.kind {
            JointKind::Revolute | JointKind::Continuous => JointAxis::AngX,
            JointKind::Prismatic => JointAxis::LinX,
            _ => continue,
        };
        let Some(h) = j.handle else { continue };
        if let Some((mb, id)) = robot.world.multibody_joints.get_mut(h) {
            if let Some(link) = mb.link_mut(id) {
                link.joint.data.set_motor_position(axis, 0.0, k, c);
            }
        }
    }
}

/// A tail: its joint's child body, the parent body, and its axis in the root's frame.
fn tail_of(robot: &LoadedRobot, name: &str, root_rot: Rotation) -> Result<Tail, RobotError> {
    let file = &robot.document.file;
    let j = robot
        .joints
        .get(name)
        .ok_or_else(|| structure(file, format!("no joint `{name}`")))?;
    let desc = robot.document.joints.iter().find(|d| d.name == name);
    let axis_in_child = desc.map_or(Vector3::x(), |d| Vector3::from(d.axis).normalize());
    let child_rot = robot.world.bodies[j.child].position().rotation;
    let world = v64(child_rot * v32(axis_in_child));
    Ok(Tail {
        body: j.child,
        parent: j.parent,
        axis_local: v64(root_rot.inverse() * v32(world)),
    })
}

#[cfg(test)]
mod closed_forms;

#[cfg(test)]
mod tests {
    use super::*;

    /// A foot lifts off where it starts to carry nothing for [`LIFT_OFF_SPELL_S`] after it
    /// carried weight; a foot that never touched (the contact forming), never let go, or read
    /// zero for a step alone has no lift-off.
    #[test]
    fn lift_off_is_the_first_weightless_spell_after_contact() {
        let at = |t: f64, n: [f64; 2]| BalanceSample {
            t,
            foot_normal_force_n: n,
            ..Default::default()
        };
        let run = BalanceRun {
            samples: vec![
                at(0.0, [0.0, 0.0]),
                at(0.1, [5.0, 5.0]),
                at(0.2, [9.0, 1.0]),
                at(0.3, [10.0, 0.0]),
                at(0.4, [5.0, 5.0]),
                at(0.5, [10.0, 0.0]),
            ],
            fell_at_s: None,
        };
        assert_eq!(run.lift_off_s(), [None, Some(0.3)]);
        // At 1 ms: one weightless step is a swing of the split, ten are a lift-off.
        let ms = |zeros: std::ops::Range<usize>| BalanceRun {
            samples: (0..100)
                .map(|i| {
                    at(
                        i as f64 * 1e-3,
                        [5.0, if zeros.contains(&i) { 0.0 } else { 5.0 }],
                    )
                })
                .collect(),
            fell_at_s: None,
        };
        assert_eq!(ms(40..41).lift_off_s(), [None, None]);
        assert_eq!(ms(40..49).lift_off_s(), [None, None]);
        let lifted = ms(40..50).lift_off_s();
        assert!(lifted[0].is_none() && (lifted[1].unwrap() - 0.040).abs() < 1e-12);
    }
}
