//! Bad input to the URDF loader: a typed error naming the place, never a panic; and property
//! tests on the drag-inducer extension parser.

use aerotail::urdf::{
    load_file, load_str, planar_from_urdf, BaseMode, InertiaCheck, LoadOptions, MonopodSpec,
    MonopodTail, UrdfDocument, UrdfError,
};

fn reference_xml(tail: MonopodTail) -> String {
    MonopodSpec::reference(tail).to_urdf_string().unwrap()
}

fn err(xml: &str) -> UrdfError {
    match load_str(xml, "bad.urdf", &LoadOptions::default()) {
        Ok(_) => panic!("accepted:\n{xml}"),
        Err(e) => e,
    }
}

const INERTIAL: &str = r#"<inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>"#;

fn two_links(link2: &str, joint: &str) -> String {
    format!(
        r#"<robot name="r" xmlns:aerotail="urn:aerotail:urdf:1">
  <link name="a">{INERTIAL}</link>
  {link2}
  {joint}
</robot>"#
    )
}

#[test]
fn malformed_xml_reports_line_and_column() {
    let e = err("<robot name=\"r\">\n  <link name=\"a\">\n  </lnk>\n</robot>");
    match &e {
        UrdfError::Xml { at, .. } => {
            assert_eq!((at.file.as_str(), at.line), ("bad.urdf", 3), "{e}");
            assert!(at.column > 1);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().starts_with("bad.urdf:3:"), "{e}");
}

#[test]
fn a_joint_naming_a_missing_link_is_an_error_not_a_panic() {
    let xml = two_links(
        &format!(r#"<link name="b">{INERTIAL}</link>"#),
        r#"<joint name="j" type="continuous"><parent link="a"/><child link="c"/><axis xyz="0 1 0"/></joint>"#,
    );
    match err(&xml) {
        UrdfError::MissingLink {
            joint,
            role,
            link,
            at,
        } => {
            assert_eq!((joint.as_str(), role, link.as_str()), ("j", "child", "c"));
            assert_eq!(at.line, 4);
        }
        other => panic!("{other}"),
    }
}

#[test]
fn an_inducer_with_a_negative_area_is_rejected() {
    let xml =
        reference_xml(MonopodTail::Aerotail).replacen(r#"area="0.0005""#, r#"area="-0.0005""#, 1);
    match err(&xml) {
        UrdfError::Inducer {
            name,
            link,
            reason,
            at,
        } => {
            assert_eq!((name.as_str(), link.as_str()), ("tail_tip_pos_x", "tail"));
            assert!(reason.to_string().contains("area_m2"));
            assert!(at.line > 1);
        }
        other => panic!("{other}"),
    }
}

#[test]
fn a_moving_link_without_inertial_is_rejected() {
    let xml = two_links(
        r#"<link name="b"><visual><geometry><sphere radius="0.01"/></geometry></visual></link>"#,
        r#"<joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/></joint>"#,
    );
    match err(&xml) {
        UrdfError::MissingInertial { link, why, at } => {
            assert_eq!(link, "b");
            assert!(why.contains("`j`"), "{why}");
            assert_eq!(at.line, 3);
        }
        other => panic!("{other}"),
    }
    // A link fixed to its parent may be massless.
    let ok = two_links(
        r#"<link name="b"/>"#,
        r#"<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>"#,
    );
    load_str(&ok, "ok", &LoadOptions::default()).unwrap();
}

#[test]
fn duplicate_names_are_rejected() {
    let dup_link = two_links(&format!(r#"<link name="a">{INERTIAL}</link>"#), "");
    assert!(
        matches!(err(&dup_link), UrdfError::DuplicateName { kind: "link", ref name, first_line: 2, .. } if name == "a")
    );
    let dup_joint = two_links(
        &format!(r#"<link name="b">{INERTIAL}</link><link name="c">{INERTIAL}</link>"#),
        r#"<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
           <joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>"#,
    );
    assert!(matches!(
        err(&dup_joint),
        UrdfError::DuplicateName { kind: "joint", .. }
    ));
    let dup_inducer =
        reference_xml(MonopodTail::Aerotail).replace("tail_tip_neg_x", "tail_tip_pos_x");
    assert!(matches!(
        err(&dup_inducer),
        UrdfError::DuplicateName {
            kind: "inducer",
            ..
        }
    ));
}

#[test]
fn extension_misuse_is_reported_with_element_and_attribute() {
    let base = reference_xml(MonopodTail::Aerotail);
    let typo = base.replacen("cd_front=", "cd_fornt=", 1);
    match err(&typo) {
        UrdfError::Attribute {
            attribute, element, ..
        } => {
            assert_eq!(
                (attribute.as_str(), element.as_str()),
                ("cd_fornt", "aerotail:inducer")
            )
        }
        other => panic!("{other}"),
    }
    let nan = base.replacen(r#"area="0.0005""#, r#"area="NaN""#, 1);
    assert!(matches!(err(&nan), UrdfError::Attribute { ref attribute, .. } if attribute == "area"));
    let missing = base.replacen(r#" area="0.0005""#, "", 1);
    assert!(
        matches!(err(&missing), UrdfError::MissingAttribute { ref attribute, .. } if attribute == "area")
    );
    let outside = base.replacen(
        "</robot>",
        r#"<aerotail:inducer name="x" area="1" cd_front="1"/></robot>"#,
        1,
    );
    assert!(matches!(err(&outside), UrdfError::Element { .. }));
    let unknown = base.replacen(
        "<link name=\"body\">",
        "<link name=\"body\"><aerotail:wing/>",
        1,
    );
    assert!(matches!(err(&unknown), UrdfError::Element { .. }));
    let samples = base.replacen(
        r#"cd_back="2">"#,
        r#"cd_back="2" span="0.01" span_samples="9">"#,
        1,
    );
    assert!(matches!(err(&samples), UrdfError::Inducer { .. }));
}

#[test]
fn bad_trees_and_values_are_rejected() {
    let two_roots = two_links(&format!(r#"<link name="b">{INERTIAL}</link>"#), "");
    assert!(matches!(err(&two_roots), UrdfError::Tree { .. }));
    let bad_mass = two_links("", "").replacen(r#"value="0.1""#, r#"value="-1""#, 1);
    assert!(
        matches!(err(&bad_mass), UrdfError::Attribute { ref attribute, .. } if attribute == "value")
    );
    let bad_xyz = reference_xml(MonopodTail::Rw).replacen(r#"xyz="0 0 0.0812""#, r#"xyz="0 0""#, 1);
    assert!(
        matches!(err(&bad_xyz), UrdfError::Attribute { ref attribute, .. } if attribute == "xyz")
    );
    assert!(matches!(
        err("<robt name=\"r\"/>"),
        UrdfError::Element { .. }
    ));
    let e = load_file("/nonexistent/x.urdf", &LoadOptions::default())
        .err()
        .unwrap();
    assert!(matches!(e, UrdfError::Io { .. }));
    let opts = LoadOptions {
        initial_pitch_rad: f64::NAN,
        ..Default::default()
    };
    assert!(load_str(&reference_xml(MonopodTail::Rw), "r", &opts).is_err());
}

#[test]
fn planar_derivation_refuses_robots_it_cannot_represent() {
    // Tail hinge about x: not the pitch axis.
    let xml =
        reference_xml(MonopodTail::Rw).replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="1 0 0"/>"#);
    let doc = UrdfDocument::parse(&xml, "x").unwrap();
    assert!(matches!(
        planar_from_urdf(&doc, Default::default()),
        Err(UrdfError::NotPlanar { .. })
    ));
    // A tail without inertia about its axle: said so, not as `tail.half_length_m`, a key a
    // URDF does not have.
    let reference = reference_xml(MonopodTail::Aerotail);
    let tail_at = reference.find("<link name=\"tail\">").unwrap();
    let (head, tail) = reference.split_at(tail_at);
    let start = tail.find("<inertia ").unwrap();
    let end = start + tail[start..].find("/>").unwrap() + 2;
    let xml = format!(
        "{head}{}<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>{}",
        &tail[..start],
        &tail[end..]
    );
    let doc = UrdfDocument::parse(&xml, "x").unwrap();
    let m = planar_from_urdf(&doc, Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("no inertia about its axle") && !m.contains("half_length"),
        "{m}"
    );
    // An inducer on the body.
    let xml = reference_xml(MonopodTail::Aerotail).replacen(
        "<link name=\"body\">",
        "<link name=\"body\"><aerotail:inducer name=\"b\" area=\"1e-4\" cd_front=\"1\"/>",
        1,
    );
    let doc = UrdfDocument::parse(&xml, "x").unwrap();
    assert!(matches!(
        planar_from_urdf(&doc, Default::default()),
        Err(UrdfError::NotPlanar { .. })
    ));
}

mod fuzz {
    use super::*;
    use aerotail::aero::{DragCoefficients, Inducer};
    use proptest::prelude::*;

    fn inducer_xml(attrs: &str, body: &str) -> String {
        reference_xml(MonopodTail::Rw).replacen(
            "<link name=\"tail\">",
            &format!("<link name=\"tail\"><aerotail:inducer {attrs}>{body}</aerotail:inducer>"),
            1,
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        /// Any attribute values on an inducer: an inducer or a typed error, never a panic.
        #[test]
        fn inducer_attributes_never_panic(
            area in ".{0,12}", front in ".{0,12}", back in ".{0,8}", span in proptest::option::of(".{0,8}"),
            samples in proptest::option::of(".{0,4}"), xyz in ".{0,16}",
        ) {
            let esc = |s: &str| s.replace('&', "&amp;").replace('<', "&lt;").replace('"', "&quot;");
            let mut attrs = format!(r#"name="i" area="{}" cd_front="{}" cd_back="{}""#, esc(&area), esc(&front), esc(&back));
            if let Some(s) = &span { attrs += &format!(r#" span="{}""#, esc(s)); }
            if let Some(s) = &samples { attrs += &format!(r#" span_samples="{}""#, esc(s)); }
            let xml = inducer_xml(&attrs, &format!(r#"<origin xyz="{}"/>"#, esc(&xyz)));
            match UrdfDocument::parse(&xml, "p") {
                Ok(doc) => {
                    let i = doc.inducers[0].inducer;
                    prop_assert!(i.validate().is_ok() && i.area_m2 >= 0.0);
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }

        /// Numbers that parse: accepted exactly when the drag law accepts them.
        #[test]
        fn inducer_numbers_agree_with_validate(area in -1.0f64..1.0, front in -1.0f64..3.0, span in proptest::option::of(-0.1f64..0.1)) {
            let mut attrs = format!(r#"name="i" area="{area}" cd_front="{front}""#);
            if let Some(s) = span { attrs += &format!(r#" span="{s}""#); }
            let want = Inducer { area_m2: area, cd: DragCoefficients::symmetric(front), span_m: span, span_samples: 4 };
            let got = UrdfDocument::parse(&inducer_xml(&attrs, ""), "p");
            prop_assert_eq!(got.is_ok(), want.validate().is_ok());
        }

        /// Arbitrary text, and the reference file cut anywhere: never a panic, in the checks or the loader.
        #[test]
        fn arbitrary_text_never_panics(s in "\\PC{0,200}", cut in 0usize..4000) {
            let _ = load_str(&s, "p", &LoadOptions::default());
            let xml = reference_xml(MonopodTail::Aerotail);
            let cut = cut.min(xml.len());
            if xml.is_char_boundary(cut) {
                let _ = load_str(&xml[..cut], "p", &LoadOptions { base: BaseMode::Contact, ..Default::default() });
            }
        }
    }
}

#[test]
fn contact_mode_needs_a_collision_shape() {
    let xml = reference_xml(MonopodTail::Rw)
        .replace("<collision name=\"knife_edge\">", "<visual>")
        .replace("</collision>", "</visual>");
    let opts = LoadOptions {
        base: BaseMode::Contact,
        ..Default::default()
    };
    assert!(matches!(
        load_str(&xml, "c", &opts),
        Err(UrdfError::Base { .. })
    ));
    assert!(load_str(&xml, "c", &LoadOptions::default()).is_ok());
}

/// XML nested 32,000 deep (it aborted the process with a stack overflow when urdf-rs read the
/// file): the loader's own parser reads it, ignores the unknown elements, and refuses the robot
/// for what it is (a root without mass), with a typed error.
#[test]
fn deeply_nested_unknown_elements_do_not_overflow_the_stack() {
    let n = 32_000;
    let xml = format!(
        r#"<robot name="deep"><link name="a">{}{}</link></robot>"#,
        "<x>".repeat(n),
        "</x>".repeat(n)
    );
    let result = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || load_str(&xml, "deep.urdf", &LoadOptions::default()).err())
        .unwrap()
        .join()
        .expect("no panic, no overflow");
    assert!(
        matches!(result, Some(UrdfError::MissingInertial { .. })),
        "{result:?}"
    );
}

#[test]
fn impossible_inertias_are_refused_with_the_line_or_loaded_with_a_warning() {
    use aerotail::rapier::inertia::InertiaError;
    // An indefinite tensor (a product larger than the moments) and one breaking I1 + I2 >= I3.
    for (tensor, indefinite) in [
        (
            r#"ixx="1e-4" ixy="5e-4" ixz="0" iyy="1e-4" iyz="0" izz="1e-4""#,
            true,
        ),
        (
            r#"ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="5e-4""#,
            false,
        ),
    ] {
        let xml = format!(
            "<robot name=\"r\">\n  <link name=\"a\"><inertial><mass value=\"0.1\"/>\n    <inertia {tensor}/></inertial></link>\n</robot>"
        );
        match err(&xml) {
            e @ UrdfError::ImplausibleInertia { .. } => {
                let UrdfError::ImplausibleInertia { at, link, reason } = &e else {
                    unreachable!()
                };
                assert_eq!(
                    (at.file.as_str(), at.line, link.as_str()),
                    ("bad.urdf", 3, "a")
                );
                assert_eq!(
                    indefinite,
                    matches!(reason, InertiaError::NotPositiveDefinite { .. }),
                    "{e}"
                );
                assert!(e.to_string().starts_with("bad.urdf:3:"), "{e}");
            }
            other => panic!("{other}"),
        }
        let lenient = LoadOptions {
            inertia_check: InertiaCheck::Warn,
            ..Default::default()
        };
        let robot = load_str(&xml, "bad.urdf", &lenient).unwrap();
        assert!(
            robot.warnings.iter().any(|w| w.contains("implausible")),
            "{:?}",
            robot.warnings
        );
    }
}

/// An axis too large for its norm (`1e200 0 0`, whose norm overflows to infinity) is scaled
/// before it is normalised: it is the `x` axis, not a zero axis.
#[test]
fn a_huge_axis_is_normalised_not_zeroed() {
    let joint = |xyz: &str| {
        two_links(
            &format!(r#"<link name="b">{INERTIAL}</link>"#),
            &format!(
                r#"<joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="{xyz}"/></joint>"#
            ),
        )
    };
    let doc = UrdfDocument::parse(&joint("1e200 0 0"), "big.urdf").unwrap();
    assert_eq!(doc.joints[0].axis, [1.0, 0.0, 0.0]);
    let doc = UrdfDocument::parse(&joint("0 3e-310 4e-310"), "tiny.urdf").unwrap();
    let a = doc.joints[0].axis;
    assert!(
        (a[1] - 0.6).abs() < 1e-12 && (a[2] - 0.8).abs() < 1e-12,
        "{a:?}"
    );
    let e = UrdfDocument::parse(&joint("0 0 0"), "zero.urdf").unwrap_err();
    assert!(e.to_string().contains("a non-zero axis"), "{e}");
}

/// Whitespace before the XML declaration (a blank line, as in pybullet_data's `diff_ring.urdf`)
/// is accepted, as urdfdom, PyBullet and MuJoCo accept it, and errors keep their lines.
#[test]
fn whitespace_before_the_xml_declaration_is_accepted() {
    let xml = format!("\n  <?xml version=\"1.0\"?>\n{}", two_links("", ""));
    let doc = UrdfDocument::parse(&xml, "ws.urdf").unwrap();
    assert_eq!(doc.links.len(), 1);
    let bad =
        "\n<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"a\">\n  </lnk>\n</robot>";
    match UrdfDocument::parse(bad, "ws.urdf").unwrap_err() {
        UrdfError::Xml { at, .. } => assert_eq!(at.line, 5),
        other => panic!("{other}"),
    }
}

/// Bullet's "no limit" (`lower="1" upper="-1"` on a revolute or prismatic joint) loads without
/// position limits and with a warning naming the joint; the loader passes the warning on.
#[test]
fn bullet_no_limit_is_unlimited_with_a_warning() {
    let xml = two_links(
        &format!(r#"<link name="b">{INERTIAL}</link>"#),
        r#"<joint name="wheel" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="1" upper="-1" effort="1" velocity="10"/></joint>"#,
    );
    let doc = UrdfDocument::parse(&xml, "bullet.urdf").unwrap();
    assert_eq!(doc.joints[0].position_limits, None);
    assert_eq!(doc.warnings.len(), 1, "{:?}", doc.warnings);
    assert!(doc.warnings[0].contains("joint `wheel`") && doc.warnings[0].contains("no limit"));
    let robot = load_str(&xml, "bullet.urdf", &LoadOptions::default()).unwrap();
    assert!(
        robot.warnings.iter().any(|w| w.contains("joint `wheel`")),
        "{:?}",
        robot.warnings
    );
}

/// A required attribute that is absent is said to be missing (it was shown as
/// ``attribute `velocity` = ""``), and `effort` and `velocity` follow one rule: URDF (and
/// urdfdom) requires both in a `<limit>`.
#[test]
fn missing_attributes_are_said_missing_and_limits_need_effort_and_velocity() {
    let joint = |limit: &str| {
        two_links(
            &format!(r#"<link name="b">{INERTIAL}</link>"#),
            &format!(
                r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>{limit}</joint>"#
            ),
        )
    };
    for (limit, attr) in [
        (r#"<limit lower="-1" upper="1" effort="1"/>"#, "velocity"),
        (r#"<limit lower="-1" upper="1" velocity="1"/>"#, "effort"),
    ] {
        let e = err(&joint(limit));
        let m = e.to_string();
        assert!(matches!(e, UrdfError::MissingAttribute { .. }), "{m}");
        assert!(m.contains(&format!("attribute `{attr}` is missing")), "{m}");
        assert!(m.contains("required by URDF"), "{m}");
        assert!(!m.contains("\"\""), "{m}");
    }
    let m = err(&two_links("<link/>", "")).to_string();
    assert!(m.contains("attribute `name` is missing"), "{m}");
    load_str(
        &joint(r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#),
        "ok.urdf",
        &LoadOptions::default(),
    )
    .unwrap();
}

/// An origin, size or mass beyond single precision is refused with its attribute: `1e39` is
/// finite in f64, but rapier holds it as an f32 infinity (`inspect` printed `inf`, exit 0).
#[test]
fn numbers_beyond_single_precision_are_refused() {
    for link2 in [
        r#"<link name="b"><inertial><origin xyz="1e39 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>"#.to_string(),
        r#"<link name="b"><inertial><mass value="1e40"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>"#.to_string(),
    ] {
        let xml = two_links(
            &link2,
            r#"<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>"#,
        );
        let m = err(&xml).to_string();
        assert!(m.contains("single precision"), "{m}");
    }
}

/// On a file of one long line (a minified URDF), an error's column is still exact, counted in
/// characters (`é` is one), and found without rescanning the line for every element.
#[test]
fn columns_are_exact_on_one_long_line() {
    let mut xml = String::from(r#"<robot name="r"><link name="é">"#);
    xml += INERTIAL;
    xml += "</link>";
    for i in 0..3000 {
        xml += &format!(
            r#"<link name="l{i}">{INERTIAL}</link><joint name="j{i}" type="fixed"><parent link="é"/><child link="l{i}"/></joint>"#
        );
    }
    let bad = r#"<link name="bad"><inertial><mass value="-1"/>"#;
    let at = xml.len() + r#"<link name="bad"><inertial><mass "#.len();
    xml += bad;
    xml += r#"<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><joint name="jb" type="fixed"><parent link="é"/><child link="bad"/></joint></robot>"#;
    let m = UrdfDocument::parse(&xml, "one.urdf")
        .unwrap_err()
        .to_string();
    let column = xml[..at].chars().count() + 1;
    assert!(
        m.starts_with(&format!("one.urdf:1:{column}:")),
        "{m} (expected column {column})"
    );
}
