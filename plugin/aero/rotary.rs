//! Drag of inducers carried round an axle: the tail's aerodynamic torque.

use super::{Air, Inducer};

/// An inducer on a tail, at a lever from the axle, its face normal along the direction of travel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipInducer {
    /// The face.
    pub inducer: Inducer,
    /// Distance from the axle to the inducer's origin (its centre), m.
    pub lever_m: f64,
}

impl TipInducer {
    /// `inducer` at `lever_m`, seen by a turn whose travel meets its normal (`+z`) with cosine
    /// `cos` (±1 for a face square to its travel): with `cos < 0` its back faces lead a positive
    /// turn, so front and back coefficients trade places.
    pub fn facing(inducer: Inducer, lever_m: f64, cos: f64) -> Self {
        let mut inducer = inducer;
        if cos < 0.0 {
            std::mem::swap(&mut inducer.cd.front, &mut inducer.cd.back);
        }
        Self { inducer, lever_m }
    }
}

/// The drag torque of a set of inducers turning about one axle: `τ_drag = −K ω |ω|`, with
/// `K = k_positive` for `ω > 0` and `k_negative` for `ω < 0` (front and back coefficients).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RotaryDrag {
    /// Coefficient for `ω >= 0`, N·m·s² (front faces lead).
    pub k_positive: f64,
    /// Coefficient for `ω < 0`, N·m·s² (back faces lead).
    pub k_negative: f64,
}

impl RotaryDrag {
    /// The closed-form spin-up of a tail of inertia `inertia_kg_m2` (kg·m²) from rest under a
    /// constant torque `torque_nm` (N·m), at time `t_s` (s): `ω∞ tanh(t/t_c)` with `ω∞ = √(|τ|/k)`
    /// and `t_c = It/√(|τ| k)` (signed as the torque), or `τ t / It` without drag.
    pub fn spin_up_speed(&self, torque_nm: f64, inertia_kg_m2: f64, t_s: f64) -> f64 {
        let k = if torque_nm >= 0.0 {
            self.k_positive
        } else {
            self.k_negative
        };
        if k == 0.0 {
            return torque_nm * t_s / inertia_kg_m2;
        }
        let w_inf = (torque_nm.abs() / k).sqrt();
        let tc = inertia_kg_m2 / (torque_nm.abs() * k).sqrt();
        torque_nm.signum() * w_inf * (t_s / tc).tanh()
    }

    /// The sum over inducers of the lumped (eq. 13) or strip-integrated (eq. 12) coefficients.
    pub fn from_inducers(inducers: &[TipInducer], air: Air) -> Self {
        let mut out = Self::default();
        for t in inducers {
            out.k_positive += t
                .inducer
                .rotary_coefficient(t.lever_m, t.inducer.cd.front, air);
            out.k_negative += t
                .inducer
                .rotary_coefficient(t.lever_m, t.inducer.cd.back, air);
        }
        out
    }

    /// The same coefficient both ways, N·m·s².
    pub const fn symmetric(k: f64) -> Self {
        Self {
            k_positive: k,
            k_negative: k,
        }
    }

    /// The coefficient that applies at tail speed `omega` (rad/s).
    #[inline]
    pub fn coefficient(&self, omega: f64) -> f64 {
        if omega >= 0.0 {
            self.k_positive
        } else {
            self.k_negative
        }
    }

    /// The aerodynamic torque `τ_aero = K ω |ω|` (N·m) that resists a tail turning at `omega`
    /// (rad/s); the tail feels `−τ_aero`.
    #[inline]
    pub fn torque(&self, omega: f64) -> f64 {
        self.coefficient(omega) * omega * omega.abs()
    }

    /// `∂τ_aero/∂ω = 2 K |ω|`, N·m·s.
    #[inline]
    pub fn torque_derivative(&self, omega: f64) -> f64 {
        2.0 * self.coefficient(omega) * omega.abs()
    }

    /// The speed (rad/s) at which drag balances a motor torque `tau` (N·m): `sign(τ) √(|τ|/K)`.
    /// This is the massless AeroTail's algebraic constraint. Zero when the drag is zero.
    #[inline]
    pub fn speed_for_torque(&self, tau: f64) -> f64 {
        let k = if tau >= 0.0 {
            self.k_positive
        } else {
            self.k_negative
        };
        if k <= 0.0 {
            return 0.0;
        }
        tau.signum() * (tau.abs() / k).sqrt()
    }

    /// `true` when neither direction has any drag.
    pub fn is_zero(&self) -> bool {
        self.k_positive == 0.0 && self.k_negative == 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A face whose back leads a positive turn trades its coefficients: `k_positive` is then
    /// the back's, `½ ρ C_back A l³`, and `k_negative` the front's.
    #[test]
    fn a_face_turned_back_to_front_trades_its_coefficients() {
        let face = Inducer {
            cd: crate::aero::DragCoefficients {
                front: 2.0,
                back: 1.0,
            },
            ..Inducer::paper_face()
        };
        let l = 0.05;
        let ahead = RotaryDrag::from_inducers(&[TipInducer::facing(face, l, 1.0)], Air::default());
        let behind =
            RotaryDrag::from_inducers(&[TipInducer::facing(face, l, -1.0)], Air::default());
        let half = 0.5 * 1.225 * 5e-4 * l.powi(3);
        assert_relative_eq!(ahead.k_positive, half * 2.0, max_relative = 1e-12);
        assert_relative_eq!(behind.k_positive, half * 1.0, max_relative = 1e-12);
        assert_relative_eq!(behind.k_negative, ahead.k_positive, max_relative = 1e-12);
    }

    #[test]
    fn two_table_one_inducers_give_k_and_terminal_speed() {
        let tip = TipInducer {
            inducer: Inducer::paper_face(),
            lever_m: 0.05,
        };
        let drag = RotaryDrag::from_inducers(&[tip, tip], Air::default());
        let k = 1.225 * 2.0 * 5e-4 * 0.05f64.powi(3);
        assert_relative_eq!(drag.k_positive, k, max_relative = 1e-12);
        // √(τ/k) for 0.01 N·m: 255.55 rad/s (docs/model.md §1).
        assert_relative_eq!(drag.speed_for_torque(0.01), 255.551, max_relative = 1e-5);
        assert_relative_eq!(
            drag.torque(drag.speed_for_torque(-0.01)),
            -0.01,
            max_relative = 1e-12
        );
    }
}
