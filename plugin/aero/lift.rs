//! Flat-plate lift: the force across the airflow of a face meeting it at an angle (optional).

use nalgebra::{Matrix3, Vector3};

use super::{Air, Inducer, InducerWrench};

/// Flat-plate lift, `C_L = C_L,max sin 2α`, on top of the face's normal drag.
///
/// With `α` the angle between the airspeed `v` and the face plane (`sin α = |v_n|/|v|`), the lift
/// has magnitude `½ ρ A C_L |v|² = ρ A C_L,max |v_n| |v_t|` and acts across `v`, in the plane of
/// `v` and the normal, pushed away from the leading side:
/// `F_L = ρ A C_L,max v_n (v_n v − |v|² n) / |v|`. It is perpendicular to `v`, so it does no work
/// (`F_L · v = 0`): it never adds or removes energy. A flat plate past stall (normal force
/// `C_D,90 sin α`) has `C_L,max ≈ C_D,90 / 2`, about 1 for `C_D = 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlatPlateLift {
    /// `C_L,max`, the lift coefficient at 45°, dimensionless, finite and `>= 0`.
    pub cl_max: f64,
}

impl Default for FlatPlateLift {
    /// `C_L,max = 1` (a flat plate with `C_D,90 = 2`).
    fn default() -> Self {
        Self { cl_max: 1.0 }
    }
}

/// Lift force (N) of area `area_m2` at local airspeed `v` (m/s; normal along `+z`), and its
/// derivative `∂F/∂v` (N·s/m).
fn lift_at(v: Vector3<f64>, area_m2: f64, cl_max: f64, air: Air) -> (Vector3<f64>, Matrix3<f64>) {
    let s = v.norm();
    if s < 1e-12 {
        return (Vector3::zeros(), Matrix3::zeros());
    }
    let k = air.density_kg_m3 * area_m2 * cl_max;
    let n = Vector3::z();
    let vn = v.z;
    let force = (v * (vn * vn / s) - n * (vn * s)) * k;
    let jac = (v * n.transpose() * (2.0 * vn / s) + Matrix3::identity() * (vn * vn / s)
        - v * v.transpose() * (vn * vn / (s * s * s))
        - n * n.transpose() * s
        - n * v.transpose() * (vn / s))
        * k;
    (force, jac)
}

impl Inducer {
    /// The lift of this face (lumped or strip-integrated like its drag), as a wrench about the
    /// inducer origin in its frame, with its derivative in `(v, ω)` (not symmetric: lift turns
    /// the flow, it does not dissipate it).
    pub fn lift_wrench(
        &self,
        lift: FlatPlateLift,
        v_local: Vector3<f64>,
        omega_local: Vector3<f64>,
        air: Air,
    ) -> InducerWrench {
        let mut out = InducerWrench {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            jacobian: nalgebra::Matrix6::zeros(),
        };
        for sample in self.samples() {
            let r = Vector3::new(sample.x_m, 0.0, 0.0);
            let (f, j) = lift_at(
                v_local + omega_local.cross(&r),
                sample.area_m2,
                lift.cl_max,
                air,
            );
            out.force += f;
            out.torque += r.cross(&f);
            // Point velocity v − [r]× ω; wrench (F, r × F) = (I; [r]×) F.
            let rx = r.cross_matrix();
            let jr = j * -rx;
            let blocks = [
                ((0, 0), j),
                ((0, 3), jr),
                ((3, 0), rx * j),
                ((3, 3), rx * jr),
            ];
            for ((r0, c0), b) in blocks {
                let mut view = out.jacobian.fixed_view_mut::<3, 3>(r0, c0);
                view += b;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn lift_is_sin_two_alpha_across_the_flow_and_does_no_work() {
        let face = Inducer::paper_face();
        let air = Air::default();
        let lift = FlatPlateLift::default();
        // 10 m/s at 30° below the plate's leading edge: the −z side leads, lift pushes +z.
        let a = 30f64.to_radians();
        let v = Vector3::new(10.0 * a.cos(), 0.0, -10.0 * a.sin());
        let w = face.lift_wrench(lift, v, Vector3::zeros(), air);
        let expected = 0.5 * 1.225 * 5e-4 * (2.0 * a).sin() * 100.0;
        assert_relative_eq!(w.force.norm(), expected, max_relative = 1e-12);
        assert!(w.force.dot(&v).abs() < 1e-15 && w.force.z > 0.0);
    }

    #[test]
    fn lift_derivative_matches_finite_difference() {
        let face = Inducer {
            span_m: Some(0.04),
            ..Inducer::paper_face()
        };
        let (air, lift) = (Air::default(), FlatPlateLift { cl_max: 0.8 });
        let v = Vector3::new(3.0, -1.0, 1.5);
        let w = Vector3::new(2.0, 30.0, -5.0);
        let base = face.lift_wrench(lift, v, w, air);
        let h = 1e-6;
        for j in 0..6 {
            let (mut vp, mut wp) = (v, w);
            if j < 3 {
                vp[j] += h;
            } else {
                wp[j - 3] += h;
            }
            let p = face.lift_wrench(lift, vp, wp, air);
            for i in 0..6 {
                let d = if i < 3 {
                    p.force[i] - base.force[i]
                } else {
                    p.torque[i - 3] - base.torque[i - 3]
                };
                assert_relative_eq!(
                    d / h,
                    base.jacobian[(i, j)],
                    epsilon = 1e-6,
                    max_relative = 1e-4
                );
            }
        }
    }
}
