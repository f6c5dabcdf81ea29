//! The balancer against closed forms (issue 33): a tail off its line of feet (the share), the
//! feet's normal forces and a foot's lift-off, and a rolling ball foot.

use super::*;
use crate::control::DcLimit;
use crate::planar::{Integrator, PlanarModel, PlanarState};
use crate::urdf::{graft, GraftSpec, GraftTails, MonopodSpec};
use std::f64::consts::PI;

/// A bar on two feet: a 2 kg body (a 0.2 m cube's inertia) whose feet, spheres of 1 mm, sit
/// `length_m` apart along `x` and 0.3 m below it, and one grafted tail on the body's origin
/// about `(cos β, sin β, 0)` (0.05 kg, half length 0.2 m, two faces of 0.015 m² at the
/// reference `C_D`). The body carries no collider, and the tail none: only the feet touch.
fn bar_on_two_feet(length_m: f64, beta_deg: f64) -> String {
    let half = length_m / 2.0;
    let base = format!(
        r#"<robot name="bar">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0133333" iyy="0.0133333" izz="0.0133333" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="foot_0">
    <collision><geometry><sphere radius="0.001"/></geometry></collision>
  </link>
  <link name="foot_1">
    <collision><geometry><sphere radius="0.001"/></geometry></collision>
  </link>
  <joint name="body_to_foot_0" type="fixed">
    <parent link="body"/><child link="foot_0"/><origin xyz="{x0} 0 -0.3" rpy="0 0 0"/>
  </joint>
  <joint name="body_to_foot_1" type="fixed">
    <parent link="body"/><child link="foot_1"/><origin xyz="{half} 0 -0.3" rpy="0 0 0"/>
  </joint>
</robot>
"#,
        x0 = -half
    );
    let doc = UrdfDocument::parse(&base, "bar.urdf").unwrap();
    let (s, c) = beta_deg.to_radians().sin_cos();
    let spec = GraftSpec {
        link: "body".into(),
        tails: GraftTails::Pitch,
        axes: vec![Some([c, s, 0.0])],
        tail_mass_kg: 0.05,
        half_length_m: 0.2,
        inducer_area_m2: 0.015,
        mast_m: 0.0,
        clearance_m: None,
    };
    graft(&doc, &spec).unwrap().urdf
}

/// The bar on its feet (`foot_0` first), tilted `tilt_deg` about the line, with stiff gains
/// (`Kp` 100 s⁻², `Kd` 20 s⁻¹: critically damped at 10 rad/s) and the line law's target set
/// to the start's tilt, so that it holds the robot there: at rest on target the law's torque
/// on the line is gravity's moment there, `τ_line = G sin θ0`, constant.
fn held_bar(length_m: f64, beta_deg: f64, tilt_deg: f64) -> BalanceSim {
    let xml = bar_on_two_feet(length_m, beta_deg);
    let o = BalanceOptions {
        tilt_deg,
        gains: PdGains {
            kp: 100.0,
            kd: 20.0,
        },
        ..Default::default()
    };
    let support = Support::Line("foot_0".into(), "foot_1".into());
    let mut sim = BalanceSim::from_urdf_str(&xml, "bar.urdf", support, o).unwrap();
    hold_at(&mut sim, tilt_deg);
    sim
}

/// Sets the line law's target to `tilt_deg` about the line.
fn hold_at(sim: &mut BalanceSim, tilt_deg: f64) {
    match &mut sim.law.kind {
        LawKind::Line { controller, .. } => controller.target_rad = PI + tilt_deg.to_radians(),
        LawKind::Point(_) => panic!("a line support"),
    }
}

/// The drag of the bar's tail in closed form: two lumped faces at the lever `l`,
/// `K = 2 · ½ ρ C_D A l³`.
fn bar_tail_drag() -> f64 {
    let air = Air::default();
    air.density_kg_m3 * crate::reference::INDUCER.cd.front * 0.015 * 0.2f64.powi(3)
}

/// A tail 20° off its line under a constant line torque spins up to `ω∞ = √(τ_line / (K cos
/// 20°))`: the law gives it `τ_line / cos 20°`. In 3D (the bar held at 5° on its feet, 1 s, the
/// tail's `t_c = It / √(τ K)` = 0.05 s) and in the line's planar twin (the same held law, RK4 at
/// 1e-4 s), whose tail is the tail through the gear `s = cos 20°` (`It' = s² It`,
/// `K' = s³ K`): it turns at `ω∞ / s` and is read back at `s ω'`. The twin that gave its tail
/// `τ_line` with the tail's own `It` and `K` (before issue 33) spun at `√(τ_line / K)`, 3.1 %
/// slow. Measured: the twin 43.6995 rad/s read back (its own 46.504), the closed form 43.6995;
/// in 3D 43.606 rad/s, the closed form of its own line torque to 1e-5 (0.5253 N·m, 0.43 % under
/// `G sin 5°` = 0.5276 N·m: the 1 mm feet roll, `ρ/h` = 0.33 %, and the law settles 0.005°
/// short of 5°), 0.22 % under the closed form of `G sin 5°`.
#[test]
fn a_tail_off_its_line_spins_up_to_the_share_s_terminal_speed() {
    let (beta, tilt) = (20.0f64, 5.0f64);
    let sim = held_bar(0.2, beta, tilt);
    let m = sim.model().clone();
    let s = sim.twin_share(0).0;
    assert!((s - beta.to_radians().cos()).abs() < 1e-6, "share {s}");
    assert!(
        (m.axis_angle_deg - beta).abs() < 1e-4,
        "{}",
        m.axis_angle_deg
    );
    let k = bar_tail_drag();
    let drag = sim.tail_drag(0).unwrap();
    assert!((drag.k_positive / k - 1.0).abs() < 1e-6 && drag.k_negative == drag.k_positive);
    let tau_line = m.gravity_coefficient_nm * tilt.to_radians().sin();
    let w_inf = (tau_line / (k * s)).sqrt();

    // The twin, held by the same law.
    let params = sim.planar_twin(0, TailKind::MassDrag).unwrap();
    assert!((params.tail.drag.k_positive / (s.powi(3) * drag.k_positive) - 1.0).abs() < 1e-12);
    let it = m.spin_inertia_kg_m2[0];
    assert!((params.tail.inertia_kg_m2() / (s * s * it) - 1.0).abs() < 1e-9);
    let LawKind::Line { controller, .. } = sim.law.kind else {
        unreachable!()
    };
    let twin = PlanarModel::new(params).unwrap();
    let held = |st: &PlanarState, sin: f64| {
        controller.motor_torque_with_sin(
            &crate::control::BodyReading {
                theta1: st.theta1,
                omega1: st.omega1,
                motor_speed: st.motor_speed(),
            },
            sin,
        )
    };
    let start = PlanarState::at_rest(PI + tilt.to_radians());
    let run = twin
        .simulate(start, 1.0, 1e-4, Integrator::Rk4, held)
        .unwrap();
    let own = run.last().unwrap();
    let back = sim.twin_share(0).to_tail(own);
    // The twin's torque is the line's, and read back the tail's.
    assert!(
        (own.tau_motor / tau_line - 1.0).abs() < 1e-9,
        "{}",
        own.tau_motor
    );
    assert!((back.tau_motor / (tau_line / s) - 1.0).abs() < 1e-9);
    assert!(
        (own.tail_speed / (w_inf / s) - 1.0).abs() < 1e-6,
        "{} vs {}",
        own.tail_speed,
        w_inf / s
    );
    assert!((back.tail_speed / w_inf - 1.0).abs() < 1e-6);
    // The massless twin of the same faces: only K' matters.
    let ideal = sim.planar_twin(0, TailKind::Aerotail).unwrap();
    let ideal = PlanarModel::new(ideal).unwrap();
    let run_ideal = ideal
        .simulate(start, 0.2, 1e-4, Integrator::Rk4, held)
        .unwrap();
    let back_ideal = sim.twin_share(0).to_tail(run_ideal.last().unwrap());
    assert!((back_ideal.tail_speed / w_inf - 1.0).abs() < 1e-6);

    // In 3D.
    let run = sim.run(1.0).unwrap();
    assert!(run.fell_at_s.is_none());
    let last = run.samples.last().unwrap();
    let w3 = last.tail_speed_rad_s[0];
    let line = last.torque_nm[0] * s;
    let from_line = (line / (k * s)).sqrt();
    eprintln!(
        "3D {w3:.4} rad/s ({from_line:.4} from its line torque), twin {:.4} (its own {:.4}), \
         closed form {w_inf:.4}; 3D line torque {line:.5} against G sin θ0 = {tau_line:.5} N m, \
         tilt {:.4} deg",
        back.tail_speed, own.tail_speed, last.tilt_deg
    );
    // The law holds the robot where its line torque is gravity's moment: the 1 mm feet roll
    // sideways, so that is `G (1 − ρ/h) sin θ`, 0.33 % under the model's, and the law settles
    // short of its target by what its `Kp` gives back.
    assert!((line / tau_line - 1.0).abs() < 1e-2, "{line} vs {tau_line}");
    assert!(
        (w3 / from_line - 1.0).abs() < 1e-3,
        "3D {w3} vs {from_line}"
    );
    assert!((w3 / w_inf - 1.0).abs() < 5e-3, "3D {w3} vs {w_inf}");
}

/// The twin's motor is the motor through the share: for either sign of the share, its limits
/// applied to the line's torque `s τ` at the twin's speed `ω2 / s` give `s` times the motor's
/// own on `τ` at `ω2` (a torque cap, a speed cap, a DC envelope through its back-EMF and
/// current limit), with the same current; and its drag at `ω / s` is `s` times the tail's at
/// `ω` (the faces swapped when `s < 0`).
#[test]
fn the_twin_s_motor_and_drag_are_the_tail_s_through_the_share() {
    let dc = DcLimit {
        torque_constant_nm_a: 0.01,
        resistance_ohm: 2.0,
        voltage_v: 10.0,
        max_current_a: 3.0,
    };
    let motors = [
        MotorLimits {
            max_torque_nm: Some(0.02),
            max_speed_rad_s: Some(400.0),
            dc: None,
        },
        MotorLimits {
            dc: Some(dc),
            ..Default::default()
        },
    ];
    let drag = RotaryDrag {
        k_positive: 2e-6,
        k_negative: 5e-6,
    };
    for s in [0.9063, -0.9063, 1.0, -1.0] {
        let share = TailShare(s);
        for l in motors {
            let twin = share.limits(l);
            for tau in [-0.05, -0.02, -0.001, 0.0, 0.004, 0.015, 0.06] {
                for w2 in [
                    -1500.0, -600.0, -100.0, 0.0, 80.0, 399.0, 401.0, 900.0, 2500.0,
                ] {
                    let tail = l.apply(tau, w2);
                    let line = twin.apply(s * tau, w2 / s);
                    assert!(
                        (line - s * tail).abs() <= 1e-12,
                        "s {s}, {l:?}: τ {tau} at {w2}: twin {line}, tail {tail}"
                    );
                    if let (Some(d), Some(t)) = (l.dc, twin.dc) {
                        let (i, i_twin) = (d.current_a(tail), t.current_a(line));
                        assert!((i_twin.abs() - i.abs()).abs() <= 1e-12);
                        let copper = d.copper_loss_w(tail);
                        assert!((t.copper_loss_w(line) - copper).abs() <= 1e-12 * copper.max(1.0));
                    }
                }
            }
        }
        let twin = share.drag(drag);
        for w in [-300.0, -1.0, 0.5, 250.0] {
            let (tail, line) = (drag.torque(w), twin.torque(w / s));
            assert!(
                (line - s * tail).abs() <= 1e-12 * tail.abs(),
                "s {s}, ω {w}"
            );
        }
        let x = Sample {
            t: 0.5,
            theta1: 3.0,
            omega1: 0.1,
            theta2: 2.0,
            omega2: 30.0,
            tail_speed: 30.1,
            tau_motor: 0.01,
            tau_aero: 0.008,
            energy_abs: 0.2,
            energy_signed: 0.1,
        };
        let y = share.to_tail(&x);
        assert_eq!((y.t, y.theta1, y.omega1), (x.t, x.theta1, x.omega1));
        assert_eq!(
            (y.energy_abs, y.energy_signed),
            (x.energy_abs, x.energy_signed)
        );
        // The power is the twin's: τ ω2 is kept.
        assert!((y.tau_motor * y.omega2 - x.tau_motor * x.omega2).abs() < 1e-15);
        assert!((y.tail_speed - s * x.tail_speed).abs() < 1e-15);
    }
}

/// The feet, `L` apart along the line `d` (first foot to second) with the centre of mass
/// midway, carry the part of the tail's torque across the line as a difference of their
/// normal forces. The body is still and takes the motor's reaction `−τ a`; its moment about the
/// level axis `n = z × d` is balanced by the normal forces alone (gravity's is about the line,
/// friction's about `z`), so `(L/2)(N₀ − N₁) = τ a·n`: with `a` at `β` from the line, tilted
/// `θ` about it, `a·n = sin β cos θ` (the rest of the off-line part, `τ sin β sin θ`, is about
/// `z`, a friction couple), and
///
/// `N₀,₁ = W/2 ± τ sin β cos θ / L`:
///
/// the first foot gains when the tail's torque has a positive component along `n` (its
/// reaction on the body presses that foot; the brief's `W/2 ∓ τ sin β / L` is the same with
/// `τ` the reaction, at upright). The second foot's force reaches zero, and it lifts off, where
/// `τ sin β cos θ = W L / 2`.
///
/// The bar with its tail 24° off the line and its feet 0.1 m apart (`W` = 20.11 N, `W L / 2`
/// = 1.0055 N·m, the lift-off's closed form at 24.1°), held by the law at 4°, 8°, 12° and 16°
/// for 1.5 s each. Measured (mean of the last 0.5 s, closed form in brackets): `N₀` 11.9226 N
/// (11.9226), 13.7539 (13.7536), 15.5135 (15.5127); `N₁` 8.1880 (8.1879), 6.3570 (6.3569),
/// 4.5978 (4.5978). The line through the three `N₁` has slope −10.0002 /m (`−1/L` = −10) and
/// reaches zero at `τ a·n` = 1.00552 N·m.
///
/// The tolerance: at rest the contacts are rigid (rapier's velocity constraint holds the body
/// still; the 1000 Hz softness sinks a foot by `g/ω²` ≈ 0.25 µm, which moves the weight's split
/// by `h Δδ / L²` ≈ 1e-5 of it), so the mean normal forces are the statics'; 0.25 % of the
/// weight is the bound. What is not rigid is each step's split: rapier's solver passes load
/// back and forth between the two feet from step to step (the sum stays within 0.1 % of `W`,
/// the split swings by 0.11, 0.13 and 0.43 N at the three holds, more the faster the tail
/// spins), so the forces are means, and the lift-off is where their line reaches zero, not a
/// step seen weightless. Nearer lift-off the swing grows until a step reads zero on a foot
/// that still carries weight: held at 16° the second foot's mean is 2.965 N (closed form
/// 2.948) but its steps swing by 5.4 N, and a lift-off taken as the first weightless step was
/// reported at 0.018 s; [`BalanceRun::lift_off_s`] asks for a spell of
/// [`super::LIFT_OFF_SPELL_S`] and reports none; at 20° the steps swing by half the weight and the means leave
/// the closed form (`N₀` 17.19 N against 18.93).
#[test]
fn the_feet_carry_the_tail_s_torque_across_the_line() {
    let (beta, length) = (24.0f64, 0.1);
    let sb = beta.to_radians().sin();
    let mut rows = Vec::new();
    for tilt in [4.0f64, 8.0, 12.0, 16.0] {
        let mut sim = held_bar(length, beta, tilt);
        let m = sim.model().clone();
        let w = m.mass_kg * sim.robot.world.gravity.length() as f64;
        let p = contact_points(&sim.robot, &sim.feet);
        let l = (p[1] - p[0]).norm();
        assert!((l - length).abs() < 1e-6, "{l}");
        assert!((m.com_along_line.unwrap() - 0.5).abs() < 1e-9);
        let steps = (1.5 / sim.options.dt_s).round() as usize;
        let mut run = BalanceRun {
            samples: Vec::with_capacity(steps),
            fell_at_s: None,
        };
        for _ in 0..steps {
            run.samples.push(sim.step().unwrap());
        }
        // `a·n` now, `n = z × d`.
        let c = sim.law.command(&sim.reading());
        let d = sim.reading().root_rotation * sim.law.line_local;
        let an = c.axes[0].dot(DVec3::Z.cross(d));
        let theta = c.tilt_rad;
        assert!((an - sb * theta.cos()).abs() < 1e-4, "a·n {an} at {theta}");
        let last = &run.samples[steps - 500..];
        let mean = |f: &dyn Fn(&BalanceSample) -> f64| last.iter().map(f).sum::<f64>() / 500.0;
        let n = [0, 1].map(|k| mean(&|x| x.foot_normal_force_n[k]));
        let tau = mean(&|x| x.torque_nm[0]);
        let want = [w / 2.0 + tau * an / l, w / 2.0 - tau * an / l];
        let swing = last
            .iter()
            .map(|x| (x.foot_normal_force_n[1] - n[1]).abs())
            .fold(0.0, f64::max);
        let sum = last
            .iter()
            .map(|x| (x.normal_force_n / w - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "held at {:.3} deg: τ {tau:.5} N m, a·n {an:.5}: N0 {:.4} N (closed form {:.4}), \
             N1 {:.4} N ({:.4}) of W {w:.4} N; N1 swings by {swing:.3} N, the sum by {:.3} %; \
             lift-off reported {:?}",
            theta.to_degrees(),
            n[0],
            want[0],
            n[1],
            want[1],
            100.0 * sum,
            run.lift_off_s()
        );
        assert!(tau > 0.0 && an > 0.0);
        assert_eq!(run.lift_off_s(), [None, None]);
        for k in 0..2 {
            assert!(
                (n[k] - want[k]).abs() < 2.5e-3 * w,
                "at {tilt} deg foot {k}: {} N against {} N",
                n[k],
                want[k]
            );
        }
        // The line is fitted to the three holds whose steps swing by under 0.5 N; at 16° the
        // split swings by a quarter of the weight (the means still hold, and no lift-off).
        if tilt < 15.0 {
            rows.push((tau * an, n[1], w, l));
        }
    }
    // The second foot's mean force against the tail's moment across the line: a straight line
    // of slope −1/L that reaches zero at W L / 2.
    let k = rows.len() as f64;
    let (mx, my) = (
        rows.iter().map(|r| r.0).sum::<f64>() / k,
        rows.iter().map(|r| r.1).sum::<f64>() / k,
    );
    let slope = rows.iter().map(|r| (r.0 - mx) * (r.1 - my)).sum::<f64>()
        / rows.iter().map(|r| (r.0 - mx).powi(2)).sum::<f64>();
    let zero = mx - my / slope;
    let (w, l) = (rows[0].2, rows[0].3);
    eprintln!(
        "N1 = {my:.4} + {slope:.4} (τ a·n − {mx:.4}): zero at τ a·n = {zero:.5} N m against \
         W L / 2 = {:.5} N m, slope against −1/L = {:.3}",
        w * l / 2.0,
        -1.0 / l
    );
    assert!((slope * l + 1.0).abs() < 0.01, "slope {slope}");
    assert!((zero / (w * l / 2.0) - 1.0).abs() < 0.01, "{zero}");
}

/// The tilt's zero crossings (linearly interpolated) and its extremes between them, of a
/// signal sampled at `t`.
fn crossings_and_extremes(t: &[f64], e: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut zeros, mut peaks) = (Vec::new(), Vec::new());
    let mut peak = 0.0f64;
    for k in 1..e.len() {
        if e[k].abs() > peak.abs() {
            peak = e[k];
        }
        if e[k - 1] != 0.0 && e[k - 1].signum() != e[k].signum() {
            zeros.push(t[k - 1] + (t[k] - t[k - 1]) * e[k - 1] / (e[k - 1] - e[k]));
            peaks.push(peak);
            peak = 0.0;
        }
    }
    (zeros, peaks)
}

/// A ball foot of radius `ρ` rolls, and the law (which pins the point that touches at upright)
/// over-compensates gravity by `Mgρ sin α`: linearised, the error obeys
/// `θ̈ = −(Kp + Mgρ/J) θ − Kd θ̇` (the rolling pendulum's `J θ̈ = Mg(h − ρ) θ − τ` under the law's
/// `τ = Mgh θ + J (Kp θ + Kd θ̇)`; to first order the inertia about the rolling contact is `J`).
/// Both loops decay at `Kd/2`; they differ in frequency, `√(K − Kd²/4)`. The two-tail monopod on
/// a ball of `ρ = h/4` (`h` = 79.8 mm, so `Mgρ/J = G/(4J)`), from 3° in pitch, 4 s at 1 ms with
/// the reference gains: the tilt's zero crossings give its frequency, its swings' ratio its decay.
/// Measured: `J` = 1.402e-4 kg·m², `Mgρ/J` = 29.60 s⁻² against `Kp` = 16.34 s⁻²; the frequency
/// 6.4778 rad/s, against 6.4776 for the stiffened loop and 3.5157 for the pinned one; the decay
/// 2.02 /s against `Kd/2` = 2.00. The bound, 1 % on the frequency and 5 % on the decay, leaves
/// room for what the linear loop leaves out (the 3° start, the body's drag faces, the tails'
/// mass); the pinned loop is 46 % off.
#[test]
fn a_rolling_ball_foot_stiffens_the_loop() {
    let base = MonopodSpec::reference_two_tails(None);
    let load = |spec: &MonopodSpec, tilt_deg: f64| {
        let o = BalanceOptions {
            tilt_deg,
            ..Default::default()
        };
        let xml = spec.to_urdf_string().unwrap();
        BalanceSim::from_urdf_str(&xml, "two_tails.urdf", Support::Point("foot".into()), o).unwrap()
    };
    // The pivot is the point that touches at upright, the ball's centre a radius above it: the
    // centre of mass's height over it does not depend on the radius.
    let h = load(&base, 3.0).model().com_height_m;
    let rho = h / 4.0;
    let spec = MonopodSpec {
        foot_radius_m: rho,
        ..base
    };
    let sim = load(&spec, 3.0);
    let m = sim.model().clone();
    assert!(
        (m.com_height_m - h).abs() < 1e-9,
        "{} vs {h}",
        m.com_height_m
    );
    let g = sim.robot().world.gravity.length() as f64;
    let j = m.inertia_kg_m2[0][0];
    let gains = sim.gains();
    let stiffening = m.mass_kg * g * rho / j;
    let freq = |k: f64| (k - gains.kd * gains.kd / 4.0).sqrt();
    let (pinned, rolling) = (freq(gains.kp), freq(gains.kp + stiffening));
    let run = sim.run(4.0).unwrap();
    assert!(run.fell_at_s.is_none());
    let t: Vec<f64> = run.samples.iter().map(|x| x.t).collect();
    let e: Vec<f64> = run.samples.iter().map(|x| x.error_deg[0]).collect();
    let (zeros, peaks) = crossings_and_extremes(&t, &e);
    assert!(zeros.len() >= 4, "zero crossings {zeros:?}");
    // The first four crossings (past them the swing is under 0.01°).
    let half = (zeros[3] - zeros[0]) / 3.0;
    let measured = PI / half;
    // Each swing between crossings against the one before: e^{−σ π/ω}.
    let decay = (peaks[1].abs() / peaks[3].abs()).ln() / (2.0 * half);
    eprintln!(
        "h {h:.5} m, ρ {rho:.5} m, J {j:.4e} kg m², M g ρ / J {stiffening:.3} s⁻²: frequency \
         {measured:.4} rad/s against {rolling:.4} (stiffened) and {pinned:.4} (pinned); decay \
         {decay:.3} /s against Kd/2 = {:.3}; crossings {zeros:.4?}, swings {peaks:.4?} deg",
        gains.kd / 2.0
    );
    assert!((measured - rolling).abs() < (measured - pinned).abs());
    assert!(
        (measured / rolling - 1.0).abs() < 0.01,
        "{measured} vs {rolling}"
    );
    assert!((decay / (gains.kd / 2.0) - 1.0).abs() < 0.05, "{decay}");
}
