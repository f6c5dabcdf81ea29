//! The pinned AeroTail monopod (docs/model.md §1, §4) spawned as Bevy entities, with names.
//!
//! The robot, in URDF conventions (x forward, y left, z up, pitch about y): a fixed `foot` at
//! [`PinnedMonopod::origin`]; the `leg`, a uniform rod of mass `m1` from the foot up to `2 l1`
//! with the body point mass `m3` at its top, on a revolute joint about `y` at the foot; the
//! `tail`, a uniform rod of mass `m2` and half length `l2` along the leg's `x`, pinned at its
//! middle at the top of the leg by a revolute joint about `y`. An AeroTail tail carries one drag
//! inducer at each tip (`tail_tip_pos` at `+l2 x`, `tail_tip_neg` at `−l2 x`, child entities
//! of the tail), lumped, normals along the tip's direction of travel for a positive spin.
//! A [`TailBalancer`] on the leg entity drives the tail with the paper's law.
//!
//! What this builder assumes: no colliders (the foot is a pin, not a contact); the leg cannot
//! be massless in 3D, so it gets [`leg_mass_kg`](PinnedMonopod::leg_mass_kg) (1 g by default,
//! included in the law's `Jb` and `G`, so the law stays exact); the AeroTail rod gets a small
//! mass ([`aerotail_mass_kg`](PinnedMonopod::aerotail_mass_kg)) and the law models it as the
//! planar `mass-drag` tail; no rotor; the leg is 2 mm thick for a finite axial inertia, and the
//! tail's axial inertia is a quarter of its transverse one (a thin rod's, 400 times smaller,
//! makes rapier's joint solver diverge at high spin; it does not enter the planar dynamics).

use std::collections::HashMap;

use bevy::prelude::*;
use bevy_rapier3d::prelude::{
    AdditionalMassProperties, AllowFastRotation, ImpulseJoint, MassProperties,
    RevoluteJointBuilder, RigidBody, Sleeping,
};
use bevy_rapier3d::rapier::math::Pose;

use super::{DragInducer, TailBalancer};
use aerotail::aero::{Air, DragCoefficients, Inducer, RotaryDrag, TipInducer};
use aerotail::control::{ControlModel, PdGains};
use aerotail::planar::{EquationSet, RobotParams, TailKind, TailParams};

pub use aerotail::urdf::MonopodTail;

/// The pinned monopod's parameters (SI units); defaults are the project's reference set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinnedMonopod {
    /// Leg mass `m1`, kg. Default 0.001 (the paper's leg is massless; 3D needs some mass).
    pub leg_mass_kg: f64,
    /// Half leg length `l1`, m. Default 0.0406.
    pub leg_half_length_m: f64,
    /// Body point mass `m3` at the top of the leg, kg. Default 0.020.
    pub body_mass_kg: f64,
    /// The tail. Default [`MonopodTail::Aerotail`].
    pub tail: MonopodTail,
    /// AeroTail rod mass, kg. Default 0.001.
    pub aerotail_mass_kg: f64,
    /// RW rod mass, kg. Default 0.010.
    pub rw_mass_kg: f64,
    /// Tail half length `l2`, m. Default 0.05.
    pub tail_half_length_m: f64,
    /// Area of each of the two AeroTail inducers, m². Default 5e-4.
    pub inducer_area_m2: f64,
    /// Their drag coefficient, both sides. Default 2.0.
    pub inducer_cd: f64,
    /// Air density the law's model assumes, kg/m³ (the [`Air`] resource sets the
    /// simulated one). Default 1.225.
    pub density_kg_m3: f64,
    /// Gravity, m/s² (down `−z`). Default 9.81.
    pub gravity_m_s2: f64,
    /// PD gains. Default `Kp` = 16.34 1/s², `Kd` = 3.99 1/s.
    pub gains: PdGains,
    /// Initial tilt from upright, degrees, about `y` (90 = horizontal, toward `−x`). Default 90.
    pub correction_deg: f64,
    /// Where the foot is, m. Default the origin.
    pub origin: Vec3,
}

impl Default for PinnedMonopod {
    fn default() -> Self {
        Self {
            leg_mass_kg: 0.001,
            leg_half_length_m: 0.0406,
            body_mass_kg: 0.020,
            tail: MonopodTail::Aerotail,
            aerotail_mass_kg: 0.001,
            rw_mass_kg: 0.010,
            tail_half_length_m: 0.05,
            inducer_area_m2: aerotail::reference::INDUCER.area_m2,
            inducer_cd: aerotail::reference::INDUCER.cd.front,
            density_kg_m3: aerotail::aero::AIR_DENSITY_SEA_LEVEL,
            gravity_m_s2: 9.81,
            gains: aerotail::reference::REFERENCE_GAINS,
            correction_deg: 90.0,
            origin: Vec3::ZERO,
        }
    }
}

/// The spawned monopod's entities.
#[derive(Clone, Debug, PartialEq)]
pub struct MonopodEntities {
    /// The fixed foot.
    pub foot: Entity,
    /// The leg (with the body mass); it carries the [`TailBalancer`].
    pub leg: Entity,
    /// The tail.
    pub tail: Entity,
    /// The tip inducers (empty for an RW tail).
    pub inducers: Vec<Entity>,
    /// Every entity by its URDF-style link name (`foot`, `leg`, `tail`, `tail_tip_pos`, `tail_tip_neg`).
    pub by_name: HashMap<String, Entity>,
}

/// A rigid body's mass properties in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyMass {
    /// Centre of mass, m, body frame.
    pub com_local: Vec3,
    /// Mass, kg.
    pub mass_kg: f32,
    /// Principal inertia about the centre of mass along the body axes, kg·m².
    pub inertia: Vec3,
}

const ROD_RADIUS_M: f64 = 0.002;
/// The tail's inertia about its own long axis, as a share of its transverse inertia. A thin
/// rod's (0.5 m r², 1/400 of it) makes rapier's joint solver diverge once the tail spins at
/// hundreds of rad/s on the moving leg (no drag to damp it); 1/10 was the smallest share found
/// stable at 1 ms steps, 1/4 keeps a margin. It does not enter the planar dynamics.
const TAIL_AXIAL_RATIO: f64 = 0.25;

impl PinnedMonopod {
    /// The tail rod's mass, kg.
    pub fn tail_mass_kg(&self) -> f64 {
        match self.tail {
            MonopodTail::Aerotail => self.aerotail_mass_kg,
            MonopodTail::Rw => self.rw_mass_kg,
        }
    }

    /// One tip inducer as the drag law sees it.
    pub fn inducer(&self) -> Inducer {
        Inducer {
            area_m2: self.inducer_area_m2,
            cd: DragCoefficients::symmetric(self.inducer_cd),
            ..Inducer::default()
        }
    }

    /// The two tip inducers' frames in the tail's frame: at `±l2 x`, normal along the tip's
    /// travel for a positive spin about `y` (`−z` at `+l2`, `+z` at `−l2`).
    pub fn inducer_frames(&self) -> [Pose; 2] {
        let l = self.tail_half_length_m as f32;
        [
            Pose::new(
                Vec3::new(l, 0.0, 0.0),
                Vec3::new(std::f32::consts::PI, 0.0, 0.0),
            ),
            Pose::from_translation(Vec3::new(-l, 0.0, 0.0)),
        ]
    }

    /// The planar robot with the same masses and lengths (tail kind `mass-drag` or `rw`).
    pub fn robot_params(&self) -> RobotParams {
        let tip = TipInducer {
            inducer: self.inducer(),
            lever_m: self.tail_half_length_m,
        };
        let (kind, drag) = match self.tail {
            MonopodTail::Aerotail => (
                TailKind::MassDrag,
                RotaryDrag::from_inducers(
                    &[tip, tip],
                    Air {
                        density_kg_m3: self.density_kg_m3,
                    },
                ),
            ),
            MonopodTail::Rw => (TailKind::Rw, RotaryDrag::from_inducers(&[], Air::default())),
        };
        RobotParams {
            leg_mass_kg: self.leg_mass_kg,
            leg_half_length_m: self.leg_half_length_m,
            body_mass_kg: self.body_mass_kg,
            // This robot's body is the paper's point mass.
            body_pitch_inertia_kg_m2: 0.0,
            gravity_m_s2: self.gravity_m_s2,
            tail: TailParams {
                kind,
                mass_kg: self.tail_mass_kg(),
                half_length_m: self.tail_half_length_m,
                rotor_mass_kg: 0.0,
                rotor_inertia_kg_m2: 0.0,
                drag,
            },
            equations: EquationSet::Corrected,
        }
    }

    /// The law's model constants for this robot.
    pub fn control_model(&self) -> ControlModel {
        ControlModel::of(&self.robot_params())
    }

    /// The leg's mass properties (rod plus body point mass), leg frame (foot at the origin).
    pub fn leg_mass(&self) -> BodyMass {
        let (m1, l1, m3) = (self.leg_mass_kg, self.leg_half_length_m, self.body_mass_kg);
        let m = m1 + m3;
        let c = (m1 * l1 + m3 * 2.0 * l1) / m;
        let transverse =
            m1 * (2.0 * l1).powi(2) / 12.0 + m1 * (l1 - c).powi(2) + m3 * (2.0 * l1 - c).powi(2);
        let axial = 0.5 * m1 * ROD_RADIUS_M * ROD_RADIUS_M + 1e-9;
        BodyMass {
            com_local: Vec3::new(0.0, 0.0, c as f32),
            mass_kg: m as f32,
            inertia: Vec3::new(transverse as f32, transverse as f32, axial as f32),
        }
    }

    /// The tail rod's mass properties, tail frame (pin at the origin, rod along `x`).
    pub fn tail_mass(&self) -> BodyMass {
        let (m, l) = (self.tail_mass_kg(), self.tail_half_length_m);
        let rod = m * l * l / 3.0;
        let axial = TAIL_AXIAL_RATIO * rod;
        BodyMass {
            com_local: Vec3::ZERO,
            mass_kg: m as f32,
            inertia: Vec3::new(axial as f32, rod as f32, rod as f32),
        }
    }

    /// The leg's initial rotation: the tilt about `y` (`ψ0 = −correction`, `θ1(0) = π − correction`).
    pub fn initial_rotation(&self) -> Quat {
        Quat::from_rotation_y(-(self.correction_deg.to_radians() as f32))
    }

    /// The top of the leg (the tail's pin) in the leg frame, m.
    pub fn hip_local(&self) -> Vec3 {
        Vec3::new(0.0, 0.0, 2.0 * self.leg_half_length_m as f32)
    }

    /// Spawns the robot: foot, leg, tail, the tail's inducers and the leg's [`TailBalancer`].
    pub fn spawn(&self, commands: &mut Commands) -> MonopodEntities {
        let mass = |b: BodyMass| {
            AdditionalMassProperties::MassProperties(MassProperties {
                local_center_of_mass: b.com_local,
                mass: b.mass_kg,
                principal_inertia_local_frame: Quat::IDENTITY,
                principal_inertia: b.inertia,
            })
        };
        let rot = self.initial_rotation();
        let foot = commands
            .spawn((
                Name::new("foot"),
                RigidBody::Fixed,
                Transform::from_translation(self.origin),
            ))
            .id();
        let leg = commands
            .spawn((
                Name::new("leg"),
                RigidBody::Dynamic,
                Transform::from_translation(self.origin).with_rotation(rot),
                mass(self.leg_mass()),
                Sleeping::disabled(),
                ImpulseJoint::new(foot, RevoluteJointBuilder::new(Vec3::Y)),
            ))
            .id();
        let tail = commands
            .spawn((
                Name::new("tail"),
                RigidBody::Dynamic,
                Transform::from_translation(self.origin + rot * self.hip_local())
                    .with_rotation(rot),
                mass(self.tail_mass()),
                Sleeping::disabled(),
                // A tail at 355 rad/s turns more than rapier's default cap of π/4 rad per step.
                AllowFastRotation,
                ImpulseJoint::new(
                    leg,
                    RevoluteJointBuilder::new(Vec3::Y).local_anchor1(self.hip_local()),
                ),
            ))
            .id();
        let mut by_name = HashMap::from([
            ("foot".to_owned(), foot),
            ("leg".to_owned(), leg),
            ("tail".to_owned(), tail),
        ]);
        let mut inducers = Vec::new();
        if self.tail == MonopodTail::Aerotail {
            for (name, frame) in ["tail_tip_pos", "tail_tip_neg"]
                .into_iter()
                .zip(self.inducer_frames())
            {
                let e = commands
                    .spawn((
                        Name::new(name),
                        DragInducer::from_inducer(self.inducer()),
                        Transform::from_translation(frame.translation)
                            .with_rotation(frame.rotation),
                        ChildOf(tail),
                    ))
                    .id();
                by_name.insert(name.to_owned(), e);
                inducers.push(e);
            }
        }
        commands.entity(leg).insert(TailBalancer::new(
            leg,
            tail,
            self.gains,
            self.control_model(),
        ));
        MonopodEntities {
            foot,
            leg,
            tail,
            inducers,
            by_name,
        }
    }
}
