//! One rigid body per group of the plan, at the group's centre of mass, with the true (f64)
//! composite of its links' `<inertial>`s and its links' colliders.

use std::collections::HashSet;

use nalgebra::Isometry3;
use rapier3d::prelude::{
    ColliderHandle, ColliderSet, RigidBodyBuilder, RigidBodyHandle, RigidBodySet,
};

use super::colliders;
use super::convert::to_pose;
use super::options::{BaseMode, InertiaCheck, LoadOptions};
use super::plan::{Group, Plan};
use crate::rapier::{BodyMassProperties, TrueMassProperties};
use crate::urdf::document::UrdfDocument;
use crate::urdf::error::UrdfError;
use crate::urdf::tree::KinematicTree;

/// The robot's bodies and colliders in rapier.
pub(super) struct Bodies {
    /// The rigid bodies (the ground joins them later).
    pub bodies: RigidBodySet,
    /// The colliders.
    pub colliders: ColliderSet,
    /// The true mass properties of the bodies.
    pub masses: TrueMassProperties,
    /// Each group's body.
    pub body_of_group: Vec<RigidBodyHandle>,
    /// Each link's colliders.
    pub link_colliders: Vec<Vec<ColliderHandle>>,
}

/// Inserts the groups' bodies, parents first, each with its colliders and its mass
/// properties; moves `plan.in_group` to the bodies' frames.
pub(super) fn insert(
    document: &UrdfDocument,
    tree: &KinematicTree,
    plan: &mut Plan,
    dir: &std::path::Path,
    options: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<Bodies, UrdfError> {
    let base_pose = base_pose(options);
    let inducer_links: HashSet<&str> = document.inducers.iter().map(|d| d.link.as_str()).collect();
    let mut out = Bodies {
        bodies: RigidBodySet::new(),
        colliders: ColliderSet::new(),
        masses: TrueMassProperties::default(),
        body_of_group: Vec::with_capacity(plan.groups.len()),
        link_colliders: vec![vec![]; document.links.len()],
    };
    for (g, group) in plan.groups.iter().enumerate() {
        let fixed = g == 0 && options.base == BaseMode::Fixed;
        let own = group_mass(document, group, &plan.in_group, options, fixed, warnings)?;
        let (own, shift) = centred(own, group, &mut plan.in_group);
        let pose = to_pose(&(base_pose * tree.pose_of(group.root) * shift));
        let builder = if fixed {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        };
        let fast = group
            .links
            .iter()
            .any(|&l| inducer_links.contains(document.links[l].name.as_str()));
        // A body carrying inducers may spin fast (a tail at 355 rad/s turns 5.9 rad in a
        // 1/60 s step): lift rapier's default cap of π/4 rad per step on it.
        let body = out
            .bodies
            .insert(builder.pose(pose).allow_fast_rotation(fast));
        out.body_of_group.push(body);
        for &l in &group.links {
            let link = &document.links[l];
            for co in colliders::of_link(link, &plan.in_group[l], dir, options.friction, warnings)?
            {
                let handle = out.colliders.insert_with_parent(co, body, &mut out.bodies);
                out.link_colliders[l].push(handle);
            }
        }
        out.masses
            .set(&mut out.bodies, &mut out.colliders, body, own)
            .map_err(|source| UrdfError::Inertia {
                file: document.file.clone(),
                group: document.links[group.root].name.clone(),
                source,
            })?;
    }
    Ok(out)
}

/// The root's initial pose in the world: the roll, pitch and yaw in contact mode, identity otherwise
/// (the pin's angle is set on the multibody).
fn base_pose(options: &LoadOptions) -> Isometry3<f64> {
    match options.base {
        BaseMode::Contact => Isometry3::from_parts(
            nalgebra::Translation3::identity(),
            nalgebra::UnitQuaternion::from_euler_angles(
                options.initial_roll_rad,
                options.initial_pitch_rad,
                options.initial_yaw_rad,
            ),
        ),
        _ => Isometry3::identity(),
    }
}

/// The group's own mass distribution in its first link's frame: an implausible `<inertial>`
/// is an error ([`InertiaCheck::Strict`]) or a warning.
fn group_mass(
    document: &UrdfDocument,
    group: &Group,
    in_group: &[Isometry3<f64>],
    options: &LoadOptions,
    fixed: bool,
    warnings: &mut Vec<String>,
) -> Result<BodyMassProperties, UrdfError> {
    let mut own = BodyMassProperties::ZERO;
    let mut implausible = vec![];
    for &l in &group.links {
        let link = &document.links[l];
        if let Some(i) = &link.inertial {
            let mp = i.mass_properties();
            if let Err(e) = mp.validate() {
                if options.inertia_check == InertiaCheck::Strict {
                    return Err(i.check_plausible(&link.at.file, &link.name).unwrap_err());
                }
                implausible.push((l, e));
            }
            own = own.add(&mp.transformed_na(&in_group[l]));
        }
    }
    let with_inertial = group
        .links
        .iter()
        .filter(|&&l| document.links[l].inertial.is_some())
        .count();
    for (l, e) in implausible {
        let group_name = &document.links[group.root].name;
        warnings.push(lenient_warning(
            &document.links[l],
            e,
            &own,
            with_inertial,
            group_name,
        ));
    }
    if own.mass_kg > 0.0 && own.inertia_com_local_kg_m2 == rapier3d::glamx::DMat3::ZERO && !fixed {
        warnings.push(format!(
            "link group `{}`: mass {} kg with a zero inertia tensor: rapier will not rotate it",
            document.links[group.root].name, own.mass_kg
        ));
    }
    Ok(own)
}

/// `own` in the body frame, which sits at the group's centre of mass with its first link's
/// axes, and that frame in the first link's (`shift`); the group's links move into it.
///
/// Why: rapier 0.36 mishandles contacts on a free multibody root whose centre of mass is away
/// from its frame origin (a 5° fall on the ground slid the foot 1 cm in 0.2 s).
fn centred(
    own: BodyMassProperties,
    group: &Group,
    in_group: &mut [Isometry3<f64>],
) -> (BodyMassProperties, Isometry3<f64>) {
    let shift = if own.mass_kg > 0.0 {
        Isometry3::translation(own.com_local_m.x, own.com_local_m.y, own.com_local_m.z)
    } else {
        Isometry3::identity()
    };
    let unshift = shift.inverse();
    for &l in &group.links {
        in_group[l] = unshift * in_group[l];
    }
    (own.transformed_na(&unshift), shift)
}

/// `ixx=… ixy=… ixz=… iyy=… iyz=… izz=…` of a symmetric tensor, kg·m².
fn entries(t: &[f64; 6]) -> String {
    let names = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];
    let v: Vec<String> = names
        .iter()
        .zip(t)
        .map(|(n, x)| format!("{n}={x:.4e}"))
        .collect();
    v.join(" ")
}

/// The six entries of `Q diag(max(λ, 0)) Qᵀ` for the symmetric tensor `t`: its negative principal
/// moments raised to 0, as rapier is given them ([`BodyMassProperties::to_rapier`]); and the
/// moments raised.
fn raised_to_zero(t: &[f64; 6]) -> ([f64; 6], Vec<f64>) {
    let [xx, xy, xz, yy, yz, zz] = *t;
    let m = nalgebra::Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let eigen = nalgebra::SymmetricEigen::new(m);
    let raised: Vec<f64> = eigen
        .eigenvalues
        .iter()
        .copied()
        .filter(|&x| x < 0.0)
        .collect();
    let clamped = eigen.eigenvalues.map(|x| x.max(0.0));
    let u = eigen.eigenvectors
        * nalgebra::Matrix3::from_diagonal(&clamped)
        * eigen.eigenvectors.transpose();
    (
        [
            u[(0, 0)],
            u[(0, 1)],
            u[(0, 2)],
            u[(1, 1)],
            u[(1, 2)],
            u[(2, 2)],
        ],
        raised,
    )
}

/// The warning for `link`'s implausible `<inertial>` (`e`) loaded with [`InertiaCheck::Warn`]:
/// the tensor as given, and what rapier is given instead. rapier takes the body's composite
/// (`own`, of its `with_inertial` links with an `<inertial>`), its negative principal moments
/// raised to 0; a tensor that only breaks the triangle inequality goes in unchanged.
fn lenient_warning(
    link: &crate::urdf::LinkDesc,
    e: crate::rapier::InertiaError,
    own: &BodyMassProperties,
    with_inertial: usize,
    group: &str,
) -> String {
    let i = link.inertial.expect("an implausible inertial is one");
    let given = i.inertia_kg_m2;
    let head = format!(
        "{}: link `{}`: implausible <inertial> ({e}); as given {} kg m^2",
        link.at,
        link.name,
        entries(&given)
    );
    let composite: Vec<f64> = own
        .principal_near_identity_na()
        .0
        .into_iter()
        .filter(|&x| x < 0.0)
        .collect();
    let short = |v: &[f64]| {
        let s: Vec<String> = v.iter().map(|x| format!("{x:.4e}")).collect();
        s.join(", ")
    };
    if composite.is_empty() {
        return format!(
            "{head}; no principal moment of its body `{group}` is negative, so rapier is given \
             the body's tensor unchanged"
        );
    }
    if with_inertial == 1 {
        let (used, raised) = raised_to_zero(&given);
        return format!(
            "{head}; its principal moment(s) {} kg m^2 raised to 0, rapier is given {} kg m^2 \
             (in the <inertial>'s axes)",
            short(&raised),
            entries(&used)
        );
    }
    format!(
        "{head}; its body `{group}` (with {} other link(s) with an <inertial>) has the negative \
         principal moment(s) {} kg m^2, which rapier is given raised to 0",
        with_inertial - 1,
        short(&composite)
    )
}
