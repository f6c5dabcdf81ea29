//! Frames in f64: an inducer's frame relative to its body, rapier's f32 poses read into f64 for
//! the placing of inducers, and the one crossing into the nalgebra per-body solve.

use nalgebra::Vector3;
use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::math::Pose;

/// An inducer frame relative to its body, f64, derived once when the inducer is attached.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalFrame {
    /// Origin, m.
    pub origin: DVec3,
    /// The three axes (columns of the rotation); `axes[2]` is the face normal.
    pub axes: [DVec3; 3],
}

impl LocalFrame {
    /// `pose` in f64.
    pub fn of(pose: &Pose) -> Self {
        let q = pose.rotation.as_dquat();
        Self {
            origin: pose.translation.as_dvec3(),
            axes: [
                rotate(q, DVec3::X),
                rotate(q, DVec3::Y),
                rotate(q, DVec3::Z),
            ],
        }
    }
}

/// `q v q*` for a unit quaternion `q`: `v + w t + q⃗ × t`, `t = 2 q⃗ × v`. Not glam's `q * v`
/// (another formula, other roundings): inducers are placed exactly as they always were.
#[inline(always)]
pub(crate) fn rotate(q: DQuat, v: DVec3) -> DVec3 {
    let qv = DVec3::new(q.x, q.y, q.z);
    let t = qv.cross(v) * 2.0;
    v + t * q.w + qv.cross(t)
}

/// `a · b` summed from `+0`, then x, y, z: as the solve always summed it (glam's `dot` starts
/// from the x term, and differs only in the sign of an exact zero).
#[inline(always)]
pub(crate) fn dot(a: DVec3, b: DVec3) -> f64 {
    0.0 + a.x * b.x + a.y * b.y + a.z * b.z
}

/// A glam vector entering the nalgebra per-body solve (the Newton path of
/// [`solve`](super::solve)): the one place the two meet, with [`out_of_solve`] for its results.
#[inline(always)]
pub(crate) fn into_solve(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A vector of the nalgebra per-body solve back in glam (see [`into_solve`]).
#[inline(always)]
pub(crate) fn out_of_solve(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}
