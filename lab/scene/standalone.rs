//! The stand-alone tail in 3D: the case's tail on an axle fixed to the world.

use super::check::Checker;
use super::{Drive, Scene, SceneError, TailSection};
use aerotail::planar::{TailKind, TailParams};
use aerotail::robots::standalone::{self as standalone3d, StandaloneScene};

impl Scene {
    /// The stand-alone tail in 3D: the case's tail on an axle fixed to the world.
    pub(super) fn standalone_3d(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
        tail: &TailParams,
        drive: &Drive,
        duration_s: f64,
    ) -> Result<StandaloneScene, SceneError> {
        let Drive::Constant(torque_nm) = *drive else {
            return Err(c.invalid(
                "controller.kind",
                "computed-torque",
                "constant-torque for a stand-alone tail",
            ));
        };
        standalone_tail_fits(c, name, t)?;
        let r = self.content.rapier.as_ref().cloned().unwrap_or_default();
        let scene = StandaloneScene {
            tail: standalone3d::TailSection {
                mass_kg: tail.mass_kg,
                half_length_m: tail.half_length_m,
                rotor_inertia_kg_m2: tail.rotor_inertia_kg_m2,
            },
            motor: standalone3d::MotorSection { torque_nm },
            inducers: standalone_inducers(t),
            run: standalone3d::RunSection {
                dt_s: c.recorded_steps(
                    "rapier.dt_s",
                    c.num("rapier.dt_s", r.dt_s, 1e-3, 0.0, true)?,
                    duration_s,
                )?,
                duration_s,
                density_kg_m3: self.air(c)?.density_kg_m3,
            },
        };
        scene
            .validate(&self.file.display().to_string())
            .map_err(|e| self.robot_error(&format!("tails.{name}"), e))?;
        Ok(scene)
    }
}

/// A tail the 3D stand-alone bench builds: with mass (not an aerotail), and two lumped inducers
/// if any.
fn standalone_tail_fits(c: &Checker, name: &str, t: &TailSection) -> Result<(), SceneError> {
    let key = |k: &str| format!("tails.{name}.{k}");
    if t.kind == TailKind::Aerotail {
        return Err(c.invalid(
            &key("kind"),
            "aerotail",
            "rw or mass-drag: a 3D tail needs mass",
        ));
    }
    if t.inducer_span_m.is_some() || t.inducer_count.is_some_and(|n| n != 2) {
        return Err(c.invalid(
            &key("inducer_count"),
            "set",
            "two lumped inducers for the 3D stand-alone tail",
        ));
    }
    Ok(())
}

/// The stand-alone tail's two inducers (a mass-drag tail's; none on an rw tail), with the
/// inducers' defaults where not given.
fn standalone_inducers(t: &TailSection) -> Option<standalone3d::InducersSection> {
    (t.kind == TailKind::MassDrag).then(|| standalone3d::InducersSection {
        area_m2: t
            .inducer_area_m2
            .unwrap_or(aerotail::reference::INDUCER.area_m2),
        cd_front: t.cd_front.unwrap_or(2.0),
        cd_back: t.cd_back.unwrap_or(2.0),
    })
}
