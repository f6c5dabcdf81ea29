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
    // A tree error names the second root's place now (`TreeAt`; it was `Tree`, the file alone).
    assert!(matches!(err(&two_roots), UrdfError::TreeAt { .. }));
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

// ---------------------------------------------------------------------------------------------
// Issue 32, items 24–30: the urdfdom test documents, tree errors with their place, the lenient
// inertia's warning, special files, large meshes and long chains.

/// A fixed base, as `aerotail inspect` loads (a massless root is fine).
fn fixed_base() -> LoadOptions {
    LoadOptions {
        base: BaseMode::Fixed,
        ..Default::default()
    }
}

/// A `<robot>` with `version` (none for `None`) and one massless link, as urdfdom's
/// `urdf_version_test.cpp` writes them.
fn versioned(version: Option<&str>) -> String {
    let attr = version.map_or(String::new(), |v| format!(r#" version="{v}""#));
    format!("<robot name=\"test\"{attr}>\n  <link name=\"l1\"/>\n</robot>\n")
}

/// urdfdom's version rule (`urdf_version_test.cpp`): no version or one of the form `x.y` that
/// reads as 1.0 loads; `1`, `2`, `foo`, `1.1`, `1.0.0`, `1.`, `.1`, `-1.0`, `1.-1`, `abc`,
/// `a.c`, `1.c`, `1.0~pre6` are refused, naming the attribute, its value and its place, with
/// urdfdom's words. They all loaded, without a word.
#[test]
fn urdfdom_version_documents_are_read_as_urdfdom_reads_them() {
    for ok in [None, Some("1.0"), Some("01.00")] {
        let doc =
            UrdfDocument::parse(&versioned(ok), "v.urdf").unwrap_or_else(|e| panic!("{ok:?}: {e}"));
        assert_eq!(doc.links.len(), 1);
        load_str(&versioned(ok), "v.urdf", &fixed_base()).unwrap();
    }
    for bad in [
        "1", "2", "foo", "abc", "1.1", "2.0", "0.9", "1.0.0", "1.", ".1", "-1.0", "1.-1", "a.c",
        "1.c", "1.0~pre6", "",
    ] {
        let e = UrdfDocument::parse(&versioned(Some(bad)), "v.urdf").unwrap_err();
        let m = e.to_string();
        match &e {
            UrdfError::Attribute {
                at,
                element,
                attribute,
                value,
                ..
            } => {
                assert_eq!(
                    (element.as_str(), attribute.as_str(), value.as_str()),
                    ("robot", "version", bad),
                    "{m}"
                );
                // The attribute itself: `<robot name="test" version=...`, column 20.
                assert_eq!((at.line, at.column), (1, 20), "{m}");
            }
            other => panic!("{bad:?}: {other}"),
        }
        assert!(m.starts_with("v.urdf:1:20:"), "{m}");
        assert!(m.contains("only version 1.0 is currently supported"), "{m}");
    }
    // urdfdom's `test_version_unsupported_version`: an empty robot of version 2 is refused for
    // its version, not for having no links.
    let e = UrdfDocument::parse(r#"<robot name="test" version="2"></robot>"#, "v.urdf")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`version` = \"2\""), "{e}");
}

/// A file for version 1.1 may mean other things by the same elements: its `<origin
/// quat_xyzw>` was ignored without a word and the child link landed a quarter turn away. Now
/// version 1.1 is refused, and in a 1.0 file an attribute the loader does not read is a
/// warning naming it, its element and its place (here, and through `inspect`).
#[test]
fn unread_attributes_are_warned_and_version_1_1_is_refused() {
    let xml = |version: &str| {
        format!(
            r#"<robot name="q" version="{version}">
  <link name="a">{INERTIAL}</link>
  <link name="b">{INERTIAL}</link>
  <joint name="j" type="fixed">
    <origin xyz="0 0 0.1" quat_xyzw="0 0 0.7071068 0.7071068"/>
    <parent link="a"/><child link="b"/>
  </joint>
</robot>"#
        )
    };
    let e = UrdfDocument::parse(&xml("1.1"), "q.urdf")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`version` = \"1.1\"") && e.contains("only version 1.0"),
        "{e}"
    );
    let doc = UrdfDocument::parse(&xml("1.0"), "q.urdf").unwrap();
    assert_eq!(doc.warnings.len(), 1, "{:?}", doc.warnings);
    let w = &doc.warnings[0];
    assert!(
        w.starts_with("q.urdf:5:27: <origin> attribute `quat_xyzw` is not read"),
        "{w}"
    );
    assert!(w.contains("xyz, rpy") && w.contains("ignored"), "{w}");
    let robot = load_str(&xml("1.0"), "q.urdf", &LoadOptions::default()).unwrap();
    assert!(robot.warnings.iter().any(|w| w.contains("quat_xyzw")));
    // Typos on other elements the loader reads, one warning each; a namespaced attribute (an
    // extension's) and the attributes of elements it does not read (<visual>, <material>) are
    // left alone.
    let typos = format!(
        r#"<robot name="t" xmlns:x="urn:x">
  <link name="a" x:colour="red"><inertial><origin xyz="0 0 0" ryp="0 0 0"/><mass value="0.1" unit="kg"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4" izx="0"/></inertial>
    <visual><geometry><sphere radius="0.1" segments="8"/></geometry><material name="m" shine="1"/></visual>
    <collision group="1"><geometry><box size="0.1 0.1 0.1" round="0.01"/></geometry></collision></link>
  <link name="b">{INERTIAL}</link>
  <joint name="j" type="revolute" stiff="1"><parent link="a" frame="f"/><child link="b"/><axis xyz="0 1 0" sign="-1"/>
    <dynamics damping="0" friction="0" stiction="0"/><limit lower="-1" upper="1" effort="1" velocity="1" accel="2"/></joint>
</robot>"#
    );
    let doc = UrdfDocument::parse(&typos, "t.urdf").unwrap();
    let mut named: Vec<&str> = doc
        .warnings
        .iter()
        .map(|w| {
            let s = w.find('`').unwrap() + 1;
            &w[s..s + w[s..].find('`').unwrap()]
        })
        .collect();
    named.sort_unstable();
    assert_eq!(
        named,
        ["accel", "frame", "group", "izx", "round", "ryp", "sign", "stiction", "stiff", "unit"],
        "{:#?}",
        doc.warnings
    );
}

/// urdfdom's `parse_joint_doubles`, `parse_link_doubles` and `parse_color_doubles` documents
/// (`urdf_unit_test.cpp`): two joints give link `l2` two parents, which is not a tree; the
/// refusal names the second joint's line and column. Without the second joint the first
/// loads with urdfdom's numbers; `l1`'s inertia there is indefinite (|ixz| > √(ixx izz)),
/// refused, or loaded with `--lenient-inertia` saying what rapier is given.
#[test]
fn urdfdom_unit_test_documents() {
    let joint_doubles = |second: bool| {
        format!(
            r#"<robot name="test">
  <joint name="j1" type="fixed">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <dynamics damping="87.098" friction="3.1290"/>
    <limit lower="12.34" upper="22.999" effort="99.0" velocity="23.0"/>
    <safety_controller soft_lower_limit="8.765" soft_upper_limit="9.003" k_position="7.0034" k_velocity="9.998"/>
    <calibration rising="8.654" falling="0.0445"/>
    <mimic joint="j2" multiplier="9.87" offset="0.098"/>
  </joint>
{}  <link name="l1"/>
  <link name="l2"/>
</robot>"#,
            if second {
                "  <joint name=\"j2\" type=\"fixed\">\n    <parent link=\"l1\"/>\n    <child link=\"l2\"/>\n  </joint>\n"
            } else {
                ""
            }
        )
    };
    let e = UrdfDocument::parse(&joint_doubles(true), "jd.urdf").unwrap_err();
    let m = e.to_string();
    match &e {
        UrdfError::TreeAt { at, message } => {
            assert_eq!(
                (at.file.as_str(), at.line, at.column),
                ("jd.urdf", 12, 3),
                "{m}"
            );
            assert!(
                message.contains("link `l2` is the child of two joints, `j1` (line 2) and `j2`"),
                "{m}"
            );
        }
        other => panic!("{other}"),
    }
    assert!(m.starts_with("jd.urdf:12:3: kinematic tree: "), "{m}");
    let doc = UrdfDocument::parse(&joint_doubles(false), "jd.urdf").unwrap();
    assert!(doc.warnings.is_empty(), "{:?}", doc.warnings);
    let j = &doc.joints[0];
    assert_eq!((j.damping, j.friction), (87.098, 3.1290));
    assert_eq!((j.effort_limit, j.velocity_limit), (Some(99.0), Some(23.0)));
    load_str(&joint_doubles(false), "jd.urdf", &fixed_base()).unwrap();

    let link_doubles = |second: bool, material: bool| {
        let mat = |name: &str, rgba: &str| {
            if material {
                format!("\n      <material name=\"{name}\"><color rgba=\"{rgba}\"/></material>")
            } else {
                String::new()
            }
        };
        format!(
            r#"<robot name="test">
  <joint name="j1" type="fixed"><parent link="l1"/><child link="l2"/></joint>
{}  <link name="l1">
    <visual><geometry><sphere radius="1.349"/></geometry>{}</visual>
    <inertial>
      <mass value="8.4396"/>
      <inertia ixx="0.087" ixy="0.14" ixz="0.912" iyy="0.763" iyz="0.0012" izz="0.908"/>
    </inertial>
  </link>
  <link name="l2">
    <visual><geometry><cylinder radius="3.349" length="7.5490"/></geometry>{}</visual>
  </link>
</robot>"#,
            if second {
                "  <joint name=\"j2\" type=\"fixed\"><parent link=\"l1\"/><child link=\"l2\"/></joint>\n"
            } else {
                ""
            },
            mat("", "1.0 0.65 0.0 0.01"),
            mat("red ish", "1 0.0001 0.0 1"),
        )
    };
    for material in [false, true] {
        let m = UrdfDocument::parse(&link_doubles(true, material), "ld.urdf")
            .unwrap_err()
            .to_string();
        assert!(
            m.starts_with("ld.urdf:3:3: kinematic tree: link `l2` is the child of two joints"),
            "{m}"
        );
        let xml = link_doubles(false, material);
        let doc = UrdfDocument::parse(&xml, "ld.urdf").unwrap();
        let i = doc.links[0].inertial.unwrap();
        assert_eq!(i.mass_kg, 8.4396);
        assert_eq!(i.inertia_kg_m2, [0.087, 0.14, 0.912, 0.763, 0.0012, 0.908]);
        assert!(matches!(
            load_str(&xml, "ld.urdf", &fixed_base()),
            Err(UrdfError::ImplausibleInertia { .. })
        ));
        let lenient = LoadOptions {
            inertia_check: InertiaCheck::Warn,
            ..fixed_base()
        };
        let robot = load_str(&xml, "ld.urdf", &lenient).unwrap();
        let w = robot.warnings.join("\n");
        assert!(
            w.contains("as given ixx=8.7000e-2 ixy=1.4000e-1 ixz=9.1200e-1"),
            "{w}"
        );
        assert!(
            w.contains("raised to 0") && !w.contains("used as given"),
            "{w}"
        );
    }
    // urdfdom's `link_no_name`.
    let m = err("<robot name=\"test\">\n  <link/>\n</robot>").to_string();
    assert!(
        m.contains("bad.urdf:2:3") && m.contains("`name` is missing"),
        "{m}"
    );
}

/// Every refusal of the tree names the element concerned with its line and column: the
/// `<robot>` of a robot with no links, the second root, a link on a cycle, a joint joining a
/// link to itself (they named the file alone).
#[test]
fn tree_refusals_name_the_element_and_its_place() {
    let at = |xml: &str| match UrdfDocument::parse(xml, "t.urdf").unwrap_err() {
        UrdfError::TreeAt { at, message } => (at.line, at.column, message),
        other => panic!("{other}"),
    };
    let (l, c, m) = at("\n  <robot name=\"empty\">\n  </robot>");
    assert_eq!((l, c), (2, 3), "{m}");
    assert!(m.contains("the robot has no links"), "{m}");
    let two_roots = two_links(&format!(r#"<link name="b">{INERTIAL}</link>"#), "");
    let (l, c, m) = at(&two_roots);
    assert_eq!((l, c), (3, 3), "{m}");
    assert!(
        m.contains("several root links (a, b)") && m.contains("`b`"),
        "{m}"
    );
    let cycle = two_links(
        &format!(r#"<link name="b">{INERTIAL}</link><link name="c">{INERTIAL}</link>"#),
        r#"<joint name="j1" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="j2" type="fixed"><parent link="c"/><child link="b"/></joint>"#,
    );
    let (l, c, m) = at(&cycle);
    assert_eq!((l, c), (3, 3), "{m}");
    assert!(m.contains("link `b` is on a cycle of joints"), "{m}");
    let itself = two_links(
        "",
        r#"<joint name="j" type="fixed"><parent link="a"/><child link="a"/></joint>"#,
    );
    let (l, c, m) = at(&itself);
    assert_eq!((l, c), (4, 3), "{m}");
    assert!(m.contains("joint `j` joins link `a` to itself"), "{m}");
}

/// `--lenient-inertia` says what it changed: the tensor as given, the principal moment raised
/// to 0 and the tensor rapier is given, which is what rapier holds (it said "used as given",
/// though every entry changed). A tensor that only breaks the triangle inequality goes in
/// unchanged, and the warning says so.
#[test]
fn the_lenient_inertia_warning_says_what_was_changed() {
    let lenient = LoadOptions {
        inertia_check: InertiaCheck::Warn,
        ..fixed_base()
    };
    let xml = "<robot name=\"r\">\n  <link name=\"a\"><inertial><mass value=\"0.1\"/>\n    <inertia ixx=\"1e-4\" ixy=\"5e-4\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link>\n</robot>";
    let robot = load_str(xml, "bad.urdf", &lenient).unwrap();
    assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
    let w = &robot.warnings[0];
    assert!(
        w.starts_with("bad.urdf:2:3: link `a`: implausible <inertial>"),
        "{w}"
    );
    assert!(
        w.contains("as given ixx=1.0000e-4 ixy=5.0000e-4 ixz=0.0000e0 iyy=1.0000e-4 iyz=0.0000e0 izz=1.0000e-4"),
        "{w}"
    );
    // Eigenvalues 6e-4 (axis (1, 1, 0)/√2), 1e-4 (z) and -4e-4 (axis (1, -1, 0)/√2): the last
    // raised to 0 leaves 3e-4 in every xy entry.
    assert!(w.contains("-4.0000e-4 kg m^2 raised to 0"), "{w}");
    assert!(
        w.contains("rapier is given ixx=3.0000e-4 ixy=3.0000e-4"),
        "{w}"
    );
    let i = robot.inspect().bodies[0].inertia_world_kg_m2;
    let expected = [[3e-4, 3e-4, 0.0], [3e-4, 3e-4, 0.0], [0.0, 0.0, 1e-4]];
    for r in 0..3 {
        for c in 0..3 {
            assert!((i[r][c] - expected[r][c]).abs() < 1e-10, "{i:?}");
        }
    }
    let triangle = xml
        .replace(r#"ixy="5e-4""#, r#"ixy="0""#)
        .replace(r#"izz="1e-4""#, r#"izz="5e-4""#);
    let robot = load_str(&triangle, "bad.urdf", &lenient).unwrap();
    let w = robot.warnings.join("\n");
    assert!(
        w.contains("triangle inequality") && w.contains("unchanged"),
        "{w}"
    );
}

fn aerotail() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_aerotail"))
}

/// Runs `cmd`, killing it after `secs` s (a hang is a failure, not a stuck test run).
fn output_within(cmd: &mut std::process::Command, secs: u64) -> std::process::Output {
    use std::process::Stdio;
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .stdin(Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed().as_secs() >= secs {
            child.kill().unwrap();
            let out = child.wait_with_output().unwrap();
            panic!(
                "{cmd:?} still running after {secs} s: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// In table mode `inspect`'s warnings go to stderr, the table alone to stdout (they were in
/// the table); `--json` keeps them in its `warnings`.
#[test]
fn inspect_table_warnings_go_to_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lenient.urdf");
    std::fs::write(
        &path,
        "<robot name=\"r\">\n  <link name=\"a\"><inertial><mass value=\"0.1\"/>\n    <inertia ixx=\"1e-4\" ixy=\"5e-4\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link>\n</robot>",
    )
    .unwrap();
    let out = output_within(
        aerotail().args(["inspect", path.to_str().unwrap(), "--lenient-inertia"]),
        60,
    );
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stderr}");
    assert!(
        stdout.starts_with("robot `r`") && !stdout.contains("warning"),
        "{stdout}"
    );
    assert!(
        stderr.contains("warning: ") && stderr.contains("raised to 0"),
        "{stderr}"
    );
    let out = output_within(
        aerotail().args([
            "inspect",
            path.to_str().unwrap(),
            "--lenient-inertia",
            "--json",
        ]),
        60,
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["warnings"].as_array().unwrap().len(), 1, "{json}");
}

/// One rule for every file read: a URDF, a scene or a mesh that is a FIFO, a device or a
/// directory is refused at once, naming the path and what it is (`inspect` of a FIFO with no
/// writer hung; a mesh FIFO was refused already).
#[cfg(unix)]
#[test]
fn special_files_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("robot.urdf");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    let scene_fifo = dir.path().join("scene.toml");
    std::process::Command::new("mkfifo")
        .arg(&scene_fifo)
        .status()
        .unwrap();
    let fifo_s = fifo.to_str().unwrap();
    let dir_s = dir.path().to_str().unwrap();
    let scene_s = scene_fifo.to_str().unwrap();
    for (args, what) in [
        (vec!["inspect", fifo_s], "is a FIFO, not a regular file"),
        (
            vec!["inspect", fifo_s, "--json"],
            "is a FIFO, not a regular file",
        ),
        (vec!["inspect", dir_s], "is a directory, not a regular file"),
        (
            vec!["inspect", "/dev/null"],
            "is a character device, not a regular file",
        ),
        (vec!["run", scene_s], "is a FIFO, not a regular file"),
    ] {
        let out = output_within(aerotail().args(&args), 30);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(args[1]) && stderr.contains(what),
            "{args:?}: {stderr}"
        );
    }
    let e = load_file(&fifo, &fixed_base())
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("is a FIFO, not a regular file"), "{e}");
}

/// A binary STL of `triangles` (each three vertices), written to `path`.
fn write_binary_stl(path: &std::path::Path, triangles: &[[[f32; 3]; 3]]) {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        b.extend_from_slice(&[0u8; 12]);
        for v in t {
            for x in v {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(path, b).unwrap();
}

fn mesh_robot(mesh: &str) -> String {
    format!(
        r#"<robot name="m"><link name="a">{INERTIAL}<collision><geometry><mesh filename="{mesh}"/></geometry></collision></link></robot>"#
    )
}

/// The hull's input is the mesh's distinct vertices not inside the polytope of its extreme
/// points: a box tessellated into 180,000 triangles (540,000 vertices as written, 90,000
/// distinct, all on its faces) is the box's 8 corners. A mesh with more points on its hull
/// than `MAX_HULL_POINTS` is refused with both counts (a 200 MB STL took 204 s and 6.9 GB).
#[test]
fn large_meshes_are_reduced_or_refused_with_their_size() {
    let dir = tempfile::tempdir().unwrap();
    // A cube of side 0.2 m, each face an n x n grid of squares, two triangles each.
    let n = 122;
    let mut tris = vec![];
    let h = 0.1f32;
    for axis in 0..3 {
        for side in [-h, h] {
            for i in 0..n {
                for j in 0..n {
                    let p = |a: usize, b: usize| {
                        let u = -h + 2.0 * h * a as f32 / n as f32;
                        let v = -h + 2.0 * h * b as f32 / n as f32;
                        let mut q = [0.0; 3];
                        q[axis] = side;
                        q[(axis + 1) % 3] = u;
                        q[(axis + 2) % 3] = v;
                        q
                    };
                    tris.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
                    tris.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
                }
            }
        }
    }
    assert!(tris.len() > 178_000);
    write_binary_stl(&dir.path().join("box.stl"), &tris);
    let urdf = dir.path().join("box.urdf");
    std::fs::write(&urdf, mesh_robot("box.stl")).unwrap();
    let robot = load_file(&urdf, &fixed_base()).unwrap();
    let shapes: Vec<_> = robot.world.colliders.iter().collect();
    assert_eq!(shapes.len(), 1);
    let hull = shapes[0].1.shape().as_convex_polyhedron().expect("a hull");
    assert_eq!(hull.points().len(), 8, "the box's corners");
    // 250,000 triangles of distinct points on a sphere: 750,000 points, all on the hull.
    let mut s = 12345u64;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut on_sphere = || {
        let z = 2.0 * next() - 1.0;
        let t = std::f64::consts::TAU * next();
        let r = (1.0 - z * z).sqrt();
        [
            (0.1 * r * t.cos()) as f32,
            (0.1 * r * t.sin()) as f32,
            (0.1 * z) as f32,
        ]
    };
    let sphere: Vec<[[f32; 3]; 3]> = (0..250_000)
        .map(|_| [on_sphere(), on_sphere(), on_sphere()])
        .collect();
    write_binary_stl(&dir.path().join("sphere.stl"), &sphere);
    std::fs::write(&urdf, mesh_robot("sphere.stl")).unwrap();
    let start = std::time::Instant::now();
    let e = load_file(&urdf, &fixed_base())
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("sphere.stl") && e.contains("750000 distinct vertices"),
        "{e}"
    );
    assert!(
        e.contains(&format!(
            "at most {} points",
            aerotail::urdf::MAX_HULL_POINTS
        )),
        "{e}"
    );
    // Refused after reading, not after a hull of 750,000 points.
    assert!(start.elapsed().as_secs() < 30, "{:?}", start.elapsed());
}

/// A chain of hinges longer than `MAX_MULTIBODY_DOFS` is refused at once, naming the file,
/// the count and the memory rapier's dense matrices would take (20,000 hinges took 30 s and
/// 9.2 GB); every robot the project ships loads.
#[test]
fn a_multibody_beyond_its_bound_is_refused_with_its_size() {
    use std::fmt::Write as _;
    let n = aerotail::urdf::MAX_MULTIBODY_DOFS + 2;
    let mut xml = format!(r#"<robot name="chain"><link name="l0">{INERTIAL}</link>"#);
    for i in 1..n {
        let _ = write!(
            xml,
            r#"<link name="l{i}">{INERTIAL}</link><joint name="j{i}" type="continuous"><parent link="l{p}"/><child link="l{i}"/><axis xyz="0 1 0"/></joint>"#,
            p = i - 1
        );
    }
    xml += "</robot>";
    let start = std::time::Instant::now();
    let e = load_str(&xml, "chain.urdf", &fixed_base())
        .err()
        .expect("refused");
    let m = e.to_string();
    match &e {
        UrdfError::MultibodyTooLarge {
            dofs, links, bytes, ..
        } => {
            assert_eq!((*dofs, *links), (n - 1, n), "{m}");
            assert_eq!(*bytes, aerotail::urdf::multibody_bytes(n, n - 1));
        }
        other => panic!("{other}"),
    }
    assert!(
        m.starts_with("chain.urdf: ") && m.contains(&format!("{} degrees of freedom", n - 1)),
        "{m}"
    );
    assert!(
        m.contains("GB") && m.contains("at most 4096 degrees of freedom"),
        "{m}"
    );
    assert!(start.elapsed().as_secs() < 10, "{:?}", start.elapsed());
    // On the ground the free base adds 6: the bound counts them.
    let contact = LoadOptions {
        base: BaseMode::Contact,
        ..Default::default()
    };
    let e = load_str(&xml, "chain.urdf", &contact)
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains(&format!("{} degrees of freedom", n - 1 + 6)),
        "{e}"
    );
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for f in [
        "urdf/monopod_rw.urdf",
        "urdf/monopod_aerotail.urdf",
        "urdf/monopod_aerotail_2tails.urdf",
        "tests/fixtures/real_robots/a1/a1.urdf",
        "tests/fixtures/real_robots/go1/go1.urdf",
        "tests/fixtures/real_robots/anymal_c/anymal.urdf",
    ] {
        let lenient = LoadOptions {
            base: BaseMode::Contact,
            inertia_check: InertiaCheck::Warn,
            ..Default::default()
        };
        load_file(root.join(f), &lenient).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
}
