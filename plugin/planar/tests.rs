//! Physics checks of the planar model against closed forms and invariants.

use super::*;
use crate::aero::{Air, Inducer, RotaryDrag, TipInducer};
use crate::control::{BalanceController, BodyReading, ControlModel, PdGains};
use std::f64::consts::PI;

fn table1_drag() -> RotaryDrag {
    let tip = TipInducer {
        inducer: Inducer::paper_face(),
        lever_m: 0.05,
    };
    RotaryDrag::from_inducers(&[tip, tip], Air::default())
}

fn tail(kind: TailKind, mass: f64) -> TailParams {
    TailParams {
        kind,
        mass_kg: mass,
        half_length_m: 0.05,
        rotor_mass_kg: 0.0,
        rotor_inertia_kg_m2: 0.0,
        drag: if kind == TailKind::Rw {
            RotaryDrag::default()
        } else {
            table1_drag()
        },
        geared_rotor: GearedRotor::NONE,
    }
}

fn robot(tail: TailParams) -> RobotParams {
    RobotParams {
        leg_mass_kg: 0.0,
        leg_half_length_m: 0.0406,
        body_mass_kg: 0.020,
        body_pitch_inertia_kg_m2: 0.0,
        gravity_m_s2: 9.81,
        tail,
        equations: EquationSet::Corrected,
    }
}

fn balance(
    model: &PlanarModel,
    correction_deg: f64,
    duration: f64,
    dt: f64,
    integrator: Integrator,
) -> Vec<Sample> {
    balance_result(model, correction_deg, duration, dt, integrator).unwrap()
}

fn balance_result(
    model: &PlanarModel,
    correction_deg: f64,
    duration: f64,
    dt: f64,
    integrator: Integrator,
) -> Result<Vec<Sample>, crate::planar::RunError> {
    let law = ControlModel::of(model.params());
    balance_by(model, law, correction_deg, duration, dt, integrator)
}

/// [`balance_result`] with the law's model `law` (the robot's own, or one that leaves
/// something out).
fn balance_by(
    model: &PlanarModel,
    law: ControlModel,
    correction_deg: f64,
    duration: f64,
    dt: f64,
    integrator: Integrator,
) -> Result<Vec<Sample>, crate::planar::RunError> {
    let ctl = BalanceController::new(
        PdGains {
            kp: 16.34,
            kd: 3.99,
        },
        law,
    );
    let start = PlanarState::at_rest(PI - correction_deg.to_radians());
    model.simulate(start, duration, dt, integrator, |s, _| {
        ctl.motor_torque(&BodyReading {
            theta1: s.theta1,
            omega1: s.omega1,
            motor_speed: s.motor_speed(),
        })
    })
}

#[test]
fn dragged_tail_reaches_terminal_speed_along_tanh() {
    let mut t = tail(TailKind::MassDrag, 0.010);
    t.rotor_inertia_kg_m2 = 2.5e-7;
    let model = PlanarModel::standalone(t).unwrap();
    let tau = 0.01;
    let k = table1_drag().k_positive;
    let w_inf = (tau / k).sqrt();
    assert!((w_inf - 255.55).abs() < 0.01, "sqrt(tau/k) = {w_inf}");
    let tc = model.tail_inertia_kg_m2() / (tau * k).sqrt();
    let run = model
        .simulate(
            PlanarState::default(),
            3.0,
            1e-4,
            Integrator::Rk4,
            |_, _| tau,
        )
        .unwrap();
    let last = run.last().unwrap();
    assert!(
        (last.tail_speed - 255.55).abs() / 255.55 < 1e-3,
        "final {}",
        last.tail_speed
    );
    let worst = run
        .iter()
        .map(|s| (s.tail_speed - w_inf * (s.t / tc).tanh()).abs() / w_inf)
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "largest departure from tanh: {worst}");
    // The library's closed form (used by the Fig. 4 plot) is the same curve.
    let drag = model.params().tail.drag;
    for s in run.iter().step_by(500) {
        let closed = drag.spin_up_speed(tau, model.tail_inertia_kg_m2(), s.t);
        assert!((closed - w_inf * (s.t / tc).tanh()).abs() < 1e-12 * w_inf);
    }
    assert!((RotaryDrag::default().spin_up_speed(0.01, 1e-5, 2.0) - 2000.0).abs() < 1e-9);
}

#[test]
fn passive_pendulum_keeps_its_energy_with_rk4() {
    let mut p = robot(tail(TailKind::Rw, 0.010));
    p.leg_mass_kg = 0.004;
    let model = PlanarModel::new(p).unwrap();
    let start = PlanarState {
        theta1: 2.0,
        omega1: 0.5,
        tail_speed: 30.0,
        ..Default::default()
    };
    let e0 = model.mechanical_energy_j(&start);
    let mut s = start;
    let mut worst: f64 = 0.0;
    for _ in 0..30_000 {
        s = model.step(&s, 1e-4, Integrator::Rk4, |_, _| 0.0);
        worst = worst.max(((model.mechanical_energy_j(&s) - e0) / e0).abs());
    }
    assert!(worst < 1e-6, "relative energy drift {worst}");
}

#[test]
fn computed_torque_gives_the_same_body_trajectory_for_both_tails() {
    let rw = PlanarModel::new(robot(tail(TailKind::Rw, 0.010))).unwrap();
    let aero = PlanarModel::new(robot(tail(TailKind::Aerotail, 0.0))).unwrap();
    let a = balance(&rw, 90.0, 3.0, 1e-4, Integrator::Rk4);
    let b = balance(&aero, 90.0, 3.0, 1e-4, Integrator::Rk4);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x.theta1 - y.theta1).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "body trajectories differ by {worst} rad");
    // ...while the torques do differ (the RW carries its own mass).
    assert!((a[0].tau_motor - b[0].tau_motor).abs() > 1e-3);
}

#[test]
fn massless_aerotail_speed_is_the_algebraic_root_at_every_step() {
    let model = PlanarModel::new(robot(tail(TailKind::Aerotail, 0.0))).unwrap();
    let k = table1_drag().k_positive;
    let run = balance(&model, 90.0, 3.0, 1e-4, Integrator::Rk4);
    for s in &run {
        let expect = s.tau_motor.signum() * (s.tau_motor.abs() / k).sqrt();
        assert!(
            (s.tail_speed - expect).abs() <= 1e-12 * expect.abs().max(1.0),
            "t = {}",
            s.t
        );
        assert!((s.tau_aero - s.tau_motor).abs() <= 1e-15 + 1e-12 * s.tau_motor.abs());
    }
    // The paper's 355 rad/s example peak (docs/model.md §4 fits l1 to it).
    let peak = run.iter().map(|s| s.tail_speed.abs()).fold(0.0, f64::max);
    assert!((peak - 355.0).abs() < 1.0, "peak tail speed {peak}");
}

#[test]
fn mass_drag_tail_tends_to_the_massless_aerotail() {
    let ideal = balance(
        &PlanarModel::new(robot(tail(TailKind::Aerotail, 0.0))).unwrap(),
        90.0,
        1.0,
        1e-5,
        Integrator::Rk4,
    );
    let mut errors = Vec::new();
    for mass in [1e-3, 1e-4, 1e-5] {
        let model = PlanarModel::new(robot(tail(TailKind::MassDrag, mass))).unwrap();
        let run = balance(&model, 90.0, 1.0, 1e-5, Integrator::Rk4);
        // RMS over the run: near a torque reversal the ideal speed √(|τ|/K) has an infinite
        // slope, so the massive tail lags most there, but only briefly.
        let sq: f64 = run
            .iter()
            .zip(&ideal)
            .map(|(s, i)| (s.tail_speed - i.tail_speed).powi(2))
            .sum();
        errors.push((sq / run.len() as f64).sqrt());
    }
    // The lag shrinks like √m (t_c = It/√(τK) ∝ m): a factor ≈ √10 per decade of mass.
    assert!(
        errors[0] / errors[1] > 2.5 && errors[1] / errors[2] > 2.5,
        "{errors:?}"
    );
    assert!(
        errors[2] < 5.0,
        "1e-5 kg tail departs by {} rad/s RMS ({errors:?})",
        errors[2]
    );
}

#[test]
fn integrators_converge_at_their_orders() {
    let model = PlanarModel::new(robot(tail(TailKind::Rw, 0.010))).unwrap();
    let reference = balance(&model, 90.0, 1.0, 1e-5, Integrator::Rk4)
        .last()
        .unwrap()
        .theta1;
    let err = |dt: f64, i: Integrator| {
        (balance(&model, 90.0, 1.0, dt, i).last().unwrap().theta1 - reference).abs()
    };
    for (integrator, order, dt) in [
        (Integrator::Euler, 1.0, 1e-3),
        (Integrator::SemiImplicitEuler, 1.0, 1e-3),
        (Integrator::Rk4, 4.0, 2e-2),
    ] {
        let observed = (err(dt, integrator) / err(dt / 2.0, integrator)).log2();
        assert!(
            (observed - order).abs() < 0.15,
            "{integrator:?}: order {observed}"
        );
    }
}

#[test]
fn bad_parameters_are_rejected_naming_the_field() {
    let mut p = robot(tail(TailKind::Rw, 0.010));
    p.body_mass_kg = -1.0;
    assert!(PlanarModel::new(p)
        .unwrap_err()
        .to_string()
        .contains("robot.body_mass_kg"));
    let mut p = robot(tail(TailKind::Rw, 0.010));
    p.leg_half_length_m = 0.0;
    assert!(PlanarModel::new(p)
        .unwrap_err()
        .to_string()
        .contains("leg_half_length_m"));
    let mut p = robot(tail(TailKind::Rw, f64::NAN));
    assert!(PlanarModel::new(p)
        .unwrap_err()
        .to_string()
        .contains("tail.mass_kg"));
    p.tail = tail(TailKind::Aerotail, 0.01);
    assert!(PlanarModel::new(p)
        .unwrap_err()
        .to_string()
        .contains("massless"));
}

#[test]
fn a_coarse_step_on_a_stiff_tail_is_a_blow_up_with_the_finite_samples_kept() {
    // A 0.1 g dragged tail at 8.3 ms: its drag time constant is under a millisecond.
    let model = PlanarModel::new(robot(tail(TailKind::MassDrag, 0.0001))).unwrap();
    let err = balance_result(&model, 90.0, 3.0, 0.0083, Integrator::Rk4).unwrap_err();
    let crate::planar::RunError::Diverged(d) = &err else {
        panic!("{err}");
    };
    assert!(d.partial.iter().all(|s| s.is_finite()) && !d.partial.is_empty());
    assert_eq!(d.partial.len(), d.blow_up.step);
    let text = err.to_string();
    assert!(
        text.contains("planar engine") && text.contains("too coarse for this tail"),
        "{text}"
    );
    // The same tail at 10 µs runs to the end, and the energy never leaves the envelope.
    assert!(balance_result(&model, 90.0, 0.2, 1e-5, Integrator::Rk4).is_ok());
}

#[test]
fn runs_longer_than_the_recording_limit_are_refused_before_allocating() {
    let model = PlanarModel::new(robot(tail(TailKind::Rw, 0.010))).unwrap();
    let err = model
        .simulate(
            PlanarState::at_rest(PI),
            100.0,
            1e-9,
            Integrator::Rk4,
            |_, _| 0.0,
        )
        .unwrap_err();
    assert!(
        matches!(err, crate::planar::RunError::TooManySteps { .. }),
        "{err}"
    );
    for (d, dt) in [
        (f64::NAN, 1e-3),
        (1.0, 0.0),
        (1.0, -1e-3),
        (f64::INFINITY, 1e-3),
    ] {
        let e = model.simulate(PlanarState::default(), d, dt, Integrator::Rk4, |_, _| 0.0);
        assert!(
            matches!(e, Err(crate::planar::RunError::Invalid(_))),
            "{d} {dt}"
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 64, ..Default::default() })]
    /// With no motor and no drag (a reaction wheel spinning freely), any robot keeps its energy:
    /// RK4's drift stays below 1e-6 of the energy scale over 2 s, for masses from 1 g to 10 kg,
    /// legs from 1 cm to 1 m, and any start.
    #[test]
    fn any_passive_robot_keeps_its_energy(
        leg_mass in 0.0f64..2.0,
        body_mass_log in -3.0f64..1.0,
        tail_mass_log in -3.0f64..0.0,
        half_length_log in -2.0f64..0.0,
        tail_half_log in -2.0f64..-0.5,
        theta1 in 0.0f64..(2.0 * PI),
        omega1 in -5.0f64..5.0,
        tail_speed in -300.0f64..300.0,
    ) {
        let mut t = tail(TailKind::Rw, 10f64.powf(tail_mass_log));
        t.half_length_m = 10f64.powf(tail_half_log);
        let mut p = robot(t);
        p.leg_mass_kg = leg_mass;
        p.body_mass_kg = 10f64.powf(body_mass_log);
        p.leg_half_length_m = 10f64.powf(half_length_log);
        let model = PlanarModel::new(p).unwrap();
        let start = PlanarState { theta1, omega1, tail_speed, ..Default::default() };
        // The energy scale: the potential range plus the kinetic energy at the start.
        let scale = 2.0 * p.gravity_coefficient_nm()
            + (model.mechanical_energy_j(&start) - p.potential_energy_j(theta1)).abs();
        // The step resolves the pendulum's own time scale sqrt(Jb / G).
        let period = (model.body_inertia_kg_m2() / p.gravity_coefficient_nm()).sqrt();
        let dt = (period / 200.0).min(1e-3);
        let duration = (2.0f64).min(2e5 * dt);
        let run = model
            .simulate(start, duration, dt, Integrator::Rk4, |_, _| 0.0)
            .unwrap();
        let e0 = model.mechanical_energy_j(&start);
        for s in run.iter().step_by(97) {
            let st = PlanarState { theta1: s.theta1, omega1: s.omega1, tail_speed: s.tail_speed, ..Default::default() };
            let drift = (model.mechanical_energy_j(&st) - e0).abs() / scale;
            proptest::prop_assert!(drift < 1e-6, "drift {drift} at t = {}", s.t);
        }
    }
}

/// A geared rotor of the CubeMars AK80-9's size: `I` 5.79e-5 kg·m² behind a 9:1 gear.
fn ak80_rotor() -> GearedRotor {
    GearedRotor {
        inertia_kg_m2: 579e-7,
        ratio: 9.0,
    }
}

/// A 2 kg robot in zero gravity with a wheel of `mass` kg (0: none) on [`ak80_rotor`].
fn geared_wheel_in_zero_gravity(mass: f64) -> (PlanarModel, GearedRotor) {
    let rotor = ak80_rotor();
    let mut t = tail(TailKind::Rw, mass);
    t.geared_rotor = rotor;
    let mut p = robot(t);
    p.gravity_m_s2 = 0.0;
    p.body_mass_kg = 2.0;
    (PlanarModel::new(p).unwrap(), rotor)
}

/// A geared motor, no tail, no gravity, the body free on its pivot, a constant current: the
/// body feels the stator's `−k_t i`, not the output's `−N k_t i` (the rotor takes the rest),
/// and the rotor's momentum `I ψ̇` is `k_t i t`; the total `Jb ω1 + I ψ̇` stays 0.
#[test]
fn a_geared_motor_without_a_tail_turns_the_body_by_the_stators_torque_alone() {
    let (model, rotor) = geared_wheel_in_zero_gravity(0.0);
    let (kt, i) = (0.095, 0.5);
    let tau = rotor.ratio * kt * i;
    let jb = model.body_inertia_kg_m2();
    let run = model
        .simulate(
            PlanarState::at_rest(PI),
            1.0,
            1e-3,
            Integrator::Rk4,
            |_, _| tau,
        )
        .unwrap();
    for s in run.iter().step_by(100) {
        let want = -kt * i * s.t / jb;
        assert!(
            (s.omega1 - want).abs() <= 1e-9 * want.abs().max(1e-9),
            "t {}: body rate {} against -k_t i t / Jb = {want}",
            s.t,
            s.omega1
        );
        let psi = rotor.rate_rad_s(s.omega1, s.tail_speed);
        let h = rotor.inertia_kg_m2 * psi;
        assert!(
            (h - kt * i * s.t).abs() <= 1e-9 * (kt * i * s.t).max(1e-12),
            "t {}: rotor momentum {h} against k_t i t",
            s.t
        );
        assert!((jb * s.omega1 + h).abs() < 1e-12, "total momentum");
    }
    // Lumped as `N² I` turning with the tail, the body would turn N times faster.
    let lumped = -tau / jb;
    let last = run.last().unwrap();
    assert!((last.omega1 / lumped - 1.0 / rotor.ratio).abs() < 1e-9);
}

/// Through a spin-up and a stop of a geared reaction wheel in zero gravity, the angular
/// momentum `Jb ω1 + It φ̇ + I ψ̇` (about the pivot) stays 0, and the energy the motor put in
/// is the kinetic energy with the rotor's `½ I ψ̇²`.
#[test]
fn a_geared_wheel_keeps_the_robots_momentum_and_energy_through_a_spin_up() {
    let (model, rotor) = geared_wheel_in_zero_gravity(0.05);
    let it = model.tail_inertia_kg_m2() - rotor.spin_inertia_kg_m2();
    let jb = model.body_inertia_kg_m2();
    let torque = |t: f64| if t < 0.5 { 0.4 } else { -0.4 };
    let mut s = PlanarState::at_rest(PI);
    let dt = 1e-4;
    for k in 0..10_000 {
        let tau = torque(k as f64 * dt);
        s = model.step(&s, dt, Integrator::Rk4, |_, _| tau);
        let h = jb * s.omega1
            + it * s.tail_speed
            + rotor.inertia_kg_m2 * rotor.rate_rad_s(s.omega1, s.tail_speed);
        assert!(h.abs() < 1e-12, "step {k}: momentum {h}");
        let kinetic = model.mechanical_energy_j(&s) - model.params().potential_energy_j(s.theta1);
        let by_parts = 0.5 * jb * s.omega1 * s.omega1
            + 0.5 * it * s.tail_speed * s.tail_speed
            + 0.5 * rotor.inertia_kg_m2 * rotor.rate_rad_s(s.omega1, s.tail_speed).powi(2);
        assert!((kinetic - by_parts).abs() <= 1e-12 * by_parts.max(1e-12));
        assert!(
            (kinetic - s.energy_signed).abs() <= 1e-7 * s.energy_abs.max(1e-12),
            "step {k}: kinetic {kinetic} J against the motor's {} J",
            s.energy_signed
        );
    }
}

/// The computed-torque law cancels a geared rotor's own reaction: with the AK80-9's rotor on
/// a dragged tail, the body's trajectory is the one without any rotor (both `θ̈1 = α_in`),
/// while the law that ignores the rotor's term departs from it.
#[test]
fn the_law_gives_the_same_body_trajectory_with_a_geared_rotor() {
    let mut bare = tail(TailKind::MassDrag, 0.010);
    bare.rotor_inertia_kg_m2 = 2.5e-7;
    let mut geared = bare;
    geared.geared_rotor = GearedRotor {
        inertia_kg_m2: 2e-8,
        ratio: 9.0,
    };
    let mut p = robot(bare);
    p.body_mass_kg = 0.2;
    let (a, b) = (
        PlanarModel::new(p).unwrap(),
        PlanarModel::new(RobotParams { tail: geared, ..p }).unwrap(),
    );
    let (ra, rb) = (
        balance(&a, 10.0, 2.0, 1e-4, Integrator::Rk4),
        balance(&b, 10.0, 2.0, 1e-4, Integrator::Rk4),
    );
    let worst = ra
        .iter()
        .zip(&rb)
        .map(|(x, y)| (x.theta1 - y.theta1).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "largest body departure: {worst} rad");
    // The rotor matters: the same law with the rotor's term left out is off.
    let mut naive = ControlModel::of(b.params());
    naive.geared_rotor = None;
    let rn = balance_by(&b, naive, 10.0, 2.0, 1e-4, Integrator::Rk4).unwrap();
    let off = ra
        .iter()
        .zip(&rn)
        .map(|(x, y)| (x.theta1 - y.theta1).abs())
        .fold(0.0, f64::max);
    assert!(
        off > 1e3 * worst.max(1e-12),
        "the rotor's term changes nothing: {off} rad"
    );
}

/// The passive pendulum with a geared wheel keeps its energy, `½ I ψ̇²` included.
#[test]
fn passive_pendulum_with_a_geared_rotor_keeps_its_energy() {
    let mut t = tail(TailKind::Rw, 0.010);
    t.geared_rotor = GearedRotor {
        inertia_kg_m2: 1e-7,
        ratio: 5.0,
    };
    let model = PlanarModel::new(robot(t)).unwrap();
    let start = PlanarState {
        theta1: 2.0,
        omega1: 0.5,
        tail_speed: 30.0,
        ..Default::default()
    };
    let e0 = model.mechanical_energy_j(&start);
    let run = model
        .simulate(start, 2.0, 1e-4, Integrator::Rk4, |_, _| 0.0)
        .unwrap();
    let mut s = start;
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        s = model.step(&s, 1e-4, Integrator::Rk4, |_, _| 0.0);
        worst = worst.max((model.mechanical_energy_j(&s) - e0).abs() / e0.abs());
    }
    assert!(worst < 1e-9, "relative energy drift {worst}");
    // Coupled through the rotor, the tail's speed is not constant as it is without one.
    assert!(run.iter().any(|x| (x.tail_speed - 30.0).abs() > 1e-3));
}
