//! The `<robot version>` check and the attributes the loader reads, element by element.
//!
//! urdfdom (which ROS and pinocchio use) accepts a `version` of the form `x.y` that reads as
//! 1.0, or none, and refuses the rest ("only version 1.0 is currently supported"): a file
//! written for another version may mean something else by the same elements (version 1.1's
//! `<origin quat_xyzw>`), so it is refused here too. An attribute the loader does not read, on
//! an element it reads, is a warning naming it: it may be a typo (`rpy` spelled `ryp`) or a
//! newer feature, and either way it has no effect.

use roxmltree::Node;

use super::error::UrdfError;
use super::xml::{qualified, urdf_children, Ctx};

/// `<robot version>`: absent, or `x.y` (two fields of decimal digits) reading as 1 and 0.
pub(super) fn check_version(cx: &Ctx, robot: Node) -> Result<(), UrdfError> {
    let Some(v) = robot.attribute("version") else {
        return Ok(());
    };
    let field = |s: &str| -> Option<u64> {
        if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        // Leading zeros as urdfdom's strtol reads them (`01.00` is 1.0); a field too long for
        // a u64 is neither 1 nor 0.
        Some(s.parse::<u64>().unwrap_or(u64::MAX))
    };
    let parts: Vec<&str> = v.split('.').collect();
    let why = match parts.as_slice() {
        [major, minor] => match (field(major), field(minor)) {
            (Some(1), Some(0)) => return Ok(()),
            (Some(_), Some(_)) => "",
            _ => " (its fields are whole numbers, `x.y`)",
        },
        _ => " (the form `x.y`)",
    };
    Err(cx.attr_err(
        robot,
        "version",
        v,
        &format!(
            "1.0, or no `version`{why}: only version 1.0 is currently supported (urdfdom's rule: \
             a file for another version may mean other things by the same elements)"
        ),
    ))
}

/// The attributes read on each element the loader reads (no namespace; a namespaced
/// attribute is an extension's and is not looked at).
const READ: [(&str, &[&str]); 17] = [
    ("robot", &["name", "version"]),
    ("link", &["name"]),
    ("inertial", &[]),
    ("origin", &["xyz", "rpy"]),
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("collision", &["name"]),
    ("geometry", &[]),
    ("box", &["size"]),
    ("cylinder", &["radius", "length"]),
    ("sphere", &["radius"]),
    ("capsule", &["radius", "length"]),
    ("mesh", &["filename", "scale"]),
    ("joint", &["name", "type"]),
    ("axis", &["xyz"]),
    ("dynamics", &["damping", "friction"]),
    ("limit", &["lower", "upper", "effort", "velocity"]),
];

/// `<parent>` and `<child>` of a joint.
const LINK_REF: &[&str] = &["link"];

/// A warning for each attribute of `n` (named `element` in [`READ`]) that the loader does
/// not read.
fn check(cx: &Ctx, n: Node, known: &[&str], warnings: &mut Vec<String>) {
    for a in n.attributes() {
        if a.namespace().is_some() || known.contains(&a.name()) {
            continue;
        }
        let known = if known.is_empty() {
            "none".to_string()
        } else {
            known.join(", ")
        };
        warnings.push(format!(
            "{}: <{}> attribute `{}` is not read by this loader (it reads: {known}): ignored",
            cx.at(a.range().start),
            qualified(n),
            a.name()
        ));
    }
}

/// The first child of `n` named `name`.
fn first<'a, 'i>(n: Node<'a, 'i>, name: &'static str) -> Option<Node<'a, 'i>> {
    urdf_children(n, name).next()
}

fn known(element: &str) -> &'static [&'static str] {
    READ.iter()
        .find(|(e, _)| *e == element)
        .map_or(&[], |(_, k)| *k)
}

/// Warnings for the attributes the loader does not read on the elements it reads: the
/// `<robot>`, its `<link>`s (the first `<inertial>` and its `<origin>`, `<mass>`,
/// `<inertia>`; every `<collision>`, its `<origin>`, `<geometry>` and shape) and its
/// `<joint>`s (`<parent>`, `<child>`, `<origin>`, `<axis>`, `<dynamics>`, `<limit>`).
pub(super) fn unread_attributes(cx: &Ctx, robot: Node) -> Vec<String> {
    let mut w = vec![];
    check(cx, robot, known("robot"), &mut w);
    for link in urdf_children(robot, "link") {
        check(cx, link, known("link"), &mut w);
        if let Some(i) = first(link, "inertial") {
            check(cx, i, known("inertial"), &mut w);
            for part in ["origin", "mass", "inertia"] {
                if let Some(p) = first(i, part) {
                    check(cx, p, known(part), &mut w);
                }
            }
        }
        for c in urdf_children(link, "collision") {
            check(cx, c, known("collision"), &mut w);
            if let Some(o) = first(c, "origin") {
                check(cx, o, known("origin"), &mut w);
            }
            if let Some(g) = first(c, "geometry") {
                check(cx, g, known("geometry"), &mut w);
                let shape = g
                    .children()
                    .find(|n| n.is_element() && n.tag_name().namespace().is_none());
                if let Some(s) = shape {
                    check(cx, s, known(s.tag_name().name()), &mut w);
                }
            }
        }
    }
    for j in urdf_children(robot, "joint") {
        check(cx, j, known("joint"), &mut w);
        for part in ["parent", "child"] {
            if let Some(p) = first(j, part) {
                check(cx, p, LINK_REF, &mut w);
            }
        }
        for part in ["origin", "axis", "dynamics", "limit"] {
            if let Some(p) = first(j, part) {
                check(cx, p, known(part), &mut w);
            }
        }
    }
    w
}
