//! The bound on what one multibody may hold, checked from the plan before anything is built.
//!
//! rapier 0.36 keeps a multibody in dense matrices: per link a 6 × dofs body Jacobian and
//! two 3 × dofs Coriolis blocks, and the mass matrix and its factorisation twice, dofs × dofs
//! each; a chain of 20,000 hinges took 30 s and 9.2 GB to load. So a robot whose multibody
//! would have more than [`MAX_MULTIBODY_DOFS`] degrees of freedom, or whose matrices would take
//! more than [`MAX_MULTIBODY_BYTES`], is refused with both figures, before a body is made.

use super::options::{BaseMode, LoadOptions};
use super::plan::Plan;
use crate::urdf::error::UrdfError;
use crate::urdf::joints::JointKind;
use crate::urdf::tree::KinematicTree;

/// The most degrees of freedom one robot's multibody may have (joints and base): 4,096. Real
/// robots have tens (a quadruped on the ground 18, a humanoid under 70); the largest chain in
/// the project's tests has 2,999 hinges.
pub const MAX_MULTIBODY_DOFS: usize = 4096;

/// The most bytes the dense matrices of one multibody may take, estimated as
/// `4 (12 links dofs + 4 dofs²)` (f32): 2 GiB.
pub const MAX_MULTIBODY_BYTES: u64 = 2 << 30;

/// The degrees of freedom of a joint of this kind in rapier.
fn dofs(kind: JointKind) -> usize {
    match kind {
        JointKind::Fixed => 0,
        JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => 1,
        JointKind::Planar | JointKind::Spherical => 3,
        JointKind::Floating => 6,
    }
}

/// The estimated bytes of the dense matrices of a multibody of `links` links and `dofs`
/// degrees of freedom (see the module docs).
pub fn multibody_bytes(links: usize, dofs: usize) -> u64 {
    let (l, d) = (links as u64, dofs as u64);
    4u64.saturating_mul(
        12u64
            .saturating_mul(l)
            .saturating_mul(d)
            .saturating_add(4u64.saturating_mul(d).saturating_mul(d)),
    )
}

/// [`UrdfError::MultibodyTooLarge`] if the multibody `plan` makes is over the bounds.
pub(super) fn check(
    file: &str,
    tree: &KinematicTree,
    plan: &Plan,
    options: &LoadOptions,
) -> Result<(), UrdfError> {
    let mut links = plan.groups.len();
    let mut total = match options.base {
        BaseMode::Fixed => 0,
        BaseMode::Pinned => {
            links += 1; // the ground is the multibody's root
            1
        }
        BaseMode::Contact => 6,
    };
    for &l in &plan.order {
        if let Some((j, p)) = tree.parent_of(l) {
            if plan.group_of[p] != plan.group_of[l] {
                total += dofs(j.kind);
            }
        }
    }
    let bytes = multibody_bytes(links, total);
    if total > MAX_MULTIBODY_DOFS || bytes > MAX_MULTIBODY_BYTES {
        return Err(UrdfError::MultibodyTooLarge {
            file: file.to_string(),
            dofs: total,
            links,
            bytes,
        });
    }
    Ok(())
}
