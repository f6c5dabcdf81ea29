//! Tests of the URDF loader against the planar model, the generator, and bad input.

use super::*;
use crate::planar::RobotParams;
use approx::assert_relative_eq;
use rapier3d::math::Vector;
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

fn load(xml: &str, opts: LoadOptions) -> LoadedRobot {
    load_str(xml, "<test>", &opts).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn urdf_rs_reads_the_files_unchanged_and_skips_the_extension() {
    for tail in [MonopodTail::Rw, MonopodTail::Aerotail] {
        let robot = rapier3d_urdf::urdf_rs::read_from_string(&reference_xml(tail)).unwrap();
        assert_eq!(robot.links.len(), 4);
        assert_eq!(robot.joints.len(), 3);
        assert_eq!(robot.links[3].name, "tail");
    }
    let doc = UrdfDocument::parse(&reference_xml(MonopodTail::Aerotail), "a").unwrap();
    assert_eq!(doc.inducers.len(), 2);
}

#[test]
fn round_trip_generator_loader_planar_params() {
    let span = MonopodSpec {
        tail: MonopodTail::Aerotail,
        inducer_span_m: Some(0.02),
        cd_front: 2.3,
        cd_back: 1.2,
        tail_mass_kg: Some(0.004),
        ..Default::default()
    };
    for spec in [
        MonopodSpec::reference(MonopodTail::Rw),
        MonopodSpec::reference(MonopodTail::Aerotail),
        span,
    ] {
        let want = spec.robot_params();
        let doc = UrdfDocument::parse(&spec.to_urdf_string().unwrap(), "s").unwrap();
        let got = planar_from_urdf(&doc, crate::aero::Air::default()).unwrap();
        let p = got.params;
        assert_eq!(p.tail.kind, want.tail.kind);
        // Masses to 1e-12 of the total (m1 comes from a difference of body-group sums).
        for (a, b) in [
            (p.leg_mass_kg, want.leg_mass_kg),
            (p.body_mass_kg, want.body_mass_kg),
            (p.tail.mass_kg, want.tail.mass_kg),
        ] {
            assert!((a - b).abs() < 1e-12 * want.total_mass_kg(), "{a} vs {b}");
        }
        for (a, b) in [
            (p.leg_half_length_m, want.leg_half_length_m),
            (p.tail.half_length_m, want.tail.half_length_m),
            (p.body_inertia_kg_m2(), want.body_inertia_kg_m2()),
            (p.tail_inertia_kg_m2(), want.tail_inertia_kg_m2()),
            (p.gravity_coefficient_nm(), want.gravity_coefficient_nm()),
            (p.total_mass_kg(), want.total_mass_kg()),
        ] {
            assert!(rel(a, b) < 1e-12, "{a} vs {b}");
        }
        for (a, b) in [
            (p.tail.drag.k_positive, want.tail.drag.k_positive),
            (p.tail.drag.k_negative, want.tail.drag.k_negative),
        ] {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-20), "{a} vs {b}");
        }
    }
    // The asymmetric coefficients land on the right side: front for φ̇ > 0.
    let p = planar_from_urdf(
        &UrdfDocument::parse(&span.to_urdf_string().unwrap(), "s").unwrap(),
        crate::aero::Air::default(),
    )
    .unwrap()
    .params;
    assert!(p.tail.drag.k_positive > p.tail.drag.k_negative);
}

/// Total mass, centre of mass and tail inertia about its axle: f64 from the parsed URDF to
/// 1e-12, rapier's own (f32) mass properties and the multibody mass matrix to 1e-6.
#[test]
fn rapier_mass_properties_match_the_planar_model() {
    for tail in [MonopodTail::Rw, MonopodTail::Aerotail] {
        let spec = MonopodSpec::reference(tail);
        let p = spec.robot_params();
        let (l1, m2) = (p.leg_half_length_m, p.tail.mass_kg);
        let com_z = (p.leg_mass_kg * l1 + (p.body_mass_kg + m2) * 2.0 * l1) / p.total_mass_kg();
        let mut robot = load(&spec.to_urdf_string().unwrap(), LoadOptions::default());
        // f64, parsed URDF.
        let d = robot.planar(crate::aero::Air::default()).unwrap();
        assert!(rel(d.total_mass_kg, p.total_mass_kg()) < 1e-12);
        assert!(rel(d.com_m[2], com_z) < 1e-12 && d.com_m[0].abs() < 1e-15);
        assert!(rel(d.tail_inertia_about_axle_kg_m2, p.tail_inertia_kg_m2()) < 1e-12);
        // f32, rapier's bodies.
        let bodies = &robot.world.bodies;
        let (mut m, mut s) = (0.0f64, [0.0f64; 3]);
        assert_eq!(
            robot.bodies.len(),
            2,
            "foot, leg and body are fused into one body"
        );
        for l in &robot.bodies {
            let rb = &bodies[l.body];
            let c = rb.center_of_mass();
            m += rb.mass() as f64;
            for (k, v) in [c.x, c.y, c.z].into_iter().enumerate() {
                s[k] += rb.mass() as f64 * v as f64;
            }
        }
        assert!(rel(m, p.total_mass_kg()) < 1e-6, "mass {m}");
        assert!(rel(s[2] / m, com_z) < 1e-6, "com z {}", s[2] / m);
        assert!((s[0] / m).abs() < 1e-6 * com_z);
        let rb = &bodies[robot.links["tail"].body];
        let mp = rb.mass_properties().local_mprops;
        let frame = mp.principal_inertia_local_frame;
        let pi = mp.principal_inertia();
        let iy: f64 = [Vector::X, Vector::Y, Vector::Z]
            .iter()
            .zip([pi.x, pi.y, pi.z])
            .map(|(axis, i)| {
                let a = frame * *axis;
                (a.y * a.y * i) as f64
            })
            .sum();
        let off = mp.local_com;
        let it = iy + rb.mass() as f64 * ((off.x * off.x + off.z * off.z) as f64);
        assert!(rel(it, p.tail_inertia_kg_m2()) < 1e-6, "It {it}");
        // The multibody's generalized mass matrix (pin, tail): [[Jb + It, It], [It, It]].
        robot.world.step();
        let (mb, _) = robot
            .world
            .multibody_joints
            .get(robot.pin.unwrap())
            .unwrap();
        let lu = mb.inv_augmented_mass();
        let mut minv = [[0.0f64; 2]; 2];
        for j in 0..2 {
            let mut e = rapier3d::na::DVector::<f32>::zeros(2);
            e[j] = 1.0;
            let x = lu.solve(&e).unwrap();
            minv[0][j] = x[0] as f64;
            minv[1][j] = x[1] as f64;
        }
        let det = minv[0][0] * minv[1][1] - minv[0][1] * minv[1][0];
        let mm = [
            [minv[1][1] / det, -minv[0][1] / det],
            [-minv[1][0] / det, minv[0][0] / det],
        ];
        let (jb, it_rapier, it) = (p.body_inertia_kg_m2(), it, p.tail_inertia_kg_m2());
        println!(
            "{}: rapier (f32) relative errors: mass {:.1e}, COM z {:.1e}, tail It {:.1e}; mass matrix {:.1e} {:.1e} {:.1e}",
            tail.name(),
            rel(m, p.total_mass_kg()),
            rel(s[2] / m, com_z),
            rel(it_rapier, it),
            rel(mm[0][0], jb + it),
            rel(mm[0][1], it),
            rel(mm[1][1], it)
        );
        for (a, b) in [
            (mm[0][0], jb + it),
            (mm[0][1], it),
            (mm[1][0], it),
            (mm[1][1], it),
        ] {
            assert!(rel(a, b) < 1e-6, "mass matrix {mm:?} vs Jb {jb}, It {it}");
        }
    }
}

#[test]
fn positive_pitch_tips_the_top_towards_plus_x_and_is_theta1_minus_pi() {
    let xml = reference_xml(MonopodTail::Rw);
    for base in [BaseMode::Pinned, BaseMode::Contact] {
        let pitch = 10f64.to_radians();
        let robot = load(
            &xml,
            LoadOptions {
                base,
                initial_pitch_rad: pitch,
                ..Default::default()
            },
        );
        let top = robot.link_pose_world("body").unwrap().translation;
        assert!((top.x - 0.0812 * pitch.sin()).abs() < 1e-6, "{top:?}");
        assert!((top.z - 0.0812 * pitch.cos()).abs() < 1e-6, "{top:?}");
        assert!((robot.root_pitch_rad() - pitch).abs() < 1e-6);
        assert!((robot.planar_theta1() - (PI + pitch)).abs() < 1e-6);
    }
}

/// The pinned robot, no motor, released from 10° tilt: θ1(t) against the planar pendulum
/// over 1 s. dt = 1 ms with 8 solver iterations (rapier's substeps: an effective 1/8000 s).
#[test]
fn pinned_passive_fall_matches_the_planar_model() {
    for tail in [MonopodTail::Rw, MonopodTail::Aerotail] {
        let spec = MonopodSpec::reference(tail);
        let theta0 = PI - 10f64.to_radians();
        let opts = LoadOptions {
            initial_pitch_rad: theta0 - PI,
            ..Default::default()
        };
        let mut robot = load(&spec.to_urdf_string().unwrap(), opts);
        let dt = 1e-3;
        robot.world.integration_parameters.dt = dt as f32;
        robot.world.integration_parameters.num_solver_iterations = 8;
        let (steps, sub) = (1000, 10);
        let planar =
            planar_passive_fall(&spec.robot_params(), theta0, dt / sub as f64, steps * sub);
        let (mut sum, mut max) = (0.0, 0.0f64);
        for k in 1..=steps {
            robot.world.step();
            let d = robot.planar_theta1() - planar[k * sub];
            let e = (d - (d / (2.0 * PI)).round() * 2.0 * PI).to_degrees();
            sum += e * e;
            max = max.max(e.abs());
        }
        let rms = (sum / steps as f64).sqrt();
        println!(
            "{}: passive fall RMS {rms:.4} deg, max {max:.4} deg",
            tail.name()
        );
        assert!(rms <= 0.1, "RMS {rms} deg");
        // It really fell: the planar reference swings through hanging within the second.
        assert!(planar.iter().any(|t| t.cos() > 0.99));
    }
}

#[test]
fn inducers_sit_at_the_tail_ends_in_world_space() {
    let spec = MonopodSpec::reference(MonopodTail::Aerotail);
    let opts = LoadOptions {
        initial_pitch_rad: 0.3,
        ..Default::default()
    };
    let mut robot = load(&spec.to_urdf_string().unwrap(), opts);
    robot.world.integration_parameters.dt = 1e-3;
    // Spin the tail so that it is not aligned with anything, then let the robot fall a while.
    let tail = robot.links["tail"].body;
    robot.world.bodies[tail].set_angvel(Vector::Y * 5.0, true);
    for _ in 0..100 {
        robot.world.step();
    }
    assert_eq!(robot.inducers.len(), 2);
    let axle = robot.world.bodies[tail].translation();
    let tail_x = *robot.world.bodies[tail].rotation() * Vector::X;
    let mut seen = [false; 2];
    for ind in &robot.inducers {
        assert_eq!(ind.link, "tail");
        assert_eq!(ind.body, tail);
        let pose = robot.inducer_pose_world(ind);
        let r = pose.translation - axle;
        assert!((r.length() - 0.05).abs() < 1e-6, "lever {}", r.length());
        let side = r.dot(tail_x);
        assert!((side.abs() - 0.05).abs() < 1e-6, "not at an end: {side}");
        seen[(side > 0.0) as usize] = true;
        // Normal = direction of travel for a positive spin about +y.
        let travel = Vector::Y.cross(r).normalize();
        let n = pose.rotation * Vector::Z;
        assert!(
            (n.dot(travel) - 1.0).abs() < 1e-5,
            "normal {n:?} travel {travel:?}"
        );
        assert_relative_eq!(ind.inducer.area_m2, 5e-4);
    }
    assert_eq!(seen, [true, true]);
}

#[test]
fn rapier_default_joint_damping_is_replaced_by_the_urdf_value() {
    let xml = reference_xml(MonopodTail::Rw).replace(
        r#"<dynamics damping="0" friction="0"/>"#,
        r#"<dynamics damping="0.002" friction="0"/>"#,
    );
    for (xml, want) in [(reference_xml(MonopodTail::Rw), 0.0f32), (xml, 0.002)] {
        let robot = load(&xml, LoadOptions::default());
        let (mb, _) = robot
            .world
            .multibody_joints
            .get(robot.pin.unwrap())
            .unwrap();
        assert_eq!(mb.damping().as_slice(), &[0.0, want]);
        assert_eq!(robot.joints["tail_joint"].damping as f32, want);
    }
}

#[test]
fn contact_mode_stands_on_its_foot() {
    let robot = load(
        &reference_xml(MonopodTail::Rw),
        LoadOptions {
            base: BaseMode::Contact,
            ..Default::default()
        },
    );
    let mut robot = robot;
    let ground = robot.world.colliders[robot.ground_collider.unwrap()].compute_aabb();
    assert!(
        (ground.maxs.z + 0.001).abs() < 1e-6,
        "ground top {}",
        ground.maxs.z
    );
    robot.world.integration_parameters.dt = 1.0 / 240.0;
    for _ in 0..240 {
        robot.world.step();
    }
    let foot = robot.link_pose_world("foot").unwrap().translation;
    assert!(foot.length() < 1e-3, "foot drifted to {foot:?}");
    assert!(robot.root_pitch_rad().abs() < 1e-3);
}

/// A 5° fall on the ground for 0.2 s (to about 23°, before the foot would need more than μ = 1):
/// the knife edge holds (it only rolls: r·β ≈ 0.3 mm) and the tilt tracks the pinned robot.
#[test]
fn contact_fall_tracks_the_pinned_fall_while_the_foot_holds() {
    let xml = reference_xml(MonopodTail::Rw);
    for dt in [1.0f64 / 60.0, 1.0 / 240.0] {
        let mk = |base| {
            let opts = LoadOptions {
                base,
                initial_pitch_rad: -5f64.to_radians(),
                ..Default::default()
            };
            let mut r = load(&xml, opts);
            r.world.integration_parameters.dt = dt as f32;
            r
        };
        let (mut c, mut p) = (mk(BaseMode::Contact), mk(BaseMode::Pinned));
        let (mut slip, mut lift, mut dtheta) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..(0.2 / dt).round() as usize {
            c.world.step();
            p.world.step();
            let f = c.link_pose_world("foot").unwrap().translation;
            slip = slip.max(f.x.abs());
            lift = lift.max(f.z.abs());
            dtheta = dtheta.max((c.root_pitch_rad() - p.root_pitch_rad()).abs().to_degrees());
        }
        println!("contact fall dt {dt:.4}: foot |x| {slip:.2e} m, |z| {lift:.2e} m, max |Δθ1| {dtheta:.2} deg, pinned at {:.1} deg", p.root_pitch_rad().to_degrees());
        assert!(p.root_pitch_rad().to_degrees() < -20.0);
        assert!(slip < 3e-3 && lift < 5e-4, "foot moved: {slip} {lift}");
        assert!(dtheta < 3.0, "{dtheta}");
    }
}

/// rapier's f32 multibody mass matrix stays accurate for tails far lighter than the reference:
/// the inverse `[[1/Jb, −1/Jb], [−1/Jb, 1/Jb + 1/It]]` to 1e-5 down to a 10 mg tail.
#[test]
fn light_tails_keep_an_accurate_f32_mass_matrix() {
    for m2 in [1e-2, 1e-3, 1e-4, 1e-5] {
        let spec = MonopodSpec {
            tail: MonopodTail::Aerotail,
            tail_mass_kg: Some(m2),
            ..Default::default()
        };
        let p = spec.robot_params();
        let mut robot = load(&spec.to_urdf_string().unwrap(), LoadOptions::default());
        robot.world.step();
        let (mb, _) = robot
            .world
            .multibody_joints
            .get(robot.pin.unwrap())
            .unwrap();
        let lu = mb.inv_augmented_mass();
        let solve = |j: usize| {
            let mut e = rapier3d::na::DVector::<f32>::zeros(2);
            e[j] = 1.0;
            lu.solve(&e).unwrap()
        };
        let (jb, it) = (p.body_inertia_kg_m2(), p.tail_inertia_kg_m2());
        let (e00, e11) = (
            rel(solve(0)[0] as f64, 1.0 / jb),
            rel(solve(1)[1] as f64, 1.0 / jb + 1.0 / it),
        );
        println!(
            "m2 = {m2:e} kg: Jb/It = {:.0}, relative error of M^-1: {e00:.1e}, {e11:.1e}",
            jb / it
        );
        assert!(e00 < 1e-5 && e11 < 1e-5);
    }
}

/// The reference AeroTail spinning freely at the paper's 355 rad/s for 1 s: pinned at 1/60 s and
/// standing on the ground at 1/240 s, the spin is kept and the robot stays upright-ish.
///
/// Standing, the robot is an uncontrolled inverted pendulum (`τ = √(l/g) ≈ 90 ms`): in 1 s any
/// rounding is amplified `e^(1/τ) ≈ 6e4` times, so the pitch bound only says the spin does not
/// tip it over. With the true inertias (a 1.5 cm body, the leg's yaw moment on yaw) it reads
/// 6.1° with or without fused links; the 5° bound of the robot with rapier's permuted inertias
/// became 10°.
#[test]
fn a_fast_spinning_aerotail_stays_stable() {
    let xml = reference_xml(MonopodTail::Aerotail);
    for (base, dt) in [
        (BaseMode::Pinned, 1.0f32 / 60.0),
        (BaseMode::Contact, 1.0 / 240.0),
    ] {
        let mut robot = load(
            &xml,
            LoadOptions {
                base,
                ..Default::default()
            },
        );
        robot.world.integration_parameters.dt = dt;
        let h = robot.joints["tail_joint"].handle.unwrap();
        let (mb, link) = robot.world.multibody_joints.get_mut(h).unwrap();
        let id = mb.link(link).unwrap().assembly_id();
        mb.generalized_velocity_mut()[id] = 355.0;
        let tail = robot.links["tail"].body;
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for _ in 0..(1.0 / dt).round() as usize {
            robot.world.step();
            let w = robot.world.bodies[tail].angvel().y;
            lo = lo.min(w);
            hi = hi.max(w);
        }
        let pitch = robot.root_pitch_rad().to_degrees();
        println!("{base:?} dt {dt:.4}: tail speed in [{lo:.2}, {hi:.2}] rad/s, pitch after 1 s {pitch:.2} deg");
        assert!((lo - 355.0).abs() < 1.0 && (hi - 355.0).abs() < 1.0);
        assert!(pitch.abs() < 10.0, "{pitch}");
    }
}

/// The inertia about each local axis of rapier mass properties: `Σ I_i (a · R e_i)²`.
fn inertia_about(mp: &rapier3d::prelude::MassProperties, axis: rapier3d::math::Vector) -> f64 {
    let r = mp.principal_inertia_local_frame;
    let pi = mp.principal_inertia();
    use rapier3d::math::Vector;
    [(pi.x, Vector::X), (pi.y, Vector::Y), (pi.z, Vector::Z)]
        .iter()
        .map(|&(i, e)| i as f64 * (axis.dot(r * e) as f64).powi(2))
        .sum()
}

#[test]
fn link_inertia_keeps_its_axes() {
    use rapier3d::math::Vector;
    // A thin upright rod: small about z. (`MassProperties::with_inertia_matrix` in rapier 0.36
    // returns it small about x.)
    let i = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(2e-6, 2e-6, 2e-9));
    let mp = super::mass_properties(&nalgebra::Vector3::zeros(), 0.021, &i);
    for (axis, want) in [(Vector::X, 2e-6), (Vector::Y, 2e-6), (Vector::Z, 2e-9)] {
        let got = inertia_about(&mp, axis);
        assert!(
            (got - want).abs() < 1e-6 * want.max(1e-9),
            "about {axis:?}: {got:e}, expected {want:e}"
        );
    }
    // A general symmetric tensor: I·a for the three axes and a diagonal one.
    let i = nalgebra::Matrix3::new(3e-6, 1e-7, -2e-7, 1e-7, 2e-6, 5e-8, -2e-7, 5e-8, 1e-6);
    let mp = super::mass_properties(&nalgebra::Vector3::zeros(), 0.01, &i);
    for a in [
        nalgebra::Vector3::x(),
        nalgebra::Vector3::y(),
        nalgebra::Vector3::z(),
        nalgebra::Vector3::new(1.0, 1.0, 1.0).normalize(),
    ] {
        let want = (a.transpose() * i * a)[0];
        let got = inertia_about(&mp, Vector::new(a.x as f32, a.y as f32, a.z as f32));
        assert!(
            (got - want).abs() < 1e-5 * want,
            "about {a:?}: {got:e}, expected {want:e}"
        );
    }
}

fn two_tail_xml() -> String {
    MonopodSpec {
        tails: 2,
        ..MonopodSpec::reference(MonopodTail::Aerotail)
    }
    .to_urdf_string()
    .unwrap()
}

#[test]
fn standard_tools_read_the_two_tail_robot() {
    let want = two_tail_xml();
    let robot = rapier3d_urdf::urdf_rs::read_from_string(&want).unwrap();
    assert_eq!(robot.links.len(), 5);
    let axes: Vec<[f64; 3]> = robot
        .joints
        .iter()
        .filter(|j| j.name.ends_with("tail_joint"))
        .map(|j| j.axis.xyz.0)
        .collect();
    assert_eq!(axes, vec![[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]);
    let doc = UrdfDocument::parse(&want, "two").unwrap();
    assert_eq!(doc.inducers.len(), 6, "two per tail, two body faces");
}

/// Each roll-tail inducer's normal is the travel of its centre for a positive spin about `x`
/// (`ω x̂ × r`), as the pitch tail's are for a spin about `y`: `cd_front` leads on both tails.
#[test]
fn roll_tail_inducers_face_their_travel() {
    let robot = load_str(&two_tail_xml(), "two", &LoadOptions::default()).unwrap();
    for ind in robot.inducers.iter().filter(|i| i.link == "roll_tail") {
        let pose = robot.inducer_pose_world(ind);
        let body = robot.world.bodies[ind.body].position().translation;
        let r = pose.translation - body;
        let travel = rapier3d::math::Vector::X.cross(r).normalize();
        let normal = pose.rotation * rapier3d::math::Vector::Z;
        assert!(
            (normal - travel).length() < 1e-6,
            "{}: {normal:?} vs {travel:?}",
            ind.name
        );
    }
}

/// The kinematic tree computed once gives every link the pose the per-link walk gives, and the
/// parents, children and subtrees of the file: on the two-tail robot (a mast, two tails).
#[test]
fn the_tree_agrees_with_the_per_link_walk() {
    let xml = MonopodSpec {
        tails: 2,
        ..MonopodSpec::reference(MonopodTail::Aerotail)
    }
    .to_urdf_string()
    .unwrap();
    let doc = UrdfDocument::parse(&xml, "two.urdf").unwrap();
    let tree = doc.tree();
    // The pose by a walk up the parent joints, each found by a search of the joints.
    let walk = |link: &str| {
        let mut pose = rapier3d::glamx::DPose3::IDENTITY;
        let mut cur = link;
        while let Some(j) = doc.parent_joint(cur) {
            pose = j.origin.pose() * pose;
            cur = &j.parent;
        }
        pose
    };
    for l in &doc.links {
        let (a, b) = (tree.pose_in_root(&l.name), walk(&l.name));
        assert!(
            (a.translation - b.translation).length() < 1e-12,
            "{}",
            l.name
        );
        assert!(a.rotation.angle_between(b.rotation) < 1e-12, "{}", l.name);
        assert_eq!(doc.link_pose_in_root(&l.name), a);
        assert_eq!(
            tree.parent_joint(&l.name).map(|j| &j.name),
            doc.parent_joint(&l.name).map(|j| &j.name)
        );
    }
    let tail = doc
        .joints
        .iter()
        .find(|j| j.name == "roll_tail_joint")
        .unwrap();
    let below = tree.subtree(tail.child.as_str());
    assert!(below.contains(tail.child.as_str()));
    assert!(!below.contains(tail.parent.as_str()));
    let root = doc.root_link().unwrap();
    assert_eq!(tree.subtree(root.name.as_str()).len(), doc.links.len());
}

/// `LoadOptions::inertia_floor`: rapier is handed each thin tail's smallest moment raised to 1 %
/// of its largest (the warnings name both tails), the true masses keep the file's, and a
/// fraction outside `[0, 1]` is refused naming the option.
#[test]
fn inertia_floor_raises_the_thin_tails_for_rapier_only() {
    let xml = MonopodSpec::reference_two_tails(None)
        .to_urdf_string()
        .unwrap();
    let load = |floor| {
        load_str(
            &xml,
            "two_tails.urdf",
            &LoadOptions {
                base: BaseMode::Contact,
                inertia_floor: floor,
                ..Default::default()
            },
        )
    };
    let plain = load(None).unwrap();
    let floored = load(Some(1e-2)).unwrap();
    let w = floored.warnings.join("\n");
    assert!(w.contains("tail (+") && w.contains("roll_tail (+"), "{w}");
    for name in ["tail", "roll_tail"] {
        let b = floored.body(name).unwrap();
        let i = floored.world.bodies[b]
            .mass_properties()
            .local_mprops
            .principal_inertia();
        let (lo, hi) = (i.x.min(i.y).min(i.z), i.x.max(i.y).max(i.z));
        assert!(lo >= 0.99e-2 * hi, "{name}: {i:?}");
        let truth = |r: &LoadedRobot| *r.masses.get(r.body(name).unwrap()).unwrap();
        assert_eq!(truth(&floored), truth(&plain));
    }
    let e = load(Some(1.5)).err().unwrap().to_string();
    assert!(e.contains("inertia_floor"), "{e}");
}
