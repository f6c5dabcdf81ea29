//! The pinned AeroTail monopod (docs/model.md §1, §4) spawned as Bevy entities from its URDF.
//!
//! [`PinnedMonopod`] is a robot, an [`aerotail::urdf::MonopodSpec`] (default: the project's
//! reference robot, [`MonopodSpec::reference`], every number from [`aerotail::reference`]), and
//! how it is run: the PD gains, the motor limits and equations of the law, the initial tilt and
//! where its foot is. [`PinnedMonopod::spawn`] writes the spec's URDF
//! ([`MonopodSpec::to_urdf_string`]), reads it ([`UrdfDocument::parse`]) and spawns it with
//! [`spawn_urdf`], its root pinned about world `y` at the foot ([`UrdfBase::Pinned`], as the
//! rapier runner [`MonopodSim`](aerotail::robots::monopod::MonopodSim) pins the same file), then
//! puts a [`TailBalancer`] on the root. So the Bevy monopod, the rapier runner and the planar
//! model are one robot, read from one file.
//!
//! The law's model (`Jb`, `G`, [`ControlModel`]) is the planar model of that file
//! ([`planar_from_urdf`]): the masses, centres of mass and pitch inertias of its links summed in
//! f64, which are the spawned bodies' true mass properties about the pin, as the rapier runner
//! derives its law from the same file.
//!
//! The robot, in URDF conventions (x forward, y left, z up, pitch about y): the massless `foot`
//! link at [`PinnedMonopod::origin`], the `leg` (`m1`, a uniform rod from the foot to `2 l1`) and
//! the `body` (`m3`, a solid sphere at `2 l1`) are welded by fixed joints into one rigid body,
//! the URDF's root, pinned to a fixed anchor (`world_pin`); the `tail` (`m2`, a rod of half length
//! `l2` along `x`) turns on the continuous `tail_joint` about `y` at the body. An AeroTail carries
//! one drag inducer at each tip (child entities of the tail), normals along the tip's travel for a
//! positive spin.
//!
//! What the Bevy spawn changes (see [`UrdfSpawnOptions`]): the file's `<collision>`s (the knife
//! edge of the foot) are not spawned, the foot is a pin; each body's smallest principal inertia is
//! raised to a quarter of its largest ([`UrdfSpawnOptions::min_inertia_ratio`]: the tail's axial
//! inertia, which rapier's impulse joints need at hundreds of rad/s and which does not enter the
//! planar dynamics).

use std::collections::HashMap;

use bevy::prelude::*;

use super::{spawn_urdf, SpawnedUrdf, TailBalancer, UrdfBase, UrdfSpawnOptions};
use aerotail::aero::Air;
use aerotail::control::{ControlModel, MotorLimits, PdGains};
use aerotail::planar::EquationSet;
use aerotail::urdf::{planar_from_urdf, PlanarFromUrdf, UrdfDocument, UrdfError};

pub use aerotail::urdf::{MonopodSpec, MonopodTail};

/// The pinned monopod: a robot ([`MonopodSpec`]) and how it is run. `Default` is the project's
/// reference robot with an AeroTail, the reference gains, 90° of tilt, at the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinnedMonopod {
    /// The robot. Default [`MonopodSpec::reference`]`(`[`MonopodTail::Aerotail`]`)`.
    pub spec: MonopodSpec,
    /// PD gains. Default [`aerotail::reference::REFERENCE_GAINS`].
    pub gains: PdGains,
    /// Motor limits of the law. Default none (an ideal motor); a `<limit>` on the URDF's tail
    /// joint tightens them, as in the rapier runner.
    pub limits: MotorLimits,
    /// The law's equations. Default [`EquationSet::Corrected`] (the planar model's and the
    /// rapier runner's).
    pub equations: EquationSet,
    /// Initial tilt from upright, degrees, about `y` (90 = horizontal, toward `−x`; `θ1(0) = π −
    /// correction`). Default 90.
    pub correction_deg: f64,
    /// Where the foot (the pin) is, m. Default the origin.
    pub origin: Vec3,
}

impl Default for PinnedMonopod {
    fn default() -> Self {
        Self::reference(MonopodTail::Aerotail)
    }
}

/// The spawned monopod's entities.
#[derive(Clone, Debug, PartialEq)]
pub struct MonopodEntities {
    /// The fixed anchor the foot is pinned to (`world_pin`).
    pub foot: Entity,
    /// The rigid body of the welded `foot`, `leg` and `body` links (the URDF's root link's
    /// entity); it carries the [`TailBalancer`].
    pub leg: Entity,
    /// The tail's rigid body.
    pub tail: Entity,
    /// The tail's inducers, by name (empty for an RW tail).
    pub inducers: Vec<Entity>,
    /// Every entity by its URDF name: the anchor `world_pin`, the links (`foot` is the rigid body
    /// [`leg`](Self::leg); `leg` and `body` are child entities of it, their frames), the inducers
    /// (`tail_tip_pos_x`, `tail_tip_neg_x`).
    pub by_name: HashMap<String, Entity>,
    /// What [`spawn_urdf`] spawned.
    pub urdf: SpawnedUrdf,
}

/// The name the generated file carries in errors.
fn file_name(tail: MonopodTail) -> String {
    format!("monopod_{}.urdf", tail.name())
}

impl PinnedMonopod {
    /// The reference robot with `tail`, with the reference gains, 90° of tilt, at the origin.
    pub fn reference(tail: MonopodTail) -> Self {
        Self {
            spec: MonopodSpec::reference(tail),
            gains: aerotail::reference::REFERENCE_GAINS,
            limits: MotorLimits::default(),
            equations: EquationSet::Corrected,
            correction_deg: 90.0,
            origin: Vec3::ZERO,
        }
    }

    /// The robot's URDF text ([`MonopodSpec::to_urdf_string`]).
    // The error carries file, line and element by design (as in `aerotail::urdf`).
    #[allow(clippy::result_large_err)]
    pub fn urdf_string(&self) -> Result<String, UrdfError> {
        self.spec.to_urdf_string()
    }

    /// The robot's URDF, read ([`UrdfDocument::parse`]).
    #[allow(clippy::result_large_err)]
    pub fn urdf(&self) -> Result<UrdfDocument, UrdfError> {
        UrdfDocument::parse(&self.urdf_string()?, &file_name(self.spec.tail))
    }

    /// The planar model of the robot's URDF in `air` ([`planar_from_urdf`]), with
    /// [`equations`](Self::equations).
    #[allow(clippy::result_large_err)]
    pub fn planar(&self, air: Air) -> Result<PlanarFromUrdf, UrdfError> {
        let mut planar = planar_from_urdf(&self.urdf()?, air)?;
        planar.params.equations = self.equations;
        Ok(planar)
    }

    /// The law's model constants for this robot (`Jb` and `G` of its URDF).
    #[allow(clippy::result_large_err)]
    pub fn control_model(&self) -> Result<ControlModel, UrdfError> {
        Ok(ControlModel::of(&self.planar(Air::default())?.params))
    }

    /// The root's initial rotation: the tilt about `y` (`ψ0 = −correction`).
    pub fn initial_rotation(&self) -> Quat {
        Quat::from_rotation_y(-(self.correction_deg.to_radians() as f32))
    }

    /// How [`spawn`](Self::spawn) calls [`spawn_urdf`]: the root at
    /// [`origin`](Self::origin) turned by [`initial_rotation`](Self::initial_rotation), pinned,
    /// no colliders; the rest [`UrdfSpawnOptions::default`].
    pub fn spawn_options(&self) -> UrdfSpawnOptions {
        UrdfSpawnOptions {
            root: Transform::from_translation(self.origin).with_rotation(self.initial_rotation()),
            base: UrdfBase::Pinned,
            colliders: false,
            ..UrdfSpawnOptions::default()
        }
    }

    /// Spawns the robot from its URDF with [`spawn_urdf`] and puts the [`TailBalancer`] on the
    /// root. Errors: the spec does not make a valid monopod URDF (see
    /// [`MonopodSpec::validate`]).
    #[allow(clippy::result_large_err)]
    pub fn spawn(&self, commands: &mut Commands) -> Result<MonopodEntities, UrdfError> {
        let doc = self.urdf()?;
        let mut planar = planar_from_urdf(&doc, Air::default())?;
        planar.params.equations = self.equations;
        let structure = |message: String| UrdfError::Tree {
            file: doc.file.clone(),
            message,
        };
        let tail_joint = doc
            .joints
            .iter()
            .find(|j| j.name == planar.tail_joint)
            .ok_or_else(|| structure(format!("no joint `{}`", planar.tail_joint)))?;
        let urdf = spawn_urdf(commands, &doc, &self.spawn_options())?;
        let (Some(foot), Some(leg), Some(&tail)) =
            (urdf.anchor, urdf.root, urdf.links.get(&tail_joint.child))
        else {
            return Err(structure("no pinned root or no tail link spawned".into()));
        };
        let mut tail_inducers: Vec<_> = doc
            .inducers
            .iter()
            .filter(|i| i.link == tail_joint.child)
            .filter_map(|i| urdf.inducers.get(&i.name).map(|&e| (i.name.clone(), e)))
            .collect();
        tail_inducers.sort();
        let tighter = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        let mut balancer =
            TailBalancer::new(leg, tail, self.gains, ControlModel::of(&planar.params));
        balancer.max_torque_nm = tighter(self.limits.max_torque_nm, tail_joint.effort_limit);
        balancer.max_speed_rad_s = tighter(self.limits.max_speed_rad_s, tail_joint.velocity_limit);
        commands.entity(leg).insert(balancer);
        let mut by_name: HashMap<String, Entity> = urdf
            .links
            .iter()
            .chain(&urdf.inducers)
            .map(|(n, &e)| (n.clone(), e))
            .collect();
        by_name.insert("world_pin".to_owned(), foot);
        Ok(MonopodEntities {
            foot,
            leg,
            tail,
            inducers: tail_inducers.into_iter().map(|(_, e)| e).collect(),
            by_name,
            urdf,
        })
    }
}
