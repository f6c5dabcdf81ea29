//! The contact settings against the closed forms, and what they cost: one row per setting and
//! solver-iteration count. `cargo run --release --example contact_table [-- --quick]`.
//!
//! Columns:
//! - `ball`, `cyl`: contact-point slip of a rolling 1 cm ball and a 1 cm cylinder on its side at
//!   1 ms, and of 10 cm ones at 1/60 s (`…60`), as a percentage of the distance rolled (closed
//!   form: 0);
//! - `roly`: the roly-poly's rest error at 10°, degrees (closed form: 0);
//! - `2t`: the two-tail robot from 30°: the largest contact-point slip over azimuths 0°, 90°, 30°,
//!   mm (closed form: 0), the foot link origin's largest displacement at azimuth 0° (`2t foot`,
//!   mm; rolling gives `r (θ − sin θ)` = 0.024, pivoting about the ball's centre 0.5), the yaw
//!   on the roll axis (azimuth 90°, mirror symmetry: 0), its largest idle pitch-tail torque, and
//!   µs per step (law and drag included);
//! - `1t`: the one-tail monopod's knife edge in the example test: its travel over pure rolling
//!   `r Δθ`, and its largest sideways roll after 1.5 s, degrees.

use std::time::Instant;

use aerotail::rapier::contacts::rigs::{rolling, roly_poly_rest_deg, Roller};
use aerotail::rapier::ContactSettings;
use aerotail::robots::monopod::{MonopodOptions, MonopodSim};
use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisSim};
use aerotail::urdf::BaseMode;

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let two = root.join("urdf/monopod_aerotail_2tails.urdf");
    let one = root.join("urdf/monopod_aerotail.urdf");
    let off = ContactSettings {
        recycling: false,
        ..ContactSettings::RAPIER
    };
    let rows: Vec<(&str, ContactSettings)> = vec![
        ("rapier 0.36 defaults", ContactSettings::RAPIER),
        ("recycling off", off),
        (
            "off, friction in bias",
            ContactSettings {
                friction_in_bias_pass: true,
                ..off
            },
        ),
        (
            "off, 300 Hz ζ 1",
            ContactSettings {
                stiffness_hz: Some(300.0),
                damping_ratio: 1.0,
                ..off
            },
        ),
        (
            "off, 300 Hz ζ 5, 4 PGS",
            ContactSettings {
                stiffness_hz: Some(300.0),
                damping_ratio: 5.0,
                pgs_iterations: 4,
                ..off
            },
        ),
        ("EXACT: 1000 Hz ζ 10, 4 PGS", ContactSettings::EXACT),
    ];
    let iterations: &[usize] = if quick { &[1] } else { &[1, 4] };
    println!(
        "{:<26} {:>2} {:>7} {:>7} {:>7} {:>7} {:>7} {:>8} {:>8} {:>9} {:>9} {:>6} {:>7} {:>7}",
        "setting",
        "it",
        "ball",
        "cyl",
        "ball60",
        "cyl60",
        "roly",
        "2t slip",
        "2t foot",
        "2t yaw90",
        "idle N·m",
        "µs",
        "1t trav",
        "1t roll"
    );
    for (name, s) in &rows {
        for &it in iterations {
            let pct = |r: Roller, rad: f32, dt: f32| {
                100.0 * rolling(r, rad, 1.0, dt, it, s, 1.0).slip_fraction()
            };
            let b1 = pct(Roller::Ball, 0.01, 1e-3);
            let c1 = pct(Roller::Cylinder, 0.01, 1e-3);
            let b60 = pct(Roller::Ball, 0.1, 1.0 / 60.0);
            let c60 = pct(Roller::Cylinder, 0.1, 1.0 / 60.0);
            let roly = roly_poly_rest_deg(s, it, 10.0) - 10.0;
            let (mut slip, mut foot, mut yaw90, mut idle, mut us) =
                (0.0f64, f64::NAN, f64::NAN, f64::NAN, 0.0);
            for az in [0.0, 90.0, 30.0] {
                let o = TwoAxisOptions {
                    azimuth_deg: az,
                    solver_iterations: it,
                    contact: *s,
                    ..Default::default()
                };
                let sim = TwoAxisSim::from_urdf_file(&two, o).expect("the two-tail robot loads");
                let t0 = Instant::now();
                match sim.run(4.0) {
                    Ok(run) => {
                        us = t0.elapsed().as_secs_f64() * 1e6 / run.samples.len() as f64;
                        let peak =
                            |f: &dyn Fn(&aerotail::robots::two_axis::TwoAxisSample) -> f64| {
                                run.samples.iter().map(f).fold(0.0, f64::max)
                            };
                        slip = slip
                            .max(1e3 * peak(&|x| x.contact_slip_m[0].hypot(x.contact_slip_m[1])));
                        if az == 0.0 {
                            foot = 1e3 * peak(&|x| x.slip_m[0].hypot(x.slip_m[1]));
                        }
                        if az == 90.0 {
                            yaw90 = run.samples.last().map_or(f64::NAN, |x| x.yaw_deg);
                            idle = peak(&|x| x.torque_nm[0].abs());
                        }
                        if run.fell_at_s.is_some() {
                            slip = f64::INFINITY;
                        }
                    }
                    Err(_) => slip = f64::NAN,
                }
            }
            let (travel, roll) = {
                let o = MonopodOptions {
                    base: BaseMode::Contact,
                    correction_deg: 30.0,
                    solver_iterations: it,
                    contact: *s,
                    ..Default::default()
                };
                match MonopodSim::from_urdf_file(&one, o).and_then(|m| m.run(3.0)) {
                    Ok(run) => {
                        let n = run.foot.len();
                        let th = run.samples[n - 1].theta1 - std::f64::consts::PI;
                        let pure = 1e-3 * (th + 30f64.to_radians());
                        let travel = run.foot[n - 1].slip_x_m / pure;
                        let roll = run.foot[n / 2..]
                            .iter()
                            .map(|f| f.roll_deg.abs())
                            .fold(0.0, f64::max);
                        (travel, roll)
                    }
                    Err(_) => (f64::NAN, f64::NAN),
                }
            };
            println!(
                "{:<26} {:>2} {:>6.3}% {:>6.3}% {:>6.3}% {:>6.3}% {:>+7.3} {:>8.4} {:>8.4} {:>+9.4} {:>9.1e} {:>6.1} {:>7.3} {:>7.4}",
                name, it, b1, c1, b60, c60, roly, slip, foot, yaw90, idle, us, travel, roll
            );
        }
    }
}
