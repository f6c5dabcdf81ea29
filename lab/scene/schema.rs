//! The scene file's schema (TOML). Every table rejects unknown keys.

use super::ParamSet;
use aerotail::planar::{EquationSet, Integrator, TailKind};
use serde::Deserialize;
use std::collections::BTreeMap;

/// A scene: one experiment (or a sweep of it) on one or more named tails.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Short name (used for output files). Default: the file stem.
    pub name: Option<String>,
    /// One line on what the scene shows.
    pub description: Option<String>,
    /// Parameter set giving every default not written here. Default `reference`.
    pub set: Option<ParamSet>,
    /// The robot (ignored in `standalone` mode).
    #[serde(default)]
    pub robot: RobotSection,
    /// The tails to run, by name (each runs the same experiment). Required (at least one) but
    /// in a `[balance]` scene, which names its tails' joints in `balance.tails`.
    #[serde(default)]
    pub tails: BTreeMap<String, TailSection>,
    /// The air.
    #[serde(default)]
    pub air: AirSection,
    /// The motor's controller.
    #[serde(default)]
    pub controller: ControllerSection,
    /// What to run. Required but in a `[balance]` scene (which has its own duration and step).
    pub run: Option<RunSection>,
    /// An optional sweep over one parameter.
    pub sweep: Option<SweepSection>,
    /// The 3D engine's settings (`aerotail run --engine rapier|both`).
    pub rapier: Option<RapierSection>,
    /// The two-tail robot on its ball foot in 3D contact instead of the one-tail monopod
    /// (`aerotail run`, `aerotail sweep`); not with `[rapier]`.
    pub two_axis: Option<TwoAxisSection>,
    /// Any robot with tails on its support (`aerotail balance`'s runner) instead of the tails
    /// of `[tails.NAME]`; not with `[tails]`, `[run]`, `[robot]`, `[rapier]`, `[two_axis]` or
    /// `[sweep]`.
    pub balance: Option<BalanceSection>,
    /// A tail design for the reference robot's family at a body mass (`aerotail design`'s
    /// search), for `aerotail sweep` only: the scaling study; only `[grid]`, `[air]`, `name`
    /// and `description` beside it.
    pub design: Option<DesignSection>,
    /// A cartesian grid over any scene keys, for `aerotail sweep`: `"tails.NAME.half_length_m" =
    /// [0.03, 0.05]` (dotted key paths, in name order; the first key varies slowest).
    pub grid: Option<BTreeMap<String, Vec<f64>>>,
}

/// `[robot]`: the double-rod robot. Unset keys come from the parameter set.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// Leg mass `m1`, kg. Default: the set's (0).
    pub leg_mass_kg: Option<f64>,
    /// Half leg length `l1`, m. Default: the set's.
    pub leg_half_length_m: Option<f64>,
    /// Body mass `m3`, kg. Default 0.020.
    pub body_mass_kg: Option<f64>,
    /// Gravity, m/s². Default 9.81.
    pub gravity_m_s2: Option<f64>,
    /// `corrected` or `as-printed`. Default: the set's.
    pub equations: Option<EquationSet>,
}

/// `[tails.NAME]`: one tail.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TailSection {
    /// `rw`, `aerotail` (massless) or `mass-drag`.
    pub kind: TailKind,
    /// Rod mass, kg (not allowed for `aerotail`). One of this or `mass_ratio_to_body` for `rw`/`mass-drag`.
    pub mass_kg: Option<f64>,
    /// Rod mass as a fraction of the body mass (Test 1 uses 0.5 for the RW tail).
    pub mass_ratio_to_body: Option<f64>,
    /// Half length `l2`, m. Default 0.05.
    pub half_length_m: Option<f64>,
    /// Rotor mass, kg. Default 0.
    pub rotor_mass_kg: Option<f64>,
    /// Rotor inertia about the axle, kg·m². Default 0.
    pub rotor_inertia_kg_m2: Option<f64>,
    /// Area of each inducer, m². Default 5e-4 (not allowed for `rw`).
    pub inducer_area_m2: Option<f64>,
    /// Number of inducers, at the tail's ends. Default 2.
    pub inducer_count: Option<u32>,
    /// Drag coefficient when the inducers' front faces lead. Default 2.0.
    pub cd_front: Option<f64>,
    /// Drag coefficient when their back faces lead. Default 2.0.
    pub cd_back: Option<f64>,
    /// Radial span of each inducer, m, ending at the tip (strip integration, eq. 12). Default: lumped at the tip (eq. 13).
    pub inducer_span_m: Option<f64>,
    /// The rod's material (`aerotail::design::MATERIALS`): its mass follows from the half
    /// length and the section (not with `mass_kg` or `mass_ratio_to_body`). `mass-drag` only.
    pub rod_material: Option<String>,
    /// The rod tube's outer diameter, m (with `rod_material`; required there).
    pub rod_outer_diameter_m: Option<f64>,
    /// The rod tube's wall, m. Default: a solid rod (half the diameter).
    pub rod_wall_m: Option<f64>,
    /// The inducer plates' sheet material: each plate weighs `ρ t A` and turns with the tail
    /// (at the tip, or over its span). `mass-drag` only.
    pub sheet_material: Option<String>,
    /// The sheet's thickness, m (with `sheet_material`; required there).
    pub sheet_thickness_m: Option<f64>,
    /// An rw tail as a disc of this material: its mass and `m r²/2` follow from the radius and
    /// thickness (not with `mass_kg`, `mass_ratio_to_body` or `half_length_m`).
    pub wheel_material: Option<String>,
    /// The disc's radius, m (with `wheel_material`; required there).
    pub wheel_radius_m: Option<f64>,
    /// The disc's thickness, m (with `wheel_material`; required there).
    pub wheel_thickness_m: Option<f64>,
    /// A monopod URDF (path relative to the scene file's directory, or to the working
    /// directory): the robot of both engines. With it, `[robot]` and the tail's mass, length,
    /// rotor and inducer keys come from the file and must not be given; `kind` picks the planar
    /// twin (`rw`, `mass-drag` of the same mass, or the massless `aerotail` ideal).
    pub urdf: Option<String>,
}

/// `[air]`.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AirSection {
    /// Density, kg/m³. Default 1.225.
    pub density_kg_m3: Option<f64>,
}

/// Controller kinds.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The computed-torque PD balance law (default).
    #[default]
    ComputedTorque,
    /// A constant motor torque (the stand-alone tests).
    ConstantTorque,
}

/// `[controller]`.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerSection {
    /// `computed-torque` (default) or `constant-torque`.
    pub kind: Option<ControllerKind>,
    /// `Kp`, 1/s². Default: the set's.
    pub kp: Option<f64>,
    /// `Kd`, 1/s. Default: the set's.
    pub kd: Option<f64>,
    /// The torque of `constant-torque`, N·m (required there).
    pub torque_nm: Option<f64>,
    /// Motor torque limit, N·m. Default none.
    pub max_torque_nm: Option<f64>,
    /// Motor speed limit, rad/s. Default none.
    pub max_speed_rad_s: Option<f64>,
    /// A DC motor of the table (`aerotail::design::MOTORS`): its torque-speed envelope limits
    /// the law, its mass joins the body and its rotor (at the output) turns with the tail.
    /// Not with a tail's `urdf`. Default none.
    pub motor: Option<String>,
    /// The motor's gear ratio (replacing the entry's own). Default the entry's.
    pub gear_ratio: Option<f64>,
}

/// Run modes.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum RunMode {
    /// Balance the robot from a tilt (default).
    #[default]
    Balance,
    /// A tail alone with its motor fixed to the world.
    Standalone,
}

/// `[run]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// `balance` (default) or `standalone`.
    pub mode: Option<RunMode>,
    /// Correction angle `π − θ1(0)`, degrees (balance mode; 90 = horizontal). Default 90.
    pub correction_deg: Option<f64>,
    /// Duration, s (required).
    pub duration_s: f64,
    /// Time step, s (required).
    pub dt_s: f64,
    /// `euler`, `semi-implicit-euler` or `rk4` (default).
    pub integrator: Option<Integrator>,
}

/// Swept parameters.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SweepParameter {
    /// `robot.body_mass_kg` (tails with `mass_ratio_to_body` follow it).
    BodyMassKg,
    /// `run.correction_deg`.
    CorrectionDeg,
    /// The mass of every `rw` tail as a percentage of the body mass.
    RwMassPct,
}

impl SweepParameter {
    /// The name in scene files.
    pub fn name(self) -> &'static str {
        match self {
            SweepParameter::BodyMassKg => "body_mass_kg",
            SweepParameter::CorrectionDeg => "correction_deg",
            SweepParameter::RwMassPct => "rw_mass_pct",
        }
    }

    /// The scene key each case's sweep value overrides, when it is one key (`rw_mass_pct` sets
    /// every `rw` tail's mass and has none).
    pub fn overrides_key(self) -> Option<&'static str> {
        match self {
            SweepParameter::BodyMassKg => Some("robot.body_mass_kg"),
            SweepParameter::CorrectionDeg => Some("run.correction_deg"),
            SweepParameter::RwMassPct => None,
        }
    }
}

/// `[sweep]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// `body_mass_kg`, `correction_deg` or `rw_mass_pct`.
    pub parameter: SweepParameter,
    /// The values, in the parameter's unit.
    pub values: Vec<f64>,
}

/// How the robot meets the world in 3D.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum BaseSection {
    /// The foot pinned to the world by a revolute joint about `y` (the planar model's joint 1).
    #[default]
    Pinned,
    /// The foot stands on a pillar, held only by contact and friction.
    Contact,
}

/// Which airspeed the inducers see in 3D.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum AirspeedSection {
    /// The full airspeed `v + ω × r − wind` (default: the physics).
    #[default]
    Full,
    /// The air moves with the tail's axle, so the inducers see only the tail's spin `ω × r`:
    /// the planar model's assumption.
    SpinOnly,
}

/// A push of the body.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PushSection {
    /// When, s.
    pub time_s: f64,
    /// Impulse along world `x`, N·s.
    pub impulse_n_s: f64,
}

/// `[rapier]`: the 3D engine.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RapierSection {
    /// `pinned` (default) or `contact`.
    pub base: Option<BaseSection>,
    /// rapier's time step, s. Default 1e-3.
    pub dt_s: Option<f64>,
    /// rapier's solver iterations (sub-steps per step). Default 4.
    pub solver_iterations: Option<usize>,
    /// Friction coefficient of foot and ground. Default 1.0.
    pub friction: Option<f64>,
    /// Half width of the pillar the foot stands on (contact), m. Default 0.02.
    pub pillar_half_width_m: Option<f64>,
    /// `full` (default) or `spin-only`.
    pub airspeed: Option<AirspeedSection>,
    /// Pushes at given times.
    #[serde(default)]
    pub pushes: Vec<PushSection>,
    /// Periodic pushes: every this many seconds, from `push_every_s` on. Default none.
    pub push_every_s: Option<f64>,
    /// Impulse of each periodic push, N·s; the sign alternates. Default 0.
    pub push_impulse_n_s: Option<f64>,
    /// Tilt from upright that counts as a fall, degrees. Default 150 (pinned), 100 (contact), or 10° past the starting tilt if that is more.
    pub fall_tilt_deg: Option<f64>,
}

/// The two-axis law's variants (`[two_axis] compensation`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CompensationSection {
    /// Every compensation (default).
    #[default]
    All,
    /// Without the body's Euler term.
    NoEuler,
    /// Without the tails' gyroscopic torque.
    NoGyroscopic,
    /// Without the cross inertia between the axes.
    NoCrossInertia,
    /// Without measuring the errors on the tails' own axes (yaw).
    NoYaw,
    /// None: two independent planar laws.
    None,
}

impl CompensationSection {
    /// The law's compensations.
    pub fn compensation(self) -> aerotail::control::Compensation {
        use aerotail::control::Compensation;
        let all = Compensation::ALL;
        match self {
            Self::All => all,
            Self::NoEuler => Compensation {
                euler: false,
                ..all
            },
            Self::NoGyroscopic => Compensation {
                gyroscopic: false,
                ..all
            },
            Self::NoCrossInertia => Compensation {
                cross_inertia: false,
                ..all
            },
            Self::NoYaw => Compensation { yaw: false, ..all },
            Self::None => Compensation::NONE,
        }
    }
}

/// A push of the two-axis robot's body.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Push3Section {
    /// When, s.
    pub time_s: f64,
    /// Impulse, N·s, world `[x, y, z]`.
    pub impulse_n_s: [f64; 3],
}

/// A one-minus-cosine gust.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GustSection {
    /// Start, s.
    pub start_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Peak wind, m/s, world `[x, y, z]`.
    pub peak_m_s: [f64; 3],
}

/// `[two_axis]`: two AeroTails, pitch and roll, on a ball foot in contact (the robot of
/// `aerotail urdf --tails 2`, or the tail's `urdf`), balanced by the two-axis law.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TwoAxisSection {
    /// Initial tilt from upright, degrees, in `[0, 90)`. Default 30.
    pub tilt_deg: Option<f64>,
    /// Direction the top starts tipped towards, degrees from `+x` towards `+y`. Default 0.
    pub azimuth_deg: Option<f64>,
    /// rapier's time step, s. Default 1e-3.
    pub dt_s: Option<f64>,
    /// rapier's solver iterations (sub-steps per step). Default 4.
    pub solver_iterations: Option<usize>,
    /// Friction coefficient of foot and ground. Default 1.0.
    pub friction: Option<f64>,
    /// The law's variant: `all` (default), `no-euler`, `no-gyroscopic`, `no-cross-inertia`,
    /// `no-yaw` or `none`.
    pub compensation: Option<CompensationSection>,
    /// The roll tail's axle above the body, m (generated robots). Default `2 l2 + 1 cm`.
    pub roll_tail_height_m: Option<f64>,
    /// Tilt that counts as a fall, degrees. Default 80, or 10° past the start.
    pub fall_tilt_deg: Option<f64>,
    /// Pushes of the body.
    #[serde(default)]
    pub pushes: Vec<Push3Section>,
    /// A gust. Default none.
    pub gust: Option<GustSection>,
}

/// How a `[balance]` robot's other joints are held.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum HeldSection {
    /// Loaded as fixed joints: the robot the law's model describes (default).
    #[default]
    Fused,
    /// rapier's joint motors to the start pose, 20 Hz, critically damped.
    Pd,
}

/// `[balance]`: any URDF with tails (`aerotail graft`) on its support in contact, balanced by
/// the law derived from its bodies (`aerotail balance`, `aerotail::robots::balance`).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BalanceSection {
    /// The robot's URDF, relative to the scene file's directory (or to the working directory).
    pub urdf: String,
    /// `"LINK"` (a point foot, two tails) or `"LINK,LINK"` (a line of two feet, one tail).
    pub support: String,
    /// Initial tilt from upright, degrees: a point's in `[0, 90)`, a line's signed in
    /// `(-90, 90)`. Default 10.
    pub tilt_deg: Option<f64>,
    /// Direction a point-supported robot's top starts tipped towards, degrees from `+x` towards
    /// `+y`. Default 0 (a line takes none).
    pub azimuth_deg: Option<f64>,
    /// The run's length, s. Default 5.
    pub duration_s: Option<f64>,
    /// rapier's time step, s, in (0, 0.1]. Default 1e-3.
    pub dt_s: Option<f64>,
    /// rapier's solver iterations. Default 4.
    pub solver_iterations: Option<usize>,
    /// Friction of the support and the ground. Default 1.0.
    pub friction: Option<f64>,
    /// How the other joints are held: `fused` (default) or `pd`.
    pub held: Option<HeldSection>,
    /// The pose the robot stands and is held in: a position (rad, or m for a slider) per named
    /// joint, every other joint at 0.
    #[serde(default)]
    pub joints: BTreeMap<String, f64>,
    /// The tails' joints, in order. Default: every revolute or continuous joint whose child
    /// carries inducers.
    pub tails: Option<Vec<String>>,
    /// Load implausible `<inertial>` tensors as given (with a warning). Default false.
    pub lenient_inertia: Option<bool>,
    /// Random pushes every 2 s from 1 s to this time less 1 s (the run lasts at least this
    /// long). Default none.
    pub pushes_s: Option<f64>,
    /// Each random push's impulse, N·s. Default the robot's mass times 0.05 m/s.
    pub push_n_s: Option<f64>,
    /// Pushes at given times, beside the random ones.
    #[serde(default)]
    pub pushes: Vec<Push3Section>,
    /// The motors' largest torque, N·m. Default none.
    pub max_torque_nm: Option<f64>,
    /// The motors' top speed, rad/s. Default none.
    pub max_speed_rad_s: Option<f64>,
    /// Tilt that counts as a fall, degrees. Default 80, or 10° past the start.
    pub fall_tilt_deg: Option<f64>,
    /// The two-axis law's variant (point support only), as `two_axis.compensation`.
    pub compensation: Option<CompensationSection>,
}

/// `[design]`: the best AeroTail and the best reaction wheel for the reference robot's family
/// at one body mass (`aerotail design --body-mass`), one sweep row per kind.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignSection {
    /// The body's mass, kg (required).
    pub body_mass_kg: Option<f64>,
    /// The leg (the tail's axle above the foot), m. Default: it follows the body's mass,
    /// `8.12 cm × (m / 20 g)^⅓` (the reference robot scaled).
    pub height_m: Option<f64>,
    /// The tilt to recover from, degrees, in (0, 180). Default 30.
    pub tilt_deg: Option<f64>,
    /// The most mass a design may add (tail and motor), as a fraction of the robot's. Default 0.5.
    pub budget_fraction: Option<f64>,
    /// A motor of the table, or `"table"` (default): each kind on the motor of the table (and
    /// gear) that suits it best; its mass and limits follow from the entry.
    pub motor: Option<String>,
    /// An ideal motor of this torque instead, N·m.
    pub max_torque_nm: Option<f64>,
    /// Or an ideal motor whose torque follows the robot: this multiple of the bare robot's
    /// gravity torque lying flat, `g h (m_body + m_leg/2)` (so `∝ s⁴` along the family).
    pub torque_to_gravity: Option<f64>,
    /// The kinds to design, each a row. Default `["aerotail", "rw"]`.
    pub kinds: Option<Vec<String>>,
    /// The longest tail half length searched, as a fraction of the leg. Default 0.9.
    pub max_half_length_fraction: Option<f64>,
    /// Run each best design again in 3D (the generator's monopod, pinned). Default false.
    pub check_3d: Option<bool>,
    /// The 3D check on the knife-edge foot in contact (foot and pillar sized with the robot)
    /// instead of pinned. Default false.
    pub contact_3d: Option<bool>,
    /// Count a run whose motor falls short of the law's torque as a design when it still
    /// recovers. Default false.
    pub allow_saturation: Option<bool>,
    /// Rank the designs by the draw of a regenerating driver, `∫ (τ ω2 + i² R) dt`. Default
    /// false: by the draw of a driver without regeneration, `∫ max(0, τ ω2 + i² R) dt`.
    pub regenerative: Option<bool>,
}
