//! The stand-alone tails of the paper in 3D (rapier), held against their closed forms
//! (docs/model.md §1): `ω∞ = √(τ/k)`, `ω = ω∞ tanh(t/t_c)`, and `ω̇ = τ/It` without drag.

use aerotail::drag::Integration;
use aerotail::robots::standalone::StandaloneScene;
use aerotail_lab::scene::RapierSetup;

fn scene(name: &str) -> StandaloneScene {
    let path = format!("{}/scenes/rapier/{name}", env!("CARGO_MANIFEST_DIR"));
    let scene = aerotail_lab::scene::load(std::path::Path::new(&path)).unwrap();
    match scene.cases(None).unwrap().remove(0).rapier {
        Some(RapierSetup::Standalone(s)) => s,
        other => panic!("{name}: not a stand-alone 3D scene: {other:?}"),
    }
}

#[test]
fn scene_files_are_table_one() {
    let tail = scene("standalone_dragged_tail.toml");
    assert_eq!(tail, StandaloneScene::table_one());
    let rw = scene("standalone_rw.toml");
    assert!(rw.inducers.is_none());
    assert_eq!(rw.tail, tail.tail);
}

#[test]
fn dragged_tail_reaches_terminal_speed() {
    let s = scene("standalone_dragged_tail.toml");
    let k = 1.225 * 2.0 * 5e-4 * 0.05f64.powi(3);
    let omega_inf = (0.01f64 / k).sqrt();
    assert!((omega_inf - 255.55).abs() < 0.01);
    for dt in [1e-3, 1.0 / 60.0] {
        let mut s = s;
        s.run.dt_s = dt;
        s.run.duration_s = 2.0;
        let run = s.simulate(Integration::BackwardEuler).unwrap();
        let w = run.last().unwrap().speed_rad_s;
        eprintln!("dt {dt} s: ω(2 s) = {w:.3} rad/s, ω∞ = {omega_inf:.3}");
        assert!(
            (w / omega_inf - 1.0).abs() < 0.005,
            "dt {dt}: ω = {w} rad/s"
        );
        // The telemetry's drag torque balances the motor at the end.
        let aero = run.last().unwrap().aero_torque_nm;
        assert!((aero - 0.01).abs() < 5e-5, "τ_aero = {aero} N·m");
    }
}

#[test]
fn dragged_tail_follows_tanh() {
    let s = scene("standalone_dragged_tail.toml");
    let it = s.inertia_kg_m2();
    let k = s.rotary_drag().k_positive;
    let (tau, omega_inf) = (0.01, (0.01 / k).sqrt());
    let tc = it / (tau * k).sqrt();
    let run = s.simulate(Integration::BackwardEuler).unwrap();
    let sq: f64 = run
        .iter()
        .map(|x| (x.speed_rad_s - omega_inf * (x.t_s / tc).tanh()).powi(2))
        .sum();
    let rms = (sq / run.len() as f64).sqrt() / omega_inf;
    eprintln!("tanh RMS error {:.4}% of ω∞ (t_c = {tc:.4} s)", rms * 100.0);
    assert!(rms < 0.01, "RMS error {:.3}% of ω∞", rms * 100.0);
    // Energy: the signed and absolute integrals agree for a motor that never brakes.
    let last = run.last().unwrap();
    assert!((last.energy_abs_j - last.energy_signed_j).abs() < 1e-12);
    let angle: f64 = run.iter().map(|x| x.speed_rad_s * s.run.dt_s).sum();
    assert!((last.angle_rad - angle).abs() < 1e-3 * angle);
}

#[test]
fn reaction_wheel_accelerates_at_tau_over_inertia() {
    let s = scene("standalone_rw.toml");
    let it = s.inertia_kg_m2();
    let run = s.simulate(Integration::BackwardEuler).unwrap();
    for x in run.iter().step_by(100) {
        let expected = 0.01 / it * x.t_s;
        assert!(
            (x.speed_rad_s - expected).abs() < 1e-4 * expected,
            "t {}: ω {} vs {expected}",
            x.t_s,
            x.speed_rad_s
        );
        assert_eq!(x.aero_torque_nm, 0.0);
    }
    let last = run.last().unwrap();
    eprintln!(
        "RW: ω(1.5 s) = {:.3} rad/s, τ/It·t = {:.3}",
        last.speed_rad_s,
        0.01 / it * last.t_s
    );
    let expected_energy = 0.5 * it * last.speed_rad_s.powi(2);
    assert!((last.energy_signed_j - expected_energy).abs() < 2e-3 * expected_energy);
}

#[test]
fn scene_errors_name_the_file_and_key() {
    let path = format!(
        "{}/scenes/rapier/standalone_rw.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let parse = |t: &str, f: &str| {
        aerotail_lab::scene::parse(std::path::Path::new(f), t)
            .and_then(|s| s.cases(None))
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let msg = parse(&text.replace("torque_nm", "torqe_nm"), "typo.toml");
    assert!(
        msg.contains("typo.toml") && msg.contains("torqe_nm"),
        "{msg}"
    );
    let msg = parse(
        &text.replace("mass_kg = 0.010", "mass_kg = -1.0"),
        "bad.toml",
    );
    assert!(
        msg.contains("bad.toml") && msg.contains("tails.rw.mass_kg"),
        "{msg}"
    );
    let msg = parse(&text.replace("dt_s = 1e-3", "dt_s = -1e-3"), "step.toml");
    assert!(
        msg.contains("step.toml") && msg.contains("rapier.dt_s"),
        "{msg}"
    );
    let missing =
        aerotail_lab::scene::load(std::path::Path::new("no/such/scene.toml")).unwrap_err();
    assert!(missing.to_string().contains("no/such/scene.toml"));
}
