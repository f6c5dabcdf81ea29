//! f64 to rapier: poses and mass properties.

use nalgebra::Isometry3;
use rapier3d::math::{Pose, Real, Rotation, Vector};

#[cfg(test)]
use crate::rapier::BodyMassProperties;

/// rapier mass properties from a centre of mass (m, body frame), a mass (kg) and an inertia
/// tensor about the centre of mass (kg·m², body axes), diagonalised in f64: see
/// [`BodyMassProperties::to_rapier`] and [`crate::rapier::inertia`] (rapier's own
/// `MassProperties::with_inertia_matrix` permutes gram-scale principal axes).
#[cfg(test)]
pub(crate) fn mass_properties(
    com: &nalgebra::Vector3<f64>,
    mass_kg: f64,
    inertia_kg_m2: &nalgebra::Matrix3<f64>,
) -> rapier3d::prelude::MassProperties {
    BodyMassProperties::of_na(mass_kg, *com, *inertia_kg_m2).to_rapier()
}

/// Converts an f64 isometry (the loader's kinematics) to rapier's pose.
pub(crate) fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation;
    Pose::from_parts(
        Vector::new(t.x as Real, t.y as Real, t.z as Real),
        Rotation::from_xyzw(q.i as Real, q.j as Real, q.k as Real, q.w as Real).normalize(),
    )
}
