//! Tests of the URDF loader against the planar model, the generator, and bad input.

use super::*;
use crate::planar::RobotParams;
use approx::assert_relative_eq;
use std::f64::consts::PI;

fn reference_xml(tail: MonopodTail) -> String {
    MonopodSpec::reference(tail).to_urdf_string().unwrap()
}

/// The planar passive pendulum `Jb θ̈1 = −G sin θ1` (tail free: it exerts nothing on the body),
/// integrated with RK4 at `h` s, sampled every `every` steps.
fn planar_passive_fall(p: &RobotParams, theta0: f64, h: f64, steps: usize) -> Vec<f64> {
    let (jb, g) = (p.body_inertia_kg_m2(), p.gravity_coefficient_nm());
    let f = |th: f64, w: f64| (w, -g / jb * th.sin());
    let (mut th, mut w) = (theta0, 0.0);
    let mut out = vec![th];
    for _ in 0..steps {
        let (k1t, k1w) = f(th, w);
        let (k2t, k2w) = f(th + 0.5 * h * k1t, w + 0.5 * h * k1w);
        let (k3t, k3w) = f(th + 0.5 * h * k2t, w + 0.5 * h * k2w);
        let (k4t, k4w) = f(th + h * k3t, w + h * k3w);
        th += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
        w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
        out.push(th);
    }
    out
}

fn fall_rms_deg(tail: MonopodTail, dt: f64, iters: usize, leg_mass: f64) -> (f64, f64) {
    let spec = MonopodSpec {
        tail,
        leg_mass_kg: leg_mass,
        ..Default::default()
    };
    let xml = spec.to_urdf_string().unwrap();
    let tilt = 10f64.to_radians();
    let theta0 = PI - tilt;
    let opts = LoadOptions {
        initial_pitch_rad: theta0 - PI,
        ..Default::default()
    };
    let mut robot = load_str(&xml, "<test>", &opts).unwrap();
    robot.world.integration_parameters.dt = dt as f32;
    robot.world.integration_parameters.num_solver_iterations = iters;
    let steps = (1.0 / dt).round() as usize;
    let sub = 20;
    let planar = planar_passive_fall(&spec.robot_params(), theta0, dt / sub as f64, steps * sub);
    assert_relative_eq!(robot.planar_theta1(), theta0, epsilon = 1e-6);
    let (mut sum, mut max) = (0.0, 0.0f64);
    for k in 1..=steps {
        robot.world.step();
        let d = robot.planar_theta1() - planar[k * sub];
        let e = (d - (d / (2.0 * PI)).round() * 2.0 * PI).to_degrees();
        sum += e * e;
        max = max.max(e.abs());
    }
    ((sum / steps as f64).sqrt(), max)
}
