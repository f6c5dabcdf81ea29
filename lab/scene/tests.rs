//! Scene parsing and bad input.

use super::*;
use crate::experiments::paper::PAPER_SCENES;
use std::path::Path;

fn err(text: &str) -> String {
    match parse(Path::new("scenes/bad.toml"), text).and_then(|s| s.cases(None)) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const GOOD: &str = r#"
[tails.rw]
kind = "rw"
mass_kg = 0.010
[run]
duration_s = 1.0
dt_s = 1e-3
"#;

#[test]
fn every_paper_scene_parses_and_resolves() {
    for (name, text) in PAPER_SCENES {
        let scene = parse(Path::new(name), text).unwrap_or_else(|e| panic!("{e}"));
        for set in ParamSet::ALL {
            assert!(!scene
                .cases(Some(set))
                .unwrap_or_else(|e| panic!("{e}"))
                .is_empty());
        }
        // The files on disk are the ones built in.
        let disk = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenes/paper")
                .join(name),
        )
        .unwrap();
        assert_eq!(disk, text);
    }
}

#[test]
fn minimal_scene_takes_the_set_defaults() {
    let cases = parse(Path::new("x.toml"), GOOD)
        .unwrap()
        .cases(Some(ParamSet::AsPrinted))
        .unwrap();
    assert_eq!(cases.len(), 1);
    assert_eq!(cases[0].model.params().leg_half_length_m, 0.0552);
}

#[test]
fn negative_mass_names_file_and_key() {
    let e = err(&GOOD.replace("mass_kg = 0.010", "mass_kg = -0.010"));
    assert!(
        e.contains("scenes/bad.toml") && e.contains("tails.rw.mass_kg") && e.contains(">= 0"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
}

#[test]
fn missing_field_names_file_and_key() {
    let e = err(&GOOD.replace("dt_s = 1e-3", ""));
    assert!(
        e.contains("scenes/bad.toml") && e.contains("run") && e.contains("dt_s"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
}

#[test]
fn unknown_key_names_file_key_and_the_expected_ones() {
    let e = err(&GOOD.replace("mass_kg = 0.010", "mass_kg = 0.010\nmas = 3"));
    assert!(
        e.contains("scenes/bad.toml:")
            && e.contains("tails.rw")
            && e.contains("mas")
            && e.contains("expected"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
}

#[test]
fn non_numeric_value_names_file_key_and_type() {
    let e = err(&GOOD.replace("duration_s = 1.0", "duration_s = \"long\""));
    assert!(
        e.contains("scenes/bad.toml:") && e.contains("run.duration_s") && e.contains("f64"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
}

#[test]
fn malformed_toml_gives_line_and_column() {
    let e = err("[run\nduration_s = 1");
    assert!(e.starts_with("scenes/bad.toml:1:"), "{e}");
}

#[test]
fn zero_step_and_aerotail_mass_are_rejected() {
    assert!(err(&GOOD.replace("dt_s = 1e-3", "dt_s = 0")).contains("run.dt_s"));
    let e = err(&GOOD.replace("kind = \"rw\"", "kind = \"aerotail\""));
    assert!(
        e.contains("tails.rw.mass_kg") && e.contains("massless"),
        "{e}"
    );
}

/// `inducer_count` multiplies one face's coefficient: 4,294,967,295 faces neither allocate
/// nor abort, and 2 faces give exactly twice one face's `k` (the reference `k = ρ C_D A l2³`).
#[test]
fn inducer_count_scales_the_drag_without_allocating_a_face_each() {
    let scene = |n: u64| {
        format!(
            "name = \"n\"\n[tails.a]\nkind = \"mass-drag\"\nmass_kg = 0.0001\ninducer_count = {n}\n[run]\nduration_s = 0.01\ndt_s = 1e-4\n"
        )
    };
    let k = |n: u64| {
        let s = super::parse(std::path::Path::new("n.toml"), &scene(n)).unwrap();
        let case = s.cases(None).unwrap().remove(0);
        case.model.params().tail.drag.k_positive
    };
    let (k1, k2) = (k(1), k(2));
    assert!((k2 - 2.0 * k1).abs() == 0.0);
    assert!(
        (k1 - 1.225 * 2.0 * 5e-4 * 0.05f64.powi(3) / 2.0).abs() < 1e-18,
        "{k1}"
    );
    assert!((k(u32::MAX as u64) / k1 - u32::MAX as f64).abs() < 1e-3);
}

#[test]
fn steps_beyond_the_recording_limit_are_refused_naming_the_key() {
    for (section, key) in [("", "run.dt_s"), ("[rapier]\ndt_s = 1e-9\n", "rapier.dt_s")] {
        let run_dt = if key == "run.dt_s" { "1e-9" } else { "1e-4" };
        let text = format!(
            "[tails.rw]\nkind = \"rw\"\nurdf = \"../urdf/monopod_rw.urdf\"\n[run]\nduration_s = 10.0\ndt_s = {run_dt}\n{section}"
        );
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/x.toml");
        let e = parse(&dir, &text).unwrap().cases(None).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(key) && msg.contains("recorded steps"), "{msg}");
    }
}

/// A planar step the integrator cannot resolve is refused before the run: `run.dt_s = 1.0`
/// wrote a trajectory to `theta1 = 290 rad` with exit 0. The bound is `dt · max(√(G/Jb), √kp,
/// kd) ≤ 1` (about 0.09 s for the reference robot); 1e-3 s passes.
#[test]
fn a_planar_step_the_integrator_cannot_resolve_is_refused() {
    let e = err(&GOOD.replace("dt_s = 1e-3", "dt_s = 1.0"));
    assert!(e.contains("key `run.dt_s` = 1"), "{e}");
    assert!(e.contains("a step the integrator resolves"), "{e}");
    let bound = |kp: f64| {
        let text = GOOD.replace("[run]", &format!("[controller]\nkp = {kp}\n[run]"));
        let e = err(&text.replace("dt_s = 1e-3", "dt_s = 0.5"));
        let at_most = e.split("at most ").nth(1).unwrap();
        at_most.split(' ').next().unwrap().parse::<f64>().unwrap()
    };
    // The pendulum's rate bounds the step at a low gain, the gain's at a high one.
    assert!((bound(1.0) - bound(4.0)).abs() < 1e-12);
    assert!((bound(1e4) - 0.01).abs() < 1e-12, "{}", bound(1e4));
    parse(Path::new("scenes/good.toml"), GOOD)
        .unwrap()
        .cases(None)
        .unwrap();
}

/// Numbers in messages are short: `1e-300`, not three hundred zeros.
#[test]
fn numbers_in_messages_are_short() {
    let e = err(&GOOD.replace("mass_kg = 0.010", "mass_kg = -1e-300"));
    assert!(e.contains("= -1e-300: expected"), "{e}");
    assert_eq!(aerotail::files::short(1.5e150), "1.5e150");
    assert_eq!(aerotail::files::short(0.25), "0.25");
    assert_eq!(aerotail::files::short(-3e-7), "-3e-7");
}

/// A refusal names the key that holds the bad value, in the loader's own words: a massless
/// robot on `robot.body_mass_kg` (it was `tails.t = aerotail: expected invalid body inertia`),
/// a duration shorter than half a step on `run.duration_s` (not `run.dt_s`), a duplicate key
/// by its name.
#[test]
fn refusals_blame_the_key_that_holds_the_value() {
    let massless = "[tails.t]\nkind = \"aerotail\"\n[robot]\nbody_mass_kg = 0\n[run]\n\
                    duration_s = 1.0\ndt_s = 1e-3\n";
    let e = err(massless);
    assert!(
        e.contains("key `robot.body_mass_kg`: invalid body inertia"),
        "{e}"
    );
    assert!(!e.contains("expected invalid"), "{e}");
    let e = err(&GOOD.replace("duration_s = 1.0", "duration_s = 1e-9"));
    assert!(e.contains("key `run.duration_s` = 1e-9"), "{e}");
    let e = err(&GOOD.replace("dt_s = 1e-3", "dt_s = 1e-3\ndt_s = 2e-3"));
    assert!(
        e.contains("key `run.dt_s`") && e.contains("duplicate key"),
        "{e}"
    );
}

/// Every read is bounded: `/dev/zero` as a scene is refused (it was read to 2 GB), now before
/// it is opened, as a device is not a regular file (`aerotail::files::check_regular`); a
/// regular file over `files::MAX_SCENE_BYTES` is refused after a bounded read.
#[cfg(unix)]
#[test]
fn an_endless_scene_is_refused_after_a_bounded_read() {
    let e = load(Path::new("/dev/zero")).unwrap_err().to_string();
    assert!(
        e.contains("/dev/zero: cannot read") && e.contains("is a character device"),
        "{e}"
    );
    let e = load_grid(Path::new("/dev/zero")).unwrap_err().to_string();
    assert!(e.contains("is a character device"), "{e}");
}

#[test]
fn a_scene_without_run_names_the_run_table() {
    let e = err(&GOOD.replace("[run]\nduration_s = 1.0\ndt_s = 1e-3\n", ""));
    assert!(
        e.contains("scenes/bad.toml") && e.contains("key `run`") && e.contains("[balance]"),
        "{e}"
    );
}
