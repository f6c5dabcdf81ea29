//! Frames in f64: an inducer's frame relative to its body, and rapier's f32 poses and vectors
//! read into f64 for the per-body solve.

use nalgebra::Vector3;
use rapier3d::math::{Pose, Vector};

/// An inducer frame relative to its body, f64, derived once when the inducer is attached.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalFrame {
    /// Origin, m.
    pub origin: Vector3<f64>,
    /// The three axes (columns of the rotation); `axes[2]` is the face normal.
    pub axes: [Vector3<f64>; 3],
}

impl LocalFrame {
    /// `pose` in f64.
    pub fn of(pose: &Pose) -> Self {
        let q = quat(pose);
        Self {
            origin: to_na(pose.translation),
            axes: [
                rotate(&q, &Vector3::x()),
                rotate(&q, &Vector3::y()),
                rotate(&q, &Vector3::z()),
            ],
        }
    }
}

/// A pose's unit quaternion as `(x, y, z, w)`, f64.
#[inline(always)]
pub(crate) fn quat(pose: &Pose) -> [f64; 4] {
    let q = pose.rotation;
    [q.x as f64, q.y as f64, q.z as f64, q.w as f64]
}

/// `q v q*` for a unit quaternion `q = (x, y, z, w)`: `v + w t + q⃗ × t`, `t = 2 q⃗ × v`.
#[inline(always)]
pub(crate) fn rotate(q: &[f64; 4], v: &Vector3<f64>) -> Vector3<f64> {
    let qv = Vector3::new(q[0], q[1], q[2]);
    let t = qv.cross(v) * 2.0;
    v + t * q[3] + qv.cross(&t)
}

/// An f32 rapier vector in f64.
#[inline(always)]
pub(crate) fn to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}
