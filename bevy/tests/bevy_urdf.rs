//! Headless Bevy: the reference AeroTail URDF spawned with `spawn_urdf` balances from 90°, like
//! the lead's rapier monopod runner on the same file.

use aerotail::aero::Air;
use aerotail::control::ControlModel;
use aerotail::robots::monopod::{MonopodOptions, MonopodSim};
use aerotail::urdf::{planar_from_urdf, MonopodSpec, MonopodTail, UrdfDocument};
use bevy::prelude::*;
use bevy_aerotail::{
    spawn_urdf, DragInducer, SpawnedUrdf, TailBalancer, TailBalancerTelemetry, UrdfBase,
    UrdfSpawnOptions,
};

mod support;

/// Spawns `doc` into `app` now (the commands applied).
fn spawn(app: &mut App, doc: &UrdfDocument, options: &UrdfSpawnOptions) -> SpawnedUrdf {
    let world = app.world_mut();
    let mut queue = bevy::ecs::world::CommandQueue::default();
    let mut commands = Commands::new(&mut queue, world);
    let spawned = spawn_urdf(&mut commands, doc, options).unwrap();
    queue.apply(world);
    spawned
}

#[test]
fn reference_aerotail_urdf_balances_in_bevy_like_the_rapier_runner() {
    let xml = MonopodSpec::reference(MonopodTail::Aerotail)
        .to_urdf_string()
        .unwrap();
    let doc = UrdfDocument::parse(&xml, "monopod_aerotail.urdf").unwrap();
    let params = planar_from_urdf(&doc, Air::default()).unwrap().params;
    let dt = 1e-3f32;
    let mut app = support::app(dt, Vec3::new(0.0, 0.0, -9.81));
    // 90° tilt about y towards -x: theta1(0) = pi/2, as the paper's example test.
    let options = UrdfSpawnOptions {
        root: Transform::from_rotation(Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2)),
        base: UrdfBase::Pinned,
        ..UrdfSpawnOptions::default()
    };
    let spawned = spawn(&mut app, &doc, &options);
    assert_eq!(spawned.inducers.len(), 2);
    for name in ["foot", "leg", "body", "tail"] {
        assert!(spawned.links.contains_key(name), "{name}");
    }
    assert!(app
        .world()
        .get::<DragInducer>(spawned.inducers["tail_tip_pos_x"])
        .is_some());
    let (root, tail) = (spawned.root.unwrap(), spawned.links["tail"]);
    let gains = aerotail::reference::REFERENCE_GAINS;
    app.world_mut().entity_mut(root).insert(TailBalancer::new(
        root,
        tail,
        gains,
        ControlModel::of(&params),
    ));

    let steps = 3000;
    let mut tilt = Vec::with_capacity(steps);
    let mut peak_tail = 0.0f64;
    for _ in 0..steps {
        app.update();
        let t = app.world().get::<TailBalancerTelemetry>(root).unwrap();
        assert!(t.problem.is_none(), "{:?}", t.problem);
        tilt.push(t.tilt_rad);
        peak_tail = peak_tail.max(t.tail_speed_rad_s.abs());
    }
    let energy = app
        .world()
        .get::<TailBalancerTelemetry>(root)
        .unwrap()
        .energy_abs_j;

    // The lead's runner (multibody joints, same law, same drag set) on the same file.
    let sim = MonopodSim::from_urdf_str(
        &xml,
        "monopod_aerotail.urdf",
        MonopodOptions {
            dt_s: dt as f64,
            ..MonopodOptions::default()
        },
    )
    .unwrap();
    let run = sim.run(steps as f64 * dt as f64).unwrap();
    // Sample i is the state at the start of step i: after our step i is its sample i + 1.
    let n = (run.samples.len() - 1).min(steps);
    let rms = ((0..n)
        .map(|i| (tilt[i] - (run.samples[i + 1].theta1 - std::f64::consts::PI)).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt()
        .to_degrees();
    let lead_peak = run
        .samples
        .iter()
        .fold(0.0f64, |m, s| m.max(s.tail_speed.abs()));
    let final_deg = tilt[steps - 1].to_degrees();
    println!(
        "urdf aerotail: RMS vs rapier runner {rms:.4} deg over {n} steps, final tilt {final_deg:.3} deg, \
         peak tail speed {peak_tail:.1} rad/s (runner {lead_peak:.1}), energy |.| {energy:.3} J"
    );
    assert!(final_deg.abs() < 1.0, "final tilt {final_deg} deg");
    assert!(rms < 0.5, "RMS vs the rapier runner {rms} deg");
    assert!(
        (peak_tail - lead_peak).abs() < 0.05 * lead_peak,
        "{peak_tail} vs {lead_peak}"
    );
}

/// The spawner's rigid bodies carry the true composite inertia of their welded links: a
/// gram-scale rotated `<inertial>` plus a link fixed to it at an angle, read back from rapier
/// after a step (rapier's own `with_inertia_matrix` would put these moments on unturned axes).
#[test]
fn spawned_bodies_keep_true_gram_scale_inertias() {
    use aerotail::rapier::BodyMassProperties;
    use bevy_rapier3d::plugin::context::RapierRigidBodySet;
    use bevy_rapier3d::prelude::RapierRigidBodyHandle;
    let xml = r#"<robot name="small">
  <link name="a">
    <inertial><origin xyz="0.001 0 0.02" rpy="0.3 0.5 0.7"/><mass value="0.001"/>
      <inertia ixx="3e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="1.5e-7"/></inertial>
  </link>
  <joint name="weld" type="fixed"><origin xyz="0 0.01 0.03" rpy="0 0.4 -0.2"/>
    <parent link="a"/><child link="b"/></joint>
  <link name="b">
    <inertial><origin xyz="0.002 0 0" rpy="0.1 0 0"/><mass value="0.0005"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="6e-8" iyz="0" izz="5.5e-8"/></inertial>
  </link>
</robot>"#;
    let doc = UrdfDocument::parse(xml, "small.urdf").unwrap();
    let mut expected = BodyMassProperties::ZERO;
    for name in ["a", "b"] {
        let i = doc.link(name).unwrap().inertial.unwrap();
        expected = expected.add(
            &i.mass_properties()
                .transformed(&doc.link_pose_in_root(name)),
        );
    }
    let mut app = support::app(1e-3, Vec3::ZERO);
    let options = UrdfSpawnOptions {
        base: UrdfBase::Free,
        min_inertia_ratio: 0.0,
        ..UrdfSpawnOptions::default()
    };
    let spawned = spawn(&mut app, &doc, &options);
    app.update();
    app.update();
    let handle = app
        .world()
        .get::<RapierRigidBodyHandle>(spawned.links["a"])
        .unwrap()
        .0;
    let set = app
        .world_mut()
        .query::<&RapierRigidBodySet>()
        .single(app.world())
        .unwrap();
    let got = BodyMassProperties::of_body(&set.bodies[handle]);
    assert!((got.mass_kg / expected.mass_kg - 1.0).abs() < 1e-6);
    assert!((got.com_local_m - expected.com_local_m).length() < 1e-8);
    let frobenius = |m: bevy_rapier3d::rapier::glamx::DMat3| {
        m.to_cols_array().iter().map(|x| x * x).sum::<f64>().sqrt()
    };
    let err = frobenius(got.inertia_com_local_kg_m2 - expected.inertia_com_local_kg_m2)
        / frobenius(expected.inertia_com_local_kg_m2);
    assert!(
        err < 1e-6,
        "{err}: {} vs {}",
        got.inertia_com_local_kg_m2,
        expected.inertia_com_local_kg_m2
    );
}

/// The two-tail robot on its ball foot, free on a ground with friction, tilted 30° towards four
/// azimuths (pitch only, both tails, roll only, and one with yaw): `TwoAxisBalancer` brings it
/// upright in Bevy on impulse joints along the path the rapier runner takes on the same file
/// with multibody joints, with the same law and model.
#[test]
fn two_tail_urdf_balances_pitch_and_roll_in_bevy_like_the_rapier_runner() {
    use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisSim};
    use bevy_aerotail::{TwoAxisBalancer, TwoAxisBalancerTelemetry};
    use bevy_rapier3d::prelude::{Collider, Friction, RigidBody};

    let file = "monopod_aerotail_2tails.urdf";
    let xml = include_str!("../../urdf/monopod_aerotail_2tails.urdf");
    let doc = UrdfDocument::parse(xml, file).unwrap();
    let r = 0.001f32;
    let dt = 1e-3f32;
    for az_deg in [0.0f32, 45.0, 90.0, 210.0] {
        let (tilt, az) = (30f32.to_radians(), az_deg.to_radians());
        let mut app = support::app(dt, Vec3::new(0.0, 0.0, -9.81));
        // Tipped towards (cos az, sin az) as the rapier runner does: R = Ry(pitch) Rx(roll)
        // with the leg's axis u = (sin α cos ψ, sin α sin ψ, cos α).
        let u = Vec3::new(tilt.sin() * az.cos(), tilt.sin() * az.sin(), tilt.cos());
        let start = Quat::from_rotation_y(u.x.atan2(u.z)) * Quat::from_rotation_x((-u.y).asin());
        let options = UrdfSpawnOptions {
            root: Transform::from_rotation(start),
            base: UrdfBase::Free,
            ..UrdfSpawnOptions::default()
        };
        let spawned = spawn(&mut app, &doc, &options);
        assert_eq!(spawned.inducers.len(), 6);
        // The ground under the lowest point of the 1 mm ball (the file's `<collision>`, which
        // the spawner made a collider of).
        assert_eq!(spawned.colliders["foot"].len(), 1);
        let top = r * tilt.cos() - r;
        app.world_mut().spawn((
            RigidBody::Fixed,
            Collider::cuboid(1.0, 1.0, 0.05),
            Friction::coefficient(1.0),
            Transform::from_xyz(0.0, 0.0, top - 0.05),
        ));
        let root = spawned.root.unwrap();
        let tails = [spawned.links["tail"], spawned.links["roll_tail"]];
        let rapier_options = TwoAxisOptions {
            azimuth_deg: az_deg as f64,
            ..Default::default()
        };
        let sim = TwoAxisSim::from_urdf_str(xml, file, rapier_options).unwrap();
        app.world_mut()
            .entity_mut(root)
            .insert(TwoAxisBalancer::new(root, tails, *sim.controller()));

        let mut peak = [0.0f64; 2];
        let mut tilts = Vec::new();
        for _ in 0..4000 {
            app.update();
            let t = app.world().get::<TwoAxisBalancerTelemetry>(root).unwrap();
            assert!(t.problem.is_none(), "{:?}", t.problem);
            tilts.push(t.tilt_rad.to_degrees());
            for (p, tau) in peak.iter_mut().zip(t.motor_torque_nm) {
                *p = p.max(tau.abs());
            }
        }
        let run = sim.run(4.0).unwrap();
        let mut want = [0.0f64; 2];
        for s in &run.samples {
            for (w, tau) in want.iter_mut().zip(s.torque_nm) {
                *w = w.max(tau.abs());
            }
        }
        // Rapier's sample k is the state at the start of step k; Bevy's tilt is after step k.
        let n = tilts.len().min(run.samples.len()) - 1;
        let rms = ((0..n)
            .map(|k| (tilts[k] - run.samples[k + 1].tilt_deg).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        let end = tilts[tilts.len() - 1];
        let energy = app
            .world()
            .get::<TwoAxisBalancerTelemetry>(root)
            .unwrap()
            .energy_abs_j;
        let want_energy = run.samples.last().unwrap().energy_abs_j;
        println!(
            "azimuth {az_deg}°: Bevy ends at {end:.4}°, rapier at {:.4}°; peak torques Bevy \
             {peak:?}, rapier {want:?} N m; tilt RMS {rms:.3}°; energy Bevy {energy:?}, \
             rapier {want_energy:?} J",
            run.samples.last().unwrap().tilt_deg
        );
        assert!(end < 0.5, "azimuth {az_deg}: ends at {end}°");
        // The motors' work over the run, both tails (the split between them follows the yaw,
        // which impulse and multibody joints integrate a little differently).
        let (e, w) = (energy[0] + energy[1], want_energy[0] + want_energy[1]);
        assert!(
            (e / w - 1.0).abs() < 0.05,
            "azimuth {az_deg}: {e} J vs {w} J"
        );
        assert!(rms < 0.5, "azimuth {az_deg}: tilt RMS {rms}°");
        for i in 0..2 {
            // An idle tail's peak is noise; a working tail's is the law's first torque.
            if want[i] > 1e-3 {
                assert!(
                    (peak[i] / want[i] - 1.0).abs() < 0.01,
                    "azimuth {az_deg}, tail {i}: {peak:?} vs {want:?}"
                );
            }
        }
    }
}

/// `spawn_urdf` makes each `<collision>` a collider where the rapier loader puts it (world AABBs
/// equal at zero joint angles), says what it leaves out, and the file's joint makes no contact
/// between the two links it joins: their overlapping shapes do not push each other apart.
#[test]
fn collisions_become_colliders_where_the_rapier_loader_puts_them() {
    use aerotail::urdf::{load_str, BaseMode, LoadOptions};
    use bevy_rapier3d::plugin::context::RapierContextColliders;
    use bevy_rapier3d::prelude::RapierColliderHandle;
    let xml = r#"<robot name="shapes">
  <link name="a">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision name="block"><origin xyz="0 0 0.05" rpy="0 0 0.3"/><geometry><box size="0.02 0.04 0.06"/></geometry></collision>
  </link>
  <joint name="hinge" type="revolute"><origin xyz="0 0 0.08" rpy="0.2 0 0"/>
    <parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="b">
    <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision name="rod"><origin xyz="0.03 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.01" length="0.1"/></geometry></collision>
    <collision name="flat"><geometry><box size="0.01 0 0.01"/></geometry></collision>
  </link>
</robot>"#;
    let doc = UrdfDocument::parse(xml, "shapes.urdf").unwrap();
    let mut app = support::app(1e-3, Vec3::ZERO);
    let options = UrdfSpawnOptions {
        base: UrdfBase::Free,
        ..UrdfSpawnOptions::default()
    };
    let spawned = spawn(&mut app, &doc, &options);
    assert_eq!(spawned.colliders["a"].len(), 1);
    assert_eq!(spawned.colliders["b"].len(), 1);
    assert_eq!(spawned.warnings.len(), 1);
    assert!(
        spawned.warnings[0].contains("shapes.urdf") && spawned.warnings[0].contains("`b`"),
        "{:?}",
        spawned.warnings
    );
    app.update();
    let mut loaded = load_str(
        xml,
        "shapes.urdf",
        &LoadOptions {
            base: BaseMode::Fixed,
            ..LoadOptions::default()
        },
    )
    .unwrap();
    // One step without gravity brings the colliders' world poses up to date (the loader
    // re-expresses them in their bodies' frames).
    loaded.world.gravity = bevy_rapier3d::rapier::math::Vector::ZERO;
    loaded.world.step();
    let aabb_of = |app: &mut App, e: Entity| {
        let h = app.world().get::<RapierColliderHandle>(e).unwrap().0;
        let set = app
            .world_mut()
            .query::<&RapierContextColliders>()
            .single(app.world())
            .unwrap();
        set.colliders[h].compute_aabb()
    };
    let b_start = app
        .world()
        .get::<GlobalTransform>(spawned.links["b"])
        .unwrap()
        .translation();
    for link in ["a", "b"] {
        let got = aabb_of(&mut app, spawned.colliders[link][0]);
        // The loader keeps a placed shape as a one-part compound at the body's origin (see
        // `aerotail::rapier::inertia`), whose own AABB is looser: take its part's.
        let co = &loaded.world.colliders[loaded.links[link].colliders[0]];
        let want = match co.shape().as_compound() {
            Some(c) => {
                let (p, part) = &c.shapes()[0];
                part.compute_aabb(&(*co.position() * *p))
            }
            None => co.compute_aabb(),
        };
        assert!(
            (got.mins - want.mins).length() < 1e-6 && (got.maxs - want.maxs).length() < 1e-6,
            "{link}: {got:?} vs {want:?}"
        );
    }
    // The block and the rod overlap at the hinge; without gravity nothing may move them.
    for _ in 0..200 {
        app.update();
    }
    let b_end = app
        .world()
        .get::<GlobalTransform>(spawned.links["b"])
        .unwrap()
        .translation();
    assert!((b_end - b_start).length() < 1e-6, "{b_start} -> {b_end}");
}
