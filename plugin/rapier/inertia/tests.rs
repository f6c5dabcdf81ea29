use super::*;
use nalgebra::{Rotation3, Vector3};
use rapier3d::prelude::{ColliderBuilder, PhysicsWorld, RigidBodyBuilder};

/// `|a − b| / |b|` of two tensors, nalgebra's or glam's.
fn rel_err<A: Copy + Into<Matrix3<f64>>, B: Copy + Into<Matrix3<f64>>>(a: &A, b: &B) -> f64 {
    let (a, b): (Matrix3<f64>, Matrix3<f64>) = ((*a).into(), (*b).into());
    (a - b).norm() / b.norm().max(1e-300)
}

/// Checked mass properties from nalgebra values.
fn props(
    mass_kg: f64,
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
) -> Result<BodyMassProperties, InertiaError> {
    BodyMassProperties::new(mass_kg, com.into(), inertia.into())
}

/// Distances from a fixed set of world points to a collider's shape: the same geometry gives the
/// same distances, however the shape is expressed.
fn distances(co: &rapier3d::prelude::Collider) -> Vec<f32> {
    let mut out = vec![];
    for i in -2..=2 {
        for j in -2..=2 {
            for k in -2..=4 {
                let p = Vector::new(i as Real, j as Real, k as Real) * 0.012;
                out.push(co.shape().distance_to_point(co.position(), p, true));
            }
        }
    }
    out
}

fn rotated(d: [f64; 3], axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
    r.matrix() * Matrix3::from_diagonal(&Vector3::from(d)) * r.matrix().transpose()
}

/// The upstream behaviour this module works around: rapier 0.36's (parry 0.31, glamx 0.3)
/// `with_inertia_matrix` keeps gram-scale moments sorted on unturned axes. When this test fails,
/// upstream is fixed and the workaround can go.
#[test]
fn upstream_rapier_permutes_small_inertias() {
    let upstream = |d: [f64; 3], scale: f64| {
        let m = Matrix3::from_diagonal(&Vector3::from(d)) * scale;
        let glam = rapier3d::math::Matrix::from_diagonal(Vector::new(
            m[(0, 0)] as Real,
            m[(1, 1)] as Real,
            m[(2, 2)] as Real,
        ));
        let mp = MassProperties::with_inertia_matrix(Vector::ZERO, 0.001, glam);
        rel_err(
            &BodyMassProperties::from_rapier(&mp).inertia_com_local_kg_m2,
            &m,
        )
    };
    // The thin leg: yaw's 2e-9 lands on roll.
    assert!(upstream([5.5e-7, 5.5e-7, 2e-9], 1.0) > 0.5);
    assert!(upstream([3.0, 2.0, 1.0], 1e-6) > 0.5);
    // The same shape of tensor at kg scale is right: it is the absolute threshold.
    assert!(upstream([3.0, 2.0, 1.0], 1.0) < 1e-6);
    // What this module hands rapier instead is right at both scales.
    for scale in [1e-6, 1.0] {
        let m = Matrix3::from_diagonal(&Vector3::new(3.0, 2.0, 1.0)) * scale;
        let p = props(0.001, Vector3::zeros(), m).unwrap();
        assert!(
            rel_err(
                &BodyMassProperties::from_rapier(&p.to_rapier()).inertia_com_local_kg_m2,
                &m
            ) < 1e-6
        );
    }
}

/// Every scale, every kind of tensor, every kind of collider placement: what rapier holds after
/// a few steps (so after its own recomputation) is the composite, to 1e-6.
#[test]
fn rapier_keeps_true_inertias_at_every_scale_with_colliders_anywhere() {
    let tensors = [
        ("axisymmetric", [5.5, 5.5, 0.02], Vector3::z(), 0.0),
        ("distinct", [3.0, 2.0, 1.5], Vector3::z(), 0.0),
        ("distinct, descending", [3.0, 2.0, 1.0], Vector3::z(), 0.0),
        ("rotated", [3.0, 2.0, 1.5], Vector3::new(1.0, 2.0, 3.0), 0.7),
    ];
    type Build = fn() -> ColliderBuilder;
    let placements: [(&str, Build); 5] = [
        ("no collider", || ColliderBuilder::ball(0.0)),
        ("offset ball", || {
            ColliderBuilder::ball(0.01).translation(Vector::new(0.0, 0.0, 0.04))
        }),
        ("rotated cuboid", || {
            ColliderBuilder::cuboid(0.01, 0.02, 0.03).rotation(Vector::new(0.3, -0.2, 0.9))
        }),
        ("offset, rotated cylinder", || {
            ColliderBuilder::cylinder(0.015, 0.001).position(Pose::new(
                Vector::new(0.02, 0.0, -0.01),
                Vector::new(1.5, 0.0, 0.0),
            ))
        }),
        ("offset compound", || {
            ColliderBuilder::compound(vec![
                (Pose::translation(0.01, 0.0, 0.0), SharedShape::ball(0.002)),
                (
                    Pose::translation(-0.01, 0.0, 0.0),
                    SharedShape::cuboid(0.001, 0.002, 0.003),
                ),
            ])
            .translation(Vector::new(0.0, 0.03, 0.0))
        }),
    ];
    for scale in [1e-10, 1e-6, 1e-3, 1.0, 1e3] {
        for (tname, d, axis, angle) in tensors {
            for (pname, build) in placements {
                let mut world = PhysicsWorld::new();
                let rb = world.insert_body(
                    RigidBodyBuilder::dynamic()
                        .rotation(Vector::new(0.2, 0.4, -0.3))
                        .gravity_scale(0.0),
                );
                let with_collider = pname != "no collider";
                let mut before = None;
                if with_collider {
                    let c = world.colliders.insert_with_parent(
                        build().density(0.0),
                        rb,
                        &mut world.bodies,
                    );
                    before = Some(distances(&world.colliders[c]));
                }
                let i = rotated(d, axis, angle) * scale;
                let own = props(1e-3 * scale.sqrt(), Vector3::new(0.001, -0.002, 0.04), i).unwrap();
                set_body_mass_properties(&mut world.bodies, &mut world.colliders, rb, &own)
                    .unwrap();
                for _ in 0..3 {
                    world.step();
                }
                let body = &world.bodies[rb];
                let got = BodyMassProperties::of_body(body);
                let what = format!("{tname} x {scale:e}, {pname}");
                assert!(
                    rel_err(&got.inertia_com_local_kg_m2, &i) < 1e-6,
                    "{what}: {} vs {i}",
                    got.inertia_com_local_kg_m2
                );
                assert!(
                    (got.com_local_m - own.com_local_m).length() < 1e-7,
                    "{what}"
                );
                assert!((got.mass_kg / own.mass_kg - 1.0).abs() < 1e-6, "{what}");
                // The world tensor rapier integrates with: R I Rᵀ of the body's pose.
                let (_, iw) = own.world_na(&isometry_of(body.position()));
                let inv = body.mass_properties().effective_world_inv_inertia;
                let inv = Matrix3::new(
                    inv.m11 as f64,
                    inv.m12 as f64,
                    inv.m13 as f64,
                    inv.m12 as f64,
                    inv.m22 as f64,
                    inv.m23 as f64,
                    inv.m13 as f64,
                    inv.m23 as f64,
                    inv.m33 as f64,
                );
                let iw_rapier = inv.try_inverse().unwrap();
                assert!(
                    rel_err(&iw_rapier, &iw) < 1e-5,
                    "{what}: world {iw_rapier} vs {iw}"
                );
                // The collider's geometry did not move.
                if let Some(before) = before {
                    let after = distances(&world.colliders[body.colliders()[0]]);
                    for (a, b) in after.iter().zip(&before) {
                        assert!((a - b).abs() < 1e-6, "{what}: distance {a} vs {b}");
                    }
                }
            }
        }
    }
}

/// A torque about the thin leg's own axis spins it with `τ / I_zz`, `I_zz = 2e-9` kg·m²
/// (rapier alone would use `5.5e-7`, 275 times too slow).
#[test]
fn a_gram_scale_rod_spins_up_with_its_own_axial_inertia() {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    let rb = world.insert_body(RigidBodyBuilder::dynamic().allow_fast_rotation(true));
    world.colliders.insert_with_parent(
        ColliderBuilder::capsule_z(0.04, 0.002)
            .density(0.0)
            .translation(Vector::new(0.0, 0.0, 0.04)),
        rb,
        &mut world.bodies,
    );
    let own = props(
        0.001,
        Vector3::new(0.0, 0.0, 0.04),
        Matrix3::from_diagonal(&Vector3::new(5.5e-7, 5.5e-7, 2e-9)),
    )
    .unwrap();
    set_body_mass_properties(&mut world.bodies, &mut world.colliders, rb, &own).unwrap();
    let tau = 1e-9;
    world.bodies[rb].add_torque(Vector::Z * tau as Real, true);
    let dt = world.integration_parameters.dt as f64;
    world.step();
    let w = world.bodies[rb].angvel();
    let expected = tau / 2e-9 * dt;
    assert!(
        (w.z as f64 / expected - 1.0).abs() < 1e-4,
        "{} vs {expected}",
        w.z
    );
    assert!(w.x.abs() < 1e-9 && w.y.abs() < 1e-9);
}

/// A collider with a density attached after the mass properties were set: `sync` folds its
/// mass in (a ball's `2/5 m r²` moved by the parallel-axis theorem), exactly.
#[test]
fn colliders_attached_later_are_folded_in_by_sync() {
    let mut world = PhysicsWorld::new();
    let rb = world.insert_body(RigidBodyBuilder::dynamic());
    let own = props(
        0.02,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(3e-7, 2e-7, 1.5e-7)),
    )
    .unwrap();
    let mut keep = TrueMassProperties::default();
    keep.set(&mut world.bodies, &mut world.colliders, rb, own)
        .unwrap();
    let (r, rho, at): (f64, f64, _) = (0.005, 1000.0, Vector3::new(0.0, 0.0, 0.03));
    let ball = world.colliders.insert_with_parent(
        ColliderBuilder::ball(r as Real)
            .density(rho as Real)
            .translation(Vector::new(at.x as Real, at.y as Real, at.z as Real)),
        rb,
        &mut world.bodies,
    );
    // A massless collider away from the origin, too (rapier would re-diagonalise for it).
    world.colliders.insert_with_parent(
        ColliderBuilder::cuboid(0.001, 0.001, 0.001)
            .density(0.0)
            .translation(Vector::new(0.01, 0.0, 0.0)),
        rb,
        &mut world.bodies,
    );
    assert_eq!(
        keep.sync(&mut world.bodies, &mut world.colliders).unwrap(),
        1
    );
    assert_eq!(
        keep.sync(&mut world.bodies, &mut world.colliders).unwrap(),
        0
    );
    let m_ball = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * rho;
    let ball_mp =
        BodyMassProperties::of_na(m_ball, at, Matrix3::identity() * (0.4 * m_ball * r * r));
    let expected = own.add(&ball_mp);
    world.step();
    let got = BodyMassProperties::of_body(&world.bodies[rb]);
    assert!((got.mass_kg / expected.mass_kg - 1.0).abs() < 1e-6);
    assert!((got.com_local_m - expected.com_local_m).length() < 1e-8);
    assert!(
        rel_err(
            &got.inertia_com_local_kg_m2,
            &expected.inertia_com_local_kg_m2
        ) < 1e-6
    );
    // Removing the ball takes its mass out again.
    world.colliders.remove(
        ball,
        &mut world.islands,
        &mut world.bodies,
        &mut world.soft_bodies,
        true,
    );
    keep.sync(&mut world.bodies, &mut world.colliders).unwrap();
    let got = BodyMassProperties::of_body(&world.bodies[rb]);
    assert!(rel_err(&got.inertia_com_local_kg_m2, &own.inertia_com_local_kg_m2) < 1e-6);
}

#[test]
fn implausible_mass_properties_are_refused() {
    let d = |a, b, c| Matrix3::from_diagonal(&Vector3::new(a, b, c));
    let z = Vector3::zeros();
    assert!(matches!(
        props(-1.0, z, d(1.0, 1.0, 1.0)),
        Err(InertiaError::NegativeMass { .. })
    ));
    assert!(matches!(
        props(f64::NAN, z, d(1.0, 1.0, 1.0)),
        Err(InertiaError::NotFinite {
            what: "mass_kg",
            ..
        })
    ));
    assert!(matches!(
        props(1.0, z, d(1.0, -1.0, 1.0)),
        Err(InertiaError::NotPositiveDefinite { .. })
    ));
    assert!(matches!(
        props(1.0, z, d(1.0, 1.0, 3.0)),
        Err(InertiaError::TriangleInequality { .. })
    ));
    let mut skew = d(1.0, 1.0, 1.0);
    skew[(0, 1)] = 0.1;
    assert!(matches!(
        props(1.0, z, skew),
        Err(InertiaError::NotSymmetric { row: 0, col: 1 })
    ));
    // A thin rod is fine: 2e-9 + 5.5e-7 >= 5.5e-7.
    assert!(props(1e-3, z, d(5.5e-7, 5.5e-7, 2e-9)).is_ok());
}
