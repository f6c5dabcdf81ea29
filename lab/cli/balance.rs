//! `aerotail balance`: any robot with tails on its support, balanced by the law derived from
//! its file ([`crate::experiments::balance`]).

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, ValueEnum};

use aerotail::control::MotorLimits;
use aerotail::robots::balance::{BalanceOptions, HeldJoints, Support};
use aerotail::urdf::InertiaCheck;

use crate::experiments::balance::{self, BalanceRequest};

/// How the robot's other joints are held, on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum HeldArg {
    /// Loaded as fixed joints (the robot the model describes).
    Fused,
    /// rapier's joint motors to the start pose (20 Hz, critically damped).
    Pd,
}

/// The arguments of `aerotail balance`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct BalanceArgs {
    /// The robot's URDF, with its tails (`aerotail graft`).
    pub robot: PathBuf,
    /// The support: one link (a point foot; two tails) or two, comma-separated (a line of feet;
    /// one tail along it).
    #[arg(long, value_parser = Support::parse)]
    pub support: Support,
    /// Output directory: summary.json, trajectory.csv, balance.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Initial tilt from upright, degrees (a line's is signed).
    #[arg(long, default_value_t = 10.0)]
    pub tilt_deg: f64,
    /// Direction the top starts tipped towards, degrees from +x towards +y (point support).
    #[arg(long, default_value_t = 0.0)]
    pub azimuth_deg: f64,
    /// The run's length, s.
    #[arg(long, default_value_t = 5.0)]
    pub duration_s: f64,
    /// Random pushes every 2 s from 1 s to this time less 1 s (the run lasts at least this;
    /// more than 2 s).
    #[arg(long)]
    pub pushes_s: Option<f64>,
    /// Each push's impulse, N s (default: the robot's mass times 0.05 m/s; only with
    /// --pushes-s; at most the robot's mass times 100 m/s).
    #[arg(long)]
    pub push_n_s: Option<f64>,
    /// A joint's start (and held) position, NAME=VALUE in rad (m for a slider); repeat it.
    #[arg(long = "joint", value_parser = parse_joint)]
    pub joints: Vec<(String, f64)>,
    /// How the other joints are held.
    #[arg(long, value_enum, default_value = "fused")]
    pub held: HeldArg,
    /// The tails' joints (default: every revolute or continuous joint whose child carries
    /// inducers); repeat it.
    #[arg(long = "tail")]
    pub tails: Vec<String>,
    /// The motors' largest torque, N m.
    #[arg(long)]
    pub max_torque: Option<f64>,
    /// The motors' top speed, rad/s.
    #[arg(long)]
    pub max_speed: Option<f64>,
    /// A DC motor of the table (`aerotail design --list-motors`) on every tail: its
    /// torque-speed envelope limits the law and its winding counts in the electrical
    /// energies (the robot's file keeps its own masses: the motor's are not added).
    #[arg(long)]
    pub motor: Option<String>,
    /// The time step, s, in (0, 0.1]: the run is 1 to 1e7 steps.
    #[arg(long, default_value_t = 1e-3)]
    pub dt_s: f64,
    /// Load implausible `<inertial>` tensors as given (with a warning).
    #[arg(long)]
    pub lenient_inertia: bool,
}

/// `NAME=VALUE`.
pub(crate) fn parse_joint(s: &str) -> Result<(String, f64), String> {
    let bad = || {
        format!("`{s}`: expected NAME=VALUE (a joint and its position, e.g. FL_calf_joint=-1.8)")
    };
    let (name, value) = s.split_once('=').ok_or_else(bad)?;
    let v: f64 = value.trim().parse().map_err(|_| bad())?;
    if name.trim().is_empty() || !v.is_finite() {
        return Err(bad());
    }
    Ok((name.trim().to_string(), v))
}

impl BalanceArgs {
    /// The request these arguments make.
    pub fn request(&self) -> BalanceRequest {
        BalanceRequest {
            urdf: self.robot.clone(),
            support: self.support.clone(),
            options: BalanceOptions {
                tilt_deg: self.tilt_deg,
                azimuth_deg: self.azimuth_deg,
                dt_s: self.dt_s,
                limits: MotorLimits {
                    max_torque_nm: self.max_torque,
                    max_speed_rad_s: self.max_speed,
                    dc: self
                        .motor
                        .as_deref()
                        .and_then(|name| aerotail::design::motor(name).ok())
                        .map(aerotail::design::DcMotor::limit),
                },
                held: match self.held {
                    HeldArg::Pd => HeldJoints::STIFF_PD,
                    HeldArg::Fused => HeldJoints::Fused,
                },
                tail_joints: (!self.tails.is_empty()).then(|| self.tails.clone()),
                inertia_check: if self.lenient_inertia {
                    InertiaCheck::Warn
                } else {
                    InertiaCheck::Strict
                },
                joint_positions: self.joints.clone(),
                ..Default::default()
            },
            duration_s: self.duration_s,
            pushes_s: self.pushes_s,
            push_n_s: self.push_n_s,
        }
    }
}

/// Each flag's number, named by its flag, before anything is loaded or run: the motors'
/// limits, the start, a joint given once, and the run's steps and pushes
/// ([`BalanceRequest::check`]).
pub fn check(args: &BalanceArgs) -> Result<()> {
    use aerotail::files::short;
    for (flag, v) in [
        ("--max-torque", args.max_torque),
        ("--max-speed", args.max_speed),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                let unit = if flag == "--max-torque" {
                    "N m"
                } else {
                    "rad/s"
                };
                anyhow::bail!("{flag} = {}: expected a finite number > 0 {unit}", short(v));
            }
        }
    }
    if let Some(name) = &args.motor {
        aerotail::design::motor(name).map_err(|e| anyhow::anyhow!("--motor: {e}"))?;
    }
    let (t, line) = (args.tilt_deg, matches!(args.support, Support::Line(..)));
    let tilt_ok = if line {
        t.abs() < 90.0
    } else {
        (0.0..90.0).contains(&t)
    };
    if !tilt_ok {
        anyhow::bail!(
            "--tilt-deg = {}: expected {}",
            short(t),
            if line {
                "a signed tilt in (-90, 90) degrees (a line of feet)"
            } else {
                "a tilt in [0, 90) degrees (a point foot)"
            }
        );
    }
    let a = args.azimuth_deg;
    if !a.is_finite() || (line && a != 0.0) {
        anyhow::bail!(
            "--azimuth-deg = {}: expected {}",
            short(a),
            if line {
                "0 (a line of feet tilts about the line: give a signed --tilt-deg)"
            } else {
                "a finite angle, degrees"
            }
        );
    }
    for (k, (name, q)) in args.joints.iter().enumerate() {
        if let Some((_, first)) = args.joints[..k].iter().find(|(n, _)| n == name) {
            anyhow::bail!(
                "--joint {name} is given twice ({} and {}): expected each joint once",
                short(*first),
                short(*q)
            );
        }
    }
    args.request().check().map_err(anyhow::Error::msg)
}

/// Runs, writes the outputs, and says what happened (one line each).
pub fn run(args: &BalanceArgs, say: &mut dyn FnMut(&str)) -> Result<balance::BalanceSummary> {
    check(args)?;
    let out = balance::run(&args.request())?;
    let s = &out.summary;
    for w in &s.warnings {
        say(&format!("warning: {w}"));
    }
    let m = &s.model;
    say(&format!(
        "model: mass {:.4} kg, centre of mass {:.4} m from the support, G = {:.5} N m, J = {:?} kg m^2, It = {:?} kg m^2",
        m.mass_kg, m.com_height_m, m.gravity_coefficient_nm, m.inertia_kg_m2, m.spin_inertia_kg_m2
    ));
    say(&format!(
        "{}: final tilt {:.3} deg, max {:.3} deg, settle {}, peak torque {:?} N m, energy {:?} J \
         mechanical, {:?} J electrical without regeneration, {:?} J regenerating, slip {:.3} mm",
        if s.balanced {
            "balanced"
        } else {
            "NOT balanced"
        },
        s.final_tilt_deg,
        s.max_tilt_deg,
        s.settle_time_s
            .map_or("never".into(), |t| format!("{t:.3} s")),
        s.peak_torque_nm,
        s.energy_j,
        s.electrical_j,
        s.electrical_regen_j,
        s.max_slip_mm
    ));
    for t in &s.twin {
        say(&format!(
            "planar twin of `{}` from {:.2} deg: RMS {:.4} deg over {} s",
            t.tail_joint, t.tilt_deg, t.rms_deg, t.duration_s
        ));
    }
    if let Some(e) = &s.error {
        say(&format!("error: {e}"));
    }
    for p in crate::report::write_balance(&out, &args.out)? {
        say(&format!("wrote {}", p.display()));
    }
    Ok(out.summary)
}
