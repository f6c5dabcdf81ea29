//! `aerotail design`: the best AeroTail and the best reaction wheel for a robot, a tilt and a
//! motor ([`crate::experiments::design`]).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use aerotail::robots::balance::{BalanceOptions, Support};
use aerotail::urdf::{InertiaCheck, UrdfDocument};

use crate::experiments::design::{
    self, DesignRequest, DesignRobot, DesignSummary, LoadedRobot, Motor, DEFAULT_GEARS,
    REFERENCE_HEIGHT_M,
};

/// The arguments of `aerotail design`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct DesignArgs {
    /// A robot's URDF with one tail on it (`aerotail graft`): the design replaces that tail.
    #[arg(long, requires = "support", conflicts_with_all = ["body_mass", "height"])]
    pub robot: Option<PathBuf>,
    /// The robot's support: two links, comma-separated (a line of feet, one tail along it).
    /// With --robot only.
    #[arg(long, value_parser = Support::parse)]
    pub support: Option<Support>,
    /// Or the reference monopod's family: its body mass, kg (1e-3 to 1e4: a gram to ten
    /// tonnes)...
    #[arg(long, requires = "height")]
    pub body_mass: Option<f64>,
    /// ...and its leg (the tail's axle above the foot), m (1e-2 to 1e2, and between 0.1 and
    /// 10 times the family's leg at that mass: 8.12 cm × (body mass / 20 g)^⅓).
    #[arg(long, requires = "body_mass")]
    pub height: Option<f64>,
    /// The tilt to recover from, degrees.
    #[arg(long, required_unless_present_any = ["list_motors", "list_materials"])]
    pub tilt_deg: Option<f64>,
    /// A motor of the table (`aerotail design --list-motors` prints it)...
    #[arg(long, conflicts_with = "max_torque")]
    pub motor: Option<String>,
    /// ...or an ideal motor of this peak torque, N m (no mass, no loss, no speed limit: its
    /// supply sees `τ ω2`, so it draws `∫ max(0, τ ω2) dt` without regeneration).
    #[arg(long)]
    pub max_torque: Option<f64>,
    /// Output directory: summary.json, report.md, candidates.csv, pareto.png.
    #[arg(long, required_unless_present_any = ["list_motors", "list_materials"])]
    pub out: Option<PathBuf>,
    /// The most mass a design may add (tail and motor), kg. Default: half the robot's.
    #[arg(long)]
    pub budget_kg: Option<f64>,
    /// Gear ratios tried on a direct-drive motor of the table, comma-separated: at most 16
    /// distinct ratios, each from 0.1 to 1000 (repeats are tried once). Default 1,2,4,8,16,32.
    /// Not with --max-torque (an ideal motor has no gear) nor a motor with its own gear.
    #[arg(long, value_delimiter = ',')]
    pub gears: Vec<f64>,
    /// The longest tail half length (and wheel radius) searched, m. Default: 0.9 × the axle's
    /// height, so that the tail clears the ground upright.
    #[arg(long)]
    pub max_half_length: Option<f64>,
    /// The run's length, s. Default 3 s × √size; at most 2e6 of the planar model's steps
    /// (1e-4 s × √size each), at least one of the 3D check's.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Skip the 3D runs of the best designs.
    #[arg(long)]
    pub no_3d: bool,
    /// The reference family's 3D runs on the knife-edge foot in contact (not pinned).
    #[arg(long, conflicts_with = "robot")]
    pub contact: bool,
    /// Count a run whose motor falls short of the law's torque as a design when it still
    /// recovers (default: a design never saturates).
    #[arg(long)]
    pub allow_saturation: bool,
    /// Rank the designs by the electrical energy a regenerating driver draws,
    /// `∫ (τ ω2 + i² R) dt` (braking returns its power to the supply). Default: by the draw of
    /// a driver without regeneration, `∫ max(0, τ ω2 + i² R) dt`. Both are reported, with the
    /// mechanical `∫ |τ ω2| dt`.
    #[arg(long)]
    pub regenerative: bool,
    /// A joint's start (and held) position for --robot, NAME=VALUE in rad; repeat it. With
    /// --robot only.
    #[arg(long = "joint", value_parser = super::balance::parse_joint)]
    pub joints: Vec<(String, f64)>,
    /// Load implausible `<inertial>` tensors of --robot as given (with a warning). With
    /// --robot only.
    #[arg(long)]
    pub lenient_inertia: bool,
    /// Print the motors of the table (`--motor NAME`) with their figures and sources, and exit.
    #[arg(long, conflicts_with_all = RUN_FLAGS)]
    pub list_motors: bool,
    /// Print the materials of the table with their densities and sources, and exit.
    #[arg(long, conflicts_with_all = RUN_FLAGS)]
    pub list_materials: bool,
}

/// Every flag of a design run: the lists take none of them.
const RUN_FLAGS: [&str; 18] = [
    "robot",
    "support",
    "body_mass",
    "height",
    "tilt_deg",
    "motor",
    "max_torque",
    "out",
    "budget_kg",
    "gears",
    "max_half_length",
    "duration_s",
    "no_3d",
    "contact",
    "allow_saturation",
    "regenerative",
    "joints",
    "lenient_inertia",
];

/// The most gear ratios one design tries: each multiplies the search (20 took 56 s).
pub const MAX_GEARS: usize = 16;
/// The gear ratios a design may try: an overdrive of 10 to a 1000:1 gearbox.
pub const GEAR_RANGE: (f64, f64) = (0.1, 1000.0);
/// The reference family's body mass, kg: a gram to ten tonnes.
pub const BODY_MASS_RANGE_KG: (f64, f64) = (1e-3, 1e4);
/// The reference family's leg, m: a centimetre to a hundred metres.
pub const HEIGHT_RANGE_M: (f64, f64) = (1e-2, 1e2);
/// The leg over the family's leg at its body mass (`8.12 cm × (m / 20 g)^⅓`): a robot ten
/// times squatter or taller than the reference, no more (the body's sphere, its foot and its
/// leg keep the reference's proportions to its mass).
pub const PROPORTION_RANGE: (f64, f64) = (0.1, 10.0);
/// A number in `(0, max]` (the largest a robot or run of this crate can be: a kilotonne, a
/// kilometre, a day), or absent.
fn positive(flag: &str, v: Option<f64>, max: f64) -> Result<()> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0 && x <= max) => {
            bail!(
                "{flag} = {}: expected a finite number > 0 and at most {max:e}",
                short(x)
            )
        }
        _ => Ok(()),
    }
}

/// A number in `[lo, hi]`, or absent.
fn within(flag: &str, v: Option<f64>, (lo, hi): (f64, f64), what: &str) -> Result<()> {
    match v {
        Some(x) if !(x.is_finite() && (lo..=hi).contains(&x)) => {
            bail!(
                "{flag} = {}: expected {what} from {} to {}",
                short(x),
                short(lo),
                short(hi)
            )
        }
        _ => Ok(()),
    }
}

fn short(x: f64) -> String {
    aerotail::files::short(x)
}

impl DesignArgs {
    /// The request these arguments make (the robot loaded).
    pub fn request(&self) -> Result<DesignRequest> {
        // Flags of a URDF robot, refused for the reference family (clap has --support follow
        // --robot the other way).
        if self.robot.is_none() {
            for (flag, given) in [
                ("--support", self.support.is_some()),
                ("--joint", !self.joints.is_empty()),
                ("--lenient-inertia", self.lenient_inertia),
            ] {
                if given {
                    bail!(
                        "{flag} applies only with --robot (a URDF robot); the reference family \
                         (--body-mass, --height) has no such thing"
                    );
                }
            }
        }
        let tilt_deg = self.tilt_deg.context("--tilt-deg is required")?;
        for (flag, v, max) in [
            ("--max-torque", self.max_torque, 1e9),
            ("--budget-kg", self.budget_kg, 1e6),
            ("--max-half-length", self.max_half_length, 1e3),
            ("--duration-s", self.duration_s, 86_400.0),
        ] {
            positive(flag, v, max)?;
        }
        within(
            "--body-mass",
            self.body_mass,
            BODY_MASS_RANGE_KG,
            "a body mass in kg",
        )?;
        within("--height", self.height, HEIGHT_RANGE_M, "a leg in m")?;
        if let (Some(m), Some(h)) = (self.body_mass, self.height) {
            let family = REFERENCE_HEIGHT_M * (m / aerotail::reference::BODY_MASS_KG).cbrt();
            let (lo, hi) = PROPORTION_RANGE;
            // Within rounding of the ends (`--height 0.812 --body-mass 0.02` is 10 times).
            let ratio = h / family;
            if !(lo * (1.0 - 1e-9)..=hi * (1.0 + 1e-9)).contains(&ratio) {
                bail!(
                    "--height = {} with --body-mass = {}: expected a leg from {lo} to {hi} times \
                     the family's at that mass ({:.3e} m: 8.12 cm × (body mass / 20 g)^(1/3)), \
                     from {:.3e} to {:.3e} m",
                    short(h),
                    short(m),
                    family,
                    lo * family,
                    hi * family
                );
            }
        }
        let gears = self.distinct_gears()?;
        if !(tilt_deg.is_finite() && tilt_deg > 0.0 && tilt_deg < 180.0) {
            bail!(
                "--tilt-deg = {}: expected a tilt between 0 and 180 degrees",
                short(tilt_deg)
            );
        }
        let robot = match (&self.robot, self.body_mass, self.height) {
            (Some(path), _, _) => {
                let support = self.support.clone().context("--robot needs --support")?;
                let xml = aerotail::files::read_text_bounded(path, aerotail::files::MAX_URDF_BYTES)
                    .with_context(|| format!("reading {}", path.display()))?;
                let doc = UrdfDocument::parse(&xml, &path.display().to_string())?;
                let options = BalanceOptions {
                    joint_positions: self.joints.clone(),
                    inertia_check: if self.lenient_inertia {
                        InertiaCheck::Warn
                    } else {
                        InertiaCheck::Strict
                    },
                    ..Default::default()
                };
                DesignRobot::Loaded(Box::new(
                    LoadedRobot::new(doc, support, options).map_err(anyhow::Error::msg)?,
                ))
            }
            (None, Some(m), Some(h)) => DesignRobot::monopod(m, h),
            _ => bail!("give the robot: --robot URDF --support A,B, or --body-mass KG --height M"),
        };
        let motor = match (&self.motor, self.max_torque) {
            (Some(name), _) => Motor::Dc(aerotail::design::motor(name)?.clone()),
            (None, Some(t)) => Motor::Ideal { max_torque_nm: t },
            (None, None) => bail!("give the motor: --motor NAME or --max-torque NM"),
        };
        let gears = match &motor {
            Motor::Dc(m) if m.gear_ratio == 1.0 && gears.is_empty() => DEFAULT_GEARS.to_vec(),
            Motor::Dc(m) if m.gear_ratio == 1.0 => gears,
            _ if gears.is_empty() => Vec::new(),
            Motor::Dc(m) => bail!(
                "--gears with --motor {}: that motor has its own gear ({}:1), which the design \
                 keeps; give --gears only for a direct-drive motor",
                m.name,
                m.gear_ratio
            ),
            Motor::Ideal { .. } => bail!(
                "--gears with --max-torque: an ideal motor has no gear to change (its torque is \
                 the output's); give --gears only with a direct-drive --motor"
            ),
        };
        let budget = self.budget_kg.unwrap_or(0.5 * robot.bare_mass_kg());
        let request = DesignRequest {
            duration_s: self.duration_s,
            gears,
            max_half_length_m: self.max_half_length,
            contact_3d: self.contact,
            allow_saturation: self.allow_saturation,
            regenerative: self.regenerative,
            ..DesignRequest::new(robot, tilt_deg, motor, budget)
        };
        if let Some(d) = self.duration_s {
            let (planar, three_d) = design::steps(&request);
            let steps = d / planar;
            if steps > design::MAX_PLANAR_STEPS {
                bail!(
                    "--duration-s = {}: {:.3e} steps of the planar model ({:.3e} s each at this \
                     size), more than {:.0e}; expected at most {:.3e} s",
                    short(d),
                    steps,
                    planar,
                    design::MAX_PLANAR_STEPS,
                    design::MAX_PLANAR_STEPS * planar
                );
            }
            if d < three_d {
                bail!(
                    "--duration-s = {}: shorter than one step of the 3D check ({:.3e} s at this \
                     size); expected at least that",
                    short(d),
                    three_d
                );
            }
        }
        Ok(request)
    }

    /// `--gears`, each checked, repeats dropped, at most [`MAX_GEARS`].
    fn distinct_gears(&self) -> Result<Vec<f64>> {
        let mut gears: Vec<f64> = Vec::new();
        for &g in &self.gears {
            within("--gears", Some(g), GEAR_RANGE, "a gear ratio")?;
            if !gears.contains(&g) {
                gears.push(g);
            }
        }
        if gears.len() > MAX_GEARS {
            bail!(
                "--gears: {} distinct ratios; expected at most {MAX_GEARS} (each one is a whole \
                 search)",
                gears.len()
            );
        }
        Ok(gears)
    }
}

/// The motors of the table: each one's figures, what they give at the output, and the source.
pub fn motor_list() -> String {
    let mut s = String::from(
        "motors (--motor NAME): supply V, terminal R, torque constant k_t, current limit, mass, \
         rotor at the shaft, gear; stall torque and no-load speed at the output\n",
    );
    for m in aerotail::design::MOTORS {
        s += &format!(
            "{}: {}\n  {} V, {} ohm, k_t {:.4e} N m/A, {:.3} A, {:.1} g, rotor {:.3e} kg m^2, \
             gear {}: stall {:.4} N m, no-load {:.0} rad/s\n  source: {}\n",
            m.name,
            m.part,
            m.voltage_v,
            m.resistance_ohm,
            m.torque_constant_nm_a,
            m.max_current_a,
            m.mass_kg * 1e3,
            m.rotor_inertia_kg_m2,
            m.gear_ratio,
            m.stall_torque_nm(),
            m.no_load_speed_rad_s(),
            m.source
        );
    }
    s
}

/// The materials of the table: each one's density and its source.
pub fn material_list() -> String {
    let mut s = String::from(
        "materials (a scene's rod_material, sheet_material, wheel_material): density\n",
    );
    for m in aerotail::design::MATERIALS {
        s += &format!(
            "{}: {}, {} kg/m^3\n  source: {}\n",
            m.name, m.description, m.density_kg_m3, m.source
        );
    }
    s
}

/// Runs, writes the outputs, and says what happened (one line each); `None` when the
/// arguments ask for a table (`--list-motors`, `--list-materials`), which it says instead.
pub fn run(args: &DesignArgs, say: &mut dyn FnMut(&str)) -> Result<Option<DesignSummary>> {
    if args.list_motors || args.list_materials {
        if args.list_motors {
            motor_list().lines().for_each(&mut *say);
        }
        if args.list_materials {
            material_list().lines().for_each(&mut *say);
        }
        return Ok(None);
    }
    let out = args.out.as_ref().context("--out is required")?;
    let request = args.request()?;
    let (summary, candidates) = design::design(&request, !args.no_3d);
    for k in &summary.kinds {
        say(&format!(
            "{}: {} of {} candidates balanced within {:.1} g; {}",
            k.kind.name(),
            k.feasible,
            k.candidates,
            summary.budget_kg * 1e3,
            k.answer
        ));
        if let Some(c) = &k.check_3d {
            match &c.result {
                Ok(e) => say(&format!(
                    "  3D ({}): {}, {:.4} J electrical without regeneration ({:.4} J \
                     regenerating, {:.4} J mechanical), peak {:.4} N m{}{}",
                    c.engine,
                    if e.balanced {
                        "balanced"
                    } else {
                        "NOT balanced"
                    },
                    e.electrical_j,
                    e.electrical_regen_j,
                    e.mechanical_j,
                    e.peak_torque_nm,
                    c.rms_tilt_deg.map_or(String::new(), |x| format!(
                        ", tilt RMS {x:.4} deg from the planar run"
                    )),
                    c.spin_only_rms_tilt_deg.map_or(String::new(), |x| format!(
                        " ({x:.4} deg with the planar model's spin-only airspeed)"
                    ))
                )),
                Err(e) => say(&format!("  3D ({}): {e}", c.engine)),
            }
        }
    }
    say(&format!("verdict: {}", summary.verdict));
    for p in crate::report::write_design(&summary, &candidates, out)? {
        say(&format!("wrote {}", p.display()));
    }
    Ok(Some(summary))
}
