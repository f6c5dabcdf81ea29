//! What each inducer did in the last step, and what a step reports.

use rapier3d::dynamics::RigidBodyHandle;
use rapier3d::glamx::DVec3;

use super::InducerHandle;

/// One inducer's state in the last step (at the end-of-step velocity the drag was solved for).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InducerTelemetry {
    /// `true` when the inducer was applied in the last step (its body exists and is dynamic).
    pub active: bool,
    /// Velocity of the inducer origin relative to the air (`v + ω × r − wind`), m/s, world frame.
    pub airspeed_world: DVec3,
    /// Component of the airspeed along the face normal (`+z` of the inducer frame), m/s.
    pub normal_airspeed_m_s: f64,
    /// Aerodynamic force, N, world frame.
    pub force_world: DVec3,
    /// Aerodynamic torque about the body's centre of mass, N·m, world frame.
    pub torque_com_world: DVec3,
    /// Power of the force on the motion relative to the air, W; never positive.
    pub power_w: f64,
}

/// What one call to [`DragInducerSet::apply`](super::DragInducerSet::apply) did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ApplyReport {
    /// Bodies that received drag.
    pub bodies: usize,
    /// Inducers applied.
    pub inducers: usize,
    /// Bodies found removed from the `RigidBodySet` in this step (`bodies.remove(..)` since the
    /// last step), each reported once: the set has dropped their inducers.
    pub newly_missing: Vec<RigidBodyHandle>,
    /// The inducers of [`newly_missing`](Self::newly_missing)'s bodies, dropped from the set in
    /// this step (their handles no longer resolve).
    pub dropped_inducers: Vec<InducerHandle>,
    /// Most Newton iterations any body needed (0 when every body took the closed form).
    pub max_newton_iterations: u32,
    /// Bodies whose Newton solve stopped before the tolerance (their drag is still applied: it
    /// is the drag at the best velocity found, so it still dissipates).
    pub unconverged: usize,
    /// Bodies skipped because their state or the wind was not finite (nothing applied to them).
    pub non_finite: usize,
}
