//! The 3D monopod (rapier) against its planar twin, in contact, pushed, saturated.

use aerotail::planar::TailKind;
use aerotail::robots::monopod::MonopodRun;
use aerotail_lab::experiments::Comparison;
use aerotail_lab::scene::{self, Case};
use std::f64::consts::PI;
use std::path::Path;

fn case(scene: &str) -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes/rapier")
        .join(scene);
    let scene = scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut cases = scene.cases(None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cases.len(), 1);
    cases.remove(0)
}

fn run3d(case: &Case) -> MonopodRun {
    aerotail_lab::experiments::run_rapier(case)
        .expect("a 3D scene")
        .unwrap_or_else(|e| panic!("{e}"))
}

fn error_deg(run: &MonopodRun) -> impl Iterator<Item = (f64, f64)> + '_ {
    run.samples
        .iter()
        .map(|s| (s.t, (s.theta1 - PI).to_degrees()))
}

fn assert_matches(what: &str, c: &Comparison, rms_deg: f64, rel: f64) {
    eprintln!(
        "{what}: rms {:.4}°, max {:.4}°, {:?}",
        c.rms_theta1_deg, c.max_abs_theta1_deg, c.relative_difference
    );
    assert!(
        c.rms_theta1_deg < rms_deg,
        "{what}: θ1 rms {:.4}°",
        c.rms_theta1_deg
    );
    let r = &c.relative_difference;
    for (name, v) in [
        ("peak torque", r.peak_torque),
        ("peak motor speed", r.peak_speed),
        ("peak tail speed", r.peak_tail_speed),
        ("energy |τω2|", r.energy_abs),
        ("energy τω2", r.energy_signed),
    ] {
        assert!(
            v.abs() < rel,
            "{what}: {name} differs by {:.2} %",
            100.0 * v
        );
    }
}

#[test]
fn pinned_rw_example_matches_the_planar_model() {
    let c = case("example_pinned_rw.toml");
    let run = run3d(&c);
    assert!(run.fell_at_s.is_none());
    assert_matches(
        "RW",
        &Comparison::of(
            &aerotail_lab::experiments::run_planar(&c).unwrap(),
            &run.samples,
        )
        .unwrap(),
        0.2,
        0.02,
    );
}

#[test]
fn pinned_aerotail_example_matches_the_mass_drag_tail_and_the_massless_ideal() {
    let c = case("example_pinned_aerotail.toml");
    assert_eq!(c.tail_kind, TailKind::MassDrag);
    let run = run3d(&c);
    assert_matches(
        "AeroTail vs mass+drag",
        &Comparison::of(
            &aerotail_lab::experiments::run_planar(&c).unwrap(),
            &run.samples,
        )
        .unwrap(),
        0.2,
        0.02,
    );
    let ideal = aerotail_lab::experiments::run_planar(
        &aerotail_lab::experiments::massless_twin(&c).unwrap(),
    )
    .unwrap();
    assert_matches(
        "AeroTail vs massless",
        &Comparison::of(&ideal, &run.samples).unwrap(),
        0.2,
        0.02,
    );
}

#[test]
fn full_airspeed_adds_body_damping_the_planar_model_lacks() {
    // With the body's own motion in the inducers' airspeed, the spinning tail's two faces see
    // different speeds: a net force opposing the body's motion, ≈ ρ C_D A ω l2 v. It damps the
    // swing, so the 3D overshoot is smaller than the planar one.
    let c = case("example_pinned_aerotail_full_airspeed.toml");
    let run = run3d(&c);
    let cmp = Comparison::of(
        &aerotail_lab::experiments::run_planar(&c).unwrap(),
        &run.samples,
    )
    .unwrap();
    eprintln!(
        "full airspeed: rms {:.3}°, overshoots 3D {:?}, planar {:?}",
        cmp.rms_theta1_deg, cmp.rapier.overshoots_deg, cmp.planar.overshoots_deg
    );
    assert!(cmp.rms_theta1_deg > 1.0);
    assert!(cmp.rapier.overshoots_deg[0] < 0.8 * cmp.planar.overshoots_deg[0]);
    assert!(cmp.rapier.final_error_deg.abs() < 1.0, "still balances");
}

#[test]
fn contact_balances_from_30_degrees_and_the_foot_slides_less_than_a_millimetre() {
    let c = case("example_contact_aerotail.toml");
    let opts = &c.rapier.as_ref().unwrap().monopod().unwrap().options;
    assert_eq!((opts.correction_deg, opts.friction), (30.0, 1.0));
    let run = run3d(&c);
    assert!(run.fell_at_s.is_none());
    let slip = run
        .foot
        .iter()
        .map(|f| f.slip_x_m.hypot(f.slip_y_m))
        .fold(0.0, f64::max);
    let last = run.samples.last().unwrap();
    eprintln!(
        "contact: slip {:.3} mm, final error {:.3}°",
        slip * 1e3,
        (last.theta1 - PI).to_degrees()
    );
    assert!(slip < 1e-3, "foot slid {slip} m");
    assert!((last.theta1 - PI).to_degrees().abs() < 1.0);
    // The contact starts at zero distance and rapier's first steps lift the foot by 8 µm and set
    // it down again (with exact contacts the third step has no contact); from 5 ms on it stays.
    assert!(
        run.foot[5..].iter().all(|f| f.normal_force_n > 0.0),
        "the foot never leaves the pillar"
    );
    assert!(run.foot[..5].iter().all(|f| f.lift_m < 1e-5));
    // It stands on its foot: the normal force averages the robot's weight.
    let weight = c.model.params().total_mass_kg() * 9.81;
    let mean_n = run.foot[1000..]
        .iter()
        .map(|f| f.normal_force_n)
        .sum::<f64>()
        / (run.foot.len() - 1000) as f64;
    assert!(
        (mean_n - weight).abs() < 0.02 * weight,
        "mean normal force {mean_n} N against the weight {weight} N"
    );
}

/// The knife edge (a 1 mm cylinder on its side) rolls: over the example test its centre travels
/// `r Δθ`, pure rolling, within 5 %, and it does not lean sideways (its mean roll over the last
/// second is under 0.005°).
#[test]
fn the_knife_edge_rolls_and_stands_upright_sideways() {
    let c = case("example_contact_aerotail.toml");
    let run = run3d(&c);
    let n = run.foot.len();
    let r = 1e-3;
    let theta = run.samples[n - 1].theta1 - PI;
    let pure = r * (theta + 30f64.to_radians());
    let travel = run.foot[n - 1].slip_x_m;
    let last_second = &run.foot[n - 1000..];
    let roll = last_second.iter().map(|f| f.roll_deg).sum::<f64>() / last_second.len() as f64;
    eprintln!("knife edge: travel {travel} m, pure rolling {pure} m, mean roll {roll}°");
    assert!(
        (travel / pure - 1.0).abs() < 0.05,
        "travel {travel} m, pure rolling {pure} m"
    );
    assert!(roll.abs() < 0.005, "steady roll {roll}°");
}

#[test]
fn a_repeated_3d_run_is_bit_identical() {
    let c = case("example_contact_aerotail.toml");
    let (a, b) = (run3d(&c), run3d(&c));
    assert_eq!(a, b);
}

#[test]
fn the_controller_recovers_from_a_push() {
    let c = case("push_contact_aerotail.toml");
    let run = run3d(&c);
    assert!(run.fell_at_s.is_none());
    let before = error_deg(&run)
        .filter(|(t, _)| (2.5..3.0).contains(t))
        .map(|(_, e)| e.abs())
        .fold(0.0, f64::max);
    let during = error_deg(&run)
        .filter(|(t, _)| (3.0..4.0).contains(t))
        .map(|(_, e)| e.abs())
        .fold(0.0, f64::max);
    let after = error_deg(&run)
        .filter(|(t, _)| *t > 5.5)
        .map(|(_, e)| e.abs())
        .fold(0.0, f64::max);
    eprintln!("push: {before:.3}° before, {during:.3}° peak, {after:.3}° after");
    assert!(before < 1.0 && during > 3.0 && after < 1.0);
}

#[test]
fn sixty_seconds_of_periodic_pushes_stay_balanced() {
    let c = case("pushes_60s_contact_aerotail.toml");
    assert_eq!(
        c.rapier
            .as_ref()
            .unwrap()
            .monopod()
            .unwrap()
            .options
            .pushes
            .len(),
        30
    );
    let run = run3d(&c);
    assert!(run.fell_at_s.is_none());
    assert_eq!(run.samples.len(), 60_000);
    let worst = error_deg(&run)
        .filter(|(t, _)| *t > 1.0)
        .map(|(_, e)| e.abs())
        .fold(0.0, f64::max);
    let slip = run
        .foot
        .iter()
        .map(|f| f.slip_x_m.hypot(f.slip_y_m))
        .fold(0.0, f64::max);
    eprintln!(
        "60 s pushes: worst tilt {worst:.2}°, slip {:.3} mm",
        slip * 1e3
    );
    assert!(worst < 15.0);
}

#[test]
fn a_saturated_motor_falls_and_the_fall_is_reported_without_nan() {
    let c = case("saturation_fall_pinned_aerotail.toml");
    let run = run3d(&c);
    let t = run.fell_at_s.expect("the fall is detected");
    assert!(t < 3.0);
    assert!(run
        .samples
        .iter()
        .all(|s| s.tau_motor.abs() <= 0.002 + 1e-12));
    assert!(run.samples.iter().all(|s| [
        s.theta1,
        s.omega1,
        s.tail_speed,
        s.tau_motor,
        s.tau_aero,
        s.energy_abs
    ]
    .iter()
    .all(|v| v.is_finite())));
}

#[test]
fn the_urdf_effort_limit_bounds_the_motor() {
    use aerotail::robots::monopod::{MonopodOptions, MonopodSim};
    let xml = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/monopod_aerotail.urdf"),
    )
    .unwrap();
    let limited = xml.replacen(
        "<axis xyz=\"0 1 0\"/>",
        "<axis xyz=\"0 1 0\"/>\n    <limit effort=\"0.003\" velocity=\"1000\"/>",
        1,
    );
    assert_ne!(limited, xml);
    let sim = MonopodSim::from_urdf_str(
        &limited,
        "limited.urdf",
        MonopodOptions {
            correction_deg: 20.0,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(sim.controller().limits.max_torque_nm, Some(0.003));
    let run = sim.run(0.5).unwrap();
    let peak = run
        .samples
        .iter()
        .map(|s| s.tau_motor.abs())
        .fold(0.0, f64::max);
    assert!((peak - 0.003).abs() < 1e-12, "peak torque {peak}");
}
