//! The two-tail robot from a scene file (`[two_axis]`): `run` and `sweep` take it like every
//! other 3D case, it is the same robot and law as the two-axis study, and its planar model is
//! the twin of the axis it starts tilted about.

use std::f64::consts::PI;
use std::path::PathBuf;

use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisRun, TwoAxisSim};
use aerotail_lab::experiments::sweep::{self, Engines, SweepOptions};
use aerotail_lab::experiments::two_axis::{twin_of, two_tail_spec, TWO_TAIL_URDF};
use aerotail_lab::experiments::{run_planar, run_two_axis, Comparison};
use aerotail_lab::scene::{self, Case, RapierSetup};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A scene in `scenes/rapier/` (so that its relative URDF path resolves) with `two_axis` as
/// its `[two_axis]` body.
fn scene_text(two_axis: &str, extra: &str) -> String {
    format!(
        "[tails.aerotail]\nkind = \"mass-drag\"\nurdf = \"../../urdf/monopod_aerotail_2tails.urdf\"\n\
         \n[run]\nduration_s = 2.0\ndt_s = 1e-4\n{extra}\n[two_axis]\n{two_axis}\n"
    )
}

fn cases(text: &str) -> Result<Vec<Case>, scene::SceneError> {
    let file = repo().join("scenes/rapier/two_axis_test.toml");
    scene::parse(&file, text)?.cases(None)
}

fn one_case(text: &str) -> Case {
    let mut c = cases(text).unwrap();
    assert_eq!(c.len(), 1);
    c.remove(0)
}

/// A scene's two-axis case is the study's robot, options and law: the same samples, step for
/// step, as `TwoAxisSim` on `urdf/monopod_aerotail_2tails.urdf` with the same options.
#[test]
fn a_two_axis_scene_runs_the_studys_robot_step_for_step() {
    let case = one_case(&scene_text("tilt_deg = 30\nazimuth_deg = 45", ""));
    let (run, error) = run_two_axis(&case).unwrap().unwrap();
    assert!(error.is_none(), "{error:?}");
    let direct = TwoAxisSim::from_urdf_str(
        TWO_TAIL_URDF,
        "urdf/monopod_aerotail_2tails.urdf",
        TwoAxisOptions {
            tilt_deg: 30.0,
            azimuth_deg: 45.0,
            ..Default::default()
        },
    )
    .unwrap()
    .run(2.0)
    .unwrap();
    assert_eq!(run, direct);
}

/// On an axis the 3D run seen from that tail is the planar twin's problem: the same `J`, `G`
/// and `It`, so the same first torque (to 1e-6), and the same θ1 difference as the study's
/// twin (`twin_of`, `twins.csv`: 0.22° RMS on the pitch axis, 2.2° on the roll axis, whose
/// tail sits higher) to 1e-3°. The view's `θ1 − π` is the error on that axis (the other is
/// idle), and the energies are both motors'.
#[test]
fn on_an_axis_the_case_is_its_planar_twin() {
    for (az, axis) in [(0.0, 0usize), (180.0, 0), (90.0, 1)] {
        let case = one_case(
            &scene_text(&format!("azimuth_deg = {az}"), "")
                .replace("duration_s = 2.0", "duration_s = 4.0"),
        );
        let Some(RapierSetup::TwoAxis(t)) = &case.rapier else {
            panic!("not a two-axis case")
        };
        assert_eq!(t.twin_axis, axis, "azimuth {az}");
        assert_eq!(TwoAxisRun::twin_axis(az), axis);
        let (run, _) = run_two_axis(&case).unwrap().unwrap();
        let view = run.as_planar(axis, az);
        let planar = run_planar(&case).unwrap();
        let first = (view.samples[0].tau_motor - planar[0].tau_motor).abs();
        assert!(
            first <= 1e-6 * planar[0].tau_motor.abs(),
            "azimuth {az}: first torque 3D {} planar {}",
            view.samples[0].tau_motor,
            planar[0].tau_motor
        );
        let cmp = Comparison::of(&planar, &view.samples).unwrap();
        let twin = twin_of(&two_tail_spec(None), axis, 30.0, 4.0).unwrap();
        assert!(
            (cmp.rms_theta1_deg - twin.rms_diff_deg).abs() < 1e-3,
            "azimuth {az}: {} against the study's twin {}",
            cmp.rms_theta1_deg,
            twin.rms_diff_deg
        );
        for (x, v) in run.samples.iter().zip(&view.samples) {
            let on_axis = (v.theta1 - PI).to_degrees();
            assert!(
                (on_axis - x.error_deg[axis]).abs() < 1e-3,
                "azimuth {az} t {}: view {on_axis} error {:?}",
                x.t,
                x.error_deg
            );
            let both = x.energy_abs_j[0] + x.energy_abs_j[1];
            assert_eq!(v.energy_abs, both);
        }
    }
}

/// A `[grid]` over the azimuth sweeps the two-axis robot: every case balances, and each
/// row's 3D energy is that run's, both motors'.
#[test]
fn sweep_takes_a_two_axis_grid() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().to_path_buf();
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = scene_text("tilt_deg = 20", "")
        .replace("../../urdf/", &format!("{}/urdf/", repo().display()))
        + "\n[grid]\n\"two_axis.azimuth_deg\" = [0, 60]\n";
    let file = dir.join("scene.toml");
    std::fs::write(&file, &text).unwrap();
    let out = dir.join("out");
    let opts = SweepOptions {
        engines: Engines::Both,
        set: None,
        jobs: 2,
        shard: (0, 1),
    };
    let r = sweep::run(&file, &out, &opts, &|_, _, _| {}).unwrap();
    assert_eq!(r.rows.len(), 2);
    for (row, az) in r.rows.iter().zip([0.0, 60.0]) {
        assert_eq!(row.params["two_axis.azimuth_deg"], az);
        assert_eq!(row.outcome, sweep::Outcome::Balanced, "{row:?}");
        let direct = TwoAxisSim::from_urdf_str(
            TWO_TAIL_URDF,
            "urdf/monopod_aerotail_2tails.urdf",
            TwoAxisOptions {
                tilt_deg: 20.0,
                azimuth_deg: az,
                ..Default::default()
            },
        )
        .unwrap()
        .run(2.0)
        .unwrap();
        let last = direct.samples.last().unwrap();
        let energy = last.energy_abs_j[0] + last.energy_abs_j[1];
        let rapier = row.rapier.as_ref().unwrap();
        assert_eq!(rapier.energy_abs_j, energy, "azimuth {az}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn refused(text: &str, key: &str, says: &str) {
    let e = cases(text).expect_err(text).to_string();
    assert!(e.contains(&format!("key `{key}`")), "{e}");
    assert!(e.contains(says), "{e}");
}

/// What a two-axis scene cannot mean is refused with its key, before anything runs.
#[test]
fn two_axis_scenes_that_cannot_run_are_refused() {
    let two = "azimuth_deg = 0";
    refused(
        &scene_text(two, "\n[rapier]\nbase = \"contact\""),
        "rapier",
        "not both",
    );
    refused(
        &scene_text(two, "correction_deg = 30"),
        "run.correction_deg",
        "two_axis.tilt_deg is the starting tilt",
    );
    refused(
        &scene_text("tilt_deg = 95", ""),
        "two_axis.tilt_deg",
        "[0, 90)",
    );
    refused(&scene_text("dt_s = 0.5", ""), "two_axis.dt_s", "(0, 0.1]");
    refused(
        &scene_text("solver_iterations = 0", ""),
        "two_axis.solver_iterations",
        "sub-steps",
    );
    refused(
        &scene_text("roll_tail_height_m = 0.2", ""),
        "two_axis.roll_tail_height_m",
        "from the URDF file",
    );
    refused(
        &scene_text(two, "").replace("kind = \"mass-drag\"", "kind = \"rw\""),
        "tails.aerotail.kind",
        "have inducers",
    );
    refused(
        &(scene_text(two, "") + "\n[sweep]\nparameter = \"correction_deg\"\nvalues = [10, 20]\n"),
        "sweep.parameter",
        "[grid] on two_axis.tilt_deg",
    );
    // A one-tail monopod is not a two-axis robot: its loader's message, on the URDF's key.
    refused(
        &scene_text(two, "").replace("monopod_aerotail_2tails.urdf", "monopod_aerotail.urdf"),
        "tails.aerotail.urdf",
        "no joint `roll_tail_joint`",
    );
    let unknown = cases(&scene_text("azimuth = 0", ""))
        .unwrap_err()
        .to_string();
    assert!(unknown.contains("unknown field `azimuth`"), "{unknown}");
}

/// A generated two-axis robot follows the tail's keys: a longer tail (0.07 m, twice the
/// area) balances, and its planar twin has that tail (`k` grows as `A l³`).
#[test]
fn a_generated_two_axis_robot_follows_the_tail_keys() {
    let text = "[tails.long]\nkind = \"mass-drag\"\nmass_kg = 1e-4\nhalf_length_m = 0.07\n\
                inducer_area_m2 = 1e-3\n\n[run]\nduration_s = 2.0\ndt_s = 1e-4\n\n[two_axis]\n\
                tilt_deg = 20\n";
    let long = one_case(text);
    let reference = one_case(&text.replace("half_length_m = 0.07\ninducer_area_m2 = 1e-3\n", ""));
    let k = |c: &Case| c.model.params().tail.drag.k_positive;
    let ratio = k(&long) / k(&reference);
    let expected = 2.0 * (0.07f64 / 0.05).powi(3);
    assert!(
        (ratio / expected - 1.0).abs() < 1e-4,
        "{ratio} vs {expected}"
    );
    let (run, error) = run_two_axis(&long).unwrap().unwrap();
    assert!(error.is_none(), "{error:?}");
    assert!(run.fell_at_s.is_none());
    assert!(run.samples.last().unwrap().tilt_deg < 1.0);
}
