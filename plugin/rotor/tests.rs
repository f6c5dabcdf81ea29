//! The rotor against closed forms and invariants.

use super::*;
use crate::aero::RotaryDrag;
use nalgebra::Vector3;

/// A world without gravity, stepping at `dt` s.
fn world(dt: f64) -> PhysicsWorld {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::ZERO;
    w.integration_parameters.dt = dt as Real;
    w
}

/// A carrier: a ball of `mass` kg and radius `r` m (isotropic, so rapier's own gyroscopic
/// term is zero whatever it does).
fn ball(w: &mut PhysicsWorld, body: RigidBodyBuilder, mass: f64, r: f64) -> RigidBodyHandle {
    let h = w.insert_body(body);
    let c = ColliderBuilder::ball(r as Real).mass(mass as Real).build();
    w.insert_collider(c, Some(h));
    w.bodies[h].recompute_mass_properties_from_colliders(&w.colliders);
    h
}

/// One face of the paper's size at `lever` m on the rotor's `x`, its normal along the
/// direction a positive spin moves it (`+y`).
fn face_at(lever: f64) -> RotorFace {
    RotorFace {
        inducer: Inducer::TABLE_I,
        pose: Isometry3::from_parts(
            Translation3::new(lever, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2),
        ),
    }
}

/// Puts `spec` on `carrier` (a good spec: the insert must succeed).
fn put(
    w: &mut PhysicsWorld,
    rotors: &mut RotorSet,
    carrier: RigidBodyHandle,
    spec: RotorSpec,
) -> RotorHandle {
    rotors
        .insert(
            carrier,
            spec,
            &mut w.bodies,
            &mut w.colliders,
            &w.multibody_joints,
        )
        .unwrap()
}

/// The angular momentum of `carrier` and its rotors about the carrier's centre of mass, world.
fn total_momentum(w: &PhysicsWorld, rotors: &RotorSet, carrier: RigidBodyHandle) -> Vector3<f64> {
    let rb = &w.bodies[carrier];
    world_inertia(rb, &isometry_of(rb.position())) * v64(rb.angvel())
        + rotors.momentum_world(&w.bodies)
}

fn step(w: &mut PhysicsWorld, rotors: &mut RotorSet, n: usize) {
    for _ in 0..n {
        rotors.step_world(w);
    }
}

/// On a fixed carrier, a face-driven rotor under a constant motor torque spins up along
/// `√(u/K) tanh(t √(uK)/J_s)` to the terminal speed `√(u/K)`, `K = ½ ρ C_D A l³`; at a game
/// step (1/60 s) the linearly implicit spin stays stable and lands on the terminal speed.
#[test]
fn a_rotor_spins_up_along_tanh_to_its_terminal_speed() {
    let (lever, js, u) = (0.05, 2.5e-7, 0.01);
    let air = Air::default();
    let k = Inducer::TABLE_I.rotary_coefficient(lever, 2.0, air);
    let w_inf = (u / k).sqrt();
    let drag = RotaryDrag {
        k_positive: k,
        k_negative: k,
    };
    for (dt, tol_path) in [(1e-4, 2e-3), (1.0 / 60.0, f64::INFINITY)] {
        let mut w = world(dt);
        let carrier = ball(&mut w, RigidBodyBuilder::fixed(), 1.0, 0.01);
        let mut rotors = RotorSet::new();
        let spec = RotorSpec {
            axis: Vector3::z(),
            centre_m: Vector3::zeros(),
            mass_kg: 0.01,
            spin_inertia_kg_m2: js,
            transverse_inertia_kg_m2: 0.5 * js,
            faces: vec![face_at(lever)],
        };
        let h = put(&mut w, &mut rotors, carrier, spec);
        rotors.set_motor_torque(h, u).unwrap();
        let steps = (2.0 / dt).round() as usize;
        let mut worst: f64 = 0.0;
        for i in 1..=steps {
            step(&mut w, &mut rotors, 1);
            let s = rotors.get(h).unwrap().spin_rad_s();
            let want = drag.spin_up_speed(u, js, i as f64 * dt);
            worst = worst.max((s - want).abs() / w_inf);
        }
        let s = rotors.get(h).unwrap().spin_rad_s();
        assert!(
            (s - w_inf).abs() < 1e-9 * w_inf,
            "dt {dt}: terminal {s} against sqrt(u/K) = {w_inf}"
        );
        assert!(worst < tol_path, "dt {dt}: departure from tanh {worst}");
        let last = rotors.get(h).unwrap().last_step();
        assert!((last.drag_torque_nm + u).abs() < 1e-6 * u, "{last:?}");
    }
}

/// In free space a reaction wheel spun up by its motor turns its carrier the other way: the
/// total angular momentum `I_b ω + J_s s a` stays zero, so `ω = −J_s s / I_b` at every step,
/// and the motor speed is `s − ω`.
#[test]
fn a_wheel_in_free_space_keeps_the_total_momentum_at_zero() {
    let dt = 1.0 / 60.0;
    let mut w = world(dt);
    let (m, r) = (1.0, 0.1);
    let carrier = ball(&mut w, RigidBodyBuilder::dynamic(), m, r);
    let mut rotors = RotorSet::new();
    let (js, mw) = (1e-4, 0.2);
    let h = rotors
        .insert(
            carrier,
            RotorSpec::wheel(Vector3::z(), Vector3::zeros(), mw, js),
            &mut w.bodies,
            &mut w.colliders,
            &w.multibody_joints,
        )
        .unwrap();
    // The carrier holds the rotor's mass and transverse moment, not its axial one.
    let ib = 0.4 * m * r * r;
    let got = crate::rapier::inertia::BodyMassProperties::of_body(&w.bodies[carrier]);
    assert!((got.mass_kg - (m + mw)).abs() < 1e-6);
    let i = got.inertia_com_local_kg_m2;
    assert!((i.z_axis.z - ib).abs() < 1e-6 * ib, "{i:?}");
    assert!((i.x_axis.x - ib - 0.5 * js).abs() < 1e-6 * ib, "{i:?}");
    // The balance below holds with the moment rapier integrates (its f32 principal axes).
    let ib = i.z_axis.z;
    for k in 0..240 {
        rotors
            .set_motor_torque(h, if k < 120 { 0.02 } else { -0.01 })
            .unwrap();
        step(&mut w, &mut rotors, 1);
        let s = rotors.get(h).unwrap().spin_rad_s();
        let omega = w.bodies[carrier].angvel().z as f64;
        // rapier's f32 rate: the same torque impulses on the bare ball (no rotor) leave its
        // rate 6.6e-6 above their sum over I after 60 steps, so 2e-5 of the momentum.
        assert!(
            (ib * omega + js * s).abs() < 2e-5 * js * s.abs().max(1.0),
            "step {k}: I_b w + J_s s = {}",
            ib * omega + js * s
        );
    }
    // Spun up by 0.02 N m for 2 s, slowed by 0.01 N m for 2 s: s = (0.04 − 0.02)/J_s.
    let s = rotors.get(h).unwrap().spin_rad_s();
    assert!((s - 0.02 / js).abs() < 1e-6 * s, "{s}");
}

/// Torque-free in space, a carrier tumbling about an axis across a fast-spinning wheel keeps
/// the system's angular momentum vector (`I_b ω + J_s s a`, world frame) at the game step: the
/// wheel nutates the carrier and nothing is lost. This is what rapier's multibody does not do
/// with the wheel as a link (`upstream_rapier_multibody_loses_the_angular_momentum_of_a_
/// spinning_link`), and why the tails become rotors.
#[test]
fn a_spinning_wheel_on_a_tumbling_carrier_keeps_the_angular_momentum() {
    for dt in [1.0 / 60.0, 1e-3] {
        let mut w = world(dt);
        let (m, r) = (1.0, 0.1);
        let carrier = ball(
            &mut w,
            RigidBodyBuilder::dynamic().angvel(AngVector::new(1.0, 0.0, 0.0)),
            m,
            r,
        );
        let mut rotors = RotorSet::new();
        let js = 1e-4;
        // No transverse moment: the carrier stays a ball, whose own rotation rapier
        // integrates exactly (rapier leaves out the gyroscopic term of an unequal body).
        let spec = RotorSpec {
            transverse_inertia_kg_m2: 0.0,
            ..RotorSpec::wheel(Vector3::z(), Vector3::zeros(), 0.0, js)
        };
        let h = put(&mut w, &mut rotors, carrier, spec);
        // J_s s / I = 4 rad/s: the two-tail robot's tails at 600 rad/s on its body.
        rotors.set_state(h, 160.0, 0.0).unwrap();
        let total = |w: &PhysicsWorld, rotors: &RotorSet| total_momentum(w, rotors, carrier);
        let energy = |w: &PhysicsWorld| {
            let rb = &w.bodies[carrier];
            let om = v64(rb.angvel());
            0.5 * om.dot(&(world_inertia(rb, &isometry_of(rb.position())) * om))
        };
        let (h0, e0) = (total(&w, &rotors), energy(&w));
        let steps = (3.0 / dt).round() as usize;
        let mut worst: f64 = 0.0;
        let mut turned: f64 = 0.0;
        for _ in 0..steps {
            step(&mut w, &mut rotors, 1);
            worst = worst.max((total(&w, &rotors) - h0).norm() / h0.norm());
            turned = turned.max((v64(w.bodies[carrier].angvel()) - Vector3::x()).norm());
        }
        let e = energy(&w);
        // Measured: 1.4e-4 of the momentum at 1/60 s and 6.8e-6 at 1 ms over the 3 s (rapier's
        // multibody with the wheel as a link: 0.86 % a second at 1 ms and four sub-steps), and
        // the carrier's energy within 1.1e-7 and 5.2e-6 (rapier's f32 rates).
        let bound = if dt > 1e-2 { 1e-3 } else { 1e-4 };
        assert!(worst < bound, "dt {dt}: momentum drift {worst}");
        assert!(
            (e - e0).abs() < 2e-5 * e0,
            "dt {dt}: the carrier's energy went {e0} -> {e}"
        );
        assert!(turned > 0.1, "the wheel nutates the carrier: {turned}");
        let s = rotors.get(h).unwrap().spin_rad_s();
        assert!((s - 160.0).abs() < 1e-9, "no torque on the wheel: {s}");
    }
}

/// Bad specs are refused naming the field; a multibody link and an unknown body are refused
/// as carriers; removing a rotor gives its mass back.
#[test]
fn bad_rotors_are_refused_and_removal_restores_the_carrier() {
    let mut w = world(1e-3);
    let carrier = ball(&mut w, RigidBodyBuilder::dynamic(), 1.0, 0.1);
    let mut rotors = RotorSet::new();
    let good = RotorSpec::wheel(Vector3::z(), Vector3::zeros(), 0.1, 1e-4);
    for (spec, field) in [
        (
            RotorSpec {
                axis: Vector3::zeros(),
                ..good.clone()
            },
            "axis",
        ),
        (
            RotorSpec {
                spin_inertia_kg_m2: 0.0,
                ..good.clone()
            },
            "spin_inertia_kg_m2",
        ),
        (
            RotorSpec {
                mass_kg: f64::NAN,
                ..good.clone()
            },
            "mass_kg",
        ),
    ] {
        let e = rotors
            .insert(
                carrier,
                spec,
                &mut w.bodies,
                &mut w.colliders,
                &w.multibody_joints,
            )
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{e}");
    }
    let before = crate::rapier::inertia::BodyMassProperties::of_body(&w.bodies[carrier]);
    let h = put(&mut w, &mut rotors, carrier, good.clone());
    assert!(rotors.set_motor_torque(h, f64::INFINITY).is_err());
    rotors.remove(h, &mut w.bodies, &mut w.colliders).unwrap();
    let after = crate::rapier::inertia::BodyMassProperties::of_body(&w.bodies[carrier]);
    assert!((after.mass_kg - before.mass_kg).abs() < 1e-6);
    assert!(matches!(
        rotors.remove(h, &mut w.bodies, &mut w.colliders),
        Err(RotorError::NoRotor(_))
    ));
    // A link of a multibody.
    let root = ball(&mut w, RigidBodyBuilder::dynamic(), 1.0, 0.1);
    let link = ball(&mut w, RigidBodyBuilder::dynamic(), 1.0, 0.1);
    let joint = RevoluteJointBuilder::new(Vector::Z).build();
    w.insert_multibody_joint(root, link, joint);
    let e = rotors
        .insert(
            link,
            good,
            &mut w.bodies,
            &mut w.colliders,
            &w.multibody_joints,
        )
        .unwrap_err();
    assert!(matches!(e, RotorError::MultibodyCarrier(_)), "{e}");
}

/// Upstream: rapier 0.36's implicit gyroscopic correction (on by default) adds energy to a
/// ball whose rate is turned from outside, as a rotor's gyroscopic impulse turns its carrier's:
/// turned by 4 mrad a step at 1 ms, its `|ω|` grows 8e-4 over 2000 steps with the correction
/// and 3e-7 without (an isotropic body has no gyroscopic term at all). [`RotorSet::insert`]
/// therefore turns the correction off on a carrier and integrates the carrier's own
/// `ω × I ω` with the rotor's term. When this fails, upstream keeps the energy and the
/// workaround can go.
#[test]
fn upstream_rapier_gyroscopic_correction_adds_energy_to_a_turned_ball() {
    let grow = |gyro: bool| {
        let mut w = world(1e-3);
        let carrier = ball(
            &mut w,
            RigidBodyBuilder::dynamic()
                .angvel(AngVector::new(1.0, 0.0, 0.0))
                .gyroscopic_forces_enabled(gyro),
            1.0,
            0.1,
        );
        for _ in 0..2000 {
            let om = v64(w.bodies[carrier].angvel());
            let turned = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 4e-3) * om;
            w.bodies[carrier].set_angvel(v_to(turned), true);
            w.step();
        }
        v64(w.bodies[carrier].angvel()).norm() - 1.0
    };
    let (with, without) = (grow(true), grow(false));
    assert!(without.abs() < 1e-6, "without the correction: {without}");
    assert!(
        with > 5e-4,
        "with it: {with} (upstream fixed: drop the workaround)"
    );
}

/// The upstream multibody test's robot with its tail as a rotor
/// (`upstream_rapier_multibody_loses_the_angular_momentum_of_a_spinning_link`): the tipped
/// 20 g leg, its 0.1 g tail spun by 1 mN·m for 50 ms to about 600 rad/s, the leg pushed about
/// `y` for 20 ms, then nothing. The multibody drifts by 3.7 % of the tail's spin momentum over
/// the second at one sub-step and 0.86 % at four; the rotor keeps it to 9.1e-5 and 9.7e-5
/// (the same at both: the rotor's step does not sub-step, and this is rapier's f32 rates).
#[test]
fn the_upstream_spinning_tail_as_a_rotor_keeps_its_momentum() {
    for substeps in [1, 4] {
        let mut w = world(1e-3);
        w.integration_parameters.num_solver_iterations = substeps;
        let leg = w.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, 0.0, 0.08))
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    0.02,
                    Vector::new(1.3e-4, 1.3e-4, 2e-6),
                ))
                .can_sleep(false),
        );
        let mut rotors = RotorSet::new();
        // The rod along the tail's y: 8.3e-8 about its axle x, 1e-10 along it, 8.3e-8 across.
        let h = put(
            &mut w,
            &mut rotors,
            leg,
            RotorSpec {
                axis: Vector3::x(),
                centre_m: Vector3::new(0.0, 0.0, 0.08),
                mass_kg: 1e-4,
                spin_inertia_kg_m2: 8.3e-8,
                transverse_inertia_kg_m2: 0.5 * (1e-10 + 8.3e-8),
                faces: Vec::new(),
            },
        );
        let total = |w: &PhysicsWorld, rotors: &RotorSet| total_momentum(w, rotors, leg);
        let (mut reference, mut drift) = (None, 0.0f64);
        for step in 0..1000 {
            rotors
                .set_motor_torque(h, if step < 50 { 1e-3 } else { 0.0 })
                .unwrap();
            if step < 20 {
                w.bodies[leg].reset_torques(true);
                w.bodies[leg].add_torque(Vector::new(0.0, 2e-3, 0.0), true);
            } else {
                w.bodies[leg].reset_torques(true);
            }
            rotors.step_world(&mut w);
            if step >= 20 {
                let l = total(&w, &rotors);
                let l0 = *reference.get_or_insert(l);
                let spin = 8.3e-8 * rotors.get(h).unwrap().spin_rad_s().abs();
                drift = drift.max((l - l0).norm() / spin.max(1e-12));
            }
        }
        let s = rotors.get(h).unwrap().spin_rad_s();
        assert!((s - 1e-3 * 0.05 / 8.3e-8).abs() < 1.0, "spun to {s} rad/s");
        assert!(drift < 2e-4, "{substeps} sub-steps: drift {drift}");
    }
}

/// The exact spin of `J ṡ = b − K s|s|` against RK4 at a fine step: spin-up along `tanh`,
/// spin-down from above the terminal speed along `coth`, a reversal through zero along `tan`
/// and on, and no drive.
#[test]
fn the_spin_under_quadratic_drag_is_the_closed_form() {
    let (j, k) = (8.3e-8, 9.2e-8);
    let rk4 = |s0: f64, b: f64, t: f64| {
        let f = |s: f64| (b - k * s * s.abs()) / j;
        let n = 200_000;
        let h = t / n as f64;
        let mut s = s0;
        for _ in 0..n {
            let (k1, k2) = (f(s), f(s + 0.5 * h * f(s)));
            let k3 = f(s + 0.5 * h * k2);
            let k4 = f(s + h * k3);
            s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        s
    };
    for (s0, b) in [
        (0.0, 1e-3),
        (300.0, 1e-3),
        (-50.0, 1e-3),
        (200.0, -4e-3),
        (150.0, 0.0),
    ] {
        for t in [1e-4, 1e-3, 1.0 / 60.0] {
            let exact = spin_under_quadratic_drag(s0, b, k, j, t);
            let reference = rk4(s0, b, t);
            assert!(
                (exact - reference).abs() < 1e-6 * reference.abs().max(1.0),
                "s0 {s0} b {b} t {t}: {exact} vs {reference}"
            );
        }
    }
}

/// A rotor on a gram-scale carrier keeps the carrier's moments on their axes: the rotor's mass
/// and moment are added in f64 (rapier's f32 sum would sort moments below 1e-5 kg·m² onto
/// `x, y, z`, turning a thin upright leg's `diag(5.5e-7, 5.5e-7, 2e-9)` into one lying down),
/// and taking the rotor off gives the leg back.
#[test]
fn a_rotor_on_a_gram_scale_carrier_keeps_its_moments_on_their_axes() {
    use crate::rapier::BodyMassProperties;
    use rapier3d::glamx::{DMat3, DVec3};
    let mut w = world(1e-3);
    let leg = w.insert_body(RigidBodyBuilder::dynamic());
    let own = BodyMassProperties::new(
        1e-3,
        DVec3::new(0.0, 0.0, 0.04),
        DMat3::from_diagonal(DVec3::new(5.5e-7, 5.5e-7, 2e-9)),
    )
    .unwrap();
    crate::rapier::set_body_mass_properties(&mut w.bodies, &mut w.colliders, leg, &own).unwrap();
    let mut rotors = RotorSet::new();
    let spec = RotorSpec::wheel(Vector3::y(), Vector3::new(0.0, 0.0, 0.08), 1e-4, 8.3e-8);
    let h = put(&mut w, &mut rotors, leg, spec.clone());
    let expected = own.add(&spec.carried(&Vector3::y()));
    let got = BodyMassProperties::of_body(&w.bodies[leg]);
    let (e, g) = (expected.inertia(), got.inertia());
    assert!((e - g).abs().max() < 1e-12, "{e} vs {g}");
    assert!(g[(2, 2)] < 1e-7, "the leg's axis stays upright: {g}");
    rotors.remove(h, &mut w.bodies, &mut w.colliders).unwrap();
    let back = BodyMassProperties::of_body(&w.bodies[leg]).inertia();
    assert!((back - own.inertia()).abs().max() < 1e-12, "{back}");
}
