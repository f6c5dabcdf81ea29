//! A planar robot from a tail's keys and `[robot]`: masses, lengths and the inducers' drag.

use super::check::Checker;
use super::{ParamSet, Scene, SceneError, SweepParameter, TailSection};
use aerotail::aero::{Air, DragCoefficients, Inducer, RotaryDrag, TipInducer};
use aerotail::planar::{RobotParams, TailKind, TailParams};
use aerotail::reference::INDUCER;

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
        let body_mass = match self.swept(SweepParameter::BodyMassKg, value) {
            Some(v) => v,
            None => c.num(
                "robot.body_mass_kg",
                self.content.robot.body_mass_kg,
                aerotail::reference::BODY_MASS_KG,
                0.0,
                false,
            )?,
        };
        let air = self.air(c)?;
        let tail = self.tail_params(c, name, t, value, body_mass, air)?;
        self.robot_params(c, set, body_mass, tail)
    }

    /// `[robot]`'s leg, gravity and equations (the set's where not given) around a body of
    /// `body_mass` kg and a tail.
    fn robot_params(
        &self,
        c: &Checker,
        set: ParamSet,
        body_mass: f64,
        tail: TailParams,
    ) -> Result<RobotParams, SceneError> {
        let r = &self.content.robot;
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

    /// A tail from its keys: length, mass, rotor and drag (none on an rw tail).
    fn tail_params(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
        body_mass: f64,
        air: Air,
    ) -> Result<TailParams, SceneError> {
        let key = |k: &str| format!("tails.{name}.{k}");
        let half_length = c.num(
            &key("half_length_m"),
            t.half_length_m,
            aerotail::reference::TAIL_HALF_LENGTH_M,
            0.0,
            true,
        )?;
        let mass = self.tail_mass(c, name, t, value, body_mass)?;
        let drag = if t.kind == TailKind::Rw {
            rw_drag(c, name, t)?
        } else {
            inducer_drag(c, name, t, half_length, air)?
        };
        Ok(TailParams {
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
        })
    }

    /// A tail's mass, kg: `mass_kg`, or `mass_ratio_to_body` times the body's, or the
    /// `rw_mass_pct` sweep's for an rw tail; none on an aerotail (the massless limit).
    fn tail_mass(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
        body_mass: f64,
    ) -> Result<f64, SceneError> {
        let key = |k: &str| format!("tails.{name}.{k}");
        let rw_mass_pct = self.swept(SweepParameter::RwMassPct, value);
        Ok(match (t.kind, t.mass_kg, t.mass_ratio_to_body) {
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
            (TailKind::Rw, _, _) if rw_mass_pct.is_some() => {
                rw_mass_pct.unwrap_or(0.0) / 100.0 * body_mass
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
        })
    }
}

/// An rw tail's drag: none (an inducer area is refused).
fn rw_drag(c: &Checker, name: &str, t: &TailSection) -> Result<RotaryDrag, SceneError> {
    if let Some(a) = t.inducer_area_m2 {
        return Err(c.invalid(
            &format!("tails.{name}.inducer_area_m2"),
            a,
            "no inducers on an rw tail (use kind = \"mass-drag\")",
        ));
    }
    Ok(RotaryDrag::default())
}

/// The drag of a tail's `inducer_count` identical inducers at its tip.
fn inducer_drag(
    c: &Checker,
    name: &str,
    t: &TailSection,
    half_length: f64,
    air: Air,
) -> Result<RotaryDrag, SceneError> {
    let key = |k: &str| format!("tails.{name}.{k}");
    let area = c.num(
        &key("inducer_area_m2"),
        t.inducer_area_m2,
        aerotail::reference::INDUCER.area_m2,
        0.0,
        true,
    )?;
    let cd = DragCoefficients {
        front: c.num(&key("cd_front"), t.cd_front, INDUCER.cd.front, 0.0, true)?,
        back: c.num(&key("cd_back"), t.cd_back, INDUCER.cd.back, 0.0, true)?,
    };
    let count = t.inducer_count.unwrap_or(2);
    if count == 0 {
        return Err(c.invalid(&key("inducer_count"), count, "at least 1 inducer"));
    }
    let (span_m, lever_m) = inducer_span(c, name, t, half_length)?;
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
    Ok(RotaryDrag {
        k_positive: one.k_positive * f64::from(count),
        k_negative: one.k_negative * f64::from(count),
    })
}

/// An inducer's span along the tail (none: a point at the tip) and the lever to its centre, m:
/// a span no longer than the tail's half length.
fn inducer_span(
    c: &Checker,
    name: &str,
    t: &TailSection,
    half_length: f64,
) -> Result<(Option<f64>, f64), SceneError> {
    let Some(span) = t.inducer_span_m else {
        return Ok((None, half_length));
    };
    let key = format!("tails.{name}.inducer_span_m");
    let span = c.num(&key, Some(span), 0.0, 0.0, true)?;
    if span > half_length {
        return Err(c.invalid(&key, span, "a span no longer than half_length_m"));
    }
    Ok((Some(span), half_length - 0.5 * span))
}
