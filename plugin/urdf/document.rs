//! The URDF read with roxmltree, checked before any other tool sees it.
//!
//! urdf-rs and rapier3d-urdf assume a well-formed tree (rapier3d-urdf indexes links by the
//! names joints give, and panics on a missing one), and their errors carry no position. This
//! pass reads the parts the loader and the planar derivation need, in f64, and reports every
//! problem with file, line and column.
//!
//! | part | file |
//! | --- | --- |
//! | positions, attributes, `<origin>` | `xml.rs` |
//! | `<robot version>`; the attributes read, a warning for the rest | `attributes.rs` |
//! | `<link>`: `<inertial>`, `<collision>` | `links.rs` |
//! | `<joint>` | `joints.rs` |
//! | `<aerotail:inducer>` | `extension.rs` |
//! | the tree: one root, no cycle, poses | `tree.rs` |

use std::collections::HashMap;

use roxmltree::Node;

use super::attributes::{check_version, unread_attributes};
use super::error::{Location, UrdfError};
use super::extension::{parse_inducer, InducerDesc};
use super::joints::{read_joint, JointDesc};
use super::links::{read_link, LinkDesc};
use super::tree::KinematicTree;
use super::xml::{
    blank_late_declaration, parse_xml, qualified, urdf_children, Ctx, INDUCER_NAMESPACE,
};

/// A URDF read and checked: one tree of links and joints, and the drag inducers.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfDocument {
    /// The file name or label used in errors.
    pub file: String,
    /// `<robot name>`.
    pub robot_name: String,
    /// Links, in file order.
    pub links: Vec<LinkDesc>,
    /// Joints, in file order.
    pub joints: Vec<JointDesc>,
    /// Drag inducers, in file order.
    pub inducers: Vec<InducerDesc>,
    /// What was read other than as written, with file and line (e.g. Bullet's `upper < lower`
    /// for "no limit").
    pub warnings: Vec<String>,
    /// The text it was read from (a late XML declaration blanked), which a graft keeps.
    source: String,
}

impl UrdfDocument {
    /// Reads and checks a URDF. `file` labels errors (a path, or e.g. `<string>`).
    pub fn parse(xml: &str, file: &str) -> Result<Self, UrdfError> {
        let xml = blank_late_declaration(xml);
        let doc = parse_xml(&xml, file)?;
        let cx = Ctx::new(&doc, file);
        let root = doc.root_element();
        if root.tag_name().name() != "robot" || root.tag_name().namespace().is_some() {
            return Err(UrdfError::Element {
                at: cx.at_node(root),
                element: qualified(root),
                message: "the root element must be <robot>".into(),
            });
        }
        let robot_name = cx.required(root, "name")?.to_string();
        check_version(&cx, root)?;
        let mut out = Self {
            file: file.to_string(),
            robot_name,
            links: vec![],
            joints: vec![],
            inducers: vec![],
            warnings: unread_attributes(&cx, root),
            source: xml.to_string(),
        };
        check_extension_elements(&cx, root)?;
        for link in urdf_children(root, "link") {
            let name = cx.required(link, "name")?.to_string();
            for ind in link
                .children()
                .filter(|c| c.is_element() && c.tag_name().namespace() == Some(INDUCER_NAMESPACE))
            {
                out.inducers.push(parse_inducer(&cx, ind, &name)?);
            }
            out.links.push(read_link(&cx, link, name)?);
        }
        for j in urdf_children(root, "joint") {
            out.joints.push(read_joint(&cx, j, &mut out.warnings)?);
        }
        check_unique(out.links.iter().map(|l| (l.name.as_str(), &l.at)), "link")?;
        check_unique(out.joints.iter().map(|j| (j.name.as_str(), &j.at)), "joint")?;
        check_unique(
            out.inducers.iter().map(|i| (i.name.as_str(), &i.at)),
            "inducer",
        )?;
        KinematicTree::checked(&out.links, &out.joints, &cx, root)?;
        Ok(out)
    }

    /// Checks that the root link, or a link fixed to it, has mass: needed when the root moves
    /// (pinned or free-floating), not when it is bolted to the world.
    pub fn check_movable_root(&self) -> Result<(), UrdfError> {
        self.tree().check_movable_root(&self.file)
    }

    /// The text the document was read from (a late XML declaration blanked out).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The link of this name.
    pub fn link(&self, name: &str) -> Option<&LinkDesc> {
        self.links.iter().find(|l| l.name == name)
    }

    /// The joint whose child is `link` (none for the root).
    pub fn parent_joint(&self, link: &str) -> Option<&JointDesc> {
        self.joints.iter().find(|j| j.child == link)
    }

    /// The root link (the one no joint moves). A checked document has exactly one.
    pub fn root_link(&self) -> Option<&LinkDesc> {
        self.tree().root()
    }

    /// The document's tree, computed once in time linear in the links: each link's parent
    /// joint, children and pose in the root. Use it wherever many links are looked up (the
    /// per-link [`Self::parent_joint`] and [`Self::link_pose_in_root`] search the joints: a
    /// loop over them is quadratic, 2.85 s for 1,000 fixed links).
    pub fn tree(&self) -> KinematicTree<'_> {
        KinematicTree::new(&self.links, &self.joints)
    }

    /// The pose of `link`'s frame in the root link's frame, all joints at zero displacement
    /// (one link; for many, [`Self::tree`] once and [`KinematicTree::pose_in_root`]).
    pub fn link_pose_in_root(&self, link: &str) -> rapier3d::glamx::DPose3 {
        self.tree().pose_in_root(link)
    }
}

/// Every element of the aerotail namespace is an `<aerotail:inducer>` directly in a `<link>`
/// of the `<robot>` (its own children are checked by the inducer parser).
fn check_extension_elements(cx: &Ctx, robot: Node) -> Result<(), UrdfError> {
    for n in cx.doc.descendants().filter(|n| n.is_element()) {
        if n.tag_name().namespace() != Some(INDUCER_NAMESPACE) {
            continue;
        }
        let parent = n.parent_element();
        let in_link = parent.is_some_and(|p| {
            p.tag_name().namespace().is_none()
                && p.tag_name().name() == "link"
                && p.parent_element() == Some(robot)
        });
        if n.tag_name().name() != "inducer" {
            // Children of an inducer are checked by the inducer parser.
            if parent.is_some_and(|p| p.tag_name().namespace() == Some(INDUCER_NAMESPACE)) {
                continue;
            }
            return Err(UrdfError::Element {
                at: cx.at_node(n),
                element: qualified(n),
                message: "unknown element of the aerotail namespace (known: aerotail:inducer)"
                    .into(),
            });
        }
        if !in_link {
            return Err(UrdfError::Element {
                at: cx.at_node(n),
                element: qualified(n),
                message: "an inducer must be a direct child of a <link> of the <robot>".into(),
            });
        }
    }
    Ok(())
}

fn check_unique<'a>(
    items: impl Iterator<Item = (&'a str, &'a Location)>,
    kind: &'static str,
) -> Result<(), UrdfError> {
    let mut seen: HashMap<&str, u32> = HashMap::new();
    for (name, at) in items {
        if let Some(&first_line) = seen.get(name) {
            return Err(UrdfError::DuplicateName {
                at: at.clone(),
                kind,
                name: name.to_string(),
                first_line,
            });
        }
        seen.insert(name, at.line);
    }
    Ok(())
}
