//! The plan of a load, from the one kinematic tree: the root, the links parents first, and
//! which links share a rigid body (the groups of links fused by fixed joints).

use nalgebra::Isometry3;

use super::options::{BaseMode, LoadOptions};
use crate::urdf::document::UrdfDocument;
use crate::urdf::error::UrdfError;
use crate::urdf::joints::JointKind;
use crate::urdf::tree::KinematicTree;

/// One rapier body: a link and, when fused, the links fixed to it.
pub(super) struct Group {
    /// The group's first link (the child of its moving joint, or the root).
    pub root: usize,
    /// Its links, parents first.
    pub links: Vec<usize>,
}

/// Which body each link belongs to and where it sits in it (link indices of the document).
pub(super) struct Plan {
    /// The root link.
    pub root: usize,
    /// The links, parents first.
    pub order: Vec<usize>,
    /// The groups, parents first (the root's first).
    pub groups: Vec<Group>,
    /// Each link's group.
    pub group_of: Vec<usize>,
    /// Each link's pose in its group's body: in the group's first link frame here, in the
    /// body's centre-of-mass frame once [`super::bodies`] has placed the body.
    pub in_group: Vec<Isometry3<f64>>,
}

/// Checks the tree for the base (a moving root needs mass) and groups the links.
pub(super) fn plan(
    document: &UrdfDocument,
    tree: &KinematicTree,
    options: &LoadOptions,
) -> Result<Plan, UrdfError> {
    if options.base != BaseMode::Fixed {
        tree.check_movable_root(&document.file)?;
    }
    let root = tree.root_index().ok_or_else(|| UrdfError::Tree {
        file: document.file.clone(),
        message: "no root link".into(),
    })?;
    // In contact mode a massless root link (the foot) stays a body of its own: rapier 0.36
    // loses the foot of a free multibody root whose frame is away from the contact (the monopod
    // fused into one body fell from every contact scene; with its massless foot apart it stands).
    let root_apart = options.foot_apart
        && options.base == BaseMode::Contact
        && document.links[root]
            .inertial
            .is_none_or(|i| i.mass_kg == 0.0 && i.inertia_kg_m2.iter().all(|&x| x == 0.0));
    let n = document.links.len();
    let mut plan = Plan {
        root,
        order: tree.order(),
        groups: vec![],
        group_of: vec![0; n],
        in_group: vec![Isometry3::identity(); n],
    };
    for k in 0..plan.order.len() {
        let l = plan.order[k];
        match tree.parent_of(l) {
            Some((jd, p))
                if options.fuse_fixed_links
                    && jd.kind == JointKind::Fixed
                    && !(root_apart && p == root) =>
            {
                plan.group_of[l] = plan.group_of[p];
                plan.in_group[l] = plan.in_group[p] * jd.origin.isometry();
                plan.groups[plan.group_of[p]].links.push(l);
            }
            _ => {
                plan.group_of[l] = plan.groups.len();
                plan.groups.push(Group {
                    root: l,
                    links: vec![l],
                });
            }
        }
    }
    Ok(plan)
}
