//! [`DragGizmosPlugin`]: arrows for each inducer's drag force, behind a [`DragGizmos`] switch.

use bevy::prelude::*;

use super::drag::DragTelemetry;

/// The gizmo system's set (in `Update`, reading the last step's [`DragTelemetry`]).
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct DragGizmoSystems;

/// The switch and scale of the drag arrows.
#[derive(Resource, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Resource, Default)]
pub struct DragGizmos {
    /// Draw the arrows. Default `true`.
    pub enabled: bool,
    /// Arrow length per newton, m/N. Default 0.5.
    pub metres_per_newton: f32,
    /// Longest arrow, m (longer forces are drawn at this length). Default 0.3.
    pub max_length_m: f32,
    /// Also draw each face's normal, 1 cm long. Default `true`.
    pub normals: bool,
    /// Arrow colour. Default orange.
    pub color: Color,
}

impl Default for DragGizmos {
    fn default() -> Self {
        Self {
            enabled: true,
            metres_per_newton: 0.5,
            max_length_m: 0.3,
            normals: true,
            color: Color::srgb(1.0, 0.55, 0.1),
        }
    }
}

/// Draws drag arrows with Bevy gizmos (feature `gizmos`).
#[derive(Default)]
pub struct DragGizmosPlugin;

impl Plugin for DragGizmosPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<DragGizmos>()
            .init_resource::<DragGizmos>()
            .add_systems(
                Update,
                draw_drag_arrows
                    .in_set(DragGizmoSystems)
                    // Skip (rather than fail) in an app without Bevy's gizmo plugin, e.g. a
                    // headless MinimalPlugins app built with the `gizmos` feature on.
                    .run_if(resource_exists::<bevy::gizmos::config::GizmoConfigStore>)
                    .run_if(|g: Res<DragGizmos>| g.enabled),
            );
    }
}

fn draw_drag_arrows(
    settings: Res<DragGizmos>,
    inducers: Query<&DragTelemetry>,
    mut gizmos: Gizmos,
) {
    for t in &inducers {
        if !t.active {
            continue;
        }
        let f = t.force_world * settings.metres_per_newton;
        let f = f.clamp_length_max(settings.max_length_m);
        if f.length_squared() > 1e-10 {
            gizmos.arrow(t.origin_world, t.origin_world + f, settings.color);
        }
        if settings.normals {
            gizmos.line(
                t.origin_world,
                t.origin_world + t.normal_world * 0.01,
                Color::srgb(0.3, 0.8, 1.0),
            );
        }
    }
}
