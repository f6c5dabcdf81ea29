//! What the loader is asked for: the base, the initial pose, friction, fusing, the inertia
//! check and the contact settings ([`LoadOptions`]), checked before anything is read.

use crate::check::require;
use crate::rapier::ContactSettings;
use crate::urdf::error::UrdfError;

/// Standard gravity used by the loaded world, m/s² (along −z).
pub const GRAVITY_M_S2: f64 = 9.81;

/// How the robot's root link meets the world.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BaseMode {
    /// A revolute multibody joint about the world `y` axis (pitch) between a fixed ground body and
    /// the root link's frame origin (the foot). The planar model's joint 1.
    #[default]
    Pinned,
    /// The root is free-floating (six degrees of freedom) and stands on its collision shapes on
    /// a fixed ground collider whose top is at the lowest point of the robot's colliders.
    Contact,
    /// The root link's body is fixed in the world at the origin (an arm bolted to a table); its
    /// mass may be zero. `initial_pitch_rad` is ignored.
    Fixed,
}

/// Options of [`load_str`](crate::urdf::load_str) and [`load_file`](crate::urdf::load_file), with `..Default::default()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadOptions {
    /// Pin or contact. Default [`BaseMode::Pinned`].
    pub base: BaseMode,
    /// Initial pitch of the root about the world `y` axis through the foot, rad; positive tips the
    /// top towards `+x`. It equals `θ1 − π` of the planar model. Default 0 (upright).
    pub initial_pitch_rad: f64,
    /// Initial roll of the root about the world `x` axis through the foot, rad, applied before
    /// the pitch (`R = Ry(pitch) Rx(roll)`); positive tips the top towards `−y`. Contact mode
    /// only (the pin turns about `y`): anything but 0 with another base is an error. Default 0.
    pub initial_roll_rad: f64,
    /// Initial yaw of the root about the world `z` axis, rad, applied after the roll and the
    /// pitch (`R = Rz(yaw) Ry(pitch) Rx(roll)`, so any orientation can be given). Contact mode
    /// only: anything but 0 with another base is an error. Default 0.
    pub initial_yaw_rad: f64,
    /// Friction coefficient of the robot's colliders and of the ground. Default 1.0.
    pub friction: f64,
    /// Half size of the ground box (contact mode), m. Default 1.0.
    pub ground_half_extent_m: f64,
    /// Fuse links joined by `fixed` joints into one rigid body (as MuJoCo's `fusestatic` and
    /// PyBullet's `URDF_MERGE_FIXED_LINKS`): each fixed link costs rapier a multibody link
    /// (about 1.5 µs per step) otherwise. Every link stays addressable by name
    /// ([`LoadedLink::pose_in_body`](crate::urdf::LoadedLink::pose_in_body)). Default `true`.
    pub fuse_fixed_links: bool,
    /// What an `<inertial>` that no rigid body can have does: a tensor that is not positive
    /// semi-definite, breaks the triangle inequality `I1 + I2 >= I3` or is not symmetric.
    /// Default [`InertiaCheck::Strict`]: an error naming the link, the element and its line.
    pub inertia_check: InertiaCheck,
    /// How the world's contacts are set up. Default [`ContactSettings::EXACT`] (see
    /// [`crate::rapier::contacts`]).
    pub contact: ContactSettings,
    /// In contact mode, keep a massless root link (a foot) a body of its own on a fixed joint,
    /// even with [`Self::fuse_fixed_links`]. Default `true`: on a
    /// massless root the contact sits at the multibody's root frame (see
    /// [`crate::rapier::contacts`]).
    pub foot_apart: bool,
    /// A floor on each multibody link's smallest principal moment handed to rapier, as a
    /// fraction of its largest ([`crate::rapier::multibody_rod`]: rapier 0.36's multibody gets a
    /// thin rod's world inertia wrong, up to indefinite, and a free robot with a spinning tail
    /// blows up). [`LoadedRobot::masses`](crate::urdf::LoadedRobot::masses) keeps the file's;
    /// each floored body is named in the warnings. Default `None` (rapier gets the file's).
    pub inertia_floor: Option<f64>,
}

/// How the loader treats a physically impossible `<inertial>` (see [`LoadOptions::inertia_check`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InertiaCheck {
    /// Refuse it: [`UrdfError::ImplausibleInertia`].
    #[default]
    Strict,
    /// Load it, with a warning in [`LoadedRobot::warnings`](crate::urdf::LoadedRobot::warnings)
    /// giving the tensor as given and what rapier is given: the body's tensor unchanged, or
    /// with its negative principal moments raised to 0 (the six entries used). Some published
    /// robot descriptions need this: their tensors were typed by hand or rounded.
    Warn,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            base: BaseMode::Pinned,
            initial_pitch_rad: 0.0,
            initial_roll_rad: 0.0,
            initial_yaw_rad: 0.0,
            friction: 1.0,
            ground_half_extent_m: 1.0,
            fuse_fixed_links: true,
            inertia_check: InertiaCheck::Strict,
            contact: ContactSettings::EXACT,
            foot_apart: true,
            inertia_floor: None,
        }
    }
}

/// Checks the options' numbers (finite, in range) before the file is read.
pub(super) fn check(o: &LoadOptions) -> Result<(), UrdfError> {
    let p = o.initial_pitch_rad;
    require("initial_pitch_rad", p, true, "a finite angle, rad")?;
    let r = o.initial_roll_rad;
    let contact = o.base == BaseMode::Contact;
    let roll_ok = contact || r == 0.0;
    require(
        "initial_roll_rad",
        r,
        roll_ok,
        "a finite angle, rad (0 unless the base is contact)",
    )?;
    let y = o.initial_yaw_rad;
    require(
        "initial_yaw_rad",
        y,
        contact || y == 0.0,
        "a finite angle, rad (0 unless the base is contact)",
    )?;
    let f = o.friction;
    require("friction", f, f >= 0.0, "a finite coefficient >= 0")?;
    if let Some(r) = o.inertia_floor {
        let ok = (0.0..=1.0).contains(&r);
        require(
            "inertia_floor",
            r,
            ok,
            "a fraction of the largest moment in [0, 1]",
        )?;
    }
    let g = o.ground_half_extent_m;
    require("ground_half_extent_m", g, g > 0.0, "a finite size > 0 m")?;
    Ok(())
}
