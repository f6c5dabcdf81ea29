//! A URDF into rapier: bodies, colliders and multibody joints through rapier3d-urdf, the base
//! (a pin or a ground), the joint damping and friction rapier3d-urdf drops, and the inducers
//! resolved to bodies.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::Isometry3;
use rapier3d::math::{Pose, Real, Rotation, Vector};
use rapier3d::prelude::{
    ColliderBuilder, ColliderHandle, MultibodyJointHandle, PhysicsWorld, RevoluteJointBuilder,
    RigidBodyBuilder, RigidBodyHandle,
};
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use super::document::{JointKind, UrdfDocument};
use super::error::UrdfError;
use crate::aero::Inducer;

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
}

/// Options of [`load_str`] and [`load_file`], with `..Default::default()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadOptions {
    /// Pin or contact. Default [`BaseMode::Pinned`].
    pub base: BaseMode,
    /// Initial pitch of the root about the world `y` axis through the foot, rad; positive tips the
    /// top towards `+x`. It equals `θ1 − π` of the planar model. Default 0 (upright).
    pub initial_pitch_rad: f64,
    /// Friction coefficient of the robot's colliders and of the ground. Default 1.0.
    pub friction: f64,
    /// Half size of the ground box (contact mode), m. Default 1.0.
    pub ground_half_extent_m: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            base: BaseMode::Pinned,
            initial_pitch_rad: 0.0,
            friction: 1.0,
            ground_half_extent_m: 1.0,
        }
    }
}

/// A link in rapier.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedLink {
    /// Its rigid body (whose frame is the URDF link frame).
    pub body: RigidBodyHandle,
    /// Colliders built from its `<collision>` elements.
    pub colliders: Vec<ColliderHandle>,
}

/// A joint in rapier, with the URDF data rapier3d-urdf does not apply.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedJoint {
    /// The multibody joint (`None` if rapier refused it, which a checked tree does not cause).
    pub handle: Option<MultibodyJointHandle>,
    /// URDF joint type.
    pub kind: JointKind,
    /// Parent link's body.
    pub parent: RigidBodyHandle,
    /// Child link's body.
    pub child: RigidBodyHandle,
    /// Viscous damping applied to the multibody degrees of freedom, N·m·s/rad or N·s/m.
    pub damping: f64,
    /// Dry friction applied to the multibody degrees of freedom, N·m or N.
    pub friction: f64,
    /// `<limit effort>`, N·m or N: not enforced by rapier; an actuator must clamp to it.
    pub effort_limit: Option<f64>,
    /// `<limit velocity>`, rad/s or m/s: not enforced.
    pub velocity_limit: Option<f64>,
}

/// A drag inducer of the URDF, resolved to the rapier body of its link.
///
/// Register it with the drag plugin as `set.add(body, frame_local, inducer)`.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedInducer {
    /// The inducer's name in the URDF.
    pub name: String,
    /// The link that carries it.
    pub link: String,
    /// The link's rigid body.
    pub body: RigidBodyHandle,
    /// The inducer frame relative to the body's pose (its origin, not its centre of mass);
    /// `z` is the face normal, `x` the span direction.
    pub frame_local: Pose,
    /// The face.
    pub inducer: Inducer,
}

/// A URDF loaded into rapier: a world ready to step, and handles by name.
pub struct LoadedRobot {
    /// The rapier world: `bodies` (the links and the ground), `colliders` (the robot's and, in
    /// contact mode, the ground's), `multibody_joints` (the robot and the pin, one multibody;
    /// `impulse_joints` stays empty), gravity `(0, 0, −9.81)` m/s², rapier's default integration
    /// parameters (set `world.integration_parameters.dt` and the solver iterations to taste).
    pub world: PhysicsWorld,
    /// Links by URDF name.
    pub links: BTreeMap<String, LoadedLink>,
    /// Joints by URDF name.
    pub joints: BTreeMap<String, LoadedJoint>,
    /// The drag inducers, in file order.
    pub inducers: Vec<LoadedInducer>,
    /// The base.
    pub base: BaseMode,
    /// Name of the root link (the foot's link).
    pub root_link: String,
    /// The fixed ground body (pin anchor, or carrier of the ground collider).
    pub ground: RigidBodyHandle,
    /// The ground collider (contact mode).
    pub ground_collider: Option<ColliderHandle>,
    /// The pin between ground and root (pinned mode).
    pub pin: Option<MultibodyJointHandle>,
    /// The checked description it was built from (f64 inertials, inducers, joint data).
    pub document: UrdfDocument,
}

/// Reads a URDF file and loads it (see [`load_str`]).
pub fn load_file(path: impl AsRef<Path>, options: &LoadOptions) -> Result<LoadedRobot, UrdfError> {
    let path = path.as_ref();
    let xml = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
        path: path.display().to_string(),
        source,
    })?;
    load_str(&xml, &path.display().to_string(), options)
}

/// rapier mass properties from a centre of mass (m, body frame), a mass (kg) and an inertia
/// tensor about the centre of mass (kg·m², body axes), diagonalised in f64.
///
/// Not `MassProperties::with_inertia_matrix`: in rapier 0.36 it diagonalises with glamx 0.3,
/// whose eigenvector step treats any matrix whose `(I − λ)` cross products fall below an absolute
/// `1e-20` as a multiple of the identity. Gram-scale inertias (1e-6 kg·m²) do, so the principal
/// moments come back sorted but the principal frame stays put: the thin upright leg's
/// `diag(5.5e-7, 5.5e-7, 2e-9)` became `2e-9` about `x` (roll) and `5.5e-7` about `z` (yaw).
/// Test `urdf::tests::link_inertia_keeps_its_axes`. Use it to build gram-scale bodies by hand;
/// the loader does not yet (see `urdf/README.md`, "Known problems").
pub fn mass_properties(
    com: &nalgebra::Vector3<f64>,
    mass_kg: f64,
    inertia_kg_m2: &nalgebra::Matrix3<f64>,
) -> rapier3d::prelude::MassProperties {
    let sym = (inertia_kg_m2 + inertia_kg_m2.transpose()) * 0.5;
    let eigen = nalgebra::SymmetricEigen::new(sym);
    let mut axes = eigen.eigenvectors;
    let mut moments = eigen.eigenvalues;
    if axes.determinant() < 0.0 {
        axes.swap_columns(1, 2);
        moments.swap_rows(1, 2);
    }
    let rotation = nalgebra::UnitQuaternion::from_matrix(&axes);
    let q = rotation.quaternion();
    rapier3d::prelude::MassProperties::with_principal_inertia_frame(
        Vector::new(com.x as Real, com.y as Real, com.z as Real),
        mass_kg as Real,
        Vector::new(
            moments.x.max(0.0) as Real,
            moments.y.max(0.0) as Real,
            moments.z.max(0.0) as Real,
        ),
        Rotation::from_xyzw(q.i as Real, q.j as Real, q.k as Real, q.w as Real).normalize(),
    )
}

/// Converts an f64 isometry to rapier's pose.
pub fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation;
    Pose::from_parts(
        Vector::new(t.x as Real, t.y as Real, t.z as Real),
        Rotation::from_xyzw(q.i as Real, q.j as Real, q.k as Real, q.w as Real).normalize(),
    )
}

fn check_options(o: &LoadOptions) -> Result<(), UrdfError> {
    let bad = |option, value, expected| {
        Err(UrdfError::Option {
            option,
            value,
            expected,
        })
    };
    if !o.initial_pitch_rad.is_finite() {
        return bad(
            "initial_pitch_rad",
            o.initial_pitch_rad,
            "a finite angle, rad",
        );
    }
    if !(o.friction.is_finite() && o.friction >= 0.0) {
        return bad("friction", o.friction, "a finite coefficient >= 0");
    }
    if !(o.ground_half_extent_m.is_finite() && o.ground_half_extent_m > 0.0) {
        return bad(
            "ground_half_extent_m",
            o.ground_half_extent_m,
            "a finite size > 0 m",
        );
    }
    Ok(())
}

/// Loads a URDF given as text; `file` labels errors. Checks it first (see [`UrdfDocument::parse`]),
/// so bad input returns an error and never reaches a panic in urdf-rs or rapier3d-urdf.
pub fn load_str(xml: &str, file: &str, options: &LoadOptions) -> Result<LoadedRobot, UrdfError> {
    check_options(options)?;
    let document = UrdfDocument::parse(xml, file)?;
    let urdf_options = UrdfLoaderOptions {
        // One body per link, so every name (and every inducer) has a body.
        squeeze_empty_fixed_links: false,
        collider_blueprint: ColliderBuilder::default()
            .density(0.0)
            .friction(options.friction as Real),
        ..Default::default()
    };
    let (urdf, robot) =
        UrdfRobot::from_str(xml, urdf_options, Path::new(".")).map_err(|e| UrdfError::UrdfRs {
            file: file.to_string(),
            message: format!("{e:#}"),
        })?;
    let link_names: Vec<String> = urdf
        .links
        .iter()
        .map(|l| robot.links[l.urdf_link_index].name.clone())
        .collect();
    let joint_names: Vec<String> = urdf
        .joints
        .iter()
        .map(|j| robot.joints[j.urdf_joint_index].name.clone())
        .collect();

    let mut bodies = rapier3d::prelude::RigidBodySet::new();
    let mut colliders = rapier3d::prelude::ColliderSet::new();
    let mut multibody_joints = rapier3d::prelude::MultibodyJointSet::new();
    let handles = urdf.insert_using_multibody_joints(
        &mut bodies,
        &mut colliders,
        &mut multibody_joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let links: BTreeMap<String, LoadedLink> = link_names
        .iter()
        .zip(&handles.links)
        .map(|(name, h)| {
            let l = LoadedLink {
                body: h.body,
                colliders: h.colliders.iter().map(|c| c.handle).collect(),
            };
            (name.clone(), l)
        })
        .collect();
    let mut joints = BTreeMap::new();
    for (name, h) in joint_names.iter().zip(&handles.joints) {
        let Some(desc) = document.joints.iter().find(|j| &j.name == name) else {
            continue;
        };
        joints.insert(
            name.clone(),
            LoadedJoint {
                handle: h.joint,
                kind: desc.kind,
                parent: h.link1,
                child: h.link2,
                damping: desc.damping,
                friction: desc.friction,
                effort_limit: desc.effort_limit,
                velocity_limit: desc.velocity_limit,
            },
        );
    }
    let root_link = match document.root_link() {
        Some(l) => l.name.clone(),
        None => {
            return Err(UrdfError::Tree {
                file: file.to_string(),
                message: "no root link".into(),
            })
        }
    };
    let root_body = links[&root_link].body;

    let ground = bodies.insert(RigidBodyBuilder::fixed());
    let (mut pin, mut ground_collider) = (None, None);
    let pitch = options.initial_pitch_rad as Real;
    match options.base {
        BaseMode::Pinned => {
            let joint = RevoluteJointBuilder::new(Vector::Y).contacts_enabled(false);
            pin = multibody_joints.insert(ground, root_body, joint, true);
            if pin.is_none() {
                return Err(UrdfError::Base {
                    file: file.to_string(),
                    message: format!("rapier refused the pin joint on the root link `{root_link}`"),
                });
            }
        }
        BaseMode::Contact => {
            let tilt = Pose::rotation(Vector::Y * pitch);
            bodies[root_body].set_position(tilt, true);
        }
    }
    // Mass properties from the URDF inertials now (rapier would do it at the first step), as
    // forward kinematics reads the centres of mass. (rapier3d-urdf builds them with
    // `MassProperties::with_inertia_matrix`, which permutes the leg's roll and yaw moments: see
    // [`mass_properties`]. Loading them unpermuted makes the standing robot diverge with a fast
    // tail — an open problem, noted in `urdf/README.md`.)
    for l in links.values() {
        if let Some(rb) = bodies.get_mut(l.body) {
            rb.recompute_mass_properties_from_colliders(&colliders);
        }
    }
    let multibody_of_root = multibody_joints
        .rigid_body_link(root_body)
        .map(|l| l.multibody);
    if let Some(index) = multibody_of_root {
        if let Some(mb) = multibody_joints.get_multibody_mut(index) {
            // Poses from the joints and the root pose, then the dropped <dynamics>, then the pin angle.
            mb.forward_kinematics(&bodies, true);
            let mut ndof_of_link = vec![(0usize, 0usize); mb.num_links()];
            for (i, link) in mb.links().enumerate() {
                ndof_of_link[i] = (link.assembly_id(), link.joint().ndofs());
            }
            // rapier gives every new angular degree of freedom a damping of 0.1 N·m·s/rad; the
            // URDF (default 0) is the truth here, as in the planar model.
            mb.damping_mut().fill(0.0);
            for j in joints.values() {
                if let Some(id) = link_index(&mb_link_ids(mb), j.child) {
                    let (start, n) = ndof_of_link[id];
                    for k in start..start + n {
                        mb.damping_mut()[k] = j.damping as Real;
                        mb.frictions_mut()[k] = j.friction as Real;
                    }
                }
            }
            if options.base == BaseMode::Pinned {
                if let Some(id) = link_index(&mb_link_ids(mb), root_body) {
                    let mut disp = vec![0.0; mb.ndofs()];
                    disp[ndof_of_link[id].0] = pitch;
                    mb.apply_displacements(&disp);
                }
            }
            mb.forward_kinematics(&bodies, false);
            mb.update_rigid_bodies(&mut bodies, true);
        }
    }
    if options.base == BaseMode::Contact {
        let mut min_z = Real::INFINITY;
        for l in links.values() {
            for &c in &l.colliders {
                let co = &colliders[c];
                let pose = bodies[l.body].position()
                    * co.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
                min_z = min_z.min(co.shape().compute_aabb(&pose).mins.z);
            }
        }
        if !min_z.is_finite() {
            return Err(UrdfError::Base {
                file: file.to_string(),
                message: "contact mode needs a <collision> shape to stand on".into(),
            });
        }
        let h = options.ground_half_extent_m as Real;
        let ground_shape = ColliderBuilder::cuboid(h, h, 0.05)
            .translation(Vector::new(0.0, 0.0, min_z - 0.05))
            .friction(options.friction as Real);
        ground_collider = Some(colliders.insert_with_parent(ground_shape, ground, &mut bodies));
    }

    // A body carrying inducers may spin fast (a tail at 355 rad/s turns 5.9 rad in a 1/60 s
    // step): lift rapier's default cap of π/4 rad per step on those bodies.
    for d in &document.inducers {
        bodies[links[&d.link].body].set_allow_fast_rotation(true);
    }
    let inducers: Vec<LoadedInducer> = document
        .inducers
        .iter()
        .map(|d| LoadedInducer {
            name: d.name.clone(),
            link: d.link.clone(),
            body: links[&d.link].body,
            frame_local: to_pose(&d.origin.isometry()),
            inducer: d.inducer,
        })
        .collect();
    Ok(LoadedRobot {
        world: PhysicsWorld {
            gravity: Vector::new(0.0, 0.0, -GRAVITY_M_S2 as Real),
            bodies,
            colliders,
            multibody_joints,
            ..Default::default()
        },
        links,
        joints,
        inducers,
        base: options.base,
        root_link,
        ground,
        ground_collider,
        pin,
        document,
    })
}

fn mb_link_ids(mb: &rapier3d::dynamics::Multibody) -> Vec<RigidBodyHandle> {
    mb.links().map(|l| l.rigid_body_handle()).collect()
}

fn link_index(ids: &[RigidBodyHandle], body: RigidBodyHandle) -> Option<usize> {
    ids.iter().position(|&b| b == body)
}

impl LoadedRobot {
    /// The rigid body of a link.
    pub fn body(&self, link: &str) -> Option<RigidBodyHandle> {
        self.links.get(link).map(|l| l.body)
    }

    /// The root's pitch about the world `y` axis from upright, rad (`θ1 − π` of the planar
    /// model): the angle of the root link's `z` axis from the world `z` axis in the x–z plane.
    pub fn root_pitch_rad(&self) -> f64 {
        let rb = &self.world.bodies[self.links[&self.root_link].body];
        let z = rb.position().rotation * Vector::Z;
        (z.x as f64).atan2(z.z as f64)
    }

    /// The planar model's `θ1` (rad from hanging; upright is `π`) of the current pose.
    pub fn planar_theta1(&self) -> f64 {
        std::f64::consts::PI + self.root_pitch_rad()
    }

    /// World pose of an inducer's frame.
    pub fn inducer_pose_world(&self, inducer: &LoadedInducer) -> Pose {
        self.world.bodies[inducer.body].position() * inducer.frame_local
    }
}

impl LoadedRobot {
    /// The planar model of the loaded URDF (see [`super::planar_from_urdf`]).
    pub fn planar(&self, air: crate::aero::Air) -> Result<super::PlanarFromUrdf, UrdfError> {
        super::planar_from_urdf(&self.document, air)
    }
}
