use super::*;
use aerotail::design::motor;

fn request(motor: Motor, tilt_deg: f64, budget_kg: f64) -> DesignRequest {
    DesignRequest::new(
        DesignRobot::monopod(0.020, REFERENCE_HEIGHT_M),
        tilt_deg,
        motor,
        budget_kg,
    )
}

fn aerotail_of(c: &Candidate) -> AeroTailDesign {
    match c.geometry {
        Geometry::Aerotail(a) => a,
        Geometry::Wheel(_) => panic!("a wheel"),
    }
}

/// The old study's question (90°, the pinned robot, so the length is not bounded by the
/// ground), on a 0.025 N·m motor (gravity alone needs 0.0165 there: a design that never
/// saturates has some margin): with the tail's mass loading the robot the best AeroTail is
/// inside the searched set (a bigger one asks more torque than the motor has); with the old
/// study's fixed 0.1 g the biggest is best (energy ∝ (A l³)^−½), the set's corner.
#[test]
fn the_optimum_is_interior_with_mass_coupled_and_in_the_corner_without() {
    let mut r = request(
        Motor::Ideal {
            max_torque_nm: 0.025,
        },
        90.0,
        0.05,
    );
    r.max_half_length_m = Some(0.2);
    // The searched set's corner: its longest tails, and among them the largest plates.
    let corner = |c: &[Candidate]| {
        let tails: Vec<AeroTailDesign> = c
            .iter()
            .filter(|c| c.kind == Kind::Aerotail)
            .map(aerotail_of)
            .collect();
        let l = tails.iter().map(|a| a.half_length_m).fold(0.0, f64::max);
        let a = tails
            .iter()
            .filter(|a| a.half_length_m == l)
            .map(|a| a.inducer_area_m2)
            .fold(0.0, f64::max);
        (l, a)
    };
    let coupled = search(&r);
    let b = aerotail_of(best(&coupled, Kind::Aerotail, r.budget_kg).unwrap());
    let (l_max, a_max) = corner(&coupled);
    println!(
        "coupled: l = {} m, A = {} m² (the searched set's corner: l {l_max}, A {a_max})",
        b.half_length_m, b.inducer_area_m2
    );
    assert!(b.half_length_m > 0.05 && b.half_length_m < 0.8 * l_max);
    assert!(b.inducer_area_m2 < 0.8 * a_max);
    r.couple_mass = false;
    let decoupled = search(&r);
    let d = aerotail_of(best(&decoupled, Kind::Aerotail, r.budget_kg).unwrap());
    println!(
        "decoupled: l = {} m, A = {} m²",
        d.half_length_m, d.inducer_area_m2
    );
    assert_eq!((d.half_length_m, d.inducer_area_m2), corner(&decoupled));
}

/// A motor short of gravity (0.012 N·m where holding the body at 90° needs 0.016) saturates
/// from the first step by what the law asked less its torque, and the robot does not recover.
#[test]
fn a_short_motor_is_reported_saturated_by_how_much_and_when() {
    let r = request(
        Motor::Ideal {
            max_torque_nm: 0.012,
        },
        90.0,
        0.05,
    );
    let tail = aerotail_grid(&r)[0];
    let t = tail.tail_params(None, r.air).unwrap();
    let e = evaluate(&r, &r.motor, t).unwrap();
    assert!(!e.balanced);
    let s = e.saturation.unwrap();
    let p = r.robot.with_tail(t, 0.0).unwrap();
    let law = BalanceController::new(r.robot.gains(), ControlModel::of(&p));
    let asked = law.motor_torque(&BodyReading {
        theta1: PI / 2.0,
        ..Default::default()
    });
    assert_eq!(s.first_s, 0.0);
    assert!(
        s.max_shortfall_nm >= asked.abs() - 0.012 - 1e-12,
        "{s:?}, asked {asked}"
    );
    assert!(s.duration_s > 1.0);
}

/// The copper loss is `∫ (τ/k)² R dt`, `k = N k_t` at the output; the draws are the supply's
/// `∫ (τ ω2 + i² R) dt` (regenerating) and `∫ max(0, τ ω2 + i² R) dt` (not), trapezoids on the
/// samples; an ideal motor has no copper loss (its draws: `∫ τ ω2` and `∫ max(0, τ ω2)`).
#[test]
fn electrical_energy_is_the_supply_draw() {
    let m = motor("bitcraze-7x20").unwrap();
    let motor = Motor::Dc(m.clone()).geared(16.0);
    let r = request(motor.clone(), 20.0, 0.05);
    let tail = aerotail_grid(&r)[40];
    let t = tail.tail_params(Some(m), r.air).unwrap();
    let (run, free) = planar_run(&r, &motor, t).unwrap();
    let e = judge(&run, &free, &motor).unwrap();
    let k = 16.0 * m.torque_constant_nm_a;
    let trapezoids = |p: &dyn Fn(&Sample) -> f64| -> f64 {
        run.windows(2)
            .map(|w| 0.5 * (p(&w[0]) + p(&w[1])) * (w[1].t - w[0].t))
            .sum()
    };
    let loss = |s: &Sample| (s.tau_motor / k).powi(2) * m.resistance_ohm;
    let copper = trapezoids(&|s| loss(s));
    let power = |s: &Sample| s.tau_motor * s.omega2 + loss(s);
    assert!(copper > 0.0 && (e.copper_j - copper).abs() < 1e-12 * copper);
    let regen = trapezoids(&power);
    let draw = trapezoids(&|s| power(s).max(0.0));
    assert!((e.electrical_regen_j - regen).abs() < 1e-12 * draw);
    assert!((e.electrical_j - draw).abs() < 1e-12 * draw);
    assert!(e.electrical_regen_j <= e.electrical_j);
    assert!(e.electrical_j <= e.mechanical_j + e.copper_j + 1e-12);
    let ideal = Motor::Ideal { max_torque_nm: 1.0 };
    let e = judge(&run, &free, &ideal).unwrap();
    assert_eq!(e.copper_j, 0.0);
    let signed = trapezoids(&|s| s.tau_motor * s.omega2);
    let positive = trapezoids(&|s| (s.tau_motor * s.omega2).max(0.0));
    assert!((e.electrical_regen_j - signed).abs() < 1e-12 * positive);
    assert!((e.electrical_j - positive).abs() < 1e-12 * positive);
}

/// No design fits: an answer that says why, not an empty table.
#[test]
fn an_unfeasible_request_is_a_clear_answer() {
    let m = Motor::Dc(motor("faulhaber-0816-003sr").unwrap().clone());
    let r = request(m, 40.0, 0.010);
    let c = search(&r);
    assert!(best(&c, Kind::Aerotail, r.budget_kg).is_none());
    let why = why_none(&r, &c, Kind::Aerotail);
    println!("{why}");
    assert!(
        why.starts_with(
            "no AeroTail under 10.0 g recovers this robot from 40 degrees with faulhaber-0816-003sr: the closest"
        ) && why.contains("fell short by up to"),
        "{why}"
    );
    let heavy = Motor::Dc(motor("maxon-dcx22l-9v").unwrap().clone());
    let r = request(heavy, 40.0, 0.010);
    let why = why_none(&r, &[], Kind::Rw);
    assert!(why.ends_with("the motor alone weighs 95.0 g"), "{why}");
}

/// The best designs run again in 3D, pinned: with the planar model's airspeed (the tail's spin
/// only) they follow the planar runs; with the body's own motion in the airspeed the large
/// plates also damp the swing, which the planar model leaves out.
#[test]
fn the_best_designs_hold_in_3d() {
    let r = request(
        Motor::Ideal {
            max_torque_nm: 0.02,
        },
        30.0,
        0.0105,
    );
    let (s, _) = design(&r, true);
    for k in &s.kinds {
        let c = k.check_3d.as_ref().unwrap();
        let e = c.result.as_ref().unwrap();
        println!(
            "{}: 3D {} J vs planar {} J, RMS {:?} deg (spin-only {:?})",
            k.kind.name(),
            e.electrical_j,
            k.best.as_ref().unwrap().energy_j(),
            c.rms_tilt_deg,
            c.spin_only_rms_tilt_deg
        );
        assert!(e.balanced);
        assert!(c.spin_only_rms_tilt_deg.unwrap() < 0.05);
    }
    assert!(s.verdict.starts_with("the AeroTail"), "{}", s.verdict);
}

/// The reference robot's geometric family (lengths × s, masses × s³, the same materials, air
/// and g; the gains in the robot's own time) is dynamically similar: every quantity of a run
/// scales with a power of `s` (plugin/docs/model.md, "Scaling"), which the solver's runs must
/// follow to rounding. Gravity torque `s⁴`, `K = ρ C_D A l³` `s⁵`, the AeroTail's speed
/// `s^−½`, time `s^½`, energy `s⁴`; the wheel's speed `s^−½`.
#[test]
fn a_scaled_robot_follows_the_closed_form_exponents() {
    let ideal = Motor::Ideal {
        max_torque_nm: f64::MAX,
    };
    let at = |s: f64| DesignRequest {
        robot: DesignRobot::monopod(0.020 * s.powi(3), REFERENCE_HEIGHT_M * s).into(),
        ..request(ideal.clone(), 30.0, 0.01 * s.powi(3))
    };
    let base = at(1.0);
    let (a1, w1) = (aerotail_grid(&base)[60], wheel_grid(&base, 0.01)[20]);
    let run = |r: &DesignRequest, g: Geometry| {
        let t = tail_of(r, &ideal, &g).unwrap();
        let p = r.robot.with_tail(t, 0.0).unwrap();
        (evaluate(r, &ideal, t).unwrap(), p, t)
    };
    let (e1, p1, t1) = run(&base, Geometry::Aerotail(a1));
    let (f1, _, _) = run(&base, Geometry::Wheel(w1));
    for s in [0.3, 2.0, 10.0] {
        let r = at(s);
        let (a, w) = (aerotail_grid(&r)[60], wheel_grid(&r, 0.01 * s.powi(3))[20]);
        let close = |x: f64, y: f64, what: &str| {
            assert!((x / y - 1.0).abs() < 1e-9, "s = {s}: {what} {x} vs {y}");
        };
        close(a.mass_kg(), a1.mass_kg() * s.powi(3), "tail mass ∝ s³");
        close(w.mass_kg(), w1.mass_kg() * s.powi(3), "wheel mass ∝ s³");
        let (e, p, t) = run(&r, Geometry::Aerotail(a));
        close(
            p.gravity_coefficient_nm(),
            p1.gravity_coefficient_nm() * s.powi(4),
            "G ∝ s⁴",
        );
        close(
            p.body_inertia_kg_m2(),
            p1.body_inertia_kg_m2() * s.powi(5),
            "Jb ∝ s⁵",
        );
        close(t.drag.k_positive, t1.drag.k_positive * s.powi(5), "K ∝ s⁵");
        close(t.inertia_kg_m2(), t1.inertia_kg_m2() * s.powi(5), "It ∝ s⁵");
        close(
            e.peak_torque_nm,
            e1.peak_torque_nm * s.powi(4),
            "peak torque ∝ s⁴",
        );
        close(
            e.peak_speed_rad_s,
            e1.peak_speed_rad_s / s.sqrt(),
            "AeroTail speed ∝ s^-1/2",
        );
        close(e.mechanical_j, e1.mechanical_j * s.powi(4), "energy ∝ s⁴");
        close(
            e.settle_time_s.unwrap(),
            e1.settle_time_s.unwrap() * s.sqrt(),
            "settle time ∝ s^1/2",
        );
        let (f, _, _) = run(&r, Geometry::Wheel(w));
        close(
            f.peak_speed_rad_s,
            f1.peak_speed_rad_s / s.sqrt(),
            "wheel speed ∝ s^-1/2",
        );
        close(
            f.mechanical_j,
            f1.mechanical_j * s.powi(4),
            "wheel energy ∝ s⁴",
        );
    }
}
