//! What the set holds per inducer: the face on its body, and its slot in the set's arena.

use rapier3d::dynamics::RigidBodyHandle;
use rapier3d::math::Pose;

use super::frame::LocalFrame;
use super::telemetry::InducerTelemetry;
use crate::aero::{FlatPlateLift, Inducer};

/// An inducer as attached to a body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttachedInducer {
    /// The body carrying the face.
    pub body: RigidBodyHandle,
    /// The inducer frame relative to the body's pose (its origin, not its centre of mass); the
    /// frame's `+z` is the face normal, its `x` the span. Translation in m.
    pub frame_local: Pose,
    /// The face: area, drag coefficients, optional span.
    pub inducer: Inducer,
    /// Optional flat-plate lift on top of the normal drag (set with
    /// [`DragInducerSet::set_lift`](super::DragInducerSet::set_lift)). Default `None`.
    pub lift: Option<FlatPlateLift>,
}

/// What the set's arena holds per inducer.
#[derive(Clone, Debug)]
pub(crate) struct Slot {
    pub(crate) attached: AttachedInducer,
    pub(crate) telemetry: InducerTelemetry,
    /// The inducer's frame relative to its body in f64 (derived from `frame_local` once).
    pub(crate) frame: LocalFrame,
}
