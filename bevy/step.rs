//! How much simulated time bevy_rapier's next `StepSimulation` advances, read before it runs.

use bevy::prelude::*;
use bevy_rapier3d::plugin::{
    RapierConfiguration, SimulationMode, SimulationToRenderTime, TimestepMode,
};

/// The time bevy_rapier will advance a context by in this frame's `StepSimulation`, s, as the sum
/// of its substeps; `None` when it will not step (paused pipeline, collision-only mode, zero dt).
///
/// Mirrors bevy_rapier 0.37's `RapierContextSimulation::step_simulation`: `Fixed` steps `dt`,
/// `Variable` steps `min(Δt · time_scale, max_dt)`, `Interpolated` runs as many `dt` steps as
/// the render time has run ahead (each `dt · time_scale`).
pub(crate) fn frame_dt(
    mode: &TimestepMode,
    time: &Time,
    config: &RapierConfiguration,
    sim_to_render: Option<&SimulationToRenderTime>,
) -> Option<f32> {
    if !config.physics_pipeline_active || config.simulation_mode != SimulationMode::Full {
        return None;
    }
    let dt = match *mode {
        TimestepMode::Fixed { dt, substeps } => (substeps > 0).then_some(dt)?,
        TimestepMode::Variable {
            max_dt,
            time_scale,
            substeps,
        } => (substeps > 0).then_some((time.delta_secs() * time_scale).min(max_dt))?,
        TimestepMode::Interpolated {
            dt,
            time_scale,
            substeps,
        } => {
            if substeps == 0 || dt <= 0.0 {
                return None;
            }
            let mut diff = sim_to_render.map_or(0.0, |s| s.diff) + time.delta_secs();
            let mut steps = 0u32;
            while diff > 0.0 && steps < 10_000 {
                steps += 1;
                diff -= dt;
            }
            steps as f32 * dt * time_scale
        }
    };
    (dt.is_finite() && dt > 0.0).then_some(dt)
}
