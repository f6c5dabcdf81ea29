//! The stiff light tail and the stand-alone tails: why drag is implicit, and its steady state.

use rapier3d::prelude::*;

use super::standalone::{InducersSection, StandaloneScene};
use crate::drag::*;

/// The stiff case: a 0.1 g rod of Table I geometry (l2 = 5 cm, two 5 cm² faces,
/// `C_D` = 2), no rotor, under 0.01 N·m: `It/(2kω∞)` ≈ 1.1 ms.
fn light_tail(dt_s: f64, duration_s: f64) -> StandaloneScene {
    let mut s = StandaloneScene::table_one();
    s.tail.mass_kg = 1e-4;
    s.tail.rotor_inertia_kg_m2 = 0.0;
    s.run.dt_s = dt_s;
    s.run.duration_s = duration_s;
    s
}

const OMEGA_INF: f64 = 255.551; // √(0.01 / (1.225 · 2 · 5e-4 · 0.05³)), rad/s

#[test]
fn light_tail_time_constant_is_milliseconds() {
    let s = light_tail(1e-3, 1.0);
    let k = s.rotary_drag().k_positive;
    let tc = s.inertia_kg_m2() / (2.0 * k * OMEGA_INF);
    assert!(tc > 5e-4 && tc < 2e-3, "time constant {tc} s");
    assert!((s.rotary_drag().speed_for_torque(0.01) - OMEGA_INF).abs() < 1e-3);
}

fn final_speed(scene: &StandaloneScene, integration: Integration) -> f64 {
    let run = scene.simulate(integration).unwrap();
    run.last().unwrap().speed_rad_s
}

#[test]
fn light_tail_settles_at_terminal_speed_at_game_step() {
    let w = final_speed(&light_tail(1.0 / 60.0, 2.0), Integration::BackwardEuler);
    eprintln!("0.1 g tail, dt 1/60 s: ω = {w:.3} rad/s");
    assert!((w / OMEGA_INF - 1.0).abs() < 0.005, "ω = {w} rad/s");
}

#[test]
fn light_tail_settles_at_terminal_speed_at_1ms() {
    let w = final_speed(&light_tail(1e-3, 1.0), Integration::BackwardEuler);
    eprintln!("0.1 g tail, dt 1 ms: ω = {w:.3} rad/s");
    assert!((w / OMEGA_INF - 1.0).abs() < 0.005, "ω = {w} rad/s");
}

/// The reason for the design: at 1/60 s the explicit force on the light tail neither settles at
/// √(τ/k) nor dissipates (one drag-only step from ω∞ ends faster than it started).
#[test]
fn explicit_force_fails_at_game_step() {
    let scene = light_tail(1.0 / 60.0, 2.0);
    // It gains more energy than the motor supplies: the run stops with a blow-up, not a result.
    let err = scene.simulate(Integration::Explicit).unwrap_err();
    let crate::robots::standalone::StandaloneError::BlowUp(d) = &err else {
        panic!("expected a blow-up, got {err}");
    };
    let speeds: Vec<f64> = d.partial.iter().map(|s| s.speed_rad_s).collect();
    eprintln!("explicit, 0.1 g tail, dt 1/60 s: {err}; speeds before it: {speeds:?} rad/s");
    assert!(d.blow_up.step < 5, "{err}");
    assert!(d.partial.iter().all(|s| s.speed_rad_s.is_finite()));
    assert!(err.to_string().contains("too coarse"), "{err}");

    // Drag alone, from ω∞: the explicit step overshoots through zero to a larger |ω|.
    let mut no_motor = scene;
    no_motor.motor.torque_nm = 0.0;
    for (integration, adds_energy) in [
        (Integration::Explicit, true),
        (Integration::BackwardEuler, false),
    ] {
        let (mut world, mut drag, tail) = no_motor.build().unwrap();
        drag.options.integration = integration;
        world.bodies[tail].set_angvel(Vector::Y * OMEGA_INF as f32, true);
        let it = no_motor.inertia_kg_m2();
        let e0 = 0.5 * it * OMEGA_INF * OMEGA_INF;
        drag.step_world(&mut world).unwrap();
        let e1 = 0.5 * it * (world.bodies[tail].angvel().y as f64).powi(2);
        eprintln!("{integration:?}: one drag-only step from ω∞: E {e0:.3e} -> {e1:.3e} J");
        assert_eq!(e1 > e0, adds_energy, "{integration:?}: E {e0} -> {e1}");
    }
}

#[test]
fn rw_without_inducers_has_no_drag() {
    let mut s = StandaloneScene::table_one();
    s.inducers = None;
    let run = s.simulate(Integration::BackwardEuler).unwrap();
    assert!(run.iter().all(|x| x.aero_torque_nm == 0.0));
    s.inducers = Some(InducersSection {
        area_m2: 5e-4,
        cd_front: 2.0,
        cd_back: 2.0,
    });
    assert!(
        s.simulate(Integration::BackwardEuler)
            .unwrap()
            .last()
            .unwrap()
            .aero_torque_nm
            > 0.009
    );
}

/// The light tail spinning down on its axle (drag only): its energy never rises, at any step up
/// to 1/30 s, even though the joint's forces are outside the per-body solve.
#[test]
fn light_tail_spin_down_never_gains_energy() {
    // Backward Euler lags the exact decay by O(dt/t): the tolerance shrinks with the step.
    for (dt, tolerance) in [(1.0 / 30.0, 0.25), (1.0 / 60.0, 0.15), (1e-3, 0.01)] {
        let mut scene = light_tail(dt, 1.0);
        scene.motor.torque_nm = 0.0;
        let (mut world, mut drag, tail) = scene.build().unwrap();
        world.bodies[tail].set_angvel(Vector::Y * 2.0 * OMEGA_INF as f32, true);
        let mut w = 2.0 * OMEGA_INF;
        for _ in 0..(1.0 / dt).round() as usize {
            drag.step_world(&mut world).unwrap();
            let w1 = world.bodies[tail].angvel().y as f64;
            assert!(
                w1 >= 0.0 && w1 <= w * (1.0 + 1e-6),
                "dt {dt}: ω {w} -> {w1}"
            );
            w = w1;
        }
        // Drag-only closed form: ω(t) = ω0 / (1 + k ω0 t / It).
        let (it, k) = (scene.inertia_kg_m2(), scene.rotary_drag().k_positive);
        let w0 = 2.0 * OMEGA_INF;
        let expected = w0 / (1.0 + k * w0 * 1.0 / it);
        assert!(
            (w / expected - 1.0).abs() < tolerance,
            "dt {dt}: ω(1 s) {w} vs {expected}"
        );
    }
}

/// Regression: the per-body solve predicts a tail on an axle sagging `g dt` under gravity; at
/// low speed that sag dominates its faces' airspeed and adds a spurious linear damping
/// (`4 c g dt l² / It`, 12/s for the light tail at 1/60 s). Estimating the joint's force from
/// the last step removes it.
#[test]
fn jointed_tail_is_not_damped_by_its_predicted_sag() {
    let scene = light_tail(1.0 / 60.0, 1.0);
    let (it, k) = (scene.inertia_kg_m2(), scene.rotary_drag().k_positive);
    let w0 = 5.0;
    let expected = w0 / (1.0 + k * w0 * 1.0 / it);
    let mut finals = Vec::new();
    for estimate in [true, false] {
        let mut s = scene;
        s.motor.torque_nm = 0.0;
        let (mut world, mut drag, tail) = s.build().unwrap();
        drag.options.estimate_constraint_forces = estimate;
        world.bodies[tail].set_angvel(Vector::Y * w0 as f32, true);
        for _ in 0..60 {
            drag.step_world(&mut world).unwrap();
        }
        finals.push(world.bodies[tail].angvel().y as f64);
    }
    eprintln!(
        "ω(1 s) from 5 rad/s: with estimate {:.4}, without {:.4}, closed form {expected:.4}",
        finals[0], finals[1]
    );
    assert!(
        (finals[0] / expected - 1.0).abs() < 0.05,
        "{finals:?} vs {expected}"
    );
    assert!(
        finals[1] < 0.2 * expected,
        "{finals:?}: the premise (spurious damping) is gone"
    );
}
