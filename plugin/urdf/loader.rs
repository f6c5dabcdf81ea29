//! A URDF into rapier: one body per group of links joined by fixed joints (or per link), true
//! mass properties, colliders (primitives and mesh hulls), multibody joints with limits and
//! `<dynamics>`, the base (a pin, a ground, or bolted down), and the inducers resolved to bodies.
//!
//! The load runs in stages over one [`KinematicTree`](crate::urdf::KinematicTree) of the checked document, computed once:
//!
//! | stage | file | result |
//! | --- | --- | --- |
//! | check the options | `loader/options.rs` | |
//! | plan: the root, the links parents first, the groups of fused links | `loader/plan.rs` | [`plan::Plan`] |
//! | bound the multibody: degrees of freedom and dense-matrix bytes | `loader/size.rs` | |
//! | bodies: one per group, true mass properties, with its colliders | `loader/bodies.rs`, `loader/colliders.rs` | [`bodies::Bodies`] |
//! | joints: multibody joints between the bodies | `loader/joints.rs` | [`LoadedJoint`]s |
//! | base: ground, pin or ground collider; initial pose and `<dynamics>` | `loader/base.rs` | [`base::Base`] |
//! | inducers on their bodies | `loader/inducers.rs` | [`LoadedInducer`]s |
//! | report: links, bodies, the world | `loader/report.rs` | [`LoadedRobot`] |

use std::path::Path;

use crate::urdf::document::UrdfDocument;
use crate::urdf::error::UrdfError;
use crate::urdf::links::Geometry;
use crate::urdf::mesh;

mod base;
mod bodies;
mod colliders;
mod convert;
mod inducers;
mod joints;
mod options;
mod plan;
mod report;
mod robot;
mod size;

pub use colliders::collision_shapes;
#[cfg(test)]
pub(crate) use convert::mass_properties;
pub use options::{BaseMode, InertiaCheck, LoadOptions, GRAVITY_M_S2};
pub use robot::{LoadedBody, LoadedInducer, LoadedJoint, LoadedLink, LoadedRobot};
pub use size::{multibody_bytes, MAX_MULTIBODY_BYTES, MAX_MULTIBODY_DOFS};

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
            Some(Geometry::Mesh { filename, .. }) => mesh::resolve(filename, dir).ok(),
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
    options::check(options)?;
    let document = UrdfDocument::parse(xml, file)?;
    build(document, dir, options)
}

/// Loads a checked document (parsed by [`UrdfDocument::parse`], perhaps edited: a joint made
/// `fixed`, an inertial changed) with mesh paths resolved from `dir`.
pub fn load_document_in(
    document: UrdfDocument,
    dir: &Path,
    options: &LoadOptions,
) -> Result<LoadedRobot, UrdfError> {
    options::check(options)?;
    build(document, dir, options)
}

/// The stages of a load, in order, over the document's one tree.
fn build(
    document: UrdfDocument,
    dir: &Path,
    options: &LoadOptions,
) -> Result<LoadedRobot, UrdfError> {
    let tree = document.tree();
    let file = document.file.as_str();
    let mut plan = plan::plan(&document, &tree, options)?;
    size::check(file, &tree, &plan, options)?;
    let mut warnings = document.warnings.clone();
    let mut sets = bodies::insert(&document, &tree, &mut plan, dir, options, &mut warnings)?;
    let mut multibody_joints = rapier3d::prelude::MultibodyJointSet::new();
    let body_of_group = &sets.body_of_group;
    let joints = joints::insert(&tree, &plan, body_of_group, &mut multibody_joints)?;
    let links = report::links(&document, &plan, &sets);
    let bodies = report::bodies(&document, &plan, &sets);
    let root_link = document.links[plan.root].name.clone();
    let (mj, js) = (&mut multibody_joints, &joints);
    let base = base::insert(file, &root_link, &plan, options, &mut sets, mj, js)?;
    let inducers = inducers::resolve(&document.inducers, &links);
    let bodies::Bodies {
        bodies: body_set,
        colliders,
        masses,
        ..
    } = sets;
    let mut robot = LoadedRobot {
        world: report::world(body_set, colliders, multibody_joints, options),
        links,
        bodies,
        joints,
        inducers,
        base: options.base,
        root_link,
        ground: base.ground,
        ground_collider: base.ground_collider,
        pin: base.pin,
        masses,
        warnings,
        document,
    };
    if let Some(ratio) = options.inertia_floor {
        floor_inertias(&mut robot, ratio)?;
    }
    Ok(robot)
}

/// Hands rapier a floor of `ratio` of each multibody link's largest principal moment
/// ([`LoadOptions::inertia_floor`]) and names the bodies it raised in the warnings.
fn floor_inertias(robot: &mut LoadedRobot, ratio: f64) -> Result<(), UrdfError> {
    let floors = crate::rapier::multibody_rod::floor_multibody_inertias(&mut robot.world, ratio)
        .map_err(|source| UrdfError::Inertia {
            file: robot.document.file.clone(),
            group: "(inertia floor)".into(),
            source,
        })?;
    if floors.is_empty() {
        return Ok(());
    }
    let names: Vec<String> = floors
        .iter()
        .map(|f| {
            let name = robot
                .bodies
                .iter()
                .find(|b| b.body == f.body)
                .map_or("?", |b| b.name.as_str());
            format!("{name} (+{:.2e} kg m^2)", f.added_kg_m2())
        })
        .collect();
    robot.warnings.push(format!(
        "rapier is given a floor of {ratio} of the largest principal moment on {} thin \
         link(s), as its multibody blows up on thin rods (the masses keep the file's): {}",
        floors.len(),
        names.join(", ")
    ));
    Ok(())
}
