//! A planar robot from a tail's keys and `[robot]`: masses, lengths and the inducers' drag.

use super::check::Checker;
use super::{ParamSet, Scene, SceneError, SweepParameter, TailSection};
use crate::aero::{DragCoefficients, Inducer, RotaryDrag, TipInducer};
use crate::planar::{RobotParams, TailKind, TailParams};

impl Scene {
    /// The planar robot of a scene tail given by its keys (no URDF).
    pub(super) fn scene_params(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
    ) -> Result<RobotParams, SceneError> {
        let s = &self.content;
        let sweep = |p: SweepParameter| self.swept(p, value);
        let r = &s.robot;
        let body_mass = match sweep(SweepParameter::BodyMassKg) {
            Some(v) => v,
            None => c.num("robot.body_mass_kg", r.body_mass_kg, 0.020, 0.0, false)?,
        };
        let key = |k: &str| format!("tails.{name}.{k}");
        let air = self.air(c)?;
        let half_length = c.num(&key("half_length_m"), t.half_length_m, 0.05, 0.0, true)?;
        let mass = match (t.kind, t.mass_kg, t.mass_ratio_to_body) {
            (TailKind::Aerotail, Some(m), _) if m != 0.0 => {
                return Err(c.invalid(
                    &key("mass_kg"),
                    m,
                    "no mass: the aerotail is the massless limit (use kind = \"mass-drag\")",
                ))
            }
            (_, Some(_), Some(_)) => {
                return Err(c.invalid(
                    &key("mass_ratio_to_body"),
                    "set",
                    "only one of mass_kg and mass_ratio_to_body",
                ))
            }
            (TailKind::Rw, _, _) if sweep(SweepParameter::RwMassPct).is_some() => {
                sweep(SweepParameter::RwMassPct).unwrap_or(0.0) / 100.0 * body_mass
            }
            (_, Some(m), None) => c.num(&key("mass_kg"), Some(m), 0.0, 0.0, false)?,
            (_, None, Some(ratio)) => {
                c.num(&key("mass_ratio_to_body"), Some(ratio), 0.0, 0.0, false)? * body_mass
            }
            (TailKind::Aerotail, None, None) => 0.0,
            (_, None, None) => {
                return Err(c.invalid(
                    &key("mass_kg"),
                    "missing",
                    "a tail mass (mass_kg or mass_ratio_to_body)",
                ))
            }
        };
        let drag = if t.kind == TailKind::Rw {
            if let Some(a) = t.inducer_area_m2 {
                return Err(c.invalid(
                    &key("inducer_area_m2"),
                    a,
                    "no inducers on an rw tail (use kind = \"mass-drag\")",
                ));
            }
            RotaryDrag::default()
        } else {
            let area = c.num(
                &key("inducer_area_m2"),
                t.inducer_area_m2,
                crate::reference::INDUCER_AREA_M2,
                0.0,
                true,
            )?;
            let cd = DragCoefficients {
                front: c.num(&key("cd_front"), t.cd_front, 2.0, 0.0, true)?,
                back: c.num(&key("cd_back"), t.cd_back, 2.0, 0.0, true)?,
            };
            let count = t.inducer_count.unwrap_or(2);
            if count == 0 {
                return Err(c.invalid(&key("inducer_count"), count, "at least 1 inducer"));
            }
            let (span_m, lever_m) = match t.inducer_span_m {
                None => (None, half_length),
                Some(span) => {
                    let span = c.num(&key("inducer_span_m"), Some(span), 0.0, 0.0, true)?;
                    if span > half_length {
                        return Err(c.invalid(
                            &key("inducer_span_m"),
                            span,
                            "a span no longer than half_length_m",
                        ));
                    }
                    (Some(span), half_length - 0.5 * span)
                }
            };
            let tip = TipInducer {
                inducer: Inducer {
                    area_m2: area,
                    cd,
                    span_m,
                    span_samples: 4,
                },
                lever_m,
            };
            // `count` identical faces: the coefficient of one, times the count (no list of
            // `count` copies: a count of 4e9 allocated 4e9 records and aborted).
            let one = RotaryDrag::from_inducers(&[tip], air);
            RotaryDrag {
                k_positive: one.k_positive * f64::from(count),
                k_negative: one.k_negative * f64::from(count),
            }
        };
        let tail = TailParams {
            kind: t.kind,
            mass_kg: mass,
            half_length_m: half_length,
            rotor_mass_kg: c.num(&key("rotor_mass_kg"), t.rotor_mass_kg, 0.0, 0.0, false)?,
            rotor_inertia_kg_m2: c.num(
                &key("rotor_inertia_kg_m2"),
                t.rotor_inertia_kg_m2,
                0.0,
                0.0,
                false,
            )?,
            drag,
        };
        Ok(RobotParams {
            leg_mass_kg: c.num(
                "robot.leg_mass_kg",
                r.leg_mass_kg,
                set.leg_mass_kg(),
                0.0,
                false,
            )?,
            leg_half_length_m: c.num(
                "robot.leg_half_length_m",
                r.leg_half_length_m,
                set.leg_half_length_m(),
                0.0,
                true,
            )?,
            body_mass_kg: body_mass,
            gravity_m_s2: c.num("robot.gravity_m_s2", r.gravity_m_s2, 9.81, 0.0, false)?,
            // The paper's body is a point mass.
            body_pitch_inertia_kg_m2: 0.0,
            tail,
            equations: r.equations.unwrap_or(set.equations()),
        })
    }
}
