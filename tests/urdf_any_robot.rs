//! Any valid URDF into rapier: elements in any order, unknown elements, fused fixed links that
//! stay addressable and simulate the same robot, rotated inertials, meshes by `package://`
//! path, joint limits, a fixed base.

use aerotail::rapier::inertia::pose_f64;
use aerotail::rapier::BodyMassProperties;
use aerotail::urdf::{load_file, load_str, BaseMode, LoadOptions, LoadedRobot, UrdfError};
use nalgebra::{Matrix3, Rotation3, Vector3};

fn load(xml: &str, options: LoadOptions) -> LoadedRobot {
    load_str(xml, "robot.urdf", &options).unwrap_or_else(|e| panic!("{e}"))
}

fn fixed(fuse: bool) -> LoadOptions {
    LoadOptions {
        base: BaseMode::Fixed,
        fuse_fixed_links: fuse,
        ..Default::default()
    }
}

/// `|a − b| / |b|` of two tensors, nalgebra's or glam's.
fn rel<A: Copy + Into<Matrix3<f64>>, B: Copy + Into<Matrix3<f64>>>(a: &A, b: &B) -> f64 {
    let (a, b): (Matrix3<f64>, Matrix3<f64>) = ((*a).into(), (*b).into());
    (a - b).norm() / b.norm()
}

/// A base bolted down, a hinge about z, then a link with a tool fixed to it at an angle; the
/// tool carries a rotated inertial, a collider and an inducer. Elements interleave, and unknown
/// elements appear at every level.
const ARM: &str = r#"<?xml version="1.0"?>
<robot name="arm" xmlns:aerotail="urn:aerotail:urdf:1" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <gazebo reference="base"><mu1>0.8</mu1></gazebo>
  <link name="base">
    <visual><geometry><box size="0.1 0.1 0.02"/></geometry></visual>
    <inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="2e-3"/></inertial>
    <visual><geometry><sphere radius="0.01"/></geometry></visual>
    <self_filter/>
  </link>
  <joint name="hinge" type="revolute">
    <origin xyz="0 0 0.05" rpy="0 0 0.3"/>
    <parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="10"/>
    <joint_properties damping="0"/>
  </joint>
  <link name="upper">
    <collision><origin xyz="0.05 0 0"/><geometry><cylinder radius="0.005" length="0.1"/></geometry></collision>
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.01"/>
      <inertia ixx="8.4e-6" ixy="0" ixz="0" iyy="8.4e-6" iyz="0" izz="1.25e-7"/>
    </inertial>
    <visual><geometry><box size="0.1 0.01 0.01"/></geometry></visual>
  </link>
  <joint name="upper_to_tool" type="fixed">
    <origin xyz="0.1 0 0" rpy="0.2 -0.4 0.9"/>
    <parent link="upper"/><child link="tool"/>
  </joint>
  <link name="tool">
    <aerotail:inducer name="fin" area="0.0004" cd_front="1.2" cd_back="2.3">
      <origin xyz="0.01 0.002 0" rpy="0 0.5 0"/>
    </aerotail:inducer>
    <collision name="tip"><origin xyz="0.01 0 0" rpy="0.3 0 0"/><geometry><box size="0.02 0.004 0.006"/></geometry></collision>
    <inertial>
      <origin xyz="0.01 0.001 -0.002" rpy="0.4 0.2 -0.7"/>
      <mass value="0.002"/>
      <inertia ixx="3e-8" ixy="0" ixz="0" iyy="2e-8" iyz="0" izz="1.5e-8"/>
    </inertial>
    <unknown_vendor_tag/>
  </link>
  <transmission name="t"><type>SimpleTransmission</type></transmission>
</robot>
"#;

#[test]
fn interleaved_and_unknown_elements_load() {
    let r = load(ARM, fixed(true));
    let total: f64 = r.inspect().bodies.iter().map(|b| b.mass_kg).sum::<f64>();
    assert!((total - 0.512).abs() < 1e-7, "{total}");
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

/// Fused: 2 bodies (base; upper + tool); apart: 3. Every link's world pose, every inducer's and
/// every collider's geometry is the same either way, and the fused body's world inertia is the
/// f64 composite of `upper` and `tool` (rotated inertials included), to 1e-6.
#[test]
fn fixed_links_fuse_into_one_body_and_stay_addressable() {
    let (f, a) = (load(ARM, fixed(true)), load(ARM, fixed(false)));
    assert_eq!((f.bodies.len(), a.bodies.len()), (2, 3));
    assert_eq!(f.bodies[1].links, vec!["upper", "tool"]);
    assert_eq!(f.links["tool"].body, f.links["upper"].body);
    assert!(f.joints["upper_to_tool"].handle.is_none());
    assert!(a.joints["upper_to_tool"].handle.is_some());
    for link in ["base", "upper", "tool"] {
        let (p, q) = (
            f.link_pose_world(link).unwrap(),
            a.link_pose_world(link).unwrap(),
        );
        assert!((p.translation - q.translation).length() < 1e-6, "{link}");
        assert!(p.rotation.angle_between(q.rotation) < 1e-6, "{link}");
    }
    let (pf, pa) = (
        pose_f64(&f.inducer_pose_world(&f.inducers[0])),
        pose_f64(&a.inducer_pose_world(&a.inducers[0])),
    );
    assert!((pf.translation - pa.translation).length() < 1e-6);
    assert!(pf.rotation.angle_between(pa.rotation) < 1e-6);
    // The composite by hand: each inertial placed in the world by the document's kinematics.
    let doc = &f.document;
    let mut expected = BodyMassProperties::ZERO;
    for name in ["upper", "tool"] {
        let i = doc.link(name).unwrap().inertial.unwrap();
        expected = expected.add(
            &i.mass_properties()
                .transformed(&doc.link_pose_in_root(name)),
        );
    }
    let rb = &f.world.bodies[f.links["tool"].body];
    let (c, i) = BodyMassProperties::of_body(rb).world(&pose_f64(rb.position()));
    assert!((c - expected.com_local_m).length() < 1e-7);
    assert!(rel(&i, &expected.inertia_com_local_kg_m2) < 1e-6);
    // Colliders: same world geometry (distances from fixed points), fused or apart.
    let probe = |r: &LoadedRobot, link: &str| -> Vec<f32> {
        let l = &r.links[link];
        let body = r.world.bodies[l.body].position();
        let mut out = vec![];
        for &h in &l.colliders {
            let co = &r.world.colliders[h];
            let pose = body * co.position_wrt_parent().copied().unwrap_or_default();
            for k in 0..27 {
                let p = rapier3d::math::Vector::new(
                    (k % 3) as f32 * 0.05,
                    ((k / 3) % 3) as f32 * 0.05 - 0.05,
                    (k / 9) as f32 * 0.03,
                );
                out.push(co.shape().distance_to_point(&pose, p, true));
            }
        }
        out
    };
    for link in ["upper", "tool"] {
        let (pf, pa) = (probe(&f, link), probe(&a, link));
        assert_eq!(pf.len(), pa.len());
        for (x, y) in pf.iter().zip(&pa) {
            assert!((x - y).abs() < 1e-6, "{link}: {x} vs {y}");
        }
    }
}

/// The same arm, hinge about a horizontal axis this time, swinging under gravity for 0.5 s:
/// fused and apart, the tool follows the same path (fusing changes the bodies, not the robot).
#[test]
fn fused_and_unfused_robots_move_the_same() {
    let xml = ARM
        .replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 1 0"/>"#)
        .replace(r#"lower="-1" upper="1""#, r#"lower="-3" upper="3""#);
    let (mut f, mut a) = (load(&xml, fixed(true)), load(&xml, fixed(false)));
    let mut worst = 0.0f64;
    for _ in 0..500 {
        for r in [&mut f, &mut a] {
            r.world.integration_parameters.dt = 1e-3;
            r.world.step();
        }
        let (p, q) = (
            f.link_pose_world("tool").unwrap(),
            a.link_pose_world("tool").unwrap(),
        );
        worst = worst.max((p.translation - q.translation).length());
    }
    let swing = (f.link_pose_world("tool").unwrap().translation
        - load(&xml, fixed(true))
            .link_pose_world("tool")
            .unwrap()
            .translation)
        .length();
    println!("tool swung {swing:.4} m; fused vs apart differ by at most {worst:.2e} m");
    assert!(swing > 0.05, "the arm should swing: {swing}");
    assert!(worst < 1e-3 * swing.max(1e-3), "{worst}");
}

/// A revolute joint's `<limit lower upper>` holds: the arm falls onto its upper limit and rests
/// there (rapier3d-urdf would also apply it; the loader must not lose it).
#[test]
fn revolute_limits_stop_the_fall() {
    let xml = ARM
        .replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 1 0"/>"#)
        .replace(r#"lower="-1" upper="1""#, r#"lower="-0.2" upper="0.4""#);
    let mut r = load(&xml, fixed(true));
    r.world.integration_parameters.dt = 1e-3;
    for _ in 0..2000 {
        r.world.step();
    }
    let tool = r.link_pose_world("upper").unwrap();
    let x = tool.rotation * rapier3d::glamx::DVec3::X;
    // Gravity turns +x down, i.e. positive about y: it stops at the upper limit, 0.4 rad.
    let angle = (-x.z).atan2((x.x * x.x + x.y * x.y).sqrt());
    assert!((angle - 0.4).abs() < 0.02, "rests at {angle} rad");
}

#[test]
fn a_rotated_inertial_origin_is_kept() {
    let r = load(ARM, fixed(false));
    let rb = &r.world.bodies[r.links["upper"].body];
    let (_, i) = BodyMassProperties::of_body(rb).world(&pose_f64(rb.position()));
    // rpy (0, π/2, 0) turns the rod's small izz onto the link's x, then the hinge's yaw 0.3.
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3);
    let d = Matrix3::from_diagonal(&Vector3::new(1.25e-7, 8.4e-6, 8.4e-6));
    let expected = rz.matrix() * d * rz.matrix().transpose();
    assert!(rel(&i, &expected) < 1e-6, "{i} vs {expected}");
}

fn cube_stl(half: f32) -> Vec<u8> {
    let v = |x: f32, y: f32, z: f32| [x * half, y * half, z * half];
    let c = [
        v(-1., -1., -1.),
        v(1., -1., -1.),
        v(1., 1., -1.),
        v(-1., 1., -1.),
        v(-1., -1., 1.),
        v(1., -1., 1.),
        v(1., 1., 1.),
        v(-1., 1., 1.),
    ];
    let faces = [
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [2, 3, 7],
        [2, 7, 6],
        [1, 2, 6],
        [1, 6, 5],
        [0, 4, 7],
        [0, 7, 3],
    ];
    let mut out = vec![0u8; 80];
    out[..5].copy_from_slice(b"solid"); // a binary file whose header says `solid`
    out.extend((faces.len() as u32).to_le_bytes());
    for f in faces {
        out.extend([0u8; 12]);
        for k in f {
            for x in c[k] {
                out.extend(x.to_le_bytes());
            }
        }
        out.extend([0u8; 2]);
    }
    out
}

/// `package://PKG/...` and relative meshes: STL (binary, `solid` header) and OBJ become convex
/// hulls of the right size; a missing mesh names itself and the paths tried; COLLADA is skipped
/// with a warning.
#[test]
fn meshes_load_by_package_and_relative_paths() {
    let root_scratch = tempfile::tempdir().unwrap();
    let root = root_scratch.path().to_path_buf();
    let pkg = root.join("my_robot");
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::write(pkg.join("meshes/cube.STL"), cube_stl(0.02)).unwrap();
    let mut obj = String::new();
    for (x, y, z) in [(0., 0., 0.), (0.03, 0., 0.), (0., 0.03, 0.), (0., 0., 0.03)] {
        obj += &format!("v {x} {y} {z}\n");
    }
    obj += "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::fs::write(pkg.join("meshes/tet.obj"), obj).unwrap();
    let urdf = |mesh_b: &str| {
        format!(
            r#"<robot name="m">
  <link name="a">
    <inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
    <collision><geometry><mesh filename="package://my_robot/meshes/cube.STL" scale="1 2 1"/></geometry></collision>
    <collision><origin xyz="0.1 0 0"/><geometry><mesh filename="{mesh_b}"/></geometry></collision>
  </link>
</robot>"#
        )
    };
    let path = pkg.join("urdf/m.urdf");
    std::fs::write(&path, urdf("../meshes/tet.obj")).unwrap();
    let r = load_file(&path, &fixed(true)).unwrap_or_else(|e| panic!("{e}"));
    let l = &r.links["a"];
    assert_eq!(l.colliders.len(), 2);
    let body = *r.world.bodies[l.body].position();
    let aabb = |h: rapier3d::prelude::ColliderHandle| {
        let co = &r.world.colliders[h];
        let pose = body * co.position_wrt_parent().copied().unwrap_or_default();
        let shape = co.shape();
        match shape.as_compound() {
            Some(c) => c.shapes()[0].1.compute_aabb(&(pose * c.shapes()[0].0)),
            None => shape.compute_aabb(&pose),
        }
    };
    let (cube, tet) = (aabb(l.colliders[0]), aabb(l.colliders[1]));
    let ext = cube.maxs - cube.mins;
    assert!(
        (ext.x - 0.04).abs() < 1e-6 && (ext.y - 0.08).abs() < 1e-6 && (ext.z - 0.04).abs() < 1e-6,
        "{ext:?}"
    );
    assert!(
        (tet.mins.x - 0.1).abs() < 1e-6 && (tet.maxs.x - 0.13).abs() < 1e-6,
        "{tet:?}"
    );

    // A graft written beside the robot keeps both meshes: the same colliders, the same world
    // boxes, and the tail as a body of its own.
    let doc =
        aerotail::urdf::UrdfDocument::parse(&std::fs::read_to_string(&path).unwrap(), "m.urdf")
            .unwrap();
    let g = aerotail::urdf::graft(
        &doc,
        &aerotail::urdf::GraftSpec {
            link: "a".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let tailed = pkg.join("urdf/m_tailed.urdf");
    std::fs::write(&tailed, &g.urdf).unwrap();
    let t = load_file(&tailed, &fixed(true)).unwrap_or_else(|e| panic!("{e}"));
    let tl = &t.links["a"];
    assert_eq!(tl.colliders.len(), 2);
    let tbody = *t.world.bodies[tl.body].position();
    for (k, &h) in tl.colliders.iter().enumerate() {
        let co = &t.world.colliders[h];
        let pose = tbody * co.position_wrt_parent().copied().unwrap_or_default();
        let b = match co.shape().as_compound() {
            Some(c) => c.shapes()[0].1.compute_aabb(&(pose * c.shapes()[0].0)),
            None => co.shape().compute_aabb(&pose),
        };
        let want = [cube, tet][k];
        assert!(
            (b.mins - want.mins).length() < 1e-6 && (b.maxs - want.maxs).length() < 1e-6,
            "{b:?} vs {want:?}"
        );
    }
    assert_eq!(t.bodies.len(), r.bodies.len() + 1);
    assert_eq!(t.inducers.len(), 2);

    std::fs::write(&path, urdf("package://my_robot/meshes/missing.stl")).unwrap();
    match load_file(&path, &fixed(true)) {
        Err(e @ UrdfError::Mesh { .. }) => {
            let s = e.to_string();
            assert!(s.contains("missing.stl") && s.contains("tried"), "{s}");
        }
        other => panic!("{:?}", other.err()),
    }
    std::fs::write(&path, urdf("../meshes/visual.dae")).unwrap();
    std::fs::write(pkg.join("meshes/visual.dae"), "<COLLADA/>").unwrap();
    let r = load_file(&path, &fixed(true)).unwrap();
    assert_eq!(r.links["a"].colliders.len(), 1);
    assert!(
        r.warnings.iter().any(|w| w.contains("visual.dae")),
        "{:?}",
        r.warnings
    );
    std::fs::remove_dir_all(&root).ok();
}

/// An arm whose base link has no mass loads bolted down, and is refused on a pin or the ground
/// (its root would have no mass to move), with the link named.
#[test]
fn a_massless_root_loads_on_a_fixed_base_only() {
    let xml = ARM.replace(
        r#"<inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="2e-3"/></inertial>"#,
        "",
    );
    assert!(load_str(&xml, "arm.urdf", &fixed(true)).is_ok());
    let e = load_str(&xml, "arm.urdf", &LoadOptions::default())
        .err()
        .unwrap();
    assert!(
        matches!(e, UrdfError::MissingInertial { ref link, .. } if link == "base"),
        "{e}"
    );
}

/// A URDF's relative mesh paths resolve from the URDF's folder on every path that loads it, as
/// `load_file` and `inspect` resolve them: the 3D monopod runner (`run`) and the two-axis runner
/// too, whatever the working directory.
#[test]
fn runners_resolve_meshes_from_the_urdf_folder() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().to_path_buf();
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(dir.join("meshes/cube.stl"), cube_stl(0.005)).unwrap();
    let mesh = r#"<collision><geometry><mesh filename="meshes/cube.stl"/></geometry></collision>"#;
    let with_mesh = |xml: &str| {
        xml.replacen(
            "<link name=\"body\">",
            &format!("<link name=\"body\">{mesh}"),
            1,
        )
    };
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let one = dir.join("one.urdf");
    std::fs::write(
        &one,
        with_mesh(&std::fs::read_to_string(root.join("urdf/monopod_aerotail.urdf")).unwrap()),
    )
    .unwrap();
    let two = dir.join("two.urdf");
    std::fs::write(
        &two,
        with_mesh(
            &std::fs::read_to_string(root.join("urdf/monopod_aerotail_2tails.urdf")).unwrap(),
        ),
    )
    .unwrap();
    assert!(std::env::current_dir().unwrap() != dir);
    let m = aerotail::robots::monopod::MonopodSim::from_urdf_file(&one, Default::default());
    assert!(m.is_ok(), "{:?}", m.err().map(|e| e.to_string()));
    let t = aerotail::robots::two_axis::TwoAxisSim::from_urdf_file(&two, Default::default());
    assert!(t.is_ok(), "{:?}", t.err().map(|e| e.to_string()));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A mesh that cannot be read says why: a directory or a FIFO at the path (it was `file not
/// found`), an OBJ face index 0 with its line (it was `face index out of bounds
/// (4294967295)`), a zero scale or a NaN vertex as the cause of a failed hull; an OBJ's
/// `mtllib` is not read (a `mtllib /dev/zero` read 2 GB), and `/dev/zero` as the mesh is refused
/// after a bounded read.
#[test]
fn unreadable_meshes_say_why() {
    let root_scratch = tempfile::tempdir().unwrap();
    let root = root_scratch.path().to_path_buf();
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("a_dir.stl")).unwrap();
    let tet = |extra: &str, faces: &str| {
        let mut obj = String::from(extra);
        for (x, y, z) in [(0., 0., 0.), (0.03, 0., 0.), (0., 0.03, 0.), (0., 0., 0.03)] {
            obj += &format!("v {x} {y} {z}\n");
        }
        obj + faces
    };
    std::fs::write(root.join("zero.obj"), tet("", "f 0 2 3\n")).unwrap();
    std::fs::write(
        root.join("mtl.obj"),
        tet("mtllib /dev/zero\n", "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"),
    )
    .unwrap();
    std::fs::write(
        root.join("nan.obj"),
        tet("v nan 0 0\n", "f 1 2 3\nf 2 3 4\nf 2 4 5\nf 3 4 5\n"),
    )
    .unwrap();
    std::fs::write(root.join("cube.stl"), cube_stl(0.02)).unwrap();
    let load = |mesh: &str, scale: &str| {
        let xml = format!(
            r#"<robot name="m"><link name="a">
  <inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
  <collision><geometry><mesh filename="{mesh}" scale="{scale}"/></geometry></collision>
</link></robot>"#
        );
        let path = root.join("m.urdf");
        std::fs::write(&path, xml).unwrap();
        load_file(&path, &fixed(true))
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    let e = load("a_dir.stl", "1 1 1").unwrap_err();
    assert!(
        e.contains("is a directory") && !e.contains("not found"),
        "{e}"
    );
    let e = load("zero.obj", "1 1 1").unwrap_err();
    assert!(e.contains("line 5: face index 0"), "{e}");
    load("mtl.obj", "1 1 1").unwrap();
    let e = load("nan.obj", "1 1 1").unwrap_err();
    assert!(
        e.contains("NaN") && e.contains("expected finite coordinates"),
        "{e}"
    );
    let e = load("cube.stl", "1 0 1").unwrap_err();
    assert!(e.contains("0 along y"), "{e}");
    #[cfg(unix)]
    {
        let fifo = root.join("fifo.stl");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = load("fifo.stl", "1 1 1").unwrap_err();
            assert!(e.contains("not a regular file"), "{e}");
        }
        let e = load("/dev/zero", "1 1 1").unwrap_err();
        assert!(e.contains("not a regular file"), "{e}");
    }
    std::fs::remove_dir_all(&root).ok();
}
