//! The 3D robot of a case: a tail's URDF file or the generator's robot, and its planar twin.

use super::check::Checker;
use super::{ParamSet, Scene, SceneError, SweepParameter, TailSection};
use aerotail::planar::{RobotParams, TailKind};
use aerotail::urdf::{self, MonopodSpec, MonopodTail, UrdfDocument};
use std::path::{Path, PathBuf};

impl Scene {
    /// The URDF file of a tail with a `urdf` key (`path`): its text and resolved path. The
    /// tail's geometry keys and `[robot]` must not be given (the file has them).
    pub(super) fn urdf_file(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
        path: &str,
    ) -> Result<(String, String), SceneError> {
        self.urdf_owns_the_robot(c, name, t)?;
        let key = format!("tails.{name}.urdf");
        let base = self.file.parent().unwrap_or(Path::new("."));
        let resolved = [base.join(path), PathBuf::from(path)]
            .into_iter()
            .find(|p| p.exists());
        let Some(resolved) = resolved else {
            return Err(c.invalid(
                &key,
                path,
                "an existing URDF file (relative to the scene or the working directory)",
            ));
        };
        let xml = aerotail::files::read_text_bounded(&resolved, aerotail::files::MAX_URDF_BYTES)
            .map_err(|e| c.invalid(&key, resolved.display(), &e.to_string()))?;
        Ok((xml, resolved.display().to_string()))
    }

    /// With a URDF file, the file is the robot: no tail geometry keys, no `[robot]` keys and no
    /// sweep of a mass.
    fn urdf_owns_the_robot(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
    ) -> Result<(), SceneError> {
        let s = &self.content;
        let given = [
            ("mass_kg", t.mass_kg.is_some()),
            ("mass_ratio_to_body", t.mass_ratio_to_body.is_some()),
            ("half_length_m", t.half_length_m.is_some()),
            ("rotor_mass_kg", t.rotor_mass_kg.is_some()),
            ("rotor_inertia_kg_m2", t.rotor_inertia_kg_m2.is_some()),
            ("inducer_area_m2", t.inducer_area_m2.is_some()),
            ("inducer_count", t.inducer_count.is_some()),
            ("cd_front", t.cd_front.is_some()),
            ("cd_back", t.cd_back.is_some()),
            ("inducer_span_m", t.inducer_span_m.is_some()),
            ("rod_material", t.rod_material.is_some()),
            ("sheet_material", t.sheet_material.is_some()),
            ("wheel_material", t.wheel_material.is_some()),
        ];
        if let Some((k, _)) = given.iter().find(|(_, g)| *g) {
            return Err(c.invalid(
                &format!("tails.{name}.{k}"),
                "set",
                "nothing: the tail comes from the URDF file",
            ));
        }
        if s.controller.motor.is_some() {
            return Err(c.invalid(
                "controller.motor",
                "set",
                "no motor of the table with a tail's urdf (the file holds the robot's masses): \
                 give controller.max_torque_nm and max_speed_rad_s",
            ));
        }
        let r = &s.robot;
        if r.leg_mass_kg.is_some() || r.leg_half_length_m.is_some() || r.body_mass_kg.is_some() {
            return Err(c.invalid(
                "robot",
                "set",
                "no [robot] keys: the robot comes from the URDF file",
            ));
        }
        if matches!(
            s.sweep.as_ref().map(|w| w.parameter),
            Some(SweepParameter::BodyMassKg | SweepParameter::RwMassPct)
        ) {
            return Err(c.invalid(
                "sweep.parameter",
                "a mass",
                "correction_deg with a URDF file (generate the robot to sweep masses)",
            ));
        }
        Ok(())
    }

    /// The generator's robot (`aerotail urdf`) for a tail given by its keys: the one-tail
    /// monopod (`tails` 1) or the two-tail robot (2, its roll tail `roll_tail_height_m` up),
    /// its URDF text and a label.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn generated_urdf(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
        tails: usize,
        roll_tail_height_m: Option<f64>,
    ) -> Result<(String, String), SceneError> {
        let p = self.generated_params(c, set, name, t, value)?;
        let spec = MonopodSpec {
            tails,
            roll_tail_height_m,
            ..monopod_spec(t, &p)
        };
        let xml = spec
            .to_urdf_string()
            .map_err(|e| self.robot_error(&format!("tails.{name}"), e))?;
        Ok((
            xml,
            format!("{} (tail `{name}`, generated)", self.file.display()),
        ))
    }

    /// The planar robot the generator builds in 3D, from the tail's and `[robot]`'s keys. A
    /// rotor, other than two inducers and a gravity other than rapier's are refused; a
    /// massless leg gets the generator's 1 g (urdf/README.md: a massless leg is not simulable
    /// in 3D).
    fn generated_params(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
    ) -> Result<RobotParams, SceneError> {
        let key = |k: &str| format!("tails.{name}.{k}");
        let mut p = self.scene_params(c, set, name, t, value)?;
        if t.rotor_mass_kg.is_some_and(|m| m != 0.0)
            || t.rotor_inertia_kg_m2.is_some_and(|i| i != 0.0)
        {
            return Err(c.invalid(
                &key("rotor_mass_kg"),
                "set",
                "no rotor in a generated 3D robot (not in the URDF generator)",
            ));
        }
        if t.inducer_count.is_some_and(|n| n != 2) {
            return Err(c.invalid(
                &key("inducer_count"),
                t.inducer_count.unwrap_or(2),
                "2 inducers in a generated 3D robot",
            ));
        }
        if p.gravity_m_s2 != urdf::GRAVITY_M_S2 {
            return Err(c.invalid(
                "robot.gravity_m_s2",
                p.gravity_m_s2,
                "9.81 with a 3D robot (rapier's gravity)",
            ));
        }
        if p.leg_mass_kg == 0.0 {
            p.leg_mass_kg = aerotail::reference::LEG_MASS_KG;
        }
        Ok(p)
    }

    /// The planar twin of a 3D robot, and the robot: from the tail's `urdf` file, or generated
    /// by the monopod generator from the scene's keys.
    pub(super) fn urdf_params(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
    ) -> Result<(RobotParams, (String, String)), SceneError> {
        let air = self.air(c)?;
        let (xml, file) = match &t.urdf {
            Some(path) => self.urdf_file(c, name, t, path)?,
            None => self.generated_urdf(c, set, name, t, value, 1, None)?,
        };
        let key = format!("tails.{name}.urdf");
        let doc = UrdfDocument::parse(&xml, &file).map_err(|e| self.robot_error(&key, e))?;
        let derived = urdf::planar_from_urdf(&doc, air).map_err(|e| self.robot_error(&key, e))?;
        let mut params = derived.params;
        self.urdf_twin_fits(c, name, t, &params)?;
        params.tail.kind = t.kind;
        if t.kind == TailKind::Aerotail {
            // The planar twin is the massless ideal of the same geometry.
            params.tail.mass_kg = 0.0;
            params.tail.rotor_inertia_kg_m2 = 0.0;
            params.tail.geared_rotor = aerotail::planar::GearedRotor::NONE;
        }
        Ok((params, (xml, file)))
    }

    /// A URDF robot's planar twin against the scene: `robot.gravity_m_s2` (if given) is its
    /// gravity, and the tail's kind says what its tail has (inducers or none).
    fn urdf_twin_fits(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
        params: &RobotParams,
    ) -> Result<(), SceneError> {
        if let Some(g) = self.content.robot.gravity_m_s2 {
            if g != params.gravity_m_s2 {
                return Err(c.invalid(
                    "robot.gravity_m_s2",
                    g,
                    "9.81 with a 3D robot (rapier's gravity)",
                ));
            }
        }
        let key = format!("tails.{name}.kind");
        match (t.kind, params.tail.drag.is_zero()) {
            (TailKind::Rw, false) => Err(c.invalid(
                &key,
                "rw",
                "mass-drag or aerotail: the URDF's tail has inducers",
            )),
            (TailKind::MassDrag | TailKind::Aerotail, true) => {
                Err(c.invalid(&key, t.kind.name(), "rw: the URDF's tail has no inducers"))
            }
            _ => Ok(()),
        }
    }
}

/// The generator's one-tail monopod of a tail's keys and its planar robot `p` (the
/// inducers' defaults where not given).
fn monopod_spec(t: &TailSection, p: &RobotParams) -> MonopodSpec {
    MonopodSpec {
        tail: if t.kind == TailKind::Rw {
            MonopodTail::Rw
        } else {
            MonopodTail::Aerotail
        },
        // The whole tail: its rod, and the plates, wheel and motor rotor that turn with it
        // (their mass and moment from the materials and the motor's entry). A geared rotor is
        // lumped into the tail link as `N² I`: the 3D robot has no rotor of its own yet, so
        // its body feels the rotor as the tail's (docs/model.md §7, "The DC motor").
        tail_mass_kg: (t.kind != TailKind::Aerotail).then_some(p.tail.carried_mass_kg()),
        tail_inertia_kg_m2: (t.kind != TailKind::Aerotail
            && (p.tail.rotor_mass_kg != 0.0
                || p.tail.rotor_inertia_kg_m2 != 0.0
                || p.tail.geared_rotor.inertia_kg_m2 != 0.0))
            .then_some(p.tail.spin_inertia_kg_m2()),
        body_mass_kg: p.body_mass_kg,
        leg_length_m: 2.0 * p.leg_half_length_m,
        leg_mass_kg: p.leg_mass_kg,
        tail_half_length_m: p.tail.half_length_m,
        inducer_area_m2: t
            .inducer_area_m2
            .unwrap_or(aerotail::reference::INDUCER.area_m2),
        cd_front: t.cd_front.unwrap_or(2.0),
        cd_back: t.cd_back.unwrap_or(2.0),
        inducer_span_m: t.inducer_span_m,
        ..MonopodSpec::default()
    }
}
