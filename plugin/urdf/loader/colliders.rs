//! The colliders of a link's `<collision>`s: primitives and mesh hulls, massless (the body's
//! mass properties are the URDF's), and the lowest point of a shape (where the ground goes).

use std::path::Path;

use nalgebra::Isometry3;
use rapier3d::math::{Pose, Real, Vector};
use rapier3d::prelude::{ColliderBuilder, SharedShape};

use super::convert::to_pose;
use crate::urdf::error::UrdfError;
use crate::urdf::links::{CollisionDesc, Geometry, LinkDesc};
use crate::urdf::mesh;

/// The colliders of `link`'s `<collision>`s, in file order, the link at `in_body` in its
/// body's frame, massless, with friction `friction`.
pub(super) fn of_link(
    link: &LinkDesc,
    in_body: &Isometry3<f64>,
    dir: &Path,
    friction: f64,
    warnings: &mut Vec<String>,
) -> Result<Vec<ColliderBuilder>, UrdfError> {
    let mut out = vec![];
    for c in &link.collisions {
        for (shape, local) in collision_shapes(c, &link.name, dir, warnings)? {
            out.push(
                ColliderBuilder::new(shape)
                    .position(to_pose(&(in_body * c.origin.isometry())) * local)
                    .density(0.0)
                    .friction(friction as Real),
            );
        }
    }
    Ok(out)
}

/// The lowest world `z` of a collider's shape (per part for a compound, whose own box is loose).
pub(super) fn lowest_z(shape: &SharedShape, pose: &Pose) -> Real {
    match shape.as_compound() {
        Some(c) => c
            .shapes()
            .iter()
            .map(|(p, s)| s.compute_aabb(&(*pose * *p)).mins.z)
            .fold(Real::INFINITY, Real::min),
        None => shape.compute_aabb(pose).mins.z,
    }
}

/// The rapier shapes of a `<collision>`, each with its pose in the collision frame (meshes
/// read from `dir`); what the loader attaches, for engines that build their own colliders.
pub fn collision_shapes(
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
