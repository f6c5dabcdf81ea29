//! A document's kinematic tree, computed once in time linear in the links: each link's parent
//! joint, its child joints and its pose in the root. The document's check builds it (refusing
//! what is not one tree), and the loader, the planar derivation and the root's check read it.

use std::collections::{HashMap, HashSet};

use nalgebra::Isometry3;
use roxmltree::Node;

use super::error::{Location, UrdfError};
use super::joints::{JointDesc, JointKind};
use super::links::LinkDesc;
use super::xml::{urdf_children, Ctx};

/// A document's tree ([`UrdfDocument::tree`](super::UrdfDocument::tree)): lookups by link name
/// in constant time.
#[derive(Clone, Debug)]
pub struct KinematicTree<'a> {
    links: &'a [LinkDesc],
    /// Link index by name.
    index: HashMap<&'a str, usize>,
    /// Each link's parent joint, and the index of that joint's parent link.
    parent: Vec<Option<(&'a JointDesc, usize)>>,
    /// Each link's child joints, in file order.
    children: Vec<Vec<&'a JointDesc>>,
    /// Each link's frame in the root's (identity where not reached from a root).
    pose: Vec<Isometry3<f64>>,
    /// The first link (in file order) that no joint moves.
    root: Option<usize>,
}

impl<'a> KinematicTree<'a> {
    /// The tree of `links` joined by `joints`, not checked (a joint naming no link is left
    /// out; of two joints with one child, the later counts).
    pub(super) fn new(links: &'a [LinkDesc], joints: &'a [JointDesc]) -> Self {
        let mut tree = Self::unjoined(links);
        for j in joints {
            let (Some(&p), Some(&c)) = (
                tree.index.get(j.parent.as_str()),
                tree.index.get(j.child.as_str()),
            ) else {
                continue;
            };
            tree.parent[c] = Some((j, p));
            tree.children[p].push(j);
        }
        tree.walk();
        tree
    }

    /// The tree of a document's `links` and `joints` (read from the `<joint>`s of `robot`),
    /// checked: every joint names two links of the file, different ones; no link is the
    /// child of two joints; exactly one root; no cycle; every link a non-fixed joint moves
    /// has mass. Errors name the element concerned in `cx`'s file ([`UrdfError::TreeAt`]).
    pub(super) fn checked(
        links: &'a [LinkDesc],
        joints: &'a [JointDesc],
        cx: &Ctx,
        robot: Node,
    ) -> Result<Self, UrdfError> {
        let tree_err = |at: &Location, message: String| UrdfError::TreeAt {
            at: at.clone(),
            message,
        };
        let mut tree = Self::unjoined(links);
        for (j, node) in joints.iter().zip(urdf_children(robot, "joint")) {
            let [p, c] = tree.ends(j, cx, node)?;
            if j.parent == j.child {
                return Err(tree_err(
                    &j.at,
                    format!("joint `{}` joins link `{}` to itself", j.name, j.child),
                ));
            }
            if let Some((first, _)) = tree.parent[c].replace((j, p)) {
                return Err(tree_err(
                    &j.at,
                    format!(
                        "link `{}` is the child of two joints, `{}` (line {}) and `{}`",
                        j.child, first.name, first.at.line, j.name
                    ),
                ));
            }
            tree.children[p].push(j);
        }
        tree.check_one_root()
            .map_err(|(at, m)| tree_err(&at.unwrap_or_else(|| cx.at_node(robot)), m))?;
        // Every link must be reached from the root (each has one parent, so a link that is
        // not is on a cycle of joints): one walk down the tree, O(n).
        let reached = tree.walk();
        if let Some(l) = links.iter().zip(&reached).find(|(_, &r)| !r) {
            return Err(tree_err(
                &l.0.at,
                format!("link `{}` is on a cycle of joints", l.0.name),
            ));
        }
        tree.check_moved_have_mass(joints)?;
        Ok(tree)
    }

    /// The links with no joint yet.
    fn unjoined(links: &'a [LinkDesc]) -> Self {
        let n = links.len();
        Self {
            links,
            index: links
                .iter()
                .enumerate()
                .map(|(i, l)| (l.name.as_str(), i))
                .collect(),
            parent: vec![None; n],
            children: vec![vec![]; n],
            pose: vec![Isometry3::identity(); n],
            root: None,
        }
    }

    /// The indices of `j`'s parent and child links, or [`UrdfError::MissingLink`] at the
    /// `<parent>` or `<child>` of its element `node` naming no link.
    fn ends(&self, j: &JointDesc, cx: &Ctx, node: Node) -> Result<[usize; 2], UrdfError> {
        let mut out = [0; 2];
        for (k, (role, link)) in [("parent", &j.parent), ("child", &j.child)]
            .into_iter()
            .enumerate()
        {
            let Some(&i) = self.index.get(link.as_str()) else {
                let e = urdf_children(node, role).next().unwrap_or(node);
                return Err(UrdfError::MissingLink {
                    at: cx.at_node(e),
                    joint: j.name.clone(),
                    role,
                    link: link.clone(),
                });
            };
            out[k] = i;
        }
        Ok(out)
    }

    /// Exactly one link without a parent joint (otherwise the tree error's place, `None` for
    /// the `<robot>`, and its message).
    fn check_one_root(&self) -> Result<(), (Option<Location>, String)> {
        let roots: Vec<&LinkDesc> = self
            .links
            .iter()
            .zip(&self.parent)
            .filter(|(_, p)| p.is_none())
            .map(|(l, _)| l)
            .collect();
        match roots.as_slice() {
            [] if !self.links.is_empty() => {
                Err((None, "the joints form a cycle: no root link".into()))
            }
            [] => Err((None, "the robot has no links".into())),
            [_] => Ok(()),
            many => {
                let names: Vec<&str> = many.iter().map(|l| l.name.as_str()).collect();
                Err((
                    Some(many[1].at.clone()),
                    format!(
                        "several root links ({}): join them into one tree (the second root, \
                         `{}`, is here)",
                        names.join(", "),
                        many[1].name
                    ),
                ))
            }
        }
    }

    /// [`UrdfError::MissingInertial`] for the first child of a non-fixed joint without mass.
    fn check_moved_have_mass(&self, joints: &[JointDesc]) -> Result<(), UrdfError> {
        for j in joints.iter().filter(|j| j.kind != JointKind::Fixed) {
            let Some(child) = self.link(&j.child) else {
                continue;
            };
            if !child.inertial.is_some_and(|i| i.mass_kg > 0.0) {
                return Err(UrdfError::MissingInertial {
                    at: child.at.clone(),
                    link: child.name.clone(),
                    why: format!("child of the {:?} joint `{}`", j.kind, j.name).to_lowercase(),
                });
            }
        }
        Ok(())
    }

    /// Sets the root and every pose, walking down from each link without a parent joint;
    /// returns which links were reached.
    fn walk(&mut self) -> Vec<bool> {
        let mut reached = vec![false; self.links.len()];
        let mut stack: Vec<usize> = (0..self.links.len())
            .filter(|&l| self.parent[l].is_none())
            .collect();
        self.root = stack.first().copied();
        for &r in &stack {
            reached[r] = true;
        }
        while let Some(link) = stack.pop() {
            let at = self.pose[link];
            for j in &self.children[link] {
                let c = self.index[j.child.as_str()];
                // A checked document is a tree: every child is reached once.
                if !reached[c] {
                    reached[c] = true;
                    self.pose[c] = at * j.origin.isometry();
                    stack.push(c);
                }
            }
        }
        reached
    }

    /// The root link (the first in file order that no joint moves; a checked document has
    /// exactly one).
    pub fn root(&self) -> Option<&'a LinkDesc> {
        self.root.map(|r| &self.links[r])
    }

    /// The link of this name.
    pub fn link(&self, name: &str) -> Option<&'a LinkDesc> {
        self.index.get(name).map(|&i| &self.links[i])
    }

    /// The joint whose child is `link` (`None` for the root).
    pub fn parent_joint(&self, link: &str) -> Option<&'a JointDesc> {
        self.index
            .get(link)
            .and_then(|&i| self.parent[i])
            .map(|(j, _)| j)
    }

    /// The joints whose parent is `link`.
    pub fn child_joints(&self, link: &str) -> &[&'a JointDesc] {
        self.index
            .get(link)
            .map_or(&[], |&i| self.children[i].as_slice())
    }

    /// `link`'s frame in the root's, all joints at zero (identity for a link not in the tree).
    pub fn pose_in_root(&self, link: &str) -> rapier3d::glamx::DPose3 {
        crate::rapier::inertia::dpose_of(&self.isometry_in_root(link))
    }

    /// [`Self::pose_in_root`] as the loader's nalgebra isometry.
    pub(crate) fn isometry_in_root(&self, link: &str) -> Isometry3<f64> {
        self.index
            .get(link)
            .map_or_else(Isometry3::identity, |&i| self.pose[i])
    }

    /// `link` and every link below it.
    pub fn subtree(&self, link: &'a str) -> HashSet<&'a str> {
        let mut out = HashSet::new();
        let mut stack = vec![link];
        while let Some(l) = stack.pop() {
            if out.insert(l) {
                stack.extend(self.child_joints(l).iter().map(|j| j.child.as_str()));
            }
        }
        out
    }

    /// The index of the root link.
    pub(super) fn root_index(&self) -> Option<usize> {
        self.root
    }

    /// The parent joint of link `i`, and the index of its parent link.
    pub(super) fn parent_of(&self, i: usize) -> Option<(&'a JointDesc, usize)> {
        self.parent[i]
    }

    /// The pose of link `i` in the root.
    pub(super) fn pose_of(&self, i: usize) -> Isometry3<f64> {
        self.pose[i]
    }

    /// The links reached from the root, parents first (breadth first, children in file
    /// order).
    pub(super) fn order(&self) -> Vec<usize> {
        let mut order: Vec<usize> = self.root.into_iter().collect();
        let mut k = 0;
        while k < order.len() {
            for j in &self.children[order[k]] {
                order.push(self.index[j.child.as_str()]);
            }
            k += 1;
        }
        order
    }

    /// Checks that the root link, or a link fixed to it, has mass (see
    /// [`UrdfDocument::check_movable_root`](super::UrdfDocument::check_movable_root)); errors
    /// name `file`.
    pub(super) fn check_movable_root(&self, file: &str) -> Result<(), UrdfError> {
        let Some(root) = self.root else {
            return Err(UrdfError::Tree {
                file: file.to_string(),
                message: "no root link".into(),
            });
        };
        let has_mass = |l: usize| self.links[l].inertial.is_some_and(|i| i.mass_kg > 0.0);
        let mut group = vec![root];
        let mut k = 0;
        while k < group.len() {
            let fixed = self.children[group[k]]
                .iter()
                .filter(|j| j.kind == JointKind::Fixed);
            group.extend(fixed.map(|j| self.index[j.child.as_str()]));
            k += 1;
        }
        if !group.into_iter().any(has_mass) {
            let root = &self.links[root];
            return Err(UrdfError::MissingInertial {
                at: root.at.clone(),
                link: root.name.clone(),
                why: "it is the root, pinned or free-floating, and no link fixed to it has mass"
                    .into(),
            });
        }
        Ok(())
    }
}
