//! A URDF into rapier: one body per group of links joined by fixed joints (or per link), true
//! mass properties, colliders (primitives and mesh hulls), multibody joints with limits and
//! `<dynamics>`, the base (a pin, a ground, or bolted down), and the inducers resolved to bodies.

use crate::check::require;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use nalgebra::Isometry3;
use rapier3d::math::{Pose, Real, Rotation, Vector};
use rapier3d::prelude::{
    ColliderBuilder, ColliderHandle, ColliderSet, GenericJoint, GenericJointBuilder, JointAxesMask,
    JointAxis, MultibodyJointHandle, MultibodyJointSet, PhysicsWorld, RevoluteJointBuilder,
    RigidBodyBuilder, RigidBodyHandle, RigidBodySet, SharedShape,
};

use super::document::UrdfDocument;
use super::error::UrdfError;
use super::joints::{JointDesc, JointKind};
use super::links::{CollisionDesc, Geometry};
use super::mesh;
use crate::aero::Inducer;
use crate::rapier::{BodyMassProperties, ContactSettings, TrueMassProperties};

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

/// Options of [`load_str`] and [`load_file`], with `..Default::default()`.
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
    /// Friction coefficient of the robot's colliders and of the ground. Default 1.0.
    pub friction: f64,
    /// Half size of the ground box (contact mode), m. Default 1.0.
    pub ground_half_extent_m: f64,
    /// Fuse links joined by `fixed` joints into one rigid body (as MuJoCo's `fusestatic` and
    /// PyBullet's `URDF_MERGE_FIXED_LINKS`): each fixed link costs rapier a multibody link
    /// (about 1.5 µs per step) otherwise. Every link stays addressable by name
    /// ([`LoadedLink::pose_in_body`]). Default `true`.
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
}

/// How the loader treats a physically impossible `<inertial>` (see [`LoadOptions::inertia_check`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InertiaCheck {
    /// Refuse it: [`UrdfError::ImplausibleInertia`].
    #[default]
    Strict,
    /// Load it as given, with a warning in [`LoadedRobot::warnings`] (negative principal moments
    /// are clamped to 0). Some published robot descriptions need this: their tensors were
    /// typed by hand or rounded.
    Warn,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            base: BaseMode::Pinned,
            initial_pitch_rad: 0.0,
            initial_roll_rad: 0.0,
            friction: 1.0,
            ground_half_extent_m: 1.0,
            fuse_fixed_links: true,
            inertia_check: InertiaCheck::Strict,
            contact: ContactSettings::EXACT,
            foot_apart: true,
        }
    }
}

/// A link in rapier.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedLink {
    /// Its rigid body: its own, or the body of the group of links fixed together it belongs to.
    pub body: RigidBodyHandle,
    /// The link frame in the body frame. A body's frame is at its centre of mass, with the axes
    /// of its first link (so this is a translation for that link).
    pub pose_in_body: Isometry3<f64>,
    /// Colliders built from its `<collision>` elements (on `body`, placed in the body frame).
    pub colliders: Vec<ColliderHandle>,
}

/// A rigid body of the robot: a link and, with [`LoadOptions::fuse_fixed_links`], every link
/// joined to it by fixed joints. Its frame is at its centre of mass, with its first link's axes.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedBody {
    /// The group's root link (the child of the moving joint, or the URDF root).
    pub name: String,
    /// Its links, parents first (the first is `name`).
    pub links: Vec<String>,
    /// The rigid body.
    pub body: RigidBodyHandle,
}

/// A joint in rapier, with the URDF data rapier has no place for.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedJoint {
    /// The multibody joint; `None` for a fixed joint whose links were fused into one body.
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
    /// parameters but for contact recycling, which is off so that the contact lever arms are
    /// exact ([`crate::rapier::contacts`]); set `world.integration_parameters.dt` and the solver
    /// iterations to taste.
    pub world: PhysicsWorld,
    /// Links by URDF name.
    pub links: BTreeMap<String, LoadedLink>,
    /// The rigid bodies, parents first (the root's first).
    pub bodies: Vec<LoadedBody>,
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
    /// The true mass properties of the robot's bodies (call `masses.sync` after attaching
    /// colliders to them; see [`crate::rapier::inertia`]).
    pub masses: TrueMassProperties,
    /// What was left out or taken as given, with file and line: COLLADA meshes, empty
    /// geometries, implausible inertias.
    pub warnings: Vec<String>,
    /// The checked description it was built from (f64 inertials, inducers, joint data).
    pub document: UrdfDocument,
}

/// Reads a URDF file and loads it (see [`load_str`]).
pub fn load_file(path: impl AsRef<Path>, options: &LoadOptions) -> Result<LoadedRobot, UrdfError> {
    let path = path.as_ref();
    let xml =
        crate::files::read_text_bounded(path, crate::files::MAX_URDF_BYTES).map_err(|source| {
            UrdfError::Io {
                path: path.display().to_string(),
                operation: "read",
                source,
            }
        })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    load_str_in(&xml, &path.display().to_string(), dir, options)
}

/// rapier mass properties from a centre of mass (m, body frame), a mass (kg) and an inertia
/// tensor about the centre of mass (kg·m², body axes), diagonalised in f64: see
/// [`BodyMassProperties::to_rapier`] and [`crate::rapier::inertia`] (rapier's own
/// `MassProperties::with_inertia_matrix` permutes gram-scale principal axes).
pub fn mass_properties(
    com: &nalgebra::Vector3<f64>,
    mass_kg: f64,
    inertia_kg_m2: &nalgebra::Matrix3<f64>,
) -> rapier3d::prelude::MassProperties {
    BodyMassProperties {
        mass_kg,
        com_local_m: *com,
        inertia_com_local_kg_m2: *inertia_kg_m2,
    }
    .to_rapier()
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
    let f = o.friction;
    require("friction", f, f >= 0.0, "a finite coefficient >= 0")?;
    let g = o.ground_half_extent_m;
    require("ground_half_extent_m", g, g > 0.0, "a finite size > 0 m")?;
    Ok(())
}

/// Loads a URDF given as text; `file` labels errors, and relative or `package://` mesh paths
/// are resolved from the current directory (use [`load_file`] to resolve them from the file's
/// folder). Checks it first (see [`UrdfDocument::parse`]), so bad input returns an error.
pub fn load_str(xml: &str, file: &str, options: &LoadOptions) -> Result<LoadedRobot, UrdfError> {
    load_str_in(xml, file, Path::new("."), options)
}

/// Where the relative and `package://` mesh paths of the URDF labelled `file` resolve from: the
/// file's folder when `file` is a path to a file (as [`load_file`] and `aerotail inspect` do),
/// the current directory otherwise (a label such as `generated from SCENE`).
pub fn mesh_dir(file: &str) -> std::path::PathBuf {
    let p = Path::new(file);
    match p.parent() {
        Some(d) if p.is_file() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    }
}

/// Every collision mesh file `doc` names, resolved from `dir` as the loader resolves them, in
/// file order (a mesh that does not resolve is left out: loading it is the error). What a
/// result computed from the file depends on, besides the file itself.
pub fn mesh_files(doc: &UrdfDocument, dir: &Path) -> Vec<std::path::PathBuf> {
    doc.links
        .iter()
        .flat_map(|l| &l.collisions)
        .filter_map(|c| match &c.geometry {
            Some(Geometry::Mesh { filename, .. }) => super::mesh::resolve(filename, dir).ok(),
            _ => None,
        })
        .collect()
}

/// [`load_str`] with mesh paths resolved from `dir`.
pub fn load_str_in(
    xml: &str,
    file: &str,
    dir: &Path,
    options: &LoadOptions,
) -> Result<LoadedRobot, UrdfError> {
    check_options(options)?;
    let document = UrdfDocument::parse(xml, file)?;
    build(document, dir, options)
}

/// One rapier body: a link and, when fused, the links fixed to it.
struct Group {
    root: usize,
    links: Vec<usize>,
}

fn build(
    document: UrdfDocument,
    dir: &Path,
    options: &LoadOptions,
) -> Result<LoadedRobot, UrdfError> {
    let file = document.file.clone();
    if options.base != BaseMode::Fixed {
        document.check_movable_root()?;
    }
    let mut warnings = document.warnings.clone();
    let index: HashMap<&str, usize> = document
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let mut parent_joint: Vec<Option<usize>> = vec![None; document.links.len()];
    let mut children: Vec<Vec<usize>> = vec![vec![]; document.links.len()];
    for (k, j) in document.joints.iter().enumerate() {
        parent_joint[index[j.child.as_str()]] = Some(k);
        children[index[j.parent.as_str()]].push(k);
    }
    let root = (0..document.links.len())
        .find(|&i| parent_joint[i].is_none())
        .ok_or_else(|| UrdfError::Tree {
            file: file.clone(),
            message: "no root link".into(),
        })?;
    // Links parents first; each link's group and its pose in the group's body (f64), and its
    // pose relative to the root at zero displacement.
    let mut order = vec![root];
    let mut k = 0;
    while k < order.len() {
        for &j in &children[order[k]] {
            order.push(index[document.joints[j].child.as_str()]);
        }
        k += 1;
    }
    let n = document.links.len();
    let mut group_of = vec![0usize; n];
    let mut in_group = vec![Isometry3::identity(); n];
    let mut in_root = vec![Isometry3::identity(); n];
    let mut groups: Vec<Group> = vec![];
    // In contact mode a massless root link (the foot) stays a body of its own: rapier 0.36
    // loses the foot of a free multibody root whose frame is away from the contact (the monopod
    // fused into one body fell from every contact scene; with its massless foot apart it stands).
    let root_apart = options.foot_apart
        && options.base == BaseMode::Contact
        && document.links[root]
            .inertial
            .is_none_or(|i| i.mass_kg == 0.0 && i.inertia_kg_m2.iter().all(|&x| x == 0.0));
    for &l in &order {
        match parent_joint[l] {
            None => {
                group_of[l] = groups.len();
                groups.push(Group {
                    root: l,
                    links: vec![l],
                });
            }
            Some(j) => {
                let jd = &document.joints[j];
                let p = index[jd.parent.as_str()];
                in_root[l] = in_root[p] * jd.origin.isometry();
                if options.fuse_fixed_links
                    && jd.kind == JointKind::Fixed
                    && !(root_apart && p == root)
                {
                    group_of[l] = group_of[p];
                    in_group[l] = in_group[p] * jd.origin.isometry();
                    groups[group_of[p]].links.push(l);
                } else {
                    group_of[l] = groups.len();
                    groups.push(Group {
                        root: l,
                        links: vec![l],
                    });
                }
            }
        }
    }

    let pitch = options.initial_pitch_rad as Real;
    let base_pose = match options.base {
        BaseMode::Contact => Isometry3::from_parts(
            nalgebra::Translation3::identity(),
            nalgebra::UnitQuaternion::from_euler_angles(
                options.initial_roll_rad,
                options.initial_pitch_rad,
                0.0,
            ),
        ),
        _ => Isometry3::identity(),
    };
    let inducer_links: std::collections::HashSet<&str> =
        document.inducers.iter().map(|d| d.link.as_str()).collect();

    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut multibody_joints = MultibodyJointSet::new();
    let mut masses = TrueMassProperties::default();
    let mut body_of_group = Vec::with_capacity(groups.len());
    let mut link_colliders: Vec<Vec<ColliderHandle>> = vec![vec![]; n];
    for (g, group) in groups.iter().enumerate() {
        let fixed = g == 0 && options.base == BaseMode::Fixed;
        // The group's own mass distribution in its first link's frame.
        let mut own = BodyMassProperties::ZERO;
        for &l in &group.links {
            let link = &document.links[l];
            if let Some(i) = &link.inertial {
                let mp = i.mass_properties();
                if let Err(e) = mp.validate() {
                    if options.inertia_check == InertiaCheck::Strict {
                        return Err(i.check_plausible(&link.at.file, &link.name).unwrap_err());
                    }
                    warnings.push(format!(
                        "{}: link `{}`: implausible <inertial> ({e}); used as given (negative principal moments are clamped to 0)",
                        link.at, link.name
                    ));
                }
                own = own.add(&mp.transformed(&in_group[l]));
            }
        }
        if own.mass_kg > 0.0 && own.inertia_com_local_kg_m2.norm() == 0.0 && !fixed {
            warnings.push(format!(
                "link group `{}`: mass {} kg with a zero inertia tensor: rapier will not rotate it",
                document.links[group.root].name, own.mass_kg
            ));
        }
        // The body frame sits at the group's centre of mass, with its first link's axes: rapier
        // 0.36 mishandles contacts on a free multibody root whose centre of mass is away from
        // its frame origin (a 5° fall on the ground slid the foot 1 cm in 0.2 s).
        let shift = if own.mass_kg > 0.0 {
            Isometry3::translation(own.com_local_m.x, own.com_local_m.y, own.com_local_m.z)
        } else {
            Isometry3::identity()
        };
        let unshift = shift.inverse();
        own = own.transformed(&unshift);
        for &l in &group.links {
            in_group[l] = unshift * in_group[l];
        }
        let pose = to_pose(&(base_pose * in_root[group.root] * shift));
        let builder = if fixed {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        };
        let fast = group
            .links
            .iter()
            .any(|&l| inducer_links.contains(document.links[l].name.as_str()));
        // A body carrying inducers may spin fast (a tail at 355 rad/s turns 5.9 rad in a
        // 1/60 s step): lift rapier's default cap of π/4 rad per step on it.
        let body = bodies.insert(builder.pose(pose).allow_fast_rotation(fast));
        body_of_group.push(body);
        for &l in &group.links {
            let link = &document.links[l];
            for c in &link.collisions {
                for (shape, local) in collision_shapes(c, &link.name, dir, &mut warnings)? {
                    let co = ColliderBuilder::new(shape)
                        .position(to_pose(&(in_group[l] * c.origin.isometry())) * local)
                        .density(0.0)
                        .friction(options.friction as Real);
                    link_colliders[l].push(colliders.insert_with_parent(co, body, &mut bodies));
                }
            }
        }
        masses
            .set(&mut bodies, &mut colliders, body, own)
            .map_err(|source| UrdfError::Inertia {
                file: file.clone(),
                group: document.links[group.root].name.clone(),
                source,
            })?;
    }

    // Joints between groups, parents first; fused fixed joints get none.
    let mut joints = BTreeMap::new();
    for &l in &order {
        let Some(j) = parent_joint[l] else { continue };
        let jd = &document.joints[j];
        let p = index[jd.parent.as_str()];
        let (parent, child) = (body_of_group[group_of[p]], body_of_group[group_of[l]]);
        let fused = group_of[p] == group_of[l];
        let handle = if fused {
            None
        } else {
            let joint = urdf_joint(jd, &in_group[p], &in_group[l]);
            multibody_joints.insert(parent, child, joint, true)
        };
        if !fused && handle.is_none() {
            return Err(UrdfError::Tree {
                file: file.clone(),
                message: format!("rapier refused the multibody joint `{}`", jd.name),
            });
        }
        joints.insert(
            jd.name.clone(),
            LoadedJoint {
                handle,
                kind: jd.kind,
                parent,
                child,
                damping: jd.damping,
                friction: jd.friction,
                effort_limit: jd.effort_limit,
                velocity_limit: jd.velocity_limit,
            },
        );
    }
    let links: BTreeMap<String, LoadedLink> = (0..n)
        .map(|l| {
            (
                document.links[l].name.clone(),
                LoadedLink {
                    body: body_of_group[group_of[l]],
                    pose_in_body: in_group[l],
                    colliders: link_colliders[l].clone(),
                },
            )
        })
        .collect();
    let loaded_groups: Vec<LoadedBody> = groups
        .iter()
        .zip(&body_of_group)
        .map(|(g, &body)| LoadedBody {
            name: document.links[g.root].name.clone(),
            links: g
                .links
                .iter()
                .map(|&l| document.links[l].name.clone())
                .collect(),
            body,
        })
        .collect();
    let root_link = document.links[root].name.clone();
    let root_body = body_of_group[0];

    let ground = bodies.insert(RigidBodyBuilder::fixed());
    let (mut pin, mut ground_collider) = (None, None);
    if options.base == BaseMode::Pinned {
        // About world y through the root link's origin (the foot).
        let foot = to_pose(&in_group[root]).translation;
        let joint = RevoluteJointBuilder::new(Vector::Y)
            .local_anchor2(foot)
            .contacts_enabled(false);
        pin = multibody_joints.insert(ground, root_body, joint, true);
        if pin.is_none() {
            return Err(UrdfError::Base {
                file: file.clone(),
                message: format!("rapier refused the pin joint on the root link `{root_link}`"),
            });
        }
    }
    // Forward kinematics reads the centres of mass: make them current (rapier would at its
    // first step; the values are the true ones either way, see `rapier::inertia`).
    for &b in &body_of_group {
        if let Some(rb) = bodies.get_mut(b) {
            rb.recompute_mass_properties_from_colliders(&colliders);
        }
    }
    let mut multibodies: Vec<_> = body_of_group
        .iter()
        .chain(std::iter::once(&ground))
        .filter_map(|&b| multibody_joints.rigid_body_link(b).map(|l| l.multibody))
        .collect();
    multibodies.sort_unstable_by_key(|m| m.0.into_raw_parts());
    multibodies.dedup();
    for index in multibodies {
        let Some(mb) = multibody_joints.get_multibody_mut(index) else {
            continue;
        };
        mb.set_self_contacts_enabled(false);
        // Poses from the joints and the root pose, then the <dynamics>, then the pin angle.
        mb.forward_kinematics(&bodies, true);
        let ids: HashMap<RigidBodyHandle, usize> = mb
            .links()
            .enumerate()
            .map(|(i, l)| (l.rigid_body_handle(), i))
            .collect();
        let ndof_of_link: Vec<(usize, usize)> = mb
            .links()
            .map(|link| (link.assembly_id(), link.joint().ndofs()))
            .collect();
        // rapier gives every new angular degree of freedom a damping of 0.1 N·m·s/rad; the
        // URDF's <dynamics> (default 0) is the truth here, as in the planar model.
        mb.damping_mut().fill(0.0);
        for j in joints.values().filter(|j| j.handle.is_some()) {
            if let Some(&id) = ids.get(&j.child) {
                let (start, n) = ndof_of_link[id];
                for k in start..start + n {
                    mb.damping_mut()[k] = j.damping as Real;
                    mb.frictions_mut()[k] = j.friction as Real;
                }
            }
        }
        if options.base == BaseMode::Pinned {
            if let Some(&id) = ids.get(&root_body) {
                let mut disp = vec![0.0; mb.ndofs()];
                disp[ndof_of_link[id].0] = pitch;
                mb.apply_displacements(&disp);
            }
        }
        mb.forward_kinematics(&bodies, false);
        mb.update_rigid_bodies(&mut bodies, true);
    }
    if options.base == BaseMode::Contact {
        let mut min_z = Real::INFINITY;
        for &b in &body_of_group {
            for &c in bodies[b].colliders() {
                // The body's current pose (colliders' world poses update at the next step).
                let co = &colliders[c];
                let pose = bodies[b].position()
                    * co.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
                min_z = min_z.min(lowest_z(co.shared_shape(), &pose));
            }
        }
        if !min_z.is_finite() {
            return Err(UrdfError::Base {
                file: file.clone(),
                message: "contact mode needs a <collision> shape to stand on".into(),
            });
        }
        let h = options.ground_half_extent_m as Real;
        let ground_shape = ColliderBuilder::cuboid(h, h, 0.05)
            .translation(Vector::new(0.0, 0.0, min_z - 0.05))
            .friction(options.friction as Real);
        ground_collider = Some(colliders.insert_with_parent(ground_shape, ground, &mut bodies));
    }

    let inducers: Vec<LoadedInducer> = document
        .inducers
        .iter()
        .map(|d| {
            let l = &links[&d.link];
            LoadedInducer {
                name: d.name.clone(),
                link: d.link.clone(),
                body: l.body,
                frame_local: to_pose(&(l.pose_in_body * d.origin.isometry())),
                inducer: d.inducer,
            }
        })
        .collect();
    let mut world = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -GRAVITY_M_S2 as Real),
        bodies,
        colliders,
        multibody_joints,
        ..Default::default()
    };
    // A robot on a small foot needs its contact lever arms exact: see `crate::rapier::contacts`.
    options.contact.apply(&mut world.integration_parameters);
    Ok(LoadedRobot {
        world,
        links,
        bodies: loaded_groups,
        joints,
        inducers,
        base: options.base,
        root_link,
        ground,
        ground_collider,
        pin,
        masses,
        warnings,
        document,
    })
}

/// The lowest world `z` of a collider's shape (per part for a compound, whose own box is loose).
fn lowest_z(shape: &SharedShape, pose: &Pose) -> Real {
    match shape.as_compound() {
        Some(c) => c
            .shapes()
            .iter()
            .map(|(p, s)| s.compute_aabb(&(*pose * *p)).mins.z)
            .fold(Real::INFINITY, Real::min),
        None => shape.compute_aabb(pose).mins.z,
    }
}

/// The rapier shapes of a `<collision>`, each with its pose in the collision frame.
pub(crate) fn collision_shapes(
    c: &CollisionDesc,
    link: &str,
    dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<(SharedShape, Pose)>, UrdfError> {
    let r = |x: f64| x as Real;
    Ok(match &c.geometry {
        None => {
            warnings.push(format!(
                "{}: link `{link}`: <collision> without a geometry is left out",
                c.at
            ));
            vec![]
        }
        Some(Geometry::Box { size }) => {
            if size.contains(&0.0) {
                warnings.push(format!(
                    "{}: link `{link}`: a box with a zero size is left out",
                    c.at
                ));
                return Ok(vec![]);
            }
            vec![(
                SharedShape::cuboid(r(size[0] / 2.0), r(size[1] / 2.0), r(size[2] / 2.0)),
                Pose::IDENTITY,
            )]
        }
        // URDF cylinders and capsules run along z; rapier's along y.
        Some(Geometry::Cylinder { radius, length }) => vec![(
            SharedShape::cylinder(r(length / 2.0), r(*radius)),
            Pose::rotation(Vector::X * std::f32::consts::FRAC_PI_2),
        )],
        Some(Geometry::Capsule { radius, length }) => vec![(
            SharedShape::capsule_z(r(length / 2.0), r(*radius)),
            Pose::IDENTITY,
        )],
        Some(Geometry::Sphere { radius }) => vec![(SharedShape::ball(r(*radius)), Pose::IDENTITY)],
        Some(Geometry::Mesh { filename, scale }) => {
            let err = |message: String| UrdfError::Mesh {
                at: c.at.clone(),
                link: link.to_string(),
                filename: filename.clone(),
                message,
            };
            let path = mesh::resolve(filename, dir).map_err(err)?;
            match mesh::load(&path, *scale).map_err(err)? {
                mesh::MeshShapes::Hulls(h) => h.into_iter().map(|s| (s, Pose::IDENTITY)).collect(),
                mesh::MeshShapes::Skipped(w) => {
                    warnings.push(format!("{}: link `{link}`: {w}", c.at));
                    vec![]
                }
            }
        }
    })
}

/// The rapier multibody joint of a URDF joint whose parent and child links sit at
/// `parent_in_body` and `child_in_body` in their bodies. Both joint frames share one basis whose `x`
/// is the URDF axis, so the joint is satisfied at zero displacement.
fn urdf_joint(
    j: &JointDesc,
    parent_in_body: &Isometry3<f64>,
    child_in_body: &Isometry3<f64>,
) -> GenericJoint {
    let mask = match j.kind {
        JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
        JointKind::Revolute | JointKind::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
        JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
        JointKind::Floating => JointAxesMask::empty(),
        // Motion in the plane normal to the axis: two translations and the turn about the axis.
        JointKind::Planar => JointAxesMask::LIN_X | JointAxesMask::ANG_Y | JointAxesMask::ANG_Z,
        JointKind::Spherical => JointAxesMask::LOCKED_SPHERICAL_AXES,
    };
    let axis =
        Vector::new(j.axis[0] as Real, j.axis[1] as Real, j.axis[2] as Real).normalize_or_zero();
    let basis = if axis == Vector::ZERO {
        Pose::IDENTITY
    } else {
        Pose::from_rotation(GenericJoint::complete_ang_frame(axis))
    };
    let mut b = GenericJointBuilder::new(mask)
        .local_frame1(to_pose(&(parent_in_body * j.origin.isometry())) * basis)
        .local_frame2(to_pose(child_in_body) * basis)
        .contacts_enabled(false);
    if let Some([lo, hi]) = j.position_limits {
        let axis = if j.kind == JointKind::Prismatic {
            JointAxis::LinX
        } else {
            JointAxis::AngX
        };
        b = b.limits(axis, [lo as Real, hi as Real]);
    }
    b.build()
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

    /// World pose of a link's frame (f64 from rapier's f32 body pose).
    pub fn link_pose_world(&self, link: &str) -> Option<Isometry3<f64>> {
        let l = self.links.get(link)?;
        let rb = self.world.bodies.get(l.body)?;
        Some(crate::rapier::inertia::isometry_of(rb.position()) * l.pose_in_body)
    }

    /// World pose of an inducer's frame.
    pub fn inducer_pose_world(&self, inducer: &LoadedInducer) -> Pose {
        self.world.bodies[inducer.body].position() * inducer.frame_local
    }
}
