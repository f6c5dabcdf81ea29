use super::*;
use crate::rapier::BodyMassProperties;
use crate::urdf::{load_str, BaseMode, LoadOptions};
use rapier3d::glamx::{DMat3, DPose3, DQuat, DVec3};

/// A small robot no one here generated: a box torso, a hip joint and a leg, with a comment, an
/// unknown element, a material and a rotated inertial; several lines, so the graft's insertion
/// moves no element's line or column.
const ROBOT: &str = r#"<?xml version="1.0"?>
<robot name="walker">
  <!-- a torso and one leg -->
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="torso">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0.3 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.005"/>
    </inertial>
    <collision><geometry><box size="0.2 0.1 0.05"/></geometry></collision>
    <gazebo_like_extra foo="bar"/>
  </link>
  <joint name="hip" type="revolute">
    <origin xyz="0 0 -0.03" rpy="0 0 0.2"/>
    <parent link="torso"/>
    <child link="leg"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="10"/>
  </joint>
  <link name="leg">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
</robot>
"#;

fn doc(xml: &str) -> UrdfDocument {
    UrdfDocument::parse(xml, "walker.urdf").unwrap()
}

fn spec(tails: GraftTails) -> GraftSpec {
    GraftSpec {
        link: "torso".into(),
        tails,
        ..GraftSpec::default()
    }
}

/// The f64 composite of every link's inertial, in the root's frame, from the document alone.
fn composite(d: &UrdfDocument) -> BodyMassProperties {
    let tree = d.tree();
    d.links
        .iter()
        .filter_map(|l| l.inertial.map(|i| (l, i)))
        .fold(BodyMassProperties::ZERO, |sum, (l, i)| {
            sum.add(&i.mass_properties().transformed(&tree.pose_in_root(&l.name)))
        })
}

fn rel(a: DMat3, b: DMat3) -> f64 {
    let f = |m: DMat3| m.to_cols_array().iter().map(|x| x * x).sum::<f64>().sqrt();
    f(a - b) / f(b)
}

/// Every element of the original is in the graft, meaning the same (same descriptions, same
/// lines and columns), and the original text is kept: only the namespace and the tails are new.
#[test]
fn the_original_file_is_kept_and_means_the_same() {
    for tails in [GraftTails::Pitch, GraftTails::Roll, GraftTails::Both] {
        let original = doc(ROBOT);
        let g = graft(&original, &spec(tails)).unwrap();
        let grafted = UrdfDocument::parse(&g.urdf, "walker.urdf").unwrap();
        assert_eq!(grafted.links[..original.links.len()], original.links[..]);
        assert_eq!(grafted.joints[..original.joints.len()], original.joints[..]);
        assert_eq!(grafted.links.len(), original.links.len() + g.tails.len());
        assert_eq!(grafted.joints.len(), original.joints.len() + g.tails.len());
        assert_eq!(grafted.inducers.len(), 2 * g.tails.len());
        // The text: the original with the namespace declared on <robot> and the tails before
        // </robot>, nothing else.
        let declared = ROBOT.replacen(
            "<robot name",
            &format!(r#"<robot xmlns:aerotail="{INDUCER_NAMESPACE}" name"#),
            1,
        );
        let cut = g.urdf.find("\n  <!-- AeroTails grafted").unwrap();
        assert_eq!(
            &g.urdf[..cut],
            &declared[..declared.rfind("</robot>").unwrap()]
        );
        assert!(g.urdf.ends_with("</robot>\n"));
    }
}

/// The graft's mass properties are the original's plus each tail's rod placed on its axle:
/// the parallel-axis sum, in f64, to 1e-9.
#[test]
fn mass_properties_are_the_original_plus_the_tails() {
    for tails in [GraftTails::Pitch, GraftTails::Roll, GraftTails::Both] {
        let s = GraftSpec {
            tail_mass_kg: 0.05,
            half_length_m: 0.12,
            mast_m: 0.04,
            ..spec(tails)
        };
        let original = doc(ROBOT);
        let g = graft(&original, &s).unwrap();
        let grafted = doc(&g.urdf);
        let [ia, it, _] = s.rod_moments_kg_m2();
        let rod = BodyMassProperties::new(
            s.tail_mass_kg,
            DVec3::ZERO,
            DMat3::from_diagonal(DVec3::new(ia, it, it)),
        )
        .unwrap();
        let torso = original.tree().pose_in_root("torso");
        let mut expected = composite(&original);
        for t in &g.tails {
            // The rod's frame: on the axle, its y the tail's axis.
            let a = DVec3::from(t.axis);
            let x = a
                .cross(if a.cross(DVec3::Z).length() > 1e-6 {
                    DVec3::Z
                } else {
                    DVec3::X
                })
                .normalize();
            let frame = DQuat::from_mat3(&DMat3::from_cols(x, a, x.cross(a)));
            let at = DPose3::from_parts(DVec3::from(t.origin_m), frame);
            expected = expected.add(&rod.transformed(&(torso * at)));
        }
        let got = composite(&grafted);
        assert!((got.mass_kg - expected.mass_kg).abs() < 1e-9 * expected.mass_kg);
        assert!((got.com_local_m - expected.com_local_m).length() < 1e-9);
        let e = rel(
            got.inertia_com_local_kg_m2,
            expected.inertia_com_local_kg_m2,
        );
        assert!(e < 1e-9, "{tails:?}: {e:e}");
    }
}

/// The loader takes the graft: the original's bodies keep their mass properties exactly, each
/// tail is a body of its own on a joint about the axis asked for, with two inducers.
#[test]
fn the_graft_loads_with_the_original_bodies_and_the_tails_axes() {
    let options = LoadOptions {
        base: BaseMode::Fixed,
        ..LoadOptions::default()
    };
    let before = load_str(ROBOT, "walker.urdf", &options).unwrap().inspect();
    let s = GraftSpec {
        axes: vec![Some([0.0, 1.0, 0.0]), Some([1.0, 1.0, 0.0])],
        ..spec(GraftTails::Both)
    };
    let g = graft(&doc(ROBOT), &s).unwrap();
    let robot = load_str(&g.urdf, "walker.urdf", &options).unwrap();
    let after = robot.inspect();
    assert_eq!(after.bodies.len(), before.bodies.len() + 2);
    for b in &before.bodies {
        let a = after.bodies.iter().find(|a| a.name == b.name).unwrap();
        assert_eq!(a.mass_kg, b.mass_kg);
        assert_eq!(a.inertia_world_kg_m2, b.inertia_world_kg_m2);
    }
    assert_eq!(robot.inducers.len(), 4);
    for (t, want) in g
        .tails
        .iter()
        .zip([DVec3::Y, DVec3::new(1.0, 1.0, 0.0).normalize()])
    {
        let j = after.joints.iter().find(|j| j.name == t.joint).unwrap();
        assert_eq!(j.kind, "continuous");
        assert_eq!(j.parent, "torso");
        // The torso is the root at the identity: the world axis is the link's.
        let axis = DVec3::from(j.axis_world);
        assert!((axis - want).length() < 1e-6, "{}: {axis:?}", t.joint);
    }
    // A standard reader takes it too.
    rapier3d_urdf::urdf_rs::read_from_string(&g.urdf).unwrap();
}

/// Names never clash: a file that already has the tail's names gets `_2`; a file that binds
/// the prefix `aerotail` to another namespace gets its own prefix.
#[test]
fn names_and_prefixes_never_clash() {
    let xml = ROBOT
        .replace(
            r#"<robot name="walker">"#,
            r#"<robot name="walker" xmlns:aerotail="urn:other">"#,
        )
        .replace(r#"<link name="leg">"#, r#"<link name="aerotail_pitch">"#)
        .replace(
            r#"<child link="leg"/>"#,
            r#"<child link="aerotail_pitch"/>"#,
        )
        .replace(
            r#"<joint name="hip""#,
            r#"<joint name="aerotail_pitch_joint""#,
        );
    let g = graft(&doc(&xml), &spec(GraftTails::Pitch)).unwrap();
    assert_eq!(g.tails[0].link, "aerotail_pitch_2");
    assert_eq!(g.tails[0].joint, "aerotail_pitch_joint_2");
    assert!(g
        .urdf
        .contains(&format!(r#"xmlns:aerotail2="{INDUCER_NAMESPACE}""#)));
    let d = doc(&g.urdf);
    assert_eq!(d.inducers.len(), 2);
    assert!(d.inducers.iter().all(|i| i.link == "aerotail_pitch_2"));
}

/// Bad input names its flag.
#[test]
fn bad_input_names_the_flag() {
    let d = doc(ROBOT);
    let err = |s: GraftSpec| graft(&d, &s).unwrap_err().to_string();
    let e = err(GraftSpec {
        link: "head".into(),
        ..spec(GraftTails::Pitch)
    });
    assert!(
        e.contains("--link") && e.contains("head") && e.contains("torso"),
        "{e}"
    );
    let e = err(GraftSpec {
        axes: vec![Some([0.0, 0.0, 0.0])],
        ..spec(GraftTails::Pitch)
    });
    assert!(e.contains("--axis") && e.contains("nonzero"), "{e}");
    let e = err(GraftSpec {
        axes: vec![Some([0.0, 1.0, 0.0]), Some([0.0, -2.0, 0.0])],
        ..spec(GraftTails::Both)
    });
    assert!(e.contains("--axis") && e.contains("parallel"), "{e}");
    let e = err(GraftSpec {
        axes: vec![None, None],
        ..spec(GraftTails::Pitch)
    });
    assert!(e.contains("--axis") && e.contains("one --axis"), "{e}");
    for (s, flag) in [
        (
            GraftSpec {
                tail_mass_kg: -1.0,
                ..spec(GraftTails::Pitch)
            },
            "--tail-mass",
        ),
        (
            GraftSpec {
                half_length_m: f64::NAN,
                ..spec(GraftTails::Pitch)
            },
            "--half-length",
        ),
        (
            GraftSpec {
                inducer_area_m2: 0.0,
                ..spec(GraftTails::Pitch)
            },
            "--inducer-area",
        ),
        (
            GraftSpec {
                mast_m: f64::INFINITY,
                ..spec(GraftTails::Pitch)
            },
            "--mast",
        ),
    ] {
        let e = err(s);
        assert!(e.starts_with("walker.urdf: ") && e.contains(flag), "{e}");
    }
}

/// The grafted tail is the generator's tail: grafting a pitch tail of the reference size onto
/// the reference RW monopod's body gives its AeroTail twin's tail (same mass, inertia about the
/// axle, inducer area and lever).
#[test]
fn a_grafted_tail_is_the_generators_tail() {
    use crate::urdf::{MonopodSpec, MonopodTail};
    let aero = MonopodSpec::reference(MonopodTail::Aerotail);
    let d = doc(&aero.to_urdf_string().unwrap());
    let g = graft(
        &d,
        &GraftSpec {
            link: "body".into(),
            tail_mass_kg: aero.tail_mass(),
            half_length_m: aero.tail_half_length_m,
            inducer_area_m2: aero.inducer_area_m2,
            ..GraftSpec::default()
        },
    )
    .unwrap();
    let grafted = doc(&g.urdf);
    let link = |d: &UrdfDocument, n: &str| d.link(n).unwrap().inertial.unwrap();
    let (a, b) = (link(&d, "tail"), link(&grafted, &g.tails[0].link));
    assert_eq!(a.mass_kg, b.mass_kg);
    let (ia, ib) = (a.mass_properties(), b.mass_properties());
    assert!(rel(ia.inertia_com_local_kg_m2, ib.inertia_com_local_kg_m2) < 1e-12);
    let tips = |d: &UrdfDocument, link: &str| -> Vec<(f64, [f64; 3])> {
        d.inducers
            .iter()
            .filter(|i| i.link == link)
            .map(|i| (i.inducer.area_m2, i.origin.xyz))
            .collect()
    };
    assert_eq!(tips(&d, "tail"), tips(&grafted, &g.tails[0].link));
}

/// A stick robot standing on its root's origin: one link, mass `M` at height `h`.
fn stick(mass: f64, h: f64) -> UrdfDocument {
    doc(&format!(
        r#"<robot name="stick">
  <link name="stick">
    <inertial>
      <origin xyz="0 0 {h}"/>
      <mass value="{mass}"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
</robot>
"#
    ))
}

/// `--size auto` holds the tilt at the motor's top speed: `K ω_max² = G sin θ` with
/// `G = g (M h + m_tail z_tail)` and `K = ρ C_D A l³`, the area in closed form.
#[test]
fn auto_size_holds_the_tilt_at_top_speed() {
    let (m, h) = (0.5, 0.2);
    let d = stick(m, h);
    let s = GraftSpec {
        link: "stick".into(),
        mast_m: h,
        tail_mass_kg: 0.01,
        half_length_m: 0.15,
        ..GraftSpec::default()
    };
    let auto = AutoSize {
        tilt_deg: 10.0,
        max_torque_nm: 1.0,
        max_speed_rad_s: 300.0,
    };
    let (sized, n) = size_auto(&d, &s, auto).unwrap();
    let g = 9.81 * (m * h + 0.01 * h);
    assert!((n.gravity_coefficient_nm - g).abs() < 1e-12 * g);
    let hold = g * 10f64.to_radians().sin();
    assert!((n.holding_torque_nm - hold).abs() < 1e-12 * hold);
    let area = hold / (1.225 * 2.0 * 0.15f64.powi(3) * 300.0 * 300.0);
    assert!((sized.inducer_area_m2 - area).abs() < 1e-12 * area);
    assert!((n.k_nm_s2 * 300.0 * 300.0 - hold).abs() < 1e-12 * hold);
    // The sized graft carries that area.
    let g2 = graft(&d, &sized).unwrap();
    let back = doc(&g2.urdf);
    assert!(back.inducers.iter().all(|i| i.inducer.area_m2 == area));
    // Twice the top speed: a quarter of the area.
    let (fast, _) = size_auto(
        &d,
        &s,
        AutoSize {
            max_speed_rad_s: 600.0,
            ..auto
        },
    )
    .unwrap();
    assert!((fast.inducer_area_m2 * 4.0 - area).abs() < 1e-12 * area);
}

/// What no tail can do is refused with the numbers: a motor weaker than `G sin θ`, faces wider
/// than the rod, a robot hanging below its root, a tilt out of range.
#[test]
fn auto_size_refuses_what_no_tail_can_hold() {
    let d = stick(0.5, 0.2);
    let s = GraftSpec {
        link: "stick".into(),
        ..GraftSpec::default()
    };
    let auto = AutoSize {
        tilt_deg: 10.0,
        max_torque_nm: 1.0,
        max_speed_rad_s: 300.0,
    };
    let err = |d: &UrdfDocument, a: AutoSize| size_auto(d, &s, a).unwrap_err().to_string();
    let e = err(
        &d,
        AutoSize {
            max_torque_nm: 0.1,
            ..auto
        },
    );
    assert!(
        e.contains("--max-torque") && e.contains("cannot hold") && e.contains("0.17"),
        "{e}"
    );
    let e = err(
        &d,
        AutoSize {
            max_speed_rad_s: 5.0,
            ..auto
        },
    );
    assert!(
        e.contains("--half-length") && e.contains("longer tail"),
        "{e}"
    );
    let e = err(&stick(0.5, -0.2), auto);
    assert!(e.contains("--size auto") && e.contains("support"), "{e}");
    for tilt in [0.0, 90.0, f64::NAN] {
        let e = err(
            &d,
            AutoSize {
                tilt_deg: tilt,
                ..auto
            },
        );
        assert!(e.contains("--tilt-deg"), "{e}");
    }
}

/// Issue 32 (item 14, 20): a size outside its physical range ([`GRAFT_RANGES`]) is refused at
/// input naming its flag and the range, never a line of the generated text (`--tail-mass
/// 1e300` had blamed "walker.urdf:40:13", a line the file does not have; `--half-length
/// 1e-300` had been written, and the loader refused the file); every size within the ranges
/// grafts a file the loader takes.
#[test]
fn sizes_outside_their_physical_range_are_refused_naming_the_flag() {
    let d = doc(ROBOT);
    let set = |flag: &str, v: f64| {
        let mut s = spec(GraftTails::Both);
        match flag {
            "--tail-mass" => s.tail_mass_kg = v,
            "--half-length" => s.half_length_m = v,
            "--inducer-area" => s.inducer_area_m2 = v,
            _ => s.mast_m = v,
        }
        s
    };
    for &(flag, lo, hi, unit) in &GRAFT_RANGES {
        for v in [1e300, -1e300, 1e-300, lo * 0.5 - 1e-3 * lo.abs(), hi * 2.0] {
            if (lo..=hi).contains(&v) {
                continue;
            }
            let e = graft(&d, &set(flag, v)).unwrap_err().to_string();
            // No `walker.urdf:LINE`: the user's file has no such line.
            let line = e
                .match_indices("walker.urdf:")
                .any(|(i, m)| e[i + m.len()..].starts_with(|c: char| c.is_ascii_digit()));
            assert!(
                e.starts_with(&format!("walker.urdf: {flag}: "))
                    && e.contains(&format!("] {unit}"))
                    && !line
                    && e.len() < 200,
                "{flag} = {v:e}: {e}"
            );
        }
        for v in [lo, hi] {
            let g = graft(&d, &set(flag, v)).unwrap_or_else(|e| panic!("{flag} = {v}: {e}"));
            let options = LoadOptions {
                base: BaseMode::Fixed,
                ..LoadOptions::default()
            };
            load_str(&g.urdf, "walker.urdf", &options)
                .unwrap_or_else(|e| panic!("{flag} = {v}: the loader refuses the graft: {e}"));
        }
    }
}

/// Issue 32 (item 15): an axis is scaled by its largest component before it is normalised (as
/// the loader reads `<axis>`), so `1e300,1e300,0` is the diagonal and `1e-300,0,0` is `x`;
/// they had "no direction".
#[test]
fn a_huge_or_tiny_axis_is_scaled_before_it_is_normalised() {
    for (given, want) in [
        ([1e300, 1e300, 0.0], [0.5f64.sqrt(), 0.5f64.sqrt(), 0.0]),
        ([1e-300, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([0.0, -1e-310, 0.0], [0.0, -1.0, 0.0]),
    ] {
        let g = graft(
            &doc(ROBOT),
            &GraftSpec {
                axes: vec![Some(given)],
                ..spec(GraftTails::Pitch)
            },
        )
        .unwrap_or_else(|e| panic!("{given:?}: {e}"));
        let a = g.tails[0].axis;
        let off = (0..3).map(|i| (a[i] - want[i]).abs()).fold(0.0, f64::max);
        assert!(off < 1e-12, "{given:?}: {a:?}");
    }
}
