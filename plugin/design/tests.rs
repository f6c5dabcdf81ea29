use super::*;
use crate::aero::{Air, DragCoefficients};
use crate::planar::PlanarModel;

fn tube() -> Rod {
    Rod::Tube {
        outer_diameter_m: 0.002,
        wall_m: 0.0005,
        material: material("carbon-tube").unwrap(),
    }
}

fn film() -> Sheet {
    Sheet {
        thickness_m: 50e-6,
        material: material("pet-film").unwrap(),
    }
}

fn tail(l: f64, area: f64) -> AeroTailDesign {
    AeroTailDesign {
        half_length_m: l,
        rod: tube(),
        inducer_area_m2: area,
        inducer_span_m: None,
        sheet: film(),
        cd: DragCoefficients {
            front: 2.0,
            back: 2.0,
        },
    }
}

#[test]
fn a_tube_weighs_its_annulus_and_a_plate_its_sheet() {
    // 2 mm × 0.5 mm carbon: π (2² − 1²)/4 mm² × 1550 kg/m³ = 3.652 g/m.
    let lambda = tube().linear_density_kg_m();
    assert!((lambda - 1550.0 * std::f64::consts::PI * 3e-6 / 4.0).abs() < 1e-12);
    let t = tail(0.05, 4e-4);
    // 50 µm PET: 69.5 g/m²; two 4 cm² plates 55.6 mg; the rod 0.1 m × λ.
    assert!((t.plates_mass_kg() - 2.0 * 1390.0 * 50e-6 * 4e-4).abs() < 1e-15);
    assert!((t.mass_kg() - (0.1 * lambda + t.plates_mass_kg())).abs() < 1e-15);
}

#[test]
fn the_plates_inertia_and_drag_are_the_strip_integrals() {
    let t = tail(0.05, 4e-4);
    let (l, s) = (0.05, 0.02);
    assert!((t.span_m() - s).abs() < 1e-15);
    let width = 4e-4 / s;
    let sigma = 1390.0 * 50e-6;
    let plates = 2.0 * sigma * width * (l * l * l - (l - s) * (l - s) * (l - s)) / 3.0;
    let rod = 2.0 * l * tube().linear_density_kg_m();
    assert!((t.inertia_kg_m2() - (rod * l * l / 3.0 + plates)).abs() < 1e-18);
    // K = ρ C_D a (l⁴ − (l − s)⁴)/4, both plates.
    let k = 1.225 * 2.0 * width * (l.powi(4) - (l - s).powi(4)) / 4.0;
    let drag = t.drag(Air::default());
    assert!(
        (drag.k_positive - k).abs() < 1e-12 * k,
        "{} vs {k}",
        drag.k_positive
    );
    // A small plate at the tip is the lumped ρ C_D A l³ (1e-10 m²: a 10 µm span, 3 s/2l = 3e-4).
    let small = tail(0.05, 1e-10).drag(Air::default()).k_positive;
    let lumped = 1.225 * 2.0 * 1e-10 * l * l * l;
    assert!((small - lumped).abs() < 1e-3 * lumped);
}

#[test]
fn the_planar_tail_has_the_designs_mass_and_moment() {
    let t = tail(0.06, 5e-4);
    let motor = motor("faulhaber-0816-003sr").unwrap();
    let p = t.tail_params(Some(motor), Air::default()).unwrap();
    p.validate().unwrap();
    assert!((p.carried_mass_kg() - t.mass_kg()).abs() < 1e-15);
    // The tail's own moment, and the motor's rotor behind its gear (direct drive here).
    assert!((p.inertia_kg_m2() - t.inertia_kg_m2()).abs() < 1e-18);
    assert_eq!(p.geared_rotor, motor.geared_rotor());
    let it = t.inertia_kg_m2() + motor.rotor_inertia_kg_m2;
    assert!((p.spin_inertia_kg_m2() - it).abs() < 1e-18);
    let geared = super::motor("cubemars-ak80-9").unwrap();
    let p = t.tail_params(Some(geared), Air::default()).unwrap();
    assert_eq!(p.geared_rotor.ratio, 9.0);
    assert!((p.spin_inertia_kg_m2() - t.inertia_kg_m2() - 81.0 * 579e-7).abs() < 1e-15);
    let w = WheelDesign::of_mass(0.01, 10.0, material("aluminium").unwrap());
    assert!(
        (w.mass_kg() - 0.01).abs() < 1e-15 && (w.radius_m / w.thickness_m - 10.0).abs() < 1e-12
    );
    let p = w.tail_params(None).unwrap();
    p.validate().unwrap();
    assert!((p.inertia_kg_m2() - 0.5 * 0.01 * w.radius_m * w.radius_m).abs() < 1e-18);
    assert!((p.carried_mass_kg() - 0.01).abs() < 1e-15);
}

#[test]
fn a_plate_longer_than_the_half_length_and_unknown_names_are_refused() {
    let e = tail(0.01, 4e-4).validate().unwrap_err().to_string();
    assert!(
        e.contains("inducer_span_m") && e.contains("half_length_m"),
        "{e}"
    );
    let e = material("oak").unwrap_err().to_string();
    assert!(e.contains("`oak`") && e.contains("carbon-tube"), "{e}");
    let e = motor("nema17").unwrap_err().to_string();
    assert!(
        e.contains("`nema17`") && e.contains("cubemars-ak80-9"),
        "{e}"
    );
}

#[test]
fn every_motor_in_the_table_agrees_with_its_own_datasheet() {
    // The stall torque and no-load speed that the table's R, k_t and V give are the
    // datasheets' own, where the datasheet lists them (quoted in each source).
    let listed = [
        ("faulhaber-0816-003sr", 1.15e-3, 13_250.0),
        ("faulhaber-1524-006sr", 6.98e-3, 9_500.0),
        ("faulhaber-2232-012sr", 46.7e-3, 597.0 * 12.0),
        ("maxon-dcx22l-9v", 0.371, 12_300.0),
        ("faulhaber-3564k024b", 0.371, 11_300.0),
    ];
    for (name, stall, rpm) in listed {
        let m = motor(name).unwrap();
        m.validate().unwrap();
        let s = m.stall_torque_nm();
        let n0 = m.no_load_speed_rad_s() * 60.0 / std::f64::consts::TAU;
        // No-load friction and brush drops: within 3 % of stall, 3 % of speed.
        assert!(
            (s - stall).abs() < 0.03 * stall,
            "{name}: stall {s} vs {stall}"
        );
        assert!(
            (n0 - rpm).abs() < 0.03 * rpm,
            "{name}: no-load {n0} rpm vs {rpm}"
        );
    }
    // The actuator's 22 N·m peak at the output: 9 × 0.095 × 28 = 23.9 (gear losses not modelled).
    let ak = motor("cubemars-ak80-9").unwrap();
    assert!((ak.stall_torque_nm() - 9.0 * 0.095 * 28.0).abs() < 1e-12);
    for m in MOTORS {
        m.validate().unwrap();
        assert!(!m.source.is_empty());
    }
    // From a coreless micro motor to a robot-joint actuator.
    let masses: Vec<f64> = MOTORS.iter().map(|m| m.mass_kg).collect();
    assert!(masses.windows(2).all(|w| w[0] <= w[1]));
    assert!(masses[0] < 0.005 && masses[masses.len() - 1] > 0.9);
    // The largest's peak: 9 × 0.198 × 29.8 = 53.1 N·m where the maker lists 48 (gear losses).
    let big = motor("cubemars-ak10-9-v2").unwrap();
    assert!((big.stall_torque_nm() / 48.0 - 1.106).abs() < 0.01);
}

#[test]
fn a_design_balances_the_reference_robot_in_the_planar_model() {
    let mut p =
        crate::urdf::MonopodSpec::reference(crate::urdf::MonopodTail::Aerotail).robot_params();
    p.tail = tail(0.05, 5e-4).tail_params(None, Air::default()).unwrap();
    PlanarModel::new(p).unwrap();
}
