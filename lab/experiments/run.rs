//! Running a case: one function per engine, used by `run`, `sweep`, the main job and the 3D
//! experiments. The scene module only describes cases ([`crate::scene::Case`]); this one runs them.

use crate::scene::{Case, Drive, RapierSetup};
use aerotail::control::ControlModel;
use aerotail::planar::{PlanarModel, Sample, TailKind};
use aerotail::robots::monopod::{MonopodRun, MonopodSim, RobotError};
use aerotail::robots::standalone as standalone3d;
use aerotail::robots::two_axis::{TwoAxisRun, TwoAxisSim};

/// Runs a `[two_axis]` case in 3D; `None` for any other case. A run that blows up keeps its
/// samples up to the step before, and the error comes back beside them.
pub fn run_two_axis(case: &Case) -> Option<Result<(TwoAxisRun, Option<RobotError>), RobotError>> {
    let RapierSetup::TwoAxis(t) = case.rapier.as_ref()? else {
        return None;
    };
    Some(
        TwoAxisSim::from_urdf_str(&t.urdf_xml, &t.urdf_file, t.options.clone())
            .map(|sim| sim.run_to_failure(case.duration_s)),
    )
}

/// Runs it in 3D (rapier); `None` when the case has no 3D robot. A two-axis case comes back
/// in the planar model's columns, seen from its twin axis's tail ([`TwoAxisRun::as_planar`]),
/// and a `[balance]` case seen from its twin axis's tail
/// ([`super::balance::as_planar`]); a run of either that blows up is its error.
pub fn run_rapier(case: &Case) -> Option<Result<MonopodRun, RobotError>> {
    match case.rapier.as_ref()? {
        RapierSetup::Balance(b) => Some(match super::balance::run_case(case)? {
            Ok(r) => match r.error {
                None => Ok(super::balance::as_planar(&r.run, &b.support, b.twin_axis)),
                Some(e) => Err(e),
            },
            Err(e) => Err(e),
        }),
        RapierSetup::TwoAxis(t) => Some(match run_two_axis(case)? {
            Ok((run, None)) => Ok(run.as_planar(t.twin_axis, t.options.azimuth_deg)),
            Ok((_, Some(e))) | Err(e) => Err(e),
        }),
        RapierSetup::Monopod(_) | RapierSetup::Standalone(_) => {
            Some(match run_monopod_to_failure(case)? {
                Ok((run, None)) => Ok(run),
                Ok((_, Some(e))) | Err(e) => Err(e),
            })
        }
    }
}

/// Runs a `[rapier]` monopod or stand-alone tail case in 3D; `None` for any other case. A run
/// that blows up keeps its samples up to the step before, and the error comes back beside them.
pub fn run_monopod_to_failure(
    case: &Case,
) -> Option<Result<(MonopodRun, Option<RobotError>), RobotError>> {
    match case.rapier.as_ref()? {
        RapierSetup::Monopod(r) => Some(
            MonopodSim::from_urdf_str(&r.urdf_xml, &r.urdf_file, r.options.clone())
                .map(|sim| sim.run_to_failure(case.duration_s)),
        ),
        RapierSetup::Standalone(sc) => {
            let theta1 = case.initial.theta1;
            let convert = |run: &[standalone3d::TailSample]| MonopodRun {
                foot: vec![Default::default(); run.len()],
                samples: run
                    .iter()
                    .map(|x| Sample {
                        t: x.t_s,
                        theta1,
                        omega1: 0.0,
                        theta2: x.angle_rad,
                        omega2: x.speed_rad_s,
                        tail_speed: x.speed_rad_s,
                        tau_motor: x.motor_torque_nm,
                        tau_aero: x.aero_torque_nm,
                        energy_abs: x.energy_abs_j,
                        energy_signed: x.energy_signed_j,
                    })
                    .collect(),
                fell_at_s: None,
            };
            Some(
                match sc.simulate(aerotail::drag::Integration::BackwardEuler) {
                    Ok(run) => Ok((convert(&run), None)),
                    Err(standalone3d::StandaloneError::BlowUp(d)) => Ok((
                        convert(&d.partial),
                        Some(RobotError::BlowUp(Box::new(d.blow_up))),
                    )),
                    Err(e) => Err(RobotError::from(e)),
                },
            )
        }
        _ => None,
    }
}

/// The same case with the massless ideal AeroTail of the same inducers as planar twin, when
/// this case's planar tail is a tail with mass and drag.
pub fn massless_twin(case: &Case) -> Option<Case> {
    if case.tail_kind != TailKind::MassDrag {
        return None;
    }
    let mut p = *case.model.params();
    p.tail.kind = TailKind::Aerotail;
    p.tail.mass_kg = 0.0;
    p.tail.rotor_inertia_kg_m2 = 0.0;
    p.tail.geared_rotor = aerotail::planar::GearedRotor::NONE;
    let model = PlanarModel::new(p).ok()?;
    let drive = match case.drive {
        Drive::Balance(mut b) => {
            b.model = ControlModel::of(model.params());
            Drive::Balance(b)
        }
        d => d,
    };
    Some(Case {
        tail_kind: TailKind::Aerotail,
        model,
        drive,
        rapier: None,
        ..case.clone()
    })
}

/// Runs it on the planar model, recording every step; a blow-up is an error that keeps the
/// samples before it ([`aerotail::planar::RunError`]). The samples are in the tail's units: a
/// `[balance]` line's twin ([`Case::share`]) is read back through the share
/// ([`aerotail::robots::balance::TailShare::to_tail`]: the tail's torque is the twin's over the
/// share, its speeds the twin's times it).
pub fn run_planar(case: &Case) -> Result<Vec<Sample>, aerotail::planar::RunError> {
    let to_tail = |run: &mut Vec<Sample>| {
        if case.share != aerotail::robots::balance::TailShare::ONE {
            for s in run.iter_mut() {
                *s = case.share.to_tail(s);
            }
        }
    };
    let run = case.model.simulate(
        case.initial,
        case.duration_s,
        case.dt_s,
        case.integrator,
        |s, sin| case.drive.torque(s, sin),
    );
    match run {
        Ok(mut run) => {
            to_tail(&mut run);
            Ok(run)
        }
        Err(aerotail::planar::RunError::Diverged(mut d)) => {
            to_tail(&mut d.partial);
            Err(aerotail::planar::RunError::Diverged(d))
        }
        Err(e) => Err(e),
    }
}
