//! The 3D monopod against its planar twin.

use aerotail::control::{BalanceController, BodyReading, ControlModel, PdGains};
use aerotail::experiments::{Comparison, Metrics};
use aerotail::planar::{Integrator, PlanarModel, PlanarState, RobotParams, TailKind};
use aerotail::rapier::monopod::{MonopodOptions, MonopodRun, MonopodSim};
use aerotail::urdf::BaseMode;
use std::path::Path;

const DT: f64 = 5e-4;

fn urdf(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf").join(name)
}

fn planar(params: RobotParams, correction_deg: f64, duration: f64) -> Vec<aerotail::planar::Sample> {
    let model = PlanarModel::new(params).unwrap();
    let ctl = BalanceController::new(PdGains { kp: 16.34, kd: 3.99 }, ControlModel::of(model.params()));
    model.simulate(
        PlanarState::at_rest(std::f64::consts::PI - correction_deg.to_radians()),
        duration,
        1e-4,
        Integrator::Rk4,
        |s, sin| {
            ctl.motor_torque_with_sin(
                &BodyReading {
                    theta1: s.theta1,
                    omega1: s.omega1,
                    motor_speed: s.motor_speed(),
                },
                sin,
            )
        },
    )
}

fn run3d(file: &str, options: MonopodOptions, duration: f64) -> (MonopodRun, RobotParams) {
    let sim = MonopodSim::from_urdf_file(&urdf(file), options).unwrap();
    let params = *sim.planar_params();
    (sim.run(duration).unwrap(), params)
}

fn report(c: &Comparison) {
    eprintln!(
        "rms {:.4} deg, max {:.4} deg, rel {:?}",
        c.rms_theta1_deg, c.max_abs_theta1_deg, c.relative_difference
    );
}

#[test]
fn pinned_example_matches_the_planar_model() {
    for (file, kind) in [("monopod_rw.urdf", TailKind::Rw), ("monopod_aerotail.urdf", TailKind::MassDrag)] {
        let (run, params) = run3d(file, MonopodOptions { dt_s: DT, ..Default::default() }, 3.0);
        assert_eq!(params.tail.kind, kind);
        assert!(run.fell_at_s.is_none());
        let p = planar(params, 90.0, 3.0);
        let c = Comparison::of(&p, &run.samples).unwrap();
        eprintln!("{file}:");
        report(&c);
        assert!(c.rms_theta1_deg < 0.2, "{file}: {}", c.rms_theta1_deg);
        let r = &c.relative_difference;
        for (what, v) in [("peak torque", r.peak_torque), ("peak speed", r.peak_speed), ("peak tail speed", r.peak_tail_speed), ("energy abs", r.energy_abs), ("energy signed", r.energy_signed)] {
            assert!(v.abs() < 0.02, "{file}: {what} differs by {:.2} %", 100.0 * v);
        }
        if kind == TailKind::MassDrag {
            let mut ideal = params;
            ideal.tail.kind = TailKind::Aerotail;
            ideal.tail.mass_kg = 0.0;
            ideal.tail.rotor_inertia_kg_m2 = 0.0;
            let c = Comparison::of(&planar(ideal, 90.0, 3.0), &run.samples).unwrap();
            eprintln!("{file} against the massless ideal:");
            report(&c);
            let m = Metrics::of(&run.samples).unwrap();
            eprintln!("{m:?}");
        }
    }
}

#[test]
fn scratch_light_tail() {
    let Ok(path) = std::env::var("AEROTAIL_URDF") else { return };
    for dt in [1e-3, 5e-4] {
        let sim = MonopodSim::from_urdf_file(Path::new(&path), MonopodOptions { dt_s: dt, ..Default::default() }).unwrap();
        let params = *sim.planar_params();
        let run = sim.run(3.0).unwrap();
        let c = Comparison::of(&planar(params, 90.0, 3.0), &run.samples).unwrap();
        eprintln!("dt {dt} mass {}", params.tail.mass_kg);
        report(&c);
        let mut ideal = params;
        ideal.tail.kind = TailKind::Aerotail;
        ideal.tail.mass_kg = 0.0;
        let c = Comparison::of(&planar(ideal, 90.0, 3.0), &run.samples).unwrap();
        report(&c);
    }
}
