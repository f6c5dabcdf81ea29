//! The runner's physics, on the robots the plugin generates (no file): the passive pendulum keeps
//! its energy, the computed-torque law gives both tails the same body trajectory, the pinned
//! monopod follows its planar model, the two-tail robot balances on its point foot as the
//! two-axis study says, and a blow-up is reported as one.

use std::f64::consts::PI;

use crate::aero::Air;
use crate::control::{BodyReading, MotorLimits};
use crate::planar::{Integrator, PlanarModel, PlanarState};
use crate::robots::monopod::{MonopodOptions, MonopodSim, RobotError};
use crate::robots::two_axis::{TwoAxisOptions, TwoAxisSim};
use crate::urdf::{BaseMode, MonopodSpec, MonopodTail};

fn monopod(tail: MonopodTail, options: MonopodOptions) -> MonopodSim {
    let xml = MonopodSpec::reference(tail).to_urdf_string().unwrap();
    MonopodSim::from_urdf_str(&xml, "monopod.urdf", options).unwrap()
}

fn pinned(correction_deg: f64, dt_s: f64) -> MonopodOptions {
    MonopodOptions {
        base: BaseMode::Pinned,
        correction_deg,
        dt_s,
        ..Default::default()
    }
}

/// θ1 − π of each sample, degrees.
fn tilts(run: &crate::robots::monopod::MonopodRun) -> Vec<f64> {
    run.samples
        .iter()
        .map(|s| (s.theta1 - PI).to_degrees())
        .collect()
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let sum: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    (sum / a.len() as f64).sqrt()
}

#[test]
fn the_passive_pendulum_keeps_its_energy() {
    // No motor torque and no air: the pinned monopod from 30° swings as a compound pendulum,
    // and rapier's symplectic step keeps its energy within a bounded oscillation.
    let options = MonopodOptions {
        limits: MotorLimits {
            max_torque_nm: Some(0.0),
            ..Default::default()
        },
        air: Air { density_kg_m3: 0.0 },
        ..pinned(30.0, 5e-4)
    };
    let drift_at = |dt_s: f64| {
        let mut sim = monopod(
            MonopodTail::Rw,
            MonopodOptions {
                dt_s,
                ..options.clone()
            },
        );
        let e0 = sim.mechanical_energy_j();
        let mut drift = 0.0f64;
        for _ in 0..(3.0 / dt_s) as usize {
            sim.step().unwrap();
            drift = drift.max((sim.mechanical_energy_j() - e0).abs());
        }
        drift
    };
    let mut sim = monopod(MonopodTail::Rw, options.clone());
    let e0 = sim.mechanical_energy_j();
    let (mut lo, mut hi, mut drift) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let mut deepest = 0.0f64;
    for _ in 0..6000 {
        let (s, _) = sim.step().unwrap();
        assert_eq!(s.tau_motor, 0.0);
        let e = sim.mechanical_energy_j();
        (lo, hi) = (lo.min(e), hi.max(e));
        drift = drift.max((e - e0).abs());
        deepest = deepest.max((s.theta1 - PI).abs());
    }
    // The energy the swing converts: the potential from 30° off upright down to hanging,
    // `G (1 + cos 30°)`, with `G` the planar model's gravity coefficient of the same URDF.
    let swing = sim.planar_params().gravity_coefficient_nm() * (1.0 + 30f64.to_radians().cos());
    eprintln!(
        "passive pendulum: drift {drift:.3e} J = {:.2e} of the swing's {swing:.4} J (range \
         {:.3e} J), deepest {:.1} deg",
        drift / swing,
        hi - lo,
        deepest.to_degrees()
    );
    assert!(deepest.to_degrees() > 170.0, "it swung through hanging");
    assert!(drift < 5e-3 * swing, "drift {drift:.3e} J of {swing} J");
    // The error is the step's (symplectic Euler, first order): half the step, half the drift.
    let (coarse, fine) = (drift_at(1e-3), drift_at(2.5e-4));
    eprintln!("passive pendulum drift: {coarse:.3e} J at 1 ms, {fine:.3e} J at 0.25 ms");
    assert!(fine < 0.4 * coarse, "{fine:.3e} vs {coarse:.3e}");
}

#[test]
fn the_computed_torque_law_gives_both_tails_the_same_body_trajectory() {
    // The law cancels the tail's reaction exactly in the model: the body follows
    // θ̈1 = −kp e − kd ė whatever the tail. In 3D the two runs differ only by the step's error,
    // which shrinks with the step.
    let at = |dt: f64| {
        let spin_only = MonopodOptions {
            spin_only_airspeed: true,
            ..pinned(90.0, dt)
        };
        let rw = monopod(MonopodTail::Rw, pinned(90.0, dt)).run(3.0).unwrap();
        let aero = monopod(MonopodTail::Aerotail, spin_only).run(3.0).unwrap();
        assert!(rw.fell_at_s.is_none() && aero.fell_at_s.is_none());
        rms(&tilts(&rw), &tilts(&aero))
    };
    let (coarse, fine) = (at(1e-3), at(2.5e-4));
    eprintln!("RW vs AeroTail body: {coarse:.4} deg RMS at 1 ms, {fine:.4} at 0.25 ms");
    assert!(coarse < 0.2, "{coarse}");
    assert!(
        fine < 0.5 * coarse,
        "the difference is the step's: {fine} vs {coarse}"
    );
}

#[test]
fn the_pinned_monopod_follows_its_planar_model() {
    // The planar model of the same URDF under the same law, to RK4 at 0.1 ms, against rapier
    // at 0.5 ms.
    let sim = monopod(MonopodTail::Rw, pinned(90.0, 5e-4));
    let model = PlanarModel::new(*sim.planar_params()).unwrap();
    let controller = *sim.controller();
    let start = PlanarState {
        theta1: PI - 90f64.to_radians(),
        ..Default::default()
    };
    let planar = model
        .simulate(start, 3.0, 1e-4, Integrator::Rk4, |s, sin| {
            controller.motor_torque_with_sin(
                &BodyReading {
                    theta1: s.theta1,
                    omega1: s.omega1,
                    motor_speed: s.motor_speed(),
                },
                sin,
            )
        })
        .unwrap();
    let run = sim.run(3.0).unwrap();
    let three_d = tilts(&run);
    let twin: Vec<f64> = (0..three_d.len())
        .map(|k| (planar[k * 5].theta1 - PI).to_degrees())
        .collect();
    let r = rms(&three_d, &twin);
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    let speed_3d = peak(&run.samples.iter().map(|s| s.tail_speed).collect::<Vec<_>>());
    let speed_2d = peak(&planar.iter().map(|s| s.tail_speed).collect::<Vec<_>>());
    eprintln!(
        "pinned RW vs planar: {r:.4} deg RMS; peak tail speed {speed_3d:.2} vs {speed_2d:.2}"
    );
    assert!(r < 0.1, "{r}");
    assert!((speed_3d / speed_2d - 1.0).abs() < 0.01);
}

#[test]
fn the_two_tail_robot_balances_on_its_point_foot() {
    let xml = MonopodSpec::reference_two_tails(None)
        .to_urdf_string()
        .unwrap();
    for azimuth_deg in [0.0, 45.0] {
        let options = TwoAxisOptions {
            azimuth_deg,
            ..Default::default()
        };
        let run = TwoAxisSim::from_urdf_str(&xml, "two_tails.urdf", options)
            .unwrap()
            .run(3.0)
            .unwrap();
        let last = run.samples.last().unwrap();
        let peak = run.samples.iter().fold(0.0f64, |m, s| m.max(s.tilt_deg));
        let settle = run
            .samples
            .iter()
            .rposition(|s| s.tilt_deg > 1.0)
            .map_or(0.0, |k| run.samples[k].t);
        eprintln!(
            "two tails az {azimuth_deg}: peak {peak:.6} deg, settled {settle:.3} s, end {:.4} deg, \
             slip {:?}",
            last.tilt_deg, last.contact_slip_m
        );
        assert!(run.fell_at_s.is_none());
        // The law never tips it further than it started (to the contact's give, 1e-5°), and
        // settles it inside 1° within the study's 1.4 s.
        assert!(peak < 30.0 + 1e-3, "{peak}");
        assert!(settle < 1.45, "{settle}");
        assert!(last.tilt_deg < 1.0, "{}", last.tilt_deg);
    }
}

#[test]
fn a_coarse_contact_step_is_a_blow_up_not_a_fall() {
    let options = MonopodOptions {
        base: BaseMode::Contact,
        correction_deg: 30.0,
        dt_s: 0.05,
        ..Default::default()
    };
    let (run, error) = monopod(MonopodTail::Aerotail, options).run_to_failure(1.0);
    let Some(RobotError::BlowUp(b)) = error else {
        panic!("{error:?}");
    };
    eprintln!("{b}");
    assert_eq!(run.samples.len(), b.step);
    assert!(run.samples.iter().all(|s| s.is_finite()));
    assert!(run.fell_at_s.is_none());
}
