//! The `[design]` kind: `aerotail design` on the reference robot's family at one body mass,
//! one sweep row per tail kind; the scaling study sweeps its body mass.

use super::check::Checker;
use super::{DesignCase, DesignSection, RobotSection, Scene, SceneError};

/// The reference robot's body mass and leg: the family's scale.
const REFERENCE: (f64, f64) = (
    aerotail::reference::BODY_MASS_KG,
    aerotail::reference::LEG_LENGTH_M,
);

impl Scene {
    /// The rows of a `[design]` scene (`None` for another kind): one per kind, every number
    /// checked on its key, the leg following the body's mass where not given, the motor's
    /// entry looked up in the table.
    pub fn design_cases(&self) -> Option<Result<Vec<DesignCase>, SceneError>> {
        let d = self.content.design.as_ref()?;
        let c = Checker { file: &self.file };
        Some(self.exclusions(&c).and_then(|()| cases(&c, d, self)))
    }

    fn exclusions(&self, c: &Checker) -> Result<(), SceneError> {
        let s = &self.content;
        for (key, given) in [
            ("tails", !s.tails.is_empty()),
            ("run", s.run.is_some()),
            ("robot", s.robot != RobotSection::default()),
            ("rapier", s.rapier.is_some()),
            ("two_axis", s.two_axis.is_some()),
            ("balance", s.balance.is_some()),
            ("sweep", s.sweep.is_some()),
            ("controller", s.controller != Default::default()),
        ] {
            if given {
                return Err(c.invalid(
                    key,
                    "given",
                    "nothing beside [design] but [grid] and [air] (the design sets the robot, \
                     the tails, the motor and the run)",
                ));
            }
        }
        Ok(())
    }
}

fn cases(c: &Checker, d: &DesignSection, scene: &Scene) -> Result<Vec<DesignCase>, SceneError> {
    let mass = match d.body_mass_kg {
        None => return Err(c.invalid("design.body_mass_kg", "missing", "a body mass in kg")),
        m => c.num("design.body_mass_kg", m, 0.0, 0.0, true)?,
    };
    if mass > 1e6 {
        return Err(c.invalid("design.body_mass_kg", mass, "a body mass of at most 1e6 kg"));
    }
    let follows = REFERENCE.1 * (mass / REFERENCE.0).cbrt();
    let height = c.num("design.height_m", d.height_m, follows, 0.0, true)?;
    if height > 1e3 {
        return Err(c.invalid("design.height_m", height, "a leg of at most 1e3 m"));
    }
    let tilt = c.num("design.tilt_deg", d.tilt_deg, 30.0, 0.0, true)?;
    if tilt >= 180.0 {
        return Err(c.invalid("design.tilt_deg", tilt, "a tilt in (0, 180) degrees"));
    }
    let fraction = c.num("design.budget_fraction", d.budget_fraction, 0.5, 0.0, true)?;
    let reach = c.num(
        "design.max_half_length_fraction",
        d.max_half_length_fraction,
        0.9,
        0.0,
        true,
    )?;
    let bare = design_bare_mass(mass);
    let leg = bare - mass;
    let flat = 9.81 * height * (mass + 0.5 * leg);
    let max_torque = match (d.max_torque_nm, d.torque_to_gravity) {
        (Some(_), Some(_)) => {
            return Err(c.invalid(
                "design.torque_to_gravity",
                "given",
                "one of design.max_torque_nm and design.torque_to_gravity",
            ))
        }
        (Some(t), None) => Some(c.num("design.max_torque_nm", Some(t), 0.0, 0.0, true)?),
        (None, Some(f)) => Some(flat * c.num("design.torque_to_gravity", Some(f), 0.0, 0.0, true)?),
        (None, None) => None,
    };
    let motor = match (d.motor.as_deref(), max_torque) {
        (Some(_), Some(_)) => {
            return Err(c.invalid(
                "design.max_torque_nm",
                "given",
                "one of design.motor and design.max_torque_nm",
            ))
        }
        (None | Some("table"), _) => None,
        (Some(name), None) => Some(
            aerotail::design::motor(name)
                .map_err(|e| c.invalid("design.motor", name, &e.to_string()))?
                .clone(),
        ),
    };
    let kinds = d
        .kinds
        .clone()
        .unwrap_or_else(|| vec!["aerotail".into(), "rw".into()]);
    if kinds.is_empty() {
        return Err(c.invalid("design.kinds", "[]", "at least one of \"aerotail\", \"rw\""));
    }
    let air = scene.air(c)?;
    kinds
        .into_iter()
        .map(|kind| {
            if kind != "aerotail" && kind != "rw" {
                return Err(c.invalid("design.kinds", &kind, "\"aerotail\" or \"rw\""));
            }
            Ok(DesignCase {
                kind,
                body_mass_kg: mass,
                height_m: height,
                tilt_deg: tilt,
                budget_kg: fraction * bare,
                motor: motor.clone(),
                max_torque_nm: max_torque,
                max_half_length_m: reach * height,
                check_3d: d.check_3d.unwrap_or(false) || d.contact_3d.unwrap_or(false),
                contact_3d: d.contact_3d.unwrap_or(false),
                allow_saturation: d.allow_saturation.unwrap_or(false),
                regenerative: d.regenerative.unwrap_or(false),
                air,
            })
        })
        .collect()
}

/// The bare robot's mass of the family at a body mass: the body and its leg (the reference's
/// 1 g per 20 g).
fn design_bare_mass(body_mass_kg: f64) -> f64 {
    body_mass_kg * (1.0 + aerotail::reference::LEG_MASS_KG / REFERENCE.0)
}
