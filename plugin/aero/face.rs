//! Flat-face drag: one inducer, lumped at a point or strip-integrated along its span.

use crate::check::{require, Invalid};
use nalgebra::{Matrix6, Vector3, Vector6};

use super::Air;

/// Error in an inducer's or the air's parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InducerError {
    /// A parameter is non-finite or out of range.
    #[error("invalid {field} = {}: expected {expected}", crate::files::short(*value))]
    Invalid {
        /// The parameter's name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
}

impl From<Invalid> for InducerError {
    fn from(e: Invalid) -> Self {
        InducerError::Invalid {
            field: e.field,
            value: e.value,
            expected: e.expected,
        }
    }
}

/// Drag coefficients of the two sides of a face.
///
/// `front` applies when the face moves along its `+z` normal through the air (`v_n > 0`, the
/// `+z` side leads), `back` when it moves along `−z`. A semi-circular prism has about 2.3 with
/// its hollow side leading and about 1.2 the other way; a long flat plate about 2.0 both ways.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DragCoefficients {
    /// Coefficient when `v_n > 0` (the `+z` side leads). Dimensionless.
    pub front: f64,
    /// Coefficient when `v_n < 0` (the `−z` side leads). Dimensionless.
    pub back: f64,
}

impl DragCoefficients {
    /// The same coefficient on both sides.
    pub const fn symmetric(cd: f64) -> Self {
        Self {
            front: cd,
            back: cd,
        }
    }

    /// The coefficient that applies at normal airspeed `v_n` (m/s).
    #[inline]
    pub fn for_normal_speed(&self, v_n: f64) -> f64 {
        if v_n >= 0.0 {
            self.front
        } else {
            self.back
        }
    }
}

/// The normal force on a face and its derivative with respect to the normal airspeed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceForce {
    /// Signed force along the face normal, N (opposes `v_n`).
    pub force_n: f64,
    /// `∂force_n/∂v_n`, N·s/m; always `<= 0`.
    pub dforce_dvn: f64,
}

impl FaceForce {
    /// `F = −½ ρ C_D A v_n |v_n|` with the side's coefficient, and its derivative `−ρ C_D A |v_n|`.
    #[inline]
    pub fn at(v_n: f64, area_m2: f64, cd: DragCoefficients, air: Air) -> Self {
        let c = 0.5 * air.density_kg_m3 * cd.for_normal_speed(v_n) * area_m2;
        Self {
            force_n: -c * v_n * v_n.abs(),
            dforce_dvn: -2.0 * c * v_n.abs(),
        }
    }
}

/// Most strip samples an inducer may use.
pub const MAX_SPAN_SAMPLES: usize = 8;

/// One strip of a strip-integrated inducer: its position along local `x` and its share of the area.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpanSample {
    /// Position along the inducer's local `x` axis, m.
    pub x_m: f64,
    /// Area represented by this sample, m².
    pub area_m2: f64,
}

/// A drag inducer's shape: a flat face of area `A` with a normal along local `+z`.
///
/// Lumped (no span): all the area acts at the origin (the paper's eq. 13). With a span, the face
/// extends along local `x` from `−span/2` to `+span/2` and its drag is integrated along it with
/// Gauss–Legendre quadrature (the paper's eq. 12), exact for pure rotation about an axis
/// perpendicular to the span that does not cross it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inducer {
    /// Face area, m². Must be finite and `>= 0`.
    pub area_m2: f64,
    /// Drag coefficients of the two sides. Each finite and `>= 0`.
    pub cd: DragCoefficients,
    /// Length along local `x` for strip integration, m; `None` lumps the drag at the origin.
    pub span_m: Option<f64>,
    /// Number of Gauss–Legendre strips when `span_m` is set (1..=8); usually
    /// [`Inducer::DEFAULT_SPAN_SAMPLES`].
    pub span_samples: usize,
}

impl Inducer {
    /// The strips of a span unless told otherwise (Gauss–Legendre, exact for a rotation's
    /// `l³` and `l⁴` drag terms).
    pub const DEFAULT_SPAN_SAMPLES: usize = 4;

    /// The paper's inducer (Table I): 5 cm², a semi-circle prism with `C_D = 2` on both faces,
    /// lumped (4 strips if a span is set). Also [`Inducer::paper_face`].
    pub const TABLE_I: Inducer = Inducer {
        area_m2: 5e-4,
        cd: DragCoefficients {
            front: 2.0,
            back: 2.0,
        },
        span_m: None,
        span_samples: Self::DEFAULT_SPAN_SAMPLES,
    };

    /// The paper's face ([`Inducer::TABLE_I`]): 5 cm², `C_D = 2.0` on both sides, lumped.
    ///
    /// `Inducer` has no `Default`: a face's area and coefficients are what makes its drag, and
    /// no value of them is neutral for every use (a zero area or `C_D` is a face without drag,
    /// which a struct update `..Default::default()` would hand out silently). Name the face
    /// instead: this one, [`Inducer::lumped`], or
    /// [`InducerBuilder`](crate::drag::InducerBuilder).
    pub const fn paper_face() -> Self {
        Self::TABLE_I
    }

    /// A face of `area_m2` (m²) with the coefficients `cd`, lumped at its origin (checked by
    /// [`validate`](Self::validate) and when attached).
    pub const fn lumped(area_m2: f64, cd: DragCoefficients) -> Self {
        Self {
            area_m2,
            cd,
            span_m: None,
            span_samples: Self::DEFAULT_SPAN_SAMPLES,
        }
    }
}

/// Force and torque of one inducer about its own origin, in its own frame, with the 6×6
/// derivative with respect to the origin's velocity and the body's angular velocity.
///
/// The twist is ordered `(v, ω)`, the wrench `(F, τ)`. The derivative is symmetric and negative
/// semi-definite (a sum of `−ρ C_D A |v_n| g gᵀ` terms), which is what keeps an implicit step stable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InducerWrench {
    /// Force at the origin, N, local frame.
    pub force: Vector3<f64>,
    /// Torque about the origin, N·m, local frame.
    pub torque: Vector3<f64>,
    /// `∂(F, τ)/∂(v, ω)`, local frame.
    pub jacobian: Matrix6<f64>,
}

impl Inducer {
    /// Checks every field: finite, non-negative area and coefficients, positive span, 1..=8 samples.
    pub fn validate(&self) -> Result<(), InducerError> {
        require(
            "area_m2",
            self.area_m2,
            self.area_m2 >= 0.0,
            "a finite area >= 0 m^2",
        )?;
        require(
            "cd_front",
            self.cd.front,
            self.cd.front >= 0.0,
            "a finite drag coefficient >= 0",
        )?;
        require(
            "cd_back",
            self.cd.back,
            self.cd.back >= 0.0,
            "a finite drag coefficient >= 0",
        )?;
        if let Some(span) = self.span_m {
            require("span_m", span, span > 0.0, "a finite span > 0 m")?;
            let n = self.span_samples as f64;
            require(
                "span_samples",
                n,
                (1..=MAX_SPAN_SAMPLES).contains(&self.span_samples),
                "between 1 and 8 strips",
            )?;
        }
        Ok(())
    }

    /// The strips of this inducer (one sample at the origin when lumped).
    pub fn samples(&self) -> impl Iterator<Item = SpanSample> + '_ {
        let (nodes, weights): (&[f64], &[f64]) = match self.span_m {
            None => (&[0.0], &[2.0]),
            Some(_) => gauss_legendre(self.span_samples),
        };
        let half = self.span_m.unwrap_or(0.0) * 0.5;
        nodes.iter().zip(weights).map(move |(&xi, &wi)| SpanSample {
            x_m: xi * half,
            area_m2: self.area_m2 * wi * 0.5,
        })
    }

    /// The signed normal force of a lumped face at normal airspeed `v_n` (m/s).
    #[inline]
    pub fn face_force(&self, v_n: f64, air: Air) -> FaceForce {
        FaceForce::at(v_n, self.area_m2, self.cd, air)
    }

    /// Force, torque about the origin and their derivative, for the inducer's origin moving at
    /// `v_local` (m/s, relative to the air) while its body turns at `omega_local` (rad/s), both in
    /// the inducer frame.
    pub fn wrench(
        &self,
        v_local: Vector3<f64>,
        omega_local: Vector3<f64>,
        air: Air,
    ) -> InducerWrench {
        let n = Vector3::z();
        let mut out = InducerWrench {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            jacobian: Matrix6::zeros(),
        };
        for s in self.samples() {
            let r = Vector3::new(s.x_m, 0.0, 0.0);
            // v_n at the strip: n · (v + ω × r); its gradient in (v, ω) is g = (n, r × n).
            let v_n = v_local.z + omega_local.cross(&r).z;
            let f = FaceForce::at(v_n, s.area_m2, self.cd, air);
            let r_x_n = r.cross(&n);
            let g = Vector6::new(n.x, n.y, n.z, r_x_n.x, r_x_n.y, r_x_n.z);
            out.force += n * f.force_n;
            out.torque += r_x_n * f.force_n;
            out.jacobian += g * g.transpose() * f.dforce_dvn;
        }
        out
    }

    /// Torque coefficient `K` (N·m·s²) of this inducer turning about an axis along its local `y`,
    /// with its origin at `lever_m` from the axis: the drag torque is `−K ω |ω|` (`ω > 0` moves
    /// the face along `+z`; `front` coefficient). Lumped: `½ ρ C_D A l³`; with a span: eq. 12.
    pub fn rotary_coefficient(&self, lever_m: f64, cd: f64, air: Air) -> f64 {
        self.samples()
            .map(|s| {
                let l = lever_m + s.x_m;
                0.5 * air.density_kg_m3 * cd * s.area_m2 * l * l * l.abs()
            })
            .sum()
    }
}

/// Gauss–Legendre nodes and weights on [−1, 1].
fn gauss_legendre(n: usize) -> (&'static [f64], &'static [f64]) {
    match n {
        1 => (&[0.0], &[2.0]),
        2 => (
            &[-0.577_350_269_189_625_8, 0.577_350_269_189_625_8],
            &[1.0, 1.0],
        ),
        3 => (
            &[-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
            &[
                0.555_555_555_555_555_6,
                0.888_888_888_888_889,
                0.555_555_555_555_555_6,
            ],
        ),
        4 => (
            &[
                -0.861_136_311_594_052_6,
                -0.339_981_043_584_856_3,
                0.339_981_043_584_856_3,
                0.861_136_311_594_052_6,
            ],
            &[
                0.347_854_845_137_453_9,
                0.652_145_154_862_546_1,
                0.652_145_154_862_546_1,
                0.347_854_845_137_453_9,
            ],
        ),
        5 => (
            &[
                -0.906_179_845_938_664,
                -0.538_469_310_105_683_1,
                0.0,
                0.538_469_310_105_683_1,
                0.906_179_845_938_664,
            ],
            &[
                0.236_926_885_056_189_1,
                0.478_628_670_499_366_5,
                0.568_888_888_888_888_9,
                0.478_628_670_499_366_5,
                0.236_926_885_056_189_1,
            ],
        ),
        6 => (
            &[
                -0.932_469_514_203_152,
                -0.661_209_386_466_264_5,
                -0.238_619_186_083_196_9,
                0.238_619_186_083_196_9,
                0.661_209_386_466_264_5,
                0.932_469_514_203_152,
            ],
            &[
                0.171_324_492_379_170_3,
                0.360_761_573_048_138_6,
                0.467_913_934_572_691,
                0.467_913_934_572_691,
                0.360_761_573_048_138_6,
                0.171_324_492_379_170_3,
            ],
        ),
        7 => (
            &[
                -0.949_107_912_342_758_5,
                -0.741_531_185_599_394_4,
                -0.405_845_151_377_397_2,
                0.0,
                0.405_845_151_377_397_2,
                0.741_531_185_599_394_4,
                0.949_107_912_342_758_5,
            ],
            &[
                0.129_484_966_168_869_7,
                0.279_705_391_489_276_7,
                0.381_830_050_505_118_9,
                0.417_959_183_673_469_4,
                0.381_830_050_505_118_9,
                0.279_705_391_489_276_7,
                0.129_484_966_168_869_7,
            ],
        ),
        _ => (
            &[
                -0.960_289_856_497_536_3,
                -0.796_666_477_413_626_7,
                -0.525_532_409_916_329,
                -0.183_434_642_495_649_8,
                0.183_434_642_495_649_8,
                0.525_532_409_916_329,
                0.796_666_477_413_626_7,
                0.960_289_856_497_536_3,
            ],
            &[
                0.101_228_536_290_376_3,
                0.222_381_034_453_374_5,
                0.313_706_645_877_887_3,
                0.362_683_783_378_362,
                0.362_683_783_378_362,
                0.313_706_645_877_887_3,
                0.222_381_034_453_374_5,
                0.101_228_536_290_376_3,
            ],
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn face_force_opposes_motion_and_uses_the_leading_side() {
        let cd = DragCoefficients {
            front: 2.3,
            back: 1.2,
        };
        let air = Air::default();
        let f = FaceForce::at(3.0, 1e-3, cd, air);
        assert_relative_eq!(f.force_n, -0.5 * 1.225 * 2.3 * 1e-3 * 9.0);
        let b = FaceForce::at(-3.0, 1e-3, cd, air);
        assert_relative_eq!(b.force_n, 0.5 * 1.225 * 1.2 * 1e-3 * 9.0);
        assert!(f.dforce_dvn < 0.0 && b.dforce_dvn < 0.0);
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let ind = Inducer {
            span_m: Some(0.02),
            ..Inducer::paper_face()
        };
        let air = Air::default();
        let v = Vector3::new(0.3, -0.2, 1.7);
        let w = Vector3::new(0.5, 40.0, -2.0);
        let base = ind.wrench(v, w, air);
        let h = 1e-6;
        for j in 0..6 {
            let (mut vp, mut wp) = (v, w);
            if j < 3 {
                vp[j] += h;
            } else {
                wp[j - 3] += h;
            }
            let p = ind.wrench(vp, wp, air);
            for i in 0..6 {
                let a = if i < 3 { p.force[i] } else { p.torque[i - 3] };
                let b = if i < 3 {
                    base.force[i]
                } else {
                    base.torque[i - 3]
                };
                assert_relative_eq!(
                    (a - b) / h,
                    base.jacobian[(i, j)],
                    epsilon = 1e-6,
                    max_relative = 1e-4
                );
            }
        }
    }

    #[test]
    fn strip_rotary_coefficient_is_equation_12() {
        // An inducer spanning radii L1..L0 of width a: K = ½ ρ C a (L0⁴ − L1⁴)/4.
        let (l1, l0, a) = (0.03, 0.05, 0.025);
        let ind = Inducer {
            area_m2: a * (l0 - l1),
            span_m: Some(l0 - l1),
            ..Inducer::paper_face()
        };
        let air = Air::default();
        let k = ind.rotary_coefficient(0.5 * (l0 + l1), 2.0, air);
        assert_relative_eq!(
            k,
            0.5 * 1.225 * 2.0 * a * (l0.powi(4) - l1.powi(4)) / 4.0,
            max_relative = 1e-12
        );
    }

    #[test]
    fn lumped_rotary_coefficient_is_equation_13() {
        let k = Inducer::paper_face().rotary_coefficient(0.05, 2.0, Air::default());
        assert_relative_eq!(
            k,
            0.5 * 1.225 * 2.0 * 5e-4 * 0.05f64.powi(3),
            max_relative = 1e-12
        );
    }

    #[test]
    fn bad_inducers_are_rejected_naming_the_field() {
        let bad = Inducer {
            area_m2: -1.0,
            ..Inducer::paper_face()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("area_m2"));
        let nan = Inducer {
            cd: DragCoefficients {
                front: f64::NAN,
                back: 1.0,
            },
            ..Inducer::paper_face()
        };
        assert!(nan.validate().unwrap_err().to_string().contains("cd_front"));
        assert!(Air::new(-1.0).is_err());
    }
}
