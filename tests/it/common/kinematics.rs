//! Body motions in ground coordinates, for the finite-difference checks of the kinematics.

use nalgebra::Vector6;
use recruit::dynamics::Workspace;
use recruit::model::Model;

/// Spatial velocity `[ω; v]` of every body but the ground, in ground coordinates, from the
/// forward kinematics held in `ws`.
pub fn ground_velocities(model: &Model, ws: &Workspace) -> Vec<Vector6<f64>> {
    (1..model.bodies.len())
        .map(|b| {
            ws.x_ground[b]
                .inverse_apply_motion(&ws.velocity[b])
                .to_vector()
        })
        .collect()
}

/// Spatial acceleration of every body but the ground, in ground coordinates, from the
/// forward kinematics held in `ws`.
pub fn ground_accelerations(model: &Model, ws: &Workspace) -> Vec<Vector6<f64>> {
    (1..model.bodies.len())
        .map(|b| {
            ws.x_ground[b]
                .inverse_apply_motion(&ws.acceleration[b])
                .to_vector()
        })
        .collect()
}
