//! A planar robot from a tail's keys and `[robot]`: masses, lengths and the inducers' drag.

use super::check::Checker;
use super::{ParamSet, Scene, SceneError, SweepParameter, TailSection};
use aerotail::aero::{Air, DragCoefficients, Inducer, RotaryDrag, TipInducer};
use aerotail::design::{DcMotor, Material, Rod, Sheet, WheelDesign};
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
        let mut tail = self.tail_params(c, name, t, value, body_mass, air)?;
        // The motor of the table: its mass joins the body, its rotor turns behind its gear.
        let motor = self.motor(c)?;
        if let Some(m) = &motor {
            tail.geared_rotor = m.geared_rotor();
        }
        let motor_mass = motor.as_ref().map_or(0.0, |m| m.mass_kg);
        self.robot_params(c, set, body_mass + motor_mass, tail)
    }

    /// `[controller]`'s motor of the table, geared as it says (`None` without one).
    pub(super) fn motor(&self, c: &Checker) -> Result<Option<DcMotor>, SceneError> {
        let ctl = &self.content.controller;
        let Some(name) = &ctl.motor else {
            return match ctl.gear_ratio {
                Some(g) => Err(c.invalid("controller.gear_ratio", g, "a controller.motor to gear")),
                None => Ok(None),
            };
        };
        let mut m = aerotail::design::motor(name)
            .map_err(|e| c.invalid("controller.motor", name, &e.to_string()))?
            .clone();
        if let Some(g) = ctl.gear_ratio {
            m.gear_ratio = c.num("controller.gear_ratio", Some(g), 0.0, 0.0, true)?;
        }
        Ok(Some(m))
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
        let wheel = wheel_of(c, name, t)?;
        if wheel.is_some() && t.half_length_m.is_some() {
            return Err(c.invalid(
                &key("half_length_m"),
                "set",
                "no half length with wheel_material (the disc's radius is wheel_radius_m)",
            ));
        }
        let half_length = match wheel {
            Some(w) => w.radius_m,
            None => c.num(
                &key("half_length_m"),
                t.half_length_m,
                aerotail::reference::TAIL_HALF_LENGTH_M,
                0.0,
                true,
            )?,
        };
        let rod = rod_mass(c, name, t, half_length)?;
        let mass = match (rod, wheel) {
            (Some(m), _) => m,
            (None, Some(_)) => 0.0,
            (None, None) => self.tail_mass(c, name, t, value, body_mass)?,
        };
        let drag = if t.kind == TailKind::Rw {
            rw_drag(c, name, t)?
        } else {
            inducer_drag(c, name, t, half_length, air)?
        };
        let (plates_mass, plates_inertia) = plates(c, name, t, half_length)?;
        let (disc_mass, disc_inertia) =
            wheel.map_or((0.0, 0.0), |w| (w.mass_kg(), w.inertia_kg_m2()));
        Ok(TailParams {
            kind: t.kind,
            mass_kg: mass,
            half_length_m: half_length,
            rotor_mass_kg: c.num(&key("rotor_mass_kg"), t.rotor_mass_kg, 0.0, 0.0, false)?
                + plates_mass
                + disc_mass,
            rotor_inertia_kg_m2: c.num(
                &key("rotor_inertia_kg_m2"),
                t.rotor_inertia_kg_m2,
                0.0,
                0.0,
                false,
            )? + plates_inertia
                + disc_inertia,
            drag,
            geared_rotor: aerotail::planar::GearedRotor::NONE,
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

/// A material of the table, named by the scene key `key`.
fn material_at(c: &Checker, key: &str, name: &str) -> Result<&'static Material, SceneError> {
    aerotail::design::material(name).map_err(|e| c.invalid(key, name, &e.to_string()))
}

/// A required number that goes with a material key.
fn with_material(c: &Checker, key: &str, v: Option<f64>, of: &str) -> Result<f64, SceneError> {
    match v {
        None => Err(c.invalid(key, "missing", &format!("a positive number with {of}"))),
        v => c.num(key, v, 0.0, 0.0, true),
    }
}

/// The rod's mass from `rod_material` and its section, kg (`None` without it): `mass-drag`
/// only, and not beside a given mass.
fn rod_mass(
    c: &Checker,
    name: &str,
    t: &TailSection,
    half_length: f64,
) -> Result<Option<f64>, SceneError> {
    let key = |k: &str| format!("tails.{name}.{k}");
    let Some(m) = &t.rod_material else {
        for (k, v) in [
            ("rod_outer_diameter_m", t.rod_outer_diameter_m),
            ("rod_wall_m", t.rod_wall_m),
        ] {
            if let Some(v) = v {
                return Err(c.invalid(&key(k), v, "a rod_material for the section"));
            }
        }
        return Ok(None);
    };
    if t.kind != TailKind::MassDrag {
        return Err(c.invalid(
            &key("rod_material"),
            m,
            "a mass-drag tail (an rw tail's wheel is wheel_material)",
        ));
    }
    if t.mass_kg.is_some() || t.mass_ratio_to_body.is_some() {
        return Err(c.invalid(
            &key("mass_kg"),
            "set",
            "no mass with rod_material (it follows from the rod)",
        ));
    }
    let material = material_at(c, &key("rod_material"), m)?;
    let d = with_material(
        c,
        &key("rod_outer_diameter_m"),
        t.rod_outer_diameter_m,
        "rod_material",
    )?;
    let w = c.num(&key("rod_wall_m"), t.rod_wall_m, d / 2.0, 0.0, true)?;
    if 2.0 * w > d {
        return Err(c.invalid(
            &key("rod_wall_m"),
            w,
            "a wall at most half the outer diameter",
        ));
    }
    let rod = Rod::Tube {
        outer_diameter_m: d,
        wall_m: w,
        material,
    };
    Ok(Some(2.0 * half_length * rod.linear_density_kg_m()))
}

/// The inducer plates' mass and moment about the axle from `sheet_material`, kg and kg·m²
/// (zero without it): each `ρ t A`, at the tip (`m l²`) or over its span
/// (`σ a (l³ − (l − s)³)/3`, the span the drag integrates over).
fn plates(
    c: &Checker,
    name: &str,
    t: &TailSection,
    half_length: f64,
) -> Result<(f64, f64), SceneError> {
    let key = |k: &str| format!("tails.{name}.{k}");
    let Some(m) = &t.sheet_material else {
        if let Some(v) = t.sheet_thickness_m {
            return Err(c.invalid(
                &key("sheet_thickness_m"),
                v,
                "a sheet_material for the thickness",
            ));
        }
        return Ok((0.0, 0.0));
    };
    if t.kind != TailKind::MassDrag {
        return Err(c.invalid(
            &key("sheet_material"),
            m,
            "a mass-drag tail (the plates have mass)",
        ));
    }
    let material = material_at(c, &key("sheet_material"), m)?;
    let thickness = with_material(
        c,
        &key("sheet_thickness_m"),
        t.sheet_thickness_m,
        "sheet_material",
    )?;
    let sigma = Sheet {
        thickness_m: thickness,
        material,
    }
    .areal_density_kg_m2();
    let area = t.inducer_area_m2.unwrap_or(INDUCER.area_m2);
    let count = f64::from(t.inducer_count.unwrap_or(2));
    let l = half_length;
    let each = match t.inducer_span_m {
        Some(s) if s > 0.0 && s <= l => sigma * (area / s) * (l.powi(3) - (l - s).powi(3)) / 3.0,
        _ => sigma * area * l * l,
    };
    Ok((count * sigma * area, count * each))
}

/// An rw tail's disc from `wheel_material` (`None` without it): `rw` only, not beside a mass.
fn wheel_of(c: &Checker, name: &str, t: &TailSection) -> Result<Option<WheelDesign>, SceneError> {
    let key = |k: &str| format!("tails.{name}.{k}");
    let Some(m) = &t.wheel_material else {
        for (k, v) in [
            ("wheel_radius_m", t.wheel_radius_m),
            ("wheel_thickness_m", t.wheel_thickness_m),
        ] {
            if let Some(v) = v {
                return Err(c.invalid(&key(k), v, "a wheel_material for the disc"));
            }
        }
        return Ok(None);
    };
    if t.kind != TailKind::Rw {
        return Err(c.invalid(&key("wheel_material"), m, "an rw tail"));
    }
    if t.mass_kg.is_some() || t.mass_ratio_to_body.is_some() {
        return Err(c.invalid(
            &key("mass_kg"),
            "set",
            "no mass with wheel_material (it follows from the disc)",
        ));
    }
    let material = material_at(c, &key("wheel_material"), m)?;
    Ok(Some(WheelDesign {
        radius_m: with_material(
            c,
            &key("wheel_radius_m"),
            t.wheel_radius_m,
            "wheel_material",
        )?,
        thickness_m: with_material(
            c,
            &key("wheel_thickness_m"),
            t.wheel_thickness_m,
            "wheel_material",
        )?,
        material,
    }))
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
