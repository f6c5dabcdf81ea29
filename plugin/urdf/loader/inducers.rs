//! The drag inducers resolved to the bodies of their links.

use std::collections::BTreeMap;

use super::convert::to_pose;
use super::robot::{LoadedInducer, LoadedLink};
use crate::urdf::extension::InducerDesc;

/// Each inducer on its link's body, its frame in the body's, in file order.
pub(super) fn resolve(
    inducers: &[InducerDesc],
    links: &BTreeMap<String, LoadedLink>,
) -> Vec<LoadedInducer> {
    inducers
        .iter()
        .map(|d| {
            let l = &links[&d.link];
            LoadedInducer {
                name: d.name.clone(),
                link: d.link.clone(),
                body: l.body,
                frame_local: to_pose(
                    &(crate::rapier::inertia::na_isometry(&l.pose_in_body) * d.origin.isometry()),
                ),
                inducer: d.inducer,
            }
        })
        .collect()
}
