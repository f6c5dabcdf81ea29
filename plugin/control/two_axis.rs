//! The paper's computed-torque law on two axes: a pitch tail and a roll tail balancing a body
//! on a point foot (docs/model.md §2, extended to 3D).
//!
//! **The tilt.** The leg's up axis `u` (world) is upright when `u = ẑ`. The tilt is the rotation
//! that carries `ẑ` onto `u`: its angle `α = acos u_z` and its axis `n = ẑ × u / |ẑ × u|`, the
//! rotation vector `r = α n`. No Euler angles: `r` is smooth through upright and defined for
//! every tilt below 180°. The error of a tail's axis `a` (its joint axis, world) is `e_a = r·a`
//! and its rate `ė_a = ω·a` (`ω` the leg's angular velocity): the rotation about the axis the
//! tail can act on.
//!
//! **The law, per axis.** With `α_in = −Kp e − Kd ė` the commanded angular acceleration,
//! `τ = τg − J α_in`, where `τg = G sin α (n·a)` is gravity's moment about the foot along `a`
//! (`G = g Σ m h`, the weight times the height of the centre of mass) and `J` the body's
//! inertia about the foot (the 2 × 2 block on the two tail axes). On one axis, with the other
//! tail idle, this is exactly the planar law of [`super::BalanceController`].
//!
//! **What couples the axes**, each compensated on its own switch ([`Compensation`]) so that
//! runs with and without it show what it is worth:
//! - *Gyroscopic*: a tail spinning at `s` about `a` carries `h = It s a`; turning the body at `ω`
//!   turns `h`, and the body feels `−ω × h` through the tail's bearing. The body itself obeys
//!   Euler's `J ω̇ + ω × J ω = τ` about the foot: when it yaws at `Ω` while tilting at `ω_h`,
//!   `ω × J ω ≈ Ω (J_h − J_zz) u × ω_h`, as large as gravity's moment on this robot (its yaw
//!   inertia is 1/70 of its tilt inertia). Each motor adds both terms' components on its own
//!   axis (their yaw components no tail can cancel).
//! - *Cross terms of the inertia*: the off-diagonal `J_pr`, which couples one axis's
//!   acceleration into the other's torque. Without it, `J` is its diagonal.
//! - *Yaw*: the errors are taken on the tails' own axes as they turn with the body, and the
//!   rates exclude the spin about the leg's own axis (a tilted tail axis would read the yaw
//!   rate as a tilt rate). Without it, on the world's `y` (pitch) and `x` (roll), which are the
//!   tails' axes only until the body yaws.
//!
//! **Axes in general position.** Tail `j`'s reaction `−τ_j a_j` acts on axis `k` as
//! `(a_k·a_j) τ_j`, and a tail axis tilted from level (across `u`) spends part of its torque
//! on yaw. With `H` the axes' level projections `h = a − (a·u) u`, `M = HᵀH` and `J` the
//! inertia block on `H`, the tilting body's `ω̇ = Hβ` gives `ë = Mβ`, and the law that makes
//! `ë = α_in` is `τ = M⁻¹(Hᵀ(τg + d) − J M⁻¹ α_in)`; for level orthogonal axes `M = I` and it
//! is the per-axis law above. Without the yaw compensation (an ablation) the law stays per
//! axis. The yaw acceleration's coupling into the tilt through products of inertia across `u`
//! (`HᵀJ₃u`) is left out, as it is for orthogonal axes: zero when the leg's axis is principal.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use rapier3d::glamx::{DMat2, DMat3, DVec2, DVec3};

use super::{MotorLimits, PdGains};

/// Which couplings the law compensates (all by default).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Compensation {
    /// Cancel each tail axis's component of the gyroscopic torque of the spinning tails.
    pub gyroscopic: bool,
    /// Cancel each tail axis's component of the body's own Euler term `ω × J ω`.
    pub euler: bool,
    /// Use the full 2 × 2 inertia (its cross terms), not its diagonal.
    pub cross_inertia: bool,
    /// Measure the errors on the tails' axes as they yaw with the body, not on world `y`, `x`.
    pub yaw: bool,
}

impl Default for Compensation {
    fn default() -> Self {
        Self::ALL
    }
}

impl Compensation {
    /// Every compensation.
    pub const ALL: Self = Self {
        gyroscopic: true,
        euler: true,
        cross_inertia: true,
        yaw: true,
    };
    /// None: two independent planar laws on world `y` and `x`.
    pub const NONE: Self = Self {
        gyroscopic: false,
        euler: false,
        cross_inertia: false,
        yaw: false,
    };
}

/// The body the law assumes: its inertia about the foot on the two tail axes and its gravity
/// coefficient. Its values are glam's f64 types (as rapier's and Bevy's); the law computes in
/// nalgebra inside, from exact copies of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoAxisModel {
    /// `J` about the foot on (pitch axis, roll axis), kg·m²: the body and both tails' masses,
    /// not the tails' own spin inertias.
    pub inertia_kg_m2: DMat2,
    /// The same body's full inertia about the foot in the leg's frame, kg·m² (Euler's term).
    pub inertia_foot_leg_frame_kg_m2: DMat3,
    /// `G = g Σ m h`, N·m: gravity's moment about the foot is `G sin α`.
    pub gravity_coefficient_nm: f64,
    /// Each tail's inertia about its own axis `It`, kg·m² (pitch, roll): for the gyroscopic term.
    pub spin_inertia_kg_m2: [f64; 2],
}

/// What the law reads each step (world frame), in glam's f64 types.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoAxisReading {
    /// The leg's up axis (foot to body), unit.
    pub up: DVec3,
    /// The tails' joint axes (pitch, roll), unit.
    pub axes: [DVec3; 2],
    /// The leg's angular velocity, rad/s.
    pub omega: DVec3,
    /// Each tail's absolute spin about its axis, rad/s.
    pub tail_spin: [f64; 2],
    /// The leg's orientation: leg frame to world.
    pub leg_to_world: DMat3,
}

/// A reading as the law's nalgebra computes with it (exact copies).
struct Read {
    up: Vector3<f64>,
    axes: [Vector3<f64>; 2],
    omega: Vector3<f64>,
    tail_spin: [f64; 2],
    leg_to_world: Matrix3<f64>,
}

impl From<&TwoAxisReading> for Read {
    fn from(r: &TwoAxisReading) -> Self {
        Self {
            up: r.up.into(),
            axes: r.axes.map(Into::into),
            omega: r.omega.into(),
            tail_spin: r.tail_spin,
            leg_to_world: r.leg_to_world.into(),
        }
    }
}

impl Read {
    fn tilt_vector(&self) -> Vector3<f64> {
        let z = Vector3::z();
        let c = z.cross(&self.up);
        let s = c.norm();
        if s < 1e-15 {
            return Vector3::zeros();
        }
        let alpha = s.atan2(self.up.z);
        c * (alpha / s)
    }

    fn motor_speed(&self) -> [f64; 2] {
        [0, 1].map(|i| self.tail_spin[i] - self.omega.dot(&self.axes[i]))
    }
}

impl TwoAxisReading {
    /// The tilt rotation vector `r = α n` (see the module docs).
    pub fn tilt_vector(&self) -> DVec3 {
        Read::from(self).tilt_vector().into()
    }

    /// The tilt `α`, the angle from `ẑ` to the leg's up axis, rad: `atan2(|ẑ × u|, u_z)`, exact
    /// near upright (where `acos u_z` of an f32 orientation resolves no finer than 0.02°).
    pub fn tilt_rad(&self) -> f64 {
        self.up.x.hypot(self.up.y).atan2(self.up.z)
    }

    /// Each motor's shaft speed (tail spin relative to the body), rad/s.
    pub fn motor_speed(&self) -> [f64; 2] {
        Read::from(self).motor_speed()
    }
}

/// How far from orthonormal the tails' level axes may be before the law corrects for it: below
/// this the correction is smaller than the law's own rounding.
const ORTHONORMAL_TOLERANCE: f64 = 1e-12;

/// The tails' axes' level projections `H` (their components across the leg's up axis `u`) and
/// `M⁻¹` for `M = HᵀH`, when the axes are not level and orthogonal (`M ≠ I`); `None` for
/// level orthogonal axes, and for axes so nearly parallel or vertical that `M` has no inverse
/// (the robot's gate refuses those, [`crate::robots::balance`]).
fn general_axes(r: &Read) -> Option<([Vector3<f64>; 2], Matrix2<f64>)> {
    let h = r.axes.map(|a| a - r.up * a.dot(&r.up));
    let m = Matrix2::new(
        h[0].dot(&h[0]),
        h[0].dot(&h[1]),
        h[1].dot(&h[0]),
        h[1].dot(&h[1]),
    );
    if (m - Matrix2::identity()).abs().max() <= ORTHONORMAL_TOLERANCE {
        return None;
    }
    m.try_inverse().map(|m_inv| (h, m_inv))
}

/// The two-axis balance law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoAxisController {
    /// PD gains, the same on both axes.
    pub gains: PdGains,
    /// The body the law assumes.
    pub model: TwoAxisModel,
    /// Motor limits, the same for both tails.
    pub limits: MotorLimits,
    /// Which couplings are compensated.
    pub compensation: Compensation,
}

impl TwoAxisController {
    /// The axes the errors are taken on: the tails' own (yaw compensated) or world `y`, `x`.
    fn error_axes(&self, r: &Read) -> [Vector3<f64>; 2] {
        if self.compensation.yaw {
            r.axes
        } else {
            [Vector3::y(), Vector3::x()]
        }
    }

    /// The errors `e = r·a` (rad) and rates `ė` (rad/s) on (pitch, roll). With the yaw
    /// compensation the rate is the tilting part of `ω` (its spin about the leg's own axis
    /// `u` removed: `(ω − (ω·u) u)·a`), since a tail's axis tilts with the body and would
    /// otherwise read the yaw rate as a tilt rate; without it, `ω·ŷ` and `ω·x̂`.
    pub fn errors(&self, r: &TwoAxisReading) -> (DVec2, DVec2) {
        let (e, de) = self.errors_of(&Read::from(r));
        (e.into(), de.into())
    }

    fn errors_of(&self, r: &Read) -> (Vector2<f64>, Vector2<f64>) {
        let axes = self.error_axes(r);
        let tilt = r.tilt_vector();
        let omega = if self.compensation.yaw {
            r.omega - r.up * r.omega.dot(&r.up)
        } else {
            r.omega
        };
        (
            Vector2::new(tilt.dot(&axes[0]), tilt.dot(&axes[1])),
            Vector2::new(omega.dot(&axes[0]), omega.dot(&axes[1])),
        )
    }

    /// The spinning tails' gyroscopic torque on the body, `−ω × Σ It s a`, N·m (world).
    pub fn gyroscopic_torque(&self, r: &TwoAxisReading) -> DVec3 {
        self.gyroscopic_of(&Read::from(r)).into()
    }

    fn gyroscopic_of(&self, r: &Read) -> Vector3<f64> {
        let h: Vector3<f64> = (0..2)
            .map(|i| r.axes[i] * (self.model.spin_inertia_kg_m2[i] * r.tail_spin[i]))
            .sum();
        -r.omega.cross(&h)
    }

    /// The body's own Euler term as a torque on it, `−ω × J ω` about the foot, N·m (world).
    pub fn euler_torque(&self, r: &TwoAxisReading) -> DVec3 {
        self.euler_of(&Read::from(r)).into()
    }

    fn euler_of(&self, r: &Read) -> Vector3<f64> {
        let rot = &r.leg_to_world;
        let j: Matrix3<f64> = self.model.inertia_foot_leg_frame_kg_m2.into();
        let j_world = rot * j * rot.transpose();
        -r.omega.cross(&(j_world * r.omega))
    }

    /// The motor torques (pitch tail, roll tail), N·m, limited.
    pub fn torques(&self, r: &TwoAxisReading) -> [f64; 2] {
        let r = &Read::from(r);
        let (e, de) = self.errors_of(r);
        let g = &self.gains;
        let alpha_in = -e * g.kp - de * g.kd;
        let j: Matrix2<f64> = self.model.inertia_kg_m2.into();
        let j = if self.compensation.cross_inertia {
            j
        } else {
            Matrix2::from_diagonal(&j.diagonal())
        };
        // Gravity's moment about the foot, G sin α along n (= ẑ × u / |ẑ × u|).
        let gravity = Vector3::z().cross(&r.up) * self.model.gravity_coefficient_nm;
        let axes = self.error_axes(r);
        let tau_g = Vector2::new(gravity.dot(&axes[0]), gravity.dot(&axes[1]));
        let mut d = Vector3::zeros();
        if self.compensation.gyroscopic {
            d += self.gyroscopic_of(r);
        }
        if self.compensation.euler {
            d += self.euler_of(r);
        }
        let d_on = |a: &[Vector3<f64>; 2]| Vector2::new(d.dot(&a[0]), d.dot(&a[1]));
        let tau = match self.compensation.yaw.then(|| general_axes(r)).flatten() {
            // Axes in general position (the module docs): `τ = M⁻¹(Hᵀ(τg + d) − J M⁻¹ α_in)`.
            Some((h, m_inv)) => m_inv * (tau_g + d_on(&h) - j * (m_inv * alpha_in)),
            None => tau_g - j * alpha_in + d_on(&r.axes),
        };
        let w = r.motor_speed();
        [
            self.limits.apply(tau[0], w[0]),
            self.limits.apply(tau[1], w[1]),
        ]
    }

    /// [`Self::torques`] and what the law asked before the limits, N·m, from one evaluation.
    pub fn torques_and_asked(&self, r: &TwoAxisReading) -> ([f64; 2], [f64; 2]) {
        let asked = Self {
            limits: MotorLimits::default(),
            ..*self
        }
        .torques(r);
        let w = Read::from(r).motor_speed();
        (
            [
                self.limits.apply(asked[0], w[0]),
                self.limits.apply(asked[1], w[1]),
            ],
            asked,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{BalanceController, BodyReading, ControlModel};
    use crate::planar::EquationSet;

    fn controller(compensation: Compensation) -> TwoAxisController {
        TwoAxisController {
            gains: PdGains {
                kp: 16.34,
                kd: 3.99,
            },
            model: TwoAxisModel {
                inertia_kg_m2: DMat2::from_diagonal(DVec2::new(1.4e-4, 1.5e-4)),
                inertia_foot_leg_frame_kg_m2: DMat3::from_diagonal(DVec3::new(
                    1.5e-4, 1.4e-4, 2e-6,
                )),
                gravity_coefficient_nm: 0.0327,
                spin_inertia_kg_m2: [8.3e-8, 8.3e-8],
            },
            limits: MotorLimits::default(),
            compensation,
        }
    }

    /// A tilt about world y alone, the roll tail idle: the pitch torque is the planar law's.
    #[test]
    fn one_axis_is_the_planar_law() {
        let c = controller(Compensation::ALL);
        let planar = BalanceController::new(
            c.gains,
            ControlModel {
                body_inertia_kg_m2: 1.4e-4,
                gravity_coefficient_nm: 0.0327,
                equations: EquationSet::Corrected,
                geared_rotor: None,
            },
        );
        for (tilt, rate) in [(0.3f64, -0.5), (-1.2, 2.0), (0.01, 0.0)] {
            let r = TwoAxisReading {
                up: DVec3::new(tilt.sin(), 0.0, tilt.cos()),
                axes: [DVec3::Y, DVec3::X],
                omega: DVec3::new(0.0, rate, 0.0),
                tail_spin: [0.0, 0.0],
                leg_to_world: DMat3::from_rotation_y(tilt),
            };
            let tau = c.torques(&r);
            let want = planar.motor_torque(&BodyReading {
                theta1: std::f64::consts::PI + tilt,
                omega1: rate,
                motor_speed: 0.0,
            });
            assert!(
                (tau[0] - want).abs() < 1e-12 * want.abs().max(1e-9),
                "{tau:?} vs {want}"
            );
            assert!(tau[1].abs() < 1e-15);
        }
    }

    /// The tilt vector is the rotation carrying ẑ onto the up axis, at any azimuth.
    #[test]
    fn tilt_vector_has_the_tilt_angle_and_a_horizontal_axis() {
        for az in (0..12).map(|k| (k as f64 * 30.0).to_radians()) {
            let alpha = 0.5f64;
            let d = DVec3::new(az.cos(), az.sin(), 0.0);
            let up = d * alpha.sin() + DVec3::Z * alpha.cos();
            let r = TwoAxisReading {
                up,
                axes: [DVec3::Y, DVec3::X],
                omega: DVec3::ZERO,
                tail_spin: [0.0; 2],
                leg_to_world: DMat3::IDENTITY,
            };
            let v = r.tilt_vector();
            assert!((v.length() - alpha).abs() < 1e-12);
            assert!(v.z.abs() < 1e-15);
            let rotated = rapier3d::glamx::DQuat::from_scaled_axis(v) * DVec3::Z;
            assert!((rotated - up).length() < 1e-12);
        }
    }

    /// The gyroscopic feed-forward is the tails' `−ω × h` on each tail's axis, and only with it.
    #[test]
    fn gyroscopic_term_acts_only_when_switched_on() {
        let r = TwoAxisReading {
            up: DVec3::Z,
            axes: [DVec3::Y, DVec3::X],
            omega: DVec3::new(0.0, 0.0, 3.0), // yawing
            tail_spin: [300.0, 0.0],
            leg_to_world: DMat3::IDENTITY,
        };
        let with = controller(Compensation::ALL).torques(&r);
        let without = controller(Compensation {
            gyroscopic: false,
            ..Compensation::ALL
        })
        .torques(&r);
        // h = It·300 ŷ; −ω × h = −(3 ẑ) × (h ŷ) = 3h x̂: on the roll axis.
        let h = 8.3e-8 * 300.0;
        assert!((with[1] - without[1] - 3.0 * h).abs() < 1e-15);
        assert!((with[0] - without[0]).abs() < 1e-18);
    }

    /// Axes in general position, `x` and `(cos 60°, sin 60°, 0)`, on a body at rest, upright
    /// and tilted: the torques give the commanded acceleration through the body's own
    /// dynamics, `Aᵀ J⁻¹ (τg − A τ) = α_in` (the per-axis law missed it by the axes' cosine).
    #[test]
    fn axes_sixty_degrees_apart_give_the_commanded_acceleration() {
        let s60 = 60f64.to_radians();
        let axes_leg = [DVec3::X, DVec3::new(s60.cos(), s60.sin(), 0.0)];
        let j3 = DMat3::from_diagonal(DVec3::new(1.5e-4, 1.4e-4, 2e-6));
        let jb = |a: DVec3, b: DVec3| a.dot(j3 * b);
        let mut c = controller(Compensation::ALL);
        c.model.inertia_foot_leg_frame_kg_m2 = j3;
        c.model.inertia_kg_m2 = DMat2::from_cols_array(&[
            jb(axes_leg[0], axes_leg[0]),
            jb(axes_leg[1], axes_leg[0]),
            jb(axes_leg[0], axes_leg[1]),
            jb(axes_leg[1], axes_leg[1]),
        ]);
        for (tilt_axis, tilt) in [
            (DVec3::Y, 0.0f64),
            (DVec3::Y, 0.2),
            (DVec3::new(1.0, 2.0, 0.0).normalize(), -0.4),
            (DVec3::new(1.0, -1.0, 0.3).normalize(), 0.7),
        ] {
            let rot = DMat3::from_axis_angle(tilt_axis, tilt);
            let axes = axes_leg.map(|a| rot * a);
            let r = TwoAxisReading {
                up: rot * DVec3::Z,
                axes,
                omega: DVec3::ZERO,
                tail_spin: [0.0; 2],
                leg_to_world: rot,
            };
            let tau = c.torques(&r);
            let gravity = DVec3::Z.cross(r.up) * c.model.gravity_coefficient_nm;
            let j_world = rot * j3 * rot.transpose();
            let omega_dot = j_world.inverse() * (gravity - axes[0] * tau[0] - axes[1] * tau[1]);
            let (e, de) = c.errors(&r);
            let alpha_in = -e * c.gains.kp - de * c.gains.kd;
            for k in 0..2 {
                let got = omega_dot.dot(axes[k]);
                assert!(
                    (got - alpha_in[k]).abs() <= 1e-9 * alpha_in.length().max(1e-6),
                    "tilt {tilt} about {tilt_axis:?}: axis {k}: {got} vs {}",
                    alpha_in[k]
                );
            }
        }
    }
}
