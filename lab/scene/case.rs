//! What a scene resolves into: cases, their drive and their 3D setup.

use aerotail::control::{BalanceController, BodyReading};
use aerotail::planar::{Integrator, PlanarModel, PlanarState, TailKind};
use aerotail::robots::balance::{BalanceOptions, Support, TailShare};
use aerotail::robots::monopod::MonopodOptions;
use aerotail::robots::standalone::StandaloneScene;
use aerotail::robots::two_axis::TwoAxisOptions;

/// How the motor is driven in a case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// The computed-torque balance law.
    Balance(BalanceController),
    /// A constant torque, N·m.
    Constant(f64),
}

impl Drive {
    /// The motor torque in planar state `s` (with `sin θ1`), N·m.
    #[inline]
    pub fn torque(&self, s: &PlanarState, sin_theta1: f64) -> f64 {
        match self {
            Drive::Balance(c) => c.motor_torque_with_sin(
                &BodyReading {
                    theta1: s.theta1,
                    omega1: s.omega1,
                    motor_speed: s.motor_speed(),
                },
                sin_theta1,
            ),
            Drive::Constant(t) => *t,
        }
    }
}

/// One run of a scene: a tail, at one sweep value.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// The tail's name in the scene.
    pub tail_name: String,
    /// The tail's kind.
    pub tail_kind: TailKind,
    /// The sweep value of this case, in the sweep parameter's unit.
    pub sweep_value: Option<f64>,
    /// The planar model.
    pub model: PlanarModel,
    /// The motor drive.
    pub drive: Drive,
    /// Initial state.
    pub initial: PlanarState,
    /// Duration, s.
    pub duration_s: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Scheme.
    pub integrator: Integrator,
    /// The 3D robot and the rapier settings, when the scene has a `[rapier]` section or a URDF.
    pub rapier: Option<RapierSetup>,
    /// The tail's share of its torque on the planar model's axis: a `[balance]` line's tail's
    /// `a·d` ([`TailShare`]), 1 for every other case. The planar model is then the tail's twin
    /// through a gear of that ratio (its drive's limits are the share's of the motor's), and
    /// its run is read in the tail's units ([`crate::experiments::run_planar`]).
    pub share: TailShare,
}

/// What the 3D engine runs for a case.
#[derive(Clone, Debug, PartialEq)]
pub enum RapierSetup {
    /// The monopod robot from a URDF.
    Monopod(RapierCase),
    /// A tail alone on an axle fixed to the world (the stand-alone tests).
    Standalone(StandaloneScene),
    /// The two-tail robot on its ball foot (`[two_axis]`).
    TwoAxis(TwoAxisCase),
    /// Any robot with tails on its support (`[balance]`).
    Balance(BalanceCase),
}

impl RapierSetup {
    /// The monopod's options, for a monopod case.
    pub fn monopod(&self) -> Option<&RapierCase> {
        match self {
            RapierSetup::Monopod(m) => Some(m),
            _ => None,
        }
    }

    /// The URDF text the case loads, if it loads one.
    pub fn urdf_xml(&self) -> Option<&str> {
        self.urdf().map(|(xml, _)| xml)
    }

    /// The URDF text the case loads and where it came from (a path, or a label for a
    /// generated robot), if it loads one.
    pub fn urdf(&self) -> Option<(&str, &str)> {
        match self {
            RapierSetup::Monopod(m) => Some((&m.urdf_xml, &m.urdf_file)),
            RapierSetup::TwoAxis(t) => Some((&t.urdf_xml, &t.urdf_file)),
            RapierSetup::Balance(b) => Some((&b.urdf_xml, &b.urdf_file)),
            RapierSetup::Standalone(_) => None,
        }
    }
}

/// The 3D side of a two-axis case: the two-tail robot's URDF and the run's options. The case's
/// planar model is the twin of the axis the start tilts most about
/// ([`TwoAxisRun::twin_axis`](aerotail::robots::two_axis::TwoAxisRun::twin_axis)).
#[derive(Clone, Debug, PartialEq)]
pub struct TwoAxisCase {
    /// URDF text.
    pub urdf_xml: String,
    /// Where it came from (a path, or `generated from SCENE`), for errors.
    pub urdf_file: String,
    /// The run's options.
    pub options: TwoAxisOptions,
    /// The axis of the planar twin (0 pitch, 1 roll).
    pub twin_axis: usize,
}

/// The 3D side of a `[balance]` case: the robot's URDF, its support and the run's options
/// (the pushes in them, random ones included). The case's planar model is the planar twin of
/// `twin_axis`'s tail ([`BalanceSim::planar_twin`](aerotail::robots::balance::BalanceSim)):
/// a line's one tail, or on a point the tail whose axis the start tilts about most.
#[derive(Clone, Debug, PartialEq)]
pub struct BalanceCase {
    /// URDF text.
    pub urdf_xml: String,
    /// Where it came from (its folder holds the meshes).
    pub urdf_file: String,
    /// The support.
    pub support: Support,
    /// The run's options, every push in them.
    pub options: BalanceOptions,
    /// The tail (0 or 1) whose axis the case's planar twin is.
    pub twin_axis: usize,
    /// `balance.pushes_s`: random pushes up to this time less 1 s.
    pub pushes_s: Option<f64>,
    /// Each random push's impulse, N·s (`balance.push_n_s`, or the robot's mass times
    /// 0.05 m/s).
    pub push_n_s: f64,
}

/// The 3D side of a case: the URDF (read or generated) and the monopod options.
#[derive(Clone, Debug, PartialEq)]
pub struct RapierCase {
    /// URDF text.
    pub urdf_xml: String,
    /// Where it came from (a path, or `generated from SCENE`), for errors.
    pub urdf_file: String,
    /// Monopod options (base, step, solver, friction, gains, limits, pushes...).
    pub options: MonopodOptions,
}

/// One row of a `[design]` scene: what to design, every number resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignCase {
    /// `aerotail` or `rw`.
    pub kind: String,
    /// The body's mass, kg.
    pub body_mass_kg: f64,
    /// The leg, m.
    pub height_m: f64,
    /// The tilt, degrees.
    pub tilt_deg: f64,
    /// The budget, kg (the fraction times the bare robot's mass).
    pub budget_kg: f64,
    /// The motor: `None` for "the best of the table", else the entry.
    pub motor: Option<aerotail::design::DcMotor>,
    /// An ideal motor's torque, N·m, instead.
    pub max_torque_nm: Option<f64>,
    /// The longest half length searched, m.
    pub max_half_length_m: f64,
    /// Run the best in 3D.
    pub check_3d: bool,
    /// ... on its foot in contact rather than pinned.
    pub contact_3d: bool,
    /// Count a saturating run that recovers as a design.
    pub allow_saturation: bool,
    /// Rank by the regenerating driver's draw (`design.regenerative`).
    pub regenerative: bool,
    /// Air.
    pub air: aerotail::aero::Air,
}
